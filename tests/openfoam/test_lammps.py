"""diffusionLammpsFoam: LAMMPS as the DEM engine of DPMFoam's fluid equations.

References are independent of the code under test: Debian's own ``lmp`` on the same script
(coupling off), the drag law's terminal velocity solved here (one sphere settling), Ergun's
equation at the bed's voidage (a packed bed held fixed), and the balances of the coupled
forces logged every step from both sides (atoms and cells), serial and on 2 ranks.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg.bed import pressure_drop

from ._helpers import ROOT, run_logged
from ._lammps import SOLVER, TUTORIAL, log_values, make_case, read_dump, run, run_failing

pytestmark = pytest.mark.skipif(shutil.which("lmp") is None, reason="Debian's lammps not installed")

#: eight spheres (d = 1 mm, 2500 kg/m3) on a lattice, contacts and walls, dumped every 10 steps
SPHERES = """region top block 0.0015 0.0085 0.0015 0.0085 0.028 0.037 units box
lattice sc 0.004 origin 0.5 0.5 0.5
create_atoms 1 region top units box
set type 1 diameter 0.001
set type 1 density 2500
velocity all create 1e-3 4928459 dist gaussian units box
pair_style gran/hooke/history 200 NULL 50 NULL 0.5 0
pair_coeff * *
neighbor 0.0002 bin
neigh_modify delay 0
fix integrate all nve/sphere
fix gravity all gravity 9.81 vector 0 0 -1
fix walls all wall/gran hooke/history 200 NULL 50 NULL 0.5 0 zplane 0 0.04
fix sides all wall/gran hooke/history 200 NULL 50 NULL 0.5 0 xplane 0 0.01
timestep 1e-5
dump atoms all custom 10 dump.atoms id x y z vx vy vz
dump_modify atoms sort id format float %20.15g
"""


#: implicit Euler solved to round-off (a linear smoother)
TIGHT = {
    "cloud": "lammps",
    "bandwidth": 3,
    "smoothing": "implicitEuler",
    "implicitEulerCoeffs": {"nSteps": 4},
    "solver": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-15, "relTol": 0},
}


def test_coupling_off_is_lammps_alone(tmp_path: Path) -> None:
    """No fluid force: the atoms' trajectories are lmp's on the same script, to round-off."""
    case = make_case(
        tmp_path / "coupled",
        SPHERES,
        end=0.03,
        write=100,
        coupling={"drag": "none", "pressureGradient": "false"},
    )
    run(case)
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "in.alone").write_text((case / "in.settling").read_text() + "run 3000\n")
    subprocess.run(
        ["lmp", "-in", "in.alone", "-log", "none", "-screen", "none"], cwd=alone, check=True
    )
    a, b = read_dump(case / "dump.atoms"), read_dump(alone / "dump.atoms")
    assert sorted(a) == sorted(b) and max(a) == 3000
    # the atoms fell and collided (a trajectory worth comparing)
    assert a[3000][:, 3].min() < 0.028 and np.abs(a[3000][:, 4:7]).max() > 0.05
    for step in a:
        scale = np.abs(b[step][:, 1:]).max(axis=0)
        assert np.all(np.abs(a[step][:, 1:] - b[step][:, 1:]) <= 1e-13 * scale), step


def _drag_k(model: str, d: float, eps: float, s: float, rho: float, mu: float) -> float:
    """K [kg/s] of f = K (u - v) from each model's published formula, per particle."""
    vp = math.pi / 6 * d**3
    re = rho * s * d / mu
    if model == "ErgunWenYu":  # DPMFoam's, the Wen-Yu branch (alpha >= 0.8)
        cd_re = 24 * (1 + 0.15 * (eps * re) ** 0.687) if eps * re <= 1000 else 0.44 * eps * re
        return vp * 0.75 * cd_re * mu * eps**-2.65 / (eps * d**2)
    if model == "DiFelice":  # Di Felice (1994), Re of the interstitial slip
        re_e = eps * re
        cd = (0.63 + 4.8 / math.sqrt(re_e)) ** 2
        chi = 3.7 - 0.65 * math.exp(-((1.5 - math.log10(re_e)) ** 2) / 2)
        return cd * rho * math.pi * d**2 * s * eps ** (2 - chi) / 8
    # Syamlal & O'Brien (1988): beta V_p / (1 - eps)
    a = eps**4.14
    b = 0.8 * eps**1.28 if eps <= 0.85 else eps**2.65
    vr = 0.5 * (a - 0.06 * re + math.sqrt((0.06 * re) ** 2 + 0.12 * re * (2 * b - a) + a**2))
    cd = (0.63 + 4.8 * math.sqrt(vr / re)) ** 2
    return 0.75 * vp * eps * rho * s * cd / (vr**2 * d)


