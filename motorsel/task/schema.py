"""Reading values from a task file: keys checked, types, shapes, finiteness and ranges validated,
errors that name the key, show the value and say what was expected:
`task.payload_kg: got nan, expected a finite number`.

TOML has `nan` and `inf` literals, booleans are not numbers here, and a table is never a number
(nor the reverse): every value a task file gives goes through one of these functions.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TaskError, shown


def read_toml(path: str | Path) -> dict:
    """A task file as a dict; errors for a missing, unreadable, non-UTF-8 or invalid file."""
    p = Path(path)
    if p.exists() and not p.is_dir() and not p.is_file():  # (a FIFO would block)
        raise TaskError(f"{p}: not a regular file (a pipe, device or socket), expected a task "
                        "file")  # fmt: skip
    try:
        text = p.read_bytes()
    except FileNotFoundError:
        raise TaskError(f"{p}: no such task file") from None
    except IsADirectoryError:
        raise TaskError(f"{p}: is a directory, expected a task file (TOML)") from None
    try:
        return tomllib.loads(text.decode("utf-8-sig"))  # a BOM (Windows editors) is no error
    except UnicodeDecodeError as e:
        raise TaskError(
            f"{p}: not UTF-8 text (byte {e.start}: {text[e.start : e.start + 1]!r}); "
            "save the task file as UTF-8"
        ) from None
    except tomllib.TOMLDecodeError as e:
        raise TaskError(f"{p}: not valid TOML ({e})") from None
    except ValueError as e:  # an integer of more than 4,300 digits
        raise TaskError(
            f"{p}: not a task file: a number too long to read ({str(e)[:80]})"
        ) from None
    except RecursionError:
        raise TaskError(f"{p}: not a task file: nested too deeply") from None


def fail(key: str, value: Any, expected: str) -> TaskError:
    """The error for a value that is not what `key` takes."""
    return TaskError(f"{key}: got {shown(value)}, expected {expected}")


def check_keys(table: dict, allowed: set[str] | frozenset[str], where: str) -> None:
    for k in table:
        if k not in allowed:
            raise TaskError(
                f"{where}.{k}: unknown key, expected one of {', '.join(sorted(allowed))}"
            )


def table(value: Any, key: str) -> dict:
    """A TOML table (`[key]` or `key = {...}`)."""
    if not isinstance(value, dict):
        raise fail(key, value, f"a table ([{key}] or {key.rsplit('.', 1)[-1]} = {{...}})")
    return value


# no physical value of a task is larger in SI units (kg, m, s, N, N*m, rad/s, V, A, C); a
# larger one is a typing slip (1e308 kg, 1e300 m/s^2) that would end in inf or nan downstream
MAGNITUDE = 1e9


def _in_magnitude(a, key: str, value: Any) -> None:
    if np.any(np.abs(a) > MAGNITUDE):
        raise fail(key, value, f"numbers within +-{MAGNITUDE:.0e} (SI units)")


def number(
    value: Any,
    key: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    positive: bool = False,
) -> float:
    """A finite number (integer or float, not a boolean) within the stated range."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fail(key, value, "a number")
    if isinstance(value, int) and abs(value) > MAGNITUDE:  # (an int too large for a float too)
        raise fail(key, value, f"a number within +-{MAGNITUDE:.0e} (SI units)")
    if not math.isfinite(value):
        raise fail(key, value, "a finite number")
    _in_magnitude(value, key, value)
    if positive and not value > 0:
        raise TaskError(f"{key}: {value} must be > 0")
    if minimum is not None and value < minimum:
        raise TaskError(f"{key}: {value} must be >= {minimum}")
    if maximum is not None and value > maximum:
        raise TaskError(f"{key}: {value} must be <= {maximum}")
    return float(value)


def integer(value: Any, key: str, *, minimum: int | None = None,
            maximum: int | None = None) -> int:  # fmt: skip
    """A whole number (not a boolean, not 2.5, not "five"), at most `maximum` (default
    MAGNITUDE: a count beyond it is a slip)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise fail(key, value, "a whole number" + (f" >= {minimum}" if minimum is not None else ""))
    if minimum is not None and value < minimum:
        raise fail(key, value, f"a whole number >= {minimum}")
    top = MAGNITUDE if maximum is None else maximum
    if value > top:
        raise fail(key, value, f"a whole number <= {top:,.0f}")
    return int(value)


def boolean(value: Any, key: str) -> bool:
    """true or false (not "yes", not 1)."""
    if not isinstance(value, bool):
        raise fail(key, value, "true or false")
    return value


def string(value: Any, key: str, choices: list[str] | tuple[str, ...] | None = None) -> str:
    if not isinstance(value, str):
        raise fail(key, value, "a string" if choices is None else f"one of {', '.join(choices)}")
    if choices is not None and value not in choices:
        raise TaskError(f"{key}: {value!r}, expected one of {', '.join(choices)}")
    return value


def strings(value: Any, key: str) -> list[str]:
    """A list of strings (a lone string is not read letter by letter)."""
    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        raise fail(key, value, "a list of strings")
    for k, x in enumerate(value):
        if not x.strip():  # (no name, series, id or component is empty)
            raise TaskError(f"{key}[{k}]: {x!r} is empty, expected a name")
    return list(value)


def _array(value: Any, key: str, what: str) -> np.ndarray:
    if isinstance(value, str | dict | bool):
        raise fail(key, value, what)
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):  # (an integer of 400 digits: no float)
        raise fail(key, value, f"{what} within +-{MAGNITUDE:.0e} (SI units)") from None
    if _has_bool(value):
        raise fail(key, value, what)
    return a


def _has_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, list):
        return any(_has_bool(v) for v in value)
    return False


def matrix(value: Any, key: str, *, cols: int | None = None, rows: int | None = None) -> np.ndarray:
    """A list of lists of finite numbers (one row alone is taken as a 1-row matrix where `cols`
    is given). Wrong row lengths name the row."""
    if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
        for i, r in enumerate(value):
            if cols is not None and len(r) != cols:
                raise TaskError(f"{key}[{i}]: {len(r)} values, expected {cols}")
    a = _array(value, key, "a list of lists of numbers")
    if a.ndim == 1 and cols is not None and a.size == cols:
        a = a[None, :]
    if a.ndim != 2:
        raise fail(key, value, "a list of lists of numbers (a matrix)")
    if cols is not None and a.shape[1] != cols:
        raise TaskError(f"{key}: rows have {a.shape[1]} values, expected {cols}")
    if rows is not None and a.shape[0] != rows:
        raise TaskError(f"{key}: {a.shape[0]} rows, expected {rows}")
    if not np.all(np.isfinite(a)):
        raise fail(key, value, "finite numbers (no nan or inf)")
    _in_magnitude(a, key, value)
    return a


def vector(value: Any, key: str, size: int | None = None) -> np.ndarray:
    """A list of finite numbers (of `size` entries where given)."""
    want = f"a list of {size} numbers" if size else "a list of numbers"
    a = _array(value, key, want)
    if a.ndim != 1 or (size is not None and a.size != size):
        raise fail(key, value, want)
    if not np.all(np.isfinite(a)):
        raise fail(key, value, "finite numbers (no nan or inf)")
    _in_magnitude(a, key, value)
    return a
