"""Reference aggregation methods: exact answers and the competing methods, in numpy/scipy.

Everything here works on numpy arrays and needs no OpenFOAM run. Cartesian fields are arrays of
shape ``(nx, ny, nz)`` on a grid given by its cell edges per axis; :func:`to_cells` ravels them in
the order ``blockMesh`` numbers the cells of one block (x fastest).

Conventions (as the C++ utility): bandwidth ``b``, Gaussian variance ``b**2 / 2`` per direction
(``sigma = b / sqrt(2)``, ``D * tau = b**2 / 4``); densities are amounts per unit volume.

Contents
--------
Exact reference
    :func:`gaussian_cell_average` (cell averages on Cartesian grids: erf differences per axis,
    mirror images at walls -- the exact zero-flux solution, corners included -- and periodic
    images on cyclic axes); :func:`gaussian_density` (point values, same images);
    :func:`cell_average` (cell averages on any mesh by tetrahedral quadrature, see
    :func:`read_poly_mesh` and :func:`cell_tets`); for scenes of 10^5-10^6 particles the same
    sums with the particles' offsets inside their cells Chebyshev-interpolated
    (:func:`separable_gaussian`, :func:`exact_box_reference`; on tets
    :func:`exact_tet_reference`), exact to ~1e-6 relative.
Competing methods
    :func:`pcm` / :func:`pcm_cartesian` (particle centroid method), :func:`kernel_method`
    (Xiao & Sun 2011: Gaussian cut at 3 sigma, normalised per particle), :func:`analytical_method`
    (exact sphere--cell overlap volumes, :func:`sphere_box_overlap`), :func:`two_grid_method`
    (Deb & Tafti 2013).
Diffusion prototypes
    :func:`first_moment_seed` (host + face neighbours, first moment exact, non-negative) and
    :func:`fv_diffusion` (the finite-volume scheme of the utility, implicit Euler / Richardson,
    on Cartesian grids with a sparse direct solver), used to design the C++ models.
Error measures
    :func:`l2_error` (relative, volume weighted).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.special import ndtr

from ._exceptions import ConfigError, PathLike, ReadError

__all__ = [
    "analytical_method",
    "box_edges",
    "cell_average",
    "cell_tets",
    "exact_box_reference",
    "exact_tet_reference",
    "first_moment_seed",
    "fv_diffusion",
    "gaussian_cell_average",
    "gaussian_density",
    "interpolation_order",
    "kernel_method",
    "l2_error",
    "pcm",
    "pcm_cartesian",
    "read_poly_mesh",
    "separable_gaussian",
    "sphere_box_overlap",
    "to_cells",
    "two_grid_method",
    "uniform_edges",
]

Array = npt.NDArray[np.float64]
Edges = Sequence[npt.ArrayLike]
Boundary = Sequence[str]
_SQRT2 = np.sqrt(2.0)
#: Gaussian tail beyond which images are dropped (in sigma): Phi(-12) ~ 2e-33
_REACH = 12.0


# --------------------------------------------------------------------------------------------
# Grids
# --------------------------------------------------------------------------------------------


def uniform_edges(
    n: Sequence[int], lengths: Sequence[float], origin: Sequence[float] = (0, 0, 0)
) -> list[Array]:
    """Cell edges of a uniform box grid: three arrays of ``n[i] + 1`` coordinates."""
    return [origin[i] + np.linspace(0.0, lengths[i], int(n[i]) + 1) for i in range(3)]


def box_edges(case: PathLike, decimals: int = 12) -> list[Array]:
    """Cell edges of a one-block ``blockMesh`` box (also graded) from ``constant/polyMesh/points``.

    Parameters
    ----------
    case
        The case folder.
    decimals
        Coordinates are rounded to this many decimals relative to the box size before the
        distinct values are taken.

    Returns
    -------
    list of numpy.ndarray
        Sorted distinct point coordinates per axis.
    """
    from ._foamio import read_field_list

    points = read_field_list(Path(case) / "constant" / "polyMesh" / "points")
    scale = float(np.abs(points).max()) or 1.0
    return [np.unique(np.round(points[:, i] / scale, decimals)) * scale for i in range(3)]


def to_cells(field: npt.ArrayLike) -> Array:
    """Ravel an ``(nx, ny, nz)`` Cartesian field in ``blockMesh`` cell order (x fastest)."""
    return np.asarray(field, dtype=np.float64).ravel(order="F")


def _check_boundary(boundary: Boundary | str) -> list[str]:
    kinds = [boundary] * 3 if isinstance(boundary, str) else list(boundary)
    if len(kinds) != 3 or any(k not in ("wall", "cyclic", "empty") for k in kinds):
        raise ConfigError(f"boundary must be wall/cyclic/empty per axis, got {boundary!r}")
    return kinds


def _volumes(edges: Edges) -> Array:
    dx = [np.diff(np.asarray(e, dtype=np.float64)) for e in edges]
    return dx[0][:, None, None] * dx[1][None, :, None] * dx[2][None, None, :]


# --------------------------------------------------------------------------------------------
# Exact Gaussian with images
# --------------------------------------------------------------------------------------------


def _image_offsets(
    length: float, sigma: float, kind: str, reach: float = _REACH
) -> tuple[Array, Array]:
    """Shifts ``m L`` of the periodic lattice of images needed for a ``_REACH * sigma`` tail.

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
        near = np.abs(img - length / 2) < length / 2 + _REACH * sigma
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
    kinds = _check_boundary(boundary)
    sigma = bandwidth / _SQRT2
    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    out = np.zeros(tuple(e.size - 1 for e in ed))
    for start in range(0, len(x), chunk):
        sl = slice(start, start + chunk)
        fx, fy, fz = (axis_fractions(x[sl, i], ed[i], sigma, kinds[i]) for i in range(3))
        out += np.einsum("p,pi,pj,pk->ijk", w[sl], fx, fy, fz, optimize=True)
    return out / _volumes(ed)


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
    kinds = _check_boundary(boundary)
    lo, hi = (np.asarray(c, dtype=np.float64) for c in box)
    sigma = bandwidth / _SQRT2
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


