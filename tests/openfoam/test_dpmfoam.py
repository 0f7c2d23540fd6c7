"""diffusionDPMFoam: stock DPMFoam bit for bit with smoothing none; conservation of the
smoothed coupling fields every step, serial and on 2 ranks; with the carrier interpolation
(the cloud samples smoothed fluid fields), the power balance of the coupled forces.

References are independent of the code under test: Debian's own DPMFoam binary for the
bit-for-bit comparison, and for conservation the particle volumes computed here from the
written cloud (diameters) against the cell integrals of the written alpha.air.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ._helpers import CASE4 as CASE
from ._helpers import DP, run_logged, solver_env

NSTEPS = 20
# A tiny, dense bed (lattice spacing 0.99 d_p: particles collide from step 1)
SCENE = [
    "--n",
    "300",
    "--width",
    "12",
    "--thick",
    "3",
    "--height",
    "24",
    "--dx",
    "1.5",
    "--spacing",
    "0.99",
    "--end",
    "0.002",
    "--write",
    "0.001",
    "--precision",
    "17",
]
# The same bed with gaps between the particles (lattice 1.4 d_p in a taller box: no contact in
# the 20 steps), for the comparison with stock DPMFoam. OpenFOAM's PairCollision orders the two
# parcels of a contact inside one cell by their memory addresses ("compare pointers, arbitrary
# order", PairCollision.C), so with contacts the summation order of the contact forces, and with
# it the last bits of every result, follows the heap layout of the process: measured, U.air of
# diffusionDPMFoam with smoothing none then differs from stock DPMFoam at 1e-14 for some lengths
# of the case path (the library's extra code shifts the parcels' addresses). Without contacts
# the order does not matter and every file must be the stock solver's, byte for byte.
SCENE_NO_CONTACT = [
    {"0.99": "1.4", "24": "36"}.get(v, v) if k in ("--spacing", "--height") else v
    for k, v in zip(["", *SCENE[:-1]], SCENE)
]
TIMES = ["0.001", "0.002"]
NUM = r"([-+0-9.eE]+)"


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))


#: the cloud samples U.air at the host cell; the smoother solves to round-off
LINEAR = ["--sampling", "cell", "--tolerance", "1e-15"]


def _make(
    run: Path,
    smoothing: str,
    nprocs: int = 1,
    solver: str = "diffusionDPMFoam",
    interpolation: str = "weighted",
    scene: list[str] = SCENE,
    edit=None,
    options: tuple[str, ...] | list[str] = (),
) -> Path:
    subprocess.run(
        [
            sys.executable,
            str(CASE / "makeRun.py"),
            str(run),
            "--smoothing",
            smoothing,
            "--interpolation",
            interpolation,
            *options,
            *scene,
        ],
        check=True,
    )
    if edit is not None:
        edit(run)
    run_logged(["blockMesh"], run, "log.blockMesh")
    if nprocs > 1:
        run_logged(["decomposePar"], run, "log.decomposePar")
        run_logged(
            [
                "mpirun",
                "-np",
                str(nprocs),
                "-x",
                "PATH",
                "-x",
                "LD_LIBRARY_PATH",
                solver,
                "-parallel",
            ],
            run,
            f"log.{solver}",
        )
    else:
        run_logged([solver], run, f"log.{solver}")
    return run


def _assert_no_contact(run: Path) -> None:
    """The premise of a byte-for-byte comparison: no parcel-parcel contact at a written time
    (OpenFOAM sums the forces of a contact inside one cell in the order of the parcels'
    addresses, see SCENE_NO_CONTACT)."""
    for t in TIMES:
        records = run / t / "lagrangian/kinematicCloud/collisionRecordsPairOrigIdOfOther"
        assert re.search(r"\b[1-9]\d*\(", records.read_text()) is None, f"{t}: parcels in contact"


def _log(run: Path) -> dict[str, np.ndarray]:
    """Per-step conservation sums and errors printed by diffusionDPMFoam."""
    text = (run / "log.diffusionDPMFoam").read_text()
    theta = re.findall(
        rf"aggregation theta: parcels (\d+) particleSum {NUM} cellSum {NUM} relError {NUM}"
        rf" min {NUM} max {NUM} clipped (\d+)",
        text,
    )
    su = re.findall(
        rf"aggregation Su: particleSum \({NUM} {NUM} {NUM}\) cellSum "
        rf"\({NUM} {NUM} {NUM}\) relError {NUM}",
        text,
    )
    sp = re.findall(rf"aggregation Sp: particleSum {NUM} cellSum {NUM} relError {NUM}", text)
    power = re.findall(rf"power balance: particles {NUM} fluid {NUM} relDifference {NUM}", text)
    return {
        k: np.array(v, dtype=float)
        for k, v in (("theta", theta), ("Su", su), ("Sp", sp), ("power", power))
    }


def _internal(path: Path) -> np.ndarray:
    """internalField or a lagrangian scalar list of an ascii OpenFOAM file."""
    text = path.read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    if m is None:
        u = re.search(r"^(\d+)\s*\{([^}]*)\}", text, re.MULTILINE)  # uniform list: N{value}
        if u is not None:
            return np.full(int(u.group(1)), float(u.group(2)))
        m = re.search(r"^(\d+)\s*\(", text, re.MULTILINE)
    n = int(m.group(1))
    vals = np.array(text[m.end() :].split(")")[0].split(), dtype=float)
    assert len(vals) == n
    return vals


def _volumes(run: Path, time: str) -> tuple[float, float]:
    """(sum over particles of pi d^3/6, sum over cells of (1 - alpha.air) V)."""
    dirs = sorted(run.glob("processor*")) or [run]
    V = (1.5 * DP) ** 3
    vp = sum(
        (np.pi / 6 * _internal(d / time / "lagrangian/kinematicCloud/d") ** 3).sum() for d in dirs
    )
    vc = sum(((1 - _internal(d / time / "alpha.air")) * V).sum() for d in dirs)
    return vp, vc


def test_smoothing_none_is_stock_dpmfoam(tmp_path: Path) -> None:
    if shutil.which("DPMFoam", path=solver_env()["PATH"]) is None:
        pytest.fail("Debian's DPMFoam is not installed")
    # Stock DPMFoam can only give the wall model a field it solves for (U.air)
    stock_walls = ["--wallVelocity", "U.air"]
    ours = _make(tmp_path / "ours", "none", scene=SCENE_NO_CONTACT, options=stock_walls)
    stock = _make(
        tmp_path / "stock", "none", solver="DPMFoam", scene=SCENE_NO_CONTACT, options=stock_walls
    )
    assert "move-collide subCycles" in (stock / "log.DPMFoam").read_text()
    _assert_no_contact(stock)
    for t in TIMES:
        files = sorted(p.relative_to(stock / t) for p in (stock / t).rglob("*") if p.is_file())
        assert files, t
        assert "lagrangian/kinematicCloud/positions" in map(str, files)
        for f in files:
            assert (ours / t / f).read_bytes() == (stock / t / f).read_bytes(), f"{t}/{f}"
    assert len(_log(ours)["theta"]) == NSTEPS + 1


@pytest.mark.parametrize("nprocs", [1, 2])
def test_diffusion_conserves_volume_and_momentum(tmp_path: Path, nprocs: int) -> None:
    run = _make(tmp_path / "run", "implicitEuler", nprocs)
    s = _log(run)
    theta, su, sp = s["theta"], s["Su"], s["Sp"]
    assert len(theta) == NSTEPS + 1 and len(su) == NSTEPS and len(sp) == NSTEPS
    assert (theta[1:, 0] == 300).all()
    # The solver's own bookkeeping, every step
    assert theta[1:, 3].max() <= 1e-10
    assert su[:, 6].max() <= 1e-10
    assert sp[:, 2].max() <= 1e-10
    assert (theta[:, 6] == 0).all(), "alpha.air clipped: the check below would not hold"
    # Momentum: the drag acts (not a trivially zero sum)
    assert np.abs(su[:, 2]).max() > 0 and (sp[:, 0] > 0).all()
    # From both sides, independently of the solver: written particles vs written cells
    for t in TIMES:
        vp, vc = _volumes(run, t)
        assert abs(vc - vp) <= 1e-10 * vp, (t, vp, vc)


def test_two_ranks_agree_with_serial(tmp_path: Path) -> None:
    serial = _log(_make(tmp_path / "serial", "implicitEuler"))
    par = _log(_make(tmp_path / "parallel", "implicitEuler", 2))
    # The first coupling step has the same particles and the same fluid on 1 and 2 ranks:
    # its particle sums and cell integrals agree to round-off
    for key, cols, row in (("theta", [1, 2], 1), ("Su", list(range(6)), 0), ("Sp", [0, 1], 0)):
        a, b = serial[key][row, cols], par[key][row, cols]
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * np.abs(a).max())
    # Conservation holds equally well on 2 ranks
    assert par["theta"][1:, 3].max() <= 1e-10 and par["Su"][:, 6].max() <= 1e-10


@pytest.mark.parametrize("nprocs", [1, 2])
def test_power_balance_with_a_linear_smoother(tmp_path: Path, nprocs: int) -> None:
    """sum_p f_p.u~(x_p) = -sum_c F_c.U_c V_c every step: u~ = S(U) sampled at the host cell,
    F the smoothed force, S implicit Euler (self-adjoint); on 2 ranks as on 1."""
    run = _make(tmp_path / "run", "implicitEuler", nprocs, interpolation="plain", options=LINEAR)
    assert "velocity S(U)" in (run / "log.diffusionDPMFoam").read_text()
    power = _log(run)["power"]
    assert len(power) == NSTEPS
    # The drag does work from step 2 on (step 1 injects the parcels into still air)
    assert (np.abs(power[1:, 0]) > 1e-3).all()
    assert power[:, 2].max() <= 1e-10
    np.testing.assert_allclose(power[:, 1], power[:, 0], rtol=1e-10, atol=0)


def test_drag_voidage_fluid_or_smoothed(tmp_path: Path) -> None:
    """The drag reads the fluid's alpha.air (interpolation fields (U.air)) or S(alpha.air)
    (fields (U.air alpha.air)): the plain velocity's power balance holds with either (it is
    the velocity's identity, whatever the drag coefficients), and the drag differs."""
    runs = {
        v: _make(
            tmp_path / v,
            "implicitEuler",
            interpolation="plain",
            options=[*LINEAR, "--dragVoidage", v],
        )
        for v in ("fluid", "smoothed")
    }
    logs = {v: _log(run) for v, run in runs.items()}
    text = {v: (run / "log.diffusionDPMFoam").read_text() for v, run in runs.items()}
    assert "interpolation: fields 1(U.air) " in text["fluid"]
    assert "interpolation: fields 2(U.air alpha.air) " in text["smoothed"]
    for v in runs:
        assert logs[v]["power"][:, 2].max() <= 1e-10, v
    drag = {v: logs[v]["Su"][1:, 2] for v in runs}
    assert np.abs(drag["fluid"]).max() > 0
    assert not np.array_equal(drag["fluid"], drag["smoothed"])


