"""Data integrity: a run never destroys its input, never fills missing data with a default,
and gives the same answer serial and in parallel.

Each test attacks the tool as a user would -- the ``diffagg`` command from another folder with
relative paths, or the Python API -- on clouds that OpenFOAM's own solvers wrote (the DPMFoam
and MPPICFoam tutorials of openfoam-examples) or that diffagg imported, then checks the answer
against an independent one (the same particles run another way) or the refusal: an error
naming the file, a non-zero exit, nothing written and nothing of the input touched.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import diffagg
from openfoam._helpers import CASE4, TUTORIALS, solver_env, tutorial_case

from ._hard import ALPHA, aggregate_dict, random_particles, rel_diff

TIME = "4e-05"
COLUMN = TUTORIALS / "MPPICFoam" / "column"
GOLDSCHMIDT = TUTORIALS / "DPMFoam" / "Goldschmidt"
tutorials = pytest.mark.skipif(not COLUMN.is_dir(), reason="openfoam-examples is not installed")


def _cli(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """``diffagg ARGS`` run in ``cwd`` (paths relative to it), as a user types it."""
    return subprocess.run(
        [sys.executable, "-m", "diffagg", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=False,
    )


def _snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under a folder, by relative path, with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _outputs(case: Path, time: str = "0") -> dict[str, np.ndarray]:
    out = {}
    for name in diffagg.output_fields(case):
        if (case / time / name).is_file():
            out[name] = diffagg.read_field(case, time, name)
    alpha = next(n for n in out if n.startswith("alpha."))
    for name in list(out):
        if name.startswith("U."):  # U = (alpha u)/alpha is ill-defined where alpha ~ 0
            out[name] = out[alpha][:, None] * out[name]
    return out


def _worst(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    assert set(a) == set(b) and a
    return max(rel_diff(b[n], a[n]) for n in a)


# Never destroy input ---------------------------------------------------------------------------


def _box(case: Path) -> dict[str, np.ndarray]:
    diffagg.box_mesh(case, n=(10, 8, 8), lengths=(0.01, 0.008, 0.008))
    aggregate_dict(case)
    diffagg.write_decompose_par_dict(case, 2, divisions=(2, 1, 1))
    return random_particles(300, (0.0005,) * 3, (0.0095, 0.0075, 0.0075), 4e-4, seed=11)


def test_imported_decomposed_cloud_survives_cli_run(tmp_path: Path, record) -> None:
    """`diffagg import CASE SRC --np 2` then `diffagg run CASE --np 2` (from another folder,
    relative paths): the run keeps the decomposed cloud -- its files byte-identical after two
    runs -- and its fields equal those of the same particles imported whole and run serial,
    to 1e-10."""
    p = _box(tmp_path / "box")
    np.savez(tmp_path / "dem.npz", **p)
    diffagg.run_application(tmp_path / "box", "decomposePar")
    imported = _cli(tmp_path, "import", "box", "dem.npz", "--np", "2", "--time", "0")
    assert imported.returncode == 0, imported.stderr
    clouds = {r: tmp_path / f"box/processor{r}/0/lagrangian/particles" for r in (0, 1)}
    before = {r: _snapshot(c) for r, c in clouds.items()}
    assert all(before.values())
    runs = [_cli(tmp_path, "run", "box", "--np", "2") for _ in range(2)]
    after = {r: _snapshot(c) for r, c in clouds.items()}
    shutil.copytree(tmp_path / "box", tmp_path / "whole", ignore=shutil.ignore_patterns("proc*"))
    assert _cli(tmp_path, "import", "whole", "dem.npz", "--time", "0").returncode == 0
    serial = _cli(tmp_path, "run", "whole")
    diff = _worst(_outputs(tmp_path / "whole"), _outputs(tmp_path / "box"))
    record("decomposed cloud imported for 2 ranks, then `diffagg run --np 2` twice: "
           f"kept {after == before}, vs the whole cloud serial {diff:.1e}",
           serialVsParallel=diff, survived=after == before)  # fmt: skip
    for run in [*runs, serial]:
        assert run.returncode == 0, run.stderr
    summary = diffagg.read_summary(tmp_path / "box", "0")
    assert summary["particles"]["decomposed"] and summary["particles"]["located"] == 300
    assert after == before
    assert diff <= 1e-10


def test_decomposed_cloud_survives_run_aggregate(tmp_path: Path, record) -> None:
    """`write_cloud(..., nprocs=2)` then `run_aggregate(case, nprocs=2)`: the cloud is kept
    and read; asked for 3 ranks, the run is refused naming the cloud decomposing would delete,
    and nothing is deleted or written."""
    case = tmp_path / "box"
    p = _box(case)
    diffagg.run_application(case, "decomposePar")
    diffagg.write_cloud(case, **p, nprocs=2)
    before = _snapshot(case)
    summary = diffagg.run_aggregate(case, nprocs=2)
    kept = all(
        (case / name).read_bytes() == data for name, data in before.items() if "lagrangian" in name
    )
    shutil.rmtree(case / "postProcessing")
    for f in case.glob("**/*.particles"):
        f.unlink()
    mid = _snapshot(case)
    with pytest.raises(diffagg.ConfigError) as info:
        diffagg.run_aggregate(case, nprocs=3)
    message = str(info.value)
    record("decomposed cloud written for 2 ranks: run_aggregate(nprocs=2), then nprocs=3",
           survived=kept, refusal=message[message.find("is decomposed"):])  # fmt: skip
    assert summary["particles"]["decomposed"] and summary["particles"]["located"] == 300
    assert kept
    assert "processor*/0/lagrangian/particles" in message and "decomposed for 2 ranks" in message
    assert _snapshot(case) == mid


@pytest.fixture(scope="module")
def column(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """MPPICFoam's column tutorial run for two steps (2873 parcels of nParticle 750), written
    at 4e-05 only (ASCII), with a PCM dictionary for its cloud."""
    if not COLUMN.is_dir():
        pytest.skip("openfoam-examples is not installed")
    case = tutorial_case(COLUMN, tmp_path_factory.mktemp("column") / "col", end=TIME, write=TIME)
    diffagg.run_application(case, "MPPICFoam")
    diffagg.write_aggregate_dict(
        case, cloud="kinematicCloud", outputs=["alpha", "U"], bandwidth=3, seeding="centroid"
    )
    diffagg.write_decompose_par_dict(case, 2, divisions=(1, 2, 1))
    return case


@pytest.fixture(scope="module")
def goldschmidt(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """DPMFoam's Goldschmidt tutorial run for two steps (24750 parcels), written at 4e-05."""
    if not GOLDSCHMIDT.is_dir():
        pytest.skip("openfoam-examples is not installed")
    root = tmp_path_factory.mktemp("goldschmidt") / "dpm"
    case = tutorial_case(GOLDSCHMIDT, root, end=TIME, write=TIME)
    diffagg.run_application(case, "DPMFoam")
    diffagg.write_aggregate_dict(
        case, cloud="kinematicCloud", outputs=["alpha"], bandwidth=3, seeding="centroid"
    )
    diffagg.write_decompose_par_dict(case, 2, divisions=(1, 1, 2))
    return case


