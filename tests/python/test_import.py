"""DEM data into a case (``import_dem``), then through the utility with conservation.

The particle sums come from the source files (read independently of the case), the cell
integrals from OpenFOAM's own cell volumes.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import ConfigError, ReadError

DATA = Path(__file__).parent / "data"
DUMP = DATA / "liggghts" / "dump.settle"
#: the sample is a settling run: its fx fy fz stand in for a fluid force here
FORCES = ("fx", "fy", "fz")
GOLDSCHMIDT = Path("/usr/share/doc/openfoam-examples/examples/lagrangian/DPMFoam/Goldschmidt")
NPROCS = [1, 2]


def _aggregate_dict(case: Path, bandwidth: float = 3.0) -> None:
    """Tight solver; ``alphaMin`` tiny so that alpha U carries all the momentum of sparse
    clouds (cells below alphaMin get U = 0: their share, ~1e-11 here, would be lost)."""
    diffagg.write_aggregate_dict(
        case,
        cloud="particles",
        alphaMin=1e-300,
        bandwidth=bandwidth,
        smoothing="implicitEuler",
        implicitEulerCoeffs={"nSteps": 4},
        solver={"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-14, "relTol": 0},
    )


def _settle_box(case: Path) -> Path:
    """The LIGGGHTS sample's 12 mm box, 2 mm cells (one bead per cell at step 0)."""
    diffagg.box_mesh(case, (6, 6, 6), (0.012,) * 3)
    _aggregate_dict(case)
    return case


def _listing(case: Path) -> set[str]:
    return {str(p.relative_to(case)) for p in case.rglob("*")}


@pytest.mark.parametrize("nprocs", NPROCS)
def test_liggghts_dump_imports_and_conserves(tmp_path: Path, nprocs: int) -> None:
    case = _settle_box(tmp_path / "box")
    written = diffagg.import_dem(DUMP, case, dt=1e-5, forces=FORCES)
    assert [p.parent.parent.name for p in written] == ["0", "0.001", "0.002", "0.003"]
    snaps = diffagg.read_dem(DUMP, forces=FORCES)
    summary = diffagg.run_aggregate(case, nprocs=nprocs)
    assert summary["particles"]["located"] == 216
    for folder, snap in zip(written, snaps):
        time = folder.parent.parent.name
        results = diffagg.check_conservation(case, time, particles=snap)
        assert [r.name for r in results] == [
            "volume conservation",
            "momentum conservation",
            "force conservation",
        ]
        for result in results:
            assert result.passed, result
        assert results[0].details["sum V_p"] == pytest.approx(216 * np.pi * 0.0015**3 / 6, 1e-14)


def test_series_of_files_by_pattern(tmp_path: Path) -> None:
    case = _settle_box(tmp_path / "box")
    snaps = diffagg.read_dem(DUMP, forces=FORCES)
    for snap in snaps:
        diffagg.write_dem(tmp_path / f"dump.{snap.step}.liggghts", snap)
    written = diffagg.import_dem(str(tmp_path / "dump.*.liggghts"), case, forces=FORCES)
    assert [p.parent.parent.name for p in written] == ["0", "100", "200", "300"]
    cloud = diffagg.read_cloud(case, "300")
    np.testing.assert_array_equal(cloud.positions, snaps[3].positions)
    np.testing.assert_array_equal(cloud.forces, snaps[3].forces)


def test_explicit_times_and_mismatch(tmp_path: Path) -> None:
    case = _settle_box(tmp_path / "box")
    with pytest.raises(ConfigError, match="4 snapshots"):
        diffagg.import_dem(DUMP, case, time="0")
    written = diffagg.import_dem(DUMP, case, time=["1", "2", "3", "4"])
    assert [p.parent.parent.name for p in written] == ["1", "2", "3", "4"]


