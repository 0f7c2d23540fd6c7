"""Speed against error: every aggregation method on one Pareto chart, and the speed targets.

Run ``python3 -m diffagg.bench [--quick]`` (or ``diffagg bench``). It builds a fixed set of
scenes, runs every method on them in one go, computes each result's L2 error against the exact
reference, prints a table and the speed targets (measured ratio, PASS/FAIL), and writes
``docs/benchmarks.md`` and ``docs/benchmarks-pareto.png``.

Scenes (all with walls on every side, particles of one diameter ``d_p``, random positions,
mean solid fraction 0.3):

* ``box32``, ``box64``, ``box128``: blockMesh cubes of 32^3, 64^3, 128^3 cells, ``dx = d_p``;
* ``tet``: a gmsh tetrahedral cube (about 10^6 cells in the full set) whose mean cell volume is
  ``d_p^3``.

Rows (``--quick`` runs a subset on ``box32``/``box64`` only):

* the utility with every seeding/smoothing model it has (probed from its own error message),
  ``N`` from 1 to 64, and the solver routes (matrix reuse, tolerance, PCG/DIC or GAMG);
* the SediFoam-style peer baseline: implicit Euler, ``N = 6``, every component solved on its own,
  PCG/DIC at 1e-10, matrix re-assembled for every solve (``reuseMatrix false``);
* direct Gaussian kernel summation (the utility's ``gaussianKernel`` seeding, no smoothing);
* the hand-made pipeline: numpy PCM, ``write_vol_field``, ``laplacianFoam`` for ``N`` steps
  (one run per component), read back -- timed as whole processes;
* ``scipy.ndimage.gaussian_filter`` on the PCM field (context: Cartesian grids only, serial).

Definitions
-----------
Error
    Relative, volume-weighted L2 error ``||f - f_ref|| / ||f_ref||`` of the cell field against
    the exact cell average of the Gaussian kernel field (variance ``b^2/2`` per axis) of the
    true particle positions, with mirror images at the walls. ``eps`` is the solid fraction;
    ``max`` is the largest of the errors of ``eps``, ``eps u_s`` (the smoothed momentum, i.e.
    ``alpha * U``) and ``F`` when all three are computed.
Exact reference on boxes
    Separable: ``sum_p w_p f_x(x_p) f_y(y_p) f_z(z_p)`` with ``f`` the 1D cell fractions (erf
    differences, all images). The dependence of ``f`` on the particle's offset inside its cell
    is interpolated at ``M`` Chebyshev nodes (``M`` chosen so that the 1D interpolation error is
    below 1e-6 of the largest fraction), which turns the sum over particles into dense matrix
    products: exact to ~1e-6 relative, ~10^3 times below the errors measured.
Exact reference on the tet mesh
    The same separable sum for point values on a Cartesian grid of spacing ``d_p / 2``
    (cubic-spline interpolated, mirror symmetric at the walls), averaged over every tetrahedron
    with a 27-point degree-3 rule (``eps`` only).
Times
    ``wall`` is the wall time of the whole process (``mpirun`` included); ``read``, ``locate``,
    ``seed``, ``smooth``, ``write`` come from the utility's summary; ``aggregation`` is
    ``seed + smooth`` (kernel: its seeding; scipy: PCM + filter; pipeline: the laplacianFoam
    processes). Peak RSS is the largest resident set of the process tree (``wait4``).
Byte model of one PCG/DIC iteration on an LDU matrix
    Minimum traffic per cell, each array streamed once per loop, neighbour gathers hit in cache,
    no write-allocate, ``f`` = internal faces per cell (3 on a hex box, 2 on tets); per face
    ``upper`` (8 B) + ``lowerAddr`` + ``upperAddr`` (4 + 4 B). Amul: diag, x, y + f faces
    = 24 + 16 f. DIC: ``wA = rD rA`` (24) + forward and backward face sweeps (each 16 f + 24)
    = 72 + 32 f. PCG vector work: two dot products (32), ``pA = wA + beta pA`` (24),
    ``psi += alpha pA`` and ``rA -= alpha wA`` (48), residual norm (8) = 112.
    Total ``208 + 48 f`` bytes per cell per iteration (352 B on a hex box). Assembly, the
    initial residual and the conservation correction are not counted, so the bandwidth quoted
    is a lower bound of the traffic really moved.

    One explicit Euler step (the Laplacian in flux form from the matrix coefficients, then
    ``x += w lap``): the face loop (16 f, ``lap`` updated in cache) and the update reading
    ``lap``, ``w`` and ``x`` and writing ``x`` and ``lap = 0`` (40): ``40 + 16 f`` bytes per
    cell per step (88 B on a hex box).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._case import (
    write_aggregate_dict,
    write_control_dict,
    write_decompose_par_dict,
    write_dictionary,
    write_fv_schemes,
    write_fv_solution,
)
from ._cloud import read_cloud, write_cloud
from ._env import foam_environment
from ._exceptions import DiffaggError, FoamError
from ._foamio import read_field_list, read_vol_field, write_vol_field
from ._runner import UTILITY, cell_volumes, read_summary, run_aggregate, run_application
from ._scenes import box_mesh, random_cloud, tet_mesh

__all__ = [
    "Row",
    "Scene",
    "build_box",
    "build_tet",
    "exact_box_reference",
    "explicit_step_bytes_per_cell",
    "main",
    "pcg_dic_bytes_per_cell",
    "relative_l2",
    "separable_gaussian",
    "stream_triad",
]

Array = npt.NDArray[np.float64]

#: particle diameter (m); the box cells are d_p wide
D_P = 1e-3
#: mean solid volume fraction of every scene
ALPHA_MEAN = 0.30
#: random seed of the clouds
SEED = 1
#: mean particle velocity (m/s) and force (N) of the clouds, plus N(0, 1) x the scales below
U_MEAN, U_SCALE = np.array([0.1, 0.0, -0.05]), 0.05
F_MEAN, F_SCALE = np.array([0.0, 0.0, 2e-6]), 1e-6
#: 1D interpolation tolerance of the exact reference (relative to the largest cell fraction)
REFERENCE_TOL = 1e-6
#: images of the Gaussian farther than this many sigma from the domain are dropped
_REACH = 10.0
_SQRT2 = math.sqrt(2.0)
#: internal faces per cell of a PCG/DIC byte model on a hex box
HEX_FACES_PER_CELL = 3.0
ALPHA, MOMENTUM, FORCE = "alpha.particles", "U.particles", "F.particles"
#: "equal error": within this relative margin of the baseline's error (three digits)
EQUAL_ERROR = 1e-3
#: loosest solver tolerance a route may have to be chosen as the fastest: looser solves are
#: measured and shown, but their answer depends on how far the solver got (IE N = 1 at 1e-2
#: is tens of per cent off), so they are not a setting to recommend
LOOSEST_TOLERANCE = 1e-3


# --------------------------------------------------------------------------------------------
# Exact reference: separable Gaussian with mirror images, Chebyshev-interpolated offsets
# --------------------------------------------------------------------------------------------


def _axis_factor(x: Array, grid: Array, sigma: float, length: float, kind: str) -> Array:
    """``(P, n)`` 1D factors of particles at ``x`` with wall images on ``[0, length]``.

    ``kind`` ``"cells"``: ``grid`` holds ``n + 1`` edges and the factor is the fraction of the
    particle's Gaussian (plus images) in each cell. ``"points"``: ``grid`` holds ``n`` points
    and the factor is the 1D density there.
    """
    x = np.asarray(x, dtype=np.float64)
    m = math.ceil(_REACH * sigma / length) + 1
    n = grid.size - 1 if kind == "cells" else grid.size
    out = np.zeros((x.size, n))
    for k in range(-m, m + 1):
        for sign in (1.0, -1.0):
            img = 2 * k * length + sign * x
            near = np.flatnonzero((img > -_REACH * sigma) & (img < length + _REACH * sigma))
            if near.size == 0:
                continue
            z = (grid[None, :] - img[near, None]) / sigma
            if kind == "cells":
                from scipy.special import erf

                val = 0.5 * np.diff(erf(z / _SQRT2), axis=1)
            else:
                val = np.exp(-0.5 * z * z) / (sigma * math.sqrt(2 * math.pi))
            if near.size == x.size:
                out += val
            else:
                out[near] += val
    return out


def _chebyshev_nodes(m: int) -> Array:
    """Chebyshev points of the first kind on ``[0, 1]``."""
    return (1 - np.cos((2 * np.arange(m) + 1) * np.pi / (2 * m))) / 2


def _lagrange(s: Array, nodes: Array) -> Array:
    """``(P, M)`` Lagrange basis polynomials of ``nodes`` at ``s``."""
    out = np.ones((s.size, nodes.size))
    for m in range(nodes.size):
        for k in range(nodes.size):
            if k != m:
                out[:, m] *= (s - nodes[k]) / (nodes[m] - nodes[k])
    return out


def interpolation_order(sigma_over_h: float, tol: float = REFERENCE_TOL) -> int:
    """Smallest number of Chebyshev nodes that interpolates a particle's 1D cell fractions,
    as functions of its offset inside its cell, to ``tol`` of the largest fraction."""
    edges = np.arange(-int(12 * sigma_over_h) - 2, int(12 * sigma_over_h) + 3, dtype=float)
    s = np.linspace(0, 1, 201)

    def frac(offset: Array) -> Array:
        return np.diff(_ndtr((edges[None, :] - offset[:, None]) / sigma_over_h), axis=1)

    exact = frac(s)
    for m in range(3, 17):
        nodes = _chebyshev_nodes(m)
        if np.abs(_lagrange(s, nodes) @ frac(nodes) - exact).max() <= tol * exact.max():
            return m
    return 16


def _ndtr(z: Array) -> Array:
    from scipy.special import ndtr

    return ndtr(z)


def separable_gaussian(
    positions: npt.ArrayLike,
    weights: npt.ArrayLike,
    sigma: float,
    lengths: Sequence[float],
    bins: Sequence[int],
    grids: Sequence[Array],
    kind: str = "cells",
    order: int | None = None,
    group: int = 16,
) -> Array:
    """``sum_p w_pc g_x(x_p) g_y(y_p) g_z(z_p)`` on a Cartesian output grid, for a box with walls.

    Parameters
    ----------
    positions
        ``(P, 3)`` particle positions in ``[0, L]^3``.
    weights
        ``(P,)`` or ``(P, C)`` amounts.
    sigma
        Standard deviation of the Gaussian per axis.
    lengths
        Box size per axis (lowest corner at the origin).
    bins
        Interpolation bins per axis (particle offsets are interpolated inside these).
    grids
        Output grid per axis: cell edges (``kind="cells"``) or points (``"points"``).
    kind
        ``"cells"``: cell fractions (divide by the cell volume for a density); ``"points"``:
        point densities.
    order
        Chebyshev nodes per bin; default from :func:`interpolation_order`.
    group
        z-bins contracted per matrix product (memory against speed).

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz, C)``.
    """
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    w = np.asarray(weights, dtype=np.float64)
    w = np.broadcast_to(w[:, None] if w.ndim == 1 else w, (len(x), w.shape[1] if w.ndim > 1 else 1))
    n_comp = w.shape[1]
    lengths_a = np.asarray(lengths, dtype=np.float64)
    nb = np.asarray(bins, dtype=int)
    hb = lengths_a / nb
    m = order if order is not None else interpolation_order(sigma / float(hb.min()))
    nodes = _chebyshev_nodes(m)
    host = np.clip((x // hb).astype(int), 0, nb - 1)
    offset = np.clip(x / hb - host, 0.0, 1.0)
    # G[a][m, h, j]: factor at output j of a particle at node m of bin h, along axis a
    g_axes = []
    for a in range(3):
        pos = (np.arange(nb[a])[None, :] + nodes[:, None]) * hb[a]
        g_axes.append(
            _axis_factor(pos.ravel(), grids[a], sigma, lengths_a[a], kind).reshape(m, nb[a], -1)
        )
    gx, gy, gz = g_axes
    nx, ny, nz = gx.shape[2], gy.shape[2], gz.shape[2]
    gy_t = gy.transpose(1, 0, 2).reshape(nb[1] * m, ny)  # ((hy, m2), j)
    out = np.zeros((nz, nx * n_comp * ny))
    order_p = np.lexsort((host[:, 1], host[:, 2]))
    hz_sorted = host[order_p, 2]
    slab = np.searchsorted(hz_sorted, np.arange(nb[2] + 1))
    buf = np.zeros((group, m, nx * n_comp * ny))
    for g0 in range(0, nb[2], group):
        g1 = min(g0 + group, nb[2])
        buf[:] = 0.0
        for k in range(g0, g1):
            idx = order_p[slab[k] : slab[k + 1]]
            if idx.size == 0:
                continue
            lx, ly, lz = (_lagrange(offset[idx, a], nodes) for a in range(3))
            # x factors interpolated from the nodes of each particle's x bin: (P, nx)
            fx = np.einsum("pm,mpi->pi", lx, gx[:, host[idx, 0], :])
            # B[p, m3, c, m2]
            b = lz[:, :, None, None] * w[idx][:, None, :, None] * ly[:, None, None, :]
            cols = host[idx, 1]
            counts = np.bincount(cols, minlength=nb[1])
            start = np.concatenate([[0], np.cumsum(counts)[:-1]])
            slot = np.arange(idx.size) - np.repeat(start, counts)
            pmax = int(counts.max())
            fp = np.zeros((nb[1], nx, pmax))
            fp[cols, :, slot] = fx
            bp = np.zeros((nb[1], pmax, m * n_comp * m))
            bp[cols, slot] = b.reshape(idx.size, -1)
            a1 = np.matmul(fp, bp)  # (hy, i, (m3 c m2))
            a1 = (
                a1.reshape(nb[1], nx, m, n_comp, m)
                .transpose(1, 2, 3, 0, 4)
                .reshape(nx * m * n_comp, nb[1] * m)
            )
            a2 = a1 @ gy_t  # ((i m3 c), j)
            buf[k - g0] = a2.reshape(nx, m, n_comp * ny).transpose(1, 0, 2).reshape(m, -1)
        gzk = gz[:, g0:g1, :].transpose(2, 1, 0).reshape(nz, (g1 - g0) * m)
        out += gzk @ buf[: g1 - g0].reshape((g1 - g0) * m, -1)
    return out.reshape(nz, nx, n_comp, ny).transpose(1, 3, 0, 2)


def exact_box_reference(
    positions: npt.ArrayLike, weights: npt.ArrayLike, bandwidth: float, n: int, length: float
) -> Array:
    """Exact cell-averaged Gaussian densities on an ``n^3`` box with walls, blockMesh order.

    Parameters
    ----------
    positions
        ``(P, 3)`` positions in ``[0, length]^3``.
    weights
        ``(P,)`` or ``(P, C)`` amounts.
    bandwidth
        ``b`` (m): variance ``b^2/2`` per axis.
    n, length
        Cells per axis and box size (m).

    Returns
    -------
    numpy.ndarray
        ``(n^3, C)`` densities (amount per volume), cells numbered x fastest.
    """
    edges = np.linspace(0.0, length, n + 1)
    field = separable_gaussian(
        positions, weights, bandwidth / _SQRT2, [length] * 3, [n] * 3, [edges] * 3
    )
    n_comp = field.shape[3]
    return field.transpose(3, 2, 1, 0).reshape(n_comp, -1).T / (length / n) ** 3


def _tet_rule() -> tuple[Array, Array]:
    """27-point collapsed-Gauss rule on the unit tetrahedron: barycentric ``(q, 4)``, weights."""
    t, wt = np.polynomial.legendre.leggauss(3)
    t, wt = (t + 1) / 2, wt / 2
    u, v, w = (a.ravel() for a in np.meshgrid(t, t, t, indexing="ij"))
    wu, wv, ww = (a.ravel() for a in np.meshgrid(wt, wt, wt, indexing="ij"))
    weight = wu * wv * ww * u**2 * v * 6.0
    # x = p0 + u (p1 - p0) + u v (p2 - p1) + u v w (p3 - p2)
    bary = np.column_stack([1 - u, u * (1 - v), u * v * (1 - w), u * v * w])
    return bary, weight


def _tet_cells(case: Path) -> tuple[Array, npt.NDArray[np.int64]]:
    """``(n_cells, 4, 3)`` vertices of the cells of an all-tetrahedron mesh."""
    from .reference import read_poly_mesh

    points, faces, owner, neighbour = read_poly_mesh(case)
    tri = np.array([f[:3] for f in faces], dtype=np.int64)
    n_cells = int(max(owner.max(), neighbour.max())) + 1
    cell_of = np.concatenate([owner, neighbour])
    face_of = np.concatenate([np.arange(len(owner)), np.arange(len(neighbour))])
    order = np.argsort(cell_of, kind="stable")
    cell_of, face_of = cell_of[order], face_of[order]
    first = np.searchsorted(cell_of, np.arange(n_cells))
    f0, f1 = tri[face_of[first]], tri[face_of[first + 1]]
    # the fourth vertex: the one of the second face that the first face does not have
    fresh = ~(f1[:, :, None] == f0[:, None, :]).any(axis=2)
    extra = f1[np.arange(n_cells), fresh.argmax(axis=1)]
    verts = np.column_stack([f0, extra])
    return points[verts], verts


def exact_tet_reference(
    case: Path, positions: Array, weights: Array, bandwidth: float, length: float, d: float
) -> tuple[Array, Array]:
    """Cell averages of the exact Gaussian density on a tet mesh of the box ``[0, length]^3``.

    Point densities on a grid of spacing ``d / 2`` (separable sum), cubic-spline interpolated
    (mirror symmetric about the walls, where the exact field is even), integrated with a
    27-point rule over each tetrahedron.

    Returns
    -------
    averages, volumes
        ``(n_cells,)`` and the cell volumes of the tetrahedra.
    """
    from scipy.ndimage import map_coordinates, spline_filter

    n_grid = round(2 * length / d)
    points = np.linspace(0.0, length, n_grid + 1)
    n_bins = round(length / d)
    dens = separable_gaussian(
        positions, weights, bandwidth / _SQRT2, [length] * 3, [n_bins] * 3, [points] * 3, "points"
    )[..., 0]
    coeffs = spline_filter(dens, order=3, mode="mirror")
    tets, _ = _tet_cells(case)
    bary, weight = _tet_rule()
    vol = (
        np.abs(
            np.einsum(
                "ij,ij->i",
                np.cross(tets[:, 1] - tets[:, 0], tets[:, 2] - tets[:, 0]),
                tets[:, 3] - tets[:, 0],
            )
        )
        / 6.0
    )
    avg = np.zeros(len(tets))
    h = length / n_grid
    for start in range(0, len(tets), 100_000):
        t = tets[start : start + 100_000]
        q = np.einsum("qv,cvd->cqd", bary, t).reshape(-1, 3) / h
        vals = map_coordinates(coeffs, q.T, order=3, mode="mirror", prefilter=False)
        avg[start : start + len(t)] = vals.reshape(len(t), -1) @ weight / weight.sum()
    return avg, vol


def relative_l2(field: npt.ArrayLike, reference: npt.ArrayLike, volumes: npt.ArrayLike) -> float:
    """``sqrt(sum V |f - r|^2 / sum V |r|^2)`` (vector fields: over all components)."""
    f = np.asarray(field, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    v = np.asarray(volumes, dtype=np.float64)
    if f.ndim == 2:
        v = v[:, None]
    return float(np.sqrt(np.sum(v * (f - r) ** 2) / np.sum(v * r**2)))


# --------------------------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Scene:
    """A case with its cloud in memory and the exact references computed for it (cached)."""

    name: str
    kind: str  # "box" or "tet"
    case: Path
    length: float
    n: int  # cells per axis (box) or 0
    positions: Array
    diameters: Array
    velocities: Array
    forces: Array
    volumes: Array
    n_internal_faces: int
    build_time: float
    references: dict[tuple[float, int], Array] = dataclasses.field(default_factory=dict)
    reference_time: float = 0.0
    decomposed: int = 0

    @property
    def n_cells(self) -> int:
        return int(self.volumes.size)

    @property
    def n_particles(self) -> int:
        return int(self.diameters.size)

    @property
    def faces_per_cell(self) -> float:
        return self.n_internal_faces / self.n_cells

    def weights(self, n_comp: int) -> Array:
        """Seeded amounts: ``V_p`` (eps), ``V_p u`` (eps u_s), ``-f`` (F, on the fluid)."""
        vp = np.pi / 6 * self.diameters**3
        cols = [vp[:, None]]
        if n_comp > 1:
            cols += [vp[:, None] * self.velocities, -self.forces]
        return np.hstack(cols)

    def reference(self, bandwidth_rel: float, n_comp: int) -> Array:
        """``(n_cells, n_comp)`` exact densities for ``b = bandwidth_rel d_p`` (cached)."""
        for (b, c), ref in self.references.items():
            if b == bandwidth_rel and c >= n_comp:
                return ref[:, :n_comp]
        start = time.perf_counter()
        b = bandwidth_rel * D_P
        if self.kind == "box":
            ref = exact_box_reference(self.positions, self.weights(n_comp), b, self.n, self.length)
        else:
            avg, _ = exact_tet_reference(
                self.case, self.positions, self.weights(1), b, self.length, D_P
            )
            ref = avg[:, None]
        self.reference_time += time.perf_counter() - start
        self.references[(bandwidth_rel, ref.shape[1])] = ref
        return ref


def _cloud_arrays(n: int, length: float) -> tuple[Array, Array, Array, Array]:
    box = ((0.0, 0.0, 0.0), (length,) * 3)
    n_particles = round(ALPHA_MEAN * length**3 / (np.pi / 6 * D_P**3))
    positions, diameters = random_cloud(n_particles, box, D_P, seed=SEED + n)
    rng = np.random.default_rng(SEED + 1000 + n)
    velocities = U_MEAN + U_SCALE * rng.normal(size=(n_particles, 3))
    forces = F_MEAN + F_SCALE * rng.normal(size=(n_particles, 3))
    return positions, diameters, velocities, forces


def _prepare(case: Path) -> None:
    (case / "system").mkdir(parents=True, exist_ok=True)
    write_control_dict(case, binary=True)
    write_fv_schemes(case, laplacian="Gauss linear uncorrected")
    write_fv_solution(case)


def _n_internal_faces(case: Path) -> int:
    return int(read_field_list(case / "constant" / "polyMesh" / "neighbour").size)


def build_box(work: Path, n: int) -> Scene:
    """A ``n^3`` box with walls, ``dx = d_p``, and its cloud (built once, reused if present)."""
    case = work / f"box{n}"
    length = n * D_P
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        _prepare(case)
        box_mesh(case, (n, n, n), (length,) * 3, patches="wall")
    positions, diameters, velocities, forces = _cloud_arrays(n, length)
    write_cloud(case, positions, diameters, velocities, forces, binary=True)
    volumes = np.full(n**3, D_P**3)
    return Scene(
        f"box{n}",
        "box",
        case,
        length,
        n,
        positions,
        diameters,
        velocities,
        forces,
        volumes,
        _n_internal_faces(case),
        time.perf_counter() - start,
    )


def build_tet(work: Path, cells: float) -> Scene:
    """A tetrahedral cube of about ``cells`` cells, mean cell volume ``d_p^3``, and its cloud."""
    length = round(cells ** (1 / 3)) * D_P
    # gmsh's Delaunay gives ~4.6 tetrahedra per cell_size^3
    cell_size = length / (cells / 4.6) ** (1 / 3)
    case = work / f"tet{int(cells)}"
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        _prepare(case)
        tet_mesh(case, (length,) * 3, cell_size=cell_size, check=False)
    positions, diameters, velocities, forces = _cloud_arrays(int(cells), length)
    write_cloud(case, positions, diameters, velocities, forces, binary=True)
    volumes = cell_volumes(case)
    return Scene(
        "tet",
        "tet",
        case,
        length,
        0,
        positions,
        diameters,
        velocities,
        forces,
        volumes,
        _n_internal_faces(case),
        time.perf_counter() - start,
    )


# --------------------------------------------------------------------------------------------
# Running processes: wall time, CPU time, peak RSS
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Process:
    wall: float
    cpu: float
    rss_mb: float
    returncode: int


def _spawn(argv: Sequence[str], env: dict[str, str], log: Path) -> Process:
    """Run a program, stdout+stderr to ``log``; its wall and CPU time and the peak RSS of its
    process tree (``wait4``: the largest of the program and its reaped children)."""
    with open(log, "wb") as out:
        start = time.perf_counter()
        proc = subprocess.Popen(list(argv), stdout=out, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    proc.returncode = code
    return Process(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, code)


_ENV: dict[str, str] | None = None


def _env() -> dict[str, str]:
    global _ENV
    if _ENV is None:
        _ENV = foam_environment()
        _ENV["OMP_NUM_THREADS"] = "1"
    return _ENV


def snapshot_utility(work: Path) -> dict[str, str]:
    """Copy the built utility and library into ``work`` and put the copies first on ``PATH``
    and ``LD_LIBRARY_PATH`` (here and in :data:`os.environ`), so that one build is measured
    from the first row to the last even if the tree is rebuilt meanwhile.

    Returns
    -------
    dict
        ``{"library": sha256 prefix, "built": modification time}`` of the copied library.
    """
    import hashlib

    env = _env()
    lib = Path(env["FOAM_USER_LIBBIN"]) / "libdiffusionAggregation.so"
    exe = Path(env["FOAM_USER_APPBIN"]) / UTILITY
    if not lib.is_file() or not exe.is_file():
        raise DiffaggError(f"{exe} or {lib} missing: run ./Allwmake first")
    folder = work / "build-snapshot"
    for sub, src in (("lib", lib), ("bin", exe)):
        (folder / sub).mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, folder / sub / src.name)
    for name, sub in (("PATH", "bin"), ("LD_LIBRARY_PATH", "lib")):
        parts = [p for p in env.get(name, "").split(os.pathsep) if p and p != str(folder / sub)]
        env[name] = os.pathsep.join([str(folder / sub), *parts])
    # children started through diffagg's runner inherit os.environ
    os.environ.update({k: v for k, v in env.items() if k != "OMP_NUM_THREADS"})
    digest = hashlib.sha256((folder / "lib" / lib.name).read_bytes()).hexdigest()[:12]
    built = datetime.datetime.fromtimestamp(lib.stat().st_mtime).astimezone()
    return {"library": digest, "built": built.strftime("%Y-%m-%d %H:%M:%S %Z")}


def _run_program(case: Path, app: str, args: Sequence[str], nprocs: int, log: str) -> Process:
    argv = [app, "-case", str(case), *args]
    if nprocs > 1:
        argv = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs), *argv]
        argv.append("-parallel")
    proc = _spawn(argv, _env(), case / log)
    if proc.returncode != 0:
        text = (case / log).read_text(errors="replace")
        from ._runner import fatal_text

        raise FoamError(app, case / log, fatal_text(text), proc.returncode)
    return proc


# --------------------------------------------------------------------------------------------
# Methods
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Method:
    """One configuration of a method; ``kind`` is utility, pipeline or scipy."""

    label: str
    family: str
    kind: str = "utility"
    seeding: str = "centroid"
    smoothing: str = "implicitEuler"
    n_steps: int = 6
    solver: dict[str, Any] = dataclasses.field(
        default_factory=lambda: {
            "solver": "PCG",
            "preconditioner": "DIC",
            "tolerance": 1e-10,
            "relTol": 0,
        }
    )
    reuse: bool | None = None  # None: leave the utility's default

    def solves_per_component(self) -> float:
        if self.smoothing == "none" or self.kind == "scipy":
            return 0.0
        if self.smoothing == "richardson":
            return 1.5 * self.n_steps
        if self.smoothing == "explicitEuler":
            return 0.0
        return float(self.n_steps)

    def dictionary(self, bandwidth_rel: float, all_fields: bool, reuse_ok: bool) -> dict[str, Any]:
        entries: dict[str, Any] = {
            "cloud": "particles",
            "outputs": ["alpha", "U", "F"] if all_fields else ["alpha"],
            "bandwidth": bandwidth_rel,
            "bandwidthMode": "relative",
            "diameter": "mean",
            "seeding": self.seeding,
            "smoothing": self.smoothing,
            "laplacian": '"Gauss linear uncorrected"',
            "solver": {**self.solver, "maxIter": 1000},
        }
        if self.seeding == "gaussianKernel":
            entries["gaussianKernelCoeffs"] = {"bandwidth": bandwidth_rel * D_P}
        if self.smoothing != "none":
            entries[f"{self.smoothing}Coeffs"] = {"nSteps": self.n_steps}
        if self.reuse is not None and reuse_ok:
            entries["reuseMatrix"] = self.reuse
        return entries


def pcg(tol: float) -> dict[str, Any]:
    return {"solver": "PCG", "preconditioner": "DIC", "tolerance": tol, "relTol": 0}


def gamg(tol: float) -> dict[str, Any]:
    return {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": tol, "relTol": 0}


BASELINE = Method("SediFoam-style: IE N=6, PCG/DIC 1e-10, reassembled", "baseline", reuse=False)
GAMG_ROUTE = Method(
    "IE N=6, GAMG 1e-04, matrix reused",
    "implicitEuler",
    solver={"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-4, "relTol": 0},
    reuse=True,
)


@dataclasses.dataclass
class Row:
    """One measured row of the table."""

    group: str
    scene: str
    cells: int
    particles: int
    b: float
    fields: str
    method: str
    family: str
    ranks: int
    n_steps: int | None
    solves: float
    wall: float = math.nan
    cpu: float = math.nan
    read: float = math.nan
    locate: float = math.nan
    seed: float = math.nan
    smooth: float = math.nan
    write: float = math.nan
    total: float = math.nan
    aggregation: float = math.nan
    iterations: int = 0
    explicit_steps: int = 0  # explicit Euler steps, all components
    rss_mb: float = math.nan
    err_alpha: float = math.nan
    err_momentum: float = math.nan
    err_force: float = math.nan
    conservation: float = math.nan
    negative_cells: int = 0
    note: str = ""

    @property
    def err_max(self) -> float:
        errs = [e for e in (self.err_alpha, self.err_momentum, self.err_force) if not math.isnan(e)]
        return max(errs) if errs else math.nan


class Bench:
    """State of one benchmark run: work folder, utility capabilities, rows, timings."""

    def __init__(self, work: Path, quick: bool, nprocs: int, log: Callable[[str], None]):
        self.work = work
        self.quick = quick
        self.nprocs = nprocs
        self.log = log
        self.rows: list[Row] = []
        self.smoothing_models: list[str] = []
        self.seeding_models: list[str] = []
        self.reuse_ok = False
        self.extra: dict[str, Any] = {}

    # -- capabilities -------------------------------------------------------------------

    def probe(self, scene: Scene) -> None:
        """Models the utility has (from its own list of valid types) and the reuseMatrix key."""
        for key, attr in (("smoothing", "smoothing_models"), ("seeding", "seeding_models")):
            write_aggregate_dict(scene.case, bandwidth=6, **{key: "diffaggBenchProbe"})
            try:
                _run_program(scene.case, UTILITY, [], 1, "log.probe")
                names: list[str] = []
            except FoamError as exc:
                text = str(exc)
                inside = text[text.find("(", text.find("Valid")) + 1 :]
                names = inside[: inside.find(")")].split()
            setattr(self, attr, names)
        lib = Path(_env()["FOAM_USER_LIBBIN"]) / "libdiffusionAggregation.so"
        self.reuse_ok = lib.is_file() and b"reuseMatrix" in lib.read_bytes()
        self.log(
            f"utility: smoothing {self.smoothing_models}, seeding {self.seeding_models}, "
            f"reuseMatrix {'supported' if self.reuse_ok else 'not supported by this build'}"
        )

    def has(self, method: Method) -> bool:
        if method.kind != "utility":
            return True
        ok = method.smoothing in self.smoothing_models and method.seeding in self.seeding_models
        if method.reuse and not self.reuse_ok:
            ok = False
        return ok

    # -- the utility -----------------------------------------------------------------------

    def decompose(self, scene: Scene, nprocs: int) -> None:
        if scene.decomposed == nprocs:
            return
        write_decompose_par_dict(scene.case, nprocs, "simple", divisions=(nprocs, 1, 1))
        run_application(scene.case, "decomposePar", ["-force", "-time", "0"])
        scene.decomposed = nprocs

    def utility(
        self,
        group: str,
        scene: Scene,
        method: Method,
        b: float,
        all_fields: bool,
        nprocs: int = 1,
        repeat: int = 1,
    ) -> Row | None:
        """Run the utility with a method, read the fields back, compute the errors."""
        if not self.has(method):
            return None
        for name in (ALPHA, MOMENTUM, FORCE):
            (scene.case / "0" / name).unlink(missing_ok=True)
        write_aggregate_dict(scene.case, **method.dictionary(b, all_fields, self.reuse_ok))
        if nprocs > 1:
            self.decompose(scene, nprocs)
        best: tuple[Process, dict[str, Any]] | None = None
        for _ in range(repeat):
            proc = _run_program(scene.case, UTILITY, ["-time", "0"], nprocs, "log.bench")
            summary = read_summary(scene.case, "0")
            if best is None or proc.wall < best[0].wall:
                best = (proc, summary)
        assert best is not None
        proc, summary = best
        if nprocs > 1:
            fields = [ALPHA, MOMENTUM, FORCE] if all_fields else [ALPHA]
            run_application(
                scene.case,
                "reconstructPar",
                ["-fields", f"({' '.join(fields)})", "-noLagrangian", "-time", "0", "-withZero"],
            )
        row = self._row(group, scene, method, b, all_fields, nprocs)
        timing = summary.get("timing", {})
        row.wall, row.cpu, row.rss_mb = proc.wall, proc.cpu, proc.rss_mb
        row.total = float(timing.get("total", math.nan))
        row.seed = float(timing.get("seed", math.nan))
        row.smooth = float(timing.get("smooth", math.nan))
        if "read" in timing and "locate" in timing:
            row.read, row.locate = float(timing["read"]), float(timing["locate"])
        else:
            row.read, row.locate = math.nan, float(timing.get("readLocate", math.nan))
        write = float(timing.get("write", math.nan))
        # older builds time "write" from the end of read+locate (seed and smooth included)
        read_locate = float(timing.get("readLocate", np.nansum([row.read, row.locate])))
        if abs(row.total - (read_locate + write)) < 1e-3 * max(row.total, 1e-9):
            write -= row.seed + row.smooth
        row.write = write
        row.aggregation = row.seed + row.smooth
        row.iterations = int(
            sum(f.get("iterations", 0) for f in summary.get("fields", {}).values())
        )
        if method.smoothing == "explicitEuler":
            row.explicit_steps = int(summary.get("nSteps", 0)) * (7 if all_fields else 1)
        self._errors(row, scene, b, all_fields, *self._read_fields(scene, all_fields))
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def _row(
        self, group: str, scene: Scene, method: Method, b: float, all_fields: bool, nprocs: int
    ) -> Row:
        n_comp = 7 if all_fields else 1
        return Row(
            group,
            scene.name,
            scene.n_cells,
            scene.n_particles,
            b,
            "ε+u+F" if all_fields else "ε",
            method.label,
            method.family,
            nprocs,
            method.n_steps if method.solves_per_component() else None,
            method.solves_per_component() * n_comp,
        )

    def _read_fields(
        self, scene: Scene, all_fields: bool
    ) -> tuple[Array, Array | None, Array | None]:
        alpha = read_vol_field(scene.case / "0" / ALPHA)
        if not all_fields:
            return alpha, None, None
        velocity = read_vol_field(scene.case / "0" / MOMENTUM)
        force = read_vol_field(scene.case / "0" / FORCE)
        return alpha, alpha[:, None] * velocity, force

    def _errors(
        self,
        row: Row,
        scene: Scene,
        b: float,
        all_fields: bool,
        alpha: Array,
        momentum: Array | None,
        force: Array | None,
    ) -> None:
        n_comp = 7 if all_fields and scene.kind == "box" else 1
        ref = scene.reference(b, n_comp)
        vol = scene.volumes
        row.err_alpha = relative_l2(alpha, ref[:, 0], vol)
        w = scene.weights(7 if all_fields else 1)
        sums = w.sum(axis=0)
        scale = np.abs(w).sum(axis=0)
        cons = [abs(alpha @ vol - sums[0]) / scale[0]]
        if momentum is not None and force is not None:
            if n_comp == 7:
                row.err_momentum = relative_l2(momentum, ref[:, 1:4], vol)
                row.err_force = relative_l2(force, ref[:, 4:7], vol)
            cons += list(np.abs(momentum.T @ vol - sums[1:4]) / scale[1:4])
            cons += list(np.abs(force.T @ vol - sums[4:7]) / scale[4:7])
        row.conservation = float(max(cons))
        row.negative_cells = int(np.count_nonzero(alpha < 0))

    # -- the other methods -----------------------------------------------------------------

    def scipy_filter(self, scene: Scene, b: float, all_fields: bool) -> Row:
        """PCM in numpy, then scipy.ndimage.gaussian_filter per component (walls: reflect)."""
        from scipy.ndimage import gaussian_filter

        method = Method("scipy gaussian_filter on PCM (Cartesian only)", "scipy", kind="scipy")
        row = self._row("context", scene, method, b, all_fields, 1)
        n_comp = 7 if all_fields else 1
        start = time.perf_counter()
        fields = _pcm_box(scene, n_comp)
        sigma = b / _SQRT2
        smooth = [
            gaussian_filter(
                fields[:, c].reshape((scene.n,) * 3, order="F"), sigma, mode="reflect"
            ).ravel(order="F")
            for c in range(n_comp)
        ]
        row.aggregation = row.wall = time.perf_counter() - start
        out = np.column_stack(smooth)
        self._errors(
            row,
            scene,
            b,
            all_fields,
            out[:, 0],
            out[:, 1:4] if all_fields else None,
            out[:, 4:7] if all_fields else None,
        )
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def pipeline(self, scene: Scene, b: float, n_steps: int, all_fields: bool) -> Row:
        """The hand-made pipeline: read the cloud, numpy PCM, write T, laplacianFoam, read back."""
        method = Method(
            f"hand-made: numpy PCM + laplacianFoam N={n_steps}, PCG/DIC 1e-10",
            "pipeline",
            kind="pipeline",
            n_steps=n_steps,
        )
        row = self._row("pipeline", scene, method, b, all_fields, 1)
        case = self.work / f"{scene.name}-laplacianFoam"
        if case.exists():
            shutil.rmtree(case)
        (case / "constant").mkdir(parents=True)
        (case / "0").mkdir()
        (case / "constant" / "polyMesh").symlink_to(
            (scene.case / "constant" / "polyMesh").resolve()
        )
        write_control_dict(
            case,
            application="laplacianFoam",
            endTime=1,
            deltaT=1.0 / n_steps,
            writeControl="timeStep",
            writeInterval=n_steps,
        )
        write_fv_schemes(case, laplacian="Gauss linear uncorrected")
        write_fv_solution(case, fields="T", tolerance=1e-10)
        dt = (b * D_P) ** 2 / 4
        write_dictionary(
            case / "constant" / "transportProperties", {"DT": f"DT [0 2 -1 0 0 0 0] {dt!r}"}
        )
        n_comp = 7 if all_fields else 1
        start = time.perf_counter()
        cloud = read_cloud(scene.case)
        vp = cloud.volumes
        w = [vp]
        if all_fields:
            w += [vp * cloud.velocities[:, i] for i in range(3)]
            w += [-cloud.forces[:, i] for i in range(3)]
        fields = _pcm_box_weights(scene, cloud.positions, np.column_stack(w))
        results = []
        solver_wall, rss = 0.0, 0.0
        for c in range(n_comp):
            write_vol_field(case / "0" / "T", fields[:, c])
            proc = _run_program(case, "laplacianFoam", [], 1, "log.laplacianFoam")
            solver_wall += proc.wall
            rss = max(rss, proc.rss_mb)
            results.append(read_vol_field(case / "1" / "T"))
            shutil.rmtree(case / "1")
        out = np.column_stack(results)
        if all_fields:
            alpha = out[:, 0]
            safe = np.where(alpha > 1e-12, alpha, 1.0)
            velocity = np.where(alpha[:, None] > 1e-12, out[:, 1:4] / safe[:, None], 0.0)
            out[:, 1:4] = alpha[:, None] * velocity
        row.wall = time.perf_counter() - start
        row.aggregation = solver_wall
        row.rss_mb = rss
        row.iterations = _log_iterations(case / "log.laplacianFoam") * n_comp
        self._errors(
            row,
            scene,
            b,
            all_fields,
            out[:, 0],
            out[:, 1:4] if all_fields else None,
            out[:, 4:7] if all_fields else None,
        )
        row.note = f"{n_comp} laplacianFoam run(s); iterations: last run x {n_comp}"
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def runner_overhead(self, scene: Scene, method: Method, pairs: int) -> dict[str, float]:
        """Wall time of ``diffagg.run_aggregate`` against the utility started directly."""
        write_aggregate_dict(scene.case, **method.dictionary(6, True, self.reuse_ok))
        direct, runner = [], []
        for _ in range(pairs):
            direct.append(_run_program(scene.case, UTILITY, ["-time", "0"], 1, "log.bench").wall)
            start = time.perf_counter()
            run_aggregate(scene.case, nprocs=1, time="0")
            runner.append(time.perf_counter() - start)
        out = {"direct": min(direct), "runner": min(runner)}
        out["overhead"] = out["runner"] / out["direct"] - 1
        self.log(
            f"runner overhead on {scene.name}: run_aggregate {out['runner']:.2f} s, "
            f"direct {out['direct']:.2f} s -> {100 * out['overhead']:+.1f} %"
        )
        return out


def _pcm_box(scene: Scene, n_comp: int) -> Array:
    return _pcm_box_weights(scene, scene.positions, scene.weights(n_comp))


def _pcm_box_weights(scene: Scene, positions: Array, weights: Array) -> Array:
    """PCM on a box: host cell by ``floor(x / dx)``, cells x fastest; ``(n_cells, C)``."""
    n = scene.n
    ijk = np.clip((positions / (scene.length / n)).astype(np.int64), 0, n - 1)
    cell = ijk[:, 0] + n * (ijk[:, 1] + n * ijk[:, 2])
    vol = scene.volumes
    return np.column_stack(
        [
            np.bincount(cell, weights=weights[:, c], minlength=n**3) / vol
            for c in range(weights.shape[1])
        ]
    )


def _log_iterations(log: Path) -> int:
    total = 0
    for line in log.read_text(errors="replace").splitlines():
        if "No Iterations" in line:
            total += int(line.rsplit("No Iterations", 1)[1].strip())
    return total


# --------------------------------------------------------------------------------------------
# STREAM triad and the byte model
# --------------------------------------------------------------------------------------------


def explicit_step_bytes_per_cell(faces_per_cell: float = HEX_FACES_PER_CELL) -> float:
    """Bytes moved per cell by one explicit Euler step (see the module notes)."""
    return 40 + 16 * faces_per_cell


def pcg_dic_bytes_per_cell(faces_per_cell: float = HEX_FACES_PER_CELL) -> float:
    """Bytes moved per cell by one PCG/DIC iteration on an LDU matrix (see the module notes)."""
    amul = 24 + 16 * faces_per_cell
    dic = 24 + 2 * (16 * faces_per_cell + 24)
    vectors = 32 + 24 + 48 + 8
    return amul + dic + vectors


def _cache_bytes() -> int:
    try:
        text = subprocess.run(["lscpu", "-B"], capture_output=True, text=True, check=False).stdout
        for line in text.splitlines():
            if line.startswith("L3 cache"):
                return int(line.split(":")[1].split()[0])
    except (OSError, ValueError, IndexError):
        pass
    return 64 << 20


def stream_triad(threads: Sequence[int] = (1, 2), n: int | None = None) -> dict[int, float]:
    """Compile ``_stream.c`` with ``cc`` in a temporary folder; best triad GB/s per thread count.

    Arrays are 4 x the last-level cache (three of them), at least 2^24 doubles each.
    """
    src = Path(__file__).with_name("_stream.c")
    if n is None:
        n = int(min(max(4 * _cache_bytes() // 24, 1 << 24), 1.2e8))
    out: dict[int, float] = {}
    with tempfile.TemporaryDirectory(prefix="diffagg-stream-") as tmp:
        exe = Path(tmp) / "stream"
        for flags in (["-O2", "-fopenmp"], ["-O2"]):
            res = subprocess.run(
                ["cc", *flags, str(src), "-o", str(exe)],
                capture_output=True,
                text=True,
                check=False,
            )
            if res.returncode == 0:
                break
        else:
            raise DiffaggError(f"cannot compile {src}: {res.stderr.strip()}")
        for t in threads:
            env = dict(os.environ, OMP_NUM_THREADS=str(t), OMP_PROC_BIND="spread")
            res = subprocess.run(
                [str(exe), str(n), "10"], capture_output=True, text=True, env=env, check=True
            )
            fields = res.stdout.split()
            out[int(fields[3])] = float(fields[1])
    return out


# --------------------------------------------------------------------------------------------
# The benchmark
# --------------------------------------------------------------------------------------------


def _fmt(v: float, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}"


def _pct(v: float) -> str:
    if math.isnan(v):
        return "–"
    return f"{100 * v:.3g}"


def _row_line(row: Row) -> str:
    return (
        f"  {row.scene:<7} b={row.b:<4g} {row.fields:<6} {row.method[:58]:<58} np={row.ranks} "
        f"err ε {_pct(row.err_alpha):>6} % εu {_pct(row.err_momentum):>6} % F {_pct(row.err_force):>6} % | "
        f"wall {_fmt(row.wall)} s, smooth {_fmt(row.smooth)} s, it {row.iterations}"
    )


def _routes(bench: Bench, quick: bool) -> list[Method]:
    """Speed routes for eps + u + F at b = 6 (the first is the peer baseline)."""

    def ie(n: int, solver: dict[str, Any], reuse: bool = True, seeding: str = "centroid") -> Method:
        name = f"{solver['solver']}{'/DIC' if solver['solver'] == 'PCG' else ''} {solver['tolerance']:.0e}"
        prefix = "firstMoment + " if seeding != "centroid" else ""
        family = "firstMoment" if seeding != "centroid" else "implicitEuler"
        return Method(
            f"{prefix}IE N={n}, {name}" + (", matrix reused" if reuse else ""),
            family,
            seeding=seeding,
            n_steps=n,
            solver=solver,
            reuse=reuse,
        )

    def rich(n: int, solver: dict[str, Any], seeding: str = "centroid") -> Method:
        prefix = "firstMoment + " if seeding != "centroid" else ""
        return Method(
            f"{prefix}Richardson N={n}, PCG/DIC {solver['tolerance']:.0e}, matrix reused",
            "firstMoment" if seeding != "centroid" else "richardson",
            seeding=seeding,
            smoothing="richardson",
            n_steps=n,
            solver=solver,
            reuse=True,
        )

    explicit = Method(
        "explicitEuler N=auto (stable limit)",
        "explicitEuler",
        smoothing="explicitEuler",
        n_steps=0,
    )
    if quick:
        routes = [BASELINE, ie(6, pcg(1e-4)), ie(6, pcg(1e-3)), ie(6, pcg(1e-2)), explicit]
    else:
        routes = [
            BASELINE,
            ie(6, pcg(1e-10)),
            ie(6, pcg(1e-6), reuse=False),
            ie(6, pcg(1e-6)),
            ie(6, pcg(1e-4)),
            ie(6, pcg(1e-3)),
            ie(6, pcg(1e-2)),
            ie(6, gamg(1e-4)),
            explicit,
            rich(4, pcg(1e-4)),
            rich(4, pcg(1e-4), seeding="firstMoment"),
            ie(4, pcg(1e-4), seeding="firstMoment"),
        ]
    # without reuseMatrix in this build, a "reused" route is the plain one: drop duplicates
    out, seen = [], set()
    for m in routes:
        if m.reuse and not bench.reuse_ok:
            m = dataclasses.replace(m, reuse=None, label=m.label.replace(", matrix reused", ""))
        key = json.dumps(m.dictionary(6, True, bench.reuse_ok), sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(m)
    return out


def _sweep(quick: bool, solver: dict[str, Any], reuse: bool | None) -> list[Method]:
    """Every integrator the utility may have, N from 1 to 64 (eps only)."""
    tol = f"{solver.get('solver')} {solver.get('tolerance'):.0e}"
    ns = {
        "implicitEuler": [1, 2, 4, 8, 16, 32, 64],
        "crankNicolson": [2, 4, 8, 16, 64],
        "explicitEuler": [0, 64],
        "richardson": [2, 4, 8, 16],
    }
    fm = {"implicitEuler": [4, 8], "richardson": [4, 8]}
    if quick:
        ns = {
            "implicitEuler": [1, 4, 16],
            "crankNicolson": [8],
            "explicitEuler": [0],
            "richardson": [4],
        }
        fm = {"richardson": [4]}
    methods = [Method("PCM (no smoothing)", "PCM", smoothing="none", n_steps=0)]
    for smoothing, values in ns.items():
        for n in values:
            name = f"{smoothing} N={n if n else 'auto'}, {tol}"
            methods.append(
                Method(name, smoothing, smoothing=smoothing, n_steps=n, solver=solver, reuse=reuse)
            )
    for smoothing, values in fm.items():
        for n in values:
            methods.append(
                Method(
                    f"firstMoment + {smoothing} N={n}, {tol}",
                    "firstMoment",
                    seeding="firstMoment",
                    smoothing=smoothing,
                    n_steps=n,
                    solver=solver,
                    reuse=reuse,
                )
            )
    return methods


def _tolerance_rows(quick: bool, reuse: bool | None) -> list[Method]:
    """Why loose tolerances are not eligible: few large steps are far from converged."""
    cases = [(1, 1e-2)] if quick else [(1, 1e-3), (1, 1e-2), (2, 1e-2), (6, 1e-2), (6, 1e-3)]
    return [
        Method(
            f"implicitEuler N={n}, PCG {tol:.0e} (tolerance study)",
            "implicitEuler",
            n_steps=n,
            solver=pcg(tol),
            reuse=reuse,
        )
        for n, tol in cases
    ]


def kernel_method(b: float) -> Method:
    return Method(
        "direct Gaussian kernel summation (3σ, normalised)",
        "kernel",
        seeding="gaussianKernel",
        smoothing="none",
        n_steps=0,
    )


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Build the scenes, run every row, evaluate the targets; returns everything measured."""
    started = time.perf_counter()
    quick = bool(args.quick)
    lines: list[str] = []

    def log(text: str) -> None:
        print(text, flush=True)
        lines.append(text)

    work = Path(args.work) if args.work else Path(tempfile.mkdtemp(prefix="diffagg-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    bench = Bench(work, quick, args.np, log)
    info = _machine_info()
    info.update(snapshot_utility(work))
    log(
        f"measuring the build of {info['built']} (library sha256 {info['library']}), copied to {work}"
    )
    log(
        f"diffagg bench ({'quick' if quick else 'full'}) in {work}; {info['cpu']}, "
        f"{info['cores']} cores, load average {info['load_start']}"
    )

    stream = stream_triad((1, args.np))
    log("STREAM triad: " + ", ".join(f"{t} thread(s) {v:.1f} GB/s" for t, v in stream.items()))

    scenes: dict[str, Scene] = {}
    sizes = [32, 64] if quick else [32, 64, 128]
    for n in sizes:
        scenes[f"box{n}"] = build_box(work, n)
        log(
            f"scene box{n}: {n**3} cells, {scenes[f'box{n}'].n_particles} particles "
            f"({scenes[f'box{n}'].build_time:.1f} s)"
        )
    bench.probe(scenes["box32"])
    main_scene = scenes["box64"]
    big = scenes["box64"] if quick else scenes["box128"]

    # 1. speed routes on eps + u + F at b = 6, the baseline first; pick the fastest route whose
    #    errors are all no larger than the baseline's
    routes = _routes(bench, quick)
    route_rows = []
    for m in routes:
        row = bench.utility("routes", main_scene, m, 6, True, repeat=args.repeat)
        if row is not None:
            route_rows.append((m, row))
    base_row = route_rows[0][1]
    eligible = [
        (m, r)
        for m, r in route_rows[1:]
        if r.err_max <= base_row.err_max * (1 + EQUAL_ERROR)
        and float(m.solver.get("tolerance", 0)) <= LOOSEST_TOLERANCE
    ]
    best, best_small = min(eligible, key=lambda mr: mr[1].smooth) if eligible else route_rows[0]
    log(f"fastest route at equal or lower error on {main_scene.name}: {best.label}")
    # the fastest at equal error with any tolerance (shown, not recommended if too loose)
    loose = [
        (m, r)
        for m, r in route_rows[1:]
        if r.err_max <= base_row.err_max * (1 + EQUAL_ERROR)
        and float(m.solver.get("tolerance", 0)) > LOOSEST_TOLERANCE
        and r.smooth < best_small.smooth
    ]
    loosest = min(loose, key=lambda mr: mr[1].smooth)[0] if loose else None
    # the solver settings of the fastest eligible implicit route (the best route may be explicit)
    implicit = [(m, r) for m, r in eligible if m.smoothing in ("implicitEuler", "richardson")]
    fast = min(implicit, key=lambda mr: mr[1].smooth)[0] if implicit else best
    fast_solver, fast_reuse = fast.solver, fast.reuse

    # 2. every integrator, N = 1..64, eps only, solved tightly (the integrators, not the solver)
    sweep_reuse = True if bench.reuse_ok else None
    for m in _sweep(quick, pcg(1e-6), sweep_reuse) + _tolerance_rows(quick, sweep_reuse):
        try:
            bench.utility("integrators", main_scene, m, 6, False)
        except FoamError as exc:
            log(f"  {m.label}: failed: {' '.join(str(exc).split())[:200]}")

    # 3. bandwidth: b = 3 and 12 with the best route (and the baseline in the full set)
    flat: dict[float, Row] = {6: best_small}
    for b in (3, 12):
        row = bench.utility("bandwidth", main_scene, best, b, True)
        if row is not None:
            flat[b] = row
        if not quick:
            bench.utility("bandwidth", main_scene, BASELINE, b, True)
            bench.utility("bandwidth", main_scene, GAMG_ROUTE, b, True)

    # 4. direct kernel summation: eps only, b = 3 and 6 on box32 (and b = 3 on box64 in full)
    kernel_rows: dict[tuple[str, float], Row] = {}
    small = scenes["box32"]
    for scene, b in [(small, 3), (small, 6)] + ([] if quick else [(main_scene, 3)]):
        row = bench.utility("kernel", scene, kernel_method(b), b, False)
        if row is not None:
            kernel_rows[(scene.name, b)] = row
    diff_small = {
        b: bench.utility("kernel", small, best, b, False) for b in ((6,) if quick else (3, 6))
    }

    # 5. the hand-made pipeline and the utility for the same N (IE, N = 6)
    same_n = Method(
        "IE N=6, fastest solver settings", "implicitEuler", solver=fast_solver, reuse=fast_reuse
    )
    pipe = {}
    for all_fields in (False,) if quick else (False, True):
        pipe[all_fields] = (
            bench.pipeline(main_scene, 6, 6, all_fields),
            bench.utility("pipeline", main_scene, same_n, 6, all_fields),
        )

    # 6. context: scipy on the PCM field
    for scene in [main_scene] + ([] if quick else [big]):
        bench.scipy_filter(scene, 6, True)

    # 7. scaling and parallel: best route on box32 .. big, 2 ranks on big
    scaling = {main_scene.name: best_small}
    scaling[small.name] = bench.utility("scaling", small, best, 6, True, repeat=args.repeat)
    big_rows: dict[str, Row] = {}
    if not quick:
        big_rows["baseline"] = bench.utility("routes", big, BASELINE, 6, True)
        big_rows["best"] = bench.utility("routes", big, best, 6, True)
        if loosest is not None:
            big_rows["loose"] = bench.utility("routes", big, loosest, 6, True)
        scaling[big.name] = big_rows["best"]
        for b in (3, 12):
            bench.utility("bandwidth", big, best, b, True)
    else:
        big_rows["baseline"], big_rows["best"] = base_row, best_small
    big_rows["parallel"] = bench.utility("parallel", big, best, 6, True, nprocs=args.np)

    # 8. unstructured tet scene (full set)
    if not quick:
        tet = build_tet(work, args.tet_cells)
        scenes["tet"] = tet
        log(f"scene tet: {tet.n_cells} cells, {tet.n_particles} particles ({tet.build_time:.1f} s)")
        bench.utility(
            "tet", tet, Method("PCM (no smoothing)", "PCM", smoothing="none", n_steps=0), 6, False
        )
        bench.utility("tet", tet, BASELINE, 6, True)
        bench.utility("tet", tet, best, 6, True)

    # 9. the Python runner
    overhead = bench.runner_overhead(main_scene, best, 1 if quick else 2)

    info["load_end"] = _load()
    elapsed = time.perf_counter() - started
    _save_state(work, locals())
    return report_from_state(work)


def _save_state(work: Path, state: dict[str, Any]) -> None:
    """Pickle what the targets and the docs need (scenes without their clouds) into the work
    folder, so that a report can be regenerated without rerunning the measurements."""
    import pickle

    keep = {}
    for key, value in state.items():
        if key in ("args", "log", "lines"):
            continue
        if key == "scenes":
            value = {
                name: dataclasses.replace(
                    sc, positions=None, velocities=None, forces=None, references={}
                )
                for name, sc in value.items()
            }
        if isinstance(value, Scene):
            continue
        if key == "bench":
            value = {"rows": value.rows, "reuse_ok": value.reuse_ok}
        keep[key] = value
    try:
        with open(work / "bench-state.pickle", "wb") as out:
            pickle.dump(keep, out)
    except (pickle.PicklingError, TypeError, AttributeError, OSError) as exc:
        print(f"(could not save the state: {exc})")


def report_from_state(work: Path) -> dict[str, Any]:
    """Evaluate the targets on the measurements saved in ``work`` (``bench-state.pickle``,
    written by :func:`run`); also how ``--report-only`` rewrites the docs without measuring."""
    import pickle
    from types import SimpleNamespace

    with open(Path(work) / "bench-state.pickle", "rb") as src:
        st = pickle.load(src)
    scenes = st["scenes"]
    rows = st["bench"]["rows"]
    big = scenes["box64" if st["quick"] else "box128"]
    small = scenes["box32"]
    targets = _targets(
        SimpleNamespace(rows=rows),
        st["best"],
        st["base_row"],
        st["big_rows"],
        st["flat"],
        st["kernel_rows"],
        st["diff_small"],
        st["pipe"],
        st["scaling"],
        st["stream"],
        st["overhead"],
        scenes,
        big,
        small,
    )
    models = {}
    for name in dict.fromkeys(["box64", big.name]):
        fit = cost_model(rows, name)
        if fit:
            models[name] = fit
    return {
        "quick": st["quick"],
        "work": str(work),
        "info": st["info"],
        "stream": st["stream"],
        "rows": rows,
        "targets": targets,
        "best": st["best"].label,
        "elapsed": st["elapsed"],
        "reference_time": sum(sc.reference_time for sc in scenes.values()),
        "scenes": scenes,
        "overhead": st["overhead"],
        "cost_model": models,
    }


# --------------------------------------------------------------------------------------------
# Targets
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Target:
    name: str
    measured: str
    ratio: float
    limit: float
    higher_is_better: bool
    where: str
    limits: str = ""
    informative: bool = False

    @property
    def passed(self) -> bool:
        if math.isnan(self.ratio) or self.informative:
            return False
        return self.ratio >= self.limit if self.higher_is_better else self.ratio <= self.limit

    @property
    def verdict(self) -> str:
        if self.informative:
            return "info"
        if math.isnan(self.ratio):
            return "n/a"
        return "PASS" if self.passed else "FAIL"


def _phases(row: Row) -> str:
    parts = [
        ("read", row.read),
        ("locate", row.locate),
        ("seed", row.seed),
        ("smooth", row.smooth),
        ("write", row.write),
    ]
    other = row.wall - sum(v for _, v in parts if not math.isnan(v))
    parts.append(("start-up + mesh", other))
    return ", ".join(
        f"{k} {v:.2f} s ({100 * v / row.wall:.0f} %)" for k, v in parts if not math.isnan(v)
    )


def cost_model(rows: Sequence[Row], scene: str) -> dict[str, float] | None:
    """Fit ``smooth = a * iterations + c`` over the IE N = 6, PCG/DIC, matrix-reused routes of
    ``scene`` (same number of solves, different tolerances): the cost of one PCG/DIC iteration
    and the fixed cost of one solve (assembly-free: matrix reused)."""
    pts = [
        (r.iterations, r.smooth, r.solves, r.cells)
        for r in rows
        if r.scene == scene
        and r.group == "routes"
        and r.method.startswith("IE N=6, PCG/DIC")
        and r.method.endswith("matrix reused")
    ]
    if len(pts) < 2:
        return None
    it, sm, solves, cells = (np.array(v, dtype=float) for v in zip(*pts))
    a, c = np.polyfit(it, sm, 1)
    return {
        "iteration_s": float(a),
        "ns_per_cell_iteration": float(1e9 * a / cells[0]),
        "solve_s": float(c / solves[0]),
        "solve_in_iterations": float(c / solves[0] / a) if a > 0 else math.nan,
        "points": len(pts),
    }


def _targets(
    bench: Bench,
    best: Method,
    base_row: Row,
    big_rows: dict[str, Row],
    flat: dict[float, Row],
    kernel_rows: dict[tuple[str, float], Row],
    diff_small: dict[float, Row | None],
    pipe: dict[bool, tuple[Row, Row | None]],
    scaling: dict[str, Row | None],
    stream: dict[int, float],
    overhead: dict[str, float],
    scenes: dict[str, Scene],
    big: Scene,
    small: Scene,
) -> list[Target]:
    out: list[Target] = []
    nan = math.nan
    base, top = big_rows["baseline"], big_rows["best"]
    # 1. against the peer baseline
    ok_err = top.err_max <= base.err_max * (1 + EQUAL_ERROR)
    ratio = base.smooth / top.smooth if ok_err else nan
    out.append(
        Target(
            "≥ 4× less smoothing time than the SediFoam-style baseline at equal or lower error (ε+u+F)",
            f"{base.smooth:.2f} s → {top.smooth:.2f} s; error {_pct(base.err_max)} % → {_pct(top.err_max)} %"
            + ("" if ok_err else " (error higher: not comparable)"),
            ratio,
            4.0,
            True,
            f"{big.name}, b = 6, {top.method}",
            f"baseline {base.iterations} iterations in {base.solves:g} solves; best {top.iterations} in {top.solves:g}",
        )
    )
    loose = big_rows.get("loose")
    if loose is not None:
        out.append(
            Target(
                f"the same with a tolerance looser than {LOOSEST_TOLERANCE:g} (not eligible: the "
                "answer depends on how far the solver got)",
                f"{base.smooth:.2f} s → {loose.smooth:.2f} s; error {_pct(base.err_max)} % → "
                f"{_pct(loose.err_max)} %",
                base.smooth / loose.smooth,
                4.0,
                True,
                f"{big.name}, b = 6, {loose.method}",
                informative=True,
            )
        )
    # 2a. against the kernel at b = 6
    k6, d6 = kernel_rows.get((small.name, 6)), diff_small.get(6)
    if k6 is not None and d6 is not None:
        out.append(
            Target(
                "≥ 10× faster than direct kernel summation at b = 6 (aggregation phase, ε)",
                f"kernel {k6.aggregation:.2f} s, diffusion {d6.aggregation:.2f} s "
                f"(whole runs {k6.wall:.2f} s vs {d6.wall:.2f} s)",
                k6.aggregation / d6.aggregation,
                10.0,
                True,
                f"{small.name}, b = 6",
            )
        )
    k3 = kernel_rows.get((small.name, 3))
    if k3 is not None and k6 is not None:
        growth = math.log(k6.aggregation / k3.aggregation) / math.log(2)
        out.append(
            Target(
                "kernel cost growth with b (expected ~ (b/Δx)^3): exponent from b = 3 → 6",
                f"{k3.aggregation:.2f} s → {k6.aggregation:.2f} s",
                growth,
                3.0,
                False,
                f"{small.name}",
                informative=True,
            )
        )
    # 2b. flat in b: every method run at b = 3 and 12 on one scene (eps + u + F, 1 rank)
    by_method: dict[tuple[str, str], dict[float, Row]] = {}
    for r in bench.rows:
        if r.fields == "ε+u+F" and r.ranks == 1 and r.family not in ("baseline", "scipy", "PCM"):
            by_method.setdefault((r.scene, r.method), {})[r.b] = r
    for (scene_name, label), rows in by_method.items():
        if 3 in rows and 12 in rows:
            r3, r12 = rows[3], rows[12]
            out.append(
                Target(
                    "diffusion cost nearly flat in b: smooth time(b = 12) / time(b = 3) ≤ 1.5",
                    f"{r3.smooth:.2f} s ({r3.iterations} it) → {r12.smooth:.2f} s ({r12.iterations} it)",
                    r12.smooth / r3.smooth,
                    1.5,
                    False,
                    f"{scene_name}, ε+u+F, {label}",
                    "PCG iterations per solve grow with D Δt/Δx² = b²/(4 N Δx²)"
                    if "PCG" in label
                    else "",
                    informative=label != best.label,
                )
            )
    # 3. against the hand-made pipeline
    for prow, urow in pipe.values():
        if urow is None:
            continue
        out.append(
            Target(
                f"whole utility run ≤ 0.5 × hand-made laplacianFoam pipeline, same N = 6 ({prow.fields})",
                f"utility {urow.wall:.2f} s, pipeline {prow.wall:.2f} s "
                f"(laplacianFoam processes {prow.aggregation:.2f} s)",
                urow.wall / prow.wall,
                0.5,
                False,
                f"{prow.scene}, b = 6",
                _phases(urow),
            )
        )
    # 4. bandwidth
    bpc = pcg_dic_bytes_per_cell(scenes[top.scene].faces_per_cell)
    if top.explicit_steps and top.smooth > 0:
        spc = explicit_step_bytes_per_cell(scenes[top.scene].faces_per_cell)
        gbs = spc * top.cells * top.explicit_steps / top.smooth / 1e9
        out.append(
            Target(
                "smoothing phase ≥ 50 % of the STREAM-triad bandwidth (1 rank vs 1 thread)",
                f"{gbs:.2f} GB/s of {stream.get(1, nan):.2f} GB/s; model {spc:.0f} B/cell/step, "
                f"{top.explicit_steps} explicit steps",
                gbs / stream.get(1, nan),
                0.5,
                True,
                f"{top.scene}, {top.method}",
                f"{1e9 * top.smooth / (top.cells * top.explicit_steps):.1f} ns per cell-step",
            )
        )
    if top.iterations and top.smooth > 0:
        gbs = bpc * top.cells * top.iterations / top.smooth / 1e9
        per_solve = bpc * top.iterations / max(top.solves, 1)
        out.append(
            Target(
                "smoothing phase ≥ 50 % of the STREAM-triad bandwidth (1 rank vs 1 thread)",
                f"{gbs:.2f} GB/s of {stream.get(1, nan):.2f} GB/s; model {bpc:.0f} B/cell/iteration, "
                f"{per_solve:.0f} B/cell/solve ({top.iterations / max(top.solves, 1):.1f} it/solve)",
                gbs / stream.get(1, nan),
                0.5,
                True,
                f"{top.scene}, {top.method}",
                f"{1e9 * top.smooth / (top.cells * max(top.iterations, 1)):.1f} ns per cell-iteration",
            )
        )
    # 5. scaling
    pts = [(r.cells, r.total, r.smooth) for r in scaling.values() if r is not None]
    if len(pts) >= 2:
        pts.sort()
        x = np.log([p[0] for p in pts])
        for label, col, info in (
            ("utility total", 1, False),
            ("smoothing", 2, True),
        ):
            y = np.log([p[col] for p in pts])
            alpha = float(np.polyfit(x, y, 1)[0])
            out.append(
                Target(
                    f"scaling: time ∝ N_cells^α with α ≤ 1.1 ({label})",
                    ", ".join(f"{p[0]} cells {p[col]:.2f} s" for p in pts),
                    alpha,
                    1.1,
                    False,
                    " → ".join(f"{round(p[0] ** (1 / 3))}³" for p in pts) + f", {best.label}",
                    informative=info,
                )
            )
        if len(pts) >= 3:
            for label, col in (("utility total", 1), ("smoothing", 2)):
                alpha = math.log(pts[-1][col] / pts[-2][col]) / math.log(pts[-1][0] / pts[-2][0])
                out.append(
                    Target(
                        f"scaling without the in-cache smallest scene ({label})",
                        f"{pts[-2][0]} → {pts[-1][0]} cells: {pts[-2][col]:.2f} → {pts[-1][col]:.2f} s",
                        alpha,
                        1.1,
                        False,
                        f"{round(pts[-2][0] ** (1 / 3))}³ → {round(pts[-1][0] ** (1 / 3))}³",
                        informative=True,
                    )
                )
    par = big_rows.get("parallel")
    if par is not None:
        speed = top.total / par.total
        out.append(
            Target(
                f"{par.ranks} ranks ≥ 1.7× faster than 1 rank (utility total; efficiency = speed-up / ranks)",
                f"{top.total:.2f} s → {par.total:.2f} s, efficiency {100 * speed / par.ranks:.0f} %; "
                f"whole process {top.wall:.2f} s → {par.wall:.2f} s; smoothing {top.smooth:.2f} → {par.smooth:.2f} s",
                speed,
                1.7,
                True,
                f"{big.name}, {best.label}",
                _phases(par),
            )
        )
    # 6. set-up
    read_locate = (0 if math.isnan(top.read) else top.read) + top.locate
    out.append(
        Target(
            "read + locate ≤ smoothing time",
            f"read {top.read:.2f} s + locate {top.locate:.2f} s vs smooth {top.smooth:.2f} s",
            read_locate / top.smooth,
            1.0,
            False,
            f"{top.scene}, {top.method}",
            _phases(top),
        )
    )
    out.append(
        Target(
            "Python runner adds ≤ 10 % to the utility's own wall time",
            f"run_aggregate {overhead['runner']:.2f} s vs utility process {overhead['direct']:.2f} s",
            overhead["overhead"],
            0.10,
            False,
            f"{scenes['box64'].name if 'box64' in scenes else ''}, {best.label}",
        )
    )
    # 7. memory
    for row in (top, par):
        if row is None or math.isnan(row.rss_mb):
            continue
        budget = (1.5e3 * row.cells / row.ranks + 200 * row.particles) / 1e6
        out.append(
            Target(
                "peak RSS ≤ 1.5 KB/cell + 200 B/particle"
                + (" (per rank, cells/ranks)" if row.ranks > 1 else ""),
                f"{row.rss_mb:.0f} MB of {budget:.0f} MB "
                f"({1e6 * row.rss_mb / row.cells * row.ranks:.0f} B/cell all-in)",
                row.rss_mb / budget,
                1.0,
                False,
                f"{row.scene}, {row.ranks} rank(s)",
            )
        )
    return out


# --------------------------------------------------------------------------------------------
# Report: table, figure, docs
# --------------------------------------------------------------------------------------------


def _load() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "?"


def _machine_info() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 1024**2:.0f} GB"
    except OSError:
        pass
    root = Path(__file__).resolve().parents[2]

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
            ).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return "?"

    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory": mem,
        "kernel": platform.release(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "commit": git("rev-parse", "HEAD"),
        "dirty": bool(dirty) and dirty != "?",
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "load_start": _load(),
        "openfoam": _foam_version(),
    }


