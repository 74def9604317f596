"""Progress of a running search, reported through a callback so that the library never prints:
`progress(what, fraction)` with `fraction` in [0, 1], or None where the share done is not known.
The CLI draws it (a bar on stderr when stderr is a terminal)."""

from __future__ import annotations

from collections.abc import Callable

Progress = Callable[[str, "float | None"], None]


def quiet(what: str, fraction: float | None) -> None:
    """The default: report nothing."""
