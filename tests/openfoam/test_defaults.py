"""The default configuration (firstMoment seeding + smoothing auto, which picks the chebyshev
integrator on these meshes): exactly conservative, non-negative, uniform on a lattice,
decomposition independent; the summary names what auto picked and why."""

from __future__ import annotations

import numpy as np
import pytest

import diffagg

from ._helpers import ALPHA, box_case, conservation, random_particles


def _defaults(case) -> None:
    diffagg.write_aggregate_dict(case, bandwidth=6)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_defaults_conserve_and_stay_non_negative(tmp_path, nprocs: int) -> None:
    case = box_case(tmp_path / "box", n=(12, 12, 12), lengths=(0.012,) * 3)
    p = random_particles(600, 0.0, 0.012, 1e-3, seed=21)
    diffagg.write_cloud(case, **p)
    _defaults(case)
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    assert (summary["seeding"], summary["smoothing"]) == ("firstMoment", "auto")
    choice = summary["smoothingChoice"]
    # uniform 3D grid, b = 6 dx: the interior rows' bound is tau lambdaMax/2 = (3/2)(b/dx)^2 =
    # 54; the largest eigenvalue with walls on 12 cells a side is (1 + cos(pi/12))/2 of it.
    # The bound lies between them (power iterations lower it from the walls); 24 products
    assert choice["model"] == "chebyshev"
    largest = 54 * (1 + np.cos(np.pi / 12)) / 2
    assert largest * (1 - 1e-12) <= choice["tauLambdaMaxHalf"] <= 54 * (1 + 1e-12)
    assert summary["nSteps"] == choice["stages"] == 24
    assert "not above measureAbove 48" in choice["reason"]
    assert float(choice["reason"].split("b/dx = ")[1].split()[0]) == pytest.approx(6, rel=1e-3)
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name
    alpha = diffagg.read_field(case, "0", ALPHA)
    assert alpha.min() >= -1e-12 * alpha.max()


def test_defaults_fall_back_to_richardson_with_a_corrected_laplacian(tmp_path) -> None:
    """auto with a corrected snGrad (an explicit term outside the matrix): richardson, named
    with the reason in the summary; still conservative to 1e-12 and non-negative."""
    case = box_case(tmp_path / "box", n=(8, 8, 8), lengths=(0.008,) * 3)
    p = random_particles(100, 0.0, 0.008, 1e-3, seed=23)
    diffagg.write_cloud(case, **p)
    diffagg.write_aggregate_dict(case, bandwidth=6, laplacian='"Gauss linear corrected"')
    summary = diffagg.run_aggregate(case)
    choice = summary["smoothingChoice"]
    assert choice["model"] == "richardson" and "explicit correction" in choice["reason"]
    assert summary["nSteps"] == 9  # linear solves per component: 6 + 3
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name
    assert diffagg.read_field(case, "0", ALPHA).min() >= 0


def test_defaults_on_tets(tmp_path) -> None:
    case = tmp_path / "tet"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.0015)
    p = random_particles(300, 0.0005, 0.0095, 1e-3, seed=22)
    diffagg.write_cloud(case, **p)
    _defaults(case)
    diffagg.run_aggregate(case)
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name
    alpha = diffagg.read_field(case, "0", ALPHA)
    assert alpha.min() >= -1e-12 * alpha.max()


@pytest.mark.parametrize("nprocs", [1, 2])
def test_defaults_keep_a_lattice_uniform_at_walls(tmp_path, nprocs: int) -> None:
    n = (8, 6, 5)
    lengths = (0.008, 0.006, 0.005)
    case = box_case(tmp_path / "lattice", n=n, lengths=lengths)
    x, d = diffagg.lattice_cloud(n, 0.0008, lengths=lengths)
    diffagg.write_cloud(case, x, d)
    _defaults(case)
    diffagg.run_aggregate(case, nprocs=nprocs)
    alpha = diffagg.read_field(case, "0", ALPHA)
    expected = np.pi / 6 * 0.0008**3 / 0.001**3
    assert np.abs(alpha / expected - 1).max() <= 1e-12


def _graded_box(case, **coeffs):
    """A 16^3 box graded towards zMin to aspect ratio 100: its thin cells set lambda_max, so
    chebyshev needs hundreds of products and auto measures both integrators."""
    ratio = diffagg.grading_for_aspect(16, 0.016, 0.001, 100)
    diffagg.box_mesh(case, (16, 16, 16), (0.016,) * 3, grading=(1.0, 1.0, ratio))
    p = random_particles(800, 0.0, 0.016, 1e-3, seed=24)
    diffagg.write_cloud(case, **p)
    diffagg.write_aggregate_dict(case, bandwidth=6, **coeffs)
    return case, p


def _outputs(case) -> dict[str, np.ndarray]:
    return {
        name: diffagg.read_field(case, "0", name) for name in (ALPHA, "U.particles", "F.particles")
    }


def test_auto_measures_both_integrators_where_the_smallest_cells_set_lambda_max(tmp_path) -> None:
    """Above measureAbove products auto times a chebyshev stage and richardson's first implicit
    step and takes the cheaper (richardson below costRatio, 0.5, of chebyshev), naming what it measured;
    the trial leaves no trace: the fields are those of the model picked, run by itself with
    auto's settings. measureAbove and maxStages move the choice to either model unmeasured."""
    case, p = _graded_box(tmp_path / "auto")
    choice = diffagg.run_aggregate(case)["smoothingChoice"]
    needed = int(choice["reason"].split("chebyshev needs ")[1].split()[0])
    assert needed > 48, choice
    m = choice["measured"]
    assert m["chebyshevStageSeconds"] > 0 and m["trialSolveSeconds"] > 0, m
    assert m["chebyshevSeconds"] == pytest.approx(needed * m["chebyshevStageSeconds"])
    assert 1 <= m["trialIterations"] <= m["trialIterationLimit"] == -(-needed // 9), m
    if "richardsonSeconds" in m:
        cheaper = m["richardsonSeconds"] < m["costRatio"] * m["chebyshevSeconds"]
        assert choice["model"] == ("richardson" if cheaper else "chebyshev"), choice
    else:
        assert choice["model"] == "chebyshev" and m["trialIterations"] == m["trialIterationLimit"]
    assert "measured" in choice["reason"]
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name
    picked = _outputs(case)

    alone = {"smoothing": choice["model"]}
    if choice["model"] == "chebyshev":
        alone["chebyshevCoeffs"] = {"tolerance": 1e-3, "limit": True}
    else:
        alone["richardsonCoeffs"] = {"nSteps": 6, "limit": True}
        alone["solver"] = {
            "solver": "PCG",
            "preconditioner": "DIC",
            "tolerance": 1e-14,
            "relTol": 0,
        }
    case2, _ = _graded_box(tmp_path / "alone", **alone)
    diffagg.run_aggregate(case2)
    for name, field in _outputs(case2).items():
        assert np.array_equal(field, picked[name]), name

    case3, _ = _graded_box(tmp_path / "unmeasured", autoCoeffs={"measureAbove": 100000})
    choice3 = diffagg.run_aggregate(case3)["smoothingChoice"]
    assert choice3["model"] == "chebyshev" and "measured" not in choice3, choice3
    assert "not above measureAbove 100000: chebyshev, not measured" in choice3["reason"]
    case4, _ = _graded_box(tmp_path / "capped", autoCoeffs={"maxStages": 48})
    choice4 = diffagg.run_aggregate(case4)["smoothingChoice"]
    assert choice4["model"] == "richardson" and "measured" not in choice4, choice4
    assert "above maxStages 48" in choice4["reason"]
