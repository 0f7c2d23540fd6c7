"""Pieces of synthetic bed runs for the tests of ``diffagg.bed``: a blockMesh box's points."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from diffagg._foamio import write_field_list


def box_points(
    run: Path, lo: Sequence[float], hi: Sequence[float], cells: Sequence[int]
) -> np.ndarray:
    """Write ``constant/polyMesh/points`` of a one-block box of ``cells`` hexahedra from
    ``lo`` to ``hi``, numbered as blockMesh numbers them (x fastest, then y, then z); return
    the cell edges along each axis."""
    edges = [np.linspace(a, b, n + 1) for a, b, n in zip(lo, hi, cells)]
    grid = np.stack(np.meshgrid(*edges, indexing="ij"), axis=-1)
    points = grid.transpose(2, 1, 0, 3).reshape(-1, 3)
    path = run / "constant" / "polyMesh" / "points"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_field_list(path, points, "vectorField", "points", binary=False)
    return edges
