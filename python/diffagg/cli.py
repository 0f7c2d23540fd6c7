"""diffagg: diffusion-based aggregation of DEM particles on OpenFOAM meshes.

Subcommands: ``scene`` (make a mesh and a cloud), ``import`` (DEM data into a case), ``run``
(diffusionAggregate serial or parallel), ``check`` (conservation, boundedness, positivity,
serial = parallel), ``plot`` (figures), ``demo`` (all of it on the built-in scene), ``bench``
(speed against error), ``bed`` (statistics of fluidised-bed runs: Case 4).
"""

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
from ._exceptions import ConfigError, DiffaggError
from ._runner import cell_volumes, read_field, run_aggregate
from ._scenes import CLOUDS, MESHES, box_mesh, make_scene, mesh_cell_count, random_cloud

#: relative tolerance of the conservation and serial-versus-parallel checks of ``demo``
DEMO_TOLERANCE = 1e-8


def _existing_case(case: Path, nprocs: int = 1) -> int:
    """Refuse a missing case, a case without a mesh, or more ranks than cells (before any file
    is written into it); return the number of cells."""
    cells = mesh_cell_count(case)
    if nprocs < 1:
        raise ConfigError(f"--np must be >= 1, not {nprocs}")
    if nprocs > cells:
        raise ConfigError(
            f"cannot decompose {case} ({cells} cells) into {nprocs} subdomains: "
            "more ranks than cells"
        )
    return cells


def _run(args: argparse.Namespace) -> int:
    _existing_case(args.case, args.np)
    if args.check_mesh:
        from ._scenes import check_mesh

        check_mesh(args.case)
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


def _scene(args: argparse.Namespace) -> int:
    if args.case.exists() and any(args.case.iterdir()) and not args.force:
        raise ConfigError(f"{args.case} exists and is not empty (use --force to build in it)")
    per_cell = args.per_cell[0] if len(args.per_cell) == 1 else tuple(args.per_cell)
    scene = make_scene(
        args.case,
        mesh=args.mesh,
        cloud=args.cloud,
        cells=args.cells,
        length=args.length,
        d=args.d,
        fraction=args.fraction,
        per_cell=per_cell,
        aspect=args.aspect,
        seed=args.seed,
        bandwidth=args.bandwidth,
    )
    cells = mesh_cell_count(scene.case)
    solid = float(scene.cloud.volumes.sum())
    print(
        f"scene {scene.case}: mesh {scene.mesh} ({cells} cells, checkMesh OK), "
        f"cloud {scene.cloud_kind} ({len(scene.cloud)} particles, solid volume {solid:.6g} m^3)"
    )
    if args.run:
        _existing_case(scene.case, args.np)
        run_aggregate(scene.case, nprocs=args.np)
        return _report(scene.case, "0", lattice=args.cloud == "lattice")
    return 0


def _import(args: argparse.Namespace) -> int:
    from .formats import import_dem

    options: dict[str, object] = {}
    for key in ("units", "dt", "diameter", "parcels"):
        value = getattr(args, key)
        if value is not None:
            options[key] = value
    if args.forces is not None:
        options["forces"] = args.forces.split(",") if "," in args.forces else args.forces
    if args.source_cloud is not None:
        options["source_cloud"] = args.source_cloud
    times = None if args.time is None else (args.time[0] if len(args.time) == 1 else args.time)
    written = import_dem(
        args.sources if len(args.sources) > 1 else args.sources[0],
        args.case,
        format=args.format,
        time=times,
        cloud=args.cloud,
        binary=not args.ascii,
        cells=False if args.no_cells else None,
        nprocs=args.np,
        **options,
    )
    for folder in written:
        time_name = folder.parent.parent.name
        cases = (
            [args.case / f"processor{r}" for r in range(args.np)] if args.np > 1 else [args.case]
        )
        n = sum(len(read_cloud(c, time_name, args.cloud)) for c in cases)
        print(f"{folder}: {n} particles")
    print(f"imported {len(written)} snapshot(s) into {args.case}")
    return 0


def _report(
    case: Path,
    time: str,
    cloud: str | None = None,
    tolerance: float = 1e-12,
    packing_limit: float = 0.64,
    lattice: bool = False,
    details: bool = False,
    verdict: bool = True,
) -> int:
    """Print the checks of an aggregated case (and PASS/FAIL if ``verdict``); return the exit
    status."""
    from ._checks import format_results, run_checks

    results = run_checks(case, time, cloud, tolerance, packing_limit, lattice)
    print(format_results(results, details=details))
    failed = [r for r in results if not r.passed]
    if verdict:
        print("FAIL" if failed else "PASS")
    return 1 if failed else 0


