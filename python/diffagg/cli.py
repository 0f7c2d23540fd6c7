"""Command line: ``diffagg run`` and ``diffagg demo``."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ._case import write_aggregate_dict, write_control_dict, write_fv_schemes, write_fv_solution
from ._cloud import Cloud, read_cloud, write_cloud
from ._exceptions import DiffaggError
from ._runner import cell_volumes, read_field, run_aggregate
from ._scenes import box_mesh, random_cloud

#: relative tolerance of the conservation and serial-versus-parallel checks of ``demo``
DEMO_TOLERANCE = 1e-8


def _run(args: argparse.Namespace) -> int:
    summary = run_aggregate(args.case, nprocs=args.np, time=args.time)
    print(json.dumps(summary, indent=2))
    return 0


def _build_demo(case: Path, cells: int, seed: int) -> Cloud:
    """A box of cells^3 wall-bounded cells, dx = d_p, random particles at ~30 % solid fraction."""
    d = 1e-3
    length = cells * d
    box_mesh(case, (cells,) * 3, (length,) * 3, patches="wall")
    write_control_dict(case, binary=True)
    write_fv_schemes(case, laplacian="Gauss linear uncorrected")
    write_fv_solution(case)
    n = round(0.30 * length**3 / (np.pi * d**3 / 6))
    positions, diameters = random_cloud(n, ((0, 0, 0), (length,) * 3), d, seed=seed)
    rng = np.random.default_rng(seed + 1)
    write_cloud(case, positions, diameters, rng.normal(0, 0.1, (n, 3)), rng.normal(0, 1e-6, (n, 3)))
    write_aggregate_dict(
        case,
        cloud="particles",
        outputs=["alpha", "U", "F"],
        outsideParticles="error",
        bandwidth=6,
        bandwidthMode="relative",
        diameter="mean",
        smoothing="implicitEuler",
        implicitEulerCoeffs={"nSteps": 8},
        laplacian='"Gauss linear uncorrected"',
        solver={
            "solver": "PCG",
            "preconditioner": "DIC",
            "tolerance": 1e-12,
            "relTol": 0,
            "maxIter": 1000,
        },
        alphaMin=1e-12,
    )
    return read_cloud(case)


def _balance(case: Path, cloud: Cloud) -> dict[str, float]:
    """Cell integrals versus particle sums, relative to the particle sums."""
    volumes = cell_volumes(case)
    alpha = read_field(case, "0", "alpha.particles")
    velocity = read_field(case, "0", "U.particles")
    force = read_field(case, "0", "F.particles")
    vp = cloud.volumes
    solid = vp.sum()
    momentum = (vp[:, None] * cloud.velocities).sum(axis=0)
    f_total = cloud.forces.sum(axis=0)
    return {
        "sum Vp": solid,
        "sum alpha V": float(alpha @ volumes),
        "alpha error": abs(alpha @ volumes - solid) / solid,
        "U error": float(
            np.abs((alpha * volumes) @ velocity - momentum).max()
            / np.abs(vp[:, None] * cloud.velocities).sum(axis=0).max()
        ),
        "F error": float(
            np.abs(volumes @ force + f_total).max() / np.abs(cloud.forces).sum(axis=0).max()
        ),
        "alpha max": float(alpha.max()),
        "alpha min": float(alpha.min()),
    }


def _demo(args: argparse.Namespace) -> int:
    case = Path(args.folder)
    start = time.perf_counter()
    cloud = _build_demo(case, args.cells, args.seed)
    print(f"demo case {case}: {args.cells}^3 cells, {len(cloud)} particles, d = dx = 1 mm")
    failures = []
    fields = {}
    for nprocs in (1, args.np):
        summary = run_aggregate(case, nprocs=nprocs, time="0")
        numbers = _balance(case, cloud)
        fields[nprocs] = read_field(case, "0", "alpha.particles")
        print(f"\n--- {nprocs} rank(s): summary.json\n{json.dumps(summary, indent=2)}")
        print(f"--- {nprocs} rank(s): cell integrals vs particle sums (Python side)")
        for key, value in numbers.items():
            print(f"    {key:<12} {value:.17g}")
        for key in ("alpha error", "U error", "F error"):
            if not numbers[key] <= DEMO_TOLERANCE:
                failures.append(f"{nprocs} rank(s): {key} {numbers[key]:.3g} > {DEMO_TOLERANCE}")
    diff = float(np.abs(fields[1] - fields[args.np]).max() / np.abs(fields[1]).max())
    print(f"\nserial vs {args.np} ranks: max |alpha difference| / max alpha = {diff:.3g}")
    if not diff <= DEMO_TOLERANCE:
        failures.append(f"serial and parallel alpha differ by {diff:.3g} > {DEMO_TOLERANCE}")
    print(f"time: {time.perf_counter() - start:.1f} s")
    for failure in failures:
        print(f"FAIL: {failure}")
    print("FAIL" if failures else "PASS")
    return 1 if failures else 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="diffagg", description=__doc__)
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run diffusionAggregate on a case and print its summary")
    run.add_argument("case", type=Path)
    run.add_argument("--np", type=int, default=1, help="MPI ranks (default 1)")
    run.add_argument("--time", default=None, help="time to process (default: the utility's)")
    run.set_defaults(func=_run)
    demo = sub.add_parser("demo", help="build the built-in scene, run serial and parallel, check")
    demo.add_argument("folder", type=Path, help="folder to build the demo case in")
    demo.add_argument("--np", type=int, default=2, help="MPI ranks of the parallel run")
    demo.add_argument("--cells", type=int, default=24, help="cells per direction (default 24)")
    demo.add_argument("--seed", type=int, default=1, help="random seed of the cloud")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``diffagg`` command.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error or a failed check.
    """
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except DiffaggError as exc:
        if args.debug:
            raise
        print(f"diffagg: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
