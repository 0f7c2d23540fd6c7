"""What a bed run is, read from the run folder: the box, gravity, the fluid, the inlet, the
solver's log, the pressure drop's samples and the particles at their written times.

Everything comes from the case, never from a default: a missing file or entry is an error
naming the file.

- the box: ``constant/polyMesh/points``, a structured box of hexahedra as blockMesh writes
  one block (any axis-aligned box; its cells numbered x fastest, then y, then z);
- gravity: ``constant/g`` (along one axis of the box; "up" is against it, the heights are
  measured from the box's face at the bottom), the width is the longer of the two other
  axes, the depth the shorter;
- the fluid: ``constant/transportProperties`` (``continuousPhase <phase>; rho.<phase> ..;``);
- the solver: ``log.diffusionDPMFoam`` (the particles: the OpenFOAM cloud
  ``kinematicCloud``, its ``positions``, ``d``, ``rho``, ``U`` and the collision force
  ``f``) or ``log.diffusionLammpsFoam`` (the x cloud named by ``constant/lammpsCouplingDict``'s
  ``cloud``: ``x``, ``d``, ``rho``, ``U``; its ``f`` is the fluid's force, not a collision
  force); or LAMMPS dump files (``dump ... custom N <file> id type x y z vx vy vz diameter
  mass``: the density mass/(pi/6 d^3), the time the step times the LAMMPS time step of the
  solver log's ``LAMMPS: .. atoms, timestep ..`` line);
- the pressure below the bed: the function object ``pBottom`` (surfaceFieldValue
  areaAverage of p on the bottom patch, ``postProcessing/pBottom/<start>/surfaceFieldValue.dat``)
  and the last probe of ``probes`` (``postProcessing/probes/<start>/p``), above the bed;
- the inlet: ``0/U.<phase>`` on pBottom's patch, ``interstitialInletVelocity``'s
  ``inletVelocity`` (the superficial velocity) or a ``fixedValue``'s value.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._case import _parsed
from .._cloud import read_cloud
from .._exceptions import PathLike, ReadError
from .._foamio import read_field_list
from ..formats import liggghts
from ..formats.openfoam_cloud import read_positions_cells

__all__ = ["LOGS", "Bed", "Box", "Particles", "particles", "pressure_drop", "read_bed"]

NUM = r"[-+0-9.eE]+"
#: the solvers whose runs are read, and their logs
LOGS = {
    "diffusionDPMFoam": "log.diffusionDPMFoam",
    "diffusionLammpsFoam": "log.diffusionLammpsFoam",
}
#: the OpenFOAM cloud of diffusionDPMFoam
KINEMATIC_CLOUD = "kinematicCloud"


def read_text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError as err:
        raise ReadError(path, f"cannot read it ({err.strerror or err})") from err


def table(path: Path) -> npt.NDArray[np.float64]:
    """The rows of numbers of a postProcessing file; the last line is left out if it is
    being written (a running or stopped run): no newline yet."""
    text = read_text(path)
    lines = text.splitlines()
    if lines and not text.endswith("\n"):
        lines.pop()
    try:
        rows = [
            [float(v) for v in line.split()]
            for line in lines
            if line.strip() and not line.startswith("#")
        ]
    except ValueError as err:
        raise ReadError(path, f"not a table of numbers ({err})") from err
    if not rows or len({len(r) for r in rows}) != 1:
        raise ReadError(path, "no rows, or rows of different lengths")
    return np.array(rows)


def series(folder: Path, name: str) -> npt.NDArray[np.float64]:
    """A function object's rows over every start-time folder of ``folder`` (a run continued
    from a written time writes ``<folder>/<that time>/``): each folder's rows up to the next
    folder's start, so a continuation replaces what the run wrote after its restart time."""
    starts = sorted(
        (d for d in folder.glob("*") if d.is_dir() and re.fullmatch(NUM, d.name)),
        key=lambda d: float(d.name),
    )
    if not starts:
        raise ReadError(folder / "0" / name, "cannot read it (no start-time folder)")
    parts = [table(d / name) for d in starts]
    for i in range(len(parts) - 1):
        parts[i] = parts[i][parts[i][:, 0] <= float(starts[i + 1].name) + 1e-12]
    if len({p.shape[1] for p in parts}) != 1:
        raise ReadError(starts[-1] / name, "other columns than the earlier start times'")
    return np.concatenate(parts)


