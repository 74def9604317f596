"""Loading the shipped catalogues: validated from the CSV files (no cache) against the validated
catalogue read back from the on-disk cache, measured in one run.

    .venv/bin/python benchmarks/bench_catalog.py
"""

from __future__ import annotations

import os
import tempfile
import time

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


if __name__ == "__main__":
    main()
