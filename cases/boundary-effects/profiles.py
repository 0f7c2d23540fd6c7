"""Boundary effects (method note 2.5): wall-normal eps_s profiles of a uniform distribution.

A 96 d_p x 48 d_p box with walls (2D, dx = d_p), b = 6 d_p: random uniform particles (4 clouds
of 3000, profiles averaged along x and over clouds) and a uniform lattice (one particle per
cell). Diffusion (firstMoment + richardson N=6, and PCM + implicit Euler N=8) against the
Gaussian kernel with and without per-particle normalisation (C++ gaussianKernel).
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import diffagg
from diffagg import reference as R

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "case2-cartesian"))
from study import run, write_table

RUN, OUT = HERE / "run", HERE / "results"
DP, NX, NY = 1e-3, 96, 48
LX, LY = NX * DP, NY * DP
MODELS = {
    "diffusion: firstMoment + richardson N=6": {
        "seeding": "firstMoment",
        "smoothing": "richardson",
        "richardsonCoeffs": {"nSteps": 6},
    },
    "diffusion: PCM + implicit Euler N=8": {
        "smoothing": "implicitEuler",
        "implicitEulerCoeffs": {"nSteps": 8},
    },
    "kernel, normalised per particle": {
        "seeding": "gaussianKernel",
        "smoothing": "none",
        "gaussianKernelCoeffs": {"bandwidth": 6 * DP},
    },
    "kernel, not normalised": {
        "seeding": "gaussianKernel",
        "smoothing": "none",
        "gaussianKernelCoeffs": {"bandwidth": 6 * DP, "normalise": False},
    },
}


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    case = RUN / "box"
    shutil.rmtree(case, ignore_errors=True)
    diffagg.box_mesh(case, n=(NX, NY, 1), lengths=(LX, LY, DP), empty_axes=("z",))
    y = np.arange(NY) + 0.5
    profiles: dict[str, dict[str, np.ndarray]] = {"random": {}, "lattice": {}}
    rows = []
    for pattern in ("random", "lattice"):
        clouds = (
            [diffagg.random_cloud(3000, ((0, 0, 0), (LX, LY, DP)), DP, seed=s) for s in range(4)]
            if pattern == "random"
            else [diffagg.lattice_cloud((NX, NY, 1), DP, lengths=(LX, LY, DP))]
        )
        for name, entries in MODELS.items():
            prof = np.zeros(NY)
            for x, d in clouds:
                diffagg.write_cloud(case, x, d)
                a, _, _ = run(case, **entries)
                mean = (np.pi / 6 * d**3).sum() / (LX * LY * DP)
                prof += a.reshape(NX, NY, order="F").mean(axis=0) / mean / len(clouds)
            profiles[pattern][name] = prof
            rows.append(
                {
                    "pattern": pattern,
                    "method": name,
                    "wall cell / mean": 0.5 * (prof[0] + prof[-1]),
                    "max |profile - 1| within 3 b of a wall": np.abs(
                        np.r_[prof[:18], prof[-18:]] - 1
                    ).max(),
                    "centre (|y - L/2| < 6 d_p) / mean": prof[18:30].mean(),
                }
            )
        ref = np.zeros(NY)
        for x, d in clouds:
            vp = np.pi / 6 * d**3
            g = R.gaussian_cell_average(x, vp, 6 * DP, R.box_edges(case), ("wall", "wall", "empty"))
            ref += g[:, :, 0].mean(axis=0) / (vp.sum() / (LX * LY * DP)) / len(clouds)
        profiles[pattern]["exact Gaussian (mirror images)"] = ref
        rows.append(
            {
                "pattern": pattern,
                "method": "exact Gaussian (mirror images)",
                "wall cell / mean": 0.5 * (ref[0] + ref[-1]),
                "max |profile - 1| within 3 b of a wall": np.abs(
                    np.r_[ref[:18], ref[-18:]] - 1
                ).max(),
                "centre (|y - L/2| < 6 d_p) / mean": ref[18:30].mean(),
            }
        )
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for a_, pattern in zip(ax, ("random", "lattice")):
        for name, prof in profiles[pattern].items():
            a_.plot(y, prof, "k--" if name.startswith("exact") else "-", label=name)
        a_.axhline(1, color="k", lw=0.6)
        a_.set_xlabel("y / d_p (walls at 0 and 48)")
        a_.set_title(
            f"{pattern} particles"
            + (" (4 clouds, averaged along x)" if pattern == "random" else " (uniform)")
        )
        a_.grid(alpha=0.3)
    ax[0].set_ylabel("eps_s / mean eps_s")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "wall-profiles.png", dpi=110)
    plt.close(fig)
    table = write_table(rows, "wall-profiles", "Wall-normal profiles, b = 6 d_p, dx = d_p", out=OUT)
    (OUT / "table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
