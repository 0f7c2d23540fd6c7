"""diffusionDPMFoam gives the wall collision model the walls' velocity from the field
``pairCollisionCoeffs U`` names: Case 4's ``U.walls`` (every wall at rest), which the
solver reads from the time directory, instead of U.air, whose value on the inlet is the
inflow's.

The reference is independent of the solver: one particle pressed into the bottom (the
inlet), its written collision force against the wall model's spring and dashpot computed
here from its written overlap and velocity (``diffagg.bed``, from the run's own
kinematicCloudProperties and wall-velocity field).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from diffagg import bed

from ._helpers import CASE4 as CASE
from ._helpers import DP, run_logged, solver_env

#: one particle, its centre 0.49 d_p above the bottom: pressed 0.01 d_p into the inlet
SCENE = ["--n", "1", "--width", "12", "--thick", "3", "--height", "24", "--dx", "1.5"]
STEP = "0.0001"


def _one_particle(run: Path, wall_velocity: str) -> Path:
    subprocess.run(
        [
            sys.executable,
            str(CASE / "makeRun.py"),
            str(run),
            "--smoothing",
            "none",
            "--wallVelocity",
            wall_velocity,
            "--end",
            STEP,
            "--write",
            STEP,
            "--precision",
            "17",
            *SCENE,
        ],
        check=True,
    )
    positions = run / "constant/kinematicCloudPositions"
    header = positions.read_text().split("\n\n")[0]
    positions.write_text(f"{header}\n\n1\n(\n(0 {0.12 * DP} {0.49 * DP})\n)\n")
    run_logged(["blockMesh"], run, "log.blockMesh")
    return run


def _bottom_forces(run: Path) -> dict[str, float]:
    """The written collision force (vertical) and the wall model's spring and dashpot."""
    row = bed._per_time(bed.read_bed(run), np.zeros(1), np.zeros(1))[-1]
    assert row["t"] == float(STEP)
    # the particle alone in its 1.5 d_p cell: its voidage from the cloud, and stock DPMFoam's
    # (smoothing none) alpha.air, the same PCM value
    alone = 1 - np.pi / 6 / 1.5**3
    assert abs(row["alpha_pcm"] - alone) < 1e-9 and abs(row["alpha_fluid"] - alone) < 1e-9
    return row


@pytest.mark.parametrize("wall_velocity", ["U.walls", "U.air"])
def test_the_inlet_is_a_wall_at_rest_with_U_walls(tmp_path: Path, wall_velocity: str) -> None:
    run = _one_particle(tmp_path / "run", wall_velocity)
    run_logged(["diffusionDPMFoam"], run, "log.diffusionDPMFoam")
    log = (run / "log.diffusionDPMFoam").read_text()
    reads = "Reading the collision model's wall velocity U.walls" in log
    assert reads == (wall_velocity == "U.walls")
    f = _bottom_forces(run)
    assert f["bottom"] > 0, "the particle is not pressed into the bottom"
    if wall_velocity == "U.walls":
        # A wall at rest: the dashpot only damps the particle's own (small) velocity,
        # and the written force is the model's to 1 %
        assert abs(f["dashpot"]) < 0.01 * f["bottom"]
        assert f["contacts"] == pytest.approx(f["bottom"] + f["dashpot"], rel=0.01)
    else:
        # The inlet moves upward with the inflow: the dashpot pushes the particle up
        # (the model's dashpot takes alpha.air of the host cell, the solver the face's)
        assert f["dashpot"] > 0.3 * f["bottom"]
        assert f["contacts"] - f["bottom"] == pytest.approx(f["dashpot"], rel=0.25)


def test_a_missing_wall_velocity_field_is_refused(tmp_path: Path) -> None:
    run = _one_particle(tmp_path / "run", "U.walls")
    (run / "0/U.walls").unlink()
    r = subprocess.run(
        ["diffusionDPMFoam"], cwd=run, capture_output=True, text=True, env=solver_env(), check=False
    )
    out = r.stdout + r.stderr
    assert r.returncode != 0
    assert "U.walls" in out and "cannot find file" in out, out[-2000:]
    written = [p.name for p in run.iterdir() if re.fullmatch(r"[0-9.e-]+", p.name)]
    assert written == ["0"], written
