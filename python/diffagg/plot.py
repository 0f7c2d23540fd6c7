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
from ._runner import cell_volumes, read_field
from ._scenes import mesh_cell_count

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


def _scalars(grid: Any, field: str, component: str | None) -> str:
    values = np.asarray(grid.cell_data[field])
    if values.ndim == 1:
        return field
    label = f"{field} {component or 'magnitude'}"
    if component is None:
        grid.cell_data[label] = np.linalg.norm(values, axis=1)
    else:
        grid.cell_data[label] = values[:, _AXIS[component]]
    return label


def _cut(grid: Any, normal: str, origin: Sequence[float] | None) -> Any:
    if normal not in _AXIS:
        raise ConfigError(f"slice normal must be x, y or z, not {normal!r}")
    centre = np.asarray(grid.center if origin is None else origin, dtype=np.float64)
    bounds = np.asarray(grid.bounds).reshape(3, 2)
    thickness = bounds[:, 1] - bounds[:, 0]
    if thickness[_AXIS[normal]] <= 0:
        return grid
    return grid.slice(normal=normal, origin=centre)


def _view(plotter: Any, normal: str) -> None:
    {"x": plotter.view_yz, "y": plotter.view_xz, "z": plotter.view_xy}[normal]()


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
    window_size: Sequence[int] = (900, 800),
) -> Path:
    """Render a cell field on a slice (through 3D cases) to a PNG, off screen.

    Parameters
    ----------
    case
        The case.
    field
        A volume field of ``<case>/<time>/``; vectors are shown as magnitude or ``component``.
    time
        Time folder.
    path
        Output PNG; default ``<case>/postProcessing/plots/<field>_<time>.png``.
    normal
        Slice normal ``x``, ``y`` or ``z`` (a 2D case is shown whole, seen along ``normal``).
    origin
        A point of the slice plane; default the mesh centre.
    component
        ``x``, ``y`` or ``z`` of a vector field (default: magnitude).
    clim
        Colour range; default the data range.
    cmap
        Matplotlib colour map name.
    show_edges
        Draw cell edges.
    window_size
        Image size in pixels.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    pv = _pyvista()
    case = Path(case)
    grid = foam_grid(case, time, [field])
    label = _scalars(grid, field, component)
    cut = _cut(grid, normal, origin)
    out = _output(case, path, f"{field}_{time}_{normal}")
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        plotter.add_mesh(
            cut,
            scalars=label,
            preference="cell",
            cmap=cmap,
            clim=clim,
            show_edges=show_edges,
            edge_color="gray",
            scalar_bar_args={"title": label},
        )
        plotter.add_text(f"{case.name}  t = {time}", font_size=10)
        _view(plotter, normal)
        plotter.screenshot(str(out))
    finally:
        plotter.close()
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
) -> Path:
    """Line profile of cell fields, marking processor boundaries and the mesh's ends (walls).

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
    for name in names:
        s, values, cells = sample_line(case, name, start, end, n, time, grid)
        if values.ndim == 2:
            values = np.linalg.norm(values, axis=1) if component is None else values[:, component]
        ax.plot(s, values, label=name, drawstyle="steps-mid")
    if reference is not None:
        ax.plot(np.asarray(reference[0]), np.asarray(reference[1]), "k--", label=reference[2])
    inside = np.flatnonzero(cells >= 0)
    if inside.size:
        for edge in (s[inside[0]], s[inside[-1]]):
            ax.axvline(edge, color="k", lw=1.5)
    ranks = processor_of_cells(case)
    if ranks is not None and inside.size:
        r = ranks[cells[inside]]
        crossings = np.flatnonzero(np.diff(r))
        for k in crossings:
            x = 0.5 * (s[inside[k]] + s[inside[k + 1]])
            ax.axvline(x, color="tab:red", ls=":", lw=1.2)
        if crossings.size:
            ax.plot([], [], color="tab:red", ls=":", label="processor boundary")
    ax.set_xlabel(f"distance from {tuple(float(v) for v in start)} (m)")
    ax.set_ylabel(names[0] if len(names) == 1 else "value")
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
    window_size: Sequence[int] = (1600, 750),
) -> Path:
    """Side by side, same colour scale: PCM (:func:`pcm_field`) and the smoothed
    ``alpha.<cloud>``, on the same slice.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    pv = _pyvista()
    case = Path(case)
    field = f"alpha.{cloud}"
    grid = foam_grid(case, time, [field])
    grid.cell_data["PCM"] = pcm_field(case, time, cloud, grid)
    top = float(max(grid.cell_data["PCM"].max(), grid.cell_data[field].max()))
    cut = _cut(grid, normal, origin)
    out = _output(case, path, f"pcm_vs_smoothed_{time}_{normal}")
    plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=list(window_size))
    try:
        for column, (name, title) in enumerate((("PCM", "PCM"), (field, "smoothed"))):
            plotter.subplot(0, column)
            plotter.add_mesh(
                cut.copy(),
                scalars=name,
                preference="cell",
                clim=(0.0, top),
                cmap="viridis",
                show_edges=True,
                edge_color="gray",
                scalar_bar_args={"title": f"{title} alpha"},
            )
            plotter.add_text(f"{title}: max {float(grid.cell_data[name].max()):.3g}", font_size=10)
            _view(plotter, normal)
        plotter.screenshot(str(out))
    finally:
        plotter.close()
    return out
