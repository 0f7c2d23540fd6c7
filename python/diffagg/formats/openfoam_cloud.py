"""OpenFOAM lagrangian clouds written by DPMFoam, MPPICFoam and the other Cloud solvers.

A cloud folder ``<case>/<time>/lagrangian/<cloud>/`` holds one file per parcel property. Read:

==============  =========================================================================
file            use
==============  =========================================================================
``positions``   parcel centres: the pre-v1706 ``Cloud<...>`` position file, ASCII
                ``(x y z) celli`` or binary; OpenFOAM v1706+ writes it next to the
                barycentric ``coordinates`` while ``writeLagrangianPositions`` is on (the
                default of v1912's ``etc/controlDict``)
``d``           parcel diameter (m)
``U``           parcel velocity (m/s), optional
``nParticle``   particles per parcel: required where the parcels carry it (KinematicParcel
                and its kin: DPMFoam, MPPICFoam), else 1
``origId``      ids, optional
==============  =========================================================================

**Parcels.** A parcel stands for ``nParticle`` identical particles. ``diffusionAggregate`` has
no per-particle weight, so a parcel is written as (``parcels=``):

``"repeat"`` (default)
    ``nParticle`` copies of the particle at the parcel's position: volume, momentum and force
    are exact and the diameter stays ``d`` (so a relative bandwidth keeps its meaning).
    ``nParticle`` must be a whole number (within 1e-6); DPMFoam's and MPPICFoam's
    ``parcelBasisType fixed; nParticle 1;`` (the Goldschmidt tutorials) are.
``"volume"``
    one sphere of equal total volume, ``d * nParticle**(1/3)`` (volume and momentum exact; a
    relative bandwidth then refers to the larger diameter -- prefer ``bandwidthMode absolute``).
``"parcel"``
    one particle of diameter ``d`` per parcel, ``nParticle`` ignored (volume not conserved).

**Host cells.** The solver knows each parcel's cell (the ``celli`` of ``positions``); the
snapshot keeps it (``cells``, repeated with the parcels) with the case it refers to (``mesh_case``,
the case folder above ``<time>/lagrangian/<cloud>`` when it has a ``constant/polyMesh``), so that
an import into that same mesh writes the ``cell`` file and ``diffusionAggregate`` takes the cells
as they are: a parcel on a face stays in the cell the solver tracked it into.

**Forces.** A Cloud's ``f`` file (CollidingParcel) is the *collision* force, not the fluid
force, so no force is read unless ``forces=`` names a per-particle vector field of the cloud;
with ``"repeat"`` it is copied, with ``"volume"`` multiplied by ``nParticle``.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._exceptions import PathLike, ReadError
from .._foamio import _arch, _format_of, _open, read_field_list, read_header
from ._base import Snapshot, make_snapshot, register_format

__all__ = ["cloud_folders", "read", "read_positions", "read_positions_cells"]

PARCEL_MODES = ("repeat", "volume", "parcel")
_ASCII_POSITION = re.compile(rb"\(\s*(\S+)\s+(\S+)\s+(\S+)\s*\)\s*(-?\d+)")  # "(x y z) celli"


def read_positions(path: PathLike) -> npt.NDArray[np.float64]:
    """Parcel centres from a Cloud ``positions`` file (ASCII or binary, any ``arch``).

    Raises
    ------
    ReadError
        If the file is not a Cloud positions file, is truncated or its size does not match.
    """
    return read_positions_cells(path)[0]


def read_positions_cells(
    path: PathLike,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Parcel centres and host cells from a Cloud ``positions`` file.

    Raises
    ------
    ReadError
        If the file is not a Cloud positions file, is truncated or its size does not match.
    """
    scanner, header = _open(path)
    cls = header.get("class", "")
    if not cls.startswith("Cloud<"):
        raise ReadError(path, f"class {cls!r} is not a Cloud positions file (Cloud<...>)")
    binary = _format_of(header, scanner.path)
    order, label_size, scalar_size = _arch(header, scanner.path)
    n = scanner.integer()
    if n is None:
        raise scanner.error("expected the number of parcels")
    if n == 0 and scanner.peek() != b"(":
        return np.empty((0, 3)), np.empty(0, dtype=np.int64)
    scanner.expect(b"(")
    data = scanner.data
    if binary:
        # each parcel: '(' + 3 scalars + one label (the cell) + ')', then a newline
        record = 3 * scalar_size + label_size
        dtype = np.dtype(
            [
                ("open", "S1"),
                ("x", f"{order}f{scalar_size}", 3),
                ("cell", f"{order}i{label_size}"),
                ("close", "S1"),
                ("nl", "S1"),
            ]
        )
        scanner.skip()
        start = scanner.pos
        if start + n * dtype.itemsize > len(data):
            raise scanner.error(
                f"truncated binary positions: {n} parcels need {n * dtype.itemsize} bytes "
                f"of {record}-byte records, only {len(data) - start} follow"
            )
        table = np.frombuffer(data, dtype=dtype, count=n, offset=start)
        if not (np.all(table["open"] == b"(") and np.all(table["close"] == b")")):
            raise scanner.error(
                "binary positions records are not '(' x y z celli ')' "
                f"with arch {header.get('arch', 'LSB;label=32;scalar=64')!r}"
            )
        return table["x"].astype(np.float64), table["cell"].astype(np.int64)
    end = data.rfind(b")")
    rows = _ASCII_POSITION.findall(data, scanner.pos, end + 1)
    if len(rows) != n:
        raise scanner.error(f"the list declares {n} parcels but holds {len(rows)}")
    try:
        table = np.array(rows)
        return table[:, :3].astype(np.float64).reshape(n, 3), table[:, 3].astype(np.int64)
    except ValueError:
        raise scanner.error("invalid numbers in an ASCII positions list") from None


