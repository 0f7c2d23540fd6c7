"""Exact references: the cell-averaged Gaussian with mirror and periodic images, on boxes and
on any mesh (tetrahedral quadrature), and its fast separable form for large scenes."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.special import ndtr

from .._exceptions import ConfigError
from .._foamio import read_poly_mesh
from ._grid import REACH, SQRT2, Array, Boundary, Edges, check_boundary, grid_volumes

# --------------------------------------------------------------------------------------------
# Exact Gaussian with images
# --------------------------------------------------------------------------------------------


def _image_offsets(
    length: float, sigma: float, kind: str, reach: float = REACH
) -> tuple[Array, Array]:
    """Shifts ``m L`` of the periodic lattice of images needed for a ``REACH * sigma`` tail.

    Returns ``(shifts, reflect)``: an image of ``x`` is ``shift + x`` (``reflect`` False) or
    ``shift - x`` (``reflect`` True, walls only, the box starting at 0).
    """
    m = int(np.ceil(reach * sigma / length)) + 1
    if kind == "cyclic":
        k = np.arange(-m, m + 1)
        return k * length, np.zeros(k.size, dtype=bool)
    # walls on [0, L]: images 2kL + x and 2kL - x
    k = np.arange(-(m // 2 + 1), m // 2 + 2)
    shifts = np.concatenate([2 * k * length, 2 * k * length])
    reflect = np.concatenate([np.zeros(k.size, bool), np.ones(k.size, bool)])
    return shifts, reflect


def axis_fractions(
    x: npt.ArrayLike, edges: npt.ArrayLike, sigma: float, kind: str = "wall"
) -> Array:
    """Fraction of each particle's 1D Gaussian mass that falls in each cell of one axis.

    Parameters
    ----------
    x
        ``(P,)`` particle coordinates on this axis.
    edges
        ``(n + 1,)`` increasing cell edges; the domain is ``[edges[0], edges[-1]]``.
    sigma
        Standard deviation.
    kind
        ``"wall"`` (zero flux: mirror images, the exact Neumann solution), ``"cyclic"``
        (periodic images) or ``"empty"`` (one cell holding all the mass).

    Returns
    -------
    numpy.ndarray
        ``(P, n)``; each row sums to 1 (to round-off) for walls, cyclic and empty axes.
    """
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    e = np.asarray(edges, dtype=np.float64)
    if kind == "empty":
        if e.size != 2:
            raise ConfigError("an empty axis has exactly one cell")
        return np.ones((x.size, 1))
    lo, length = e[0], e[-1] - e[0]
    shifts, reflect = _image_offsets(length, sigma, kind)
    xr = x - lo
    out = np.zeros((x.size, e.size - 1))
    er = e - lo
    for s, r in zip(shifts, reflect):
        img = s - xr if r else s + xr
        near = np.abs(img - length / 2) < length / 2 + REACH * sigma
        if not near.any():
            continue
        cdf = ndtr((er[None, :] - img[near, None]) / sigma)
        out[near] += np.diff(cdf, axis=1)
    return out


def gaussian_cell_average(
    positions: npt.ArrayLike,
    weights: npt.ArrayLike,
    bandwidth: float,
    edges: Edges,
    boundary: Boundary | str = "wall",
    chunk: int = 4096,
) -> Array:
    """Exact cell averages of the Gaussian kernel field of point particles on a box grid.

    ``rho(y) = sum_p w_p G(y - x_p)`` with ``G`` the Gaussian of variance ``b**2 / 2`` per
    direction, plus its images: mirror images at walls (the exact solution of the diffusion
    equation with zero flux through the walls, corners included) and periodic images along cyclic
    axes. Cell averages are products of erf differences per axis (the kernel is separable), so
    the result is exact to round-off.

    Parameters
    ----------
    positions
        ``(P, 3)`` particle positions inside the box.
    weights
        ``(P,)`` amounts (e.g. particle volumes) or a scalar.
    bandwidth
        ``b`` (m).
    edges
        Cell edges per axis (three increasing arrays; may be graded).
    boundary
        ``"wall"``, ``"cyclic"`` or ``"empty"`` for all axes or one per axis.
    chunk
        Particles per block (memory).

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz)`` cell-averaged density; ``sum(rho * V) == sum(w)`` to round-off.
    """
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    w = np.broadcast_to(np.asarray(weights, dtype=np.float64), (len(x),))
    kinds = check_boundary(boundary)
    sigma = bandwidth / SQRT2
    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    out = np.zeros(tuple(e.size - 1 for e in ed))
    for start in range(0, len(x), chunk):
        sl = slice(start, start + chunk)
        fx, fy, fz = (axis_fractions(x[sl, i], ed[i], sigma, kinds[i]) for i in range(3))
        out += np.einsum("p,pi,pj,pk->ijk", w[sl], fx, fy, fz, optimize=True)
    return out / grid_volumes(ed)


def _axis_density(y: Array, x: Array, sigma: float, lo: float, hi: float, kind: str) -> Array:
    """``(M, P)`` 1D Gaussian density at points ``y`` of particles ``x`` with images."""
    if kind == "empty":
        return np.full((y.size, x.size), 1.0 / (hi - lo))
    length = hi - lo
    shifts, reflect = _image_offsets(length, sigma, kind, reach=9.0)
    yr, xr = y - lo, x - lo
    out = np.zeros((y.size, x.size))
    norm = 1.0 / (sigma * np.sqrt(2 * np.pi))
    for s, r in zip(shifts, reflect):
        img = s - xr if r else s + xr
        if np.all(np.abs(img - length / 2) > length / 2 + 9.0 * sigma):
            continue
        out += norm * np.exp(-0.5 * ((yr[:, None] - img[None, :]) / sigma) ** 2)
    return out


def gaussian_density(
    points: npt.ArrayLike,
    positions: npt.ArrayLike,
    weights: npt.ArrayLike,
    bandwidth: float,
    box: Sequence[Sequence[float]],
    boundary: Boundary | str = "wall",
    chunk: int = 2048,
) -> Array:
    """Point values of the Gaussian kernel field with wall (mirror) and periodic images.

    Parameters
    ----------
    points
        ``(M, 3)`` evaluation points inside the box.
    positions, weights, bandwidth, boundary
        As :func:`gaussian_cell_average`.
    box
        ``(lowest corner, highest corner)`` of the domain.
    chunk
        Evaluation points per block (memory: ``chunk * P`` doubles per axis).

    Returns
    -------
    numpy.ndarray
        ``(M,)`` density.
    """
    y = np.atleast_2d(np.asarray(points, dtype=np.float64))
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    w = np.broadcast_to(np.asarray(weights, dtype=np.float64), (len(x),))
    kinds = check_boundary(boundary)
    lo, hi = (np.asarray(c, dtype=np.float64) for c in box)
    sigma = bandwidth / SQRT2
    out = np.empty(len(y))
    for start in range(0, len(y), chunk):
        sl = slice(start, start + chunk)
        prod = np.ones((len(y[sl]), len(x)))
        for i in range(3):
            prod *= _axis_density(y[sl, i], x[:, i], sigma, lo[i], hi[i], kinds[i])
        out[sl] = prod @ w
    return out


# --------------------------------------------------------------------------------------------
# Exact reference on large boxes: the separable sum with Chebyshev-interpolated offsets
# --------------------------------------------------------------------------------------------


#: 1D interpolation tolerance of :func:`separable_gaussian` (relative to the largest fraction)
REFERENCE_TOL = 1e-6


def _axis_factor(x: Array, grid: Array, sigma: float, length: float, kind: str) -> Array:
    """``(P, n)`` 1D factors of particles at ``x`` with wall images on ``[0, length]``:
    ``kind`` ``"cells"``, the fractions of :func:`axis_fractions` (``grid``: the edges);
    ``"points"``, the densities of :func:`gaussian_density`'s axis factor (``grid``: points)."""
    if kind == "cells":
        return axis_fractions(x, grid, sigma, "wall")
    return _axis_density(np.asarray(grid, dtype=np.float64), np.asarray(x, dtype=np.float64),
                         sigma, 0.0, length, "wall").T  # fmt: skip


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
        return np.diff(ndtr((edges[None, :] - offset[:, None]) / sigma_over_h), axis=1)

    exact = frac(s)
    for m in range(3, 17):
        nodes = _chebyshev_nodes(m)
        if np.abs(_lagrange(s, nodes) @ frac(nodes) - exact).max() <= tol * exact.max():
            return m
    return 16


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
            _axis_factor(pos.ravel(), grids[a], sigma, float(lengths_a[a]), kind).reshape(
                m, nb[a], -1
            )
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
        positions, weights, bandwidth / SQRT2, [length] * 3, [n] * 3, [edges] * 3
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
        positions, weights, bandwidth / SQRT2, [length] * 3, [n_bins] * 3, [points] * 3, "points"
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


