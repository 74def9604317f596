"""Import vendor spreadsheets (.xlsx, .csv) into catalogue files.

The vendor's own headers are recognised ("No load speed [rpm]", "Nominal torque (max. continuous
torque) [mNm]", "Weight [g]", MGDB's SI columns ``omega_nl``, ``k_t``, ...), with their units
(mNm / Nm / oz-in, rpm / rad/s, g / kg, gcm2 / kgm2, % / fraction, ...). A map file (TOML) overrides
the guess, sets constants and id templates, filters rows, corrects or leaves out rows with the
reason written down. Every row is converted and validated; on any invalid row nothing is written
and every problem is listed. The output is written atomically, never over an existing file
unless forced.

Modules: ``headers`` (vendor header names and their units), ``maps`` (map files), ``sheets``
(reading .xlsx and .csv), ``convert`` (rows into catalogue rows, and writing them).
"""

from .convert import ImportResult, convert, format_value, guess_columns, import_file, to_csv
from .headers import ALIASES
from .maps import ImportMap, SourceColumn, load_map
from .sheets import read_sheet

__all__ = [
    "ALIASES",
    "ImportMap",
    "ImportResult",
    "SourceColumn",
    "convert",
    "format_value",
    "guess_columns",
    "import_file",
    "load_map",
    "read_sheet",
    "to_csv",
]
