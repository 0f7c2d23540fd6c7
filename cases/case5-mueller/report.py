#!/usr/bin/env python3
"""docs/case5.md from the tables of ``diffagg profiles`` (results/profiles.csv,
results/profiles-se.csv, results/summary.csv): the runs, the pressure signal, and the profiles
compared between meshes, per method, with their bands.

Two runs of one method (same U0 and b) on two meshes are compared point by point across the
width: the difference d(x) against the band of that difference, 2 sqrt(se_1(x)^2 + se_2(x)^2)
(batch standard errors of each time average). The largest d - band over x decides: below the
band at every point, the meshes agree within what the window resolves; above it somewhere, they
differ there. A band wider than the criterion (voidage 0.02, particle velocity 0.02 m/s: what a
comparison with a measurement needs) does not resolve the question: the window that would bring
it below the criterion is named (the band shrinks as 1/sqrt(window)).

Usage: python3 report.py [--results results] [--out ../../docs/case5.md]
"""

from __future__ import annotations

import argparse
import itertools
from collections import defaultdict
from pathlib import Path

import numpy as np

from diffagg import ReadError
from diffagg.bed.tables import read_rows

HERE = Path(__file__).resolve().parent
CRITERION = {"voidage": 0.02, "particleVelocityY": 0.02}
UNIT = {"voidage": "", "particleVelocityY": " m/s"}


def _profiles(results: Path) -> dict[tuple, dict[str, np.ndarray]]:
    """(run, quantity, y) -> x, value, se, and the run's method, U0, dx, b, window."""
    out: dict[tuple, dict] = {}
    value = read_rows(results / "profiles.csv")
    se = read_rows(results / "profiles-se.csv")
    if len(value) != len(se):
        raise SystemExit(f"{results}: profiles.csv and profiles-se.csv have other rows")
    groups: dict[tuple, list] = defaultdict(list)
    for v, s in zip(value, se):
        key = (v["run"], v["quantity"], float(v["y_m"]))
        groups[key].append((float(v["x_m"]), float(v["value"]), float(s["value"]), v))
    for key, pts in groups.items():
        pts.sort()
        meta = pts[0][3]
        out[key] = {
            "x": np.array([p[0] for p in pts]),
            "v": np.array([p[1] for p in pts]),
            "se": np.array([p[2] for p in pts]),
            "method": meta["method"],
            "U0": float(meta["U0"]),
            "dx": float(meta["dx_dp"]),
            "b": None if meta["method"] == "pcm" else float(meta["b_dp"]),
            "window": float(meta["window_s"]),
        }
    return out


def _compare(a: dict, b: dict, quantity: str) -> str:
    d = np.abs(a["v"] - b["v"])
    band = 2 * np.hypot(a["se"], b["se"])
    if not np.all(np.isfinite(band)):
        return "no band (too few batches)"
    worst = int(np.argmax(d - band))
    crit = CRITERION[quantity]
    where = f"x = {1e3 * a['x'][worst]:.1f} mm"
    text = (
        f"largest difference {d.max():.3g}{UNIT[quantity]}; at {where} "
        f"{d[worst]:.3g} against a band of {band[worst]:.3g}: "
        + ("within the band everywhere" if d[worst] <= band[worst] else "outside the band")
    )
    widest = band.max()
    if widest > crit:
        window = min(a["window"], b["window"])
        need = window * (widest / crit) ** 2
        text += (
            f"; the band (up to {widest:.3g}) is wider than the criterion {crit:g}: "
            f"not resolved, ≈ {need:.3g} s of averaging would resolve it"
        )
    return text


def _summary_table(rows: list[dict[str, str]]) -> list[str]:
    cols = [
        ("run", "run"), ("status", "status"), ("window_s", "window [s]"),
        ("dp_mean_over_W", "Δp/W′"), ("dp_mean_over_W_2se", "± 2 SE"),
        ("dp_std_Pa", "std Δp [Pa]"), ("dp_std_2se_Pa", "± 2 SE"),
        ("f_mean_Hz", "f_mean [Hz]"), ("f_mean_2se_Hz", "± 2 SE"),
        ("bed_height_m", "bed height [m]"), ("share_above_bed", "share above"),
        ("eps_s_max", "ε_s max"), ("eps_s_max_t_s", "first at t [s]"),
        ("eps_s_max_x_m", "x [m]"), ("eps_s_max_y_m", "y [m]"),
        ("clipped_max", "cells clipped (max)"),
        ("cpu_s_per_simulated_s", "CPU s per simulated s"),
    ]  # fmt: skip
    lines = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for key, _ in cols:
            v = r.get(key, "")
            try:
                f = float(v)
                v = f"{f:.4g}"
            except ValueError:
                pass
            cells.append(v)
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _split_table(rows: list[dict[str, str]]) -> list[str]:
    parts = ["DEM", "locate_exchange", "aggregation", "interpolation", "fluid"]
    lines = [
        "| run | " + " | ".join(parts) + " |",
        "|---|" + "---|" * len(parts),
    ]
    for r in rows:
        cells = [f"{100 * float(r.get('share_' + p, 'nan')):.1f} %" for p in parts]
        lines.append(f"| {r['run']} | " + " | ".join(cells) + " |")
    return lines