def _terminal_slip(
    model: str, d: float, rho_p: float, rho: float, mu: float, g: float, eps: float
) -> float:
    """The slip at which the model's drag carries the sphere's weight m g (bisection)."""
    weight = rho_p * math.pi / 6 * d**3 * g
    lo, hi = 1e-9, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _drag_k(model, d, eps, mid, rho, mu) * mid < weight else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize(
    ("model", "re", "nu", "gravity", "end"),
    [
        ("ErgunWenYu", 0.1, 1e-4, 9.26, 0.015),
        ("ErgunWenYu", 50, 1e-5, 144.0, 0.03),
        ("DiFelice", 50, 1e-5, 144.0, 0.03),
        ("SyamlalOBrien", 50, 1e-5, 144.0, 0.03),
    ],
    ids=["ErgunWenYu-Re0.1", "ErgunWenYu-Re50", "DiFelice-Re50", "SyamlalOBrien-Re50"],
)
def test_one_sphere_reaches_the_drag_laws_terminal_velocity(
    tmp_path: Path, model: str, re: float, nu: float, gravity: float, end: float
) -> None:
    """A sphere settling in a quiescent column: its slip at the end is the law's within 1 %."""
    d, rho_p, rho = 1e-3, 2000.0, 1000.0
    script = f"""create_atoms 1 single 0.0025 0.0025 0.037 units box
set type 1 diameter {d}
set type 1 density {rho_p}
pair_style gran/hooke/history 200 NULL 50 NULL 0.5 0
pair_coeff * *
neighbor 0.0002 bin
fix integrate all nve/sphere
fix gravity all gravity {gravity} vector 0 0 -1
timestep 1e-5
"""
    steps = round(end / 1e-4)
    case = make_case(
        tmp_path / "sphere",
        script,
        end=end,
        write=steps,
        nu=nu,
        coupling={"drag": model, "pressureGradient": "false"},
        aggregate={"cloud": "lammps", "bandwidth": 6, "smoothing": "none"},
    )
    run(case)
    time = f"{end:g}"
    cloud = diffagg.read_cloud(case, time, "lammps")
    # the host cell of a box mesh: the one whose centre is nearest in the max norm
    host = np.abs(diffagg.cell_centres(case) - cloud.positions[0]).max(axis=1).argmin()
    alpha = diffagg.read_field(case, time, "alpha.water")[host]
    u = diffagg.read_field(case, time, "U.water")[host]
    slip = float(np.linalg.norm(u - cloud.velocities[0]))
    expected = _terminal_slip(model, d, rho_p, rho, rho * nu, gravity, alpha)
    assert abs(rho * slip * d / (rho * nu) - re) < 0.2 * re  # the Reynolds number aimed at
    assert abs(slip - expected) < 0.01 * expected, (slip, expected)