# --------------------------------------------------------------------------------------------
# Cell averages on any mesh: tetrahedral decomposition + conical Gauss product rule
# --------------------------------------------------------------------------------------------


def cell_tets(
    points: Array,
    faces: Sequence[npt.ArrayLike],
    owner: npt.ArrayLike,
    neighbour: npt.ArrayLike,
) -> tuple[Array, npt.NDArray[np.int64], int]:
    """Decompose polyhedral cells into tetrahedra (cell point, face centre, edge).

    The cell point is the mean of the cell's face centres; each face is fanned from the mean of
    its vertices, as OpenFOAM does for face and cell geometry.

    Returns
    -------
    tets, tet_cell, n_cells
        ``(T, 4, 3)`` vertices, ``(T,)`` owning cell, number of cells.
    """
    owner = np.asarray(owner, dtype=np.int64)
    neighbour = np.asarray(neighbour, dtype=np.int64)
    n_cells = int(max(owner.max(), neighbour.max() if neighbour.size else -1)) + 1
    sizes = np.array([len(f) for f in faces])
    flat = np.concatenate([np.asarray(f, dtype=np.int64) for f in faces])
    face_of = np.repeat(np.arange(len(faces)), sizes)
    fc = np.zeros((len(faces), 3))
    np.add.at(fc, face_of, points[flat])
    fc /= sizes[:, None]
    # cell point: mean of face centres
    cc = np.zeros((n_cells, 3))
    count = np.zeros(n_cells)
    np.add.at(cc, owner, fc)
    np.add.at(count, owner, 1)
    np.add.at(cc, neighbour, fc[: neighbour.size])
    np.add.at(count, neighbour, 1)
    cc /= count[:, None]
    # edges of each face: (a, b) consecutive vertices
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    pos = np.arange(flat.size) - np.repeat(starts, sizes)
    nxt = flat[np.repeat(starts, sizes) + (pos + 1) % np.repeat(sizes, sizes)]
    a, b = points[flat], points[nxt]
    f = fc[face_of]
    # triangles: one tetrahedron (cell point + the face) instead of three
    base = np.repeat(starts, sizes)
    tri = sizes[face_of] == 3
    keep = ~tri | (pos == 0)
    f = np.where(tri[:, None], points[flat[np.minimum(base + 2, flat.size - 1)]], f)
    a = np.where(tri[:, None], points[flat[base]], a)
    b = np.where(tri[:, None], points[flat[np.minimum(base + 1, flat.size - 1)]], b)
    face_of, f, a, b = face_of[keep], f[keep], a[keep], b[keep]
    tets = [np.stack([cc[owner[face_of]], f, a, b], axis=1)]
    cells = [owner[face_of]]
    internal = face_of < neighbour.size
    tets.append(
        np.stack([cc[neighbour[face_of[internal]]], f[internal], b[internal], a[internal]], axis=1)
    )
    cells.append(neighbour[face_of[internal]])
    return np.concatenate(tets), np.concatenate(cells), n_cells


