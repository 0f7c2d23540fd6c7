"""Items 5-8 and 11: awkward clouds on a plain box.

Particles larger than cells, all particles in one cell, a dense plug against a wall, bandwidth
far below the cell size and far above the domain, the empty cloud, a single particle, and a
10:1 polydisperse cloud with per-cell bandwidth. References: the exact cell-averaged Gaussian
with wall images (tests/hard/_hard.py), the PCM deposit by the documented ownership rule, and
the uniform mean sum(V_p) / V_domain.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._hard import (
    ALPHA,
    Box,
    F,
    U,
    aggregate_dict,
    alpha_summary,
    conservation,
    gaussian_box,
    random_particles,
    rel_diff,
    tight_solver,
)


def _edges(box: Box) -> list[np.ndarray]:
    return [box.origin[i] + np.arange(box.n[i] + 1) * box.dx[i] for i in range(3)]


def _l2(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.linalg.norm(a - ref) / np.linalg.norm(ref))


def _vectors(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"velocities": rng.normal(size=(n, 3)), "forces": rng.normal(size=(n, 3)) * 1e-3}


# ------------------------------------------------------------------ 5. particles larger than cells
def test_particles_three_cells_wide_on_a_lattice(tmp_path: Path, record) -> None:
    """d_p = 3 dx on a simple cubic lattice (eps = pi/6): PCM puts 14.1 in one cell of 27 and
    the summary reports the volume above the packing limit exactly; smoothed with b = 2 d_p
    the field is uniform pi/6 to 1e-3 -- bounded, nothing above the packing limit --
    and conservative to 1e-12."""
    box = Box((18, 18, 18), (0.018,) * 3)
    case = box.mesh(tmp_path / "big")
    d = 3e-3
    x, _ = diffagg.lattice_cloud(6, d, lengths=(0.018,) * 3)  # centres of 3x3x3 blocks
    p = {"positions": x, "diameters": np.full(len(x), d), **_vectors(len(x), 1)}
    diffagg.write_cloud(case, **p)

    aggregate_dict(case, bandwidth=2, smoothing="none", outputs=["alpha"])
    s_pcm = diffagg.run_aggregate(case)
    pcm = diffagg.read_field(case, "0", ALPHA)
    V = diffagg.cell_volumes(case)
    above = pcm > 0.64
    limit_report = alpha_summary(s_pcm)["abovePackingLimit"]

    aggregate_dict(case, bandwidth=2, implicitEulerCoeffs={"nSteps": 8})
    s = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    eps = math.pi / 6
    record("d_p = 3 dx lattice, PCM (smoothing none)", alpha_min=pcm.min(), alpha_max=pcm.max(),
           expectation="summary reports the cells and volume above the packing limit 0.64 "
           "exactly as the field has them", aboveCells=limit_report["cells"])  # fmt: skip
    record("d_p = 3 dx lattice, b = 2 d_p", conservation=max(errs.values()),
           alpha_min=a.min(), alpha_max=a.max())  # fmt: skip

    assert pcm.max() == pytest.approx(eps * 27, rel=1e-12)
    assert limit_report["limit"] == 0.64
    assert limit_report["cells"] == int(above.sum()) == 216
    assert limit_report["volume"] == pytest.approx(((pcm[above] - 0.64) * V[above]).sum(), 1e-12)
    assert max(errs.values()) <= 1e-12, errs
    assert np.abs(a / eps - 1).max() <= 1e-3
    assert alpha_summary(s)["abovePackingLimit"]["cells"] == 0


def test_particles_three_cells_wide_random(tmp_path: Path, record) -> None:
    """d_p = 3 dx at random (eps ~ 0.3, PCM up to ~40): smoothed with b = 2 d_p the field is
    >= 0, <= 1, conservative to 1e-12, and the summary's packing-limit report matches the field."""
    box = Box((18, 18, 18), (0.018,) * 3)
    case = box.mesh(tmp_path / "big")
    p = random_particles(120, 0.0015, 0.0165, 3e-3, seed=3)
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=2, implicitEulerCoeffs={"nSteps": 8})
    s = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    V = diffagg.cell_volumes(case)
    errs = conservation(case, p)
    rep = alpha_summary(s)["abovePackingLimit"]
    record("d_p = 3 dx random, b = 2 d_p", conservation=max(errs.values()),
           alpha_min=a.min(), alpha_max=a.max(), aboveCells=rep["cells"])  # fmt: skip
    assert max(errs.values()) <= 1e-12, errs
    assert 0 <= a.min() and a.max() <= 1
    above = a > 0.64
    assert rep["cells"] == int(above.sum())
    assert rep["volume"] == pytest.approx(
        ((a[above] - 0.64) * V[above]).sum(), rel=1e-12, abs=1e-30
    )


