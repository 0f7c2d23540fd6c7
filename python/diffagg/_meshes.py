"""Meshes for tests, demos and the benchmark: blockMesh boxes, gmsh triangles and tetrahedra
(gmshToFoam), polyhedra (polyDualMesh); every one passes ``checkMesh``.

:data:`MESHES` maps each mesh kind of :func:`diffagg.make_scene` to its description and its
builder.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Union

from ._case import prepare_case, write_control_dict, write_dictionary
from ._exceptions import ConfigError, FoamError, PathLike
from ._foamio import Entry, read_boundary, read_header, write_boundary
from ._runner import run_application

__all__ = [
    "MESHES",
    "MeshKind",
    "MeshRequest",
    "box_mesh",
    "check_mesh",
    "grading_for_aspect",
    "mesh_cell_count",
    "poly_dual_mesh",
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
    write_digits: int | None = None,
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
    write_digits
        Write the mesh in ASCII to this many digits, as blockMesh does under a controlDict with
        ``writePrecision`` N (OpenFOAM's usual 6): the cell widths then differ in the last
        digits. The case's controlDict is restored afterwards. None: binary, full precision.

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
    case = prepare_case(case, keep=True)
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
        "vertices": "("
        + " ".join(f"({float(a)!r} {float(b)!r} {float(c)!r})" for a, b, c in corners)
        + ")",
        "blocks": f"(hex (0 1 2 3 4 5 6 7) ({counts[0]} {counts[1]} {counts[2]}) "
        f"simpleGrading ({' '.join(repr(float(g)) for g in grading)}))",
        "boundary": "(\n" + "\n".join(patch_lines) + "\n)",
    }
    write_dictionary(case / "system" / "blockMeshDict", entries)
    if write_digits is None:
        run_application(case, "blockMesh")
    else:
        control = case / "system" / "controlDict"
        kept = control.read_bytes()
        write_control_dict(case, binary=False, write_precision=int(write_digits))
        try:
            run_application(case, "blockMesh")
        finally:
            control.write_bytes(kept)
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

    case = prepare_case(case, keep=True)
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
    # gmshToFoam runs inside the case: name the file from there (a relative case path
    # would otherwise be taken relative to the case itself)
    run_application(case, "gmshToFoam", [msh.name])
    _set_patch_types(case, types)
    # gmshToFoam writes the cells in no order (a face addressing bandwidth close to the cell
    # count), which makes every matrix product of the smoothing miss the cache: 2.4x slower
    # on a 148k-tet bed; renumberMesh's default (Cuthill-McKee) puts them in order
    run_application(case, "renumberMesh", ["-overwrite"])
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
    origin: Vec3 = (0.0, 0.0, 0.0),
    optimize: bool = True,
) -> Path:
    """A 3D tetrahedral mesh of a box (gmsh), one ``walls`` patch (``wall``).

    Parameters
    ----------
    case
        The case folder.
    lengths
        Box size (m).
    cell_size
        Target tetrahedron edge length (m).
    check
        Run :func:`check_mesh` afterwards.
    origin
        Lowest corner (m).
    optimize
        Run Netgen's optimiser after gmsh's mesher. The worst tets -- the smallest, most
        non-orthogonal cells -- set lambda_max and so the smoothing's cost: on a 30 mm box of
        1 mm cells non-orthogonality 66 -> 54 degrees, chebyshev 115 -> 95 products (Gershgorin's
        lambda_max, before the power iterations), smoothing
        1.6 -> 0.9 s; the error against the exact Gaussian is the same or lower (Case 3's
        tets, six seeds: 1.83 -> 1.82 % at 2 d_p, 1.54 -> 1.24 % at 1.5 d_p;
        cases/case3-unstructured/tetOptimise.py). Not for a polyDualMesh: the duals of
        optimised tets are worse (:func:`poly_dual_mesh` turns it off).

    Returns
    -------
    pathlib.Path
        The case folder.
    """

    def build(gmsh: object) -> None:
        occ = gmsh.model.occ  # type: ignore[attr-defined]
        if len(lengths) != 3 or min(lengths) <= 0:
            raise ConfigError(f"tet_mesh: lengths must be three positive sizes, got {lengths}")
        box = occ.addBox(*(float(v) for v in origin), *(float(v) for v in lengths))
        occ.synchronize()
        model = gmsh.model  # type: ignore[attr-defined]
        model.addPhysicalGroup(2, [tag for _, tag in model.getEntities(2)], name="walls")
        model.addPhysicalGroup(3, [box], name="fluid")
        gmsh.option.setNumber("Mesh.MeshSizeMin", cell_size)  # type: ignore[attr-defined]
        gmsh.option.setNumber("Mesh.MeshSizeMax", cell_size)  # type: ignore[attr-defined]
        model.mesh.generate(3)
        if optimize:
            model.mesh.optimize("Netgen")

    return _gmsh_to_foam(Path(case), build, {"walls": "wall"}, check)


def mesh_cell_count(case: PathLike) -> int:
    """Number of cells of a case's mesh (from ``constant/polyMesh/owner``).

    Raises
    ------
    ConfigError
        If the case or its mesh does not exist.
    """
    case = Path(case)
    if not case.is_dir():
        raise ConfigError(f"case {case} does not exist")
    owner = case / "constant" / "polyMesh" / "owner"
    if not owner.is_file():
        raise ConfigError(f"case {case} has no mesh (constant/polyMesh/owner missing)")
    note = read_header(owner).get("note", "")
    for token in note.split():
        if token.startswith("nCells:"):
            return int(token.split(":", 1)[1])
    from ._foamio import read_field_list

    return int(read_field_list(owner).max()) + 1


def grading_for_aspect(n: int, length: float, width: float, aspect: float) -> float:
    """The ``simpleGrading`` ratio that makes the first of ``n`` cells ``width / aspect`` thin.

    The ``n`` cells along ``length`` grow geometrically; the first (at the ``Min`` side) is
    ``width / aspect`` long, so a cell of cross-section ``width`` has aspect ratio ``aspect``.

    Parameters
    ----------
    n
        Cells along the graded axis (>= 2).
    length
        Length of the graded axis (m).
    width
        Cell size across (m).
    aspect
        Wanted aspect ratio ``width / first cell length``.

    Returns
    -------
    float
        The expansion ratio last/first cell.
    """
    first = width / aspect
    if n < 2 or first * n >= length:
        raise ConfigError(
            f"grading_for_aspect: {n} cells of at least {first:g} m do not need grading "
            f"to fill {length:g} m; use more cells or a larger aspect"
        )
    lo, hi = 1.0 + 1e-12, 2.0
    while first * (hi**n - 1) / (hi - 1) < length:
        hi *= 2
    for _ in range(200):  # bisection on the growth rate r: first * (r^n - 1)/(r - 1) = length
        mid = 0.5 * (lo + hi)
        if first * (mid**n - 1) / (mid - 1) < length:
            lo = mid
        else:
            hi = mid
    return float(0.5 * (lo + hi)) ** (n - 1)


@contextlib.contextmanager
def _working_directory(path: Path) -> Iterator[None]:
    old = Path.cwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def poly_dual_mesh(
    case: PathLike,
    lengths: Vec3 = (1.0, 1.0, 1.0),
    cell_size: float = 0.1,
    feature_angle: float = 80.0,
    existing: bool = False,
    check: bool = True,
) -> Path:
    """A polyhedral mesh: the dual (``polyDualMesh``) of a tet mesh of a box.

    ``polyDualMesh <featureAngle> -overwrite`` turns every point of the tet mesh into a
    polyhedral cell, keeping the box's edges and corners (feature angle) and the ``walls``
    patch. It writes feature ``.obj`` files into its working directory, so it runs in the case.

    Parameters
    ----------
    case
        The case folder.
    lengths
        Box size (m), lowest corner at the origin (ignored with ``existing``).
    cell_size
        Target tetrahedron edge length (m) of the tet mesh (ignored with ``existing``).
    feature_angle
        polyDualMesh's ``featureAngle`` in degrees (0-180): edges sharper than this stay.
    existing
        Dualise the case's existing mesh instead of making a tet mesh first.
    check
        Run :func:`check_mesh` afterwards.

    Returns
    -------
    pathlib.Path
        The case folder.
    """
    case = Path(case).resolve()
    if not 0 <= feature_angle <= 180:
        raise ConfigError(f"poly_dual_mesh: feature_angle must be in [0, 180], not {feature_angle}")
    if existing:
        mesh_cell_count(case)
    else:
        # without Netgen's optimiser: its tets' duals come out smaller and worse (Case 3's
        # polyhedra: error 1.25 -> 1.62 %, 16 -> 22 chebyshev products; tetOptimise.py)
        tet_mesh(case, lengths, cell_size, check=False, optimize=False)
    with _working_directory(case):
        run_application(case, "polyDualMesh", [repr(float(feature_angle)), "-overwrite"])
    for name in (
        "featureEdges.obj",
        "featureFaces.obj",
        "singleCellFeaturePoints.obj",
        "multiCellFeaturePoints.obj",
    ):
        (case / name).unlink(missing_ok=True)
    if check:
        check_mesh(case)
    return case


# ------------------------------------------------------------------------------------ registry
@dataclass
class MeshRequest:
    """What :func:`diffagg.make_scene` asks of a mesh kind: cells and lengths per axis (the
    builder thins an axis to one cell as its kind needs), the smallest cell size, the grading's
    aspect ratio, the box's patches, and whether to run ``checkMesh``."""

    counts: list[int]
    sizes: list[float]
    dx: float
    aspect: float
    patches: Patches
    check: bool


