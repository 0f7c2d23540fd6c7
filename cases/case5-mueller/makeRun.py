#!/usr/bin/env python3
"""Make one run of Case 5 (the Mueller et al. 2008 bed) from this case's files.

The bed: 9240 spheres d_p = 1.2 mm, 1000 kg/m3, in a pseudo-2D box 44 mm wide
(x) x 120 mm high (y, gravity -y) x 10 mm deep (z), air entering the bottom at
U0 (superficial); the mesh of cells ~dx d_p: 3 (12 x 33 x 3), 1.5 (24 x 66 x
6) or 1 (37 x 100 x 8).  The run folder gets the case's 0.orig, constant,
system, in.bed and the packing (packing.data, made by in.pack); the LAMMPS
dump interval follows the write interval.

Usage:
    makeRun.py runs/U0.6-dx1-diffusion --dx 1 --smoothing auto --bandwidth 6 \\
        --U0 0.6 --end 10 --write 0.2 --averageStart 2
"""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path

HERE = Path(__file__).resolve().parent
WIDTH, HEIGHT, DEPTH = 0.044, 0.12, 0.01
#: cells of each mesh (the cell size in d_p: x, y, z)
MESHES = {"3": (12, 33, 3), "1.5": (24, 66, 6), "1": (37, 100, 8)}
LAMMPS_STEP, FLUID_STEP = 4e-6, 1e-4


def block_mesh(cells: tuple[int, int, int]) -> str:
    """blockMeshDict of the box [0, W] x [0, H] x [0, D]."""
    nx, ny, nz = cells
    W, H, D = WIDTH, HEIGHT, DEPTH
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
    (0 0 0) ({W} 0 0) ({W} {H} 0) (0 {H} 0)
    (0 0 {D}) ({W} 0 {D}) ({W} {H} {D}) (0 {H} {D})
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)
);

boundary
(
    bottom {{ type patch; faces ((0 1 5 4)); }}
    top {{ type patch; faces ((3 7 6 2)); }}
    walls {{ type wall; faces ((0 4 7 3) (1 2 6 5) (0 3 2 1) (4 5 6 7)); }}
);
"""


def _replace(path: Path, pattern: str, new: str) -> None:
    """Replace the one line of ``path`` matching ``pattern`` (an error otherwise)."""
    text = path.read_text()
    text, n = re.subn(pattern, new, text, count=1, flags=re.MULTILINE)
    if n != 1:
        raise SystemExit(f"{path}: expected a line matching {pattern!r}")
    path.write_text(text)


def make(
    run: Path,
    dx: str,
    smoothing: str,
    bandwidth: float,
    U0: float,
    end: float,
    write: float,
    average_start: float,
) -> None:
    """Write the run folder ``run`` (replacing an old one)."""
    if dx not in MESHES:
        raise SystemExit(f"--dx {dx}: not one of the meshes {sorted(MESHES)}")
    packing = HERE / "packing.data"
    if not packing.is_file():
        raise SystemExit(f"{packing}: missing (make it with: lmp -in in.pack)")
    if run.exists():
        shutil.rmtree(run)
    run.mkdir(parents=True)
    for d in ("0.orig", "constant", "system"):
        shutil.copytree(HERE / d, run / d)
    shutil.copy(HERE / "in.bed", run / "in.bed")
    shutil.copy(packing, run / "packing.data")
    (run / "system/blockMeshDict").write_text(block_mesh(MESHES[dx]))

    _replace(
        run / "0.orig/U.air",
        r"uniform \(0 0\.6 0\);\n(\s+)value           uniform \(0 0\.6 0\);",
        f"uniform (0 {U0:g} 0);\n\\1value           uniform (0 {U0:g} 0);",
    )
    agg = run / "constant/diffusionAggregateDict"
    _replace(agg, r"^smoothing .*$", f"smoothing       {smoothing};")
    _replace(
        agg,
        r"^bandwidth .*$",
        f"bandwidth       {bandwidth:g};              // b = {bandwidth:g} d_p",
    )
    cd = run / "system/controlDict"
    _replace(cd, r"^endTime .*$", f"endTime         {end:g};")
    _replace(cd, r"^writeInterval .*$", f"writeInterval   {write:g};")
    _replace(cd, r"^(\s+)timeStart .*$", f"\\1timeStart       {average_start:g};")
    steps = round(write / LAMMPS_STEP)
    _replace(
        run / "in.bed",
        r"^dump  .*$",
        f"dump            bed all custom {steps} dump.bed.* id type x y z vx vy vz diameter mass",
    )
    (run / "system/README").write_text(
        f"made by makeRun.py --dx {dx} --smoothing {smoothing} --bandwidth {bandwidth:g} "
        f"--U0 {U0:g} --end {end:g} --write {write:g} --averageStart {average_start:g}\n"
    )
    shutil.copytree(run / "0.orig", run / "0")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--dx", default="1", help=f"cell size / d_p: one of {sorted(MESHES)}")
    ap.add_argument("--smoothing", default="auto", help="none: PCM; else the smoothing model")
    ap.add_argument("--bandwidth", type=float, default=6.0, help="b / d_p")
    ap.add_argument("--U0", type=float, default=0.6, help="superficial inflow [m/s]")
    ap.add_argument("--end", type=float, default=10.0, help="endTime [s]")
    ap.add_argument("--write", type=float, default=0.2, help="writeInterval [s]")
    ap.add_argument("--averageStart", type=float, default=2.0, help="averages from [s]")
    a = ap.parse_args()
    try:
        make(a.run, a.dx, a.smoothing, a.bandwidth, a.U0, a.end, a.write, a.averageStart)
    except SystemExit:
        shutil.rmtree(a.run, ignore_errors=True)  # no half-made run left behind
        raise


if __name__ == "__main__":
    main()
