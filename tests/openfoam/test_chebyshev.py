"""The chebyshev smoothing model (the Chebyshev expansion of exp(tau A), K ~ b/dx stages)
against independent references: the exact semi-discrete solution (scipy's expm of the same
finite-volume Laplacian, diffagg.reference.fv_diffusion "exact"), the exact Gaussian, and the
modified Bessel functions of scipy for the stage count; conservation from both sides, serial
and on 2 ranks; the refusal on a corrected Laplacian."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.special import ive

import diffagg
from diffagg import reference as R

from ._helpers import ALPHA, F, U, box_case, conservation, random_particles

DP = 1e-3
BD2 = ("wall", "wall", "empty")


def _scene2d(case: Path, n: int = 24, particles: int = 250, seed: int = 0) -> dict[str, Any]:
    length = n * DP
    diffagg.box_mesh(case, n=(n, n, 1), lengths=(length, length, DP), empty_axes=("z",))
    x, d = diffagg.random_cloud(particles, ((0, 0, 0), (length, length, DP)), DP, seed=seed)
    diffagg.write_cloud(case, x, d)
    return {"x": x, "vp": np.pi / 6 * d**3, "edges": R.box_edges(case),
            "V": diffagg.cell_volumes(case)}  # fmt: skip


def _run(case: Path, nprocs: int = 1, **entries: Any) -> tuple[np.ndarray, dict[str, Any]]:
    base: dict[str, Any] = {"bandwidth": 6, "outputs": ["alpha"], "seeding": "centroid",
                            "smoothing": "chebyshev"}  # fmt: skip
    base.update(entries)
    diffagg.write_aggregate_dict(case, **base)
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    return diffagg.read_field(case, "0", ALPHA), summary


def _stages(a: float, tol: float) -> int:
    """K of the documented rule from scipy's Bessel functions: the first K whose weight tail
    sum_{k > K} 2 e^-a I_k(a) is below tol."""
    k = np.arange(1, int(a + 12 * np.sqrt(a) + 40))
    w = 2 * ive(k, a)
    tail = np.cumsum(w[::-1])[::-1]  # tail[j] = sum_{k >= j + 1} w
    return int(np.flatnonzero(tail > tol)[-1] + 1)


@pytest.mark.parametrize("tolerance", [1e-3, 1e-6])
def test_chebyshev_error_against_the_exact_semi_discrete_solution(tmp_path, tolerance) -> None:
    """PCM seed, b = 6 dx in 2D: the result is within the documented bound of exp(tau A) seed,
    ||u - exp(tau A) u0||_V <= 2 tol/(1 - tol) ||u0||_V, with the documented stage count, and
    within 1 % of the exact Gaussian (the operator's own error)."""
    s = _scene2d(tmp_path, n=32, particles=500, seed=3)
    seed = R.pcm_cartesian(s["x"], s["vp"], s["edges"])
    semi = R.to_cells(R.fv_diffusion(seed, s["edges"], 6 * DP, "exact", boundary=BD2))
    gauss = R.to_cells(R.gaussian_cell_average(s["x"], s["vp"], 6 * DP, s["edges"], BD2))
    alpha, summary = _run(tmp_path, chebyshevCoeffs={"tolerance": tolerance})
    u0 = R.to_cells(seed)
    err = R.l2_error(alpha, semi, s["V"])
    bound = (
        2 * tolerance / (1 - tolerance) * np.sqrt((s["V"] * u0**2).sum() / (s["V"] * semi**2).sum())
    )
    # a = tau lambdaMax/2 = (b^2/4) (2 * 4/dx^2)/2 = 36 on a uniform 2D grid
    assert summary["smoothingChoice"]["tauLambdaMaxHalf"] == pytest.approx(36, rel=1e-12)
    assert summary["nSteps"] == _stages(36, tolerance)
    assert err <= bound, (err, bound)
    assert R.l2_error(alpha, gauss, s["V"]) <= 0.01
    assert abs(alpha @ s["V"] - s["vp"].sum()) <= 1e-12 * s["vp"].sum()


def test_chebyshev_stages_grow_like_b_over_dx() -> None:
    """K ~ sqrt(a), a = (3/2)(b/dx)^2 in 3D: 12, 24, 48 matrix products for b = 3, 6, 12 dx
    at tol 1e-3 (explicit Euler: 17, 60, 230 steps)."""
    ks = [_stages(1.5 * r**2, 1e-3) for r in (3, 6, 12)]
    assert ks == [12, 24, 48]


@pytest.mark.parametrize("nprocs", [1, 2])
def test_chebyshev_conserves_all_fields(tmp_path, nprocs: int) -> None:
    """alpha, momentum and force to 1e-12 from both sides (particle sums and cell integrals),
    eps_s >= 0 after the limiter."""
    case = box_case(tmp_path / "box", n=(12, 12, 12), lengths=(0.012,) * 3)
    p = random_particles(600, 0.0, 0.012, DP, seed=21)
    diffagg.write_cloud(case, **p)
    diffagg.write_aggregate_dict(case, bandwidth=6, smoothing="chebyshev")
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    errs = conservation(case, p)
    assert set(errs) == {"alpha", "momentum", "force"}
    for name, err in errs.items():
        assert err <= 1e-12, name
    assert summary["fields"][ALPHA]["relativeError"] <= 1e-12
    alpha = diffagg.read_field(case, "0", ALPHA)
    assert alpha.min() >= 0


def test_chebyshev_serial_equals_two_ranks(tmp_path) -> None:
    """The same fields on 1 and 2 ranks to 1e-10 (lambdaMax is reduced over ranks, so both
    take the same stages), particles straddling the processor boundary."""
    case = box_case(tmp_path / "box", n=(12, 10, 8), lengths=(0.012, 0.010, 0.008))
    p = random_particles(400, 0.0, (0.012, 0.010, 0.008), DP, seed=4)
    diffagg.write_cloud(case, **p)
    diffagg.write_aggregate_dict(case, bandwidth=6, smoothing="chebyshev")
    out = {}
    for nprocs in (1, 2):
        summary = diffagg.run_aggregate(case, nprocs=nprocs)
        out[nprocs] = [diffagg.read_field(case, "0", name) for name in (ALPHA, U, F)]
        out[nprocs, "K"] = summary["nSteps"]
    assert out[1, "K"] == out[2, "K"]
    for serial, parallel in zip(out[1], out[2]):
        assert np.abs(parallel - serial).max() <= 1e-10 * np.abs(serial).max()


def test_chebyshev_limiter_keeps_isolated_particles_non_negative(tmp_path) -> None:
    """Three particles on tets, b = 3 d_p, a coarse tolerance 0.3 (10 products): without the
    limiter the polynomial's ripples go negative (measured -10 % of the max; at the default
    tolerance none were found on the hard meshes), with it eps_s >= 0, the total unchanged to
    1e-12 and the moved mass reported as it is."""
    case = tmp_path / "tet"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.0015)
    p = random_particles(3, 0.003, 0.007, DP, seed=4)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    V = diffagg.cell_volumes(case)
    vp = np.pi / 6 * p["diameters"] ** 3
    coarse = {"tolerance": 0.3}
    raw, _ = _run(case, bandwidth=3, chebyshevCoeffs={**coarse, "limit": False})
    limited, summary = _run(case, bandwidth=3, chebyshevCoeffs=coarse)
    assert raw.min() < -1e-12 * raw.max()
    assert limited.min() >= 0
    moved = summary["smoothingChoice"]["limitedMass"]
    neg = -(V * np.minimum(raw, 0)).sum()
    assert moved == pytest.approx(neg / vp.sum(), rel=1e-9)  # relative to the total
    assert abs(limited @ V - vp.sum()) <= 1e-12 * vp.sum()