def parsed(path: Path) -> Any:
    """An OpenFOAM dictionary file; missing: an error naming it."""
    if not path.is_file():
        raise ReadError(path, "missing")
    return _parsed(path)


def entry(d: Any, path: Path, *keys: str) -> Any:
    """``d[keys[0]][keys[1]]...``; a missing key is an error naming the file and the key."""
    for i, key in enumerate(keys):
        try:
            d = d[key]
        except (KeyError, TypeError):
            where = " in " + ".".join(keys[:i]) if i else ""
            raise ReadError(path, f"no entry {key!r}{where}") from None
    return d


def vector(value: Any, path: Path, what: str) -> npt.NDArray[np.float64]:
    """The three numbers of ``(x y z)`` (also ``uniform (x y z)``)."""
    m = re.search(rf"\(\s*({NUM})\s+({NUM})\s+({NUM})\s*\)", str(value))
    if m is None:
        raise ReadError(path, f"{what}: expected a vector (x y z), not {value!s}")
    return np.array([float(v) for v in m.groups()])


def times(run: Path) -> list[Path]:
    """The time folders of a run, in time order."""
    dirs = [d for d in run.iterdir() if d.is_dir() and re.fullmatch(r"[0-9.e+-]+", d.name)]
    return sorted(dirs, key=lambda p: float(p.name))


