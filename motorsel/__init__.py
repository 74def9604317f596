"""motorsel: pick the lightest motors and gearheads with which a robot still meets its task.

Public API (SI units throughout: N*m, rad/s, kg, m, V, A).
"""

from .catalog import (
    Actuator,
    Catalog,
    Gearhead,
    Motor,
    default_catalog_dirs,
    load_catalog,
    validate,
)
from .envelope import (
    ConstantPowerEnvelope,
    Drive,
    Envelope,
    FourQuadrantTVS,
    drive_from_id,
    four_quadrant,
)
from .errors import (
    CatalogError,
    EnvelopeError,
    IncompatibleParts,
    MotorselError,
    UnknownPart,
)
from .importer import convert, import_file

__version__ = "0.1.0"

__all__ = [
    "Actuator",
    "Catalog",
    "CatalogError",
    "ConstantPowerEnvelope",
    "Drive",
    "Envelope",
    "EnvelopeError",
    "FourQuadrantTVS",
    "Gearhead",
    "IncompatibleParts",
    "Motor",
    "MotorselError",
    "UnknownPart",
    "__version__",
    "convert",
    "default_catalog_dirs",
    "drive_from_id",
    "four_quadrant",
    "import_file",
    "load_catalog",
    "validate",
]
