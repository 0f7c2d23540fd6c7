"""LIGGGHTS / LAMMPS ``dump custom`` text files (``dump ID group custom N file id x y z ...``).

Columns are found by their header names (``ITEM: ATOMS id type x y z vx vy vz fx fy fz radius``):

=============  ==========================================================================
quantity       columns (first match wins)
=============  ==========================================================================
positions      ``x y z``, ``xu yu zu`` (unwrapped), ``xs ys zs`` / ``xsu ysu zsu`` (scaled by
               the box, orthogonal or triclinic)
diameters      ``diameter``, or ``radius`` (doubled); or a constant ``diameter=`` argument
velocities     ``vx vy vz`` (optional)
forces         only the three columns named by ``forces=`` (the fluid's force on each
               particle, e.g. a CFDEM drag fix ``f_dragforce[1] f_dragforce[2] f_dragforce[3]``).
               A dump's ``fx fy fz`` are LAMMPS' total force on the atom (contacts, gravity,
               every fix), not the fluid's, so they are not read unless named:
               ``forces=("fx", "fy", "fz")``
ids            ``id`` (optional)
=============  ==========================================================================

A file may hold any number of snapshots (``ITEM: TIMESTEP`` blocks). Units come from an
``ITEM: UNITS`` line (LAMMPS ``dump_modify units yes``) or the ``units`` argument (default
``si``, LIGGGHTS' usual choice); values are converted to SI. A snapshot's time is
``TIMESTEP * dt`` when ``dt`` is given, else its ``ITEM: TIME`` (``dump_modify time yes``), else
undefined (its time folder is then named by the step number).
"""

from __future__ import annotations

import dataclasses
import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._exceptions import PathLike, ReadError, WriteError
from ._base import Snapshot, make_snapshot, register_format, unit_scales

__all__ = ["read", "write"]

_ITEM = re.compile(rb"^ITEM:[ \t]*([^\n]*?)[ \t]*\r?$", re.MULTILINE)
_KEYS = ("TIMESTEP", "NUMBER OF ATOMS", "BOX BOUNDS", "ATOMS", "UNITS", "TIME")
_POSITIONS = (("x", "y", "z"), ("xu", "yu", "zu"), ("xs", "ys", "zs"), ("xsu", "ysu", "zsu"))


def _box(path: Path, where: str, item: str, body: bytes) -> npt.NDArray[np.float64]:
    """Edges ``xlo xhi ylo yhi zlo zhi`` and tilts ``xy xz yz`` of a ``BOX BOUNDS`` block."""
    values = np.array(body.split()[:9] if "xy" in item else body.split()[:6], dtype=object)
    try:
        numbers = values.astype(np.float64)
    except ValueError:
        raise ReadError(path, f"{where}: invalid BOX BOUNDS numbers") from None
    if "xy" in item:  # triclinic: bounds of the tilted box, then xy xz yz
        if numbers.size != 9:
            raise ReadError(path, f"{where}: a triclinic BOX BOUNDS needs 3 lines of 3 numbers")
        (xlo_b, xhi_b, xy), (ylo_b, yhi_b, xz), (zlo, zhi, yz) = numbers.reshape(3, 3)
        xlo = xlo_b - min(0.0, xy, xz, xy + xz)
        xhi = xhi_b - max(0.0, xy, xz, xy + xz)
        ylo, yhi = ylo_b - min(0.0, yz), yhi_b - max(0.0, yz)
        return np.array([xlo, xhi, ylo, yhi, zlo, zhi, xy, xz, yz])
    if numbers.size != 6:
        raise ReadError(path, f"{where}: BOX BOUNDS needs 3 lines of 2 numbers")
    return np.concatenate([numbers, np.zeros(3)])


def _columns(path: Path, where: str, names: Sequence[str], wanted: Sequence[str]) -> list[int]:
    missing = [c for c in wanted if c not in names]
    if missing:
        raise ReadError(
            path,
            f"{where}: missing column(s) {' '.join(missing)} (the dump has: {' '.join(names)})",
        )
    return [list(names).index(c) for c in wanted]


