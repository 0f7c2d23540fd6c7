"""The mesh's cell order: reported in the summary (``cellOrderBand``, the face addressing's
bandwidth over the cell count) and warned about when the cells come in no order, which makes
every matrix product of the smoothing miss the cache; the smoothed field itself does not depend
on the order (the same cells, renumbered: the same values to round-off)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import diffagg
from diffagg._runner import run_application

from ._helpers import ALPHA, random_particles

DP = 1e-3


def _renumber(case: Path, method: str) -> None:
    (case / "system" / "renumberMeshDict").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object renumberMeshDict; }\n"
        f"method {method};\nwriteMaps false;\nsortCoupledFaceCells false;\nrenumberCellZones false;\n"
    )
    run_application(case, "renumberMesh", ["-overwrite", "-dict", "system/renumberMeshDict"])


def _aggregate(case: Path) -> tuple[dict, np.ndarray, np.ndarray]:
    summary = diffagg.run_aggregate(case)
    # the same cells in another order: matched by their centres (to well above round-off)
    centres = np.round(diffagg.cell_centres(case), 9)
    order = np.lexsort(centres.T)
    alpha = diffagg.read_field(case, "0", ALPHA)
    return summary, alpha[order], centres[order]


def test_cells_in_no_order_are_reported_and_do_not_change_the_field(tmp_path: Path) -> None:
    case = tmp_path / "tet"
    diffagg.tet_mesh(case, lengths=(0.01, 0.01, 0.01), cell_size=0.0012)
    p = random_particles(200, 0.001, 0.009, DP, seed=3)
    diffagg.write_cloud(case, p["positions"], p["diameters"])
    diffagg.write_aggregate_dict(case, bandwidth=3)

    _renumber(case, "random")
    shuffled, a, xa = _aggregate(case)
    log = (case / "log.diffusionAggregate").read_text()
    assert shuffled["nCells"] > 2000 and shuffled["cellOrderBand"] > 0.5
    assert "The mesh's cells are in no order" in log and "renumberMesh -overwrite" in log

    _renumber(case, "CuthillMcKee")
    ordered, b, xb = _aggregate(case)
    log = (case / "log.diffusionAggregate").read_text()
    assert ordered["cellOrderBand"] < 0.1
    assert "in no order" not in log
    assert np.array_equal(xa, xb)
    assert np.abs(a - b).max() <= 1e-10 * a.max()