def _foam_version() -> str:
    try:
        return _env().get("WM_PROJECT_VERSION", "?")
    except DiffaggError:
        return "?"


_COLUMNS = [
    ("group", lambda r: r.group),
    ("scene", lambda r: r.scene),
    ("b/d_p", lambda r: f"{r.b:g}"),
    ("fields", lambda r: r.fields),
    ("method", lambda r: r.method),
    ("ranks", lambda r: str(r.ranks)),
    ("err ε %", lambda r: _pct(r.err_alpha)),
    ("err max %", lambda r: "–" if math.isnan(r.err_momentum) else _pct(r.err_max)),
    ("wall s", lambda r: _fmt(r.wall)),
    ("read s", lambda r: _fmt(r.read)),
    ("locate s", lambda r: _fmt(r.locate)),
    ("seed s", lambda r: _fmt(r.seed, 3)),
    ("smooth s", lambda r: _fmt(r.smooth)),
    ("write s", lambda r: _fmt(r.write)),
    ("aggr. s", lambda r: _fmt(r.aggregation)),
    ("solves", lambda r: f"{r.solves:g}" if r.solves else "–"),
    ("iterations", lambda r: str(r.iterations) if r.iterations else "–"),
    ("peak RSS MB", lambda r: _fmt(r.rss_mb, 0)),
    ("conservation", lambda r: f"{r.conservation:.0e}" if not math.isnan(r.conservation) else "–"),
    ("neg. cells", lambda r: str(r.negative_cells)),
]


