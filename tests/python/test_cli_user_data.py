"""A user's own DEM data, end to end with the ``diffagg`` command only, run from another folder
with relative paths: a LAMMPS dump written here in LAMMPS's own format, a box or tet mesh of the
bed's shape, the default dictionary, serial and 2 ranks, the checks, a figure.

The reference is independent of the code under test: the particle volumes and fluid forces
computed here from the dump's own columns, against the cell integrals of the fields written.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import diffagg
import diffagg.cli

LENGTHS = (0.012, 0.03, 0.006)
CELLS = (6, 15, 3)
STEPS = (1000, 2000)
DT = 1e-5
RADIUS = 5e-4


def diffagg_cli(cwd: Path, *args: str, ok: bool = True) -> subprocess.CompletedProcess[str]:
    """``python3 -m diffagg ARGS`` in ``cwd``, as a user types it."""
    result = subprocess.run(
        [sys.executable, "-m", "diffagg", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        env={**os.environ, "PWD": str(cwd)},
        check=False,
    )
    if ok:
        assert result.returncode == 0, (args, result.stdout, result.stderr)
    return result


def write_lammps_dump(path: Path, seed: int = 3) -> dict[int, dict[str, np.ndarray]]:
    """Two snapshots of a ``dump custom`` with LAMMPS's headers, ``radius``, a column order of
    its own, the total force ``fx fy fz`` and a drag fix's ``f_drag[1..3]``; returns the
    columns of each step."""
    rng = np.random.default_rng(seed)
    n = 150
    lo = np.full(3, RADIUS)
    hi = np.array(LENGTHS) - RADIUS
    columns = ["id", "type", "radius", "vx", "x", "f_drag[2]", "vy", "y", "fz", "fx", "fy"]
    columns += ["z", "f_drag[1]", "vz", "f_drag[3]"]
    text = []
    data = {}
    for step in STEPS:
        values = {
            "id": np.arange(1, n + 1),
            "type": np.ones(n, dtype=int),
            "radius": np.full(n, RADIUS) * rng.uniform(0.8, 1.0, n),
        }
        xyz = rng.uniform(lo, hi, (n, 3))
        for i, axis in enumerate("xyz"):
            values[axis] = xyz[:, i]
            values[f"v{axis}"] = rng.normal(0, 0.01, n)
            values[f"f{axis}"] = rng.normal(0, 1e-4, n) - (9.81e-5 if axis == "y" else 0)
            values[f"f_drag[{i + 1}]"] = rng.normal(0, 1e-5, n)
        data[step] = values
        text.append(
            f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp ff pp\n"
            + "".join(f"0.0 {length!r}\n" for length in LENGTHS)
            + "ITEM: ATOMS "
            + " ".join(columns)
            + "\n"
            + "".join(
                " ".join(
                    repr(float(values[c][k])) if c not in ("id", "type") else str(int(values[c][k]))
                    for c in columns
                )
                + "\n"
                for k in range(n)
            )
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(text))
    return data


# the run on 1 rank on the box and on 2 on the tet mesh; check --np 2 runs both again
@pytest.mark.parametrize(("kind", "nprocs"), [("box", 1), ("tet", 2)])
def test_lammps_dump_to_checked_field_from_the_command_line(
    tmp_path: Path, kind: str, nprocs: int
) -> None:
    data = write_lammps_dump(tmp_path / "data" / "bed.dump")
    here = tmp_path / "elsewhere"
    here.mkdir()
    case = "../runs/bed"
    mesh = ["mesh", case, "--kind", kind, "--lengths", *map(str, LENGTHS)]
    mesh += ["--cells", *map(str, CELLS)]
    if kind == "box":
        mesh += ["--patches", "wall", "wall", "cyclic"]
    out = diffagg_cli(here, *mesh).stdout
    assert "checkMesh OK" in out
    out = diffagg_cli(
        here,
        "import",
        case,
        "../data/bed.dump",
        "--dt",
        str(DT),
        "--fluid-force",
        "f_drag[1]",
        "f_drag[2]",
        "f_drag[3]",
    ).stdout
    assert "forces <- f_drag[1] f_drag[2] f_drag[3] (named as the fluid force)" in out
    assert "diameters <- 2 * radius" in out and "imported 2 snapshot(s)" in out
    root = tmp_path / "runs" / "bed"
    assert not (root / "system" / "diffusionAggregateDict").exists()
    run = diffagg_cli(here, "run", case, "--np", str(nprocs))
    assert "wrote the defaults there (bandwidth 6 d_p relative" in run.stderr
    assert (root / "system" / "diffusionAggregateDict").is_file()
    check = diffagg_cli(here, "check", case, "--np", "2")
    assert "time 0.02 (the latest with the cloud particles" in check.stderr
    assert "PASS  serial vs 2 ranks: alpha.particles" in check.stdout
    assert "PASS  force conservation" in check.stdout
    assert check.stdout.rstrip().endswith("PASS"), check.stdout
    # the cell integrals against the dump's own columns, at both times
    volumes = diffagg.cell_volumes(root)
    for step in STEPS:
        time = f"{step * DT:g}"
        columns = data[step]
        solid = (4 / 3 * np.pi * columns["radius"] ** 3).sum()
        alpha = diffagg.read_field(root, time, "alpha.particles")
        assert alpha @ volumes == pytest.approx(solid, rel=1e-12)
        assert alpha.min() >= 0 and alpha.max() < 0.64
        drag = np.column_stack([columns[f"f_drag[{i}]"] for i in (1, 2, 3)]).sum(axis=0)
        force = volumes @ diffagg.read_field(root, time, "F.particles")
        scale = np.abs(np.column_stack([columns[f"f_drag[{i}]"] for i in (1, 2, 3)])).sum()
        np.testing.assert_allclose(-force, drag, rtol=0, atol=1e-12 * scale)
    out = diffagg_cli(here, "plot", case, "--out", "bed.png").stdout
    assert "wrote bed.png" in out and (here / "bed.png").read_bytes()[:4] == b"\x89PNG"


def test_dump_total_force_is_not_the_fluid_force(tmp_path: Path) -> None:
    write_lammps_dump(tmp_path / "bed.dump")
    diffagg_cli(tmp_path, "mesh", "bed", "--lengths", *map(str, LENGTHS), "--cells", "3", "5", "2")
    out = diffagg_cli(tmp_path, "import", "bed", "bed.dump", "--dt", str(DT)).stdout
    assert "forces <- not read (fx fy fz are LAMMPS' total force" in out
    assert "positions <- x y z" in out and "velocities <- vx vy vz" in out
    assert not (tmp_path / "bed" / "0.02" / "lagrangian" / "particles" / "f").exists()
    assert (tmp_path / "bed" / "0.02" / "lagrangian" / "particles" / "U").is_file()


def test_latest_time_default_and_missing_field(tmp_path: Path) -> None:
    write_lammps_dump(tmp_path / "bed.dump")
    diffagg_cli(tmp_path, "mesh", "bed", "--lengths", *map(str, LENGTHS), "--cells", "3", "5", "2")
    diffagg_cli(tmp_path, "import", "bed", "bed.dump", "--dt", str(DT))
    # no field yet: the error says which time and what is there
    err = diffagg_cli(tmp_path, "check", "bed", ok=False)
    assert err.returncode == 1
    assert "no field alpha.particles at any time with the cloud 'particles'" in err.stderr
    diffagg_cli(tmp_path, "run", "bed", "--time", "0.01")
    # only 0.01 has alpha: that is the latest with cloud and field
    check = diffagg_cli(tmp_path, "check", "bed")
    assert "time 0.01 (the latest with the cloud particles and alpha.particles" in check.stderr
    diffagg_cli(tmp_path, "run", "bed")
    check = diffagg_cli(tmp_path, "check", "bed")
    assert "time 0.02 (the latest" in check.stderr and "others: 0.01" in check.stderr
    bad = diffagg_cli(tmp_path, "plot", "bed", "--field", "alpha.particle", ok=False)
    assert bad.returncode == 1
    assert "no field alpha.particle" in bad.stderr
    assert "fields at 0.02: U.particles alpha.particles" in bad.stderr, bad.stderr
    empty = tmp_path / "empty"
    diffagg.box_mesh(empty, (2, 2, 2), (1.0, 1.0, 1.0))
    err = diffagg_cli(tmp_path, "check", "empty", ok=False).stderr
    assert "no time folder holds the cloud 'particles'" in err and "time folders: 0" in err


def test_init_writes_every_key_commented(tmp_path: Path) -> None:
    diffagg.box_mesh(tmp_path / "c", (2, 2, 2), (1.0, 1.0, 1.0))
    out = diffagg_cli(tmp_path, "init", "c", "--smoothing", "chebyshev").stdout
    assert "wrote c/system/diffusionAggregateDict" in out
    text = (tmp_path / "c" / "system" / "diffusionAggregateDict").read_text()
    for key in diffagg.AggregateSettings.key_names():
        if not key.endswith("Coeffs") and key not in ("outputs", "interpolation"):
            assert f"\n{key} " in text or f"\n{key}\n" in text, key
    assert "// bandwidth: smoothing bandwidth b" in text and "[default 6.0]" in text
    assert "chebyshevCoeffs\n{\n    tolerance       0.001;" in text
    again = diffagg_cli(tmp_path, "init", "c", ok=False)
    assert again.returncode == 1 and "exists (use --force" in again.stderr
    parsed = diffagg.AggregateSettings.from_entries({"smoothing": "chebyshev"}).full()
    assert parsed.coeffs["chebyshev"]["maxStages"] == 100000


def test_python_writer_refuses_unknown_keys(tmp_path: Path) -> None:
    with pytest.raises(diffagg.ConfigError, match=r"unknown key 'seedng'.*did you mean 'seeding'"):
        diffagg.write_aggregate_dict(tmp_path, bandwidth=6, seedng="centroid")
    with pytest.raises(
        diffagg.ConfigError, match=r"unknown key 'tolerence' in chebyshevCoeffs.*'tolerance'"
    ):
        diffagg.write_aggregate_dict(tmp_path, bandwidth=6, chebyshevCoeffs={"tolerence": 1e-6})
    assert not (tmp_path / "system").exists()


def test_usage_errors_suggest_the_option(tmp_path: Path) -> None:
    bad = diffagg_cli(tmp_path, "run", "c", "--nproc", "2", ok=False)
    assert bad.returncode == 2
    assert "unrecognized arguments: --nproc 2 (did you mean --np?)" in bad.stderr
    assert bad.stderr.count("\n") == 2
    late = diffagg_cli(tmp_path, "check", "nowhere", "--debug", ok=False)
    assert "Traceback" in late.stderr


@pytest.mark.parametrize("kind", list(diffagg.MESHES))
def test_scene_every_mesh_with_relative_paths(tmp_path: Path, kind: str) -> None:
    here = tmp_path / "elsewhere"
    here.mkdir()
    case = f"../cases/{kind}"
    out = diffagg_cli(here, "scene", case, "--mesh", kind, "--cells", "4", "--run").stdout
    assert "checkMesh OK" in out and out.rstrip().endswith("PASS")  # run and checked
    if kind in ("box", "tri", "tet", "poly"):
        diffagg_cli(here, "plot", case, "--out", f"{kind}.png")
        assert (here / f"{kind}.png").is_file()
    assert not any(p.name.startswith("log.") for p in here.iterdir())


def test_scene_box_per_axis(tmp_path: Path) -> None:
    out = diffagg_cli(
        tmp_path,
        "scene",
        "b",
        "--lengths",
        "0.004",
        "0.012",
        "0.002",
        "--cells",
        "2",
        "6",
        "1",
        "--patches",
        "cyclic",
        "wall",
        "wall",
    ).stdout
    assert "(12 cells, checkMesh OK)" in out
    boundary = (tmp_path / "b" / "constant" / "polyMesh" / "boundary").read_text()
    assert "cyclic" in boundary
    points = diffagg.read_field_list(tmp_path / "b" / "constant" / "polyMesh" / "points")
    np.testing.assert_allclose(points.max(axis=0), [0.004, 0.012, 0.002])
    tet = diffagg_cli(tmp_path, "mesh", "t", "--kind", "tet", "--lengths", "1", "2", "0.5")
    assert "tet" in tet.stdout
    points = diffagg.read_field_list(tmp_path / "t" / "constant" / "polyMesh" / "points")
    np.testing.assert_allclose(points.max(axis=0) - points.min(axis=0), [1, 2, 0.5])
    wrong = diffagg_cli(tmp_path, "mesh", "w", "--cells", "2", "3", ok=False)
    assert "--cells takes one value or three" in wrong.stderr


def test_bench_writes_into_the_current_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``diffagg bench`` writes ./diffagg-bench, not the checkout's docs/ (only with --docs);
    the measuring itself is replaced here (the benchmark takes minutes: cases/ and docs/)."""
    from diffagg.bench import cli as bench_cli

    written: list[Path] = []
    monkeypatch.setenv("DIFFAGG_BENCH_CHILD", "1")
    monkeypatch.setattr(
        bench_cli, "run", lambda args: {"rows": [], "targets": [], "quick": True, "work": "w"}
    )
    monkeypatch.setattr(bench_cli, "markdown_table", lambda rows: "")
    monkeypatch.setattr(bench_cli, "targets_table", lambda targets: "")
    monkeypatch.setattr(
        bench_cli, "write_docs", lambda result, out, command: written.append(out) or out / "b.md"
    )
    monkeypatch.chdir(tmp_path)
    assert diffagg.cli.main(["bench", "--quick", "--work", "w"]) == 0
    assert written == [Path("diffagg-bench")]
    assert diffagg.cli.main(["bench", "--quick", "--work", "w", "--out", "mine"]) == 0
    assert written[-1] == Path("mine")
    assert diffagg.cli.main(["bench", "--quick", "--work", "w", "--docs"]) == 0
    assert written[-1] == Path(bench_cli.__file__).resolve().parents[3] / "docs"
    with pytest.raises(SystemExit):
        diffagg.cli.main(["bench", "--docs", "--out", "x"])


def test_gmsh_meshes_with_a_relative_case(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """gmshToFoam runs inside the case: a relative case path once named the wrong file."""
    monkeypatch.chdir(tmp_path)
    diffagg.tet_mesh("rel/tet", (1.0, 2.0, 1.0), 0.5)
    diffagg.triangle_prism_mesh("rel/tri", (1.0, 1.0), 0.5)
    assert diffagg.mesh_cell_count("rel/tet") > 10 and diffagg.mesh_cell_count("rel/tri") > 4
