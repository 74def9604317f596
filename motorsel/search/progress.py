"""Progress on stderr while a search runs."""

from __future__ import annotations

import sys


def progress_bar(what: str, done: int, total: int, width: int = 30) -> None:
    """A progress bar on stderr (only called when stderr is a terminal)."""
    frac = done / total if total else 1.0
    fill = int(round(width * frac))
    print(
        f"\r{what:32s} [{'#' * fill}{'.' * (width - fill)}] {100 * frac:3.0f} %",
        end="",
        file=sys.stderr,
        flush=True,
    )
