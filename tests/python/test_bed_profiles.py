"""diffagg profiles and diffagg bed on a synthetic run of diffusionLammpsFoam (Case 5's
layout) on a 6 x 8 x 2 box: gravity along -y, the x cloud and LAMMPS dumps.

The references are the synthetic run's own analytic fields: fieldAverage means of an
instantaneous field ``A(x, y, z) + B(x, y) cos(w t)`` (A, B linear: the depth average and
the linear interpolation between cell centres reproduce them exactly), whose mean over any
interval is known in closed form, and a pressure signal of known mean over whole periods.
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest
from _bedruns import box_points

from diffagg import bed
from diffagg._cloud import read_cloud, write_cloud
from diffagg._exceptions import ReadError
from diffagg._foamio import write_field_list, write_vol_field
from diffagg.bed import analysis, averaged, keep, written
from diffagg.bed.averaged import SUMMARY_COLUMNS
from diffagg.cli import main as cli_main

LO, HI, CELLS = (0.0, 0.0, 0.0), (0.044, 0.12, 0.01), (6, 8, 2)
DP, RHO_P, RHO_F, G = 1.2e-3, 1000.0, 1.2, 9.81
N_ATOMS = 9240
T0, DT_WRITE, N_WRITES = 0.2, 0.1, 12  # averaging from 0.2 s, means at 0.3 ... 1.4 s
#: fieldAverage counts the step ending at timeStart: its means start a step earlier (a long
#: step here, so that the test tells T_k = totalTime from t_k - timeStart)
AVERAGE_START = T0 - 0.01
OMEGA = 2 * np.pi * 1.3
LAMMPS_DT = 4e-6
#: the particles of the cloud: heights 10, 20, 30, 70 mm, the same at every time
HEIGHTS = np.array([0.01, 0.02, 0.03, 0.07])

FOAM = (
    "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {cls};\n    object {obj};\n}}\n\n"
)


def _dict(path: Path, body: str, cls: str = "dictionary") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(FOAM.format(cls=cls, obj=path.name) + body + "\n")


def _a(c: np.ndarray) -> np.ndarray:
    """The mean part of the voidage at points c (x, y, z)."""
    return 0.5 + 2.0 * c[:, 0] + 1.5 * c[:, 1] + 4.0 * c[:, 2]


def _b(c: np.ndarray) -> np.ndarray:
    return 0.05 + 1.0 * c[:, 0]


def _running(t: float) -> float:
    """The mean of cos(w t') over [AVERAGE_START, t]."""
    return _interval(AVERAGE_START, t)


def _interval(ta: float, tb: float) -> float:
    """The mean of cos(w t') over [ta, tb]."""
    return (np.sin(OMEGA * tb) - np.sin(OMEGA * ta)) / (OMEGA * (tb - ta))


def _theta(c: np.ndarray) -> np.ndarray:
    return 0.2 + 3.0 * c[:, 0]


def _momentum(c: np.ndarray, cos_mean: float) -> np.ndarray:
    """The upward solid momentum per volume: theta times a velocity, and a part in time."""
    return 0.01 + 0.5 * c[:, 0] - 0.2 * c[:, 1] + 0.02 * cos_mean


def make_run(
    folder: Path, name: str, smoothing: str = "auto", bandwidth: str = "6;\nbandwidthMode relative;"
) -> Path:
    """A run folder as Case 5's Allrun and diffusionLammpsFoam leave it, with known fields."""
    run = folder / name
    edges = box_points(run, LO, HI, CELLS)
    centres = [0.5 * (e[1:] + e[:-1]) for e in edges]
    Z, Y, X = np.meshgrid(centres[2], centres[1], centres[0], indexing="ij")
    c = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])  # blockMesh's cell order
    _dict(
        run / "constant/g",
        "dimensions [0 1 -2 0 0 0 0];\nvalue (0 -9.81 0);",
        "uniformDimensionedVectorField",
    )
    _dict(
        run / "constant/transportProperties", f"continuousPhase air;\nrho.air {RHO_F};\nnu 1.8e-5;"
    )
    _dict(run / "constant/lammpsCouplingDict", "inputScript in.bed;\ncloud lammps;")
    _dict(run / "constant/diffusionAggregateDict", f"smoothing {smoothing};\nbandwidth {bandwidth}")
    _dict(
        run / "0/U.air",
        "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n"
        "    bottom { type interstitialInletVelocity; inletVelocity uniform (0 0.6 0);"
        " value uniform (0 0.6 0); phi phi.air; alpha alpha.air; }\n"
        "    top { type pressureInletOutletVelocity; value uniform (0 0 0); }\n"
        "    walls { type noSlip; }\n}",
        "volVectorField",
    )
    _dict(
        run / "system/controlDict",
        "application diffusionLammpsFoam;\nfunctions\n{\n"
        "    pBottom { type surfaceFieldValue; regionType patch; name bottom;"
        " operation areaAverage; fields (p); }\n"
        "    probes { type probes; fields (p); probeLocations ((0.022 0.001 0.005) (0.022 0.1 0.005)); }\n"
        f"    fieldAverage1 {{ type fieldAverage; timeStart {T0}; fields (alpha.air {{ mean on; }}); }}\n"
        "}",
    )
    # the pressure: W' (1 + 0.1 sin(2 pi 5 t)), 6 whole periods from T0 to 1.4 s
    weight = N_ATOMS * np.pi / 6 * DP**3 * (RHO_P - RHO_F) * G / (0.044 * 0.01)
    t = np.round(np.arange(1, 1401) * 1e-3, 6)
    dp = weight * (1 + 0.1 * np.sin(2 * np.pi * 5 * t))
    p_bottom = (dp + RHO_F * G * 0.1) / RHO_F
    for fo, file, rows in (
        ("pBottom", "surfaceFieldValue.dat", [f"{a:g}\t{b:.17g}" for a, b in zip(t, p_bottom)]),
        ("probes", "p", [f"{a:g} {b:.17g} 0" for a, b in zip(t, p_bottom)]),
    ):
        out = run / "postProcessing" / fo / "0"
        out.mkdir(parents=True)
        (out / file).write_text("# Time value\n" + "\n".join(rows) + "\n")
    lines = [f"LAMMPS: {N_ATOMS} atoms, timestep {LAMMPS_DT} s, group all", ""]
    for i in range(1, 141):
        lines += [
            f"Time = {0.01 * i:g}",
            "Courant Number mean: 0.01 max: 0.2",
            (
                f"aggregation theta: atoms {N_ATOMS} particleSum 1 cellSum 1 relError 0 min 0"
                f" max {0.5 + i * 1e-3:g} clipped 0 iterations 3"
            ),
            "aggregation Su: particleSum (0 -0.004 0) cellSum (0 -0.004 0) relError 0 iterations 1",
            "power balance: particles 1 fluid 1 relDifference 1e-15",
            (
                "cost: DEM 0.06 locate+exchange 0.01 aggregation 0.01 interpolation 0.005 fluid 0.015"
                " step 0.1 s (LAMMPS steps 25)"
            ),
            f"ExecutionTime = {0.1 * i:g} s  ClockTime = {0.2 * i:g} s",
        ]
    (run / "log.diffusionLammpsFoam").write_text("\n".join(lines) + "\n")
    n = len(HEIGHTS)
    positions = np.column_stack([np.linspace(0.005, 0.04, n), HEIGHTS, np.full(n, 0.005)])
    patches = {"bottom": "zeroGradient", "top": "zeroGradient", "walls": "zeroGradient"}
    for k in range(N_WRITES + 1):
        tk = round(T0 + k * DT_WRITE, 6)
        time = f"{tk:g}"
        if k > 0:
            cos_mean = _running(tk)
            write_vol_field(
                run / time / "alpha.airMean", _a(c) + _b(c) * cos_mean, boundary=patches
            )
            write_vol_field(run / time / "alpha.lammpsMean", _theta(c), boundary=patches)
            u = np.zeros((len(c), 3))
            u[:, 1] = _momentum(c, cos_mean)
            write_vol_field(run / time / "alphaU.lammpsMean", u, boundary=patches)
            write_vol_field(run / time / "U.airMean", u, boundary=patches)
            write_vol_field(run / time / "pMean", 0 * _theta(c), boundary=patches)
            items = "".join(
                f"    {f} {{ totalIter {k * 10 + 1}; totalTime {tk - AVERAGE_START!r}; }}\n"
                for f in ("alpha.air", "U.air", "p", "alpha.lammps", "alphaU.lammps")
            )
            _dict(
                run / time / "uniform/functionObjects/functionObjectProperties",
                "fieldAverage1\n{\n" + items + "}",
            )
        write_vol_field(run / time / "alpha.air", 1 - 0 * _theta(c), boundary=patches)
        vel = np.tile([0.0, 0.01 * k, 0.0], (n, 1))
        write_cloud(run, positions, np.full(n, DP), vel, time=time, cloud="lammps")
        write_field_list(run / time / "lagrangian/lammps/rho", np.full(n, RHO_P), "scalarField")
        step = round(tk / LAMMPS_DT)
        (run / f"dump.bed.{step}").write_text(
            f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n"
            "0 0.044\n0 0.12\n0 0.01\nITEM: ATOMS id type x y z vx vy vz diameter mass\n"
            + "".join(
                f"{i + 1} 1 {p[0]:.17g} {p[1]:.17g} {p[2]:.17g} 0 {0.01 * k:.17g} 0 {DP!r}"
                f" {RHO_P * np.pi / 6 * DP**3:.17g}\n"
                for i, p in enumerate(positions)
            )
        )
    return run


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _expected_x(x: np.ndarray) -> np.ndarray:
    """The points clamped to the outermost cell centres across the width (6 cells of 44 mm)."""
    return np.clip(x, 0.044 / 12, 0.044 - 0.044 / 12)


