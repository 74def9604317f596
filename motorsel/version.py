"""The version of motorsel (one place: the package, the CLI, records and caches read it)."""

__version__ = "0.1.0"
