"""Independent references for the hard cases, written here from the method's definition.

Nothing in this module calls the code under test except to run it: the finite-volume
Laplacian of a uniform box, the PCM deposit with the documented ownership rule, the implicit
Euler / Crank-Nicolson / explicit Euler steps and the exact Gaussian with wall images are
re-implemented with numpy and scipy from the method's equations and the README.
"""

from __future__ import annotations

import glob
import os
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

import diffagg
from diffagg.reference.box import Box, gaussian_box
from openfoam._helpers import ALPHA, F, U, aggregate_dict, conservation, random_particles, rel_diff

__all__ = [
    "ALPHA",
    "Box",
    "F",
    "U",
    "aggregate_dict",
    "alpha_summary",
    "clean_outputs",
    "conservation",
    "fails",
    "field_stats",
    "gaussian_box",
    "nothing_written",
    "random_particles",
    "rel_diff",
    "run_utility",
    "tight_solver",
]


def tight_solver(tolerance: float = 1e-14, max_iter: int = 2000) -> dict[str, Any]:
    return {
        "solver": "PCG",
        "preconditioner": "DIC",
        "tolerance": tolerance,
        "relTol": 0,
        "maxIter": max_iter,
    }


def alpha_summary(summary: dict[str, Any]) -> dict[str, Any]:
    return summary["fields"][ALPHA]


def field_stats(case: Path, time: str = "0", name: str = ALPHA) -> dict[str, float]:
    """min, max, negative cells / fraction / volume of a written field, from the file."""
    a = diffagg.read_field(case, time, name)
    V = diffagg.cell_volumes(case)
    neg = a < 0
    return {
        "min": float(a.min()),
        "max": float(a.max()),
        "negCells": int(neg.sum()),
        "negFraction": float(neg.mean()),
        "negVolume": float(-(a[neg] * V[neg]).sum()),
    }


def nothing_written(case: Path) -> None:
    """No output field, summary or temporary folder anywhere in the case."""
    assert not glob.glob(str(case / "**" / "*.particles"), recursive=True)
    assert not (case / "postProcessing").exists()
    assert not list(case.glob("**/diffusionAggregate.tmp"))
    assert not list(case.glob("**/*.tmp"))


def clean_outputs(case: Path) -> None:
    """Remove what earlier runs wrote (fields, summaries, processor folders)."""
    import shutil

    for f in glob.glob(str(case / "**" / "*.particles"), recursive=True):
        Path(f).unlink()
    for d in [case / "postProcessing", *case.glob("processor*")]:
        shutil.rmtree(d, ignore_errors=True)


def fails(case: Path, *phrases: str, nprocs: int = 1) -> str:
    """Run, expect a FoamError whose text holds every phrase, and nothing written."""
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case, nprocs=nprocs)
    text = str(info.value)
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in error:\n{text}"
    assert info.value.returncode not in (None, 0)
    nothing_written(case)
    return text


def run_utility(
    case: Path, args: Sequence[str] = (), timeout: float = 60, log: Path | None = None
) -> subprocess.CompletedProcess[bytes]:
    """diffusionAggregate called directly (no runner, no shell); its output kept as bytes."""
    env = dict(os.environ)
    env.update(diffagg.apply_foam_environment())
    result = subprocess.run(
        ["diffusionAggregate", "-case", str(case), *args],
        capture_output=True,
        timeout=timeout,
        env=env,
        check=False,
    )
    if log is not None:
        log.write_bytes(result.stdout + result.stderr)
    return result
