"""What ``diffagg profiles`` reads of one written time of a bed run, from the time's fields or
from the summary of them kept when they are dropped.

A profile needs, of every written time after the averaging's start, fieldAverage1's running
means of the voidage, the solid fraction and the solid momentum -- only averaged over the
depth, as ``[height, width]`` columns -- and, for the bed height, the particles' 2<h_p> and
the share above it. On the finest mesh of a bubbling bed the means are megabytes a write and
the cloud another, so a run carried from machine to machine (Case 5's ``./checkpoint``) keeps
of its earlier times only this summary, ``<time>/bedTime.npz`` (kilobytes), made by::

    python3 -m diffagg.bed.keep RUN...

:func:`time_columns` and :func:`kept_rows` read a time's fields where they are and the summary
where they are not: the profiles are the same either way (the columns are stored in full
precision).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._exceptions import PathLike, ReadError
from .._foamio import _atomic_write, read_vol_field
from .analysis import _per_time
from .case import Bed, particles, pressure_drop, read_bed, times, x_cloud_name

__all__ = ["KEPT", "keep", "kept_rows", "mean_files", "time_columns"]

#: the summary of a written time, in its folder
KEPT = "bedTime.npz"
#: the depth-averaged columns a profile reads (the summary's arrays)
COLUMNS = ("voidage", "solid", "momentum")


def mean_files(bed: Bed, solid: str) -> dict[str, str]:
    """fieldAverage1's means a profile reads: the voidage, the solid fraction and the solid
    momentum per volume of the x cloud ``solid``."""
    return {
        "voidage": f"alpha.{bed.phase}Mean",
        "solid": f"alpha.{solid}Mean",
        "momentum": f"alphaU.{solid}Mean",
    }


def _field_columns(bed: Bed, folder: Path, files: dict[str, str]) -> dict[str, np.ndarray]:
    n_cells = int(np.prod(bed.box.cells))
    out = {}
    for key in COLUMNS:
        values = read_vol_field(folder / files[key], n_cells)
        if key == "momentum":
            if values.ndim != 2:
                raise ReadError(folder / files[key], "expected a volVectorField")
            values = bed.sign * values[:, bed.up]
        out[key] = bed.depth_average(values)
    return out


def time_columns(bed: Bed, folder: Path, files: dict[str, str]) -> dict[str, np.ndarray]:
    """The depth-averaged running means (``[height, width]``, from the bottom up; the momentum
    its upward component) at the written time ``folder``: from its mean fields, or, where
    they were dropped, from its summary :data:`KEPT`."""
    if all((folder / name).is_file() for name in files.values()):
        return _field_columns(bed, folder, files)
    kept = folder / KEPT
    if not kept.is_file():
        missing = next(folder / n for n in files.values() if not (folder / n).is_file())
        raise ReadError(
            missing, f"missing (and no {KEPT}): the fieldAverage1 mean at t = {folder.name}"
        )
    with np.load(kept) as data:
        shape = bed.depth_average(np.zeros(int(np.prod(bed.box.cells)))).shape
        out = {}
        for key in COLUMNS:
            if key not in data or data[key].shape != shape:
                raise ReadError(kept, f"no {key} columns of shape {shape}: not this mesh's")
            out[key] = np.array(data[key])
        return out


def kept_rows(bed: Bed, t0: float, t_last: float, with_cloud: Sequence[float]) -> list[dict]:
    """The bed height rows (``t``, ``bed``, ``above``) of the written times in ``[t0, t_last]``
    whose particles are gone (not in ``with_cloud``) but whose summary is kept."""
    rows = []
    for d in times(bed.run):
        t = float(d.name)
        if not t0 - 1e-9 <= t <= t_last + 1e-9 or any(abs(t - c) < 1e-9 for c in with_cloud):
            continue
        if (d / KEPT).is_file():
            with np.load(d / KEPT) as data:
                if "bed" in data:
                    rows.append({"t": t, "bed": float(data["bed"]), "above": float(data["above"])})
    return rows


def keep(run: PathLike, solid: str | None = None) -> list[Path]:
    """Write the summary :data:`KEPT` of every written time of ``run`` after time 0 that has
    fieldAverage1's means (and, where it has particles, their bed height); returns the files
    written. Each is written to a temporary file and renamed."""
    bed = read_bed(run)
    files = mean_files(bed, solid if solid is not None else x_cloud_name(bed.run))
    t, dp = pressure_drop(bed)
    clouds = {c.time: c for c in particles(bed)}
    written = []
    for d in times(bed.run):
        if float(d.name) <= 0 or not all((d / n).is_file() for n in files.values()):
            continue
        arrays = _field_columns(bed, d, files)
        cloud = clouds.get(float(d.name))
        if cloud is not None:
            (row,) = _per_time(bed, t, dp, [cloud])
            arrays["bed"] = np.array(row["bed"])
            arrays["above"] = np.array(row["above"])
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        _atomic_write(d / KEPT, [buffer.getvalue()])
        written.append(d / KEPT)
    return written
