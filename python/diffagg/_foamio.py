"""Fast reading and writing of OpenFOAM list and field files with numpy.

OpenFOAM's file format is text, except that in ``format binary`` files a contiguous list of
``N`` scalars, vectors or labels is stored as ``N`` followed by ``(``, the raw bytes and ``)``.
Only the small text parts (header, keywords) are tokenised here; list contents go straight
through :func:`numpy.frombuffer` (binary) or :func:`numpy.fromstring` (ASCII), which keeps a
10^6-entry list well below a second either way.

One module, and longer than most, for one job -- OpenFOAM's file format: the tokeniser, the
``FoamFile`` header, the ``arch`` and ``format`` rules and the binary list layout are shared by
every reader here (lists, volFields, ``boundary``, the polyMesh of :func:`read_poly_mesh`) and
mirrored by every writer; splitting reading from writing would put those rules in two places
or make the halves import each other's private parts.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from ._exceptions import PathLike, ReadError, WriteError

__all__ = [
    "format_entries",
    "mesh_signature",
    "read_boundary",
    "read_field_list",
    "read_header",
    "read_list_length",
    "read_poly_mesh",
    "read_vol_field",
    "write_boundary",
    "write_field_list",
    "write_vol_field",
]

#: class name in the ``FoamFile`` header -> element kind, for list files (IOField / IOList)
LIST_CLASSES = {
    "scalarField": "scalar",
    "scalarList": "scalar",
    "vectorField": "vector",
    "vectorList": "vector",
    "labelField": "label",
    "labelList": "label",
}
#: class name of a volume field -> element kind
VOL_CLASSES = {"volScalarField": "scalar", "volVectorField": "vector"}
_NCOMP = {"scalar": 1, "vector": 3, "label": 1}
#: patch types that are constraints: a field's patch must carry the same type
CONSTRAINT_TYPES = frozenset(
    {
        "empty",
        "cyclic",
        "cyclicAMI",
        "cyclicACMI",
        "cyclicSlip",
        "processor",
        "processorCyclic",
        "symmetry",
        "symmetryPlane",
        "wedge",
        "nonConformalCyclic",
    }
)
DEFAULT_ARCH = "LSB;label=32;scalar=64"

_BANNER = (
    b"/*--------------------------------*- C++ -*----------------------------------*\\\n"
    b"  =========                 |\n"
    b"  \\\\      /  F ield         | OpenFOAM file written by the diffagg Python package\n"
    b"   \\\\    /   O peration     |\n"
    b"    \\\\  /    A nd           |\n"
    b"     \\\\/     M anipulation  |\n"
    b"\\*---------------------------------------------------------------------------*/\n"
)
_SEPARATOR = b"// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n"
_FOOTER = b"\n\n// ************************************************************************* //\n"

_WS = re.compile(rb"(?:\s+|//[^\n]*|/\*.*?\*/)*", re.DOTALL)
_WORD = re.compile(rb'[^\s;{}()\[\]"]+')
_STRING = re.compile(rb'"((?:[^"\\]|\\.)*)"', re.DOTALL)
_INT = re.compile(rb"[0-9]+")
_VECTOR_END = re.compile(rb"\)\s*\)")
_PARENS = bytes.maketrans(b"()", b"  ")

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Entry = Union[str, int, float, bool, Sequence[Any], Mapping[str, Any], None]


# ----------------------------------------------------------------------------------------- reading
class _Scanner:
    """Cursor over the bytes of one file, for the text parts of the OpenFOAM format."""

    def __init__(self, data: bytes, path: Path) -> None:
        self.data = data
        self.path = path
        self.pos = 0

    def error(self, message: str) -> ReadError:
        return ReadError(self.path, message)

    def skip(self) -> None:
        self.pos = _WS.match(self.data, self.pos).end()  # type: ignore[union-attr]

    def at_end(self) -> bool:
        self.skip()
        return self.pos >= len(self.data)

    def peek(self) -> bytes:
        self.skip()
        return self.data[self.pos : self.pos + 1]

    def expect(self, char: bytes) -> None:
        if self.peek() != char:
            found = self.data[self.pos : self.pos + 20]
            raise self.error(f"expected {char.decode()!r} at byte {self.pos}, found {found!r}")
        self.pos += 1

    def word(self) -> str:
        self.skip()
        match = _WORD.match(self.data, self.pos)
        if match is None:
            found = self.data[self.pos : self.pos + 20]
            raise self.error(f"expected a keyword at byte {self.pos}, found {found!r}")
        self.pos = match.end()
        return match.group().decode("latin-1")

    def integer(self) -> int | None:
        self.skip()
        match = _INT.match(self.data, self.pos)
        if match is None:
            return None
        self.pos = match.end()
        return int(match.group())

    def value_text(self) -> str:
        """Text of an entry's value up to (and consuming) the closing ``;``."""
        self.skip()
        match = _STRING.match(self.data, self.pos)
        if match is not None:
            self.pos = match.end()
            text = match.group(1).decode("latin-1")
        else:
            end = self.data.find(b";", self.pos)
            if end < 0:
                raise self.error(f"entry at byte {self.pos} has no closing ';'")
            text = self.data[self.pos : end].decode("latin-1").strip()
            self.pos = end
        self.expect(b";")
        return text

    def skip_entry(self) -> None:
        """Skip a text entry's value: up to ``;`` at depth 0, or a whole ``{ ... }`` block."""
        self.skip()
        depth = 0
        data = self.data
        while self.pos < len(data):
            char = data[self.pos : self.pos + 1]
            if char == b'"':
                match = _STRING.match(data, self.pos)
                self.pos = match.end() if match else self.pos + 1
                continue
            self.pos += 1
            if char in b"{([":
                depth += 1
            elif char in b"})]":
                depth -= 1
                if depth == 0 and char == b"}":
                    return
            elif char == b";" and depth == 0:
                return
        raise self.error("unexpected end of file inside an entry")


