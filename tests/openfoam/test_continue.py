"""Case 4's ``Allrun --continue``: a run goes on from its last written time to a later end,
and ``diffagg bed`` reads the continued run as one run (a longer statistics window).

The reference is the same run made in one go: a continuation must give the same samples,
the same values up to the restart, and after it the uninterrupted run's values to the
written precision at most steps and the same mean. Not bit for bit: the restart reads the
fields as written (10 digits), and the first two steps after it differ by up to 15 % of dp
(DPMFoam re-derives its carrier flux at start-up), as a few later ones do where the bed
amplifies the last digits (measured: the median difference 1e-7 of the largest dp, the
means 2e-5 apart)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from diffagg import bed

from ._helpers import CASE4, solver_env

COMMON = ["--write", "0.01", "--no-report", "-j", "1"]
RUN = "dx3-diffusion"


def _allrun(*args: str) -> subprocess.CompletedProcess[str]:
    """Allrun with ``args`` (options, the run's name last) and COMMON."""
    return subprocess.run(
        [str(CASE4 / "Allrun"), *COMMON, *args],
        env=solver_env(),
        capture_output=True,
        text=True,
        check=False,
    )


def test_a_continued_run_is_the_run_made_in_one_go(tmp_path: Path) -> None:
    split, whole = tmp_path / "split", tmp_path / "whole"
    assert _allrun("--end", "0.02", "--dir", str(split), RUN).returncode == 0
    assert _allrun("--end", "0.04", "--dir", str(split), "--continue", RUN).returncode == 0
    assert _allrun("--end", "0.04", "--dir", str(whole), RUN).returncode == 0
    a, b = split / RUN, whole / RUN
    assert (a / "postProcessing/pBottom/0.02").is_dir()  # the continuation's own folder
    t, dp = bed.pressure_drop(a)
    t0, dp0 = bed.pressure_drop(b)
    np.testing.assert_array_equal(t, t0)  # every step once, 1e-4 ... 0.04 s
    restart = int(np.searchsorted(t0, 0.02, side="right"))
    assert restart == 200
    np.testing.assert_array_equal(dp[:restart], dp0[:restart])
    after = slice(restart + 2, None)
    diff = np.abs(dp[after] - dp0[after])
    assert np.median(diff) <= 1e-5 * np.abs(dp0).max()
    assert abs(dp[restart:].mean() - dp0[restart:].mean()) <= 0.01 * abs(dp0[restart:].mean())
    # the drag from the log: every step once; the CPU time of both parts of the log
    log = (a / bed.LOGS["diffusionDPMFoam"]).read_text()
    t_drag, _ = bed.drag_series(log, bed.read_bed(a))
    np.testing.assert_allclose(t_drag, t0, rtol=0, atol=1e-9)
    second = float(log.rsplit("ExecutionTime = ", 1)[1].split()[0])
    res = bed.analyse(a, t_start=0.01)
    assert res["cpu"] > second > 0


def test_continue_refuses_what_it_cannot_continue(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    r = _allrun("--end", "0.01", "--dir", str(runs), "--continue", RUN)
    assert r.returncode != 0 and f"{runs / RUN}: no log.diffusionDPMFoam" in r.stderr
    assert not (runs / RUN).exists()
    assert _allrun("--end", "0.01", "--dir", str(runs), RUN).returncode == 0
    before = sorted(p.name for p in (runs / RUN).iterdir())
    r = _allrun("--end", "0.01", "--dir", str(runs), "--continue", RUN)
    assert r.returncode != 0 and "already at t = 0.01 s, not before --end 0.01" in r.stderr
    # on several ranks: reconstructPar does not carry the collision records a restart reads
    r = _allrun("--end", "0.02", "--dir", str(runs), "--continue", "-np", "2", RUN)
    assert r.returncode != 0 and "--continue runs on one rank" in r.stderr
    (runs / RUN / "0.01/lagrangian/kinematicCloud/collisionRecordsPairAccessed").unlink()
    r = _allrun("--end", "0.02", "--dir", str(runs), "--continue", RUN)
    assert r.returncode != 0 and "t = 0.01 s has no collision records" in r.stderr
    assert sorted(p.name for p in (runs / RUN).iterdir()) == before
