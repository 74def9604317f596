"""What a part is, read from its part number where the maker's numbering says it: series,
outer diameter, length, and values the number encodes that the row must agree with (a
Faulhaber motor's voltage, a gearhead's nominal ratio). Each rule is written out, with
examples, in docs/catalog.md ("Part identity"); a part number no rule reads stays unknown.

The importer fills the empty `series`, `description`, `diameter_mm` and `length_mm` of a row
from here and says so in its `notes`; where an encoded value contradicts the row, nothing is
filled and the import reports it."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Identity:
    rule: str
    series: str
    diameter_mm: float | None = None
    length_mm: float | None = None
    encoded: dict = field(default_factory=dict)  # column -> value the part number encodes
    words: str | None = None  # what the part is, where the number says more than its type


def _num(code: str) -> float:
    """maxon's ratio code: digits, with D for the decimal point ("83D0" = 83.0)."""
    return float(code.replace("D", "."))


def _dcx(m: re.Match) -> Identity:
    d = int(m["d"])
    return Identity("maxon-DCX", f"DCX {d} {m['len']}", d)


def _ecx(m: re.Match) -> Identity:
    d = int(m["d"])
    return Identity("maxon-ECX", f"ECX {d} {m['len']}", d)


def _dcmax(m: re.Match) -> Identity:
    d = int(m["d"])
    return Identity("maxon-DC-max", f"DC-max {d} {m['len']}", d)


_GPX_VARIANT = {"AA": "A", "CA": "C", "HP": "HP", "LN": "LN", "LZ": "LZ", "UP": "UP", "HS": "HS"}


def _gpx(m: re.Match) -> Identity:
    d = int(m["d"])
    variant = _GPX_VARIANT.get(m["v"])
    series = f"GPX {d} {variant}" if variant else f"GPX {d}"
    enc = {"reduction_nominal": _num(m["i"])} if m["i"] else {}
    return Identity("maxon-GPX", series, d, None, enc)


def _faulhaber_motor(m: re.Match) -> Identity:
    d, ln = int(m["d"]), int(m["l"])
    return Identity(
        "faulhaber-motor",
        f"{m['d']}{m['l']} {m['tech']}",
        d,
        ln,
        {"nominal_voltage_V": float(m["u"])},
    )


def _faulhaber_gear(m: re.Match) -> Identity:
    d = int(m["d"])
    name = m["d"] + m["s"].replace("_", "/")  # "22_2" -> "22/2"; "38A" stays
    name = re.sub(r"(\d)([A-Z]+)$", r"\1 \2", name) if "/" in name else name  # "30/1S" -> "30/1 S"
    return Identity("faulhaber-gear", name, d, None, {"reduction_nominal": float(m["i"])})


def _allied_mf(m: re.Match) -> Identity:
    """MGDB's Allied Motion MF rows: the part number (frame and stack) and the winding's voltage
    after an underscore; the windings of one frame and stack are one series (their rows give
    masses within 10 % of each other)."""
    return Identity(
        "alliedmotion-MF",
        m["s"],
        encoded={"nominal_voltage_V": float(m["u"])},
        words="frameless brushless DC motor kit (rotor and stator)",
    )


# (maker as in the `manufacturer` column, kind, pattern over the part number, reader)
RULES: list[tuple[str, str, re.Pattern, Callable[[re.Match], Identity]]] = [
    ("maxon", "motor", re.compile(r"^DCX(?P<d>\d{2})(?P<len>[SML])\d"), _dcx),
    ("maxon", "motor", re.compile(r"^ECX[A-Z]?(?P<d>\d{2})(?P<len>[SML])\d"), _ecx),
    ("maxon", "motor", re.compile(r"^DC-MAX(?P<d>\d{2})(?P<len>[SL])\d"), _dcmax),
    (
        "maxon",
        "gear",
        re.compile(r"^GPX(?P<d>\d{2})(?P<v>[A-Z0-9]{2})\w*?(?:SL(?P<i>\d{2}D\d|\d{4})CP|$)"),
        _gpx,
    ),
    (
        "Faulhaber",
        "motor",
        re.compile(r"^(?P<d>\d{2})(?P<l>\d{2})[A-Z](?P<u>\d{3}|\d\.\d)(?P<tech>[A-Z][A-Z0-9]*)$"),
        _faulhaber_motor,
    ),
    (
        "Faulhaber",
        "gear",
        re.compile(r"^(?P<d>\d{2})(?P<s>[A-Z_0-9]*?)_R(?P<i>\d+(?:\.\d+)?):1$"),
        _faulhaber_gear,
    ),
    ("Allied Motion", "motor", re.compile(r"^(?P<s>MF\d{7})_(?P<u>\d+)V$"), _allied_mf),
]


