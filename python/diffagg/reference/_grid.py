"""Grids of the references: cell edges, Cartesian fields in blockMesh order, the error measure."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._exceptions import ConfigError, PathLike

Array = npt.NDArray[np.float64]
Edges = Sequence[npt.ArrayLike]
Boundary = Sequence[str]
SQRT2 = np.sqrt(2.0)
#: Gaussian tail beyond which images are dropped (in sigma): Phi(-12) ~ 2e-33
REACH = 12.0


# --------------------------------------------------------------------------------------------
# Grids
# --------------------------------------------------------------------------------------------


def uniform_edges(
    n: Sequence[int], lengths: Sequence[float], origin: Sequence[float] = (0, 0, 0)
) -> list[Array]:
    """Cell edges of a uniform box grid: three arrays of ``n[i] + 1`` coordinates."""
    return [origin[i] + np.linspace(0.0, lengths[i], int(n[i]) + 1) for i in range(3)]


def box_edges(case: PathLike, decimals: int = 12) -> list[Array]:
    """Cell edges of a one-block ``blockMesh`` box (also graded) from ``constant/polyMesh/points``.

    Parameters
    ----------
    case
        The case folder.
    decimals
        Coordinates are rounded to this many decimals relative to the box size before the
        distinct values are taken.

    Returns
    -------
    list of numpy.ndarray
        Sorted distinct point coordinates per axis.
    """
    from .._foamio import read_field_list

    points = read_field_list(Path(case) / "constant" / "polyMesh" / "points")
    scale = float(np.abs(points).max()) or 1.0
    return [np.unique(np.round(points[:, i] / scale, decimals)) * scale for i in range(3)]


def to_cells(field: npt.ArrayLike) -> Array:
    """Ravel an ``(nx, ny, nz)`` Cartesian field in ``blockMesh`` cell order (x fastest)."""
    return np.asarray(field, dtype=np.float64).ravel(order="F")


def check_boundary(boundary: Boundary | str) -> list[str]:
    kinds = [boundary] * 3 if isinstance(boundary, str) else list(boundary)
    if len(kinds) != 3 or any(k not in ("wall", "cyclic", "empty") for k in kinds):
        raise ConfigError(f"boundary must be wall/cyclic/empty per axis, got {boundary!r}")
    return kinds


def grid_volumes(edges: Edges) -> Array:
    dx = [np.diff(np.asarray(e, dtype=np.float64)) for e in edges]
    return dx[0][:, None, None] * dx[1][None, :, None] * dx[2][None, None, :]


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


def l2_error(
    field: npt.ArrayLike, reference: npt.ArrayLike, volumes: npt.ArrayLike | None = None
) -> float:
    """Relative volume-weighted L2 error ``||field - ref|| / ||ref||``.

    Parameters
    ----------
    field, reference
        Arrays of the same shape (cells, or ``(nx, ny, nz)``).
    volumes
        Cell volumes (same shape or broadcastable); uniform when omitted.
    """
    f = np.asarray(field, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    v = np.ones_like(r) if volumes is None else np.broadcast_to(volumes, r.shape)
    return float(np.sqrt(np.sum(v * (f - r) ** 2) / np.sum(v * r**2)))
