"""Items 1 and 2: explicit Euler past its stability limit; Crank-Nicolson with few large steps.

The reference is an independent finite-volume implementation of the same discrete schemes on
the same uniform box (tests/hard/_hard.py, scipy), so the comparisons test the utility's time
integration, not just its own bookkeeping.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla

import diffagg

from ._hard import (
    ALPHA,
    Box,
    aggregate_dict,
    alpha_summary,
    clean_outputs,
    conservation,
    fails,
    field_stats,
    random_particles,
    rel_diff,
    tight_solver,
)

BOX = Box((10, 10, 10), (0.01, 0.01, 0.01))
D_P, B_REL = 1e-3, 6.0
D = (B_REL * D_P) ** 2 / 4  # D tau = b^2/4, tau = 1
# Positivity limit of explicit Euler on a uniform 3D grid: dt <= dx^2 / (2 d D)
DT_LIMIT = BOX.dx[0] ** 2 / (2 * 3 * D)
N_NEEDED = int(np.ceil(1 / DT_LIMIT - 1e-9))  # = 54


def damped_steps(n0: float) -> int:
    """nSteps 0 (README): dt = f dt_limit, the largest f in 0.95, 0.90, ... 0.55 for which the
    grid-scale mode, amplified by |1 - 2f| a step, falls by 1e-3 over the pseudo-time; else
    f = 0.5."""
    for f in np.arange(0.95, 0.5, -0.05):
        n = np.ceil(n0 / f * (1 - 1e-12))
        if n * np.log(abs(1 - 2 * f)) <= np.log(1e-3):
            return max(1, int(n))
    return max(1, int(np.ceil(2 * n0 * (1 - 1e-12))))


N_AUTO = damped_steps(1 / DT_LIMIT)  # = 60


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    case = BOX.mesh(tmp_path_factory.mktemp("integrators") / "box")
    p = random_particles(200, 0.0, 0.01, D_P, seed=21)
    diffagg.write_cloud(case, **p)
    return case, p


def _run(case: Path, smoothing: str | None, coeffs: dict | None = None) -> dict:
    entries: dict = {"bandwidth": B_REL, "solver": tight_solver()}
    if smoothing is not None:
        entries["smoothing"] = smoothing
        entries[f"{smoothing}Coeffs"] = coeffs or {}
    else:  # the default scheme and step count: no smoothing entries at all
        entries["smoothing"] = None
        entries["implicitEulerCoeffs"] = None
    aggregate_dict(case, **entries)
    return diffagg.run_aggregate(case)


def _reference(p: dict, scheme: str, n_steps: int) -> np.ndarray:
    pcm = BOX.pcm(p["positions"], np.pi / 6 * p["diameters"] ** 3)
    return BOX.smooth(pcm, D, scheme, n_steps)


def test_explicit_euler_past_limit_is_substepped(scene, record) -> None:
    """explicitEuler with nSteps 2 (past dt <= dx^2/(2dD)) and the default stabilityLimit
    subStep: runs, warns with the limit and the needed N (54), and gives exactly the N = 54
    result: conservative to 1e-12, eps_s >= 0, equal to an independent explicit FV scheme."""
    case, p = scene
    summary = _run(case, "explicitEuler", {"nSteps": 2})
    log = (case / "log.diffusionAggregate").read_text()
    sub = diffagg.read_field(case, "0", ALPHA)
    err = max(conservation(case, p).values())
    record("explicitEuler nSteps 2 (limit needs 54), subStep", conservation=err,
           alpha_min=sub.min(), alpha_max=sub.max())  # fmt: skip

    assert "past the stability limit" in log
    assert f"nSteps {N_NEEDED}" in log
    assert f"{DT_LIMIT:.10g}"[:8] in log  # the limit itself, 0.0185185...
    assert err <= 1e-12
    assert sub.min() >= 0
    assert alpha_summary(summary)["negative"]["cells"] == 0
    assert rel_diff(sub, _reference(p, "explicitEuler", N_NEEDED)) <= 1e-12

    _run(case, "explicitEuler", {"nSteps": N_NEEDED})
    assert np.array_equal(diffagg.read_field(case, "0", ALPHA), sub)
    summary = _run(case, "explicitEuler", {"nSteps": 0})  # automatic: damped grid-scale mode
    auto = diffagg.read_field(case, "0", ALPHA)
    assert summary["nSteps"] == N_AUTO == 60
    assert rel_diff(auto, _reference(p, "explicitEuler", N_AUTO)) <= 1e-12
    assert auto.min() >= 0 and max(conservation(case, p).values()) <= 1e-12


def test_explicit_euler_auto_damps_the_grid_scale_mode() -> None:
    """At the positivity limit (N = 54 here) explicit Euler barely damps a checkerboard
    (amplification -1 a step for the grid-scale mode); nSteps 0 takes N = 60 steps and
    follows the semi-discrete diffusion exp(tau L) (scipy's expm_multiply) for it."""
    i, j, k = np.meshgrid(*(np.arange(n) for n in BOX.n), indexing="ij")
    board = (-1.0) ** (i + j + k).ravel()
    exact = spla.expm_multiply(BOX.laplacian(D), board)
    at_limit = BOX.smooth(board, D, "explicitEuler", N_NEEDED)
    damped = BOX.smooth(board, D, "explicitEuler", N_AUTO)
    assert np.abs(at_limit - exact).max() >= 0.1
    assert np.abs(damped - exact).max() <= 1e-4  # measured 3.4e-5 (0.13 at the limit)
    assert damped_steps(13.5) == 17 and damped_steps(1.0) == 2


def test_explicit_euler_past_limit_refused_on_request(scene) -> None:
    """explicitEuler with stabilityLimit error and nSteps 2 refuses with the limit and the
    needed N, a non-zero exit and nothing written."""
    case, _ = scene
    clean_outputs(case)
    aggregate_dict(
        case,
        bandwidth=B_REL,
        smoothing="explicitEuler",
        explicitEulerCoeffs={"nSteps": 2, "stabilityLimit": "error"},
    )
    text = fails(case, "stability limit", f"{DT_LIMIT:.10g}"[:8], f"nSteps >= {N_NEEDED}")
    assert "explicitEuler" in text


def test_explicit_substeps_reported_once(scene) -> None:
    """When explicitEuler sub-steps, the summary records the number of steps actually taken
    and the log warns once per run."""
    case, _ = scene
    summary = _run(case, "explicitEuler", {"nSteps": 2})
    log = (case / "log.diffusionAggregate").read_text()
    assert log.count("past the stability limit") == 1
    assert summary["nSteps"] == N_NEEDED


def test_explicit_euler_with_astronomical_step_count_refuses_cleanly(tmp_path: Path) -> None:
    """b = 1000 m on an 8 mm box: D*tau is capped at 10 L^2, which still needs ~10^4 explicit
    steps; above maxSteps the utility refuses with an error naming the needed N (a FATAL
    ERROR, exit 1), it does not crash or hang (it used to overflow the step count)."""
    case = Box((8, 8, 8), (0.008,) * 3).mesh(tmp_path / "box")
    p = random_particles(50, 0.0, 0.008, 1e-3, seed=1)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    aggregate_dict(case, absolute=1000, smoothing="explicitEuler",
                   explicitEulerCoeffs={"nSteps": 0, "maxSteps": 1000},
                   outputs=["alpha"])  # fmt: skip
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case)
    assert info.value.returncode == 1, info.value
    assert "nSteps" in info.value.fatal_text


