"""OpenFOAM solvers' own clouds: PCM from the host cells the solver tracked equals the solver's θ.

The reference is independent of the code under test: DPMFoam's and MPPICFoam's own continuous
phase fraction ``alpha.air = max(1 - θ, 1 - alphaMax)``, θ the parcel volume
``Σ nParticle π d³/6`` of each cell over its volume. Where ``alpha.air > 1 - alphaMax`` the
aggregation with ``smoothing none; seeding centroid;`` must give θ to the precision
``alpha.air`` is written with, serial and on 2 ranks, read natively (``cloudFormat openfoam``)
and through ``diffagg import`` (file ``cell``).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import TUTORIALS, tutorial_case

DPM = TUTORIALS / "DPMFoam" / "Goldschmidt"
MPPIC = TUTORIALS / "MPPICFoam" / "column"
TIME = "4e-05"
NPROCS = [1, 2]

pytestmark = pytest.mark.skipif(not DPM.is_dir(), reason="openfoam-examples is not installed")


def _tutorial(source: Path, case: Path, solver: str) -> Path:
    """The tutorial run for two steps of 2e-5 s, written at the second."""
    tutorial_case(source, case, end=TIME, write=TIME)
    diffagg.run_application(case, solver)
    return case


@pytest.fixture(scope="module")
def dpmfoam(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _tutorial(DPM, tmp_path_factory.mktemp("dpm") / "Goldschmidt", "DPMFoam")


@pytest.fixture(scope="module")
def mppicfoam(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _tutorial(MPPIC, tmp_path_factory.mktemp("mppic") / "column", "MPPICFoam")


def _alpha_max(case: Path) -> float:
    text = (case / "constant" / "kinematicCloudProperties").read_text()
    return float(text.split("alphaMax", 1)[1].split(";", 1)[0])


def _copy(case: Path, target: Path) -> Path:
    shutil.copytree(case, target, ignore=shutil.ignore_patterns("processor*", "postProcessing"))
    return target


def _pcm_dict(case: Path, cloud: str, cloud_format: str = "auto") -> None:
    diffagg.write_aggregate_dict(
        case,
        cloud=cloud,
        cloudFormat=cloud_format,
        outputs=["alpha"],
        bandwidth=3,
        smoothing="none",
        seeding="centroid",
    )
    diffagg.write_decompose_par_dict(case, 2, divisions=(1, 1, 2))


def _check_theta(case: Path, cloud: str) -> int:
    """PCM = 1 - alpha.air wherever the solver did not clip alpha.air; returns those cells."""
    alpha_air = diffagg.read_field(case, TIME, "alpha.air")
    theta = diffagg.read_field(case, TIME, f"alpha.{cloud}")
    unclipped = alpha_air > 1 - _alpha_max(case)
    binary = b"binary" in (case / TIME / "alpha.air").read_bytes()[:800]
    # the written precision: 8 digits in ASCII; binary doubles, up to summation order (a few
    # ulps of 1 - alpha.air, summed over the parcels of a cell in another order)
    tol = 1e-14 if binary else 1e-7
    err = np.abs(theta - (1 - alpha_air))[unclipped]
    assert err.max() <= tol, (err.max(), int((err > tol).sum()))
    assert np.count_nonzero(theta[unclipped]) > 0
    return int(unclipped.sum())


@pytest.mark.parametrize("nprocs", NPROCS)
def test_dpmfoam_cloud_native_pcm_equals_solver_theta(
    dpmfoam: Path, tmp_path: Path, nprocs: int
) -> None:
    case = _copy(dpmfoam, tmp_path / "case")
    _pcm_dict(case, "kinematicCloud", "openfoam")
    summary = diffagg.run_aggregate(case, nprocs=nprocs, time=TIME)
    assert summary["particles"]["total"] == summary["particles"]["located"] == 24750
    assert summary["particles"]["search"] == "cloud"
    assert _check_theta(case, "kinematicCloud") == 5400


def test_dpmfoam_cloud_in_older_positions_format(dpmfoam: Path, tmp_path: Path) -> None:
    """The pre-v1706 layout: only ``positions`` (binary, "(x y z) celli"), read by OpenFOAM's
    Cloud from the host cell it names."""
    case = _copy(dpmfoam, tmp_path / "case")
    (case / TIME / "lagrangian" / "kinematicCloud" / "coordinates").unlink()
    props = case / TIME / "uniform" / "lagrangian" / "kinematicCloud" / "cloudProperties"
    text = props.read_text()
    assert "geometry        coordinates;" in text
    props.write_text(text.replace("geometry        coordinates;", "geometry        positions;"))
    _pcm_dict(case, "kinematicCloud", "openfoam")
    summary = diffagg.run_aggregate(case, time=TIME)
    assert summary["particles"]["located"] == 24750
    assert _check_theta(case, "kinematicCloud") == 5400


@pytest.mark.parametrize("nprocs", NPROCS)
def test_dpmfoam_cloud_imported_pcm_equals_solver_theta(
    dpmfoam: Path, tmp_path: Path, nprocs: int
) -> None:
    case = _copy(dpmfoam, tmp_path / "case")
    (folder,) = diffagg.import_dem(case / TIME / "lagrangian" / "kinematicCloud", case)
    assert (folder / "cell").is_file()
    _pcm_dict(case, "particles")
    summary = diffagg.run_aggregate(case, nprocs=nprocs, time=TIME)
    assert summary["particles"]["format"] == "x"
    assert summary["particles"]["search"] == "cloud"
    assert _check_theta(case, "particles") == 5400


def test_face_parcels_located_by_position_differ_from_solver_theta(
    dpmfoam: Path, tmp_path: Path
) -> None:
    """Why the host cells are kept: the tutorial's parcels sit on cell faces, and positions
    written with 6 digits put many in the neighbour cell of the one DPMFoam tracked them into."""
    case = _copy(dpmfoam, tmp_path / "case")
    diffagg.import_dem(case / TIME / "lagrangian" / "kinematicCloud", case, cells=False)
    _pcm_dict(case, "particles")
    diffagg.run_aggregate(case, time=TIME)
    theta = diffagg.read_field(case, TIME, "alpha.particles")
    solver = 1 - diffagg.read_field(case, TIME, "alpha.air")
    assert np.count_nonzero(np.abs(theta - solver) > 1e-3) > 1000


@pytest.mark.parametrize("nprocs", NPROCS)
@pytest.mark.parametrize("route", ["native", "import"])
def test_mppicfoam_parcels_pcm_equals_solver_theta(
    mppicfoam: Path, tmp_path: Path, nprocs: int, route: str
) -> None:
    """MPPICFoam's column: 2873 parcels of nParticle = 750 each."""
    case = _copy(mppicfoam, tmp_path / "case")
    cloud_dir = case / TIME / "lagrangian" / "kinematicCloud"
    assert set(diffagg.read_field_list(cloud_dir / "nParticle")) == {750.0}
    if route == "import":
        # one sphere of the parcel's volume per parcel: PCM sees the same volume
        diffagg.import_dem(cloud_dir, case, parcels="volume")
    cloud = "kinematicCloud" if route == "native" else "particles"
    _pcm_dict(case, cloud)
    summary = diffagg.run_aggregate(case, nprocs=nprocs, time=TIME)
    assert summary["particles"]["located"] == 2873
    assert _check_theta(case, cloud) == 40


