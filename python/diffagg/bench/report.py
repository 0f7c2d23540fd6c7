"""The report: machine info, tables, the Pareto figure and docs/benchmarks.md."""

from __future__ import annotations

import datetime
import math
import os
import platform
import subprocess
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._exceptions import DiffaggError
from ._config import HEX_FACES_PER_CELL, _fmt, _pct
from .measure import _cache_bytes, _env, pcg_dic_bytes_per_cell
from .scenes import Scene

if TYPE_CHECKING:
    from .methods import Row
    from .targets import Target


def _load() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "?"


def _machine_info() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 1024**2:.0f} GB"
    except OSError:
        pass
    root = Path(__file__).resolve().parents[3]

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
            ).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return "?"

    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory": mem,
        "kernel": platform.release(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "commit": git("rev-parse", "HEAD"),
        "dirty": bool(dirty) and dirty != "?",
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "load_start": _load(),
        "openfoam": _foam_version(),
    }


def _foam_version() -> str:
    try:
        return _env().get("WM_PROJECT_VERSION", "?")
    except DiffaggError:
        return "?"


_COLUMNS = [
    ("group", lambda r: r.group),
    ("scene", lambda r: r.scene),
    ("b/d_p", lambda r: f"{r.b:g}"),
    ("fields", lambda r: r.fields),
    ("method", lambda r: r.method),
    ("ranks", lambda r: str(r.ranks)),
    ("err ε %", lambda r: _pct(r.err_alpha)),
    ("err max %", lambda r: "–" if math.isnan(r.err_momentum) else _pct(r.err_max)),
    ("wall s", lambda r: _fmt(r.wall)),
    ("read s", lambda r: _fmt(r.read)),
    ("locate s", lambda r: _fmt(r.locate)),
    ("seed s", lambda r: _fmt(r.seed, 3)),
    ("smooth s", lambda r: _fmt(r.smooth)),
    ("write s", lambda r: _fmt(r.write)),
    ("aggr. s", lambda r: _fmt(r.aggregation)),
    ("solves", lambda r: f"{r.solves:g}" if r.solves else "–"),
    ("iterations", lambda r: str(r.iterations) if r.iterations else "–"),
    ("peak RSS MB", lambda r: _fmt(r.rss_mb, 0)),
    ("conservation", lambda r: f"{r.conservation:.0e}" if not math.isnan(r.conservation) else "–"),
    ("neg. cells", lambda r: str(r.negative_cells)),
]


def markdown_table(rows: Iterable[Row]) -> str:
    head = "| " + " | ".join(c for c, _ in _COLUMNS) + " |"
    sep = "|" + "|".join("---" for _ in _COLUMNS) + "|"
    body = ["| " + " | ".join(f(r) for _, f in _COLUMNS) + " |" for r in rows]
    return "\n".join([head, sep, *body])