def test_chebyshev_refuses_a_corrected_laplacian(tmp_path) -> None:
    """A corrected snGrad puts an explicit term outside the matrix: a fatal error naming the
    scheme and the alternatives, nothing written."""
    _scene2d(tmp_path, n=8, particles=5)
    diffagg.write_aggregate_dict(
        tmp_path, bandwidth=3, smoothing="chebyshev", laplacian='"Gauss linear corrected"'
    )
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(tmp_path)
    assert "chebyshev needs a Laplacian without explicit correction" in info.value.fatal_text
    assert not (tmp_path / "0" / ALPHA).exists()


def test_chebyshev_one_pass_equals_each_field_alone(tmp_path) -> None:
    """alpha, momentum and force stepped together (one face loop per stage for all seven)
    give each field bit for bit what it gets when smoothed alone."""
    case = box_case(tmp_path / "box", n=(10, 10, 10), lengths=(0.01,) * 3)
    p = random_particles(300, 0.0, 0.01, DP, seed=5)
    diffagg.write_cloud(case, **p)
    fields = {}
    for outputs in (["alpha", "U", "F"], ["alpha"], ["F"]):
        diffagg.write_aggregate_dict(case, bandwidth=6, smoothing="chebyshev", outputs=outputs)
        diffagg.run_aggregate(case)
        for name in outputs:
            fields[name, len(outputs)] = diffagg.read_field(case, "0", f"{name}.particles")
    assert np.array_equal(fields["alpha", 3], fields["alpha", 1])
    assert np.array_equal(fields["F", 3], fields["F", 1])


