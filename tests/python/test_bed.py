"""diffagg.bed: fluidised-bed statistics (Case 4's runs) on synthetic signals and synthetic runs.

The references are the signals' own parameters (a sine of known mean, amplitude and
frequency plus seeded noise), not the code under test.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _bedruns import box_points

from diffagg import bed
from diffagg._exceptions import ConfigError, ReadError
from diffagg.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]
MAKE_RUN = ROOT / "cases" / "case4-fluidization" / "makeRun.py"
#: Case 4's air and glass beads, gravity, particle diameter (its case files say so)
RHO_F, RHO_P, G, DP = 1.2, 2526.0, 9.81, 2.5e-3
LOG = "log.diffusionDPMFoam"
DT = 1e-3
#: particle 0 pressed 0.1 mm into the bottom wall, particle 1 as far above z = 0.02 m, so
#: the mean height stays 0.02 m
OVERLAP = 1e-4
Z0 = DP / 2 - OVERLAP
Z1 = 0.02 + (0.01 - Z0)


def _weight() -> float:
    """W' of the fake runs' 2000 glass beads over the 30 x 3 d_p cross-section, Pa."""
    return bed.buoyant_weight(2000, [DP], [RHO_P], RHO_F, G, 30 * 3 * DP**2)


def _signal(t: np.ndarray, mean: float, amp: float, freq: float, noise: float = 0.0):
    rng = np.random.default_rng(3)
    return mean + amp * np.sin(2 * np.pi * freq * t) + noise * rng.standard_normal(len(t))


def test_statistics_of_a_noisy_sine() -> None:
    t = np.arange(0, 5 + DT / 2, DT)
    s = bed.signal_statistics(t, _signal(t, 700.0, 200.0, 4.0, noise=20.0), t_start=0.5)
    assert s["t_start"] == 0.5 and s["t_end"] == pytest.approx(5.0)
    assert s["se"] > 0
    assert abs(s["mean"] - 700.0) < max(3 * s["se"], 1.0)
    assert s["std"] == pytest.approx(np.sqrt(200.0**2 / 2 + 20.0**2), rel=0.01)
    assert s["f_res"] == pytest.approx(1 / 4.5, rel=1e-3)
    assert abs(s["f_dom"] - 4.0) <= s["f_res"] / 4
    assert s["f_mean"] == pytest.approx(4.0, abs=0.2)
    assert 0 < s["se_f_mean"] < 0.2


def test_t_end_closes_the_window() -> None:
    """A signal that jumps at t = 2 s: the window 0.5-2 s sees only the first level."""
    t = np.arange(0, 5 + DT / 2, DT)
    dp = np.where(t <= 2.0, 700.0, 1400.0) + _signal(t, 0.0, 50.0, 4.0)
    s = bed.signal_statistics(t, dp, t_start=0.5, t_end=2.0)
    assert (s["t_start"], s["t_end"]) == (0.5, pytest.approx(2.0))
    assert s["mean"] == pytest.approx(700.0, abs=5.0)
    assert s["f_res"] == pytest.approx(1 / 1.5, rel=1e-3)
    assert bed.signal_statistics(t, dp, 0.5)["mean"] > 1000


def test_verdict_needs_the_whole_band() -> None:
    assert bed.verdict(1.0, 2.0, 5.0, 4.0) == "PASS"
    assert bed.verdict(-8.0, 2.0, 5.0, 4.0) == "FAIL"
    # band wider than the criterion: 4.5 s * (6 / 2)^2 = 40.5 s would resolve it
    wide = bed.verdict(3.0, 6.0, 5.0, 4.5)
    assert wide.startswith("not resolved (band ± 6.0 % wider than the 5 % criterion")
    assert "≈ 40.5 s window" in wide
    # inside the criterion but the band straddles it: 4 s * (2 / 1)^2 = 16 s
    assert "straddling" in bed.verdict(4.0, 2.0, 5.0, 4.0)
    assert "≈ 16 s window" in bed.verdict(4.0, 2.0, 5.0, 4.0)
    assert "no band" in bed.verdict(1.0, float("nan"), 5.0, 0.4)


def test_standard_error_shrinks_with_the_window() -> None:
    """Batch means: a random-phase signal's mean is known to ~ 1/sqrt(window)."""
    rng = np.random.default_rng(5)
    t = np.arange(0, 40, DT)
    # red noise: a random walk relaxed over 0.1 s, std about 100
    x = np.zeros(len(t))
    a = np.exp(-DT / 0.1)
    e = rng.standard_normal(len(t)) * 100 * np.sqrt(1 - a * a)
    for i in range(1, len(t)):
        x[i] = a * x[i - 1] + e[i]
    short = bed.signal_statistics(t[t < 5.5], 700 + x[t < 5.5], 0.5)
    long = bed.signal_statistics(t, 700 + x, 0.5)
    assert long["se"] < short["se"]
    # the true mean is inside 4 standard errors of the long window's estimate
    assert abs(long["mean"] - 700) < 4 * long["se"]


