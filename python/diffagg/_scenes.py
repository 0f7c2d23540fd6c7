"""Test scenes: meshes (blockMesh, gmsh -> gmshToFoam) and particle clouds as numpy arrays."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Union

import numpy as np
import numpy.typing as npt

from ._case import write_control_dict, write_dictionary, write_fv_schemes, write_fv_solution
from ._exceptions import ConfigError, FoamError, PathLike
from ._foamio import Entry, read_boundary, write_boundary
from ._runner import run_application

__all__ = [
    "box_mesh",
    "check_mesh",
    "lattice_cloud",
    "random_cloud",
    "tet_mesh",
    "triangle_prism_mesh",
]

Vec3 = Sequence[float]
Patches = Union[str, Sequence[str]]
_AXES = "xyz"
# faces of the hex (0 1 2 3 4 5 6 7), outward normals: (min, max) per axis
_HEX_FACES = {
    "x": ("(0 4 7 3)", "(1 2 6 5)"),
    "y": ("(0 1 5 4)", "(3 7 6 2)"),
    "z": ("(0 3 2 1)", "(4 5 6 7)"),
}


def _prepare_case(case: PathLike) -> Path:
    """Create the case folder (``0``, ``constant``) and minimal ``system`` dictionaries."""
    case = Path(case)
    for folder in ("0", "constant"):
        (case / folder).mkdir(parents=True, exist_ok=True)
    if not (case / "system" / "controlDict").is_file():
        write_control_dict(case)
    if not (case / "system" / "fvSchemes").is_file():
        write_fv_schemes(case)
    if not (case / "system" / "fvSolution").is_file():
        write_fv_solution(case)
    return case


def check_mesh(case: PathLike) -> Path:
    """Run ``checkMesh`` and raise :class:`FoamError` unless it reports ``Mesh OK.``

    Returns
    -------
    pathlib.Path
        The log file.
    """
    log = run_application(case, "checkMesh")
    text = log.read_text(errors="replace")
    if "Mesh OK." not in text:
        failed = [line.strip() for line in text.splitlines() if line.lstrip().startswith("***")]
        raise FoamError("checkMesh", log, "\n".join(failed) or "checkMesh did not report Mesh OK.")
    return log


def box_mesh(
    case: PathLike,
    n: Sequence[int] = (10, 10, 10),
    lengths: Vec3 = (1.0, 1.0, 1.0),
    origin: Vec3 = (0.0, 0.0, 0.0),
    patches: Patches = "wall",
    empty_axes: Sequence[str] = (),
    grading: Vec3 = (1.0, 1.0, 1.0),
    check: bool = False,
) -> Path:
    """Mesh a box with ``blockMesh``: one block, patches ``xMin``, ``xMax``, ``yMin`` ...

    Parameters
    ----------
    case
        The case folder (created; ``system/controlDict``, ``fvSchemes`` and ``fvSolution`` are
        written if missing).
    n
        Cells per direction.
    lengths
        Box size (m).
    origin
        Lowest corner (m).
    patches
        Patch type, ``"wall"`` or ``"cyclic"`` (pairs ``xMin``/``xMax`` ...), for all axes or one
        per axis (e.g. ``("cyclic", "wall", "wall")``).
    empty_axes
        Axes (``"x"``, ``"y"``, ``"z"``) with one cell and ``empty`` patches: a 2D or 1D mesh.
    grading
        ``simpleGrading`` expansion ratios.
    check
        Run :func:`check_mesh` afterwards.

    Returns
    -------
    pathlib.Path
        The case folder.
    """
    counts = [int(v) for v in n]
    if len(counts) != 3 or min(counts) < 1:
        raise ConfigError(f"box_mesh: n must be three positive cell counts, got {n}")
    if len(lengths) != 3 or min(lengths) <= 0:
        raise ConfigError(f"box_mesh: lengths must be three positive sizes, got {lengths}")
    types = [patches] * 3 if isinstance(patches, str) else list(patches)
    if len(types) != 3:
        raise ConfigError(f"box_mesh: patches must be one type or three, got {patches}")
    for axis in empty_axes:
        if axis not in _AXES:
            raise ConfigError(f"box_mesh: unknown axis {axis!r} in empty_axes")
        i = _AXES.index(axis)
        if counts[i] != 1:
            raise ConfigError(f"box_mesh: empty axis {axis} must have 1 cell, not {counts[i]}")
        types[i] = "empty"
    case = _prepare_case(case)
    x0, y0, z0 = (float(v) for v in origin)
    x1, y1, z1 = x0 + lengths[0], y0 + lengths[1], z0 + lengths[2]
    corners = [
        (x0, y0, z0),
        (x1, y0, z0),
        (x1, y1, z0),
        (x0, y1, z0),
        (x0, y0, z1),
        (x1, y0, z1),
        (x1, y1, z1),
        (x0, y1, z1),
    ]
    patch_lines = []
    for i, axis in enumerate(_AXES):
        for side, faces in zip(("Min", "Max"), _HEX_FACES[axis]):
            entry: dict[str, Entry] = {"type": types[i], "faces": f"({faces})"}
            if types[i] == "cyclic":
                entry["neighbourPatch"] = f"{axis}{'Max' if side == 'Min' else 'Min'}"
            body = " ".join(f"{key} {value};" for key, value in entry.items())
            patch_lines.append(f"    {axis}{side} {{ {body} }}")
    entries: dict[str, Entry] = {
        "convertToMeters": 1,
        "vertices": "(" + " ".join(f"({a!r} {b!r} {c!r})" for a, b, c in corners) + ")",
        "blocks": f"(hex (0 1 2 3 4 5 6 7) ({counts[0]} {counts[1]} {counts[2]}) "
        f"simpleGrading ({' '.join(repr(float(g)) for g in grading)}))",
        "boundary": "(\n" + "\n".join(patch_lines) + "\n)",
    }
    write_dictionary(case / "system" / "blockMeshDict", entries)
    run_application(case, "blockMesh")
    if check:
        check_mesh(case)
    return case


def _set_patch_types(case: Path, types: Mapping[str, str]) -> None:
    patches = read_boundary(case)
    for name, kind in types.items():
        if name not in patches:
            raise ConfigError(f"{case}: gmshToFoam wrote no patch {name!r}")
        entries = patches[name]
        entries.pop("physicalType", None)
        entries.pop("inGroups", None)
        entries["type"] = kind
        if kind == "wall":
            entries["inGroups"] = "1(wall)"
    write_boundary(case, patches)


def _gmsh_to_foam(case: Path, build: object, types: Mapping[str, str], check: bool) -> Path:
    """Mesh with gmsh (``build(gmsh)`` makes geometry + physical groups), convert, set types."""
    import gmsh

    case = _prepare_case(case)
    msh = case / "gmsh.msh"
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 2.2)
        gmsh.option.setNumber("Mesh.Binary", 0)
        gmsh.model.add(case.name or "case")
        build(gmsh)  # type: ignore[operator]
        gmsh.write(str(msh))
    finally:
        gmsh.finalize()
    run_application(case, "gmshToFoam", [str(msh)])
    _set_patch_types(case, types)
    if check:
        check_mesh(case)
    return case


def triangle_prism_mesh(
    case: PathLike,
    lengths: Sequence[float] = (1.0, 1.0),
    cell_size: float = 0.1,
    thickness: float | None = None,
    check: bool = True,
) -> Path:
    """A 2D mesh of triangles: a ``Lx`` x ``Ly`` rectangle meshed by gmsh, extruded one layer.

    Patches: ``front`` and ``back`` (``empty``), ``sides`` (``wall``).

    Parameters
    ----------
    case
        The case folder.
    lengths
        ``(Lx, Ly)`` (m); a third value, if given, is the thickness.
    cell_size
        Target triangle edge length (m).
    thickness
        Extrusion depth (m); default ``cell_size``.
    check
        Run :func:`check_mesh` afterwards.

    Returns
    -------
    pathlib.Path
        The case folder.
    """
    lx, ly = float(lengths[0]), float(lengths[1])
    depth = float(
        thickness if thickness is not None else (lengths[2] if len(lengths) > 2 else cell_size)
    )

    def build(gmsh: object) -> None:
        geo = gmsh.model.geo  # type: ignore[attr-defined]
        pts = [geo.addPoint(x, y, 0.0, cell_size) for x, y in ((0, 0), (lx, 0), (lx, ly), (0, ly))]
        lines = [geo.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]
        surface = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        out = geo.extrude([(2, surface)], 0.0, 0.0, depth, numElements=[1], recombine=True)
        geo.synchronize()
        model = gmsh.model  # type: ignore[attr-defined]
        model.addPhysicalGroup(2, [surface], name="front")
        model.addPhysicalGroup(2, [out[0][1]], name="back")
        model.addPhysicalGroup(2, [tag for dim, tag in out[2:] if dim == 2], name="sides")
        model.addPhysicalGroup(3, [out[1][1]], name="fluid")
        model.mesh.generate(3)

    return _gmsh_to_foam(
        Path(case), build, {"front": "empty", "back": "empty", "sides": "wall"}, check
    )


def tet_mesh(
    case: PathLike,
    lengths: Vec3 = (1.0, 1.0, 1.0),
    cell_size: float = 0.1,
    check: bool = True,
) -> Path:
    """A 3D tetrahedral mesh of a box (gmsh), one ``walls`` patch (``wall``).

    Parameters
    ----------
    case
        The case folder.
    lengths
        Box size (m), lowest corner at the origin.
    cell_size
        Target tetrahedron edge length (m).
    check
        Run :func:`check_mesh` afterwards.

    Returns
    -------
    pathlib.Path
        The case folder.
    """

    def build(gmsh: object) -> None:
        occ = gmsh.model.occ  # type: ignore[attr-defined]
        box = occ.addBox(0.0, 0.0, 0.0, *(float(v) for v in lengths))
        occ.synchronize()
        model = gmsh.model  # type: ignore[attr-defined]
        model.addPhysicalGroup(2, [tag for _, tag in model.getEntities(2)], name="walls")
        model.addPhysicalGroup(3, [box], name="fluid")
        gmsh.option.setNumber("Mesh.MeshSizeMin", cell_size)  # type: ignore[attr-defined]
        gmsh.option.setNumber("Mesh.MeshSizeMax", cell_size)  # type: ignore[attr-defined]
        model.mesh.generate(3)

    return _gmsh_to_foam(Path(case), build, {"walls": "wall"}, check)


def lattice_cloud(
    cells: int | Sequence[int] | npt.ArrayLike,
    d: float,
    lengths: Vec3 = (1.0, 1.0, 1.0),
    origin: Vec3 = (0.0, 0.0, 0.0),
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """One particle at each cell centre: of a uniform box lattice, or of given centres.

    Parameters
    ----------
    cells
        Cells per axis (an int, or three) of the box ``origin`` + ``lengths`` -- or an
        ``(M, 3)`` array of cell centres (e.g. :func:`diffagg.cell_centres`).
    d
        Particle diameter (m).
    lengths, origin
        The box, when ``cells`` are counts.

    Returns
    -------
    positions, diameters
        ``(N, 3)`` and ``(N,)`` arrays (x fastest, as blockMesh numbers cells).
    """
    arr = np.asarray(cells)
    if arr.ndim == 2:
        positions = np.array(arr, dtype=np.float64)
    else:
        counts = np.broadcast_to(arr.astype(int), (3,))
        axes = [origin[i] + (np.arange(counts[i]) + 0.5) * lengths[i] / counts[i] for i in range(3)]
        z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
        positions = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    return positions, np.full(len(positions), float(d))


def random_cloud(
    n: int,
    box: Sequence[Vec3],
    d: float | tuple[float, float],
    seed: int = 0,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``n`` particles placed uniformly at random so that each lies wholly inside a box.

    Along an axis thinner than a particle (a one-cell-thick 2D mesh) the centres lie on the
    mid-plane.

    Parameters
    ----------
    n
        Number of particles.
    box
        ``(lowest corner, highest corner)``.
    d
        Diameter, or ``(d_min, d_max)`` for diameters uniform in that range.
    seed
        Seed of :func:`numpy.random.default_rng` (same seed, same cloud).

    Returns
    -------
    positions, diameters
        ``(n, 3)`` and ``(n,)`` arrays.
    """
    rng = np.random.default_rng(seed)
    lo, hi = (np.asarray(c, dtype=np.float64) for c in box)
    if np.ndim(d) == 0:
        diameters = np.full(n, float(d))  # type: ignore[arg-type]
    else:
        dmin, dmax = d  # type: ignore[misc]
        diameters = rng.uniform(dmin, dmax, n)
    if np.any(hi <= lo):
        raise ConfigError(f"random_cloud: empty box {lo.tolist()} - {hi.tolist()}")
    # span of the centres; an axis thinner than a particle (a 2D slab) puts it mid-plane
    span = np.maximum(hi - lo - diameters[:, None], 0.0)
    positions = (lo + hi) / 2 + (rng.random((n, 3)) - 0.5) * span
    return positions, diameters
