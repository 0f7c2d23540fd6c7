"""``import_dem``: DEM particle data into an OpenFOAM case, one time folder per snapshot."""

from __future__ import annotations

import glob
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np

from .._cloud import DEFAULT_CLOUD, write_cloud
from .._exceptions import ConfigError, PathLike, ReadError
from .._foamio import mesh_signature, read_field_list
from ._base import Snapshot, format_time

__all__ = ["expand_sources", "import_dem"]

Sources = Union[PathLike, Sequence[PathLike]]
_DIGITS = re.compile(r"(\d+)")


def _natural(path: Path) -> list[Any]:
    return [int(t) if t.isdigit() else t for t in _DIGITS.split(path.name)]


def expand_sources(source: Sources) -> list[Path]:
    """Paths of a source: one path, a glob pattern (``dump.*``), or a sequence of either.

    Matches of a pattern are in natural order (``dump.2`` before ``dump.10``).

    Raises
    ------
    ReadError
        If a path does not exist or a pattern matches nothing.
    """
    items = [source] if isinstance(source, (str, Path)) else list(source)
    paths: list[Path] = []
    for item in items:
        text = str(item)
        if any(c in text for c in "*?[") and not Path(text).exists():
            matches = sorted((Path(p) for p in glob.glob(text)), key=_natural)
            if not matches:
                raise ReadError(text, "the pattern matches no file")
            paths.extend(matches)
        elif not Path(text).exists():
            raise ReadError(text, "no such file or folder")
        else:
            paths.append(Path(text))
    if not paths:
        raise ReadError("(none)", "no DEM data given")
    return paths


def _mesh_bounds(case: Path) -> tuple[np.ndarray, np.ndarray]:
    points = read_field_list(case / "constant" / "polyMesh" / "points")
    return points.min(axis=0), points.max(axis=0)


