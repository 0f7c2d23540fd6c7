#!/usr/bin/env python3
"""Make one run of case 4 from this case's 0.orig, constant and system.

The bed: glass beads d_p = 2.5 mm (the Goldschmidt tutorial's), a
pseudo-2D box W x T x H = 30 x 3 x 72 d_p (75 x 7.5 x 180 mm), meshed with
cubic cells of edge dx = 3, 1.5 or 1 d_p.  The particles start on a jittered
lattice (seeded, so every run has the same particles) and settle into a bed
of about 20 d_p; air enters the bottom at 2.5 m/s (superficial, ~1.9 U_mf).

Usage:
    makeRun.py --dx 1 --end 2 runs/dx1-diffusion
"""

import argparse
import re
import shutil
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DP = 2.5e-3


def block_mesh(width: float, thick: float, height: float, dx: float) -> str:
    """Return blockMeshDict for the box centred in x and y, z from 0."""
    nx, ny, nz = (max(1, round(L / dx)) for L in (thick, width, height))
    x, y, z = thick / 2, width / 2, height
    return f"""FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      blockMeshDict;
}}

scale   1;

vertices
(
    ({-x} {-y} 0) ({x} {-y} 0) ({x} {y} 0) ({-x} {y} 0)
    ({-x} {-y} {z}) ({x} {-y} {z}) ({x} {y} {z}) ({-x} {y} {z})
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)
);

boundary
(
    top {{ type wall; faces ((4 5 6 7)); }}
    bottom {{ type wall; faces ((0 1 2 3)); }}
    walls {{ type wall; faces ((0 1 5 4) (2 3 7 6)); }}
    frontAndBack {{ type symmetry; faces ((1 2 6 5) (3 0 4 7)); }}
);
"""