def _conical_rule(n: int) -> tuple[Array, Array]:
    """Barycentric-free rule on the unit tet: points ``(q, 3)`` in (u, v, w), weights ``(q,)``.

    Collapsed-cube (Duffy) product of Gauss--Legendre rules with the Jacobian ``u**2 v``; exact
    for polynomials of degree ``2 n - 3`` on a tetrahedron.
    """
    t, wt = np.polynomial.legendre.leggauss(n)
    t, wt = (t + 1) / 2, wt / 2
    u, v, w = np.meshgrid(t, t, t, indexing="ij")
    wu, wv, ww = np.meshgrid(wt, wt, wt, indexing="ij")
    weight = (wu * wv * ww * u**2 * v).ravel() * 6.0  # sums to 1 (volume of unit tet x 6)
    return np.column_stack([u.ravel(), v.ravel(), w.ravel()]), weight


def cell_average(
    tets: Array,
    tet_cell: npt.ArrayLike,
    n_cells: int,
    func: Callable[[Array], Array],
    order: int = 4,
    chunk: int = 200_000,
) -> tuple[Array, Array]:
    """Cell averages of ``func`` on a tetrahedral decomposition (:func:`cell_tets`).

    Parameters
    ----------
    tets
        ``(T, 4, 3)`` tetrahedra.
    tet_cell
        ``(T,)`` cell of each tetrahedron.
    n_cells
        Number of cells.
    func
        Vectorised function of ``(M, 3)`` points returning ``(M,)`` values, e.g. a
        ``functools.partial`` of :func:`gaussian_density`.
    order
        Gauss points per direction of the collapsed-cube rule (``order**3`` per tetrahedron).
        Compare two orders to check convergence.
    chunk
        Quadrature points per call of ``func``.

    Returns
    -------
    averages, volumes
        ``(n_cells,)`` cell averages and the cell volumes of the decomposition.
    """
    tet_cell = np.asarray(tet_cell, dtype=np.int64)
    p0, p1, p2, p3 = (tets[:, i] for i in range(4))
    vol = np.abs(np.einsum("ij,ij->i", np.cross(p1 - p0, p2 - p0), p3 - p0)) / 6.0
    uvw, weight = _conical_rule(order)
    u, v, w = uvw[:, 0:1], uvw[:, 1:2], uvw[:, 2:3]
    # x = p0 + u (p1 - p0) + u v (p2 - p1) + u v w (p3 - p2)
    integral = np.zeros(n_cells)
    per = max(1, chunk // len(weight))
    for start in range(0, len(tets), per):
        sl = slice(start, start + per)
        a0, a1, a2, a3 = p0[sl], p1[sl], p2[sl], p3[sl]
        pts = (
            a0[:, None]
            + u[None] * (a1 - a0)[:, None]
            + (u * v)[None] * (a2 - a1)[:, None]
            + (u * v * w)[None] * (a3 - a2)[:, None]
        )
        vals = func(pts.reshape(-1, 3)).reshape(len(a0), -1)
        np.add.at(integral, tet_cell[sl], (vals @ weight) * vol[sl])
    volumes = np.bincount(tet_cell, weights=vol, minlength=n_cells)
    return integral / volumes, volumes
