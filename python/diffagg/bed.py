"""Fluidised-bed statistics of coupled CFD-DEM runs (``diffusionDPMFoam``, Case 4).

For each run folder (made by ``cases/case4-fluidization/makeRun.py``):

- the bed pressure drop ``dp(t) = rho_f (p_bottom - p_top) - rho_f g z_top`` in Pa: ``p`` is
  DPMFoam's kinematic pressure, ``p_bottom`` the bottom patch's area average
  (``postProcessing/pBottom``), ``p_top`` the probe above the bed (``postProcessing/probes``,
  second probe), the last term the air's own hydrostatic head;
- its mean against the bed's buoyant weight per unit area
  ``W' = N pi d^3/6 (rho_p - rho_f) g / (W T)``, the standard error of that mean from batch
  means (the signal is correlated in time), its standard deviation, the power-weighted mean
  frequency (0.5-10 Hz; the primary frequency statistic) each with a batch standard error
  too, and the dominant frequency (peak of the Hann-windowed periodogram, zero-padded 8x,
  0.5-20 Hz; informative: it jumps between the peaks of a broad spectrum), all over
  ``t_start <= t <= t_end``;
- the mean bed height ``2 <z_p>`` over the written times (exact for a uniform bed; batch
  standard error), and the share of the particles in the top fifth of the box (a bed thrown
  against the outlet); per written time in ``times.md`` with ``--perTime``;
- the drag's share of the weight: the mean upward force of the fluid on the particles
  (``-z`` of the logged ``aggregation Su`` particle sum, the momentum the parcels give the
  fluid per second) per unit area over ``W'``. The fluid's momentum balance makes the mean dp
  equal to it (``dp/drag`` ≈ 1); the particles' leaves ``1 - drag/W' + accel`` to their
  contacts with the walls, ``accel`` the bed's mean upward acceleration over the window (the mean
  parcel velocity's change between the window's first and last written times) as a share
  of the buoyant weight's;
- the same from the cloud's side, over the window's written times: the vertical sum of the
  collision force ``f`` the solver writes for each parcel (pair forces cancel, so it is the
  walls' contact force), and of it the bottom's (z = 0), from the run's wall model
  (``wallSpringSliderDashpot``): the spring ``(4/3) E* sqrt(d/2) delta^b`` of the particles
  pressed ``delta = d/2 - z`` onto it, and the dashpot, whose wall velocity the model takes
  from the boundary value of the field ``pairCollisionCoeffs U`` names: zero with the case's
  ``U.walls``; with U.air, at an inlet, the inflow (``interstitialInletVelocity``: its
  inletVelocity over alpha.air of the host cell), so the dashpot pushes the particles
  resting on the inlet upwards (nan with another wall model); and the voidage of the host
  cells of the particles on the bottom, unsmoothed (PCM, from the cloud) and the fluid's
  (alpha.air, which the drag reads by default), the measure of how much the smoothing
  loosens the packed particles the inlet carries;
- from the solver log: the largest smoothed solid fraction, the cells clipped at DPMFoam's
  ``alphac`` floor, the largest Courant number, the aggregation's and the carrier
  interpolation's shares of the step, the median relative power imbalance of the drag;
- a run continued from a written time (the case's ``Allrun --continue``: the function
  objects write into ``postProcessing/<name>/<restart time>/``, the log goes on) is read
  as one run, its CPU and wall time summed over the log's runs;
- ``DIVERGED`` (written by the case's Allrun when the Courant number passes its limit): the
  run is reported as diverged, without statistics.

:func:`signal_statistics` is the signal analysis alone (tested on synthetic signals);
:func:`analyse` reads one run, :func:`report` writes ``results.md`` and three figures.
Command line: ``python3 -m diffagg bed RUN... [--tStart 0.5] [--tEnd T] [--perTime]
[--out DIR]``.

A change or a deviation is judged against its criterion with its 2-standard-error band:
PASS only if the whole band is inside, FAIL only if it is all outside; otherwise it is
reported as not resolved, with the window that would resolve it (the band shrinks as
1/sqrt(window)).
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._case import _parsed
from ._exceptions import ConfigError, PathLike, ReadError
from ._foamio import _atomic_write, read_field_list
from ._runner import read_field
from .formats.openfoam_cloud import read_positions_cells

__all__ = [
    "analyse",
    "buoyant_weight",
    "main",
    "pressure_drop",
    "report",
    "signal_statistics",
    "verdict",
]

#: air and glass beads of the Goldschmidt tutorial, gravity, particle diameter
RHO_F, RHO_P, G, DP = 1.2, 2526.0, 9.81, 2.5e-3
LOG = "log.diffusionDPMFoam"
NUM = r"[-+0-9.eE]+"
#: batches of the standard errors
N_BATCHES = 6


def _batch_error(x: npt.NDArray[np.float64], stat: Any = np.mean) -> float:
    """Standard error of ``stat(x)`` from ``N_BATCHES`` equal batches of ``x``."""
    if len(x) < 2 * N_BATCHES:
        return float("nan")
    values = [stat(b) for b in np.array_split(x, N_BATCHES)]
    return float(np.std(values, ddof=1) / np.sqrt(N_BATCHES))


def _periodogram(
    y: npt.NDArray[np.float64], dt: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Frequencies and Hann-windowed periodogram of ``y - mean``, zero-padded 8x."""
    x = y - y.mean()
    n_fft = 8 * len(x)  # the peak on a grid finer than 1/window
    return np.fft.rfftfreq(n_fft, dt), np.abs(np.fft.rfft(x * np.hanning(len(x)), n_fft)) ** 2


