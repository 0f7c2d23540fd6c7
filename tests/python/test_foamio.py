"""OpenFOAM list and field I/O, checked against files OpenFOAM itself reads and writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import ReadError, WriteError

HEADER = """FoamFile
{{
    version 2.0;
    format  {fmt};
    arch    "{arch}";
    class   {cls};
    object  test;
}}
"""

SAMPLES = {
    "scalarField": np.array([1.5, -2.25e-300, 3.0, 1e300, 0.1]),
    "vectorField": np.arange(12, dtype=float).reshape(4, 3) / 7.0,
    "labelField": np.array([0, 7, -3, 2**31 - 1]),
    "labelList": np.arange(25),
}


def _raw(
    path: Path, body: bytes, cls: str, fmt: str = "ascii", arch: str = "LSB;label=32;scalar=64"
) -> Path:
    path.write_bytes(HEADER.format(fmt=fmt, arch=arch, cls=cls).encode() + body)
    return path


@pytest.mark.parametrize("binary", [True, False])
@pytest.mark.parametrize("cls", list(SAMPLES))
def test_round_trip_is_exact(tmp_path: Path, cls: str, binary: bool) -> None:
    path = diffagg.write_field_list(tmp_path / "f", SAMPLES[cls], cls, binary=binary)
    back = diffagg.read_field_list(path)
    np.testing.assert_array_equal(back, SAMPLES[cls])
    assert diffagg.read_header(path)["format"] == ("binary" if binary else "ascii")
    assert [p.name for p in tmp_path.iterdir()] == ["f"]  # no temporary file left


@pytest.mark.parametrize("binary", [True, False])
@pytest.mark.parametrize("cls", ["scalarField", "vectorField", "labelField"])
def test_empty_list(tmp_path: Path, cls: str, binary: bool) -> None:
    empty = np.empty((0, 3) if cls == "vectorField" else 0)
    if cls == "labelField":
        empty = empty.astype(int)
    back = diffagg.read_field_list(
        diffagg.write_field_list(tmp_path / "f", empty, cls, binary=binary)
    )
    assert back.shape == empty.shape


@pytest.mark.parametrize(
    ("cls", "body", "expected"),
    [
        ("scalarField", b"4{2.5}", [2.5] * 4),
        ("vectorField", b"3{(1 2 3)}", [[1, 2, 3]] * 3),
        ("labelList", b"3(1 2 3)", [1, 2, 3]),
        ("vectorField", b"2((1 2 3) (4 5 6))\n// trailing comment\n", [[1, 2, 3], [4, 5, 6]]),
        ("scalarField", b"/* block\ncomment */ 2\n(\n1e-3\n-4\n)\n", [1e-3, -4]),
        ("scalarField", b"(1 2 3)", [1, 2, 3]),
        ("vectorField", b"0()", np.empty((0, 3))),
    ],
)
def test_compact_ascii_forms(tmp_path: Path, cls: str, body: bytes, expected: list) -> None:
    np.testing.assert_array_equal(
        diffagg.read_field_list(_raw(tmp_path / "f", body, cls)), expected
    )


def test_truncated_binary_names_the_file(tmp_path: Path) -> None:
    path = diffagg.write_field_list(tmp_path / "x", np.ones((100, 3)), "vectorField")
    path.write_bytes(path.read_bytes()[:-500])
    with pytest.raises(ReadError, match="truncated") as info:
        diffagg.read_field_list(path)
    assert info.value.path == path and str(path) in str(info.value)


def test_arch_scalar_size_mismatch(tmp_path: Path) -> None:
    data = np.arange(6, dtype="<f8")
    body = b"\n6\n(" + data.tobytes() + b")\n"
    _raw(tmp_path / "d", body, "scalarField", fmt="binary", arch="LSB;label=32;scalar=32")
    with pytest.raises(ReadError, match="does not match"):
        diffagg.read_field_list(tmp_path / "d")


def test_arch_label_64_is_honoured(tmp_path: Path) -> None:
    body = b"\n3\n(" + np.array([5, 6, 2**40], dtype="<i8").tobytes() + b")"
    _raw(tmp_path / "l", body, "labelList", fmt="binary", arch="LSB;label=64;scalar=64")
    np.testing.assert_array_equal(diffagg.read_field_list(tmp_path / "l"), [5, 6, 2**40])


@pytest.mark.parametrize(
    ("cls", "body", "match"),
    [
        ("volScalarField", b"3(1 2 3)", "class 'volScalarField'"),
        ("scalarField", b"4(1 2 3)", "length mismatch"),
        ("vectorField", b"2((1 2 3) (4 5))", "multiple of 3"),
        ("scalarField", b"3(1 x 3)", "invalid scalar"),
        ("labelField", b"2(1 2.5)", "invalid label"),
        ("scalarField", b"3(1 2 3) extra", "unexpected content"),
    ],
)
def test_bad_files_raise_read_error(tmp_path: Path, cls: str, body: bytes, match: str) -> None:
    with pytest.raises(ReadError, match=match):
        diffagg.read_field_list(_raw(tmp_path / "f", body, cls))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ReadError, match="cannot read"):
        diffagg.read_field_list(tmp_path / "nothing")


@pytest.mark.parametrize(
    ("values", "cls", "match"),
    [
        (np.ones(5), "vectorField", "shape"),
        (np.ones((5, 2)), "vectorField", "shape"),
        (np.array([1.0, np.nan]), "scalarField", "finite"),
        (np.array([1.5, 2.0]), "labelField", "integers"),
        (np.array([2**40]), "labelList", "32 bits"),
        (np.ones(3), "tensorField", "unknown list class"),
    ],
)
def test_invalid_data_is_not_written(
    tmp_path: Path, values: np.ndarray, cls: str, match: str
) -> None:
    with pytest.raises(WriteError, match=match):
        diffagg.write_field_list(tmp_path / "f", values, cls)
    assert not list(tmp_path.iterdir())


def test_uniform_internal_field_needs_cells(tmp_path: Path) -> None:
    (tmp_path / "0").mkdir()
    body = b"dimensions [0 0 0 0 0 0 0];\ninternalField uniform (1 2 3);\nboundaryField {}\n"
    path = _raw(tmp_path / "0" / "U", body, "volVectorField")
    np.testing.assert_array_equal(diffagg.read_vol_field(path, n_cells=2), [[1, 2, 3]] * 2)
    with pytest.raises(ReadError, match="n_cells"):
        diffagg.read_vol_field(path)


# ------------------------------------------------------------------ against OpenFOAM itself
@pytest.fixture
def box(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    """A 4 x 3 x 2 box of 0.5 x 1 x 1.5 m, mesh written in binary."""
    return diffagg.box_mesh(tmp_path / "box", (4, 3, 2), (2.0, 3.0, 3.0))


@pytest.mark.parametrize("binary", [True, False])
def test_reads_cell_fields_openfoam_wrote(box: Path, binary: bool) -> None:
    diffagg.write_control_dict(box, application="postProcess", binary=binary)
    diffagg.run_application(
        box, "postProcess", ["-funcs", "(writeCellVolumes writeCellCentres)", "-time", "0"]
    )
    assert diffagg.read_header(box / "0" / "V")["format"] == ("binary" if binary else "ascii")
    np.testing.assert_allclose(diffagg.read_vol_field(box / "0" / "V"), 0.75, rtol=1e-14)
    centres, _ = diffagg.lattice_cloud((4, 3, 2), 0.1, lengths=(2.0, 3.0, 3.0))
    np.testing.assert_allclose(diffagg.read_vol_field(box / "0" / "C"), centres, atol=1e-14)


def test_reads_compact_lists_openfoam_wrote(tmp_path: Path, foam_env: dict[str, str]) -> None:
    # one cell: OpenFOAM writes owner as 6{0} and the 8 points on one line
    case = tmp_path / "one"
    diffagg.write_control_dict(case, application="blockMesh", binary=False)
    diffagg.box_mesh(case, (1, 1, 1), (1.0, 2.0, 3.0))
    mesh = case / "constant" / "polyMesh"
    assert b"6{0}" in (mesh / "owner").read_bytes()
    np.testing.assert_array_equal(diffagg.read_field_list(mesh / "owner"), np.zeros(6))
    points = diffagg.read_field_list(mesh / "points")
    np.testing.assert_array_equal(np.unique(points, axis=0).shape, (8, 3))
    np.testing.assert_array_equal(points.max(axis=0), [1.0, 2.0, 3.0])


def test_openfoam_reads_what_we_write(box: Path) -> None:
    """Our binary vectorField, labelList and volVectorField converted to ASCII by OpenFOAM."""
    mesh = box / "constant" / "polyMesh"
    points = diffagg.read_field_list(mesh / "points")
    moved = points + np.random.default_rng(3).uniform(-1e-3, 1e-3, points.shape) / 3
    diffagg.write_field_list(mesh / "points", moved, "vectorField", binary=True)
    owner = diffagg.read_field_list(mesh / "owner")
    diffagg.write_field_list(mesh / "owner", owner, "labelList", binary=True)
    cells = np.random.default_rng(4).normal(size=(24, 3)) * 1e-7
    diffagg.write_vol_field(box / "0" / "W", cells, binary=True)
    diffagg.write_control_dict(box, application="foamFormatConvert", binary=False)
    diffagg.run_application(box, "foamFormatConvert", ["-time", "0"])
    for path in (mesh / "points", mesh / "owner", box / "0" / "W"):
        assert diffagg.read_header(path)["format"] == "ascii"  # OpenFOAM rewrote it
    np.testing.assert_array_equal(diffagg.read_field_list(mesh / "points"), moved)
    np.testing.assert_array_equal(diffagg.read_field_list(mesh / "owner"), owner)
    np.testing.assert_array_equal(diffagg.read_vol_field(box / "0" / "W"), cells)
    w_text = (box / "0" / "W").read_text()
    assert "zeroGradient" in w_text