# ------------------------------------------------------------------------ 6. extreme clustering
def test_all_particles_in_one_corner_cell(tmp_path: Path, record) -> None:
    """1000 particles of V_p = dx^3 in the corner cell (PCM eps = 1000): eps_s >= 0,
    conservative to 1e-12, equal to the independent discrete scheme to 1e-9, and within 25 %
    (L2) of the exact Gaussian with wall images -- the PCM + 8-step error of the method at
    sigma = 2.6 dx. (b = 3 d_p: the corner peak stays ~30, and the packing-limit report
    says so.)"""
    box = Box((16, 16, 16), (0.016,) * 3)
    case = box.mesh(tmp_path / "cluster")
    d = 1e-3 * (6 / math.pi) ** (1 / 3)  # V_p = 1 mm^3 = dx^3
    rng = np.random.default_rng(4)
    x = rng.uniform(0.05e-3, 0.95e-3, (1000, 3))
    p = {"positions": x, "diameters": np.full(1000, d), **_vectors(1000, 4)}
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=3, implicitEulerCoeffs={"nSteps": 8})
    s = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    ref = gaussian_box(x, np.pi / 6 * p["diameters"] ** 3, _edges(box), 3 * d / math.sqrt(2))
    l2 = _l2(a, ref)
    record("1000 particles in one corner cell (PCM eps = 1000)", conservation=max(errs.values()),
           alpha_min=a.min(), alpha_max=a.max(), l2Gaussian=l2,
           pcmMax=1000.0)  # fmt: skip
    assert box.pcm(x, np.pi / 6 * p["diameters"] ** 3).max() == pytest.approx(1000, rel=1e-12)
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    assert alpha_summary(s)["negative"]["cells"] == 0
    assert alpha_summary(s)["abovePackingLimit"]["cells"] == int((a > 0.64).sum()) > 0
    vp = np.pi / 6 * p["diameters"] ** 3
    assert rel_diff(a, box.smooth(box.pcm(x, vp), (3 * d) ** 2 / 4, "implicitEuler", 8)) <= 1e-9
    assert l2 <= 0.25


def test_dense_plug_against_a_wall(tmp_path: Path, record) -> None:
    """A plug at eps = 0.6 filling the two cell layers next to the wall x = 0: conservative to
    1e-12 (nothing leaks through the wall), 0 <= eps_s <= max PCM (discrete maximum
    principle), within 5 % (L2) of the exact Gaussian with wall images."""
    box = Box((16, 8, 8), (0.016, 0.008, 0.008))
    case = box.mesh(tmp_path / "plug")
    d = 0.5e-3
    n = round(0.6 * 2e-3 * 8e-3 * 8e-3 / (math.pi / 6 * d**3))
    rng = np.random.default_rng(6)
    x = rng.uniform((0, 0, 0), (2e-3, 8e-3, 8e-3), (n, 3))
    p = {"positions": x, "diameters": np.full(n, d), **_vectors(n, 6)}
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=6, implicitEulerCoeffs={"nSteps": 8})
    diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    vp = np.pi / 6 * p["diameters"] ** 3
    pcm = box.pcm(x, vp)
    errs = conservation(case, p)
    l2 = _l2(a, gaussian_box(x, vp, _edges(box), 6 * d / math.sqrt(2)))
    record(f"dense plug at a wall ({n} particles, eps 0.6 in 2 layers)",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           l2Gaussian=l2, pcmMax=pcm.max())  # fmt: skip
    assert max(errs.values()) <= 1e-12, errs
    assert 0 <= a.min() and a.max() <= pcm.max()
    assert l2 <= 0.05


