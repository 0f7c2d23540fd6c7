"""Figures of aggregated cases: off-screen renders (pyvista) and line profiles (matplotlib).

Works headless: without a ``DISPLAY`` VTK is pointed at its EGL render window
(``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow``) before it is imported, and pyvista renders
off screen. Matplotlib figures are drawn with the Agg canvas (no GUI backend).

The mesh comes from VTK's OpenFOAM reader (through a scratch folder of links, so nothing is
written into the case); the cell values are this package's own double-precision reads
(:func:`diffagg.read_field`), attached to the grid in OpenFOAM's cell order.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._cloud import DEFAULT_CLOUD, read_cloud
from ._exceptions import ConfigError, PathLike, ReadError
from ._meshes import mesh_cell_count
from ._runner import cell_volumes, read_field

__all__ = [
    "foam_grid",
    "pcm_field",
    "plot_pcm_vs_smoothed",
    "plot_profile",
    "processor_of_cells",
    "render_field",
    "sample_line",
]

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

_AXIS = {"x": 0, "y": 1, "z": 2}


def _pyvista() -> Any:
    import pyvista

    pyvista.OFF_SCREEN = True
    return pyvista


def _output(case: Path, path: PathLike | None, name: str) -> Path:
    if path is None:
        out = case / "postProcessing" / "plots" / f"{name}.png"
    else:
        out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


def foam_grid(case: PathLike, time: str = "0", fields: Sequence[str] = ()) -> Any:
    """The case's mesh as a :class:`pyvista.UnstructuredGrid`, with cell fields attached.

    Parameters
    ----------
    case
        The OpenFOAM case.
    time
        Time folder of the fields.
    fields
        Names of volume fields in ``<case>/<time>/`` to attach as cell data (double precision).

    Returns
    -------
    pyvista.UnstructuredGrid
        The internal mesh; cell ``i`` is OpenFOAM's cell ``i``.
    """
    pv = _pyvista()
    case = Path(case).resolve()
    n_cells = mesh_cell_count(case)
    with tempfile.TemporaryDirectory(prefix="diffagg-plot-") as tmp:
        scratch = Path(tmp)
        for name in ("constant", "system"):
            (scratch / name).symlink_to(case / name)
        (scratch / "0").mkdir()
        (scratch / "case.foam").touch()
        reader = pv.OpenFOAMReader(str(scratch / "case.foam"))
        reader.disable_all_patch_arrays()
        reader.enable_patch_array("internalMesh")
        reader.cell_to_point_creation = False
        mesh = reader.read()
        grid = mesh["internalMesh"] if isinstance(mesh, pv.MultiBlock) else mesh
        grid = grid.copy()
    if grid.n_cells != n_cells:
        raise ReadError(
            case / "constant" / "polyMesh",
            f"VTK's reader made {grid.n_cells} cells of the mesh's {n_cells}",
        )
    for name in fields:
        grid.cell_data[name] = read_field(case, time, name)
    return grid


_UNITS = ("kg", "m", "s", "K", "mol", "A", "cd")


def field_unit(case: PathLike, time: str, field: str) -> str:
    """The unit of a field from its ``dimensions`` entry (``m/s``, ``N/m^3``, ``-`` ...)."""
    import re

    path = Path(case) / str(time) / field
    try:
        with path.open("rb") as stream:
            head = stream.read(4096).decode("latin-1")
    except OSError:
        return "?"
    match = re.search(r"dimensions\s*\[([^\]]*)\]", head)
    if not match:
        return "?"
    powers = [float(v) for v in match.group(1).split()[:7]]
    if powers[:3] == [1.0, -2.0, -2.0] and not any(powers[3:]):
        return "N/m^3"
    top = [(u, p) for u, p in zip(_UNITS, powers) if p > 0]
    bottom = [(u, -p) for u, p in zip(_UNITS, powers) if p < 0]

    def part(items: list[tuple[str, float]]) -> str:
        return " ".join(u if p == 1 else f"{u}^{p:g}" for u, p in items)

    if not top and not bottom:
        return "-"
    return (part(top) or "1") + (f"/{part(bottom)}" if bottom else "")


def _values(
    grid: Any, field: str, component: str | None, unit: str
) -> tuple[npt.NDArray[np.float64], str]:
    """The scalar shown for a field, and its label: a vector's magnitude or component, said."""
    values = np.asarray(grid.cell_data[field], dtype=np.float64)
    if values.ndim == 1:
        return values, f"{field} ({unit})"
    if component is None:
        return np.linalg.norm(values, axis=1), f"|{field}|, magnitude ({unit})"
    return values[:, _AXIS[component]], f"{field}, {component} component ({unit})"


