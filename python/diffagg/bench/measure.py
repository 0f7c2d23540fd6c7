"""Running the rows: the utility snapshot, processes, timings, errors, the STREAM triad and the byte model."""

from __future__ import annotations

import dataclasses
import datetime
import math
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._case import (
    write_aggregate_dict,
    write_control_dict,
    write_decompose_par_dict,
    write_dictionary,
    write_fv_schemes,
    write_fv_solution,
)
from .._cloud import read_cloud
from .._env import foam_environment
from .._exceptions import DiffaggError, FoamError
from .._foamio import read_vol_field, write_vol_field
from .._runner import UTILITY, read_summary, run_aggregate, run_application
from ._config import (
    _SQRT2,
    ALPHA,
    D_P,
    FORCE,
    HEX_FACES_PER_CELL,
    MOMENTUM,
    _fmt,
    _pct,
    relative_l2,
)
from .methods import Method, Row
from .scenes import box_cells, exact_reference

if TYPE_CHECKING:
    from .._scenes import Scene
    from ._config import Array


@dataclasses.dataclass
class Process:
    wall: float
    cpu: float
    rss_mb: float
    returncode: int


def _spawn(argv: Sequence[str], env: dict[str, str], log: Path) -> Process:
    """Run a program, stdout+stderr to ``log``; its wall and CPU time and the peak RSS of its
    process tree (``wait4``: the largest of the program and its reaped children)."""
    with open(log, "wb") as out:
        start = time.perf_counter()
        proc = subprocess.Popen(list(argv), stdout=out, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    proc.returncode = code
    return Process(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, code)


_ENV: dict[str, str] | None = None


def _env() -> dict[str, str]:
    global _ENV
    if _ENV is None:
        _ENV = foam_environment()
        _ENV["OMP_NUM_THREADS"] = "1"
    return _ENV


def snapshot_utility(work: Path) -> dict[str, str]:
    """Copy the built utility and library into ``work`` and put the copies first on ``PATH``
    and ``LD_LIBRARY_PATH`` (here and in :data:`os.environ`), so that one build is measured
    from the first row to the last even if the tree is rebuilt meanwhile.

    Returns
    -------
    dict
        ``{"library": sha256 prefix, "built": modification time}`` of the copied library.
    """
    import hashlib

    env = _env()
    lib = Path(env["FOAM_USER_LIBBIN"]) / "libdiffusionAggregation.so"
    exe = Path(env["FOAM_USER_APPBIN"]) / UTILITY
    if not lib.is_file() or not exe.is_file():
        raise DiffaggError(f"{exe} or {lib} missing: run ./Allwmake first")
    folder = work / "build-snapshot"
    for sub, src in (("lib", lib), ("bin", exe)):
        (folder / sub).mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, folder / sub / src.name)
    for name, sub in (("PATH", "bin"), ("LD_LIBRARY_PATH", "lib")):
        parts = [p for p in env.get(name, "").split(os.pathsep) if p and p != str(folder / sub)]
        env[name] = os.pathsep.join([str(folder / sub), *parts])
    # children started through diffagg's runner inherit os.environ
    os.environ.update({k: v for k, v in env.items() if k != "OMP_NUM_THREADS"})
    digest = hashlib.sha256((folder / "lib" / lib.name).read_bytes()).hexdigest()[:12]
    built = datetime.datetime.fromtimestamp(lib.stat().st_mtime).astimezone()
    return {"library": digest, "built": built.strftime("%Y-%m-%d %H:%M:%S %Z")}


def _run_program(case: Path, app: str, args: Sequence[str], nprocs: int, log: str) -> Process:
    argv = [app, "-case", str(case), *args]
    if nprocs > 1:
        argv = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs), *argv]
        argv.append("-parallel")
    proc = _spawn(argv, _env(), case / log)
    if proc.returncode != 0:
        text = (case / log).read_text(errors="replace")
        from .._runner import fatal_text

        raise FoamError(app, case / log, fatal_text(text), proc.returncode)
    return proc


