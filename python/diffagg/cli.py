"""diffagg: diffusion-based aggregation of DEM particles on OpenFOAM meshes.

Subcommands: ``mesh`` (a box or tet mesh), ``scene`` (a mesh and a cloud), ``import`` (DEM data
into a case), ``init`` (a commented diffusionAggregateDict), ``run`` (diffusionAggregate serial
or parallel), ``check`` (conservation, boundedness, positivity, serial = parallel), ``plot``
(figures), ``demo`` (all of it on the built-in scene), ``bench`` (speed against error), ``bed``
(statistics of fluidised-bed runs), ``profiles`` (their time-averaged profiles).
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from ._case import (
    AGGREGATE_DICT,
    prepare_case,
    write_aggregate_dict,
    write_control_dict,
)
from ._checks import check_conservation, format_results
from ._cloud import Cloud, cloud_times, latest_time, read_cloud, write_cloud
from ._clouds import CLOUDS, random_cloud
from ._exceptions import ConfigError, DiffaggError
from ._meshes import MESHES, box_mesh, mesh_cell_count, tet_mesh
from ._runner import output_fields, read_field, run_aggregate
from ._scenes import make_scene
from ._settings import COMMAND_LINE, AggregateSettings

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


def _case_cloud(case: Path) -> str | None:
    """The one cloud name the case's time folders hold (None if none or several)."""
    names = {
        p.name
        for t in case.iterdir()
        if t.is_dir() and (t / "lagrangian").is_dir()
        for p in (t / "lagrangian").iterdir()
        if p.is_dir()
    }
    return names.pop() if len(names) == 1 else None


def _settings(args: argparse.Namespace, case: Path) -> AggregateSettings:
    """The defaults, with the command line's choices and the case's cloud name."""
    entries: dict[str, object] = {}
    for key in (*COMMAND_LINE, "cloud"):
        value = getattr(args, key, None)
        if value is not None:
            entries[key] = value
    if "cloud" not in entries:
        cloud = _case_cloud(case)
        if cloud is not None:
            entries["cloud"] = cloud
    return AggregateSettings.from_entries(entries).full()


def _init(args: argparse.Namespace) -> int:
    _existing_case(args.case)
    folder = "constant" if args.constant else "system"
    path = args.case / folder / AGGREGATE_DICT
    if path.exists() and not args.force:
        raise ConfigError(f"{path} exists (use --force to overwrite it)")
    write_aggregate_dict(args.case, _settings(args, args.case), comments=True, folder=folder)
    print(f"wrote {path}: every key at its default, with its meaning; edit it, then diffagg run")
    return 0


def _run(args: argparse.Namespace) -> int:
    _existing_case(args.case, args.np)
    if args.check_mesh:
        from ._meshes import check_mesh

        check_mesh(args.case)
    path = args.case / "system" / AGGREGATE_DICT
    written = None
    if not path.exists():
        settings = _settings(args, args.case)
        latest_time(args.case, settings.cloud or "particles")  # a cloud to aggregate, or stop
        written = write_aggregate_dict(args.case, settings, comments=True)
        print(
            f"no {path}: wrote the defaults there (bandwidth {settings.bandwidth_text()}, "
            f"smoothing {settings.smoothing}, seeding "
            f"{settings.seeding}, cloud {settings.cloud}); edit it to change them",
            file=sys.stderr,
        )
    elif any(getattr(args, k, None) is not None for k in COMMAND_LINE):
        raise ConfigError(
            f"{path} exists: --bandwidth/--smoothing/--seeding only choose the defaults of a new "
            "one (edit it, or diffagg init --force)"
        )
    try:
        summary = run_aggregate(args.case, nprocs=args.np, time=args.time)
    except DiffaggError:
        if written is not None:  # a failed run leaves the case as it was
            written.unlink()
        raise
    print(json.dumps(summary, indent=2))
    return 0


