"""The command lines of ``diffagg bed`` (the statistics of bed runs, ``results.md``) and
``diffagg profiles`` (time-averaged profiles, ``profiles.csv`` and ``summary.csv``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._exceptions import ConfigError
from .averaged import profiles
from .case import LOGS
from .report import report

__all__ = ["add_arguments", "add_profile_arguments", "main", "run", "run_profiles"]


def _common(ap: argparse.ArgumentParser) -> None:
    ap.add_argument(
        "runs",
        nargs="+",
        type=Path,
        help=f"run folders (with {' or '.join(LOGS.values())})",
    )
    ap.add_argument(
        "--dumps",
        default=None,
        metavar="GLOB",
        help="the particles from LAMMPS dump files matching GLOB in each run folder "
        "(e.g. 'dump.bed.*': id x y z vx vy vz diameter mass) instead of the solver's cloud",
    )


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The command line of ``diffagg bed`` (shared by :func:`main` and ``diffagg.cli``)."""
    _common(ap)
    ap.add_argument("--tStart", type=float, default=0.5, help="start of the window, s (0.5)")
    ap.add_argument("--tEnd", type=float, default=None, help="end of the window, s (run's end)")
    ap.add_argument(
        "--perTime", action="store_true", help="also times.md: each written time's diagnostics"
    )
    ap.add_argument("--out", type=Path, default=None, help="folder of results.md and figures")


def add_profile_arguments(ap: argparse.ArgumentParser) -> None:
    """The command line of ``diffagg profiles``."""
    _common(ap)
    ap.add_argument(
        "--voidageHeights",
        type=float,
        nargs="+",
        default=[0.0164, 0.0312],
        metavar="Y",
        help="heights of the voidage profiles above the bottom, m (0.0164 0.0312)",
    )
    ap.add_argument(
        "--velocityHeights",
        type=float,
        nargs="+",
        default=[0.0199],
        metavar="Y",
        help="heights of the particle-velocity profiles, m (0.0199)",
    )
    ap.add_argument(
        "--xRange",
        type=float,
        nargs=2,
        default=[0.001, 0.043],
        metavar=("X0", "X1"),
        help="the profiles' first and last point across the width, m (0.001 0.043)",
    )
    ap.add_argument("--points", type=int, default=100, help="points of each profile (100)")
    ap.add_argument(
        "--solid",
        default=None,
        help="the solid fields' suffix: alpha.<solid>Mean, alphaU.<solid>Mean (default: the "
        "x cloud's name, constant/lammpsCouplingDict's cloud)",
    )
    ap.add_argument(
        "--tEnd", type=float, default=None, help="the means of the last write time <= T, s"
    )
    ap.add_argument(
        "--tStart",
        type=float,
        default=None,
        help="the window from the first write time >= T, s, its means from the running means "
        "(default: fieldAverage1's timeStart)",
    )
    ap.add_argument("--out", type=Path, default=None, help="folder of the tables and figures")
    ap.add_argument(
        "--merge",
        action="store_true",
        help="keep the rows of the runs already in --out's tables and not named here (the "
        "runs named replace theirs); the profile and spectrum figures of all of them",
    )


def _with_logs(runs: list[Path], command: str) -> list[Path]:
    found = [r for r in runs if any((r / log).is_file() for log in LOGS.values())]
    for r in runs:
        if r.is_dir() and r not in found:
            print(
                f"diffagg {command}: skipping {r}: no {' or '.join(LOGS.values())}", file=sys.stderr
            )
    if not found:
        raise ConfigError(
            f"none of {', '.join(map(str, runs))} has a {' or a '.join(LOGS.values())}"
        )
    return found


def run(a: argparse.Namespace) -> int:
    """Report the runs of parsed arguments (see :func:`add_arguments`)."""
    runs = _with_logs(a.runs, "bed")
    text = report(runs, a.tStart, a.out, t_end=a.tEnd, per_time=a.perTime, dumps=a.dumps)
    print(text, end="")
    return 0


def run_profiles(a: argparse.Namespace) -> int:
    """Write the profiles of parsed arguments (see :func:`add_profile_arguments`)."""
    runs = _with_logs(a.runs, "profiles")
    if a.points < 2:
        raise ConfigError(f"--points {a.points}: at least 2")
    res = profiles(
        runs,
        a.out,
        voidage_heights=a.voidageHeights,
        velocity_heights=a.velocityHeights,
        x=np.linspace(a.xRange[0], a.xRange[1], a.points),
        solid=a.solid,
        t_end=a.tEnd,
        dumps=a.dumps,
        t_start=a.tStart,
        merge=a.merge,
    )
    out = a.out if a.out is not None else runs[0].parent
    for r in res:
        s = r["stats"]
        print(
            f"{r['name']}: {r['method']}, U0 {r['U0']:g} m/s, dx {r['dx_dp']:.3g} d_p, window"
            f" {r['t0']:g}-{r['t_end']:g} s: mean dp {s['mean'] / r['weight']:.3f} W'"
            f" ± {2 * s['se'] / r['weight']:.3f}, bed height {1e3 * r['bed']:.1f} mm"
        )
    print(f"wrote profiles.csv, profiles-se.csv, summary.csv, spectra.csv and figures in {out}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python3 -m diffagg bed RUN... [--tStart 0.5] [--tEnd T] [--perTime] [--out DIR]``."""
    ap = argparse.ArgumentParser(prog="diffagg bed", description=__doc__.splitlines()[0])
    add_arguments(ap)
    return run(ap.parse_args(argv))
