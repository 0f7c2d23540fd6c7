"""Environment, dictionaries, running OpenFOAM programs serial and parallel, the CLI."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import ConfigError, FoamError
from diffagg._runner import fatal_text
from diffagg.cli import main

# ---------------------------------------------------------------------------------- environment


def test_env_file_is_parsed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    project = tmp_path / "OpenFOAM"
    (project / "etc").mkdir(parents=True)
    (project / "etc" / "controlDict").write_text("")
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "openfoam-env.sh").write_text(
        f'# written by Allwmake\nexport WM_PROJECT_DIR="{project}"\n'
        'export WM_PROJECT_VERSION="v1912"\n'
        'export FOAM_TEST="$WM_PROJECT_DIR/x ${WM_PROJECT_VERSION}"\n'
        "export LITERAL='$HOME'\n"
    )
    monkeypatch.delenv("WM_PROJECT_DIR", raising=False)
    monkeypatch.setenv("DIFFAGG_ROOT", str(tmp_path))
    env = diffagg.foam_environment()
    assert env["WM_PROJECT_DIR"] == str(project)
    assert env["FOAM_TEST"] == f"{project}/x v1912"
    assert env["LITERAL"] == "$HOME"
    assert env["WM_MPLIB"]
    if os.geteuid() == 0:
        assert env["OMPI_ALLOW_RUN_AS_ROOT"] == "1"
    assert "WM_PROJECT_DIR" not in os.environ  # foam_environment does not change os.environ


def test_missing_environment_says_run_allwmake(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("WM_PROJECT_DIR", raising=False)
    monkeypatch.setenv("DIFFAGG_ROOT", str(tmp_path))
    with pytest.raises(ConfigError, match="Allwmake"):
        diffagg.foam_environment()


def test_bad_env_file_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "openfoam-env.sh").write_text("source something\n")
    monkeypatch.delenv("WM_PROJECT_DIR", raising=False)
    monkeypatch.setenv("DIFFAGG_ROOT", str(tmp_path))
    with pytest.raises(ConfigError, match=r"openfoam-env.sh:1"):
        diffagg.foam_environment()


# --------------------------------------------------------------------------------- log parsing
PARALLEL_LOG = """\
Create mesh
[1]
[1]
[1] --> FOAM FATAL IO ERROR:
[1] Unknown smoothing model nope
[1]
[1] file: system/diffusionAggregateDict.smoothing at line 3.
[1]
[1] FOAM parallel run exiting
[1]
--------------------------------------------------------------------------
MPI_ABORT was invoked on rank 1
"""


def test_fatal_text_parallel_block() -> None:
    text = fatal_text(PARALLEL_LOG)
    assert text.startswith("--> FOAM FATAL IO ERROR:")
    assert "Unknown smoothing model nope" in text and "[1]" not in text
    assert text.endswith("FOAM parallel run exiting")


def test_fatal_text_without_block_is_the_tail() -> None:
    assert fatal_text("a\nb\nc\n", tail=2) == "b\nc"


def test_failure_carries_openfoam_error(tmp_path: Path, foam_env: dict[str, str]) -> None:
    diffagg.write_control_dict(tmp_path, application="blockMesh")
    with pytest.raises(FoamError) as info:
        diffagg.run_application(tmp_path, "blockMesh")
    err = info.value
    assert err.app == "blockMesh" and err.logfile == tmp_path / "log.blockMesh"
    assert err.fatal_text.startswith("--> FOAM FATAL")
    assert "blockMeshDict" in err.fatal_text
    assert err.logfile.is_file()
    assert not list(tmp_path.glob("*.logfile")) and not list(tmp_path.glob("*.foam"))


def test_missing_program(tmp_path: Path, foam_env: dict[str, str]) -> None:
    with pytest.raises(FoamError, match="not found on PATH"):
        diffagg.run_application(tmp_path, "noSuchFoamProgram")


# -------------------------------------------------------------------------------- dictionaries
def test_format_entries() -> None:
    text = diffagg.format_entries(
        {
            "outputs": ["alpha", "U", "F"],
            "perCellBandwidth": False,
            "bandwidth": 6,
            "alphaMin": 1e-12,
            "implicitEulerCoeffs": {"nSteps": 8},
            "skip": None,
            "laplacian": '"Gauss linear uncorrected"',
        }
    )
    assert "outputs         (alpha U F);" in text
    assert "perCellBandwidth false;" in text and "alphaMin        1e-12;" in text
    assert "implicitEulerCoeffs\n{\n    nSteps          8;\n}" in text
    assert "skip" not in text and 'laplacian       "Gauss linear uncorrected";' in text


def _n_cells(processor: Path) -> int:
    return len(diffagg.read_field_list(processor / "constant" / "polyMesh" / "cellProcAddressing"))


@pytest.mark.parametrize("method", ["simple", "hierarchical", "manual"])
def test_decompositions(tmp_path: Path, foam_env: dict[str, str], method: str) -> None:
    case = diffagg.box_mesh(tmp_path / "c", (6, 2, 2))
    procs = np.r_[np.zeros(20, int), np.ones(4, int)] if method == "manual" else None
    diffagg.write_decompose_par_dict(case, 2, method, cell_decomposition=procs)
    if method == "manual":
        assert diffagg.decomposition_settings(case)["dataFile"] == (
            case / "constant" / "cellDecomposition"
        )
    diffagg.run_application(case, "decomposePar", ["-force"])
    counts = [_n_cells(case / f"processor{i}") for i in range(2)]
    assert counts == ([20, 4] if method == "manual" else [12, 12])


def test_existing_decomposition_keeps_its_method(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = diffagg.box_mesh(tmp_path / "c", (4, 4, 2))
    diffagg.write_decompose_par_dict(case, 4, "hierarchical", divisions=(2, 2, 1))
    diffagg.ensure_decompose_par_dict(case, 2)
    settings = diffagg.decomposition_settings(case)
    assert (settings["n"], settings["method"]) == (2, "hierarchical")
    diffagg.run_application(case, "decomposePar", ["-force"])
    assert [_n_cells(case / f"processor{i}") for i in range(2)] == [16, 16]


# ------------------------------------------------------------------------- serial and parallel
def _laplacian_case(case: Path) -> tuple[Path, np.ndarray]:
    diffagg.box_mesh(case, (8, 6, 1), (8e-3, 6e-3, 1e-3), empty_axes=("z",))
    diffagg.write_control_dict(
        case, application="laplacianFoam", endTime=0.02, deltaT=0.01, writeInterval=2
    )
    volumes = diffagg.cell_volumes(case)
    seed = np.zeros(len(volumes))
    seed[[0, 17, 40]] = [1.0, 2.0, 3.0]  # PCM-style deposits, one at a corner cell
    diffagg.write_vol_field(case / "0" / "T", seed / volumes, dimensions=(0, 0, 0, 1, 0, 0, 0))
    diffagg.write_vol_field(
        case / "0" / "DT", np.full(len(volumes), 1e-4), dimensions=(0, 2, -1, 0, 0, 0, 0)
    )
    return case, seed


def test_laplacian_foam_serial_and_parallel_agree(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """OpenFOAM reads our binary fields; parallel == serial; zero-flux walls conserve sum T V."""
    serial, seed = _laplacian_case(tmp_path / "serial")
    diffagg.run_application(serial, "laplacianFoam")
    volumes = diffagg.cell_volumes(serial)
    t_serial = diffagg.read_field(serial, "0.02", "T")
    assert t_serial @ volumes == pytest.approx(seed.sum(), rel=1e-10)
    parallel, _ = _laplacian_case(tmp_path / "parallel")
    diffagg.write_decompose_par_dict(parallel, 2)
    diffagg.run_application(parallel, "decomposePar", ["-force"])
    diffagg.run_application(parallel, "laplacianFoam", nprocs=2)
    diffagg.run_application(parallel, "reconstructPar", ["-fields", "(T)", "-latestTime"])
    t_parallel = diffagg.read_field(parallel, "0.02", "T")
    np.testing.assert_allclose(t_parallel, t_serial, rtol=0, atol=1e-9 * t_serial.max())


@pytest.mark.parametrize("nprocs", [1, 2])
def test_run_aggregate_plumbing(tmp_path: Path, stub_utility: Path, nprocs: int) -> None:
    """With a stand-in utility: decompose, mpirun, reconstruct put every cell value back."""
    case = diffagg.box_mesh(tmp_path / "c", (5, 4, 3))
    diffagg.write_aggregate_dict(case, cloud="particles", outputs=["alpha", "U", "F"])
    diffagg.write_cloud(case, np.full((1, 3), 0.5), 0.01)
    summary = diffagg.run_aggregate(case, nprocs=nprocs, time="0")
    assert summary["nProcs"] == nprocs
    ids = np.arange(60.0)
    np.testing.assert_array_equal(diffagg.read_field(case, "0", "alpha.particles"), ids)
    np.testing.assert_array_equal(
        diffagg.read_field(case, "0", "U.particles"), np.column_stack([ids, 2 * ids, -ids])
    )
    logs = {p.name for p in case.glob("log.*")}
    expected = {"log.diffusionAggregate"}
    if nprocs > 1:
        expected |= {"log.decomposePar", "log.reconstructPar"}
        assert diffagg.decomposition_settings(case)["n"] == nprocs
    assert expected <= logs


def test_cli_error_is_one_line(
    tmp_path: Path, foam_env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["run", str(tmp_path / "missing")])
    err = capsys.readouterr().err
    assert status == 1
    assert err.startswith("diffagg: error: ") and err.count("\n") == 1
    assert "Traceback" not in err
