"""Meshes (each must pass checkMesh) and cloud generators."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg


def _types(case: Path) -> dict[str, str]:
    return {name: entries["type"] for name, entries in diffagg.read_boundary(case).items()}


def test_box_walls_3d(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = diffagg.box_mesh(
        tmp_path / "c", (5, 4, 3), (1.0, 0.8, 0.6), origin=(-1, 0, 2), grading=(2, 1, 1), check=True
    )
    assert set(_types(case).values()) == {"wall"}
    volumes = diffagg.cell_volumes(case)
    assert volumes.shape == (60,)
    assert volumes.sum() == pytest.approx(0.48, rel=1e-13)
    assert volumes[4] / volumes[0] == pytest.approx(2.0, rel=1e-12)  # simpleGrading along x


def test_box_cyclic_2d_centres_match_lattice(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = diffagg.box_mesh(
        tmp_path / "c",
        (6, 4, 1),
        (3.0, 2.0, 0.5),
        patches=("cyclic", "wall", "wall"),
        empty_axes=("z",),
        check=True,
    )
    assert _types(case) == {
        "xMin": "cyclic",
        "xMax": "cyclic",
        "yMin": "wall",
        "yMax": "wall",
        "zMin": "empty",
        "zMax": "empty",
    }
    positions, diameters = diffagg.lattice_cloud((6, 4, 1), 0.5, lengths=(3.0, 2.0, 0.5))
    np.testing.assert_allclose(diffagg.cell_centres(case), positions, atol=1e-14)
    np.testing.assert_array_equal(diameters, 0.5)


def test_box_rejects_thick_empty_axis(tmp_path: Path) -> None:
    with pytest.raises(diffagg.ConfigError, match="1 cell"):
        diffagg.box_mesh(tmp_path / "c", (3, 3, 2), empty_axes=("z",))


def test_triangle_prism_mesh(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = diffagg.triangle_prism_mesh(tmp_path / "tri", (1.0, 0.5), 0.1, thickness=0.05)
    assert _types(case) == {"front": "empty", "back": "empty", "sides": "wall"}
    volumes = diffagg.cell_volumes(case)
    assert len(volumes) > 50
    assert volumes.sum() == pytest.approx(1.0 * 0.5 * 0.05, rel=1e-12)
    assert "Mesh OK." in (case / "log.checkMesh").read_text()


def test_tet_mesh(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = diffagg.tet_mesh(tmp_path / "tet", (1.0, 0.6, 0.4), 0.15)
    assert _types(case) == {"walls": "wall"}
    assert diffagg.cell_volumes(case).sum() == pytest.approx(0.24, rel=1e-12)
    assert "Mesh OK." in (case / "log.checkMesh").read_text()


def test_random_cloud_is_reproducible_and_inside() -> None:
    box = ((0.0, 0.0, 0.0), (1.0, 2.0, 0.1))
    a, da = diffagg.random_cloud(1000, box, (0.05, 0.1), seed=7)
    b, db = diffagg.random_cloud(1000, box, (0.05, 0.1), seed=7)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(da, db)
    r = da / 2
    assert np.all(a[:, 0] - r >= 0) and np.all(a[:, 0] + r <= 1.0)
    assert np.all(a[:, 1] - r >= 0) and np.all(a[:, 1] + r <= 2.0)
    thin = da >= 0.1  # thicker than the slab: on the mid-plane
    np.testing.assert_array_equal(a[thin, 2], 0.05)
    assert not np.array_equal(a, diffagg.random_cloud(1000, box, (0.05, 0.1), seed=8)[0])


def test_lattice_cloud_from_centres() -> None:
    centres = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    positions, diameters = diffagg.lattice_cloud(centres, 0.01)
    np.testing.assert_array_equal(positions, centres)
    np.testing.assert_array_equal(diameters, [0.01, 0.01])
