"""Running OpenFOAM programs and ``diffusionAggregate`` on a case, serial or in parallel."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._case import (
    AGGREGATE_DICT,
    _parsed,
    ensure_decompose_par_dict,
    write_control_dict,
    write_fv_schemes,
    write_fv_solution,
)
from ._decompose import processor_count
from ._env import apply_foam_environment
from ._exceptions import ConfigError, FoamError, PathLike, ReadError
from ._foamio import read_list_length, read_vol_field

__all__ = [
    "cell_centres",
    "cell_volumes",
    "check_published",
    "command_line",
    "output_fields",
    "read_field",
    "read_summary",
    "run_aggregate",
    "run_application",
]

UTILITY = "diffusionAggregate"
MPI_FLAGS = ("--allow-run-as-root", "--oversubscribe")
_FATAL = re.compile(r"^(?:\[\d+\] ?)?--> FOAM FATAL (?:IO )?ERROR", re.MULTILINE)
_FATAL_END = re.compile(r"^(?:\[\d+\] ?)?FOAM (?:parallel run )?(?:exiting|aborting)", re.MULTILINE)
_RANK_PREFIX = re.compile(r"^\[\d+\] ?", re.MULTILINE)


def fatal_text(log: str, tail: int = 20) -> str:
    """Extract the first ``--> FOAM FATAL (IO) ERROR`` block from a log (ranks' ``[n]`` removed).

    Parameters
    ----------
    log
        Text of a log file.
    tail
        Number of last lines returned when there is no such block.

    Returns
    -------
    str
        The block, up to and including ``FOAM exiting`` / ``FOAM aborting``; else the log's tail.
    """
    start = _FATAL.search(log)
    if start is None:
        return "\n".join(log.rstrip().splitlines()[-tail:])
    end = _FATAL_END.search(log, start.end())
    block = log[start.start() : end.end() if end else None]
    return _RANK_PREFIX.sub("", block).strip()


def command_line(app: str, args: Sequence[str] = (), nprocs: int = 1) -> list[str]:
    """The argument list that runs ``app`` serial or on ``nprocs`` MPI ranks.

    Parallel: ``mpirun -np <nprocs> --allow-run-as-root --oversubscribe <app> <args> -parallel``.
    Each argument stays one word: the list goes to the operating system, never to a shell.
    """
    argv = [app, *map(str, args)]
    if nprocs > 1:
        argv = ["mpirun", "-np", str(nprocs), *MPI_FLAGS, *argv, "-parallel"]
    return argv


def run_application(
    case: PathLike,
    app: str,
    args: Sequence[str] = (),
    nprocs: int = 1,
    log_name: str | None = None,
) -> Path:
    """Run an OpenFOAM program inside a case; keep its log (stdout and stderr) in the case.

    The program is started from an argument list (:func:`command_line`), never through a
    shell, with the case as its working directory, so that any case path OpenFOAM accepts
    works and nothing is written outside the case.

    Parameters
    ----------
    case
        The case folder.
    app
        Program name (on ``PATH`` in the OpenFOAM environment, see
        :func:`diffagg.foam_environment`).
    args
        Further arguments, each passed as one word (``-parallel`` is added when
        ``nprocs > 1``).
    nprocs
        Number of MPI ranks; > 1 runs ``mpirun -np nprocs --allow-run-as-root --oversubscribe``.
    log_name
        Log file name in the case; default ``log.<app>``.

    Returns
    -------
    pathlib.Path
        The log file.

    Raises
    ------
    FoamError
        If the program is not found, or fails (non-zero exit status or a FATAL ERROR in its
        log); carries OpenFOAM's error text (bytes that are not UTF-8 are replaced, not lost).
    """
    case = Path(case).resolve()
    apply_foam_environment()
    for program in [app] + (["mpirun"] if nprocs > 1 else []):
        if shutil.which(program) is None:
            raise FoamError(
                app,
                None,
                f"{program} not found on PATH; run ./Allwmake (or source the OpenFOAM environment)",
            )
    if not case.is_dir():
        raise FoamError(app, None, f"case folder {case} does not exist")
    log = case / (log_name or f"log.{app}")
    # Run inside the case: some programs (polyDualMesh, surfaceFeatures...) write into the
    # working directory, and nothing may land outside the case
    try:
        with open(log, "wb") as out:
            returncode = subprocess.run(
                command_line(app, args, nprocs),
                cwd=case,
                env={**os.environ, "PWD": str(case)},  # OpenFOAM's cwd() trusts PWD
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=subprocess.STDOUT,
                check=False,
            ).returncode
    except OSError as exc:
        raise FoamError(app, None, f"cannot run in case {case}: {exc}") from None
    text = log.read_text(errors="replace")
    if returncode != 0 or _FATAL.search(text):
        raise FoamError(app, log, fatal_text(text) or "(empty log)", returncode)
    return log


def output_fields(case: PathLike) -> list[str]:
    """Names of the fields ``diffusionAggregate`` writes, from ``system/diffusionAggregateDict``.

    ``outputs (alpha U F)`` and ``cloud particles`` give ``alpha.particles`` etc.
    """
    path = Path(case) / "system" / AGGREGATE_DICT
    cloud, outputs = "particles", ["alpha", "U", "F"]
    if path.is_file():
        parsed = _parsed(path)
        cloud = str(parsed.content.get("cloud", cloud))
        outputs = [str(o) for o in parsed.content.get("outputs", outputs)]
    return [f"{name}.{cloud}" for name in outputs]


def _time_key(name: str) -> float:
    try:
        return float(name)
    except ValueError:
        return float("nan")


def _times(folder: Path) -> list[str]:
    if not folder.is_dir():
        return []
    names = [p.name for p in folder.iterdir() if p.is_dir() and not np.isnan(_time_key(p.name))]
    return sorted(names, key=_time_key)


def check_published(case: PathLike) -> None:
    """Refuse a case whose outputs an interrupted run left half-published.

    ``diffusionAggregate`` (and the ``coarseGraining`` function object) publish every output of
    a written time as one set, through ``postProcessing/<program>/.transaction-<time>/``. A run
    killed after its commit point leaves ``COMMIT`` (or, killed while undoing a failed publish,
    ``ROLLBACK``) there: until the next run (or ``diffusionAggregate -recover``) finishes it,
    the case holds a mix of old and new files.

    Raises
    ------
    ReadError
        Naming the unfinished transaction and how to finish it.
    """
    for marker in ("COMMIT", "ROLLBACK"):
        for path in sorted(Path(case).glob(f"postProcessing/*/.transaction-*/{marker}")):
            raise ReadError(
                path.parent,
                "an interrupted run left its outputs half-published; run "
                "'diffusionAggregate -recover' (or any diffusionAggregate run) on the case "
                "to finish them",
            )


def read_summary(case: PathLike, time: str | None = None) -> dict[str, Any]:
    """Load ``postProcessing/diffusionAggregate/<time>/summary.json`` (latest time by default).

    Raises
    ------
    ReadError
        If there is no summary, it is not valid JSON, or an interrupted run left the case's
        outputs half-published (:func:`check_published`).
    """
    check_published(case)
    base = Path(case) / "postProcessing" / UTILITY
    if time is None:
        times = _times(base)
        if not times:
            raise ReadError(base, "no summary: diffusionAggregate wrote no time folder here")
        time = times[-1]
    path = base / str(time) / "summary.json"
    try:
        return json.loads(path.read_text())
    except OSError:
        raise ReadError(path, "no summary written by diffusionAggregate") from None
    except json.JSONDecodeError as exc:
        raise ReadError(path, f"invalid JSON: {exc}") from None


def _cloud_name(case: Path) -> str:
    path = case / "system" / AGGREGATE_DICT
    if path.is_file():
        return str(_parsed(path).content.get("cloud", "particles"))
    return "particles"


def _selected(names: list[str], spec: str | None) -> list[str]:
    """The time names a ``-time`` option selects: values and ``a:b`` ranges, comma-separated."""
    if spec is None:
        return names
    chosen = []
    for name in names:
        t = _time_key(name)
        for item in str(spec).split(","):
            item = item.strip()
            if ":" in item:
                lo, hi = (float(v) if v.strip() else None for v in item.split(":", 1))
                if (lo is None or t >= lo - 1e-12 * abs(lo)) and (
                    hi is None or t <= hi + 1e-12 * abs(hi)
                ):
                    chosen.append(name)
                    break
            elif item and abs(t - _time_key(item)) <= 1e-12 * max(abs(t), 1e-300):
                chosen.append(name)
                break
    return chosen


def _native(folder: Path) -> Path | None:
    """The position file of an OpenFOAM solver's cloud in a folder (None if it is not one)."""
    for name in ("coordinates", "positions"):
        if (folder / name).is_file():
            return folder / name
    return None


def _processor_data(case: Path) -> list[str]:
    """What a case's processor folders hold that the undecomposed case cannot give back.

    A cloud part ``processor<r>/<t>/lagrangian/<cloud>`` counts unless it is decomposePar's
    split of the undecomposed case's own OpenFOAM cloud ``<t>/lagrangian/<cloud>`` (parts on
    every rank, as many parcels in all as the whole cloud); so does a time that only the
    processor folders have.
    """
    procs = [case / f"processor{r}" for r in range(processor_count(case))]
    if not procs:
        return []
    whole_times = {_time_key(t) for t in _times(case)}
    held = []
    for t in sorted({t for p in procs for t in _times(p)}, key=_time_key):
        if _time_key(t) not in whole_times:
            held.append(f"processor*/{t} (a time the undecomposed case does not have)")
            continue
        clouds = sorted(
            {c.name for p in procs for c in (p / t / "lagrangian").glob("*") if c.is_dir()}
        )
        for cloud in clouds:
            parts = [p / t / "lagrangian" / cloud for p in procs]
            whole = _native(case / t / "lagrangian" / cloud)
            files = [_native(part) for part in parts]
            if whole is not None and all(files):
                try:
                    if sum(read_list_length(f) for f in files) == read_list_length(whole):
                        continue
                except ReadError:
                    pass
            held.append(f"processor*/{t}/lagrangian/{cloud}")
    return held


def _decompose(case: Path, nprocs: int, time: str | None, decomposition: str) -> None:
    """Decompose what the parallel run needs, never deleting what only processor folders hold.

    The times decomposed are those the utility aggregates: ``time``, else every time of the
    undecomposed case that holds the cloud. Processor folders that hold nothing of their own
    are made afresh (``decomposePar -force``); ones that do are kept: for ``nprocs`` ranks
    the OpenFOAM clouds they lack are decomposed into them (``decomposePar -fields``), for
    another number of ranks the run is refused, naming what decomposing would delete.
    """
    cloud = _cloud_name(case)
    times = [t for t in _selected(_times(case), time) if (case / t / "lagrangian" / cloud).is_dir()]
    held = _processor_data(case)
    found = processor_count(case)
    ensure = ensure_decompose_par_dict
    if not held:
        ensure(case, nprocs, decomposition)
        if times:
            time_args = ["-time", ",".join(times)]
        else:
            time_args = ["-time", str(time)] if time is not None else []
        run_application(case, "decomposePar", ["-force", *time_args])
        return
    listed = ", ".join(held[:4]) + (f" and {len(held) - 4} more" if len(held) > 4 else "")
    if found != nprocs:
        raise ConfigError(
            f"case {case} is decomposed for {found} ranks, not {nprocs}, and its processor "
            f"folders hold {listed}: decomposing it again (decomposePar -force) would delete "
            f"them. Run on {found} ranks, or move the processor folders away first"
        )
    cells = sum(_cell_count(case / f"processor{r}") for r in range(found))
    if cells != _cell_count(case):
        raise ConfigError(
            f"the processor folders of {case} ({cells} cells in all) were not decomposed from "
            f"its mesh ({_cell_count(case)} cells), and they hold {listed}: decomposing the "
            "case again would delete them. Move the processor folders away first"
        )
    missing = [
        t
        for t in times
        if _native(case / t / "lagrangian" / cloud) is not None
        and not all(
            (case / f"processor{r}" / t / "lagrangian" / cloud).is_dir() for r in range(found)
        )
    ]
    if missing:
        ensure(case, nprocs, decomposition)
        run_application(case, "decomposePar", ["-fields", "-time", ",".join(missing)])


def _cell_count(case: Path) -> int:
    from ._meshes import mesh_cell_count

    return mesh_cell_count(case)


def run_aggregate(
    case: PathLike,
    nprocs: int = 1,
    time: str | None = None,
    decomposition: str = "simple",
    decompose: bool = True,
) -> dict[str, Any]:
    """Run ``diffusionAggregate`` on a case and return its JSON summary.

    Serial: ``diffusionAggregate -case <case> [-time t]``. Parallel: make
    ``system/decomposeParDict`` ask for ``nprocs`` subdomains (written with ``decomposition`` if
    absent), ``decomposePar``, ``mpirun -np nprocs diffusionAggregate -parallel``, then
    ``reconstructPar -fields '(<outputs>)' -noLagrangian`` for the times written. An x cloud in
    the undecomposed case is read whole by every rank; decomposePar splits a native OpenFOAM
    cloud with the case, and the times decomposed are those aggregated (``time``, else every
    time that holds the cloud). The input is never deleted: processor folders that hold a
    cloud part or a time of their own (a decomposed x cloud of ``write_cloud(..., nprocs=N)``,
    a parallel solver run) are kept, and only the OpenFOAM clouds they lack are decomposed
    into them; decomposed for another number of ranks, the run is refused.

    Parameters
    ----------
    case
        The case folder.
    nprocs
        Number of MPI ranks.
    time
        Time to process (``-time``); default: the utility's default.
    decomposition
        Method for a new ``decomposeParDict``: ``simple``, ``hierarchical`` or ``manual``.
    decompose
        Decompose what the run needs first (default). ``False`` runs on the processor folders
        exactly as they are.

    Returns
    -------
    dict
        The summary the utility wrote (``postProcessing/diffusionAggregate/<time>/summary.json``).

    Raises
    ------
    ConfigError
        If the processor folders hold a cloud (or a time) of their own and are decomposed for
        another number of ranks, or from another mesh.
    FoamError
        If an OpenFOAM program fails.
    """
    case = Path(case)
    if not (case / "system").is_dir():
        raise FoamError(UTILITY, None, f"case folder {case} does not exist (or has no system/)")
    time_args = ["-time", str(time)] if time is not None else []
    if nprocs <= 1:
        run_application(case, UTILITY, time_args)
        return read_summary(case, time)
    if decompose:
        _decompose(case, nprocs, time, decomposition)
    run_application(case, UTILITY, time_args, nprocs=nprocs)
    fields = output_fields(case)
    written = [
        t
        for t in _times(case / "processor0")
        if any((case / "processor0" / t / f).is_file() for f in fields)
    ]
    if written:
        args = ["-fields", f"({' '.join(fields)})", "-noLagrangian", "-time", ",".join(written)]
        if any(_time_key(t) == 0 for t in written):
            args.append("-withZero")
        run_application(case, "reconstructPar", args)
    return read_summary(case, time)


def read_field(case: PathLike, time: str, name: str) -> np.ndarray:
    """Cell values of the volume field ``<case>/<time>/<name>``: ``(n,)`` or ``(n, 3)``.

    Refuses a case whose outputs an interrupted run left half-published (:func:`check_published`).
    """
    check_published(case)
    return read_vol_field(Path(case) / str(time) / name)


_GEOMETRY_CACHE: dict[tuple[str, tuple[int, ...]], tuple[np.ndarray, np.ndarray]] = {}


def _mesh_stamp(case: Path) -> tuple[int, ...]:
    mesh = case / "constant" / "polyMesh"
    stamp = []
    for name in ("points", "faces", "owner", "neighbour"):
        try:
            stamp.append((mesh / name).stat().st_mtime_ns)
        except OSError:
            stamp.append(-1)
    return tuple(stamp)


def _geometry(case: PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Cell volumes and centres computed by OpenFOAM in a scratch case sharing the mesh."""
    case = Path(case).resolve()
    mesh = case / "constant" / "polyMesh"
    if not (mesh / "owner").is_file():
        raise ReadError(mesh, "no mesh here (constant/polyMesh/owner missing)")
    key = (str(case), _mesh_stamp(case))
    if key not in _GEOMETRY_CACHE:
        with tempfile.TemporaryDirectory(prefix="diffagg-geometry-") as tmp:
            scratch = Path(tmp)
            (scratch / "constant").mkdir()
            (scratch / "0").mkdir()
            (scratch / "constant" / "polyMesh").symlink_to(mesh)
            write_control_dict(scratch, application="postProcess", binary=True)
            write_fv_schemes(scratch)
            write_fv_solution(scratch)
            run_application(
                scratch,
                "postProcess",
                ["-funcs", "(writeCellVolumes writeCellCentres)", "-time", "0"],
            )
            _GEOMETRY_CACHE[key] = (
                read_vol_field(scratch / "0" / "V"),
                read_vol_field(scratch / "0" / "C"),
            )
    volumes, centres = _GEOMETRY_CACHE[key]
    return volumes.copy(), centres.copy()


def cell_volumes(case: PathLike) -> npt.NDArray[np.float64]:
    """``(n_cells,)`` cell volumes, as OpenFOAM computes them (``writeCellVolumes``); cached."""
    return _geometry(case)[0]


def cell_centres(case: PathLike) -> npt.NDArray[np.float64]:
    """``(n_cells, 3)`` cell centres, as OpenFOAM computes them (``writeCellCentres``); cached."""
    return _geometry(case)[1]
