"""Catalogue validation: the shipped data is clean, and every class of error is caught."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import GEAR_HEADER, GP32A, MOTOR_HEADER, RE25, REPO, write_csv

from motorsel.catalog import SCHEMA, validate
from motorsel.cli import main
from motorsel.units import column_unit

DIMENSIONLESS = {
    "reduction",
    "reduction_nominal",
    "stages",
    "efficiency",
    "efficiency_back",
    "max_efficiency",
    "direction",
    "gear_ratio",
}


def test_shipped_catalogues_validate_clean():
    problems, cat = validate()
    assert problems == []
    assert len(cat.motors) > 900 and len(cat.gears) > 2400 and len(cat.actuators) >= 15
    assert sum(len(v) for v in cat.compatibility.values()) > 60000


def test_shipped_rows_have_sources_and_unique_ids(shipped):
    ids = [*shipped.motors, *shipped.gears, *shipped.actuators]
    assert len(ids) == len(set(ids))
    for part in [*shipped.motors.values(), *shipped.gears.values(), *shipped.actuators.values()]:
        assert part.source.strip(), part.id
        maker = part.id.split("-", 1)[0]
        assert re.fullmatch(r"[a-z0-9]+", maker), part.id


def test_shipped_sources_are_reproducible(shipped):
    """Every shipped row names where its values can be found again: a maker's datasheet or
    page, or a repository file at a commit (no 'repository unknown')."""
    parts = [*shipped.motors.values(), *shipped.gears.values(), *shipped.actuators.values()]
    for part in parts:
        s = part.source
        assert not re.search(r"unknown|not identified", s, re.I), (part.id, s)
        if "GitHub" in s:
            assert re.search(r"GitHub [\w.-]+/[\w.-]+ .+@ ?[0-9a-f]{40}", s), (part.id, s)
    a_max = shipped.motors["maxon-110064"].source
    assert "hannahvsawiuk/ll391" in a_max and "d287a3f7b0ab564e717d0cc3d13b6ca247d3bbc3" in a_max


def test_shipped_makers_present(shipped):
    makers = {p.manufacturer for p in shipped.motors.values()}
    assert {"maxon", "Faulhaber", "Allied Motion", "T-Motor"} <= makers
    # the papers' drives and the paper's 370:1 gearhead are there and compatible
    assert "maxon-110064" in shipped.motors and "maxon-118752" in shipped.motors
    assert "maxon-110324" in shipped.gears_for("maxon-110064")


def test_every_numeric_column_names_its_unit():
    for kind, cols in SCHEMA.items():
        for c in cols:
            if c.type == "text":
                continue
            assert column_unit(c.name) or c.name in DIMENSIONLESS, (kind, c.name)


def test_left_out_rows_are_written_down():
    """Rows the build leaves out carry their reason in the committed map files."""
    maps = (REPO / "catalogs" / "maps" / "maxon-motors.toml").read_text()
    assert '"maxon-350909" = "no-load speed 6000 rpm contradicts' in maps


# ----------------------------------------------------------------------------- broken files


def _problems(tmp_path: Path, files: dict[str, tuple[list[str], list[list[object]]]]) -> list[str]:
    for name, (header, rows) in files.items():
        write_csv(tmp_path / name, header, rows)
    problems, _ = validate([tmp_path])
    return [p.replace(str(tmp_path) + "/", "") for p in problems]


def _base(**changes):
    row = dict(zip(MOTOR_HEADER, RE25, strict=True))
    row.update(changes)
    return [row[h] for h in MOTOR_HEADER]


def _ok_others():
    return {
        "g-gears.csv": (GEAR_HEADER, [GP32A]),
        "c-compatibility.csv": (
            ["motor_id", "gear_id", "source"],
            [["maxon-118752", "maxon-166167", "s"]],
        ),
    }


def _rel(p: list[str]) -> list[str]:
    return [re.sub(r"^.*?(\w[\w-]*\.csv)", r"\1", x) for x in p]


def test_missing_column(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    header = [h for h in MOTOR_HEADER if h != "mass_g"]
    row = [v for h, v in zip(MOTOR_HEADER, RE25, strict=True) if h != "mass_g"]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (header, [row])}))
    assert p == [
        "m-motors.csv:1:mass_g: missing column, expected a column 'mass_g' "
        "(required in a motor file)"
    ]


def test_unknown_column(tmp_path):
    header = MOTOR_HEADER + ["weight_g"]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (header, [RE25 + [130]])}))
    assert p == [
        "m-motors.csv:1:weight_g: unknown column, expected one of the motor columns "
        "in docs/catalog.md"
    ]


def test_unknown_column_suggests_close_name(tmp_path):
    header = [("nominal_torque_Nm" if h == "nominal_torque_mNm" else h) for h in MOTOR_HEADER]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (header, [RE25])}))
    assert p[0] == (
        "m-motors.csv:1:nominal_torque_Nm: unknown column (did you mean "
        "'nominal_torque_mNm'?), expected one of the motor columns in docs/catalog.md"
    )


def test_not_a_number_negative_zero_all_listed(tmp_path):
    rows = [
        _base(stall_torque_mNm="abc"),
        _base(id="maxon-2", mass_g=-3),
        _base(id="maxon-3", nominal_voltage_V=0),
    ]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (MOTOR_HEADER, rows)}))
    assert p == [
        "m-motors.csv:2:stall_torque_mNm: 'abc' is not a number, expected a number in mNm",
        "m-motors.csv:3:mass_g: -3 must be > 0 in g",
        "m-motors.csv:4:nominal_voltage_V: 0 must be > 0 in V",
    ]


def test_efficiency_outside_unit_interval(tmp_path):
    bad = list(GP32A)
    bad[GEAR_HEADER.index("efficiency")] = 70
    p = _rel(_problems(tmp_path, {"g-gears.csv": (GEAR_HEADER, [bad])}))
    assert p == ["g-gears.csv:2:efficiency: 70 is outside (0, 1], expected a fraction (0.9 = 90 %)"]


def test_duplicate_ids_across_files(tmp_path):
    files = {"a-motors.csv": (MOTOR_HEADER, [RE25]), "b-motors.csv": (MOTOR_HEADER, [RE25])}
    p = _rel(_problems(tmp_path, files))
    assert len(p) == 1
    assert p[0].startswith("b-motors.csv:2:id: duplicate id 'maxon-118752', first at ")
    assert p[0].endswith("a-motors.csv:2")


def test_compatibility_naming_missing_parts(tmp_path):
    files = {
        "m-motors.csv": (MOTOR_HEADER, [RE25]),
        "g-gears.csv": (GEAR_HEADER, [GP32A]),
        "c-compatibility.csv": (
            ["motor_id", "gear_id", "source"],
            [
                ["maxon-118752", "maxon-999", "s"],
                ["maxon-118753", "maxon-166167", "s"],
                ["maxon-118752", "faulhaber-*", "s"],
            ],
        ),
    }
    p = _rel(_problems(tmp_path, files))
    assert p == [
        "c-compatibility.csv:2:gear_id: 'maxon-999' names no gearhead in the catalogue",
        "c-compatibility.csv:3:motor_id: 'maxon-118753' names no motor in the catalogue "
        "(did you mean 'maxon-118752'?)",
        "c-compatibility.csv:4:gear_id: 'faulhaber-*' matches no gearhead in the catalogue",
    ]


def test_self_contradicting_motor_rows(tmp_path):
    rows = [
        _base(no_load_speed_rpm=6000),  # slipped field: (U - R I0)/kt = 9772 rpm
        _base(id="maxon-2", stall_torque_mNm=24.3),  # unit slip: k_t U / R = 242 mNm
        _base(id="maxon-3", speed_torque_gradient_rpm_per_mNm=4.03),
        _base(id="maxon-4", speed_constant_rpm_per_V=204),
    ]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (MOTOR_HEADER, rows)}))
    assert p == [
        "m-motors.csv:2:no_load_speed_rpm: 6000 disagrees with (U - R*I0)/k_t = 9759.21 rpm by "
        "38.5 %, expected within 10 %",
        "m-motors.csv:3:stall_torque_mNm: 24.3 disagrees with k_t*U/R = 242.069 mNm by 90.0 %, "
        "expected within 5 %",
        "m-motors.csv:4:speed_torque_gradient_rpm_per_mNm: 4.03 disagrees with R/k_t^2 = 40.4602 "
        "rpm/mNm by 90.0 %, expected within 5 %",
        "m-motors.csv:5:speed_constant_rpm_per_V: 204 disagrees with 1/k_t = 408.09 rpm/V by "
        "50.0 %, expected within 5 %",
    ]


def test_motor_without_any_speed_torque_line(tmp_path):
    header = [
        h
        for h in MOTOR_HEADER
        if h
        not in ("stall_torque_mNm", "speed_torque_gradient_rpm_per_mNm", "terminal_resistance_ohm")
    ]
    row = [v for h, v in zip(MOTOR_HEADER, RE25, strict=True) if h in header]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (header, [row])}))
    assert p == [
        "m-motors.csv:2:stall_torque_mNm: empty, and no other way to the speed-torque "
        "line: expected stall_torque_mNm, speed_torque_gradient_rpm_per_mNm, or "
        "terminal_resistance_ohm with torque_constant_mNm_per_A"
    ]


def test_infinite_and_wrong_cell_count(tmp_path):
    rows = [_base(max_speed_rpm="inf"), _base(id="maxon-2")[:-1]]
    p = _rel(_problems(tmp_path, {"m-motors.csv": (MOTOR_HEADER, rows)}))
    assert p == [
        "m-motors.csv:2:max_speed_rpm: 'inf' is not a finite number, expected a number; leave the "
        "cell empty where the datasheet gives no value",
        "m-motors.csv:3:-: 16 cells, expected 17 like the header",
    ]


def test_file_of_unknown_kind(tmp_path):
    p = _rel(_problems(tmp_path, {"things.csv": (["a", "b"], [[1, 2]])}))
    assert p == [
        "things.csv:1:-: cannot tell what this file holds, expected a name ending in "
        "motors.csv, gears.csv, actuators.csv, compatibility.csv or the columns of one "
        "of them"
    ]


def test_cli_validate_exit_codes(tmp_path, capsys, small_catalog):
    assert main(["catalog", "validate", "--no-shipped", str(small_catalog)]) == 0
    assert capsys.readouterr().out.startswith("ok: 4 files: 1 motors, 1 gearheads, 1 actuators")
    write_csv(
        small_catalog / "bad-gears.csv",
        GEAR_HEADER,
        [["x-1", "x", "1", 0.5, 0.9, "", "", "", "", 10, "s"]],
    )
    assert main(["catalog", "validate", "--no-shipped", str(small_catalog)]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == ""  # problems go to stderr
    assert lines[0].endswith(
        "bad-gears.csv:2:reduction: 0.5 must be >= 1, expected a reduction n_in/n_out"
    )
    assert "Traceback" not in err and lines[1].startswith("1 problem;")


def test_cli_validate_missing_path(capsys):
    assert main(["catalog", "validate", "/nonexistent/x-motors.csv"]) == 2
    assert "/nonexistent/x-motors.csv:-:-: no such file or directory" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["motor", "gear", "actuator", "compatibility"])
def test_required_columns_documented(kind):
    doc = (REPO / "docs" / "catalog.md").read_text()
    for c in SCHEMA[kind]:
        assert f"`{c.name}`" in doc, (kind, c.name)


def test_catalogue_cache_is_keyed_by_content_and_never_trusts_a_bad_entry(
    small_catalog, tmp_path, monkeypatch
):
    from motorsel.catalog import load_catalog

    cache = tmp_path / "cache"
    monkeypatch.setenv("MOTORSEL_CACHE_DIR", str(cache))

    def snapshot(cat):
        return (
            {k: dict(v.values) for k, v in cat.motors.items()},
            {k: dict(v.values) for k, v in cat.gears.items()},
            {k: sorted(v) for k, v in cat.compatibility.items()},
        )

    cold = load_catalog([small_catalog])
    entries = list(cache.glob("catalog-*.pickle"))
    assert len(entries) == 1
    warm = load_catalog([small_catalog])
    assert snapshot(warm) == snapshot(cold)
    # a corrupt entry is rebuilt, not trusted
    entries[0].write_bytes(b"not a pickle")
    assert snapshot(load_catalog([small_catalog])) == snapshot(cold)
    # a changed file gives another key: the change is seen, the old entry stays apart
    motors = next(small_catalog.glob("*motors.csv"))
    text = motors.read_text()
    assert ",130,maxon datasheet 118752" in text
    motors.write_text(text.replace(",130,maxon datasheet 118752", ",131,maxon datasheet 118752"))
    changed = load_catalog([small_catalog])
    assert changed.motors["maxon-118752"].values["mass_g"] == 131
    assert len(list(cache.glob("catalog-*.pickle"))) == 2
    # another directory of files, another entry
    other = tmp_path / "other"
    other.mkdir()
    for f in small_catalog.glob("*.csv"):
        (other / f.name).write_bytes(f.read_bytes())
    load_catalog([other])
    assert len(list(cache.glob("catalog-*.pickle"))) >= 3


def test_catalogue_cache_off_or_unwritable(small_catalog, tmp_path, monkeypatch):
    from motorsel.catalog import load_catalog

    monkeypatch.setenv("MOTORSEL_CACHE_DIR", "off")
    assert load_catalog([small_catalog]).motors
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("MOTORSEL_CACHE_DIR", str(blocker / "cache"))  # cannot be created
    assert load_catalog([small_catalog]).motors


def test_validate_reads_the_cached_summary(small_catalog, tmp_path, monkeypatch, capsys):
    """`catalog validate` with a warm cache prints what a cold run prints, from the entry's
    summary (the parts are not unpickled: the inner body is left alone), and a corrupt entry
    is rebuilt."""
    import pickle

    from motorsel.catalog.files import validate_summary
    from motorsel.cli import main

    cache = tmp_path / "cache"
    monkeypatch.setenv("MOTORSEL_CACHE_DIR", str(cache))
    assert main(["catalog", "validate", "--no-shipped", str(small_catalog)]) == 0
    cold = capsys.readouterr().out
    entry = next(cache.glob("catalog-*.pickle"))
    key, summary, body = pickle.loads(entry.read_bytes())
    assert isinstance(body, bytes) and summary["motors"] > 0
    calls = []
    real = pickle.loads
    monkeypatch.setattr(pickle, "loads", lambda b, *a, **k: calls.append(len(b)) or real(b))
    assert main(["catalog", "validate", "--no-shipped", str(small_catalog)]) == 0
    assert capsys.readouterr().out == cold
    assert calls == [entry.stat().st_size]  # the outer record only
    monkeypatch.setattr(pickle, "loads", real)
    entry.write_bytes(b"broken")
    assert validate_summary([small_catalog], shipped=False) == summary
