#!/usr/bin/env python3
"""Statistics, figures and a table of case-4 runs (self-contained: numpy, matplotlib).

For each run folder (made by makeRun.py, run by Allrun):
  - bed pressure drop dp(t) = rho_f (p_bottom - p_probe,top) - rho_f g z_top  [Pa]
    (p is DPMFoam's kinematic pressure; p_bottom the bottom patch's area average,
    the second term the air's own hydrostatic head), its mean against the bed's
    buoyant weight per unit area W' = N pi d^3/6 (rho_p - rho_f) g / (W T), its
    standard deviation, dominant frequency (peak of the Hann-windowed periodogram
    of dp - mean, zero-padded 8x, 0.5-20 Hz) and mean frequency (power-weighted,
    0.5-10 Hz), all over t >= tStart;
  - mean bed height 2 <z_p> (exact for a uniform bed) over the written times;
  - the maximum eps_s and the cells where alpha.air is clipped, from the log;
  - the cost of the aggregation as a fraction of the coupled step (log).
Writes runs/results.md, runs/timeseries.png, runs/spectra.png, runs/snapshots.png.

Usage: plotBed.py [--tStart 0.5] runs/dx3-pcm runs/dx3-diffusion ...
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np

RHO_F, RHO_P, G, DP = 1.2, 2526.0, 9.81, 2.5e-3
NUM = r"[-+0-9.eE]+"


def _table(path: Path) -> np.ndarray:
    rows = [
        [float(v) for v in line.split()]
        for line in path.read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    return np.array(rows)


def _mesh(run: Path) -> tuple[list[float], list[int]]:
    s = (run / "system/blockMeshDict").read_text()
    verts = [float(v) for v in re.findall(NUM, s.split("vertices")[1].split(";")[0])]
    n = [int(v) for v in re.search(r"hex\s*\([^)]*\)\s*\((\d+) (\d+) (\d+)\)", s).groups()]
    hi = verts[18:21]  # vertex 6: (T/2, W/2, H)
    return [2 * hi[0], 2 * hi[1], hi[2]], n


def _internal(path: Path) -> np.ndarray:
    text = path.read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    if m is None:
        return np.array([])
    return np.array(text[m.end() :].split(")")[0].split(), dtype=float)


def _z_particles(path: Path) -> np.ndarray:
    text = path.read_text()
    return np.array(re.findall(rf"\(({NUM}) ({NUM}) ({NUM})\)", text), dtype=float)[:, 2]


def _times(run: Path) -> list[Path]:
    return [d for d in run.iterdir() if d.is_dir() and re.fullmatch(r"[0-9.e+-]+", d.name)]


def analyse(run: Path, t_start: float) -> dict:
    (T, W, H), n = _mesh(run)
    log = (run / "log.diffusionDPMFoam").read_text()
    nparcels = int(re.findall(r"aggregation theta: parcels (\d+)", log)[-1])
    weight = nparcels * np.pi / 6 * DP**3 * (RHO_P - RHO_F) * G / (W * T)

    pb = _table(run / "postProcessing/pBottom/0/surfaceFieldValue.dat")
    pr = _table(run / "postProcessing/probes/0/p")
    m = min(len(pb), len(pr))
    t = pb[:m, 0]
    ztop = float(re.search(rf"\(0 0 ({NUM})\)\s*\)", (run / "system/controlDict").read_text())[1])
    dp = RHO_F * (pb[:m, 1] - pr[:m, 2]) - RHO_F * G * ztop
    t_end = t[-1] if len(t) else 0.0
    ts = t_start if t_end > 1.5 * t_start else 0.3 * t_end
    w = t >= ts
    x = dp[w] - dp[w].mean()
    dt = np.median(np.diff(t))
    # zero-padded 8x: the peak on a grid finer than the 1/window resolution
    n_fft = 8 * len(x)
    f = np.fft.rfftfreq(n_fft, dt)
    P = np.abs(np.fft.rfft(x * np.hanning(len(x)), n_fft)) ** 2
    band = (f >= 0.5) & (f <= 20)
    f_dom = f[band][np.argmax(P[band])] if band.any() else np.nan
    # power-weighted mean frequency of 0.5-10 Hz: steadier than the peak of a broad spectrum
    low = (f >= 0.5) & (f <= 10)
    f_mean = float((f[low] * P[low]).sum() / P[low].sum()) if low.any() else np.nan
    diverged = run / "DIVERGED"
    status = "stable"
    if diverged.is_file():
        words = diverged.read_text().split()
        status = f"diverged at t = {float(words[1]):g} s (Co {float(words[3]):.2g})"

    heights = []
    for d in sorted(_times(run), key=lambda p: float(p.name)):
        pos = d / "lagrangian/kinematicCloud/positions"
        if float(d.name) >= ts and pos.is_file():
            heights.append(2 * _z_particles(pos).mean())

    theta_max = np.array(
        re.findall(rf"aggregation theta: .* max ({NUM}) clipped (\d+)", log), dtype=float
    )
    cost = np.array(re.findall(rf"aggregation time: ({NUM}) s of step ({NUM}) s", log), dtype=float)
    co = np.array(re.findall(rf"Courant Number mean: {NUM} max: ({NUM})", log), dtype=float)
    last = max(
        (d for d in _times(run) if (d / "alpha.air").is_file()),
        key=lambda p: float(p.name),
        default=None,
    )
    return {
        "name": run.name,
        "status": status,
        "stable": status == "stable",
        "dx": float(run.name.split("-")[0][2:]),
        "method": run.name.split("-", 1)[1],
        "n": n,
        "W": W,
        "H": H,
        "t": t,
        "dp": dp,
        "t_end": t_end,
        "t_start": ts,
        "weight": weight,
        "mean": dp[w].mean(),
        "std": dp[w].std(),
        "f": f,
        "P": P,
        "f_dom": f_dom,
        "f_mean": f_mean,
        "bed": np.mean(heights) if heights else np.nan,
        "eps_max": theta_max[:, 0].max(),
        "clipped_max": int(theta_max[:, 1].max()),
        "cost": cost[:, 0].sum() / cost[:, 1].sum(),
        "s_per_step": cost[:, 1].mean(),
        "co_max": co.max() if len(co) else np.nan,
        "alpha": (float(last.name), _internal(last / "alpha.air")) if last else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--tStart", type=float, default=0.5)
    a = ap.parse_args()
    runs = [r for r in a.runs if (r / "log.diffusionDPMFoam").is_file()]
    res = sorted((analyse(r, a.tStart) for r in runs), key=lambda r: (-r["dx"], r["method"]))
    out = runs[0].parent

    lines = [
        (
            "| run | status | t reached [s] | window [s] | mean dp [Pa] | mean/W' | std [Pa]"
            " | f_dom [Hz] | f_mean [Hz] | bed height [mm] | max eps_s | clipped cells (max) | Co max"
            " | smoothing / step | s/step |"
        ),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res:
        if r["stable"]:
            stats = (
                f" | {r['mean']:.1f} | {r['mean'] / r['weight']:.3f} | {r['std']:.1f}"
                f" | {r['f_dom']:.2f} | {r['f_mean']:.2f} | {1e3 * r['bed']:.1f}"
            )
        else:  # statistics of a diverging solution mean nothing
            stats = " | – | – | – | – | – | –"
        lines.append(
            f"| {r['name']} | {r['status']} | {r['t_end']:.3f}"
            f" | {r['t_start']:.2f}-{r['t_end']:.2f}{stats} | {r['eps_max']:.3f}"
            f" | {r['clipped_max']} | {r['co_max']:.3g} | {100 * r['cost']:.1f} %"
            f" | {r['s_per_step']:.3f} |"
        )
    lines.append("")
    lines.append(f"W' (buoyant weight per area) = {res[0]['weight']:.1f} Pa")
    lines.append("")
    lines.append("Checks (issue 8):")
    lines.append("")
    for r in res:
        if r["stable"]:
            dev = r["mean"] / r["weight"] - 1
            ok = "PASS" if abs(dev) <= 0.05 else "FAIL"
            lines.append(f"- {r['name']}: mean dp within 5 % of W': {100 * dev:+.1f} % {ok}")
    by = {(r["method"], r["dx"]): r for r in res}
    for method in sorted({r["method"] for r in res}):
        if (method, 3.0) in by and (method, 1.0) in by:
            c, f = by[(method, 3.0)], by[(method, 1.0)]
            if not (c["stable"] and f["stable"]):
                bad = f if not f["stable"] else c
                lines.append(f"- {method}: dx 3 d_p -> 1 d_p: {bad['name']} {bad['status']}")
                continue
            ch = {k: 100 * (f[k] - c[k]) / c[k] for k in ("mean", "std", "f_dom", "f_mean", "bed")}
            ok = all(abs(ch[k]) <= 10 for k in ("mean", "std", "f_dom"))
            lines.append(
                f"- {method}: change dx 3 d_p -> 1 d_p: mean {ch['mean']:+.1f} %, std "
                f"{ch['std']:+.1f} %, f_dom {ch['f_dom']:+.1f} %, f_mean {ch['f_mean']:+.1f} %, "
                f"bed height {ch['bed']:+.1f} %"
                + (
                    f" (mean, std, f_dom within 10 %: {'PASS' if ok else 'FAIL'})"
                    if method.startswith("diffusion")
                    else ""
                )
            )
    for r in res:
        if r["method"].startswith("diffusion"):
            ok = "PASS" if r["cost"] <= 0.25 else "FAIL"
            lines.append(
                f"- {r['name']}: smoothing {100 * r['cost']:.1f} % of the step (≤ 25 %: {ok})"
            )
    text = "\n".join(lines) + "\n"
    (out / "results.md").write_text(text)
    print(text)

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


if __name__ == "__main__":
    main()
