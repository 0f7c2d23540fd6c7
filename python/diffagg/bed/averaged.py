"""Time-averaged profiles of bed runs (``diffagg profiles``): what a measurement of a bed's
mean voidage and particle velocity can judge, with their standard errors, and the pressure
drop's statistics over the same window.

From the means the function object ``fieldAverage1`` writes at the run's write times
(averaging from its ``timeStart`` t_0 in ``system/controlDict``):

- the mean voidage ``alpha.<phase>Mean`` across the width at given heights (default 16.4
  and 31.2 mm) and the mean upward particle velocity at given heights (default 19.9 mm),
  the smoothed solid momentum over the smoothed solid fraction, ``alphaU.<solid>Mean /
  alpha.<solid>Mean`` (particle-weighted; ``<solid>`` the x cloud's name,
  ``constant/lammpsCouplingDict``'s ``cloud``, unless given), each averaged over the depth, on ``--points``
  points (default 100) from x = 1 mm to 43 mm across the width (x from the box's side at
  its lowest coordinate, heights from its bottom). The profile is interpolated linearly
  between the cell centres of the structured hex mesh: each column of cells is averaged
  over the depth, then the column means are interpolated linearly in height and then
  across the width (a point beyond the outermost centres takes the outermost centre's
  value); the velocity is the ratio of the interpolated momentum and solid fraction (nan
  where no particle ever was);
- a written time whose means were dropped (Case 5's ``./checkpoint``) is read from the summary
  :mod:`~diffagg.bed.written` kept of it, ``<time>/bedTime.npz`` (the same columns, and its
  bed height);
- their standard errors from batch means: the mean M_k written at t_k gives the mean over
  [t_(k-1), t_k] as (T_k M_k - T_(k-1) M_(k-1)) / (T_k - T_(k-1)), T_k the time averaged
  by t_k (fieldAverage's ``totalTime`` in ``<t_k>/uniform/functionObjects/
  functionObjectProperties``: t_k - t_0 and the one step ending at t_0); the write
  intervals after t_0 are grouped into the N_BATCHES batches of ``diffagg bed`` (nan with
  fewer intervals than batches), the velocity's batch values the ratio of the batch
  means;
- over the same window [t_0, t_end]: the pressure drop's mean against the buoyant weight
  W', its std and power-weighted mean frequency with their 2-standard-error bands, the
  dominant frequency and the spectrum (the functions of ``diffagg bed``), the bed height
  2<h_p> and the share of particles above it (at the written times of the window), and
  from the solver log the CPU and wall time (``ExecutionTime = .. s  ClockTime = .. s``)
  and, for diffusionLammpsFoam, the step's split (DEM, locate+exchange, aggregation,
  interpolation, fluid).

Each run's method (``pcm`` for ``smoothing none``, else ``diffusion``), b/d_p, the inlet's
superficial velocity U0 and Δx/d_p (the cells' width across the bed over the particles'
mean diameter) are read from the run. Writes ``profiles.csv``, ``profiles-se.csv`` (the same
rows, the value the standard error), ``summary.csv`` (one row per run), ``spectra.csv`` and
the figures ``profiles-<method>.png``, ``spectra.png`` and ``snapshots.png`` (the solid fraction
of every run at one instant: the latest written time all the runs have their fields at, or each
run's latest if they share none).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._exceptions import ConfigError, PathLike, ReadError
from .._foamio import _atomic_write
from .analysis import (
    _per_time,
    buoyant_weight,
    drag_series,
    log_statistics,
    method_of,
    snapshot_times,
    solid_snapshot,
    status_of,
)
from .case import (
    Bed,
    entry,
    inlet_velocity,
    parsed,
    particles,
    pressure_drop,
    read_bed,
    times,
    x_cloud_name,
)
from .signal import N_BATCHES, batch_error, batch_se, signal_statistics
from .tables import TABLES, merged, table_runs
from .written import kept_rows, mean_files, time_columns

__all__ = ["PROFILE_COLUMNS", "SUMMARY_COLUMNS", "batch_means", "profile", "profiles"]

#: the columns of profiles.csv and profiles-se.csv
PROFILE_COLUMNS = (
    "run",
    "method",
    "U0",
    "dx_dp",
    "b_dp",
    "quantity",
    "y_m",
    "x_m",
    "value",
    "window_s",
)
#: the columns of summary.csv
SUMMARY_COLUMNS = (
    "run", "method", "U0", "dx_dp", "b_dp", "solver", "status", "t_start_s", "t_end_s",
    "window_s", "particles", "weight_Pa", "dp_mean_Pa", "dp_mean_over_W", "dp_mean_over_W_2se",
    "dp_std_Pa", "dp_std_2se_Pa", "f_mean_Hz", "f_mean_2se_Hz", "f_dom_Hz", "f_res_Hz",
    "bed_height_m", "bed_height_2se_m", "share_above_bed", "eps_s_max", "clipped_max",
    "cpu_s", "wall_s", "simulated_s", "cpu_s_per_simulated_s", "share_DEM",
    "share_locate_exchange", "share_aggregation", "share_interpolation", "share_fluid",
    "eps_s_max_t_s", "eps_s_max_x_m", "eps_s_max_y_m",
)  # fmt: skip
FIELD_AVERAGE = "fieldAverage1"


def interpolate(
    bed: Bed, values: npt.ArrayLike, heights: Sequence[float], x: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """A cell field averaged over the depth and interpolated linearly between the cell
    centres at ``heights`` (above the bottom) and ``x`` (across the width, from the box's
    side at its lowest coordinate): ``[len(heights), len(x)]``. Beyond the outermost
    centres, the outermost centre's value."""
    return interpolate_columns(bed, bed.depth_average(values), heights, x)