# --------------------------------------------------------------------------------------------
# Cell averages on any mesh: tetrahedral decomposition + conical Gauss product rule
# --------------------------------------------------------------------------------------------


def read_poly_mesh(
    case: PathLike,
) -> tuple[Array, list[npt.NDArray[np.int64]], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Read ``constant/polyMesh`` (points, faces, owner, neighbour), ASCII or binary.

    Returns
    -------
    points, faces, owner, neighbour
        ``(n_points, 3)``, a list of vertex-label arrays, ``(n_faces,)``, ``(n_internal,)``.
    """
    from ._foamio import _arch, _format_of, _open, _read_list, read_field_list

    mesh = Path(case) / "constant" / "polyMesh"
    points = read_field_list(mesh / "points")
    owner = read_field_list(mesh / "owner").astype(np.int64)
    neighbour = read_field_list(mesh / "neighbour").astype(np.int64)
    scanner, header = _open(mesh / "faces")
    cls = header.get("class", "")
    if cls == "faceCompactList":
        binary = _format_of(header, mesh / "faces")
        arch = _arch(header, mesh / "faces")
        offsets = _read_list(scanner, "label", binary, arch).astype(np.int64)
        labels = _read_list(scanner, "label", binary, arch).astype(np.int64)
        faces = [labels[a:b] for a, b in zip(offsets[:-1], offsets[1:])]
    elif cls == "faceList":
        body = scanner.data[scanner.pos :].decode()
        start = body.index("(")
        faces = [
            np.array(m.group(1).split(), dtype=np.int64)
            for m in re.finditer(r"\d+\s*\(([^()]*)\)", body[start + 1 :])
        ]
    else:
        raise ReadError(mesh / "faces", f"unknown faces class {cls!r}")
    return points, faces, owner, neighbour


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


# --------------------------------------------------------------------------------------------
# PCM and the statistical kernel method
# --------------------------------------------------------------------------------------------


def pcm(cells: npt.ArrayLike, weights: npt.ArrayLike, cell_volumes: npt.ArrayLike) -> Array:
    """Particle centroid method on any mesh: host-cell sums divided by the cell volume."""
    vol = np.asarray(cell_volumes, dtype=np.float64)
    return (
        np.bincount(
            np.asarray(cells), weights=np.broadcast_to(weights, np.shape(cells)), minlength=vol.size
        )
        / vol
    )


def host_cells(positions: npt.ArrayLike, edges: Edges) -> npt.NDArray[np.int64]:
    """``(P, 3)`` indices of the Cartesian cells holding each position (clipped to the grid)."""
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    idx = []
    for i, e in enumerate(edges):
        e = np.asarray(e, dtype=np.float64)
        idx.append(np.clip(np.searchsorted(e, x[:, i], side="right") - 1, 0, e.size - 2))
    return np.column_stack(idx)


def pcm_cartesian(positions: npt.ArrayLike, weights: npt.ArrayLike, edges: Edges) -> Array:
    """Particle centroid method on a box grid: ``(nx, ny, nz)`` density."""
    ijk = host_cells(positions, edges)
    shape = tuple(np.size(e) - 1 for e in edges)
    out = np.zeros(shape)
    np.add.at(
        out,
        (ijk[:, 0], ijk[:, 1], ijk[:, 2]),
        np.broadcast_to(np.asarray(weights, dtype=np.float64), (len(ijk),)),
    )
    return out / _volumes(edges)


def kernel_method(
    positions: npt.ArrayLike,
    weights: npt.ArrayLike,
    centres: npt.ArrayLike,
    volumes: npt.ArrayLike,
    bandwidth: float,
    cutoff: float = 3.0,
    normalise: bool = True,
    axes: Sequence[int] = (0, 1, 2),
    thickness: float = 1.0,
) -> Array:
    """The statistical kernel method (Xiao & Sun 2011) on any mesh, at cell centres.

    Each particle spreads its amount to the cells whose centres lie within ``cutoff * sigma``
    with Gaussian weights ``exp(-r**2 / b**2)`` (variance ``b**2 / 2`` per direction). With
    ``normalise`` the weights are divided by their volume-weighted sum, so each particle
    deposits exactly its amount (conservative, no loss at walls); without, by the analytical
    integral of the kernel (mass is lost at walls and cut-off). A particle with no centre in
    reach goes to the nearest centre.

    Parameters
    ----------
    positions, weights
        ``(P, 3)`` positions and ``(P,)`` amounts.
    centres, volumes
        ``(C, 3)`` cell centres and ``(C,)`` volumes.
    bandwidth
        ``b`` (m).
    cutoff
        Cut-off radius in units of ``sigma = b / sqrt(2)``.
    normalise
        Normalise per particle (default) or analytically.
    axes
        Axes along which the kernel spreads (``(0, 1)`` for a 2D slab); distances use these.
    thickness
        Product of the domain sizes along the other axes (analytical normalisation only).

    Returns
    -------
    numpy.ndarray
        ``(C,)`` density.
    """
    from scipy.spatial import cKDTree

    ax = list(axes)
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    w = np.broadcast_to(np.asarray(weights, dtype=np.float64), (len(x),))
    c = np.asarray(centres, dtype=np.float64)
    vol = np.asarray(volumes, dtype=np.float64)
    sigma = bandwidth / _SQRT2
    tree = cKDTree(c[:, ax])
    lists = tree.query_ball_point(x[:, ax], cutoff * sigma)
    sizes = np.array([len(item) for item in lists])
    cell = np.concatenate(
        [np.asarray(item, dtype=np.int64) for item in lists] + [np.zeros(0, np.int64)]
    )
    part = np.repeat(np.arange(len(x)), sizes)
    r2 = ((c[cell][:, ax] - x[part][:, ax]) ** 2).sum(axis=1)
    k = np.exp(-r2 / bandwidth**2)
    out = np.zeros(len(c))
    if normalise:
        norm = np.bincount(part, weights=k * vol[cell], minlength=len(x))
        np.add.at(out, cell, w[part] * k / norm[part])
    else:
        scale = 1.0 / ((bandwidth * np.sqrt(np.pi)) ** len(ax) * thickness)
        np.add.at(out, cell, w[part] * k * scale)
    lonely = np.flatnonzero(sizes == 0)
    if lonely.size:
        _, nearest = tree.query(x[lonely][:, ax])
        np.add.at(out, nearest, w[lonely] / vol[nearest])
    return out


# --------------------------------------------------------------------------------------------
# Analytical method: exact sphere--box overlap volumes
# --------------------------------------------------------------------------------------------


def _half_disk(rho: Array, b: Array) -> Array:
    """Area of the disk of radius ``rho`` (centred at 0) with ``y >= b``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.where(rho > 0, b / np.where(rho > 0, rho, 1), np.sign(b) + (b == 0)), -1, 1)
    return rho**2 * np.arccos(t) - b * np.sqrt(np.maximum(rho**2 - b**2, 0.0))


