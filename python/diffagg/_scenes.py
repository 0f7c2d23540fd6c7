"""Test scenes: meshes (blockMesh, gmsh -> gmshToFoam, polyDualMesh) and particle clouds.

Meshes are written into a case folder and pass ``checkMesh``; clouds are numpy arrays
(positions, diameters; velocities and forces from :func:`particle_vectors`), exactly
reproducible for a given seed. :func:`make_scene` combines one of :data:`MESHES` with one of
:data:`CLOUDS` into a case ready for ``diffusionAggregate``.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from ._case import (
    write_aggregate_dict,
    write_control_dict,
    write_dictionary,
    write_fv_schemes,
    write_fv_solution,
)
from ._cloud import Cloud, write_cloud
from ._exceptions import ConfigError, FoamError, PathLike
from ._foamio import Entry, read_boundary, read_header, write_boundary
from ._runner import run_application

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
        "vertices": "("
        + " ".join(f"({float(a)!r} {float(b)!r} {float(c)!r})" for a, b, c in corners)
        + ")",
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
    # gmshToFoam runs inside the case: name the file from there (a relative case path
    # would otherwise be taken relative to the case itself)
    run_application(case, "gmshToFoam", [msh.name])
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
    origin: Vec3 = (0.0, 0.0, 0.0),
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

    return _gmsh_to_foam(Path(case), build, {"walls": "wall"}, check)


def lattice_cloud(
    cells: int | Sequence[int] | npt.ArrayLike,
    d: float,
    lengths: Vec3 = (1.0, 1.0, 1.0),
    origin: Vec3 = (0.0, 0.0, 0.0),
    per_cell: int | Sequence[int] = 1,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A lattice: ``k`` particles per cell of a uniform box lattice, or at given cell centres.

    Parameters
    ----------
    cells
        Cells per axis (an int, or three) of the box ``origin`` + ``lengths`` -- or an
        ``(M, 3)`` array of cell centres (e.g. :func:`diffagg.cell_centres`).
    d
        Particle diameter (m).
    lengths, origin
        The box, when ``cells`` are counts.
    per_cell
        Particles per cell. With cell counts: a sub-lattice, ``(a, b, c)`` per axis or an int
        ``k = m**3`` (``m`` per axis) -- a uniform lattice ``a``, ``b``, ``c`` times finer.
        With cell centres: ``k`` (an int) particles at each centre.

    Returns
    -------
    positions, diameters
        ``(N, 3)`` and ``(N,)`` arrays (x fastest, as blockMesh numbers cells).
    """
    arr = np.asarray(cells)
    if arr.ndim == 2:
        if not isinstance(per_cell, (int, np.integer)) or per_cell < 1:
            raise ConfigError("lattice_cloud: per_cell must be an int >= 1 with cell centres")
        positions = np.repeat(np.array(arr, dtype=np.float64), int(per_cell), axis=0)
    else:
        if isinstance(per_cell, (int, np.integer)):
            m = round(int(per_cell) ** (1 / 3))
            if m**3 != per_cell or m < 1:
                raise ConfigError(
                    f"lattice_cloud: per_cell={per_cell} is not a cube; give (a, b, c) per axis"
                )
            sub = (m, m, m)
        else:
            sub = tuple(int(v) for v in per_cell)
            if len(sub) != 3 or min(sub) < 1:
                raise ConfigError(f"lattice_cloud: per_cell must be three counts >= 1: {per_cell}")
        counts = np.broadcast_to(arr.astype(int), (3,)) * np.array(sub)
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


# ----------------------------------------------------------------------------------------- meshes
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
        tet_mesh(case, lengths, cell_size, check=False)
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


# ----------------------------------------------------------------------------------------- clouds
def _place(
    diameters: npt.NDArray[np.float64],
    lo: npt.NDArray[np.float64],
    hi: npt.NDArray[np.float64],
    rng: np.random.Generator,
) -> npt.NDArray[np.float64]:
    """Uniform random centres keeping each sphere inside the box (mid-plane where too thin)."""
    span = np.maximum(hi - lo - diameters[:, None], 0.0)
    return (lo + hi) / 2 + (rng.random((len(diameters), 3)) - 0.5) * span


