"""``python3 -m diffagg.bench``: the command line."""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from .._exceptions import DiffaggError
from .report import markdown_table, targets_table, write_docs
from .run import report_from_state, run


def main(argv: Sequence[str] | None = None) -> int:
    """``python3 -m diffagg.bench [--quick] [--out DIR] [--work DIR] [--np N] [--repeat K]``."""
    parser = argparse.ArgumentParser(prog="diffagg bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="box32/box64 subset (≤ 3 min)")
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder of benchmarks.md and the figure (default ./diffagg-bench)",
    )
    parser.add_argument(
        "--work", type=Path, default=None, help="scratch folder (kept; scenes are reused)"
    )
    parser.add_argument("--np", type=int, default=2, help="ranks of the parallel row (default 2)")
    parser.add_argument(
        "--repeat", type=int, default=1, help="repeats of the small-scene runs (best kept)"
    )
    parser.add_argument(
        "--tet-cells", type=float, default=1e6, help="cells of the tet scene (full set)"
    )
    parser.add_argument("--no-docs", action="store_true", help="print only; write no docs")
    parser.add_argument(
        "--docs", action="store_true", help="regenerate the checkout's docs/ (developers)"
    )
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="do not measure: rewrite the report from the state saved in --work by the last run",
    )
    args = parser.parse_args(argv)
    if (
        os.environ.get("OPENBLAS_NUM_THREADS") is None
        and os.environ.get("DIFFAGG_BENCH_CHILD") is None
    ):
        # one BLAS thread: on a shared machine threads fight; re-run with the variables set
        env = dict(
            os.environ,
            OPENBLAS_NUM_THREADS="1",
            OMP_NUM_THREADS="1",
            MKL_NUM_THREADS="1",
            DIFFAGG_BENCH_CHILD="1",
        )
        cmd = [sys.executable, "-m", "diffagg.bench", *(argv if argv is not None else sys.argv[1:])]
        return subprocess.call(cmd, env=env)
    if args.docs and args.out is not None:
        parser.error("--docs writes the checkout's docs/: give --docs or --out, not both")
    keep = args.work is not None
    if args.report_only and not keep:
        parser.error("--report-only needs --work (the folder of the run to report)")
    try:
        result = report_from_state(args.work) if args.report_only else run(args)
        result["regenerated"] = bool(args.report_only)
    except DiffaggError as exc:
        print(f"diffagg bench: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    finally:
        pass
    print()
    print(markdown_table(result["rows"]))
    print()
    print(targets_table(result["targets"]))
    if not args.no_docs:
        docs = Path(__file__).resolve().parents[3] / "docs"
        out = docs if args.docs else (args.out or Path("diffagg-bench"))
        command = "python3 -m diffagg.bench" + (" --quick" if result["quick"] else "")
        path = write_docs(result, out, command)
        print(f"\nwrote {path} and {out / 'benchmarks-pareto.png'}")
    if not keep:
        shutil.rmtree(result["work"], ignore_errors=True)
    return 0
