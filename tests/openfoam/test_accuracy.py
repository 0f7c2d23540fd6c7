"""The utility's diffusion against the exact references of diffagg.reference.

Small 2D scenes (seconds each): implicit Euler converges to the exact semi-discrete solution at
first order in 1/N and to the exact Gaussian within stated bounds; the new models (firstMoment,
gaussianKernel seeding, richardson smoothing) conserve to 1e-12, serial and on 2 ranks.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import diffagg
from diffagg import reference as R

from ._helpers import ALPHA

DP = 1e-3
SOLVER = {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-14, "relTol": 0}
BD2 = ("wall", "wall", "empty")


def _scene(case: Path, n: int = 24, particles: int = 250, seed: int = 0) -> dict[str, Any]:
    length = n * DP
    diffagg.box_mesh(case, n=(n, n, 1), lengths=(length, length, DP), empty_axes=("z",))
    x, d = diffagg.random_cloud(particles, ((0, 0, 0), (length, length, DP)), DP, seed=seed)
    diffagg.write_cloud(case, x, d)
    vp = np.pi / 6 * d**3
    edges = R.box_edges(case)
    return {"x": x, "d": d, "vp": vp, "edges": edges, "V": diffagg.cell_volumes(case)}


def _run(case: Path, nprocs: int = 1, **entries: Any) -> tuple[np.ndarray, dict[str, Any]]:
    base: dict[str, Any] = {"bandwidth": 6, "outputs": ["alpha"], "solver": SOLVER}
    base.update(entries)
    diffagg.write_aggregate_dict(case, **base)
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    return diffagg.read_field(case, "0", ALPHA), summary


def test_implicit_euler_first_order_in_steps(tmp_path: Path) -> None:
    s = _scene(tmp_path, n=20, particles=150)
    seed = R.pcm_cartesian(s["x"], s["vp"], s["edges"])
    semi = R.to_cells(R.fv_diffusion(seed, s["edges"], 6 * DP, "exact", boundary=BD2))
    errs = []
    for n in (2, 4, 8):
        alpha, _ = _run(tmp_path, smoothing="implicitEuler", implicitEulerCoeffs={"nSteps": n})
        errs.append(R.l2_error(alpha, semi, s["V"]))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((rates > 0.8) & (rates < 1.2)), (errs, rates)


def test_default_scene_errors_below_bounds(tmp_path: Path) -> None:
    # Case 2 scene, reduced: dx = d_p, b = 6 d_p, ~0.25 solid fraction
    s = _scene(tmp_path, n=32, particles=500, seed=3)
    ref = R.to_cells(R.gaussian_cell_average(s["x"], s["vp"], 6 * DP, s["edges"], BD2))
    bounds = {
        ("centroid", "implicitEuler", 8): 0.02,
        ("firstMoment", "implicitEuler", 8): 0.013,
        ("firstMoment", "richardson", 6): 0.006,
        ("firstMoment", "auto", 0): 0.002,  # the default: chebyshev, 20 products here
    }
    errs = {}
    for (seeding, smoothing, n), bound in bounds.items():
        coeffs = {f"{smoothing}Coeffs": {"nSteps": n}} if n else {}
        alpha, _summary = _run(tmp_path, seeding=seeding, smoothing=smoothing, **coeffs)
        errs[seeding, smoothing] = R.l2_error(alpha, ref, s["V"])
        assert errs[seeding, smoothing] < bound, (seeding, smoothing, errs)
        assert alpha.min() >= -1e-12 * alpha.max()
    assert errs["firstMoment", "auto"] < errs["firstMoment", "richardson"]
    assert errs["firstMoment", "richardson"] < errs["firstMoment", "implicitEuler"]
    assert errs["firstMoment", "implicitEuler"] < errs["centroid", "implicitEuler"]


MODELS = [
    {"seeding": "firstMoment", "smoothing": "implicitEuler", "implicitEulerCoeffs": {"nSteps": 4}},
    {"seeding": "centroid", "smoothing": "richardson", "richardsonCoeffs": {"nSteps": 4}},
    {"seeding": "firstMoment", "smoothing": "richardson", "richardsonCoeffs": {"nSteps": 6}},
    {
        "seeding": "gaussianKernel",
        "smoothing": "none",
        "gaussianKernelCoeffs": {"bandwidth": 4 * DP},
    },
]


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"{m['seeding']}-{m['smoothing']}")
def test_new_models_conserve(tmp_path: Path, model: dict[str, Any], nprocs: int) -> None:
    s = _scene(tmp_path, n=16, particles=60, seed=7)
    alpha, summary = _run(tmp_path, nprocs=nprocs, **model)
    total = s["vp"].sum()
    assert abs(alpha @ s["V"] - total) <= 1e-12 * total
    assert summary["fields"][ALPHA]["relativeError"] <= 1e-12
    assert alpha.min() >= -1e-12 * alpha.max()


def test_first_moment_richardson_decomposition_independent(tmp_path: Path) -> None:
    # particles straddling the processor boundary of a 2-way split along x
    s = _scene(tmp_path, n=16, particles=80, seed=9)
    model = MODELS[2]
    serial, _ = _run(tmp_path, **model)
    parallel, _ = _run(tmp_path, nprocs=2, **model)
    assert np.abs(parallel - serial).max() <= 1e-10 * serial.max()
    del s


def test_richardson_limiter_keeps_isolated_particle_non_negative(tmp_path: Path) -> None:
    length = 40 * DP
    diffagg.box_mesh(tmp_path, n=(40, 40, 1), lengths=(length, length, DP), empty_axes=("z",))
    diffagg.write_cloud(tmp_path, [[20.3 * DP, 19.6 * DP, 0.5 * DP]], [DP])
    V = diffagg.cell_volumes(tmp_path)
    raw, _ = _run(
        tmp_path,
        seeding="firstMoment",
        smoothing="richardson",
        richardsonCoeffs={"nSteps": 6, "limit": False},
    )
    assert raw.min() < -1e-6 * raw.max()  # the unlimited extrapolation has negative tails
    alpha, _ = _run(
        tmp_path, seeding="firstMoment", smoothing="richardson", richardsonCoeffs={"nSteps": 6}
    )
    assert alpha.min() >= -1e-12 * alpha.max()
    assert abs(alpha @ V - np.pi / 6 * DP**3) <= 1e-12 * np.pi / 6 * DP**3


def test_uniform_lattice_stays_uniform_with_first_moment_richardson(tmp_path: Path) -> None:
    n = 12
    diffagg.box_mesh(tmp_path, n=(n, n, n), lengths=(n * DP,) * 3)
    x, d = diffagg.lattice_cloud(n, 0.8 * DP, lengths=(n * DP,) * 3)
    diffagg.write_cloud(tmp_path, x, d)
    alpha, _ = _run(tmp_path, bandwidth=3, seeding="firstMoment", smoothing="richardson")
    mean = np.pi / 6 * 0.8**3
    assert np.abs(alpha - mean).max() <= 1e-10 * mean


@pytest.fixture(scope="module")
def tets_with_exact_gaussian(tmp_path_factory) -> dict[str, Any]:
    """Case 3's tetrahedra (12 d_p box, cells of about 2 d_p, 40 particles) and the exact
    mirror-image Gaussian (b = 6 d_p) cell-averaged by tetrahedral quadrature."""
    case = tmp_path_factory.mktemp("tets") / "tets"
    box = ((0, 0, 0), (12 * DP,) * 3)
    diffagg.tet_mesh(case, lengths=(12 * DP,) * 3, cell_size=2.0 * DP)
    x, d = diffagg.random_cloud(40, box, DP, seed=2)
    diffagg.write_cloud(case, x, d)
    vp = np.pi / 6 * d**3
    tets, tet_cell, n_cells = R.cell_tets(*R.read_poly_mesh(case))
    density = partial(
        R.gaussian_density, positions=x, weights=vp, bandwidth=6 * DP, box=box, boundary="wall"
    )
    ref, _ = R.cell_average(tets, tet_cell, n_cells, density, order=3)
    return {"case": case, "vp": vp, "V": diffagg.cell_volumes(case), "ref": ref}


@pytest.mark.parametrize(
    "entries",
    [
        {"seeding": "firstMoment", "smoothing": "richardson", "richardsonCoeffs": {"nSteps": 6}},
        {"solver": None},  # the defaults: auto falls back to richardson, PCG 1e-14
    ],
    ids=["richardson", "default"],
)
def test_corrected_laplacian_on_tets_is_stable(tets_with_exact_gaussian, entries) -> None:
    """Gauss linear corrected on tetrahedra (explicit non-orthogonal correction, large pseudo-time
    steps): conservative to 1e-12 from both sides, no negative cell, within 10 % L2 of the exact
    Gaussian (6.3 % measured; the correction kept lagged in the solve's source as well grew
    the grid-scale modes to 1.5e6 %)."""
    s = tets_with_exact_gaussian
    alpha, summary = _run(s["case"], laplacian='"Gauss linear corrected"', **entries)
    if "smoothing" not in entries:
        assert summary["smoothingChoice"]["model"] == "richardson"
    total = s["vp"].sum()
    assert abs(alpha @ s["V"] - total) <= 1e-12 * total
    assert summary["fields"][ALPHA]["negative"]["cells"] == 0
    assert alpha.min() >= 0
    assert 100 * R.l2_error(alpha, s["ref"], s["V"]) <= 10