def test_packed_bed_held_fixed_gives_ergun(tmp_path: Path) -> None:
    """Atoms frozen on a lattice, liquid flowing up through them: dp within 2 % of Ergun.

    The liquid starts at its steady velocity (superficial below and above the bed, interstitial
    in it); the voidage is smoothed over about one cell (b = 2 d_p) so that the bed's ends are
    not a jump, and dp is taken over the middle of the bed, where the voidage is the lattice's.
    """
    d, s, nu, rho, us = 1e-3, 1.2e-3, 1e-5, 1000.0, 0.005
    cell = 2 * s
    n = (2, 2, 16)
    lengths = (n[0] * cell, n[1] * cell, n[2] * cell)
    z0, z1 = 4 * cell, 12 * cell
    script = f"""lattice sc {s} origin 0.5 0.5 0.5
region bed block 0 {lengths[0]} 0 {lengths[1]} {z0} {z1} units box
create_atoms 1 region bed units box
set type 1 diameter {d}
set type 1 density 2500
pair_style gran/hooke/history 200 NULL 50 NULL 0.5 0
pair_coeff * *
neighbor 0.0001 bin
timestep 1e-5
"""
    patches = """sides { type patch; faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2)); }
        inlet { type patch; faces ((0 3 2 1)); } outlet { type patch; faces ((4 5 6 7)); }"""
    case = make_case(
        tmp_path / "bed",
        script,
        n=n,
        lengths=lengths,
        end=0.002,
        write=20,
        nu=nu,
        rho=rho,
        coupling={"pressureGradient": "false"},
        aggregate={
            "cloud": "lammps",
            "bandwidth": 2,
            "smoothing": "implicitEuler",
            "implicitEulerCoeffs": {"nSteps": 4},
        },
        patches=patches,
    )
    eps = 1 - math.pi / 6 * d**3 / s**3
    run_logged(["blockMesh"], case, "log.blockMesh")
    zc = diffagg.cell_centres(case)[:, 2]
    u0 = np.where((zc > z0) & (zc < z1), us / eps, us)
    velocity = "".join(f"(0 0 {u:.17g})\n" for u in u0)
    field = (case / "0" / "U.water").read_text()
    field = field.replace(
        "internalField   uniform (0 0 0);",
        f"internalField nonuniform List<vector> {len(u0)}\n(\n{velocity});",
    ).replace(
        "walls\n    {\n        type            noSlip;\n    }",
        f"sides {{ type slip; }} inlet {{ type fixedValue; value uniform (0 0 {us}); }}"
        " outlet { type zeroGradient; }",
    )
    (case / "0" / "U.water").write_text(field)
    pressure = (case / "0" / "p").read_text()
    wall = "walls\n    {\n        type            fixedFluxPressure;\n"
    wall += "        value           $internalField;\n    }"
    assert wall in pressure
    (case / "0" / "p").write_text(
        pressure.replace(
            wall,
            "sides { type zeroGradient; } inlet { type fixedFluxPressure; value $internalField; }"
            " outlet { type fixedValue; value $internalField; }",
        )
    )
    run(case, mesh=False)
    p = diffagg.read_field(case, "0.002", "p")
    alpha = diffagg.read_field(case, "0.002", "alpha.water")
    lower, upper = np.isclose(zc, z0 + 2.5 * cell), np.isclose(zc, z1 - 2.5 * cell)
    middle = (zc > z0 + 2 * cell) & (zc < z1 - 2 * cell)
    assert np.allclose(alpha[middle], eps, rtol=1e-3)
    mu = rho * nu
    ergun = 150 * mu * us * (1 - eps) ** 2 / (eps**3 * d**2) + 1.75 * rho * us**2 * (1 - eps) / (
        eps**3 * d
    )
    # kinematic p: the real pressure drop less the hydrostatic one, per unit length
    dpdz = -rho * (p[upper].mean() - p[lower].mean()) / (z1 - z0 - 5 * cell) - rho * 9.81
    assert abs(dpdz - ergun) < 0.02 * ergun, (dpdz, ergun)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_momentum_and_power_balance_every_step(tmp_path: Path, nprocs: int) -> None:
    """Linear smoother, plain smoothed velocity: momentum 1e-12, power 1e-10, every step."""
    case = make_case(
        tmp_path / "balance",
        SPHERES,
        end=0.003,
        write=30,
        aggregate=TIGHT | {"interpolation": {"fields": "(U.water)", "velocity": "plain"}},
    )
    run(case, nprocs)
    log = log_values(case)
    assert len(log["momentum"]) == 30 and len(log["power"]) == 30
    assert log["momentum"].max() <= 1e-12
    assert log["power"].max() <= 1e-10
    assert log["theta"].max() <= 1e-12
    summary = json.loads((case / f"{SOLVER}.json").read_text())
    assert summary["nProcs"] == nprocs and summary["coupledSteps"] == 30
    assert summary["maxMomentumRelError"] <= 1e-12


