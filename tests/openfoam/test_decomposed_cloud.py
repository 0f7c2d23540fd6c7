"""Decomposed x clouds: each rank reads its processor part; the results are those of the
undecomposed cloud (the reference: the same particles as one whole cloud that every rank reads,
on the same 2 ranks), every particle owned once, also when it was written to the other rank or
lies on a processor face."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import ALPHA, F, U, aggregate_dict, box_case, random_particles

TIME = "0"


def _decomposed(case: Path, nprocs: int = 2) -> None:
    diffagg.write_decompose_par_dict(case, nprocs, divisions=(nprocs, 1, 1))
    diffagg.run_application(case, "decomposePar", ["-force"])


def _fields(case: Path) -> dict[str, np.ndarray]:
    return {name: diffagg.read_field(case, TIME, name) for name in (ALPHA, U, F)}


def _whole_cloud_reference(case: Path, p: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    diffagg.write_decompose_par_dict(case, 2, divisions=(2, 1, 1))
    diffagg.write_cloud(case, **p)
    summary = diffagg.run_aggregate(case, nprocs=2)
    assert summary["particles"]["located"] == len(p["diameters"])
    reference = _fields(case)
    for name in (ALPHA, U, F):
        (case / TIME / name).unlink()
    (case / "postProcessing").rename(case / "postProcessing.whole")
    for f in (case / TIME / "lagrangian" / "particles").iterdir():
        f.unlink()
    return reference


def _assert_same(case: Path, reference: dict[str, np.ndarray]) -> None:
    for name, ref in reference.items():
        got = diffagg.read_field(case, TIME, name)
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max(), name


@pytest.mark.parametrize("grading", [False, True])
def test_decomposed_cloud_equals_undecomposed(tmp_path: Path, grading: bool) -> None:
    """A lattice box and a graded (octree-searched) one."""
    kw = {"grading": (2.0, 1.0, 1.0)} if grading else {}
    case = box_case(tmp_path / "case", n=(8, 6, 6), **kw)
    aggregate_dict(case)
    p = random_particles(400, 0.0005, 0.0095, 5e-4, seed=3)
    reference = _whole_cloud_reference(case, p)
    _decomposed(case)
    part = diffagg.write_cloud(case, **p, nprocs=2)
    assert part == case / "processor0" / TIME / "lagrangian" / "particles"
    counts = [len(diffagg.read_cloud(case / f"processor{r}")) for r in (0, 1)]
    assert sum(counts) == 400 and min(counts) > 0
    assert not (case / TIME / "lagrangian" / "particles" / "x").exists()
    summary = diffagg.run_aggregate(case, nprocs=2, decompose=False)
    assert summary["particles"]["total"] == summary["particles"]["located"] == 400
    assert len(summary["peakMemoryMB"]) == 2 and min(summary["peakMemoryMB"]) > 10
    _assert_same(case, reference)


@pytest.mark.parametrize("written_to", ["nearest", "rank0", "rank1"])
def test_particle_on_processor_face(tmp_path: Path, written_to: str) -> None:
    """A lattice of particles on the processor face x = 5 mm (on cell faces, edges and
    corners too), written to either rank or split by nearest centre: owned once."""
    case = box_case(tmp_path / "case", n=(10, 10, 10))
    aggregate_dict(case)
    yz = np.linspace(0.0, 0.01, 11)
    grid = np.array([(0.005, y, z) for y in yz for z in yz])
    n = len(grid)
    rng = np.random.default_rng(1)
    p = {
        "positions": grid,
        "diameters": np.full(n, 4e-4),
        "velocities": rng.normal(size=(n, 3)),
        "forces": rng.normal(size=(n, 3)) * 1e-3,
    }
    reference = _whole_cloud_reference(case, p)
    _decomposed(case)
    if written_to == "nearest":
        diffagg.write_cloud(case, **p, nprocs=2)
    else:
        # every particle in one part, the other part empty
        full = 0 if written_to == "rank0" else 1
        for rank in (0, 1):
            part = {k: v if rank == full else v[:0] for k, v in p.items()}
            folder = diffagg.write_cloud(case / f"processor{rank}", **part)
            diffagg.write_field_list(
                folder / "x", part["positions"], "vectorField", header={"nProcs": "2"}
            )
    summary = diffagg.run_aggregate(case, nprocs=2, decompose=False)
    assert summary["particles"]["total"] == summary["particles"]["located"] == n
    assert summary["particles"]["dropped"] == 0
    # written to rank 0, owned by rank 1 (the nudge goes to +x): every particle handed on
    handed = summary["particles"]["handedOn"]
    assert handed == n if written_to == "rank0" else handed < n
    volume = summary["fields"][ALPHA]
    assert abs(volume["integral"] - volume["particleSum"]) <= 1e-12 * volume["particleSum"]
    assert abs(volume["particleSum"] - np.pi / 6 * (4e-4) ** 3 * n) <= 1e-12 * volume["particleSum"]
    _assert_same(case, reference)


def _fails(case: Path, *phrases: str) -> None:
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case, nprocs=2, decompose=False)
    text = " ".join(str(info.value).split())
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in error:\n{text}"
    assert not list(case.glob(f"**/{ALPHA}"))
    assert not (case / "postProcessing").exists()


def test_missing_processor_part(tmp_path: Path) -> None:
    case = box_case(tmp_path / "case", n=(6, 6, 6))
    aggregate_dict(case)
    _decomposed(case)
    diffagg.write_cloud(case, **random_particles(50, 0.001, 0.009, 5e-4), nprocs=2)
    (case / "processor1" / TIME / "lagrangian" / "particles" / "x").unlink()
    _fails(case, "Missing part of the decomposed cloud", "processor1/0/lagrangian/particles/x")


def test_cloud_decomposed_for_another_number_of_ranks(tmp_path: Path) -> None:
    p = random_particles(50, 0.001, 0.009, 5e-4)
    three = box_case(tmp_path / "three", n=(6, 6, 6))
    _decomposed(three, 3)
    with pytest.raises(diffagg.ConfigError, match="decomposed for 3 ranks, not 2"):
        diffagg.write_cloud(three, **p, nprocs=2)
    diffagg.write_cloud(three, **p, nprocs=3)
    case = box_case(tmp_path / "case", n=(6, 6, 6))
    aggregate_dict(case)
    _decomposed(case)
    for r in (0, 1):
        src = three / f"processor{r}" / TIME / "lagrangian"
        (case / f"processor{r}" / TIME / "lagrangian").mkdir(parents=True)
        src.rename(case / f"processor{r}" / TIME / "lagrangian" / "moved")
        (case / f"processor{r}" / TIME / "lagrangian" / "moved" / "particles").rename(
            case / f"processor{r}" / TIME / "lagrangian" / "particles"
        )
    _fails(case, "/0/lagrangian/particles/x", "decomposed for 3 ranks; this run has 2")
