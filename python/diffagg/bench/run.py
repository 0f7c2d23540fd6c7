"""One benchmark run from scenes to result, and the saved state it can be reported from again."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from .._exceptions import FoamError
from ._config import BIG_DEFAULT_REPEAT, EQUAL_ERROR, LOOSEST_TOLERANCE
from .measure import Bench, snapshot_utility, stream_triad
from .methods import (
    BASELINE,
    CHEBYSHEV,
    DEFAULT,
    EXPLICIT,
    GAMG_ROUTE,
    Method,
    Row,
    _routes,
    _sweep,
    _tolerance_rows,
    kernel_method,
    pcg,
)
from .report import _load, _machine_info
from .scenes import Scene, build_box, build_tet
from .targets import _targets, cost_model, default_targets


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Build the scenes, run every row, evaluate the targets; returns everything measured."""
    started = time.perf_counter()
    quick = bool(args.quick)
    lines: list[str] = []

    def log(text: str) -> None:
        print(text, flush=True)
        lines.append(text)

    work = Path(args.work) if args.work else Path(tempfile.mkdtemp(prefix="diffagg-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    bench = Bench(work, quick, args.np, log)
    info = _machine_info()
    info.update(snapshot_utility(work))
    log(
        f"measuring the build of {info['built']} (library sha256 {info['library']}), copied to {work}"
    )
    log(
        f"diffagg bench ({'quick' if quick else 'full'}) in {work}; {info['cpu']}, "
        f"{info['cores']} cores, load average {info['load_start']}"
    )

    stream = stream_triad((1, args.np))
    log("STREAM triad: " + ", ".join(f"{t} thread(s) {v:.1f} GB/s" for t, v in stream.items()))

    scenes: dict[str, Scene] = {}
    sizes = [32, 64] if quick else [32, 64, 128]
    for n in sizes:
        scenes[f"box{n}"] = build_box(work, n)
        log(
            f"scene box{n}: {n**3} cells, {scenes[f'box{n}'].n_particles} particles "
            f"({scenes[f'box{n}'].build_time:.1f} s)"
        )
    bench.probe()
    main_scene = scenes["box64"]
    big = scenes["box64"] if quick else scenes["box128"]
    small = scenes["box32"]

    # 1. speed routes on eps + u + F at b = 6, the baseline first; pick the fastest route whose
    #    errors are all no larger than the baseline's
    routes = _routes(bench, quick)
    route_rows = []
    for m in routes:
        row = bench.utility("routes", main_scene, m, 6, True, repeat=args.repeat)
        if row is not None:
            route_rows.append((m, row))
    base_row = route_rows[0][1]
    eligible = [
        (m, r)
        for m, r in route_rows[1:]
        if r.err_max <= base_row.err_max * (1 + EQUAL_ERROR)
        and float(m.solver.get("tolerance", 0)) <= LOOSEST_TOLERANCE
    ]
    best, best_small = min(eligible, key=lambda mr: mr[1].smooth) if eligible else route_rows[0]
    log(f"fastest route at equal or lower error on {main_scene.name}: {best.label}")
    # the fastest at equal error with any tolerance (shown, not recommended if too loose)
    loose = [
        (m, r)
        for m, r in route_rows[1:]
        if r.err_max <= base_row.err_max * (1 + EQUAL_ERROR)
        and float(m.solver.get("tolerance", 0)) > LOOSEST_TOLERANCE
        and r.smooth < best_small.smooth
    ]
    loosest = min(loose, key=lambda mr: mr[1].smooth)[0] if loose else None
    # the solver settings of the fastest eligible implicit route (the best route may be explicit)
    implicit = [(m, r) for m, r in eligible if m.smoothing in ("implicitEuler", "richardson")]
    fast = min(implicit, key=lambda mr: mr[1].smooth)[0] if implicit else best
    fast_solver, fast_reuse = fast.solver, fast.reuse

    # the default configuration and the super-time-stepping integrator on every scene
    by_label = {m.label: r for m, r in route_rows}
    default_rows: dict[str, Row | None] = {
        f"{main_scene.name} b=6": by_label.get(DEFAULT.label),
        f"{main_scene.name} baseline": base_row,
    }
    default_rows[f"{small.name} b=6"] = bench.utility("default", small, DEFAULT, 6, True)
    for b in (3, 12):
        default_rows[f"{main_scene.name} b={b:g}"] = bench.utility(
            "bandwidth", main_scene, DEFAULT, b, True
        )
        bench.utility("bandwidth", main_scene, CHEBYSHEV, b, True)
    default_rows[f"{main_scene.name} explicit b=12"] = bench.utility(
        "bandwidth", main_scene, EXPLICIT, 12, True
    )
    default_rows[f"{main_scene.name} eps"] = bench.utility(
        "pipeline", main_scene, DEFAULT, 6, False
    )

    # 2. every integrator, N = 1..64, eps only, solved tightly (the integrators, not the solver)
    sweep_reuse = True if bench.reuse_ok else None
    for m in _sweep(quick, pcg(1e-6), sweep_reuse) + _tolerance_rows(quick, sweep_reuse):
        try:
            bench.utility("integrators", main_scene, m, 6, False)
        except FoamError as exc:
            log(f"  {m.label}: failed: {' '.join(str(exc).split())[:200]}")

    # 3. bandwidth: b = 3 and 12 with the best route (and the baseline in the full set)
    flat: dict[float, Row] = {6: best_small}
    for b in (3, 12):
        row = bench.utility("bandwidth", main_scene, best, b, True)
        if row is not None:
            flat[b] = row
        if not quick:
            bench.utility("bandwidth", main_scene, BASELINE, b, True)
            bench.utility("bandwidth", main_scene, GAMG_ROUTE, b, True)

    # 4. direct kernel summation: eps only, b = 3 and 6 on box32 (and b = 3 on box64 in full)
    kernel_rows: dict[tuple[str, float], Row] = {}
    for scene, b in [(small, 3), (small, 6)] + ([] if quick else [(main_scene, 3)]):
        row = bench.utility("kernel", scene, kernel_method(b), b, False)
        if row is not None:
            kernel_rows[(scene.name, b)] = row
    diff_small = {
        b: bench.utility("kernel", small, best, b, False) for b in ((6,) if quick else (3, 6))
    }

    # 5. the hand-made pipeline and the utility for the same N (IE, N = 6)
    same_n = Method(
        "IE N=6, fastest solver settings", "implicitEuler", solver=fast_solver, reuse=fast_reuse
    )
    pipe = {}
    for all_fields in (False,) if quick else (False, True):
        pipe[all_fields] = (
            bench.pipeline(main_scene, 6, 6, all_fields),
            bench.utility("pipeline", main_scene, same_n, 6, all_fields),
        )

    # 6. context: scipy on the PCM field
    for scene in [main_scene] + ([] if quick else [big]):
        bench.scipy_filter(scene, 6, True)

    # 7. scaling and parallel: best route on box32 .. big, 2 ranks on big
    scaling = {main_scene.name: best_small}
    scaling[small.name] = bench.utility("scaling", small, best, 6, True, repeat=args.repeat)
    big_rows: dict[str, Row] = {}
    if not quick:
        big_rows["baseline"] = bench.utility("routes", big, BASELINE, 6, True)
        big_rows["best"] = bench.utility("routes", big, best, 6, True)
        if loosest is not None:
            big_rows["loose"] = bench.utility("routes", big, loosest, 6, True)
        scaling[big.name] = big_rows["best"]
        for b in (3, 12):
            bench.utility("bandwidth", big, best, b, True)
    else:
        big_rows["baseline"], big_rows["best"] = base_row, best_small
    big_rows["parallel"] = bench.utility("parallel", big, best, 6, True, nprocs=args.np)
    if not quick:
        default_rows[f"{big.name} b=6"] = bench.utility(
            "routes", big, DEFAULT, 6, True, repeat=BIG_DEFAULT_REPEAT
        )
        default_rows[f"{big.name} baseline"] = big_rows["baseline"]
    default_rows[f"{big.name} np"] = bench.utility(
        "parallel", big, DEFAULT, 6, True, nprocs=args.np, repeat=BIG_DEFAULT_REPEAT
    )

    # 8. unstructured tet scene (full set)
    if not quick:
        tet = build_tet(work, args.tet_cells)
        scenes["tet"] = tet
        log(f"scene tet: {tet.n_cells} cells, {tet.n_particles} particles ({tet.build_time:.1f} s)")
        bench.utility(
            "tet", tet, Method("PCM (no smoothing)", "PCM", smoothing="none", n_steps=0), 6, False
        )
        default_rows["tet baseline"] = bench.utility("tet", tet, BASELINE, 6, True)
        bench.utility("tet", tet, best, 6, True)
        default_rows["tet b=6"] = bench.utility("tet", tet, DEFAULT, 6, True)

    # 9. a time series in one process (the default, the same cloud at every time)
    series = bench.time_series(main_scene, DEFAULT, 6, 6 if quick else 21)

    # 10. the Python runner
    overhead = bench.runner_overhead(main_scene, best, 1 if quick else 2)

    info["load_end"] = _load()
    elapsed = time.perf_counter() - started
    _save_state(work, locals())
    return report_from_state(work)


def _save_state(work: Path, state: dict[str, Any]) -> None:
    """Pickle what the targets and the docs need (the scenes, the rows) into the work
    folder, so that a report can be regenerated without rerunning the measurements."""
    import pickle

    keep = {}
    for key, value in state.items():
        if key in ("args", "log", "lines"):
            continue
        if isinstance(value, Scene):
            continue
        if key == "bench":
            value = {
                "rows": value.rows,
                "reuse_ok": value.reuse_ok,
                "reference_time": value.reference_time,
            }
        keep[key] = value
    try:
        with open(work / "bench-state.pickle", "wb") as out:
            pickle.dump(keep, out)
    except (pickle.PicklingError, TypeError, AttributeError, OSError) as exc:
        print(f"(could not save the state: {exc})")


def report_from_state(work: Path) -> dict[str, Any]:
    """Evaluate the targets on the measurements saved in ``work`` (``bench-state.pickle``,
    written by :func:`run`); also how ``--report-only`` rewrites the docs without measuring."""
    import pickle
    from types import SimpleNamespace

    with open(Path(work) / "bench-state.pickle", "rb") as src:
        st = pickle.load(src)
    scenes = st["scenes"]
    rows = st["bench"]["rows"]
    big = scenes["box64" if st["quick"] else "box128"]
    small = scenes["box32"]
    of_default = default_targets(
        st["default_rows"],
        st["pipe"],
        st["stream"],
        scenes,
        big.name,
        st["quick"],
        st.get("series"),
    )
    targets = of_default + _targets(
        SimpleNamespace(rows=rows),
        st["best"],
        st["base_row"],
        st["big_rows"],
        st["flat"],
        st["kernel_rows"],
        st["diff_small"],
        st["pipe"],
        st["scaling"],
        st["stream"],
        st["overhead"],
        scenes,
        big,
        small,
    )
    models = {}
    for name in dict.fromkeys(["box64", big.name]):
        fit = cost_model(rows, name)
        if fit:
            models[name] = fit
    return {
        "quick": st["quick"],
        "work": str(work),
        "info": st["info"],
        "stream": st["stream"],
        "rows": rows,
        "targets": targets,
        "default_targets": len(of_default),
        "best": st["best"].label,
        "elapsed": st["elapsed"],
        "reference_time": st["bench"]["reference_time"],
        "scenes": scenes,
        "overhead": st["overhead"],
        "cost_model": models,
    }