def test_two_ranks_agree_with_serial(tmp_path: Path) -> None:
    """Spheres falling apart (no contact yet): on 2 ranks, OpenFOAM's mesh split across x and
    LAMMPS's box by its own rule (along z: every atom on one rank, so the atoms' data and forces
    cross ranks), they move as on 1 rank, to round-off; each rank writes its LAMMPS atoms."""
    clouds = []
    for nprocs in (1, 2):
        case = make_case(tmp_path / f"np{nprocs}", SPHERES, end=0.003, write=30, aggregate=TIGHT)
        solution = case / "system" / "fvSolution"
        text = solution.read_text().replace("relTol          0.01", "relTol 0")
        solution.write_text(text.replace("tolerance       1e-10", "tolerance 1e-15"))
        decompose = case / "system" / "decomposeParDict"
        decompose.write_text(decompose.read_text().replace("(1 1 2)", "(2 1 1)"))
        run(case, nprocs)
        parts = [case] if nprocs == 1 else [case / "processor0", case / "processor1"]
        found = [diffagg.read_cloud(part, "0.003", "lammps") for part in parts]
        clouds.append(np.vstack([np.hstack([c.positions, c.velocities]) for c in found]))
    serial, parallel = (c[np.lexsort(np.round(c[:, :3], 6).T)] for c in clouds)
    assert serial.shape == (8, 6)
    assert np.allclose(parallel, serial, rtol=0, atol=1e-12)
    # the parts are a decomposed x cloud: the utility aggregates it on the same 2 ranks
    shutil.copy(case / "constant" / "diffusionAggregateDict", case / "system")
    mpi = ["mpirun", "-np", "2", "-x", "PATH", "-x", "LD_LIBRARY_PATH"]
    cmd = [*mpi, "diffusionAggregate", "-parallel", "-time", "0.003"]
    run_logged(cmd, case, "log.diffusionAggregate")
    summary = diffagg.read_summary(case, "0.003")
    assert summary["particles"]["located"] == 8 and summary["particles"]["decomposed"] == 1


def test_x_cloud_is_what_lammps_holds(tmp_path: Path) -> None:
    """The x cloud at a write time: the atoms of LAMMPS's dump at that step, in ID order."""
    case = make_case(tmp_path / "cloud", SPHERES, end=0.002, write=20)
    run(case)
    cloud = diffagg.read_cloud(case, "0.002", "lammps")
    dump = read_dump(case / "dump.atoms")[200]
    assert np.allclose(cloud.positions, dump[:, 1:4], rtol=0, atol=1e-14)
    assert np.allclose(cloud.velocities, dump[:, 4:7], rtol=0, atol=1e-14)
    assert np.allclose(cloud.diameters, 1e-3)
    assert np.all(cloud.forces[:, 2] > 0)  # buoyancy and drag, upward
    assert (case / "0.002" / "lammps.restart").is_file()


def test_solid_fields_carry_the_atoms_volume_and_momentum(tmp_path: Path) -> None:
    """solidFields: alpha.lammps and alphaU.lammps integrate to the atoms' volume and volume-
    weighted momentum (atoms drifting at constant velocity, nothing acting on them, so the
    step's start and its write time agree), and the x cloud's rho is the script's density."""
    # SPHERES without gravity and walls, on a finer lattice (about 200 atoms)
    drop = ("fix gravity", "fix walls", "fix sides", "dump")
    script = (
        "\n".join(line for line in SPHERES.splitlines() if not line.startswith(drop))
        .replace("0.028 0.037", "0.012 0.037")
        .replace("sc 0.004", "sc 0.002")
    )
    case = make_case(
        tmp_path / "solid",
        script,
        end=0.002,
        write=20,
        coupling={"drag": "none", "pressureGradient": "false", "solidFields": "true"},
        aggregate={"cloud": "lammps", "bandwidth": 3},
    )
    run(case)
    cloud = diffagg.read_cloud(case, "0.002", "lammps")
    volumes = math.pi / 6 * cloud.diameters**3
    cells = diffagg.cell_volumes(case)
    alpha = diffagg.read_field(case, "0.002", "alpha.lammps")
    alpha_u = diffagg.read_field(case, "0.002", "alphaU.lammps")
    assert len(cloud.diameters) > 100 and alpha.max() > 0
    assert abs(alpha @ cells - volumes.sum()) <= 1e-12 * volumes.sum()
    momentum = volumes @ cloud.velocities
    scale = volumes @ np.linalg.norm(cloud.velocities, axis=1)
    assert np.all(np.abs(alpha_u.T @ cells - momentum) <= 1e-12 * scale)
    rho = diffagg.read_field_list(case / "0.002" / "lagrangian" / "lammps" / "rho")
    assert np.allclose(rho, 2500.0, rtol=1e-13, atol=0)