def _box(box: Sequence[Vec3]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    lo, hi = (np.asarray(c, dtype=np.float64) for c in box)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
        raise ConfigError(f"empty or invalid box {lo.tolist()} - {hi.tolist()}")
    return lo, hi


def diameter_distribution(
    n: int, kind: str = "uniform", seed: int = 0, **params: float
) -> npt.NDArray[np.float64]:
    """``n`` diameters drawn from a distribution (reproducible for a seed).

    Parameters
    ----------
    n
        Number of diameters.
    kind
        ``"uniform"`` (``low``, ``high``), ``"normal"`` (``mean``, ``std``; redrawn below
        ``low``, default ``mean / 10``), ``"lognormal"`` (``median``, ``sigma`` = ln of the
        geometric standard deviation), ``"bimodal"`` (``small``, ``large``, ``fraction`` of
        small ones by number) or ``"constant"`` (``value``).
    seed
        Seed of :func:`numpy.random.default_rng`.
    **params
        The distribution's parameters (m).

    Returns
    -------
    numpy.ndarray
        ``(n,)`` diameters (m), all > 0.
    """
    rng = np.random.default_rng(seed)
    try:
        if kind == "uniform":
            d = rng.uniform(params["low"], params["high"], n)
        elif kind == "normal":
            mean, std = params["mean"], params["std"]
            low = params.get("low", mean / 10)
            d = rng.normal(mean, std, n)
            for _ in range(100):
                bad = d < low
                if not bad.any():
                    break
                d[bad] = rng.normal(mean, std, int(bad.sum()))
            d = np.maximum(d, low)
        elif kind == "lognormal":
            d = params["median"] * np.exp(params["sigma"] * rng.standard_normal(n))
        elif kind == "bimodal":
            small = rng.random(n) < params.get("fraction", 0.5)
            d = np.where(small, params["small"], params["large"]).astype(np.float64)
        elif kind == "constant":
            d = np.full(n, float(params["value"]))
        else:
            raise ConfigError(
                f"unknown diameter distribution {kind!r} "
                "(uniform, normal, lognormal, bimodal, constant)"
            )
    except KeyError as exc:
        raise ConfigError(f"diameter distribution {kind!r} needs the parameter {exc}") from None
    if not np.all(d > 0):
        raise ConfigError(f"diameter distribution {kind!r} with {params} gives diameters <= 0")
    return d


def polydisperse_cloud(
    n: int, box: Sequence[Vec3], kind: str = "lognormal", seed: int = 0, **params: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``n`` randomly placed particles with diameters from :func:`diameter_distribution`.

    Returns
    -------
    positions, diameters
        ``(n, 3)`` and ``(n,)`` arrays; every sphere lies inside the box.
    """
    lo, hi = _box(box)
    d = diameter_distribution(n, kind, seed, **params)
    return _place(d, lo, hi, np.random.default_rng(seed + 1)), d


def clustered_cloud(
    n: int,
    box: Sequence[Vec3],
    d: float,
    centres: npt.ArrayLike | None = None,
    sigma: float | None = None,
    blobs: int = 3,
    seed: int = 0,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Particles in Gaussian blobs: ``n`` split evenly among ``centres``, spread ``sigma``.

    Parameters
    ----------
    n
        Number of particles.
    box
        ``(lowest corner, highest corner)``: every sphere lies inside (draws outside are
        redrawn).
    d
        Diameter (m).
    centres
        ``(k, 3)`` blob centres; default ``blobs`` random centres in the middle half of the box.
    sigma
        Standard deviation of each blob per axis (m); default 1/10 of the smallest box side.
    blobs
        Number of random blobs when ``centres`` is not given.
    seed
        Random seed.

    Returns
    -------
    positions, diameters
        ``(n, 3)`` and ``(n,)`` arrays.
    """
    lo, hi = _box(box)
    rng = np.random.default_rng(seed)
    if centres is None:
        centres = lo + (hi - lo) * (0.25 + 0.5 * rng.random((blobs, 3)))
    c = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    spread = float(sigma) if sigma is not None else 0.1 * float(np.min(hi - lo))
    owner = np.arange(n) % len(c)
    inner_lo = lo + d / 2
    inner_hi = hi - d / 2
    thin = inner_hi <= inner_lo  # thinner than a particle: mid-plane
    pos = c[owner] + rng.normal(0.0, spread, (n, 3))
    for _ in range(1000):
        bad = np.any((pos < inner_lo) & ~thin, axis=1) | np.any((pos > inner_hi) & ~thin, axis=1)
        if not bad.any():
            break
        pos[bad] = c[owner[bad]] + rng.normal(0.0, spread, (int(bad.sum()), 3))
    pos = np.where(thin, (lo + hi) / 2, np.clip(pos, inner_lo, inner_hi))
    return pos, np.full(n, float(d))


def plug_cloud(
    box: Sequence[Vec3], d: float, lattice: str = "fcc"
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A dense plug: touching spheres on a ``fcc`` (solid fraction 0.74) or ``sc`` (0.52)
    lattice filling a box.

    Parameters
    ----------
    box
        ``(lowest corner, highest corner)`` of the plug; every sphere lies inside.
    d
        Diameter (m).
    lattice
        ``"fcc"`` (face-centred cubic, cube side ``d * sqrt(2)``) or ``"sc"`` (simple cubic).

    Returns
    -------
    positions, diameters
        ``(N, 3)`` and ``(N,)`` arrays.
    """
    lo, hi = _box(box)
    if lattice == "fcc":
        a = d * math.sqrt(2.0)
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    elif lattice == "sc":
        a = d
        basis = np.zeros((1, 3))
    else:
        raise ConfigError(f"plug_cloud: unknown lattice {lattice!r} (fcc or sc)")
    start = lo + d / 2
    counts = np.floor((hi - lo - d) / a).astype(int) + 2
    grid = np.stack(
        np.meshgrid(*(np.arange(max(c, 1)) for c in counts), indexing="ij"), -1
    ).reshape(-1, 3)
    pos = (start + grid[:, None, :] * a + basis[None]).reshape(-1, 3)
    keep = np.all(pos >= start - 1e-12 * a, axis=1) & np.all(pos <= hi - d / 2 + 1e-12 * a, axis=1)
    pos = pos[keep]
    if len(pos) == 0:
        raise ConfigError(f"plug_cloud: a box {lo.tolist()} - {hi.tolist()} holds no sphere of {d}")
    return pos, np.full(len(pos), float(d))


def wall_cloud(
    box: Sequence[Vec3],
    d: float,
    wall: str = "zMin",
    spacing: float | None = None,
    layers: int = 1,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Particles packed against a wall: square layers of spheres touching the wall.

    Parameters
    ----------
    box
        The domain ``(lowest corner, highest corner)``.
    d
        Diameter (m).
    wall
        ``xMin``, ``xMax``, ``yMin`` ... : the wall the first layer touches.
    spacing
        Centre distance within a layer (default ``d``: touching).
    layers
        Number of layers (each ``d`` further from the wall).

    Returns
    -------
    positions, diameters
        ``(N, 3)`` and ``(N,)`` arrays.
    """
    lo, hi = _box(box)
    if len(wall) != 4 or wall[0] not in _AXES or wall[1:] not in ("Min", "Max"):
        raise ConfigError(f"wall_cloud: wall must be xMin, xMax, yMin ... not {wall!r}")
    axis = _AXES.index(wall[0])
    step = float(spacing) if spacing is not None else float(d)
    axes = []
    for i in range(3):
        if i == axis:
            offsets = d / 2 + d * np.arange(layers)
            axes.append(lo[i] + offsets if wall.endswith("Min") else hi[i] - offsets)
            continue
        width = hi[i] - lo[i]
        count = int(np.floor((width - d) / step + 1e-9)) + 1 if width >= d else 1
        used = (count - 1) * step
        axes.append(lo[i] + (width - used) / 2 + step * np.arange(count))
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    return pos, np.full(len(pos), float(d))


VectorFunction = Callable[[npt.NDArray[np.float64]], npt.ArrayLike]


def particle_vectors(
    positions: npt.ArrayLike, function: VectorFunction | npt.ArrayLike | None
) -> npt.NDArray[np.float64] | None:
    """Per-particle vectors (velocities, forces) from a user function of the positions.

    Parameters
    ----------
    positions
        ``(N, 3)`` particle centres.
    function
        ``f(positions) -> (N, 3)`` (vectorised), a constant vector, an ``(N, 3)`` array, or
        ``None``.

    Returns
    -------
    numpy.ndarray or None
        ``(N, 3)`` float64 values.
    """
    if function is None:
        return None
    pos = np.asarray(positions, dtype=np.float64)
    values = function(pos) if callable(function) else function
    try:
        out = np.broadcast_to(np.asarray(values, dtype=np.float64), pos.shape).copy()
    except ValueError:
        raise ConfigError(
            f"a velocity/force function must give shape {pos.shape}, got {np.shape(values)}"
        ) from None
    return out


# ----------------------------------------------------------------------------------------- scenes
#: mesh kinds of :func:`make_scene`
MESHES = {
    "box": "3D box of c^3 hexahedra, wall patches",
    "graded": "3D box, cells graded towards zMin to aspect ratio 100 (aspect=)",
    "cyclic": "3D box, cyclic in x and y, walls in z",
    "2d": "2D box of c^2 hexahedra, empty front/back (z), walls",
    "1d": "1D row of c hexahedra, empty in y and z, walls at the ends",
    "tri": "2D triangle prisms (gmsh), empty front/back",
    "tet": "3D tetrahedra (gmsh)",
    "poly": "3D polyhedra: polyDualMesh of a tet mesh",
}
#: cloud kinds of :func:`make_scene`
CLOUDS = {
    "lattice": "k particles per cell: a uniform box lattice, or at the cell centres",
    "random": "uniform random, each sphere inside the domain",
    "clustered": "three Gaussian blobs",
    "plug": "a dense fcc plug (solid fraction 0.74) in the middle of the domain",
    "wall": "one layer of touching spheres on a wall",
    "polydisperse": "random, lognormal diameters (median d, sigma 0.3)",
    "large": "random particles 2.5 cells wide",
}


@dataclass(frozen=True)
class Scene:
    """A case made by :func:`make_scene`.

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
    """

    case: Path
    mesh: str
    cloud_kind: str
    cloud: Cloud
    cell_size: float
    domain: tuple[tuple[float, float, float], tuple[float, float, float]]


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
    counts = [int(c) for c in np.broadcast_to(np.asarray(cells), 3)] if np.ndim(cells) < 2 else []
    sizes = [float(v) for v in np.broadcast_to(np.asarray(length, dtype=float), 3)]
    if np.size(cells) not in (1, 3) or np.size(length) not in (1, 3):
        raise ConfigError(
            f"make_scene: cells and length are one value or three ({cells}, {length})"
        )
    if min(counts) < 1 or min(sizes) <= 0:
        raise ConfigError(f"make_scene: cells must be >= 1 and length > 0 ({cells}, {length})")
    per_axis = len(set(counts)) > 1 or len(set(sizes)) > 1
    if per_axis and mesh not in ("box", "cyclic", "tet"):
        raise ConfigError(
            f"make_scene: per-axis cells and lengths are for the box, cyclic and tet meshes, "
            f"not {mesh!r}"
        )
    if patches != "wall" and mesh != "box":
        raise ConfigError(f"make_scene: patches are chosen for the box mesh, not {mesh!r}")
    case = Path(case)
    dx = min(s / c for s, c in zip(sizes, counts))
    length = max(sizes)
    cells = counts[0]
    wall = "zMin"
    structured = mesh in ("box", "graded", "cyclic", "2d", "1d")
    if mesh == "box":
        box_mesh(case, counts, sizes, patches=patches, check=check)
    elif mesh == "graded":
        ratio = grading_for_aspect(cells, length, dx, aspect)
        box_mesh(case, counts, sizes, grading=(1.0, 1.0, ratio), check=check)
    elif mesh == "cyclic":
        box_mesh(case, counts, sizes, patches=("cyclic", "cyclic", "wall"), check=check)
    elif mesh == "2d":
        counts[2], sizes[2], wall = 1, dx, "yMin"
        box_mesh(case, counts, sizes, empty_axes=("z",), check=check)
    elif mesh == "1d":
        counts[1] = counts[2] = 1
        sizes[1] = sizes[2] = dx
        wall = "xMin"
        box_mesh(case, counts, sizes, empty_axes=("y", "z"), check=check)
    elif mesh == "tri":
        sizes[2], wall = dx, "yMin"
        triangle_prism_mesh(case, (length, length), dx, thickness=dx, check=check)
    elif mesh == "tet":
        tet_mesh(case, sizes, dx, check=check)
    else:
        poly_dual_mesh(case, sizes, 1.5 * dx, check=check)
    lo, hi = np.zeros(3), np.array(sizes, dtype=np.float64)
    box = (lo, hi)
    volume = float(np.prod(hi - lo))
    if cloud == "large":
        dp = d if d is not None else 2.5 * dx
    else:
        dp = d if d is not None else dx
    dp_eff = min(dp, *(hi - lo))
    n = max(1, round(fraction * volume / (np.pi * dp_eff**3 / 6)))
    if cloud == "lattice":
        if structured:
            positions, diameters = lattice_cloud(counts, dp, sizes, per_cell=per_cell)
        else:
            from ._runner import cell_centres

            k = per_cell if isinstance(per_cell, (int, np.integer)) else int(np.prod(per_cell))
            positions, diameters = lattice_cloud(cell_centres(case), dp, per_cell=int(k))
    elif cloud in ("random", "large"):
        positions, diameters = random_cloud(n, box, dp, seed=seed)
    elif cloud == "clustered":
        positions, diameters = clustered_cloud(n, box, dp, seed=seed)
    elif cloud == "plug":
        mid = (lo + hi) / 2
        half = np.maximum((hi - lo) / 4, dp)
        plug_lo = np.maximum(lo, mid - half)
        plug_hi = np.minimum(hi, mid + half)
        positions, diameters = plug_cloud((plug_lo, plug_hi), dp)
    elif cloud == "wall":
        positions, diameters = wall_cloud(box, dp, wall)
    else:
        positions, diameters = polydisperse_cloud(
            n, box, "lognormal", seed=seed, median=dp, sigma=0.3
        )
    vel = _default_velocity(length) if isinstance(velocity, str) else velocity
    frc = _default_force(length) if isinstance(force, str) else force
    velocities = particle_vectors(positions, vel)
    forces = particle_vectors(positions, frc)
    write_control_dict(case, binary=True)
    write_fv_schemes(case, laplacian="Gauss linear uncorrected")
    write_fv_solution(case)
    write_cloud(case, positions, diameters, velocities, forces)
    outputs = (
        ["alpha"]
        + (["U"] if velocities is not None else [])
        + (["F"] if forces is not None else [])
    )
    entries: dict[str, Any] = {
        "cloud": "particles",
        "outputs": outputs,
        "bandwidth": bandwidth,
        "smoothing": "implicitEuler",
        "implicitEulerCoeffs": {"nSteps": 4},
        "laplacian": '"Gauss linear uncorrected"',
        "solver": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-13, "relTol": 0},
        # cells below alphaMin get U = 0; a tiny value keeps all momentum in alpha U
        "alphaMin": 1e-300,
    }
    entries.update(aggregate)
    write_aggregate_dict(case, **entries)
    return Scene(
        case,
        mesh,
        cloud,
        Cloud(positions, diameters, velocities, forces),
        dx,
        (tuple(lo.tolist()), tuple(hi.tolist())),  # type: ignore[arg-type]
    )
