"""The checks on hand-made fields with known answers (no utility run needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

D = 1e-3


def _case(tmp_path: Path) -> tuple[Path, np.ndarray]:
    """4 x 2 x 1 cells of 1 mm; 2 particles of 1 mm, PCM fields written by hand."""
    case = diffagg.box_mesh(tmp_path / "c", (4, 2, 1), (4e-3, 2e-3, 1e-3))
    positions = np.array([[0.5e-3, 0.5e-3, 0.5e-3], [2.5e-3, 1.5e-3, 0.5e-3]])
    u = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    f = np.array([[0.0, 0.0, 1e-6], [1e-6, 0.0, 0.0]])
    diffagg.write_cloud(case, positions, D, u, f)
    alpha = np.zeros(8)
    cells = [0, 6]  # x fastest: (0,0) and (2,1)
    vp = np.pi * D**3 / 6
    alpha[cells] = vp / 1e-9
    velocity = np.zeros((8, 3))
    velocity[cells] = u
    force = np.zeros((8, 3))
    force[cells] = -f / 1e-9
    for name, values in (("alpha", alpha), ("U", velocity), ("F", force)):
        diffagg.write_vol_field(case / "0" / f"{name}.particles", values)
    return case, alpha


def test_conservation_passes_on_exact_pcm(tmp_path: Path) -> None:
    case, _ = _case(tmp_path)
    results = diffagg.check_conservation(case)
    assert [r.passed for r in results] == [True, True, True]
    assert results[0].details["sum V_p"] == pytest.approx(2 * np.pi * D**3 / 6, rel=1e-15)


def test_conservation_catches_a_lost_percent(tmp_path: Path) -> None:
    case, alpha = _case(tmp_path)
    diffagg.write_vol_field(case / "0" / "alpha.particles", 0.99 * alpha)
    (volume, momentum, force) = diffagg.check_conservation(case)
    assert not volume.passed and volume.value == pytest.approx(0.01, rel=1e-12)
    assert not momentum.passed  # alpha U lost 1 % too
    assert force.passed


def test_boundedness_and_positivity(tmp_path: Path) -> None:
    case, alpha = _case(tmp_path)
    bounded = diffagg.check_boundedness(case)  # PCM of a 1 mm sphere in a 1 mm cell: 0.5236
    assert bounded.passed and bounded.value == pytest.approx(np.pi / 6, rel=1e-12)
    tight = diffagg.check_boundedness(case, packing_limit=0.5)
    assert not tight.passed and tight.details["cells above"] == 2
    assert tight.details["volume share of cells above"] == pytest.approx(0.25)
    excess = (np.pi / 6 - 0.5) / (np.pi / 6)
    assert tight.details["solid volume above limit / solid"] == pytest.approx(excess, rel=1e-12)
    assert diffagg.check_positivity(case).passed
    alpha = alpha.copy()
    alpha[3] = -1e-3
    diffagg.write_vol_field(case / "0" / "alpha.particles", alpha)
    negative = diffagg.check_positivity(case)
    assert not negative.passed and negative.details["negative cells"] == 1


def test_lattice_uniformity_and_field_comparison(tmp_path: Path) -> None:
    case, _ = _case(tmp_path)
    assert not diffagg.check_lattice_uniformity(case).passed
    diffagg.write_vol_field(case / "0" / "alpha.particles", np.full(8, 0.2))
    assert diffagg.check_lattice_uniformity(case).passed
    same = diffagg.compare_fields("a vs b", np.ones(3), np.ones(3) + 1e-14)
    assert same.passed
    assert not diffagg.compare_fields("a vs b", np.ones(3), np.array([1, 1, 1.1])).passed


def test_checks_refuse_missing_case_and_fields(tmp_path: Path) -> None:
    with pytest.raises(diffagg.ConfigError, match="does not exist"):
        diffagg.check_conservation(tmp_path / "nowhere")
    case = diffagg.box_mesh(tmp_path / "c", (2, 2, 2))
    with pytest.raises(diffagg.ConfigError, match="run diffusionAggregate first"):
        diffagg.check_boundedness(case)
    assert not (tmp_path / "nowhere").exists()