class Bench:
    """State of one benchmark run: work folder, utility capabilities, rows, timings."""

    def __init__(self, work: Path, quick: bool, nprocs: int, log: Callable[[str], None]):
        self.work = work
        self.quick = quick
        self.nprocs = nprocs
        self.log = log
        self.rows: list[Row] = []
        self.smoothing_models: list[str] = []
        self.seeding_models: list[str] = []
        self.reuse_ok = False
        self.extra: dict[str, Any] = {}
        #: exact references per (scene, b, components), and the time spent computing them
        self.references: dict[tuple[str, float, int], Array] = {}
        self.reference_time = 0.0
        #: ranks each scene's case is decomposed into
        self.decomposed: dict[str, int] = {}

    # -- capabilities -------------------------------------------------------------------

    def probe(self) -> None:
        """Models the utility has and whether it reads reuseMatrix: its own list,
        ``diffusionAggregate -listModels``."""
        r = subprocess.run(
            [UTILITY, "-listModels"],
            cwd=self.work,
            env=_env(),
            capture_output=True,
            text=True,
            check=False,
        )
        listed = {
            key.strip(): value.split()
            for key, sep, value in (line.partition(":") for line in r.stdout.splitlines())
            if sep
        }
        if r.returncode != 0 or not {"seeding", "smoothing", "keys"} <= set(listed):
            raise FoamError(UTILITY, None, f"-listModels: {r.stdout}{r.stderr}", r.returncode)
        self.smoothing_models = listed["smoothing"]
        self.seeding_models = listed["seeding"]
        self.reuse_ok = "reuseMatrix" in listed["keys"]
        self.log(
            f"utility: smoothing {self.smoothing_models}, seeding {self.seeding_models}, "
            f"reuseMatrix {'supported' if self.reuse_ok else 'not supported by this build'}"
        )

    def has(self, method: Method) -> bool:
        if method.kind != "utility":
            return True
        if method.smoothing == "default":
            return True
        ok = method.smoothing in self.smoothing_models and method.seeding in self.seeding_models
        if method.reuse and not self.reuse_ok:
            ok = False
        return ok

    # -- the utility -----------------------------------------------------------------------

    def decompose(self, scene: Scene, nprocs: int) -> None:
        if self.decomposed.get(scene.name) == nprocs:
            return
        write_decompose_par_dict(scene.case, nprocs, "simple", divisions=(nprocs, 1, 1))
        run_application(scene.case, "decomposePar", ["-force", "-time", "0"])
        self.decomposed[scene.name] = nprocs

    def reference(self, scene: Scene, bandwidth_rel: float, n_comp: int) -> Array:
        """``(n_cells, n_comp)`` exact densities of a scene for ``b = bandwidth_rel d_p``,
        computed once (:func:`exact_reference`)."""
        for (name, b, c), ref in self.references.items():
            if name == scene.name and b == bandwidth_rel and c >= n_comp:
                return ref[:, :n_comp]
        start = time.perf_counter()
        ref = exact_reference(scene, bandwidth_rel, n_comp)
        self.reference_time += time.perf_counter() - start
        self.references[(scene.name, bandwidth_rel, ref.shape[1])] = ref
        return ref

    def utility(
        self,
        group: str,
        scene: Scene,
        method: Method,
        b: float,
        all_fields: bool,
        nprocs: int = 1,
        repeat: int = 1,
    ) -> Row | None:
        """Run the utility with a method, read the fields back, compute the errors."""
        if not self.has(method):
            return None
        for name in (ALPHA, MOMENTUM, FORCE):
            (scene.case / "0" / name).unlink(missing_ok=True)
        write_aggregate_dict(scene.case, method.settings(b, all_fields, self.reuse_ok))
        if nprocs > 1:
            self.decompose(scene, nprocs)
        best: tuple[Process, dict[str, Any]] | None = None
        for _ in range(repeat):
            proc = _run_program(scene.case, UTILITY, ["-time", "0"], nprocs, "log.bench")
            summary = read_summary(scene.case, "0")
            if best is None or proc.wall < best[0].wall:
                best = (proc, summary)
        assert best is not None
        proc, summary = best
        if nprocs > 1:
            fields = [ALPHA, MOMENTUM, FORCE] if all_fields else [ALPHA]
            run_application(
                scene.case,
                "reconstructPar",
                ["-fields", f"({' '.join(fields)})", "-noLagrangian", "-time", "0", "-withZero"],
            )
        row = self._row(group, scene, method, b, all_fields, nprocs)
        timing = summary.get("timing", {})
        row.wall, row.cpu, row.rss_mb = proc.wall, proc.cpu, proc.rss_mb
        row.total = float(timing.get("total", math.nan))
        row.seed = float(timing.get("seed", math.nan))
        row.smooth = float(timing.get("smooth", math.nan))
        if "read" in timing and "locate" in timing:
            row.read, row.locate = float(timing["read"]), float(timing["locate"])
        else:
            row.read, row.locate = math.nan, float(timing.get("readLocate", math.nan))
        write = float(timing.get("write", math.nan))
        # older builds time "write" from the end of read+locate (seed and smooth included)
        read_locate = float(timing.get("readLocate", np.nansum([row.read, row.locate])))
        if abs(row.total - (read_locate + write)) < 1e-3 * max(row.total, 1e-9):
            write -= row.seed + row.smooth
        row.write = write
        startup = timing.get("startUp", {})
        if startup:
            row.mesh = float(startup.get("caseAndTimes", 0.0)) + float(
                startup.get("mesh", math.nan)
            )
            row.setup = float(startup.get("setUp", math.nan))
        row.aggregation = row.seed + row.smooth
        row.iterations = int(
            sum(f.get("iterations", 0) for f in summary.get("fields", {}).values())
        )
        if method.smoothing == "explicitEuler":
            row.explicit_steps = int(summary.get("nSteps", 0)) * (7 if all_fields else 1)
        choice = summary.get("smoothingChoice", {})
        if choice.get("model") == "chebyshev":
            row.stages = int(choice.get("stages", 0))
            row.stencil = str(choice.get("stencil", ""))
            row.fused = bool(choice.get("fusedStage", False))
            row.note = f"chebyshev {row.stages} products, {row.stencil} stencil" + (
                " (each stage one pass)" if row.fused else ""
            )
        elif choice:
            row.note = f"{choice.get('model')}: {choice.get('reason', '')}"
        self._errors(row, scene, b, all_fields, *self._read_fields(scene, all_fields))
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def _row(
        self, group: str, scene: Scene, method: Method, b: float, all_fields: bool, nprocs: int
    ) -> Row:
        n_comp = 7 if all_fields else 1
        return Row(
            group,
            scene.name,
            scene.n_cells,
            scene.n_particles,
            b,
            "ε+u+F" if all_fields else "ε",
            method.label,
            method.family,
            nprocs,
            method.n_steps if method.solves_per_component() else None,
            method.solves_per_component() * n_comp,
        )

    def _read_fields(
        self, scene: Scene, all_fields: bool
    ) -> tuple[Array, Array | None, Array | None]:
        alpha = read_vol_field(scene.case / "0" / ALPHA)
        if not all_fields:
            return alpha, None, None
        velocity = read_vol_field(scene.case / "0" / MOMENTUM)
        force = read_vol_field(scene.case / "0" / FORCE)
        return alpha, alpha[:, None] * velocity, force

    def _errors(
        self,
        row: Row,
        scene: Scene,
        b: float,
        all_fields: bool,
        alpha: Array,
        momentum: Array | None,
        force: Array | None,
    ) -> None:
        n_comp = 7 if all_fields and scene.mesh == "box" else 1
        ref = self.reference(scene, b, n_comp)
        vol = scene.cell_volumes
        row.err_alpha = relative_l2(alpha, ref[:, 0], vol)
        w = scene.weights(7 if all_fields else 1)
        sums = w.sum(axis=0)
        scale = np.abs(w).sum(axis=0)
        cons = [abs(alpha @ vol - sums[0]) / scale[0]]
        if momentum is not None and force is not None:
            if n_comp == 7:
                row.err_momentum = relative_l2(momentum, ref[:, 1:4], vol)
                row.err_force = relative_l2(force, ref[:, 4:7], vol)
            cons += list(np.abs(momentum.T @ vol - sums[1:4]) / scale[1:4])
            cons += list(np.abs(force.T @ vol - sums[4:7]) / scale[4:7])
        row.conservation = float(max(cons))
        row.negative_cells = int(np.count_nonzero(alpha < 0))

    # -- the other methods -----------------------------------------------------------------

    def scipy_filter(self, scene: Scene, b: float, all_fields: bool) -> Row:
        """PCM in numpy, then scipy.ndimage.gaussian_filter per component (walls: reflect)."""
        from scipy.ndimage import gaussian_filter

        method = Method("scipy gaussian_filter on PCM (Cartesian only)", "scipy", kind="scipy")
        row = self._row("context", scene, method, b, all_fields, 1)
        n_comp = 7 if all_fields else 1
        start = time.perf_counter()
        fields = _pcm_box(scene, n_comp)
        sigma = b / _SQRT2
        smooth = [
            gaussian_filter(
                fields[:, c].reshape((box_cells(scene),) * 3, order="F"), sigma, mode="reflect"
            ).ravel(order="F")
            for c in range(n_comp)
        ]
        row.aggregation = row.wall = time.perf_counter() - start
        out = np.column_stack(smooth)
        self._errors(
            row,
            scene,
            b,
            all_fields,
            out[:, 0],
            out[:, 1:4] if all_fields else None,
            out[:, 4:7] if all_fields else None,
        )
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def pipeline(self, scene: Scene, b: float, n_steps: int, all_fields: bool) -> Row:
        """The hand-made pipeline: read the cloud, numpy PCM, write T, laplacianFoam, read back."""
        method = Method(
            f"hand-made: numpy PCM + laplacianFoam N={n_steps}, PCG/DIC 1e-10",
            "pipeline",
            kind="pipeline",
            n_steps=n_steps,
        )
        row = self._row("pipeline", scene, method, b, all_fields, 1)
        case = self.work / f"{scene.name}-laplacianFoam"
        if case.exists():
            shutil.rmtree(case)
        (case / "constant").mkdir(parents=True)
        (case / "0").mkdir()
        (case / "constant" / "polyMesh").symlink_to(
            (scene.case / "constant" / "polyMesh").resolve()
        )
        write_control_dict(
            case,
            application="laplacianFoam",
            endTime=1,
            deltaT=1.0 / n_steps,
            writeControl="timeStep",
            writeInterval=n_steps,
        )
        write_fv_schemes(case, laplacian="Gauss linear uncorrected")
        write_fv_solution(case, fields="T", tolerance=1e-10)
        dt = (b * D_P) ** 2 / 4
        write_dictionary(
            case / "constant" / "transportProperties", {"DT": f"DT [0 2 -1 0 0 0 0] {dt!r}"}
        )
        n_comp = 7 if all_fields else 1
        start = time.perf_counter()
        cloud = read_cloud(scene.case)
        vp = cloud.volumes
        w = [vp]
        if all_fields:
            w += [vp * cloud.velocities[:, i] for i in range(3)]
            w += [-cloud.forces[:, i] for i in range(3)]
        fields = _pcm_box_weights(scene, cloud.positions, np.column_stack(w))
        results = []
        solver_wall, rss = 0.0, 0.0
        for c in range(n_comp):
            write_vol_field(case / "0" / "T", fields[:, c])
            proc = _run_program(case, "laplacianFoam", [], 1, "log.laplacianFoam")
            solver_wall += proc.wall
            rss = max(rss, proc.rss_mb)
            results.append(read_vol_field(case / "1" / "T"))
            shutil.rmtree(case / "1")
        out = np.column_stack(results)
        if all_fields:
            alpha = out[:, 0]
            safe = np.where(alpha > 1e-12, alpha, 1.0)
            velocity = np.where(alpha[:, None] > 1e-12, out[:, 1:4] / safe[:, None], 0.0)
            out[:, 1:4] = alpha[:, None] * velocity
        row.wall = time.perf_counter() - start
        row.aggregation = solver_wall
        row.rss_mb = rss
        row.iterations = _log_iterations(case / "log.laplacianFoam") * n_comp
        self._errors(
            row,
            scene,
            b,
            all_fields,
            out[:, 0],
            out[:, 1:4] if all_fields else None,
            out[:, 4:7] if all_fields else None,
        )
        row.note = f"{n_comp} laplacianFoam run(s); iterations: last run x {n_comp}"
        self.rows.append(row)
        self.log(_row_line(row))
        return row

    def time_series(self, scene: Scene, method: Method, b: float, n_times: int) -> dict[str, float]:
        """One process over ``n_times`` times holding the same cloud (the scene's, copied to
        times 1 .. n_times - 1), beside one process over time 0 alone, back to back: the cost
        per extra time is the difference of the two wall times over ``n_times - 1``."""
        write_aggregate_dict(scene.case, method.settings(b, True, self.reuse_ok))
        cloud = scene.case / "0" / "lagrangian"
        extra = [str(t) for t in range(1, n_times)]
        try:
            for t in extra:
                shutil.copytree(cloud, scene.case / t / "lagrangian")
            one = _run_program(scene.case, UTILITY, ["-time", "0"], 1, "log.bench")
            first = read_summary(scene.case, "0")
            many = _run_program(
                scene.case, UTILITY, ["-time", f"0:{n_times - 1}"], 1, "log.bench.series"
            )
            later = [read_summary(scene.case, t) for t in extra]
        finally:
            for t in extra:
                shutil.rmtree(scene.case / t, ignore_errors=True)
                shutil.rmtree(scene.case / "postProcessing" / UTILITY / t, ignore_errors=True)
        timing = first.get("timing", {})
        one_time = sum(float(timing.get(k, math.nan)) for k in ("seed", "smooth", "write"))
        reused = sum(
            1 for s in later if s.get("bandwidth", {}).get("operatorsReused") in (True, "true")
        )
        out = {
            "times": float(n_times),
            "wall_one": one.wall,
            "wall_series": many.wall,
            "per_extra": (many.wall - one.wall) / max(n_times - 1, 1),
            "one_time": one_time,
            "seed": float(timing.get("seed", math.nan)),
            "smooth": float(timing.get("smooth", math.nan)),
            "write": float(timing.get("write", math.nan)),
            "extra_total": float(
                np.mean([float(s.get("timing", {}).get("total", math.nan)) for s in later])
            ),
            "reused": float(reused),
        }
        self.log(
            f"time series on {scene.name}: {n_times} times {many.wall:.2f} s, one time "
            f"{one.wall:.2f} s -> {out['per_extra']:.3f} s per extra time "
            f"(seed + smooth + write of one {one_time:.3f} s; operators reused in "
            f"{reused} of {len(later)})"
        )
        return out

    def runner_overhead(self, scene: Scene, method: Method, pairs: int) -> dict[str, float]:
        """Wall time of ``diffagg.run_aggregate`` against the utility started directly."""
        write_aggregate_dict(scene.case, method.settings(6, True, self.reuse_ok))
        direct, runner = [], []
        for _ in range(pairs):
            direct.append(_run_program(scene.case, UTILITY, ["-time", "0"], 1, "log.bench").wall)
            start = time.perf_counter()
            run_aggregate(scene.case, nprocs=1, time="0")
            runner.append(time.perf_counter() - start)
        out = {"direct": min(direct), "runner": min(runner)}
        out["overhead"] = out["runner"] / out["direct"] - 1
        self.log(
            f"runner overhead on {scene.name}: run_aggregate {out['runner']:.2f} s, "
            f"direct {out['direct']:.2f} s -> {100 * out['overhead']:+.1f} %"
        )
        return out


