"""Fixtures: a stand-in for the diffusionAggregate binary."""

from __future__ import annotations

import os
import sys
import textwrap
from pathlib import Path

import pytest

_STUB = '''\
#!{python}
"""Stand-in for diffusionAggregate used to test the runner's plumbing, not the method.

Writes alpha = global cell index (from cellProcAddressing in parallel), U = (i, 2i, -i),
F = (0, 0, i) at time 0 of the case or of its processor folder, and a summary.json.
"""
import json, os, sys
from pathlib import Path
import numpy as np
import diffagg

args = sys.argv[1:]
case = Path(args[args.index("-case") + 1]) if "-case" in args else Path.cwd()
parallel = "-parallel" in args
rank = int(os.environ.get("OMPI_COMM_WORLD_RANK", "0")) if parallel else 0
where = case / f"processor{{rank}}" if parallel else case
if parallel:
    ids = diffagg.read_field_list(where / "constant" / "polyMesh" / "cellProcAddressing")
else:
    ids = np.arange(len(diffagg.cell_volumes(case)))
ids = ids.astype(float)
diffagg.write_vol_field(where / "0" / "alpha.particles", ids)
diffagg.write_vol_field(where / "0" / "U.particles", np.column_stack([ids, 2 * ids, -ids]))
diffagg.write_vol_field(where / "0" / "F.particles", np.column_stack([0 * ids, 0 * ids, ids]))
if rank == 0:
    out = case / "postProcessing" / "diffusionAggregate" / "0"
    out.mkdir(parents=True, exist_ok=True)
    nprocs = int(os.environ.get("OMPI_COMM_WORLD_SIZE", "1")) if parallel else 1
    (out / "summary.json").write_text(json.dumps({{"nProcs": nprocs, "args": args}}))
print("End")
'''


@pytest.fixture
def stub_utility(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, foam_env: dict[str, str]) -> Path:
    """Put a stand-in ``diffusionAggregate`` first on PATH (for this test only)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "diffusionAggregate"
    exe.write_text(textwrap.dedent(_STUB.format(python=sys.executable)))
    exe.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    return exe