def test_restart_from_a_written_time_continues_the_run(tmp_path: Path) -> None:
    """The tutorial's script stopped at a written time and continued from its LAMMPS restart
    file ends where the run straight through ends (to the fields' written precision)."""
    through = tmp_path / "through"
    shutil.copytree(TUTORIAL, through)
    shutil.copytree(through / "0.orig", through / "0")
    control = through / "system" / "controlDict"
    text = control.read_text().replace("endTime         1;", "endTime 0.004;")
    text = text.replace("writeInterval   1000;", "writeInterval 20;")
    control.write_text(text.replace("writePrecision  12;", "writePrecision 17;"))
    run(through)
    restarted = tmp_path / "restarted"
    shutil.copytree(through, restarted, ignore=shutil.ignore_patterns("0.004", "log.*"))
    run(restarted, mesh=False)
    assert "LAMMPS restart file" in (restarted / f"log.{SOLVER}").read_text()
    a = diffagg.read_cloud(through, "0.004", "lammps")
    b = diffagg.read_cloud(restarted, "0.004", "lammps")
    assert np.abs(a.positions[:, 2] - 0.03).max() > 1e-5  # the atoms moved after the restart
    assert np.allclose(b.positions, a.positions, rtol=0, atol=1e-12)
    assert np.allclose(b.velocities, a.velocities, rtol=0, atol=1e-10)


#: one sphere in the middle of the column
ONE = """create_atoms 1 single 0.005 0.005 0.02 units box
set type 1 diameter 0.001
set type 1 density 2500
timestep 1e-5
"""

BAD = {
    "no script": ({"inputScript": "in.missing"}, ONE, 'in.missing" not found'),
    "LAMMPS rejects the script": ({}, "bogus_command 1 2\n", "Unknown command: bogus_command"),
    "no atoms": ({}, "timestep 1e-5\n", "no atoms"),
    "ratio not an integer": ({}, ONE + "timestep 3e-5\n", "not a whole number"),
    "unknown key": ({"drag": "ErgunWenYu;\ndargModel x"}, ONE, "Unknown key 'dargModel'"),
    "unknown drag": ({"drag": "Stokes"}, ONE, "Unknown drag type Stokes"),
    "no log": ({"drag": "ErgunWenYu;\nlogEvery 0"}, ONE, "logEvery 0 must be at least 1"),
    "no group": ({"group": "beads"}, ONE, "no group beads"),
    "atom outside the mesh": (
        {},
        ONE.replace("0.02 units", "0.042 units"),
        "in no cell of the mesh",
    ),
}


def _times(case: Path) -> list[str]:
    """The time folders of a case."""
    return sorted(p.name for p in case.iterdir() if re.fullmatch(r"[0-9.eE+-]+", p.name))