def markdown_table(rows: Iterable[Row]) -> str:
    head = "| " + " | ".join(c for c, _ in _COLUMNS) + " |"
    sep = "|" + "|".join("---" for _ in _COLUMNS) + "|"
    body = ["| " + " | ".join(f(r) for _, f in _COLUMNS) + " |" for r in rows]
    return "\n".join([head, sep, *body])


def targets_table(targets: Iterable[Target]) -> str:
    lines = [
        "| target | measured | ratio | limit | verdict | where | what the time is spent on |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in targets:
        sign = "≥" if t.higher_is_better else "≤"
        lines.append(
            f"| {t.name} | {t.measured} | {t.ratio:.3g} | {sign} {t.limit:g} | **{t.verdict}** | {t.where} | {t.limits} |"
        )
    return "\n".join(lines)


_MARKERS = {
    "PCM": ("s", "black"),
    "implicitEuler": ("o", "tab:blue"),
    "crankNicolson": ("^", "tab:orange"),
    "explicitEuler": ("v", "tab:green"),
    "richardson": ("D", "tab:purple"),
    "firstMoment": ("P", "tab:pink"),
    "baseline": ("*", "tab:red"),
    "kernel": ("X", "tab:brown"),
    "pipeline": ("h", "tab:olive"),
    "scipy": ("d", "tab:cyan"),
}


def pareto_front(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Points not beaten in both time and error, sorted by time."""
    front, best_err = [], math.inf
    for t, e in sorted(points):
        if e < best_err:
            front.append((t, e))
            best_err = e
    return front


def _scatter(ax: Any, rows: Sequence[Row], attr: str, seen: set[str], tag_scene: bool) -> None:
    """Points of the rows on one axis, one Pareto front per field set."""
    fronts: dict[str, list[tuple[float, float]]] = {}
    for r in rows:
        t, e = getattr(r, attr), r.err_alpha
        if math.isnan(t) or math.isnan(e) or t <= 0:
            continue
        marker, color = _MARKERS.get(r.family, ("o", "gray"))
        label = r.family if r.family not in seen else None
        seen.add(r.family)
        ax.loglog(
            t,
            100 * e,
            marker,
            color=color,
            ms=10 if r.family == "baseline" else 6,
            mfc="none" if r.fields == "ε" else color,
            label=label,
        )
        text = str(r.n_steps) if r.n_steps else ("auto" if r.family == "explicitEuler" else "")
        if tag_scene:
            text = f"{r.scene} b={r.b:g}" + (f" np={r.ranks}" if r.ranks > 1 else "")
        if text:
            ax.annotate(
                text,
                (t, 100 * e),
                textcoords="offset points",
                xytext=(4, 3),
                fontsize=7,
                color=color,
            )
        fronts.setdefault(r.fields, []).append((t, 100 * e))
    if not tag_scene:
        for fields, pts in fronts.items():
            front = pareto_front(pts)
            if len(front) > 1:
                ax.step(
                    *zip(*front),
                    where="post",
                    color="gray",
                    lw=0.8,
                    ls="--" if fields == "ε" else ":",
                    label=f"Pareto front, {fields}",
                )


def figure(rows: Sequence[Row], path: Path, title: str, others: Sequence[Row] = ()) -> None:
    """Pareto chart: error of eps against aggregation time and against whole-run wall time
    (box64, b = 6), and the other scenes against whole-run wall time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(15, 11.5))
    grid = fig.add_gridspec(2, 2)
    axes = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])]
    seen: set[str] = set()
    _scatter(axes[0], rows, "aggregation", seen, False)
    axes[0].set_xlabel("aggregation time [s] (seed + smooth; pipeline: its laplacianFoam runs)")
    _scatter(axes[1], rows, "wall", seen, False)
    axes[1].set_xlabel("whole-run wall time [s] (process: start-up, mesh, I/O included)")
    axes[0].set_title(title, fontsize=10)
    axes[1].set_title(title, fontsize=10)
    if others:
        axes.append(fig.add_subplot(grid[1, :]))
        _scatter(axes[2], others, "wall", seen, True)
        axes[2].set_xlabel("whole-run wall time [s]")
        axes[2].set_title("other scenes and bandwidths (labels: scene, b / d_p)", fontsize=10)
    handles, labels = [], []
    from matplotlib.ticker import NullFormatter

    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("L2 error of ε_s against the exact reference [%]")
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    axes[0].legend(handles, labels, fontsize=8, loc="upper right")
    fig.suptitle("Speed against error (open markers: ε alone; filled: ε + u_s + F; numbers: N)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_docs(result: dict[str, Any], out: Path, command: str) -> Path:
    """Write ``benchmarks.md`` and ``benchmarks-pareto.png`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    info, rows, targets = result["info"], result["rows"], result["targets"]
    main = "box64"
    shown = [r for r in rows if "tolerance study" not in r.method]
    fig_rows = [r for r in shown if r.scene == main and r.b == 6 and r.ranks == 1]
    others = [r for r in shown if r not in fig_rows]
    figure(
        fig_rows,
        out / "benchmarks-pareto.png",
        f"{main}: 64³ cells, Δx = d_p, ε ≈ 0.3, b = 6 d_p",
        others,
    )
    scenes: dict[str, Scene] = result["scenes"]
    scene_lines = "\n".join(
        f"| {s.name} | {s.kind} | {s.n_cells} | {s.n_particles} | {s.faces_per_cell:.2f} | {s.build_time:.1f} |"
        for s in scenes.values()
    )
    n_fail = sum(1 for t in targets if t.verdict == "FAIL")
    n_graded = sum(1 for t in targets if t.verdict in ("PASS", "FAIL"))
    load_note = (
        f"Load average (1, 5, 15 min) at the start: {info['load_start']}; at the end: {info['load_end']} "
        f"on {info['cores']} cores"
    )
    text = f"""# Benchmarks: speed against error

Generated by `{command}` — do not edit by hand; rerun the command.{
        " (This report was rewritten with `--report-only` from the saved measurements of that run.)"
        if result.get("regenerated")
        else ""
    }
{"This is the **quick** subset (box32/box64 only)." if result["quick"] else "Full set."}

| | |
|---|---|
| date | {info["date"]} |
| commit | `{info["commit"]}`{
        " (with uncommitted changes in the work tree)" if info["dirty"] else ""
    } |
| machine | {info["cpu"]}, {info["cores"]} cores, {info["memory"]}, Linux {info["kernel"]} |
| software | OpenFOAM {info["openfoam"]}, Python {info["python"]}, numpy {info["numpy"]} |
| utility measured | `libdiffusionAggregation.so` built {info.get("built", "?")}, sha256 `{
        info.get("library", "?")
    }…` (copied at the start; every row ran this build) |
| machine load | {load_note}{
        ""
        if _idle(info)
        else " — **other jobs shared the machine**: wall times are inflated and noisy, ratios less so"
    } |
| STREAM triad | {", ".join(f"{t} thread(s): {v:.1f} GB/s" for t, v in result["stream"].items())} |
| benchmark wall time | {result["elapsed"] / 60:.1f} min (of which exact references {
        result["reference_time"]:.0f} s) |
| fastest route at equal or lower error | {result["best"]} |

![Pareto chart](benchmarks-pareto.png)

## Targets

{n_fail} of {n_graded} graded targets not met ("info" lines are context, not targets).

{targets_table(targets)}

## Where the smoothing time goes

{_cost_text(result)}

## Scenes

Walls on every side; one diameter d_p = 1 mm; random positions (seeded), mean ε_s = 0.3;
u_p = (0.1, 0, −0.05) + 0.05·N(0, 1) m/s, f_p = (0, 0, 2) µN + 1 µN·N(0, 1).

| scene | mesh | cells | particles | internal faces / cell | build s |
|---|---|---|---|---|---|
{scene_lines}

## All rows

Error: relative volume-weighted L2 error against the exact cell-averaged Gaussian (variance b²/2
per axis, mirror images at the walls) of the true particle positions; "max" is the largest of
the errors of ε_s, ε_s·u_s and F. Times: `wall` is the whole process; read, locate, seed, smooth,
write come from the utility's summary; "aggr." is seed + smooth (pipeline: its laplacianFoam
processes; scipy: PCM + filter). Conservation: largest relative difference between cell integral
and particle sum over all components. Peak RSS: largest process of the run (per rank in parallel).