def _parse_header(scanner: _Scanner) -> dict[str, str]:
    if scanner.at_end() or scanner.word() != "FoamFile":
        raise scanner.error("not an OpenFOAM file (no FoamFile header)")
    scanner.expect(b"{")
    header: dict[str, str] = {}
    while scanner.peek() != b"}":
        if scanner.at_end():
            raise scanner.error("unterminated FoamFile header")
        key = scanner.word()
        header[key] = scanner.value_text()
    scanner.pos += 1
    return header


def _arch(header: dict[str, str], path: Path) -> tuple[str, int, int]:
    """Byte order (``<`` or ``>``), label and scalar size in bytes from the ``arch`` entry."""
    arch = header.get("arch", DEFAULT_ARCH)
    label = re.search(r"label\s*=\s*(\d+)", arch)
    scalar = re.search(r"scalar\s*=\s*(\d+)", arch)
    label_bits = int(label.group(1)) if label else 32
    scalar_bits = int(scalar.group(1)) if scalar else 64
    if label_bits not in (32, 64) or scalar_bits not in (32, 64):
        raise ReadError(
            path, f"unsupported arch {arch!r}: labels must be 32 or 64 bits, scalars 32 or 64 bits"
        )
    order = ">" if "MSB" in arch else "<"
    return order, label_bits // 8, scalar_bits // 8


def _format_of(header: dict[str, str], path: Path) -> bool:
    """True for binary, False for ASCII."""
    fmt = header.get("format", "ascii")
    if fmt not in ("ascii", "binary"):
        raise ReadError(path, f"unknown format {fmt!r} (expected ascii or binary)")
    return fmt == "binary"