def _snapshot(
    path: Path,
    items: dict[str, tuple[str, bytes]],
    units: str | None,
    dt: float | None,
    diameter: float | None,
    forces: Sequence[str] | None,
    extra: Sequence[str] = (),
) -> Snapshot:
    step_text = items.get("TIMESTEP", ("", b""))[1].split()
    try:
        step = int(step_text[0])
    except (IndexError, ValueError):
        raise ReadError(path, "an ITEM: TIMESTEP without a step number") from None
    where = f"snapshot at step {step}"
    for key in ("NUMBER OF ATOMS", "BOX BOUNDS", "ATOMS"):
        if key not in items:
            raise ReadError(path, f"{where}: no ITEM: {key}")
    try:
        natoms = int(items["NUMBER OF ATOMS"][1].split()[0])
    except (IndexError, ValueError):
        raise ReadError(path, f"{where}: invalid NUMBER OF ATOMS") from None
    if natoms == 0:
        raise ReadError(path, f"{where}: zero atoms")
    file_units = items["UNITS"][1].split()[0].decode() if "UNITS" in items else None
    if file_units and units and file_units.lower() != units.lower():
        raise ReadError(path, f"{where}: the file says units {file_units}, not {units}")
    scale = unit_scales(path, file_units or units or "si")
    names = items["ATOMS"][0].split()[1:]
    body = items["ATOMS"][1]
    try:
        flat = np.fromstring(body, dtype=np.float64, sep=" ")  # fast C parser
    except ValueError:
        flat = np.empty(0)
    if flat.size != natoms * len(names):
        raise ReadError(
            path,
            f"{where}: expected {natoms} atoms x {len(names)} columns = {natoms * len(names)} "
            f"numbers, found {flat.size} (truncated file or non-numeric column?)",
        )
    table = flat.reshape(natoms, len(names))
    kind = next((cols for cols in _POSITIONS if cols[0] in names), None)
    if kind is None:
        raise ReadError(
            path,
            f"{where}: missing position columns (x y z, xu yu zu, xs ys zs or xsu ysu zsu; "
            f"the dump has: {' '.join(names)})",
        )
    pos = table[:, _columns(path, where, names, kind)]
    if kind[0].startswith("xs"):
        lo_hi = _box(path, where, items["BOX BOUNDS"][0], items["BOX BOUNDS"][1])
        xlo, xhi, ylo, yhi, zlo, zhi, xy, xz, yz = lo_hi
        s = pos
        pos = np.column_stack(
            [
                xlo + s[:, 0] * (xhi - xlo) + s[:, 1] * xy + s[:, 2] * xz,
                ylo + s[:, 1] * (yhi - ylo) + s[:, 2] * yz,
                zlo + s[:, 2] * (zhi - zlo),
            ]
        )
    pos = pos * scale["length"]
    if "diameter" in names:
        d = table[:, names.index("diameter")] * scale["length"]
    elif "radius" in names:
        d = 2.0 * table[:, names.index("radius")] * scale["length"]
    elif diameter is not None:
        d = np.full(natoms, float(diameter))
    else:
        raise ReadError(
            path,
            f"{where}: missing column radius or diameter (the dump has: {' '.join(names)}); "
            "pass diameter= for equal spheres",
        )
    columns = {
        "positions": " ".join(kind) + (" (scaled by the box)" if kind[0].startswith("xs") else ""),
        "diameters": "diameter"
        if "diameter" in names
        else ("2 * radius" if "radius" in names else f"constant {diameter}"),
    }
    vel = None
    if "vx" in names:
        vel = table[:, _columns(path, where, names, ("vx", "vy", "vz"))] * scale["velocity"]
        columns["velocities"] = "vx vy vz"
    frc = None
    if forces is not None:
        force_cols = tuple(forces)
        if len(force_cols) != 3:
            raise ReadError(path, f"forces= needs three column names, got {force_cols}")
        frc = table[:, _columns(path, where, names, force_cols)] * scale["force"]
        columns["forces"] = " ".join(force_cols) + " (named as the fluid force)"
    else:
        columns["forces"] = "not read" + (
            " (fx fy fz are LAMMPS' total force, not the fluid's: name the fluid-force "
            "columns to read them)"
            if "fx" in names
            else ""
        )
    ids = table[:, names.index("id")].astype(np.int64) if "id" in names else None
    time = None
    if dt is not None:
        time = step * float(dt) * scale["time"]
    elif "TIME" in items:
        try:
            time = float(items["TIME"][1].split()[0]) * scale["time"]
        except (IndexError, ValueError):
            raise ReadError(path, f"{where}: invalid ITEM: TIME") from None
    if ids is not None:
        columns["ids"] = "id"
    snap = make_snapshot(path, pos, d, vel, frc, ids, time, step, where)
    named = {c: table[:, i] for c, i in zip(extra, _columns(path, where, names, extra))}
    return dataclasses.replace(snap, columns=columns, extra=named or None)