@dataclass(frozen=True)
class MeshKind:
    """A mesh kind: its description, its builder (which meshes the case and returns the wall
    patch a ``wall`` cloud lines), and what it accepts."""

    description: str
    build: Callable[[Path, MeshRequest], str]
    structured: bool = False  # a blockMesh lattice: a lattice cloud fills it by index
    per_axis: bool = False  # cells and lengths may differ per axis
    patches: bool = False  # the patches are chosen


def _box(case: Path, r: MeshRequest) -> str:
    box_mesh(case, r.counts, r.sizes, patches=r.patches, check=r.check)
    return "zMin"


def _graded(case: Path, r: MeshRequest) -> str:
    ratio = grading_for_aspect(r.counts[0], max(r.sizes), r.dx, r.aspect)
    box_mesh(case, r.counts, r.sizes, grading=(1.0, 1.0, ratio), check=r.check)
    return "zMin"


def _cyclic(case: Path, r: MeshRequest) -> str:
    box_mesh(case, r.counts, r.sizes, patches=("cyclic", "cyclic", "wall"), check=r.check)
    return "zMin"


def _two_d(case: Path, r: MeshRequest) -> str:
    r.counts[2], r.sizes[2] = 1, r.dx
    box_mesh(case, r.counts, r.sizes, empty_axes=("z",), check=r.check)
    return "yMin"


