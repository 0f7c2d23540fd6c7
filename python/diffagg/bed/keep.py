"""``python3 -m diffagg.bed.keep RUN...``: keep what ``diffagg profiles`` reads of each written
time of bed runs in ``<time>/bedTime.npz`` (:func:`diffagg.bed.written.keep`), so that the time's
fields and particles can be dropped (Case 5's ``./checkpoint``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .._exceptions import DiffaggError
from .written import KEPT, keep


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python3 -m diffagg.bed.keep",
        description=(
            f"Keep what diffagg profiles reads of each written time of bed runs in "
            f"<time>/{KEPT}, so that the time's fields and particles can be dropped."
        ),
    )
    ap.add_argument("runs", nargs="+", type=Path, help="the run folders")
    ap.add_argument("--solid", help="the x cloud's name (default: lammpsCouplingDict's cloud)")
    a = ap.parse_args(argv)
    try:
        for run in a.runs:
            n = len(keep(run, a.solid))
            print(f"{run}: {n} written times kept in <time>/{KEPT}")
    except DiffaggError as exc:
        print(f"diffagg.bed.keep: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