def _quadrant_pp(rho: Array, b: Array, c: Array) -> Array:
    """Area of the disk of radius ``rho`` with ``y >= b >= 0`` and ``z >= c >= 0``."""
    s = np.sqrt(np.maximum(rho**2 - c**2, 0.0))
    safe = np.where(rho > 0, rho, 1.0)

    def g(y: Array) -> Array:  # antiderivative of sqrt(rho^2 - y^2) - c
        return (
            0.5
            * (
                y * np.sqrt(np.maximum(rho**2 - y**2, 0.0))
                + rho**2 * np.arcsin(np.clip(y / safe, -1, 1))
            )
            - c * y
        )

    return np.where((b < s) & (rho > 0), g(s) - g(np.minimum(b, s)), 0.0)


def _quadrant(rho: Array, b: Array, c: Array) -> Array:
    """Area of the disk of radius ``rho`` with ``y >= b`` and ``z >= c`` (any signs)."""
    ab, ac = np.abs(b), np.abs(c)
    q = _quadrant_pp(rho, ab, ac)
    hb, hc = _half_disk(rho, b), _half_disk(rho, c)
    hmb = _half_disk(rho, ab)  # = area with y >= |b|
    return np.where(
        b >= 0,
        np.where(c >= 0, q, hb - q),
        np.where(c >= 0, hc - q, hc - hmb + q),
    )


