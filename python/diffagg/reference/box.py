"""The utility's scheme on a uniform box, re-implemented independently for the hard cases
(tests/hard, cases/stress): the ownership rule, the PCM deposit, the finite-volume Laplacian and
its time steps (:class:`Box`); the exact Gaussian with a fixed number of mirror / periodic
images, as cell averages on a tensor grid (:func:`gaussian_box`) and as point values on any mesh
(:func:`gaussian_at`); the 1D finite-volume scheme along a rod (:func:`fv_1d`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.special import ndtr

from .._awkward_meshes import Domain
from .._meshes import box_mesh

__all__ = ["NUDGE", "Box", "fv_1d", "gaussian_at", "gaussian_box"]

# The generic nudge direction of cellLocator (README, "Ownership rule")
NUDGE = np.array([1.0, 0.7548776662466927, 0.5698402909980532])
NUDGE /= np.linalg.norm(NUDGE)
SIGNS = [
    (1, 1, 1), (-1, -1, -1), (1, 1, -1), (-1, -1, 1),
    (1, -1, 1), (-1, 1, -1), (-1, 1, 1), (1, -1, -1), (0, 0, 0),
]  # fmt: skip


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
        box_mesh(case, n=tuple(int(v) for v in self.n), patches=patches,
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


def gaussian_at(points, xp, vp, sigma, domain: Domain, images: int = 2) -> np.ndarray:
    """sum_p V_p N(x_p, sigma^2) at points, mirrored at walls / repeated across periodic axes."""
    density = np.ones((len(points), len(xp)))
    for ax in range(3):
        lo, hi, mode = domain.lo[ax], domain.hi[ax], domain.modes[ax]
        c = xp[:, ax][:, None]
        if mode == "wall":
            shifts = 2 * (hi - lo) * np.arange(-images, images + 1)
            centres = [c + shifts, 2 * lo - c + shifts]
        elif mode == "periodic":
            centres = [c + (hi - lo) * np.arange(-images, images + 1)]
        else:
            centres = [c]
        g = sum(
            np.exp(-((points[:, ax][:, None, None] - cc[None]) ** 2) / (2 * sigma**2)).sum(axis=2)
            for cc in centres
        )
        density *= g / (np.sqrt(2 * np.pi) * sigma)
    return density @ vp


def fv_1d(x_edges: np.ndarray, phi: np.ndarray, D: float, n_steps: int) -> np.ndarray:
    """N backward-Euler steps of the 1D finite-volume diffusion with zero-flux ends."""
    dx = np.diff(x_edges)
    xc = 0.5 * (x_edges[1:] + x_edges[:-1])
    c = D / np.diff(xc)  # face coefficient per unit area
    n = len(dx)
    main = np.zeros(n)
    main[:-1] += c
    main[1:] += c
    A = sp.diags([-main, c, c], [0, 1, -1], format="csc")
    L = sp.diags(1 / dx) @ A
    M = (sp.identity(n, format="csc") - L / n_steps).tocsc()
    lu = spla.splu(M)
    for _ in range(n_steps):
        phi = lu.solve(phi)
    return phi
