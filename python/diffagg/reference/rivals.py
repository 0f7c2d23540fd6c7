"""The rival methods: PCM, the statistical kernel method, exact sphere--cell overlaps, the
two-grid formulation."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ._grid import SQRT2, Array, Boundary, Edges, check_boundary, grid_volumes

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
    return out / grid_volumes(edges)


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
    sigma = bandwidth / SQRT2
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
    return out / grid_volumes(ed)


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

    kinds = check_boundary(boundary)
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