def _copy(case: Path, target: Path) -> Path:
    return Path(shutil.copytree(case, target))


@tutorials
def test_native_cloud_at_a_later_time_cli(column: Path, tmp_path: Path, record) -> None:
    """`diffagg run col --np 2` on MPPICFoam's cloud, which only the later time 4e-05 holds:
    the runner decomposes that time (not only 0), and the result equals the serial run's to
    1e-10; the cloud files are untouched."""
    _copy(column, tmp_path / "col")
    cloud = tmp_path / "col" / TIME / "lagrangian" / "kinematicCloud"
    before = _snapshot(cloud)
    parallel = _cli(tmp_path, "run", "col", "--np", "2")
    par = _outputs(tmp_path / "col", TIME) if parallel.returncode == 0 else {}
    serial = _cli(tmp_path, "run", "col")
    diff = _worst(_outputs(tmp_path / "col", TIME), par) if par else float("nan")
    record(f"OpenFOAM cloud at a later time only, `diffagg run col --np 2`: vs serial {diff:.1e}",
           serialVsParallel=diff)  # fmt: skip
    assert parallel.returncode == 0, parallel.stderr
    assert serial.returncode == 0, serial.stderr
    summary = diffagg.read_summary(tmp_path / "col", TIME)
    assert summary["particles"]["located"] == 2873
    assert diff <= 1e-10
    assert _snapshot(cloud) == before


