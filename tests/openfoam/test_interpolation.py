"""Eulerian-to-Lagrangian interpolation by diffusion, and the adjoint force/velocity identity."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import ALPHA, F, aggregate_dict, box_case, random_particles

NPROCS = [1, 2]


def _box2d(case: Path, n: int, length: float) -> Path:
    diffagg.box_mesh(case, n=(n, n, 1), lengths=(length, length, length / n), empty_axes=("z",))
    return case


def _interior(n: int, lo: float, hi: float, z: float, d: float, seed: int) -> dict:
    p = random_particles(n, (lo, lo, z), (hi, hi, z), d, seed=seed)
    p["positions"][:, 2] = z
    return p


@pytest.mark.parametrize("nprocs", NPROCS)
def test_linear_field_reproduced_at_interior_particles(tmp_path: Path, nprocs: int) -> None:
    """Smoothing leaves a linear field unchanged away from walls; cellPoint is exact for it."""
    n, length = 60, 0.06
    case = _box2d(tmp_path / "lin", n, length)
    C = diffagg.cell_centres(case)
    u = np.column_stack([1 + 100 * C[:, 0] + 50 * C[:, 1], 2 - 30 * C[:, 0], 0.5 + 20 * C[:, 1]])
    a = 0.4 + 3 * C[:, 0] - 2 * C[:, 1]
    diffagg.write_vol_field(case / "0" / "U.air", u, dimensions=(0, 1, -1, 0, 0, 0, 0))
    diffagg.write_vol_field(case / "0" / "alpha.air", a)
    p = _interior(200, 0.02, 0.04, length / n / 2, 0.5e-3, seed=11)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    aggregate_dict(
        case,
        bandwidth=4,
        outputs=["alpha"],
        interpolation={"fields": ["U.air", "alpha.air"], "scheme": "cellPoint"},
    )
    diffagg.run_aggregate(case, nprocs=nprocs)

    x = p["positions"]
    exact_u = np.column_stack(
        [1 + 100 * x[:, 0] + 50 * x[:, 1], 2 - 30 * x[:, 0], 0.5 + 20 * x[:, 1]]
    )
    exact_a = 0.4 + 3 * x[:, 0] - 2 * x[:, 1]
    got_u = diffagg.read_particle_field(case, "U.air")
    got_a = diffagg.read_particle_field(case, "alpha.air")
    assert got_u.shape == (200, 3) and got_a.shape == (200,)
    assert np.abs(got_u - exact_u).max() <= 1e-10
    assert np.abs(got_a - exact_a).max() <= 1e-10
    # The original fields are untouched
    assert np.array_equal(diffagg.read_field(case, "0", "U.air"), u)


@pytest.mark.parametrize("nprocs", NPROCS)
def test_checkerboard_noise_filtered_while_host_cell_keeps_it(tmp_path: Path, nprocs: int) -> None:
    """Δx = d_p/2, b = 6 d_p: cell-scale noise is gone from the sampled values (≥ 20×)."""
    d, n = 1e-3, 80
    dx = d / 2
    case = _box2d(tmp_path / "noise", n, n * dx)
    C = diffagg.cell_centres(case)
    smooth = 1 + 0.5 * np.sin(2 * np.pi * C[:, 0] / (n * dx)) * np.cos(np.pi * C[:, 1] / (n * dx))
    i = np.floor(C[:, 0] / dx).astype(int)
    j = np.floor(C[:, 1] / dx).astype(int)
    amplitude = 0.2
    noisy = smooth + amplitude * (-1.0) ** (i + j)
    diffagg.write_vol_field(case / "0" / "s.smooth", smooth)
    diffagg.write_vol_field(case / "0" / "s.noisy", noisy)
    p = _interior(300, 0.0, n * dx, dx / 2, d, seed=12)
    diffagg.write_cloud(case, p["positions"], p["diameters"])

    def noise(smooth_first: bool) -> np.ndarray:
        aggregate_dict(
            case,
            bandwidth=6,
            outputs=[],
            implicitEulerCoeffs={"nSteps": 8},
            interpolation={
                "fields": ["s.noisy", "s.smooth"],
                "scheme": "cell",
                "smooth": smooth_first,
            },
        )
        diffagg.run_aggregate(case, nprocs=nprocs)
        return diffagg.read_particle_field(case, "s.noisy") - diffagg.read_particle_field(
            case, "s.smooth"
        )

    host = noise(False)
    diffused = noise(True)
    assert np.abs(np.abs(host) - amplitude).max() <= 1e-12  # host cell keeps all the noise
    assert np.abs(diffused).max() <= amplitude / 20


def _adjoint_case(case: Path, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    V = diffagg.cell_volumes(case)
    u = rng.normal(size=(len(V), 3))  # a rough field: the identity must not need smoothness
    diffagg.write_vol_field(case / "0" / "U.air", u, dimensions=(0, 1, -1, 0, 0, 0, 0))
    p = random_particles(300, 0.0005, 0.0095, 1e-3, seed=seed)
    diffagg.write_cloud(case, **p)
    return {"p": p, "u": u, "V": V}


def _adjoint_sides(case: Path, data: dict) -> tuple[float, float, float]:
    f = data["p"]["forces"]
    up = diffagg.read_particle_field(case, "U.air")
    Fc = diffagg.read_field(case, "0", F)
    lhs = float(np.einsum("ij,ij", f, up))
    rhs = float(-np.einsum("ij,ij,i", Fc, data["u"], data["V"]))
    scale = float((np.linalg.norm(f, axis=1) * np.linalg.norm(up, axis=1)).sum())
    return lhs, rhs, scale


@pytest.mark.parametrize("nprocs", NPROCS)
def test_adjoint_identity_on_orthogonal_hex_mesh(tmp_path: Path, nprocs: int) -> None:
    """<sample(u), f>_particles = <u, aggregate(f)>_cells with cell sampling."""
    case = box_case(tmp_path / "adj")
    data = _adjoint_case(case, seed=13)
    aggregate_dict(
        case,
        bandwidth=3,
        outputs=["alpha", "F"],
        interpolation={"fields": ["U.air"], "scheme": "cell"},
    )
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    lhs, rhs, scale = _adjoint_sides(case, data)
    assert abs(lhs - rhs) / scale <= 1e-10
    reported = summary["sampled"]["U.air"]["adjoint"]
    assert reported["relativeDifference"] <= 1e-10
    assert reported["particles"] == pytest.approx(lhs, rel=1e-10, abs=1e-14 * scale)


def test_adjoint_deviation_reported_on_nonorthogonal_mesh(tmp_path: Path) -> None:
    """Tets: the uncorrected Laplacian is symmetric (identity holds); non-orthogonal correction
    breaks the symmetry, and the summary reports by how much."""
    case = tmp_path / "tets"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.0015)
    data = _adjoint_case(case, seed=14)
    deviation = {}
    for scheme in ("uncorrected", "corrected"):
        aggregate_dict(
            case,
            bandwidth=3,
            outputs=["alpha", "F"],
            laplacian=f'"Gauss linear {scheme}"',
            interpolation={"fields": ["U.air"], "scheme": "cell"},
        )
        summary = diffagg.run_aggregate(case)
        lhs, rhs, scale = _adjoint_sides(case, data)
        deviation[scheme] = summary["sampled"]["U.air"]["adjoint"]["relativeDifference"]
        assert deviation[scheme] == pytest.approx(abs(lhs - rhs) / scale, rel=1e-6, abs=1e-14)
    assert deviation["uncorrected"] <= 1e-10
    assert np.isfinite(deviation["corrected"]) and deviation["corrected"] > 1e-10


@pytest.mark.parametrize("method", ["simple", "manual"])
def test_sampling_serial_equals_parallel_on_processor_faces(tmp_path: Path, method: str) -> None:
    n = 12
    serial = box_case(tmp_path / "serial", n=(n, n, n))
    C = diffagg.cell_centres(serial)
    u = np.column_stack([np.sin(400 * C[:, 0]), C[:, 1] * 100, np.cos(300 * C[:, 2])])
    diffagg.write_vol_field(serial / "0" / "U.air", u, dimensions=(0, 1, -1, 0, 0, 0, 0))
    p = random_particles(200, 0.0, 0.01, 0.8e-3, seed=15)
    p["positions"][:80, 0] = 0.005  # on the processor faces of both decompositions below
    p["positions"][80:120, 1] = np.round(p["positions"][80:120, 1] / (0.01 / n)) * (0.01 / n)
    diffagg.write_cloud(serial, **p)
    par = tmp_path / "parallel"
    shutil.copytree(serial, par)
    if method == "manual":
        owner = np.random.default_rng(16).integers(0, 2, size=n**3)
        diffagg.write_decompose_par_dict(par, 2, method="manual", cell_decomposition=owner)
    else:
        diffagg.write_decompose_par_dict(par, 2, method="simple", divisions=(2, 1, 1))
    for case, nprocs in ((serial, 1), (par, 2)):
        aggregate_dict(
            case, bandwidth=3, interpolation={"fields": ["U.air", ALPHA], "scheme": "cellPoint"}
        )
        diffagg.run_aggregate(case, nprocs=nprocs)
    for name in ("U.air", ALPHA):
        a = diffagg.read_particle_field(par, name)
        b = diffagg.read_particle_field(serial, name)
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max(), name


@pytest.fixture()
def sampling_case(tmp_path: Path) -> Path:
    case = box_case(tmp_path / "bad", n=(5, 5, 5))
    p = random_particles(30, 0.001, 0.009, 1e-3, seed=17)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    diffagg.write_vol_field(case / "0" / "U.air", np.ones((125, 3)))
    return case


def _fails(case: Path, *phrases: str) -> None:
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case)
    for phrase in phrases:
        assert phrase in str(info.value), str(info.value)
    assert not list(case.glob("**/*@p"))
    assert not list(case.glob(f"**/{ALPHA}"))
    assert not (case / "postProcessing").exists()


def test_sampling_a_missing_field(sampling_case: Path) -> None:
    aggregate_dict(sampling_case, interpolation={"fields": ["U.water"]})
    _fails(sampling_case, "Cannot sample field U.water: no such field")


def test_sampling_a_field_of_the_wrong_type(sampling_case: Path) -> None:
    path = sampling_case / "0" / "U.air"
    path.write_bytes(path.read_bytes().replace(b"volVectorField", b"volTensorField", 1))
    aggregate_dict(sampling_case, interpolation={"fields": ["U.air"]})
    _fails(sampling_case, "Cannot sample field U.air: not a volScalarField or volVectorField")


def test_unknown_interpolation_scheme(sampling_case: Path) -> None:
    aggregate_dict(sampling_case, interpolation={"fields": ["U.air"], "scheme": "magic"})
    _fails(sampling_case, "Unknown interpolation scheme type magic", "cellPoint")


def test_cloud_without_positions(sampling_case: Path) -> None:
    (sampling_case / "0" / "lagrangian" / "particles" / "x").unlink()
    aggregate_dict(sampling_case, interpolation={"fields": ["U.air"]})
    _fails(sampling_case, "No cloud particles (file x, or an OpenFOAM cloud")
