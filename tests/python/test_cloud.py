"""The cloud layout diffusionAggregate reads: write, validate, read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import ConfigError, ReadError


def _cloud(n: int = 50, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "positions": rng.random((n, 3)),
        "diameters": rng.uniform(0.01, 0.02, n),
        "velocities": rng.normal(size=(n, 3)),
        "forces": rng.normal(size=(n, 3)),
    }


@pytest.mark.parametrize("binary", [True, False])
def test_round_trip(tmp_path: Path, binary: bool) -> None:
    data = _cloud()
    folder = diffagg.write_cloud(tmp_path, **data, time="0.5", cloud="beads", binary=binary)
    assert folder == tmp_path / "0.5" / "lagrangian" / "beads"
    assert sorted(p.name for p in folder.iterdir()) == ["U", "d", "f", "x"]
    header = diffagg.read_header(folder / "x")
    assert (header["class"], header["object"]) == ("vectorField", "x")
    assert header["location"] == "0.5/lagrangian/beads"
    cloud = diffagg.read_cloud(tmp_path, time="0.5", cloud="beads")
    for key, values in data.items():
        np.testing.assert_array_equal(getattr(cloud, key), values)
    np.testing.assert_allclose(cloud.volumes, np.pi / 6 * data["diameters"] ** 3, rtol=1e-15)
    assert len(cloud) == 50


def test_optional_fields_absent_and_stale_ones_removed(tmp_path: Path) -> None:
    diffagg.write_cloud(tmp_path, **_cloud())
    data = _cloud(7, seed=1)
    folder = diffagg.write_cloud(tmp_path, data["positions"], 1e-3)
    assert sorted(p.name for p in folder.iterdir()) == ["d", "x"]
    cloud = diffagg.read_cloud(tmp_path)
    assert cloud.velocities is None and cloud.forces is None
    np.testing.assert_array_equal(cloud.diameters, np.full(7, 1e-3))


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"positions": np.ones((5, 2))}, r"positions must have shape \(N, 3\)"),
        ({"diameters": np.ones(49)}, r"diameters must have shape \(50,\)"),
        ({"diameters": np.r_[np.ones(49), 0.0]}, "particle 49"),
        ({"diameters": np.r_[-1.0, np.ones(49)]}, "> 0"),
        ({"velocities": np.ones((49, 3))}, "velocities has 49 rows"),
        ({"forces": np.full((50, 3), np.inf)}, "forces must be finite"),
        ({"positions": np.full((50, 3), np.nan)}, "positions must be finite"),
    ],
)
def test_invalid_data_writes_nothing(tmp_path: Path, change: dict, match: str) -> None:
    data = {**_cloud(), **change}
    with pytest.raises(ConfigError, match=match):
        diffagg.write_cloud(tmp_path, **data)
    assert not list(tmp_path.iterdir())


def test_missing_and_inconsistent_files(tmp_path: Path) -> None:
    with pytest.raises(ReadError, match="missing"):
        diffagg.read_cloud(tmp_path)
    folder = diffagg.write_cloud(tmp_path, **_cloud())
    diffagg.write_field_list(folder / "U", np.ones((3, 3)), "vectorField")
    with pytest.raises(ReadError, match="has 3 entries but x has 50"):
        diffagg.read_cloud(tmp_path)
    diffagg.write_field_list(folder / "d", np.ones((50, 3)), "vectorField")
    with pytest.raises(ReadError, match="expected a scalarField"):
        diffagg.read_cloud(tmp_path)
