"""Figures render headless (EGL / Agg) and show the field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

pytest.importorskip("pyvista")
from diffagg import plot


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scene = diffagg.make_scene(
        tmp_path_factory.mktemp("plot") / "box", mesh="box", cloud="clustered", cells=8
    )
    diffagg.run_aggregate(scene.case, nprocs=2)
    return scene.case


def _image(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return imread(path)


def test_render_slice(case: Path, tmp_path: Path) -> None:
    out = plot.render_field(
        case, "alpha.particles", path=tmp_path / "a.png", window_size=(400, 300)
    )
    image = _image(out)
    assert image.shape[:2] == (300, 400)
    assert len(np.unique(image.reshape(-1, image.shape[2]), axis=0)) > 20  # not blank


def test_grid_carries_double_values(case: Path) -> None:
    grid = plot.foam_grid(case, "0", ["alpha.particles", "U.particles"])
    np.testing.assert_array_equal(
        grid.cell_data["alpha.particles"], diffagg.read_field(case, "0", "alpha.particles")
    )
    assert grid.cell_data["U.particles"].shape == (512, 3)


def test_profile_across_processor_boundary(case: Path, tmp_path: Path) -> None:
    _, values, cells = plot.sample_line(
        case, "alpha.particles", (0, 5e-3, 5e-3), (1e-2, 5e-3, 5e-3), 80
    )
    alpha = diffagg.read_field(case, "0", "alpha.particles")
    assert np.all(cells >= 0)
    np.testing.assert_array_equal(values, alpha[cells])
    ranks = plot.processor_of_cells(case)
    assert set(ranks[cells]) == {0, 1}
    out = plot.plot_profile(
        case, "alpha.particles", (0, 5e-3, 5e-3), (1e-2, 5e-3, 5e-3), path=tmp_path / "p.png"
    )
    _image(out)


def test_pcm_vs_smoothed(case: Path, tmp_path: Path) -> None:
    pcm = plot.pcm_field(case)
    volumes = diffagg.cell_volumes(case)
    cloud = diffagg.read_cloud(case)
    assert pcm @ volumes == pytest.approx(cloud.volumes.sum(), rel=1e-13)
    _image(plot.plot_pcm_vs_smoothed(case, path=tmp_path / "c.png", window_size=(600, 300)))


def test_slice_position_units_and_limits(case: Path, tmp_path: Path) -> None:
    out = plot.render_field(case, "U.particles", normal="y", at=0.002, path=tmp_path / "u.png")
    assert _image(out).shape[0] > 100
    with pytest.raises(diffagg.ConfigError, match=r"slice z = 1 m is outside the mesh"):
        plot.render_field(case, at=1.0, path=tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()
    assert plot.field_unit(case, "0", "U.particles") == "m/s"
    assert plot.field_unit(case, "0", "alpha.particles") == "-"
    assert plot.field_unit(case, "0", "F.particles") == "N/m^3"
    # a non-negative field's colour bar starts at 0, not at a 1e-160 minimum
    assert plot._limits(np.array([1.48e-160, 0.5])) == (0.0, 0.5)
    assert plot._limits(np.array([-2.0, 1.0])) == (-2.0, 1.0)
    assert plot._plane_axes("z", None) == (0, 1) and plot._plane_axes("y", None) == (0, 2)
    assert plot._plane_axes("x", "y") == (2, 1)
