"""Grasping (the grasp paper, G-1 to G-30): contacts and their states, the grasp LPs built
once and re-solved, the TVMMP and the TVMP of the object, evaluation and drive search."""

from .measures import TVMMP, TVMP, tvmmp, tvmp
from .model import Contact, GraspMatrices, grasp_matrices

__all__ = ["TVMMP", "TVMP", "Contact", "GraspMatrices", "grasp_matrices", "tvmmp", "tvmp"]
