"""diffagg.reference pinned against independent computations (no OpenFOAM needed)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

from diffagg import reference as R


def _brute_density(
    y: np.ndarray, x: np.ndarray, w: np.ndarray, sigma: float, length: np.ndarray, images: int = 6
) -> np.ndarray:
    """Neumann solution on [0, L]^3 by explicit enumeration of all reflected images."""
    out = np.zeros(len(y))
    rng = range(-images, images + 1)
    for p in range(len(x)):
        for m in itertools.product(rng, rng, rng):
            for s in itertools.product((1, -1), repeat=3):
                img = np.array([2 * m[a] * length[a] + s[a] * x[p, a] for a in range(3)])
                r2 = ((y - img) ** 2).sum(axis=1)
                out += w[p] * np.exp(-r2 / (2 * sigma**2)) / (2 * np.pi * sigma**2) ** 1.5
    return out


def test_gaussian_cell_average_matches_brute_force_images() -> None:
    # tiny 3D box with walls; particles near a corner and an edge, b comparable to the box
    length = np.array([1.0, 0.8, 0.6])
    x = np.array([[0.05, 0.04, 0.03], [0.5, 0.77, 0.3], [0.9, 0.1, 0.55]])
    w = np.array([1.0, 2.0, 0.5])
    b = 0.5
    edges = R.uniform_edges((4, 3, 2), length)
    ref = R.gaussian_cell_average(x, w, b, edges, "wall")
    # brute force: 6-point Gauss-Legendre per axis per cell of the enumerated-image density
    t, wt = np.polynomial.legendre.leggauss(6)
    brute = np.zeros(ref.shape)
    for i, j, k in itertools.product(*(range(n) for n in ref.shape)):
        lo = [edges[a][(i, j, k)[a]] for a in range(3)]
        hi = [edges[a][(i, j, k)[a] + 1] for a in range(3)]
        pts = [lo[a] + (t + 1) / 2 * (hi[a] - lo[a]) for a in range(3)]
        g = np.stack(np.meshgrid(*pts, indexing="ij"), -1).reshape(-1, 3)
        ww = np.einsum("i,j,k->ijk", wt, wt, wt).ravel() / 8
        brute[i, j, k] = _brute_density(g, x, w, b / np.sqrt(2), length, images=2) @ ww
    assert np.abs(ref - brute).max() <= 1e-6 * np.abs(brute).max()
    # exact conservation
    vol = np.einsum("i,j,k->ijk", *(np.diff(e) for e in edges))
    assert abs((ref * vol).sum() - w.sum()) <= 1e-13 * w.sum()


def test_gaussian_density_matches_scipy_gaussian_filter_reflect() -> None:
    # fine uniform 2D grid, point masses at cell centres: gaussian_filter(mode='reflect') of the
    # deposit, divided by the cell area, is the sampled Neumann (mirror-image) solution
    n, h = 96, 1.0 / 96
    rng = np.random.default_rng(4)
    idx = rng.integers(0, n, size=(12, 2))
    idx[0] = (0, 0)  # a corner cell
    idx[1] = (n - 1, 3)
    grid = np.zeros((n, n))
    np.add.at(grid, (idx[:, 0], idx[:, 1]), 1.0)
    sigma_cells = 9.0
    filt = gaussian_filter(grid, sigma_cells, mode="reflect", truncate=12.0) / h**2
    c = (np.arange(n) + 0.5) * h
    pts = np.stack(np.meshgrid(c, c, [0.5], indexing="ij"), -1).reshape(-1, 3)
    x = np.column_stack([c[idx[:, 0]], c[idx[:, 1]], np.full(len(idx), 0.5)])
    b = sigma_cells * h * np.sqrt(2)
    dens = R.gaussian_density(pts, x, 1.0, b, ((0, 0, 0), (1, 1, 1)), ("wall", "wall", "empty"))
    assert np.abs(dens.reshape(n, n) - filt).max() <= 1e-6 * filt.max()


def test_cyclic_images_make_a_translation_invariant_field() -> None:
    edges = R.uniform_edges((8, 8, 1), (1.0, 1.0, 0.1))
    bd = ("cyclic", "cyclic", "empty")
    a = R.gaussian_cell_average([[0.0625, 0.0625, 0.05]], 1.0, 0.6, edges, bd)
    b = R.gaussian_cell_average([[0.5625, 0.3125, 0.05]], 1.0, 0.6, edges, bd)
    assert np.allclose(np.roll(a, (4, 2), axis=(0, 1)), b, rtol=1e-12, atol=0)


def test_cell_average_on_tets_matches_separable_formula() -> None:
    # unit cube, 3x3x3 hexes, each split into 6 tetrahedra (Kuhn); walls
    n = 3
    edges = R.uniform_edges((n, n, n), (1, 1, 1))
    x = np.array([[0.2, 0.3, 0.1], [0.8, 0.5, 0.9]])
    w = np.array([1.0, 3.0])
    b = 0.45
    exact = R.to_cells(R.gaussian_cell_average(x, w, b, edges))
    tets, tet_cell = [], []
    corner = np.array(list(itertools.product((0, 1), repeat=3)), dtype=float)
    for cell, (k, j, i) in enumerate(itertools.product(range(n), repeat=3)):
        o = np.array([i, j, k]) / n
        for perm in itertools.permutations(range(3)):
            p = [np.zeros(3)]
            for a in perm:
                q = p[-1].copy()
                q[a] = 1
                p.append(q)
            tets.append(o + np.array(p) / n)
            tet_cell.append(cell)
    del corner
    func = lambda pts: R.gaussian_density(pts, x, w, b, ((0, 0, 0), (1, 1, 1)))
    avg4, vol = R.cell_average(np.array(tets), np.array(tet_cell), n**3, func, order=5)
    assert np.allclose(vol, 1 / n**3, rtol=1e-12)
    assert np.abs(avg4 - exact).max() <= 1e-6 * exact.max()


def test_kernel_method_matches_loops() -> None:
    rng = np.random.default_rng(1)
    c = rng.uniform(0, 1, size=(40, 3))
    vol = rng.uniform(0.5, 1.5, size=40) / 40
    x = rng.uniform(0.2, 0.8, size=(5, 3))
    w = rng.uniform(1, 2, size=5)
    b = 0.3
    got = R.kernel_method(x, w, c, vol, b)
    raw = R.kernel_method(x, w, c, vol, b, normalise=False)
    want = np.zeros(40)
    want_raw = np.zeros(40)
    for p in range(5):
        r = np.linalg.norm(c - x[p], axis=1)
        k = np.where(r <= 3 * b / np.sqrt(2), np.exp(-(r**2) / b**2), 0.0)
        want += w[p] * k / (k @ vol)
        want_raw += w[p] * k / (b * np.sqrt(np.pi)) ** 3
    assert np.allclose(got, want, rtol=1e-12, atol=0)
    assert np.allclose(raw, want_raw, rtol=1e-12, atol=0)
    assert got @ vol == pytest.approx(w.sum(), rel=1e-13)


def test_sphere_box_overlap_closed_forms() -> None:
    r = 0.7
    full = 4 / 3 * np.pi * r**3
    o = np.zeros(3)
    big = 10.0
    cases = {
        "inside": ((-1, -1, -1), (1, 1, 1), full),
        "octant": ((0, 0, 0), (big, big, big), full / 8),
        "quarter": ((0, 0, -big), (big, big, big), full / 4),
        "half": ((-big, -big, 0), (big, big, big), full / 2),
    }
    for h in (0.1, 0.35, 1.2):  # spherical caps of height h
        cases[f"cap{h}"] = ((r - h, -big, -big), (big, big, big), np.pi * h**2 * (3 * r - h) / 3)
    # slab |x| <= a: full - two caps
    a = 0.3
    h = r - a
    cases["slab"] = ((-a, -big, -big), (a, big, big), full - 2 * np.pi * h**2 * (3 * r - h) / 3)
    for name, (lo, hi, want) in cases.items():
        got = float(R.sphere_box_overlap(o, r, np.array(lo, float), np.array(hi, float)))
        assert got == pytest.approx(want, rel=1e-10, abs=1e-14), name


def test_analytical_method_partitions_each_sphere() -> None:
    rng = np.random.default_rng(2)
    edges = R.uniform_edges((7, 6, 5), (1.0, 0.9, 0.8))
    d = rng.uniform(0.1, 0.3, size=20)
    x = rng.uniform(0.16, 0.64, size=(20, 3))
    eps = R.analytical_method(x, d, edges)
    vol = np.einsum("i,j,k->ijk", *(np.diff(e) for e in edges))
    assert (eps * vol).sum() == pytest.approx((np.pi / 6 * d**3).sum(), rel=1e-11)
    # one sphere: compare one cell with the direct overlap
    e1 = R.analytical_method(x[:1], d[:1], edges)
    i, j, k = np.unravel_index(np.argmax(e1), e1.shape)
    lo = np.array([edges[0][i], edges[1][j], edges[2][k]])
    hi = np.array([edges[0][i + 1], edges[1][j + 1], edges[2][k + 1]])
    direct = float(R.sphere_box_overlap(x[0], d[0] / 2, lo, hi)) / vol[i, j, k]
    assert e1[i, j, k] == pytest.approx(direct, rel=1e-12)


def test_two_grid_equals_analytical_on_its_coarse_grid() -> None:
    edges = R.uniform_edges((12, 12, 1), (1.2, 1.2, 0.1))
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(0.1, 1.1, (30, 2)), np.full(30, 0.05)])
    eps = R.two_grid_method(x, 0.1, edges, coarse_size=0.3, boundary=("wall", "wall", "empty"))
    coarse = R.analytical_method(x, 0.1, [edges[0][::3], edges[1][::3], edges[2]])
    # the centre of a 3x3 fine block is the coarse centre: values coincide there
    assert np.allclose(eps[1::3, 1::3, :], coarse, rtol=1e-12)
    same = R.two_grid_method(x, 0.1, edges, coarse_size=0.05)
    assert np.allclose(same, R.analytical_method(x, 0.1, edges), rtol=1e-12)


def test_pcm_and_first_moment_seeding() -> None:
    edges = R.uniform_edges((5, 4, 3), (1.0, 1.0, 1.0))
    rng = np.random.default_rng(5)
    x = rng.uniform(0, 1, size=(50, 3))
    w = rng.uniform(1, 2, size=50)
    vol = np.einsum("i,j,k->ijk", *(np.diff(e) for e in edges))
    p = R.pcm_cartesian(x, w, edges)
    ijk = R.host_cells(x, edges)
    brute = np.zeros(p.shape)
    for q in range(50):
        brute[tuple(ijk[q])] += w[q] / vol[tuple(ijk[q])]
    assert np.allclose(p, brute, rtol=1e-14)
    # first moment: exact for an interior particle whose shifts sum below one cell
    xi = np.array([[0.55, 0.45, 0.5]])
    fm = R.first_moment_seed(xi, 1.0, edges, "cyclic")
    c = np.stack(np.meshgrid(*[(e[1:] + e[:-1]) / 2 for e in edges], indexing="ij"), -1)
    m = (fm * vol)[..., None] * c
    assert np.allclose(m.sum(axis=(0, 1, 2)), xi[0], rtol=0, atol=1e-14)
    f = R.first_moment_seed(x, w, edges)
    assert (f >= 0).all() and (f * vol).sum() == pytest.approx(w.sum(), rel=1e-14)


def test_fv_implicit_euler_is_first_order_in_steps() -> None:
    edges = R.uniform_edges((24, 24, 1), (1.0, 1.0, 0.05))
    bd = ("wall", "wall", "empty")
    rho = np.zeros((24, 24, 1))
    rho[5, 7, 0] = rho[15, 12, 0] = 1.0
    exact = R.fv_diffusion(rho, edges, 0.25, "exact", boundary=bd)
    errs = [
        R.l2_error(R.fv_diffusion(rho, edges, 0.25, "implicitEuler", n, bd), exact)
        for n in (4, 8, 16)
    ]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(rates - 1) < 0.15), rates
    rich = R.l2_error(R.fv_diffusion(rho, edges, 0.25, "richardson", 8, bd), exact)
    assert rich < errs[1] / 3


def test_l2_error_is_relative_and_volume_weighted() -> None:
    assert R.l2_error([1.0, 2.0], [1.0, 1.0], [1.0, 3.0]) == pytest.approx(np.sqrt(3 / 4))
