#!/usr/bin/env python3
"""Make Case 4's bed for both coupled solvers from one set of parameters.

``<dir>/dx<dx>-diffusionDPMFoam``: made by ``cases/case4-fluidization/makeRun.py`` (its
particles, box, mesh, inlet, ErgunWenYu drag, smoothing dictionary, function objects), the
cloud sampling the fluid in its host cell (``--sampling cell``, as diffusionLammpsFoam does).

``<dir>/dx<dx>-diffusionLammpsFoam``: that run's mesh, fields, fluid settings,
``constant/diffusionAggregateDict`` and function objects, unchanged, with the particles as
LAMMPS atoms (``in.lammps``, ``atoms.data``: the same positions, diameter and density, at
rest) and ``constant/lammpsCouplingDict`` (ErgunWenYu, no pressure-gradient force: DPMFoam's
forces are the drag and the buoyant gravity (1 - rho_f/rho_p) g, which LAMMPS's gravity
takes; the same alphaMax). The contacts are DPMFoam's ``pairSpringSliderDashpot`` and
``wallSpringSliderDashpot`` read from the DPMFoam run and converted by ``contact.py``; the
LAMMPS time step is the fluid step over ``--demSteps`` (default 4: the sub-step DPMFoam's
collision model takes in most steps, 1/12 of the Hertz contact time at its fastest particle).
The front and back (symmetry planes, where DPMFoam's parcels rebound when their centre
reaches the plane) reflect the atoms' centres (``fix wall/reflect``).

Case 4's lattice puts every centre on one of two planes x = +-0.75 d_p, 1.5 d_p apart, so
no two spheres of different planes touch and no force has an x component: LAMMPS keeps
the atoms on their planes for good (two 2-D beds, which measured a static crystal),
while DPMFoam's tracking breaks the symmetry by round-off (1.8e-8 m off the planes at
t = 0.1 s, the whole thickness by 0.15 s). Both runs therefore start from the lattice
jittered in x too, by +-0.1 d_p (``--jitterX``, seeded), written into both.

Usage: makeRuns.py [--dx 3] [--end 1] [--write 0.01] [--dir runs] [--demSteps 4]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

import contact
import numpy as np
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

HERE = Path(__file__).resolve().parent
CASE4 = HERE.parent / "case4-fluidization"


def _args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=3.0, help="cell size / d_p")
    ap.add_argument("--end", type=float, default=1.0, help="endTime [s]")
    ap.add_argument("--write", type=float, default=0.01, help="writeInterval [s]")
    ap.add_argument("--deltaT", type=float, default=1e-4, help="fluid time step [s]")
    ap.add_argument("--n", type=int, default=2000, help="number of particles")
    ap.add_argument("--demSteps", type=int, default=4, help="LAMMPS steps per fluid step")
    ap.add_argument(
        "--jitterX",
        type=float,
        default=0.1,
        help="the lattice's x jitter, uniform in +-jitterX d_p (seeded; 0: Case 4's lattice)",
    )
    ap.add_argument("--dir", type=Path, default=Path("runs"), help="where the two runs go")
    ap.add_argument(
        "--only",
        choices=("both", "lammps"),
        default="both",
        help="lammps: make the LAMMPS run only (its DPMFoam twin is still made, in a "
        "scratch folder, as its source)",
    )
    return ap.parse_args(argv)


def _positions(path: Path) -> np.ndarray:
    """The positions of an OpenFOAM ``vectorField`` file of points ``(x y z)``."""
    rows = re.findall(
        r"^\(([-+0-9.eE]+) ([-+0-9.eE]+) ([-+0-9.eE]+)\)$", path.read_text(), re.MULTILINE
    )
    if not rows:
        raise SystemExit(f"{path}: no positions '(x y z)'")
    return np.array(rows, dtype=float)


def jitter_x(run: Path, amplitude: float) -> None:
    """Move the particles of the run's ``kinematicCloudPositions`` by a uniform random
    +-``amplitude`` d_p in x (seed 2; the lattice's own jitter, in y and z, is seed 1)."""
    path = run / "constant/kinematicCloudPositions"
    p = _positions(path)
    d = _material(run)["d"]
    p[:, 0] += np.random.default_rng(2).uniform(-amplitude, amplitude, len(p)) * d
    text = path.read_text()
    head = text[: text.index(f"\n{len(p)}\n(") + 1]
    path.write_text(
        head + f"{len(p)}\n(\n" + "".join(f"({x:.9g} {y:.9g} {z:.9g})\n" for x, y, z in p) + ")\n"
    )
    with open(run / "system/README", "a") as f:
        f.write(f"positions jittered in x by +-{amplitude:g} d_p (makeRuns.py --jitterX)\n")


def box(run: Path) -> tuple[float, float, float]:
    """Thickness (x), width (y), height (z) of the blockMeshDict's box centred in x, y."""
    text = (run / "system/blockMeshDict").read_text()
    v = re.search(r"vertices\s*\(\s*\(([^)]*)\)(?:\s*\([^)]*\)){5}\s*\(([^)]*)\)", text)
    if v is None:
        raise SystemExit(f"{run}/system/blockMeshDict: no vertices")
    lo, hi = (np.array(s.split(), dtype=float) for s in (v[1], v[2]))
    if not np.allclose(lo[:2], -hi[:2]) or lo[2] != 0:
        raise SystemExit(f"{run}/system/blockMeshDict: not a box centred in x and y from z = 0")
    return tuple(hi[:2] * 2) + (hi[2],)


def _material(run: Path) -> dict[str, float]:
    """The DPMFoam run's particle and contact properties."""
    props = ParsedParameterFile(str(run / "constant/kinematicCloudProperties"))
    const, sub = props["constantProperties"], props["subModels"]
    coeffs = sub["pairCollisionCoeffs"]
    pair, wall = coeffs["pairSpringSliderDashpotCoeffs"], coeffs["wallSpringSliderDashpotCoeffs"]
    for name, c in (("pair", pair), ("wall", wall)):
        if float(c["b"]) != 1.5 or str(c["useEquivalentSize"]) not in ("no", "False", "false"):
            raise SystemExit(f"{run}: the {name} model is not Hertzian (b 1.5) on real sizes")
        if float(c["cohesionEnergyDensity"]) != 0:
            raise SystemExit(f"{run}: the {name} model has cohesion, which LAMMPS's hertz lacks")
    inj = sub["injectionModels"]["model1"]["sizeDistribution"]["fixedValueDistribution"]
    transport = ParsedParameterFile(str(run / "constant/transportProperties"))
    phase = str(transport["continuousPhase"])
    g = ParsedParameterFile(str(run / "constant/g"))["value"]
    return {
        "d": float(inj["value"]),
        "rho": float(const["rho0"]),
        "E": float(const["youngsModulus"]),
        "nu": float(const["poissonsRatio"]),
        "alphaMax": float(const["alphaMax"]),
        "alpha": float(pair["alpha"]),
        "mu": float(pair["mu"]),
        "E_w": float(wall["youngsModulus"]),
        "nu_w": float(wall["poissonsRatio"]),
        "alpha_w": float(wall["alpha"]),
        "mu_w": float(wall["mu"]),
        "rho_f": float(transport[f"rho.{phase}"]),
        "g": float(np.linalg.norm(np.array(list(g), dtype=float))),
    }


def lammps_script(m: dict[str, float], size: tuple[float, float, float], dt: float) -> str:
    """The LAMMPS input script of the atoms ``atoms.data`` in the run's box."""
    _, W, H = size
    pair = contact.granular(*contact.pair_moduli(m["E"], m["nu"]), m["alpha"], m["mu"])
    wall = contact.granular(
        *contact.wall_moduli(m["E"], m["nu"], m["E_w"], m["nu_w"]), m["alpha_w"], m["mu_w"]
    )
    g_buoyant = m["g"] * (1 - m["rho_f"] / m["rho"])
    return f"""# Case 4's bed as LAMMPS atoms (made by makeRuns.py): the particles of its
# diffusionDPMFoam twin, its contacts converted by contact.py
units           si
atom_style      sphere
dimension       3
boundary        f f f
newton          off
comm_modify     vel yes
# the bed fills the lower part of a tall box: split it across y, not z
processors      1 * 1

# continuing from a written time: diffusionLammpsFoam sets restarting = 1 and
# restart = that time's lammps.restart (else 0 and none)
if "${{restarting}}" then "read_restart ${{restart}}" "jump SELF model"
read_data       atoms.data

label           model
# pairSpringSliderDashpot (E {m["E"]:g}, nu {m["nu"]:g}, alpha {m["alpha"]:g}, mu {m["mu"]:g})
pair_style      granular
pair_coeff      * * {pair}
neighbor        {0.1 * m["d"]:g} bin
neigh_modify    delay 0 every 1 check yes

fix             integrate all nve/sphere
# DPMFoam's gravity force on a parcel: (1 - rho_f/rho_p) g
fix             gravity all gravity {g_buoyant:.12g} vector 0 0 -1
# wallSpringSliderDashpot (E_w {m["E_w"]:g}, nu_w {m["nu_w"]:g}, alpha {m["alpha_w"]:g},
# mu {m["mu_w"]:g}) at the bottom, top and side walls
fix             bottomTop all wall/gran granular {wall} zplane 0 {H:.12g}
fix             sides all wall/gran granular {wall} yplane {-W / 2:.12g} {W / 2:.12g}
# front and back: the symmetry planes, where DPMFoam's parcels rebound with their centre
fix             frontBack all wall/reflect xlo EDGE xhi EDGE

timestep        {dt:.12g}
compute         zmean all reduce ave z
compute         ke all ke
variable        bed equal 2*c_zmean
thermo_style    custom step time atoms c_ke v_bed
thermo          {round(0.1 / dt)}
# the bed height 2<z> and the kinetic energy every fluid step
fix             series all ave/time 1 1 {round(1e-4 / dt)} v_bed c_ke file bed.lammps
"""


def atoms_data(p: np.ndarray, size: tuple[float, float, float], d: float, rho: float) -> str:
    """LAMMPS ``read_data`` of spheres at ``p`` in the run's box."""
    T, W, H = size
    rows = "".join(
        f"{i + 1} 1 {d:.12g} {rho:.12g} {x:.12g} {y:.12g} {z:.12g}\n"
        for i, (x, y, z) in enumerate(p)
    )
    return (
        f"Case 4's particles (made by makeRuns.py)\n\n{len(p)} atoms\n1 atom types\n\n"
        f"{-T / 2:.12g} {T / 2:.12g} xlo xhi\n{-W / 2:.12g} {W / 2:.12g} ylo yhi\n"
        f"0 {H:.12g} zlo zhi\n\nAtoms # sphere\n\n{rows}"
    )


COUPLING = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    location    "constant";
    object      lammpsCouplingDict;
}}