def _parse_numbers(scanner: _Scanner, chunk: bytes, kind: str) -> np.ndarray:
    if not chunk.strip():
        return np.empty(0, dtype=np.int64 if kind == "label" else np.float64)
    try:
        return np.fromstring(chunk, dtype=np.int64 if kind == "label" else np.float64, sep=" ")
    except ValueError:
        raise scanner.error(f"invalid {kind} values in an ASCII list") from None


def _shape(flat: np.ndarray, kind: str, n: int | None, scanner: _Scanner) -> np.ndarray:
    ncomp = _NCOMP[kind]
    if flat.size % ncomp:
        raise scanner.error(f"a list of {kind}s has {flat.size} numbers, not a multiple of {ncomp}")
    count = flat.size // ncomp
    if n is not None and count != n:
        raise scanner.error(f"length mismatch: the list declares {n} entries but holds {count}")
    return flat.reshape(count, 3) if ncomp == 3 else flat


def _read_list(
    scanner: _Scanner, kind: str, binary: bool, arch: tuple[str, int, int]
) -> np.ndarray:
    """Read an OpenFOAM List of scalars, vectors or labels at the scanner's position."""
    data = scanner.data
    n = scanner.integer()
    opening = scanner.peek()
    ncomp = _NCOMP[kind]
    if opening == b"{":
        if n is None:
            raise scanner.error("uniform list '{...}' without a size")
        end = data.find(b"}", scanner.pos)
        if end < 0:
            raise scanner.error("unterminated uniform list '{...}'")
        value = _parse_numbers(scanner, data[scanner.pos + 1 : end].translate(_PARENS), kind)
        if value.size != ncomp:
            raise scanner.error(f"uniform list value has {value.size} numbers, expected {ncomp}")
        scanner.pos = end + 1
        return _shape(np.tile(value, n), kind, n, scanner)
    if opening != b"(":
        if binary and n == 0:  # OpenFOAM writes an empty binary list as a bare 0
            return _shape(_parse_numbers(scanner, b"", kind), kind, 0, scanner)
        found = data[scanner.pos : scanner.pos + 20]
        raise scanner.error(f"expected a list at byte {scanner.pos}, found {found!r}")
    start = scanner.pos + 1
    if binary and n:
        order, label_size, scalar_size = arch
        size = label_size if kind == "label" else scalar_size
        nbytes = n * ncomp * size
        stop = start + nbytes
        if stop >= len(data):
            raise scanner.error(
                f"truncated binary list: {n} {kind}s need {nbytes} bytes, "
                f"only {max(len(data) - start, 0)} follow"
            )
        if data[stop : stop + 1] != b")":
            raise scanner.error(
                f"binary list of {n} {kind}s does not end after {nbytes} bytes "
                f"(label/scalar size in arch {_arch_text(arch)!r} does not match the data)"
            )
        dtype = f"{order}{'i' if kind == 'label' else 'f'}{size}"
        flat = np.frombuffer(data, dtype=dtype, count=n * ncomp, offset=start)
        flat = flat.astype(np.int64 if kind == "label" else np.float64)
        scanner.pos = stop + 1
        return _shape(flat, kind, n, scanner)
    if kind == "vector":
        if data[start:].lstrip()[:1] == b")":
            end = data.index(b")", start)
            stop = end + 1
        else:
            match = _VECTOR_END.search(data, start)
            if match is None:
                raise scanner.error("unterminated ASCII list of vectors")
            end, stop = match.end() - 1, match.end()
    else:
        end = data.find(b")", start)
        if end < 0:
            raise scanner.error(f"unterminated ASCII list of {kind}s")
        stop = end + 1
    flat = _parse_numbers(scanner, data[start:end].translate(_PARENS), kind)
    scanner.pos = stop
    return _shape(flat, kind, n, scanner)


def _arch_text(arch: tuple[str, int, int]) -> str:
    order, label_size, scalar_size = arch
    return f"{'MSB' if order == '>' else 'LSB'};label={8 * label_size};scalar={8 * scalar_size}"