def _orthant(r: Array, a: Array, b: Array, c: Array, n: int = 24) -> Array:
    """Volume of the ball of radius ``r`` (centred at 0) with ``x >= a, y >= b, z >= c``.

    Integrates the closed-form disk--quadrant area over x with Gauss--Legendre on the pieces
    between the kinks (``rho(x)`` equal to ``|b|``, ``|c|``, ``sqrt(b^2 + c^2)``), each with a
    cosine map that removes the square-root endpoint behaviour; converged to round-off.
    """
    r, a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (r, a, b, c)))
    lo = np.clip(a, -r, r)
    kinks = []
    for t in (np.abs(b), np.abs(c), np.sqrt(b**2 + c**2)):
        k = np.sqrt(np.maximum(r**2 - t**2, 0.0))
        kinks += [k, -k]
    pts = np.sort(np.stack([lo, r] + [np.clip(k, lo, r) for k in kinks], axis=-1), axis=-1)
    tg, wg = np.polynomial.legendre.leggauss(n)
    theta = (tg + 1) * np.pi / 2  # map [-1, 1] -> [0, pi]; x = p + (q - p) (1 - cos) / 2
    s = (1 - np.cos(theta)) / 2
    ds = np.sin(theta) * np.pi / 4
    total = np.zeros(r.shape)
    for i in range(pts.shape[-1] - 1):
        p, q = pts[..., i], pts[..., i + 1]
        h = q - p
        x = p[..., None] + h[..., None] * s
        rho = np.sqrt(np.maximum(r[..., None] ** 2 - x**2, 0.0))
        area = _quadrant(rho, b[..., None], c[..., None])
        total += h * (area @ (wg * ds))
    return total


