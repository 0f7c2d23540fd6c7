"""Does Netgen's optimiser (diffagg.tet_mesh's default) change the error? Case 3's tet box
(12 d_p a side, b = 6 d_p, 40 random particles) meshed with and without it at two cell sizes,
as tets and as their polyDualMesh polyhedra,
six particle seeds each: the L2 error against the exact mirror-image Gaussian of the default
(firstMoment + auto), of firstMoment + richardson N = 6 and of PCM + implicitEuler N = 8, and
the products the default's chebyshev takes. One seed is one sample: the table's spread across
seeds is the scale a single-seed difference must beat. Writes results/tet-optimise.md."""

from __future__ import annotations

import itertools
import shutil

import numpy as np
from unstructured import DP, MODELS, OUT, RUN, auto_ran, reference  # puts case 2 on the path

import diffagg
from diffagg import reference as R

from study import run, write_table  # isort: skip

ROWS = (
    "the default: firstMoment + auto",
    "firstMoment + richardson N=6",
    "PCM + implicitEuler N=8",
)
SEEDS = range(1, 7)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    box, bd = ((0, 0, 0), (12 * DP,) * 3), "wall"
    rows = []
    for mesh, size, optimize in itertools.product(("tets", "polyhedra"), (2.0, 1.5), (False, True)):
        case = RUN / f"{mesh}-{size:g}dp-{'netgen' if optimize else 'gmsh'}"
        shutil.rmtree(case, ignore_errors=True)
        diffagg.tet_mesh(case, lengths=(12 * DP,) * 3, cell_size=size * DP, optimize=optimize)
        if mesh == "polyhedra":
            diffagg.run_application(case, "polyDualMesh", ["80", "-overwrite"])
        V = diffagg.cell_volumes(case)
        errors: dict[str, list[float]] = {label: [] for label in ROWS}
        ran = ""
        for seed in SEEDS:
            x, d = diffagg.random_cloud(40, box, DP, seed=seed)
            diffagg.write_cloud(case, x, d)
            vp = np.pi / 6 * d**3
            ref = reference(case, x, vp, box, bd)
            for label in ROWS:
                a, summary, _t = run(case, **MODELS[label])
                errors[label].append(100 * R.l2_error(a, ref, V))
                if label == ROWS[0]:
                    ran = auto_ran(summary)
        for label, e in errors.items():
            rows.append(
                {
                    "mesh": mesh if mesh == "tets" else "polyhedra (polyDualMesh of the tets)",
                    "cell size": f"{size:g} d_p",
                    "Netgen": "yes" if optimize else "no",
                    "cells": V.size,
                    "model": label,
                    "mean L2 error %": float(np.mean(e)),
                    "seeds 1-6": " ".join(f"{v:.2f}" for v in e),
                    "auto ran": ran if label == ROWS[0] else "",
                }
            )
    table = write_table(
        rows,
        "tet-optimise",
        "Tets and polyhedra with and without Netgen's optimiser, b = 6 d_p",
        out=OUT,
    )
    (OUT / "tet-optimise.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