def _f_mean(f: npt.NDArray[np.float64], P: npt.NDArray[np.float64]) -> float:
    """Power-weighted mean frequency over 0.5-10 Hz."""
    low = (f >= 0.5) & (f <= 10)
    return float((f[low] * P[low]).sum() / P[low].sum()) if P[low].sum() > 0 else float("nan")


def signal_statistics(
    t: npt.ArrayLike, dp: npt.ArrayLike, t_start: float = 0.5, t_end: float | None = None
) -> dict[str, Any]:
    """Statistics of a pressure-drop signal over ``t_start <= t <= t_end`` (default: to its end).

    If the signal ends before ``1.5 t_start`` (a short or diverged run) the window starts at
    ``0.3 t_end`` instead. Returns ``mean``, ``se`` (standard error of the mean), ``std``,
    ``se_std``, ``f_mean``, ``se_f_mean`` (batch standard errors), ``f_dom``, ``f_res``
    (1/window, the spectral resolution), the window ``t_start``/``t_end`` and the
    periodogram ``f``, ``P``.
    """
    t = np.asarray(t, dtype=float)
    dp = np.asarray(dp, dtype=float)
    if t.ndim != 1 or t.shape != dp.shape or len(t) < 2:
        raise ConfigError(f"a signal needs matching 1-D t and dp of >= 2 samples, not {t.shape}")
    te = float(t[-1]) if t_end is None else min(float(t_end), float(t[-1]))
    ts = t_start if te > 1.5 * t_start else 0.3 * te
    inside = (t >= ts) & (t <= te + 1e-9)
    if inside.sum() < 2:
        raise ConfigError(f"the window {ts:g}-{te:g} s holds fewer than 2 samples")
    y, tw = dp[inside], t[inside]
    dt = float(np.median(np.diff(t)))
    f, P = _periodogram(y, dt)
    band = (f >= 0.5) & (f <= 20)
    span = float(tw[-1] - tw[0])
    return {
        "t_start": ts,
        "t_end": float(tw[-1]),
        "mean": float(y.mean()),
        "se": _batch_error(y),
        "std": float(y.std()),
        "se_std": _batch_error(y, np.std),
        "f": f,
        "P": P,
        "f_dom": float(f[band][np.argmax(P[band])]) if band.any() else float("nan"),
        "f_mean": _f_mean(f, P),
        "se_f_mean": _batch_error(y, lambda b: _f_mean(*_periodogram(b, dt))),
        "f_res": 1 / span if span > 0 else float("nan"),
    }


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except OSError as err:
        raise ReadError(path, f"cannot read it ({err.strerror or err})") from err


def _table(path: Path) -> npt.NDArray[np.float64]:
    """The rows of numbers of a postProcessing file; the last line is left out if it is
    being written (a running or stopped run): no newline yet."""
    text = _read(path)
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