def _cut(grid: Any, normal: str, origin: Sequence[float] | None) -> Any:
    if normal not in _AXIS:
        raise ConfigError(f"slice normal must be x, y or z, not {normal!r}")
    centre = np.asarray(grid.center if origin is None else origin, dtype=np.float64)
    bounds = np.asarray(grid.bounds).reshape(3, 2)
    i = _AXIS[normal]
    span = bounds[i, 1] - bounds[i, 0]
    if not bounds[i, 0] - 1e-6 * span <= centre[i] <= bounds[i, 1] + 1e-6 * span:
        raise ConfigError(
            f"slice {normal} = {centre[i]:g} m is outside the mesh ({bounds[i, 0]:g} to "
            f"{bounds[i, 1]:g} m)"
        )
    # a plane exactly on cell faces (the middle of an even count) would cut the cells on both
    # sides: nudge it by a hair into one layer (and inside the mesh at its ends)
    centre[i] = min(
        max(centre[i] + 1e-7 * span, bounds[i, 0] + 1e-7 * span), bounds[i, 1] - 1e-7 * span
    )
    return grid.slice(normal=normal, origin=centre)


def _origin(grid: Any, normal: str, at: float | None, origin: Sequence[float] | None) -> Any:
    """The slice's point: ``origin``, or the mesh centre with its ``normal`` coordinate ``at``."""
    if origin is not None and at is not None:
        raise ConfigError("give the slice's origin or its position at, not both")
    if at is None:
        return origin
    centre = np.asarray(grid.center, dtype=np.float64)
    centre[_AXIS[normal]] = float(at)
    return centre


def gravity_up(case: PathLike) -> str | None:
    """The axis against ``constant/g`` (its largest component), if the case has one."""
    import re

    path = Path(case) / "constant" / "g"
    if not path.is_file():
        return None
    match = re.search(r"value\s*\(([^)]*)\)", path.read_text(errors="replace"))
    if not match:
        return None
    g = np.array([float(v) for v in match.group(1).split()[:3]])
    return "xyz"[int(np.argmax(np.abs(g)))] if np.any(g) else None


def _plane_axes(normal: str, up: str | None) -> tuple[int, int]:
    """(horizontal, vertical) axes of a slice: ``up`` vertical when it lies in the plane."""
    others = [i for i in range(3) if i != _AXIS[normal]]
    vertical = _AXIS[up] if up is not None and _AXIS[up] in others else others[-1]
    horizontal = next(i for i in others if i != vertical)
    return horizontal, vertical


def _length_unit(extent: float) -> tuple[float, str]:
    return (1e3, "mm") if extent < 0.5 else (1.0, "m")


def _limits(values: npt.NDArray[np.float64]) -> tuple[float, float]:
    """Colour limits: from 0 for a non-negative field (no 1e-160 minimum), else the range."""
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return 0.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    if lo >= 0 and (lo < 1e-3 * hi or hi == 0):
        lo = 0.0
    if hi <= lo:
        hi = lo + (abs(lo) or 1.0)
    return lo, hi


