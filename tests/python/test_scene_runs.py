"""Every scene type: builds, passes checkMesh, runs serial and on 2 ranks, conserves.

Conservation is checked from both sides (cloud sums from the arrays the scene generated,
cell integrals from OpenFOAM's cell volumes) by :func:`diffagg.check_conservation`.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import diffagg

NPROCS = [1, 2]
CELLS = 8


def _run_and_check(scene: diffagg.Scene, nprocs: int) -> None:
    assert "Mesh OK." in (scene.case / "log.checkMesh").read_text()
    summary = diffagg.run_aggregate(scene.case, nprocs=nprocs)
    assert summary["nProcs"] == nprocs
    assert summary["particles"]["located"] == len(scene.cloud)
    results = diffagg.check_conservation(scene.case, particles=scene.cloud)
    assert len(results) == 3
    for result in results:
        assert result.passed, result
    assert diffagg.check_positivity(scene.case).passed


@pytest.mark.parametrize("nprocs", NPROCS)
@pytest.mark.parametrize("mesh", list(diffagg.MESHES))
def test_mesh_kinds_run_and_conserve(tmp_path: Path, mesh: str, nprocs: int) -> None:
    scene = diffagg.make_scene(
        tmp_path / mesh, mesh=mesh, cloud="random", cells=CELLS, fraction=0.3
    )
    _run_and_check(scene, nprocs)


@pytest.mark.parametrize("nprocs", NPROCS)
@pytest.mark.parametrize("cloud", [c for c in diffagg.CLOUDS if c != "random"])
def test_cloud_kinds_run_and_conserve(tmp_path: Path, cloud: str, nprocs: int) -> None:
    scene = diffagg.make_scene(tmp_path / cloud, mesh="box", cloud=cloud, cells=CELLS)
    _run_and_check(scene, nprocs)


def test_graded_box_reaches_aspect_100(tmp_path: Path) -> None:
    scene = diffagg.make_scene(tmp_path / "g", mesh="graded", cloud="random", cells=10)
    log = (scene.case / "log.checkMesh").read_text()
    aspect = float(re.search(r"Max aspect ratio = (\S+)", log).group(1))
    assert aspect == pytest.approx(100.0, rel=1e-9)
    volumes = diffagg.cell_volumes(scene.case)
    assert volumes.sum() == pytest.approx(0.01**3, rel=1e-12)
    assert volumes.max() / volumes.min() > 50  # graded, not uniform


def test_poly_dual_mesh_is_polyhedral(tmp_path: Path) -> None:
    case = diffagg.poly_dual_mesh(tmp_path / "p", (0.01, 0.01, 0.01), 0.002)
    log = (case / "log.checkMesh").read_text()
    assert int(re.search(r"polyhedra:\s+(\d+)", log).group(1)) > 0
    assert diffagg.cell_volumes(case).sum() == pytest.approx(1e-6, rel=1e-12)
    assert not list(case.glob("*.obj"))


def test_cyclic_lattice_is_uniform_serial_and_parallel(tmp_path: Path) -> None:
    """The uniform-lattice test across processor and cyclic boundaries (two per cell)."""
    scene = diffagg.make_scene(
        tmp_path / "c", mesh="cyclic", cloud="lattice", cells=CELLS, per_cell=(2, 1, 1), d=5e-4
    )
    assert len(scene.cloud) == 2 * CELLS**3
    results = diffagg.check_serial_parallel(scene.case, nprocs=2)
    assert len(results) == 3
    for result in results:
        assert result.passed, result
    uniform = diffagg.check_lattice_uniformity(scene.case)
    assert uniform.passed, uniform
    expected = 2 * np.pi * 5e-4**3 / 6 / (0.01 / CELLS) ** 3
    assert uniform.details["mean alpha"] == pytest.approx(expected, rel=1e-12)


def test_lattice_per_cell_and_centres() -> None:
    positions, _ = diffagg.lattice_cloud((2, 1, 1), 0.1, lengths=(2.0, 1.0, 1.0), per_cell=8)
    assert positions.shape == (16, 3)
    np.testing.assert_allclose(np.unique(positions[:, 0]), [0.25, 0.75, 1.25, 1.75])
    np.testing.assert_allclose(np.unique(positions[:, 2]), [0.25, 0.75])
    with pytest.raises(diffagg.ConfigError, match="not a cube"):
        diffagg.lattice_cloud(2, 0.1, per_cell=3)
    centres, _ = diffagg.lattice_cloud(np.array([[0.5, 0.5, 0.5]]), 0.1, per_cell=3)
    np.testing.assert_array_equal(centres, [[0.5, 0.5, 0.5]] * 3)


def test_cloud_generators_geometry() -> None:
    box = ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    plug, _ = diffagg.plug_cloud(box, 0.1)
    assert plug.min() >= 0.05 - 1e-12 and plug.max() <= 0.95 + 1e-12
    gaps = np.linalg.norm(plug[:, None] - plug[None], axis=2) + 10 * np.eye(len(plug))
    assert gaps.min() == pytest.approx(0.1, rel=1e-12)  # fcc: touching, not overlapping
    wall, _ = diffagg.wall_cloud(box, 0.1, "yMax")
    np.testing.assert_allclose(wall[:, 1], 0.95)
    assert len(wall) == 100
    blobs, _ = diffagg.clustered_cloud(500, box, 0.02, centres=[[0.2, 0.2, 0.2]], sigma=0.05)
    assert np.all(blobs >= 0.01) and np.all(blobs <= 0.99)
    assert np.abs(blobs.mean(axis=0) - 0.2).max() < 0.01
    a = diffagg.diameter_distribution(1000, "lognormal", seed=3, median=1e-3, sigma=0.3)
    b = diffagg.diameter_distribution(1000, "lognormal", seed=3, median=1e-3, sigma=0.3)
    np.testing.assert_array_equal(a, b)
    assert np.median(a) == pytest.approx(1e-3, rel=0.05)
    bi = diffagg.diameter_distribution(1000, "bimodal", small=1e-3, large=3e-3, fraction=0.25)
    assert set(np.unique(bi)) == {1e-3, 3e-3}
    with pytest.raises(diffagg.ConfigError, match="needs the parameter"):
        diffagg.diameter_distribution(10, "normal", mean=1.0)


def test_particle_vectors_from_function() -> None:
    x = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])
    np.testing.assert_array_equal(diffagg.particle_vectors(x, lambda p: 2 * p), 2 * x)
    np.testing.assert_array_equal(diffagg.particle_vectors(x, (0, 0, -9.81)), [[0, 0, -9.81]] * 2)
    assert diffagg.particle_vectors(x, None) is None
    with pytest.raises(diffagg.ConfigError, match="shape"):
        diffagg.particle_vectors(x, lambda p: p[:, 0])
