"""Scene and comparison helpers shared by the utility's tests."""

from __future__ import annotations

import gzip
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

import diffagg
from diffagg._clouds import random_particles  # noqa: F401 -- the tests import it from here

ALPHA, U, F = "alpha.particles", "U.particles", "F.particles"

ROOT = Path(__file__).resolve().parents[2]
#: Case 4 (diffusionDPMFoam's bed) and its particles' diameter [m]
CASE4 = ROOT / "cases" / "case4-fluidization"
DP = 2.5e-3


def solver_env() -> dict[str, str]:
    """The OpenFOAM environment with this checkout's solver and library first."""
    env = dict(os.environ)
    plat = ROOT / "platforms" / env.get("WM_OPTIONS", "linux64GccDPInt32Opt")
    env["PATH"] = f"{plat / 'bin'}:{env.get('PATH', '')}"
    env["LD_LIBRARY_PATH"] = f"{plat / 'lib'}:{env.get('LD_LIBRARY_PATH', '')}"
    return env


def run_logged(cmd: list[str], cwd: Path, log: str) -> None:
    """Run ``cmd`` in ``cwd`` with :func:`solver_env`, its output in ``cwd/log``; must succeed."""
    with open(cwd / log, "w") as f:
        r = subprocess.run(
            cmd, check=False, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=solver_env()
        )
    assert r.returncode == 0, f"{' '.join(cmd)} failed, see {cwd / log}"


def box_case(
    case: Path,
    n: tuple[int, int, int] = (10, 10, 10),
    lengths: tuple[float, float, float] = (0.01, 0.01, 0.01),
    **mesh_kw: Any,
) -> Path:
    """A box mesh with walls, plus the dictionaries a run needs."""
    diffagg.box_mesh(case, n=n, lengths=lengths, **mesh_kw)
    return case


def aggregate_dict(case: Path, absolute: float | None = None, **entries: Any) -> None:
    """diffusionAggregateDict: the plain configuration (diffagg.AggregateSettings.plain: PCM
    seeding, implicit Euler, a tight solver) with ``entries`` on top; ``absolute``: the
    bandwidth in metres.

    The configuration whose properties (exact adjointness, equality with laplacianFoam) these
    tests pin; the defaults are tested apart.
    """
    diffagg.write_aggregate_dict(case, diffagg.AggregateSettings.plain(absolute, **entries))


def conservation(case: Path, p: dict[str, np.ndarray], time: str = "0") -> dict[str, float]:
    """Relative conservation errors from both sides: particle sums vs cell integrals."""
    V = diffagg.cell_volumes(case)
    vp = np.pi / 6 * p["diameters"] ** 3
    alpha = diffagg.read_field(case, time, ALPHA)
    out = {"alpha": abs(alpha @ V - vp.sum()) / vp.sum()}
    if (case / time / U).is_file():
        mom_p = (vp[:, None] * p["velocities"]).sum(axis=0)
        mom_c = ((alpha * V)[:, None] * diffagg.read_field(case, time, U)).sum(axis=0)
        scale = (vp * np.linalg.norm(p["velocities"], axis=1)).sum()
        out["momentum"] = float(np.linalg.norm(mom_c - mom_p) / scale)
    if (case / time / F).is_file():
        f_c = (V[:, None] * diffagg.read_field(case, time, F)).sum(axis=0)
        f_p = -p["forces"].sum(axis=0)
        out["force"] = float(np.linalg.norm(f_c - f_p) / np.abs(p["forces"]).sum())
    return out


def rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b|."""
    return float(np.abs(a - b).max() / np.abs(b).max())


TUTORIALS = Path("/usr/share/doc/openfoam-examples/examples/lagrangian")


def tutorial_case(
    source: Path,
    case: Path,
    end: str,
    write: str,
    binary: bool = False,
    functions: str = "",
) -> Path:
    """A copy of an openfoam-examples lagrangian tutorial meshed, to run with time steps of
    2e-5 s to ``end``, written every ``write`` (binary if asked), with a ``functions`` block."""
    shutil.copytree(source, case)
    for packed in (case / "constant").glob("*.gz"):
        packed.with_suffix("").write_bytes(gzip.decompress(packed.read_bytes()))
        packed.unlink()
    control = case / "system" / "controlDict"
    values = {"endTime": end, "deltaT": "2e-05", "writeInterval": write}
    if binary:
        values["writeFormat"] = "binary"
    lines = []
    for line in control.read_text().splitlines():
        key = line.split(maxsplit=1)[0] if line.strip() else ""
        lines.append(f"{key} {values[key]};" if key in values else line)
    control.write_text("\n".join(lines) + "\n" + functions)
    diffagg.run_application(case, "blockMesh")
    return case
