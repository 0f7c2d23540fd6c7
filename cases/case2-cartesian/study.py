"""Case 2: accuracy on 2D Cartesian grids, every method against the exact reference.

Scene: a 64 d_p x 64 d_p box with walls, one cell (d_p) thick, 2000 particles of d_p (random,
or on a 45 x 45 lattice), bandwidth b = 6 d_p; cell sizes 4, 2, 1 and 1/2 d_p. Reference: the
exact cell-averaged Gaussian of the true positions with mirror images at the walls.
"""

from __future__ import annotations

import csv
import shutil
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import diffagg
from diffagg import reference as R

HERE = Path(__file__).resolve().parent
RUN, OUT = HERE / "run", HERE / "results"
DP, NBOX, NP, B = 1e-3, 64, 2000, 6.0
L = NBOX * DP
BD = ("wall", "wall", "empty")
SOLVER = {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-14, "relTol": 0}
#: the rows' dictionary: PCM unless a row names its seeding (the utility's default is firstMoment)
BASE = diffagg.AggregateSettings(bandwidth=B, outputs=["alpha"], solver=SOLVER, seeding="centroid")


def run(case: Path, **entries: Any) -> tuple[np.ndarray, dict[str, Any], float]:
    """Run diffusionAggregate with these dictionary entries: alpha, summary, wall time."""
    diffagg.write_aggregate_dict(case, BASE.replace(**entries))
    t = time.perf_counter()
    summary = diffagg.run_aggregate(case)
    return diffagg.read_field(case, "0", "alpha.particles"), summary, time.perf_counter() - t


def cloud(pattern: str) -> tuple[np.ndarray, np.ndarray]:
    if pattern == "random":
        return diffagg.random_cloud(NP, ((0, 0, 0), (L, L, DP)), DP, seed=1)
    m = 45
    x, d = diffagg.lattice_cloud((m, m, 1), DP, lengths=(L, L, DP))
    return x, d


METHODS = {
    # name: (dictionary entries for the utility, or None for numpy-only), solves per field
    "PCM": ({"smoothing": "none"}, 0),
    "kernel (C++ gaussianKernel)": (
        {
            "seeding": "gaussianKernel",
            "smoothing": "none",
            "gaussianKernelCoeffs": {"bandwidth": B * DP},
        },
        0,
    ),
    "diffusion: PCM + implicit Euler N=8": (
        {"smoothing": "implicitEuler", "implicitEulerCoeffs": {"nSteps": 8}},
        8,
    ),
    "diffusion: firstMoment + richardson N=6": (
        {"seeding": "firstMoment", "smoothing": "richardson", "richardsonCoeffs": {"nSteps": 6}},
        9,
    ),
}


def study_cell_sizes() -> list[dict[str, Any]]:
    rows = []
    fields: dict[str, np.ndarray] = {}
    for pattern in ("random", "lattice"):
        x, d = cloud(pattern)
        vp = np.pi / 6 * d**3
        for h in (4.0, 2.0, 1.0, 0.5):
            n = round(NBOX / h)
            case = RUN / f"{pattern}-dx{h:g}"
            shutil.rmtree(case, ignore_errors=True)
            diffagg.box_mesh(case, n=(n, n, 1), lengths=(L, L, DP), empty_axes=("z",))
            diffagg.write_cloud(case, x, d)
            edges = R.box_edges(case)
            V = diffagg.cell_volumes(case)
            ref = R.to_cells(R.gaussian_cell_average(x, vp, B * DP, edges, BD))
            results: dict[str, tuple[np.ndarray, int, float]] = {}
            for name, (entries, solves) in METHODS.items():
                a, _, t = run(case, **entries)
                results[name] = (a, solves, t)
            t = time.perf_counter()
            an = R.to_cells(R.analytical_method(x, d, edges))
            results["analytical (exact overlap)"] = (an, 0, time.perf_counter() - t)
            t = time.perf_counter()
            tg = R.to_cells(R.two_grid_method(x, d, edges, coarse_size=3 * DP, boundary=BD))
            results["two-grid (3 d_p particle grid)"] = (tg, 0, time.perf_counter() - t)
            for name, (a, solves, t) in results.items():
                rows.append(
                    {
                        "pattern": pattern,
                        "dx/dp": h,
                        "method": name,
                        "L2 error %": 100 * R.l2_error(a, ref, V),
                        "conservation": abs(a @ V - vp.sum()) / vp.sum(),
                        "min/max": a.min() / a.max(),
                        "solves": solves,
                        "seconds": t,
                    }
                )
            if pattern == "random" and h == 0.5:
                fields = {"exact Gaussian": ref, **{k: v[0] for k, v in results.items()}}
                shape = (n, n)
    plot_fields(fields, shape)
    return rows


