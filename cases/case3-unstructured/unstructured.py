"""Case 3: stretched and unstructured meshes -- conservation, positivity, error.

Meshes: a 2D box graded to cell aspect ratio 100 at one wall, 2D triangle prisms (gmsh), 3D
tetrahedra (gmsh) and polyhedra (polyDualMesh of the tetrahedra). Reference: the exact Gaussian
with mirror images at the box walls, cell-averaged by tetrahedral quadrature (exact erf formula
on the graded box).
"""

from __future__ import annotations

import shutil
import sys
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import diffagg
from diffagg import reference as R

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "case2-cartesian"))
from study import run, write_table

RUN, OUT = HERE / "run", HERE / "results"
DP, B = 1e-3, 6.0
MODELS = {
    "PCM + implicitEuler N=8": {"smoothing": "implicitEuler", "implicitEulerCoeffs": {"nSteps": 8}},
    "firstMoment + implicitEuler N=8": {
        "seeding": "firstMoment",
        "smoothing": "implicitEuler",
        "implicitEulerCoeffs": {"nSteps": 8},
    },
    "firstMoment + richardson N=6": {
        "seeding": "firstMoment",
        "smoothing": "richardson",
        "richardsonCoeffs": {"nSteps": 6},
    },
    "firstMoment + richardson N=6, corrected": {
        "seeding": "firstMoment",
        "smoothing": "richardson",
        "richardsonCoeffs": {"nSteps": 6},
        "laplacian": '"Gauss linear corrected"',
    },
    # no seeding, smoothing or solver entries: what a user gets (the auto column says what
    # smoothing auto ran)
    "the default: firstMoment + auto": {"seeding": None, "smoothing": None, "solver": None},
    "the default: firstMoment + auto, corrected": {
        "seeding": None,
        "smoothing": None,
        "solver": None,
        "laplacian": '"Gauss linear corrected"',
    },
}


def auto_ran(summary: dict[str, Any]) -> str:
    """What smoothing auto ran (the summary's smoothingChoice), empty for a named model."""
    choice = summary.get("smoothingChoice")
    if summary["smoothing"] != "auto" or not choice:
        return ""
    if choice["model"] == "chebyshev":
        return f"chebyshev, {choice['stages']} products"
    return f"{choice['model']} N=6, {choice['solves']} solves"


def graded(case: Path) -> tuple[float, float]:
    # 32 x 48 cells on 32 x 32 d_p; y cells grow geometrically from dx/100 at yMin
    n, ly = 48, 32 * DP
    first = DP / 100
    lo, hi = 1.0, 2.0
    for _ in range(200):  # ratio q with first * (q^n - 1)/(q - 1) = ly
        q = (lo + hi) / 2
        lo, hi = (q, hi) if first * (q**n - 1) / (q - 1) < ly else (lo, q)
    diffagg.box_mesh(
        case,
        n=(32, n, 1),
        lengths=(32 * DP, ly, DP),
        empty_axes=("z",),
        grading=(1, q ** (n - 1), 1),
    )
    return 32 * DP, ly


def scene(name: str) -> tuple[Path, tuple[np.ndarray, np.ndarray], Any]:
    case = RUN / name.split()[0]
    shutil.rmtree(case, ignore_errors=True)
    if name == "graded (AR 100)":
        lx, ly = graded(case)
        box, bd, n = ((0, 0, 0), (lx, ly, DP)), ("wall", "wall", "empty"), 400
    elif name == "triangle prisms":
        diffagg.triangle_prism_mesh(
            case, lengths=(24 * DP, 24 * DP), cell_size=1.5 * DP, thickness=DP
        )
        box, bd, n = ((0, 0, 0), (24 * DP, 24 * DP, DP)), ("wall", "wall", "empty"), 150
    else:
        poly = name == "polyhedra (polyDualMesh)"
        # Netgen's optimiser for the tets, not for the tets a dual is made of (tetOptimise.py)
        diffagg.tet_mesh(case, lengths=(12 * DP,) * 3, cell_size=2.0 * DP, optimize=not poly)
        if poly:
            diffagg.run_application(case, "polyDualMesh", ["80", "-overwrite"])
        box, bd, n = ((0, 0, 0), (12 * DP,) * 3), "wall", 40
    x, d = diffagg.random_cloud(n, box, DP, seed=2)
    diffagg.write_cloud(case, x, d)
    return case, (x, d), (box, bd)


def reference(
    case: Path, x: np.ndarray, vp: np.ndarray, box: Any, bd: Any, order: int = 3
) -> np.ndarray:
    if case.name == "graded":
        return R.to_cells(R.gaussian_cell_average(x, vp, B * DP, R.box_edges(case), bd))
    tets, tet_cell, n_cells = R.cell_tets(*R.read_poly_mesh(case))
    func = partial(
        R.gaussian_density, positions=x, weights=vp, bandwidth=B * DP, box=box, boundary=bd
    )
    avg, _ = R.cell_average(tets, tet_cell, n_cells, func, order=order)
    return avg


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    rows = []
    for name in ("graded (AR 100)", "triangle prisms", "tetrahedra", "polyhedra (polyDualMesh)"):
        case, (x, d), (box, bd) = scene(name)
        vp = np.pi / 6 * d**3
        V = diffagg.cell_volumes(case)
        ref = reference(case, x, vp, box, bd)
        check = ""
        if name == "triangle prisms":  # quadrature convergence: order 3 vs 4
            ref4 = reference(case, x, vp, box, bd, order=4)
            check = f"{np.abs(ref4 - ref).max() / ref4.max():.1e}"
        for label, entries in MODELS.items():
            a, summary, _t = run(case, **entries)
            rows.append(
                {
                    "mesh": name,
                    "cells": V.size,
                    "model": label,
                    "L2 error %": 100 * R.l2_error(a, ref, V),
                    "conservation": abs(a @ V - vp.sum()) / vp.sum(),
                    "min/max": a.min() / a.max(),
                    "negative cells": summary["fields"]["alpha.particles"]["negative"]["cells"],
                    "quadrature order 3 vs 4": check,
                    "auto ran": auto_ran(summary),
                }
            )
    table = write_table(
        rows, "unstructured", "Stretched and unstructured meshes, b = 6 d_p", out=OUT
    )
    (OUT / "table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
