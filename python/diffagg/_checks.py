"""Checks of an aggregated case: conservation, serial-versus-parallel uniformity, boundedness,
positivity.

Each check returns :class:`CheckResult` objects -- the number measured, the limit it is held
to, and whether it passed -- computed independently of the utility: particle sums from the
cloud files, cell integrals from OpenFOAM's own cell volumes (:func:`diffagg.cell_volumes`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._cloud import DEFAULT_CLOUD, Cloud, read_cloud
from ._exceptions import ConfigError, PathLike
from ._meshes import check_mesh, mesh_cell_count
from ._runner import cell_volumes, output_fields, read_field, run_aggregate

__all__ = [
    "CheckResult",
    "check_boundedness",
    "check_conservation",
    "check_lattice_uniformity",
    "check_mesh_quality",
    "check_positivity",
    "check_serial_parallel",
    "compare_fields",
    "format_results",
    "run_checks",
]

#: default relative tolerance of the conservation checks
CONSERVATION_TOLERANCE = 1e-12
#: default relative tolerance of serial-versus-parallel and lattice uniformity
UNIFORMITY_TOLERANCE = 1e-10


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check.

    Attributes
    ----------
    name
        What was checked (``"volume conservation"`` ...).
    value
        The number measured (a relative error, a minimum, a maximum ...).
    limit
        The bound it is held to.
    passed
        Whether ``value`` is within ``limit`` (the direction depends on the check).
    details
        Further numbers (sums, counts, the volume above a limit ...).
    """

    name: str
    value: float
    limit: float
    passed: bool
    details: dict[str, float] = field(default_factory=dict)

    def __str__(self) -> str:
        status = "PASS" if self.passed else "FAIL"
        return f"{status}  {self.name:<40} {self.value:12.4g}  (limit {self.limit:.3g})"


def format_results(results: Sequence[CheckResult], details: bool = False) -> str:
    """A table of results, one line each (plus their details, indented)."""
    lines = []
    for result in results:
        lines.append(str(result))
        if details:
            lines.extend(f"      {k:<30} {v:.17g}" for k, v in result.details.items())
    return "\n".join(lines)


def _case(case: PathLike) -> Path:
    case = Path(case)
    mesh_cell_count(case)  # a clear error when the case or its mesh does not exist
    return case


def _cloud_name(case: Path, cloud: str | None) -> str:
    if cloud is not None:
        return cloud
    name = output_fields(case)[0]
    return name.split(".", 1)[1] if "." in name else DEFAULT_CLOUD


def _field(case: Path, time: str, name: str) -> npt.NDArray[np.float64] | None:
    path = case / str(time) / name
    return read_field(case, time, name) if path.is_file() else None


def _alpha(case: Path, time: str, cloud: str) -> npt.NDArray[np.float64]:
    alpha = _field(case, time, f"alpha.{cloud}")
    if alpha is None:
        raise ConfigError(
            f"{case / str(time) / f'alpha.{cloud}'} does not exist: run diffusionAggregate first"
        )
    return alpha


