"""Write bed.dump: a LAMMPS ``dump custom`` of a packed bed (the gallery's input).

1800 non-overlapping 2 mm spheres, placed at random, in the lower half of a 44 x 120 x 10 mm box (gravity along
-y), with LAMMPS's total force ``fx fy fz`` and a drag fix's ``f_drag[1..3]`` columns.

    python3 bed_dump.py bed.dump
"""

import sys

import numpy as np

rng = np.random.default_rng(7)
d = 2e-3
box = np.array([0.044, 0.06, 0.01])  # the bed fills the lower half of the 120 mm box
centres = np.empty((1800, 3))
k = 0
while k < len(centres):  # random sequential addition: no two spheres overlap
    c = d / 2 + rng.uniform(0, 1, 3) * (box - d)
    if k == 0 or np.min(np.sum((centres[:k] - c) ** 2, axis=1)) >= d * d:
        centres[k] = c
        k += 1
x, y, z = centres.T
n = x.size
weight = 2500 * np.pi * d**3 / 6 * 9.81
drag = np.column_stack(
    [rng.normal(0, 0.02 * weight, n), weight * (0.6 + 0.3 * y / y.max()), rng.normal(0, 0.02 * weight, n)]
)
total = drag + np.column_stack([np.zeros(n), -weight * np.ones(n), np.zeros(n)])
velocity = rng.normal(0, 1e-3, (n, 3))
columns = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "radius"]
columns += ["f_drag[1]", "f_drag[2]", "f_drag[3]"]
table = np.column_stack(
    [np.arange(1, n + 1), np.ones(n), x, y, z, velocity, total, np.full(n, d / 2), drag]
)
with open(sys.argv[1] if len(sys.argv) > 1 else "bed.dump", "w") as out:
    out.write(f"ITEM: TIMESTEP\n50000\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n")
    out.write("0 0.044\n0 0.12\n0 0.01\n")
    out.write("ITEM: ATOMS " + " ".join(columns) + "\n")
    np.savetxt(out, table, fmt=["%d", "%d"] + ["%.9g"] * (len(columns) - 2))