# No silent defaults ----------------------------------------------------------------------------


def _refused(run: subprocess.CompletedProcess[str], case: Path, *phrases: str) -> str:
    text = " ".join((run.stdout + run.stderr).split())
    assert run.returncode != 0
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in:\n{text}"
    assert not list(case.glob("**/alpha.kinematicCloud"))
    assert not list(case.glob("**/alpha.particles"))
    assert not (case / "postProcessing").exists()
    return text


@tutorials
@pytest.mark.parametrize("solver", ["MPPICFoam", "DPMFoam"])
def test_missing_nparticle_refused(
    column: Path, goldschmidt: Path, tmp_path: Path, solver: str, record
) -> None:
    """An OpenFOAM cloud whose parcels carry nParticle (MPPICFoam's, DPMFoam's) without its
    nParticle file: refused naming the file, serial and on 2 ranks -- where one processor part
    lacks it (the parts' position files say Cloud<passiveParticle>; the parcel fields beside
    them say what they are) -- exit status non-zero, nothing written."""
    source = column if solver == "MPPICFoam" else goldschmidt
    case = _copy(source, tmp_path / "case")
    cloud = f"{TIME}/lagrangian/kinematicCloud"
    (case / cloud / "nParticle").unlink()
    serial = _cli(tmp_path, "run", "case")
    text = _refused(serial, case, f"case/{cloud}/nParticle", "Missing nParticle")
    whole = _copy(source, tmp_path / "parts")
    diffagg.run_application(whole, "decomposePar", ["-time", TIME])
    shutil.rmtree(whole / TIME / "lagrangian")  # the parts are the only copy
    (whole / "processor1" / cloud / "nParticle").unlink()
    parts = _snapshot(whole / "processor0" / TIME / "lagrangian")
    parallel = _cli(tmp_path, "run", "parts", "--np", "2")
    ptext = _refused(parallel, whole, f"parts/processor1/{cloud}/nParticle", "other parts have it")
    record(f"{solver} cloud without nParticle: serial, and one processor part on 2 ranks",
           error=text[text.find("Missing"):][:160])  # fmt: skip
    assert "processor0" not in ptext.split("other parts")[0]
    assert _snapshot(whole / "processor0" / TIME / "lagrangian") == parts


@tutorials
def test_import_of_a_cloud_without_nparticle_refused(column: Path, tmp_path: Path, record) -> None:
    """`diffagg import CASE <MPPICFoam cloud>` without the cloud's nParticle file: refused
    naming it, exit status non-zero, no time folder written (it imported every parcel as one
    particle, 750 times too little volume)."""
    source = _copy(column, tmp_path / "col")
    (source / TIME / "lagrangian" / "kinematicCloud" / "nParticle").unlink()
    target = tmp_path / "target"
    target.mkdir()
    shutil.copytree(source / "constant", target / "constant")
    shutil.copytree(source / "system", target / "system")
    run = _cli(tmp_path, "import", "target", f"col/{TIME}/lagrangian/kinematicCloud")
    record("`diffagg import` of an MPPICFoam cloud without nParticle", exit=run.returncode)
    assert run.returncode != 0
    assert f"col/{TIME}/lagrangian/kinematicCloud/nParticle" in run.stderr
    assert not (target / TIME).exists()


