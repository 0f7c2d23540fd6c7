"""NumPy ``.npz`` archives of particle arrays (SI units).

Arrays: ``positions`` ``(N, 3)`` (or ``x``, ``y``, ``z``), ``diameters`` (or ``d``, or
``radius``), optional ``velocities``, ``forces``, ``ids`` and a scalar ``time``.
"""

from __future__ import annotations

import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._exceptions import PathLike, ReadError, WriteError
from ._base import Snapshot, make_snapshot, register_format, single_snapshot

__all__ = ["read", "write"]


def read(path: PathLike) -> list[Snapshot]:
    """Read a ``.npz`` archive written by :func:`write` or by ``numpy.savez``.

    Returns
    -------
    list of Snapshot
        One snapshot.

    Raises
    ------
    ReadError
        If it is not an archive, or positions or diameters are missing.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ReadError(path, f"not a readable .npz archive: {exc}") from None
    found = ", ".join(sorted(arrays)) or "nothing"
    if "positions" in arrays:
        positions = arrays["positions"]
    elif all(k in arrays for k in "xyz"):
        positions = np.column_stack([arrays["x"], arrays["y"], arrays["z"]])
    else:
        raise ReadError(path, f"missing array positions (or x, y, z); the archive has {found}")
    if "diameters" in arrays or "d" in arrays:
        d = arrays.get("diameters", arrays.get("d"))
    elif "radius" in arrays:
        d = 2.0 * arrays["radius"]
    else:
        raise ReadError(path, f"missing array diameters (or d, radius); the archive has {found}")
    time = arrays.get("time")
    return [
        make_snapshot(
            path,
            positions,
            d,
            arrays.get("velocities"),
            arrays.get("forces"),
            arrays.get("ids"),
            None if time is None else float(time),
        )
    ]


def write(path: PathLike, snapshots: Snapshot | Sequence[Snapshot]) -> Path:
    """Write one snapshot as an uncompressed ``.npz`` archive.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    snap = single_snapshot(path, snapshots, "an .npz file")
    arrays: dict[str, Any] = {"positions": snap.positions, "diameters": snap.diameters}
    for key in ("velocities", "forces", "ids"):
        if getattr(snap, key) is not None:
            arrays[key] = getattr(snap, key)
    if snap.time is not None:
        arrays["time"] = np.float64(snap.time)
    try:
        with path.open("wb") as handle:
            np.savez(handle, **arrays)
    except OSError as exc:
        raise WriteError(path, f"cannot write: {exc.strerror or exc}") from None
    return path


register_format("npz", read, write, extensions=(".npz",), description="NumPy .npz arrays")