def _time_key(name: str) -> float:
    try:
        return float(name)
    except ValueError:
        return float("nan")


def cloud_folders(path: PathLike, cloud: str | None = None) -> list[Path]:
    """The cloud folders a path stands for, in time order.

    ``path`` is a cloud folder (holding ``positions``), a time folder (its ``lagrangian/``
    holds one cloud, or ``cloud``), or a case folder (every time holding the cloud).

    Raises
    ------
    ReadError
        If no cloud is found, or several clouds are and ``cloud`` is not given.
    """
    path = Path(path)
    if (path / "positions").is_file() or (path / "coordinates").is_file():
        return [path]
    if (path / "lagrangian").is_dir():
        names = sorted(p.name for p in (path / "lagrangian").iterdir() if p.is_dir())
        if cloud is None:
            if len(names) != 1:
                raise ReadError(
                    path, f"{len(names)} clouds in lagrangian/ ({' '.join(names)}); pass cloud="
                )
            cloud = names[0]
        if cloud not in names:
            raise ReadError(path, f"no cloud {cloud!r} in lagrangian/ (found: {' '.join(names)})")
        return [path / "lagrangian" / cloud]
    if not path.is_dir():
        raise ReadError(path, "no such folder")
    times = sorted(
        (p for p in path.iterdir() if p.is_dir() and not np.isnan(_time_key(p.name))),
        key=lambda p: _time_key(p.name),
    )
    found = []
    names = set()
    for folder in times:
        if (folder / "lagrangian").is_dir():
            here = {p.name for p in (folder / "lagrangian").iterdir() if p.is_dir()}
            names |= here
            if cloud is not None and cloud in here:
                found.append(folder / "lagrangian" / cloud)
            elif cloud is None and len(here) == 1:
                found.append(folder / "lagrangian" / next(iter(here)))
    if cloud is None and len(names) > 1:
        raise ReadError(path, f"several clouds ({' '.join(sorted(names))}); pass cloud=")
    if not found:
        hint = (
            " (a decomposed case? run reconstructPar first)"
            if (path / "processor0").is_dir()
            else ""
        )
        raise ReadError(path, f"no lagrangian cloud in any time folder{hint}")
    return found


#: parcels of OpenFOAM's intermediate library (KinematicParcel and those derived from it)
_NPARTICLE_PARCELS = re.compile(r"Kinematic|Thermo|Reacting|Spray|MPPIC")


def _carries_nparticle(folder: Path) -> bool:
    """True if the parcels of a cloud stand for nParticle particles each: the class of its
    positions file names a KinematicParcel type, or KinematicParcel's other fields are there
    (decomposePar writes the parts' position files as ``Cloud<passiveParticle>``)."""
    if (folder / "dTarget").is_file() or all((folder / f).is_file() for f in ("rho", "age")):
        return True
    return bool(_NPARTICLE_PARCELS.search(read_header(folder / "positions").get("class", "")))