def _open(path: PathLike) -> tuple[_Scanner, dict[str, str]]:
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    scanner = _Scanner(data, path)
    return scanner, _parse_header(scanner)


def read_header(path: PathLike) -> dict[str, str]:
    """Read the ``FoamFile`` header of an OpenFOAM file.

    Parameters
    ----------
    path
        The file.

    Returns
    -------
    dict of str to str
        The header entries (``version``, ``format``, ``class``, ``object``, ...), quotes removed.
    """
    return _open(path)[1]


def read_list_length(path: PathLike) -> int:
    """The number of entries of a list file (an ``IOField``, a ``Cloud``'s ``coordinates``...),
    from the count that follows its header: the list itself is not read.

    Raises
    ------
    ReadError
        If the file cannot be read or no count follows its header.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            data = f.read(1 << 16)
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    scanner = _Scanner(data, path)
    _parse_header(scanner)
    n = scanner.integer()
    if n is None:
        raise scanner.error("no list length after the FoamFile header")
    return n


def read_field_list(path: PathLike) -> np.ndarray:
    """Read a list file: an ``IOField`` / ``IOList`` of scalars, vectors or labels.

    Handles ASCII and binary files, and the compact ASCII forms OpenFOAM writes
    (``N{value}`` for a uniform list, ``N(a b c)`` for a short one).

    Parameters
    ----------
    path
        A file of class ``scalarField``, ``vectorField``, ``labelField``, ``scalarList``,
        ``vectorList`` or ``labelList`` (e.g. ``<case>/0/lagrangian/particles/d``).

    Returns
    -------
    numpy.ndarray
        Shape ``(N,)`` float64 for scalars, ``(N, 3)`` float64 for vectors, ``(N,)`` int64 for
        labels.

    Raises
    ------
    ReadError
        If the file is missing, has another class, is truncated, its ``arch`` does not match its
        binary data, or its declared length does not match its content.
    """
    scanner, header = _open(path)
    cls = header.get("class", "")
    if cls not in LIST_CLASSES:
        raise scanner.error(
            f"class {cls!r} is not a list of scalars, vectors or labels "
            f"(expected one of {', '.join(LIST_CLASSES)})"
        )
    values = _read_list(
        scanner, LIST_CLASSES[cls], _format_of(header, scanner.path), _arch(header, scanner.path)
    )
    if not scanner.at_end():
        found = scanner.data[scanner.pos : scanner.pos + 20]
        raise scanner.error(f"unexpected content after the list at byte {scanner.pos}: {found!r}")
    return values


def _mesh_n_cells(field_path: Path) -> int | None:
    """Number of cells from the ``note`` of ``constant/polyMesh/owner`` next to a field file."""
    owner = field_path.parent.parent / "constant" / "polyMesh" / "owner"
    try:
        with owner.open("rb") as stream:
            head = stream.read(4096)
    except OSError:
        return None
    match = re.search(rb"nCells:\s*(\d+)", head)
    return int(match.group(1)) if match else None


def mesh_signature(case: PathLike) -> tuple[int, str]:
    """The number of cells of ``<case>/constant/polyMesh`` and the SHA-1 of its points.

    The digest is that of the points as little-endian doubles, the one ``diffusionAggregate``
    computes to check a cloud's host cells (file ``cell``) against the mesh.

    Raises
    ------
    ReadError
        If the mesh files are missing or unreadable.
    """
    mesh = Path(case) / "constant" / "polyMesh"
    points = read_field_list(mesh / "points")
    n_cells = _mesh_n_cells(mesh.parent.parent / "0" / "x")
    if n_cells is None:
        owner = read_field_list(mesh / "owner")
        neighbour = read_field_list(mesh / "neighbour")
        n_cells = int(max(owner.max(initial=-1), neighbour.max(initial=-1))) + 1
    digest = hashlib.sha1(np.ascontiguousarray(points, dtype="<f8").tobytes()).hexdigest()
    return n_cells, digest


def read_vol_field(path: PathLike, n_cells: int | None = None) -> np.ndarray:
    """Read the cell values (``internalField``) of a ``volScalarField`` or ``volVectorField``.

    Also their ``::Internal`` (``DimensionedField``) forms, whose cell values are ``value``:
    e.g. a cloud's momentum source ``<time>/kinematicCloud:UTrans``.

    Parameters
    ----------
    path
        The field file, e.g. ``<case>/0/alpha.particles``.
    n_cells
        Number of cells, needed only when the field is ``uniform``; if not given it is taken
        from the ``note`` in ``constant/polyMesh/owner`` of the case the file is in.

    Returns
    -------
    numpy.ndarray
        ``(n,)`` for a scalar field, ``(n, 3)`` for a vector field (float64).

    Raises
    ------
    ReadError
        If the file is not a volume field or cannot be parsed.
    """
    scanner, header = _open(path)
    cls = header.get("class", "")
    internal = cls.endswith("::Internal")
    if cls.removesuffix("::Internal") not in VOL_CLASSES:
        raise scanner.error(
            f"class {cls!r} is not one of {', '.join(VOL_CLASSES)} (or their ::Internal)"
        )
    kind = VOL_CLASSES[cls.removesuffix("::Internal")]
    # a DimensionedField (volVectorField::Internal: a cloud's momentum source) has no
    # boundary: its cell values are the entry "value"
    entry = "value" if internal else "internalField"
    while True:
        if scanner.at_end():
            raise scanner.error(f"no {entry} entry")
        if scanner.word() == entry:
            break
        scanner.skip_entry()
    how = scanner.word()
    if how == "uniform":
        value = _parse_numbers(scanner, scanner.value_text().encode().translate(_PARENS), kind)
        if value.size != _NCOMP[kind]:
            raise scanner.error(f"internalField uniform value is not a {kind}")
        if n_cells is None:
            n_cells = _mesh_n_cells(scanner.path)
        if n_cells is None:
            raise scanner.error("internalField is uniform: pass n_cells (no polyMesh/owner found)")
        return _shape(np.tile(value, n_cells), kind, n_cells, scanner)
    if how != "nonuniform":
        raise scanner.error(f"internalField must be 'uniform' or 'nonuniform', not {how!r}")
    list_type = scanner.word()
    if list_type != f"List<{kind}>":
        raise scanner.error(f"internalField of a {cls} holds {list_type!r}, not List<{kind}>")
    values = _read_list(
        scanner, kind, _format_of(header, scanner.path), _arch(header, scanner.path)
    )
    scanner.expect(b";")
    return values


def read_boundary(case: PathLike) -> dict[str, dict[str, str]]:
    """Read ``constant/polyMesh/boundary`` of a case.

    Parameters
    ----------
    case
        The case folder (or a ``processor*`` folder).

    Returns
    -------
    dict
        Patch name -> its entries as text (``type``, ``nFaces``, ``startFace``, ...), in order.
    """
    path = Path(case) / "constant" / "polyMesh" / "boundary"
    scanner, _ = _open(path)
    n = scanner.integer()
    scanner.expect(b"(")
    patches: dict[str, dict[str, str]] = {}
    while scanner.peek() != b")":
        if scanner.at_end():
            raise scanner.error("unterminated list of patches")
        name = scanner.word()
        scanner.expect(b"{")
        entries: dict[str, str] = {}
        while scanner.peek() != b"}":
            if scanner.at_end():
                raise scanner.error(f"unterminated entry of patch {name!r}")
            key = scanner.word()
            entries[key] = scanner.value_text()
        scanner.pos += 1
        patches[name] = entries
    if n is not None and n != len(patches):
        raise scanner.error(f"declares {n} patches but lists {len(patches)}")
    return patches


def write_boundary(case: PathLike, patches: Mapping[str, Mapping[str, Entry]]) -> Path:
    """Write ``constant/polyMesh/boundary`` (e.g. after changing patch types).

    Parameters
    ----------
    case
        The case folder.
    patches
        Patch name -> entries, as returned by :func:`read_boundary`; ``nFaces`` and
        ``startFace`` must stay those of the mesh.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(case) / "constant" / "polyMesh" / "boundary"
    body = [f"{len(patches)}\n(\n"]
    for name, entries in patches.items():
        body.append(f"    {name}\n    {{\n{format_entries(entries, '        ')}    }}\n")
    body.append(")\n")
    header = _header("polyBoundaryMesh", "boundary", False, "constant/polyMesh")
    _atomic_write(path, [header, "".join(body).encode(), _FOOTER])
    return path