def positions(
    width: float, thick: float, n: int, spacing: float = 1.25, seed: int = 1
) -> np.ndarray:
    """Return n positions on a jittered lattice (spacing in d_p) from z = d_p."""
    s = spacing * DP
    xs = np.arange(-thick / 2 + 0.75 * DP, thick / 2 - 0.5 * DP + 1e-12, 1.5 * DP)
    ny = int((width - DP) / s)
    ys = -width / 2 + DP / 2 + s * (np.arange(ny) + 0.5) + (width - DP - ny * s) / 2
    nz = -(-n // (len(xs) * ny))
    zs = DP + s * np.arange(nz)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    p = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    p = p[np.lexsort((p[:, 0], p[:, 1], p[:, 2]))][:n]
    rng = np.random.default_rng(seed)
    p[:, 1:] += rng.uniform(-0.1, 0.1, (len(p), 2)) * DP
    return p


def _args() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--dx", type=float, default=1.0, help="cell size / d_p")
    ap.add_argument(
        "--smoothing", default="auto", help="the smoothing model (none: stock DPMFoam, PCM)"
    )
    ap.add_argument("--bandwidth", type=float, default=6.0, help="b / d_p of the diffusion")
    ap.add_argument(
        "--interpolation",
        choices=("weighted", "plain", "off"),
        default="weighted",
        help="carrier fields the cloud samples: smoothed, velocity S(alpha U)/S(alpha) "
        "(weighted) or S(U) (plain); off: raw (aggregation only)",
    )
    ap.add_argument(
        "--dragVoidage",
        choices=("smoothed", "fluid"),
        default="fluid",
        help="the voidage the cloud's drag reads: fluid, the fluid's own alpha.air, already "
        "the aggregated 1 - S(theta) (the interpolation's fields (U.air)), or smoothed, "
        "S(alpha.air) (fields (U.air alpha.air): smoothed twice)",
    )
    ap.add_argument(
        "--sampling",
        default="cellPoint",
        help="the cloud's interpolation scheme of U.air (cell: host-cell value)",
    )
    ap.add_argument(
        "--tolerance", type=float, default=1e-4, help="tolerance of the smoothing's PCG solves"
    )
    ap.add_argument("--end", type=float, default=2.0, help="endTime [s]")
    ap.add_argument("--deltaT", type=float, default=1e-4)
    ap.add_argument("--write", type=float, default=0.05, help="writeInterval [s]")
    ap.add_argument("--n", type=int, default=2000, help="number of particles")
    ap.add_argument("--width", type=float, default=30, help="W / d_p")
    ap.add_argument("--thick", type=float, default=3, help="T / d_p")
    ap.add_argument("--height", type=float, default=72, help="H / d_p")
    ap.add_argument("--spacing", type=float, default=1.25, help="lattice / d_p")
    ap.add_argument("--precision", type=int, default=10, help="writePrecision")
    ap.add_argument(
        "--wallFriction",
        type=float,
        default=None,
        help="the particles' friction coefficient mu at the walls (the wall collision "
        "model and every patch's rebound; default: the case's 0.09); particle-particle "
        "friction is unchanged",
    )
    ap.add_argument(
        "--wallVelocity",
        choices=("U.walls", "U.air"),
        default="U.walls",
        help="the field the wall collision model takes the walls' velocity from: U.walls "
        "(every wall at rest) or U.air (stock DPMFoam's tutorials: the bottom moves with "
        "the inflow, 2.5 m/s / alpha.air)",
    )
    return ap.parse_args()


def _make(a: argparse.Namespace) -> None:
    """Write the run folder ``a.run`` (replacing an old one)."""
    W, T, H = a.width * DP, a.thick * DP, a.height * DP
    run = a.run
    if run.exists():
        shutil.rmtree(run)
    run.mkdir(parents=True)
    for d in ("0.orig", "constant", "system"):
        shutil.copytree(HERE / d, run / d)
    (run / "system/blockMeshDict").write_text(block_mesh(W, T, H, a.dx * DP))

    p = positions(W, T, a.n, a.spacing)
    with open(run / "constant/kinematicCloudPositions", "w") as f:
        f.write(
            "FoamFile\n{\n    version 2.0;\n    format ascii;\n"
            "    class vectorField;\n    object kinematicCloudPositions;\n}\n\n"
            f"{len(p)}\n(\n"
        )
        f.writelines(f"({x:.9g} {y:.9g} {z:.9g})\n" for x, y, z in p)
        f.write(")\n")

    agg = run / "constant/diffusionAggregateDict"
    text = agg.read_text()
    if "smoothing       auto;" not in text:
        raise SystemExit(f"{agg}: expected the line 'smoothing       auto;'")
    text = text.replace("smoothing       auto;", f"smoothing       {a.smoothing};", 1)
    text = text.replace(
        "bandwidth       6;              // b = 6 d_p",
        f"bandwidth       {a.bandwidth:g};              // b = {a.bandwidth:g} d_p",
        1,
    )
    if a.interpolation == "off":
        text = text.replace("smooth          true;", "smooth          false;", 1)
    else:
        text = text.replace("velocity        weighted;", f"velocity        {a.interpolation};", 1)
    if a.dragVoidage == "smoothed":
        if "fields          (U.air);" not in text:
            raise SystemExit(f"{agg}: expected the line 'fields          (U.air);'")
        text = text.replace("fields          (U.air);", "fields          (U.air alpha.air);", 1)
    text = text.replace("tolerance       1e-4;", f"tolerance       {a.tolerance:g};", 1)
    agg.write_text(text)
    props = run / "constant/kinematicCloudProperties"
    text = props.read_text().replace(
        "U.air           cellPoint;", f"U.air           {a.sampling};", 1
    )
    if a.wallFriction is not None:
        text, n = re.subn(r"(\bmu\s+)0\.09;", rf"\g<1>{a.wallFriction:g};", text)
        if n != 6:
            raise SystemExit(f"{props}: expected 6 wall friction entries (mu 0.09), found {n}")
    if a.wallVelocity != "U.walls":
        if "U     U.walls;" not in text:
            raise SystemExit(f"{props}: expected the line 'U     U.walls;'")
        text = text.replace("U     U.walls;", f"U     {a.wallVelocity};", 1)
    props.write_text(text)

    cd = run / "system/controlDict"
    s = cd.read_text()
    for key, val in (
        ("endTime", a.end),
        ("deltaT", a.deltaT),
        ("writeInterval", a.write),
        ("writePrecision", a.precision),
    ):
        lines = s.splitlines()
        for i, line in enumerate(lines):
            if line.split() and line.split()[0] == key:
                lines[i] = f"{key:<16}{val};"
                break
        s = "\n".join(lines) + "\n"
    # Probes: below the bed (first cell row) and above it (z = 0.9 H)
    s = s.replace("PROBE_TOP", f"{0.9 * H:.6g}")
    cd.write_text(s)

    (run / "system/README").write_text(
        f"made by makeRun.py --dx {a.dx} --smoothing {a.smoothing} --bandwidth {a.bandwidth:g} "
        f"--interpolation {a.interpolation} --sampling {a.sampling} --tolerance {a.tolerance:g} "
        f"--end {a.end} "
        + (f"--wallFriction {a.wallFriction:g} " if a.wallFriction is not None else "")
        + f"--wallVelocity {a.wallVelocity} "
        + f"--dragVoidage {a.dragVoidage} "
        + f"--deltaT {a.deltaT} --n {len(p)}\n"
    )
    (run / "0").exists() or shutil.copytree(run / "0.orig", run / "0")


def main() -> None:
    a = _args()
    try:
        _make(a)
    except SystemExit:
        shutil.rmtree(a.run, ignore_errors=True)  # no half-made run left behind
        raise


if __name__ == "__main__":
    main()
