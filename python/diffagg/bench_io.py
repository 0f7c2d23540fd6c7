"""Benchmark of the cloud file I/O: prints a table of write/read times (no assertions).

Run: ``python -m diffagg.bench_io [N] [folder]`` (default 10^6 particles in a temporary folder).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ._cloud import read_cloud, write_cloud


def bench(n: int, folder: Path) -> list[tuple[str, int, float, float, float]]:
    """Write and read an ``n``-particle cloud (x, d, U, f), binary and ASCII.

    Returns
    -------
    list of tuple
        ``(format, n, write seconds, read seconds, MB on disk)`` per format.
    """
    rng = np.random.default_rng(0)
    x, d = rng.random((n, 3)), rng.uniform(1e-4, 2e-4, n)
    u, f = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    rows = []
    for binary in (True, False):
        case = folder / ("binary" if binary else "ascii")
        start = time.perf_counter()
        path = write_cloud(case, x, d, u, f, binary=binary)
        written = time.perf_counter() - start
        start = time.perf_counter()
        cloud = read_cloud(case)
        read = time.perf_counter() - start
        assert np.array_equal(cloud.positions, x) and np.array_equal(cloud.forces, f)
        size = sum(p.stat().st_size for p in path.iterdir()) / 1e6
        rows.append(("binary" if binary else "ascii", n, written, read, size))
    return rows


def main() -> None:
    n = int(float(sys.argv[1])) if len(sys.argv) > 1 else 10**6
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(sys.argv[2]) if len(sys.argv) > 2 else Path(tmp)
        rows = bench(n, folder)
    print(f"{'format':<8} {'particles':>10} {'write s':>9} {'read s':>9} {'MB':>8}   (x, d, U, f)")
    for fmt, count, written, read, size in rows:
        print(f"{fmt:<8} {count:>10} {written:>9.3f} {read:>9.3f} {size:>8.1f}")


if __name__ == "__main__":
    main()
