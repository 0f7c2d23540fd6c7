"""Item 9: particles exactly on vertices, edges, faces, walls, cyclic and processor patches;
translation invariance on a cyclic box.

The box is 1 m with 8 cells per side, so every grid coordinate k/8 (and every k/64) is exact
in binary: "on a face" means exactly on it. The host cell of every particle is predicted here
from the README's ownership rule (nudge 1e-9 of the diagonal along a fixed generic direction,
then the other sign patterns) and the PCM field must match that prediction exactly; the
smoothed field must not depend on the decomposition.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg._foamio import read_poly_mesh

from ._hard import (
    ALPHA,
    Box,
    F,
    U,
    aggregate_dict,
    conservation,
    rel_diff,
    tight_solver,
)

N = 8
D_P = 0.1


def _on_grid(n: int, seed: int, upper: bool) -> np.ndarray:
    """Vertices, edge points, face points; on the boundary planes too (upper: also x = 1)."""
    rng = np.random.default_rng(seed)
    top = N + 1 if upper else N
    grid = lambda k: rng.integers(0, top, size=(k, 3)) / N
    free = lambda k: rng.uniform(0, 1, size=(k, 3))
    vertices = grid(n)
    edges, faces = free(n), free(n)
    edges[:, :2] = grid(n)[:, :2]
    faces[:, 0] = grid(n)[:, 0]
    corners = np.array([[0, 0, 0], [1, 1, 1], [1, 0, 0], [0, 1, 1], [0.5, 0.5, 0.5]], float)
    mid = np.column_stack([np.full(n, 0.5), free(n)[:, 1:]])  # the processor plane x = 1/2
    axis = np.column_stack([np.full(n, 0.5), np.full(n, 0.5), free(n)[:, 2]])  # proc edge
    mixed = rng.permuted(np.vstack([edges, faces]), axis=1)  # grid coordinates on any axis
    return np.vstack([vertices, mixed, mid, axis, corners if upper else corners[[0, 4]]])


def _cloud(x: np.ndarray, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "positions": x,
        "diameters": np.full(len(x), D_P),
        "velocities": rng.normal(size=x.shape),
        "forces": rng.normal(size=x.shape),
    }


@pytest.mark.parametrize("patches", ["wall", "cyclic"])
def test_particles_on_grid_entities_owned_by_the_documented_rule(tmp_path, record, patches) -> None:
    """Particles on vertices, edges and faces (walls, box corners, cyclic patches, the x = 1/2
    processor plane) are all located, and PCM puts each into exactly the cell the README's
    nudge rule names (computed independently here)."""
    cyclic = patches == "cyclic"
    box = Box((N, N, N), (1.0, 1.0, 1.0), cyclic=(cyclic,) * 3)
    case = box.mesh(tmp_path / patches)
    x = _on_grid(60, seed=1, upper=not cyclic)
    p = _cloud(x, 2)
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, bandwidth=3, smoothing="none", outputs=["alpha"])
    s = diffagg.run_aggregate(case)
    pcm = diffagg.read_field(case, "0", ALPHA)
    expected = box.pcm(x, np.pi / 6 * p["diameters"] ** 3)
    dev = rel_diff(pcm, expected)
    record(f"{len(x)} particles on vertices/edges/faces, {patches} box, PCM", alpha_min=pcm.min(),
           alpha_max=pcm.max(), conservation=conservation(case, p)["alpha"],
           deviationFromRule=dev)  # fmt: skip
    assert s["particles"]["located"] == len(x) and s["particles"]["dropped"] == 0
    assert dev <= 1e-14


def _pcm_by_search(case: Path, n: int, nprocs: int) -> dict[str, np.ndarray]:
    """PCM alpha with cellSearch auto (asserted to find the lattice) and octree, every one of
    the n particles located."""
    fields = {}
    for search in ("auto", "octree"):
        aggregate_dict(case, bandwidth=3, smoothing="none", outputs=["alpha"], cellSearch=search)
        s = diffagg.run_aggregate(case, nprocs=nprocs)
        assert s["particles"]["search"] == ("lattice" if search == "auto" else "octree")
        assert s["particles"]["located"] == n
        fields[search] = diffagg.read_field(case, "0", ALPHA)
    return fields


@pytest.mark.parametrize("nprocs, method", [(1, None), (2, "simple"), (2, "manual")])
def test_lattice_search_owns_like_the_octree(tmp_path, nprocs, method) -> None:
    """On a box mesh the particles are located by lattice arithmetic (summary: search
    lattice); with 'cellSearch octree' by the octree. Particles on vertices, edges, faces
    and walls get the same owner cells either way: serial, split in x, and on a random
    cell-to-rank map (holes in each rank's lattice)."""
    box = Box((N, N, N), (1.0, 1.0, 1.0))
    case = box.mesh(tmp_path / "box")
    x = np.vstack(
        [_on_grid(60, seed=5, upper=True), np.random.default_rng(5).uniform(0, 1, (40, 3))]
    )
    p = _cloud(x, 2)
    diffagg.write_cloud(case, **p)
    if method is not None:
        cells = np.random.default_rng(6).integers(0, nprocs, box.n_cells)
        diffagg.write_decompose_par_dict(case, nprocs, method, divisions=(2, 1, 1),
                                         cell_decomposition=cells if method == "manual" else None)  # fmt: skip
    fields = _pcm_by_search(case, len(x), nprocs)
    assert np.array_equal(fields["auto"], fields["octree"])
    assert rel_diff(fields["auto"], box.pcm(x, np.pi / 6 * p["diameters"] ** 3)) <= 1e-14


@pytest.mark.parametrize("nprocs", [1, 2])
def test_lattice_search_on_a_mesh_written_to_six_digits(tmp_path, nprocs) -> None:
    """A blockMesh box written with writePrecision 6: its cell widths differ in the last digits,
    so the lattice is found from each axis's planes (summary: search lattice) instead of one
    cell size. Particles on its vertices, edges and faces (the planes as written) and at random
    get the same owner cells as with the octree, serial and split in x."""
    case = tmp_path / "box"
    lengths = (0.044, 0.0312, 0.01)
    diffagg.box_mesh(case, n=(23, 14, 6), lengths=lengths, write_digits=6)
    points = read_poly_mesh(case)[0]
    planes = [np.unique(points[:, d]) for d in range(3)]
    widths = np.diff(planes[0])
    assert widths.max() - widths.min() > 1e-9 * widths.mean()
    rng = np.random.default_rng(9)
    x = rng.uniform(0, 1, (120, 3)) * lengths
    for d in range(3):  # a third of them on a plane of each axis
        pick = rng.integers(0, 120, 40)
        x[pick, d] = rng.choice(planes[d], 40)
    p = _cloud(x, 3)
    p["diameters"] = np.full(len(x), 5e-4)
    diffagg.write_cloud(case, **p)
    if nprocs > 1:
        diffagg.write_decompose_par_dict(case, nprocs, "simple", divisions=(2, 1, 1))
    fields = _pcm_by_search(case, len(x), nprocs)
    assert np.array_equal(fields["auto"], fields["octree"])


def test_particles_on_processor_faces_edges_vertices(tmp_path, record) -> None:
    """Particles on processor faces, edges and vertices (4 ranks, hierarchical 2 x 2 x 1,
    meeting at the axis x = y = 1/2): every field equal to serial to 1e-10, conservative to
    1e-12. (Random cell-by-cell scatter on 2 ranks: tests/openfoam/test_aggregate.py.)"""
    method, nprocs = "hierarchical", 4
    box = Box((N, N, N), (1.0, 1.0, 1.0))
    serial = box.mesh(tmp_path / "serial")
    p = _cloud(_on_grid(60, seed=3, upper=True), 4)
    diffagg.write_cloud(serial, **p)
    aggregate_dict(serial, bandwidth=3, solver=tight_solver())
    diffagg.run_aggregate(serial)

    par = tmp_path / "parallel"
    shutil.copytree(serial / "constant", par / "constant")
    shutil.copytree(serial / "system", par / "system")
    diffagg.write_cloud(par, **p)
    diffagg.write_decompose_par_dict(par, nprocs, method, divisions=(2, 2, 1))
    s = diffagg.run_aggregate(par, nprocs=nprocs)
    diffs = {f: rel_diff(diffagg.read_field(par, "0", f), diffagg.read_field(serial, "0", f))
             for f in (ALPHA, U, F)}  # fmt: skip
    errs = conservation(par, p)
    a = diffagg.read_field(par, "0", ALPHA)
    record(f"particles on processor patches, {method} {nprocs} ranks",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           serialParallel=max(diffs.values()))  # fmt: skip
    assert s["particles"]["located"] == len(p["diameters"])
    assert max(diffs.values()) <= 1e-10, diffs
    assert max(errs.values()) <= 1e-12, errs


def _cyclic_run(case: Path, x: np.ndarray, nprocs: int = 1) -> np.ndarray:
    diffagg.write_cloud(case, x, np.full(len(x), D_P))
    aggregate_dict(case, bandwidth=3, outputs=["alpha"], solver=tight_solver(1e-15))
    assert diffagg.run_aggregate(case, nprocs=nprocs)["particles"]["located"] == len(x)
    return diffagg.read_field(case, "0", ALPHA).reshape(N, N, N)  # [z, y, x]


def test_translation_invariance_on_a_cyclic_box(tmp_path, record) -> None:
    """Shifting every particle by one cell (modulo the period) along x, y or z shifts the
    field by exactly one cell, to 1e-12 -- also for particles on vertices, edges and faces."""
    box = Box((N, N, N), (1.0, 1.0, 1.0), cyclic=(True, True, True))
    case = box.mesh(tmp_path / "cyclic")
    rng = np.random.default_rng(0)
    x = np.vstack([rng.integers(0, 64, size=(50, 3)) / 64, rng.integers(0, N, size=(10, 3)) / N])
    base = _cyclic_run(case, x)
    worst = 0.0
    for axis in range(3):
        shifted = x.copy()
        shifted[:, axis] = (shifted[:, axis] + 1 / N) % 1.0
        moved = _cyclic_run(case, shifted)
        worst = max(worst, rel_diff(moved, np.roll(base, 1, axis=2 - axis)))
    record("cyclic box, all particles shifted by one cell (x, y, z)", alpha_min=base.min(),
           alpha_max=base.max(), shiftError=worst)  # fmt: skip
    assert worst <= 1e-12


@pytest.mark.parametrize("nprocs", [1, 2])
def test_particle_on_cyclic_patch_owned_like_its_periodic_image(tmp_path, record, nprocs) -> None:
    """On a cyclic box x = 0 and x = L are the same point: particles given at x = L (and on
    y/z grid lines) yield exactly the field of the same particles given at x = 0, and
    particles a little outside a periodic side are wrapped to their image -- serial, and on 2
    ranks split across the cyclic patch (processorCyclic faces)."""
    box = Box((N, N, N), (1.0, 1.0, 1.0), cyclic=(True, True, True))
    case = box.mesh(tmp_path / "cyclic")
    if nprocs > 1:
        diffagg.write_decompose_par_dict(case, nprocs, "simple", divisions=(2, 1, 1))
    rng = np.random.default_rng(7)
    x0 = rng.integers(0, N, size=(10, 3)) / N
    x0[:, 0] = 0.0
    xL = x0.copy()
    xL[:, 0] = 1.0
    a0 = _cyclic_run(case, x0, nprocs)
    aL = _cyclic_run(case, xL, nprocs)
    # inside by 0.3 cells at y = 0 and z = 0 vs outside by 0.3 cells at y = L, z = -0
    inner = rng.uniform(0.1, 0.9, size=(10, 3))
    inner[:, 0] = 0.3 / N
    outer = inner.copy()
    outer[:, 0] = 1 + 0.3 / N
    inner[:5, 1], outer[:5, 1] = 0.0, 1.0
    ai = _cyclic_run(case, inner, nprocs)
    ao = _cyclic_run(case, outer, nprocs)
    record(f"particles on / past cyclic patches, {nprocs} rank(s)", alpha_min=a0.min(),
           alpha_max=a0.max(), imageError=max(rel_diff(aL, a0), rel_diff(ao, ai)))  # fmt: skip
    assert rel_diff(aL, a0) <= 1e-12
    assert rel_diff(ao, ai) <= 1e-12
