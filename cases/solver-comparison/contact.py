#!/usr/bin/env python3
"""DPMFoam's Hertzian contacts as LAMMPS granular commands, and the check of the match.

DPMFoam v1912's ``pairSpringSliderDashpot`` and ``wallSpringSliderDashpot`` (b = 1.5), for an
overlap delta, the effective radius R (d/4 for two equal spheres, d/2 against a wall) and the
effective mass M (m/2, m):

    F_n = kN delta^1.5 - eta_N v_n,   kN = 4/3 E* sqrt(R),   eta_N = alpha sqrt(M kN) delta^0.25
    F_t = -kT xi - eta_N v_t,         kT = 8 G* sqrt(R delta),   |F_t| <= mu |F_n|

    pair: E* = E/(2 (1 - nu^2)),   G* = E/(2 (1 + nu)) / (2 (2 - nu))
    wall: E* = 1/((1 - nu^2)/E + (1 - nu_w^2)/E_w),
          G* = 1/(2 ((2 + nu - nu^2)/E + (2 + nu_w - nu_w^2)/E_w))

LAMMPS's ``pair_style granular`` and ``fix wall/gran granular`` with ``hertz kn e``
(F_n = kn a delta, a = sqrt(R delta)), ``damping tsuji`` (eta = alpha(e) sqrt(M kn a),
alpha(e) Tsuji's polynomial of the restitution coefficient e) and ``tangential mindlin kt 1
mu`` (F_t = -kt a xi - eta v_t) are the same laws term by term with

    kn = 4/3 E*,   kt = 8 G*,   e = the root of alpha(e) = alpha,   tangential damping 1.

The material variants (``hertz/material``, ``mindlin NULL``) are not used: in the wall
fix of LAMMPS 29 Sep 2021 they give E/(2 (1 - nu)) for E* and a E (2 - nu)(1 + nu)/4 for
kT (measured with ``lmp``: a sphere pressed into the wall, nu = 0 and 0.35), not the walls'
E* and 8 G* a. The two sides differ where a contact slides:
DPMFoam then clears the tangential overlap, LAMMPS rescales it to the Coulomb limit.

``python3 contact.py`` runs ``lmp`` on two spheres and a sphere on a wall and prints the
forces and the restitution coefficients of both laws (``check()``).
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

#: Tsuji's fit alpha(e) of LAMMPS's damping tsuji, highest power last
TSUJI = (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)


def tsuji_alpha(e: float) -> float:
    """The damping coefficient LAMMPS's ``damping tsuji`` derives from the restitution ``e``."""
    return sum(c * e**k for k, c in enumerate(TSUJI))


def restitution_for(alpha: float) -> float:
    """The ``e`` in [0, 1] for which ``tsuji_alpha(e) == alpha`` (bisection: alpha(e) falls
    monotonically over [0, 1], from 1.2728 to 3e-4)."""
    lo, hi = 0.0, 1.0
    if not tsuji_alpha(hi) < alpha < tsuji_alpha(lo):
        raise ValueError(f"alpha {alpha} outside Tsuji's range {tsuji_alpha(1):.4g}..1.2728")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tsuji_alpha(mid) > alpha else (lo, mid)
    return 0.5 * (lo + hi)


def pair_moduli(E: float, nu: float) -> tuple[float, float]:
    """E*, G* of two equal spheres (pairSpringSliderDashpot)."""
    return E / (2 * (1 - nu**2)), E / (2 * (1 + nu)) / (2 * (2 - nu))


def wall_moduli(E: float, nu: float, E_w: float, nu_w: float) -> tuple[float, float]:
    """E*, G* of a sphere on a wall (wallSpringSliderDashpot)."""
    return (
        1 / ((1 - nu**2) / E + (1 - nu_w**2) / E_w),
        1 / (2 * ((2 + nu - nu**2) / E + (2 + nu_w - nu_w**2) / E_w)),
    )


def granular(E_star: float, G_star: float, alpha: float, mu: float) -> str:
    """The LAMMPS granular model (pair_coeff or fix wall/gran granular arguments)."""
    return (
        f"hertz {4 / 3 * E_star:.12g} {restitution_for(alpha):.12g} "
        f"tangential mindlin {8 * G_star:.12g} 1.0 {mu:g} damping tsuji"
    )


def dpm_restitution(
    E_star: float, alpha: float, R: float, M: float, v: float, steps: int = 200000
) -> float:
    """The normal restitution of DPMFoam's law at impact speed ``v`` (velocity Verlet)."""
    kN = 4 / 3 * E_star * math.sqrt(R)
    t_c = 3.21 * (M / kN) ** 0.4 * v**-0.2  # Hertz contact time
    dt = 2 * t_c / steps
    x, u = 0.0, v  # overlap and its rate

    def acc(x: float, u: float) -> float:
        return -(kN * x**1.5 + alpha * math.sqrt(M * kN) * x**0.25 * u) / M if x > 0 else 0.0

    a = acc(x, u)
    for _ in range(steps):
        u += 0.5 * dt * a
        x += dt * u
        a = acc(x, u)
        u += 0.5 * dt * a
        if x <= 0:
            return -u / v
    raise RuntimeError("the contact did not end")