def plot_fields(fields: dict[str, np.ndarray], shape: tuple[int, int]) -> None:
    names = [
        "exact Gaussian",
        "PCM",
        "analytical (exact overlap)",
        "two-grid (3 d_p particle grid)",
        "kernel (C++ gaussianKernel)",
        "diffusion: firstMoment + richardson N=6",
    ]
    vmax = fields["exact Gaussian"].max()
    fig, axes = plt.subplots(2, 3, figsize=(12, 8))
    for ax, name in zip(axes.ravel(), names):
        im = ax.imshow(
            fields[name].reshape(shape, order="F").T,
            origin="lower",
            extent=(0, NBOX, 0, NBOX),
            vmin=0,
            vmax=1.2 * vmax,
            cmap="viridis",
        )
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("x / d_p")
    fig.colorbar(im, ax=axes, shrink=0.6, label="eps_s")
    fig.suptitle("Case 2: eps_s at dx = d_p/2, 2000 random particles, b = 6 d_p")
    fig.savefig(OUT / "fields-dx0.5.png", dpi=110)
    plt.close(fig)


def study_method_table() -> list[dict[str, Any]]:
    """The method note's 2D numbers at dx = d_p, random cloud, with the real utility."""
    x, d = cloud("random")
    vp = np.pi / 6 * d**3
    case = RUN / "random-dx1"
    edges = R.box_edges(case)
    V = diffagg.cell_volumes(case)
    ref = R.to_cells(R.gaussian_cell_average(x, vp, B * DP, edges, BD))
    rows = []

    def add(name: str, a: np.ndarray, solves: Any, t: float | None = None) -> None:
        rows.append(
            {
                "method": name,
                "solves": solves,
                "L2 error %": 100 * R.l2_error(a, ref, V),
                "min/max": a.min() / a.max(),
                "conservation": abs(a @ V - vp.sum()) / vp.sum(),
                "seconds": t if t is not None else float("nan"),
            }
        )

    a, _, t = run(case, smoothing="none")
    add("PCM alone", a, 0, t)
    for n in (1, 2, 4, 8, 64):
        a, _, t = run(case, smoothing="implicitEuler", implicitEulerCoeffs={"nSteps": n})
        add(f"PCM + implicit Euler N={n}", a, n, t)
    for n in (2, 4, 8):
        a, _, t = run(case, smoothing="crankNicolson", crankNicolsonCoeffs={"nSteps": n})
        add(f"PCM + Crank-Nicolson N={n}", a, n, t)
    centres = diffagg.cell_centres(case)
    pcm = R.pcm_cartesian(x, vp, edges)
    floor = R.gaussian_cell_average(centres, R.to_cells(pcm) * V, B * DP, edges, BD)
    add("exact Gaussian of the PCM field (PCM floor)", R.to_cells(floor), "-")
    fm = R.first_moment_seed(x, vp, edges, BD)
    ffloor = R.gaussian_cell_average(centres, R.to_cells(fm) * V, B * DP, edges, BD)
    add("exact Gaussian of the firstMoment field", R.to_cells(ffloor), "-")
    for n in (8, 10):
        a, _, t = run(
            case,
            seeding="firstMoment",
            smoothing="implicitEuler",
            implicitEulerCoeffs={"nSteps": n},
        )
        add(f"firstMoment + implicit Euler N={n}", a, n, t)
    for n in (4, 6, 8):
        a, _, t = run(case, smoothing="richardson", richardsonCoeffs={"nSteps": n})
        add(f"PCM + richardson N={n}", a, n + n // 2, t)
        a, _, t = run(
            case, seeding="firstMoment", smoothing="richardson", richardsonCoeffs={"nSteps": n}
        )
        add(f"firstMoment + richardson N={n} (N/2 + N steps)", a, n + n // 2, t)
    a, summary, t = run(case, smoothing="chebyshev")
    add(f"PCM + chebyshev ({summary['nSteps']} products)", a, 0, t)
    a, summary, t = run(case, seeding=None, smoothing=None)  # no entries: the defaults
    add(f"the default: firstMoment + auto ({summary['smoothingChoice']['model']}, "
        f"{summary['nSteps']} products)", a, 0, t)  # fmt: skip
    return rows


def write_table(rows: list[dict[str, Any]], stem: str, title: str, out: Path = OUT) -> str:
    """Write rows as results/<stem>.csv and return them as a markdown table."""
    keys = list(rows[0])
    with open(out / f"{stem}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, keys)
        w.writeheader()
        w.writerows(rows)

    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.3g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.1e}"
        return str(v)

    lines = [f"### {title}", "", "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def plot_errors(rows: list[dict[str, Any]]) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax, pattern in zip(axes, ("random", "lattice")):
        sub = [r for r in rows if r["pattern"] == pattern]
        for name in dict.fromkeys(r["method"] for r in sub):
            pts = [(r["dx/dp"], r["L2 error %"]) for r in sub if r["method"] == name]
            h, e = zip(*pts)
            ax.loglog(h, e, "o-", label=name)
        ax.set_xlabel("dx / d_p")
        ax.set_title(f"{pattern} particles")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("L2 error vs exact Gaussian (%)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "error-vs-dx.png", dpi=110)
    plt.close(fig)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    rows = study_cell_sizes()
    plot_errors(rows)
    text = write_table(rows, "error-vs-dx", "Error against the exact Gaussian, per cell size")
    table = write_table(
        study_method_table(),
        "method-table",
        "dx = d_p, b = 6 d_p, 2000 random particles (the method note's scene)",
    )
    (OUT / "table.md").write_text(table + "\n" + text)
    print(table + "\n" + text)


if __name__ == "__main__":
    main()