def test_profiles_of_a_synthetic_lammps_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    make_run(tmp_path / "runs", "fine")
    monkeypatch.chdir(tmp_path)  # relative paths, as a user types them
    assert cli_main(["profiles", "runs/fine", "--out", "out"]) == 0
    assert "fine: diffusion, U0 0.6 m/s" in capsys.readouterr().out
    rows = _read(tmp_path / "out/profiles.csv")
    assert list(rows[0]) == [
        "run", "method", "U0", "dx_dp", "b_dp", "quantity", "y_m", "x_m", "value", "window_s",
    ]  # fmt: skip
    se_rows = _read(tmp_path / "out/profiles-se.csv")
    assert [r["x_m"] for r in se_rows] == [r["x_m"] for r in rows]
    assert len(rows) == 3 * 100
    r0 = rows[0]
    assert (r0["run"], r0["method"], float(r0["U0"]), float(r0["b_dp"])) == (
        "fine",
        "diffusion",
        0.6,
        6.0,
    )
    assert float(r0["dx_dp"]) == pytest.approx(0.044 / 6 / DP, rel=1e-3)
    assert float(r0["window_s"]) == pytest.approx(1.2)
    t_end = T0 + N_WRITES * DT_WRITE
    ends = [int(g[-1]) + 1 for g in np.array_split(np.arange(N_WRITES), bed.N_BATCHES)]
    bounds = [AVERAGE_START] + [T0 + DT_WRITE * e for e in ends]
    for quantity, y in (("voidage", 0.0164), ("voidage", 0.0312), ("particleVelocityY", 0.0199)):
        mine = [r for r in rows if r["quantity"] == quantity and float(r["y_m"]) == y]
        se = [r for r in se_rows if r["quantity"] == quantity and float(r["y_m"]) == y]
        assert len(mine) == 100
        x = np.array([float(r["x_m"]) for r in mine])
        np.testing.assert_allclose(x, np.linspace(0.001, 0.043, 100), rtol=1e-6)
        xe = _expected_x(x)
        # the depth average of A's z term: its value at the mid-depth z = 5 mm
        c = np.column_stack([xe, np.full_like(xe, y), np.full_like(xe, 0.005)])
        batches = np.array([_interval(a, b) for a, b in zip(bounds[:-1], bounds[1:])])
        if quantity == "voidage":
            exact = _a(c) + _b(c) * _running(t_end)
            exact_se = np.abs(_b(c)) * np.std(batches, ddof=1) / np.sqrt(len(batches))
        else:
            exact = _momentum(c, _running(t_end)) / _theta(c)
            exact_se = 0.02 * np.std(batches, ddof=1) / np.sqrt(len(batches)) / _theta(c)
        np.testing.assert_allclose([float(r["value"]) for r in mine], exact, rtol=1e-6)
        np.testing.assert_allclose([float(r["value"]) for r in se], exact_se, rtol=1e-5)
        assert exact_se.min() > 0
    summary = _read(tmp_path / "out/summary.csv")
    assert len(summary) == 1
    s = summary[0]
    assert list(s) == list(SUMMARY_COLUMNS)
    assert s["solver"] == "diffusionLammpsFoam" and s["status"] == "stable"
    assert (float(s["t_start_s"]), float(s["t_end_s"])) == (pytest.approx(T0), pytest.approx(t_end))
    # six whole periods of the sine: its mean W', std 0.1 W' / sqrt(2), frequency 5 Hz
    assert float(s["dp_mean_over_W"]) == pytest.approx(1.0, abs=1e-3)
    weight = float(s["weight_Pa"])
    assert weight == pytest.approx(N_ATOMS * np.pi / 6 * DP**3 * (RHO_P - RHO_F) * G / 4.4e-4)
    assert float(s["dp_std_Pa"]) == pytest.approx(0.1 * weight / np.sqrt(2), rel=1e-2)
    assert float(s["f_dom_Hz"]) == pytest.approx(5.0, abs=0.2)
    # bed height 2 <h> = 65 mm; of the four particles the one at 70 mm is above it
    assert float(s["bed_height_m"]) == pytest.approx(2 * HEIGHTS.mean())
    assert float(s["share_above_bed"]) == pytest.approx(0.25)
    # the log: 140 steps to 14 s of CPU, the step's split from its cost lines
    assert float(s["cpu_s"]) == pytest.approx(14.0) and float(s["wall_s"]) == pytest.approx(28.0)
    assert float(s["cpu_s_per_simulated_s"]) == pytest.approx(10.0)
    assert float(s["share_DEM"]) == pytest.approx(0.6) and float(s["share_fluid"]) == pytest.approx(
        0.15
    )
    assert float(s["eps_s_max"]) == pytest.approx(0.64)
    spectra = _read(tmp_path / "out/spectra.csv")
    assert spectra and float(spectra[-1]["f_Hz"]) <= 20
    for png in ("profiles-diffusion.png", "spectra.png", "snapshots.png"):
        assert (tmp_path / "out" / png).stat().st_size > 0