def _ascii_cloud_edit(folder: Path, parcel: int, coordinates: str) -> None:
    """Give one parcel of an ASCII cloud other barycentric coordinates."""
    path = folder / "coordinates"
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "(") + 1
    row = lines[start + parcel]
    lines[start + parcel] = re.sub(r"^\([^)]*\)", f"({coordinates})", row)
    path.write_text("\n".join(lines) + "\n")


@tutorials
@pytest.mark.parametrize(
    ("coordinates", "positions"),
    [("3 -1 -0.5 -0.5", True), ("3 -1 -0.5 -0.5", False), ("0.3 0.3 0.3 0.3", False)],
    ids=["outside, positions", "outside, no positions", "sum 1.2, no positions"],
)
def test_barycentric_coordinates_validated(
    column: Path, tmp_path: Path, coordinates: str, positions: bool, record
) -> None:
    """A parcel whose barycentric coordinates are outside its tet (a negative one) or do not
    sum to 1, with or without the solver's positions file: refused naming the coordinates
    file and the parcel, exit status non-zero, nothing written."""
    case = _copy(column, tmp_path / "case")
    folder = case / TIME / "lagrangian" / "kinematicCloud"
    _ascii_cloud_edit(folder, 7, coordinates)
    if not positions:
        (folder / "positions").unlink()
    run = _cli(tmp_path, "run", "case")
    record(f"barycentric coordinates ({coordinates}), {'with' if positions else 'without'} "
           "positions", exit=run.returncode)  # fmt: skip
    _refused(run, case, f"case/{TIME}/lagrangian/kinematicCloud/coordinates", "Parcel 7",
             "not inside its tet")  # fmt: skip


def test_whole_x_cloud_beside_decomposed_parts(tmp_path: Path, record) -> None:
    """A whole x cloud of 300 particles beside decomposed parts of 600 others: refused serial
    and on 2 ranks (through the CLI), naming both, nothing written, both clouds kept."""
    case = tmp_path / "box"
    p = _box(case)
    diffagg.run_application(case, "decomposePar")
    q = random_particles(600, (0.0005,) * 3, (0.0095, 0.0075, 0.0075), 4e-4, seed=12)
    diffagg.write_cloud(case, **q, nprocs=2)
    diffagg.write_cloud(case, **p)
    before = _snapshot(case)
    runs = {n: _cli(tmp_path, "run", "box", "--np", str(n)) for n in (1, 2)}
    record("whole x cloud (300) beside decomposed x parts (600), 1 and 2 ranks",
           exits=str([r.returncode for r in runs.values()]))  # fmt: skip
    for run in runs.values():
        _refused(run, case, "is there twice", "box/0/lagrangian/particles",
                 "box/processor*/0/lagrangian/particles")  # fmt: skip
    after = _snapshot(case)
    assert {k: v for k, v in after.items() if "lagrangian" in k} == {
        k: v for k, v in before.items() if "lagrangian" in k
    }


def _drop_last_parcel(folder: Path) -> None:
    """Remove the last parcel from every list file of an ASCII cloud (one entry per line, or
    uniform: ``N{value}``)."""
    for path in folder.iterdir():
        lines = path.read_text().splitlines()
        i = next(k for k, line in enumerate(lines) if re.fullmatch(r"\d+(\{.*\})?", line.strip()))
        uniform = re.fullmatch(r"(\d+)(\{.*\})", lines[i].strip())
        if uniform:
            lines[i] = f"{int(uniform[1]) - 1}{uniform[2]}"
        else:
            n = int(lines[i])
            assert lines[i + 1].strip() == "(" and lines[i + n + 2].strip() == ")", path
            del lines[i + n + 1]
            lines[i] = str(n - 1)
        path.write_text("\n".join(lines) + "\n")