# Bad input: a clear error naming the file, nothing written -----------------------------------


def _fails(case: Path, nprocs: int, *phrases: str, decompose: bool = False) -> None:
    with pytest.raises(diffagg.FoamError) as info:
        if decompose:
            diffagg.run_aggregate(case, nprocs=nprocs, time=TIME)
        else:
            diffagg.run_application(case, "diffusionAggregate", ["-time", TIME], nprocs=nprocs)
    text = " ".join(str(info.value).split())
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in error:\n{text}"
    assert not list(case.glob("**/alpha.kinematicCloud"))
    assert not list(case.glob("**/alpha.particles"))
    assert not (case / "postProcessing").exists()


def _other_mesh(case: Path, scale: float = 1.0, cells: str | None = None) -> None:
    """Replace the case's mesh by the same blocks scaled, or with another cell count."""
    block = case / "system" / "blockMeshDict"
    text = block.read_text()
    if cells is not None:
        text = text.replace("(2 30 90)", cells)
    assert "scale   0.001;" in text
    block.write_text(text.replace("scale   0.001;", f"scale   {0.001 * scale!r};"))
    diffagg.run_application(case, "blockMesh")


@pytest.mark.parametrize("change", ["cells", "points"])
def test_native_cloud_of_another_mesh(dpmfoam: Path, tmp_path: Path, change: str) -> None:
    case = _copy(dpmfoam, tmp_path / "case")
    assert "(2 30 90)" in (case / "system" / "blockMeshDict").read_text()
    _other_mesh(case, *((1.0, "(2 30 60)") if change == "cells" else (1.001,)))
    _pcm_dict(case, "kinematicCloud", "openfoam")
    _fails(case, 1, f"{TIME}/lagrangian/kinematicCloud/", "written on another mesh")


def test_imported_host_cells_of_another_mesh(dpmfoam: Path, tmp_path: Path) -> None:
    source = _copy(dpmfoam, tmp_path / "source") / TIME / "lagrangian" / "kinematicCloud"
    case = _copy(dpmfoam, tmp_path / "case")
    _other_mesh(case, 1.001)
    shutil.rmtree(case / TIME)
    with pytest.raises(diffagg.ConfigError, match="refer to the mesh of .*--no-cells"):
        diffagg.import_dem(source, case)
    assert not (case / TIME).exists()
    # a cell file left from another mesh is refused by the utility too
    good = _copy(dpmfoam, tmp_path / "good")
    diffagg.import_dem(good / TIME / "lagrangian" / "kinematicCloud", good)
    shutil.copytree(good / TIME, case / TIME)
    _pcm_dict(case, "particles")
    _fails(case, 1, f"{TIME}/lagrangian/particles/cell", "was written for another mesh")


def test_missing_processor_cloud_part(dpmfoam: Path, tmp_path: Path) -> None:
    case = _copy(dpmfoam, tmp_path / "case")
    _pcm_dict(case, "kinematicCloud", "openfoam")
    diffagg.run_application(case, "decomposePar", ["-time", TIME])
    shutil.rmtree(case / "processor1" / TIME / "lagrangian")
    _fails(
        case,
        2,
        "Missing part of the decomposed cloud kinematicCloud",
        f"processor1/{TIME}/lagrangian/kinematicCloud/coordinates",
    )


def test_cloud_decomposed_for_another_number_of_ranks(dpmfoam: Path, tmp_path: Path) -> None:
    three = _copy(dpmfoam, tmp_path / "three")
    diffagg.write_decompose_par_dict(three, 3, divisions=(1, 3, 1))
    diffagg.run_application(three, "decomposePar", ["-time", TIME])
    case = _copy(dpmfoam, tmp_path / "case")
    _pcm_dict(case, "kinematicCloud", "openfoam")
    diffagg.run_application(case, "decomposePar", ["-time", TIME])
    for proc in ("processor0", "processor1"):
        shutil.rmtree(case / proc / TIME / "lagrangian")
        shutil.copytree(three / proc / TIME / "lagrangian", case / proc / TIME / "lagrangian")
    _fails(case, 2, f"/{TIME}/lagrangian/kinematicCloud/", "another mesh or decomposition")