def targets_table(targets: Iterable[Target]) -> str:
    lines = [
        "| target | measured | ratio | limit | verdict | where | what the time is spent on |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in targets:
        sign = "≥" if t.higher_is_better else "≤"
        lines.append(
            f"| {t.name} | {t.measured} | {t.ratio:.3g} | {sign} {t.limit:g} | **{t.verdict}** | {t.where} | {t.limits} |"
        )
    return "\n".join(lines)


_MARKERS = {
    "PCM": ("s", "black"),
    "implicitEuler": ("o", "tab:blue"),
    "crankNicolson": ("^", "tab:orange"),
    "explicitEuler": ("v", "tab:green"),
    "richardson": ("D", "tab:purple"),
    "firstMoment": ("P", "tab:pink"),
    "baseline": ("*", "tab:red"),
    "kernel": ("X", "tab:brown"),
    "pipeline": ("h", "tab:olive"),
    "scipy": ("d", "tab:cyan"),
    "chebyshev": ("p", "tab:gray"),
    "default": ("*", "gold"),
}


def pareto_front(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Points not beaten in both time and error, sorted by time."""
    front, best_err = [], math.inf
    for t, e in sorted(points):
        if e < best_err:
            front.append((t, e))
            best_err = e
    return front


def _scatter(ax: Any, rows: Sequence[Row], attr: str, seen: set[str], tag_scene: bool) -> None:
    """Points of the rows on one axis, one Pareto front per field set."""
    fronts: dict[str, list[tuple[float, float]]] = {}
    for r in rows:
        t, e = getattr(r, attr), r.err_alpha
        if math.isnan(t) or math.isnan(e) or t <= 0:
            continue
        marker, color = _MARKERS.get(r.family, ("o", "gray"))
        label = r.family if r.family not in seen else None
        seen.add(r.family)
        ax.loglog(
            t,
            100 * e,
            marker,
            color=color,
            ms=10 if r.family == "baseline" else 6,
            mfc="none" if r.fields == "ε" else color,
            label=label,
        )
        text = str(r.n_steps) if r.n_steps else ("auto" if r.family == "explicitEuler" else "")
        if tag_scene:
            text = f"{r.scene} b={r.b:g}" + (f" np={r.ranks}" if r.ranks > 1 else "")
        if text:
            ax.annotate(
                text,
                (t, 100 * e),
                textcoords="offset points",
                xytext=(4, 3),
                fontsize=7,
                color=color,
            )
        fronts.setdefault(r.fields, []).append((t, 100 * e))
    if not tag_scene:
        for fields, pts in fronts.items():
            front = pareto_front(pts)
            if len(front) > 1:
                ax.step(
                    *zip(*front),
                    where="post",
                    color="gray",
                    lw=0.8,
                    ls="--" if fields == "ε" else ":",
                    label=f"Pareto front, {fields}",
                )


def figure(rows: Sequence[Row], path: Path, title: str, others: Sequence[Row] = ()) -> None:
    """Pareto chart: error of eps against aggregation time and against whole-run wall time
    (box64, b = 6), and the other scenes against whole-run wall time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(15, 11.5))
    grid = fig.add_gridspec(2, 2)
    axes = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])]
    seen: set[str] = set()
    _scatter(axes[0], rows, "aggregation", seen, False)
    axes[0].set_xlabel("aggregation time [s] (seed + smooth; pipeline: its laplacianFoam runs)")
    _scatter(axes[1], rows, "wall", seen, False)
    axes[1].set_xlabel("whole-run wall time [s] (process: start-up, mesh, I/O included)")
    axes[0].set_title(title, fontsize=10)
    axes[1].set_title(title, fontsize=10)
    if others:
        axes.append(fig.add_subplot(grid[1, :]))
        _scatter(axes[2], others, "wall", seen, True)
        axes[2].set_xlabel("whole-run wall time [s]")
        axes[2].set_title("other scenes and bandwidths (labels: scene, b / d_p)", fontsize=10)
    handles, labels = [], []
    from matplotlib.ticker import NullFormatter

    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("L2 error of ε_s against the exact reference [%]")
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    axes[0].legend(handles, labels, fontsize=8, loc="upper right")
    fig.suptitle("Speed against error (open markers: ε alone; filled: ε + u_s + F; numbers: N)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_docs(result: dict[str, Any], out: Path, command: str) -> Path:
    """Write ``benchmarks.md`` and ``benchmarks-pareto.png`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    info, rows, targets = result["info"], result["rows"], result["targets"]
    main = "box64"
    shown = [r for r in rows if "tolerance study" not in r.method]
    fig_rows = [r for r in shown if r.scene == main and r.b == 6 and r.ranks == 1]
    others = [r for r in shown if r not in fig_rows]
    figure(
        fig_rows,
        out / "benchmarks-pareto.png",
        f"{main}: 64³ cells, Δx = d_p, ε ≈ 0.3, b = 6 d_p",
        others,
    )
    scenes: dict[str, Scene] = result["scenes"]
    scene_lines = "\n".join(
        f"| {s.name} | {s.mesh} | {s.n_cells} | {s.n_particles} | {s.faces_per_cell:.2f} | {s.build_time:.1f} |"
        for s in scenes.values()
    )
    n_fail = sum(1 for t in targets if t.verdict == "FAIL")
    n_graded = sum(1 for t in targets if t.verdict in ("PASS", "FAIL"))
    load_note = (
        f"Load average (1, 5, 15 min) at the start: {info['load_start']}; at the end: {info['load_end']} "
        f"on {info['cores']} cores"
    )
    text = f"""# Benchmarks: speed against error

Generated by `{command}` — do not edit by hand; rerun the command.{
        " (This report was rewritten with `--report-only` from the saved measurements of that run.)"
        if result.get("regenerated")
        else ""
    }
{"This is the **quick** subset (box32/box64 only)." if result["quick"] else "Full set."}

| | |
|---|---|
| date | {info["date"]} |
| commit | `{info["commit"]}`{
        " (with uncommitted changes in the work tree)" if info["dirty"] else ""
    } |
| machine | {info["cpu"]}, {info["cores"]} cores, {info["memory"]}, Linux {info["kernel"]} |
| software | OpenFOAM {info["openfoam"]}, Python {info["python"]}, numpy {info["numpy"]} |
| utility measured | `libdiffusionAggregation.so` built {info.get("built", "?")}, sha256 `{
        info.get("library", "?")
    }…` (copied at the start; every row ran this build) |
| machine load | {load_note}{
        ""
        if _idle(info)
        else " — **other jobs shared the machine**: wall times are inflated and noisy, ratios less so"
    } |
| STREAM triad | {", ".join(f"{t} thread(s): {v:.1f} GB/s" for t, v in result["stream"].items())} |
| benchmark wall time | {result["elapsed"] / 60:.1f} min (of which exact references {
        result["reference_time"]:.0f} s) |
| fastest route at equal or lower error | {result["best"]} |

![Pareto chart](benchmarks-pareto.png)

## Targets

{n_fail} of {n_graded} graded targets not met ("info" lines are context, not targets).

{targets_table(targets)}

## Where the smoothing time goes

{_cost_text(result)}

## Scenes

Walls on every side; one diameter d_p = 1 mm; random positions (seeded), mean ε_s = 0.3;
u_p = (0.1, 0, −0.05) + 0.05·N(0, 1) m/s, f_p = (0, 0, 2) µN + 1 µN·N(0, 1).

| scene | mesh | cells | particles | internal faces / cell | build s |
|---|---|---|---|---|---|
{scene_lines}

## All rows

Error: relative volume-weighted L2 error against the exact cell-averaged Gaussian (variance b²/2
per axis, mirror images at the walls) of the true particle positions; "max" is the largest of
the errors of ε_s, ε_s·u_s and F. Times: `wall` is the whole process; read, locate, seed, smooth,
write come from the utility's summary; "aggr." is seed + smooth (pipeline: its laplacianFoam
processes; scipy: PCM + filter). Conservation: largest relative difference between cell integral
and particle sum over all components. Peak RSS: largest process of the run (per rank in parallel).