def import_dem(
    source: Sources,
    case: PathLike,
    format: str | None = None,
    time: str | float | Sequence[str | float] | None = None,
    cloud: str = DEFAULT_CLOUD,
    binary: bool = True,
    check_bounds: bool = True,
    progress: bool | None = None,
    cells: bool | None = None,
    nprocs: int = 1,
    report: Callable[[Path, dict[str, str]], None] | None = None,
    **options: Any,
) -> list[Path]:
    """Import DEM particle data into a case: one cloud time folder per snapshot.

    Everything is read and validated first; nothing is written into the case unless all
    snapshots are good. Each snapshot goes to ``<case>/<time>/lagrangian/<cloud>/`` through
    :func:`diffagg.write_cloud` (files ``x``, ``d`` and, when the data has them, ``U``, ``f``).

    Parameters
    ----------
    source
        A file or folder, a glob pattern, or a sequence of them (a series: one snapshot or more
        per file, in natural order of the names).
    case
        An existing OpenFOAM case with a mesh (``constant/polyMesh``).
    format
        Format name (see :func:`diffagg.formats.available_formats`); default from each path.
    time
        Time folder name(s): one for a single snapshot, or one per snapshot. Default: each
        snapshot's time (a dump's ``TIMESTEP * dt``, an OpenFOAM time ...), else its step
        number, else ``0``.
    cloud
        Cloud name in the case.
    binary
        Write binary (default) or ASCII files.
    check_bounds
        Refuse particles outside the mesh's bounding box (a units mistake shows up here).
    progress
        Show a progress bar (default: for more than 10 snapshots).
    cells
        Keep the host cells of an OpenFOAM solver's cloud (file ``cell``), so that
        ``diffusionAggregate`` puts each particle in the cell the solver tracked it into.
        ``None`` (default): kept when the source case's mesh is this case's mesh (same number
        of cells, same SHA-1 of the points), an error when it is another mesh; ``False``: never
        (the particles are located by their positions).
    nprocs
        Write decomposed clouds, one part per rank of the case's decomposition (see
        :func:`diffagg.write_cloud`); run ``decomposePar`` for ``nprocs`` ranks first.
    report
        Called once per source file with what its reader took from which column (for the
        readers that say it, e.g. ``{"forces": "not read ..."}``).
    **options
        Passed to the format's reader (``units``, ``dt``, ``diameter``, ``forces``, ``parcels``,
        ``cloud`` of the source ...); for ``openfoam`` sources use ``source_cloud=``.

    Returns
    -------
    list of pathlib.Path
        The cloud folders written, in time order.

    Raises
    ------
    ReadError
        If a source is missing or bad (missing columns, unknown units, zero atoms ...).
    ConfigError
        If the case does not exist or has no mesh, two snapshots map to one time, the number of
        times given does not match, particles lie outside the mesh, or the host cells of an
        OpenFOAM cloud refer to another mesh (and ``cells`` is not ``False``).
    """
    from . import read

    case = Path(case)
    if not case.is_dir():
        raise ConfigError(f"case {case} does not exist")
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        raise ConfigError(f"case {case} has no mesh (constant/polyMesh); make one first")
    if "source_cloud" in options:
        options["cloud"] = options.pop("source_cloud")
    snapshots: list[Snapshot] = []
    for path in expand_sources(source):
        read_here = read(path, format=format, **options)
        if report is not None and read_here and read_here[0].columns:
            report(path, read_here[0].columns)
        snapshots.extend(read_here)
    if time is None:
        names = [s.time_name for s in snapshots]
    elif isinstance(time, (str, float, int)):
        if len(snapshots) != 1:
            raise ConfigError(
                f"time={time!r} names one time folder but the data has {len(snapshots)} "
                "snapshots: give one time per snapshot, or none"
            )
        names = [time if isinstance(time, str) else format_time(time)]
    else:
        names = [t if isinstance(t, str) else format_time(t) for t in time]
        if len(names) != len(snapshots):
            raise ConfigError(f"{len(names)} times given for {len(snapshots)} snapshots")
    seen: dict[str, Snapshot] = {}
    for name, snap in zip(names, snapshots):
        if name in seen:
            raise ConfigError(
                f"two snapshots map to time {name} ({seen[name].source} and {snap.source}); "
                "pass dt= or time="
            )
        seen[name] = snap
    if check_bounds:
        lo, hi = _mesh_bounds(case)
        tol = 1e-9 * float(np.linalg.norm(hi - lo))
        for snap in snapshots:
            out = np.flatnonzero(
                np.any((snap.positions < lo - tol) | (snap.positions > hi + tol), axis=1)
            )
            if out.size:
                first = snap.positions[out[0]].tolist()
                raise ConfigError(
                    f"{snap.source}: {out.size} of {len(snap)} particles lie outside the mesh "
                    f"bounding box {lo.tolist()} - {hi.tolist()} (first {first}); wrong units?"
                )
    host = [_host_cells(case, snap) if cells is not False else None for snap in snapshots]
    if nprocs > 1 and any(h is not None for h in host):
        raise ConfigError(
            f"{snapshots[0].source}: an OpenFOAM cloud on this mesh is decomposed with the case "
            "(decomposePar) and read per processor with cloudFormat openfoam, which keeps the "
            "solver's host cells; pass cells=False (--no-cells) to split it by positions instead"
        )
    show = progress if progress is not None else len(snapshots) > 10
    order = sorted(range(len(names)), key=lambda i: float(names[i]))
    items = [(names[i], snapshots[i], host[i]) for i in order]
    if show:
        from tqdm import tqdm

        items = tqdm(items, desc="import", unit="snapshot")  # type: ignore[assignment]
    written = []
    for name, snap, snap_cells in items:
        written.append(
            write_cloud(
                case,
                snap.positions,
                snap.diameters,
                snap.velocities,
                snap.forces,
                time=name,
                cloud=cloud,
                binary=binary,
                cells=snap_cells,
                nprocs=nprocs,
            )
        )
    return written


def _host_cells(case: Path, snap: Snapshot) -> np.ndarray | None:
    """The snapshot's host cells if they refer to this case's mesh (None if it has none).

    Raises
    ------
    ConfigError
        If they refer to another mesh.
    """
    if snap.cells is None or snap.mesh_case is None:
        return None
    source = mesh_signature(snap.mesh_case)
    target = mesh_signature(case)
    if source != target:
        raise ConfigError(
            f"{snap.source}: the host cells of this cloud refer to the mesh of {snap.mesh_case} "
            f"({source[0]} cells, points SHA-1 {source[1][:12]}...), not to the mesh of {case} "
            f"({target[0]} cells, points SHA-1 {target[1][:12]}...); pass cells=False "
            "(diffagg import --no-cells) to locate the particles by their positions instead"
        )
    return snap.cells