def read(
    path: PathLike,
    units: str | None = None,
    dt: float | None = None,
    diameter: float | None = None,
    forces: Sequence[str] | None = None,
    extra: Sequence[str] = (),
) -> list[Snapshot]:
    """Read every snapshot of a ``dump custom`` file.

    Parameters
    ----------
    path
        The dump file.
    units
        LAMMPS ``units`` style of the data (``si``, ``cgs``, ``micro``, ``nano``, ``metal``,
        ``real``) when the file has no ``ITEM: UNITS``; default ``si``.
    dt
        Time step (in the file's time unit): a snapshot's time is ``TIMESTEP * dt``.
    diameter
        Diameter (m) of all particles when the dump has no ``radius``/``diameter`` column.
    forces
        Three column names to read as the fluid force on the particles (none is read
        without them: a dump's ``fx fy fz`` are the total force).
    extra
        More columns to read as they are (no unit conversion), into each snapshot's
        ``extra`` (e.g. ``("mass",)``); a missing one is an error.

    Returns
    -------
    list of Snapshot
        One per ``ITEM: TIMESTEP``, in file order, in SI units.

    Raises
    ------
    ReadError
        If the file is unreadable, has no snapshot, a snapshot has zero atoms, missing or
        non-numeric columns, a truncated atom table, or the units are unknown.
    """
    path = Path(path)
    if units is not None:
        unit_scales(path, units)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    marks = list(_ITEM.finditer(data))
    if not marks or not any(m.group(1).startswith(b"TIMESTEP") for m in marks):
        raise ReadError(path, "not a LAMMPS/LIGGGHTS dump file (no 'ITEM: TIMESTEP')")
    blocks: list[dict[str, tuple[str, bytes]]] = []
    current: dict[str, tuple[str, bytes]] = {}
    for i, mark in enumerate(marks):
        header = mark.group(1).decode("latin-1")
        body = data[mark.end() + 1 : marks[i + 1].start() if i + 1 < len(marks) else len(data)]
        key = next((k for k in _KEYS if header == k or header.startswith(k + " ")), header)
        # a repeated item, or UNITS/TIME/TIMESTEP after a complete snapshot, starts the next
        if key in current or (key in ("UNITS", "TIME", "TIMESTEP") and "ATOMS" in current):
            blocks.append(current)
            current = {}
        current[key] = (header, body)
    blocks.append(current)
    snapshots: list[Snapshot] = []
    last_units: tuple[str, bytes] | None = None
    for block in blocks:
        if "TIMESTEP" not in block:
            raise ReadError(path, f"ITEM: {next(iter(block))} outside a snapshot (no TIMESTEP)")
        if "UNITS" in block:
            last_units = block["UNITS"]
        elif last_units is not None:
            block["UNITS"] = last_units
        snapshots.append(_snapshot(path, block, units, dt, diameter, forces, extra))
    return snapshots


def write(
    path: PathLike,
    snapshots: Snapshot | Sequence[Snapshot],
    units: str = "si",
) -> Path:
    """Write snapshots as a ``dump custom`` file: ``id type x y z [vx vy vz] [fx fy fz] radius``.

    The box is the bounding box of the spheres; steps are the snapshots' ``step`` (or their
    index). Values are written with 17 significant digits.

    Parameters
    ----------
    path
        The file to write.
    snapshots
        One snapshot or several (written in order).
    units
        Written as ``ITEM: UNITS`` (the data must already be in those units).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    items = [snapshots] if isinstance(snapshots, Snapshot) else list(snapshots)
    if not items:
        raise WriteError(path, "no snapshots to write")
    chunks: list[str] = []
    for k, snap in enumerate(items):
        n = len(snap)
        ids = snap.ids if snap.ids is not None else np.arange(1, n + 1)
        r = snap.diameters / 2
        lo = (snap.positions - r[:, None]).min(axis=0)
        hi = (snap.positions + r[:, None]).max(axis=0)
        cols = ["id", "type", "x", "y", "z"]
        table = [ids, np.ones(n), *snap.positions.T]
        if snap.velocities is not None:
            cols += ["vx", "vy", "vz"]
            table += list(snap.velocities.T)
        if snap.forces is not None:
            cols += ["fx", "fy", "fz"]
            table += list(snap.forces.T)
        cols.append("radius")
        table.append(r)
        step = snap.step if snap.step is not None else k
        head = [f"ITEM: UNITS\n{units}", f"ITEM: TIMESTEP\n{step}"]
        if snap.time is not None:
            head.insert(1, f"ITEM: TIME\n{snap.time!r}")
        head += [
            f"ITEM: NUMBER OF ATOMS\n{n}",
            "ITEM: BOX BOUNDS ff ff ff\n" + "\n".join(f"{a!r} {b!r}" for a, b in zip(lo, hi)),
            "ITEM: ATOMS " + " ".join(cols),
        ]
        buffer = io.StringIO()
        fmt = ["%d", "%d"] + ["%.17g"] * (len(cols) - 2)
        np.savetxt(buffer, np.column_stack(table), fmt=fmt)
        chunks.append("\n".join(head) + "\n" + buffer.getvalue())
    try:
        path.write_text("".join(chunks))
    except OSError as exc:
        raise WriteError(path, f"cannot write: {exc.strerror or exc}") from None
    return path


register_format(
    "liggghts",
    read,
    write,
    extensions=(".dump", ".liggghts", ".lammpstrj", ".lammps"),
    description="LIGGGHTS/LAMMPS dump custom text file (one or more snapshots)",
    aliases=("lammps", "dump"),
)