def check_conservation(
    case: PathLike,
    time: str = "0",
    cloud: str | None = None,
    tolerance: float = CONSERVATION_TOLERANCE,
    particles: Cloud | None = None,
) -> list[CheckResult]:
    """Global conservation of volume, momentum and force, from both sides.

    =====================  ===================================================================
    check                  value
    =====================  ===================================================================
    volume conservation    ``|sum(alpha V) - sum(V_p)| / sum(V_p)``
    momentum conservation  ``max_i |sum(alpha U_i V) - sum(V_p u_p,i)| / sum(V_p |u_p|)``
    force conservation     ``max_i |sum(F_i V) + sum(f_p,i)| / sum(|f_p|)`` (``F`` acts on the
                           fluid: the reaction to the fluid's force ``f_p`` on the particles)
    =====================  ===================================================================

    Momentum and force are checked when their fields (``U.<cloud>``, ``F.<cloud>``) and the
    cloud's ``U``/``f`` exist.

    Parameters
    ----------
    case
        The case (undecomposed; after a parallel run, the reconstructed fields).
    time
        Time folder.
    cloud
        Cloud name; default from ``system/diffusionAggregateDict``.
    tolerance
        Relative tolerance of each check.
    particles
        The cloud to compare with (default: read from ``<time>/lagrangian/<cloud>``).

    Returns
    -------
    list of CheckResult
    """
    case = _case(case)
    cloud = _cloud_name(case, cloud)
    cells = cell_volumes(case)
    data = particles if particles is not None else read_cloud(case, time, cloud)
    alpha = _alpha(case, time, cloud)
    vp = data.volumes
    solid = float(vp.sum())
    integral = float(alpha @ cells)
    err = abs(integral - solid) / solid
    results = [
        CheckResult(
            "volume conservation",
            err,
            tolerance,
            err <= tolerance,
            {"sum V_p": solid, "sum alpha V": integral},
        )
    ]
    velocity = _field(case, time, f"U.{cloud}")
    if velocity is not None and data.velocities is not None:
        particle = (vp[:, None] * data.velocities).sum(axis=0)
        cell = ((alpha * cells)[:, None] * velocity).sum(axis=0)
        scale = float((vp * np.linalg.norm(data.velocities, axis=1)).sum()) or 1.0
        err = float(np.abs(cell - particle).max() / scale)
        details = {f"sum V_p u_{c}": float(v) for c, v in zip("xyz", particle)}
        details.update({f"sum alpha U_{c} V": float(v) for c, v in zip("xyz", cell)})
        results.append(
            CheckResult("momentum conservation", err, tolerance, err <= tolerance, details)
        )
    force = _field(case, time, f"F.{cloud}")
    if force is not None and data.forces is not None:
        particle = data.forces.sum(axis=0)
        cell = (cells[:, None] * force).sum(axis=0)
        scale = float(np.linalg.norm(data.forces, axis=1).sum()) or 1.0
        err = float(np.abs(cell + particle).max() / scale)
        details = {f"sum f_{c}": float(v) for c, v in zip("xyz", particle)}
        details.update({f"sum F_{c} V": float(v) for c, v in zip("xyz", cell)})
        results.append(CheckResult("force conservation", err, tolerance, err <= tolerance, details))
    return results


def check_boundedness(
    case: PathLike,
    time: str = "0",
    cloud: str | None = None,
    packing_limit: float = 0.64,
) -> CheckResult:
    """``alpha <= packing_limit`` everywhere; how much of the field exceeds it.

    The value is ``max(alpha)``; details give the cells above the limit, their share of the
    mesh volume, and the solid volume above the limit ``sum(max(alpha - limit, 0) V)`` relative
    to the total solid volume.
    """
    case = _case(case)
    cloud = _cloud_name(case, cloud)
    alpha = _alpha(case, time, cloud)
    cells = cell_volumes(case)
    above = alpha > packing_limit
    excess = float(np.maximum(alpha - packing_limit, 0.0) @ cells)
    solid = float(alpha @ cells) or 1.0
    top = float(alpha.max())
    return CheckResult(
        "boundedness (alpha <= packing limit)",
        top,
        packing_limit,
        top <= packing_limit,
        {
            "cells above": float(above.sum()),
            "volume share of cells above": float(cells[above].sum() / cells.sum()),
            "solid volume above limit / solid": excess / solid,
            "min alpha": float(alpha.min()),
        },
    )


def check_positivity(
    case: PathLike,
    time: str = "0",
    cloud: str | None = None,
    tolerance: float = 1e-12,
) -> CheckResult:
    """``alpha >= 0``: the value is ``min(alpha) / max(alpha)``, held to ``>= -tolerance``."""
    case = _case(case)
    cloud = _cloud_name(case, cloud)
    alpha = _alpha(case, time, cloud)
    cells = cell_volumes(case)
    top = float(np.abs(alpha).max()) or 1.0
    low = float(alpha.min()) / top
    negative = alpha < 0
    return CheckResult(
        "positivity (min alpha / max alpha)",
        low,
        -tolerance,
        low >= -tolerance,
        {
            "min alpha": float(alpha.min()),
            "negative cells": float(negative.sum()),
            "negative volume": float(-(alpha[negative] @ cells[negative])),
        },
    )