@tutorials
def test_whole_openfoam_cloud_beside_other_parts(column: Path, tmp_path: Path, record) -> None:
    """An OpenFOAM cloud of 2872 parcels beside decomposed parts of 2873 (decomposePar's split
    of another cloud): refused serial and on 2 ranks, naming both with their parcel counts;
    decomposePar's own split of the same cloud is accepted, and equals serial."""
    case = _copy(column, tmp_path / "col")
    diffagg.run_application(case, "decomposePar", ["-time", TIME])
    good = diffagg.run_aggregate(case, nprocs=2, time=TIME, decompose=False)
    shutil.rmtree(case / "postProcessing")
    for f in case.glob(f"**/{TIME}/alpha.kinematicCloud"):
        f.unlink()
    for f in case.glob(f"**/{TIME}/U.kinematicCloud"):
        f.unlink()
    _drop_last_parcel(case / TIME / "lagrangian" / "kinematicCloud")
    runs = [_cli(tmp_path, "run", "col"), _cli(tmp_path, "run", "col", "--np", "2")]
    record("OpenFOAM cloud (2872) beside decomposed parts of another (2873), 1 and 2 ranks",
           exits=str([r.returncode for r in runs]))  # fmt: skip
    assert good["particles"]["located"] == 2873
    for run in runs:
        _refused(run, case, "is there twice", "2872 parcels", "2873 parcels",
                 f"col/processor*/{TIME}/lagrangian/kinematicCloud")  # fmt: skip


# Serial = parallel on every route of auto ------------------------------------------------------


def _graded_corrected(case: Path, solver: dict | None = None) -> Path:
    """A box graded 20:1, the corrected Laplacian and b = 10 d_p: auto falls back to
    richardson (PCG/DIC), with its own solver settings unless solver is given."""
    diffagg.box_mesh(case, n=(16, 12, 12), lengths=(0.01,) * 3, grading=(20.0, 1.0, 1.0))
    diffagg.write_cloud(case, **random_particles(300, 0.001, 0.009, 4e-4, seed=3))
    entries = {"laplacian": '"Gauss linear corrected"', "bandwidth": 10}
    if solver is not None:
        entries["solver"] = solver
    diffagg.write_aggregate_dict(case, **entries)
    diffagg.write_decompose_par_dict(case, 2, divisions=(2, 1, 1))
    return case


def _rod(case: Path, solver: dict | None = None) -> Path:
    """A rod of 40 cells 1 mm long and 30 um across (aspect ratio 33 to 100 and b = 3 d_p):
    chebyshev would need more than maxStages products, auto falls back to richardson."""
    from diffagg import _awkward_meshes as _meshes

    case = _meshes.rod(case, [(0.04, 40)], 3e-5)
    diffagg.write_cloud(case, **random_particles(20, (0, 0, 0), (0.04, 3e-5, 3e-5), 1e-3, seed=8))
    # maxStages 400: richardson unmeasured (a measured choice could depend on the timings)
    diffagg.write_aggregate_dict(case, bandwidth=3, autoCoeffs={"maxStages": 400},
                                 **({"solver": solver} if solver else {}))  # fmt: skip
    diffagg.write_decompose_par_dict(case, 2, divisions=(2, 1, 1))
    return case


LOOSE = {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-6, "relTol": 0}
FALLBACKS = {
    "graded 20:1, corrected Laplacian, b = 10 d_p": _graded_corrected,
    "rod of aspect ratio 100, b = 3 d_p (K > maxStages)": _rod,
}


