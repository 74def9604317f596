"""Catalogues of motors, gearheads and integrated actuators: schema, loading and validation.

A catalogue is a set of CSV files, one kind per file (motors, gears, actuators, compatibility), with
the unit of every number in its column name (``nominal_torque_mNm``, ``no_load_speed_rpm``,
``mass_g``). Values are stored in datasheet units and converted to SI once, by the part objects.
Every row keeps the ``source`` its numbers come from. ``docs/catalog.md`` describes each column.

Validation reports every problem, one line each, as ``FILE:ROW:COLUMN: what is wrong, what was
expected``; ROW counts like a spreadsheet does (the header is row 1). Modules: ``schema`` (columns,
units, ranges, the self-consistency of motor data), ``parts`` (Motor, Gearhead, Actuator),
``files`` (reading and checking catalogue files, the Catalog, the shipped catalogues).
"""

from .files import (
    Catalog,
    RawTable,
    catalog_files,
    check_table,
    default_catalog_dirs,
    kind_of,
    load_catalog,
    read_table,
    templates_dir,
    validate,
)
from .parts import PART_CLASS, Actuator, Gearhead, Motor, Part
from .schema import (
    CONSTANTS_TOLERANCE,
    KIND_SUFFIX,
    KINDS,
    NO_LOAD_SPEED_TOLERANCE,
    SCHEMA,
    Column,
    Value,
    check_range,
    check_row,
    columns,
    motor_consistency,
    parse_value,
    to_si,
)

__all__ = [
    "Actuator",
    "CONSTANTS_TOLERANCE",
    "Catalog",
    "Column",
    "Gearhead",
    "KINDS",
    "KIND_SUFFIX",
    "Motor",
    "NO_LOAD_SPEED_TOLERANCE",
    "PART_CLASS",
    "Part",
    "RawTable",
    "SCHEMA",
    "Value",
    "catalog_files",
    "check_range",
    "check_row",
    "check_table",
    "columns",
    "default_catalog_dirs",
    "kind_of",
    "load_catalog",
    "motor_consistency",
    "parse_value",
    "read_table",
    "templates_dir",
    "to_si",
    "validate",
]
