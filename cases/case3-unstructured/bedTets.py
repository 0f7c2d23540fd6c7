#!/usr/bin/env python3
"""The default's smoothing on a gmsh tet mesh of the Mueller bed against the bed's hex mesh.

A new user's unstructured mesh of Case 5's bed: 44 x 120 x 10 mm, gmsh tetrahedra of cell size
d_p = 1.2 mm (diffagg.tet_mesh, Netgen-optimised), against the structured hex mesh of Case 5's
finest run (37 x 100 x 8 cells, dx ~ d_p); both with the same cloud (9240 spheres of d_p placed
at random in the bottom 33 mm, seeded), the default aggregation (firstMoment + auto) of
alpha, U and F at b = 6 d_p, one rank. Alternates the two meshes --repeat times and prints the
smoothing time per cell of each (the best of the repeats) and their ratio into
results/bed-tets.md.

Usage: python3 bedTets.py [--work DIR] [--repeat 3]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import diffagg
from diffagg._clouds import random_cloud

HERE = Path(__file__).resolve().parent
D_P, N, LENGTHS = 1.2e-3, 9240, (0.044, 0.12, 0.01)


def scenes(work: Path) -> dict[str, Path]:
    tet, hex_ = work / "bed-tets", work / "bed-hex"
    if not (tet / "constant/polyMesh/owner").is_file():
        diffagg.tet_mesh(tet, lengths=LENGTHS, cell_size=D_P)
    if not (hex_ / "constant/polyMesh/owner").is_file():
        diffagg.box_mesh(hex_, (37, 100, 8), LENGTHS, patches="wall")
    box = ((0.0, 0.0, 0.0), (LENGTHS[0], 0.033, LENGTHS[2]))
    x, d = random_cloud(N, box, D_P, seed=5)
    rng = np.random.default_rng(6)
    for case in (tet, hex_):
        diffagg.write_cloud(case, x, d, rng.normal(size=(N, 3)), rng.normal(size=(N, 3)))
        diffagg.write_aggregate_dict(case, bandwidth=6, outputs=["alpha", "U", "F"])
    return {"tets": tet, "hexes": hex_}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=HERE / "runs-bed-tets")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    cases = scenes(a.work)
    best: dict[str, dict] = {}
    for _ in range(a.repeat):
        for name, case in cases.items():
            s = diffagg.run_aggregate(case)
            cells = len(diffagg.cell_volumes(case))
            row = {"cells": cells, "smooth": s["timing"]["smooth"], "choice": s["smoothingChoice"]}
            if name not in best or row["smooth"] < best[name]["smooth"]:
                best[name] = row
    per = {k: 1e6 * v["smooth"] / v["cells"] for k, v in best.items()}
    lines = [
        "# The default's smoothing on a gmsh tet mesh of the bed against its hex mesh",
        "",
        (
            "Written by `bedTets.py` (alpha, U, F at b = 6 d_p, one rank; best of "
            f"{a.repeat}, the meshes alternated, on the shared 2-core machine)."
        ),
        "",
        "| mesh | cells | model | products | stencil | smoothing [s] | per cell [µs] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in best.items():
        c = r["choice"]
        lines.append(
            f"| {name} | {r['cells']} | {c.get('model')} | {c.get('stages', '–')} | "
            f"{c.get('stencil', '–')} | {r['smooth']:.3f} | {per[name]:.2f} |"
        )
    ratio = per["tets"] / per["hexes"]
    lines += ["", f"Tets against hexes per cell: **{ratio:.2f}×** (target ≤ 3×).", ""]
    out = HERE / "results" / "bed-tets.md"
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