def _lmp(script: str, folder: Path) -> dict[int, np.ndarray]:
    """Run ``lmp`` on ``script`` in ``folder``; the last snapshot of dump.check by atom id."""
    (folder / "in.check").write_text(script)
    done = subprocess.run(
        ["lmp", "-in", "in.check", "-log", "none", "-screen", "none"],
        cwd=folder,
        check=False,
        capture_output=True,
        text=True,
    )
    if done.returncode:
        raise RuntimeError(f"lmp failed in {folder}: {done.stdout[-800:]}{done.stderr[-800:]}")
    last = (folder / "dump.check").read_text().split("ITEM: ATOMS")[-1].splitlines()[1:]
    return {int(r.split()[0]): np.array(r.split()[1:], dtype=float) for r in last if r.strip()}


def _script(pair: str, wall: str, atoms: str, run: str, dt: float) -> str:
    return f"""units si
atom_style sphere
boundary f f f
comm_modify vel yes
region box block -0.02 0.02 -0.02 0.02 0 0.04 units box
create_box 1 box
{atoms}
set type 1 diameter 0.0025
set type 1 density 2526
pair_style granular
pair_coeff * * {pair}
fix wall all wall/gran granular {wall} zplane 0 NULL
fix integrate all nve/sphere
timestep {dt:g}
{run}
dump d all custom 1 dump.check id x y z vx vy vz fx fy fz
dump_modify d first yes
run 0
"""


def check(
    E: float = 1e6,
    nu: float = 0.35,
    E_w: float = 1e6,
    nu_w: float = 0.23,
    alpha: float = 0.02,
    alpha_w: float = 0.01,
    d: float = 2.5e-3,
    rho: float = 2526.0,
) -> list[tuple[str, float, float]]:
    """LAMMPS against DPMFoam's formulas: (what, LAMMPS, DPMFoam) for the normal force at an
    overlap, the tangential force after a small slip, and the restitution of a head-on
    impact at 1 m/s; pair and wall (Case 4's E, nu, alpha)."""
    Ep, Gp = pair_moduli(E, nu)
    Ew, Gw = wall_moduli(E, nu, E_w, nu_w)
    pair, wall = granular(Ep, Gp, alpha, 0.1), granular(Ew, Gw, alpha_w, 0.09)
    r, delta, m = d / 2, 1e-4, rho * math.pi * d**3 / 6
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        # a pair at overlap delta (along x), a sphere pressed delta into the wall (z),
        # each with a tangential velocity vt: at the setup (run 0, no slip yet) the
        # tangential force is the dashpot's alone; after one step of dt without the
        # tangential dashpot (its factor 0) it is the spring's on the slip vt dt
        dt, vt = 1e-8, 0.01
        atoms = (
            f"create_atoms 1 single 0 0 0.01 units box\n"
            f"create_atoms 1 single {d - delta} 0 0.01 units box\n"
            f"create_atoms 1 single 0 0.01 {r - delta} units box\n"
            f"set atom 1 vy {vt}\nset atom 3 vx {vt}"
        )
        at_rest = _lmp(_script(pair, wall, atoms, "", dt), folder)
        springs = [m.replace(" 1.0 ", " 0.0 ") for m in (pair, wall)]
        slipped = _lmp(_script(*springs, atoms, "run 1", dt), folder)
        kN, kNw = 4 / 3 * Ep * math.sqrt(d / 4), 4 / 3 * Ew * math.sqrt(r)
        rows += [
            ("pair normal force [N]", -at_rest[1][6], kN * delta**1.5),
            ("wall normal force [N]", at_rest[3][8], kNw * delta**1.5),
            (
                "pair tangential dashpot [N]",
                at_rest[2][7],
                alpha * math.sqrt(m / 2 * kN) * delta**0.25 * vt,
            ),
            (
                "wall tangential dashpot [N]",
                -at_rest[3][6],
                alpha_w * math.sqrt(m * kNw) * delta**0.25 * vt,
            ),
        ]
        # the pair's normal turns by dy/r in the step: take the tangential part
        x1, x2 = slipped[1][:3], slipped[2][:3]
        n = (x2 - x1) / np.linalg.norm(x2 - x1)
        f2 = slipped[2][6:9]
        ov = d - np.linalg.norm(x2 - x1)
        ow = r - slipped[3][2]
        rows += [
            (
                "pair tangential spring [N]",
                float((f2 - (f2 @ n) * n)[1]),
                8 * Gp * math.sqrt(d / 4 * ov) * vt * dt,
            ),
            ("wall tangential spring [N]", -slipped[3][6], 8 * Gw * math.sqrt(r * ow) * vt * dt),
        ]
        # impacts at 1 m/s, no gravity, far from the wall / onto it
        atoms = (
            f"create_atoms 1 single 0 0 0.01 units box\n"
            f"create_atoms 1 single {d * 1.01} 0 0.01 units box\n"
            f"create_atoms 1 single 0 0.01 {r * 1.01} units box"
        )
        impact = _lmp(
            _script(
                pair,
                wall,
                atoms,
                "set atom 1 vx 0.5\nset atom 2 vx -0.5\nset atom 3 vz -1\nrun 20000",
                5e-8,
            ),
            folder,
        )
        rows += [
            (
                "pair restitution at 1 m/s",
                (impact[2][3] - impact[1][3]) / 1.0,
                dpm_restitution(Ep, alpha, d / 4, m / 2, 1.0),
            ),
            ("wall restitution at 1 m/s", impact[3][5], dpm_restitution(Ew, alpha_w, r, m, 1.0)),
        ]
    return rows


def main() -> int:
    for what, lammps, dpm in check():
        print(f"{what:28s} LAMMPS {lammps:.6g}  DPMFoam {dpm:.6g}  ratio {lammps / dpm:.6f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
