"""One sphere settling in this case's column: its velocity against the drag law's terminal value.

    python3 terminalVelocity.py [OUT.png]     # default: ../../docs/lammps-terminal.png

For Re = 0.1 and Re = 50 (the viscosity and LAMMPS's gravity chosen for them) the case is copied
to a temporary folder with one 1 mm sphere (2000 kg/m3), drag ErgunWenYu and no pressure-gradient
force, run with diffusionLammpsFoam, and the sphere's velocity (a LAMMPS dump every fluid step)
is plotted against the slip at which DPMFoam's ErgunWenYu drag (Wen-Yu branch, Schiller-Naumann
at alpha = 1) carries the sphere's weight at the voidage of its cell. Prints the table.
"""

import math
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).resolve().parent
D, RHO_P, RHO = 1e-3, 2000.0, 1000.0
#: Re, kinematic viscosity [m2/s], LAMMPS gravity [m/s2], end time [s]
RUNS = [(0.1, 1e-4, 9.26, 0.015), (50, 1e-5, 144.0, 0.03)]


def set_key(path: Path, key: str, value: str) -> None:
    text, n = re.subn(rf"(?m)^{re.escape(key)}\s+[^;]*;", f"{key} {value};", path.read_text())
    assert n == 1, (path, key)
    path.write_text(text)


def skip(name: str) -> bool:
    """What a copy of the case leaves out: time folders, logs, outputs, scripts."""
    return bool(re.fullmatch(r"[0-9.eE+-]+|processor\d+|log\..*|dump\..*|.*\.(py|json)", name))


def law_slip(nu: float, g: float, eps: float) -> float:
    """The slip at which ErgunWenYu's Wen-Yu branch carries m g (bisection)."""
    mu, vp = RHO * nu, math.pi / 6 * D**3

    def force(s: float) -> float:
        re_ = eps * RHO * s * D / mu
        cd_re = 24 * (1 + 0.15 * re_**0.687) if re_ <= 1000 else 0.44 * re_
        return vp * 0.75 * cd_re * mu * eps**-2.65 / (eps * D**2) * s

    lo, hi = 0.0, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if force(mid) < RHO_P * vp * g else (lo, mid)
    return 0.5 * (lo + hi)


def run(work: Path, nu: float, g: float, end: float) -> tuple[np.ndarray, np.ndarray, float]:
    case = work / "case"
    shutil.copytree(HERE, case, ignore=lambda _, names: [n for n in names if skip(n)])
    shutil.copytree(case / "0.orig", case / "0")
    set_key(case / "system" / "controlDict", "endTime", f"{end}")
    set_key(case / "system" / "controlDict", "writeInterval", f"{round(end / 1e-4)}")
    set_key(case / "constant" / "transportProperties", "nu", f"{nu}")
    set_key(case / "constant" / "lammpsCouplingDict", "pressureGradient", "false")
    set_key(case / "constant" / "diffusionAggregateDict", "smoothing", "none")
    script = (case / "in.settling").read_text()
    script = (
        script[: script.index("# 8 spheres")]
        + f"""create_atoms 1 single 0.0025 0.0025 0.037 units box
set type 1 diameter {D}
set type 1 density {RHO_P}
pair_style gran/hooke/history 200 NULL 50 NULL 0.5 0
pair_coeff * *
neighbor 0.0002 bin
fix integrate all nve/sphere
fix gravity all gravity {g} vector 0 0 -1
timestep 1e-5
dump one all custom 10 dump.one id vz
"""
    )
    (case / "in.settling").write_text(script)
    for cmd in (["blockMesh"], ["diffusionLammpsFoam"]):
        with open(case / f"log.{cmd[0]}", "w") as log:
            subprocess.run(cmd, cwd=case, stdout=log, stderr=subprocess.STDOUT, check=True)
    lines = (case / "dump.one").read_text().splitlines()
    steps = np.array([int(lines[i + 1]) for i in range(0, len(lines), 10)])
    vz = np.array([float(lines[i + 9].split()[1]) for i in range(0, len(lines), 10)])
    alpha = re.search(
        r"internalField\s+nonuniform List<scalar>\s*\d+\s*\(([^)]*)\)",
        (case / f"{end:g}" / "alpha.water").read_text(),
    )
    eps = min(float(v) for v in alpha.group(1).split())
    return steps * 1e-5, -vz, eps


def main() -> None:
    out = (
        Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parents[1] / "docs" / "lammps-terminal.png"
    )
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    print("| Re | eps of the cell | law slip [m/s] | final |v| [m/s] | difference |")
    print("|---|---|---|---|---|")
    for ax, (re_, nu, g, end) in zip(axes, RUNS):
        with tempfile.TemporaryDirectory() as tmp:
            t, v, eps = run(Path(tmp), nu, g, end)
        law = law_slip(nu, g, eps)
        print(f"| {re_} | {eps:.5f} | {law:.5g} | {v[-1]:.5g} | {100 * (v[-1] / law - 1):+.2f} % |")
        ax.plot(t * 1e3, v / law, label="diffusionLammpsFoam")
        ax.axhline(1, color="k", lw=0.8, ls="--", label="ErgunWenYu terminal")
        ax.set(xlabel="t [ms]", ylabel="|v| / v_terminal", title=f"Re = {re_}")
        ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"\nfigure: {out}")


if __name__ == "__main__":
    main()
