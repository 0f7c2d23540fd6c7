"""Plain CSV tables: one particle per row, columns by header name.

The first non-comment line names the columns; ``#`` lines are comments. Recognised names
(case-insensitive), each optionally followed by a unit in brackets, ``x [mm]``:

=============  ===========================================  =================================
quantity       columns                                      units
=============  ===========================================  =================================
positions      ``x y z``                                    m, cm, mm, um, nm (default m)
diameters      ``d`` / ``diameter``, or ``r`` / ``radius``  as positions
velocities     ``vx vy vz`` or ``u v w`` / ``ux uy uz``     m/s, cm/s, mm/s (default m/s)
forces         ``fx fy fz``: the fluid's force on each      N, mN, uN, nN, dyn (default N)
               particle (this format's meaning)
ids            ``id``                                       --
time           ``time`` / ``t`` (one value for all rows)    s, ms, us (default s)
=============  ===========================================  =================================

Any other column is ignored. A unit not in the table is an error (``unknown units``).
"""

from __future__ import annotations

import dataclasses
import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._exceptions import PathLike, ReadError, WriteError
from ._base import Snapshot, make_snapshot, register_format, single_snapshot

__all__ = ["read", "write"]

_UNITS = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "nm": 1e-9},
    "velocity": {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3},
    "force": {"n": 1.0, "mn": 1e-3, "un": 1e-6, "µn": 1e-6, "nn": 1e-9, "dyn": 1e-5},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6},
    "none": {"": 1.0, "-": 1.0, "1": 1.0},
}
_QUANTITY = {
    "x": ("positions", 0, "length"),
    "y": ("positions", 1, "length"),
    "z": ("positions", 2, "length"),
    "d": ("diameters", 0, "length"),
    "diameter": ("diameters", 0, "length"),
    "r": ("radius", 0, "length"),
    "radius": ("radius", 0, "length"),
    "vx": ("velocities", 0, "velocity"),
    "vy": ("velocities", 1, "velocity"),
    "vz": ("velocities", 2, "velocity"),
    "u": ("velocities", 0, "velocity"),
    "v": ("velocities", 1, "velocity"),
    "w": ("velocities", 2, "velocity"),
    "ux": ("velocities", 0, "velocity"),
    "uy": ("velocities", 1, "velocity"),
    "uz": ("velocities", 2, "velocity"),
    "fx": ("forces", 0, "force"),
    "fy": ("forces", 1, "force"),
    "fz": ("forces", 2, "force"),
    "id": ("ids", 0, "none"),
    "time": ("time", 0, "time"),
    "t": ("time", 0, "time"),
}
_NAME = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[\s*([^\]]*?)\s*\])?\s*$")


def _header(path: Path, text: str) -> tuple[list[str], int]:
    for number, line in enumerate(text.splitlines()):
        if line.strip() and not line.lstrip().startswith("#"):
            return [c.strip() for c in line.split(",")], number
    raise ReadError(path, "empty file: no header line")