{markdown_table(rows)}

## Method notes

{_notes()}
"""
    path = out / "benchmarks.md"
    path.write_text(text)
    write_readme_block(result, out.parent / "README.md", command)
    return path


#: the lines of README.md between which the benchmark writes its summary of the default
README_BEGIN = "<!-- benchmark summary: written by the benchmark, do not edit -->"
README_END = "<!-- end of the benchmark summary -->"


def readme_block(result: dict[str, Any], command: str) -> str:
    """The summary of a run README.md shows: when, where, and the targets of the default."""
    info, targets = result["info"], result["targets"]
    graded = [t for t in targets if t.verdict in ("PASS", "FAIL")]
    mine = targets[: result.get("default_targets", len(targets))]
    lines = [
        f"Latest run: `{command}` ({'quick subset' if result['quick'] else 'full set'}), "
        f"{info['date']}, commit {info['commit'][:7]}"
        + (" with uncommitted changes" if info["dirty"] else "")
        + f", {info['cores']} cores, load average {info['load_start']} at the start"
        + ("" if _idle(info) else " (shared with other jobs: wall times inflated, ratios less so)")
        + f", {result['elapsed'] / 60:.1f} min. "
        f"{sum(t.passed for t in graded)} of {len(graded)} graded targets are met; the "
        "targets of the default (ε + u_s + F, b = 6 d_p unless said; the phases of the whole "
        "runs are in docs/benchmarks.md):",
        "",
        "| target | measured | ratio | where | |",
        "|---|---|---|---|---|",
    ]
    for t in mine:
        sign = "≥" if t.higher_is_better else "≤"
        lines.append(
            f"| {t.name} ({sign} {t.limit:g}) | {t.measured} | {t.ratio:.3g} | {t.where} | "
            f"{t.verdict} |"
        )
    return "\n".join(lines)


def write_readme_block(result: dict[str, Any], readme: Path, command: str) -> bool:
    """Replace the summary between :data:`README_BEGIN` and :data:`README_END` in ``readme``
    (the README.md beside the docs folder written); False if there is none to replace."""
    if not readme.is_file():
        return False
    text = readme.read_text()
    start, end = text.find(README_BEGIN), text.find(README_END)
    if start < 0 or end < start:
        return False
    block = readme_block(result, command)
    readme.write_text(text[: start + len(README_BEGIN)] + "\n" + block + "\n" + text[end:])
    return True


def _cost_text(result: dict[str, Any]) -> str:
    models = result.get("cost_model") or {}
    if not models:
        return "(not enough matrix-reused PCG/DIC routes to fit a cost model)"
    bpc = pcg_dic_bytes_per_cell(HEX_FACES_PER_CELL)
    stream1 = result["stream"].get(1, math.nan)
    lines = [
        (
            "Straight-line fit of smoothing time against PCG/DIC iterations over the implicit-Euler "
            "N = 6 routes with the matrix reused (same 42 solves, different tolerances): the cost of "
            "one iteration, and the fixed cost of one solve (right-hand side, solver and "
            "preconditioner set-up, initial residual and norm factor, the conservation correction's "
            "explicit Laplacian, copies), which does not depend on the tolerance. Once the "
            "tolerance is loose, the fixed cost is a large part of the smoothing time."
        ),
        "",
        (
            "| scene | routes fitted | ms per iteration | ns per cell-iteration | GB/s at "
            f"{bpc:.0f} B/cell-iteration | of STREAM (1 thread, {stream1:.1f} GB/s) | "
            "fixed ms per solve | = iterations |"
        ),
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, m in models.items():
        gbs = bpc / m["ns_per_cell_iteration"]
        lines.append(
            f"| {name} | {m['points']} | {1e3 * m['iteration_s']:.2f} | "
            f"{m['ns_per_cell_iteration']:.1f} | {gbs:.1f} | {100 * gbs / stream1:.0f} % | "
            f"{1e3 * m['solve_s']:.1f} | {m['solve_in_iterations']:.1f} |"
        )
    lines += [
        "",
        (
            "More than 100 % of STREAM means the matrix and vectors are served largely from the "
            f"last-level cache ({_cache_bytes() >> 20} MiB reported here) rather than memory; the "
            "STREAM arrays are 4× that cache."
        ),
    ]
    return "\n".join(lines)


def _idle(info: dict[str, Any]) -> bool:
    try:
        loads = [float(v) for v in info["load_start"].split()[:1] + info["load_end"].split()[:1]]
        return max(loads) < 0.5 * (info["cores"] or 1)
    except (ValueError, KeyError, AttributeError):
        return False


def _notes() -> str:
    """The module docstring's definitions as a markdown list."""
    doc = __doc__ or ""
    start = doc.find("Definitions\n")
    if start < 0:
        return ""
    items: list[list[str]] = []
    for line in doc[start:].splitlines()[2:]:
        if not line.strip():
            continue
        if line.startswith("    ") and items:
            items[-1].append(line.strip())
        else:
            items.append([line.strip()])
    return "\n".join(f"- **{it[0]}**: {' '.join(it[1:])}" for it in items)