def _check(args: argparse.Namespace) -> int:
    from ._checks import check_mesh_quality, check_serial_parallel, format_results

    _existing_case(args.case, args.np)
    failed = False
    if args.mesh:
        result = check_mesh_quality(args.case)
        print(result)
        failed |= not result.passed
    time = args.time or "0"
    if args.np > 1:
        results = check_serial_parallel(args.case, args.np, time, tolerance=args.uniformity)
        print(format_results(results, details=args.details))
        failed |= not all(r.passed for r in results)
    status = _report(
        args.case,
        time,
        args.cloud,
        args.tolerance,
        args.packing_limit,
        args.lattice,
        args.details,
        verdict=False,
    )
    # the verdict is that of every line above: mesh, serial vs parallel, the case's checks
    failed |= bool(status)
    print("FAIL" if failed else "PASS")
    return 1 if failed else 0


def _plot(args: argparse.Namespace) -> int:
    from . import plot

    _existing_case(args.case)
    time = args.time or "0"
    field = args.field
    if args.line is not None:
        start = [float(v) for v in args.line[0].split(",")]
        end = [float(v) for v in args.line[1].split(",")]
        if len(start) != 3 or len(end) != 3:
            raise ConfigError("--line needs two points x,y,z x,y,z")
        out = plot.plot_profile(args.case, field, start, end, time=time, path=args.out)
    elif args.compare:
        out = plot.plot_pcm_vs_smoothed(
            args.case, time=time, path=args.out, normal=args.slice, cloud=args.cloud or "particles"
        )
    else:
        out = plot.render_field(args.case, field, time=time, path=args.out, normal=args.slice)
    print(f"wrote {out}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from . import bench

    argv = ["--np", str(args.np), "--repeat", str(args.repeat)]
    if args.quick:
        argv.append("--quick")
    for flag, value in (("--out", args.out), ("--work", args.work)):
        if value is not None:
            argv += [flag, str(value)]
    return bench.main(argv)


def _bed(args: argparse.Namespace) -> int:
    from . import bed

    return bed.run(args)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="diffagg", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    scene = sub.add_parser(
        "scene",
        help="make a mesh (checkMesh) and a particle cloud in a new case",
        description="Make a case: a mesh that passes checkMesh, a cloud with velocities and "
        "forces, and system/diffusionAggregateDict.\n\nmeshes:\n"
        + "\n".join(f"  {k:<8} {v}" for k, v in MESHES.items())
        + "\nclouds:\n"
        + "\n".join(f"  {k:<13} {v}" for k, v in CLOUDS.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    scene.add_argument("case", type=Path, help="case folder to create")
    scene.add_argument("--mesh", choices=list(MESHES), default="box")
    scene.add_argument("--cloud", choices=list(CLOUDS), default="random")
    scene.add_argument("--cells", type=int, default=10, help="cells per direction (default 10)")
    scene.add_argument("--length", type=float, default=0.01, help="domain side in m (0.01)")
    scene.add_argument("--d", type=float, default=None, help="particle diameter in m")
    scene.add_argument("--fraction", type=float, default=0.1, help="solid fraction (0.1)")
    scene.add_argument(
        "--per-cell", type=int, nargs="+", default=[1], help="lattice: k, or a b c per axis"
    )
    scene.add_argument("--aspect", type=float, default=100.0, help="graded: aspect ratio (100)")
    scene.add_argument("--seed", type=int, default=1)
    scene.add_argument("--bandwidth", type=float, default=3.0, help="relative bandwidth (3)")
    scene.add_argument("--run", action="store_true", help="also run and check it")
    scene.add_argument("--np", type=int, default=1, help="MPI ranks of --run (default 1)")
    scene.add_argument("--force", action="store_true", help="build in a non-empty folder")
    scene.set_defaults(func=_scene)

    imp = sub.add_parser(
        "import",
        help="import DEM data (LIGGGHTS/LAMMPS dump, OpenFOAM cloud, CSV, NPZ) into a case",
        description="Write DEM particle data into CASE, one time folder per snapshot "
        "(<time>/lagrangian/<cloud>/x d U f). Nothing is written unless all the data is good.",
    )
    imp.add_argument("case", type=Path, help="an existing case with a mesh")
    imp.add_argument("sources", nargs="+", help="files/folders or glob patterns (a series)")
    imp.add_argument("--format", default=None, help="liggghts, openfoam, csv, npz (default: guess)")
    imp.add_argument("--time", nargs="+", default=None, help="time folder name(s)")
    imp.add_argument("--dt", type=float, default=None, help="dump: time step (time = step * dt)")
    imp.add_argument("--units", default=None, help="dump: units style (si, cgs, micro, ...)")
    imp.add_argument("--diameter", type=float, default=None, help="dump: constant diameter (m)")
    imp.add_argument("--forces", default=None, help="force columns a,b,c / OpenFOAM field name")
    imp.add_argument("--parcels", default=None, help="OpenFOAM: repeat (default), volume or parcel")
    imp.add_argument("--source-cloud", default=None, help="OpenFOAM: cloud name in the source")
    imp.add_argument("--cloud", default="particles", help="cloud name in CASE (particles)")
    imp.add_argument("--ascii", action="store_true", help="write ASCII instead of binary")
    imp.add_argument(
        "--np",
        type=int,
        default=1,
        help="write a decomposed cloud for N ranks (decomposePar the case first)",
    )
    imp.add_argument(
        "--no-cells",
        action="store_true",
        help="OpenFOAM: drop the solver's host cells (locate the particles by their positions)",
    )
    imp.set_defaults(func=_import)

    run = sub.add_parser(
        "run",
        help="run diffusionAggregate on a case and print its summary",
        description="Run diffusionAggregate (decomposePar, mpirun, reconstructPar when --np > 1).",
    )
    run.add_argument("case", type=Path)
    run.add_argument("--np", type=int, default=1, help="MPI ranks (default 1)")
    run.add_argument("--time", default=None, help="time to process (default: the utility's)")
    run.add_argument("--check-mesh", action="store_true", help="run checkMesh first")
    run.set_defaults(func=_run)

    check = sub.add_parser(
        "check",
        help="check conservation, boundedness, positivity (and serial = parallel)",
        description="Check an aggregated case: volume, momentum and force conservation "
        "(cloud sums vs cell integrals), 0 <= alpha <= packing limit, positivity; with --np N "
        "run serial and on N ranks and compare; with --mesh run checkMesh. Exit 1 on a FAIL.",
    )
    check.add_argument("case", type=Path)
    check.add_argument("--time", default=None, help="time folder (default 0)")
    check.add_argument("--cloud", default=None, help="cloud (default from the dictionary)")
    check.add_argument("--tolerance", type=float, default=1e-12, help="conservation (1e-12)")
    check.add_argument("--packing-limit", type=float, default=0.64, help="(default 0.64)")
    check.add_argument("--np", type=int, default=1, help="also run serial and on N ranks")
    check.add_argument("--uniformity", type=float, default=1e-10, help="serial vs parallel tol")
    check.add_argument("--lattice", action="store_true", help="uniform-lattice test")
    check.add_argument("--mesh", action="store_true", help="run checkMesh")
    check.add_argument("--details", action="store_true", help="print the sums behind each check")
    check.set_defaults(func=_check)

    plot = sub.add_parser(
        "plot",
        help="render a field (PNG), a line profile, or PCM vs smoothed",
        description="Figures of an aggregated case: an off-screen render of a cell field "
        "(a slice through 3D cases), a line profile (--line), or PCM next to the smoothed "
        "field (--compare).",
    )
    plot.add_argument("case", type=Path)
    plot.add_argument("--field", default="alpha.particles")
    plot.add_argument("--time", default=None, help="time folder (default 0)")
    plot.add_argument("--out", type=Path, default=None, help="output PNG (default in the case)")
    plot.add_argument("--slice", default="z", choices=["x", "y", "z"], help="slice normal (z)")
    plot.add_argument("--line", nargs=2, metavar="X,Y,Z", default=None, help="profile A to B")
    plot.add_argument("--compare", action="store_true", help="PCM vs smoothed side by side")
    plot.add_argument("--cloud", default=None, help="cloud of --compare (particles)")
    plot.set_defaults(func=_plot)

    demo = sub.add_parser(
        "demo",
        help="build the built-in scene, run serial and parallel, check",
        description="Build a 24^3 box with walls and random particles, run serial and parallel, "
        "check conservation from both sides and serial = parallel.",
    )
    demo.add_argument("folder", type=Path, help="folder to build the demo case in")
    demo.add_argument("--np", type=int, default=2, help="MPI ranks of the parallel run")
    demo.add_argument("--cells", type=int, default=24, help="cells per direction (default 24)")
    demo.add_argument("--seed", type=int, default=1, help="random seed of the cloud")
    demo.set_defaults(func=_demo)

    bench = sub.add_parser(
        "bench", help="speed against error: every method, the targets, docs/benchmarks.md"
    )
    bench.add_argument("--quick", action="store_true", help="box32/box64 subset (about 2 min)")
    bench.add_argument(
        "--out", type=Path, default=None, help="folder for benchmarks.md and the figure (docs/)"
    )
    bench.add_argument(
        "--work", type=Path, default=None, help="scratch folder, kept; scenes are reused"
    )
    bench.add_argument("--np", type=int, default=2, help="ranks of the parallel row")
    bench.add_argument(
        "--repeat", type=int, default=1, help="repeats of the small-scene runs (best kept)"
    )
    bench.set_defaults(func=_bench)

    bed = sub.add_parser(
        "bed",
        help="fluidised-bed runs (diffusionDPMFoam): pressure-drop statistics, table, figures",
        description="Statistics of coupled runs (Case 4): the bed pressure drop's mean against "
        "the buoyant weight per area, its standard error, std, dominant and mean frequency, the "
        "bed height, clipping, Courant number, the smoothing's and the interpolation's share "
        "of the step, the drag's power imbalance; writes results.md, timeseries.png, "
        "spectra.png, snapshots.png (and times.md with --perTime).",
    )
    from . import bed as bed_module

    bed_module.add_arguments(bed)
    bed.set_defaults(func=_bed)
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
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
        return 0
    except DiffaggError as exc:
        if args.debug:
            raise
        print(f"diffagg: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
