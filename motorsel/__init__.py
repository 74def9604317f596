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
from .errors import (
    CatalogError,
    EnvelopeError,
    IncompatibleParts,
    MotorselError,
    UnknownPart,
)
from .version import __version__

# imported when first asked for: a command that only reads the catalogue (validate, list,
# show) then starts without numpy and the envelope code
_LAZY = {
    "ConstantPowerEnvelope": "envelope",
    "Drive": "envelope",
    "Envelope": "envelope",
    "FourQuadrantTVS": "envelope",
    "drive_from_id": "envelope",
    "four_quadrant": "envelope",
    "convert": "importer",
    "import_file": "importer",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'motorsel' has no attribute {name!r}")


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