@pytest.mark.parametrize("scene", list(FALLBACKS))
def test_auto_richardson_fallback_serial_equals_parallel(
    tmp_path: Path, scene: str, record
) -> None:
    """auto's richardson fallback -- with an explicit correction, or where chebyshev would need
    too many products -- on 2 ranks equals serial to 1e-10 in alpha, alpha U and F. (With its
    PCG stopped at 1e-6 they were up to 4e-3 apart: DIC factorises each rank's block, so an
    early stop depends on the decomposition.)"""
    make = FALLBACKS[scene]
    case = make(tmp_path / "case")
    s1 = diffagg.run_aggregate(case, time="0")
    serial = _outputs(case)
    s2 = diffagg.run_aggregate(case, nprocs=2, time="0")
    diff = _worst(serial, _outputs(case))
    loose = make(tmp_path / "loose", LOOSE)
    diffagg.run_aggregate(loose, time="0")
    loose_serial = _outputs(loose)
    diffagg.run_aggregate(loose, nprocs=2, time="0")
    loose_diff = _worst(loose_serial, _outputs(loose))
    record(f"auto -> richardson ({scene}): serial vs 2 ranks {diff:.1e} (PCG stopped at 1e-6: "
           f"{loose_diff:.1e})", serialVsParallel=diff, pcg1e6SerialVsParallel=loose_diff,
           iterations=s1["fields"][ALPHA]["iterations"])  # fmt: skip
    assert s1["smoothingChoice"]["model"] == s2["smoothingChoice"]["model"] == "richardson"
    assert diff <= 1e-10
    assert loose_diff > 1e-8  # the cause: with a loose tolerance the ranks differ


def test_check_verdict_is_every_line(tmp_path: Path, record) -> None:
    """`diffagg check CASE --np 2`: its last line and exit status are the conjunction of every
    line -- FAIL and 1 when only `serial vs 2 ranks` fails (a user's loose PCG tolerance), PASS
    and 0 with the defaults."""
    loose = _graded_corrected(tmp_path / "loose", LOOSE)
    _graded_corrected(tmp_path / "good")
    bad, good = (_cli(tmp_path, "check", name, "--np", "2") for name in ("loose", "good"))
    lines = bad.stdout.strip().splitlines()
    record("`diffagg check --np 2` with one failing line (serial vs 2 ranks)",
           exit=bad.returncode, last=lines[-1] if lines else "")  # fmt: skip
    assert loose.is_dir()
    assert any(line.startswith("FAIL") and "serial vs 2 ranks" in line for line in lines), lines
    assert lines[-1] == "FAIL" and bad.returncode == 1
    assert good.stdout.strip().splitlines()[-1] == "PASS" and good.returncode == 0, good.stdout


# diffusionDPMFoam's interpolation fields ------------------------------------------------------


def test_interpolation_of_a_field_the_cloud_does_not_sample(tmp_path: Path, record) -> None:
    """diffusionDPMFoam with `interpolation { fields (U.air p); }`: refused before the first
    step, naming constant/diffusionAggregateDict and the fields the cloud samples; nothing
    written. (It crashed at step 1 in p's fixedFluxPressure boundary condition.)"""
    run = tmp_path / "run"
    scene = ["--n", "60", "--width", "8", "--thick", "3", "--height", "12", "--dx", "1.5"]
    subprocess.run(
        [sys.executable, str(CASE4 / "makeRun.py"), str(run), "--smoothing", "implicitEuler",
         *scene], check=True, capture_output=True,
    )  # fmt: skip
    agg = run / "constant" / "diffusionAggregateDict"
    text = agg.read_text()
    assert "(U.air)" in text
    agg.write_text(text.replace("(U.air)", "(U.air p)", 1))
    diffagg.run_application(run, "blockMesh")
    r = subprocess.run(
        ["diffusionDPMFoam"], cwd=run, capture_output=True, text=True, env=solver_env(),
        check=False,
    )  # fmt: skip
    out = " ".join((r.stdout + r.stderr).split())
    record("diffusionDPMFoam, interpolation fields (U.air p)", exit=r.returncode,
           error=out[out.find("Cannot"):][:120])  # fmt: skip
    assert r.returncode != 0
    assert "Cannot interpolate p" in out and "constant/diffusionAggregateDict" in out
    assert "(U.air alpha.air rho.air mu.air)" in out
    assert "updateCoeffs" not in out
    times = [p.name for p in run.iterdir() if re.fullmatch(r"[0-9.e-]+", p.name)]
    assert times == ["0"], times
