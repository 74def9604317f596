"""Loading the shipped catalogues: validated from the CSV files (no cache) against the validated
catalogue read back from the on-disk cache, measured in one run; and the `motorsel catalog
validate` command end to end (a fresh process each time), without the cache and with it warm.

    .venv/bin/python benchmarks/bench_catalog.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from motorsel.catalog import load_catalog


def best_of(n: int, f) -> float:
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        os.environ["MOTORSEL_CACHE_DIR"] = "off"
        plain = best_of(3, load_catalog)
        os.environ["MOTORSEL_CACHE_DIR"] = cache
        t = time.perf_counter()
        load_catalog()
        cold = time.perf_counter() - t
        warm = best_of(5, load_catalog)
    cat = load_catalog()
    pairs = sum(len(v) for v in cat.compatibility.values())
    print(f"shipped catalogues ({len(cat.motors)} motors, {len(cat.gears)} gears, {pairs} pairs):")
    print(f"  validated from CSV (no cache) {plain:7.3f} s")
    print(f"  first load, cache written     {cold:7.3f} s  ({cold / plain:.2f}x the no-cache time)")
    print(f"  warm cache                    {warm:7.3f} s  ({plain / warm:.1f}x faster)")
    exe = Path(sys.executable).with_name("motorsel")

    def command(env_dir: str) -> float:
        env = {**os.environ, "MOTORSEL_CACHE_DIR": env_dir}
        return best_of(
            5,
            lambda: subprocess.run([str(exe), "catalog", "validate"], env=env, check=True,
                                   capture_output=True),
        )  # fmt: skip

    with tempfile.TemporaryDirectory() as cache:
        off = command("off")
        command(cache)  # writes the entry
        on = command(cache)
    print("`motorsel catalog validate`, a fresh process (best of 5):")
    print(f"  without the cache             {off:7.3f} s")
    print(f"  warm cache (its summary)      {on:7.3f} s  ({off / on:.1f}x faster)")


if __name__ == "__main__":
    main()
