"""The ``diffagg`` subcommands: --help, success paths, one-line errors, nothing written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg.cli import main

DATA = Path(__file__).parent / "data"
COMMANDS = ["mesh", "scene", "import", "init", "run", "check", "plot", "demo", "bench"]


@pytest.mark.parametrize("command", COMMANDS)
def test_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert f"usage: diffagg {command}" in capsys.readouterr().out


def _one_line_error(capsys: pytest.CaptureFixture[str], status: int, text: str) -> None:
    err = capsys.readouterr().err
    assert status == 1
    assert err.startswith("diffagg: error: ") and err.count("\n") == 1, err
    assert text in err and "Traceback" not in err


def test_scene_run_check_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "s"
    args = ["scene", str(case), "--mesh", "2d", "--cloud", "lattice", "--cells", "6"]
    assert main([*args, "--run", "--np", "2"]) == 0
    out = capsys.readouterr().out
    assert "checkMesh OK" in out and "36 particles" in out and out.rstrip().endswith("PASS")
    assert main(["check", str(case), "--np", "2", "--lattice", "--mesh"]) == 0
    out = capsys.readouterr().out
    assert "PASS  serial vs 2 ranks: alpha.particles" in out
    assert "PASS  serial vs 2 ranks: alpha*U.particles" in out
    assert "PASS  lattice uniformity" in out and "FAIL" not in out
    assert main(["check", str(case), "--packing-limit", "0.01"]) == 1
    assert "FAIL  boundedness" in capsys.readouterr().out
    png = tmp_path / "a.png"
    assert main(["plot", str(case), "--out", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    line = ["--line", "0,0.005,0.0008", "0.01,0.005,0.0008", "--out", str(tmp_path / "p.png")]
    assert main(["plot", str(case), *line]) == 0
    assert (tmp_path / "p.png").is_file()


def test_import_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = diffagg.box_mesh(tmp_path / "box", (6, 6, 6), (0.012,) * 3)
    dump = DATA / "liggghts" / "dump.settle"
    assert main(["import", str(case), str(dump), "--dt", "1e-5"]) == 0
    out = capsys.readouterr().out
    assert "imported 4 snapshot(s)" in out and "0.003/lagrangian/particles: 216 particles" in out
    snap = diffagg.read_dem(dump)[3]
    np.testing.assert_array_equal(diffagg.read_cloud(case, "0.003").positions, snap.positions)


def test_import_bad_dump_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = diffagg.box_mesh(tmp_path / "box", (2, 2, 2), (0.012,) * 3)
    before = sorted(p.name for p in case.rglob("*"))
    bad = tmp_path / "bad.dump"
    bad.write_text(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id x y z\n1 0.005 0.005 0.005\n"
    )
    _one_line_error(capsys, main(["import", str(case), str(bad)]), "missing column radius")
    _one_line_error(capsys, main(["import", str(case), str(bad), "--units", "lj"]), "unknown units")
    assert sorted(p.name for p in case.rglob("*")) == before


def test_missing_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nowhere"
    for command in (["run"], ["check"], ["plot"], ["run", "--np", "2"]):
        _one_line_error(capsys, main([*command, str(missing)]), "does not exist")
    assert not missing.exists()


def test_more_ranks_than_cells(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = diffagg.box_mesh(tmp_path / "tiny", (2, 1, 1))
    _one_line_error(capsys, main(["run", str(case), "--np", "3"]), "more ranks than cells")
    assert not (case / "system" / "decomposeParDict").exists()


def test_mesh_failing_checkmesh(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = diffagg.box_mesh(tmp_path / "bad", (3, 3, 3))
    points_file = case / "constant" / "polyMesh" / "points"
    points = diffagg.read_field_list(points_file)
    inner = np.flatnonzero(np.all(np.abs(points - 0.5) < 0.2, axis=1))[0]
    points[inner] += (0.9, 0.9, 0.9)  # drag an inner vertex through its neighbours
    diffagg.write_field_list(points_file, points, "vectorField", "points")
    _one_line_error(capsys, main(["run", str(case), "--check-mesh"]), "checkMesh failed")
    assert main(["check", str(case), "--mesh"]) == 1
    assert "FAIL  checkMesh" in capsys.readouterr().out


def test_scene_refuses_non_empty_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "keep.txt").write_text("mine")
    _one_line_error(capsys, main(["scene", str(tmp_path / "used")]), "not empty")
    assert sorted(p.name for p in (tmp_path / "used").iterdir()) == ["keep.txt"]
