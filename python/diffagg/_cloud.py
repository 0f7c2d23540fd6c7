"""The particle cloud as ``diffusionAggregate`` reads it.

Layout: ``<case>/<time>/lagrangian/<cloud>/`` holds IOField files

========  ============  ==========================================  ========
file      class         meaning                                     unit
========  ============  ==========================================  ========
``x``     vectorField   particle positions                          m
``d``     scalarField   particle diameters                          m
``U``     vectorField   particle velocities (optional)              m/s
``f``     vectorField   force of the fluid on each particle (opt.)  N
``cell``  labelField    host cell of each particle (optional)       --
========  ============  ==========================================  ========

(``x`` and not ``positions``: OpenFOAM's own ``positions`` file is barycentric.)

``cell`` carries the host cells of a cloud an OpenFOAM solver tracked on this very mesh (``diffagg
import`` of a DPMFoam cloud): ``diffusionAggregate`` then takes them as they are instead of
locating the particles. Its header holds the mesh's ``nCells`` and ``pointsSHA1`` (the SHA-1 of
``constant/polyMesh/points`` as little-endian doubles); the utility refuses the file on any other
mesh.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._exceptions import ConfigError, PathLike, ReadError
from ._foamio import mesh_signature, read_field_list, write_field_list

__all__ = ["Cloud", "cloud_path", "read_cloud", "read_particle_field", "write_cloud"]

DEFAULT_CLOUD = "particles"
_FILES = {"positions": "x", "diameters": "d", "velocities": "U", "forces": "f"}


@dataclass(frozen=True)
class Cloud:
    """Particle data of one cloud at one time.

    Attributes
    ----------
    positions
        ``(N, 3)`` particle centres (m).
    diameters
        ``(N,)`` particle diameters (m).
    velocities
        ``(N, 3)`` particle velocities (m/s), or ``None``.
    forces
        ``(N, 3)`` force of the fluid on each particle (N), or ``None``.
    """

    positions: npt.NDArray[np.float64]
    diameters: npt.NDArray[np.float64]
    velocities: npt.NDArray[np.float64] | None = None
    forces: npt.NDArray[np.float64] | None = None

    def __len__(self) -> int:
        return len(self.diameters)

    @property
    def volumes(self) -> npt.NDArray[np.float64]:
        """``(N,)`` particle volumes π d³/6 (m³)."""
        return np.pi * self.diameters**3 / 6.0


def cloud_path(case: PathLike, time: str = "0", cloud: str = DEFAULT_CLOUD) -> Path:
    """Return the folder ``<case>/<time>/lagrangian/<cloud>``."""
    return Path(case) / str(time) / "lagrangian" / cloud


def cloud_times(case: PathLike, cloud: str = DEFAULT_CLOUD) -> list[str]:
    """The time folders of ``case`` that hold ``cloud`` (files ``x`` and ``d``, or an OpenFOAM
    cloud's ``positions``/``coordinates``), in time order."""
    case = Path(case)
    found = []
    for folder in case.iterdir() if case.is_dir() else ():
        try:
            value = float(folder.name)
        except ValueError:
            continue
        where = folder / "lagrangian" / cloud
        if ((where / "x").is_file() and (where / "d").is_file()) or any(
            (where / name).is_file() for name in ("positions", "coordinates")
        ):
            found.append((value, folder.name))
    return [name for _, name in sorted(found)]


def case_fields(case: PathLike, time: str) -> list[str]:
    """Names of the field files in ``<case>/<time>/`` (sorted)."""
    folder = Path(case) / str(time)
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))


def latest_time(case: PathLike, cloud: str = DEFAULT_CLOUD, field: str | None = None) -> str:
    """The latest time folder of ``case`` with ``cloud`` (and, if given, the field ``field``).

    Raises
    ------
    ReadError
        If no time has the cloud (the message names the case's time folders), or none with the
        cloud has the field (it lists the fields of the latest one).
    """
    times = cloud_times(case, cloud)
    if not times:
        numeric = []
        for p in Path(case).iterdir() if Path(case).is_dir() else ():
            try:
                float(p.name)
                numeric.append(p.name)
            except ValueError:
                pass
        raise ReadError(
            case,
            f"no time folder holds the cloud {cloud!r} (<time>/lagrangian/{cloud}/x and d); "
            f"time folders: {' '.join(sorted(numeric, key=float)) or 'none'}",
        )
    if field is None:
        return times[-1]
    with_field = [t for t in times if (Path(case) / t / field).is_file()]
    if not with_field:
        raise ReadError(
            Path(case) / times[-1],
            f"no field {field} at any time with the cloud {cloud!r} (not aggregated yet: diffagg run; or misspelled?); "
            f"fields at {times[-1]}: {' '.join(case_fields(case, times[-1])) or 'none'}",
        )
    return with_field[-1]