# --------------------------------------------------------------------------- 7. bandwidth limits
@pytest.mark.parametrize("b_rel", [1e-3, 1e-8, 1e-200])
@pytest.mark.parametrize("smoothing", ["implicitEuler", "explicitEuler", "crankNicolson"])
def test_bandwidth_far_below_the_cell_size_is_pcm(tmp_path: Path, record, b_rel, smoothing) -> None:
    """b << dx reduces to PCM (the documented ownership rule, computed here) within the
    first-order bound 2d D tau / dx^2 (1.5e-6 at b = 1e-3 d_p), without blow-up: min >= 0,
    max <= PCM max, conservative to 1e-12."""
    box = Box((8, 8, 8), (0.008,) * 3)
    case = box.mesh(tmp_path / "small")
    p = random_particles(60, 0.0, 0.008, 1e-3, seed=9)
    diffagg.write_cloud(case, **p)
    aggregate_dict(
        case,
        bandwidth=b_rel,
        smoothing=smoothing,
        outputs=["alpha"],
        **{f"{smoothing}Coeffs": {"nSteps": 0 if smoothing == "explicitEuler" else 4}},
    )
    diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    pcm = box.pcm(p["positions"], np.pi / 6 * p["diameters"] ** 3)
    err = conservation(case, p)["alpha"]
    dev = rel_diff(a, pcm)
    record(f"b = {b_rel:g} d_p (b << dx), {smoothing}", conservation=err, alpha_min=a.min(),
           alpha_max=a.max(), deviationFromPCM=dev)  # fmt: skip
    bound = 2 * 3 * (b_rel * 1e-3) ** 2 / 4 / box.dx[0] ** 2
    assert err <= 1e-12
    assert dev <= bound * (1 + 1e-6) + 1e-14
    assert a.min() >= 0 and a.max() <= pcm.max() * (1 + 1e-12)


_HUGE = [
    pytest.param(10, id="b=10L"),
    pytest.param(100, id="b=100L"),
    # Regression: past ~10 L^2 the implicit matrix was near-singular; D*tau is now capped
    pytest.param(1e4, id="b=1e4L"),
    pytest.param(1e6, id="b=1e6L"),
]


@pytest.mark.parametrize("factor", _HUGE)
def test_bandwidth_far_above_the_domain_is_the_uniform_mean(tmp_path: Path, record, factor) -> None:
    """b >> domain (absolute b = 10 ... 10^6 box lengths), default scheme: eps_s tends to the
    uniform mean sum(V_p) / V_domain, to 1e-6, and stays conservative to 1e-12."""
    box = Box((8, 8, 8), (0.008,) * 3)
    case = box.mesh(tmp_path / "huge")
    p = random_particles(50, 0.0, 0.008, 1e-3, seed=1)
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, absolute=factor * 0.008, outputs=["alpha"],
                   implicitEulerCoeffs=None, solver=None)  # the defaults  # fmt: skip
    diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    mean = (np.pi / 6 * p["diameters"] ** 3).sum() / 0.008**3
    err = conservation(case, p)["alpha"]
    dev = float(np.abs(a / mean - 1).max())
    record(f"b = {factor:g} x domain (absolute)", conservation=err, alpha_min=a.min(),
           alpha_max=a.max(), deviationFromMean=dev)  # fmt: skip
    assert err <= 1e-12
    assert dev <= 1e-6


# --------------------------------------------------------------------- 8. empty cloud, one particle
_EMPTY_DICTS = {
    "default": {},
    "perCellBandwidth": {"perCellBandwidth": True},
    "absolute b": {"absolute": 0.003},
    "explicitEuler": {"smoothing": "explicitEuler", "explicitEulerCoeffs": {"nSteps": 0}},
    "crankNicolson": {"smoothing": "crankNicolson", "crankNicolsonCoeffs": {"nSteps": 2}},
    "diameter max": {"diameter": "max"},
}