def test_short_signal_window_starts_at_three_tenths() -> None:
    t = np.arange(0, 0.6, DT)
    s = bed.signal_statistics(t, _signal(t, 100.0, 10.0, 20.0), t_start=0.5)
    assert s["t_start"] == pytest.approx(0.3 * t[-1])


def test_bad_signal_is_refused() -> None:
    with pytest.raises(ConfigError, match="matching 1-D"):
        bed.signal_statistics([0.0, 1.0, 2.0], [1.0, 2.0])


def _fake_run(
    folder: Path, name: str, mean_over_weight: float, diverged: bool = False, lifted: bool = False
) -> Path:
    """A run folder as makeRun.py + diffusionDPMFoam leave it, with a synthetic signal."""
    run = folder / name
    subprocess.run(
        # the bottom moving with the inflow (the wall model's velocity from U.air): the
        # interstitial inlet's path; walls at rest (U.walls) in tests/openfoam/test_wall_velocity
        [sys.executable, str(MAKE_RUN), str(run), "--dx", "3", "--end", "2"]
        + ["--wallVelocity", "U.air"],
        check=True,
        capture_output=True,
    )
    box_points(run, (-1.5 * DP, -15 * DP, 0), (1.5 * DP, 15 * DP, 72 * DP), (1, 10, 24))
    weight = _weight()
    z_top = 0.9 * 72 * DP
    t = np.arange(DT, 2 + DT / 2, DT)
    dp = _signal(t, mean_over_weight * weight, 150.0, 4.0)  # 6 periods in the window
    p_bottom = (dp + RHO_F * G * z_top) / RHO_F  # kinematic, p_top = 0
    pb = run / "postProcessing/pBottom/0"
    pr = run / "postProcessing/probes/0"
    pb.mkdir(parents=True)
    pr.mkdir(parents=True)
    (pb / "surfaceFieldValue.dat").write_text(
        "# Time  areaAverage(p)\n" + "".join(f"{a:g}\t{b:.10g}\n" for a, b in zip(t, p_bottom))
    )
    (pr / "p").write_text(
        "# Probe 0 (0 0 0.0001)\n# Probe 1 (0 0 0.162)\n#  Time\n"
        + "".join(f"{a:g}  {b:.10g}  0\n" for a, b in zip(t, p_bottom))
    )
    lines = []
    area = 30 * 3 * DP**2
    for i in range(20):
        # the drag carries 97 % of the weight after t = 0.5 s, nothing before (not counted)
        drag = 0.97 * weight * area if i >= 4 else 0.0
        lines += [
            f"Time = {0.1 * (i + 1):g}",
            f"Courant Number mean: 0.01 max: {0.1 + 0.01 * i}",
            f"aggregation Su: particleSum (0 1e-9 {-drag!r}) cellSum (0 1e-9 {-drag!r}) relError 0",
            (
                "aggregation theta: parcels 2000 particleSum 1.6e-05 cellSum 1.6e-05"
                f" relError 1e-16 min 0 max {0.5 + 0.01 * i} clipped {i % 3} iterations 10"
            ),
            "aggregation time: 0.01 s of step 0.1 s",
            "interpolation time: 0.005 s of step 0.1 s",
            f"power balance: particles 1 fluid 1 relDifference {1e-3 * (i + 1)}",
            f"ExecutionTime = {1.5 * (i + 1):g} s  ClockTime = {2 * (i + 1)} s",
        ]
    (run / LOG).write_text("\n".join(lines) + "\n")
    nx, ny, nz = 1, 10, 24
    for time in ("1", "2"):
        d = run / time / "lagrangian/kinematicCloud"
        d.mkdir(parents=True)
        z3 = 0.17 if lifted and time == "2" else 0.03  # above 0.8 H = 0.144 m
        (d / "positions").write_text(
            "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class Cloud<basicKinematicCollidingParcel>;\n"
            f"    object positions;\n}}\n\n3\n(\n(0 0 {Z0!r}) 0\n(0 0.01 {Z1!r}) 1\n(0 -0.01 {z3}) 2\n)\n"
        )
        vz = 0.1 * (float(time) - 1)  # the bed accelerates upwards at 0.1 m/s2
        (d / "f").write_text(
            "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n"
            "    object f;\n}\n\n3\n(\n" + f"(0 0 {F_Z!r})\n" * 3 + ")\n"
        )
        for field, value in (("d", DP), ("rho", RHO_P)):
            (d / field).write_text(
                "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class scalarField;\n"
                f"    object {field};\n}}\n\n3\n(\n" + f"{value!r}\n" * 3 + ")\n"
            )
        (d / "U").write_text(
            "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n"
            "    object U;\n}\n\n3\n(\n" + f"(0 0 {vz!r})\n" * 3 + ")\n"
        )
        (run / time / "alpha.air").write_text(
            "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class volScalarField;\n"
            "    object alpha.air;\n}\n\ndimensions [0 0 0 0 0 0 0];\n\n"
            f"internalField nonuniform List<scalar> {nx * ny * nz}\n(\n"
            + "0.6\n" * (nx * ny * nz)
            + ")\n;\n\nboundaryField\n{\n}\n"
        )
    if diverged:
        (run / "DIVERGED").write_text("t 0.1213 Co 4.6e7\n")
    return run


