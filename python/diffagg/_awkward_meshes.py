"""Awkward meshes for the hard cases, built with OpenFOAM's own tools and gmsh.

- ``raw_tets``: gmsh Delaunay tetrahedra of a box *without* gmsh's quality optimisation
  (non-orthogonality up to ~88 degrees, "Mesh OK" for checkMesh).
- ``sheared_polyhedra``: ``polyDualMesh`` of such tets, then an affine shear x += k y
  (polyhedra up to ~73 degrees; y and z walls stay planar, the slanted x walls are far away).
- ``skewed_hex``: a blockMesh box, cyclic in x, whose points are moved by x += F(y, z) (a
  zig-zag shear, ~70 degrees) plus a random jitter of the interior points: both cyclic sides
  move alike, so the domain is still the periodic slab [0, L]^2 x (R / L).
- ``rod``: a long thin box (x along the rod) with optional blocks of different cell size:
  aspect ratios 100, 1000 and a 10x jump in cell size between neighbours.

Each returns the case and a ``Domain`` telling the exact-Gaussian reference how to mirror.
Used by tests/hard and, at larger sizes, by cases/stress.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._case import write_dictionary
from ._exceptions import FoamError
from ._foamio import read_boundary, read_field_list, write_boundary, write_field_list
from ._meshes import box_mesh, check_mesh
from ._runner import run_application


@dataclass(frozen=True)
class Domain:
    """Bounds per axis and what is there: ``wall`` (mirror images), ``periodic`` or ``free``."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    modes: tuple[str, str, str]
    centre: tuple[float, float, float]


def check(case: Path, allow: tuple[str, ...] = ()) -> dict[str, float]:
    """checkMesh must say Mesh OK -- or fail only on the ``***`` checks named in ``allow``
    (e.g. "High aspect ratio" for a deliberately stretched mesh); returns max/average
    non-orthogonality, max aspect ratio and the cell count."""
    try:
        check_mesh(case)
    except FoamError as exc:
        failed = [line for line in exc.fatal_text.splitlines() if line.startswith("***")]
        if not failed or not all(any(a in line for a in allow) for line in failed):
            raise
    log = (case / "log.checkMesh").read_text()
    nonortho = re.search(r"non-orthogonality Max: (\S+) average: (\S+)", log)
    cells = re.search(r"cells:\s+(\d+)", log)
    aspect = re.search(r"Max aspect ratio[ =:]+(\S+?)[ ,]", log)
    return {
        "maxAspect": float(aspect.group(1)) if aspect else 0.0,
        "maxNonOrtho": float(nonortho.group(1)) if nonortho else 0.0,
        "avgNonOrtho": float(nonortho.group(2)) if nonortho else 0.0,
        "cells": int(cells.group(1)) if cells else 0,
    }


def _rewrite_points(case: Path, move) -> None:
    path = case / "constant" / "polyMesh" / "points"
    pts = read_field_list(path)
    write_field_list(path, move(pts), "vectorField", "points", location="constant/polyMesh")


def hex_box(case: Path, n: int = 20, length: float = 0.02) -> tuple[Path, Domain]:
    """The orthogonal control: a uniform box with walls."""
    box_mesh(case, n=(n, n, n), lengths=(length,) * 3)
    h = length / 2
    return case, Domain((0, 0, 0), (length,) * 3, ("wall",) * 3, (h, h, h))


def raw_tets(case: Path, lengths=(0.02, 0.02, 0.02), h: float = 0.0015) -> tuple[Path, Domain]:
    import gmsh

    case = Path(case)
    box_mesh(case, n=(1, 1, 1), lengths=tuple(lengths))  # system/ and a placeholder
    shutil.rmtree(case / "constant" / "polyMesh")
    msh = case / "tets.msh"
    gmsh.initialize(readConfigFiles=False)
    try:
        for key, value in (
            ("General.Terminal", 0),
            ("General.NumThreads", 1),
            ("Mesh.MshFileVersion", 2.2),
            ("Mesh.Optimize", 0),
            ("Mesh.MeshSizeMin", h),
            ("Mesh.MeshSizeMax", h),
        ):
            gmsh.option.setNumber(key, value)
        gmsh.model.add("tets")
        box = gmsh.model.occ.addBox(0, 0, 0, *lengths)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="walls")
        gmsh.model.addPhysicalGroup(3, [box], name="fluid")
        gmsh.model.mesh.generate(3)
        gmsh.write(str(msh))
    finally:
        gmsh.finalize()
    run_application(case, "gmshToFoam", [str(msh)])
    patches = read_boundary(case)
    patches["walls"].pop("physicalType", None)
    patches["walls"]["type"] = "wall"
    write_boundary(case, patches)
    c = tuple(v / 2 for v in lengths)
    return case, Domain((0, 0, 0), tuple(lengths), ("wall",) * 3, c)


