"""The tables ``diffagg profiles`` writes, read back: to merge a study's runs that end at
different times or on different machines (``--merge``: the rows of the runs already in the
tables kept, those of the runs read now replacing theirs) and to draw the profile and spectrum
figures of all of them from the tables."""

from __future__ import annotations

import csv
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .._exceptions import ReadError

__all__ = ["TABLES", "merged", "table_runs"]

#: the tables, one row or more per run, the run's name first
TABLES = ("profiles.csv", "profiles-se.csv", "summary.csv", "spectra.csv")


def merged(existing: Path, new_text: str, names: set[str]) -> str:
    """``new_text`` (a table, its header first) after the rows of the table ``existing`` whose
    run is not in ``names``; ``new_text`` alone if there is no ``existing``. A table written
    before columns were added at the end has its rows padded with nan; one whose columns
    differ otherwise is an error naming it."""
    if not existing.is_file():
        return new_text
    old = existing.read_text().splitlines(keepends=True)
    new = new_text.splitlines(keepends=True)
    old_columns = next(csv.reader(old[:1]), [])
    new_columns = next(csv.reader(new[:1]))
    if not old_columns or old_columns != new_columns[: len(old_columns)]:
        raise ReadError(existing, "its columns are not those diffagg profiles writes: not merged")
    pad = ",nan" * (len(new_columns) - len(old_columns))
    kept = [
        line.rstrip("\n") + pad + "\n"
        for line in old[1:]
        if next(csv.reader([line]))[0] not in names
    ]
    return "".join([new[0], *kept, *new[1:]])


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of one of the tables (a CSV with a header line); ReadError if it is missing."""
    if not path.is_file():
        raise ReadError(path, "missing: the tables of diffagg profiles")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def table_runs(folder: Path) -> list[dict[str, Any]]:
    """The runs of the tables in ``folder`` with what the profile and spectrum figures draw:
    name, method, U0, dx_dp, b_dp, x, the heights, voidage and velocity ``[height, x]`` with
    their standard errors, and the spectrum (``stats``: f, P)."""
    value = defaultdict(list)
    se = {}
    for r in read_rows(folder / "profiles-se.csv"):
        se[(r["run"], r["quantity"], r["y_m"], r["x_m"])] = float(r["value"])
    heads: dict[str, dict[str, str]] = {}
    for r in read_rows(folder / "profiles.csv"):
        heads.setdefault(r["run"], r)
        value[(r["run"], r["quantity"])].append(r)
    spectra = defaultdict(list)
    for r in read_rows(folder / "spectra.csv"):
        spectra[r["run"]].append((float(r["f_Hz"]), float(r["power"])))
    out = []
    for name, head in heads.items():
        run: dict[str, Any] = {
            "name": name,
            "method": head["method"],
            "U0": float(head["U0"]),
            "dx_dp": float(head["dx_dp"]),
            "b_dp": float(head["b_dp"]),
        }
        for quantity, key in (("voidage", "voidage"), ("particleVelocityY", "velocity")):
            rows = value[(name, quantity)]
            heights = list(dict.fromkeys(r["y_m"] for r in rows))
            grid = [[r for r in rows if r["y_m"] == y] for y in heights]
            run[f"{key}_heights"] = tuple(float(y) for y in heights)
            run[key] = np.array([[float(r["value"]) for r in g] for g in grid])
            run["se_" + key] = np.array(
                [[se.get((name, quantity, r["y_m"], r["x_m"]), np.nan) for r in g] for g in grid]
            )
            if grid:
                run["x"] = np.array([float(r["x_m"]) for r in grid[0]])
        f, P = (np.array(v) for v in zip(*spectra[name])) if spectra[name] else (np.empty(0),) * 2
        run["stats"] = {"f": f, "P": P}
        out.append(run)
    return out
