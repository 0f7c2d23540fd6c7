"""Item 10: decompositions that starve ranks -- more ranks than particles, ranks without
particles, a rank whose cells are far from every particle, ranks made of scattered cells.
(Two ranks each: the machine has two cores; the 4-rank case is in test_boundaries.py.)
The reference is the serial run of the same case; each parallel result must equal it to 1e-10
and conserve to 1e-12 from both sides.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import diffagg

from ._hard import ALPHA, Box, F, U, aggregate_dict, conservation, rel_diff, tight_solver

BOX = Box((12, 4, 4), (0.012, 0.004, 0.004))


def _slabs(n_ranks: int) -> np.ndarray:
    """Cells -> rank by x slabs (cells are numbered x fastest)."""
    ix = np.arange(BOX.n_cells) % BOX.n[0]
    return (ix * n_ranks) // BOX.n[0]


def _cloud(x: np.ndarray) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(len(x))
    return {
        "positions": x,
        "diameters": np.full(len(x), 5e-4),
        "velocities": rng.normal(size=x.shape),
        "forces": rng.normal(size=x.shape),
    }


CASES = {
    # 1 particle, 2 ranks: more ranks than particles, one rank holds none
    "2 ranks, 1 particle": (("simple", 2, None), np.array([[0.0041, 0.0013, 0.0031]])),
    # all particles on rank 0 (x < 1 mm); rank 1 (x >= 6 mm) holds none and its cells are
    # 5 mm (3.5 sigma) from every particle
    "2 ranks, particles on rank 0 only, rank 1 far from all": (
        ("manual", 2, _slabs(2)),
        np.random.default_rng(1).uniform((0, 0, 0), (0.001, 0.004, 0.004), (20, 3)),
    ),
    # one particle, 2 ranks of scattered cells (the ranks touch each other everywhere)
    "2 scattered ranks, 1 particle": (
        ("manual", 2, np.random.default_rng(2).integers(0, 2, BOX.n_cells)),
        np.array([[0.0063, 0.0021, 0.0018]]),
    ),
}


def _fields(case) -> dict[str, np.ndarray]:
    """alpha, the momentum density alpha U (U alone is a ratio of two tails far from the
    particles: 1e-10 differences there are round-off of tiny numbers) and F."""
    a = diffagg.read_field(case, "0", ALPHA)
    return {
        ALPHA: a,
        U: a[:, None] * diffagg.read_field(case, "0", U),
        F: diffagg.read_field(case, "0", F),
    }


@pytest.mark.parametrize("name", list(CASES))
def test_starved_decompositions_equal_serial(tmp_path, record, name: str) -> None:
    """Ranks without particles (more ranks than particles, all particles on one rank, a rank
    far from every particle, scattered cells): alpha, alpha U and F equal serial to 1e-10
    and are conservative to 1e-12; the particle count is exact."""
    (method, nprocs, cells), x = CASES[name]
    p = _cloud(x)
    serial = BOX.mesh(tmp_path / "serial")
    diffagg.write_cloud(serial, **p)
    aggregate_dict(serial, bandwidth=4, solver=tight_solver())
    diffagg.run_aggregate(serial)

    par = tmp_path / "parallel"
    shutil.copytree(serial / "constant", par / "constant")
    shutil.copytree(serial / "system", par / "system")
    diffagg.write_cloud(par, **p)
    if method == "manual":
        diffagg.write_decompose_par_dict(par, nprocs, "manual", cell_decomposition=cells)
    else:
        diffagg.write_decompose_par_dict(par, nprocs, "simple", divisions=(nprocs, 1, 1))
    s = diffagg.run_aggregate(par, nprocs=nprocs)
    ref = _fields(serial)
    diffs = {f: rel_diff(v, ref[f]) for f, v in _fields(par).items()}
    errs = conservation(par, p)
    a = diffagg.read_field(par, "0", ALPHA)
    record(name, conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           serialParallel=max(diffs.values()))  # fmt: skip
    assert s["nProcs"] == nprocs
    assert s["particles"]["total"] == s["particles"]["located"] == len(x)
    assert max(diffs.values()) <= 1e-10, diffs
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