def _pcm_box(scene: Scene, n_comp: int) -> Array:
    return _pcm_box_weights(scene, scene.cloud.positions, scene.weights(n_comp))


def _pcm_box_weights(scene: Scene, positions: Array, weights: Array) -> Array:
    """PCM on a box: host cell by ``floor(x / dx)``, cells x fastest; ``(n_cells, C)``."""
    n = box_cells(scene)
    ijk = np.clip((positions / (float(scene.lengths[0]) / n)).astype(np.int64), 0, n - 1)
    cell = ijk[:, 0] + n * (ijk[:, 1] + n * ijk[:, 2])
    vol = scene.cell_volumes
    return np.column_stack(
        [
            np.bincount(cell, weights=weights[:, c], minlength=n**3) / vol
            for c in range(weights.shape[1])
        ]
    )


def _log_iterations(log: Path) -> int:
    total = 0
    for line in log.read_text(errors="replace").splitlines():
        if "No Iterations" in line:
            total += int(line.rsplit("No Iterations", 1)[1].strip())
    return total


def explicit_step_bytes_per_cell(faces_per_cell: float = HEX_FACES_PER_CELL) -> float:
    """Bytes moved per cell by one explicit Euler step (see the module notes)."""
    return 40 + 16 * faces_per_cell


def chebyshev_stage_bytes_per_cell(
    n_fields: int,
    faces_per_cell: float = HEX_FACES_PER_CELL,
    lattice: bool = False,
    fused: bool = False,
) -> float:
    """Bytes moved per cell by one chebyshev stage of ``n_fields`` fields stepped together:
    the face addressing and coefficient once (``16 f``; none with the lattice stencil), ``r``
    once (8), and per field the face loop's values (x 8, lap 16) and the update (x, lap,
    prev, result read and written: 64). ``fused`` (a lattice box whose walls add nothing:
    each field's stage one pass): per field x and r read (16), prev and result read and
    written (32)."""
    if fused:
        return 48.0 * n_fields
    return (0 if lattice else 16 * faces_per_cell) + 8 + 88 * n_fields