def test_the_snapshots_show_every_run_at_one_instant(tmp_path: Path) -> None:
    """snapshots.png: PCM and diffusion at the latest written time both runs have their fields
    at (here the one before the diffusion run's last, whose fields are gone); with none in
    common, each run's latest."""
    pcm = make_run(tmp_path / "runs", "coarse-pcm", smoothing="none")
    diffusion = make_run(tmp_path / "runs", "fine")
    last = max((d for d in diffusion.glob("*/alpha.air")), key=lambda f: float(f.parent.name))
    last.unlink()
    res = bed.profiles([pcm, diffusion], out=tmp_path / "out")
    t_end = T0 + N_WRITES * DT_WRITE
    assert averaged.snapshot_time(res) == pytest.approx(t_end - DT_WRITE)
    assert (tmp_path / "out" / "snapshots.png").stat().st_size > 0
    res[0]["snapshot_times"] = [t_end]
    assert averaged.snapshot_time(res) is None


def test_lammps_dumps_give_the_clouds_bed(tmp_path: Path) -> None:
    run = make_run(tmp_path, "fine")
    a = bed.profile(run)
    b = bed.profile(run, dumps="dump.bed.*")
    assert a["bed"] == pytest.approx(2 * HEIGHTS.mean()) and b["bed"] == pytest.approx(a["bed"])
    assert b["above"] == a["above"] == pytest.approx(0.25)
    # the density from the dump's mass: the same weight
    res = bed.analyse(run, t_start=T0, dumps="dump.bed.*")
    assert res["weight"] == pytest.approx(a["weight"])
    # a dump without the mass: an error naming the file, never a default density
    dump = run / f"dump.bed.{round(0.5 / LAMMPS_DT)}"
    dump.write_text(dump.read_text().replace(" diameter mass", " diameter radius"))
    with pytest.raises(ReadError, match=f"{dump}.*missing column.*mass"):
        bed.profile(run, dumps="dump.bed.*")
    with pytest.raises(ReadError, match="no LAMMPS dump file matches"):
        bed.profile(run, dumps="dump.none.*")