@pytest.mark.parametrize(
    "problem",
    ["missing-column", "unknown-units", "zero-atoms", "outside-mesh", "no-case", "no-file"],
)
def test_bad_input_writes_nothing(tmp_path: Path, problem: str) -> None:
    case = _settle_box(tmp_path / "box")
    before = _listing(case)
    good = DUMP.read_text()
    bad = tmp_path / "bad.dump"
    source: Path = bad
    target = case
    options: dict = {}
    if problem == "missing-column":  # the second snapshot lost its radius column
        parts = good.split("ITEM: TIMESTEP")
        parts[2] = parts[2].replace(" radius", "").replace(" 0.00075 \n", " \n")
        bad.write_text("ITEM: TIMESTEP".join(parts))
        error, message = ReadError, "missing column radius or diameter"
    elif problem == "unknown-units":
        bad.write_text(good)
        options, error, message = {"units": "parsec"}, ReadError, "unknown units"
    elif problem == "zero-atoms":
        bad.write_text(
            good + "ITEM: TIMESTEP\n400\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n"
            "0 0.012\n0 0.012\n0 0.012\nITEM: ATOMS id type x y z vx vy vz fx fy fz radius\n"
        )
        error, message = ReadError, "step 400: zero atoms"
    elif problem == "outside-mesh":  # a dump in millimetres, read as SI
        snap = diffagg.read_dem(DUMP)[0]
        mm = diffagg.Snapshot(1e3 * snap.positions, 1e3 * snap.diameters, step=0)
        diffagg.write_dem(bad, mm)
        error, message = ConfigError, "216 of 216 particles lie outside the mesh"
    elif problem == "no-case":
        bad.write_text(good)
        target, error, message = tmp_path / "nowhere", ConfigError, "does not exist"
    else:
        source, error, message = tmp_path / "missing.dump", ReadError, "no such file"
    with pytest.raises(error, match=message) as info:
        diffagg.import_dem(source, target, **options)
    if error is ReadError:
        assert str(source) in str(info.value)
    assert _listing(case) == before
    assert not (tmp_path / "nowhere").exists()


def _goldschmidt_case(case: Path) -> Path:
    """The Goldschmidt tutorial's mesh (2 x 30 x 90, walls and symmetry), from its
    blockMeshDict; decomposed along z (all small-sample parcels share one x)."""
    (case / "system").mkdir(parents=True)
    shutil.copy(DATA / "goldschmidt" / "system" / "blockMeshDict", case / "system")
    (case / "constant").mkdir()
    diffagg.write_control_dict(case)
    diffagg.write_fv_schemes(case)
    diffagg.write_fv_solution(case)
    diffagg.run_application(case, "blockMesh")
    diffagg.write_decompose_par_dict(case, 2, divisions=(1, 1, 2))
    _aggregate_dict(case)
    return case


@pytest.mark.parametrize("nprocs", NPROCS)
def test_dpmfoam_cloud_imports_and_conserves(tmp_path: Path, nprocs: int) -> None:
    case = _goldschmidt_case(tmp_path / "gold")
    (folder,) = diffagg.import_dem(DATA / "dpmfoam_binary", case)
    assert folder == case / "4e-05" / "lagrangian" / "particles"
    summary = diffagg.run_aggregate(case, nprocs=nprocs, time="4e-05")
    assert summary["particles"]["located"] == 40
    (snap,) = diffagg.read_dem(DATA / "dpmfoam_ascii")  # the independent (ASCII) twin
    for result in diffagg.check_conservation(case, "4e-05"):
        assert result.passed, result
    (volume,) = diffagg.check_conservation(case, "4e-05", particles=snap, tolerance=1e-12)[:1]
    assert volume.passed  # same diameters, so the ASCII twin's volume sum agrees exactly


@pytest.mark.skipif(not GOLDSCHMIDT.is_dir(), reason="openfoam-examples is not installed")
def test_goldschmidt_tutorial_injection_imports_and_conserves(tmp_path: Path) -> None:
    """The whole tutorial: DPMFoam injects its 24 750 parcels; one step later, import them."""
    case = tmp_path / "Goldschmidt"
    shutil.copytree(GOLDSCHMIDT, case)
    positions = case / "constant" / "kinematicCloudPositions.gz"
    if positions.is_file():
        import gzip

        (case / "constant" / "kinematicCloudPositions").write_bytes(
            gzip.decompress(positions.read_bytes())
        )
        positions.unlink()
    control = (case / "system" / "controlDict").read_text()
    control = control.replace("endTime         5;", "endTime         2e-05;")
    control = control.replace("writeInterval   0.01;", "writeInterval   2e-05;")
    (case / "system" / "controlDict").write_text(control)
    diffagg.run_application(case, "blockMesh")
    diffagg.run_application(case, "DPMFoam")
    (folder,) = diffagg.import_dem(case, case, source_cloud="kinematicCloud")
    assert folder.parent.parent.name == "2e-05"
    _aggregate_dict(case)
    diffagg.write_decompose_par_dict(case, 2, divisions=(1, 2, 1))
    for nprocs in NPROCS:
        summary = diffagg.run_aggregate(case, nprocs=nprocs, time="2e-05")
        assert summary["particles"]["located"] == 24750
        for result in diffagg.check_conservation(case, "2e-05", tolerance=1e-12):
            assert result.passed, result
