"""Reading values from a task file: keys checked, types, shapes and ranges validated, errors
that name the key and say what was expected."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TaskError


def read_toml(path: str | Path) -> dict:
    p = Path(path)
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TaskError(f"{p}: no such task file") from None
    except tomllib.TOMLDecodeError as e:
        raise TaskError(f"{p}: not valid TOML ({e})") from None


def check_keys(table: dict, allowed: set[str], where: str) -> None:
    for k in table:
        if k not in allowed:
            raise TaskError(
                f"{where}.{k}: unknown key, expected one of {', '.join(sorted(allowed))}"
            )


def matrix(value: Any, key: str, *, cols: int | None = None, rows: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskError(f"{key}: expected a list of lists of numbers") from None
    if a.ndim == 1 and cols is not None and a.size == cols:
        a = a[None, :]
    if a.ndim != 2:
        raise TaskError(f"{key}: expected a list of lists of numbers (a matrix)")
    if cols is not None and a.shape[1] != cols:
        raise TaskError(f"{key}: rows have {a.shape[1]} values, expected {cols}")
    if rows is not None and a.shape[0] != rows:
        raise TaskError(f"{key}: {a.shape[0]} rows, expected {rows}")
    if not np.all(np.isfinite(a)):
        raise TaskError(f"{key}: every entry must be a finite number")
    return a


def vector(value: Any, key: str, size: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskError(f"{key}: expected a list of numbers") from None
    if a.ndim != 1 or (size is not None and a.size != size):
        want = f"{size} numbers" if size else "a list of numbers"
        raise TaskError(f"{key}: {value!r} has the wrong shape, expected {want}")
    if not np.all(np.isfinite(a)):
        raise TaskError(f"{key}: every entry must be a finite number")
    return a


def number(value: Any, key: str, *, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TaskError(f"{key}: {value!r} is not a number")
    if minimum is not None and value < minimum:
        raise TaskError(f"{key}: {value} must be >= {minimum}")
    return float(value)
