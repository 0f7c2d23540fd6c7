"""DEM particle data formats: one module per format, each with ``read`` (and ``write``).

================  =================================================  =====================
name (aliases)    what                                               module
================  =================================================  =====================
``liggghts``      LIGGGHTS/LAMMPS ``dump custom`` text, any number   :mod:`.liggghts`
(lammps, dump)    of snapshots per file
``openfoam``      OpenFOAM lagrangian clouds (DPMFoam, MPPICFoam):   :mod:`.openfoam_cloud`
(dpmfoam, ...)    a cloud, time or case folder (read only)
``csv``           one particle per row, columns by name and unit     :mod:`.csv`
``npz``           numpy arrays                                       :mod:`.npz`
================  =================================================  =====================

Every reader returns a list of :class:`Snapshot` in SI units. A new format is one module that
defines ``read(path, **options) -> list[Snapshot]`` and calls :func:`register_format`.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .._exceptions import PathLike, ReadError, WriteError
from . import csv, liggghts, npz, openfoam_cloud
from ._base import (
    UNIT_STYLES,
    Format,
    Snapshot,
    available_formats,
    find_format,
    format_time,
    make_snapshot,
    register_format,
)
from ._import import expand_sources, import_dem

__all__ = [
    "UNIT_STYLES",
    "Format",
    "Snapshot",
    "available_formats",
    "csv",
    "expand_sources",
    "find_format",
    "format_time",
    "import_dem",
    "liggghts",
    "make_snapshot",
    "npz",
    "openfoam_cloud",
    "read",
    "register_format",
    "write",
]


def read(path: PathLike, format: str | None = None, **options: Any) -> list[Snapshot]:
    """Read DEM particle data from one file or folder.

    Parameters
    ----------
    path
        A file (format from its extension unless ``format`` is given) or an OpenFOAM folder.
    format
        A registered format name (see :func:`available_formats`).
    **options
        Options of the format's reader (e.g. ``units``, ``dt`` for ``liggghts``; ``parcels``
        for ``openfoam``).

    Returns
    -------
    list of Snapshot
        The snapshots in the source, in order, in SI units.

    Raises
    ------
    ReadError
        If the format is unknown, an option is not one of the reader's, or the data is bad.
    """
    entry = find_format(path, format)
    try:
        inspect.signature(entry.read).bind(path, **options)
    except TypeError:
        allowed = [p for p in inspect.signature(entry.read).parameters if p != "path"]
        raise ReadError(
            path,
            f"the {entry.name} reader takes no option {', '.join(sorted(set(options) - set(allowed)))}"
            f" (its options: {', '.join(allowed) or 'none'})",
        ) from None
    return entry.read(path, **options)


def write(
    path: PathLike,
    snapshots: Snapshot | Sequence[Snapshot],
    format: str | None = None,
    **options: Any,
) -> Path:
    """Write snapshots in a registered format (e.g. to make test inputs).

    Raises
    ------
    WriteError
        If the format is read-only or cannot hold the data.
    """
    try:
        entry = find_format(path, format)
    except ReadError as exc:
        raise WriteError(path, exc.message) from None
    if entry.write is None:
        raise WriteError(path, f"the {entry.name} format is read-only")
    return entry.write(path, snapshots, **options)
