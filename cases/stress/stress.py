"""The stress study: what does not fit in the fast tests/hard suite.

    python3 stress.py all              every study below, in order
    python3 stress.py <study> [...]    some of them: particles mesh schemes aspect bandwidth cn

Each study builds its scenes under run/<study>/ and writes results/<study>.json: a list of
rows {case, expectation, conservation, alphaMin, alphaMax, status, extra}, the same shape as
the rows tests/hard records, so robustness.py renders both into docs/robustness.md.

- particles: 10^5, 10^6, 10^7 particles on a 64^3 box, serial and 2 ranks; peak resident
  memory per rank (wait4), bytes per particle above the empty-cloud baseline, phase times.
- mesh:      a 10^6-cell box with 10^6 particles, serial and 2 ranks.
- schemes:   uncorrected / corrected / limited 0.5 / limited 0.333 on the four awkward meshes of
  tests/hard at two resolutions, 1, 8 and 64 implicit steps: L2 errors and negatives.
- aspect:    rods of aspect ratio 1 ... 10^4: iterations, error against the 1D scheme, and the
  number of steps explicit Euler would need.
- bandwidth: b from 0.1 to 10^8 domain lengths: deviation from the uniform mean, conservation.
- cn:        Crank-Nicolson and implicit Euler with 1 ... 64 steps: negatives (minimum,
  fraction, volume) and L2 error against the exact Gaussian.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import diffagg
from diffagg import _awkward_meshes as _meshes
from diffagg._clouds import random_particles
from diffagg.reference.box import Box, fv_1d, gaussian_at, gaussian_box

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

RUN = HERE / "run"
RESULTS = HERE / "results"
ALPHA = "alpha.particles"
BUDGET = 200.0  # bytes per particle per rank (issue 6; README "In parallel")


# Known bugs the stress cases run into (name -> reason), reported as xfail: none open
KNOWN: dict[str, str] = {}


def _row(case: str, expectation: str, ok: bool | None, conservation_error=None, a=None,
         known: str | None = None, **extra: Any) -> dict[str, Any]:  # fmt: skip
    status = "measured" if ok is None else ("pass" if ok else "FAIL")
    if status == "FAIL" and known:
        status = "xfail"
    return {
        "case": case,
        "expectation": expectation,
        "conservation": None if conservation_error is None else float(conservation_error),
        "alphaMin": None if a is None else float(np.min(a)),
        "alphaMax": None if a is None else float(np.max(a)),
        "status": status,
        "reason": KNOWN.get(known, "") if status == "xfail" else "",
        "test": f"cases/stress/stress.py::{known or ''}",
        "extra": {
            k: (
                float(v)
                if isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)
                else v
            )
            for k, v in extra.items()
        },
    }


def aggregate_dict(case: Path, absolute: float | None = None, **entries: Any) -> None:
    """diffusionAggregateDict: the plain configuration with ``entries`` on top (``absolute``:
    the bandwidth in metres)."""
    diffagg.write_aggregate_dict(case, diffagg.AggregateSettings.plain(absolute, **entries))


def conservation(case: Path, p: dict[str, np.ndarray]) -> dict[str, float]:
    """diffagg.check_conservation of the case against the particles ``p``: volume (and
    momentum, force) -> relative error."""
    cloud = diffagg.Cloud(p["positions"], p["diameters"], p.get("velocities"), p.get("forces"))
    return {r.name.split()[0]: r.value for r in diffagg.check_conservation(case, particles=cloud)}


def _fresh(path: Path) -> Path:
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True)
    return path


def _measured_run(
    case: Path, nprocs: int = 1, decompose: bool = True
) -> tuple[dict[str, Any], float, float]:
    """Run diffusionAggregate (decomposePar first for nprocs > 1, unless not decompose); return
    the summary, the peak resident memory of the largest process (bytes, from wait4) and the
    wall time."""
    env = {**os.environ, **diffagg.apply_foam_environment()}
    if nprocs > 1 and decompose:
        diffagg.ensure_decompose_par_dict(case, nprocs)
        diffagg.run_application(case, "decomposePar", ["-force"])
    if nprocs > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs),
               "diffusionAggregate", "-case", str(case), "-parallel"]  # fmt: skip
    else:
        cmd = ["diffusionAggregate", "-case", str(case)]
    t0 = time.perf_counter()
    with open(case / f"log.diffusionAggregate.np{nprocs}", "wb") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=case)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed, see {log.name}")
    return diffagg.read_summary(case), usage.ru_maxrss * 1024.0, wall


# ----------------------------------------------------------------------------------- particles
def particles() -> list[dict[str, Any]]:
    """10^5 ... 10^7 particles on 64^3 cells: memory per particle against the 200 B budget."""
    rows = []
    box = Box((64, 64, 64), (0.064,) * 3)
    case = box.mesh(_fresh(RUN / "particles") / "case")
    base: dict[int, float] = {}
    for n in (0, 10**5, 10**6, 10**7):
        p = random_particles(n, 0.0, 0.064, 1e-3, seed=n % 997)
        diffagg.write_cloud(case, **p)
        del p
        aggregate_dict(case, bandwidth=6, implicitEulerCoeffs={"nSteps": 8})
        for nprocs in (1, 2):
            shutil.rmtree(case / "postProcessing", ignore_errors=True)
            summary, rss, wall = _measured_run(case, nprocs)
            if n == 0:
                base[nprocs] = rss
                continue
            per = (rss - base[nprocs]) / n
            fields = summary["fields"]
            err = max(fields[ALPHA]["relativeError"], fields["F.particles"]["relativeError"],
                      fields["U.particles"]["momentumRelativeError"])  # fmt: skip
            # below 10^6 particles the RSS noise of the baseline swamps the per-particle cost
            ok = (per <= BUDGET and err <= 1e-12) if n >= 10**6 else None
            rows.append(_row(
                f"{n:.0e} particles, 64^3 cells, {nprocs} rank(s)",
                f"peak memory per rank <= {BUDGET:.0f} B/particle above the empty cloud; "
                "conservative to 1e-12", ok, err,
                [fields[ALPHA]["min"], fields[ALPHA]["max"]], known="memory", particles=n,
                nprocs=nprocs,
                peakRSS_MB=rss / 2**20, bytesPerParticle=per, wall_s=wall,
                **{f"t_{k}": v for k, v in summary.get("timing", {}).items()},
            ))  # fmt: skip
            print(rows[-1]["case"], f"{per:.0f} B/particle, {wall:.1f} s", flush=True)
    shutil.rmtree(case, ignore_errors=True)
    return rows


# ---------------------------------------------------------------------------------------- mesh
def mesh() -> list[dict[str, Any]]:
    """10^6 cells, 10^6 particles, serial and 2 ranks: conservation and serial = parallel."""
    box = Box((100, 100, 100), (0.1,) * 3)
    case = box.mesh(_fresh(RUN / "mesh") / "case")
    p = random_particles(10**6, 0.0, 0.1, 1e-3, seed=3)
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=6, implicitEulerCoeffs={"nSteps": 8})
    rows, fields = [], {}
    for nprocs in (1, 2):
        summary, rss, wall = _measured_run(case, nprocs)
        if nprocs > 1:
            diffagg.run_application(case, "reconstructPar",
                                    ["-fields", f"({ALPHA})", "-noLagrangian", "-withZero"])  # fmt: skip
        a = diffagg.read_field(case, "0", ALPHA)
        fields[nprocs] = a
        err = conservation(case, p)["volume"]
        extra = {"peakRSS_MB": rss / 2**20, "wall_s": wall,
                 **{f"t_{k}": v for k, v in summary.get("timing", {}).items()}}  # fmt: skip
        if nprocs > 1:
            extra["serialParallel"] = float(np.abs(a - fields[1]).max() / np.abs(fields[1]).max())
        ok = err <= 1e-12 and a.min() >= 0 and extra.get("serialParallel", 0) <= 1e-10
        rows.append(_row(f"10^6 cells, 10^6 particles, {nprocs} rank(s)",
                         "conservative to 1e-12, eps_s >= 0, serial = parallel to 1e-10",
                         ok, err, a, **extra))  # fmt: skip
        print(rows[-1]["case"], f"{wall:.1f} s", flush=True)
    shutil.rmtree(case, ignore_errors=True)
    return rows


# ------------------------------------------------------------------------------------- schemes
SCHEMES = ["uncorrected", "corrected", "limited 0.5", "limited 0.333"]


def schemes() -> list[dict[str, Any]]:
    """The Laplacian schemes on the awkward meshes, two resolutions, 1 / 8 / 64 steps."""
    rows = []
    b = 0.004
    sigma = b / math.sqrt(2)
    builders = {
        "orthogonal hex (control)": lambda c, f: _meshes.hex_box(c, n=int(20 * f)),
        "raw tets": lambda c, f: _meshes.raw_tets(c, h=0.0015 / f),
        "sheared polyhedra": lambda c, f: _meshes.sheared_polyhedra(c, h=0.0015 / f),
        "skewed hex": lambda c, f: _meshes.skewed_hex(c, n=int(20 * f)),
    }
    for name, build in builders.items():
        for refine in (1.0, 1.5):
            # a plain folder name: the runner cannot run a case whose path needs shell quoting
            slug = "".join(c if c.isalnum() else "-" for c in name)
            case, domain = build(_fresh(RUN / "schemes" / slug) / "case", refine)
            quality = _meshes.check(case)
            rng = np.random.default_rng(5)
            x = np.asarray(domain.centre) + rng.uniform(-0.0015, 0.0015, (4, 3))
            d = np.full(4, 1e-3)
            diffagg.write_cloud(case, x, d)
            aggregate_dict(case, absolute=b, smoothing="none",
                           outputs=["alpha"])  # fmt: skip
            diffagg.run_aggregate(case)
            pcm = diffagg.read_field(case, "0", ALPHA)
            C, V = diffagg.cell_centres(case), diffagg.cell_volumes(case)
            host = np.flatnonzero(pcm)
            ref_op = gaussian_at(C, C[host], pcm[host] * V[host], sigma, domain)
            ref_true = gaussian_at(C, x, np.pi / 6 * d**3, sigma, domain)

            def l2(a, ref, V=V):
                return float(np.sqrt((V * (a - ref) ** 2).sum() / (V * ref**2).sum()))

            for scheme in SCHEMES:
                out = {}
                for n_steps in (1, 8, 64):
                    aggregate_dict(case, absolute=b, outputs=["alpha"],
                                   laplacian=f'"Gauss linear {scheme}"',
                                   implicitEulerCoeffs={"nSteps": n_steps})  # fmt: skip
                    s = diffagg.run_aggregate(case)
                    a = diffagg.read_field(case, "0", ALPHA)
                    out[n_steps] = (a, s["fields"][ALPHA])
                err = max(abs((o[0] * V).sum() - (np.pi / 6 * d**3).sum()) / (np.pi / 6 * d**3).sum()
                          for o in out.values())  # fmt: skip
                mins = {n: float(o[0].min()) for n, o in out.items()}
                rows.append(_row(
                    f"{name} ({quality['cells']} cells, {quality['maxNonOrtho']:.0f} deg), "
                    f"Gauss linear {scheme}",
                    "conservation <= 1e-12" + (", eps_s >= 0" if scheme == "uncorrected" else ""),
                    err <= 1e-12 and (scheme != "uncorrected" or min(mins.values()) >= 0),
                    err, np.concatenate([o[0] for o in out.values()]), mesh=name, scheme=scheme,
                    cells=quality["cells"], maxNonOrtho=quality["maxNonOrtho"],
                    **{f"l2Operator{n}": l2(o[0], ref_op) for n, o in out.items()},
                    **{f"l2True{n}": l2(o[0], ref_true) for n, o in out.items()},
                    **{f"min{n}": v for n, v in mins.items()},
                    **{f"negFraction{n}": float((o[0] < 0).mean()) for n, o in out.items()},
                    clipped=max(o[1].get("solverNegativesRemoved", 0) for o in out.values()),
                ))  # fmt: skip
                print(rows[-1]["case"], {k: round(v, 4) for k, v in rows[-1]["extra"].items()
                                         if k.startswith(("l2Op", "min"))}, flush=True)  # fmt: skip
            shutil.rmtree(case, ignore_errors=True)
    return rows


# -------------------------------------------------------------------------------------- aspect
def aspect() -> list[dict[str, Any]]:
    """Rods of aspect ratio 1 ... 10^4 (and a 10x jump): iterations, 1D-scheme error."""
    rows = []
    D_P, B = 1e-3, 3.0
    D = (B * D_P) ** 2 / 4
    for ratio in (1, 10, 100, 1000, 10**4):
        for jump in (False, True):
            blocks = [(0.02, 20), (0.02, 2)] if jump else [(0.04, 40)]
            width = 3 * 1e-3 / ratio
            case = _meshes.rod(_fresh(RUN / "aspect") / "rod", blocks, width)
            p = random_particles(100, (0, 0, 0), (0.04, width, width), D_P, seed=8)
            diffagg.write_cloud(case, **p)
            aggregate_dict(case, bandwidth=B, implicitEulerCoeffs={"nSteps": 8},
                           solver={"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-14,
                                   "relTol": 0, "maxIter": 1000})  # fmt: skip
            s = diffagg.run_aggregate(case)
            a = diffagg.read_field(case, "0", ALPHA)
            C, V = diffagg.cell_centres(case), diffagg.cell_volumes(case)
            edges = [0.0]
            for length, cells in blocks:
                edges += list(np.linspace(edges[-1], edges[-1] + length, cells + 1)[1:])
            x_edges = np.array(edges)
            n_slabs = len(x_edges) - 1
            slab = np.searchsorted(x_edges, C[:, 0]) - 1
            mean = np.bincount(slab, V * a, n_slabs) / np.bincount(slab, V, n_slabs)
            bins = np.searchsorted(x_edges, p["positions"][:, 0]) - 1
            pcm = np.bincount(bins, np.pi / 6 * p["diameters"] ** 3, n_slabs) / (
                np.diff(x_edges) * width**2
            )
            dev = float(np.abs(mean - fv_1d(x_edges, pcm, D, 8)).max() / mean.max())
            dy = width / 3
            explicit_n = math.ceil(2 * D * (1 / 1e-3**2 + 2 / dy**2))  # dt <= 1/sum 2D/dx_i^2
            errs = conservation(case, p)
            it = s["fields"][ALPHA]["iterations"]
            ok = max(errs.values()) <= 1e-12 and a.min() >= 0 and dev <= 1e-8 and it < 8000
            if ratio > 1000:  # beyond the range: measured, no promise
                ok = None
            rows.append(_row(
                f"rod, aspect ratio {ratio}" + (", 10x cell-size jump" if jump else ""),
                "conservative to 1e-12, eps_s >= 0, equal to the 1D scheme to 1e-8, solves "
                "converge", ok, max(errs.values()), a, aspect=ratio, jump=jump,
                deviation1d=dev, iterations=it, explicitStepsNeeded=explicit_n,
            ))  # fmt: skip
            print(rows[-1]["case"], f"dev {dev:.1e} it {it}", flush=True)
    return rows


# ----------------------------------------------------------------------------------- bandwidth
def bandwidth() -> list[dict[str, Any]]:
    """b from 0.1 to 10^8 box lengths (absolute), default implicit Euler settings."""
    rows = []
    box = Box((8, 8, 8), (0.008,) * 3)
    case = box.mesh(_fresh(RUN / "bandwidth") / "case")
    p = random_particles(50, 0.0, 0.008, 1e-3, seed=1)
    diffagg.write_cloud(case, **p)
    mean = (np.pi / 6 * p["diameters"] ** 3).sum() / 0.008**3
    for factor in (0.1, 1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e8):
        aggregate_dict(case, absolute=factor * 0.008,
                       outputs=["alpha"], implicitEulerCoeffs=None, solver=None)  # fmt: skip
        s = diffagg.run_aggregate(case)
        a = diffagg.read_field(case, "0", ALPHA)
        err = conservation(case, p)["volume"]
        dev = float(np.abs(a / mean - 1).max())
        ok = None if factor < 10 else (err <= 1e-12 and dev <= 1e-6)
        rows.append(_row(f"b = {factor:g} x domain", "b >= 10 L: the uniform mean to 1e-6, "
                         "conservative to 1e-12", ok, err, a, known="bandwidth", factor=factor,
                         deviationFromMean=dev,
                         clipped=s["fields"][ALPHA].get("solverNegativesRemoved", 0)))  # fmt: skip
        print(rows[-1]["case"], f"dev {dev:.1e} err {err:.1e}", flush=True)
    return rows


# ------------------------------------------------------------------------------------------ cn
def cn() -> list[dict[str, Any]]:
    """Crank-Nicolson vs implicit Euler, 1 ... 64 steps, dx = d_p, b = 6 d_p, 2000 particles."""
    rows = []
    box = Box((24, 24, 24), (0.024,) * 3)
    case = box.mesh(_fresh(RUN / "cn") / "case")
    p = random_particles(2000, 0.0, 0.024, 1e-3, seed=11)
    diffagg.write_cloud(case, **p)
    vp = np.pi / 6 * p["diameters"] ** 3
    edges = [np.arange(25) * 1e-3] * 3
    ref = gaussian_box(p["positions"], vp, edges, 6e-3 / math.sqrt(2))
    for scheme in ("crankNicolson", "implicitEuler"):
        for n_steps in (1, 2, 4, 8, 16, 64):
            aggregate_dict(case, bandwidth=6, smoothing=scheme, outputs=["alpha"],
                           **{f"{scheme}Coeffs": {"nSteps": n_steps}})  # fmt: skip
            s = diffagg.run_aggregate(case)
            a = diffagg.read_field(case, "0", ALPHA)
            neg = s["fields"][ALPHA]["negative"]
            err = conservation(case, p)["volume"]
            l2 = float(np.linalg.norm(a - ref) / np.linalg.norm(ref))
            ok = err <= 1e-12 and (scheme != "implicitEuler" or a.min() >= 0)
            rows.append(_row(f"{scheme}, {n_steps} step(s)",
                             "negatives reported; implicitEuler never negative", ok, err, a,
                             scheme=scheme, nSteps=n_steps, l2Gaussian=l2,
                             negCells=neg["cells"], negFraction=neg["cellFraction"],
                             negVolume=neg["volume"], negVolumeRel=neg["volume"] / vp.sum(),
                             reportedMin=s["fields"][ALPHA]["min"],
                             reportOk=bool(neg["cells"] == int((a < 0).sum()))))  # fmt: skip
            print(rows[-1]["case"], f"min {a.min():.2e} L2 {l2:.3f}", flush=True)
    return rows


STUDIES = {"particles": particles, "mesh": mesh, "schemes": schemes, "aspect": aspect,
           "bandwidth": bandwidth, "cn": cn}  # fmt: skip


def main(argv: list[str]) -> int:
    names = list(STUDIES) if argv in ([], ["all"]) else argv
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        print(f"stress.py: unknown study {unknown}; choose from {list(STUDIES)} or all")
        return 2
    RESULTS.mkdir(exist_ok=True)
    diffagg.apply_foam_environment()
    for name in names:
        t0 = time.perf_counter()
        rows = STUDIES[name]()
        (RESULTS / f"{name}.json").write_text(json.dumps(rows, indent=1) + "\n")
        print(f"{name}: {len(rows)} rows in {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
