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

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.special import ndtr

import diffagg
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

# The generic nudge direction of cellLocator (README, "Ownership rule")
NUDGE = np.array([1.0, 0.7548776662466927, 0.5698402909980532])
NUDGE /= np.linalg.norm(NUDGE)
SIGNS = [
    (1, 1, 1), (-1, -1, -1), (1, 1, -1), (-1, -1, 1),
    (1, -1, 1), (-1, 1, -1), (-1, 1, 1), (1, -1, -1), (0, 0, 0),
]  # fmt: skip


def tight_solver(tolerance: float = 1e-14, max_iter: int = 2000) -> dict[str, Any]:
    return {
        "solver": "PCG",
        "preconditioner": "DIC",
        "tolerance": tolerance,
        "relTol": 0,
        "maxIter": max_iter,
    }


class Box:
    """A uniform blockMesh box: cell indexing (x fastest), PCM deposit, FV Laplacian, steps."""

    def __init__(
        self,
        n: Sequence[int],
        lengths: Sequence[float],
        origin: Sequence[float] = (0.0, 0.0, 0.0),
        cyclic: Sequence[bool] = (False, False, False),
    ) -> None:
        self.n = np.array(n, dtype=int)
        self.lengths = np.array(lengths, dtype=float)
        self.origin = np.array(origin, dtype=float)
        self.cyclic = tuple(bool(c) for c in cyclic)
        self.dx = self.lengths / self.n
        self.n_cells = int(np.prod(self.n))
        self.volume = float(np.prod(self.dx))

    def mesh(self, case: Path) -> Path:
        patches = ["cyclic" if c else "wall" for c in self.cyclic]
        diffagg.box_mesh(case, n=tuple(int(v) for v in self.n), patches=patches,
                         lengths=tuple(float(v) for v in self.lengths),
                         origin=tuple(float(v) for v in self.origin))  # fmt: skip
        return case

    def index(self, ijk: np.ndarray) -> np.ndarray:
        return ijk[:, 0] + self.n[0] * (ijk[:, 1] + self.n[1] * ijk[:, 2])

    def owner(self, positions: np.ndarray) -> np.ndarray:
        """Host cell of every point by the README's ownership rule (-1: outside)."""
        x = np.asarray(positions, dtype=float)
        h = 1e-9 * np.linalg.norm(self.lengths)
        cells = np.full(len(x), -1)
        todo = np.arange(len(x))
        for s in SIGNS:
            if not todo.size:
                break
            p = x[todo] + h * np.array(s) * NUDGE
            rel = (p - self.origin) / self.dx
            inside = np.all((p >= self.origin) & (p <= self.origin + self.lengths), axis=1)
            ijk = np.minimum(np.floor(rel).astype(int), self.n - 1)
            cells[todo[inside]] = self.index(ijk[inside])
            todo = todo[~inside]
        return cells

    def pcm(self, positions: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Particle-centroid deposit of q (per particle) divided by the cell volume."""
        cells = self.owner(positions)
        assert (cells >= 0).all(), "reference: a particle is outside the box"
        return np.bincount(cells, weights=q, minlength=self.n_cells) / self.volume

    def laplacian(self, D: float) -> sp.csr_matrix:
        """The FV Laplacian per unit volume, zero flux at walls, periodic across cyclics."""
        rows, cols, vals = [], [], []
        ids = np.arange(self.n_cells).reshape(self.n[2], self.n[1], self.n[0])
        for axis in range(3):
            a = 2 - axis  # numpy axis of x, y, z in ids[z, y, x]
            c = D / self.dx[axis] ** 2
            lo = np.take(ids, np.arange(self.n[axis] - 1), axis=a).ravel()
            hi = np.take(ids, np.arange(1, self.n[axis]), axis=a).ravel()
            if self.cyclic[axis] and self.n[axis] > 1:
                lo = np.r_[lo, np.take(ids, [self.n[axis] - 1], axis=a).ravel()]
                hi = np.r_[hi, np.take(ids, [0], axis=a).ravel()]
            for i, j in ((lo, hi), (hi, lo)):
                rows += [i, i]
                cols += [j, i]
                vals += [np.full(i.size, c), np.full(i.size, -c)]
        return sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(self.n_cells, self.n_cells),
        )

    def smooth(self, phi: np.ndarray, D: float, scheme: str, n_steps: int) -> np.ndarray:
        """``implicitEuler`` / ``crankNicolson`` / ``explicitEuler`` to tau = 1."""
        L = self.laplacian(D)
        eye = sp.identity(self.n_cells, format="csc")
        dt = 1.0 / n_steps
        phi = np.array(phi, dtype=float)
        if scheme == "explicitEuler":
            for _ in range(n_steps):
                phi = phi + dt * (L @ phi)
            return phi
        theta = {"implicitEuler": 1.0, "crankNicolson": 0.5}[scheme]
        lu = spla.splu((eye - theta * dt * L).tocsc())
        for _ in range(n_steps):
            phi = lu.solve(phi + (1 - theta) * dt * (L @ phi))
        return phi


def gaussian_box(
    positions: np.ndarray,
    volumes: np.ndarray,
    edges: Sequence[np.ndarray],
    sigma: float,
    walls: bool = True,
    images: int = 2,
) -> np.ndarray:
    """Exact cell averages of sum_p V_p N(x_p, sigma^2 I) on a tensor grid of cell edges, with
    the mirror images of zero-flux walls (or none). Cells x fastest."""
    weights = []
    for axis, e in enumerate(edges):
        e = np.asarray(e, dtype=float)
        lo, length = e[0], e[-1] - e[0]
        x = positions[:, axis] - lo
        centres = [x[:, None]]
        if walls:
            shifts = 2 * length * np.arange(-images, images + 1)
            centres = [x[:, None] + shifts, -x[:, None] + shifts]
        w = 0.0
        for c in centres:
            cdf = ndtr(((e - lo)[None, None, :] - c[:, :, None]) / sigma)
            w = w + np.diff(cdf, axis=2).sum(axis=1)
        weights.append(w)
    wx, wy, wz = weights
    widths = [np.diff(np.asarray(e, dtype=float)) for e in edges]
    cell_vol = np.einsum("k,j,i->kji", widths[2], widths[1], widths[0])
    field = np.einsum("p,pi,pj,pk->kji", volumes, wx, wy, wz) / cell_vol
    return field.ravel()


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
