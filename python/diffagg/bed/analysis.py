"""One run's statistics: the pressure signal's, the bed's at its written times, the solver
log's (see :mod:`diffagg.bed` for what each is)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._exceptions import PathLike, ReadError
from .._runner import read_field
from .case import (
    NUM,
    Bed,
    Particles,
    entry,
    inlet_velocity,
    parsed,
    particles,
    pressure_drop,
    read_bed,
    read_text,
    times,
)
from .signal import batch_error, signal_statistics

__all__ = ["analyse", "bottom_by_phase", "buoyant_weight", "log_statistics", "run_time"]


def buoyant_weight(
    n: int,
    diameters: npt.ArrayLike,
    densities: npt.ArrayLike,
    rho_f: float,
    g: float,
    area: float,
) -> float:
    """The bed's buoyant weight per unit area, Pa: what a fluidised bed's dp must reach. ``n``
    particles (the solver's count), each of the mean ``pi d^3/6 (rho_p - rho_f)`` of the
    particles given (their diameters and densities), times ``g``, over ``area``."""
    d = np.asarray(diameters, dtype=float)
    rho = np.broadcast_to(np.asarray(densities, dtype=float), d.shape)
    return float(n * np.mean(np.pi / 6 * d**3 * (rho - rho_f)) * g / area)


def drag_series(log: str, bed: Bed) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The step times and the upward force of the fluid on the particles (N) in a solver log
    (minus the logged ``aggregation Su`` particle sum, the momentum the particles give the
    fluid per second; a continued run's log goes on after its restart time: the later steps
    replace those)."""
    rows = re.findall(
        rf"^Time = ({NUM})$|^aggregation Su: particleSum \(({NUM}) ({NUM}) ({NUM})\)",
        log,
        re.MULTILINE,
    )
    t, f, now = [], [], float("nan")
    for time, *su in rows:
        if time:
            now = float(time)
        else:
            while t and t[-1] >= now:  # a continuation from an earlier written time
                t.pop()
                f.pop()
            t.append(now)
            f.append(-bed.sign * float(su[bed.up]))
    return np.array(t), np.array(f)


def run_time(log: str) -> tuple[float, float]:
    """The solver's CPU and wall time (rank 0's ExecutionTime, ClockTime), summed over the
    runs a continued log holds (each restarts its clocks)."""
    clock = np.array(
        re.findall(rf"ExecutionTime = ({NUM}) s\s+ClockTime = ({NUM}) s", log), dtype=float
    ).reshape(-1, 2)
    if not len(clock):
        return float("nan"), float("nan")
    last = np.append(clock[1:, 0] < clock[:-1, 0], True)  # the last line of each run
    cpu, wall = clock[last].sum(axis=0)
    return float(cpu), float(wall)


#: the parts of diffusionLammpsFoam's ``cost:`` line, each step
COST_PARTS = ("DEM", "locate+exchange", "aggregation", "interpolation", "fluid")


def _largest_theta(log: str, largest: float) -> tuple[float, npt.NDArray[np.float64]]:
    """The first logged time at which the smoothed solid fraction reached ``largest`` and its
    cell's centre (diffusionLammpsFoam's ``maxAt (x y z)``; nan where the log has no maxAt;
    the line of a run's start at its start time)."""
    now = float("nan")
    for m in re.finditer(
        rf"^(?:Time = |Create mesh for time = )({NUM})$"
        rf"|^aggregation theta: .* max ({NUM}) clipped \d+ iterations \d+"
        rf"(?: maxAt \(({NUM}) ({NUM}) ({NUM})\))?$",
        log,
        re.MULTILINE,
    ):
        if m[1] is not None:
            now = float(m[1])
        elif float(m[2]) >= largest:
            where = [float(m[k]) if m[k] is not None else np.nan for k in (3, 4, 5)]
            return now, np.array(where)
    return float("nan"), np.full(3, np.nan)


def log_statistics(bed: Bed) -> dict[str, Any]:
    """From the solver log: the particles' count, the largest smoothed solid fraction, the
    cells clipped, the Courant number, the aggregation's and the interpolation's share of the
    step (diffusionLammpsFoam's ``cost:`` lines also the DEM's, locate+exchange's and the
    fluid's: ``split``), the power imbalance, the CPU and wall time. A log written every
    ``logEvery`` steps holds the values of those steps (the largest solid fraction and Courant
    number among them) and, on each ``cost:`` line, the sum over the steps since the last."""
    path = bed.log
    log = read_text(path)
    parcels = re.findall(r"aggregation theta: (?:parcels|atoms) (\d+)", log)
    theta = np.array(
        re.findall(rf"aggregation theta: .* max ({NUM}) clipped (\d+)", log), dtype=float
    )
    if bed.solver == "diffusionDPMFoam":
        cost = np.array(
            re.findall(rf"aggregation time: ({NUM}) s of step ({NUM}) s", log), dtype=float
        )
        interp = np.array(re.findall(rf"interpolation time: ({NUM}) s of step", log), dtype=float)
        steps = np.ones(len(cost))
        split: dict[str, float] = {}
    else:
        parts = r"\s+".join(rf"{re.escape(p)} ({NUM})" for p in COST_PARTS)
        found = re.findall(
            rf"^cost: {parts} step ({NUM}) s(?: over (\d+) steps)?", log, re.MULTILINE
        )
        # each line sums the steps since the last logged one (logEvery; 1 if unsaid)
        lines = np.array([row[:-1] for row in found], dtype=float)
        lines = lines.reshape(-1, len(COST_PARTS) + 1)
        steps = np.array([int(row[-1] or 1) for row in found], dtype=float)
        cost, interp = lines[:, [2, 5]], lines[:, 3]
        total = lines[:, -1].sum() if len(lines) else float("nan")
        split = {p: float(lines[:, i].sum() / total) for i, p in enumerate(COST_PARTS)}
    if not parcels or not len(theta) or not len(cost):
        raise ReadError(path, f"no 'aggregation theta' and cost lines: not a {bed.solver} log")
    when, where = _largest_theta(log, float(theta[:, 0].max()) if len(theta) else np.nan)
    power = np.array(re.findall(rf"power balance: .* relDifference ({NUM})", log), dtype=float)
    co = np.array(re.findall(rf"Courant Number mean: {NUM} max: ({NUM})", log), dtype=float)
    cpu, wall = run_time(log)
    return {
        "log": log,
        "parcels": int(parcels[-1]),
        "eps_max": float(theta[:, 0].max()),
        "eps_max_t": when,
        "eps_max_at": where,
        "clipped_max": int(theta[:, 1].max()),
        "cost": float(cost[:, 0].sum() / cost[:, 1].sum()),
        "interp": float(interp.sum() / cost[:, 1].sum()),
        "split": split,
        "power": float(np.median(power)) if len(power) else float("nan"),
        "s_per_step": float(cost[:, 1].sum() / steps.sum()),
        "cpu": cpu,
        "wall": wall,
        "co_max": float(co.max()) if len(co) else float("nan"),
    }


def _wall_contact(bed: Bed) -> dict[str, float] | None:
    """The particles' contact with a wall in OpenFOAM's ``wallSpringSliderDashpot``, from the
    run's ``constant/kinematicCloudProperties``: the normal force on a particle of radius r
    pressed delta into a wall, ``k sqrt(r) delta^b - alpha sqrt(m k sqrt(r)) delta^(1/4) u_n``
    (k = (4/3) E*, u_n the particle's velocity towards the wall relative to the wall's), the
    particles' density ``rho`` and the field whose boundary values the model takes as the
    walls' velocity (``pairCollisionCoeffs U``); None for another collision or wall model, or
    a run whose contacts LAMMPS computes."""
    if bed.solver != "diffusionDPMFoam":
        return None
    path = bed.run / "constant" / "kinematicCloudProperties"
    props = parsed(path)
    try:
        sub = props["subModels"]
        if str(sub["collisionModel"]) != "pairCollision":
            return None
        pair = sub["pairCollisionCoeffs"]
        if str(pair["wallModel"]) != "wallSpringSliderDashpot":
            return None
        wall = pair["wallSpringSliderDashpotCoeffs"]
        particle = props["constantProperties"]
        if str(wall["useEquivalentSize"]) not in ("no", "false", "off", "False"):
            return None  # parcels of several particles: the contact radius is not d/2
        e_star = 1 / (
            (1 - float(particle["poissonsRatio"]) ** 2) / float(particle["youngsModulus"])
            + (1 - float(wall["poissonsRatio"]) ** 2) / float(wall["youngsModulus"])
        )
        return {
            "k": 4 / 3 * e_star,
            "b": float(wall["b"]),
            "alpha": float(wall["alpha"]),
            "rho": float(particle["rho0"]),
            "U": str(pair["U"]),
        }
    except KeyError as err:
        raise ReadError(path, f"no entry {err} of the particles' wall contact") from None


def _per_time(
    bed: Bed,
    t: npt.NDArray[np.float64],
    dp: npt.NDArray[np.float64],
    clouds: list[Particles] | None = None,
) -> list[dict[str, float]]:
    """Each time with particles (``clouds``, default: the solver's cloud at its written
    times): bed height 2<h_p>, share of the particles in the top fifth of the box and above
    the bed height, the mean upward velocity, the upward sum of their collision forces (the
    OpenFOAM cloud's ``f``), the bottom's spring and dashpot forces on them [N], the number
    of particles on the bottom and of them in its corners (touching a side wall across the
    width too), the mean voidage of those particles' host cells, unsmoothed (PCM: 1 - the
    particle volume the cell holds / the cell volume) and the fluid's (the written
    alpha.<phase>), and the median dp since the previous time."""
    contact = _wall_contact(bed)
    if contact is not None:
        u_bottom, interstitial = inlet_velocity(bed, contact["U"])
    H = bed.height
    alpha_name = f"alpha.{bed.phase}"
    written = {float(d.name): d.name for d in times(bed.run) if (d / alpha_name).is_file()}
    n_cells = int(np.prod(bed.box.cells))
    rows: list[dict[str, float]] = []
    previous = -np.inf
    for cloud in particles(bed) if clouds is None else clouds:
        alpha = None
        positions, hosts = cloud.positions, cloud.cells
        z = bed.heights(positions)
        vz_all = bed.sign * cloud.velocities[:, bed.up] if cloud.velocities is not None else None
        vz = vz_all if vz_all is not None else np.full(1, np.nan)
        bottom = dashpot = float("nan")
        radius = 0.5 * cloud.diameters
        on = z < radius  # pressed onto the bottom
        n_bottom = int(on.sum())
        n_corner = int((on & (bed.side_distance(positions) < radius)).sum())
        alpha_pcm = alpha_fluid = float("nan")
        if on.any():
            solid = np.bincount(hosts, np.pi / 6 * (2 * radius) ** 3, n_cells)
            alpha_pcm = float(1 - solid[hosts[on]].mean() / bed.cell_volume)
            # the fluid's at the written times (a dump between them has none)
            if cloud.time in written:
                alpha = read_field(bed.run, written[cloud.time], alpha_name)
                alpha_fluid = float(alpha[hosts[on]].mean())
        if contact is not None and len(z):
            overlap, r = radius[on] - z[on], radius[on]
            stiffness = contact["k"] * np.sqrt(r)
            bottom = float((stiffness * overlap ** contact["b"]).sum())
            uw = np.full(len(r), u_bottom)
            if interstitial and on.any():
                uw = uw / alpha[hosts[on]] if alpha is not None else np.nan * uw
            mass = contact["rho"] * np.pi * (2 * r) ** 3 / 6
            eta = contact["alpha"] * np.sqrt(mass * stiffness) * overlap**0.25
            if vz_all is not None:
                dashpot = float((eta * (uw - vz_all[on])).sum())
        force = cloud.contact_forces  # the collision force on each parcel (pair forces cancel)
        contacts = float((bed.sign * force[:, bed.up]).sum()) if force is not None else float("nan")
        time = cloud.time
        since = (t > previous) & (t <= time + 1e-9)
        height = 2 * float(z.mean()) if len(z) else float("nan")
        rows.append(
            {
                "t": time,
                "bed": height,
                "top": float(np.mean(z > 0.8 * H)) if len(z) else float("nan"),
                "above": float(np.mean(z > height)) if len(z) else float("nan"),
                "dp": float(np.median(dp[since])) if since.any() else float("nan"),
                "vz": float(vz.mean()),
                "bottom": bottom,
                "dashpot": dashpot,
                "contacts": contacts,
                "n_bottom": n_bottom,
                "n_corner": n_corner,
                "alpha_pcm": alpha_pcm,
                "alpha_fluid": alpha_fluid,
            }
        )
        previous = time
    return rows


def bottom_by_phase(rows: list[dict[str, float]], weight: float, area: float) -> dict[str, float]:
    """The bottom's force (spring + dashpot) as a share of the buoyant weight, averaged over
    the written times ``rows`` where the median dp since the previous time is below W'
    (``low``: the bed falls back onto the inlet) and where it is not (``high``: the drag
    lifts it), and the share ``n_low`` of the times below; ``weight`` is W' [Pa], ``area``
    the bed's cross-section [m2]."""
    dp = np.array([r["dp"] for r in rows], dtype=float)
    force = np.array([r["bottom"] + r["dashpot"] for r in rows], dtype=float) / (weight * area)
    ok = np.isfinite(dp) & np.isfinite(force)
    low = ok & (dp < weight)
    high = ok & ~low
    return {
        "low": float(force[low].mean()) if low.any() else float("nan"),
        "high": float(force[high].mean()) if high.any() else float("nan"),
        "n_low": float(low.sum() / ok.sum()) if ok.any() else float("nan"),
    }


def _mean_on_bottom(rows: list[dict[str, float]], key: str) -> float:
    """The mean of a per-time mean over the particles on the bottom, over all of them."""
    n = sum(r["n_bottom"] for r in rows)
    return sum(r[key] * r["n_bottom"] for r in rows if r["n_bottom"]) / n if n else float("nan")


def status_of(run: Path) -> str:
    """``stable``, or ``diverged at t = .. s (Co ..)`` from the case's ``DIVERGED`` file."""
    diverged = run / "DIVERGED"
    if not diverged.is_file():
        return "stable"
    words = read_text(diverged).split()
    try:
        return f"diverged at t = {float(words[1]):g} s (Co {float(words[3]):.2g})"
    except (IndexError, ValueError) as err:
        raise ReadError(diverged, "expected 't <time> Co <Courant number>'") from err


#: the nominal mesh steps (d_p) the report pairs runs by: a run's Δx/d_p within 5 % of one
NOMINAL_DX = (3.0, 1.5, 1.0)


def _dx_and_label(bed: Bed, d_mean: float) -> tuple[float, str, float]:
    """The run's Δx/d_p and label: from a name with a part ``dx<Δx/d_p>`` (Case 4's
    ``dx1-diffusion``, Case 5's ``U0.6-dx1-diffusion``: the label the name without it),
    else from the mesh's Δx (the cells' width across the bed; 3, 1.5 or 1 d_p within 5 %)
    and the run's name; and Δx/d_p from the mesh."""
    width = bed.box.edges[bed.width_axis]
    dx_mesh = float(np.mean(np.diff(width)) / d_mean)
    name = bed.run.name
    parts = name.split("-")
    for i, part in enumerate(parts):
        m = re.fullmatch(r"dx([0-9]+(?:\.[0-9]+)?)", part)
        if m is not None and len(parts) > 1:
            return float(m[1]), "-".join(parts[:i] + parts[i + 1 :]), dx_mesh
    nominal = next((n for n in NOMINAL_DX if abs(dx_mesh / n - 1) < 0.05), dx_mesh)
    return nominal, name, dx_mesh


def analyse(
    run: PathLike, t_start: float = 0.5, t_end: float | None = None, dumps: str | None = None
) -> dict[str, Any]:
    """Statistics of one run over ``t_start <= t <= t_end`` (see :mod:`diffagg.bed`);
    ``dumps``: the particles from LAMMPS dump files (a glob in the run folder) instead of
    the solver's cloud."""
    bed = read_bed(run)
    logged = log_statistics(bed)
    t, dp = pressure_drop(bed)
    stats = signal_statistics(t, dp, t_start, t_end)
    t_drag, drag = drag_series(logged.pop("log"), bed)
    inside = (t_drag >= stats["t_start"]) & (t_drag <= stats["t_end"] + 1e-12)
    status = status_of(bed.run)
    clouds = list(particles(bed, dumps))
    if not clouds:
        raise ReadError(bed.run, "no particles at any written time (no cloud in a time folder)")
    rows = _per_time(bed, t, dp, clouds)
    window = [r for r in rows if stats["t_start"] <= r["t"] <= stats["t_end"] + 1e-9]
    heights = np.array([r["bed"] for r in window])
    last_cloud = clouds[-1]
    weight = buoyant_weight(
        logged["parcels"],
        last_cloud.diameters,
        last_cloud.densities,
        bed.rho_f,
        bed.g_mag,
        bed.area,
    )
    rho_p = float(np.mean(last_cloud.densities))
    # the bed's mean acceleration over the window, per g' = (1 - rho_f/rho_p) g
    accel = (
        (window[-1]["vz"] - window[0]["vz"])
        / (window[-1]["t"] - window[0]["t"])
        / ((1 - bed.rho_f / rho_p) * bed.g_mag)
        if len(window) > 1
        else float("nan")
    )
    alpha_name = f"alpha.{bed.phase}"
    last = [d for d in times(bed.run) if (d / alpha_name).is_file()]
    d_mean = float(np.mean(last_cloud.diameters))
    dx, method, dx_mesh = _dx_and_label(bed, d_mean)
    kind, b_dp = method_of(bed, d_mean)
    area = bed.area
    return {
        **stats,
        **logged,
        "name": bed.run.name,
        "bed_case": bed,
        "solver": bed.solver,
        "status": status,
        "stable": status == "stable",
        "dx": dx,
        "dx_mesh": dx_mesh,
        "method": method,
        "kind": kind,
        "b_dp": b_dp,
        "d_mean": d_mean,
        "n_particles": len(last_cloud.diameters),
        "n": bed.box.cells,
        "W": bed.width,
        "T": bed.depth,
        "H": bed.height,
        "t": t,
        "dp": dp,
        "times": rows,
        "weight": weight,
        "drag": float(drag[inside].mean() / area) if inside.any() else float("nan"),
        "accel": float(accel),
        **{
            key: float(np.mean([r[key] for r in window]) / area) if window else float("nan")
            for key in ("bottom", "dashpot", "contacts")
        },
        "se_contacts": batch_error(np.array([r["contacts"] for r in window]) / area),
        "n_bottom": float(np.mean([r["n_bottom"] for r in window])) if window else float("nan"),
        # the voidage of the bottom particles' host cells, over all of them in the window
        **{key: _mean_on_bottom(window, key) for key in ("alpha_pcm", "alpha_fluid")},
        "corner": float(
            sum(r["n_corner"] for r in window) / max(sum(r["n_bottom"] for r in window), 1)
        ),
        "phase": bottom_by_phase(window, weight, area),
        "bed": float(heights.mean()) if len(heights) else float("nan"),
        "se_bed": batch_error(heights),
        "top": float(np.mean([r["top"] for r in window])) if window else float("nan"),
        "above": float(np.mean([r["above"] for r in window])) if window else float("nan"),
        "snapshot": (float(last[-1].name), solid_snapshot(bed, last[-1].name)) if last else None,
    }


def snapshot_times(bed: Bed) -> list[float]:
    """The written times after the start of a run with the fluid's volume fraction
    ``alpha.<phase>``."""
    return [
        float(d.name)
        for d in times(bed.run)
        if float(d.name) > 0 and (d / f"alpha.{bed.phase}").is_file()
    ]


def solid_snapshot(bed: Bed, time: str) -> npt.NDArray[np.float64]:
    """The solid fraction the fluid sees, ``1 - alpha.<phase>``, at the written time ``time``,
    averaged over the depth: ``[height, width]``, from the bottom up."""
    return 1 - bed.depth_average(read_field(bed.run, time, f"alpha.{bed.phase}"))


def method_of(bed: Bed, d_mean: float) -> tuple[str, float]:
    """``pcm`` (``smoothing none``) or ``diffusion``, and b/d_p (nan for PCM) from
    ``constant/diffusionAggregateDict``: ``bandwidthMode relative``, b in d_p; ``absolute``,
    in metres, over ``d_mean``, the particles' mean diameter."""
    path = bed.run / "constant" / "diffusionAggregateDict"
    d = parsed(path)
    if str(entry(d, path, "smoothing")) == "none":
        return "pcm", float("nan")
    b = entry(d, path, "bandwidth")
    mode = str(entry(d, path, "bandwidthMode"))
    if mode not in ("relative", "absolute"):
        raise ReadError(path, f"bandwidthMode {mode}: expected relative or absolute")
    try:
        value = float(b)
    except (TypeError, ValueError):
        raise ReadError(path, f"bandwidth {b}: not a number") from None
    return "diffusion", value if mode == "relative" else value / d_mean
