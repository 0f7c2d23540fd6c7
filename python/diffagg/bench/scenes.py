"""The benchmark scenes: box and tet meshes with their clouds (:class:`diffagg.Scene`), and the
exact references computed for them."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._case import prepare_case
from .._cloud import Cloud, write_cloud
from .._clouds import random_cloud
from .._meshes import box_mesh, tet_mesh
from .._scenes import Scene
from ..reference import exact_box_reference, exact_tet_reference
from ._config import ALPHA_MEAN, D_P, F_MEAN, F_SCALE, SEED, U_MEAN, U_SCALE

if TYPE_CHECKING:
    from ._config import Array

__all__ = ["Scene", "box_cells", "build_box", "build_tet", "exact_reference"]


def box_cells(scene: Scene) -> int:
    """Cells per axis of a benchmark box (``dx = d_p``)."""
    return round(float(scene.lengths[0]) / scene.cell_size)


def exact_reference(scene: Scene, bandwidth_rel: float, n_comp: int) -> Array:
    """``(n_cells, n_comp)`` exact densities for ``b = bandwidth_rel d_p`` (one component on
    the tet mesh)."""
    b = bandwidth_rel * D_P
    if scene.mesh == "box":
        length = float(scene.lengths[0])
        return exact_box_reference(
            scene.cloud.positions, scene.weights(n_comp), b, box_cells(scene), length
        )
    length = float(scene.lengths[0])
    avg, _ = exact_tet_reference(
        scene.case, scene.cloud.positions, scene.weights(1), b, length, D_P
    )
    return avg[:, None]


def _cloud(n: int, length: float) -> Cloud:
    box = ((0.0, 0.0, 0.0), (length,) * 3)
    n_particles = round(ALPHA_MEAN * length**3 / (np.pi / 6 * D_P**3))
    positions, diameters = random_cloud(n_particles, box, D_P, seed=SEED + n)
    rng = np.random.default_rng(SEED + 1000 + n)
    velocities = U_MEAN + U_SCALE * rng.normal(size=(n_particles, 3))
    forces = F_MEAN + F_SCALE * rng.normal(size=(n_particles, 3))
    return Cloud(positions, diameters, velocities, forces)


def _domain(length: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    return (0.0, 0.0, 0.0), (length, length, length)


def build_box(work: Path, n: int) -> Scene:
    """A ``n^3`` box with walls, ``dx = d_p``, and its cloud (built once, reused if present)."""
    case = work / f"box{n}"
    length = n * D_P
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        prepare_case(case, laplacian="Gauss linear uncorrected")
        box_mesh(case, (n, n, n), (length,) * 3, patches="wall")
    cloud = _cloud(n, length)
    write_cloud(case, cloud.positions, cloud.diameters, cloud.velocities, cloud.forces, binary=True)
    scene = Scene(case, "box", "random", cloud, D_P, _domain(length), volumes=np.full(n**3, D_P**3))
    scene.n_internal_faces  # noqa: B018 -- read while the build is timed
    scene.build_time = time.perf_counter() - start
    return scene


def build_tet(work: Path, cells: float) -> Scene:
    """A tetrahedral cube of about ``cells`` cells, mean cell volume ``d_p^3``, and its cloud."""
    length = round(cells ** (1 / 3)) * D_P
    # gmsh's Delaunay gives ~4.6 tetrahedra per cell_size^3
    cell_size = length / (cells / 4.6) ** (1 / 3)
    case = work / f"tet{int(cells)}"
    start = time.perf_counter()
    if not (case / "constant" / "polyMesh" / "owner").is_file():
        prepare_case(case, laplacian="Gauss linear uncorrected")
        tet_mesh(case, (length,) * 3, cell_size=cell_size, check=False)
    cloud = _cloud(int(cells), length)
    write_cloud(case, cloud.positions, cloud.diameters, cloud.velocities, cloud.forces, binary=True)
    scene = Scene(case, "tet", "random", cloud, cell_size, _domain(length), name="tet")
    scene.cell_volumes  # noqa: B018 -- read while the build is timed
    scene.n_internal_faces  # noqa: B018
    scene.build_time = time.perf_counter() - start
    return scene