def read(path: PathLike, delimiter: str = ",") -> list[Snapshot]:
    """Read a CSV particle table (see the module notes for the columns).

    Parameters
    ----------
    path
        The ``.csv`` file.
    delimiter
        Column separator.

    Returns
    -------
    list of Snapshot
        One snapshot.

    Raises
    ------
    ReadError
        If columns are missing, a unit is unknown, a value is not a number, or there are no rows.
    """
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    if delimiter != ",":
        text = text.replace(delimiter, ",")
    names, header_line = _header(path, text)
    columns: dict[str, dict[int, tuple[int, float]]] = {}
    raw_names: dict[str, dict[int, str]] = {}
    for index, raw in enumerate(names):
        match = _NAME.match(raw)
        name, unit = (match.group(1).lower(), (match.group(2) or "").lower()) if match else ("", "")
        if name not in _QUANTITY:
            continue
        quantity, component, dimension = _QUANTITY[name]
        table = _UNITS[dimension]
        if unit and unit not in table:
            raise ReadError(
                path,
                f"unknown units {unit!r} of column {raw!r} (known: {', '.join(k for k in table if k)})",
            )
        columns.setdefault(quantity, {})[component] = (index, table[unit] if unit else 1.0)
        raw_names.setdefault(quantity, {})[component] = raw.strip()
    if len(columns.get("positions", {})) != 3:
        raise ReadError(path, f"missing columns: needs x, y and z (found: {', '.join(names)})")
    if "diameters" not in columns and "radius" not in columns:
        raise ReadError(path, f"missing column d/diameter or r/radius (found: {', '.join(names)})")
    for quantity in ("velocities", "forces"):
        if quantity in columns and len(columns[quantity]) != 3:
            raise ReadError(path, f"{quantity} need three columns (found: {', '.join(names)})")
    body = "\n".join(
        line
        for line in text.splitlines()[header_line + 1 :]
        if line.strip() and not line.lstrip().startswith("#")
    )
    if not body:
        raise ReadError(path, "no particles (zero rows)")
    try:
        data = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, usecols=range(len(names)))
    except ValueError as exc:
        raise ReadError(path, f"not a table of numbers: {exc}") from None

    def take(quantity: str) -> np.ndarray | None:
        spec = columns.get(quantity)
        if spec is None:
            return None
        return np.column_stack([data[:, i] * s for _, (i, s) in sorted(spec.items())])

    positions = take("positions")
    if "diameters" in columns:
        d = take("diameters")[:, 0]  # type: ignore[index]
    else:
        d = 2.0 * take("radius")[:, 0]  # type: ignore[index]
    ids = take("ids")
    times = take("time")
    time = None
    if times is not None:
        if not np.all(times == times[0, 0]):
            raise ReadError(path, "the time column must hold one value for all rows")
        time = float(times[0, 0])
    snap = make_snapshot(
        path,
        positions,  # type: ignore[arg-type]
        d,
        take("velocities"),
        take("forces"),
        None if ids is None else ids[:, 0],
        time,
    )
    report = {
        quantity: " ".join(name for _, name in sorted(raw_names[quantity].items()))
        for quantity in ("positions", "diameters", "velocities", "forces", "ids", "time")
        if quantity in raw_names
    }
    if "radius" in raw_names:
        report["diameters"] = f"2 * {raw_names['radius'][0]}"
    report.setdefault("forces", "none (no fx fy fz columns)")
    return [dataclasses.replace(snap, columns=report)]


def write(path: PathLike, snapshots: Snapshot | Sequence[Snapshot]) -> Path:
    """Write one snapshot as CSV: ``id,x,y,z,d[,vx,vy,vz][,fx,fy,fz]`` in SI units.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    snap = single_snapshot(path, snapshots, "a CSV file")
    n = len(snap)
    cols = ["id", "x [m]", "y [m]", "z [m]", "d [m]"]
    table = [snap.ids if snap.ids is not None else np.arange(n), *snap.positions.T, snap.diameters]
    if snap.velocities is not None:
        cols += ["vx [m/s]", "vy [m/s]", "vz [m/s]"]
        table += list(snap.velocities.T)
    if snap.forces is not None:
        cols += ["fx [N]", "fy [N]", "fz [N]"]
        table += list(snap.forces.T)
    buffer = io.StringIO()
    np.savetxt(
        buffer,
        np.column_stack(table),
        fmt=["%d"] + ["%.17g"] * (len(cols) - 1),
        delimiter=",",
        header=",".join(cols),
        comments="",
    )
    try:
        path.write_text(buffer.getvalue())
    except OSError as exc:
        raise WriteError(path, f"cannot write: {exc.strerror or exc}") from None
    return path


register_format(
    "csv", read, write, extensions=(".csv",), description="CSV table, one row per particle"
)
