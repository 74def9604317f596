"""Spreadsheet import: vendor headers and units, map files, errors, atomic output, round trip."""

from __future__ import annotations

import math
from pathlib import Path

import openpyxl
import pytest
from conftest import write_csv

from motorsel import drive_from_id, load_catalog
from motorsel.cli import main
from motorsel.importer import convert

RPM = 2 * math.pi / 60

VENDOR_MOTOR_HEADERS = [
    "Part number",
    "Manufacturer",
    "Nominal voltage [V]",
    "No load speed [rpm]",
    "No load current [mA]",
    "Nominal torque (max. continuous torque) [mNm]",
    "Nominal current (max. continuous current) [A]",
    "Stall torque [Nm]",
    "Terminal resistance [Ω]",
    "Torque constant [mNm/A]",
    "Speed constant [rpm/V]",
    "Speed/torque gradient [rpm/mNm]",
    "Rotor inertia [gcm²]",
    "Max. permissible speed [rpm]",
    "Max. efficiency [%]",
    "Weight [g]",
    "Colour",
]
# RE 25 118752 as maxon's datasheet prints it; stall torque in N*m to exercise the conversion
RE25_ROW = [
    "118752",
    "maxon",
    24,
    9560,
    36.9,
    26.3,
    1.16,
    0.243,
    2.32,
    23.4,
    408,
    40.3,
    10.8,
    14000,
    85,
    130,
    "grey",
]


def _xlsx(path: Path, sheets: dict[str, tuple[list[str], list[list[object]]]]) -> Path:
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for name, (header, rows) in sheets.items():
        ws = wb.create_sheet(name)
        ws.append(header)
        for r in rows:
            ws.append(r)
    wb.save(path)
    return path


@pytest.fixture()
def vendor_book(tmp_path: Path) -> Path:
    return _xlsx(
        tmp_path / "vendor.xlsx",
        {
            "Motors": (VENDOR_MOTOR_HEADERS, [RE25_ROW]),
            "Gearheads": (
                [
                    "Order number",
                    "Manufacturer",
                    "Reduction absolute",
                    "Max. continuous torque [Nm]",
                    "Max. intermittent torque at gear output [Nm]",
                    "Max. efficiency [%]",
                    "Max. continuous input speed [rpm]",
                    "Weight [oz]",
                ],
                [["166167", "maxon", 85.57714, 4.5, 6.5, 70, 6000, 6.70206]],
            ),
            "Fits": (
                ["Motor", "Gearhead", "Source"],
                [["maxon-118752", "maxon-166167", "combination"]],
            ),
        },
    )