@pytest.mark.parametrize("n_steps", [1, 2])
def test_crank_nicolson_few_steps_negatives_reported(scene, record, n_steps: int) -> None:
    """crankNicolson with 1-2 steps of dt = tau/N goes negative; the summary reports the
    minimum, the negative cells, their fraction and volume exactly as the written field has
    them, and alpha, momentum and force are still conservative to 1e-12; the field equals an
    independent CN."""
    case, p = scene
    summary = _run(case, "crankNicolson", {"nSteps": n_steps})
    stats = field_stats(case)
    a = alpha_summary(summary)
    errs = conservation(case, p)
    # U = smoothed(eps u)/eps is 0 where eps <= alphaMin, so where CN went negative the cell
    # side cannot rebuild the momentum from U: take the utility's own momentum balance there
    errs["momentum"] = summary["fields"]["U.particles"]["momentumRelativeError"]
    err = max(errs.values())
    record(f"crankNicolson nSteps {n_steps} (dt = tau/{n_steps})", conservation=err,
           alpha_min=stats["min"], alpha_max=stats["max"],
           negFraction=stats["negFraction"])  # fmt: skip

    assert stats["negCells"] > 0  # the scheme's known failure is really exercised
    assert a["min"] == pytest.approx(stats["min"], rel=1e-14)
    assert a["max"] == pytest.approx(stats["max"], rel=1e-14)
    assert a["negative"]["cells"] == stats["negCells"]
    assert a["negative"]["cellFraction"] == pytest.approx(stats["negFraction"], rel=1e-12)
    assert a["negative"]["volume"] == pytest.approx(stats["negVolume"], rel=1e-10)
    assert err <= 1e-12
    ref = _reference(p, "crankNicolson", n_steps)
    assert rel_diff(diffagg.read_field(case, "0", ALPHA), ref) <= 1e-9