def identify(manufacturer: str, kind: str, part_number: str) -> Identity | None:
    """The identity a rule reads from the part number, or None where no rule applies."""
    for maker, k, pattern, read in RULES:
        if maker.lower() == str(manufacturer).lower() and k == kind:
            m = pattern.match(str(part_number))
            if m:
                return read(m)
    return None


ENCODED_TOLERANCE = {"nominal_voltage_V": 0.0, "reduction_nominal": 0.05}  # relative


def contradictions(ident: Identity, values: dict) -> list[str]:
    """Where the values a part number encodes disagree with the row (the ratio code is the
    catalogue's nominal label, within 5 % of the exact reduction: maxon labels 15.58:1 "16:1")."""
    out = []
    for col, enc in ident.encoded.items():
        given = values.get(col)
        if given is None and col == "reduction_nominal":
            given = values.get("reduction")
        if given is None:
            continue
        tol = ENCODED_TOLERANCE.get(col, 0.0)
        if abs(float(given) - enc) > tol * abs(enc) + 1e-9:
            out.append(f"the part number says {col} = {enc:g}, the row {float(given):g}")
    return out


def series_matches(value: str | None, patterns: tuple[str, ...]) -> bool:
    """A part's series is allowed by a `series` filter or a `series:NAME` compatibility rule:
    equal to one of the names or starting with it and a space, ignoring case ("DCX" allows
    "DCX 16 L", "GPX 22" allows "GPX 22 C")."""
    if value is None:
        return False
    v = value.lower()
    return any(v == p or v.startswith(p + " ") for p in (q.strip().lower() for q in patterns))


_KIND_WORDS = {
    ("motor", "brushed_dc"): "brushed DC motor",
    ("motor", "bldc"): "brushless DC motor",
    ("gear", "planetary"): "planetary gearhead",
    ("gear", "spur"): "spur gearhead",
    ("gear", "koaxdrive"): "KoaXdrive gearhead",
}


def describe(manufacturer: str, kind: str, ident: Identity, part_type: str | None) -> str:
    """A readable description: "maxon DCX 16 L brushed DC motor, 16 mm diameter"."""
    words = ident.words or _KIND_WORDS.get(
        (kind, str(part_type)), "motor" if kind == "motor" else "gearhead"
    )
    text = f"{manufacturer} {ident.series} {words}"
    if ident.diameter_mm:
        text += f", {ident.diameter_mm:g} mm diameter"
    if ident.length_mm:
        text += f", {ident.length_mm:g} mm long"
    return text


# Frameless motor kits (a rotor and a stator for the designer's own housing and bearings): their
# catalogue mass has no housing, bearings, encoder or brake. A rule of ours, by maker and part
# number: Allied Motion's MF series (MegaFlux frameless), the only frameless rows shipped.
FRAMELESS = (("Allied Motion", "MF"),)


def is_frameless(part: dict) -> bool:
    """A part summary (`Part.summary`) of a frameless motor kit (`FRAMELESS`)."""
    number = str(part.get("part_number") or "")
    return part.get("kind") == "motor" and any(
        part.get("manufacturer") == maker and number.startswith(prefix)
        for maker, prefix in FRAMELESS
    )