def test_vendor_spreadsheet_round_trip(vendor_book, tmp_path, capsys):
    """import (three sheets) -> validate -> envelope, with units converted on the way."""
    out = tmp_path / "cat"
    assert (
        main(
            [
                "catalog",
                "import",
                str(vendor_book),
                "--kind",
                "motor",
                "--sheet",
                "Motors",
                "-o",
                str(out / "v-motors.csv"),
            ]
        )
        == 0
    )
    err = capsys.readouterr().err
    assert "wrote" in err and "columns not imported: Colour" in err
    assert (
        main(
            [
                "catalog",
                "import",
                str(vendor_book),
                "--kind",
                "gear",
                "--sheet",
                "Gearheads",
                "-o",
                str(out / "v-gears.csv"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "catalog",
                "import",
                str(vendor_book),
                "--kind",
                "compatibility",
                "--sheet",
                "Fits",
                "-o",
                str(out / "v-compatibility.csv"),
            ]
        )
        == 0
    )
    assert main(["catalog", "validate", "--no-shipped", str(out)]) == 0
    cat = load_catalog([out])
    m = cat.motor("maxon-118752")
    assert m.values["stall_torque_mNm"] == pytest.approx(243)  # 0.243 N*m
    assert m.values["max_efficiency"] == pytest.approx(0.85)  # 85 %
    assert m.values["rotor_inertia_gcm2"] == pytest.approx(10.8)
    assert m.source.startswith("imported from vendor.xlsx sheet Motors row 2")
    g = cat.gear("maxon-166167")
    assert g.values["mass_g"] == pytest.approx(190.0, rel=1e-5)  # 6.70206 oz
    assert g.efficiency == pytest.approx(0.70)
    env = drive_from_id(cat, "maxon-118752+maxon-166167").envelope("continuous")
    assert env.max_torque == pytest.approx(85.57714 * 0.70 * 26.3e-3, rel=1e-6)
    assert env.max_speed == pytest.approx(6000 / 85.57714 * RPM, rel=1e-6)


def test_si_csv_and_oz_in(tmp_path):
    """MGDB-style SI headers and imperial units are recognised without a map."""
    src = write_csv(
        tmp_path / "si.csv",
        [
            "manufacturer",
            "part number",
            "V",
            "k_t",
            "R",
            "omega_nl",
            "I_nl",
            "mass",
            "Nominal torque [oz-in]",
        ],
        [["maxon", "118752", 24, 0.0234, 2.32, 9560 * RPM, 0.0369, 0.130, 3.72440]],
    )
    r = convert(src, "motor")
    row = r.rows[0]
    assert row["id"] == "maxon-118752"
    assert row["no_load_speed_rpm"] == pytest.approx(9560)
    assert row["torque_constant_mNm_per_A"] == pytest.approx(23.4)
    assert row["no_load_current_mA"] == pytest.approx(36.9)
    assert row["mass_g"] == pytest.approx(130)
    assert row["nominal_torque_mNm"] == pytest.approx(26.3, rel=1e-5)


def test_semicolon_csv_with_decimal_commas(tmp_path):
    p = tmp_path / "eu.csv"
    p.write_text(
        "Part number;Manufacturer;Nominal voltage [V];No load speed [min-1];"
        "Stall torque [mNm];Weight [kg]\n110064;maxon;9;11500;4,84;0,021\n"
    )
    row = convert(p, "motor").rows[0]
    assert row["stall_torque_mNm"] == pytest.approx(4.84)
    assert row["mass_g"] == pytest.approx(21)


def test_map_file_overrides_guess_and_records_exclusions(tmp_path):
    src = write_csv(
        tmp_path / "odd.csv",
        ["Ref", "Volts", "Leerlauf", "Masse", "Stall"],
        [["A1", 12, 5000, 50, 30], ["A2", 12, 6000, 55, 35], ["A3", 12, 7000, 1, 1]],
    )
    mp = tmp_path / "odd.toml"
    mp.write_text("""
kind = "motor"
id = "acme-{Ref}"
[constants]
manufacturer = "ACME"
source = "ACME catalogue 2024, p. 3, {Ref}"
[columns]
"Ref" = "part_number"
"Volts" = "nominal_voltage_V"
"Leerlauf" = { column = "no_load_speed_rpm", unit = "rpm" }
"Masse" = { column = "mass_g", unit = "g" }
"Stall" = { column = "stall_torque_mNm", unit = "mNm" }
[exclude]
"acme-A3" = "mass typed as 1 g in the source"
[[fix]]
match = { Ref = "A2" }
set = { Masse = "56" }
reason = "errata sheet 2024-05"
""")
    r = convert(src, "motor", map_file=mp)
    assert [row["id"] for row in r.rows] == ["acme-A1", "acme-A2"]
    assert r.rows[1]["mass_g"] == 56
    assert r.rows[1]["notes"] == "corrected on import (Masse = 56): errata sheet 2024-05"
    assert r.rows[0]["source"] == "ACME catalogue 2024, p. 3, A1"
    assert r.excluded == [(4, "acme-A3", "mass typed as 1 g in the source")]


def test_invalid_rows_write_nothing_and_are_all_listed(tmp_path, capsys):
    bad = list(RE25_ROW)
    bad[VENDOR_MOTOR_HEADERS.index("Weight [g]")] = -5
    bad2 = list(RE25_ROW)
    bad2[0] = "118753"
    bad2[VENDOR_MOTOR_HEADERS.index("No load speed [rpm]")] = "fast"
    book = _xlsx(tmp_path / "bad.xlsx", {"S": (VENDOR_MOTOR_HEADERS, [RE25_ROW, bad, bad2])})
    out = tmp_path / "out-motors.csv"
    assert main(["catalog", "import", str(book), "--kind", "motor", "-o", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "bad.xlsx:3:Weight [g]: -5 must be > 0 in g",
        "bad.xlsx:3:id: duplicate id 'maxon-118752', first at row 2",
        "bad.xlsx:4:No load speed [rpm]: 'fast' is not a number, expected a number in rpm",
    ]
    assert not out.exists()
    assert list(tmp_path.glob(".out-motors*")) == []


def test_no_overwrite_without_force(vendor_book, tmp_path, capsys):
    out = tmp_path / "m-motors.csv"
    out.write_text("precious\n")
    args = ["catalog", "import", str(vendor_book), "--kind", "motor", "-o", str(out)]
    assert main(args) == 2
    assert "exists; pass --force to overwrite it" in capsys.readouterr().err
    assert out.read_text() == "precious\n"
    assert main([*args, "--force"]) == 0
    assert out.read_text().startswith("id,manufacturer,")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--sheet", "Nope"], "no sheet 'Nope', expected one of Motors, Gearheads, Fits"),
        (["--map", "/nonexistent.toml"], "/nonexistent.toml: no such map file"),
    ],
)
def test_import_errors_are_one_line(vendor_book, tmp_path, capsys, args, message):
    assert (
        main(
            [
                "catalog",
                "import",
                str(vendor_book),
                "--kind",
                "motor",
                *args,
                "-o",
                str(tmp_path / "x-motors.csv"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_unknown_unit_and_file_type(tmp_path, capsys):
    src = write_csv(
        tmp_path / "u.csv",
        [
            "Part number",
            "Manufacturer",
            "Nominal voltage [V]",
            "No load speed [furlong/fortnight]",
            "Weight [g]",
        ],
        [["1", "x", 12, 100, 10]],
    )
    assert (
        main(
            ["catalog", "import", str(src), "--kind", "motor", "-o", str(tmp_path / "o-motors.csv")]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err == (
        "u.csv:1:No load speed [furlong/fortnight]: unit 'furlong/fortnight' is not a "
        "speed unit, expected one of rpm, min-1, 1/min, rad/s, rps, deg/s\n"
    )
    (tmp_path / "x.pdf").write_text("%PDF")
    assert (
        main(
            [
                "catalog",
                "import",
                str(tmp_path / "x.pdf"),
                "--kind",
                "motor",
                "-o",
                str(tmp_path / "o.csv"),
            ]
        )
        == 2
    )
    assert "unsupported file type '.pdf', expected .xlsx or .csv" in capsys.readouterr().err


def test_shipped_maps_rebuild_the_shipped_catalogue(tmp_path):
    """The committed map files reproduce the committed catalogue files exactly."""
    import os

    from conftest import REPO

    data = Path(os.environ.get("CATALOG_DATA", "/nonexistent"))
    if not data.is_dir():
        pytest.skip("CATALOG_DATA (the catalogues' source data) not set")
    from motorsel.importer import to_csv

    # every `imp SOURCE KIND NAME` line of catalogs/build.sh, and the in-repo sources it imports
    lines = (REPO / "catalogs" / "build.sh").read_text().splitlines()
    imports = [ln.split()[1:4] for ln in lines if ln.startswith("imp ")]
    assert len(imports) >= 14 and ["leads/strainwave_transcription_A.csv", "gear"] in [
        x[:2] for x in imports
    ]
    for source, kind, name in imports:
        r = convert(data / source, kind, map_file=REPO / "catalogs" / "maps" / f"{name}.toml")
        assert to_csv(r) == (REPO / "catalogs" / f"{name}.csv").read_text(), name
    for name in ("curated", "harmonicdrive"):
        r = convert(REPO / "catalogs" / "sources" / f"compatibility-{name}.csv", "compatibility")
        assert to_csv(r) == (REPO / "catalogs" / f"{name}-compatibility.csv").read_text()


def test_vendor_headers_and_type_names_without_a_map(tmp_path, capsys):
    """'Order No.' and 'Producer' headers are the part number and maker; 'BLDC' and
    'Brushless' read as bldc, 'DC' as brushed_dc; a type name of the vendor's own is refused
    with the --map line that maps it."""
    head = ["Producer", "Order No.", "Type", "Nominal voltage [V]", "No load speed [rpm]",
            "Stall torque [mNm]", "Weight [g]"]  # fmt: skip
    rows = [["maxon", "110064", "DC", 9, 11500, 4.84, 21],
            ["maxon", "999001", "BLDC", 24, 8000, 50, 80],
            ["maxon", "999002", "Brushless", 24, 8000, 50, 80]]  # fmt: skip
    r = convert(write_csv(tmp_path / "v.csv", head, rows), "motor")
    assert [x["id"] for x in r.rows] == ["maxon-110064", "maxon-999001", "maxon-999002"]
    assert [x["type"] for x in r.rows] == ["brushed_dc", "bldc", "bldc"]
    bad = write_csv(tmp_path / "b.csv", head, [["maxon", "999003", "Stepper", 24, 8000, 50, 80]])
    out = tmp_path / "out.csv"
    assert main(["catalog", "import", str(bad), "--kind", "motor", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and ":2:Type: 'Stepper', expected one of brushed_dc, bldc" in err
    assert 'map it in a --map file, e.g. [values.type] "Stepper" = "brushed_dc"' in err
    assert not out.exists()


def test_a_bearing_rating_header_is_read_as_the_tilting_moment():
    """A maker's 'Permissible dynamic tilting moment M [Nm]' (Harmonic Drive's units) and
    Nabtesco's 'Allowable moment [kNm]' are the output bearing's rating (1.2 kNm: 1200 N*m)."""
    from motorsel.importer.convert import guess_columns
    from motorsel.importer.maps import ImportMap

    cols, left = guess_columns(
        "gear", ["Permissible dynamic tilting moment [Nm]", "Allowable moment [kNm]"], ImportMap()
    )
    assert not left
    assert [(c.column, c.unit) for c in cols] == [
        ("max_tilting_moment_Nm", "Nm"),
        ("max_tilting_moment_Nm", "kNm"),
    ]
    from motorsel.catalog.schema import columns
    from motorsel.importer.convert import _convert

    col = columns("gear")["max_tilting_moment_Nm"]
    assert _convert(col, cols[0], "187")[0] == pytest.approx(187.0)
    assert _convert(col, cols[1], "1.2")[0] == pytest.approx(1200.0)