#: the buoyant weight of the fake runs' 2000 particles [N]
WEIGHT = _weight() * 30 * 3 * DP**2
#: each of the 3 parcels' vertical collision force [N] (its f)
F_Z = 0.01


def _bottom_share(vz: float) -> float:
    """The force of the particle pressed OVERLAP onto the bottom, rising at vz, over the
    buoyant weight: Hertz's spring (the case's particles E = 1e6 Pa, nu = 0.35, rho 2526;
    its wall E = 1e6 Pa, nu = 0.23) and the dashpot (alpha 0.01) against a bottom that the
    wall model moves at the inflow's interstitial velocity, 2.5 m/s / alpha.air 0.6."""
    e_star = 1 / ((1 - 0.35**2) / 1e6 + (1 - 0.23**2) / 1e6)
    k = 4 / 3 * e_star * np.sqrt(DP / 2)
    mass = 2526 * np.pi * DP**3 / 6
    eta = 0.01 * np.sqrt(mass * k) * OVERLAP**0.25
    return (k * OVERLAP**1.5 + eta * (2.5 / 0.6 - vz)) / WEIGHT


def test_report_of_synthetic_runs(tmp_path: Path) -> None:
    runs = [
        _fake_run(tmp_path / "runs", "dx3-diffusion", 1.02),
        _fake_run(tmp_path / "runs", "dx1-diffusion", 1.03),
        _fake_run(tmp_path / "runs", "dx1-pcm", 0.5, diverged=True),
    ]
    text = bed.report(runs, t_start=0.5)
    out = tmp_path / "runs"
    assert (out / "results.md").read_text() == text
    for png in ("timeseries.png", "spectra.png", "snapshots.png"):
        assert (out / png).stat().st_size > 0
    rows = {
        line.split("|")[1].strip(): line for line in text.splitlines() if line.startswith("| dx")
    }
    assert " 1.020 " in rows["dx3-diffusion"] and " 1.030 " in rows["dx1-diffusion"]
    assert "diverged at t = 0.1213 s" in rows["dx1-pcm"] and "| – |" in rows["dx1-pcm"]
    # mean bed height 2<z> = 40 mm, none in the top fifth; the largest eps_s and clipped
    # cells from the log
    # (2 samples of the height: no batch band); the solver log's shares and power imbalance
    assert "| 40.0 | nan | 0.0 % | 0.690 | 2 |" in rows["dx3-diffusion"]
    assert "| 10.0 % | 5.0 % | 0.01 | 0.100 |" in rows["dx3-diffusion"]
    # the solver's CPU and wall time at its last step
    assert rows["dx3-diffusion"].endswith("| 0.100 | 30 | 40 |")
    # a pure sine: no batch-to-batch spread of the mean, so a zero band decides
    assert "- dx3-diffusion: mean dp within 5 % of W': +2.0 % (± 0.0): PASS" in text
    # the drag's share of the weight from the log's momentum sums, over the window only;
    # the walls' from the parcels' collision forces, the bottom's from the particle pressed
    # onto it (mean of t = 1 and 2 s, where it rises at 0 and 0.1 m/s)
    bottom = (_bottom_share(0.0) + _bottom_share(0.1)) / 2
    assert 0.05 < bottom < 0.1
    contacts = 3 * F_Z / WEIGHT
    assert (
        f"| 1.020 | 0.000 | 0.970 | 1.052 | {contacts:.3f} | {bottom:.3f} |"
        in rows["dx3-diffusion"]
    )
    # the voidage of the bottom particle's host cell (it holds that particle alone, 3 d_p
    # wide): 1 - (pi/6) / 27 unsmoothed, and the written alpha.air
    assert f"| {bottom:.3f} | {1 - np.pi / 6 / 27:.3f} / 0.600 |" in rows["dx3-diffusion"]
    # and the walls the rest: 1 - 0.97 + 0.1 m/s2 / ((1 - rho_f/rho_p) g) = 4.0 %
    assert (
        "(the drag carries 97.0 % of W', the bed's mean acceleration +1.0 %, the walls'"
        f" contacts 4.0 %; the cloud's collision force {100 * contacts:.1f} % ± nan" in text
    )
    # a diverged run's row has the header's columns
    assert rows["dx1-pcm"].count("|") == text.splitlines()[0].count("|")
    assert "- diffusion: change dx 3 d_p -> 1 d_p: mean +1.0 % (± 0.0): PASS" in text
    assert "bed +0.0 % (± nan): not resolved (no band" in text
    assert "dx 1.5 d_p" not in text  # no 1.5 d_p run
    assert "f_dom +0.0 % (resolution 17 %, informative)" in text
    assert (
        "- dx1-diffusion: smoothing + interpolation 15.0 % of the step (10.0 + 5.0; ≤ 30 %: PASS)"
        in text
    )
    assert "- pcm: dx 3 d_p -> 1 d_p" not in text  # only dx1-pcm: no pair to compare


