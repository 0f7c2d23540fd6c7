"""Case 5 (the Mueller et al. 2008 bed on diffusionLammpsFoam) as a user runs it: makeRun.py
called from another directory with a relative path, the mesh it asks for, a few coupled steps
of the real bed (9240 atoms of the committed LAMMPS packing) with its function objects, and
what a step writes: the averages, the pressure samples, the x cloud with the atoms' density."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import diffagg
import diffagg.bed

from ._helpers import ROOT, run_logged

CASE5 = ROOT / "cases" / "case5-mueller"

pytestmark = pytest.mark.skipif(shutil.which("lmp") is None, reason="Debian's lammps not installed")


def _make(where: Path, run: str, *args: str) -> Path:
    where.mkdir(parents=True, exist_ok=True)
    # relative to where it is called from (the checkout may share a parent with tmp_path)
    make = Path(shutil.os.path.relpath(CASE5 / "makeRun.py", where.parent))
    subprocess.run(
        [sys.executable, str(make), run, *args], cwd=where.parent, check=True, capture_output=True
    )
    return where.parent / run


def test_makerun_writes_the_mesh_and_the_run_it_is_asked_for(tmp_path: Path) -> None:
    run = _make(
        tmp_path / "work",
        "runs/U0.9-dx1.5-pcm",
        "--dx",
        "1.5",
        "--smoothing",
        "none",
        "--U0",
        "0.9",
        "--end",
        "3",
        "--write",
        "0.5",
        "--averageStart",
        "1",
    )
    mesh = (run / "system" / "blockMeshDict").read_text()
    assert "(24 66 6)" in mesh
    assert "inletVelocity   uniform (0 0.9 0);" in (run / "0" / "U.air").read_text()
    agg = (run / "constant" / "diffusionAggregateDict").read_text()
    assert "smoothing       none;" in agg
    control = (run / "system" / "controlDict").read_text()
    assert "endTime         3;" in control and "writeInterval   0.5;" in control
    assert "timeStart       1;" in control
    assert "dump            bed all custom 125000 dump.bed.*" in (run / "in.bed").read_text()
    assert (run / "packing.data").is_file()


def test_makerun_refuses_an_unknown_mesh_and_leaves_nothing(tmp_path: Path) -> None:
    with pytest.raises(subprocess.CalledProcessError) as info:
        _make(tmp_path / "work", "runs/bad", "--dx", "2")
    assert "--dx 2: not one of the meshes" in info.value.stderr.decode()
    assert not (tmp_path / "runs" / "bad").exists()


def test_a_few_steps_of_the_bed_write_what_the_analysis_reads(tmp_path: Path) -> None:
    """Five fluid steps on the coarsest mesh with diffusion: the averages from the first step,
    the pressure below the bed every step, the x cloud's 9240 atoms with rho = 1000, and the
    solid fields conserving the atoms' volume."""
    run = _make(
        tmp_path / "work",
        "runs/U0.6-dx3-diffusion",
        "--dx",
        "3",
        "--end",
        "0.0005",
        "--write",
        "0.0005",
        "--averageStart",
        "0",
    )
    run_logged(["blockMesh"], run, "log.blockMesh")
    run_logged(["diffusionLammpsFoam"], run, "log.diffusionLammpsFoam")
    time = "0.0005"
    for name in ("alpha.airMean", "U.airMean", "pMean", "alpha.lammpsMean", "alphaU.lammpsMean"):
        assert (run / time / name).is_file(), name
    samples = np.loadtxt(run / "postProcessing" / "pBottom" / "0" / "surfaceFieldValue.dat")
    assert samples.shape[0] == 5
    cloud = diffagg.read_cloud(run, time, "lammps")
    assert len(cloud.diameters) == 9240
    rho = diffagg.read_field_list(run / time / "lagrangian" / "lammps" / "rho")
    assert np.allclose(rho, 1000.0, rtol=1e-12, atol=0)
    volume = 9240 * math.pi / 6 * 1.2e-3**3
    alpha = diffagg.read_field(run, time, "alpha.lammps")
    # the case writes 10 digits (writePrecision): the sum read back holds to about 1e-10
    assert abs(alpha @ diffagg.cell_volumes(run) - volume) <= 1e-9 * volume