def test_power_balance_two_ranks_agree_with_serial(tmp_path: Path) -> None:
    def tight(run: Path) -> None:
        # Step 1 injects into still air (no work); step 2 sees step 1's fluid, which
        # agrees between 1 and 2 ranks only to the fluid solvers' tolerance
        fv = run / "system/fvSolution"
        fv.write_text(
            re.sub(r"relTol\s+[0-9.e-]+;", "relTol 0;", fv.read_text()).replace(
                "tolerance       1e-0", "tolerance       1e-1"
            )
        )

    serial = _log(
        _make(tmp_path / "s", "implicitEuler", interpolation="plain", edit=tight, options=LINEAR)
    )
    par = _log(
        _make(tmp_path / "p", "implicitEuler", 2, interpolation="plain", edit=tight, options=LINEAR)
    )
    np.testing.assert_allclose(par["power"][1, :2], serial["power"][1, :2], rtol=1e-9)


def test_weighted_velocity_is_what_the_cloud_samples(tmp_path: Path) -> None:
    """u~ = S(alpha U)/S(alpha) differs from S(U) where alpha varies: the power the
    parcels receive differs from the plain run's in the first step with work, the
    fluid's side follows (same step, same fluid)."""
    plain = _log(_make(tmp_path / "p", "implicitEuler", interpolation="plain", options=LINEAR))
    weighted = _log(_make(tmp_path / "w", "implicitEuler", options=LINEAR))
    off = _log(_make(tmp_path / "o", "implicitEuler", interpolation="off", options=LINEAR))
    assert weighted["power"][1, 0] != plain["power"][1, 0]
    # Weighted is not the adjoint of the aggregation: its balance is not exact
    assert weighted["power"][1:, 2].max() > 1e-8
    # Aggregation only: the parcels feel the raw velocity (the half coupling)
    assert off["power"][1:, 2].max() > 1e-8


