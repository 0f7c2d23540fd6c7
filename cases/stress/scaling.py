"""Memory and time of whole-cloud and decomposed clouds: 10^6 and 10^7 particles, 1 and 2 ranks.

    nice -n 19 python3 scaling.py            measure, write results/scaling.json and the table
    python3 scaling.py -collect              only rewrite the table from results/scaling.json

A 64^3 box (0.064 m) and random particles of d = 1 mm with U and f (the `particles` study of
stress.py), implicit Euler with 2 steps at b = 6 d (the smoothing is not what is measured). Three runs per cloud size: serial, 2 ranks
reading the whole cloud (every rank reads all particles and keeps its own), and 2 ranks
reading a decomposed cloud (``write_cloud(..., nprocs=2)``: each rank reads its processor
part). Per-rank peak memory is the utility's own (VmHWM of each rank): ``peakMemoryReadMB`` right
after reading and locating, ``peakMemoryMB`` at the end of the run; an empty cloud gives each
configuration's baseline, so bytes per owned particle are the difference over the particles a
rank owns (N / ranks). The table goes into docs/scaling.md between its markers.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import Any

from stress import RESULTS, ROOT, RUN, _fresh, _measured_run, aggregate_dict

import diffagg
from diffagg._clouds import random_particles
from diffagg.reference.box import Box

DOC = ROOT / "docs" / "scaling.md"
BEGIN, END = "<!-- scaling table: begin -->", "<!-- scaling table: end -->"
CONFIGS = [("whole", 1), ("whole", 2), ("decomposed", 2)]


def _run(case: Path, mode: str, nprocs: int, n: int) -> dict[str, Any]:
    shutil.rmtree(case / "postProcessing", ignore_errors=True)
    if mode == "decomposed":
        diffagg.ensure_decompose_par_dict(case, nprocs)
        diffagg.run_application(case, "decomposePar", ["-force"])
        p = random_particles(n, 0.0, 0.064, 1e-3, seed=n % 997)
        diffagg.write_cloud(case, **p, nprocs=nprocs)
        del p
    summary, _, wall = _measured_run(case, nprocs, decompose=mode == "whole")
    assert summary["particles"]["located"] == n, summary["particles"]
    fields = summary["fields"]
    return {
        "particles": n,
        "mode": mode,
        "nprocs": nprocs,
        "peakMB": summary["peakMemoryMB"],
        "peakReadMB": summary["peakMemoryReadMB"],
        "handedOn": summary["particles"]["handedOn"],
        "wall_s": wall,
        "readLocate_s": summary["timing"]["readLocate"],
        "smooth_s": summary["timing"]["smooth"],
        "conservation": fields["alpha.particles"]["relativeError"],
    }


def measure() -> list[dict[str, Any]]:
    case = Box((64, 64, 64), (0.064,) * 3).mesh(_fresh(RUN / "scaling") / "case")
    aggregate_dict(case, bandwidth=6, implicitEulerCoeffs={"nSteps": 2})
    rows = []
    for n in (0, 10**6, 10**7):
        p = random_particles(n, 0.0, 0.064, 1e-3, seed=n % 997)
        diffagg.write_cloud(case, **p)
        del p
        for mode, nprocs in CONFIGS:
            rows.append(_run(case, mode, nprocs, n))
            print(rows[-1], flush=True)
    shutil.rmtree(case, ignore_errors=True)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "scaling.json").write_text(json.dumps(rows, indent=1) + "\n")
    return rows


def table(rows: list[dict[str, Any]]) -> str:
    base = {(r["mode"], r["nprocs"]): r for r in rows if r["particles"] == 0}
    lines = [
        (
            "| particles | cloud | ranks | peak per rank after read + locate (MB) "
            "| peak per rank, whole run (MB) | B per owned particle (whole run) "
            "| read + locate (s) | smooth (s) | wall (s) | conservation |"
        ),
        "|---|---|---|---|---|---|---|---|---|---|",
    ]

    def mb(values: list[float]) -> str:
        return " / ".join(f"{m:.0f}" for m in values)

    for r in rows:
        if r["particles"] == 0:
            continue
        b = base[(r["mode"], r["nprocs"])]
        owned = r["particles"] / r["nprocs"]
        per = [(m - m0) * 2**20 / owned for m, m0 in zip(r["peakMB"], b["peakMB"])]
        lines.append(
            f"| {r['particles']:.0e} | {r['mode']} | {r['nprocs']} | {mb(r['peakReadMB'])} "
            f"| {mb(r['peakMB'])} | {' / '.join(f'{x:.0f}' for x in per)} "
            f"| {r['readLocate_s']:.1f} | {r['smooth_s']:.1f} | {r['wall_s']:.1f} "
            f"| {r['conservation']:.1e} |"
        )
    empty = ", ".join(
        f"{mode} on {n} rank(s) {mb(r['peakMB'])} MB" for (mode, n), r in base.items()
    )
    return "\n".join(lines) + f"\n\nEmpty cloud (baseline per rank): {empty}.\n"


def write_doc(rows: list[dict[str, Any]]) -> None:
    text = DOC.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(f"{head}{BEGIN}\n{table(rows)}{END}{tail}")


if __name__ == "__main__":
    if "-collect" in sys.argv:
        data = json.loads((RESULTS / "scaling.json").read_text())
    else:
        data = measure()
    print(table(data))
    if DOC.is_file():
        write_doc(data)