{markdown_table(rows)}

## Method notes

{_notes()}
"""
    path = out / "benchmarks.md"
    path.write_text(text)
    return path


def _cost_text(result: dict[str, Any]) -> str:
    models = result.get("cost_model") or {}
    if not models:
        return "(not enough matrix-reused PCG/DIC routes to fit a cost model)"
    bpc = pcg_dic_bytes_per_cell(HEX_FACES_PER_CELL)
    stream1 = result["stream"].get(1, math.nan)
    lines = [
        (
            "Straight-line fit of smoothing time against PCG/DIC iterations over the implicit-Euler "
            "N = 6 routes with the matrix reused (same 42 solves, different tolerances): the cost of "
            "one iteration, and the fixed cost of one solve (right-hand side, solver and "
            "preconditioner set-up, initial residual and norm factor, the conservation correction's "
            "explicit Laplacian, copies), which does not depend on the tolerance. Once the "
            "tolerance is loose, the fixed cost is a large part of the smoothing time."
        ),
        "",
        (
            "| scene | routes fitted | ms per iteration | ns per cell-iteration | GB/s at "
            f"{bpc:.0f} B/cell-iteration | of STREAM (1 thread, {stream1:.1f} GB/s) | "
            "fixed ms per solve | = iterations |"
        ),
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, m in models.items():
        gbs = bpc / m["ns_per_cell_iteration"]
        lines.append(
            f"| {name} | {m['points']} | {1e3 * m['iteration_s']:.2f} | "
            f"{m['ns_per_cell_iteration']:.1f} | {gbs:.1f} | {100 * gbs / stream1:.0f} % | "
            f"{1e3 * m['solve_s']:.1f} | {m['solve_in_iterations']:.1f} |"
        )
    lines += [
        "",
        (
            "More than 100 % of STREAM means the matrix and vectors are served largely from the "
            f"last-level cache ({_cache_bytes() >> 20} MiB reported here) rather than memory; the "
            "STREAM arrays are 4× that cache."
        ),
    ]
    return "\n".join(lines)


def _idle(info: dict[str, Any]) -> bool:
    try:
        loads = [float(v) for v in info["load_start"].split()[:1] + info["load_end"].split()[:1]]
        return max(loads) < 0.5 * (info["cores"] or 1)
    except (ValueError, KeyError, AttributeError):
        return False


def _notes() -> str:
    """The module docstring's definitions as a markdown list."""
    doc = __doc__ or ""
    start = doc.find("Definitions\n")
    if start < 0:
        return ""
    items: list[list[str]] = []
    for line in doc[start:].splitlines()[2:]:
        if not line.strip():
            continue
        if line.startswith("    ") and items:
            items[-1].append(line.strip())
        else:
            items.append([line.strip()])
    return "\n".join(f"- **{it[0]}**: {' '.join(it[1:])}" for it in items)


