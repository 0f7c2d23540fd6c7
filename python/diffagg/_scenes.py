"""Scenes: a mesh of :data:`MESHES` and a cloud of :data:`CLOUDS` in a case ready for
``diffusionAggregate`` (:func:`make_scene`), and :class:`Scene`, the case with its cloud in
memory that the tests, the demo and the benchmark use.

The builders are in :mod:`diffagg._meshes` and :mod:`diffagg._clouds` (re-exported here).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._case import prepare_case, write_aggregate_dict
from ._cloud import Cloud, write_cloud
from ._clouds import (
    CLOUDS,
    CloudRequest,
    VectorFunction,
    clustered_cloud,
    diameter_distribution,
    lattice_cloud,
    particle_vectors,
    plug_cloud,
    polydisperse_cloud,
    random_cloud,
    wall_cloud,
)
from ._exceptions import ConfigError, PathLike
from ._meshes import (
    MESHES,
    MeshRequest,
    Patches,
    box_mesh,
    check_mesh,
    grading_for_aspect,
    mesh_cell_count,
    poly_dual_mesh,
    tet_mesh,
    triangle_prism_mesh,
)
from ._settings import AggregateSettings

__all__ = [
    "CLOUDS",
    "MESHES",
    "Scene",
    "box_mesh",
    "check_mesh",
    "clustered_cloud",
    "diameter_distribution",
    "grading_for_aspect",
    "lattice_cloud",
    "make_scene",
    "mesh_cell_count",
    "particle_vectors",
    "plug_cloud",
    "poly_dual_mesh",
    "polydisperse_cloud",
    "random_cloud",
    "tet_mesh",
    "triangle_prism_mesh",
    "wall_cloud",
]

Array = npt.NDArray[np.float64]


@dataclass
class Scene:
    """A case with its cloud in memory (made by :func:`make_scene` or the benchmark).

    Attributes
    ----------
    case
        The case folder.
    mesh, cloud_kind
        The kinds used (keys of :data:`MESHES`, :data:`CLOUDS`).
    cloud
        The particles written to ``0/lagrangian/particles`` (with velocities and forces).
    cell_size
        The nominal cell size (m).
    domain
        ``(lowest corner, highest corner)`` of the meshed box.
    name
        What reports call it (default: the case folder's name).
    build_time
        Seconds it took to build.
    volumes
        The cell volumes if known exactly (a uniform box); else read from the mesh on first use
        (:attr:`cell_volumes`).
    """

    case: Path
    mesh: str
    cloud_kind: str
    cloud: Cloud
    cell_size: float
    domain: tuple[tuple[float, float, float], tuple[float, float, float]]
    name: str = ""
    build_time: float = 0.0
    volumes: Array | None = None

    def __post_init__(self) -> None:
        if not self.name:
            self.name = self.case.name

    @property
    def cell_volumes(self) -> Array:
        """The cell volumes (``volumes``, or OpenFOAM's, read once)."""
        if self.volumes is None:
            from ._runner import cell_volumes

            self.volumes = cell_volumes(self.case)
        return self.volumes

    @property
    def lengths(self) -> Array:
        """The domain's size per axis."""
        return np.subtract(self.domain[1], self.domain[0])

    @property
    def n_cells(self) -> int:
        return int(self.cell_volumes.size)

    @property
    def n_particles(self) -> int:
        return len(self.cloud)

    @functools.cached_property
    def n_internal_faces(self) -> int:
        from ._foamio import read_list_length

        return read_list_length(self.case / "constant" / "polyMesh" / "neighbour")

    @property
    def faces_per_cell(self) -> float:
        """Internal faces per cell (3 on a large hex box)."""
        return self.n_internal_faces / self.n_cells

    def weights(self, n_comp: int) -> Array:
        """The amounts seeded per particle: ``V_p`` (alpha); with ``n_comp > 1`` also
        ``V_p u_p`` (alpha U) and ``-f_p`` (F, the reaction on the fluid)."""
        vp = self.cloud.volumes
        cols = [vp[:, None]]
        if n_comp > 1:
            if self.cloud.velocities is None or self.cloud.forces is None:
                raise ConfigError(f"scene {self.name}: its cloud has no velocities or forces")
            cols += [vp[:, None] * self.cloud.velocities, -self.cloud.forces]
        return np.hstack(cols)


def _default_velocity(length: float) -> VectorFunction:
    def velocity(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        k = 2 * np.pi / length
        return (
            np.column_stack(
                [np.sin(k * x[:, 1]), np.cos(k * x[:, 0]), 0.5 * np.sin(k * (x[:, 0] + x[:, 2]))]
            )
            * 0.1
        )

    return velocity


def _default_force(length: float) -> VectorFunction:
    def force(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.column_stack(
            [1e-6 * x[:, 2] / length, -1e-6 * x[:, 0] / length, np.full(len(x), -1e-6)]
        )

    return force


def make_scene(
    case: PathLike,
    mesh: str = "box",
    cloud: str = "random",
    cells: int | Sequence[int] = 10,
    length: float | Sequence[float] = 0.01,
    d: float | None = None,
    fraction: float = 0.1,
    per_cell: int | Sequence[int] = 1,
    aspect: float = 100.0,
    seed: int = 1,
    velocity: VectorFunction | npt.ArrayLike | None | str = "default",
    force: VectorFunction | npt.ArrayLike | None | str = "default",
    bandwidth: float = 3.0,
    check: bool = True,
    patches: Patches = "wall",
    **aggregate: Any,
) -> Scene:
    """Make a case ready for ``diffusionAggregate``: a mesh, a cloud, and the dictionaries.

    Parameters
    ----------
    case
        The case folder (created).
    mesh
        A key of :data:`MESHES`.
    cloud
        A key of :data:`CLOUDS`.
    cells
        Cells per direction, or three counts (``box``, ``cyclic``, ``tet``); the gmsh meshes use
        the smallest ``length / cells`` as cell size.
    length
        Side of the (cubic, square, or 1D) domain (m), or three lengths (``box``, ``cyclic``,
        ``tet``); thin directions are one cell thick.
    d
        Particle diameter (m); default one cell size (2.5 for ``large``, the median for
        ``polydisperse``).
    fraction
        Mean solid volume fraction of the random kinds.
    per_cell
        Particles per cell of ``lattice``.
    aspect
        Aspect ratio of the thinnest cell of ``graded``.
    seed
        Random seed.
    velocity, force
        ``f(positions) -> (N, 3)``, a constant, ``None`` (not written), or ``"default"`` (smooth
        position-dependent fields).
    bandwidth
        ``bandwidth`` (relative) of the ``diffusionAggregateDict``.
    check
        Run ``checkMesh`` (raises :class:`diffagg.FoamError` if the mesh fails).
    patches
        ``box``: ``"wall"`` or ``"cyclic"``, or one per axis (e.g. ``("wall", "wall", "cyclic")``).
    **aggregate
        Further ``diffusionAggregateDict`` entries.

    Returns
    -------
    Scene
        The case and its cloud.
    """
    if mesh not in MESHES:
        raise ConfigError(f"unknown mesh kind {mesh!r} (one of: {', '.join(MESHES)})")
    if cloud not in CLOUDS:
        raise ConfigError(f"unknown cloud kind {cloud!r} (one of: {', '.join(CLOUDS)})")
    kind = MESHES[mesh]
    counts = [int(c) for c in np.broadcast_to(np.asarray(cells), 3)] if np.ndim(cells) < 2 else []
    sizes = [float(v) for v in np.broadcast_to(np.asarray(length, dtype=float), 3)]
    if np.size(cells) not in (1, 3) or np.size(length) not in (1, 3):
        raise ConfigError(
            f"make_scene: cells and length are one value or three ({cells}, {length})"
        )
    if min(counts) < 1 or min(sizes) <= 0:
        raise ConfigError(f"make_scene: cells must be >= 1 and length > 0 ({cells}, {length})")
    if (len(set(counts)) > 1 or len(set(sizes)) > 1) and not kind.per_axis:
        allowed = ", ".join(k for k, v in MESHES.items() if v.per_axis)
        raise ConfigError(
            f"make_scene: per-axis cells and lengths are for the {allowed} meshes, not {mesh!r}"
        )
    if patches != "wall" and not kind.patches:
        raise ConfigError(f"make_scene: patches are chosen for the box mesh, not {mesh!r}")
    case = Path(case)
    dx = min(s / c for s, c in zip(sizes, counts))
    side = max(sizes)
    request = MeshRequest(counts, sizes, dx, aspect, patches, check)
    wall = kind.build(case, request)
    lo, hi = np.zeros(3), np.array(request.sizes, dtype=np.float64)
    volume = float(np.prod(hi - lo))
    dp = d if d is not None else CLOUDS[cloud].diameter_cells * dx
    dp_eff = min(dp, *(hi - lo))
    n = max(1, round(fraction * volume / (np.pi * dp_eff**3 / 6)))
    positions, diameters = CLOUDS[cloud].build(
        CloudRequest(
            case,
            request.counts,
            request.sizes,
            lo,
            hi,
            dp,
            n,
            per_cell,
            seed,
            wall,
            kind.structured,
        )
    )
    vel = _default_velocity(side) if isinstance(velocity, str) else velocity
    frc = _default_force(side) if isinstance(force, str) else force
    velocities = particle_vectors(positions, vel)
    forces = particle_vectors(positions, frc)
    prepare_case(case, laplacian="Gauss linear uncorrected")
    write_cloud(case, positions, diameters, velocities, forces)
    outputs = (
        ["alpha"]
        + (["U"] if velocities is not None else [])
        + (["F"] if forces is not None else [])
    )
    settings = AggregateSettings(
        cloud="particles",
        outputs=outputs,
        bandwidth=bandwidth,
        smoothing="implicitEuler",
        coeffs={"implicitEuler": {"nSteps": 4}},
        laplacian="Gauss linear uncorrected",
        solver={"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-13, "relTol": 0},
        # cells below alphaMin get U = 0; a tiny value keeps all momentum in alpha U
        alphaMin=1e-300,
    )
    write_aggregate_dict(case, settings.replace(**aggregate))
    return Scene(
        case,
        mesh,
        cloud,
        Cloud(positions, diameters, velocities, forces),
        dx,
        (tuple(lo.tolist()), tuple(hi.tolist())),  # type: ignore[arg-type]
    )