def _finite(tree) -> bool:
    if isinstance(tree, dict):
        return all(_finite(v) for v in tree.values())
    if isinstance(tree, list):
        return all(_finite(v) for v in tree)
    return tree is None or not isinstance(tree, float) or math.isfinite(tree)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_empty_cloud_gives_zero_fields(tmp_path: Path, record, nprocs: int) -> None:
    """A cloud of 0 particles (with U and f files): alpha, U and F are written, all zero and
    finite (no NaN from 0/0), the summary counts 0 particles and every number in it is finite
    -- for every dictionary variant (bandwidths, schemes, per-cell D)."""
    box = Box((6, 6, 6), (0.006,) * 3)
    case = box.mesh(tmp_path / "empty")
    zero = np.zeros((0, 3))
    diffagg.write_cloud(case, zero, np.zeros(0), zero, zero)
    variants = _EMPTY_DICTS if nprocs == 1 else {"default": {}}
    for name, entries in variants.items():
        aggregate_dict(case, **entries)
        s = diffagg.run_aggregate(case, nprocs=nprocs)
        values = {f: diffagg.read_field(case, "0", f) for f in (ALPHA, U, F)}
        worst = max(float(np.abs(v).max()) for v in values.values())
        record(f"empty cloud, {name}, {nprocs} rank(s)", conservation=0.0,
               alpha_min=values[ALPHA].min(), alpha_max=values[ALPHA].max(),
               maxAbs=worst)  # fmt: skip
        assert s["particles"] == {"total": 0, "located": 0, "dropped": 0, "droppedVolume": 0,
                                  "search": "lattice", "format": "x", "decomposed": 0,
                                  "handedOn": 0}  # fmt: skip
        for f, v in values.items():
            assert len(v) == box.n_cells, f
            assert np.isfinite(v).all() and not v.any(), f"{name}: {f} not all zero"
        assert alpha_summary(s)["relativeError"] == 0
        assert _finite(s), f"{name}: non-finite number in the summary"


def test_empty_cloud_summary_vectors_are_vectors(tmp_path: Path) -> None:
    """The summary's vector entries (U/F integrals, sums, min, max) are 3-lists, also when
    all their components are equal (here: all zero, for the empty cloud)."""
    case = Box((4, 4, 4), (0.004,) * 3).mesh(tmp_path / "empty")
    zero = np.zeros((0, 3))
    diffagg.write_cloud(case, zero, np.zeros(0), zero, zero)
    aggregate_dict(case)
    s = diffagg.run_aggregate(case)
    u, f = s["fields"][U], s["fields"][F]
    for entry in (u["momentumIntegral"], u["momentumParticleSum"], u["min"], u["max"],
                  f["integral"], f["particleSum"], f["min"], f["max"]):  # fmt: skip
        assert entry == [0, 0, 0]


@pytest.mark.parametrize("nprocs", [1, 2])
def test_one_particle_is_the_discrete_heat_kernel(tmp_path: Path, record, nprocs: int) -> None:
    """One particle in the middle of the box: conservative to 1e-12, eps_s >= 0, equal to the
    independent discrete scheme to 1e-9 and within 25 % (L2) of the exact Gaussian (the PCM
    seeding error alone is 12 % at sigma = 2.8 dx); on 2 ranks (one of them without the
    particle) identical to serial to 1e-10."""
    box = Box((16, 16, 16), (0.016,) * 3)
    case = box.mesh(tmp_path / "one")
    p = {"positions": np.array([[0.0081, 0.0077, 0.0083]]), "diameters": np.array([1e-3]),
         **_vectors(1, 2)}  # fmt: skip
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=4, implicitEulerCoeffs={"nSteps": 8})
    diffagg.run_aggregate(case)
    serial = {f: diffagg.read_field(case, "0", f) for f in (ALPHA, U, F)}
    if nprocs > 1:
        diffagg.run_aggregate(case, nprocs=nprocs)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    ref = gaussian_box(p["positions"], np.pi / 6 * p["diameters"] ** 3, _edges(box),
                       4e-3 / math.sqrt(2))  # fmt: skip
    l2 = _l2(a, ref)
    record(f"one particle, {nprocs} rank(s)", conservation=max(errs.values()), alpha_min=a.min(),
           alpha_max=a.max(), l2Gaussian=l2)  # fmt: skip
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    vp = np.pi / 6 * p["diameters"] ** 3
    discrete = box.smooth(box.pcm(p["positions"], vp), 4e-3**2 / 4, "implicitEuler", 8)
    assert rel_diff(a, discrete) <= 1e-9
    assert l2 <= 0.25
    for f in (ALPHA, U, F):
        assert rel_diff(diffagg.read_field(case, "0", f), serial[f]) <= 1e-10, f