@dataclass(frozen=True)
class Box:
    """A structured box of hexahedra: the cell edges along x, y, z."""

    edges: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]

    @property
    def lo(self) -> npt.NDArray[np.float64]:
        return np.array([e[0] for e in self.edges])

    @property
    def hi(self) -> npt.NDArray[np.float64]:
        return np.array([e[-1] for e in self.edges])

    @property
    def cells(self) -> tuple[int, int, int]:
        return tuple(len(e) - 1 for e in self.edges)  # type: ignore[return-value]

    def centres(self, axis: int) -> npt.NDArray[np.float64]:
        e = self.edges[axis]
        return 0.5 * (e[1:] + e[:-1])

    def host_cells(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """The cell of each position (blockMesh's numbering: x fastest, then y, then z)."""
        ijk = [
            np.clip(np.searchsorted(e, positions[:, a], side="right") - 1, 0, len(e) - 2)
            for a, e in enumerate(self.edges)
        ]
        nx, ny, _ = self.cells
        return (ijk[0] + nx * (ijk[1] + ny * ijk[2])).astype(np.int64)


def read_box(run: Path) -> Box:
    """The box of ``constant/polyMesh/points``: a structured block of hexahedra, its points
    numbered as blockMesh numbers them (x fastest, then y, then z)."""
    path = run / "constant" / "polyMesh" / "points"
    if not path.is_file():
        raise ReadError(path, "missing (run blockMesh first)")
    points = read_field_list(path)
    if points.ndim != 2 or points.shape[1] != 3 or not len(points):
        raise ReadError(path, "not a list of points")
    tol = 1e-9 * float(np.ptp(points, axis=0).max())
    edges = []
    for a in range(3):
        values = np.sort(points[:, a])
        keep = np.append(True, np.diff(values) > tol)
        edges.append(values[keep])
    shape = tuple(len(e) for e in edges)
    grid = np.stack(np.meshgrid(*edges, indexing="ij"), axis=-1)  # [i, j, k, axis]
    expected = grid.transpose(2, 1, 0, 3).reshape(-1, 3)  # x fastest
    if len(points) != np.prod(shape) or not np.allclose(points, expected, rtol=0, atol=10 * tol):
        raise ReadError(
            path,
            f"not a structured box of hexahedra (one blockMesh block): {len(points)} points on "
            f"{' x '.join(map(str, shape))} distinct coordinates along x, y, z",
        )
    return Box((edges[0], edges[1], edges[2]))


@dataclass(frozen=True)
class Bed:
    """One run's scene, as its files give it (see the module's description)."""

    run: Path
    solver: str
    box: Box
    #: gravity (m/s2)
    g: npt.NDArray[np.float64]
    #: the axis against gravity, and +1 if up is along it, -1 if against
    up: int
    sign: int
    width_axis: int
    depth_axis: int
    phase: str
    rho_f: float

    @property
    def log(self) -> Path:
        return self.run / LOGS[self.solver]

    @property
    def g_mag(self) -> float:
        return float(np.sqrt(self.g @ self.g))

    def length(self, axis: int) -> float:
        return float(self.box.hi[axis] - self.box.lo[axis])

    @property
    def height(self) -> float:
        return self.length(self.up)

    @property
    def width(self) -> float:
        return self.length(self.width_axis)

    @property
    def depth(self) -> float:
        return self.length(self.depth_axis)

    @property
    def area(self) -> float:
        """The cross-section normal to gravity."""
        return self.width * self.depth

    @property
    def cell_volume(self) -> float:
        n = self.box.cells
        return self.depth * self.width * self.height / (n[0] * n[1] * n[2])

    @property
    def bottom(self) -> float:
        """The bottom face's coordinate along the up axis."""
        return float(self.box.lo[self.up] if self.sign > 0 else self.box.hi[self.up])

    def heights(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The height of each position above the bottom."""
        return self.sign * (positions[:, self.up] - self.bottom)

    def side_distance(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The distance of each position to the nearer side wall across the width."""
        x = positions[:, self.width_axis]
        return np.minimum(x - self.box.lo[self.width_axis], self.box.hi[self.width_axis] - x)

    def depth_average(self, values: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """A cell field averaged over the depth: ``[height, width]``, from the bottom up."""
        nx, ny, nz = self.box.cells
        cube = np.asarray(values).reshape(nz, ny, nx)  # [z, y, x]
        mean = cube.mean(axis=2 - self.depth_axis)
        # the two axes left, in numpy order (the higher box axis first)
        left = [a for a in (2, 1, 0) if a != self.depth_axis]
        if left[0] != self.up:
            mean = mean.T
        return mean if self.sign > 0 else mean[::-1]

    @property
    def pressure_patch(self) -> str:
        """The bottom patch of the function object pBottom."""
        path = self.run / "system" / "controlDict"
        return str(entry(parsed(path), path, "functions", "pBottom", "name"))


def read_bed(run: PathLike) -> Bed:
    """The scene of one run folder (see the module's description)."""
    run = Path(run)
    found = [s for s, log in LOGS.items() if (run / log).is_file()]
    if not found:
        raise ReadError(run, f"no solver log: {' or '.join(LOGS.values())}")
    if len(found) > 1:
        raise ReadError(run, f"both {' and '.join(LOGS.values())}: which solver ran it?")
    box = read_box(run)
    path = run / "constant" / "g"
    g = vector(entry(parsed(path), path, "value"), path, "value")
    axes = np.flatnonzero(g)
    if len(axes) != 1:
        raise ReadError(path, f"gravity {tuple(g)} is not along one axis of the box")
    up = int(axes[0])
    sign = -1 if g[up] > 0 else 1
    others = [a for a in range(3) if a != up]
    lengths = box.hi - box.lo
    width_axis = max(others, key=lambda a: (lengths[a], -a))
    depth_axis = others[0] if width_axis == others[1] else others[1]
    path = run / "constant" / "transportProperties"
    transport = parsed(path)
    phase = str(entry(transport, path, "continuousPhase"))
    try:
        rho_f = float(entry(transport, path, f"rho.{phase}"))
    except ValueError:
        raise ReadError(path, f"rho.{phase} is not a number") from None
    return Bed(run, found[0], box, g, up, sign, width_axis, depth_axis, phase, rho_f)


def pressure_drop(
    bed: Bed | PathLike,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The time samples and the bed pressure drop (Pa) of one run (its folder or its
    :class:`Bed`; a continued run's start-time folders joined): ``rho_f (p_bottom - p_top) -
    rho_f |g| h_top``, p the kinematic pressure, p_top the last probe, h_top its height above
    the bottom."""
    if not isinstance(bed, Bed):
        bed = read_bed(bed)
    run = bed.run
    pb = series(run / "postProcessing" / "pBottom", "surfaceFieldValue.dat")
    probes = run / "postProcessing" / "probes"
    pr = series(probes, "p")
    if pr.shape[1] < 3:
        raise ReadError(probes / "0" / "p", "needs two probes (below and above the bed)")
    control = run / "system" / "controlDict"
    locations = entry(parsed(control), control, "functions", "probes", "probeLocations")
    if not isinstance(locations, list) or len(locations) != pr.shape[1] - 1:
        raise ReadError(control, f"probeLocations: not the {pr.shape[1] - 1} probes of {probes}")
    top = vector(locations[-1], control, "the last of probeLocations")
    h_top = bed.sign * (top[bed.up] - bed.bottom)
    m = min(len(pb), len(pr))
    return pb[:m, 0], bed.rho_f * (pb[:m, 1] - pr[:m, -1]) - bed.rho_f * bed.g_mag * h_top


def inlet_velocity(bed: Bed, field: str | None = None) -> tuple[float, bool]:
    """The upward velocity on pBottom's patch of ``0/<field>`` (default ``U.<phase>``) and
    whether it is interstitialInletVelocity's ``inletVelocity`` (the superficial velocity;
    the face's is it over the fluid's volume fraction) rather than a fixedValue's value.
    Another patch type: 0 (a wall at rest)."""
    path = bed.run / "0" / (field or f"U.{bed.phase}")
    patch = entry(parsed(path), path, "boundaryField", bed.pressure_patch)
    kind = str(entry(patch, path, "type"))
    if kind == "interstitialInletVelocity":
        u = vector(entry(patch, path, "inletVelocity"), path, "inletVelocity")
        return float(bed.sign * u[bed.up]), True
    if kind == "fixedValue":
        u = vector(entry(patch, path, "value"), path, "value")
        return float(bed.sign * u[bed.up]), False
    return 0.0, False


@dataclass(frozen=True)
class Particles:
    """The particles at one time."""

    time: float
    #: where they were read from (a time folder's cloud or a dump file)
    source: Path
    positions: npt.NDArray[np.float64]
    diameters: npt.NDArray[np.float64]
    densities: npt.NDArray[np.float64]
    #: velocities (None if not written) and the collision force of the OpenFOAM cloud (None:
    #: not written, or not a collision force)
    velocities: npt.NDArray[np.float64] | None
    contact_forces: npt.NDArray[np.float64] | None
    #: host cells
    cells: npt.NDArray[np.int64]


def _scalars(path: Path, n: int, what: str) -> npt.NDArray[np.float64]:
    if not path.is_file():
        raise ReadError(path, f"missing: {what}")
    values = read_field_list(path)
    if values.ndim != 1 or len(values) != n:
        raise ReadError(path, f"expected {n} scalars ({what})")
    return values.astype(float)


def _kinematic_cloud(folder: Path, time: float) -> Particles:
    positions, hosts = read_positions_cells(folder / "positions")
    n = len(positions)
    parcels = folder / "nParticle"
    if parcels.is_file() and np.any(read_field_list(parcels) != 1):
        raise ReadError(parcels, "parcels of several particles: the bed's statistics need one each")
    u, f = folder / "U", folder / "f"
    return Particles(
        time,
        folder,
        positions,
        _scalars(folder / "d", n, "the particles' diameters"),
        _scalars(folder / "rho", n, "the particles' densities"),
        read_field_list(u) if u.is_file() and n else None,
        read_field_list(f) if f.is_file() else None,
        np.asarray(hosts, dtype=np.int64),
    )


def x_cloud_name(run: Path) -> str:
    path = run / "constant" / "lammpsCouplingDict"
    return str(entry(parsed(path), path, "cloud"))


def _x_cloud(bed: Bed, time: str, name: str) -> Particles:
    """The x cloud at one time, undecomposed or joined over its processor folders."""
    run = bed.run
    ranks = [run]
    if not (run / time / "lagrangian" / name / "x").is_file():
        ranks = sorted(run.glob("processor[0-9]*"), key=lambda p: int(p.name[9:]))
    parts = []
    for case in ranks:
        cloud = read_cloud(case, time, name)
        folder = case / time / "lagrangian" / name
        rho = _scalars(folder / "rho", len(cloud), "the particles' densities (the x cloud's rho)")
        parts.append((cloud, rho))
    folder = run / time / "lagrangian" / name
    pos = np.concatenate([c.positions for c, _ in parts])
    vel = [c.velocities for c, _ in parts]
    return Particles(
        float(time),
        folder,
        pos,
        np.concatenate([c.diameters for c, _ in parts]),
        np.concatenate([r for _, r in parts]),
        None if any(v is None for v in vel) else np.concatenate(vel),  # type: ignore[arg-type]
        None,  # the x cloud's f is the fluid's force on the particles
        bed.box.host_cells(pos),
    )


def lammps_timestep(bed: Bed) -> float:
    m = re.search(rf"^LAMMPS: \d+ atoms, timestep ({NUM}) s", read_text(bed.log), re.MULTILINE)
    if m is None:
        raise ReadError(bed.log, "no 'LAMMPS: .. atoms, timestep .. s' line: the dumps' time")
    return float(m[1])


def _dumps(bed: Bed, pattern: str) -> Iterator[Particles]:
    files = sorted(bed.run.glob(pattern))
    if not files:
        raise ReadError(bed.run / pattern, "no LAMMPS dump file matches it")
    dt = lammps_timestep(bed)
    snaps = [(s, f) for f in files for s in liggghts.read(f, dt=dt, extra=("mass",))]
    for snap, f in sorted(snaps, key=lambda sf: sf[0].time or 0.0):
        mass = snap.extra["mass"]  # type: ignore[index]
        rho = mass / (np.pi / 6 * snap.diameters**3)
        pos = snap.positions
        yield Particles(
            float(snap.time),  # type: ignore[arg-type]
            f,
            pos,
            snap.diameters,
            rho,
            snap.velocities,
            None,
            bed.box.host_cells(pos),
        )


def particles(bed: Bed, dumps: str | None = None) -> Iterator[Particles]:
    """The particles at each time, in time order: from the dump files ``dumps`` (a glob in
    the run folder) if given, else from the solver's cloud at the written times."""
    if dumps is not None:
        yield from _dumps(bed, dumps)
        return
    if bed.solver == "diffusionDPMFoam":
        for d in times(bed.run):
            folder = d / "lagrangian" / KINEMATIC_CLOUD
            if (folder / "positions").is_file():
                yield _kinematic_cloud(folder, float(d.name))
        return
    name = x_cloud_name(bed.run)
    names = {d.name for d in times(bed.run)}
    if (bed.run / "processor0").is_dir():  # a run on several ranks: each its own atoms
        names |= {d.name for d in times(bed.run / "processor0")}
    for time in sorted(names, key=float):
        here = bed.run / time / "lagrangian" / name / "x"
        there = bed.run / "processor0" / time / "lagrangian" / name / "x"
        if here.is_file() or there.is_file():
            yield _x_cloud(bed, time, name)
