"""Clouds split with a decomposed case: which rank each particle goes to.

``diffusionAggregate -parallel`` reads ``processor<r>/<time>/lagrangian/<cloud>/`` on rank ``r``,
keeps the particles it locates in its own cells and hands the others to the rank the
tie-break gives them to, so the split only has to be close: each particle goes to the rank of
the cell whose centre is nearest (the ranks from ``decomposePar``'s ``cellProcAddressing``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._exceptions import ConfigError, PathLike
from ._foamio import read_field_list

__all__ = ["cell_ranks", "particle_ranks", "processor_count"]


def processor_count(case: PathLike) -> int:
    """The number of ``processor<r>`` folders of a case (0 if it is not decomposed)."""
    n = 0
    while (Path(case) / f"processor{n}").is_dir():
        n += 1
    return n


def cell_ranks(case: PathLike, nprocs: int) -> npt.NDArray[np.int64]:
    """The rank of each cell of the undecomposed mesh, from the case's decomposition.

    Raises
    ------
    ConfigError
        If the case is not decomposed for ``nprocs`` ranks.
    """
    case = Path(case)
    found = processor_count(case)
    if found != nprocs:
        raise ConfigError(
            f"case {case} is decomposed for {found} ranks, not {nprocs}: run decomposePar "
            f"with numberOfSubdomains {nprocs} first"
        )
    parts = []
    for rank in range(nprocs):
        path = case / f"processor{rank}" / "constant" / "polyMesh" / "cellProcAddressing"
        if not path.is_file():
            raise ConfigError(f"{path} is missing: run decomposePar first")
        parts.append(read_field_list(path).astype(np.int64))
    n_cells = sum(len(p) for p in parts)
    ranks = np.full(n_cells, -1, dtype=np.int64)
    for rank, cells in enumerate(parts):
        ranks[cells] = rank
    return ranks


def particle_ranks(
    case: PathLike, positions: npt.NDArray[np.float64], nprocs: int
) -> npt.NDArray[np.int64]:
    """The rank each particle is written to: that of the cell with the nearest centre."""
    from scipy.spatial import cKDTree

    from ._runner import cell_centres

    ranks = cell_ranks(case, nprocs)
    _, nearest = cKDTree(cell_centres(case)).query(positions)
    return ranks[nearest]