def _mesh(run: Path) -> tuple[tuple[float, float, float], tuple[int, int, int]]:
    """(T, W, H) of the box and its cells (nx, ny, nz) from makeRun.py's blockMeshDict."""
    path = run / "system" / "blockMeshDict"
    s = _read(path)
    try:
        verts = [float(v) for v in re.findall(NUM, s.split("vertices")[1].split(";")[0])]
        m = re.search(r"hex\s*\([^)]*\)\s*\((\d+) (\d+) (\d+)\)", s)
        n = tuple(int(v) for v in m.groups())  # type: ignore[union-attr]
        hi = verts[18:21]  # vertex 6: (T/2, W/2, H)
        return (2 * hi[0], 2 * hi[1], hi[2]), n  # type: ignore[return-value]
    except (IndexError, AttributeError, ValueError) as err:
        raise ReadError(path, "not a one-block box of makeRun.py (vertices, hex)") from err


def buoyant_weight(n_particles: int, width: float, thick: float, d: float = DP) -> float:
    """The bed's buoyant weight per unit area, Pa: what a fluidised bed's dp must reach."""
    return n_particles * np.pi / 6 * d**3 * (RHO_P - RHO_F) * G / (width * thick)


def _series(folder: Path, name: str) -> npt.NDArray[np.float64]:
    """A function object's rows over every start-time folder of ``folder`` (a run continued
    from a written time writes ``<folder>/<that time>/``): each folder's rows up to the next
    folder's start, so a continuation replaces what the run wrote after its restart time."""
    starts = sorted(
        (d for d in folder.glob("*") if d.is_dir() and re.fullmatch(NUM, d.name)),
        key=lambda d: float(d.name),
    )
    if not starts:
        raise ReadError(folder / "0" / name, "cannot read it (no start-time folder)")
    parts = [_table(d / name) for d in starts]
    for i in range(len(parts) - 1):
        parts[i] = parts[i][parts[i][:, 0] <= float(starts[i + 1].name) + 1e-12]
    if len({p.shape[1] for p in parts}) != 1:
        raise ReadError(starts[-1] / name, "other columns than the earlier start times'")
    return np.concatenate(parts)