def pcg_dic_bytes_per_cell(faces_per_cell: float = HEX_FACES_PER_CELL) -> float:
    """Bytes moved per cell by one PCG/DIC iteration on an LDU matrix (see the module notes)."""
    amul = 24 + 16 * faces_per_cell
    dic = 24 + 2 * (16 * faces_per_cell + 24)
    vectors = 32 + 24 + 48 + 8
    return amul + dic + vectors


def _cache_bytes() -> int:
    try:
        text = subprocess.run(["lscpu", "-B"], capture_output=True, text=True, check=False).stdout
        for line in text.splitlines():
            if line.startswith("L3 cache"):
                return int(line.split(":")[1].split()[0])
    except (OSError, ValueError, IndexError):
        pass
    return 64 << 20


def stream_triad(threads: Sequence[int] = (1, 2), n: int | None = None) -> dict[int, float]:
    """Compile ``_stream.c`` with ``cc`` in a temporary folder; best triad GB/s per thread count.

    Arrays are 4 x the last-level cache (three of them), at least 2^24 doubles each.
    """
    src = Path(__file__).parent.parent / "_stream.c"
    if n is None:
        n = int(min(max(4 * _cache_bytes() // 24, 1 << 24), 1.2e8))
    out: dict[int, float] = {}
    with tempfile.TemporaryDirectory(prefix="diffagg-stream-") as tmp:
        exe = Path(tmp) / "stream"
        for flags in (["-O2", "-fopenmp"], ["-O2"]):
            res = subprocess.run(
                ["cc", *flags, str(src), "-o", str(exe)],
                capture_output=True,
                text=True,
                check=False,
            )
            if res.returncode == 0:
                break
        else:
            raise DiffaggError(f"cannot compile {src}: {res.stderr.strip()}")
        for t in threads:
            env = dict(os.environ, OMP_NUM_THREADS=str(t), OMP_PROC_BIND="spread")
            res = subprocess.run(
                [str(exe), str(n), "10"], capture_output=True, text=True, env=env, check=True
            )
            fields = res.stdout.split()
            out[int(fields[3])] = float(fields[1])
    return out


def _row_line(row: Row) -> str:
    return (
        f"  {row.scene:<7} b={row.b:<4g} {row.fields:<6} {row.method[:58]:<58} np={row.ranks} "
        f"err ε {_pct(row.err_alpha):>6} % εu {_pct(row.err_momentum):>6} % F {_pct(row.err_force):>6} % | "
        f"wall {_fmt(row.wall)} s, smooth {_fmt(row.smooth)} s, it {row.iterations}"
    )
