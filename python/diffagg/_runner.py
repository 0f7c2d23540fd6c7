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
from ._env import apply_foam_environment
from ._exceptions import FoamError, PathLike, ReadError
from ._foamio import read_vol_field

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
    absent), ``decomposePar -force``, ``mpirun -np nprocs diffusionAggregate -parallel``, then
    ``reconstructPar -fields '(<outputs>)' -noLagrangian`` for the times written. An x cloud in
    the undecomposed case is read whole by every rank; decomposePar splits a native OpenFOAM
    cloud with the case; a decomposed x cloud needs ``decompose=False``.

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
        Run ``decomposePar -force`` first (default). ``False`` keeps the case's processor
        folders as they are: a decomposed cloud (``write_cloud(..., nprocs=N)``) lives there.

    Returns
    -------
    dict
        The summary the utility wrote (``postProcessing/diffusionAggregate/<time>/summary.json``).
    """
    case = Path(case)
    if not (case / "system").is_dir():
        raise FoamError(UTILITY, None, f"case folder {case} does not exist (or has no system/)")
    time_args = ["-time", str(time)] if time is not None else []
    if nprocs <= 1:
        run_application(case, UTILITY, time_args)
        return read_summary(case, time)
    if decompose:
        ensure_decompose_par_dict(case, nprocs, decomposition)
        run_application(case, "decomposePar", ["-force", *time_args])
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