def _read_one(folder: Path, parcels: str, forces: str | None) -> Snapshot:
    if not (folder / "positions").is_file():
        raise ReadError(
            folder / "positions",
            "missing: only the barycentric 'coordinates' file is there; rerun the solver with "
            "'InfoSwitches { writeLagrangianPositions 1; }' in system/controlDict",
        )
    x, cells = read_positions_cells(folder / "positions")
    n = len(x)
    if n == 0:
        raise ReadError(folder / "positions", "no parcels (zero particles)")

    def field(name: str, required: bool, ndim: int) -> npt.NDArray[np.float64] | None:
        path = folder / name
        if not path.is_file():
            if required:
                raise ReadError(path, f"missing: the cloud in {folder} has no {name} file")
            return None
        values = read_field_list(path)
        if values.ndim != ndim or len(values) != n:
            raise ReadError(
                path,
                f"has shape {values.shape}, expected {n} {'vectors' if ndim == 2 else 'values'} like positions",
            )
        return values.astype(np.float64)

    d = field("d", True, 1)
    u = field("U", False, 2)
    count = field("nParticle", _carries_nparticle(folder) and parcels != "parcel", 1)
    frc = field(forces, True, 2) if forces is not None else None
    ids_path = folder / "origId"
    ids = read_field_list(ids_path) if ids_path.is_file() else None
    if count is None or parcels == "parcel":
        count = np.ones(n)
    if not np.all(np.isfinite(count) & (count > 0)):
        raise ReadError(folder / "nParticle", "nParticle must be finite and > 0")
    if parcels == "repeat":
        whole = np.rint(count)
        if not np.allclose(count, whole, rtol=1e-6, atol=0):
            bad = int(np.flatnonzero(~np.isclose(count, whole, rtol=1e-6, atol=0))[0])
            raise ReadError(
                folder / "nParticle",
                f"parcel {bad} has nParticle {count[bad]!r}, not a whole number: use "
                "parcels='volume' (equal-volume spheres) to import it",
            )
        reps = whole.astype(np.int64)
        x, d = np.repeat(x, reps, axis=0), np.repeat(d, reps)
        u = None if u is None else np.repeat(u, reps, axis=0)
        frc = None if frc is None else np.repeat(frc, reps, axis=0)
        ids = None if ids is None else np.repeat(ids, reps)
        cells = np.repeat(cells, reps)
    elif parcels == "volume":
        d = d * np.cbrt(count)
        frc = None if frc is None else frc * count[:, None]
    try:
        time = float(folder.parent.parent.name)
    except ValueError:
        time = None
    snap = make_snapshot(folder, x, d, u, frc, ids, time, None)
    case = folder.parent.parent.parent
    mesh_case = case if (case / "constant" / "polyMesh" / "points").is_file() else None
    return dataclasses.replace(snap, cells=cells, mesh_case=mesh_case)


def read(
    path: PathLike,
    cloud: str | None = None,
    parcels: str = "repeat",
    forces: str | None = None,
) -> list[Snapshot]:
    """Read an OpenFOAM lagrangian cloud, one snapshot per time folder.

    Parameters
    ----------
    path
        A cloud folder (``<case>/<time>/lagrangian/<cloud>``), a time folder, or a case folder
        (every time that holds the cloud).
    cloud
        Cloud name (``kinematicCloud`` ...) when there are several.
    parcels
        How a parcel of ``nParticle`` particles is written: ``"repeat"``, ``"volume"`` or
        ``"parcel"`` (see the module notes).
    forces
        Name of a per-particle vector field of the cloud to read as the fluid force.

    Returns
    -------
    list of Snapshot
        One per cloud folder; ``time`` is the time folder's value.

    Raises
    ------
    ReadError
        If the cloud, its ``positions`` or ``d`` is missing, files disagree in length, there are
        no parcels, or ``nParticle`` is not whole with ``parcels="repeat"``.
    """
    if parcels not in PARCEL_MODES:
        raise ReadError(path, f"unknown parcels mode {parcels!r} (use {', '.join(PARCEL_MODES)})")
    return [_read_one(folder, parcels, forces) for folder in cloud_folders(path, cloud)]


register_format(
    "openfoam",
    read,
    None,
    extensions=(),
    description="OpenFOAM lagrangian cloud (DPMFoam, MPPICFoam): a cloud, time or case folder",
    aliases=("dpmfoam", "mppicfoam", "foam"),
)
