"""Bad input: a clear error naming the file or entry, a non-zero exit, and nothing written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import ALPHA, aggregate_dict, box_case, random_particles


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    c = box_case(tmp_path / "case", n=(5, 5, 5))
    aggregate_dict(c)
    p = random_particles(50, 0.001, 0.009, 1e-3, seed=7)
    diffagg.write_cloud(c, p["positions"], p["diameters"], p["velocities"], p["forces"])
    return c


def _cloud_file(case: Path, name: str, values: np.ndarray, cls: str) -> None:
    """Write one cloud file directly, bypassing write_cloud's own validation."""
    diffagg.write_field_list(case / "0" / "lagrangian" / "particles" / name, values, cls, name)


def _fails(case: Path, *phrases: str, nprocs: int = 1) -> str:
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case, nprocs=nprocs)
    text = str(info.value)
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in error:\n{text}"
    # Nothing written: no output field, no summary, no temporary folder
    assert not list(case.glob(f"**/{ALPHA}"))
    assert not (case / "postProcessing").exists()
    assert not list(case.glob("**/diffusionAggregate.tmp"))
    return text


@pytest.mark.parametrize("nprocs", [1, 2])
def test_particle_outside_mesh(case: Path, nprocs: int) -> None:
    x = diffagg.read_cloud(case).positions
    x[3] = (0.02, 0.005, 0.005)
    x[7] = (-1.0, 0.0, 0.0)
    _cloud_file(case, "x", x, "vectorField")
    text = _fails(
        case,
        "2 of 50 particles",
        "outside the mesh",
        "particle 3",
        "(0.02 0.005 0.005)",
        nprocs=nprocs,
    )
    assert "outsideParticles drop" in text


def test_outside_particles_dropped_on_request(case: Path) -> None:
    cloud = diffagg.read_cloud(case)
    x = cloud.positions
    x[3] = (0.02, 0.005, 0.005)
    _cloud_file(case, "x", x, "vectorField")
    aggregate_dict(case, outsideParticles="drop")
    summary = diffagg.run_aggregate(case)
    assert summary["particles"]["dropped"] == 1
    assert summary["particles"]["droppedVolume"] == pytest.approx(np.pi / 6 * 1e-9, rel=1e-12)
    log = (case / "log.diffusionAggregate").read_text()
    assert "Dropped 1 of 50 particles" in log
    V = diffagg.cell_volumes(case)
    kept = np.pi / 6 * 1e-9 * 49
    assert abs(diffagg.read_field(case, "0", ALPHA) @ V - kept) / kept <= 1e-12


def test_nan_in_position_ascii(case: Path) -> None:
    x = diffagg.read_cloud(case).positions
    rows = [f"({a:.17g} {b:.17g} {c:.17g})" for a, b, c in x]
    rows[5] = "(0.005 nan 0.005)"
    (case / "0" / "lagrangian" / "particles" / "x").write_text(
        "FoamFile { version 2.0; format ascii; class vectorField; object x; }\n"
        f"{len(rows)}\n(\n" + "\n".join(rows) + "\n)\n"
    )
    _fails(case, "expected scalar value", "word 'nan'", "lagrangian/particles/x at line 9")


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nan_in_position_binary(case: Path, bad: float) -> None:
    x = diffagg.read_cloud(case).positions
    x[5, 1] = bad
    (case / "0" / "lagrangian" / "particles" / "x").write_bytes(
        b"FoamFile { version 2.0; format binary; class vectorField; "
        b'arch "LSB;label=32;scalar=64"; object x; }\n'
        + f"{len(x)}\n(".encode()
        + x.astype("<f8").tobytes()
        + b")\n"
    )
    _fails(case, "Non-finite value", "at index 5", "lagrangian/particles/x")


def test_negative_diameter(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    d[9] = -1e-3
    _cloud_file(case, "d", d, "scalarField")
    _fails(case, "d[9] = -0.001 <= 0", "lagrangian/particles/d")


def test_list_lengths_disagree(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    _cloud_file(case, "d", d[:-2], "scalarField")
    _fails(case, "List lengths disagree", "x has 50 entries, d has 48")


def test_wrong_class(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    _cloud_file(case, "U", d, "scalarField")
    _fails(case, "has class scalarField, expected vectorField", "lagrangian/particles/U")


def test_truncated_binary_file(case: Path) -> None:
    path = case / "0" / "lagrangian" / "particles" / "x"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 200])
    _fails(case, "lagrangian/particles/x")


def test_missing_cloud(case: Path) -> None:
    for f in (case / "0" / "lagrangian" / "particles").iterdir():
        f.unlink()
    _fails(case, "No cloud particles (file x, or an OpenFOAM cloud")


def test_missing_diameters(case: Path) -> None:
    (case / "0" / "lagrangian" / "particles" / "d").unlink()
    _fails(case, "Missing cloud file", "lagrangian/particles/d")


@pytest.mark.parametrize("b", [0, -2])
def test_bandwidth_not_positive(case: Path, b: float) -> None:
    aggregate_dict(case, bandwidth=b)
    _fails(case, "bandwidth must be > 0", "diffusionAggregateDict")


@pytest.mark.parametrize("n", [0, -1])
def test_steps_not_positive(case: Path, n: int) -> None:
    aggregate_dict(case, implicitEulerCoeffs={"nSteps": n})
    _fails(case, "nSteps must be >= 1")


def test_unknown_smoothing_model_lists_valid_ones(case: Path) -> None:
    aggregate_dict(case, smoothing="magic")
    _fails(case, "Unknown smoothing type magic", "implicitEuler", "crankNicolson", "explicitEuler")


def test_inputs_never_modified(case: Path) -> None:
    """A run leaves the mesh, the cloud and the dictionaries byte for byte as they were, and
    a second run on the same time is idempotent."""
    inputs = [p for p in case.rglob("*") if p.is_file()]
    before = {p: p.read_bytes() for p in inputs}
    diffagg.run_aggregate(case)
    first = diffagg.read_field(case, "0", ALPHA)
    diffagg.run_aggregate(case)
    assert np.array_equal(first, diffagg.read_field(case, "0", ALPHA))
    for p, data in before.items():
        assert p.read_bytes() == data, p


def test_precision_mismatch_in_binary_header(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    (case / "0" / "lagrangian" / "particles" / "d").write_bytes(
        b"FoamFile { version 2.0; format binary; class scalarField; "
        b'arch "LSB;label=32;scalar=32"; object d; }\n'
        + f"{len(d)}\n(".encode()
        + d.astype("<f4").tobytes()
        + b")\n"
    )
    _fails(case, "written with label=32 scalar=32 bits", "lagrangian/particles/d")