def _draw_slice(
    figure: Any,
    ax: Any,
    cut: Any,
    values: npt.NDArray[np.float64],
    label: str,
    axes: tuple[int, int],
    clim: Sequence[float] | None,
    cmap: str,
    show_edges: bool,
) -> None:
    """The slice's polygons on ``ax``, lengths on the axes, a colour bar beside it."""
    from matplotlib.collections import PolyCollection
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    points = np.asarray(cut.points)
    faces = np.asarray(cut.faces)
    polygons = []
    k = 0
    while k < faces.size:
        n = int(faces[k])
        polygons.append(points[faces[k + 1 : k + 1 + n]][:, list(axes)])
        k += n + 1
    bounds = np.asarray(cut.bounds).reshape(3, 2)
    scale, unit = _length_unit(float(np.max(bounds[:, 1] - bounds[:, 0])))
    lo, hi = _limits(values) if clim is None else (float(clim[0]), float(clim[1]))
    collection = PolyCollection(
        [poly * scale for poly in polygons],
        array=values,
        cmap=cmap,
        edgecolors="0.6" if show_edges else "face",
        linewidths=0.2 if show_edges else 0.0,
    )
    collection.set_clim(lo, hi)
    ax.add_collection(collection)
    ax.set_xlim(bounds[axes[0]] * scale)
    ax.set_ylim(bounds[axes[1]] * scale)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{'xyz'[axes[0]]} ({unit})")
    ax.set_ylabel(f"{'xyz'[axes[1]]} ({unit})")
    bar_axes = make_axes_locatable(ax).append_axes("right", size="4%", pad=0.1)
    bar = figure.colorbar(collection, cax=bar_axes)
    top = max(abs(lo), abs(hi))
    power = int(np.floor(np.log10(top))) if top > 0 else 0
    if power < -2 or power > 3:  # the scale goes into the unit, not over the title
        from matplotlib.ticker import FuncFormatter

        bar.formatter = FuncFormatter(lambda v, _: f"{v / 10.0**power:g}")
        label = label.replace("(", f"(1e{power} ", 1) if "(" in label else f"{label} (1e{power})"
    bar.update_ticks()
    bar.set_label(label)


def _slice_title(case: Path, time: str, normal: str, cut: Any, up: str | None) -> str:
    bounds = np.asarray(cut.bounds).reshape(3, 2)
    at = float(bounds[_AXIS[normal]].mean())
    scale, unit = _length_unit(float(np.max(bounds[:, 1] - bounds[:, 0])))
    gravity = f", gravity -{up}" if up else ""
    return f"{case.name}, t = {time}, slice {normal} = {at * scale:.4g} {unit}{gravity}"


def _figure(
    window_size: Sequence[int] | None,
    cut: Any = None,
    axes: tuple[int, int] = (0, 1),
    panels: int = 1,
) -> Any:
    """A figure of ``window_size`` pixels, or sized to the slice's aspect ratio."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100
    if window_size is None:
        bounds = np.asarray(cut.bounds).reshape(3, 2)
        width, height = (bounds[i, 1] - bounds[i, 0] for i in axes)
        aspect = float(np.clip(width / height, 0.25, 4.0))
        panel_height = 6.0 if aspect < 1.5 else 4.0
        size = (panels * (panel_height * aspect + 2.2) + 0.3, panel_height + 1.0)
    else:
        size = (window_size[0] / dpi, window_size[1] / dpi)
    figure = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(figure)
    return figure


def render_field(
    case: PathLike,
    field: str = "alpha.particles",
    time: str = "0",
    path: PathLike | None = None,
    normal: str = "z",
    origin: Sequence[float] | None = None,
    component: str | None = None,
    clim: Sequence[float] | None = None,
    cmap: str = "viridis",
    show_edges: bool = True,
    window_size: Sequence[int] | None = None,
    at: float | None = None,
    up: str | None = None,
) -> Path:
    """Draw a cell field on a slice to a PNG: lengths on the axes, the colour bar beside it.

    Parameters
    ----------
    case
        The case.
    field
        A volume field of ``<case>/<time>/``; vectors are shown as magnitude (said on the colour
        bar) or ``component``.
    time
        Time folder.
    path
        Output PNG; default ``<case>/postProcessing/plots/<field>_<time>_<normal>.png``.
    normal
        Slice normal ``x``, ``y`` or ``z``.
    origin
        A point of the slice plane; default the mesh centre.
    component
        ``x``, ``y`` or ``z`` of a vector field (default: magnitude).
    clim
        Colour range; default the data range (from 0 for a non-negative field).
    cmap
        Matplotlib colour map name.
    show_edges
        Draw cell edges.
    window_size
        Image size in pixels; default from the slice's aspect ratio.
    at
        Position of the slice along ``normal`` (m); default mid-domain.
    up
        The axis drawn upwards (against gravity); default against ``constant/g`` when it lies
        in the slice, else the slice's last axis (y of a z slice, z of the others).

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    case = Path(case)
    grid = foam_grid(case, time, [field])
    up = up or gravity_up(case)
    cut = _cut(grid, normal, _origin(grid, normal, at, origin))
    values, label = _values(cut, field, component, field_unit(case, time, field))
    axes = _plane_axes(normal, up)
    figure = _figure(window_size, cut, axes)
    ax = figure.add_subplot()
    _draw_slice(figure, ax, cut, values, label, axes, clim, cmap, show_edges)
    shown_up = up if up is not None and _AXIS[up] == axes[1] else None
    ax.set_title(_slice_title(case, time, normal, cut, shown_up), fontsize=9)
    figure.tight_layout()
    suffix = "" if component is None else f"_{component}"
    out = _output(case, path, f"{field}{suffix}_{time}_{normal}")
    figure.savefig(out)
    return out