def _build_demo(case: Path, cells: int, seed: int) -> Cloud:
    """A box of cells^3 wall-bounded cells, dx = d_p, random particles at ~30 % solid fraction,
    the dictionary's defaults."""
    d = 1e-3
    length = cells * d
    box_mesh(case, (cells,) * 3, (length,) * 3, patches="wall")
    prepare_case(case, laplacian="Gauss linear uncorrected")
    n = round(0.30 * length**3 / (np.pi * d**3 / 6))
    positions, diameters = random_cloud(n, ((0, 0, 0), (length,) * 3), d, seed=seed)
    rng = np.random.default_rng(seed + 1)
    write_cloud(case, positions, diameters, rng.normal(0, 0.1, (n, 3)), rng.normal(0, 1e-6, (n, 3)))
    # every key at its default (bandwidth 6 d_p, smoothing auto), as diffagg run writes them
    write_aggregate_dict(case, AggregateSettings(outputs=["alpha", "U", "F"]).full(), comments=True)
    return read_cloud(case)


def _demo(args: argparse.Namespace) -> int:
    case = Path(args.folder)
    start = time.perf_counter()
    cloud = _build_demo(case, args.cells, args.seed)
    print(f"demo case {case}: {args.cells}^3 cells, {len(cloud)} particles, d = dx = 1 mm")
    failures = []
    fields = {}
    for nprocs in (1, args.np):
        summary = run_aggregate(case, nprocs=nprocs, time="0")
        results = check_conservation(case, "0", "particles", DEMO_TOLERANCE, particles=cloud)
        fields[nprocs] = read_field(case, "0", "alpha.particles")
        print(f"\n--- {nprocs} rank(s): summary.json\n{json.dumps(summary, indent=2)}")
        print(f"--- {nprocs} rank(s): cell integrals vs particle sums (Python side)")
        print(format_results(results, details=True))
        failures += [f"{nprocs} rank(s): {r}" for r in results if not r.passed]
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
    cells, lengths, patches = _box_arguments(args)
    scene = make_scene(
        args.case,
        mesh=args.mesh,
        cloud=args.cloud,
        cells=cells,
        length=lengths,
        patches=patches,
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


def _box_arguments(
    args: argparse.Namespace,
) -> tuple[int | list[int], float | list[float], str | list[str]]:
    """Cells, lengths and patches of --cells/--lengths/--length/--patches (one or three)."""
    if args.length is not None and args.lengths is not None:
        raise ConfigError("give --length (a cube) or --lengths Lx Ly Lz, not both")
    lengths = args.lengths if args.lengths is not None else [args.length or 0.01]
    for name, values in (
        ("--cells", args.cells),
        ("--lengths", lengths),
        ("--patches", args.patches),
    ):
        if len(values) not in (1, 3):
            raise ConfigError(f"{name} takes one value or three (x y z), not {len(values)}")
    one = len(args.cells) == 1 and len(lengths) == 1
    return (
        args.cells[0] if one else list(np.broadcast_to(args.cells, 3)),
        lengths[0] if one else [float(v) for v in np.broadcast_to(lengths, 3)],
        args.patches[0] if len(args.patches) == 1 else list(args.patches),
    )


def _mesh(args: argparse.Namespace) -> int:
    if args.case.exists() and any(args.case.iterdir()) and not args.force:
        raise ConfigError(f"{args.case} exists and is not empty (use --force to build in it)")
    cells, lengths, patches = _box_arguments(args)
    counts = [int(v) for v in np.broadcast_to(cells, 3)]
    sizes = [float(v) for v in np.broadcast_to(lengths, 3)]
    origin = [float(v) for v in args.origin]
    if args.kind == "box":
        box_mesh(args.case, counts, sizes, origin=origin, patches=patches, check=True)
    else:
        if patches != "wall":
            raise ConfigError("a tet mesh has one wall patch: --patches is for --kind box")
        size = min(s / c for s, c in zip(sizes, counts))
        tet_mesh(args.case, sizes, size, check=True, origin=origin)
    write_control_dict(args.case, binary=True)
    print(
        f"mesh {args.case}: {args.kind}, {mesh_cell_count(args.case)} cells, "
        f"{' x '.join(f'{s:g}' for s in sizes)} m from {origin} (checkMesh OK)"
    )
    return 0


def _import(args: argparse.Namespace) -> int:
    from .formats import import_dem

    options: dict[str, object] = {}
    for key in ("units", "dt", "diameter", "parcels"):
        value = getattr(args, key)
        if value is not None:
            options[key] = value
    if args.fluid_force is not None:
        force = args.fluid_force
        options["forces"] = force[0] if len(force) == 1 else force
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
        report=_columns_report,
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


def _columns_report(source: Path, columns: dict[str, str]) -> None:
    """Print what an importer took from which column of ``source``."""
    print(f"{source}: " + "; ".join(f"{key} <- {value}" for key, value in columns.items()))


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
    # with --np N the check runs the utility itself: the cloud is enough
    time = args.time or _latest(args.case, args.cloud, with_field=args.np == 1)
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
    cloud = args.cloud or _dict_cloud(args.case)
    field = args.field or f"alpha.{cloud}"
    time = args.time or _latest(args.case, cloud, field)
    if not (args.case / time / field).is_file() and not args.compare:
        from ._cloud import case_fields

        raise ConfigError(
            f"{args.case / time}: no field {field}; fields there: "
            f"{' '.join(case_fields(args.case, time)) or 'none'}"
        )
    if args.line is not None:
        start = [float(v) for v in args.line[0].split(",")]
        end = [float(v) for v in args.line[1].split(",")]
        if len(start) != 3 or len(end) != 3:
            raise ConfigError("--line needs two points x,y,z x,y,z")
        component = None if args.component is None else "xyz".index(args.component)
        out = plot.plot_profile(
            args.case,
            field,
            start,
            end,
            time=time,
            path=args.out,
            component=component,
            processors=args.processors,
        )
    elif args.compare:
        out = plot.plot_pcm_vs_smoothed(
            args.case,
            time=time,
            path=args.out,
            normal=args.slice,
            cloud=cloud,
            at=args.at,
            up=args.up,
        )
    else:
        out = plot.render_field(
            args.case,
            field,
            time=time,
            path=args.out,
            normal=args.slice,
            at=args.at,
            up=args.up,
            component=args.component,
        )
    print(f"wrote {out}")
    return 0


def _dict_cloud(case: Path) -> str:
    """The cloud of the case's dictionary (or the one cloud it holds, or particles)."""
    if (case / "system" / AGGREGATE_DICT).is_file():
        return output_fields(case)[0].split(".", 1)[1]
    return _case_cloud(case) or "particles"


def _latest(
    case: Path, cloud: str | None, field: str | None = None, with_field: bool = True
) -> str:
    """The latest time with the cloud and the field (its alpha by default; without
    ``with_field`` the cloud only); said on stderr."""
    name = cloud or _dict_cloud(case)
    field = (field or f"alpha.{name}") if with_field else None
    time = latest_time(case, name, field)
    others = [t for t in cloud_times(case, name) if t != time]
    print(
        f"time {time} (the latest with the cloud {name}"
        + (f" and {field}" if field else "")
        + (f"; others: {' '.join(others)}; --time to choose)" if others else ")"),
        file=sys.stderr,
    )
    return time


def _bench(args: argparse.Namespace) -> int:
    from . import bench

    argv = ["--np", str(args.np), "--repeat", str(args.repeat)]
    if args.quick:
        argv.append("--quick")
    if args.docs:
        argv.append("--docs")
    for flag, value in (("--out", args.out), ("--work", args.work)):
        if value is not None:
            argv += [flag, str(value)]
    return bench.main(argv)


def _bed(args: argparse.Namespace) -> int:
    from . import bed

    return bed.run(args)


def _profiles(args: argparse.Namespace) -> int:
    from . import bed

    return bed.run_profiles(args)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="diffagg", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    # --debug is accepted after the command too
    sub.add_parser = functools.partial(_add_parser, sub.add_parser)  # type: ignore[method-assign]

    mesh = sub.add_parser(
        "mesh",
        help="make a box or tet mesh of any lengths and cell counts (checkMesh)",
        description="Make a case's mesh for your own DEM data: a blockMesh box (walls or "
        "cyclic per axis) or a gmsh tetrahedral mesh of it, then checkMesh. Import the "
        "particles with diffagg import, then diffagg run.",
    )
    mesh.add_argument("case", type=Path, help="case folder to create")
    mesh.add_argument("--kind", choices=["box", "tet"], default="box")
    _box_options(mesh, cells_default=[10], length_default=None)
    mesh.add_argument(
        "--origin",
        type=float,
        nargs=3,
        default=[0.0, 0.0, 0.0],
        metavar=("X", "Y", "Z"),
        help="lowest corner in m (default 0 0 0)",
    )
    mesh.add_argument("--force", action="store_true", help="build in a non-empty folder")
    mesh.set_defaults(func=_mesh)

    scene = sub.add_parser(
        "scene",
        help="make a mesh (checkMesh) and a particle cloud in a new case",
        description="Make a case: a mesh that passes checkMesh, a cloud with velocities and "
        "forces, and system/diffusionAggregateDict.\n\nmeshes:\n"
        + "\n".join(f"  {k:<8} {v.description}" for k, v in MESHES.items())
        + "\nclouds:\n"
        + "\n".join(f"  {k:<13} {v.description}" for k, v in CLOUDS.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    scene.add_argument("case", type=Path, help="case folder to create")
    scene.add_argument("--mesh", choices=list(MESHES), default="box")
    scene.add_argument("--cloud", choices=list(CLOUDS), default="random")
    _box_options(scene, cells_default=[10], length_default=None)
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
    imp.add_argument(
        "--format",
        default=None,
        help="liggghts (alias lammps), openfoam, csv, npz (default: guess)",
    )
    imp.add_argument("--time", nargs="+", default=None, help="time folder name(s)")
    imp.add_argument("--dt", type=float, default=None, help="dump: time step (time = step * dt)")
    imp.add_argument("--units", default=None, help="dump: units style (si, cgs, micro, ...)")
    imp.add_argument("--diameter", type=float, default=None, help="dump: constant diameter (m)")
    imp.add_argument(
        "--fluid-force",
        nargs="+",
        default=None,
        metavar="COLUMN",
        help="the fluid's force on each particle: three dump columns (e.g. f_drag[1] f_drag[2] "
        "f_drag[3]) or an OpenFOAM cloud field; not read without it (a dump's fx fy fz are "
        "the total force)",
    )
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

    init = sub.add_parser(
        "init",
        help="write a commented diffusionAggregateDict: every key, its default, its meaning",
        description="Write CASE/system/diffusionAggregateDict (--constant: constant/, for "
        "diffusionDPMFoam) with every key at its default (bandwidth 6 d_p, relative) and "
        "its meaning; the cloud is the case's own if it holds one.",
    )
    init.add_argument("case", type=Path)
    _dict_options(init)
    init.add_argument("--constant", action="store_true", help="write constant/ (the solver's)")
    init.add_argument("--force", action="store_true", help="overwrite an existing one")
    init.set_defaults(func=_init)

    run = sub.add_parser(
        "run",
        help="run diffusionAggregate on a case and print its summary",
        description="Run diffusionAggregate (decomposePar, mpirun, reconstructPar when --np > 1). "
        "Without system/diffusionAggregateDict the defaults are written there first (bandwidth "
        "6 d_p relative, smoothing auto, seeding firstMoment; see diffagg init).",
    )
    run.add_argument("case", type=Path)
    _dict_options(run)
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
    check.add_argument("--time", default=None, help="time (default: the latest with the cloud)")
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
    plot.add_argument("--field", default=None, help="cell field (default alpha.<cloud>)")
    plot.add_argument("--time", default=None, help="time (default: the latest with the field)")
    plot.add_argument("--out", type=Path, default=None, help="output PNG (default in the case)")
    plot.add_argument("--slice", default="z", choices=["x", "y", "z"], help="slice normal (z)")
    plot.add_argument("--at", type=float, default=None, help="slice position in m (mid-domain)")
    plot.add_argument(
        "--component", choices=["x", "y", "z"], default=None, help="of a vector (magnitude)"
    )
    plot.add_argument("--up", choices=["x", "y", "z"], default=None, help="up, against gravity")
    plot.add_argument(
        "--processors", action="store_true", help="line plot: mark processor boundaries"
    )
    plot.add_argument("--line", nargs=2, metavar="X,Y,Z", default=None, help="profile A to B")
    plot.add_argument("--compare", action="store_true", help="PCM vs smoothed side by side")
    plot.add_argument("--cloud", default=None, help="cloud of --compare (particles)")
    plot.set_defaults(func=_plot)

    demo = sub.add_parser(
        "demo",
        help="build the built-in scene, run serial and parallel, check",
        description="Build a 24^3 box with walls and random particles, write the default "
        "diffusionAggregateDict (bandwidth 6 d_p, smoothing auto), run serial and parallel, "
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
    bench.add_argument("--quick", action="store_true", help="box32/box64 subset (about 3 min)")
    bench.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for benchmarks.md and the figure (default ./diffagg-bench)",
    )
    bench.add_argument(
        "--docs", action="store_true", help="regenerate the checkout's docs/ (developers)"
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
        help="fluidised-bed runs (diffusionDPMFoam, diffusionLammpsFoam): pressure-drop "
        "statistics, table, figures",
        description="Statistics of coupled bed runs (the bed, fluid, gravity and inlet read from "
        "each run): the bed pressure drop's mean against "
        "the buoyant weight per area, its standard error, std, dominant and mean frequency, the "
        "bed height, clipping, Courant number, the smoothing's and the interpolation's share "
        "of the step, the drag's power imbalance; writes results.md, timeseries.png, "
        "spectra.png, snapshots.png (and times.md with --perTime).",
    )
    from . import bed as bed_module

    bed_module.add_arguments(bed)
    bed.set_defaults(func=_bed)

    prof = sub.add_parser(
        "profiles",
        help="fluidised-bed runs: time-averaged voidage and particle-velocity profiles, "
        "pressure statistics (profiles.csv, summary.csv)",
        description="Time-averaged profiles of bed runs from their fieldAverage means: the "
        "voidage across the width at given heights and the upward particle velocity, averaged "
        "over the depth, with batch standard errors; the pressure drop's mean/W', std, mean "
        "frequency and spectrum, the bed height and the share above it, CPU and wall time. "
        "Writes profiles.csv, profiles-se.csv, summary.csv, spectra.csv, profiles-<method>.png, "
        "spectra.png.",
    )
    bed_module.add_profile_arguments(prof)
    prof.set_defaults(func=_profiles)
    return parser


def _box_options(
    parser: argparse.ArgumentParser, cells_default: list[int], length_default: float | None
) -> None:
    parser.add_argument(
        "--cells",
        type=int,
        nargs="+",
        default=cells_default,
        metavar="N",
        help="cells per direction, or nx ny nz (default 10)",
    )
    parser.add_argument(
        "--length", type=float, default=length_default, help="cube side in m (0.01)"
    )
    parser.add_argument(
        "--lengths",
        type=float,
        nargs=3,
        default=None,
        metavar=("LX", "LY", "LZ"),
        help="box lengths in m",
    )
    parser.add_argument(
        "--patches",
        nargs="+",
        choices=["wall", "cyclic"],
        default=["wall"],
        help="box: wall or cyclic, or one per axis x y z (default wall)",
    )


def _dict_options(parser: argparse.ArgumentParser) -> None:
    """Choices of a new diffusionAggregateDict (run: only when the case has none)."""
    for key, options in COMMAND_LINE.items():
        parser.add_argument(f"--{key}", default=None, **options)
    if parser.prog.split()[-1] == "init":
        parser.add_argument("--cloud", default=None, help="cloud name (default: the case's)")


class _Parser(argparse.ArgumentParser):
    """Usage errors: one line, the nearest option suggested, exit status 2."""

    def error(self, message: str) -> NoReturn:
        import difflib

        hint = ""
        words = message.split(": ", 1)[-1].split()
        options = [o for a in self._actions for o in a.option_strings]
        for word in words:
            if word.startswith("--"):
                close = difflib.get_close_matches(word.split("=")[0], options, n=1, cutoff=0.5)
                if close:
                    hint = f" (did you mean {close[0]}?)"
                    break
        self.exit(2, f"{self.prog}: error: {message}{hint}\n(see {self.prog} --help)\n")


def _add_parser(original: Any, name: str, **kw: Any) -> argparse.ArgumentParser:
    parser = original(name, **kw)
    parser.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``diffagg`` command.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error or a failed check.
    """
    parser = _parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # said by the command's own parser, which knows its options
        commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        commands.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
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
