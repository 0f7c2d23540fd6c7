"""The rows: a method's dictionary (utility) or pipeline, the peer baseline, the route lists."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

from .._settings import AggregateSettings
from ._config import D_P

if TYPE_CHECKING:
    from .measure import Bench


@dataclasses.dataclass
class Method:
    """One configuration of a method; ``kind`` is utility, pipeline or scipy."""

    label: str
    family: str
    kind: str = "utility"
    seeding: str = "centroid"
    smoothing: str = "implicitEuler"
    n_steps: int = 6
    solver: dict[str, Any] = dataclasses.field(
        default_factory=lambda: {
            "solver": "PCG",
            "preconditioner": "DIC",
            "tolerance": 1e-10,
            "relTol": 0,
        }
    )
    reuse: bool | None = None  # None: leave the utility's default

    def solves_per_component(self) -> float:
        if self.smoothing == "none" or self.kind == "scipy":
            return 0.0
        if self.smoothing == "richardson":
            return 1.5 * self.n_steps
        if self.smoothing in ("explicitEuler", "chebyshev", "default"):
            return 0.0
        return float(self.n_steps)

    def settings(self, bandwidth_rel: float, all_fields: bool, reuse_ok: bool) -> AggregateSettings:
        """The method's ``diffusionAggregateDict`` for ``b = bandwidth_rel d_p``."""
        outputs = ["alpha", "U", "F"] if all_fields else ["alpha"]
        if self.smoothing == "default":
            # what a user gets: no seeding, smoothing, scheme or solver entries at all
            return AggregateSettings(cloud="particles", outputs=outputs, bandwidth=bandwidth_rel)
        coeffs: dict[str, dict[str, Any]] = {}
        if self.seeding == "gaussianKernel":
            coeffs["gaussianKernel"] = {"bandwidth": bandwidth_rel * D_P}
        if self.smoothing == "chebyshev":
            coeffs["chebyshev"] = {}
        elif self.smoothing != "none":
            coeffs[self.smoothing] = {"nSteps": self.n_steps}
        settings = AggregateSettings(
            cloud="particles",
            outputs=outputs,
            seeding=self.seeding,
            smoothing=self.smoothing,
            laplacian="Gauss linear uncorrected",
            solver={**self.solver, "maxIter": 1000},
            coeffs=coeffs,
            reuseMatrix=self.reuse if reuse_ok else None,
        )
        return settings.with_bandwidth(bandwidth_rel, "relative", diameter="mean")


def pcg(tol: float) -> dict[str, Any]:
    return {"solver": "PCG", "preconditioner": "DIC", "tolerance": tol, "relTol": 0}