LATTICE_SCENES = {
    "walls": {"n": (12, 10, 8), "lengths": (0.012, 0.010, 0.008)},
    "cyclic x": {
        "n": (12, 10, 8),
        "lengths": (0.012, 0.010, 0.008),
        "patches": ("cyclic", "wall", "wall"),
    },
    "2D (empty z)": {"n": (16, 12, 1), "lengths": (0.016, 0.012, 0.001), "empty_axes": ("z",)},
}


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("scene", list(LATTICE_SCENES))
def test_lattice_stencil_equals_ldu_face_loop(tmp_path, scene: str, nprocs: int) -> None:
    """On box meshes (walls, a cyclic pair, 2D with empty patches; serial and each processor
    piece of a 2-way split) chebyshev steps the internal faces with the constant-coefficient
    lattice stencil, each stage in one pass (the cells of coupled faces corrected after it);
    every field equals the LDU face loop's (stencil ldu) to round-off."""
    kw = LATTICE_SCENES[scene]
    case = tmp_path / "box"
    diffagg.box_mesh(case, **kw)
    hi = tuple(kw["lengths"])
    p = random_particles(300, 0.0, hi, DP, seed=6)
    if "empty_axes" in kw:
        p["positions"][:, 2] = 0.0005
    diffagg.write_cloud(case, **p)
    out = {}
    for stencil in ("auto", "ldu"):
        diffagg.write_aggregate_dict(case, bandwidth=4, smoothing="chebyshev",
                                     chebyshevCoeffs={"stencil": stencil})  # fmt: skip
        summary = diffagg.run_aggregate(case, nprocs=nprocs)
        out[stencil] = [diffagg.read_field(case, "0", name) for name in (ALPHA, U, F)]
        out[stencil, "used"] = summary["smoothingChoice"]["stencil"]
        out[stencil, "fused"] = summary["smoothingChoice"]["fusedStage"]
        out[stencil, "coefficients"] = summary["smoothingChoice"].get("latticeCoefficients")
    assert out["auto", "used"] == "lattice" and out["ldu", "used"] == "ldu"
    assert out["auto", "coefficients"] == "uniform"  # box_mesh writes 17 digits
    # each stage in one pass (across a cyclic or processor face, its cells corrected after it)
    assert out["auto", "fused"] and not out["ldu", "fused"]
    for lattice, ldu in zip(out["auto"], out["ldu"]):
        assert np.abs(lattice - ldu).max() <= 1e-13 * np.abs(ldu).max()
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name