def test_bed_report_of_a_lammps_run(tmp_path: Path) -> None:
    """Case 5's names pair the meshes: U0.6-dx3-diffusion with U0.6-dx1-diffusion."""
    runs = [make_run(tmp_path / "runs", f"U0.6-dx{dx}-diffusion") for dx in (3, 1)]
    text = bed.report(runs, t_start=T0)
    row = next(line for line in text.splitlines() if line.startswith("| U0.6-dx3-diffusion"))
    assert " | 1.000 | " in row  # mean/W'
    assert "- U0.6-diffusion: change dx 3 d_p -> 1 d_p: mean +0.0 % (± 0.0): PASS" in text
    # the drag: 0.004 N up against W' over the cross-section
    res = bed.analyse(runs[0], t_start=T0)
    assert res["drag"] == pytest.approx(0.004 / 4.4e-4)
    assert res["bed"] == pytest.approx(2 * HEIGHTS.mean())
    assert res["H"] == pytest.approx(0.12) and res["W"] == pytest.approx(0.044)
    # LAMMPS computes the contacts: no collision force of the cloud
    assert np.isnan(res["contacts"])


def test_pcm_and_an_absolute_bandwidth(tmp_path: Path) -> None:
    pcm = bed.profile(make_run(tmp_path, "pcm", smoothing="none"))
    assert pcm["method"] == "pcm" and np.isnan(pcm["b_dp"])
    absolute = make_run(tmp_path, "abs", bandwidth=f"{6 * DP!r};\nbandwidthMode absolute;")
    assert bed.profile(absolute)["b_dp"] == pytest.approx(6.0)