def gamg(tol: float) -> dict[str, Any]:
    return {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": tol, "relTol": 0}


#: the configuration a user gets: the utility's defaults (firstMoment + smoothing auto)
DEFAULT = Method("the default (firstMoment + auto)", "default", seeding="", smoothing="default")
#: the super-time-stepping integrator alone (PCM seeding, as the baseline)
CHEBYSHEV = Method("chebyshev, PCM seeding", "chebyshev", smoothing="chebyshev", n_steps=0)
EXPLICIT = Method(
    "explicitEuler N=auto (stable limit)", "explicitEuler", smoothing="explicitEuler", n_steps=0
)
BASELINE = Method("SediFoam-style: IE N=6, PCG/DIC 1e-10, reassembled", "baseline", reuse=False)


GAMG_ROUTE = Method(
    "IE N=6, GAMG 1e-04, matrix reused",
    "implicitEuler",
    solver={"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-4, "relTol": 0},
    reuse=True,
)


@dataclasses.dataclass
class Row:
    """One measured row of the table."""

    group: str
    scene: str
    cells: int
    particles: int
    b: float
    fields: str
    method: str
    family: str
    ranks: int
    n_steps: int | None
    solves: float
    wall: float = math.nan
    cpu: float = math.nan
    read: float = math.nan
    locate: float = math.nan
    seed: float = math.nan
    smooth: float = math.nan
    write: float = math.nan
    mesh: float = math.nan  # start-up: the case, its times and the mesh (summary's startUp)
    setup: float = math.nan  # start-up: the dictionary and the models (summary's startUp)
    total: float = math.nan
    aggregation: float = math.nan
    iterations: int = 0
    explicit_steps: int = 0  # explicit Euler steps, all components
    stages: int = 0  # chebyshev matrix products (each for all fields at once)
    stencil: str = ""  # chebyshev: lattice or ldu
    fused: bool = False  # chebyshev: each stage one pass (a lattice box, walls adding nothing)
    rss_mb: float = math.nan
    err_alpha: float = math.nan
    err_momentum: float = math.nan
    err_force: float = math.nan
    conservation: float = math.nan
    negative_cells: int = 0
    note: str = ""

    @property
    def err_max(self) -> float:
        errs = [e for e in (self.err_alpha, self.err_momentum, self.err_force) if not math.isnan(e)]
        return max(errs) if errs else math.nan


def _routes(bench: Bench, quick: bool) -> list[Method]:
    """Speed routes for eps + u + F at b = 6 (the first is the peer baseline)."""

    def ie(n: int, solver: dict[str, Any], reuse: bool = True, seeding: str = "centroid") -> Method:
        name = f"{solver['solver']}{'/DIC' if solver['solver'] == 'PCG' else ''} {solver['tolerance']:.0e}"
        prefix = "firstMoment + " if seeding != "centroid" else ""
        family = "firstMoment" if seeding != "centroid" else "implicitEuler"
        return Method(
            f"{prefix}IE N={n}, {name}" + (", matrix reused" if reuse else ""),
            family,
            seeding=seeding,
            n_steps=n,
            solver=solver,
            reuse=reuse,
        )

    def rich(n: int, solver: dict[str, Any], seeding: str = "centroid") -> Method:
        prefix = "firstMoment + " if seeding != "centroid" else ""
        return Method(
            f"{prefix}Richardson N={n}, PCG/DIC {solver['tolerance']:.0e}, matrix reused",
            "firstMoment" if seeding != "centroid" else "richardson",
            seeding=seeding,
            smoothing="richardson",
            n_steps=n,
            solver=solver,
            reuse=True,
        )

    explicit = EXPLICIT
    if quick:
        routes = [BASELINE, DEFAULT, CHEBYSHEV, ie(6, pcg(1e-4)), ie(6, pcg(1e-3)), explicit]
    else:
        routes = [
            BASELINE,
            DEFAULT,
            CHEBYSHEV,
            rich(6, pcg(1e-12), seeding="firstMoment"),
            ie(6, pcg(1e-10)),
            ie(6, pcg(1e-6), reuse=False),
            ie(6, pcg(1e-6)),
            ie(6, pcg(1e-4)),
            ie(6, pcg(1e-3)),
            ie(6, pcg(1e-2)),
            ie(6, gamg(1e-4)),
            explicit,
            rich(4, pcg(1e-4)),
            rich(4, pcg(1e-4), seeding="firstMoment"),
            ie(4, pcg(1e-4), seeding="firstMoment"),
        ]
    # without reuseMatrix in this build, a "reused" route is the plain one: drop duplicates
    out, seen = [], set()
    for m in routes:
        if m.reuse and not bench.reuse_ok:
            m = dataclasses.replace(m, reuse=None, label=m.label.replace(", matrix reused", ""))
        key = m.settings(6, True, bench.reuse_ok).text()
        if key not in seen:
            seen.add(key)
            out.append(m)
    return out


def _sweep(quick: bool, solver: dict[str, Any], reuse: bool | None) -> list[Method]:
    """Every integrator the utility may have, N from 1 to 64 (eps only)."""
    tol = f"{solver.get('solver')} {solver.get('tolerance'):.0e}"
    ns = {
        "implicitEuler": [1, 2, 4, 8, 16, 32, 64],
        "crankNicolson": [2, 4, 8, 16, 64],
        "explicitEuler": [0, 64],
        "richardson": [2, 4, 8, 16],
    }
    fm = {"implicitEuler": [4, 8], "richardson": [4, 8]}
    if quick:
        ns = {
            "implicitEuler": [1, 4, 16],
            "crankNicolson": [8],
            "explicitEuler": [0],
            "richardson": [4],
        }
        fm = {"richardson": [4]}
    methods = [Method("PCM (no smoothing)", "PCM", smoothing="none", n_steps=0)]
    for smoothing, values in ns.items():
        for n in values:
            name = f"{smoothing} N={n if n else 'auto'}, {tol}"
            methods.append(
                Method(name, smoothing, smoothing=smoothing, n_steps=n, solver=solver, reuse=reuse)
            )
    for smoothing, values in fm.items():
        for n in values:
            methods.append(
                Method(
                    f"firstMoment + {smoothing} N={n}, {tol}",
                    "firstMoment",
                    seeding="firstMoment",
                    smoothing=smoothing,
                    n_steps=n,
                    solver=solver,
                    reuse=reuse,
                )
            )
    return methods


def _tolerance_rows(quick: bool, reuse: bool | None) -> list[Method]:
    """Why loose tolerances are not eligible: few large steps are far from converged."""
    cases = [(1, 1e-2)] if quick else [(1, 1e-3), (1, 1e-2), (2, 1e-2), (6, 1e-2), (6, 1e-3)]
    return [
        Method(
            f"implicitEuler N={n}, PCG {tol:.0e} (tolerance study)",
            "implicitEuler",
            n_steps=n,
            solver=pcg(tol),
            reuse=reuse,
        )
        for n, tol in cases
    ]


def kernel_method(b: float) -> Method:
    return Method(
        "direct Gaussian kernel summation (3σ, normalised)",
        "kernel",
        seeding="gaussianKernel",
        smoothing="none",
        n_steps=0,
    )
