"""Bad input beyond tests/openfoam/test_bad_input.py: every case stops with an error that names
the file or entry and the problem, a non-zero exit, and nothing written.

Dictionaries (missing, unparsable, missing or mistyped entries, unknown models and schemes),
cloud files (wrong class for x/d/f, truncated ASCII and binary, counts that disagree with the
data, trailing junk, empty or non-FoamFile files, label-size and byte-order mismatches,
NaN/Inf in d, U and f in both formats, U/f lengths) -- serial, and a few on 2 ranks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._hard import Box, aggregate_dict, fails, nothing_written, random_particles, run_utility

CLOUD = ("0", "lagrangian", "particles")


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    c = Box((5, 5, 5), (0.01,) * 3).mesh(tmp_path / "case")
    aggregate_dict(c)
    p = random_particles(50, 0.001, 0.009, 1e-3, seed=7)
    diffagg.write_cloud(c, **p)
    return c


def _cloud_file(case: Path, name: str) -> Path:
    return case.joinpath(*CLOUD, name)


def _binary(case: Path, name: str, values: np.ndarray, cls: str, arch: str = "LSB;label=32;scalar=64",
            dtype: str = "<f8", count: int | None = None, tail: bytes = b")\n") -> None:  # fmt: skip
    n = len(values) if count is None else count
    _cloud_file(case, name).write_bytes(
        f'FoamFile {{ version 2.0; format binary; class {cls}; arch "{arch}"; object {name}; }}\n'
        .encode() + f"{n}\n(".encode() + np.asarray(values).astype(dtype).tobytes() + tail
    )  # fmt: skip


def _ascii(case: Path, name: str, rows: list[str], cls: str, count: int | None = None) -> None:
    n = len(rows) if count is None else count
    _cloud_file(case, name).write_text(
        f"FoamFile {{ version 2.0; format ascii; class {cls}; object {name}; }}\n"
        f"{n}\n(\n" + "\n".join(rows) + "\n)\n"
    )


def _rows(values: np.ndarray) -> list[str]:
    if values.ndim == 1:
        return [f"{v:.17g}" for v in values]
    return ["(" + " ".join(f"{c:.17g}" for c in v) + ")" for v in values]


# ------------------------------------------------------------------------------- dictionaries
def test_missing_dictionary(case: Path) -> None:
    (case / "system" / "diffusionAggregateDict").unlink()
    fails(case, "diffusionAggregateDict")


def test_missing_alternative_dictionary(case: Path) -> None:
    r = run_utility(case, ["-dict", "system/noSuchDict"])
    text = (r.stdout + r.stderr).decode(errors="replace")
    assert r.returncode != 0 and "noSuchDict" in text
    nothing_written(case)


@pytest.mark.parametrize(
    "text, phrase",
    [
        ("bandwidth 3\nsmoothing implicitEuler;\n", "diffusionAggregateDict"),  # missing ';'
        ("bandwidth 3;\nimplicitEulerCoeffs { nSteps 4;\n", "diffusionAggregateDict"),  # '{'
        ("bandwidth 3;\noutputs (alpha U;\n", "diffusionAggregateDict"),  # unclosed list
    ],
    ids=["missing-semicolon", "unclosed-brace", "unclosed-list"],
)
def test_unparsable_dictionary(case: Path, text: str, phrase: str) -> None:
    (case / "system" / "diffusionAggregateDict").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object diffusionAggregateDict; }\n"
        + text
    )
    fails(case, phrase)


def test_missing_bandwidth(case: Path) -> None:
    aggregate_dict(case, bandwidth=None)
    fails(case, "bandwidth", "diffusionAggregateDict")


@pytest.mark.parametrize(
    "entries, phrases",
    [
        ({"bandwidth": "six"}, ["bandwidth"]),
        ({"outputs": ["alpha", "X"]}, ["Unknown output", "X", "alpha U F"]),
        ({"outputs": []}, ["outputs"]),
        ({"outsideParticles": "ignore"}, ["outsideParticles", "ignore"]),
        ({"cellSearch": "brute"}, ["cellSearch must be auto or octree", "brute"]),
        ({"bandwidthMode": "metres"}, ["bandwidthMode", "metres"]),
        ({"diameter": "median"}, ["diameter", "median"]),
        ({"perCellBandwidth": True, "bandwidthMode": "absolute"}, ["perCellBandwidth"]),
        ({"alphaMin": -1}, ["alphaMin"]),
        (
            {"smoothing": "explicitEuler", "explicitEulerCoeffs": {"stabilityLimit": "maybe"}},
            ["stabilityLimit", "maybe"],
        ),
        ({"smoothing": "explicitEuler", "explicitEulerCoeffs": {"nSteps": -1}}, ["nSteps"]),
        ({"smoothing": "crankNicolson", "crankNicolsonCoeffs": {"nSteps": 0}}, ["nSteps"]),
        ({"implicitEulerCoeffs": {"nSteps": "many"}}, ["nSteps"]),
    ],
    ids=lambda v: "-".join(map(str, v)) if isinstance(v, dict) else None,
)
def test_bad_entry_named(case: Path, entries: dict, phrases: list[str]) -> None:
    aggregate_dict(case, **entries)
    fails(case, *phrases)


def test_unknown_seeding_model_lists_valid_ones(case: Path) -> None:
    aggregate_dict(case, seeding="magic")
    fails(case, "seeding", "magic", "centroid")


@pytest.mark.parametrize(
    "scheme, phrases",
    [
        ('"Gauss linear bogus"', ["bogus", "corrected", "uncorrected"]),
        ('"Gauss bogus corrected"', ["bogus", "linear"]),
        ('"Fourier linear corrected"', ["laplacian", "Gauss"]),
    ],
    ids=["snGrad", "interpolation", "not-Gauss"],
)
def test_unknown_laplacian_scheme_lists_valid_ones(case: Path, scheme: str, phrases) -> None:
    aggregate_dict(case, laplacian=scheme)
    fails(case, *phrases)


def test_unknown_linear_solver_lists_valid_ones(case: Path) -> None:
    aggregate_dict(case, solver={"solver": "magicSolver", "tolerance": 1e-12, "relTol": 0})
    fails(case, "magicSolver", "PCG")


# -------------------------------------------------------------------------------- cloud files
@pytest.mark.parametrize(
    "name, values, cls, phrase",
    [
        ("x", lambda p: p.diameters, "scalarField", "has class scalarField, expected vectorField"),
        ("d", lambda p: p.positions, "vectorField", "has class vectorField, expected scalarField"),
        ("d", lambda p: np.arange(50), "labelField", "has class labelField, expected scalarField"),
        ("f", lambda p: p.diameters, "scalarField", "has class scalarField, expected vectorField"),
    ],
    ids=["x-scalar", "d-vector", "d-label", "f-scalar"],
)
def test_cloud_file_of_the_wrong_class(case: Path, name, values, cls, phrase) -> None:
    cloud = diffagg.read_cloud(case)
    diffagg.write_field_list(_cloud_file(case, name), values(cloud), cls, name)
    fails(case, phrase, f"lagrangian/particles/{name}")


@pytest.mark.parametrize("name", ["d", "U", "f"])
def test_truncated_binary_file(case: Path, name: str) -> None:
    path = _cloud_file(case, name)
    data = path.read_bytes()
    path.write_bytes(data[: data.index(b"(") + 1 + 100])  # mid-value, no closing ')'
    fails(case, f"lagrangian/particles/{name}")


def test_truncated_ascii_file(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    _ascii(case, "d", _rows(d), "scalarField")
    path = _cloud_file(case, "d")
    text = path.read_text()
    path.write_text(text[: text.index("(") + 1 + 10 * 6])  # ten values, then end of file
    fails(case, "lagrangian/particles/d")


def test_binary_count_above_data(case: Path) -> None:
    """The list header says 60 values, the block holds 50: a FATAL IO ERROR naming d. (40 of
    50: see test_error_text_survives_binary_bytes_in_the_message.)"""
    _binary(case, "d", diffagg.read_cloud(case).diameters, "scalarField", count=60)
    fails(case, "lagrangian/particles/d")


def test_ascii_count_disagrees_with_data(case: Path) -> None:
    _ascii(case, "d", _rows(diffagg.read_cloud(case).diameters), "scalarField", count=49)
    fails(case, "lagrangian/particles/d")


def test_trailing_junk(case: Path) -> None:
    _binary(case, "d", diffagg.read_cloud(case).diameters, "scalarField", tail=b")\njunk\n")
    fails(case, "Unexpected content after the list", "lagrangian/particles/d")


@pytest.mark.parametrize("content", [b"", b"hello world\n", b"\x00\xff" * 64],
                         ids=["empty", "text", "binary-garbage"])  # fmt: skip
def test_not_a_foam_file(case: Path, content: bytes) -> None:
    _cloud_file(case, "x").write_bytes(content)
    fails(case, "lagrangian/particles/x")


def test_label_size_mismatch_in_binary_header(case: Path) -> None:
    _binary(case, "d", diffagg.read_cloud(case).diameters, "scalarField",
            arch="LSB;label=64;scalar=64")  # fmt: skip
    fails(case, "label=64", "lagrangian/particles/d")


def test_byte_order_mismatch_in_binary_header(case: Path) -> None:
    """A binary cloud file written big-endian (arch "MSB;...") is refused with an error naming
    the file and the byte order, not read as garbage."""
    d = np.full(50, 2.0**-10)  # ~1 mm; byte-swapped: 1e-319, positive, passes d > 0
    _binary(case, "d", d, "scalarField", arch="MSB;label=32;scalar=64", dtype=">f8")
    fails(case, "MSB", "lagrangian/particles/d")


@pytest.mark.parametrize("fmt", ["binary", "ascii"])
@pytest.mark.parametrize("name", ["d", "U", "f"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
def test_non_finite_value(case: Path, fmt: str, name: str, bad: float) -> None:
    cloud = diffagg.read_cloud(case)
    values = {"d": cloud.diameters, "U": cloud.velocities, "f": cloud.forces}[name].copy()
    values.flat[13] = bad
    cls = "scalarField" if values.ndim == 1 else "vectorField"
    if fmt == "binary":
        _binary(case, name, values, cls)
        fails(case, "Non-finite value", f"lagrangian/particles/{name}")
    else:
        _ascii(case, name, _rows(values), cls)  # nan, inf, -inf as words
        fails(case, f"lagrangian/particles/{name}")


@pytest.mark.parametrize("name, n", [("U", 49), ("f", 51)])
def test_velocity_or_force_length_disagrees(case: Path, name: str, n: int) -> None:
    cloud = diffagg.read_cloud(case)
    values = {"U": cloud.velocities, "f": cloud.forces}[name]
    values = np.vstack([values, values])[:n]
    diffagg.write_field_list(_cloud_file(case, name), values, "vectorField", name)
    fails(case, "List lengths disagree", f"x has 50 entries, {name} has {n}")


def test_zero_diameter(case: Path) -> None:
    d = diffagg.read_cloud(case).diameters
    d[17] = 0.0
    diffagg.write_field_list(_cloud_file(case, "d"), d, "scalarField", "d")
    fails(case, "d[17] = 0 <= 0", "lagrangian/particles/d")


# ----------------------------------------------------------------------------------- parallel
@pytest.mark.parametrize("what", ["nan-in-f", "bad-entry", "wrong-class"])
def test_bad_input_in_parallel(case: Path, what: str) -> None:
    """The same errors on 2 ranks: named, non-zero exit, nothing written (no processor
    folder gets a field either)."""
    cloud = diffagg.read_cloud(case)
    if what == "nan-in-f":
        f = cloud.forces.copy()
        f[3, 2] = np.nan
        _binary(case, "f", f, "vectorField")
        phrases = ["Non-finite value", "lagrangian/particles/f"]
    elif what == "bad-entry":
        aggregate_dict(case, outputs=["alpha", "X"])
        phrases = ["Unknown output", "X"]
    else:
        diffagg.write_field_list(_cloud_file(case, "d"), cloud.positions, "vectorField", "d")
        phrases = ["expected scalarField", "lagrangian/particles/d"]
    fails(case, *phrases, nprocs=2)


def test_error_text_survives_binary_bytes_in_the_message(case: Path) -> None:
    """When OpenFOAM's error message quotes raw binary bytes, the Python runner still reports
    the whole error (naming the file) and the utility's own exit status 1."""
    _binary(case, "d", diffagg.read_cloud(case).diameters, "scalarField", count=40)
    with pytest.raises(diffagg.FoamError) as info:
        diffagg.run_aggregate(case)
    assert info.value.returncode == 1
    assert "lagrangian/particles/d" in info.value.fatal_text
