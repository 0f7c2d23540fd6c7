"""The report of ``diffagg bed``: ``results.md`` (the table and the checks, each change
judged with its 2-standard-error band), ``times.md`` (each written time) and the figures
(the pressure drop's time series, its spectra, a snapshot of the solid fraction)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._exceptions import ConfigError, PathLike
from .._foamio import _atomic_write
from .analysis import analyse
from .signal import verdict

__all__ = ["report"]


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
        judged = f": {verdict(ch, band, crit, window)}" if c["kind"] == "diffusion" else ""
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
        if r["kind"] == "diffusion":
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
        if r["snapshot"] is None or not r["snapshot"][1].size or not r["stable"]:
            axi.axis("off")
            continue
        axi.imshow(
            r["snapshot"][1],
            origin="lower",
            vmin=0,
            vmax=0.65,
            cmap="viridis",
            extent=(0, 1e3 * r["W"], 0, 1e3 * r["H"]),
        )
        axi.set_title(f"{r['name']}\nt = {r['snapshot'][0]:g} s", fontsize=7)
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
    dumps: str | None = None,
) -> str:
    """Analyse the runs and write ``results.md`` (table + checks), the figures and, with
    ``per_time``, ``times.md`` into ``out`` (default: the first run's parent folder); return
    the text of ``results.md``. ``dumps``: the particles from LAMMPS dump files (a glob in
    each run folder) instead of the solver's cloud."""
    folders = [Path(r) for r in runs]
    if not folders:
        raise ConfigError("no run folders given")
    if t_end is not None and not t_end > t_start:
        raise ConfigError(f"--tEnd {t_end:g} must be after --tStart {t_start:g}")
    res = sorted(
        (analyse(r, t_start, t_end, dumps) for r in folders), key=lambda r: (-r["dx"], r["method"])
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