def sheared_polyhedra(
    case: Path, lengths=(0.036, 0.02, 0.02), h: float = 0.0015, shear: float = 1.3
) -> tuple[Path, Domain]:
    case, _ = raw_tets(case, lengths, h)
    run_application(case, "polyDualMesh", ["70", "-overwrite", "-concaveMultiCells"])

    def move(p: np.ndarray) -> np.ndarray:
        p = p.copy()
        p[:, 0] += shear * p[:, 1]
        return p

    _rewrite_points(case, move)
    cx, cy, cz = lengths[0] / 2 + shear * lengths[1] / 2, lengths[1] / 2, lengths[2] / 2
    lo = (-np.inf, 0.0, 0.0)
    return case, Domain(
        lo, (np.inf, lengths[1], lengths[2]), ("free", "wall", "wall"), (cx, cy, cz)
    )


def _zigzag(s: np.ndarray, period: float) -> np.ndarray:
    u = np.mod(s, period)
    return np.where(u < period / 2, u, period - u)


def skewed_hex(
    case: Path, n: int = 20, length: float = 0.02, ky: float = 2.5, kz: float = 1.0,
    jitter: float = 0.1, seed: int = 0,
) -> tuple[Path, Domain]:  # fmt: skip
    box_mesh(case, n=(n, n, n), lengths=(length,) * 3, patches=("cyclic", "wall", "wall"))
    dx = length / n
    rng = np.random.default_rng(seed)

    def move(p: np.ndarray) -> np.ndarray:
        q = p.copy()
        q[:, 0] += ky * _zigzag(p[:, 1], 8 * dx) + kz * _zigzag(p[:, 2], 6 * dx)
        tol = 1e-9 * length
        inner = np.all((p > tol) & (p < length - tol), axis=1)
        q[inner] += rng.uniform(-jitter, jitter, (int(inner.sum()), 3)) * dx
        return q

    _rewrite_points(case, move)
    h = length / 2
    centre_x = h + ky * _zigzag(np.array(h), 8 * dx) + kz * _zigzag(np.array(h), 6 * dx)
    return case, Domain(
        (0, 0, 0), (length,) * 3, ("periodic", "wall", "wall"), (float(centre_x), h, h)
    )


def rod(
    case: Path,
    blocks: list[tuple[float, int]],
    width: float,
    n_side: int = 3,
) -> Path:
    """A rod along x: ``blocks`` of (length, cells) in x, ``n_side`` cells of ``width``/n_side
    across; walls all round. Conformal blocks, so neighbouring cells may jump in size."""
    case = Path(case)
    x = [0.0]
    for length, _ in blocks:
        x.append(x[-1] + length)
    verts, hexes = [], []
    for i, xi in enumerate(x):
        verts += [(xi, 0, 0), (xi, width, 0), (xi, width, width), (xi, 0, width)]
    for b, (_, cells) in enumerate(blocks):
        a, c = 4 * b, 4 * (b + 1)
        # hex (0 1 2 3 4 5 6 7): bottom face x-y at z=0 ... use x as the block's first axis
        order = [a + 0, c + 0, c + 1, a + 1, a + 3, c + 3, c + 2, a + 2]
        hexes.append(
            f"hex ({' '.join(map(str, order))}) ({cells} {n_side} {n_side}) simpleGrading (1 1 1)"
        )
    last = 4 * len(blocks)
    faces = ["(0 3 2 1)", f"({last} {last + 1} {last + 2} {last + 3})"]
    for b in range(len(blocks)):
        a, c = 4 * b, 4 * (b + 1)
        faces += [
            f"({a} {c} {c + 3} {a + 3})",  # y = 0
            f"({a + 1} {a + 2} {c + 2} {c + 1})",
            f"({a} {a + 1} {c + 1} {c})",
            f"({a + 3} {c + 3} {c + 2} {a + 2})",
        ]
    box_mesh(case, n=(1, 1, 1), lengths=(1.0, 1.0, 1.0))  # system/ files
    write_dictionary(
        case / "system" / "blockMeshDict",
        {
            "convertToMeters": 1,
            "vertices": "(" + " ".join(f"({a!r} {b!r} {c!r})" for a, b, c in
                                       ((float(p), float(q), float(r)) for p, q, r in verts)) + ")",
            "blocks": "(\n" + "\n".join(hexes) + "\n)",
            "boundary": "(\n    walls { type wall; faces (" + " ".join(faces) + "); }\n)",
        },
    )  # fmt: skip
    run_application(case, "blockMesh")
    return case