def sample_line(
    case: PathLike,
    field: str,
    start: Sequence[float],
    end: Sequence[float],
    n: int = 400,
    time: str = "0",
    grid: Any = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Cell values along a straight line: the value of the cell holding each sample point.

    Returns
    -------
    distance, values, cells
        ``(n,)`` distance from ``start`` (m), the field (``(n,)`` or ``(n, 3)``; NaN outside
        the mesh) and the cell of each point (-1 outside).
    """
    grid = grid if grid is not None else foam_grid(case, time, [field])
    a, b = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    t = np.linspace(0.0, 1.0, n)
    points = a + t[:, None] * (b - a)
    cells = np.asarray(grid.find_containing_cell(points), dtype=np.int64)
    missed = np.flatnonzero(cells < 0)
    if missed.size:  # points on the mesh boundary (a wall at the line's end): nudge inwards
        mid = 0.5 * (a + b)
        nudged = points[missed] + 1e-6 * (mid - points[missed])
        cells[missed] = np.asarray(grid.find_containing_cell(nudged), dtype=np.int64)
    values = np.asarray(grid.cell_data[field], dtype=np.float64)[np.maximum(cells, 0)]
    values[cells < 0] = np.nan
    return t * float(np.linalg.norm(b - a)), values, cells


def processor_of_cells(case: PathLike) -> npt.NDArray[np.int64] | None:
    """The rank of every cell of the last decomposition (``processor*/.../cellProcAddressing``),
    or ``None`` if the case is not decomposed."""
    from ._decompose import cell_ranks, processor_count

    nprocs = processor_count(case)
    if nprocs == 0:
        return None
    try:
        return cell_ranks(case, nprocs)
    except ConfigError:
        return None


def plot_profile(
    case: PathLike,
    fields: str | Sequence[str] = "alpha.particles",
    start: Sequence[float] = (0.0, 0.0, 0.0),
    end: Sequence[float] = (1.0, 0.0, 0.0),
    n: int = 400,
    time: str = "0",
    path: PathLike | None = None,
    component: int | None = None,
    reference: tuple[npt.ArrayLike, npt.ArrayLike, str] | None = None,
    processors: bool = False,
) -> Path:
    """Line profile of cell fields, marking the mesh's ends (walls) and, if asked, processor
    boundaries.

    Parameters
    ----------
    case
        The case.
    fields
        One field or several (drawn together).
    start, end
        The line's end points (m).
    n
        Samples along the line.
    time
        Time folder.
    path
        Output PNG; default ``<case>/postProcessing/plots/profile_<field>_<time>.png``.
    component
        For vector fields: 0, 1 or 2 (default the magnitude).
    reference
        Optional ``(distance, values, label)`` curve (e.g. an exact solution).
    processors
        Mark where the line crosses from one rank's cells to another's (a decomposed case).

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    case = Path(case)
    names = [fields] if isinstance(fields, str) else list(fields)
    grid = foam_grid(case, time, names)
    figure = Figure(figsize=(7.0, 4.0), dpi=120)
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    cells = np.empty(0, dtype=np.int64)
    s = np.empty(0)
    labels: list[str] = []
    scale, unit = 1.0, "m"
    for name in names:
        s, values, cells = sample_line(case, name, start, end, n, time, grid)
        unit = field_unit(case, time, name)
        label = f"{name} ({unit})"
        if values.ndim == 2:
            if component is None:
                values, label = np.linalg.norm(values, axis=1), f"|{name}|, magnitude ({unit})"
            else:
                values, label = values[:, component], f"{name}, {'xyz'[component]} ({unit})"
        labels.append(label)
        scale, unit = _length_unit(float(s[-1]) if s.size else 1.0)
        ax.plot(s * scale, values, label=label, drawstyle="steps-mid")
    if reference is not None:
        ax.plot(
            np.asarray(reference[0]) * scale, np.asarray(reference[1]), "k--", label=reference[2]
        )
    inside = np.flatnonzero(cells >= 0)
    if inside.size:
        for edge in (s[inside[0]], s[inside[-1]]):
            ax.axvline(edge * scale, color="k", lw=1.5)
        ax.plot([], [], color="k", lw=1.5, label="mesh boundary")
    ranks = processor_of_cells(case) if processors else None
    if ranks is not None and inside.size:
        r = ranks[cells[inside]]
        crossings = np.flatnonzero(np.diff(r))
        for k in crossings:
            x = 0.5 * (s[inside[k]] + s[inside[k + 1]]) * scale
            ax.axvline(x, color="tab:red", ls=":", lw=1.2)
        if crossings.size:
            ax.plot([], [], color="tab:red", ls=":", label="processor boundary")
    a = ", ".join(f"{float(v) * scale:.4g}" for v in start)
    b = ", ".join(f"{float(v) * scale:.4g}" for v in end)
    ax.set_xlabel(f"distance along the line ({unit}), from ({a}) to ({b}) {unit}")
    ax.set_ylabel(labels[0] if len(labels) == 1 else "value")
    ax.set_title(f"{case.name}, t = {time}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figure.tight_layout()
    out = _output(case, path, f"profile_{names[0]}_{time}")
    figure.savefig(out)
    return out


def pcm_field(
    case: PathLike, time: str = "0", cloud: str = DEFAULT_CLOUD, grid: Any = None
) -> npt.NDArray[np.float64]:
    """The particle-centroid (PCM) solid fraction: each particle's volume in the cell that
    holds its centre, divided by the cell volume -- the field before smoothing.

    Cells are found with VTK's locator; a centre exactly on a face may go to either
    neighbour (the utility's own tie-break differs), which matters for a picture only.
    """
    case = Path(case)
    grid = grid if grid is not None else foam_grid(case, time)
    particles = read_cloud(case, time, cloud)
    cells = np.asarray(grid.find_containing_cell(particles.positions), dtype=np.int64)
    volumes = cell_volumes(case)
    if np.any(cells < 0):
        raise ConfigError(f"{case}: {int((cells < 0).sum())} particles are outside the mesh")
    solid = np.bincount(cells, weights=particles.volumes, minlength=len(volumes))
    return solid / volumes


def plot_pcm_vs_smoothed(
    case: PathLike,
    time: str = "0",
    path: PathLike | None = None,
    normal: str = "z",
    origin: Sequence[float] | None = None,
    cloud: str = DEFAULT_CLOUD,
    window_size: Sequence[int] | None = None,
    at: float | None = None,
    up: str | None = None,
) -> Path:
    """Side by side on the same slice: PCM (:func:`pcm_field`) and the smoothed
    ``alpha.<cloud>``, each on its own colour range (labelled), so the smoothed field is not
    lost on PCM's much larger maximum.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    case = Path(case)
    field = f"alpha.{cloud}"
    grid = foam_grid(case, time, [field])
    grid.cell_data["PCM"] = pcm_field(case, time, cloud, grid)
    up = up or gravity_up(case)
    cut = _cut(grid, normal, _origin(grid, normal, at, origin))
    axes = _plane_axes(normal, up)
    figure = _figure(window_size, cut, axes, panels=2)
    for column, (name, title) in enumerate(
        (("PCM", "PCM (particle centroid)"), (field, "smoothed"))
    ):
        ax = figure.add_subplot(1, 2, column + 1)
        values = np.asarray(cut.cell_data[name], dtype=np.float64)
        whole = np.asarray(grid.cell_data[name], dtype=np.float64)
        _draw_slice(figure, ax, cut, values, f"{field} (-)", axes, None, "viridis", True)
        ax.set_title(
            f"{title}, its own colour range\nslice {values.min():.3g} to {values.max():.3g}, "
            f"whole mesh max {whole.max():.3g}",
            fontsize=9,
        )
    shown_up = up if up is not None and _AXIS[up] == axes[1] else None
    figure.suptitle(_slice_title(case, time, normal, cut, shown_up), fontsize=10)
    figure.tight_layout()
    out = _output(case, path, f"pcm_vs_smoothed_{time}_{normal}")
    figure.savefig(out)
    return out
