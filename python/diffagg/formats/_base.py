"""The snapshot type every DEM reader returns, the format registry and unit conversions."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._cloud import Cloud, _check
from .._exceptions import ConfigError, PathLike, ReadError, WriteError

__all__ = [
    "UNIT_STYLES",
    "Format",
    "Snapshot",
    "available_formats",
    "find_format",
    "make_snapshot",
    "register_format",
    "single_snapshot",
    "unit_scales",
]


@dataclass(frozen=True)
class Snapshot(Cloud):
    """One snapshot of DEM particle data, in SI units: a :class:`diffagg.Cloud` plus its origin.

    Attributes
    ----------
    positions, diameters, velocities, forces
        As in :class:`diffagg.Cloud` (m, m, m/s, N); ``velocities``/``forces`` may be ``None``.
    ids
        ``(N,)`` particle ids from the source (``None`` if it has none).
    time
        Physical time of the snapshot (s), if the source gives one (or a ``dt`` was given).
    step
        Time-step number (a dump's ``ITEM: TIMESTEP``), if any.
    source
        The file or folder the snapshot was read from.
    cells
        ``(N,)`` host cells, when the source is a cloud an OpenFOAM solver tracked on a mesh.
    mesh_case
        The case whose ``constant/polyMesh`` those cells refer to.
    columns
        What was read from where, e.g. ``{"diameters": "2 * radius", "forces": "(not read)"}``
        (readers that know it; printed by ``diffagg import``).
    extra
        Other columns a reader was asked for, by name, as the source holds them.
    """

    ids: npt.NDArray[np.int64] | None = None
    time: float | None = None
    step: int | None = None
    source: Path | None = None
    cells: npt.NDArray[np.int64] | None = None
    mesh_case: Path | None = None
    columns: dict[str, str] | None = None
    extra: dict[str, npt.NDArray[np.float64]] | None = None

    @property
    def time_name(self) -> str:
        """Name of the time folder this snapshot goes to: its time, else its step, else ``0``."""
        if self.time is not None:
            return format_time(self.time)
        if self.step is not None:
            return str(self.step)
        return "0"


def single_snapshot(path: Path, snapshots: Snapshot | Sequence[Snapshot], what: str) -> Snapshot:
    """The one snapshot a single-snapshot format (``what``, e.g. "a CSV file") can hold.

    Raises
    ------
    WriteError
        If ``snapshots`` holds more or fewer than one.
    """
    items = [snapshots] if isinstance(snapshots, Snapshot) else list(snapshots)
    if len(items) != 1:
        raise WriteError(path, f"{what} holds one snapshot, got {len(items)}")
    return items[0]


def format_time(value: float) -> str:
    """An OpenFOAM time-folder name (``general`` format, 12 significant digits)."""
    text = f"{float(value):.12g}"
    return "0" if text == "-0" else text


def make_snapshot(
    path: PathLike,
    positions: npt.ArrayLike,
    diameters: npt.ArrayLike,
    velocities: npt.ArrayLike | None = None,
    forces: npt.ArrayLike | None = None,
    ids: npt.ArrayLike | None = None,
    time: float | None = None,
    step: int | None = None,
    where: str = "",
) -> Snapshot:
    """Validate particle data read from ``path`` and wrap it as a :class:`Snapshot`.

    Parameters
    ----------
    path
        The source file, named in errors.
    positions, diameters, velocities, forces
        Arrays in SI units (see :class:`diffagg.Cloud`).
    ids
        Optional particle ids.
    time, step
        Optional time (s) and step number.
    where
        Extra location text for errors (e.g. ``"snapshot at step 100"``).

    Raises
    ------
    ReadError
        If there are no particles, or the data is invalid (non-finite values, diameters <= 0,
        lengths that disagree); the message names ``path``.
    """
    prefix = f"{where}: " if where else ""
    n = len(np.asarray(diameters).reshape(-1)) if np.ndim(diameters) else None
    if n == 0 or (n is None and len(np.asarray(positions)) == 0):
        raise ReadError(path, f"{prefix}no particles (zero atoms)")
    try:
        cloud = _check(positions, diameters, velocities, forces)
    except ConfigError as exc:
        raise ReadError(path, f"{prefix}{exc}") from None
    id_array = None
    if ids is not None:
        id_array = np.asarray(ids).astype(np.int64)
        if id_array.shape != (len(cloud),):
            raise ReadError(path, f"{prefix}ids have shape {id_array.shape}, not ({len(cloud)},)")
    return Snapshot(
        cloud.positions,
        cloud.diameters,
        cloud.velocities,
        cloud.forces,
        id_array,
        None if time is None else float(time),
        None if step is None else int(step),
        Path(path),
    )


# ------------------------------------------------------------------------------------------ units
#: SI value of one unit of length, velocity, force and time, per LAMMPS/LIGGGHTS ``units`` style.
#: ``lj`` (reduced units) has no SI value and is refused.
UNIT_STYLES: dict[str, dict[str, float]] = {
    "si": {"length": 1.0, "velocity": 1.0, "force": 1.0, "time": 1.0},
    "cgs": {"length": 1e-2, "velocity": 1e-2, "force": 1e-5, "time": 1.0},
    "micro": {"length": 1e-6, "velocity": 1.0, "force": 1e-9, "time": 1e-6},
    "nano": {"length": 1e-9, "velocity": 1.0, "force": 1e-12, "time": 1e-9},
    "metal": {"length": 1e-10, "velocity": 1e2, "force": 1.602176634e-9, "time": 1e-12},
    "real": {
        "length": 1e-10,
        "velocity": 1e5,
        "force": 4184.0 / 6.02214076e23 / 1e-10,
        "time": 1e-15,
    },
}


def unit_scales(path: PathLike, units: str) -> dict[str, float]:
    """SI factors of a ``units`` style; :class:`ReadError` naming ``path`` if it is unknown."""
    key = str(units).strip().lower()
    if key not in UNIT_STYLES:
        raise ReadError(
            path, f"unknown units {units!r} (known: {', '.join(UNIT_STYLES)}; 'lj' is reduced)"
        )
    return UNIT_STYLES[key]


# --------------------------------------------------------------------------------------- registry
Reader = Callable[..., list[Snapshot]]
Writer = Callable[..., Path]


@dataclass(frozen=True)
class Format:
    """A registered DEM data format.

    Attributes
    ----------
    name
        Registry name (``"liggghts"``, ``"openfoam"``, ``"csv"``, ``"npz"`` ...).
    read
        ``read(path, **options) -> list[Snapshot]``.
    write
        ``write(path, snapshots, **options) -> pathlib.Path``, or ``None`` (read-only format).
    extensions
        File name endings that select this format when none is given (``".dump"`` ...).
    description
        One line for ``--help`` and error messages.
    """

    name: str
    read: Reader
    write: Writer | None
    extensions: tuple[str, ...] = ()
    description: str = ""


_FORMATS: dict[str, Format] = {}
_ALIASES: dict[str, str] = {}


def register_format(
    name: str,
    read: Reader,
    write: Writer | None = None,
    extensions: Sequence[str] = (),
    description: str = "",
    aliases: Sequence[str] = (),
) -> Format:
    """Register a DEM data format under ``name`` (and ``aliases``), replacing any earlier one.

    Adding a format is one module that defines ``read`` (and optionally ``write``) and calls
    this function; :func:`diffagg.import_dem` then accepts ``format=name`` and the extensions.

    Returns
    -------
    Format
        The registered entry.
    """
    entry = Format(name, read, write, tuple(e.lower() for e in extensions), description)
    _FORMATS[name] = entry
    for alias in (name, *aliases):
        _ALIASES[alias.lower()] = name
    return entry


def available_formats() -> list[str]:
    """Names of the registered formats."""
    return sorted(_FORMATS)


def find_format(path: PathLike, format: str | None = None) -> Format:
    """The format named ``format``, or the one a path's extension (or a folder) implies.

    Raises
    ------
    ReadError
        If the name is not registered, or no format matches the path.
    """
    if format is not None:
        key = _ALIASES.get(format.lower())
        if key is None:
            raise ReadError(
                path, f"unknown format {format!r} (known: {', '.join(available_formats())})"
            )
        return _FORMATS[key]
    path = Path(path)
    if path.is_dir():
        return _FORMATS["openfoam"]
    name = path.name.lower()
    for entry in _FORMATS.values():
        if any(name.endswith(ext) for ext in entry.extensions):
            return entry
    if name.startswith("dump") or ".dump" in name:
        return _FORMATS["liggghts"]
    known = ", ".join(f"{f.name} ({' '.join(f.extensions)})" for f in _FORMATS.values())
    raise ReadError(path, f"cannot tell the format from the name; pass format= one of: {known}")
