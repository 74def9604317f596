"""Part identity from part numbers (docs/catalog.md "Part identity"), on examples and on the
shipped catalogue, and the series / diameter filters of the search that use it."""

from __future__ import annotations

import json

import pytest
from conftest import write_csv

from motorsel import load_catalog
from motorsel.catalog.identity import contradictions, identify, series_matches
from motorsel.cli import main
from motorsel.search.candidates import build_candidates
from motorsel.task import JointFilter


@pytest.mark.parametrize(
    ("maker", "kind", "number", "series", "diameter", "length"),
    [
        ("maxon", "motor", "DCX22L01GBKL450", "DCX 22 L", 22, None),
        ("maxon", "motor", "DCX06M01EBSL570", "DCX 6 M", 6, None),
        ("maxon", "motor", "ECXZ19M1KN46N1IL1D546A", "ECX 19 M", 19, None),
        ("maxon", "motor", "DC-MAX16S01EBSL577", "DC-max 16 S", 16, None),
        ("maxon", "gear", "GPX22CAKLSL0103CPLW", "GPX 22 C", 22, None),
        ("maxon", "gear", "GPX19HPKLSL0243CPLW", "GPX 19 HP", 19, None),
        ("maxon", "gear", "GPX06AAKLSL15D0CPLW", "GPX 6 A", 6, None),
        ("maxon", "gear", "GPX10A1ST0004", "GPX 10", 10, None),
        ("Faulhaber", "motor", "2232S012BX4", "2232 BX4", 22, 32),
        ("Faulhaber", "motor", "3272G036CR", "3272 CR", 32, 72),
        ("Faulhaber", "motor", "0615N1.5S", "0615 S", 6, 15),
        ("Faulhaber", "gear", "38A_R240:1", "38A", 38, None),
        ("Faulhaber", "gear", "22_2_R17.2:1", "22/2", 22, None),
        ("Faulhaber", "gear", "30_1S_R14:1", "30/1 S", 30, None),
        ("Allied Motion", "motor", "MF0060008_150V", "MF0060008", None, None),
    ],
)
def test_rules_on_examples(maker, kind, number, series, diameter, length):
    ident = identify(maker, kind, number)
    assert ident is not None
    assert (ident.series, ident.diameter_mm, ident.length_mm) == (series, diameter, length)


@pytest.mark.parametrize(
    ("maker", "kind", "number"),
    [("maxon", "motor", "118752"), ("maxon", "gear", "166167"), ("Allied Motion", "motor", "X")],
)
def test_numbers_that_say_nothing_stay_unknown(maker, kind, number):
    assert identify(maker, kind, number) is None


def test_encoded_values_are_checked_against_the_row():
    mf = identify("Allied Motion", "motor", "MF0060008_150V")
    assert contradictions(mf, {"nominal_voltage_V": 150.0}) == []
    assert contradictions(mf, {"nominal_voltage_V": 48.0})
    ident = identify("Faulhaber", "motor", "2232S012BX4")
    assert contradictions(ident, {"nominal_voltage_V": 12.0}) == []
    assert contradictions(ident, {"nominal_voltage_V": 24.0})
    gpx = identify("maxon", "gear", "GPX12AAKLSL16D0CPLW")
    assert contradictions(gpx, {"reduction": 15.5817}) == []  # maxon's "16:1"
    assert contradictions(gpx, {"reduction": 19.2})


@pytest.fixture(scope="module")
def cat():
    return load_catalog()


