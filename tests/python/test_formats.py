"""DEM readers: LIGGGHTS/LAMMPS dumps, OpenFOAM clouds (DPMFoam), CSV, NPZ; bad input.

References are the files' own text (the dumps' numbers, the committed DPMFoam cloud in ASCII
against its binary twin) and hand-computed conversions, never the reader's own output alone.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import ReadError
from diffagg.formats import openfoam_cloud

DATA = Path(__file__).parent / "data"
DUMP = DATA / "liggghts" / "dump.settle"


def _table(path: Path, step_index: int) -> np.ndarray:
    """The atom table of one snapshot, parsed here with plain string splitting."""
    lines = path.read_text().splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")]
    n = int(lines[starts[step_index] - 5])
    return np.array([line.split() for line in lines[starts[step_index] + 1 :][:n]], dtype=float)


def test_liggghts_dump_columns_by_name() -> None:
    snaps = diffagg.read_dem(DUMP, forces=("fx", "fy", "fz"))
    assert [s.step for s in snaps] == [0, 100, 200, 300]
    assert all(s.time is None for s in snaps)
    assert [s.time_name for s in snaps] == ["0", "100", "200", "300"]
    table = _table(DUMP, 2)  # id type x y z vx vy vz fx fy fz radius
    snap = snaps[2]
    np.testing.assert_array_equal(snap.ids, table[:, 0].astype(int))
    np.testing.assert_array_equal(snap.positions, table[:, 2:5])
    np.testing.assert_array_equal(snap.velocities, table[:, 5:8])
    np.testing.assert_array_equal(snap.forces, table[:, 8:11])
    np.testing.assert_array_equal(snap.diameters, 2 * table[:, 11])
    assert len(snap) == 216 and snap.source == DUMP


def test_dump_force_columns_are_read_only_when_named(tmp_path: Path) -> None:
    """fx fy fz are LAMMPS' total force on an atom, not the fluid's: not F unless named."""
    (plain,) = diffagg.read_dem(DUMP)[:1]
    assert plain.forces is None
    assert plain.columns["forces"].startswith("not read (fx fy fz are LAMMPS' total force")
    assert plain.columns["diameters"] == "2 * radius"
    assert plain.columns["positions"] == "x y z"
    # a fix's columns, in an order of the dump's own
    path = tmp_path / "drag.dump"
    path.write_text(
        "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n"
        "0 1\n0 1\n0 1\nITEM: ATOMS f_drag[3] radius z id fx f_drag[1] y x fy f_drag[2] fz\n"
        "3.0 0.1 0.5 1 9 1.0 0.4 0.3 9 2.0 9\n"
        "6.0 0.2 0.6 2 9 4.0 0.5 0.2 9 5.0 9\n"
    )
    (snap,) = diffagg.read_dem(path, forces=("f_drag[1]", "f_drag[2]", "f_drag[3]"))
    np.testing.assert_array_equal(snap.forces, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    np.testing.assert_array_equal(snap.positions, [[0.3, 0.4, 0.5], [0.2, 0.5, 0.6]])
    np.testing.assert_array_equal(snap.diameters, [0.2, 0.4])
    assert snap.columns["forces"] == "f_drag[1] f_drag[2] f_drag[3] (named as the fluid force)"
    with pytest.raises(ReadError, match=r"missing column\(s\) f_dragg\[1\]"):
        diffagg.read_dem(path, forces=("f_dragg[1]", "f_drag[2]", "f_drag[3]"))


def test_liggghts_dt_gives_times() -> None:
    snaps = diffagg.read_dem(DUMP, dt=1e-5)
    assert [s.time_name for s in snaps] == ["0", "0.001", "0.002", "0.003"]


@pytest.mark.skipif(shutil.which("liggghts") is None, reason="LIGGGHTS is not installed")
def test_liggghts_run_reproduces_committed_dump(tmp_path: Path) -> None:
    shutil.copy(DATA / "liggghts" / "in.settle", tmp_path)
    subprocess.run(
        ["liggghts", "-in", "in.settle", "-log", "log.liggghts", "-echo", "none"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
    )
    fresh = diffagg.read_dem(tmp_path / "dump.settle")
    committed = diffagg.read_dem(DUMP)
    assert len(fresh) == len(committed)
    for a, b in zip(fresh, committed):
        np.testing.assert_allclose(a.positions, b.positions, rtol=1e-5, atol=1e-9)


LAMMPS_TRICLINIC = """\
ITEM: UNITS
cgs
ITEM: TIME
0.5
ITEM: TIMESTEP
50
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS xy xz yz pp pp pp
0.0 12.0 2.0
0.0 10.0 0.0
0.0 10.0 0.0
ITEM: ATOMS id xs ys zs diameter vx vy vz
7 0.5 0.5 0.5 0.2 1 2 3
9 0.0 1.0 0.25 0.4 0 0 -1
"""


def test_lammps_scaled_triclinic_cgs(tmp_path: Path) -> None:
    path = tmp_path / "box.lammpstrj"
    path.write_text(LAMMPS_TRICLINIC)
    (snap,) = diffagg.read_dem(path)
    # xlo = 0 - min(0, 2, 0, 2) = 0, xhi = 12 - max(0, 2, 0, 2) = 10: lx = 10, xy = 2
    # x = xlo + xs lx + ys xy + zs xz (cm), then to m
    expected = np.array([[5.0 + 1.0, 5.0, 5.0], [0.0 + 2.0, 10.0, 2.5]]) * 1e-2
    np.testing.assert_allclose(snap.positions, expected, rtol=1e-15)
    np.testing.assert_allclose(snap.diameters, [0.002, 0.004])
    np.testing.assert_allclose(snap.velocities, [[0.01, 0.02, 0.03], [0, 0, -0.01]])
    assert snap.forces is None
    assert snap.time == 0.5 and snap.step == 50 and list(snap.ids) == [7, 9]


def test_dump_round_trip_and_constant_diameter(tmp_path: Path) -> None:
    snaps = diffagg.read_dem(DUMP)
    path = diffagg.write_dem(tmp_path / "copy.dump", snaps[1:3])
    again = diffagg.read_dem(path)
    assert [s.step for s in again] == [100, 200]
    np.testing.assert_array_equal(again[1].positions, snaps[2].positions)
    text = "ITEM: TIMESTEP\n3\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
    (tmp_path / "nod.dump").write_text(text + "ITEM: ATOMS id x y z\n1 0.5 0.5 0.5\n")
    (snap,) = diffagg.read_dem(tmp_path / "nod.dump", diameter=0.01)
    np.testing.assert_array_equal(snap.diameters, [0.01])


HEAD = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"


@pytest.mark.parametrize(
    ("text", "options", "message"),
    [
        (
            HEAD.format(n=1) + "ITEM: ATOMS id x y radius\n1 0.5 0.5 0.1\n",
            {},
            r"missing column\(s\) z",
        ),
        (HEAD.format(n=1) + "ITEM: ATOMS id x y z\n1 0.5 0.5 0.5\n", {}, "radius or diameter"),
        (HEAD.format(n=0) + "ITEM: ATOMS id x y z radius\n", {}, "zero atoms"),
        (HEAD.format(n=2) + "ITEM: ATOMS id x y z radius\n1 .5 .5 .5 .1\n", {}, "truncated"),
        (
            HEAD.format(n=1) + "ITEM: ATOMS x y z radius\n.5 .5 .5 .1\n",
            {"units": "furlong"},
            "unknown units",
        ),
        (
            "ITEM: UNITS\nlj\n" + HEAD.format(n=1) + "ITEM: ATOMS x y z radius\n.5 .5 .5 .1\n",
            {},
            "unknown units 'lj'",
        ),
        (HEAD.format(n=1) + "ITEM: ATOMS x y z radius vx vy\n.5 .5 .5 .1 0 0\n", {}, "vz"),
        ("x y z\n1 2 3\n", {}, "not a LAMMPS/LIGGGHTS dump"),
    ],
    ids=["no-z", "no-radius", "zero-atoms", "truncated", "unit-arg", "unit-lj", "no-vz", "text"],
)
def test_bad_dump_names_file_and_problem(
    tmp_path: Path, text: str, options: dict, message: str
) -> None:
    path = tmp_path / "bad.dump"
    path.write_text(text)
    with pytest.raises(ReadError, match=message) as info:
        diffagg.read_dem(path, **options)
    assert str(path) in str(info.value)


def test_openfoam_ascii_and_binary_clouds_agree() -> None:
    (a,) = diffagg.read_dem(DATA / "dpmfoam_ascii")
    (b,) = diffagg.read_dem(DATA / "dpmfoam_binary" / "4e-05" / "lagrangian" / "kinematicCloud")
    assert a.time == b.time == 4e-05 and a.time_name == "4e-05"
    assert len(a) == len(b) == 40
    # the ASCII twin was written with writePrecision 6
    np.testing.assert_allclose(a.positions, b.positions, rtol=0, atol=5e-7)
    np.testing.assert_array_equal(a.diameters, 0.0025)
    np.testing.assert_allclose(a.velocities, b.velocities, rtol=1e-5, atol=1e-12)
    assert a.forces is None  # CollidingParcel's f is a collision force: not read by default
    # first ASCII line: "(-0.006 -0.0735 0.00149998) 0"
    np.testing.assert_allclose(a.positions[0], [-0.006, -0.0735, 0.00149998])


def _cloud_copy(tmp_path: Path, counts: list[float]) -> Path:
    folder = tmp_path / "1" / "lagrangian" / "kinematicCloud"
    shutil.copytree(DATA / "dpmfoam_binary" / "4e-05" / "lagrangian" / "kinematicCloud", folder)
    values = np.array(counts + [1.0] * (40 - len(counts)))
    diffagg.write_field_list(folder / "nParticle", values, "scalarField", "nParticle")
    return folder


def test_openfoam_parcels_repeat_or_volume(tmp_path: Path) -> None:
    folder = _cloud_copy(tmp_path, [3.0, 2.0])
    (single,) = diffagg.read_dem(DATA / "dpmfoam_binary")
    (repeat,) = diffagg.read_dem(folder)
    assert len(repeat) == 40 + 2 + 1
    np.testing.assert_array_equal(repeat.positions[:3], np.repeat(single.positions[:1], 3, axis=0))
    np.testing.assert_allclose(repeat.volumes.sum(), single.volumes.sum() + 3 * single.volumes[0])
    (volume,) = diffagg.read_dem(folder, parcels="volume")
    assert len(volume) == 40
    np.testing.assert_allclose(volume.volumes.sum(), repeat.volumes.sum(), rtol=1e-14)
    np.testing.assert_allclose(volume.diameters[0], 0.0025 * 3 ** (1 / 3))


def test_openfoam_fractional_parcels_need_volume_mode(tmp_path: Path) -> None:
    folder = _cloud_copy(tmp_path, [2.5])
    with pytest.raises(ReadError, match="not a whole number.*parcels='volume'"):
        diffagg.read_dem(folder)
    (volume,) = diffagg.read_dem(folder, parcels="volume")
    assert len(volume) == 40


def test_openfoam_coordinates_only_is_explained(tmp_path: Path) -> None:
    folder = _cloud_copy(tmp_path, [])
    (folder / "positions").unlink()
    with pytest.raises(ReadError, match="writeLagrangianPositions"):
        diffagg.read_dem(folder)


def test_openfoam_truncated_binary_positions(tmp_path: Path) -> None:
    folder = _cloud_copy(tmp_path, [])
    data = (folder / "positions").read_bytes()
    (folder / "positions").write_bytes(data[: len(data) // 2])
    with pytest.raises(ReadError, match="truncated binary positions"):
        openfoam_cloud.read_positions(folder / "positions")


def test_csv_units_and_columns(tmp_path: Path) -> None:
    path = tmp_path / "p.csv"
    path.write_text(
        "# exported particles\nid, x [mm], y [mm], z [mm], r [mm], u [mm/s], v, w, fx [uN], fy, fz,"
        " colour\n1, 1, 2, 3, 0.5, 10, 0, 0, 2, 0, 0, 7\n2, 4, 5, 6, 0.25, 0, 0, 1, 0, 0, 1, 7\n"
    )
    (snap,) = diffagg.read_dem(path)
    np.testing.assert_allclose(snap.positions, [[1e-3, 2e-3, 3e-3], [4e-3, 5e-3, 6e-3]])
    np.testing.assert_allclose(snap.diameters, [1e-3, 5e-4])
    np.testing.assert_allclose(snap.velocities, [[1e-2, 0, 0], [0, 0, 1]])
    np.testing.assert_allclose(snap.forces, [[2e-6, 0, 0], [0, 0, 1]])
    bad = tmp_path / "bad.csv"
    bad.write_text("x [furlong],y,z,d\n1,2,3,4\n")
    with pytest.raises(ReadError, match="unknown units 'furlong'"):
        diffagg.read_dem(bad)
    bad.write_text("x,y,d\n1,2,3\n")
    with pytest.raises(ReadError, match="missing columns"):
        diffagg.read_dem(bad)
    bad.write_text("x,y,z,d\n")
    with pytest.raises(ReadError, match="zero rows"):
        diffagg.read_dem(bad)


def test_csv_and_npz_round_trip(tmp_path: Path) -> None:
    snap = diffagg.read_dem(DUMP)[3]
    for name in ("p.csv", "p.npz"):
        (again,) = diffagg.read_dem(diffagg.write_dem(tmp_path / name, snap))
        np.testing.assert_array_equal(again.positions, snap.positions)
        np.testing.assert_array_equal(again.diameters, snap.diameters)
        np.testing.assert_array_equal(again.forces, snap.forces)
    np.savez(tmp_path / "xyz.npz", x=[0.1], y=[0.2], z=[0.3], radius=[0.05])
    (plain,) = diffagg.read_dem(tmp_path / "xyz.npz")
    np.testing.assert_array_equal(plain.positions, [[0.1, 0.2, 0.3]])
    np.savez(tmp_path / "nod.npz", positions=np.zeros((1, 3)))
    with pytest.raises(ReadError, match="missing array diameters"):
        diffagg.read_dem(tmp_path / "nod.npz")


def test_registry_unknown_format_and_option(tmp_path: Path) -> None:
    assert {"liggghts", "openfoam", "csv", "npz"} <= set(diffagg.available_formats())
    with pytest.raises(ReadError, match="unknown format 'vtk'"):
        diffagg.read_dem(DUMP, format="vtk")
    with pytest.raises(ReadError, match="takes no option parcels"):
        diffagg.read_dem(DUMP, parcels="repeat")
    (tmp_path / "p.xyz").write_text("")
    with pytest.raises(ReadError, match="cannot tell the format"):
        diffagg.read_dem(tmp_path / "p.xyz")


def test_register_a_new_format(tmp_path: Path) -> None:
    def read(path: Path) -> list[diffagg.Snapshot]:
        x = np.loadtxt(path, ndmin=2)
        return [diffagg.formats.make_snapshot(path, x[:, :3], x[:, 3])]

    diffagg.register_format("xyzd", read, extensions=(".xyzd",))
    (tmp_path / "p.xyzd").write_text("0.1 0.2 0.3 0.01\n")
    (snap,) = diffagg.read_dem(tmp_path / "p.xyzd")
    np.testing.assert_array_equal(snap.diameters, [0.01])


def test_csv_says_which_column_gave_what(tmp_path: Path) -> None:
    path = tmp_path / "p.csv"
    path.write_text("id, x [mm], y [mm], z [mm], r [mm]\n1, 1, 2, 3, 0.5\n")
    (snap,) = diffagg.read_dem(path)
    assert snap.columns == {
        "positions": "x [mm] y [mm] z [mm]",
        "ids": "id",
        "diameters": "2 * r [mm]",
        "forces": "none (no fx fy fz columns)",
    }
