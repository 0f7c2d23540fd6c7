"""diffusionAggregate: conservation, processor and wall invisibility, laplacianFoam equivalence.

Every comparison is with an independent reference: particle sums computed here from the
cloud arrays, cell integrals from OpenFOAM's own cell volumes (writeCellVolumes), and
OpenFOAM's laplacianFoam for the diffusion itself.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import (
    ALPHA,
    F,
    U,
    aggregate_dict,
    box_case,
    conservation,
    random_particles,
    rel_diff,
)

NPROCS = [1, 2]


def _run(case: Path, p: dict[str, np.ndarray], nprocs: int, **dict_entries) -> dict:
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, **dict_entries)
    return diffagg.run_aggregate(case, nprocs=nprocs)


def _assert_conserved(case: Path, p: dict[str, np.ndarray], summary: dict) -> None:
    errs = conservation(case, p)
    assert set(errs) == {"alpha", "momentum", "force"}
    for name, err in errs.items():
        assert err <= 1e-12, f"{name}: relative conservation error {err:.3e} (cell side)"
    # The utility's own rank-reduced view of the same balance
    fields = summary["fields"]
    assert fields[ALPHA]["relativeError"] <= 1e-12
    assert fields[U]["momentumRelativeError"] <= 1e-12
    assert fields[F]["relativeError"] <= 1e-12
    assert summary["particles"]["located"] == len(p["diameters"])


@pytest.mark.parametrize("nprocs", NPROCS)
def test_conservation_hex_box(tmp_path: Path, nprocs: int) -> None:
    case = box_case(tmp_path / "box")
    p = random_particles(400, 0.0, 0.01, 1e-3, seed=1)
    summary = _run(case, p, nprocs)
    assert summary["nProcs"] == nprocs
    _assert_conserved(case, p, summary)


@pytest.mark.parametrize("nprocs", NPROCS)
def test_conservation_triangle_prisms_2d(tmp_path: Path, nprocs: int) -> None:
    case = tmp_path / "tri"
    diffagg.triangle_prism_mesh(case, lengths=(0.02, 0.01), cell_size=0.001, thickness=0.001)
    p = random_particles(300, (0, 0, 0.0005), (0.02, 0.01, 0.0005), 5e-4, seed=2)
    summary = _run(case, p, nprocs, bandwidth=4)
    _assert_conserved(case, p, summary)
    assert diffagg.read_field(case, "0", ALPHA).min() >= 0


@pytest.mark.parametrize("nprocs", NPROCS)
def test_conservation_tets_3d(tmp_path: Path, nprocs: int) -> None:
    case = tmp_path / "tet"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.0015)
    p = random_particles(300, 0.0005, 0.0095, 1e-3, seed=3)
    summary = _run(case, p, nprocs)
    _assert_conserved(case, p, summary)
    assert diffagg.read_field(case, "0", ALPHA).min() >= 0


def _face_particles(n_cells: int, length: float, seed: int) -> dict[str, np.ndarray]:
    """Particles on cell faces, edges and vertices (coordinates on the grid lines), many of
    them on the mid-plane x = L/2 where both decompositions below put processor faces."""
    rng = np.random.default_rng(seed)
    dx = length / n_cells
    n = 300
    x = rng.uniform(0, length, size=(n, 3))
    grid = rng.integers(1, n_cells, size=(n, 3)) * dx
    snap = rng.random((n, 3)) < 0.5
    x[snap] = grid[snap]
    x[: n // 3, 0] = length / 2
    p = random_particles(n, 0, length, dx * 0.8, seed=seed)
    p["positions"] = x
    return p


@pytest.mark.parametrize("method", ["simple", "manual"])
def test_particle_on_processor_face_serial_equals_parallel(tmp_path: Path, method: str) -> None:
    n = 12
    serial = box_case(tmp_path / "serial", n=(n, n, n))
    p = _face_particles(n, 0.01, seed=4)
    s1 = _run(serial, p, 1, bandwidth=3)

    par = tmp_path / "parallel"
    shutil.copytree(serial / "constant", par / "constant")
    shutil.copytree(serial / "system", par / "system")
    if method == "manual":
        # Cells scattered at random between the two ranks
        owner = np.random.default_rng(5).integers(0, 2, size=n**3)
        diffagg.write_decompose_par_dict(par, 2, method="manual", cell_decomposition=owner)
    else:
        diffagg.write_decompose_par_dict(par, 2, method="simple", divisions=(2, 1, 1))
    s2 = _run(par, p, 2, bandwidth=3)

    assert s1["particles"]["located"] == s2["particles"]["located"] == len(p["diameters"])
    for name in (ALPHA, U, F):
        a = diffagg.read_field(par, "0", name)
        b = diffagg.read_field(serial, "0", name)
        assert rel_diff(a, b) <= 1e-10, name
    _assert_conserved(par, p, s2)


@pytest.mark.parametrize("nprocs", NPROCS)
def test_uniform_lattice_stays_uniform_at_walls(tmp_path: Path, nprocs: int) -> None:
    n = (8, 6, 5)
    lengths = (0.008, 0.006, 0.005)
    case = box_case(tmp_path / "lattice", n=n, lengths=lengths)
    x, d = diffagg.lattice_cloud(n, 0.0008, lengths=lengths)
    p = {"positions": x, "diameters": d}
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=6, outputs=["alpha"])
    diffagg.run_aggregate(case, nprocs=nprocs)
    alpha = diffagg.read_field(case, "0", ALPHA)
    assert alpha.size == np.prod(n)
    expected = np.pi / 6 * 0.0008**3 / (0.001**3)
    assert np.abs(alpha / expected - 1).max() <= 1e-12


def test_matches_laplacianFoam(tmp_path: Path) -> None:
    """PCM (smoothing none) diffused by laplacianFoam with dt = tau/N, N steps, equals the
    utility's N implicit Euler steps."""
    n_steps, b_rel, d = 4, 3.0, 1e-3
    case = box_case(tmp_path / "agg")
    p = random_particles(500, 0.0, 0.01, d, seed=6)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    aggregate_dict(case, smoothing="none", bandwidth=b_rel, outputs=["alpha"])
    diffagg.run_aggregate(case)
    pcm = diffagg.read_field(case, "0", ALPHA)
    assert pcm.max() > 0.1  # a genuinely rough field

    aggregate_dict(
        case,
        smoothing="implicitEuler",
        implicitEulerCoeffs={"nSteps": n_steps},
        bandwidth=b_rel,
        outputs=["alpha"],
    )
    summary = diffagg.run_aggregate(case)
    smooth = diffagg.read_field(case, "0", ALPHA)
    D = summary["bandwidth"]["D"]
    assert D == pytest.approx((b_rel * d) ** 2 / 4, rel=1e-12)

    lap = tmp_path / "laplacianFoam"
    shutil.copytree(case / "constant", lap / "constant")
    diffagg.write_control_dict(
        lap,
        application="laplacianFoam",
        startTime=0,
        endTime=1.0,
        deltaT=1.0 / n_steps,
        writeControl="timeStep",
        writeInterval=n_steps,
    )
    diffagg.write_fv_schemes(lap)
    diffagg.write_dictionary(
        lap / "system" / "fvSchemes",
        {
            "ddtSchemes": {"default": "Euler"},
            "gradSchemes": {"default": "Gauss linear"},
            "divSchemes": {"default": "none"},
            "laplacianSchemes": {"default": "Gauss linear corrected"},
            "interpolationSchemes": {"default": "linear"},
            "snGradSchemes": {"default": "corrected"},
        },
    )
    diffagg.write_dictionary(
        lap / "system" / "fvSolution",
        {
            "solvers": {
                "T": {
                    "solver": "PCG",
                    "preconditioner": "DIC",
                    "tolerance": 1e-15,
                    "relTol": 0,
                    "maxIter": 1000,
                }
            },
            "SIMPLE": {"nNonOrthogonalCorrectors": 0},
        },
    )
    diffagg.write_dictionary(
        lap / "constant" / "transportProperties", {"DT": f"DT [0 2 -1 0 0 0 0] {D!r}"}
    )
    diffagg.write_vol_field(lap / "0" / "T", pcm, name="T")
    diffagg.run_application(lap, "laplacianFoam")
    reference = diffagg.read_field(lap, "1", "T")

    assert rel_diff(smooth, reference) <= 1e-8
    assert rel_diff(pcm, reference) > 0.1  # the comparison is not trivial


@pytest.mark.parametrize("keep", ["one rank", "no particles"])
def test_rank_without_particles(tmp_path: Path, keep: str) -> None:
    """Regression: a rank whose sub-domain holds no particle (or a cloud with none at all)
    used to deadlock in the lazily built, parallel-synchronised tet decomposition."""
    case = box_case(tmp_path / "starved", n=(8, 8, 8), lengths=(0.008,) * 3)
    p = random_particles(120, 0.0, 0.008, 1e-3, seed=8)
    mine = p["positions"][:, 0] > 0.006 if keep == "one rank" else np.zeros(120, dtype=bool)
    p = {k: v[mine] for k, v in p.items()}
    diffagg.write_decompose_par_dict(case, 2, method="simple", divisions=(2, 1, 1))
    summary = _run(case, p, 2, outputs=["alpha", "U", "F"])
    assert summary["particles"]["located"] == len(p["diameters"])
    alpha = diffagg.read_field(case, "0", ALPHA)
    assert np.isfinite(alpha).all()
    if len(p["diameters"]):
        _assert_conserved(case, p, summary)
    else:
        assert not alpha.any()