def test_shipped_parts_say_what_they_are(cat):
    m = cat.motors["maxon-DCX22L01GBKL450"]
    assert m.values["series"] == "DCX 22 L" and m.values["diameter_mm"] == 22
    assert "rule maxon-DCX" in m.values["notes"]
    assert m.label == "maxon DCX 22 L DCX22L01GBKL450"
    g = cat.gears["maxon-GPX22CAKLSL0103CPLW"]
    assert g.values["series"] == "GPX 22 C" and g.values["reduction_nominal"] == 103
    f = cat.motors["faulhaber-2232S012BX4"]
    assert (f.values["series"], f.values["diameter_mm"], f.values["length_mm"]) == (
        "2232 BX4",
        22,
        32,
    )
    mf = [p for p in cat.motors.values() if p.values["part_number"].startswith("MF0060008_")]
    assert {p.values["series"] for p in mf} == {"MF0060008"} and len(mf) == 3  # its 3 windings
    assert "frameless" in mf[0].values["description"]
    known = [p for p in cat.motors.values() if p.values.get("series")]
    assert len(known) >= 890  # of 1,035: not maxon order numbers, Allied Motion HT, T-Motor


def test_series_names_match_word_by_word():
    assert series_matches("dcx 16 l", ("DCX",))
    assert series_matches("gpx 22 c", ("GPX 22",))
    assert not series_matches("gpx 22 c", ("GPX 2",))
    assert not series_matches("dcx 16 l", ("DC",))
    assert not series_matches(None, ("DCX",))


def test_series_diameter_and_maker_filters_on_the_shipped_catalogue(cat):
    f = JointFilter(series=("DCX",), max_diameter_mm=22.0, makers=("maxon",), unknown="drop")
    cs, rejected = build_candidates(cat, f, "mass", {})
    assert len(cs) > 1000
    assert "maxon-DCX22L01GBKL450+maxon-GPX22CAKLSL03D9CPLW" in cs.ids
    for k in range(0, len(cs), 97):
        parts = cs[k].drive.parts
        assert parts[0].values["series"].startswith("DCX ")
        assert max(p.values["diameter_mm"] for p in parts) <= 22
    assert rejected["diameter above max_diameter_mm"] > 0
    assert rejected['series not given in the catalogue (unknown = "drop")'] > 0
    kept, _ = build_candidates(cat, JointFilter(series=("DCX",), max_diameter_mm=22.0), "mass", {})
    assert len(kept) > len(cs) and kept.kept_unknown["diameter"] > 0


def test_search_warns_about_kept_unknowns(tmp_path, capsys):
    task = tmp_path / "t.toml"
    task.write_text(
        """
[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.051, 0.051]
[task]
payload_kg = 0.2
configurations = [[0.5, -1.0], [1.0, -2.0]]
[targets]
velocity_isotropic = 0.1
[search]
series = ["GPX 22"]
top = 1
"""
    )
    assert main(["search", str(task), "--json", "--quiet"]) == 0
    out = capsys.readouterr()
    data = json.loads(out.out)
    assert "candidates kept whose series the catalogue does not give" in out.err
    assert data["stats"]["kept_unknown"]["j1"]["series"] > 0


def test_import_fills_identity_and_refuses_a_contradiction(tmp_path, capsys):
    header = [
        "manufacturer",
        "part_number",
        "nominal_voltage_V",
        "no_load_speed_rpm",
        "stall_torque_mNm",
        "nominal_torque_mNm",
        "mass_g",
        "source",
    ]
    row = ["Faulhaber", "2232S012BX4", 12, 6000, 100, 10, 65, "test row"]
    src = write_csv(tmp_path / "motors.csv", header, [row])
    out = tmp_path / "out-motors.csv"
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(out)]) == 0
    text = out.read_text()
    assert "2232 BX4" in text and "rule faulhaber-motor" in text
    bad = write_csv(tmp_path / "bad-motors.csv", header, [row[:2] + [24] + row[3:]])
    assert (
        main(["catalog", "import", str(bad), "--kind", "motor", "-o", str(tmp_path / "b.csv")]) == 2
    )
    err = capsys.readouterr().err
    assert "bad-motors.csv:2:part_number" in err and "nominal_voltage_V = 12" in err
    assert not (tmp_path / "b.csv").exists()