def read_poly_mesh(
    case: PathLike,
) -> tuple[FloatArray, list[IntArray], IntArray, IntArray]:
    """Read ``constant/polyMesh`` (points, faces, owner, neighbour), ASCII or binary.

    Returns
    -------
    points, faces, owner, neighbour
        ``(n_points, 3)``, a list of vertex-label arrays, ``(n_faces,)``, ``(n_internal,)``.
    """
    mesh = Path(case) / "constant" / "polyMesh"
    points = read_field_list(mesh / "points")
    owner = read_field_list(mesh / "owner").astype(np.int64)
    neighbour = read_field_list(mesh / "neighbour").astype(np.int64)
    scanner, header = _open(mesh / "faces")
    cls = header.get("class", "")
    if cls == "faceCompactList":
        binary = _format_of(header, mesh / "faces")
        arch = _arch(header, mesh / "faces")
        offsets = _read_list(scanner, "label", binary, arch).astype(np.int64)
        labels = _read_list(scanner, "label", binary, arch).astype(np.int64)
        faces = [labels[a:b] for a, b in zip(offsets[:-1], offsets[1:])]
    elif cls == "faceList":
        body = scanner.data[scanner.pos :].decode()
        start = body.index("(")
        faces = [
            np.array(m.group(1).split(), dtype=np.int64)
            for m in re.finditer(r"\d+\s*\(([^()]*)\)", body[start + 1 :])
        ]
    else:
        raise ReadError(mesh / "faces", f"unknown faces class {cls!r}")
    return points, faces, owner, neighbour


