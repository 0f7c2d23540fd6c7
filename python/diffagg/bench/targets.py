"""The speed targets: each measured ratio with PASS/FAIL, and what limits the ones not met."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._config import BIG_DEFAULT_REPEAT, EQUAL_ERROR, LOOSEST_TOLERANCE, _pct
from .measure import (
    chebyshev_stage_bytes_per_cell,
    explicit_step_bytes_per_cell,
    pcg_dic_bytes_per_cell,
)
from .methods import DEFAULT, Row

if TYPE_CHECKING:
    from .measure import Bench
    from .methods import Method
    from .scenes import Scene


@dataclasses.dataclass
class Target:
    name: str
    measured: str
    ratio: float
    limit: float
    higher_is_better: bool
    where: str
    limits: str = ""
    informative: bool = False

    @property
    def passed(self) -> bool:
        if math.isnan(self.ratio) or self.informative:
            return False
        return self.ratio >= self.limit if self.higher_is_better else self.ratio <= self.limit

    @property
    def verdict(self) -> str:
        if self.informative:
            return "info"
        if math.isnan(self.ratio):
            return "n/a"
        return "PASS" if self.passed else "FAIL"


def _phases(row: Row) -> str:
    parts = [
        ("read", row.read),
        ("locate", row.locate),
        ("seed", row.seed),
        ("smooth", row.smooth),
        ("write", row.write),
    ]
    rest = "start-up + mesh"
    if not math.isnan(row.mesh):
        # the utility times its own start-up: what is left is loading the libraries before
        # main, publishing the outputs (the renames after the timed staging) and the exit
        parts = [("mesh", row.mesh), ("set-up", row.setup), *parts]
        rest = "libraries + commit + exit"
    other = row.wall - sum(v for _, v in parts if not math.isnan(v))
    parts.append((rest, other))
    return ", ".join(
        f"{k} {v:.2f} s ({100 * v / row.wall:.0f} %)" for k, v in parts if not math.isnan(v)
    )


def cost_model(rows: Sequence[Row], scene: str) -> dict[str, float] | None:
    """Fit ``smooth = a * iterations + c`` over the IE N = 6, PCG/DIC, matrix-reused routes of
    ``scene`` (same number of solves, different tolerances): the cost of one PCG/DIC iteration
    and the fixed cost of one solve (assembly-free: matrix reused)."""
    pts = [
        (r.iterations, r.smooth, r.solves, r.cells)
        for r in rows
        if r.scene == scene
        and r.group == "routes"
        and r.method.startswith("IE N=6, PCG/DIC")
        and r.method.endswith("matrix reused")
    ]
    if len(pts) < 2:
        return None
    it, sm, solves, cells = (np.array(v, dtype=float) for v in zip(*pts))
    a, c = np.polyfit(it, sm, 1)
    return {
        "iteration_s": float(a),
        "ns_per_cell_iteration": float(1e9 * a / cells[0]),
        "solve_s": float(c / solves[0]),
        "solve_in_iterations": float(c / solves[0] / a) if a > 0 else math.nan,
        "points": len(pts),
    }


def _targets(
    bench: Bench,
    best: Method,
    base_row: Row,
    big_rows: dict[str, Row],
    flat: dict[float, Row],
    kernel_rows: dict[tuple[str, float], Row],
    diff_small: dict[float, Row | None],
    pipe: dict[bool, tuple[Row, Row | None]],
    scaling: dict[str, Row | None],
    stream: dict[int, float],
    overhead: dict[str, float],
    scenes: dict[str, Scene],
    big: Scene,
    small: Scene,
) -> list[Target]:
    out: list[Target] = []
    nan = math.nan
    base, top = big_rows["baseline"], big_rows["best"]
    # 1. against the peer baseline
    ok_err = top.err_max <= base.err_max * (1 + EQUAL_ERROR)
    ratio = base.smooth / top.smooth if ok_err else nan
    out.append(
        Target(
            "≥ 4× less smoothing time than the SediFoam-style baseline at equal or lower error (ε+u+F)",
            f"{base.smooth:.2f} s → {top.smooth:.2f} s; error {_pct(base.err_max)} % → {_pct(top.err_max)} %"
            + ("" if ok_err else " (error higher: not comparable)"),
            ratio,
            4.0,
            True,
            f"{big.name}, b = 6, {top.method}",
            f"baseline {base.iterations} iterations in {base.solves:g} solves; best {top.iterations} in {top.solves:g}",
        )
    )
    loose = big_rows.get("loose")
    if loose is not None:
        out.append(
            Target(
                f"the same with a tolerance looser than {LOOSEST_TOLERANCE:g} (not eligible: the "
                "answer depends on how far the solver got)",
                f"{base.smooth:.2f} s → {loose.smooth:.2f} s; error {_pct(base.err_max)} % → "
                f"{_pct(loose.err_max)} %",
                base.smooth / loose.smooth,
                4.0,
                True,
                f"{big.name}, b = 6, {loose.method}",
                informative=True,
            )
        )
    # 2a. against the kernel at b = 6
    k6, d6 = kernel_rows.get((small.name, 6)), diff_small.get(6)
    if k6 is not None and d6 is not None:
        out.append(
            Target(
                "≥ 10× faster than direct kernel summation at b = 6 (aggregation phase, ε)",
                f"kernel {k6.aggregation:.2f} s, diffusion {d6.aggregation:.2f} s "
                f"(whole runs {k6.wall:.2f} s vs {d6.wall:.2f} s)",
                k6.aggregation / d6.aggregation,
                10.0,
                True,
                f"{small.name}, b = 6",
            )
        )
    k3 = kernel_rows.get((small.name, 3))
    if k3 is not None and k6 is not None:
        growth = math.log(k6.aggregation / k3.aggregation) / math.log(2)
        out.append(
            Target(
                "kernel cost growth with b (expected ~ (b/Δx)^3): exponent from b = 3 → 6",
                f"{k3.aggregation:.2f} s → {k6.aggregation:.2f} s",
                growth,
                3.0,
                False,
                f"{small.name}",
                informative=True,
            )
        )
    # 2b. flat in b: every method run at b = 3 and 12 on one scene (eps + u + F, 1 rank)
    by_method: dict[tuple[str, str], dict[float, Row]] = {}
    for r in bench.rows:
        if r.fields == "ε+u+F" and r.ranks == 1 and r.family not in ("baseline", "scipy", "PCM"):
            by_method.setdefault((r.scene, r.method), {})[r.b] = r
    for (scene_name, label), rows in by_method.items():
        if 3 in rows and 12 in rows:
            r3, r12 = rows[3], rows[12]
            out.append(
                Target(
                    "diffusion cost nearly flat in b: smooth time(b = 12) / time(b = 3) ≤ 1.5",
                    f"{r3.smooth:.2f} s ({r3.iterations} it) → {r12.smooth:.2f} s ({r12.iterations} it)",
                    r12.smooth / r3.smooth,
                    1.5,
                    False,
                    f"{scene_name}, ε+u+F, {label}",
                    "PCG iterations per solve grow with D Δt/Δx² = b²/(4 N Δx²)"
                    if "PCG" in label
                    else "",
                    informative=label != best.label,
                )
            )
    # 3. against the hand-made pipeline
    for prow, urow in pipe.values():
        if urow is None:
            continue
        out.append(
            Target(
                f"whole utility run ≤ 0.5 × hand-made laplacianFoam pipeline, same N = 6 ({prow.fields})",
                f"utility {urow.wall:.2f} s, pipeline {prow.wall:.2f} s "
                f"(laplacianFoam processes {prow.aggregation:.2f} s)",
                urow.wall / prow.wall,
                0.5,
                False,
                f"{prow.scene}, b = 6",
                _phases(urow),
            )
        )
    # 4. bandwidth
    bpc = pcg_dic_bytes_per_cell(scenes[top.scene].faces_per_cell)
    if top.explicit_steps and top.smooth > 0:
        spc = explicit_step_bytes_per_cell(scenes[top.scene].faces_per_cell)
        gbs = spc * top.cells * top.explicit_steps / top.smooth / 1e9
        out.append(
            Target(
                "smoothing phase ≥ 50 % of the STREAM-triad bandwidth (1 rank vs 1 thread)",
                f"{gbs:.2f} GB/s of {stream.get(1, nan):.2f} GB/s; model {spc:.0f} B/cell/step, "
                f"{top.explicit_steps} explicit steps",
                gbs / stream.get(1, nan),
                0.5,
                True,
                f"{top.scene}, {top.method}",
                f"{1e9 * top.smooth / (top.cells * top.explicit_steps):.1f} ns per cell-step",
            )
        )
    if top.iterations and top.smooth > 0:
        gbs = bpc * top.cells * top.iterations / top.smooth / 1e9
        per_solve = bpc * top.iterations / max(top.solves, 1)
        out.append(
            Target(
                "smoothing phase ≥ 50 % of the STREAM-triad bandwidth (1 rank vs 1 thread)",
                f"{gbs:.2f} GB/s of {stream.get(1, nan):.2f} GB/s; model {bpc:.0f} B/cell/iteration, "
                f"{per_solve:.0f} B/cell/solve ({top.iterations / max(top.solves, 1):.1f} it/solve)",
                gbs / stream.get(1, nan),
                0.5,
                True,
                f"{top.scene}, {top.method}",
                f"{1e9 * top.smooth / (top.cells * max(top.iterations, 1)):.1f} ns per cell-iteration",
            )
        )
    # 5. scaling
    pts = [(r.cells, r.total, r.smooth) for r in scaling.values() if r is not None]
    if len(pts) >= 2:
        pts.sort()
        x = np.log([p[0] for p in pts])
        for label, col, info in (
            ("utility total", 1, False),
            ("smoothing", 2, True),
        ):
            y = np.log([p[col] for p in pts])
            alpha = float(np.polyfit(x, y, 1)[0])
            out.append(
                Target(
                    f"scaling: time ∝ N_cells^α with α ≤ 1.1 ({label})",
                    ", ".join(f"{p[0]} cells {p[col]:.2f} s" for p in pts),
                    alpha,
                    1.1,
                    False,
                    " → ".join(f"{round(p[0] ** (1 / 3))}³" for p in pts) + f", {best.label}",
                    informative=info,
                )
            )
        if len(pts) >= 3:
            for label, col in (("utility total", 1), ("smoothing", 2)):
                alpha = math.log(pts[-1][col] / pts[-2][col]) / math.log(pts[-1][0] / pts[-2][0])
                out.append(
                    Target(
                        f"scaling without the in-cache smallest scene ({label})",
                        f"{pts[-2][0]} → {pts[-1][0]} cells: {pts[-2][col]:.2f} → {pts[-1][col]:.2f} s",
                        alpha,
                        1.1,
                        False,
                        f"{round(pts[-2][0] ** (1 / 3))}³ → {round(pts[-1][0] ** (1 / 3))}³",
                        informative=True,
                    )
                )
    par = big_rows.get("parallel")
    if par is not None:
        speed = top.total / par.total
        out.append(
            Target(
                f"{par.ranks} ranks ≥ 1.7× faster than 1 rank (utility total; efficiency = speed-up / ranks)",
                f"{top.total:.2f} s → {par.total:.2f} s, efficiency {100 * speed / par.ranks:.0f} %; "
                f"whole process {top.wall:.2f} s → {par.wall:.2f} s; smoothing {top.smooth:.2f} → {par.smooth:.2f} s",
                speed,
                1.7,
                True,
                f"{big.name}, {best.label}",
                _phases(par),
            )
        )
    # 6. set-up
    read_locate = (0 if math.isnan(top.read) else top.read) + top.locate
    out.append(
        Target(
            "read + locate ≤ smoothing time",
            f"read {top.read:.2f} s + locate {top.locate:.2f} s vs smooth {top.smooth:.2f} s",
            read_locate / top.smooth,
            1.0,
            False,
            f"{top.scene}, {top.method}",
            _phases(top),
        )
    )
    out.append(
        Target(
            "Python runner adds ≤ 10 % to the utility's own wall time",
            f"run_aggregate {overhead['runner']:.2f} s vs utility process {overhead['direct']:.2f} s",
            overhead["overhead"],
            0.10,
            False,
            f"{scenes['box64'].name if 'box64' in scenes else ''}, {best.label}",
        )
    )
    # 7. memory
    for row in (top, par):
        if row is None or math.isnan(row.rss_mb):
            continue
        budget = (1.5e3 * row.cells / row.ranks + 200 * row.particles) / 1e6
        out.append(
            Target(
                "peak RSS ≤ 1.5 KB/cell + 200 B/particle"
                + (" (per rank, cells/ranks)" if row.ranks > 1 else ""),
                f"{row.rss_mb:.0f} MB of {budget:.0f} MB "
                f"({1e6 * row.rss_mb / row.cells * row.ranks:.0f} B/cell all-in)",
                row.rss_mb / budget,
                1.0,
                False,
                f"{row.scene}, {row.ranks} rank(s)",
            )
        )
    return out


def default_targets(
    rows: dict[str, Row | None],
    pipe: dict[bool, tuple[Row, Row | None]],
    stream: dict[int, float],
    scenes: dict[str, Scene],
    big: str,
    quick: bool,
    series: dict[str, float] | None = None,
) -> list[Target]:
    """The targets of the default configuration (what a user gets without any settings)."""
    out: list[Target] = []
    nan = math.nan

    def get(key: str) -> Row | None:
        return rows.get(key)

    out += _user_wait_targets(get, big, quick, series)

    # 1. against the SediFoam-style baseline, eps + u + F, b = 6
    main = "box64"
    scenes_graded = [(main, 10.0)] + ([] if quick else [(big, 10.0), ("tet", 4.0)])
    for name, limit in scenes_graded:
        d, base = get(f"{name} b=6"), get(f"{name} baseline")
        if d is None or base is None:
            continue
        ok = d.err_max <= base.err_max * (1 + EQUAL_ERROR)
        out.append(
            Target(
                f"the default ≥ {limit:g}× less smoothing time than the SediFoam-style baseline "
                "at ≤ its error (ε+u+F)",
                f"{base.smooth:.2f} s → {d.smooth:.2f} s; error {_pct(base.err_max)} % → "
                f"{_pct(d.err_max)} %" + ("" if ok else " (error higher)"),
                base.smooth / d.smooth if ok else nan,
                limit,
                True,
                f"{name}, b = 6, {d.note}",
                f"baseline {base.iterations} PCG iterations in {base.solves:g} solves; default "
                f"{d.stages} stages for all 7 fields"
                + ("; the tets' smallest cells set λ_max" if name == "tet" else ""),
            )
        )
    # 2. cost against b
    d3, d12 = get(f"{main} b=3"), get(f"{main} b=12")
    if d3 is not None and d12 is not None:
        out.append(
            Target(
                "the default's cost ∝ b/Δx or flatter: time(b = 12)/time(b = 3) ≤ 4.5",
                f"{d3.smooth:.2f} s ({d3.stages} stages) → {d12.smooth:.2f} s ({d12.stages} stages)",
                d12.smooth / d3.smooth,
                4.5,
                False,
                f"{main}, ε+u+F",
                "stages ∝ sqrt(τ λ_max) ∝ b/Δx; fixed costs (assembly, λ_max, limiter, copies) "
                "weigh more at b = 3",
            )
        )
    ex = get(f"{main} explicit b=12")
    if d12 is not None and ex is not None:
        ok = d12.err_max <= ex.err_max * (1 + EQUAL_ERROR)
        out.append(
            Target(
                "at b = 12 the default ≥ 3× faster than explicitEuler nSteps 0 at ≤ its error",
                f"explicit {ex.smooth:.2f} s ({ex.explicit_steps // 7} steps), error "
                f"{_pct(ex.err_max)} %; default {d12.smooth:.2f} s ({d12.stages} stages), "
                f"error {_pct(d12.err_max)} %" + ("" if ok else " (error higher)"),
                ex.smooth / d12.smooth if ok else nan,
                3.0,
                True,
                f"{main}, ε+u+F, b = 12",
                ""
                if ok
                else "the default's error is the expansion's (tolerance 1e-3), explicit "
                "Euler's is the semi-discrete operator's alone",
            )
        )
    # 3. bandwidth of the smoothing phase
    for key in dict.fromkeys((f"{main} b=6", f"{big} b=6")):
        d = get(key)
        if d is None or not d.stages or not d.smooth > 0:
            continue
        lattice = d.stencil == "lattice"
        faces = scenes[d.scene].faces_per_cell
        bpc = chebyshev_stage_bytes_per_cell(7, faces, lattice, d.fused)
        before = 7 * chebyshev_stage_bytes_per_cell(1, faces, False)
        gbs = bpc * d.cells * d.stages / d.smooth / 1e9
        form = "each field's stage one pass" if d.fused else "7 fields in one pass"
        out.append(
            Target(
                "the default's smoothing phase ≥ 70 % of the STREAM-triad bandwidth (1 rank)",
                f"{gbs:.2f} GB/s of {stream.get(1, nan):.2f} GB/s; {bpc:.0f} B/cell/stage, "
                f"{form} ({d.stencil} stencil; {before:.0f} B with the LDU loop, one field after "
                f"the other), {d.stages} stages",
                gbs / stream.get(1, nan),
                0.7,
                True,
                f"{d.scene}, {d.method}",
                f"{1e9 * d.smooth / (d.cells * d.stages):.1f} ns per cell-stage (7 fields); the "
                "smoothing time also holds assembly, λ_max, the limiter and 7 field copies",
            )
        )
    # 4. two ranks
    one, two = get(f"{big} b=6") or get(f"{main} b=6"), get(f"{big} np")
    if one is not None and two is not None:
        out.append(
            Target(
                f"{two.ranks} ranks ≥ 1.8× faster than 1 rank with the default (smoothing)",
                f"smoothing {one.smooth:.2f} s → {two.smooth:.2f} s; utility total "
                f"{one.total:.2f} s → {two.total:.2f} s",
                one.smooth / two.smooth,
                1.8,
                True,
                f"{two.scene}, b = 6, ε+u+F",
                f"utility total speed-up {one.total / two.total:.2f}; " + _phases(two),
            )
        )
    # 5. eps alone, whole run, against the hand-made pipeline
    eps = get(f"{main} eps")
    prow = pipe.get(False, (None, None))[0]
    if eps is not None and prow is not None:
        out.append(
            Target(
                "the default's ε-alone whole run ≤ 0.5 × the hand-made laplacianFoam pipeline",
                f"utility {eps.wall:.2f} s, pipeline {prow.wall:.2f} s",
                eps.wall / prow.wall,
                0.5,
                False,
                f"{main}, b = 6",
                _phases(eps),
            )
        )
    # 6. safety: conservation and positivity of the default rows, against the baseline's
    #    measured the same way (ASCII fields read back: eps u_s = alpha U carries the written
    #    precision, ~1e-12 for eps + u + F)
    pairs = [
        (r, get(f"{r.scene} baseline"))
        for r in rows.values()
        if r is not None and r.method == DEFAULT.label and r.fields == "ε+u+F" and r.b == 6
    ]
    pairs = list({(d.scene, d.ranks): (d, base) for d, base in pairs if base is not None}.values())
    eps_rows = [r for r in rows.values() if r is not None and r.method == DEFAULT.label]
    if pairs:
        ratio = max(d.conservation / max(base.conservation, 1e-300) for d, base in pairs)
        neg = sum(r.negative_cells for r in eps_rows)
        eps_only = [r.conservation for r in eps_rows if r.fields == "ε"]
        out.append(
            Target(
                "the default conserves as well as the baseline (read back from the written "
                "fields), no negative cells",
                ", ".join(
                    f"{d.scene}: {d.conservation:.1e} vs {base.conservation:.1e}"
                    for d, base in pairs
                )
                + (f"; ε alone {max(eps_only):.1e}" if eps_only else "")
                + f"; {neg} negative cells in {len(eps_rows)} rows",
                ratio if neg == 0 else nan,
                1.01,
                False,
                ", ".join(sorted({r.scene for r in eps_rows})),
                "",
            )
        )
    return out


def _user_wait_targets(
    get: Callable[[str], Row | None],
    big: str,
    quick: bool,
    series: dict[str, float] | None,
) -> list[Target]:
    """What a user waits for: the default's aggregation (seed + smooth) and whole run (process
    start to exit) against the SediFoam-style baseline's, the seeding's share, the seeding on
    two ranks and the cost of an extra time of a series in one process."""
    out: list[Target] = []
    nan = math.nan
    main = "box64"
    graded = list(dict.fromkeys([main, big]))
    for name in graded:
        d, base = get(f"{name} b=6"), get(f"{name} baseline")
        if d is None or base is None:
            continue
        ok = d.err_max <= base.err_max * (1 + EQUAL_ERROR)
        where = f"{name}, b = 6, ε+u+F" + (" (--quick: box128 not run)" if quick else "")
        out.append(
            Target(
                "the default's aggregation (seed + smooth) ≥ 10× less time than the "
                "SediFoam-style baseline's at ≤ its error",
                f"{base.aggregation:.2f} s → {d.aggregation:.2f} s (seed {base.seed:.2f} → "
                f"{d.seed:.2f} s, smooth {base.smooth:.2f} → {d.smooth:.2f} s); error "
                f"{_pct(base.err_max)} % → {_pct(d.err_max)} %" + ("" if ok else " (error higher)"),
                base.aggregation / d.aggregation if ok else nan,
                10.0,
                True,
                where,
                "default: " + _phases(d),
            )
        )
        out.append(
            Target(
                "the default's whole run (process start to exit) ≥ 5× less time than the "
                "SediFoam-style baseline's",
                f"{base.wall:.2f} s → {d.wall:.2f} s (smoothing alone {base.smooth / d.smooth:.1f}×)",
                base.wall / d.wall,
                5.0,
                True,
                where,
                "default: " + _phases(d) + "; baseline: " + _phases(base),
            )
        )
        out.append(
            Target(
                "the default's seeding ≤ 0.3 × its smoothing time",
                f"seed {d.seed:.3f} s, smooth {d.smooth:.3f} s",
                d.seed / d.smooth,
                0.3,
                False,
                where,
                "",
            )
        )
    one, two = get(f"{big} b=6"), get(f"{big} np")
    if one is not None and two is not None:
        out.append(
            Target(
                f"the default's seeding on {two.ranks} ranks ≤ 0.6 × its 1-rank time",
                f"seed {one.seed:.3f} s → {two.seed:.3f} s (the slowest rank's; each the "
                f"fastest of {BIG_DEFAULT_REPEAT} runs)",
                two.seed / one.seed,
                0.6,
                False,
                f"{big}, b = 6, ε+u+F" + (" (--quick: box64 instead of box128)" if quick else ""),
                f"{two.ranks} ranks: " + _phases(two),
            )
        )
    tet, hexa = get("tet b=6"), get(f"{big} b=6")
    if tet is not None and hexa is not None:
        per_tet, per_hex = tet.smooth / tet.cells, hexa.smooth / hexa.cells
        out.append(
            Target(
                "on tets the default's smoothing per cell ≤ 3 × the hex box's at the same b",
                f"{1e6 * per_tet:.2f} µs per cell ({tet.cells} tets, {tet.smooth:.2f} s) vs "
                f"{1e6 * per_hex:.2f} µs ({hexa.cells} hexes, {hexa.smooth:.2f} s)",
                per_tet / per_hex,
                3.0,
                False,
                f"tet (a gmsh tet cube, not the bed) against {big}, b = 6, ε+u+F",
                f"tets: {tet.note}; hexes: {hexa.note}",
            )
        )
    if series is not None:
        n = int(series["times"])
        out.append(
            Target(
                "a time series in one process: cost per extra time ≤ 1.2 × (seed + smooth + "
                "write) of one time",
                f"{n} times {series['wall_series']:.2f} s, one time {series['wall_one']:.2f} s → "
                f"{series['per_extra']:.3f} s per extra time; one time's seed + smooth + write "
                f"{series['one_time']:.3f} s",
                series["per_extra"] / series["one_time"],
                1.2,
                False,
                f"{main}, b = 6, ε+u+F, the default, the same cloud at every time "
                f"({n} times, not 100: the bench's budget)",
                f"operators reused at {int(series['reused'])} of {n - 1} extra times; the summary's "
                f"total of an extra time {series['extra_total']:.3f} s (read + locate + seed + "
                "smooth + write)",
            )
        )
    return out
