#!/usr/bin/env python3
"""Serial against 2 ranks on a chaotic bed: LAMMPS alone, then diffusionLammpsFoam.

A chaotic DEM run on 1 and on 2 ranks follows different trajectories after a few contacts
(round-off in another order), so what can agree are its statistics. First LAMMPS's own
spread: the LAMMPS run of makeRuns.py (Case 4's 2000 spheres and their contacts) without
fluid, its bottom wall vibrated (``wiggle z``, amplitude ``--amplitude``, ``--frequency``)
so that the bed is a chaotic granular gas, run by ``lmp -in`` and by ``mpirun -np 2 lmp
-in``. Then the coupled solver: the same run with the fluid (Case 4's fluidised bed), run
by ``diffusionLammpsFoam`` and, after ``decomposePar`` (the mesh split across y),
``mpirun -np 2 diffusionLammpsFoam -parallel``. For each pair: the means over
``--tStart``..end of the bed height 2<z> and the kinetic energy (LAMMPS's ``bed.lammps``,
every fluid step) and, coupled, of the bed pressure drop, with 2-standard-error bands
(``diffagg.bed.signal_statistics``, batch means), and the difference 2 ranks - 1 rank with
the band of the difference, 2 sqrt(se_1^2 + se_2^2).

Usage: serialParallel.py [--end 0.5] [--tStart 0.2] [--dir runs-parallel] [--out F.md]
       [--lammpsOnly | --coupledOnly]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from diffagg import bed

HERE = Path(__file__).resolve().parent
RUN = "dx3-diffusionLammpsFoam"


def _args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--end", type=float, default=0.5, help="simulated time of each run [s]")
    ap.add_argument("--tStart", type=float, default=0.2, help="start of the window [s]")
    ap.add_argument("--dir", type=Path, default=Path("runs-parallel"))
    ap.add_argument("--amplitude", type=float, default=2.5e-3, help="of the vibrated bottom [m]")
    ap.add_argument("--frequency", type=float, default=25.0, help="of the vibrated bottom [Hz]")
    ap.add_argument("--out", type=Path, help="write the table here (else print it)")
    only = ap.add_mutually_exclusive_group()
    only.add_argument("--lammpsOnly", action="store_true")
    only.add_argument("--coupledOnly", action="store_true")
    return ap.parse_args(argv)


def _run(cmd: list[str], cwd: Path, log: str) -> None:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(cwd / log, "w") as out:
        done = subprocess.run(
            cmd, check=False, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env
        )
    if done.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed in {cwd}: see {cwd / log}")


def series(path: Path) -> dict[str, np.ndarray]:
    """``bed.lammps`` (fix ave/time: step, 2<z>, kinetic energy) as arrays."""
    rows = np.loadtxt(path, comments="#", ndmin=2)
    if rows.shape[1] != 3:
        raise SystemExit(f"{path}: expected the columns step, bed height, kinetic energy")
    return {"step": rows[:, 0], "bed": rows[:, 1], "ke": rows[:, 2]}


def _dt(script: Path) -> float:
    for line in script.read_text().splitlines():
        if line.split()[:1] == ["timestep"]:
            return float(line.split()[1])
    raise SystemExit(f"{script}: no timestep")


def vibrated(source: Path, folder: Path, end: float, amplitude: float, frequency: float) -> None:
    """The LAMMPS script of ``source`` without fluid, its bottom wall vibrated, in ``folder``."""
    folder.mkdir(parents=True)
    shutil.copy(source / "atoms.data", folder)
    script = (source / "in.lammps").read_text()
    lines = []
    for line in script.splitlines():
        words = line.split()
        if words[:2] == ["fix", "bottomTop"]:
            model = " ".join(words[4:-3])  # fix ID group wall/gran granular MODEL zplane lo hi
            lines.append(
                f"fix             bottom all wall/gran {model} zplane 0 NULL "
                f"wiggle z {amplitude:g} {1 / frequency:g}"
            )
            lines.append(f"fix             top all wall/gran {model} zplane NULL {words[-1]}")
        else:
            lines.append(line)
    lines.append(f"run             {round(end / _dt(source / 'in.lammps'))}")
    (folder / "in.lammps").write_text("\n".join(lines) + "\n")


def stats(t: np.ndarray, y: np.ndarray, t_start: float) -> dict:
    s = bed.signal_statistics(t, y, t_start)
    return {"mean": s["mean"], "se": s["se"]}


def compare(name: str, a: dict, b: dict, scale: float, unit: str) -> str:
    diff = scale * (b["mean"] - a["mean"])
    band = 2 * scale * np.hypot(a["se"], b["se"])
    inside = "0 inside the band" if abs(diff) <= band else "0 outside the band"
    return (
        f"| {name} | {scale * a['mean']:.4g} ± {2 * scale * a['se']:.2g} "
        f"| {scale * b['mean']:.4g} ± {2 * scale * b['se']:.2g} | {diff:+.3g} ± {band:.2g} {unit} "
        f"| {100 * diff / (scale * a['mean']):+.2f} % | {inside} |"
    )


HEADER = [
    "| statistic | 1 rank | 2 ranks | 2 ranks − 1 rank | relative | |",
    "|---|---|---|---|---|---|",
]


def lammps_alone(a: argparse.Namespace, source: Path) -> list[str]:
    results = []
    for n in (1, 2):
        folder = a.dir / f"lammps-np{n}"
        shutil.rmtree(folder, ignore_errors=True)
        vibrated(source, folder, a.end, a.amplitude, a.frequency)
        cmd = ["lmp", "-in", "in.lammps", "-log", "log.lammps", "-screen", "none"]
        cmd += ["-var", "restarting", "0", "-var", "restart", "none"]  # a fresh start
        _run(cmd if n == 1 else ["mpirun", "-np", "2", *cmd], folder, "log.run")
        results.append(series(folder / "bed.lammps"))
    dt = _dt(source / "in.lammps")
    lines = [
        (
            f"LAMMPS alone (no fluid, the bottom vibrated at {a.frequency:g} Hz, "
            f"{1e3 * a.amplitude:g} mm), window {a.tStart:g}-{a.end:g} s:"
        ),
        "",
        *HEADER,
    ]
    for key, name, scale, unit in (
        ("bed", "bed height", 1e3, "mm"),
        ("ke", "kinetic energy", 1e3, "mJ"),
    ):
        s1, s2 = (stats(r["step"] * dt, r[key], a.tStart) for r in results)
        lines.append(compare(name, s1, s2, scale, unit))
    return lines


def coupled(a: argparse.Namespace, source: Path) -> list[str]:
    results = []
    for n in (1, 2):
        case = a.dir / f"coupled-np{n}"
        shutil.rmtree(case, ignore_errors=True)
        shutil.copytree(source, case)
        _run(["blockMesh"], case, "log.blockMesh")
        if n == 1:
            _run(["diffusionLammpsFoam"], case, "log.diffusionLammpsFoam")
        else:
            _run(["decomposePar"], case, "log.decomposePar")
            _run(
                ["mpirun", "-np", "2", "diffusionLammpsFoam", "-parallel"],
                case,
                "log.diffusionLammpsFoam",
            )
        t, dp = bed.pressure_drop(case)
        results.append((series(case / "bed.lammps"), t, dp))
    dt = _dt(source / "in.lammps")
    lines = [
        f"diffusionLammpsFoam (Case 4's fluidised bed), window {a.tStart:g}-{a.end:g} s:",
        "",
        *HEADER,
    ]
    (s1, t1, dp1), (s2, t2, dp2) = results
    lines.append(compare("Δp", stats(t1, dp1, a.tStart), stats(t2, dp2, a.tStart), 1, "Pa"))
    for key, name, scale, unit in (
        ("bed", "bed height", 1e3, "mm"),
        ("ke", "kinetic energy", 1e3, "mJ"),
    ):
        lines.append(
            compare(
                name,
                stats(s1["step"] * dt, s1[key], a.tStart),
                stats(s2["step"] * dt, s2[key], a.tStart),
                scale,
                unit,
            )
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    a = _args(argv)
    a.dir.mkdir(parents=True, exist_ok=True)
    made = subprocess.run(
        [
            sys.executable,
            str(HERE / "makeRuns.py"),
            "--only",
            "lammps",
            "--end",
            f"{a.end:g}",
            "--write",
            f"{a.end:g}",
            "--dir",
            str(a.dir),
        ],
        check=False,
    )
    if made.returncode:
        return made.returncode
    source = a.dir / RUN
    lines: list[str] = []
    if not a.coupledOnly:
        lines += lammps_alone(a, source) + [""]
    if not a.lammpsOnly:
        lines += coupled(a, source) + [""]
    text = "\n".join(lines)
    if a.out:
        a.out.write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