def test_missing_data_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    run = make_run(tmp_path, "fine")
    out = tmp_path / "out"
    rho = run / "0.5/lagrangian/lammps/rho"
    rho.unlink()
    assert cli_main(["profiles", str(run), "--out", str(out)]) == 1
    assert str(rho) in capsys.readouterr().err
    assert not out.exists()
    write_field_list(rho, np.full(len(HEIGHTS), RHO_P), "scalarField")
    props = run / "0.9/uniform/functionObjects/functionObjectProperties"
    text = props.read_text()
    props.write_text(text.replace("alpha.lammps {", "alpha.solid {"))
    with pytest.raises(ReadError, match="no entry 'alpha.lammps' in fieldAverage1"):
        bed.profile(run)
    props.write_text(text)
    mean = run / "0.7/alphaU.lammpsMean"
    mean.unlink()
    with pytest.raises(ReadError, match="alphaU.lammpsMean"):
        bed.profile(run)
    assert cli_main(["profiles", str(run), "--out", str(out)]) == 1
    assert str(mean) in capsys.readouterr().err
    assert not out.exists()
    (run / "constant/g").unlink()
    with pytest.raises(ReadError, match="constant/g: missing"):
        bed.read_bed(run)


def test_batch_means_of_running_means() -> None:
    """A signal x(t) = t: its running mean from 0 is t/2; the batch means are the midpoints."""
    t = np.arange(1, 13, dtype=float)
    values, lengths = bed.batch_means(t, t / 2)
    np.testing.assert_allclose(lengths, 2.0)
    np.testing.assert_allclose(values, [1, 3, 5, 7, 9, 11])
    assert len(bed.batch_means(t[:5], t[:5] / 2)[0]) == 0