def test_bad_run_folder_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    run = _fake_run(tmp_path, "dx3-pcm", 1.0)
    probes = run / "postProcessing/probes/0/p"
    probes.write_text("# Probe 0\n0.001 1 two\n")
    with pytest.raises(ReadError, match="not a table of numbers"):
        bed.analyse(run)
    assert cli_main(["bed", str(run)]) == 1
    assert str(probes) in capsys.readouterr().err
    assert not (tmp_path / "results.md").exists()
    (run / LOG).unlink()
    assert cli_main(["bed", str(run)]) == 1
    assert LOG in capsys.readouterr().err


def test_a_line_being_written_is_left_out(tmp_path: Path) -> None:
    """A run stopped (or still running) mid-line: its complete rows are read, no more."""
    run = _fake_run(tmp_path, "dx3-pcm", 1.0)
    t, dp = bed.pressure_drop(run)
    for name in ("pBottom/0/surfaceFieldValue.dat", "probes/0/p"):
        path = run / "postProcessing" / name
        path.write_text(path.read_text() + "2.0002\t1.2")  # half a row, no newline
    t_cut, dp_cut = bed.pressure_drop(run)
    np.testing.assert_array_equal(t_cut, t)
    np.testing.assert_array_equal(dp_cut, dp)
    path.write_text(path.read_text() + "3\n")  # now complete, but one column short
    with pytest.raises(ReadError, match="rows of different lengths"):
        bed.pressure_drop(run)


