"""Particle clouds for tests, demos and the benchmark: numpy arrays (positions, diameters;
velocities and forces from :func:`particle_vectors`), exactly reproducible for a given seed.

:data:`CLOUDS` maps each cloud kind of :func:`diffagg.make_scene` to its description and its
builder.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._exceptions import ConfigError

Vec3 = Sequence[float]
_AXES = "xyz"

__all__ = [
    "CLOUDS",
    "CloudKind",
    "CloudRequest",
    "clustered_cloud",
    "diameter_distribution",
    "lattice_cloud",
    "particle_vectors",
    "plug_cloud",
    "polydisperse_cloud",
    "random_cloud",
    "random_particles",
    "wall_cloud",
]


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


def random_particles(
    n: int, lo: npt.ArrayLike, hi: npt.ArrayLike, d: float, seed: int = 0
) -> dict[str, npt.NDArray[np.float64]]:
    """Positions uniform in ``lo``-``hi`` (centres: spheres may cross the bounds), diameters
    ``d``, velocities ~ N(0, 1) and forces ~ N(0, 1e-3) of a reproducible random cloud, as
    :func:`diffagg.write_cloud` keywords (the hard cases' cloud)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(lo, hi, size=(n, 3))
    return {
        "positions": x,
        "diameters": np.full(n, d),
        "velocities": rng.normal(size=(n, 3)),
        "forces": rng.normal(size=(n, 3)) * 1e-3,
    }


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


# ------------------------------------------------------------------------------------ registry
@dataclass(frozen=True)
class CloudRequest:
    """What :func:`diffagg.make_scene` asks of a cloud kind: the case and its mesh's cells and
    lengths per axis, the box ``lo``-``hi``, the diameter, the particle count of the random
    kinds, the lattice's particles per cell, the seed and the wall a wall cloud lines."""

    case: Path
    counts: list[int]
    sizes: list[float]
    lo: npt.NDArray[np.float64]
    hi: npt.NDArray[np.float64]
    d: float
    n: int
    per_cell: int | Sequence[int]
    seed: int
    wall: str
    structured: bool


Positions = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]


@dataclass(frozen=True)
class CloudKind:
    """A cloud kind: its description, its builder (positions and diameters), and its default
    diameter in cells."""

    description: str
    build: Callable[[CloudRequest], Positions]
    diameter_cells: float = 1.0


def _lattice(r: CloudRequest) -> Positions:
    if r.structured:
        return lattice_cloud(r.counts, r.d, r.sizes, per_cell=r.per_cell)
    from ._runner import cell_centres

    per_cell = r.per_cell
    k = per_cell if isinstance(per_cell, (int, np.integer)) else int(np.prod(per_cell))
    return lattice_cloud(cell_centres(r.case), r.d, per_cell=int(k))


def _random(r: CloudRequest) -> Positions:
    return random_cloud(r.n, (r.lo, r.hi), r.d, seed=r.seed)


def _clustered(r: CloudRequest) -> Positions:
    return clustered_cloud(r.n, (r.lo, r.hi), r.d, seed=r.seed)


def _plug(r: CloudRequest) -> Positions:
    mid = (r.lo + r.hi) / 2
    half = np.maximum((r.hi - r.lo) / 4, r.d)
    return plug_cloud((np.maximum(r.lo, mid - half), np.minimum(r.hi, mid + half)), r.d)


def _wall(r: CloudRequest) -> Positions:
    return wall_cloud((r.lo, r.hi), r.d, r.wall)


def _polydisperse(r: CloudRequest) -> Positions:
    return polydisperse_cloud(r.n, (r.lo, r.hi), "lognormal", seed=r.seed, median=r.d, sigma=0.3)


#: cloud kinds of :func:`diffagg.make_scene`: name -> description and builder
CLOUDS: dict[str, CloudKind] = {
    "lattice": CloudKind(
        "k particles per cell: a uniform box lattice, or at the cell centres", _lattice
    ),
    "random": CloudKind("uniform random, each sphere inside the domain", _random),
    "clustered": CloudKind("three Gaussian blobs", _clustered),
    "plug": CloudKind("a dense fcc plug (solid fraction 0.74) in the middle of the domain", _plug),
    "wall": CloudKind("one layer of touching spheres on a wall", _wall),
    "polydisperse": CloudKind("random, lognormal diameters (median d, sigma 0.3)", _polydisperse),
    "large": CloudKind("random particles 2.5 cells wide", _random, diameter_cells=2.5),
}