def main(argv: Sequence[str] | None = None) -> int:
    """``python3 -m diffagg.bench [--quick] [--out DIR] [--work DIR] [--np N] [--repeat K]``."""
    parser = argparse.ArgumentParser(prog="diffagg bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="box32/box64 subset (≤ 3 min)")
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder of benchmarks.md (default: docs/ of the source tree)",
    )
    parser.add_argument(
        "--work", type=Path, default=None, help="scratch folder (kept; scenes are reused)"
    )
    parser.add_argument("--np", type=int, default=2, help="ranks of the parallel row (default 2)")
    parser.add_argument(
        "--repeat", type=int, default=1, help="repeats of the small-scene runs (best kept)"
    )
    parser.add_argument(
        "--tet-cells", type=float, default=1e6, help="cells of the tet scene (full set)"
    )
    parser.add_argument("--no-docs", action="store_true", help="print only; write no docs")
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="do not measure: rewrite the report from the state saved in --work by the last run",
    )
    args = parser.parse_args(argv)
    if (
        os.environ.get("OPENBLAS_NUM_THREADS") is None
        and os.environ.get("DIFFAGG_BENCH_CHILD") is None
    ):
        # one BLAS thread: on a shared machine threads fight; re-run with the variables set
        env = dict(
            os.environ,
            OPENBLAS_NUM_THREADS="1",
            OMP_NUM_THREADS="1",
            MKL_NUM_THREADS="1",
            DIFFAGG_BENCH_CHILD="1",
        )
        cmd = [sys.executable, "-m", "diffagg.bench", *(argv if argv is not None else sys.argv[1:])]
        return subprocess.call(cmd, env=env)
    keep = args.work is not None
    if args.report_only and not keep:
        parser.error("--report-only needs --work (the folder of the run to report)")
    try:
        result = report_from_state(args.work) if args.report_only else run(args)
        result["regenerated"] = bool(args.report_only)
    except DiffaggError as exc:
        print(f"diffagg bench: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    finally:
        pass
    print()
    print(markdown_table(result["rows"]))
    print()
    print(targets_table(result["targets"]))
    if not args.no_docs:
        out = args.out or Path(__file__).resolve().parents[2] / "docs"
        command = "python3 -m diffagg.bench" + (" --quick" if result["quick"] else "")
        path = write_docs(result, out, command)
        print(f"\nwrote {path} and {out / 'benchmarks-pareto.png'}")
    if not keep:
        shutil.rmtree(result["work"], ignore_errors=True)
    return 0


if __name__ == "__main__":
    # run as diffagg.bench, not __main__, so that the saved state unpickles anywhere
    import importlib

    sys.exit(importlib.import_module("diffagg.bench").main())
