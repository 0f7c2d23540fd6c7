"""Scenes for diffusionLammpsFoam's tests: the tutorial case cases/lammps-settling copied and
resized, with the test's own LAMMPS input script."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

import diffagg

from ._helpers import ROOT, run_logged, solver_env

TUTORIAL = ROOT / "cases" / "lammps-settling"
SOLVER = "diffusionLammpsFoam"
NUM = r"([-+0-9.eE]+)"

#: the LAMMPS lines every scene starts with (SI units, spheres, a closed box)
HEAD = """units si
atom_style sphere
dimension 3
boundary f f f
newton off
comm_modify vel yes
region box block {x0} {x1} {y0} {y1} {z0} {z1} units box
create_box 1 box
"""


def _set(path: Path, key: str, value: str) -> None:
    """Set ``key value;`` in an OpenFOAM dictionary file (the key must be there)."""
    text = path.read_text()
    new, n = re.subn(rf"(?m)^(\s*){re.escape(key)}\s+[^;]*;", rf"\g<1>{key} {value};", text)
    assert n == 1, (path, key)
    path.write_text(new)


def block_mesh(
    case: Path, n: tuple[int, int, int], lengths: tuple[float, float, float], patches: str = ""
) -> None:
    """A box from the origin with one ``walls`` patch, or the ``patches`` block given."""
    lx, ly, lz = lengths
    if not patches:
        patches = """walls { type wall; faces ((0 3 2 1) (4 5 6 7) (0 4 7 3) (1 2 6 5) (0 1 5 4)
            (3 7 6 2)); }"""
    text = (case / "system" / "blockMeshDict").read_text()
    head = text[: text.index("scale")]
    (case / "system" / "blockMeshDict").write_text(
        head
        + f"""scale 1;
vertices ((0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0)
    (0 0 {lz}) ({lx} 0 {lz}) ({lx} {ly} {lz}) (0 {ly} {lz}));
blocks (hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1));
boundary ({patches});
"""
    )


def make_case(
    case: Path,
    script: str,
    n: tuple[int, int, int] = (2, 2, 8),
    lengths: tuple[float, float, float] = (0.01, 0.01, 0.04),
    end: float = 0.002,
    dt: float = 1e-4,
    write: int = 10,
    nu: float = 1e-5,
    rho: float = 1000.0,
    coupling: dict[str, Any] | None = None,
    aggregate: dict[str, Any] | None = None,
    g: tuple[float, float, float] = (0, 0, -9.81),
    patches: str = "",
) -> Path:
    """The tutorial case resized, with ``script`` (after :data:`HEAD`) as in.settling."""
    shutil.copytree(TUTORIAL, case)
    shutil.rmtree(case / "0", ignore_errors=True)
    shutil.copytree(case / "0.orig", case / "0")
    block_mesh(case, n, lengths, patches)
    control = case / "system" / "controlDict"
    _set(control, "endTime", f"{end:.12g}")
    _set(control, "deltaT", f"{dt:.12g}")
    _set(control, "writeInterval", str(write))
    _set(case / "constant" / "transportProperties", "nu", f"{nu:.12g}")
    _set(case / "constant" / "transportProperties", "rho.water", f"{rho:.12g}")
    _set(case / "constant" / "g", "value", "({} {} {})".format(*g))
    for key, value in (coupling or {}).items():
        _set(case / "constant" / "lammpsCouplingDict", key, str(value))
    if aggregate is not None:
        settings = diffagg.AggregateSettings.from_entries(aggregate)
        diffagg.write_aggregate_dict(case, settings, folder="constant")
    box = {"x0": 0, "y0": 0, "z0": 0, "x1": lengths[0], "y1": lengths[1], "z1": lengths[2]}
    (case / "in.settling").write_text(HEAD.format(**box) + script)
    return case


def run(case: Path, nprocs: int = 1, mesh: bool = True) -> Path:
    """blockMesh (unless ``mesh`` is false), then the solver on 1 or ``nprocs`` ranks (after
    decomposePar); must succeed."""
    if mesh:
        run_logged(["blockMesh"], case, "log.blockMesh")
    if nprocs > 1:
        _set(case / "system" / "decomposeParDict", "numberOfSubdomains", str(nprocs))
        run_logged(["decomposePar"], case, "log.decomposePar")
        run_logged(
            [
                "mpirun",
                "-np",
                str(nprocs),
                "-x",
                "PATH",
                "-x",
                "LD_LIBRARY_PATH",
                SOLVER,
                "-parallel",
            ],
            case,
            f"log.{SOLVER}",
        )
    else:
        run_logged([SOLVER], case, f"log.{SOLVER}")
    return case


def run_failing(case: Path) -> subprocess.CompletedProcess[str]:
    """blockMesh, then the solver expected to fail: its completed process (output merged)."""
    run_logged(["blockMesh"], case, "log.blockMesh")
    return subprocess.run(
        [SOLVER], cwd=case, env=solver_env(), capture_output=True, text=True, check=False
    )


def log_values(case: Path) -> dict[str, np.ndarray]:
    """Per-step balances of the solver's log."""
    text = (case / f"log.{SOLVER}").read_text()
    return {
        "momentum": np.array(
            [float(m) for m in re.findall(rf"aggregation Su: .* relError {NUM} ", text)]
        ),
        "power": np.array([float(m) for m in re.findall(rf"relDifference {NUM}", text)]),
        "theta": np.array(
            [float(m) for m in re.findall(rf"aggregation theta: .* relError {NUM} ", text)]
        ),
    }


def read_dump(path: Path) -> dict[int, np.ndarray]:
    """A LAMMPS custom dump (id x y z vx vy vz ...): per timestep, the rows sorted by id."""
    frames: dict[int, np.ndarray] = {}
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i].startswith("ITEM: TIMESTEP"), lines[i]
        step = int(lines[i + 1])
        natoms = int(lines[i + 3])
        rows = np.array([[float(v) for v in ln.split()] for ln in lines[i + 9 : i + 9 + natoms]])
        frames[step] = rows[np.argsort(rows[:, 0])]
        i += 9 + natoms
    return frames