@pytest.mark.parametrize("nprocs", [1, 2])
def test_tets_run_on_the_rows_where_the_boundary_adds_nothing(tmp_path, nprocs: int) -> None:
    """A tet mesh is no lattice. Serial, with walls only, the stages run on the matrix's rows,
    the fields interleaved, one pass a stage (summary: stencil rows, fusedStage): every field
    bit for bit the LDU face loop's (stencil ldu). On 2 ranks (processor patches) the LDU
    face loop itself."""
    case = tmp_path / "tet"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.002)
    p = random_particles(50, 0.002, 0.008, DP, seed=3)
    diffagg.write_cloud(case, **p)
    out = {}
    for stencil in ("auto", "ldu"):
        diffagg.write_aggregate_dict(case, bandwidth=3, smoothing="chebyshev",
                                     chebyshevCoeffs={"stencil": stencil})  # fmt: skip
        summary = diffagg.run_aggregate(case, nprocs=nprocs)
        out[stencil] = [diffagg.read_field(case, "0", name) for name in (ALPHA, U, F)]
        choice = summary["smoothingChoice"]
        out[stencil, "used"] = (choice["stencil"], choice["fusedStage"])
    assert out["auto", "used"] == (("rows", True) if nprocs == 1 else ("ldu", False))
    assert out["ldu", "used"] == ("ldu", False)
    for rows, ldu in zip(out["auto"], out["ldu"]):
        assert np.array_equal(rows, ldu)
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name


@pytest.mark.parametrize("nprocs", [1, 2])
def test_lattice_stencil_on_a_mesh_written_to_six_digits(tmp_path, nprocs: int) -> None:
    """A blockMesh box written with writePrecision 6 (OpenFOAM's usual setting): its cell
    widths differ in the last digits, so the face coefficients of a direction are not equal.
    The lattice stencil keeps each face's (summary: latticeCoefficients perFace), each stage
    in one pass; every field equals the LDU face loop's to round-off (serially bit for bit),
    and conservation holds to 1e-12."""
    case = tmp_path / "box"
    # 38 cells in x: the two halves of a 2-way split are boxes
    diffagg.box_mesh(case, n=(38, 26, 8), lengths=(0.044, 0.0312, 0.01), write_digits=6)
    widths = np.diff(np.unique(np.round(diffagg.cell_centres(case)[:, 0], 12)))
    assert widths.max() - widths.min() > 1e-9 * widths.mean()  # not equal in the last digits
    p = random_particles(300, 0.0, (0.044, 0.0312, 0.01), DP, seed=7)
    diffagg.write_cloud(case, **p)
    out = {}
    for stencil in ("auto", "ldu"):
        diffagg.write_aggregate_dict(case, bandwidth=4, smoothing="chebyshev",
                                     chebyshevCoeffs={"stencil": stencil})  # fmt: skip
        choice = diffagg.run_aggregate(case, nprocs=nprocs)["smoothingChoice"]
        out[stencil] = [diffagg.read_field(case, "0", name) for name in (ALPHA, U, F)]
        out[stencil, "used"] = (choice["stencil"], choice["fusedStage"])
        out[stencil, "coefficients"] = choice.get("latticeCoefficients")
    assert out["auto", "used"] == ("lattice", True) and out["ldu", "used"] == ("ldu", False)
    assert out["auto", "coefficients"] == "perFace"
    for lattice, ldu in zip(out["auto"], out["ldu"]):
        if nprocs == 1:
            assert np.array_equal(lattice, ldu)
        assert np.abs(lattice - ldu).max() <= 1e-13 * np.abs(ldu).max()
    for name, err in conservation(case, p).items():
        assert err <= 1e-12, name
