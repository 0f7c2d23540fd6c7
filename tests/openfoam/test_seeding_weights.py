"""firstMoment's weights, computed once per particle and applied to all seven components.

The volume, the three momentum components and the three force components are deposited with
one stencil per particle (seedVolume computes it, seedMomentum and seedForce reuse it). Each
component must still equal its own first-moment deposit to round-off: compared, cell by cell,
with the Python prototype ``reference.first_moment_seed`` run separately for each amount, on a
box with walls, serial and on 2 ranks (the deposits across the processor faces exchanged).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg.reference import first_moment_seed

from ._helpers import ALPHA, F, U, aggregate_dict, random_particles

N = (8, 6, 5)
L = (0.008, 0.006, 0.005)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_each_component_is_its_own_first_moment_deposit(tmp_path: Path, nprocs: int) -> None:
    case = tmp_path / "case"
    diffagg.box_mesh(case, n=N, lengths=L)
    # more particles than one chunk of U and f (65 536): the weights are found by offset
    p = random_particles(70_000, (0, 0, 0), L, 4e-5, seed=3)
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, seeding="firstMoment", smoothing="none")
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    assert summary["seeding"] == "firstMoment"

    edges = [np.linspace(0, length, n + 1) for n, length in zip(N, L, strict=True)]
    vp = np.pi / 6 * p["diameters"] ** 3

    def ref(amount: np.ndarray) -> np.ndarray:
        return first_moment_seed(p["positions"], amount, edges).ravel(order="F")

    alpha = diffagg.read_field(case, "0", ALPHA)
    momentum = alpha[:, None] * diffagg.read_field(case, "0", U)
    force = diffagg.read_field(case, "0", F)
    expected_alpha = ref(vp)
    assert np.abs(alpha - expected_alpha).max() <= 1e-12 * expected_alpha.max()
    for c in range(3):
        m = ref(vp * p["velocities"][:, c])
        f = ref(-p["forces"][:, c])
        assert np.abs(momentum[:, c] - m).max() <= 1e-12 * np.abs(m).max(), f"momentum {c}"
        assert np.abs(force[:, c] - f).max() <= 1e-12 * np.abs(f).max(), f"force {c}"