def sphere_box_overlap(
    centres: npt.ArrayLike, radii: npt.ArrayLike, lo: npt.ArrayLike, hi: npt.ArrayLike
) -> Array:
    """Exact volume of the intersection of spheres with axis-aligned boxes (broadcast).

    Inclusion--exclusion over the box's eight corners of ball--orthant volumes
    (:func:`_orthant`); exact to round-off (about 1e-13 of the sphere volume).

    Parameters
    ----------
    centres
        ``(..., 3)`` sphere centres.
    radii
        ``(...)`` radii.
    lo, hi
        ``(..., 3)`` lowest and highest box corners.

    Returns
    -------
    numpy.ndarray
        ``(...)`` overlap volumes.
    """
    x = np.asarray(centres, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    a0, a1 = np.asarray(lo, dtype=np.float64) - x, np.asarray(hi, dtype=np.float64) - x
    shape = np.broadcast_shapes(x.shape, a0.shape, a1.shape, r.shape + (3,))
    a0, a1 = np.broadcast_to(a0, shape), np.broadcast_to(a1, shape)
    r = np.broadcast_to(r, shape[:-1])
    total = np.zeros(shape[:-1])
    for sx in (0, 1):
        for sy in (0, 1):
            for sz in (0, 1):
                sign = (-1) ** (sx + sy + sz)
                ax = a1[..., 0] if sx else a0[..., 0]
                ay = a1[..., 1] if sy else a0[..., 1]
                az = a1[..., 2] if sz else a0[..., 2]
                total += sign * _orthant(r, ax, ay, az)
    return np.maximum(total, 0.0)


def analytical_method(positions: npt.ArrayLike, diameters: npt.ArrayLike, edges: Edges) -> Array:
    """The analytical method on a box grid: exact sphere--cell overlap volume / cell volume.

    Each ball's overlaps are computed once per grid vertex near it (ball--orthant volumes at
    the vertices, then inclusion--exclusion per cell), so the cost is ``O(P (d/dx + 2)**3)``.

    Parameters
    ----------
    positions
        ``(P, 3)`` centres.
    diameters
        ``(P,)`` diameters (or a scalar).
    edges
        Cell edges per axis.

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz)`` solid volume fraction. Volume outside the box is lost.
    """
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    r = np.broadcast_to(np.asarray(diameters, dtype=np.float64), (len(x),)) / 2
    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    shape = tuple(e.size - 1 for e in ed)
    out = np.zeros(shape)
    # vertex index ranges per particle and axis
    lo_idx = [
        np.clip(np.searchsorted(ed[i], x[:, i] - r, "right") - 1, 0, shape[i] - 1) for i in range(3)
    ]
    hi_idx = [np.clip(np.searchsorted(ed[i], x[:, i] + r, "left"), 1, shape[i]) for i in range(3)]
    span = [int((hi_idx[i] - lo_idx[i]).max()) for i in range(3)]
    # group particles by nothing: pad every particle to the largest span (vectorised)
    offs = [np.arange(span[i] + 1) for i in range(3)]
    vi = [np.minimum(lo_idx[i][:, None] + offs[i][None], shape[i]) for i in range(3)]
    vx = ed[0][vi[0]] - x[:, 0:1]
    vy = ed[1][vi[1]] - x[:, 1:2]
    vz = ed[2][vi[2]] - x[:, 2:3]
    orth = _orthant(
        r[:, None, None, None], vx[:, :, None, None], vy[:, None, :, None], vz[:, None, None, :]
    )
    cellvol = (
        orth[:, :-1, :-1, :-1]
        - orth[:, 1:, :-1, :-1]
        - orth[:, :-1, 1:, :-1]
        - orth[:, :-1, :-1, 1:]
        + orth[:, 1:, 1:, :-1]
        + orth[:, 1:, :-1, 1:]
        + orth[:, :-1, 1:, 1:]
        - orth[:, 1:, 1:, 1:]
    )
    ci = [lo_idx[i][:, None] + offs[i][None, :-1] for i in range(3)]
    valid = (
        (ci[0] < shape[0])[:, :, None, None]
        & (ci[1] < shape[1])[:, None, :, None]
        & (ci[2] < shape[2])[:, None, None, :]
    )
    # padded cells past a particle's own range have zero width in vi (clamped) -> zero volume
    I = np.broadcast_to(np.minimum(ci[0], shape[0] - 1)[:, :, None, None], cellvol.shape)
    J = np.broadcast_to(np.minimum(ci[1], shape[1] - 1)[:, None, :, None], cellvol.shape)
    K = np.broadcast_to(np.minimum(ci[2], shape[2] - 1)[:, None, None, :], cellvol.shape)
    np.add.at(out, (I[valid], J[valid], K[valid]), np.maximum(cellvol[valid], 0.0))
    return out / _volumes(ed)


# --------------------------------------------------------------------------------------------
# Two-grid formulation (Deb & Tafti 2013)
# --------------------------------------------------------------------------------------------


def two_grid_method(
    positions: npt.ArrayLike,
    diameters: npt.ArrayLike,
    edges: Edges,
    coarse_size: float,
    boundary: Boundary | str = "wall",
) -> Array:
    """The two-grid formulation (Deb & Tafti 2013) on a uniform box grid.

    The solid fraction is computed on a coarser particle grid (cell size ``>= coarse_size``,
    a whole number of fine cells, e.g. 3 d_p) by exact sphere--cell overlaps, then interpolated
    (multi-)linearly from the coarse cell centres to the fine cell centres (constant beyond the
    outermost coarse centres). Axes with one fine cell are not coarsened.

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz)`` solid fraction on the fine grid. Linear interpolation does not conserve
        exactly (the error is reported by the cases).
    """
    from scipy.interpolate import RegularGridInterpolator

    kinds = _check_boundary(boundary)
    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    coarse = []
    for i, e in enumerate(ed):
        n = e.size - 1
        dx = (e[-1] - e[0]) / n
        m = max(1, int(np.ceil(coarse_size / dx - 1e-9))) if n > 1 else 1
        while n % m and m < n:
            m += 1
        coarse.append(e[::m] if n % m == 0 else e[[0, -1]])
    eps_c = analytical_method(positions, diameters, coarse)
    cc = [(e[1:] + e[:-1]) / 2 for e in coarse]
    fc = [(e[1:] + e[:-1]) / 2 for e in ed]
    if any(k == "cyclic" for k in kinds):  # pad periodically for interpolation
        for i, k in enumerate(kinds):
            if k == "cyclic" and cc[i].size > 1:
                length = ed[i][-1] - ed[i][0]
                cc[i] = np.concatenate([[cc[i][-1] - length], cc[i], [cc[i][0] + length]])
                eps_c = np.concatenate(
                    [np.take(eps_c, [-1], axis=i), eps_c, np.take(eps_c, [0], axis=i)], axis=i
                )
    keep = [i for i in range(3) if cc[i].size > 1]
    pts = np.meshgrid(*fc, indexing="ij")
    if not keep:
        return np.broadcast_to(eps_c, tuple(f.size for f in fc)).copy()
    sq = eps_c.reshape([cc[i].size for i in keep])
    interp = RegularGridInterpolator(
        [cc[i] for i in keep], sq, method="linear", bounds_error=False, fill_value=None
    )
    q = np.column_stack([np.clip(pts[i].ravel(), cc[i][0], cc[i][-1]) for i in keep])
    return interp(q).reshape(pts[0].shape)


# --------------------------------------------------------------------------------------------
# Diffusion prototypes (the utility's finite-volume scheme on a box grid)
# --------------------------------------------------------------------------------------------


def first_moment_seed(
    positions: npt.ArrayLike,
    weights: npt.ArrayLike,
    edges: Edges,
    boundary: Boundary | str = "wall",
) -> Array:
    """First-moment-corrected seeding on a box grid (the prototype of C++ ``firstMoment``).

    Particle ``p`` in cell ``c`` puts ``w_a = (x_p - x_c)_a / (x_n - x_c)_a`` of its amount in
    the face neighbour ``n`` on the side of the particle along each axis ``a`` and the rest in
    ``c``, so that the deposit's first moment is the particle position exactly. When the weights
    sum above 1 (possible only in 3D, near cell corners) they are scaled to sum to 1: the deposit
    stays non-negative and keeps the moment direction. Walls (no neighbour) take no shift along
    that axis; cyclic axes wrap.

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz)`` density; conservative and non-negative.
    """
    kinds = _check_boundary(boundary)
    x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    w = np.broadcast_to(np.asarray(weights, dtype=np.float64), (len(x),))
    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    shape = tuple(e.size - 1 for e in ed)
    ijk = host_cells(x, ed)
    frac = np.zeros((len(x), 3))
    nb = np.zeros((len(x), 3), dtype=np.int64)
    for a in range(3):
        e, n = ed[a], shape[a]
        if n == 1:
            nb[:, a] = ijk[:, a]
            continue
        c = (e[1:] + e[:-1]) / 2
        i = ijk[:, a]
        delta = x[:, a] - c[i]
        j = np.where(delta >= 0, i + 1, i - 1)
        if kinds[a] == "cyclic":
            length = e[-1] - e[0]
            jj = j % n
            dist = np.where(
                delta >= 0,
                c[jj] - c[i] + np.where(j >= n, length, 0.0),
                c[i] - c[jj] + np.where(j < 0, length, 0.0),
            )
            j = jj
        else:
            inside = (j >= 0) & (j < n)
            jj = np.clip(j, 0, n - 1)
            dist = np.where(inside, np.abs(c[jj] - c[i]), np.inf)
            j = jj
        frac[:, a] = np.abs(delta) / dist
        nb[:, a] = j
    total = frac.sum(axis=1)
    frac /= np.maximum(total, 1.0)[:, None]
    out = np.zeros(shape)
    np.add.at(out, (ijk[:, 0], ijk[:, 1], ijk[:, 2]), w * (1 - frac.sum(axis=1)))
    for a in range(3):
        idx = ijk.copy()
        idx[:, a] = nb[:, a]
        np.add.at(out, (idx[:, 0], idx[:, 1], idx[:, 2]), w * frac[:, a])
    return out / _volumes(ed)


def _laplacian(edges: Edges, kinds: Sequence[str]):  # type: ignore[no-untyped-def]
    """Sparse FV Laplacian (volume-integrated, 'Gauss linear uncorrected'), zero-flux walls."""
    import scipy.sparse as sp

    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    shape = tuple(e.size - 1 for e in ed)
    n = int(np.prod(shape))
    index = np.arange(n).reshape(shape, order="F")
    vol = to_cells(_volumes(ed))
    rows, cols, vals = [], [], []
    for a in range(3):
        if shape[a] == 1:
            continue
        e = ed[a]
        c = (e[1:] + e[:-1]) / 2
        width = to_cells(
            np.broadcast_to(np.diff(e).reshape([-1 if i == a else 1 for i in range(3)]), shape)
        )
        area = vol / width
        lo = np.take(index, np.arange(shape[a] - 1), axis=a).ravel(order="F")
        hi = np.take(index, np.arange(1, shape[a]), axis=a).ravel(order="F")
        gap = np.diff(c)
        dd = to_cells(
            np.broadcast_to(
                np.concatenate([gap, [np.nan]]).reshape([-1 if i == a else 1 for i in range(3)]),
                shape,
            )
        )
        coef = area[lo] / dd[lo]
        if kinds[a] == "cyclic":
            length = e[-1] - e[0]
            lo2 = np.take(index, [shape[a] - 1], axis=a).ravel(order="F")
            hi2 = np.take(index, [0], axis=a).ravel(order="F")
            d2 = (c[0] + length) - c[-1]
            lo, hi = np.concatenate([lo, lo2]), np.concatenate([hi, hi2])
            coef = np.concatenate([coef, area[lo2] / d2])
        rows += [lo, hi, lo, hi]
        cols += [hi, lo, lo, hi]
        vals += [coef, coef, -coef, -coef]
    L = (
        sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )
        if rows
        else sp.csr_matrix((n, n))
    )
    return L, vol