def test_a_checkpoint_goes_on_elsewhere_as_the_run_would_have(tmp_path: Path) -> None:
    """Allrun from another directory (relative --dir): 0.004 s of the coarsest bed, written
    every 0.002 s; ./checkpoint packs it (relative --dir and --out), the pack is unpacked in a
    new folder and continued to 0.006 s with Allrun --continue. The pack leaves out the dumps
    and the older fields, means and particles but keeps their summary (bedTime.npz): the
    profiles and the bed height of the unpacked run are those of the original, bit for bit;
    the continued run's pressure samples and averages run on from the checkpoint's, and
    diffagg profiles reads the continued run."""
    work = tmp_path / "work"
    work.mkdir()
    rel = Path(shutil.os.path.relpath(CASE5, work))
    run = "U0.6-dx3-diffusion"
    common = ["--no-report", run]
    subprocess.run(
        [str(rel / "Allrun"), "--dir", "a", "--end", "0.004", "--write", "0.002",
         "--averageStart", "0.001", *common],
        cwd=work, check=True, capture_output=True,
    )  # fmt: skip
    subprocess.run(
        [str(rel / "checkpoint"), "--dir", "a", "--out", "packs", run],
        cwd=work, check=True, capture_output=True,
    )  # fmt: skip
    pack = work / "packs" / f"{run}.tar.xz"
    (work / "b").mkdir()
    subprocess.run(["tar", "-xJf", str(pack), "-C", "b"], cwd=work, check=True)
    unpacked = work / "b" / run
    assert not list(unpacked.glob("dump.*"))
    assert sorted(p.name for p in (unpacked / "0.002").iterdir()) == ["bedTime.npz", "uniform"]
    assert (unpacked / "0.004" / "lammps.restart").is_file()
    for start in (None, 0.002):  # from 0.002 s: its means subtracted, read from its summary
        original = diffagg.bed.profile(work / "a" / run, t_start=start)
        kept = diffagg.bed.profile(unpacked, t_start=start)
        for key in ("voidage", "velocity", "bed", "above"):
            np.testing.assert_array_equal(kept[key], original[key], err_msg=f"{key} {start}")
    subprocess.run(
        [str(rel / "Allrun"), "--dir", "b", "--continue", "--end", "0.006", *common],
        cwd=work, check=True, capture_output=True,
    )  # fmt: skip
    assert (unpacked / "0.006" / "pMean").is_file()
    # the case logs every 20 steps (logEvery), each cost line the sum of those 20
    log = (unpacked / "log.diffusionLammpsFoam").read_text()
    assert re.findall(r"^Time = (\S+)$", log, re.MULTILINE) == ["0.002", "0.004", "0.006"]
    assert len(re.findall(r"^cost: .* s over 20 steps ", log, re.MULTILINE)) == 3
    samples = unpacked / "postProcessing" / "pBottom"
    assert sorted(p.name for p in samples.iterdir()) == ["0", "0.004"]  # one segment each
    (res,) = diffagg.bed.profiles([unpacked], out=work / "profiles", figures=False)
    assert (res["t0"], res["t_end"], res["simulated"]) == (0.001, pytest.approx(0.006), 0.006)
    assert (work / "profiles" / "summary.csv").is_file()
    # when and where the smoothed solid fraction first peaked: a logged step, in the bed
    assert res["logged"]["eps_max_t"] in (0.0, 0.002, 0.004, 0.006)  # the start included
    x, y, z = res["logged"]["eps_max_at"]
    assert 0 < x < 0.044 and 0 < y < 0.12 and 0 < z < 0.01
