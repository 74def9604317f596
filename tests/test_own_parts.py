"""The own-parts walk-through of examples/own-parts/README.md, run command by command from a
fresh copy of the example directory (no other files beside it)."""

from __future__ import annotations

import json
import shlex
import shutil

from conftest import REPO

from motorsel.cli import main

EXAMPLE = REPO / "examples" / "own-parts"


def _commands() -> list[list[str]]:
    text = (EXAMPLE / "README.md").read_text()
    block = text.split("```console\n", 1)[1].split("```", 1)[0]
    return [shlex.split(line[2:])[1:] for line in block.splitlines() if line.startswith("$ ")]


def test_walk_through_from_a_fresh_directory(tmp_path, monkeypatch, capsys):
    work = tmp_path / "own-parts"
    shutil.copytree(EXAMPLE, work, ignore=shutil.ignore_patterns("lab-motors.csv", "README.md"))
    monkeypatch.chdir(work)
    commands = _commands()
    assert [c[:2] for c in commands] == [
        ["catalog", "import"],
        ["catalog", "validate"],
        ["catalog", "list"],
        ["search", "task.toml"],
    ]
    for args in commands:
        assert main(args) == 0, args
    out = capsys.readouterr().out
    assert "lab-LM3224+maxon-GPX32" in out  # listed, and chosen at the shoulder
    assert "with the shipped catalogues" in out
    assert main([*commands[-1], "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    j1 = data["ranking"][0]["drives"]["j1"]
    assert j1["drive"].startswith("lab-LM3224+maxon-GPX32")
    assert j1["parts"][1]["series"].startswith("GPX 32")
    motors = (work / "my-parts" / "lab-motors.csv").read_text()
    assert "lab-LM3224" in motors and "imported from vendor-motors.csv row 3" in motors


def _lab_dir(tmp_path):
    d = tmp_path / "mine"
    shutil.copytree(EXAMPLE / "my-parts", d, ignore=shutil.ignore_patterns("lab-motors.csv"))
    assert main(["catalog", "import", str(EXAMPLE / "vendor-motors.csv"), "--kind", "motor",
                 "-o", str(d / "lab-motors.csv")]) == 0  # fmt: skip
    return d


def test_compatibility_rules_series_diameter_and_misses(tmp_path, capsys):
    from motorsel import load_catalog

    d = _lab_dir(tmp_path)
    cat = load_catalog([d], shipped=True)
    gears = cat.gears_for("lab-LM3224")
    assert gears and all(str(cat.gears[g].values["series"]).startswith("GPX 32 ") for g in gears)
    assert cat.pair_source("lab-LM3224", gears[0]).startswith("our drawing LM3224-01")
    assert cat.pair_source("lab-LM3224", "maxon-166167") is None  # not paired
    assert len(gears) == sum(
        1 for g in cat.gears.values() if str(g.values.get("series") or "").startswith("GPX 32 ")
    )
    (d / "lab-compatibility.csv").write_text(
        "motor_id,gear_id,source,notes\nlab-LM3224,diameter:32,drawing,\n"
        "lab-LM3224,series:GPX 99,drawing,\n"
    )
    assert main(["catalog", "validate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "lab-compatibility.csv:3:gear_id: 'series:GPX 99' matches no gearhead" in err
    (d / "lab-compatibility.csv").write_text(
        "motor_id,gear_id,source,notes\nlab-LM3224,diameter:32,drawing,\n"
    )
    cat = load_catalog([d], shipped=True)
    assert all(cat.gears[g].values["diameter_mm"] == 32 for g in cat.gears_for("lab-LM3224"))


def test_your_ids_may_not_reuse_shipped_ones_and_no_shipped_needs_a_catalogue(tmp_path, capsys):
    d = _lab_dir(tmp_path)
    text = (d / "lab-motors.csv").read_text().replace("lab-LM3224", "maxon-118752")
    (d / "lab-motors.csv").write_text(text)
    (d / "lab-compatibility.csv").unlink()
    assert main(["catalog", "validate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "duplicate id 'maxon-118752'" in err and "--no-shipped" in err
    assert main(["catalog", "validate", "--no-shipped", str(d)]) == 0
    capsys.readouterr()
    assert main(["catalog", "list", "motors", "--no-shipped"]) == 2
    assert "--no-shipped: give the catalogue" in capsys.readouterr().err


def test_header_row_found_or_given_in_a_workbook(tmp_path, capsys):
    import openpyxl

    rows = [r.split(",") for r in (EXAMPLE / "vendor-motors.csv").read_text().splitlines()]
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(["ACME drives, price list 2026"])
    ws.append([])
    for r in rows[1:]:
        ws.append([float(c) if c.replace(".", "").isdigit() else c for c in r])
    src = tmp_path / "sheet.xlsx"
    wb.save(src)
    out = tmp_path / "a-motors.csv"
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(out)]) == 0
    assert "imported from sheet.xlsx row 4" in out.read_text()
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(tmp_path / "b.csv"),
                 "--header-row", "3"]) == 0  # fmt: skip
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(tmp_path / "c.csv"),
                 "--header-row", "1"]) == 2  # fmt: skip
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(tmp_path / "d.csv"),
                 "--header-row", "0"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "--header-row 0: expected a row number >= 1" in err
    assert not (tmp_path / "c.csv").exists()