def test_interpolation_smooth_false_is_aggregation_only(tmp_path: Path) -> None:
    """smooth false writes the same bytes as a dictionary without interpolation."""

    def drop(run: Path) -> None:
        agg = run / "constant/diffusionAggregateDict"
        text = agg.read_text()
        start = text.index("interpolation\n{")
        agg.write_text(text[:start] + text[text.index("}", start) + 1 :])

    off = _make(tmp_path / "off", "implicitEuler", interpolation="off", scene=SCENE_NO_CONTACT)
    absent = _make(tmp_path / "absent", "implicitEuler", edit=drop, scene=SCENE_NO_CONTACT)
    _assert_no_contact(off)
    assert "interpolation\n{" not in (absent / "constant/diffusionAggregateDict").read_text()
    for t in TIMES:
        files = sorted(p.relative_to(off / t) for p in (off / t).rglob("*") if p.is_file())
        assert "U.air" in map(str, files)
        for f in files:
            assert (absent / t / f).read_bytes() == (off / t / f).read_bytes(), f"{t}/{f}"


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("velocity        weighted;", "scheme cell;", "Unknown key 'scheme' in interpolation"),
        ("velocity        weighted;", "velocity mean;", "velocity must be weighted or plain"),
        ("(U.air)", "(U.air nosuch)", "Cannot interpolate nosuch"),
        (
            "bandwidth       6;",
            "bandwith 6;",
            "Unknown key 'bandwith' in diffusionAggregateDict (did you mean 'bandwidth'?)",
        ),
        (
            "relTol          0;",
            "reltol 0;",
            "Unknown key 'reltol' in solver (did you mean 'relTol'?)",
        ),
        (
            "richardsonCoeffs",
            "richardsonCoefs",
            (
                "Unknown key 'richardsonCoefs' in diffusionAggregateDict (did you mean "
                "'richardsonCoeffs'?)"
            ),
        ),
    ],
)
def test_bad_interpolation_keys_are_refused(
    tmp_path: Path, old: str, new: str, message: str
) -> None:
    run = tmp_path / "run"
    subprocess.run(
        [
            sys.executable,
            str(CASE / "makeRun.py"),
            str(run),
            "--smoothing",
            "implicitEuler",
            *SCENE,
        ],
        check=True,
    )
    _edit(run / "constant/diffusionAggregateDict", old, new)
    run_logged(["blockMesh"], run, "log.blockMesh")
    r = subprocess.run(
        ["diffusionDPMFoam"], cwd=run, capture_output=True, text=True, env=solver_env(), check=False
    )
    out = r.stdout + r.stderr
    assert r.returncode != 0
    assert message in out and "diffusionAggregateDict" in out
    if "in interpolation" in message:
        assert "(fields smooth velocity)" in out
    written = [p.name for p in run.iterdir() if re.fullmatch(r"[0-9.e-]+", p.name)]
    assert written == ["0"], written