# ----------------------------------------------------------------------------------------- writing
def _format_scalar(value: float) -> str:
    if not math.isfinite(value):
        raise ValueError(f"{value!r} cannot be written to an OpenFOAM file")
    return repr(float(value))


def _format_value(value: Entry) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return _format_scalar(float(value))
    if isinstance(value, str):
        return value
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, Sequence):
        return "(" + " ".join(_format_value(item) for item in value) + ")"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as an OpenFOAM entry")


def format_entries(entries: Mapping[str, Entry], indent: str = "") -> str:
    """Format a mapping as OpenFOAM dictionary entries.

    Parameters
    ----------
    entries
        Keyword -> value. Nested mappings become sub-dictionaries, sequences (and arrays) become
        lists ``(a b c)``, bools ``true``/``false``, floats are written exactly (round-trip
        ``repr``), strings verbatim (quote them yourself where OpenFOAM needs quotes,
        e.g. ``'"Gauss linear"'``). ``None`` values are left out.
    indent
        Prefix of every line.

    Returns
    -------
    str
        The entries, one per line (sub-dictionaries over several lines).
    """
    lines = []
    for key, value in entries.items():
        if value is None:
            continue
        if isinstance(value, Mapping):
            lines.append(f"{indent}{key}\n{indent}{{")
            lines.append(format_entries(value, indent + "    ").rstrip("\n"))
            lines.append(f"{indent}}}")
        else:
            lines.append(f"{indent}{key:<15} {_format_value(value)};")
    return "\n".join(line for line in lines if line) + "\n"


