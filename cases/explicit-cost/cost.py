"""Cost of explicit stepping (method note 2.6) against the implicit schemes.

Stability of explicit Euler: dt <= dx^2 / (2 d D), so N >= 2 d D tau / dx^2 = 2 d (b/2)^2/dx^2:
36 steps in 2D and 54 in 3D for b = 6 d_p, dx = d_p. Measured on a 2D box (64 x 64 d_p, 2000
particles) and a 3D box (32^3 d_p, 10000 particles) with walls: error against the exact
Gaussian, linear solves or explicit steps, and smoothing time (summary timing.smooth).
"""

from __future__ import annotations

import math
import re
import shutil
import sys
from pathlib import Path

import numpy as np

import diffagg
from diffagg import reference as R

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "case2-cartesian"))
from study import run, write_table

RUN, OUT = HERE / "run", HERE / "results"
DP, B = 1e-3, 6.0
MODELS = {
    "explicitEuler (automatic steps)": {"smoothing": "explicitEuler"},
    "implicitEuler N=8": {"smoothing": "implicitEuler", "implicitEulerCoeffs": {"nSteps": 8}},
    "firstMoment + richardson N=6": {
        "seeding": "firstMoment",
        "smoothing": "richardson",
        "richardsonCoeffs": {"nSteps": 6},
    },
}


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    rows = []
    for dim, n, npart in ((2, 64, 2000), (3, 32, 10000)):
        case = RUN / f"{dim}d"
        shutil.rmtree(case, ignore_errors=True)
        if dim == 2:
            diffagg.box_mesh(case, n=(n, n, 1), lengths=(n * DP, n * DP, DP), empty_axes=("z",))
            box, bd = ((0, 0, 0), (n * DP, n * DP, DP)), ("wall", "wall", "empty")
        else:
            diffagg.box_mesh(case, n=(n, n, n), lengths=(n * DP,) * 3)
            box, bd = ((0, 0, 0), (n * DP,) * 3), "wall"
        x, d = diffagg.random_cloud(npart, box, DP, seed=5)
        diffagg.write_cloud(case, x, d)
        vp = np.pi / 6 * d**3
        V = diffagg.cell_volumes(case)
        ref = R.to_cells(R.gaussian_cell_average(x, vp, B * DP, R.box_edges(case), bd))
        limit = math.ceil(2 * dim * (B / 2) ** 2)
        for name, entries in MODELS.items():
            a, s, _ = run(case, **entries)
            log = (case / "log.diffusionAggregate").read_text()
            found = re.findall(r"(\d+) (?:explicit )?(?:sub-?)?steps", log)
            steps = s.get("nSteps") or (int(found[-1]) if found else limit)
            rows.append(
                {
                    "dimension": dim,
                    "cells": V.size,
                    "method": name,
                    "stability limit N": limit if "explicit" in name else "-",
                    "steps or solves": steps,
                    "solver iterations": s["fields"]["alpha.particles"]["iterations"],
                    "smoothing seconds": s["timing"]["smooth"],
                    "L2 error %": 100 * R.l2_error(a, ref, V),
                    "min/max": a.min() / a.max(),
                }
            )
    table = write_table(
        rows, "explicit-cost", "Explicit vs implicit stepping, b = 6 d_p, dx = d_p", out=OUT
    )
    (OUT / "table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