inputScript      in.lammps;
group            all;
drag             ErgunWenYu;    // DPMFoam's ErgunWenYuDrag, on the host cell's alpha
pressureGradient false;         // DPMFoam's forces: drag and (1 - rho_f/rho_p) g (LAMMPS's)
alphaMax         {alphaMax:g};          // DPMFoam's constantProperties alphaMax
cloud            lammps;
"""


def make_lammps(dpm: Path, run: Path, dem_steps: int) -> None:
    """Write the LAMMPS twin ``run`` of the DPMFoam run ``dpm``."""
    m = _material(dpm)
    size = box(dpm)
    control = (dpm / "system/controlDict").read_text()
    dt_fluid = float(re.search(r"^deltaT\s+([-+0-9.eE]+);", control, re.MULTILINE)[1])
    if run.exists():
        shutil.rmtree(run)
    run.mkdir(parents=True)
    for d in ("0.orig", "constant", "system"):
        shutil.copytree(dpm / d, run / d)
    for f in ("constant/kinematicCloudProperties", "constant/kinematicCloudPositions"):
        (run / f).unlink()
    (run / "0.orig/U.walls").unlink()  # the walls' velocity for DPMFoam's wall model
    shutil.copytree(run / "0.orig", run / "0")
    text, n = re.subn(
        r"^application\s+\w+;", "application     diffusionLammpsFoam;", control, flags=re.MULTILINE
    )
    if n != 1:
        raise SystemExit(f"{dpm}/system/controlDict: no application line")
    (run / "system/controlDict").write_text(text)
    p = _positions(dpm / "constant/kinematicCloudPositions")
    (run / "atoms.data").write_text(atoms_data(p, size, m["d"], m["rho"]))
    (run / "in.lammps").write_text(lammps_script(m, size, dt_fluid / dem_steps))
    (run / "constant/lammpsCouplingDict").write_text(COUPLING.format(alphaMax=m["alphaMax"]))
    (run / "system/README").write_text(
        f"made by makeRuns.py from {dpm.name} ({(dpm / 'system/README').read_text().strip().replace(chr(10), '; ')}), "
        f"{dem_steps} LAMMPS steps per fluid step\n"
    )


def main(argv: list[str] | None = None) -> int:
    a = _args(argv)
    tag = f"dx{a.dx:g}"
    dpm = a.dir / f"{tag}-diffusionDPMFoam"
    if a.only == "lammps":
        dpm = a.dir / f".{tag}-diffusionDPMFoam-source"
    lmp = a.dir / f"{tag}-diffusionLammpsFoam"
    made = subprocess.run(
        [
            sys.executable,
            str(CASE4 / "makeRun.py"),
            str(dpm),
            "--dx",
            f"{a.dx:g}",
            "--end",
            f"{a.end:g}",
            "--write",
            f"{a.write:g}",
            "--deltaT",
            f"{a.deltaT:g}",
            "--n",
            str(a.n),
            "--sampling",
            "cell",
        ],
        check=False,
    )
    if made.returncode:
        return made.returncode
    try:
        if a.jitterX:
            jitter_x(dpm, a.jitterX)
        make_lammps(dpm, lmp, a.demSteps)
    except BaseException:
        shutil.rmtree(lmp, ignore_errors=True)  # no half-made run left behind
        raise
    finally:
        if a.only == "lammps":
            shutil.rmtree(dpm, ignore_errors=True)
    print(f"made {dpm if a.only == 'both' else ''} {lmp}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