def _header(
    cls: str,
    object_name: str,
    binary: bool,
    location: str | None,
    extra: Mapping[str, Entry] | None = None,
) -> bytes:
    entries: dict[str, Entry] = {
        "version": "2.0",
        "format": "binary" if binary else "ascii",
        "arch": f'"{DEFAULT_ARCH}"',
        "class": cls,
        "location": f'"{location}"' if location else None,
        "object": object_name,
        **(extra or {}),
    }
    return (
        _BANNER
        + b"FoamFile\n{\n"
        + format_entries(entries, "    ").encode()
        + b"}\n"
        + _SEPARATOR
        + b"\n"
    )


def _atomic_write(path: Path, chunks: Iterable[bytes | memoryview]) -> None:
    """Write to a temporary file in the same folder, then rename it over ``path``."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise WriteError(path, f"cannot create the file: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as stream:
            for chunk in chunks:
                stream.write(chunk)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise WriteError(path, f"cannot write: {exc.strerror or exc}") from None
        raise


def _as_array(path: Path, values: npt.ArrayLike, kind: str) -> np.ndarray:
    """Validate and convert values to the contiguous little-endian array written for a kind."""
    arr = np.asarray(values)
    if kind == "label":
        if arr.size and not np.issubdtype(arr.dtype, np.integer):
            raise WriteError(path, f"labels must be integers, got dtype {arr.dtype}")
        if arr.size and (arr.min() < -(2**31) or arr.max() >= 2**31):
            raise WriteError(path, "labels do not fit in 32 bits (arch label=32)")
        arr = np.ascontiguousarray(arr, dtype="<i4")
    else:
        if arr.size and not np.issubdtype(arr.dtype, np.number):
            raise WriteError(path, f"{kind}s must be numbers, got dtype {arr.dtype}")
        arr = np.ascontiguousarray(arr, dtype="<f8")
        if not np.isfinite(arr).all():
            raise WriteError(path, f"{kind} values must be finite (found NaN or inf)")
    expected = "(N, 3)" if kind == "vector" else "(N,)"
    if kind == "vector":
        if arr.size == 0:
            arr = arr.reshape(0, 3)
        ok = arr.ndim == 2 and arr.shape[1] == 3
    else:
        ok = arr.ndim == 1
    if not ok:
        raise WriteError(path, f"{kind} data must have shape {expected}, got {arr.shape}")
    return arr


def _list_chunks(arr: np.ndarray, kind: str, binary: bool) -> list[bytes | memoryview]:
    n = len(arr)
    if binary:
        if n == 0:
            return [b"\n0\n"]
        return [f"\n{n}\n(".encode(), memoryview(arr).cast("B"), b")"]
    if kind == "label":
        body = "\n".join(map(str, arr.tolist()))
    elif kind == "scalar":
        body = "\n".join(map(repr, arr.tolist()))
    else:
        body = ("(%r %r %r)\n" * n % tuple(arr.ravel().tolist())).rstrip("\n")
    return [f"\n{n}\n(\n".encode(), body.encode(), b"\n)\n" if n else b")\n"]


def write_field_list(
    path: PathLike,
    values: npt.ArrayLike,
    cls: str,
    object_name: str | None = None,
    binary: bool = True,
    location: str | None = None,
    header: Mapping[str, Entry] | None = None,
) -> Path:
    """Write a list file (``IOField`` / ``IOList``) that OpenFOAM reads.

    The file is written to a temporary file in the same folder and renamed, so readers never
    see a partial file.

    Parameters
    ----------
    path
        The file to write (parent folders are created).
    values
        ``(N,)`` for scalars and labels, ``(N, 3)`` for vectors. Must be finite.
    cls
        ``scalarField``, ``vectorField``, ``labelField`` (lagrangian fields) or ``scalarList``,
        ``vectorList``, ``labelList``.
    object_name
        The header's ``object``; defaults to the file name.
    binary
        Binary (``arch "LSB;label=32;scalar=64"``) or ASCII.
    location
        The header's ``location`` (e.g. ``"0/lagrangian/particles"``); left out if ``None``.
    header
        Further entries of the ``FoamFile`` header (strings are written as they are).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    WriteError
        If the class is unknown, the data has the wrong shape or is not finite, or the file
        cannot be written.
    """
    path = Path(path)
    if cls not in LIST_CLASSES:
        raise WriteError(
            path, f"unknown list class {cls!r} (expected one of {', '.join(LIST_CLASSES)})"
        )
    kind = LIST_CLASSES[cls]
    arr = _as_array(path, values, kind)
    chunks = [_header(cls, object_name or path.name, binary, location, header)]
    chunks += _list_chunks(arr, kind, binary)
    chunks.append(_FOOTER)
    _atomic_write(path, chunks)
    return path


def _patch_entries(patch_type: str, kind: str) -> dict[str, Entry]:
    zero = "uniform 0" if kind == "scalar" else "uniform (0 0 0)"
    if patch_type in ("calculated", "fixedValue", "processor", "processorCyclic"):
        return {"type": patch_type, "value": zero}
    return {"type": patch_type}


def write_vol_field(
    path: PathLike,
    values: npt.ArrayLike,
    name: str | None = None,
    boundary: Mapping[str, str | Mapping[str, Entry]] | None = None,
    dimensions: Sequence[int] = (0, 0, 0, 0, 0, 0, 0),
    binary: bool = True,
    patch_type: str = "zeroGradient",
) -> Path:
    """Write a ``volScalarField`` or ``volVectorField`` with the given cell values.

    Parameters
    ----------
    path
        The file, ``<case>/<time>/<name>``.
    values
        ``(n_cells,)`` (scalar field) or ``(n_cells, 3)`` (vector field).
    name
        The header's ``object``; defaults to the file name.
    boundary
        Patch name -> patch type, or -> the patch's entries. ``None``: every patch of
        ``<case>/constant/polyMesh/boundary`` gets ``patch_type``, except constraint patches
        (``empty``, ``cyclic``, ``processor``, ``symmetryPlane``, ...) which keep their own type.
    dimensions
        The seven SI exponents ``[kg m s K mol A cd]``.
    binary
        Binary or ASCII format.
    patch_type
        Type of non-constraint patches when ``boundary`` is ``None``: ``zeroGradient`` or
        ``calculated`` (written with ``value uniform 0``).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    WriteError
        If the data has the wrong shape or the boundary file cannot be read.
    """
    path = Path(path)
    arr = np.asarray(values)
    kind = "vector" if arr.ndim == 2 else "scalar"
    arr = _as_array(path, arr, kind)
    if boundary is None:
        try:
            patches = read_boundary(path.parent.parent)
        except ReadError as exc:
            raise WriteError(path, f"cannot take the patches from the mesh: {exc}") from None
        boundary = {
            patch: entries["type"] if entries.get("type") in CONSTRAINT_TYPES else patch_type
            for patch, entries in patches.items()
        }
    boundary_entries = {
        patch: _patch_entries(spec, kind) if isinstance(spec, str) else dict(spec)
        for patch, spec in boundary.items()
    }
    cls = "volScalarField" if kind == "scalar" else "volVectorField"
    dims = "[" + " ".join(str(int(d)) for d in dimensions) + "]"
    chunks = [
        _header(cls, name or path.name, binary, path.parent.name),
        f"dimensions      {dims};\n\ninternalField   nonuniform List<{kind}> ".encode(),
    ]
    chunks += _list_chunks(arr, kind, binary)
    chunks.append(
        (";\n\nboundaryField\n{\n" + format_entries(boundary_entries, "    ") + "}\n").encode()
    )
    chunks.append(_FOOTER)
    _atomic_write(path, chunks)
    return path
