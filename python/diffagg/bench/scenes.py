"""The benchmark scenes: box and tet meshes with their clouds, the exact references cached."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._case import (
    write_control_dict,
    write_fv_schemes,
    write_fv_solution,
)
from .._cloud import write_cloud
from .._foamio import read_field_list
from .._runner import cell_volumes
from .._scenes import box_mesh, random_cloud, tet_mesh
from ..reference import exact_box_reference, exact_tet_reference
from ._config import ALPHA_MEAN, D_P, F_MEAN, F_SCALE, SEED, U_MEAN, U_SCALE

if TYPE_CHECKING:
    from ._config import Array


@dataclasses.dataclass
class Scene:
    """A case with its cloud in memory and the exact references computed for it (cached)."""

    name: str
    kind: str  # "box" or "tet"
    case: Path
    length: float
    n: int  # cells per axis (box) or 0
    positions: Array
    diameters: Array
    velocities: Array
    forces: Array
    volumes: Array
    n_internal_faces: int
    build_time: float
    references: dict[tuple[float, int], Array] = dataclasses.field(default_factory=dict)
    reference_time: float = 0.0
    decomposed: int = 0

    @property
    def n_cells(self) -> int:
        return int(self.volumes.size)

    @property
    def n_particles(self) -> int:
        return int(self.diameters.size)

    @property
    def faces_per_cell(self) -> float:
        return self.n_internal_faces / self.n_cells

    def weights(self, n_comp: int) -> Array:
        """Seeded amounts: ``V_p`` (eps), ``V_p u`` (eps u_s), ``-f`` (F, on the fluid)."""
        vp = np.pi / 6 * self.diameters**3
        cols = [vp[:, None]]
        if n_comp > 1:
            cols += [vp[:, None] * self.velocities, -self.forces]
        return np.hstack(cols)

    def reference(self, bandwidth_rel: float, n_comp: int) -> Array:
        """``(n_cells, n_comp)`` exact densities for ``b = bandwidth_rel d_p`` (cached)."""
        for (b, c), ref in self.references.items():
            if b == bandwidth_rel and c >= n_comp:
                return ref[:, :n_comp]
        start = time.perf_counter()
        b = bandwidth_rel * D_P
        if self.kind == "box":
            ref = exact_box_reference(self.positions, self.weights(n_comp), b, self.n, self.length)
        else:
            avg, _ = exact_tet_reference(
                self.case, self.positions, self.weights(1), b, self.length, D_P
            )
            ref = avg[:, None]
        self.reference_time += time.perf_counter() - start
        self.references[(bandwidth_rel, ref.shape[1])] = ref
        return ref


def _cloud_arrays(n: int, length: float) -> tuple[Array, Array, Array, Array]:
    box = ((0.0, 0.0, 0.0), (length,) * 3)
    n_particles = round(ALPHA_MEAN * length**3 / (np.pi / 6 * D_P**3))
    positions, diameters = random_cloud(n_particles, box, D_P, seed=SEED + n)
    rng = np.random.default_rng(SEED + 1000 + n)
    velocities = U_MEAN + U_SCALE * rng.normal(size=(n_particles, 3))
    forces = F_MEAN + F_SCALE * rng.normal(size=(n_particles, 3))
    return positions, diameters, velocities, forces


def _prepare(case: Path) -> None:
    (case / "system").mkdir(parents=True, exist_ok=True)
    write_control_dict(case, binary=True)
    write_fv_schemes(case, laplacian="Gauss linear uncorrected")
    write_fv_solution(case)


def _n_internal_faces(case: Path) -> int:
    return int(read_field_list(case / "constant" / "polyMesh" / "neighbour").size)


def build_box(work: Path, n: int) -> Scene:
    """A ``n^3`` box with walls, ``dx = d_p``, and its cloud (built once, reused if present)."""
    case = work / f"box{n}"
    length = n * D_P
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        _prepare(case)
        box_mesh(case, (n, n, n), (length,) * 3, patches="wall")
    positions, diameters, velocities, forces = _cloud_arrays(n, length)
    write_cloud(case, positions, diameters, velocities, forces, binary=True)
    volumes = np.full(n**3, D_P**3)
    return Scene(
        f"box{n}",
        "box",
        case,
        length,
        n,
        positions,
        diameters,
        velocities,
        forces,
        volumes,
        _n_internal_faces(case),
        time.perf_counter() - start,
    )


def build_tet(work: Path, cells: float) -> Scene:
    """A tetrahedral cube of about ``cells`` cells, mean cell volume ``d_p^3``, and its cloud."""
    length = round(cells ** (1 / 3)) * D_P
    # gmsh's Delaunay gives ~4.6 tetrahedra per cell_size^3
    cell_size = length / (cells / 4.6) ** (1 / 3)
    case = work / f"tet{int(cells)}"
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        _prepare(case)
        tet_mesh(case, (length,) * 3, cell_size=cell_size, check=False)
    positions, diameters, velocities, forces = _cloud_arrays(int(cells), length)
    write_cloud(case, positions, diameters, velocities, forces, binary=True)
    volumes = cell_volumes(case)
    return Scene(
        "tet",
        "tet",
        case,
        length,
        0,
        positions,
        diameters,
        velocities,
        forces,
        volumes,
        _n_internal_faces(case),
        time.perf_counter() - start,
    )