def check_lattice_uniformity(
    case: PathLike,
    time: str = "0",
    cloud: str | None = None,
    tolerance: float = UNIFORMITY_TOLERANCE,
) -> CheckResult:
    """The uniform-lattice test: a cloud with the same solid volume in every cell of a uniform
    mesh must aggregate to a constant ``alpha`` -- serial or across processor boundaries.

    The value is ``(max(alpha) - min(alpha)) / mean(alpha)``.
    """
    case = _case(case)
    cloud = _cloud_name(case, cloud)
    alpha = _alpha(case, time, cloud)
    mean = float(alpha.mean())
    spread = float(alpha.max() - alpha.min()) / (abs(mean) or 1.0)
    return CheckResult(
        "lattice uniformity (spread / mean)",
        spread,
        tolerance,
        spread <= tolerance,
        {"mean alpha": mean, "min alpha": float(alpha.min()), "max alpha": float(alpha.max())},
    )


def compare_fields(
    name: str,
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    tolerance: float = UNIFORMITY_TOLERANCE,
) -> CheckResult:
    """``max |a - b| / max |a|`` of two cell fields (e.g. serial and parallel)."""
    first, second = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if first.shape != second.shape:
        raise ConfigError(f"{name}: fields of shapes {first.shape} and {second.shape} differ")
    scale = float(np.abs(first).max()) or 1.0
    diff = float(np.abs(first - second).max()) / scale
    return CheckResult(name, diff, tolerance, diff <= tolerance, {"max |a|": scale})


def check_serial_parallel(
    case: PathLike,
    nprocs: int = 2,
    time: str = "0",
    tolerance: float = UNIFORMITY_TOLERANCE,
    decomposition: str = "simple",
) -> list[CheckResult]:
    """Processor-boundary uniformity: run serial and on ``nprocs`` ranks, compare every field.

    The case's output fields end as the parallel run left them. Velocity fields are compared as
    ``alpha U`` (the momentum density): ``U`` itself is a ratio that is ill-defined where
    ``alpha`` is ~0, far from the particles.

    Returns
    -------
    list of CheckResult
        One per output field: ``max |serial - parallel| / max |serial|``.
    """
    case = _case(case)
    cells = mesh_cell_count(case)
    if nprocs > cells:
        raise ConfigError(f"cannot decompose {case} ({cells} cells) into {nprocs} subdomains")
    names = output_fields(case)

    def fields() -> dict[str, npt.NDArray[np.float64]]:
        out = {}
        alpha = next((n for n in names if n.startswith("alpha.")), None)
        weight = (
            read_field(case, time, alpha) if alpha and (case / time / alpha).is_file() else None
        )
        for name in names:
            if not (case / str(time) / name).is_file():
                continue
            values = read_field(case, time, name)
            if name.startswith("U.") and weight is not None:
                # U = (alpha u)/alpha is ill-conditioned where alpha ~ 0: compare alpha U
                out[f"alpha*{name}"] = weight[:, None] * values
            else:
                out[name] = values
        return out

    run_aggregate(case, nprocs=1, time=time)
    serial = fields()
    run_aggregate(case, nprocs=nprocs, time=time, decomposition=decomposition)
    parallel = fields()
    return [
        compare_fields(f"serial vs {nprocs} ranks: {name}", values, parallel[name], tolerance)
        for name, values in serial.items()
    ]


def check_mesh_quality(case: PathLike) -> CheckResult:
    """``checkMesh`` passes (``Mesh OK.``): value 0 when it does, 1 when it does not."""
    from ._exceptions import FoamError

    case = _case(case)
    try:
        check_mesh(case)
    except FoamError as exc:
        return CheckResult(f"checkMesh: {' '.join(exc.fatal_text.split())[:60]}", 1.0, 0.0, False)
    return CheckResult("checkMesh (Mesh OK.)", 0.0, 0.0, True)


def run_checks(
    case: PathLike,
    time: str = "0",
    cloud: str | None = None,
    tolerance: float = CONSERVATION_TOLERANCE,
    packing_limit: float = 0.64,
    lattice: bool = False,
) -> list[CheckResult]:
    """Conservation (volume, momentum, force), boundedness, positivity and, if asked, the
    lattice uniformity of an aggregated case.

    Returns
    -------
    list of CheckResult
    """
    results = check_conservation(case, time, cloud, tolerance)
    results.append(check_boundedness(case, time, cloud, packing_limit))
    results.append(check_positivity(case, time, cloud))
    if lattice:
        results.append(check_lattice_uniformity(case, time, cloud))
    return results