# --------------------------------------------------------------- 11. polydisperse, per-cell D
@pytest.mark.parametrize("nprocs", [1, 2])
def test_polydisperse_ten_to_one_per_cell_bandwidth(tmp_path: Path, record, nprocs: int) -> None:
    """Diameters 0.1 and 1 mm (10:1, equal volume in each class) with perCellBandwidth:
    alpha, momentum and force conservative to 1e-12, eps_s >= 0, the reported b range is
    bandwidth x (volume-weighted mean diameter) over the occupied cells (and the global mean
    elsewhere), and 2 ranks equal serial to 1e-10."""
    box = Box((12, 12, 12), (0.012,) * 3)
    case = box.mesh(tmp_path / "poly")
    big = random_particles(40, 0.0005, 0.0115, 1e-3, seed=12)
    small = random_particles(40000, 0.0, 0.012, 1e-4, seed=13)
    p = {k: np.concatenate([big[k], small[k]]) for k in big}
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=3, perCellBandwidth=True, implicitEulerCoeffs={"nSteps": 8},
                   solver=tight_solver(1e-13))  # fmt: skip
    s = diffagg.run_aggregate(case)
    serial = {f: diffagg.read_field(case, "0", f) for f in (ALPHA, U, F)}
    if nprocs > 1:
        s = diffagg.run_aggregate(case, nprocs=nprocs)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    d = p["diameters"]
    cells = box.owner(p["positions"])
    d4 = np.bincount(cells, d**4, box.n_cells)
    d3 = np.bincount(cells, d**3, box.n_cells)
    local = np.where(d3 > 0, d4 / np.where(d3 > 0, d3, 1), d.mean())
    record(f"polydisperse 10:1, perCellBandwidth, {nprocs} rank(s)",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           bMin=s["bandwidth"].get("bMin"), bMax=s["bandwidth"].get("bMax"))  # fmt: skip
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    assert s["bandwidth"]["bMin"] == pytest.approx(3 * local.min(), rel=1e-10)
    assert s["bandwidth"]["bMax"] == pytest.approx(3 * local.max(), rel=1e-10)
    for f in (ALPHA, U, F):
        assert rel_diff(diffagg.read_field(case, "0", f), serial[f]) <= 1e-10, f
    shutil.rmtree(case / "processor0", ignore_errors=True)


# ----------------------------------------------------------------- 8. memory per particle
def _peak_rss(case: Path) -> float:
    """Peak resident memory (bytes) of one serial diffusionAggregate run, from wait4."""
    env = {**os.environ, **diffagg.apply_foam_environment()}
    with open(case / "log.diffusionAggregate", "wb") as log:
        proc = subprocess.Popen(["diffusionAggregate", "-case", str(case)], stdout=log,
                                stderr=subprocess.STDOUT, env=env)  # fmt: skip
        _, status, usage = os.wait4(proc.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    return usage.ru_maxrss * 1024.0


def test_memory_per_particle_within_the_budget(tmp_path: Path, record) -> None:
    """Reading, locating and aggregating a cloud with U and f stays within the project's
    budget of 200 B per particle of peak memory above the empty cloud (issue 6; the README
    gives the measured 130-190 B: x, d, U, f as doubles are 80 B, the owned copies and the
    location work lists the rest)."""
    case = Box((8, 8, 8), (0.008,) * 3).mesh(tmp_path / "mem")
    aggregate_dict(case, bandwidth=3, implicitEulerCoeffs={"nSteps": 1})
    zero = np.zeros((0, 3))
    diffagg.write_cloud(case, zero, np.zeros(0), zero, zero)
    base = _peak_rss(case)
    n = 1_000_000
    diffagg.write_cloud(case, **random_particles(n, 0.0, 0.008, 1e-4, seed=14))
    per = (_peak_rss(case) - base) / n
    record(f"{n} particles (x, d, U, f), memory", bytesPerParticle=per,
           expectation="peak memory <= 200 B/particle above the empty cloud")  # fmt: skip
    assert per <= 200