def pressure_drop(run: PathLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The time samples and the bed pressure drop (Pa) of one run (a continued run's
    start-time folders joined)."""
    run = Path(run)
    pb = _series(run / "postProcessing" / "pBottom", "surfaceFieldValue.dat")
    probes = run / "postProcessing" / "probes"
    pr = _series(probes, "p")
    if pr.shape[1] < 3:
        raise ReadError(probes / "0" / "p", "needs two probes (below and above the bed)")
    control = run / "system" / "controlDict"
    top = re.search(rf"\(0 0 ({NUM})\)\s*\)", _read(control))
    if top is None:
        raise ReadError(control, "no probe location (0 0 z_top) closing probeLocations")
    m = min(len(pb), len(pr))
    return pb[:m, 0], RHO_F * (pb[:m, 1] - pr[:m, 2]) - RHO_F * G * float(top[1])


def _drag(log: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The step times and the upward force of the fluid on the particles (N) in a solver log
    (a continued run's log goes on after its restart time: the later steps replace those)."""
    rows = re.findall(
        rf"^Time = ({NUM})$|^aggregation Su: particleSum \({NUM} {NUM} ({NUM})\)", log, re.MULTILINE
    )
    t, f, now = [], [], float("nan")
    for time, fz in rows:
        if time:
            now = float(time)
        else:
            while t and t[-1] >= now:  # a continuation from an earlier written time
                t.pop()
                f.pop()
            t.append(now)
            f.append(-float(fz))
    return np.array(t), np.array(f)


def _run_time(log: str) -> tuple[float, float]:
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


def _wall_contact(run: Path) -> dict[str, float] | None:
    """The particles' contact with a wall in OpenFOAM's ``wallSpringSliderDashpot``, from the
    run's ``constant/kinematicCloudProperties``: the normal force on a particle of radius r
    pressed delta into a wall, ``k sqrt(r) delta^b - alpha sqrt(m k sqrt(r)) delta^(1/4) u_n``
    (k = (4/3) E*, u_n the particle's velocity towards the wall relative to the wall's), the
    particles' density ``rho`` and the field whose boundary values the model takes as the
    walls' velocity (``pairCollisionCoeffs U``); None for another collision or wall model."""
    path = run / "constant" / "kinematicCloudProperties"
    props = _parsed(path)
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


def _bottom_velocity(run: Path, field: str) -> tuple[float, bool]:
    """The bottom wall's upward velocity in the particles' wall model: ``field``'s value on
    the patch ``bottom`` (``0/<field>``), which on an inlet is the inflow, not the wall's
    (zero). Returns (u_z, interstitial): with ``interstitialInletVelocity`` u_z is its
    ``inletVelocity``, to be divided by the fluid's volume fraction at the face."""
    path = run / "0" / field
    try:
        patch = _parsed(path)["boundaryField"]["bottom"]
        kind = str(patch["type"])
        if kind == "interstitialInletVelocity":
            return float(list(patch["inletVelocity"].val)[2]), True
        if kind == "fixedValue":
            return float(list(patch["value"].val)[2]), False
        return 0.0, False
    except (KeyError, AttributeError, IndexError) as err:
        raise ReadError(path, f"no uniform bottom velocity ({err})") from None


def _times(run: Path) -> list[Path]:
    dirs = [d for d in run.iterdir() if d.is_dir() and re.fullmatch(r"[0-9.e+-]+", d.name)]
    return sorted(dirs, key=lambda p: float(p.name))


def _per_time(
    run: Path,
    H: float,
    t: npt.NDArray[np.float64],
    dp: npt.NDArray[np.float64],
    W: float,
    cell_volume: float,
) -> list[dict[str, float]]:
    """Each written time with a cloud: bed height 2<z_p>, share of the particles in the top
    fifth of the box, the parcels' mean vertical velocity, the vertical sum of their
    collision forces, the bottom's spring and dashpot forces on them [N], the number of
    particles on the bottom and of them in its corners (touching a side wall y = ±W/2 too),
    the mean voidage of those particles' host cells, unsmoothed (PCM: 1 - the particle volume
    the cell holds / ``cell_volume``) and the fluid's (the written alpha.air), and the median
    dp since the previous written time."""
    contact = _wall_contact(run)
    if contact is not None:
        u_bottom, interstitial = _bottom_velocity(run, contact["U"])
    rows: list[dict[str, float]] = []
    previous = -np.inf
    for d in _times(run):
        cloud = d / "lagrangian" / "kinematicCloud"
        if not (cloud / "positions").is_file():
            continue
        positions, hosts = read_positions_cells(cloud / "positions")
        z = positions[:, 2]
        u = cloud / "U"
        vz_all = read_field_list(u)[:, 2] if u.is_file() and len(z) else None
        vz = vz_all if vz_all is not None else np.full(1, np.nan)
        bottom = dashpot = float("nan")
        radius = 0.5 * (read_field_list(cloud / "d") if (cloud / "d").is_file() else DP)
        radius = np.broadcast_to(radius, z.shape)
        on = z < radius  # pressed onto the bottom (z = 0)
        n_bottom = int(on.sum())
        n_corner = int((on & (np.abs(positions[:, 1]) > W / 2 - radius)).sum())
        alpha_pcm = alpha_fluid = float("nan")
        if on.any():
            alpha = read_field(run, d.name, "alpha.air")
            solid = np.bincount(hosts, np.pi / 6 * (2 * radius) ** 3, len(alpha))
            alpha_pcm = float(1 - solid[hosts[on]].mean() / cell_volume)
            alpha_fluid = float(alpha[hosts[on]].mean())
        if contact is not None and len(z):
            overlap, r = radius[on] - z[on], radius[on]
            stiffness = contact["k"] * np.sqrt(r)
            bottom = float((stiffness * overlap ** contact["b"]).sum())
            uw = np.full(len(r), u_bottom)
            if interstitial and on.any():
                uw = uw / alpha[hosts[on]]
            mass = contact["rho"] * np.pi * (2 * r) ** 3 / 6
            eta = contact["alpha"] * np.sqrt(mass * stiffness) * overlap**0.25
            if vz_all is not None:
                dashpot = float((eta * (uw - vz_all[on])).sum())
        force = cloud / "f"  # the collision force on each parcel (pair forces cancel)
        contacts = float(read_field_list(force)[:, 2].sum()) if force.is_file() else float("nan")
        time = float(d.name)
        since = (t > previous) & (t <= time + 1e-9)
        rows.append(
            {
                "t": time,
                "bed": 2 * float(z.mean()) if len(z) else float("nan"),
                "top": float(np.mean(z > 0.8 * H)) if len(z) else float("nan"),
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


def analyse(run: PathLike, t_start: float = 0.5, t_end: float | None = None) -> dict[str, Any]:
    """Statistics of one run over ``t_start <= t <= t_end`` (see the module's description)."""
    run = Path(run)
    (T, W, H), n = _mesh(run)
    log_path = run / LOG
    log = _read(log_path)
    parcels = re.findall(r"aggregation theta: parcels (\d+)", log)
    theta = np.array(
        re.findall(rf"aggregation theta: .* max ({NUM}) clipped (\d+)", log), dtype=float
    )
    cost = np.array(re.findall(rf"aggregation time: ({NUM}) s of step ({NUM}) s", log), dtype=float)
    if not parcels or not len(theta) or not len(cost):
        raise ReadError(log_path, "no 'aggregation theta/time' lines: not a diffusionDPMFoam log")
    interp = np.array(re.findall(rf"interpolation time: ({NUM}) s of step", log), dtype=float)
    power = np.array(re.findall(rf"power balance: .* relDifference ({NUM})", log), dtype=float)
    co = np.array(re.findall(rf"Courant Number mean: {NUM} max: ({NUM})", log), dtype=float)
    cpu, wall = _run_time(log)
    t, dp = pressure_drop(run)
    stats = signal_statistics(t, dp, t_start, t_end)
    t_drag, drag = _drag(log)
    inside = (t_drag >= stats["t_start"]) & (t_drag <= stats["t_end"] + 1e-12)

    status = "stable"
    diverged = run / "DIVERGED"
    if diverged.is_file():
        words = _read(diverged).split()
        try:
            status = f"diverged at t = {float(words[1]):g} s (Co {float(words[3]):.2g})"
        except (IndexError, ValueError) as err:
            raise ReadError(diverged, "expected 't <time> Co <Courant number>'") from err

    times = _per_time(run, H, t, dp, W, T * W * H / (n[0] * n[1] * n[2]))
    window = [r for r in times if stats["t_start"] <= r["t"] <= stats["t_end"] + 1e-9]
    heights = np.array([r["bed"] for r in window])
    # the bed's mean acceleration over the window, per g' = (1 - rho_f/rho_p) g
    accel = (
        (window[-1]["vz"] - window[0]["vz"])
        / (window[-1]["t"] - window[0]["t"])
        / ((1 - RHO_F / RHO_P) * G)
        if len(window) > 1
        else float("nan")
    )
    last = [d for d in _times(run) if (d / "alpha.air").is_file()]
    name = run.name
    weight = buoyant_weight(int(parcels[-1]), W, T)
    return {
        **stats,
        "name": name,
        "status": status,
        "stable": status == "stable",
        "dx": float(name.split("-")[0][2:]) if name.startswith("dx") else float("nan"),
        "method": name.split("-", 1)[1] if "-" in name else name,
        "n": n,
        "W": W,
        "T": T,
        "H": H,
        "t": t,
        "dp": dp,
        "times": times,
        "weight": weight,
        "drag": float(drag[inside].mean() / (W * T)) if inside.any() else float("nan"),
        "accel": float(accel),
        **{
            key: float(np.mean([r[key] for r in window]) / (W * T)) if window else float("nan")
            for key in ("bottom", "dashpot", "contacts")
        },
        "se_contacts": _batch_error(np.array([r["contacts"] for r in window]) / (W * T)),
        "n_bottom": float(np.mean([r["n_bottom"] for r in window])) if window else float("nan"),
        # the voidage of the bottom particles' host cells, over all of them in the window
        **{key: _mean_on_bottom(window, key) for key in ("alpha_pcm", "alpha_fluid")},
        "corner": float(
            sum(r["n_corner"] for r in window) / max(sum(r["n_bottom"] for r in window), 1)
        ),
        "phase": bottom_by_phase(window, weight, W * T),
        "bed": float(heights.mean()) if len(heights) else float("nan"),
        "se_bed": _batch_error(heights),
        "top": float(np.mean([r["top"] for r in window])) if window else float("nan"),
        "eps_max": float(theta[:, 0].max()),
        "clipped_max": int(theta[:, 1].max()),
        "cost": float(cost[:, 0].sum() / cost[:, 1].sum()),
        "interp": float(interp.sum() / cost[:, 1].sum()),
        "power": float(np.median(power)) if len(power) else float("nan"),
        "s_per_step": float(cost[:, 1].mean()),
        "cpu": cpu,
        "wall": wall,
        "co_max": float(co.max()) if len(co) else float("nan"),
        "alpha": (float(last[-1].name), read_field(run, last[-1].name, "alpha.air"))
        if last
        else None,
    }


def _table_lines(res: list[dict[str, Any]]) -> list[str]:
    head = [
        "run",
        "status",
        "t reached [s]",
        "window [s]",
        "mean dp [Pa]",
        "mean/W'",
        "± 2 SE",
        "drag/W'",
        "dp/drag",
        "contacts (f)/W'",
        "bottom/W'",
        "voidage on the bottom: PCM / fluid",
        "std [Pa]",
        "± 2 SE",
        "f_mean [Hz]",
        "± 2 SE",
        "f_dom [Hz]",
        "bed height [mm]",
        "± 2 SE",
        "in top 20 % of H",
        "max eps_s",
        "clipped cells (max)",
        "Co max",
        "smoothing / step",
        "interpolation / step",
        "power imbalance (median)",
        "s/step",
        "CPU [s]",
        "wall [s]",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in res:
        if r["stable"]:
            w = r["weight"]
            stats = (
                f" | {r['mean']:.1f} | {r['mean'] / w:.3f} | {2 * r['se'] / w:.3f}"
                f" | {r['drag'] / w:.3f} | {r['mean'] / r['drag']:.3f}"
                f" | {r['contacts'] / w:.3f} | {(r['bottom'] + r['dashpot']) / w:.3f}"
                f" | {r['alpha_pcm']:.3f} / {r['alpha_fluid']:.3f}"
                f" | {r['std']:.1f} | {2 * r['se_std']:.1f} | {r['f_mean']:.2f}"
                f" | {2 * r['se_f_mean']:.2f} | {r['f_dom']:.2f} | {1e3 * r['bed']:.1f}"
                f" | {2e3 * r['se_bed']:.1f} | {100 * r['top']:.1f} %"
            )
        else:  # statistics of a diverging solution mean nothing
            stats = " | –" * (head.index("in top 20 % of H") - head.index("mean dp [Pa]") + 1)
        lines.append(
            f"| {r['name']} | {r['status']} | {r['t_end']:.3f}"
            f" | {r['t_start']:.2f}-{r['t_end']:.2f}{stats} | {r['eps_max']:.3f}"
            f" | {r['clipped_max']} | {r['co_max']:.3g} | {100 * r['cost']:.1f} %"
            f" | {100 * r['interp']:.1f} % | {r['power']:.2g} | {r['s_per_step']:.3f}"
            f" | {r['cpu']:.0f} | {r['wall']:.0f} |"
        )
    return lines


def verdict(value: float, band: float, criterion: float, window: float) -> str:
    """PASS if ``|value| + band <= criterion``, FAIL if ``|value| - band > criterion``, else
    not resolved, naming the window that would resolve it (band ~ 1/sqrt(window))."""
    if not np.isfinite(band):
        return "not resolved (no band: the window holds fewer than 12 samples)"
    if abs(value) + band <= criterion:
        return "PASS"
    if abs(value) - band > criterion:
        return "FAIL"
    margin = abs(abs(value) - criterion)
    need = window * (band / margin) ** 2 if margin > 0 else float("inf")
    wide = "wider than" if band > criterion else "straddling"
    return f"not resolved (band ± {band:.1f} % {wide} the {criterion:g} % criterion; ≈ {need:.3g} s window)"


#: the criterion of each change from the coarse to the fine mesh, %
CHANGE_CRITERIA = {"mean": 5.0, "bed": 5.0, "std": 10.0, "f_mean": 10.0}
_SE = {"mean": "se", "bed": "se_bed", "std": "se_std", "f_mean": "se_f_mean"}


def _change_line(method: str, c: dict[str, Any], f: dict[str, Any], check: bool) -> str:
    """The change of the statistics from the coarse run c to the fine run f, each with its
    combined 2-SE band and verdict; f_dom informative (with the spectral resolution)."""
    step = f"dx {c['dx']:g} d_p -> {f['dx']:g} d_p"
    if not (c["stable"] and f["stable"]):
        bad = f if not f["stable"] else c
        return f"- {method}: {step}: {bad['name']} {bad['status']}"
    window = min(c["t_end"] - c["t_start"], f["t_end"] - f["t_start"])
    parts = []
    for k, crit in CHANGE_CRITERIA.items():
        ch = 100 * (f[k] - c[k]) / c[k]
        band = 200 * np.hypot(c[_SE[k]], f[_SE[k]]) / abs(c[k])
        judged = f": {verdict(ch, band, crit, window)}" if method.startswith("diffusion") else ""
        parts.append(f"{k} {ch:+.1f} % (± {band:.1f}){judged}")
    f_res = 100 * max(c["f_res"], f["f_res"]) / c["f_dom"]
    ch_dom = 100 * (f["f_dom"] - c["f_dom"]) / c["f_dom"]
    parts.append(f"f_dom {ch_dom:+.1f} % (resolution {f_res:.0f} %, informative)")
    tag = "" if check else " (informative)"
    return f"- {method}: change {step}{tag}: " + "; ".join(parts)


def _check_lines(res: list[dict[str, Any]]) -> list[str]:
    """Mean dp vs W', the change from dx = 3 d_p to d_p, the cost of the coupling."""
    lines = []
    for r in res:
        if r["stable"]:
            dev = 100 * (r["mean"] / r["weight"] - 1)
            band = 200 * r["se"] / r["weight"]
            lines.append(
                f"- {r['name']}: mean dp within 5 % of W': {dev:+.1f} % (± {band:.1f}):"
                f" {verdict(dev, band, 5.0, r['t_end'] - r['t_start'])}"
                f" (the drag carries {100 * r['drag'] / r['weight']:.1f} % of W', the bed's"
                f" mean acceleration {100 * r['accel']:+.1f} %, the walls' contacts"
                f" {100 * (1 - r['drag'] / r['weight'] + r['accel']):.1f} %; the cloud's"
                f" collision force {100 * r['contacts'] / r['weight']:.1f} %"
                f" ± {200 * r['se_contacts'] / r['weight']:.1f}, of it the bottom's spring"
                f" {100 * r['bottom'] / r['weight']:.1f} % and dashpot"
                f" {100 * r['dashpot'] / r['weight']:.1f} %; the bottom's force at the"
                f" written times with dp below W' ({100 * r['phase']['n_low']:.0f} % of them)"
                f" {100 * r['phase']['low']:.1f} % of W', at the others"
                f" {100 * r['phase']['high']:.1f} %; on the bottom {r['n_bottom']:.1f}"
                f" particles on average, {100 * r['corner']:.0f} % of them in its corners"
                f" against a side wall, the voidage of their host cells"
                f" {r['alpha_pcm']:.3f} unsmoothed (PCM) and {r['alpha_fluid']:.3f} in the"
                " fluid)"
            )
    by = {(r["method"], r["dx"]): r for r in res}
    for method in sorted({r["method"] for r in res}):
        # the criterion's change (3 d_p -> d_p), then the last refinement alone (1.5 d_p -> d_p)
        for coarse, fine, check in ((3.0, 1.0, True), (1.5, 1.0, False)):
            if (method, coarse) in by and (method, fine) in by:
                lines.append(_change_line(method, by[(method, coarse)], by[(method, fine)], check))
    for r in res:
        if r["method"].startswith("diffusion"):
            share = r["cost"] + r["interp"]
            lines.append(
                f"- {r['name']}: smoothing + interpolation {100 * share:.1f} % of the step"
                f" ({100 * r['cost']:.1f} + {100 * r['interp']:.1f}; ≤ 30 %:"
                f" {'PASS' if share <= 0.30 else 'FAIL'})"
            )
    return lines


def _times_text(res: list[dict[str, Any]]) -> str:
    """Per written time of each run: the regime diagnostics (``times.md``)."""
    lines = ["# Per written time", ""]
    for r in res:
        lines += [
            f"## {r['name']}",
            "",
            (
                "| t [s] | median dp since the previous time [Pa] | bed height [mm]"
                " | in top 20 % of H | contacts (f)/W' | bottom/W' | particles on the bottom"
                " | of them in its corners | their cells' voidage: PCM | fluid |"
            ),
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        load = r["weight"] * r["W"] * r["T"]  # the buoyant weight [N]
        lines += [
            f"| {x['t']:g} | {x['dp']:.0f} | {1e3 * x['bed']:.1f} | {100 * x['top']:.1f} %"
            f" | {x['contacts'] / load:.3f} | {(x['bottom'] + x['dashpot']) / load:.3f}"
            f" | {x['n_bottom']} | {x['n_corner']} | {x['alpha_pcm']:.3f}"
            f" | {x['alpha_fluid']:.3f} |"
            for x in r["times"]
        ]
        lines.append("")
    return "\n".join(lines)


def _figures(res: list[dict[str, Any]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(len(res), 1, figsize=(8, 1.6 * len(res)), sharex=True, sharey=True)
    for axi, r in zip(np.atleast_1d(ax), res):
        axi.plot(r["t"], r["dp"], lw=0.5)
        if not r["stable"]:
            axi.set_ylim(0, 3 * r["weight"])
        axi.axhline(r["weight"], color="k", ls="--", lw=0.8)
        axi.set_ylabel("dp [Pa]")
        axi.set_title(r["name"], fontsize=8, loc="left")
    np.atleast_1d(ax)[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "timeseries.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for r in res:
        if r["stable"]:
            ax.semilogy(r["f"], r["P"] + 1e-30, lw=0.8, label=r["name"])
    ax.set_xlim(0, 20)
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("periodogram of dp")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "spectra.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(1, len(res), figsize=(1.6 * len(res), 4))
    for axi, r in zip(np.atleast_1d(ax), res):
        if r["alpha"] is None or not len(r["alpha"][1]) or not r["stable"]:
            axi.axis("off")
            continue
        nx, ny, nz = r["n"]
        eps = 1 - r["alpha"][1].reshape(nz, ny, nx).mean(axis=2)
        axi.imshow(
            eps,
            origin="lower",
            vmin=0,
            vmax=0.65,
            cmap="viridis",
            extent=(0, 1e3 * r["W"], 0, 1e3 * r["H"]),
        )
        axi.set_title(f"{r['name']}\nt = {r['alpha'][0]:g} s", fontsize=7)
        axi.set_xticks([])
    fig.tight_layout()
    fig.savefig(out / "snapshots.png", dpi=120)
    plt.close(fig)


def report(
    runs: Sequence[PathLike],
    t_start: float = 0.5,
    out: PathLike | None = None,
    figures: bool = True,
    t_end: float | None = None,
    per_time: bool = False,
) -> str:
    """Analyse the runs and write ``results.md`` (table + checks), the figures and, with
    ``per_time``, ``times.md`` into ``out`` (default: the first run's parent folder); return
    the text of ``results.md``."""
    folders = [Path(r) for r in runs]
    if not folders:
        raise ConfigError("no run folders given")
    if t_end is not None and not t_end > t_start:
        raise ConfigError(f"--tEnd {t_end:g} must be after --tStart {t_start:g}")
    res = sorted(
        (analyse(r, t_start, t_end) for r in folders), key=lambda r: (-r["dx"], r["method"])
    )
    dest = Path(out) if out is not None else folders[0].parent
    dest.mkdir(parents=True, exist_ok=True)
    lines = _table_lines(res)
    lines += ["", f"W' (buoyant weight per area) = {res[0]['weight']:.1f} Pa", ""]
    lines += ["Checks:", "", *_check_lines(res)]
    text = "\n".join(lines) + "\n"
    _atomic_write(dest / "results.md", [text.encode()])
    if per_time:
        _atomic_write(dest / "times.md", [_times_text(res).encode()])
    if figures:
        _figures(res, dest)
    return text


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The command line of ``diffagg bed`` (shared by :func:`main` and ``diffagg.cli``)."""
    ap.add_argument("runs", nargs="+", type=Path, help="run folders (with log.diffusionDPMFoam)")
    ap.add_argument("--tStart", type=float, default=0.5, help="start of the window, s (0.5)")
    ap.add_argument("--tEnd", type=float, default=None, help="end of the window, s (run's end)")
    ap.add_argument(
        "--perTime", action="store_true", help="also times.md: each written time's diagnostics"
    )
    ap.add_argument("--out", type=Path, default=None, help="folder of results.md and figures")


def run(a: argparse.Namespace) -> int:
    """Report the runs of parsed arguments (see :func:`add_arguments`)."""
    runs = [r for r in a.runs if (r / LOG).is_file()]
    for r in a.runs:
        if r.is_dir() and r not in runs:
            print(f"diffagg bed: skipping {r}: no {LOG}", file=sys.stderr)
    if not runs:
        raise ConfigError(f"none of {', '.join(map(str, a.runs))} has a {LOG}")
    print(report(runs, a.tStart, a.out, t_end=a.tEnd, per_time=a.perTime), end="")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python3 -m diffagg bed RUN... [--tStart 0.5] [--tEnd T] [--perTime] [--out DIR]``."""
    ap = argparse.ArgumentParser(prog="diffagg bed", description=__doc__.splitlines()[0])
    add_arguments(ap)
    return run(ap.parse_args(argv))
