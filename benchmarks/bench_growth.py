"""Ten times the catalogue: every shipped motor copied nine times (ids and part numbers
suffixed -x1 ... -x9, each copy 0.1 % heavier than the last, so that no two are the same part
and the dominance filter has work to do), with its compatibility rows; the gearheads and
actuators as shipped. The UR5 cycle (examples/search-ur5/cycle.toml, top 1) searched on the
shipped catalogue and on the tenfold one, each in a process of its own: the search's time
(the catalogue loaded first, from its cache) and the process's peak memory, and the ratios.

    .venv/bin/python benchmarks/bench_growth.py [--rated]

The aim (issue 28): 10x the catalogue at most 5x the time and 3x the memory. About a minute
(the tenfold catalogue is validated once, then cached). `--rated` also searches the rated UR5
(examples/search-ur5/task.toml: the drives' masses counted, load cases) on both catalogues:
about a minute more. The copies are twins of their motors (alike in every value but the mass
and the name), which the dominance filter takes out where the drives' masses count
(`Columns.twin_key`); ten times as many genuinely different drives would leave more to check.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TASK = REPO / "examples" / "search-ur5" / "cycle.toml"
COPIES = 10

CHILD = r"""
import json, resource, sys, time
from motorsel import load_catalog
from motorsel.search import search
from motorsel.loading import load_task
paths = json.loads(sys.argv[1])
cat = load_catalog(paths or None, shipped=False if paths else None)
task = load_task(sys.argv[2], cat)
t = time.perf_counter()
r = search(task, cat, top=1)
dt = time.perf_counter() - t
print(json.dumps({"search_s": dt, "peak_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
                  / 1024, "mass_kg": r.ranking[0].total_mass_kg, "pairs": len(cat.pairs()),
                  "drives": {j: d.drive for j, d in r.ranking[0].drives.items()}}))
"""


def tenfold(out: Path) -> None:
    """The shipped catalogue with every motor copied (module docstring)."""
    for src in sorted((REPO / "catalogs").glob("*.csv")):
        with open(src, newline="") as fh:
            rows = list(csv.DictReader(fh))
            header = list(rows[0].keys()) if rows else []
        if src.name.endswith("-motors.csv"):
            grown = []
            for r in rows:
                for k in range(COPIES):
                    c = dict(r)
                    if k:
                        c["id"] = f"{r['id']}-x{k}"
                        c["part_number"] = f"{r['part_number']}-x{k}"
                        if r.get("mass_g"):
                            c["mass_g"] = f"{float(r['mass_g']) * (1 + 1e-3 * k):.6g}"
                        c["notes"] = "a copy for bench_growth.py"
                    grown.append(c)
            rows = grown
        elif src.name.endswith("-compatibility.csv"):
            grown = []
            for r in rows:
                grown.append(r)
                if "*" not in r["motor_id"]:  # (a pattern matches the copies already)
                    grown += [dict(r, motor_id=f"{r['motor_id']}-x{k}") for k in range(1, COPIES)]
            rows = grown
        with open(out / src.name, "w", newline="") as fh:
            w = csv.DictWriter(fh, header, lineterminator="\n")
            w.writeheader()
            w.writerows(rows)


def run(paths: list[str], task: Path = TASK) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(paths), str(task)],
                         capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def report(name: str, base: dict, big: dict) -> None:
    print(f"{name}, top 1: shipped catalogue {base['pairs']:,} pairs, search "
          f"{base['search_s']:.1f} s, peak {base['peak_MB']:.0f} MB; tenfold {big['pairs']:,} "
          f"pairs, search {big['search_s']:.1f} s, peak {big['peak_MB']:.0f} MB")
    print(f"  ratios: time {big['search_s'] / base['search_s']:.1f}x (aim <= 5x), memory "
          f"{big['peak_MB'] / base['peak_MB']:.1f}x (aim <= 3x); the same optimum: "
          f"{abs(big['mass_kg'] - base['mass_kg']) < 1e-9} ({base['mass_kg']:.4f} kg)")


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        tenfold(tmp)
        run([str(tmp)])  # the tenfold catalogue validated and cached once
        report("UR5 cycle", run([]), run([str(tmp)]))
        if "--rated" in sys.argv:
            rated = REPO / "examples" / "search-ur5" / "task.toml"
            report("rated UR5", run([], rated), run([str(tmp)], rated))


if __name__ == "__main__":
    main()