@pytest.mark.parametrize("n_steps", [8, 2, 1])
def test_implicit_euler_never_negative(scene, record, n_steps: int) -> None:
    """implicitEuler (8 steps: its default; 2; 1) on the same scene gives eps_s >= 0
    everywhere, no negatives in the summary, nothing clipped beyond round-off, conservation to
    1e-12, and equals an independent backward-Euler FV scheme."""
    case, p = scene
    summary = _run(case, "implicitEuler", {"nSteps": n_steps})
    stats = field_stats(case)
    a = alpha_summary(summary)
    err = max(conservation(case, p).values())
    record(f"implicitEuler nSteps {n_steps}", conservation=err, alpha_min=stats["min"],
           alpha_max=stats["max"])  # fmt: skip

    vp = (np.pi / 6 * p["diameters"] ** 3).sum()
    assert stats["min"] >= 0
    assert a["negative"]["cells"] == 0
    assert a.get("solverNegativesRemoved", 0) <= 1e-12 * vp
    assert err <= 1e-12
    ref = _reference(p, "implicitEuler", n_steps)
    assert rel_diff(diffagg.read_field(case, "0", ALPHA), ref) <= 1e-9


def test_default_scheme_never_negative(scene, record) -> None:
    """The default smoothing (no smoothing entries in the dictionary; PCM seeding) on the same
    scene: eps_s >= 0, no negatives reported, nothing clipped beyond round-off, conservative
    to 1e-12."""
    case, p = scene
    summary = _run(case, None)
    stats = field_stats(case)
    a = alpha_summary(summary)
    err = max(conservation(case, p).values())
    record(f"default smoothing ({summary.get('smoothing')}, nSteps {summary.get('nSteps')})",
           conservation=err, alpha_min=stats["min"], alpha_max=stats["max"])  # fmt: skip
    vp = (np.pi / 6 * p["diameters"] ** 3).sum()
    assert stats["min"] >= 0
    assert a["negative"]["cells"] == 0
    assert a.get("solverNegativesRemoved", 0) <= 1e-12 * vp
    assert err <= 1e-12


@pytest.mark.parametrize("decomposition", ["simple", "manual"])
def test_explicit_euler_on_two_ranks_equals_the_reference(tmp_path: Path, decomposition) -> None:
    """explicitEuler (the Laplacian in flux form from the matrix coefficients, processor
    patches included) gives the independent explicit FV result on 2 ranks -- split in x, or
    by a random cell-to-rank map -- and conserves to 1e-12 from both sides."""
    case = BOX.mesh(tmp_path / "box")
    p = random_particles(200, 0.0, 0.01, D_P, seed=22)
    diffagg.write_cloud(case, **p)
    rng = np.random.default_rng(3)
    diffagg.write_decompose_par_dict(
        case, 2, decomposition, divisions=(2, 1, 1),
        cell_decomposition=rng.integers(0, 2, BOX.n_cells) if decomposition == "manual" else None,
    )  # fmt: skip
    aggregate_dict(case, bandwidth=B_REL, smoothing="explicitEuler",
                   explicitEulerCoeffs={"nSteps": 0})  # fmt: skip
    diffagg.run_aggregate(case, nprocs=2)
    a = diffagg.read_field(case, "0", ALPHA)
    assert rel_diff(a, _reference(p, "explicitEuler", N_AUTO)) <= 1e-12
    assert max(conservation(case, p).values()) <= 1e-12
