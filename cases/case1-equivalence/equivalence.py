"""Case 1: diffusion equals Gaussian-kernel smoothing (1D and 2D, 3-5 particles).

1D: 60 d_p long, walls at both ends, 3 particles; 2D: 40 d_p square, 5 particles; b = 6 d_p.
Error of the utility's result against the exact cell-averaged Gaussian (mirror images at walls)
vs the number of implicit Euler steps N (first order in 1/N) and vs the cell size (second
order, with firstMoment seeding and a converged time integration), and the delta -> kernel
picture.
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
DP, B = 1e-3, 6.0
BD1, BD2 = ("wall", "empty", "empty"), ("wall", "wall", "empty")
X1 = np.array([[17.3, 0.5, 0.5], [30.1, 0.5, 0.5], [33.6, 0.5, 0.5]]) * DP
X2 = np.array([[12.2, 14.7], [20.1, 20.6], [26.4, 11.3], [9.5, 30.2], [31.7, 33.9]]) * DP


def case1d(h: float) -> Path:
    n = round(60 / h)
    case = RUN / f"1d-dx{h:g}"
    shutil.rmtree(case, ignore_errors=True)
    diffagg.box_mesh(case, n=(n, 1, 1), lengths=(60 * DP, DP, DP), empty_axes=("y", "z"))
    diffagg.write_cloud(case, X1, DP)
    return case


def order(x: list[float], e: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(e), 1)[0])


def main() -> None:
    OUT.mkdir(exist_ok=True)
    RUN.mkdir(exist_ok=True)
    vp = np.full(len(X1), np.pi / 6 * DP**3)
    rows_n, rows_h = [], []

    # error vs N at dx = d_p/4 (firstMoment seeding: the seeding floor is far below)
    case = case1d(0.25)
    V, edges = diffagg.cell_volumes(case), R.box_edges(case)
    ref = R.to_cells(R.gaussian_cell_average(X1, vp, B * DP, edges, BD1))
    steps = [1, 2, 4, 8, 16, 32, 64]
    curves = {}
    for n in steps:
        a, _s, _ = run(
            case,
            seeding="firstMoment",
            smoothing="implicitEuler",
            implicitEulerCoeffs={"nSteps": n},
        )
        rows_n.append({"dimension": "1D", "N": n, "L2 error %": 100 * R.l2_error(a, ref, V)})
        curves[n] = a
    pcm, _, _ = run(case, smoothing="none")

    # error vs dx: firstMoment + richardson N=64 (time error negligible)
    sizes = [2.0, 1.0, 0.5, 0.25]
    for h in sizes:
        c = case1d(h)
        Vh, eh = diffagg.cell_volumes(c), R.box_edges(c)
        refh = R.to_cells(R.gaussian_cell_average(X1, vp, B * DP, eh, BD1))
        a, _, _ = run(
            c, seeding="firstMoment", smoothing="richardson", richardsonCoeffs={"nSteps": 64}
        )
        rows_h.append({"dimension": "1D", "dx/dp": h, "L2 error %": 100 * R.l2_error(a, refh, Vh)})

    # 2D: 40 x 40 d_p, dx = d_p/2
    c2 = RUN / "2d"
    shutil.rmtree(c2, ignore_errors=True)
    diffagg.box_mesh(c2, n=(80, 80, 1), lengths=(40 * DP, 40 * DP, DP), empty_axes=("z",))
    x2 = np.column_stack([X2, np.full(len(X2), 0.5 * DP)])
    diffagg.write_cloud(c2, x2, DP)
    V2, e2 = diffagg.cell_volumes(c2), R.box_edges(c2)
    vp2 = np.full(len(X2), np.pi / 6 * DP**3)
    ref2 = R.to_cells(R.gaussian_cell_average(x2, vp2, B * DP, e2, BD2))
    for n in steps:
        a2, _, _ = run(
            c2, seeding="firstMoment", smoothing="implicitEuler", implicitEulerCoeffs={"nSteps": n}
        )
        rows_n.append({"dimension": "2D", "N": n, "L2 error %": 100 * R.l2_error(a2, ref2, V2)})
    best2, _, _ = run(
        c2, seeding="firstMoment", smoothing="richardson", richardsonCoeffs={"nSteps": 6}
    )
    for h in sizes:
        n = round(40 / h)
        c = RUN / f"2d-dx{h:g}"
        shutil.rmtree(c, ignore_errors=True)
        diffagg.box_mesh(c, n=(n, n, 1), lengths=(40 * DP, 40 * DP, DP), empty_axes=("z",))
        diffagg.write_cloud(c, x2, DP)
        Vh, eh = diffagg.cell_volumes(c), R.box_edges(c)
        refh = R.to_cells(R.gaussian_cell_average(x2, vp2, B * DP, eh, BD2))
        a, _, _ = run(
            c, seeding="firstMoment", smoothing="richardson", richardsonCoeffs={"nSteps": 64}
        )
        rows_h.append({"dimension": "2D", "dx/dp": h, "L2 error %": 100 * R.l2_error(a, refh, Vh)})

    orders = {}
    for dim in ("1D", "2D"):
        en = [r["L2 error %"] for r in rows_n if r["dimension"] == dim]
        orders[f"{dim} order in 1/N (N=8..64)"] = -order(steps[3:], en[3:])
        eh = [r["L2 error %"] for r in rows_h if r["dimension"] == dim]
        orders[f"{dim} order in dx"] = order(sizes, eh)

    # figures
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for dim in ("1D", "2D"):
        ax[0].loglog(
            steps,
            [r["L2 error %"] for r in rows_n if r["dimension"] == dim],
            "o-",
            label=f"{dim}, implicit Euler (order {orders[f'{dim} order in 1/N (N=8..64)']:.2f})",
        )
        ax[1].loglog(
            sizes,
            [r["L2 error %"] for r in rows_h if r["dimension"] == dim],
            "s-",
            label=f"{dim}, firstMoment + richardson N=64 (order {orders[f'{dim} order in dx']:.2f})",
        )
    ax[0].loglog(steps, 20 / np.array(steps), "k--", lw=0.8, label="slope -1")
    ax[1].loglog(sizes, 0.05 * np.array(sizes) ** 2, "k:", lw=0.8, label="slope 2")
    ax[0].set_xlabel("implicit Euler steps N")
    ax[1].set_xlabel("dx / d_p")
    for a_ in ax:
        a_.set_ylabel("L2 error vs exact Gaussian (%)")
        a_.legend(fontsize=7)
        a_.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "convergence.png", dpi=110)
    plt.close(fig)

    xc = diffagg.cell_centres(case)[:, 0] / DP
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.step(xc, pcm, where="mid", color="0.6", lw=0.8, label="PCM seed (deltas)")
    for n in (1, 4, 64):
        ax.plot(xc, curves[n], label=f"diffusion, implicit Euler N={n}")
    ax.plot(xc, ref, "k--", label="Gaussian kernel (exact, walls mirrored)")
    ax.set_ylim(0, 1.3 * ref.max())
    ax.set_xlabel("x / d_p")
    ax.set_ylabel("eps_s")
    ax.set_title("Case 1, 1D: a delta diffuses into the kernel (b = 6 d_p, dx = d_p/4)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "delta-to-kernel-1d.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for a_, f, t in zip(
        ax,
        (ref2, best2, best2 - ref2),
        ("exact Gaussian kernel", "diffusion: firstMoment + richardson N=6", "difference"),
    ):
        im = a_.imshow(
            f.reshape(80, 80, order="F").T,
            origin="lower",
            extent=(0, 40, 0, 40),
            cmap="RdBu_r" if t == "difference" else "viridis",
        )
        a_.set_title(t, fontsize=9)
        fig.colorbar(im, ax=a_, shrink=0.8)
    fig.suptitle(
        f"Case 1, 2D, 5 particles: L2 difference {100 * R.l2_error(best2, ref2, V2):.2f} %"
    )
    fig.savefig(OUT / "kernel-vs-diffusion-2d.png", dpi=110)
    plt.close(fig)

    t1 = write_table(rows_n, "error-vs-N", "Error vs implicit Euler steps N", out=OUT)
    t2 = write_table(
        rows_h, "error-vs-dx", "Error vs cell size (firstMoment + richardson N=64)", out=OUT
    )
    t3 = write_table(
        [{"quantity": k, "value": v} for k, v in orders.items()],
        "orders",
        "Observed convergence orders",
        out=OUT,
    )
    (OUT / "table.md").write_text(t3 + "\n" + t1 + "\n" + t2)
    print(t3 + "\n" + t1 + "\n" + t2)


if __name__ == "__main__":
    main()