def test_folders_without_a_log_are_named_and_skipped(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    run = _fake_run(tmp_path, "dx3-pcm", 1.0)
    empty = tmp_path / "dx1-pcm"
    empty.mkdir()
    assert cli_main(["bed", str(run), str(empty), "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert f"skipping {empty}" in captured.err
    assert "| dx3-pcm |" in captured.out and "| dx1-pcm |" not in captured.out
    assert (tmp_path / "out" / "results.md").is_file()


def test_per_time_table_and_t_end(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--perTime: each written time's bed height, share in the top fifth, median dp, the
    bottom wall's load."""
    run = _fake_run(tmp_path / "runs", "dx1-diffusion", 1.0, lifted=True)
    out = tmp_path / "out"
    assert (
        cli_main(
            ["bed", str(run), "--tStart", "0.5", "--tEnd", "1.5", "--perTime", "--out", str(out)]
        )
        == 0
    )
    text = (out / "results.md").read_text()
    assert "| 0.50-1.50 |" in text
    # only t = 1 is written inside the window: bed 40 mm, none on top
    assert "| 40.0 | nan | 0.0 % |" in text
    times = (out / "times.md").read_text()
    weight = _weight()
    rows = [
        line.split("|")[1:-1] for line in times.splitlines() if line.startswith(("| 1 ", "| 2 "))
    ]
    assert [r[0].strip() for r in rows] == ["1", "2"]
    assert [r[2].strip() for r in rows] == ["40.0", "133.3"]
    assert [r[3].strip() for r in rows] == ["0.0 %", "33.3 %"]
    assert [r[4].strip() for r in rows] == [f"{3 * F_Z / WEIGHT:.3f}"] * 2
    assert [r[5].strip() for r in rows] == [f"{_bottom_share(v):.3f}" for v in (0.0, 0.1)]
    # median of the sine since the previous written time: its mean
    assert abs(float(rows[1][1]) - weight) < 2
    capsys.readouterr()
    assert (
        cli_main(["bed", str(run), "--tStart", "1", "--tEnd", "0.5", "--out", str(out / "x")]) == 1
    )
    assert "--tEnd 0.5 must be after --tStart 1" in capsys.readouterr().err
    assert not (out / "x").exists()


def test_bottom_force_by_phase() -> None:
    """The bottom's share of W' split by whether dp is below W' at the written time."""
    w, area = 700.0, 2e-3
    rows = [
        {"dp": 500.0, "bottom": 0.2 * w * area, "dashpot": 0.0},
        {"dp": 600.0, "bottom": 0.05 * w * area, "dashpot": 0.05 * w * area},
        {"dp": 900.0, "bottom": 0.0, "dashpot": 0.0},
        {"dp": float("nan"), "bottom": 1.0, "dashpot": 1.0},  # no dp since the last time
    ]
    phase = bed.bottom_by_phase(rows, w, area)
    assert phase["low"] == pytest.approx(0.15)
    assert phase["high"] == pytest.approx(0.0)
    assert phase["n_low"] == pytest.approx(2 / 3)