def _one_d(case: Path, r: MeshRequest) -> str:
    r.counts[1] = r.counts[2] = 1
    r.sizes[1] = r.sizes[2] = r.dx
    box_mesh(case, r.counts, r.sizes, empty_axes=("y", "z"), check=r.check)
    return "xMin"


def _tri(case: Path, r: MeshRequest) -> str:
    length = max(r.sizes)
    r.sizes[2] = r.dx
    triangle_prism_mesh(case, (length, length), r.dx, thickness=r.dx, check=r.check)
    return "yMin"


def _tet(case: Path, r: MeshRequest) -> str:
    tet_mesh(case, r.sizes, r.dx, check=r.check)
    return "zMin"


def _poly(case: Path, r: MeshRequest) -> str:
    poly_dual_mesh(case, r.sizes, 1.5 * r.dx, check=r.check)
    return "zMin"


#: mesh kinds of :func:`diffagg.make_scene`: name -> description and builder
MESHES: dict[str, MeshKind] = {
    "box": MeshKind(
        "3D box of c^3 hexahedra, wall patches", _box, structured=True, per_axis=True, patches=True
    ),
    "graded": MeshKind(
        "3D box, cells graded towards zMin to aspect ratio 100 (aspect=)", _graded, structured=True
    ),
    "cyclic": MeshKind(
        "3D box, cyclic in x and y, walls in z", _cyclic, structured=True, per_axis=True
    ),
    "2d": MeshKind("2D box of c^2 hexahedra, empty front/back (z), walls", _two_d, structured=True),
    "1d": MeshKind(
        "1D row of c hexahedra, empty in y and z, walls at the ends", _one_d, structured=True
    ),
    "tri": MeshKind("2D triangle prisms (gmsh), empty front/back", _tri),
    "tet": MeshKind("3D tetrahedra (gmsh)", _tet, per_axis=True),
    "poly": MeshKind("3D polyhedra: polyDualMesh of a tet mesh", _poly),
}