def interpolate_columns(
    bed: Bed, columns: npt.NDArray[np.float64], heights: Sequence[float], x: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`interpolate` of a field already averaged over the depth (``[height, width]``,
    from the bottom up)."""
    hc = bed.sign * (bed.box.centres(bed.up) - bed.bottom)
    hc = hc if bed.sign > 0 else hc[::-1]
    xc = bed.box.centres(bed.width_axis) - bed.box.lo[bed.width_axis]
    out = np.empty((len(heights), len(x)))
    for i, h in enumerate(heights):
        row = np.array([np.interp(h, hc, columns[:, j]) for j in range(columns.shape[1])])
        out[i] = np.interp(x, xc, row)
    return out


def batch_means(
    T: npt.ArrayLike, means: npt.NDArray[np.float64], n_batches: int = N_BATCHES
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The batch means of running means ``means[k]``, each over the time ``T[k]`` since the
    averaging began (increasing): ``n_batches`` groups of consecutive write intervals, each
    group's mean ``(T_b M_b - T_a M_a) / (T_b - T_a)`` (M_a the mean at the group's start,
    T_a = 0 at the averaging's start); returns them and their lengths (s). Fewer intervals
    than batches: none."""
    T = np.asarray(T, dtype=float)
    if len(T) < n_batches:
        return np.empty((0, *means.shape[1:])), np.empty(0)
    integral = np.concatenate(
        [np.zeros((1, *means.shape[1:])), T.reshape(-1, *([1] * (means.ndim - 1))) * means]
    )
    T = np.concatenate([[0.0], T])
    ends = [int(g[-1]) + 1 for g in np.array_split(np.arange(len(T) - 1), n_batches)]
    starts = [0, *ends[:-1]]
    lengths = np.array([T[b] - T[a] for a, b in zip(starts, ends)])
    values = np.array([(integral[b] - integral[a]) / (T[b] - T[a]) for a, b in zip(starts, ends)])
    return values, lengths


def averaged_time(folder: Path, field: str) -> float:
    """The time fieldAverage1 has averaged ``field`` over by the write time ``folder``: its
    ``totalTime`` in ``<time>/uniform/functionObjects/functionObjectProperties`` (the steps
    from the one ending at timeStart, so one step more than t - timeStart)."""
    path = folder / "uniform" / "functionObjects" / "functionObjectProperties"
    try:
        return float(entry(parsed(path), path, FIELD_AVERAGE, field, "totalTime"))
    except ValueError:
        raise ReadError(path, f"{FIELD_AVERAGE}.{field}.totalTime: not a number") from None


def profile(
    run: PathLike,
    voidage_heights: Sequence[float] = (0.0164, 0.0312),
    velocity_heights: Sequence[float] = (0.0199,),
    x: npt.ArrayLike | None = None,
    solid: str | None = None,
    t_end: float | None = None,
    dumps: str | None = None,
    t_start: float | None = None,
) -> dict[str, Any]:
    """One run's profiles, their standard errors and its summary (see the module).

    ``t_start`` (later than fieldAverage1's timeStart): the window starts at the first
    written time at or after it instead, its means recovered from the running means,
    ``(T_k M_k - T_s M_s) / (T_k - T_s)`` with s that written time."""
    bed = read_bed(run)
    x = np.linspace(0.001, 0.043, 100) if x is None else np.asarray(x, dtype=float)
    if np.any(x < 0) or np.any(x > bed.width):
        raise ConfigError(f"profile points outside the bed's width 0-{bed.width:g} m")
    for h in (*voidage_heights, *velocity_heights):
        if not 0 <= h <= bed.height:
            raise ConfigError(f"profile height {h:g} m outside the bed's 0-{bed.height:g} m")
    control = bed.run / "system" / "controlDict"
    try:
        t0 = float(entry(parsed(control), control, "functions", FIELD_AVERAGE, "timeStart"))
    except ValueError:
        raise ReadError(control, f"{FIELD_AVERAGE}.timeStart: not a number") from None
    files = mean_files(bed, solid if solid is not None else x_cloud_name(bed.run))
    written = [
        d for d in times(bed.run)
        if float(d.name) > t0 + 1e-9 and (t_end is None or float(d.name) <= t_end + 1e-9)
    ]  # fmt: skip
    if not written:
        raise ReadError(
            bed.run / f"<time > {t0:g}>" / files["voidage"],
            f"no written time after the averaging's start (timeStart {t0:g} in {control})",
        )
    voidage, solid_f, momentum = [], [], []
    for d in written:  # the fields, or the summary kept where they were dropped
        columns = time_columns(bed, d, files)
        voidage.append(interpolate_columns(bed, columns["voidage"], voidage_heights, x))
        solid_f.append(interpolate_columns(bed, columns["solid"], velocity_heights, x))
        momentum.append(interpolate_columns(bed, columns["momentum"], velocity_heights, x))
    t_last = float(written[-1].name)
    T = {
        key: [averaged_time(d, name[: -len("Mean")]) for d in written]
        for key, name in files.items()
    }
    if t_start is not None and t_start > t0 + 1e-9:
        later = [k for k, d in enumerate(written) if float(d.name) >= t_start - 1e-9]
        if len(later) < 2:
            raise ConfigError(
                f"{bed.run}: --tStart {t_start:g}: fewer than two written times from it to "
                f"{t_last:g} s"
            )
        s0 = later[0]
        t0 = float(written[s0].name)
        series = {"voidage": voidage, "solid": solid_f, "momentum": momentum}
        for key, values in series.items():
            Ts, Ms = T[key][s0], values[s0]
            values[:] = [
                (T[key][k] * values[k] - Ts * Ms) / (T[key][k] - Ts)
                for k in range(s0 + 1, len(values))
            ]
            T[key] = [T[key][k] - Ts for k in range(s0 + 1, len(T[key]))]
    with np.errstate(invalid="ignore", divide="ignore"):
        velocity = momentum[-1] / solid_f[-1]
        b_void, _ = batch_means(T["voidage"], np.array(voidage))
        b_theta, _ = batch_means(T["solid"], np.array(solid_f))
        b_mom, _ = batch_means(T["momentum"], np.array(momentum))
        se_void = batch_se(b_void) if len(b_void) else np.full_like(voidage[-1], np.nan)
        se_vel = batch_se(b_mom / b_theta) if len(b_mom) else np.full_like(velocity, np.nan)

    # the pressure drop, bed height over the same window
    logged = log_statistics(bed)
    t, dp = pressure_drop(bed)
    inside = (t >= t0 - 1e-9) & (t <= t_last + 1e-9)
    if inside.sum() < 2:
        raise ReadError(
            bed.run / "postProcessing" / "pBottom", f"fewer than 2 samples in {t0:g}-{t_last:g} s"
        )
    # the window exactly the averaging's (no shorter-run fallback): its time from 0
    stats = signal_statistics(t[inside] - t0, dp[inside], 0.0)
    stats["t_start"] += t0
    stats["t_end"] += t0
    clouds = [c for c in particles(bed, dumps) if t0 - 1e-9 <= c.time <= t_last + 1e-9]
    if not clouds:
        raise ReadError(bed.run, f"no particles at a written time in {t0:g}-{t_last:g} s")
    rows = _per_time(bed, t, dp, clouds)
    if dumps is None:  # the written times whose particles were dropped, from their summary
        rows = sorted(
            rows + kept_rows(bed, t0, t_last, [c.time for c in clouds]), key=lambda r: r["t"]
        )
    heights = np.array([r["bed"] for r in rows])
    weight = buoyant_weight(
        logged["parcels"],
        clouds[-1].diameters,
        clouds[-1].densities,
        bed.rho_f,
        bed.g_mag,
        bed.area,
    )
    d_mean = float(np.mean(clouds[-1].diameters))
    method, b_dp = method_of(bed, d_mean)
    u0, _ = inlet_velocity(bed)
    t_log, _ = drag_series(logged["log"], bed)
    step = float(np.median(np.diff(t_log))) if len(t_log) > 1 else float("nan")
    simulated = float(t_log[-1] - t_log[0] + step) if len(t_log) else float("nan")
    return {
        "name": bed.run.name,
        "bed_case": bed,
        "solver": bed.solver,
        "status": status_of(bed.run),
        "method": method,
        "U0": u0,
        "dx_dp": float(np.mean(np.diff(bed.box.edges[bed.width_axis])) / d_mean),
        "b_dp": b_dp,
        "t0": t0,
        "t_end": t_last,
        "x": x,
        "voidage_heights": tuple(voidage_heights),
        "velocity_heights": tuple(velocity_heights),
        "voidage": voidage[-1],
        "se_voidage": se_void,
        "velocity": velocity,
        "se_velocity": se_vel,
        "stats": stats,
        "weight": weight,
        "particles": logged["parcels"],
        "bed": float(heights.mean()),
        "se_bed": batch_error(heights),
        "above": float(np.mean([r["above"] for r in rows])),
        "logged": {k: v for k, v in logged.items() if k != "log"},
        "simulated": simulated,
        "snapshot_times": snapshot_times(bed),
    }


def _num(v: float, digits: int = 8) -> str:
    return f"{v:.{digits}g}"


def _cell(v: Any) -> str:
    return _num(v) if isinstance(v, float) else str(v)


def _csv(header: Sequence[str], rows: Any) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([_cell(v) for v in row] for row in rows)
    return out.getvalue()


def _profile_rows(res: list[dict[str, Any]], key: str) -> str:
    """profiles.csv (``key`` ``""``) or profiles-se.csv (``key`` ``"se_"``)."""
    rows = []
    for r in res:
        head = [r["name"], r["method"], _num(r["U0"], 6), _num(r["dx_dp"], 4), _num(r["b_dp"], 4)]
        window = _num(r["t_end"] - r["t0"], 6)
        for quantity, name, heights in (
            ("voidage", "voidage", r["voidage_heights"]),
            ("particleVelocityY", "velocity", r["velocity_heights"]),
        ):
            values = r[key + name]
            for i, y in enumerate(heights):
                for xj, v in zip(r["x"], values[i]):
                    rows.append([*head, quantity, float(y), float(xj), float(v), window])
    return _csv(PROFILE_COLUMNS, rows)


def _summary_rows(res: list[dict[str, Any]]) -> str:
    rows = []
    for r in res:
        s, w, log = r["stats"], r["weight"], r["logged"]
        split = log["split"]
        rows.append([
            r["name"], r["method"], r["U0"], r["dx_dp"], r["b_dp"], r["solver"], r["status"],
            s["t_start"], s["t_end"], s["t_end"] - s["t_start"], r["particles"], w, s["mean"],
            s["mean"] / w, 2 * s["se"] / w, s["std"], 2 * s["se_std"], s["f_mean"],
            2 * s["se_f_mean"], s["f_dom"], s["f_res"], r["bed"], 2 * r["se_bed"], r["above"],
            log["eps_max"], log["clipped_max"], log["cpu"], log["wall"], r["simulated"],
            log["cpu"] / r["simulated"],
            *(split.get(p, float("nan")) for p in ("DEM", "locate+exchange")),
            split.get("aggregation", log["cost"]), split.get("interpolation", log["interp"]),
            split.get("fluid", float("nan")),
            log["eps_max_t"], *_across_and_up(r["bed_case"], log["eps_max_at"]),
        ])  # fmt: skip
    return _csv(SUMMARY_COLUMNS, rows)


def _across_and_up(bed: Bed, point: npt.NDArray[np.float64]) -> tuple[float, float]:
    """A point's distance across the width from the box's side and its height above the
    bottom (nan for nan)."""
    lo = bed.box.lo[bed.width_axis]
    return float(point[bed.width_axis] - lo), float(bed.heights(point[None, :])[0])


def _spectra_rows(res: list[dict[str, Any]]) -> str:
    rows = []
    for r in res:
        f, P = r["stats"]["f"], r["stats"]["P"]
        keep = f <= 20
        rows += [[r["name"], float(a), float(b)] for a, b in zip(f[keep], P[keep])]
    return _csv(("run", "f_Hz", "power"), rows)


def _figures(res: list[dict[str, Any]], out: Path, plotted: list[dict[str, Any]]) -> list[str]:
    """The profile and spectrum figures of the runs ``plotted``, the snapshots of ``res``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    styles = ["-", "--", ":", "-."]
    for method in sorted({r["method"] for r in plotted}):
        runs = [r for r in plotted if r["method"] == method]
        meshes = sorted({round(r["dx_dp"], 2) for r in runs}, reverse=True)
        others = sorted({(r["b_dp"], r["U0"]) for r in runs}, key=str)
        panels = [("voidage", y) for y in runs[0]["voidage_heights"]]
        panels += [("velocity", y) for y in runs[0]["velocity_heights"]]
        fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.5))
        for ax, (name, y) in zip(np.atleast_1d(axes), panels):
            for r in runs:
                heights = r["voidage_heights"] if name == "voidage" else r["velocity_heights"]
                i = heights.index(y)
                v, se = r[name][i], r["se_" + name][i]
                ls = styles[meshes.index(round(r["dx_dp"], 2)) % len(styles)]
                colour = f"C{others.index((r['b_dp'], r['U0'])) % 10}"
                label = f"{r['name']} (Δx {r['dx_dp']:.2g} d_p)"
                ax.plot(1e3 * r["x"], v, ls=ls, color=colour, lw=1, label=label)
                ax.fill_between(1e3 * r["x"], v - 2 * se, v + 2 * se, color=colour, alpha=0.15)
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("voidage" if name == "voidage" else "particle velocity v [m/s]")
            ax.set_title(f"{method}: y = {1e3 * y:g} mm", fontsize=9)
        np.atleast_1d(axes)[0].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(out / f"profiles-{method}.png", dpi=120)
        plt.close(fig)
        written.append(f"profiles-{method}.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in plotted:
        ax.semilogy(r["stats"]["f"], r["stats"]["P"] + 1e-30, lw=0.8, label=r["name"])
    ax.set_xlim(0, 20)
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("periodogram of dp")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "spectra.png", dpi=120)
    plt.close(fig)
    written.append("spectra.png")
    if _snapshot_figure(res, out, plt):
        written.append("snapshots.png")
    return written


def snapshot_time(res: list[dict[str, Any]]) -> float | None:
    """One instant for the runs' snapshots: the latest written time at which every run has
    its fields (None if they have none in common: each run's latest is shown)."""
    common = set.intersection(*({round(t, 9) for t in r["snapshot_times"]} for r in res))
    return max(common) if common else None


def _snapshot_figure(res: list[dict[str, Any]], out: Path, plt: Any) -> bool:
    """snapshots.png: the solid fraction 1 - alpha.<phase>, averaged over the depth, of every
    run at one instant (:func:`snapshot_time`); a row per method, the coarsest mesh first."""
    t_common = snapshot_time(res)
    methods = sorted({r["method"] for r in res})
    rows = {m: sorted((r for r in res if r["method"] == m),
                      key=lambda r: (r["U0"], str(r["b_dp"]), -r["dx_dp"])) for m in methods}  # fmt: skip
    n_cols = max(len(v) for v in rows.values())
    fig, axes = plt.subplots(
        len(methods), n_cols, figsize=(1.8 * n_cols + 1.6, 3.6 * len(methods)), squeeze=False,
        layout="constrained",
    )  # fmt: skip
    shown = False
    for i, m in enumerate(methods):
        for j in range(n_cols):
            ax = axes[i][j]
            if j >= len(rows[m]) or not rows[m][j]["snapshot_times"]:
                ax.axis("off")
                continue
            r = rows[m][j]
            bed = r["bed_case"]
            t = t_common if t_common is not None else r["snapshot_times"][-1]
            name = next(d.name for d in times(bed.run) if abs(float(d.name) - t) < 1e-9)
            image = ax.imshow(
                solid_snapshot(bed, name), origin="lower", vmin=0, vmax=0.65, cmap="viridis",
                extent=(0, 1e3 * bed.width, 0, 1e3 * bed.height),
            )  # fmt: skip
            ax.set_title(f"{r['name']}\nt = {t:g} s", fontsize=7)
            ax.set_xticks([])
            if j == 0:
                ax.set_ylabel("y [mm]")
            shown = True
    if shown:
        fig.colorbar(image, ax=axes, shrink=0.6, label="solid fraction 1 - alpha (depth mean)")
        fig.savefig(out / "snapshots.png", dpi=120)
    plt.close(fig)
    return shown


def profiles(
    runs: Sequence[PathLike],
    out: PathLike | None = None,
    figures: bool = True,
    merge: bool = False,
    **options: Any,
) -> list[dict[str, Any]]:
    """Read every run (:func:`profile`, ``options`` passed on), then write profiles.csv,
    profiles-se.csv, summary.csv, spectra.csv and the figures into ``out`` (default: the
    first run's parent folder); nothing is written if a run cannot be read. ``merge``: the
    tables' rows of the runs already in ``out`` and not read now are kept (a study whose runs
    end at different times or on different machines), the profile and spectrum figures drawn
    from all of them, the snapshots of the runs read now."""
    folders = [Path(r) for r in runs]
    if not folders:
        raise ConfigError("no run folders given")
    res = [profile(r, **options) for r in folders]
    dest = Path(out) if out is not None else folders[0].parent
    texts = {
        "profiles.csv": _profile_rows(res, ""),
        "profiles-se.csv": _profile_rows(res, "se_"),
        "summary.csv": _summary_rows(res),
        "spectra.csv": _spectra_rows(res),
    }
    if merge:
        names = {r["name"] for r in res}
        texts = {name: merged(dest / name, text, names) for name, text in texts.items()}
    dest.mkdir(parents=True, exist_ok=True)
    for name in TABLES:
        _atomic_write(dest / name, [texts[name].encode()])
    if figures:
        _figures(res, dest, table_runs(dest) if merge else res)
    return res
