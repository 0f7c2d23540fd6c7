"""The cost split of diffusionLammpsFoam runs, from their per-step ``cost:`` log lines.

python3 costTable.py log.1 log.2 ...   # a Markdown table, the first step left out
"""

import re
import sys

PARTS = ["DEM", "locate+exchange", "aggregation", "interpolation", "fluid", "step"]


def costs(log: str) -> dict[str, float]:
    """Sums over the steps (the first, with LAMMPS's setup, left out) of each part [s]."""
    rows = []
    with open(log) as f:
        lines = f.readlines()
    for line in lines:
        if line.startswith("cost: "):
            rows.append({k: float(v) for k, v in re.findall(r"([A-Za-z+]+) ([0-9.eE+-]+)", line)})
    rows = rows[1:]
    return {k: sum(r[k] for r in rows) for k in PARTS} | {"steps": len(rows)}


def ranks(log: str) -> int:
    with open(log) as f:
        m = re.search(r"^nProcs\s*:\s*(\d+)", f.read(), re.MULTILINE)
    return int(m.group(1)) if m else 1


runs = [(ranks(log), costs(log)) for log in sys.argv[1:]]
print("| ranks | steps | " + " | ".join(f"{p} [s]" for p in PARTS) + " | coupling share |")
print("|---" * (len(PARTS) + 3) + "|")
for n, c in runs:
    coupling = c["locate+exchange"] + c["aggregation"] + c["interpolation"]
    cells = " | ".join(f"{c[p]:.3f}" for p in PARTS)
    print(f"| {n} | {c['steps']} | {cells} | {100 * coupling / c['step']:.1f} % |")
if len(runs) > 1:
    print(
        f"\nspeed-up of {runs[-1][0]} ranks over {runs[0][0]}: "
        f"{runs[0][1]['step'] / runs[-1][1]['step']:.2f}x (wall time per step)"
    )