def _vectors(name: str, values: npt.ArrayLike, n: int | None) -> npt.NDArray[np.float64]:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ConfigError(f"{name} must have shape (N, 3), got {arr.shape}")
    if n is not None and len(arr) != n:
        raise ConfigError(f"{name} has {len(arr)} rows but there are {n} particles")
    if not np.isfinite(arr).all():
        bad = int(np.flatnonzero(~np.isfinite(arr).all(axis=1))[0])
        raise ConfigError(f"{name} must be finite: particle {bad} has {arr[bad].tolist()}")
    return arr


def _check(
    positions: npt.ArrayLike,
    diameters: npt.ArrayLike,
    velocities: npt.ArrayLike | None,
    forces: npt.ArrayLike | None,
) -> Cloud:
    pos = _vectors("positions", positions, None)
    n = len(pos)
    try:
        d = np.asarray(diameters, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError("diameters must be numbers") from None
    if d.ndim == 0:
        d = np.full(n, float(d))
    if d.shape != (n,):
        raise ConfigError(f"diameters must have shape ({n},) like the positions, got {d.shape}")
    bad = np.flatnonzero(~(np.isfinite(d) & (d > 0)))
    if bad.size:
        raise ConfigError(
            f"diameters must be finite and > 0: particle {int(bad[0])} has {d[bad[0]]!r} "
            f"({bad.size} bad in all)"
        )
    vel = None if velocities is None else _vectors("velocities", velocities, n)
    frc = None if forces is None else _vectors("forces", forces, n)
    return Cloud(pos, d, vel, frc)


def write_cloud(
    case: PathLike,
    positions: npt.ArrayLike,
    diameters: npt.ArrayLike,
    velocities: npt.ArrayLike | None = None,
    forces: npt.ArrayLike | None = None,
    time: str = "0",
    cloud: str = DEFAULT_CLOUD,
    binary: bool = True,
    cells: npt.ArrayLike | None = None,
    nprocs: int = 1,
) -> Path:
    """Validate particle data and write it as a cloud ``diffusionAggregate`` reads.

    Nothing is written unless all the data is valid. Optional fields that are not given are
    removed from the cloud folder if a previous cloud left them there.

    Parameters
    ----------
    case
        The OpenFOAM case folder.
    positions
        ``(N, 3)`` particle centres (m).
    diameters
        ``(N,)`` diameters (m), all > 0; a scalar means the same diameter for all.
    velocities
        Optional ``(N, 3)`` velocities (m/s).
    forces
        Optional ``(N, 3)`` forces of the fluid on the particles (N).
    time
        Time folder name.
    cloud
        Cloud name.
    binary
        Binary (default, fast) or ASCII files.
    cells
        Optional ``(N,)`` host cells in the case's mesh (file ``cell``, stamped with the mesh's
        cell count and points SHA-1); only for particles tracked on this very mesh.
    nprocs
        With ``nprocs > 1``, a decomposed cloud: each particle goes to
        ``processor<r>/<time>/lagrangian/<cloud>/`` of the rank ``r`` whose cell centre is
        nearest (the case must be decomposed for ``nprocs`` ranks; ``diffusionAggregate
        -parallel`` hands particles on to the rank that owns them). Every part is written,
        empty ones too; the header of each ``x`` records ``nProcs``.

    Returns
    -------
    pathlib.Path
        The cloud folder (of ``processor0`` when decomposed).

    Raises
    ------
    ConfigError
        If the data is invalid (wrong shape, non-finite values, diameters <= 0, unequal lengths,
        host cells that are not cells of the mesh), or ``nprocs`` does not match the case's
        decomposition or comes with ``cells``.
    WriteError
        If a file cannot be written.
    """
    data = _check(positions, diameters, velocities, forces)
    if nprocs > 1:
        if cells is not None:
            raise ConfigError(
                "host cells are not written into a decomposed cloud: decompose an OpenFOAM "
                "cloud with decomposePar and read it with cloudFormat openfoam"
            )
        from ._decompose import particle_ranks

        ranks = particle_ranks(case, data.positions, nprocs)
        folders = []
        for rank in range(nprocs):
            part = np.flatnonzero(ranks == rank)
            folders.append(
                _write_files(
                    Path(case) / f"processor{rank}",
                    time,
                    cloud,
                    Cloud(*(None if v is None else v[part] for v in _fields(data))),
                    binary,
                    {"nProcs": str(nprocs)},
                )
            )
        return folders[0]
    folder = cloud_path(case, time, cloud)
    location = f"{time}/lagrangian/{cloud}"
    host = None
    if cells is not None:
        host = np.asarray(cells)
        n_cells, sha1 = mesh_signature(case)
        if host.shape != (len(data),) or not np.issubdtype(host.dtype, np.integer):
            raise ConfigError(f"cells must be {len(data)} integers, got shape {host.shape}")
        bad = np.flatnonzero((host < 0) | (host >= n_cells))
        if bad.size:
            raise ConfigError(
                f"cells: particle {int(bad[0])} has cell {int(host[bad[0]])}, not a cell of "
                f"the mesh of {case} ({n_cells} cells)"
            )
    _write_files(case, time, cloud, data, binary)
    if host is None:
        (folder / "cell").unlink(missing_ok=True)
    else:
        signature = {"nCells": str(n_cells), "pointsSHA1": f'"{sha1}"'}
        write_field_list(
            folder / "cell", host, "labelField", binary=binary, location=location, header=signature
        )
    return folder


def _fields(data: Cloud) -> list[npt.NDArray[np.float64] | None]:
    return [getattr(data, attr) for attr in _FILES]


def _write_files(
    case: PathLike,
    time: str,
    cloud: str,
    data: Cloud,
    binary: bool,
    header: dict[str, str] | None = None,
) -> Path:
    """The files x, d, U, f of a cloud (optional ones not given are removed)."""
    folder = cloud_path(case, time, cloud)
    location = f"{time}/lagrangian/{cloud}"
    for attr, name in _FILES.items():
        values = getattr(data, attr)
        path = folder / name
        if values is None:
            path.unlink(missing_ok=True)
            continue
        cls = "scalarField" if values.ndim == 1 else "vectorField"
        extra = header if name == "x" else None
        write_field_list(path, values, cls, name, binary=binary, location=location, header=extra)
    if header is not None:
        (folder / "cell").unlink(missing_ok=True)
    return folder


def read_cloud(case: PathLike, time: str = "0", cloud: str = DEFAULT_CLOUD) -> Cloud:
    """Read a cloud written by :func:`write_cloud` (or by any tool using the same layout).

    Parameters
    ----------
    case
        The OpenFOAM case folder.
    time
        Time folder name.
    cloud
        Cloud name.

    Returns
    -------
    Cloud
        The particle data; ``velocities`` / ``forces`` are ``None`` where their file is absent.

    Raises
    ------
    ReadError
        If ``x`` or ``d`` is missing or unreadable, or the files disagree in length or kind.
    """
    folder = cloud_path(case, time, cloud)
    arrays = {}
    for attr, name in _FILES.items():
        path = folder / name
        if not path.is_file():
            if attr in ("positions", "diameters"):
                raise ReadError(path, f"missing: a cloud needs the files x and d in {folder}")
            arrays[attr] = None
            continue
        values = read_field_list(path)
        if values.dtype.kind != "f" or values.ndim != (1 if name == "d" else 2):
            kind = "scalarField" if name == "d" else "vectorField"
            raise ReadError(path, f"expected a {kind}")
        if attr != "positions" and len(values) != len(arrays["positions"]):
            raise ReadError(path, f"has {len(values)} entries but x has {len(arrays['positions'])}")
        arrays[attr] = values
    return Cloud(**arrays)


def read_particle_field(
    case: PathLike, name: str, time: str = "0", cloud: str = DEFAULT_CLOUD
) -> npt.NDArray[np.float64]:
    """Read the values of a cell field sampled at the particles by ``diffusionAggregate``.

    The utility writes ``<time>/lagrangian/<cloud>/<name>@p`` (its ``interpolation`` sub-
    dictionary), one value per particle in the input order of the cloud.

    Parameters
    ----------
    case
        The OpenFOAM case folder.
    name
        The sampled cell field, e.g. ``"U.air"``.
    time
        Time folder name.
    cloud
        Cloud name.

    Returns
    -------
    numpy.ndarray
        ``(N,)`` for a scalar field, ``(N, 3)`` for a vector field.

    Raises
    ------
    ReadError
        If the file is missing or unreadable.
    """
    path = cloud_path(case, time, cloud) / f"{name}@p"
    if not path.is_file():
        raise ReadError(path, f"no sampled values of {name} (is it in interpolation.fields?)")
    return read_field_list(path)