def report(results: Path) -> str:
    summary = read_rows(results / "summary.csv")
    profiles = _profiles(results)
    lines = [
        "# Case 5: the Müller et al. (2008) bed, PCM against diffusion on three meshes",
        "",
        "Generated by `cases/case5-mueller/report.py` from the tables `diffagg profiles` wrote",
        "(`cases/case5-mueller/results/`); the scene, its sources and the commands:",
        "`cases/case5-mueller/README.md`. Every run starts from the same LAMMPS packing; the",
        "time averages run from `fieldAverage1`'s start to each run's last written time (the",
        "window column). The measured profiles are not in this repository: they are compared",
        "independently.",
        "",
        "## The runs and the pressure signal",
        "",
        "W′ is the bed's weight less buoyancy per unit area; Δp the pressure below the bed",
        "(bottom patch) minus the probe's above it, less the air's own head. Bands: 2 standard",
        "errors of batch means. CPU s per simulated s: the solver's ExecutionTime over the",
        "simulated time (on the shared 2-core machine). ε_s max: the largest smoothed solid",
        "fraction of the logged steps (DPMFoam's packing limit alphaMax 0.63 clips the fluid's",
        "at 0.63), first reached at t in the cell centred x across the width and y above the",
        "bottom (x, y nan: a run logged before the solver said where).",
        "",
        *_summary_table(summary),
        "",
        "The coupled step's split (shares of the step's wall time):",
        "",
        *_split_table(summary),
        "",
        "## Profiles between meshes",
        "",
        "Per method and inflow, every pair of meshes at the same b: the largest difference",
        "across the width, and at the point where the difference most exceeds its band, the",
        "difference against the band (criteria: voidage 0.02, particle velocity 0.02 m/s).",
        "",
    ]
    groups: dict[tuple, list] = defaultdict(list)
    for (run, q, y), p in profiles.items():
        groups[(p["method"], p["U0"], p["b"], q, y)].append((p["dx"], run, p))
    for key in sorted(groups, key=lambda k: (k[0], k[1], str(k[2]), k[3], k[4])):
        method, U0, b, q, y = key
        runs = sorted(groups[key], key=lambda r: -r[0])
        if len(runs) < 2:
            continue
        bw = "" if method == "pcm" else f", b = {b:g} d_p"
        lines.append(f"**{method}{bw}, U0 = {U0:g} m/s, {q} at y = {1e3 * y:.1f} mm**")
        lines.append("")
        for (dx1, r1, p1), (dx2, r2, p2) in itertools.combinations(runs, 2):
            lines.append(
                f"- Δx = {dx1:g} d_p ({p1['window']:.3g} s) vs {dx2:g} d_p "
                f"({p2['window']:.3g} s): {_compare(p1, p2, q)}"
            )
        lines.append("")
    # PCM against diffusion on one mesh (same U0)
    lines += [
        "## PCM against diffusion on the same mesh",
        "",
        "Per mesh and inflow, PCM's profile against each diffusion run's, as between meshes",
        "(the difference against its band, the criteria as above).",
        "",
    ]
    pairs: dict[tuple, dict] = defaultdict(dict)
    for (run, q, y), p in profiles.items():
        pairs[(round(p["dx"], 3), p["U0"], q, y)][run] = p
    for key in sorted(pairs):
        dx, U0, q, y = key
        pcm = [(r, p) for r, p in pairs[key].items() if p["method"] == "pcm"]
        diff = [(r, p) for r, p in pairs[key].items() if p["method"] != "pcm"]
        if not pcm or not diff:
            continue
        lines.append(f"**Δx = {dx:g} d_p, U0 = {U0:g} m/s, {q} at y = {1e3 * y:.1f} mm**")
        lines.append("")
        for (r1, p1), (r2, p2) in itertools.product(pcm, diff):
            lines.append(
                f"- {r1} ({p1['window']:.3g} s) vs {r2} ({p2['window']:.3g} s): "
                f"{_compare(p1, p2, q)}"
            )
        lines.append("")
    figures = [
        f"`{name}`"
        for name in ("profiles-pcm.png", "profiles-diffusion.png", "spectra.png", "snapshots.png")
        if (results / name).is_file()
    ]
    lines += [f"Figures (`cases/case5-mueller/results/`): {', '.join(figures)}.", ""]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=HERE / "results")
    ap.add_argument("--out", type=Path, default=HERE.parents[1] / "docs" / "case5.md")
    a = ap.parse_args()
    try:
        text = report(a.results)
    except ReadError as e:
        raise SystemExit(f"{e} (run diffagg profiles first)") from None
    tmp = a.out.with_name(a.out.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
