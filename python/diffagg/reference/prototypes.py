"""Python prototypes of the C++ models: firstMoment seeding and the utility's finite-volume
diffusion on box grids."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from .._exceptions import ConfigError
from ._grid import Array, Boundary, Edges, check_boundary, grid_volumes, to_cells
from .rivals import host_cells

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
    kinds = check_boundary(boundary)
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
    return out / grid_volumes(ed)


def _laplacian(edges: Edges, kinds: Sequence[str]):  # type: ignore[no-untyped-def]
    """Sparse FV Laplacian (volume-integrated, 'Gauss linear uncorrected'), zero-flux walls."""
    import scipy.sparse as sp

    ed = [np.asarray(e, dtype=np.float64) for e in edges]
    shape = tuple(e.size - 1 for e in ed)
    n = int(np.prod(shape))
    index = np.arange(n).reshape(shape, order="F")
    vol = to_cells(grid_volumes(ed))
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

    kinds = check_boundary(boundary)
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
