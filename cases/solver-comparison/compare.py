#!/usr/bin/env python3
"""The bed's statistics on both coupled solvers, side by side.

For each run folder (made by makeRuns.py and run): the bed pressure drop dp(t) from the
function objects (``diffagg.bed.pressure_drop``: every fluid step), its mean and 2-standard-
error band (``diffagg.bed.signal_statistics``, batch means), the bed height 2<z_p> at each
written time (DPMFoam's cloud ``kinematicCloud/positions``, the LAMMPS solver's x cloud
``lammps/x``) with its mean and band from the same function, the solver's CPU time
(its log's last ``ExecutionTime``) per simulated second, and the difference of the means
with the 2-SE band of the difference, 2 sqrt(se_1^2 + se_2^2).

Usage: compare.py RUN RUN [--tStart 0.3] [--out results.md] [--figure dp.png]
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
from makeRuns import box

from diffagg import bed
from diffagg._foamio import read_field_list
from diffagg.formats.openfoam_cloud import read_positions_cells

CLOUDS = {"diffusionDPMFoam": "kinematicCloud/positions", "diffusionLammpsFoam": "lammps/x"}


def solver(run: Path) -> str:
    """The run's solver (its controlDict's application)."""
    app = re.search(
        r"^application\s+(\w+);", (run / "system/controlDict").read_text(), re.MULTILINE
    )
    if app is None or app[1] not in CLOUDS:
        raise SystemExit(f"{run}/system/controlDict: application not one of {list(CLOUDS)}")
    return app[1]


def heights(run: Path, app: str) -> tuple[np.ndarray, np.ndarray, int]:
    """The written times with a cloud, the bed height 2<z_p> at each, the particles."""
    t, h, n = [], [], set()
    for d in run.iterdir():
        path = d / "lagrangian" / CLOUDS[app]
        if not re.fullmatch(r"[0-9.e+-]+", d.name) or not path.is_file():
            continue
        z = (read_positions_cells(path)[0] if app == "diffusionDPMFoam" else read_field_list(path))[
            :, 2
        ]
        t.append(float(d.name))
        h.append(2 * float(z.mean()))
        n.add(len(z))
    if len(n) != 1:
        raise SystemExit(f"{run}: {'no cloud' if not n else 'particles lost'} ({sorted(n)})")
    order = np.argsort(t)
    return np.array(t)[order], np.array(h)[order], n.pop()


def cpu_time(run: Path, app: str) -> tuple[float, float]:
    """The solver's CPU time and the simulated time it covered."""
    log = (run / f"log.{app}").read_text()
    cpu = re.findall(r"^ExecutionTime = ([-+0-9.eE]+) s", log, re.MULTILINE)
    times = re.findall(r"^Time = ([-+0-9.eE]+)$", log, re.MULTILINE)
    if not cpu or not times or "\nEnd\n" not in log:
        raise SystemExit(f"{run}/log.{app}: not a finished run (no ExecutionTime or End)")
    return float(cpu[-1]), float(times[-1])


def analyse(run: Path, t_start: float) -> dict:
    app = solver(run)
    t, dp = bed.pressure_drop(run)
    s = bed.signal_statistics(t, dp, t_start)
    th, h, n = heights(run, app)
    sh = bed.signal_statistics(th, h, s["t_start"])
    cpu, end = cpu_time(run, app)
    return {
        "run": run.name,
        "app": app,
        "n": n,
        "t": t,
        "dp": dp,
        "dp_mean": s["mean"],
        "dp_se": s["se"],
        "dp_std": s["std"],
        "bed": sh["mean"],
        "bed_se": sh["se"],
        "window": (s["t_start"], s["t_end"]),
        "n_heights": int(((th >= s["t_start"]) & (th <= s["t_end"] + 1e-9)).sum()),
        "cpu": cpu,
        "end": end,
        "cpu_per_s": cpu / end,
    }


def table(res: list[dict], weight: float) -> str:
    a, b = res
    lines = [
        (
            f"Window {a['window'][0]:g}-{a['window'][1]:g} s; W' = {weight:.1f} Pa (the bed's "
            "buoyant weight per area); ± = 2 standard errors (6 batch means)."
        ),
        "",
        (
            "| run | solver | mean Δp [Pa] | Δp / W' | Δp std [Pa] | bed height [mm] "
            "| CPU [s] | simulated [s] | CPU per simulated s |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res:
        lines.append(
            f"| {r['run']} | {r['app']} | {r['dp_mean']:.1f} ± {2 * r['dp_se']:.1f} "
            f"| {r['dp_mean'] / weight:.3f} ± {2 * r['dp_se'] / weight:.3f} | {r['dp_std']:.1f} "
            f"| {1e3 * r['bed']:.2f} ± {2e3 * r['bed_se']:.2f} | {r['cpu']:.1f} | {r['end']:g} "
            f"| {r['cpu_per_s']:.1f} |"
        )
    lines.append("")
    for key, name, scale, unit in (("dp", "mean Δp", 1, "Pa"), ("bed", "bed height", 1e3, "mm")):
        mean, se = (f"{key}_mean", f"{key}_se") if key == "dp" else ("bed", "bed_se")
        diff = scale * (b[mean] - a[mean])
        band = 2 * scale * np.hypot(a[se], b[se])
        if not np.isfinite(band):
            verdict = "not resolved (no band)"
        elif abs(diff) <= band:
            verdict = "agree (0 inside the band)"
        else:
            verdict = "differ (0 outside the band)"
        lines.append(
            f"- {name}: {b['run']} − {a['run']} = {diff:+.2f} ± {band:.2f} {unit} "
            f"({100 * diff / (scale * a[mean]):+.1f} %): {verdict}"
        )
    lines.append(
        f"- CPU per simulated second: {a['cpu_per_s']:.1f} s against {b['cpu_per_s']:.1f} s: "
        f"{b['run']} {a['cpu_per_s'] / b['cpu_per_s']:.1f}× cheaper"
    )
    return "\n".join(lines) + "\n"


def figure(res: list[dict], weight: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    for r in res:
        ax.plot(r["t"], r["dp"] / weight, lw=0.6, label=r["app"])
    ax.axvspan(*res[0]["window"], color="0.9", zorder=0, label="statistics window")
    ax.axhline(1, color="k", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Δp / W'")
    ax.set_ylim(0, 2)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs=2, type=Path)
    ap.add_argument("--tStart", type=float, default=0.3, help="start of the window [s]")
    ap.add_argument("--out", type=Path, help="write the table here (else print it)")
    ap.add_argument("--figure", type=Path, help="dp(t)/W' of both runs (PNG)")
    a = ap.parse_args(argv)
    res = [analyse(r, a.tStart) for r in a.runs]
    T, W, _ = box(a.runs[0])
    counts = {r["n"] for r in res}
    if len(counts) != 1:
        raise SystemExit(f"the runs hold different numbers of particles: {sorted(counts)}")
    weight = bed.buoyant_weight(counts.pop(), W, T)
    text = table(res, weight)
    if a.out:
        a.out.write_text(text)
    print(text, end="")
    if a.figure:
        figure(res, weight, a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