def fv_diffusion(
    density: npt.ArrayLike,
    edges: Edges,
    bandwidth: float,
    scheme: str = "implicitEuler",
    n_steps: int = 8,
    boundary: Boundary | str = "wall",
) -> Array:
    """Diffuse a Cartesian density to ``D tau = b**2 / 4`` with the utility's FV scheme.

    Parameters
    ----------
    density
        ``(nx, ny, nz)`` seeded density.
    edges
        Cell edges per axis.
    bandwidth
        ``b``.
    scheme
        ``"implicitEuler"`` (``n_steps`` steps), ``"crankNicolson"``, ``"richardson"``
        (``2 u(n) - u(n/2)``: ``n_steps / 2`` + ``n_steps`` steps of implicit Euler),
        ``"exact"`` (the exact matrix exponential of the semi-discrete operator, via
        eigendecomposition per axis; uniform or graded grids).
    n_steps
        Number of steps (``richardson``: the fine sequence; must be even).
    boundary
        Per-axis ``wall``/``cyclic``/``empty``.

    Returns
    -------
    numpy.ndarray
        ``(nx, ny, nz)`` smoothed density.
    """
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    kinds = _check_boundary(boundary)
    rho = np.asarray(density, dtype=np.float64)
    shape = rho.shape
    dtau = bandwidth**2 / 4
    L, vol = _laplacian(edges, kinds)
    A = sp.diags(1.0 / vol) @ L  # d(rho)/dt = A rho
    u0 = to_cells(rho)

    def euler(u: Array, n: int) -> Array:
        lu = spla.splu((sp.identity(len(u)) - (dtau / n) * A).tocsc())
        for _ in range(n):
            u = lu.solve(u)
        return u

    if scheme == "implicitEuler":
        u = euler(u0, n_steps)
    elif scheme == "crankNicolson":
        dt = dtau / n_steps
        lu = spla.splu((sp.identity(len(u0)) - 0.5 * dt * A).tocsc())
        B = sp.identity(len(u0)) + 0.5 * dt * A
        u = u0
        for _ in range(n_steps):
            u = lu.solve(B @ u)
    elif scheme == "richardson":
        if n_steps % 2:
            raise ConfigError("richardson needs an even n_steps")
        u = 2 * euler(u0, n_steps) - euler(u0, n_steps // 2)
    elif scheme == "exact":
        from scipy.linalg import expm

        u = np.asarray(expm((dtau * A).toarray()) @ u0)
    else:
        raise ConfigError(f"unknown scheme {scheme!r}")
    return u.reshape(shape, order="F")


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


def l2_error(
    field: npt.ArrayLike, reference: npt.ArrayLike, volumes: npt.ArrayLike | None = None
) -> float:
    """Relative volume-weighted L2 error ``||field - ref|| / ||ref||``.

    Parameters
    ----------
    field, reference
        Arrays of the same shape (cells, or ``(nx, ny, nz)``).
    volumes
        Cell volumes (same shape or broadcastable); uniform when omitted.
    """
    f = np.asarray(field, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    v = np.ones_like(r) if volumes is None else np.broadcast_to(volumes, r.shape)
    return float(np.sqrt(np.sum(v * (f - r) ** 2) / np.sum(v * r**2)))