@pytest.mark.parametrize("bad", list(BAD), ids=list(BAD))
def test_bad_input_is_refused(tmp_path: Path, bad: str) -> None:
    """Each bad input: a clear error naming the problem, non-zero exit, no time written."""
    coupling, script, message = BAD[bad]
    case = make_case(tmp_path / "bad", script, coupling=coupling)
    if bad == "atom outside the mesh":
        # the LAMMPS box is taller than the mesh: an atom above it is in no cell
        text = (case / "in.settling").read_text().replace("0 0.04 units box", "0 0.045 units box")
        (case / "in.settling").write_text(text)
    r = run_failing(case)
    out = r.stdout + r.stderr
    assert r.returncode != 0
    assert message in out, out[-2000:]
    assert _times(case) == ["0"]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("units si", "units metal"), "units metal"),
        (
            ("0.01 0 0.01 0 0.04 units box", "0.01 0 0.01 0 0.03 units box"),
            "does not contain the mesh",
        ),
        (("atom_style sphere", "atom_style atomic"), "atom_style sphere"),
    ],
    ids=["units", "box", "atom_style"],
)
def test_bad_lammps_setup_is_refused(tmp_path: Path, edit: tuple[str, str], message: str) -> None:
    """Units other than si, a box that does not contain the mesh, atoms without radius."""
    script = ONE if edit[0] != "atom_style sphere" else ONE.replace("set type 1 d", "#")
    case = make_case(tmp_path / "bad", script)
    path = case / "in.settling"
    assert edit[0] in path.read_text()
    path.write_text(path.read_text().replace(edit[0], edit[1]))
    r = run_failing(case)
    assert r.returncode != 0
    assert message in r.stdout + r.stderr, (r.stdout + r.stderr)[-2000:]
    assert _times(case) == ["0"]


def test_comparison_contacts_are_dpmfoams_law(tmp_path: Path) -> None:
    """The LAMMPS contacts of cases/solver-comparison (granular hertz, tsuji, mindlin from
    DPMFoam's E, nu, alpha) give DPMFoam's Hertzian forces and restitution: lmp against the
    law's formulas and its own integration, pair and wall, from another folder."""
    script = ROOT / "cases" / "solver-comparison" / "contact.py"
    done = subprocess.run(
        ["python3", str(script)], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    ratios = {
        m[1].strip(): float(m[2])
        for m in re.finditer(r"^(.+?) LAMMPS .* ratio ([-+0-9.eE]+)$", done.stdout, re.MULTILINE)
    }
    assert len(ratios) == 8, done.stdout
    for what, ratio in ratios.items():
        assert abs(ratio - 1) < 1e-5, (what, ratio)


def test_fluidised_bed_statistics_on_two_ranks_are_serials(tmp_path: Path) -> None:
    """Case 4's fluidised bed on diffusionLammpsFoam (cases/solver-comparison), 0.1 s on 1
    rank and on 2 (decomposePar, mpirun -np 2 ... -parallel), contacts across the ranks: the
    means of the bed pressure drop, bed height and kinetic energy over 0.05-0.1 s agree
    within LAMMPS's own serial-vs-2-rank spread on this bed's script (measured over
    0.2-0.5 s, docs/lammps.md: bed height 1.7 %, kinetic energy 8.3 %), taken as 2 % for
    dp and the height and 8 % for the energy."""
    script = ROOT / "cases" / "solver-comparison" / "serialParallel.py"
    done = subprocess.run(
        [
            sys.executable,
            str(script),
            "--coupledOnly",
            "--end",
            "0.1",
            "--tStart",
            "0.05",
            "--dir",
            "bed",
        ],
        cwd=tmp_path,
        check=False,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    relative = {
        m[1]: float(m[2])
        for m in re.finditer(
            r"^\| (Δp|bed height|kinetic energy) \|.*\| ([-+0-9.]+) % \|", done.stdout, re.MULTILINE
        )
    }
    assert sorted(relative) == sorted(["Δp", "bed height", "kinetic energy"]), done.stdout
    limits = {"Δp": 2.0, "bed height": 2.0, "kinetic energy": 8.0}
    for what, value in relative.items():
        assert abs(value) <= limits[what], (what, value, done.stdout)
    # both runs really ran: the bed fell and the fluid carried part of it
    t, dp = pressure_drop(tmp_path / "bed" / "coupled-np2")
    assert t[-1] == pytest.approx(0.1) and dp[len(dp) // 2 :].mean() > 100
