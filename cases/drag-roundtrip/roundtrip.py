"""Drag round trip: fluid velocity → particles → drag → force field back on the fluid.

    python3 roundtrip.py setup    write the fluid velocity U.air and the particle cloud
    python3 roundtrip.py drag     f_p = beta V_p (u_f@p - u_p) from the sampled u_f@p
    python3 roundtrip.py report   conservation, the adjoint identity, sampled vs exact

Run by ./Allrun between the two diffusionAggregate passes.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import diffagg

CASE = Path(__file__).resolve().parent
L = 0.02  # box size (m)
D_P = 1e-3  # particle diameter (m): dx = d_p
N_P = 3000  # particles, solid fraction ~0.2
BETA = 1e4  # drag coefficient per unit particle volume (kg m^-3 s^-1)
B = 6 * D_P  # bandwidth
Y_LINE = 5.5e-3  # the sampling line y = z = Y_LINE


def u_fluid(x: np.ndarray) -> np.ndarray:
    """A smooth swirling velocity field plus a uniform stream (m/s)."""
    k = np.pi / L
    return np.column_stack(
        [
            0.1 + 0.05 * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]),
            -0.05 * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]),
            0.02 * np.sin(2 * k * x[:, 2]),
        ]
    )


def setup() -> None:
    centres = diffagg.cell_centres(CASE)
    diffagg.write_vol_field(
        CASE / "0" / "U.air", u_fluid(centres), dimensions=(0, 1, -1, 0, 0, 0, 0)
    )
    x, d = diffagg.random_cloud(N_P, ((0, 0, 0), (L, L, L)), D_P, seed=42)
    # Every tenth particle sits on the line y = z = 5.5 mm (through cell centres)
    x[::10, 1:] = Y_LINE
    u_p = np.random.default_rng(43).normal(scale=0.02, size=(N_P, 3))
    diffagg.write_cloud(CASE, x, d, velocities=u_p)


def drag() -> None:
    cloud = diffagg.read_cloud(CASE)
    u_at_p = diffagg.read_particle_field(CASE, "U.air")
    f = BETA * cloud.volumes[:, None] * (u_at_p - cloud.velocities)
    diffagg.write_cloud(CASE, cloud.positions, cloud.diameters, cloud.velocities, f)


def report() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cloud = diffagg.read_cloud(CASE)
    V = diffagg.cell_volumes(CASE)
    u_cells = diffagg.read_field(CASE, "0", "U.air")
    F = diffagg.read_field(CASE, "0", "F.particles")
    u_at_p = diffagg.read_particle_field(CASE, "U.air")
    f = cloud.forces
    summary = json.loads((CASE / "postProcessing/diffusionAggregate/0/summary.json").read_text())

    force_cells = (F * V[:, None]).sum(axis=0)
    force_particles = -f.sum(axis=0)
    force_err = np.linalg.norm(force_cells - force_particles) / np.abs(f).sum()
    lhs = float(np.einsum("ij,ij", f, u_at_p))
    rhs = float(-np.einsum("ij,ij,i", F, u_cells, V))
    scale = float((np.linalg.norm(f, axis=1) * np.linalg.norm(u_at_p, axis=1)).sum())
    adj_err = abs(lhs - rhs) / scale

    line = np.flatnonzero((cloud.positions[:, 1] == Y_LINE) & (cloud.positions[:, 2] == Y_LINE))
    line = line[np.argsort(cloud.positions[line, 0])]
    xs = cloud.positions[line, 0]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(xs * 1e3, u_fluid(cloud.positions[line])[:, 0], "k-", label="exact $u_x(x_p)$")
    # The Gaussian of variance b^2/2 damps sin(kx)cos(ky) by exp(-k^2 b^2/2) (no walls)
    k = np.pi / L
    xl = cloud.positions[line]
    blurred = 0.1 + 0.05 * np.exp(-(k**2) * B**2 / 2) * np.sin(k * xl[:, 0]) * np.cos(k * xl[:, 1])
    ax.plot(xs * 1e3, blurred, "k--", label="exact, Gaussian-smoothed (no walls)")
    ax.plot(xs * 1e3, u_at_p[line, 0], "o", ms=4, label="sampled (diffused, cell)")
    ax.set_xlabel(f"x (mm), on y = z = {Y_LINE * 1e3} mm")
    ax.set_ylabel("$u_x$ (m/s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(CASE / "sampled-vs-exact.png", dpi=120)

    rows = [
        ("Σ_c F_c V_c (x, y, z)", np.array2string(force_cells, precision=10)),
        ("−Σ_p f_p (x, y, z)", np.array2string(force_particles, precision=10)),
        ("force conservation error (relative)", f"{force_err:.2e}"),
        ("Σ_p f_p·u_f@p", f"{lhs:.15e}"),
        ("−Σ_c F_c·u_c V_c", f"{rhs:.15e}"),
        ("adjoint identity error (relative)", f"{adj_err:.2e}"),
        (
            "utility's own adjoint check",
            f"{summary['sampled']['U.air']['adjoint']['relativeDifference']:.2e}",
        ),
    ]
    text = ["# Drag round trip: results", "", "| quantity | value |", "|---|---|"]
    text += [f"| {k} | {v} |" for k, v in rows]
    text += ["", "![sampled vs exact](sampled-vs-exact.png)", ""]
    (CASE / "results.md").write_text("\n".join(text))
    ok = force_err <= 1e-12 and adj_err <= 1e-10
    print("PASS" if ok else "FAIL")
    if not ok:
        raise SystemExit(1)


if __name__ == "__main__":
    {"setup": setup, "drag": drag, "report": report}[sys.argv[1]]()
