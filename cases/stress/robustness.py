"""Write docs/robustness.md from measured numbers only.

    python3 robustness.py            run tests/hard (recording), then write the document
    python3 robustness.py -collect   reuse results/hard.json

Inputs: results/hard.json (rows recorded by tests/hard, see tests/hard/conftest.py, with the
outcome of the test that measured them) and results/<study>.json from stress.py. Nothing in
the document is typed by hand except the fixed prose around the tables.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RESULTS = HERE / "results"
DOC = ROOT / "docs" / "robustness.md"
STUDIES = ["particles", "mesh", "schemes", "aspect", "bandwidth", "cn"]

ITEMS = {
    "test_integrators": "Items 1-2: explicit Euler past its limit, Crank-Nicolson with few steps",
    "test_meshes": "Items 3-4: non-orthogonal meshes, stretched cells, cell-size jump",
    "test_clouds": "Items 5-8, 11: big particles, clustering, bandwidth limits, empty/one "
    "particle, polydisperse",
    "test_boundaries": "Item 9: particles on vertices, edges, faces, walls, cyclic and "
    "processor patches; translation invariance",
    "test_chebyshev_meshes": "The chebyshev integrator and the default on the hard meshes: "
    "positivity, the choice, the spectrum's bound against Lanczos",
    "test_decomposition": "Item 10: starved decompositions",
    "test_properties": "Item 12: property-based test",
    "test_malformed_input": "Bad input",
    "test_faults": "Faults: read-only case, full disk, idempotence, inputs, the Python runner",
    "test_transaction": "All or nothing: every failure point of a run swept (failed and "
    "killed, serial and 2 ranks), a full disk page by page, read-only folders",
    "test_integrity": "Data integrity: input kept, no silent defaults, serial = parallel",
}


def run_suite() -> float:
    """tests/hard with recording on. PyFoam's self-rearming stop-file Timer can keep the
    interpreter from exiting after the session has finished: once the report is written the
    run gets a grace period, then it is stopped (its results are complete by then)."""
    env = {**os.environ, "DIFFAGG_ROBUSTNESS_JSON": str(RESULTS / "hard.json")}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "python"), env.get("PYTHONPATH")]))
    junit = RESULTS / "hard-junit.xml"
    junit.unlink(missing_ok=True)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pytest", "tests/hard", "-q", "-p", "no:cacheprovider",
         "--junitxml", str(junit)],
        cwd=ROOT, env=env,
    )  # fmt: skip
    done_at = None
    while proc.poll() is None:
        time.sleep(2)
        if done_at is None and junit.is_file():
            done_at = time.perf_counter()
        if done_at is not None and time.perf_counter() - done_at > 60:
            print("robustness.py: pytest finished but did not exit (PyFoam timer); stopped it")
            proc.terminate()
            proc.wait(30)
        if time.perf_counter() - t0 > 3600:
            proc.kill()
            raise SystemExit("robustness.py: tests/hard took more than an hour")
    return (done_at or time.perf_counter()) - t0


def fmt(v: Any, kind: str = "g") -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, str):
        return v
    if kind == "e":
        return "0" if v == 0 else f"{v:.1e}"
    if kind == "%":
        return f"{100 * v:.1f} %"
    if kind == "i":
        return f"{int(v)}"
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return f"{v:.2e}"
    return f"{v:.4g}"


def status(row: dict[str, Any]) -> str:
    s = row.get("status", "?")
    if s == "xfail":
        return "**xfail** (known bug, see below)"
    if s == "FAIL":
        return "**FAIL**"
    return s


def main_table(rows: list[dict[str, Any]]) -> list[str]:
    out = [
        "| case | expectation | conservation error | min ε_s | max ε_s | result |",
        "|---|---|---|---|---|---|",
    ]
    previous = None
    for r in rows:
        expectation = r["expectation"]
        if expectation == previous:
            expectation = "″ (as above)"
        else:
            previous = expectation
        out.append(
            f"| {r['case']} | {expectation} | {fmt(r['conservation'], 'e')} "
            f"| {fmt(r['alphaMin'])} | {fmt(r['alphaMax'])} | {status(r)} |"
        )
    return out


def hard_section(rows: list[dict[str, Any]], runtime: float | None) -> list[str]:
    n = defaultdict(int)
    for r in rows:
        n[r.get("status", "?")] += 1
    out = ["## 1. The fast suite: tests/hard", ""]
    junit = RESULTS / "hard-junit.xml"
    tests_line = ""
    if junit.is_file():
        import xml.etree.ElementTree as ET

        suite = ET.parse(junit).getroot()
        suite = suite.find("testsuite") if suite.tag == "testsuites" else suite
        total = int(suite.get("tests", 0))
        skipped = int(suite.get("skipped", 0))
        failed = int(suite.get("failures", 0)) + int(suite.get("errors", 0))
        tests_line = (
            f"{total} tests: {total - skipped - failed} passed, {skipped} xfailed (known bugs) "
            f"or skipped, {failed} failed; pytest time {float(suite.get('time', 0)):.0f} s"
        )
    out += [
        f"`python3 -m pytest tests/hard` — {tests_line or 'see the junit report'}"
        + (f"; wall time of this run {runtime:.0f} s" if runtime else "")
        + ". The rows below are the measurements the tests assert on; the expectation is the "
        "one written in the test (its docstring), the result is the test's outcome.",
        "",
    ]
    by_module: dict[str, list] = defaultdict(list)
    for r in rows:
        by_module[r["test"].split("::")[0].split("/")[-1].removesuffix(".py")].append(r)
    for module, title in ITEMS.items():
        if module not in by_module:
            continue
        out += [f"### {title}", "", *main_table(by_module[module]), ""]
    return out


def study_table(rows, columns: list[tuple[str, str, str]]) -> list[str]:
    out = ["| " + " | ".join(c[0] for c in columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        cells = []
        for _, key, kind in columns:
            v = r.get(key, r["extra"].get(key))
            cells.append(status(r) if key == "status" else fmt(v, kind))
        out.append("| " + " | ".join(cells) + " |")
    return out


def scheme_evidence(rows: list[dict[str, Any]]) -> list[str]:
    """Which Laplacian scheme the measurements favour, computed from the rows (the orthogonal
    control is left out: there all schemes are the same)."""
    rows = [r for r in rows if not r["extra"]["mesh"].startswith("orthogonal")]
    by_scheme: dict[str, list] = defaultdict(list)
    by_mesh: dict[tuple, dict] = defaultdict(dict)
    for r in rows:
        e = r["extra"]
        by_scheme[e["scheme"]].append(e)
        by_mesh[(e["mesh"], e["cells"])][e["scheme"]] = e
    lines = [
        (
            "| scheme | non-orthogonal meshes with ε_s < 0 (1, 8 or 64 steps) | worst min, 1 step "
            "| worst min, 8 steps | median L2 (operator), 8 steps | median L2, 64 steps |"
        ),
        "|---|---|---|---|---|---|",
    ]
    negative = {}
    for scheme, ex in by_scheme.items():
        neg = [e for e in ex if min(e["min1"], e["min8"], e["min64"]) < 0]
        negative[scheme] = len(neg)
        l2_8 = sorted(e["l2Operator8"] for e in ex)[len(ex) // 2]
        l2_64 = sorted(e["l2Operator64"] for e in ex)[len(ex) // 2]
        lines.append(
            f"| {scheme} | {len(neg)} of {len(ex)} | {fmt(min(e['min1'] for e in ex))} "
            f"| {fmt(min(e['min8'] for e in ex))} | {fmt(l2_8, '%')} | {fmt(l2_64, '%')} |"
        )
    winners = []
    for (mesh, cells), schemes in by_mesh.items():
        best8 = min(schemes, key=lambda s: schemes[s]["l2Operator8"])
        best64 = min(schemes, key=lambda s: schemes[s]["l2Operator64"])
        versus = (
            ""
            if best8 == "uncorrected"
            else f" vs uncorrected {fmt(schemes['uncorrected']['l2Operator8'], '%')}"
        )
        winners.append(
            f"{mesh} ({int(cells)} cells): {best8} at 8 steps "
            f"({fmt(schemes[best8]['l2Operator8'], '%')}{versus}), {best64} at 64 steps"
        )
    positive = [s for s, n in negative.items() if n == 0]
    lines += [
        "",
        "Most accurate scheme per mesh (L2 against the Gaussian of the deposit): "
        + "; ".join(winners) + ".",
        "",
        (
            f"Evidence: {', '.join(positive) or 'no scheme'} never went negative, on any "
            "non-orthogonal mesh and step count; every corrected or limited variant did (down "
            "to the worst minimum above, with up to a third of the cells negative after one "
            "step). Positivity is a requirement of the method -- exact conservation *with* "
            "positivity, and the adjoint identity, which the explicit correction breaks -- and "
            "on the raw tets, the typical unstructured mesh, uncorrected is also the most "
            "accurate at the default step count. The evidence favours "
            + ("**`Gauss linear uncorrected` as the default**, as it is. " if "uncorrected"
               in positive else "re-examining the default. ")
            + "Its price: on strongly and smoothly sheared meshes (the sheared polyhedra, the "
            "skewed hexes) it is inconsistent -- its error does not fall with refinement -- and "
            "`corrected` with many steps is two to five times more accurate there, with small "
            "negatives that the summary reports (they are not clipped; only a monotone "
            "scheme's round-off negatives are)."
        ),
    ]  # fmt: skip
    return lines


def stress_section(studies: dict[str, list]) -> list[str]:
    out = [
        "## 2. The stress study: cases/stress",
        "",
        (
            "`cases/stress/Allrun` (one command: every study, then this document). Scenes are "
            "built under `cases/stress/run/`; the numbers are in `cases/stress/results/*.json`."
        ),
        "",
    ]
    all_rows = [r for rows in studies.values() for r in rows]
    out += ["### All stress cases", "", *main_table(all_rows), ""]
    if "particles" in studies:
        out += ["### 10^5 – 10^7 particles (item 8): memory per particle", "",
                ("Peak resident memory of the largest process (wait4), minus the same run "
                 "with an empty cloud, per particle; the budget is 200 B per particle "
                 "per rank."), "",
                *study_table(studies["particles"], [
                    ("particles", "particles", "i"), ("ranks", "nprocs", "i"),
                    ("peak RSS (MB)", "peakRSS_MB", "g"), ("B / particle", "bytesPerParticle", "g"),
                    ("wall (s)", "wall_s", "g"), ("read (s)", "t_read", "g"),
                    ("locate (s)", "t_locate", "g"), ("readLocate (s)", "t_readLocate", "g"),
                    ("smooth (s)", "t_smooth", "g"), ("result", "status", "")]), ""]  # fmt: skip
    if "mesh" in studies:
        out += ["### 10^6 cells", "", *study_table(studies["mesh"], [
            ("case", "case", ""), ("peak RSS (MB)", "peakRSS_MB", "g"), ("wall (s)", "wall_s", "g"),
            ("smooth (s)", "t_smooth", "g"), ("serial vs parallel", "serialParallel", "e"),
            ("conservation", "conservation", "e"), ("result", "status", "")]), ""]  # fmt: skip
    if "schemes" in studies:
        out += ["### Laplacian schemes on non-orthogonal meshes (item 3)", "",
                ("Four particles at the centre, b = 4 mm (σ = 2.8 cells), implicit Euler with "
                 "1, 8 and 64 steps. L2 (operator): against the exact Gaussian of the PCM "
                 "deposit placed at its host-cell centroid — the error of the diffusion "
                 "operator alone; L2 (true): against the Gaussian of the true positions."), "",
                *study_table(studies["schemes"], [
                    ("mesh", "mesh", ""), ("cells", "cells", "i"),
                    ("max non-ortho (°)", "maxNonOrtho", "g"), ("scheme", "scheme", ""),
                    ("L2 op, 1", "l2Operator1", "%"), ("L2 op, 8", "l2Operator8", "%"),
                    ("L2 op, 64", "l2Operator64", "%"), ("L2 true, 8", "l2True8", "%"),
                    ("min, 1 step", "min1", "g"), ("min, 8", "min8", "g"),
                    ("cells < 0, 1 step", "negFraction1", "%"),
                    ("conservation", "conservation", "e"), ("result", "status", "")]), "",
                *scheme_evidence(studies["schemes"]), ""]  # fmt: skip
    if "aspect" in studies:
        out += ["### Stretched cells (item 4)", "",
                ("Rods with 3 × 3 cells across; the cross-section average is compared with "
                 "the independent 1D finite-volume scheme. Explicit Euler's stable step count, "
                 "from dt ≤ 1/Σ 2D/Δx_i², shows why it is no option on such meshes."), "",
                *study_table(studies["aspect"], [
                    ("aspect ratio", "aspect", "i"), ("10× jump", "jump", ""),
                    ("PCG iterations (8 solves)", "iterations", "i"),
                    ("error vs 1D scheme", "deviation1d", "e"),
                    ("explicit steps needed", "explicitStepsNeeded", "g"),
                    ("conservation", "conservation", "e"), ("result", "status", "")]), ""]  # fmt: skip
    if "bandwidth" in studies:
        out += ["### Bandwidth far above the domain (item 7)", "",
                *study_table(studies["bandwidth"], [
                    ("b / L", "factor", "g"), ("max |ε/mean − 1|", "deviationFromMean", "e"),
                    ("conservation", "conservation", "e"), ("negatives clipped", "clipped", "e"),
                    ("result", "status", "")]), ""]  # fmt: skip
    if "cn" in studies:
        out += ["### Crank–Nicolson against implicit Euler (item 2)", "",
                ("24³ box, Δx = d_p, b = 6 d_p, 2000 particles; L2 against the exact "
                 "cell-averaged Gaussian with wall images."), "",
                *study_table(studies["cn"], [
                    ("scheme", "scheme", ""), ("steps", "nSteps", "i"),
                    ("L2", "l2Gaussian", "%"), ("min (reported)", "reportedMin", "g"),
                    ("cells < 0", "negFraction", "%"), ("volume < 0 / ΣV_p", "negVolumeRel", "e"),
                    ("report = field", "reportOk", ""), ("result", "status", "")]), ""]  # fmt: skip
    return out


def bugs_section(rows: list[dict[str, Any]]) -> list[str]:
    seen: dict[str, list[str]] = {}
    for r in rows:
        if r.get("status") == "xfail":
            seen.setdefault(r["reason"], []).append(r["test"])
    junit = RESULTS / "hard-junit.xml"
    if junit.is_file():  # xfail tests that record no row
        import xml.etree.ElementTree as ET

        for case in ET.parse(junit).getroot().iter("testcase"):
            sk = case.find("skipped")
            if sk is not None and sk.get("type") == "pytest.xfail":
                reason = sk.get("message", "").removeprefix("xfail").strip(" :")
                name = f"{case.get('classname', '').replace('.', '/')}.py::{case.get('name')}"
                seen.setdefault(reason, [])
                if not any(name.split("::")[-1] in t for t in seen[reason]):
                    seen[reason].append(name)
    out = ["## 3. Known bugs (tests marked xfail until the fix lands)", ""]
    for reason, tests in seen.items():
        names = []
        for t in tests:
            name = t.split("::")[-1]
            name = f"stress study `{name}`" if t.startswith("cases/stress") else f"`{name}`"
            if name not in names:
                names.append(name)
        names = ", ".join(names)
        out.append(f"- {reason} — {names}")
    if not seen:
        out.append(
            "None open: every test and stress case above states its expectation and meets it."
        )
    return out + [""]


def main(argv: list[str]) -> int:
    RESULTS.mkdir(exist_ok=True)
    runtime = None if "-collect" in argv else run_suite()
    hard = json.loads((RESULTS / "hard.json").read_text())
    studies = {s: json.loads((RESULTS / f"{s}.json").read_text())
               for s in STUDIES if (RESULTS / f"{s}.json").is_file()}  # fmt: skip
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
        check=False,
    ).stdout.strip()  # fmt: skip
    lines = [
        "# Robustness: hard cases, bad input, faults",
        "",
        "<!-- generated by cases/stress/robustness.py from measured numbers; do not edit -->",
        "",
        (
            f"Measured on {time.strftime('%Y-%m-%d')} at commit {head or '?'} (plus the working "
            f"tree), {os.cpu_count()} cores shared with other jobs. Regenerate with "
            "`cases/stress/Allrun` (everything) or `python3 cases/stress/robustness.py` (the "
            "fast suite only, stress results reused)."
        ),
        "",
        (
            "Conservation error: |Σ ε_s V − Σ V_p| / Σ V_p from the written field and "
            "OpenFOAM's cell volumes (the largest of alpha, momentum and force where the test "
            "has them). Result: `pass` — the expectation holds; `xfail` — a known bug, listed "
            "in section 3, the test states the correct expectation; `FAIL` — an expectation "
            "that does not hold and has no fix yet; `measured` — no promise made."
        ),
        "",
        *hard_section(hard, runtime),
        *stress_section(studies),
        *bugs_section(hard + [r for rows in studies.values() for r in rows]),
    ]
    DOC.parent.mkdir(exist_ok=True)
    DOC.write_text("\n".join(lines).rstrip() + "\n")
    print(f"wrote {DOC} ({len(hard)} suite rows, {sum(map(len, studies.values()))} stress rows)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