def test_an_x_cloud_written_on_two_ranks(tmp_path: Path) -> None:
    """diffusionLammpsFoam on 2 ranks writes each rank's atoms into processor<r>/<time>/:
    the bed's statistics join them."""
    run = make_run(tmp_path, "fine")
    whole = bed.profile(run)
    for d in sorted(run.glob("[0-9]*")):
        cloud = d / "lagrangian/lammps"
        if not cloud.is_dir():
            continue
        c = read_cloud(run, d.name, "lammps")
        for rank, part in enumerate((slice(0, 1), slice(1, None))):
            write_cloud(
                run / f"processor{rank}", c.positions[part], c.diameters[part],
                c.velocities[part], time=d.name, cloud="lammps",
            )  # fmt: skip
            rho = run / f"processor{rank}" / d.name / "lagrangian/lammps/rho"
            write_field_list(rho, np.full(len(c.diameters[part]), RHO_P), "scalarField")
        shutil.rmtree(cloud)
    split = bed.profile(run)
    assert split["bed"] == whole["bed"] and split["above"] == whole["above"]
    assert split["weight"] == whole["weight"]


def test_a_later_window_from_the_running_means(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """--tStart: the window from a later written time, its means recovered exactly from the
    running means (the averaging began at timeStart); the pressure over the same window."""
    make_run(tmp_path / "runs", "fine")
    monkeypatch.chdir(tmp_path)
    assert cli_main(["profiles", "runs/fine", "--tStart", "0.55", "--out", "late"]) == 0
    rows = _read(tmp_path / "late/profiles.csv")
    se_rows = _read(tmp_path / "late/profiles-se.csv")
    t_end = T0 + N_WRITES * DT_WRITE
    mine = [r for r in rows if r["quantity"] == "voidage" and float(r["y_m"]) == 0.0164]
    x = _expected_x(np.array([float(r["x_m"]) for r in mine]))
    c = np.column_stack([x, np.full_like(x, 0.0164), np.full_like(x, 0.005)])
    exact = _a(c) + _b(c) * _interval(0.6, t_end)  # the first written time >= 0.55
    np.testing.assert_allclose([float(r["value"]) for r in mine], exact, rtol=1e-6)
    assert float(mine[0]["window_s"]) == pytest.approx(t_end - 0.6)
    assert all(float(r["value"]) > 0 for r in se_rows)
    s = _read(tmp_path / "late/summary.csv")[0]
    assert float(s["t_start_s"]) == pytest.approx(0.6)
    assert cli_main(["profiles", "runs/fine", "--tStart", "1.35", "--out", "none"]) != 0
    assert not (tmp_path / "none").exists()


def test_the_kept_summary_of_dropped_times_gives_the_same_profiles(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A run whose earlier written times keep only their summary (diffagg.bed.written, as Case
    5's ./checkpoint packs it): the means and particles of those times deleted, the profiles,
    their batch standard errors and the bed height are those of the whole run, bit for bit;
    a time with neither its means nor its summary is an error naming the missing file."""
    run = make_run(tmp_path / "runs", "fine")
    monkeypatch.chdir(tmp_path)
    assert cli_main(["profiles", "runs/fine", "--out", "whole"]) == 0
    assert keep.main(["runs/fine"]) == 0
    folders = sorted((d for d in run.glob("*/alpha.airMean")), key=lambda f: float(f.parent.name))
    folders = [f.parent for f in folders]
    for d in folders[:-1]:  # all written times with means but the latest
        for f in d.glob("*Mean"):
            f.unlink()
        shutil.rmtree(d / "lagrangian")
        assert (d / written.KEPT).is_file()
    assert cli_main(["profiles", "runs/fine", "--out", "kept"]) == 0
    for name in ("profiles.csv", "profiles-se.csv"):
        assert (tmp_path / "kept" / name).read_text() == (tmp_path / "whole" / name).read_text()
    whole, kept = _read(tmp_path / "whole/summary.csv")[0], _read(tmp_path / "kept/summary.csv")[0]
    assert kept["bed_height_m"] == whole["bed_height_m"]
    assert kept["bed_height_2se_m"] == whole["bed_height_2se_m"]
    (folders[2] / written.KEPT).unlink()
    with pytest.raises(ReadError, match=rf"{folders[2].name}.*alpha.airMean.*no bedTime.npz"):
        bed.profile(run)


def test_a_log_written_every_n_steps(tmp_path: Path) -> None:
    """diffusionLammpsFoam's logEvery: each cost line sums the steps since the last one
    ('over N steps'); the cost split and the time a step are those of all steps."""
    run = make_run(tmp_path / "runs", "fine")
    log = run / "log.diffusionLammpsFoam"
    one = " step 0.1 s (LAMMPS steps 25)"
    log.write_text(log.read_text().replace(one, " step 1 s over 10 steps (LAMMPS steps 25 a step)"))
    stats = analysis.log_statistics(bed.read_bed(run))
    assert stats["s_per_step"] == pytest.approx(0.1, rel=1e-12)
    assert stats["split"]["DEM"] == pytest.approx(0.06, rel=1e-12)


def test_merge_keeps_the_runs_read_before(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """--merge: a run read later joins the tables of one read before (its rows replaced if read
    again, never doubled); the figures show both; tables of other columns are refused, with
    nothing written."""
    make_run(tmp_path / "runs", "fine")
    make_run(tmp_path / "runs", "coarse-pcm", smoothing="none")
    monkeypatch.chdir(tmp_path)
    assert cli_main(["profiles", "runs/fine", "--out", "out"]) == 0
    alone = (tmp_path / "out/profiles.csv").read_text()
    assert cli_main(["profiles", "runs/coarse-pcm", "--out", "out", "--merge"]) == 0
    assert cli_main(["profiles", "runs/fine", "--out", "out", "--merge"]) == 0
    both = _read(tmp_path / "out/profiles.csv")
    assert sorted({r["run"] for r in both}) == ["coarse-pcm", "fine"]
    assert len(both) == 2 * 3 * 100
    assert [r for r in both if r["run"] == "fine"] == [
        r for r in csv.DictReader(alone.splitlines())
    ]
    assert [r["run"] for r in _read(tmp_path / "out/summary.csv")] == ["coarse-pcm", "fine"]
    drawn = bed.tables.table_runs(tmp_path / "out")
    assert {r["name"]: r["method"] for r in drawn} == {"coarse-pcm": "pcm", "fine": "diffusion"}
    fine = next(r for r in drawn if r["name"] == "fine")
    assert fine["voidage"].shape == (2, 100) and fine["velocity_heights"] == (0.0199,)
    for png in ("profiles-pcm.png", "profiles-diffusion.png"):
        assert (tmp_path / "out" / png).stat().st_size > 0
    summary = tmp_path / "out/summary.csv"
    summary.write_text("run,other\nx,1\n")
    before = (tmp_path / "out/profiles.csv").read_text()
    assert cli_main(["profiles", "runs/fine", "--out", "out", "--merge"]) != 0
    assert (tmp_path / "out/profiles.csv").read_text() == before


def test_when_and_where_the_solid_fraction_peaked(tmp_path: Path) -> None:
    """summary.csv: the first logged time the smoothed solid fraction reached its largest value
    and where (diffusionLammpsFoam's maxAt), across the width and above the bottom; a table
    written before those columns is merged with nan in them."""
    run = make_run(tmp_path / "runs", "fine")
    log = run / "log.diffusionLammpsFoam"
    log.write_text(
        log.read_text().replace("iterations 3\n", "iterations 3 maxAt (0.011 0.021 0.005)\n")
    )
    out = tmp_path / "out"
    old = ",".join(SUMMARY_COLUMNS[:-3]) + "\nolder," + ",".join(["1"] * (len(SUMMARY_COLUMNS) - 4))
    out.mkdir()
    (out / "summary.csv").write_text(old + "\n")
    bed.profiles([run], out=out, figures=False, merge=True)
    older, s = _read(out / "summary.csv")
    assert float(s["eps_s_max"]) == pytest.approx(0.64)
    assert float(s["eps_s_max_t_s"]) == pytest.approx(1.4)
    assert float(s["eps_s_max_x_m"]) == pytest.approx(0.011 - LO[0])
    assert float(s["eps_s_max_y_m"]) == pytest.approx(0.021 - LO[1])
    assert older["run"] == "older" and older["eps_s_max_t_s"] == "nan"
