"""The benchmark's correctness on its smallest scene: exact reference, errors, conservation.

No timing is asserted anywhere: the benchmark measures times, the tests check that what it
measures them on is right.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from diffagg import bench
from diffagg.reference import gaussian_cell_average, to_cells, uniform_edges

D = bench.D_P


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory) -> bench.Scene:
    """box32, the smallest scene of the benchmark (32^3 cells, ~19 k particles)."""
    return bench.build_box(tmp_path_factory.mktemp("bench"), 32)


@pytest.fixture(scope="module")
def runner(scene: bench.Scene) -> bench.Bench:
    b = bench.Bench(scene.case.parent, quick=True, nprocs=2, log=lambda text: None)
    b.probe()
    return b


@pytest.mark.parametrize("bandwidth", [3, 6, 12])
def test_separable_reference_matches_direct_erf_sum(bandwidth: float) -> None:
    """The interpolated separable sum equals the particle-by-particle erf sum with images."""
    n, length = 10, 10 * D
    rng = np.random.default_rng(3)
    x = rng.random((500, 3)) * length
    x[:20, 0] = 0.0  # on a wall
    x[20:40, 1] = length  # on the opposite wall
    w = np.column_stack([np.full(500, np.pi / 6 * D**3), rng.normal(size=500)])
    fast = bench.exact_box_reference(x, w, bandwidth * D, n, length)
    edges = uniform_edges((n,) * 3, (length,) * 3)
    for c in range(2):
        direct = to_cells(gaussian_cell_average(x, w[:, c], bandwidth * D, edges))
        assert np.abs(fast[:, c] - direct).max() <= 1e-5 * np.abs(direct).max()
    # conservative: the mirror images keep every particle's mass in the box
    assert fast[:, 0].sum() * D**3 == pytest.approx(w[:, 0].sum(), rel=1e-12)


def test_byte_model() -> None:
    """208 + 48 f bytes per cell and PCG/DIC iteration; 352 B on a hex box."""
    assert bench.pcg_dic_bytes_per_cell(3) == 352
    assert bench.pcg_dic_bytes_per_cell(2) == 304


def test_pareto_front() -> None:
    pts = [(1.0, 5.0), (2.0, 6.0), (3.0, 1.0), (0.5, 9.0), (4.0, 1.0)]
    assert bench.pareto_front(pts) == [(0.5, 9.0), (1.0, 5.0), (3.0, 1.0)]


def test_scene_reference_is_conservative(scene: bench.Scene, runner: bench.Bench) -> None:
    ref = runner.reference(scene, 6, 7)
    w = scene.weights(7)
    integral = ref.T @ scene.cell_volumes
    np.testing.assert_allclose(integral, w.sum(axis=0), rtol=1e-9, atol=1e-9 * np.abs(w).sum())


def test_rows_errors_and_conservation(scene: bench.Scene, runner: bench.Bench) -> None:
    """Errors fall from PCM to the diffusion rows; every row conserves every component."""
    fast = bench.Method(
        "IE N=6, PCG/DIC 1e-4, matrix reused",
        "implicitEuler",
        solver=bench.pcg(1e-4),
        reuse=True,
    )
    pcm = bench.Method("PCM", "PCM", smoothing="none", n_steps=0)
    base = runner.utility("t", scene, bench.BASELINE, 6, True)
    quick = runner.utility("t", scene, fast, 6, True)
    raw = runner.utility("t", scene, pcm, 6, True)
    assert base is not None and quick is not None and raw is not None
    # PCM at dx = d_p is ~100 % off; six implicit Euler steps get within a few per cent
    assert raw.err_alpha > 0.5
    for row in (base, quick):
        assert row.err_alpha < 0.05
        assert row.err_max < 0.05
        assert row.iterations > 0
        assert not math.isnan(row.smooth)  # the summary reports the phase (its value is not tested)
    # a loose tolerance does not change the result at the error level measured
    assert quick.err_max == pytest.approx(base.err_max, rel=0.02)
    # conservation to round-off whatever the tolerance (the residual is returned to the cells)
    for row in (base, quick, raw):
        assert row.conservation < 1e-10
        assert row.negative_cells == 0


def test_pipeline_agrees_with_the_utility(scene: bench.Scene, runner: bench.Bench) -> None:
    """laplacianFoam's N implicit Euler steps and the utility's give the same field."""
    pipe = runner.pipeline(scene, 6, 6, False)
    util = runner.utility("t", scene, bench.BASELINE, 6, False)
    assert util is not None
    assert pipe.err_alpha == pytest.approx(util.err_alpha, rel=1e-4)
    assert pipe.conservation < 1e-8  # laplacianFoam conserves to its solver tolerance


def test_scipy_row(scene: bench.Scene, runner: bench.Bench) -> None:
    """gaussian_filter on the PCM field: close to the exact answer, exactly conservative."""
    row = runner.scipy_filter(scene, 6, True)
    assert row.err_alpha < 0.05
    assert row.conservation < 1e-12


def test_markdown_and_figure(tmp_path: Path, runner: bench.Bench) -> None:
    """The table has one line per row, and the figure is written."""
    rows = [r for r in runner.rows if r.scene == "box32"]
    assert rows
    table = bench.markdown_table(rows)
    assert len(table.splitlines()) == len(rows) + 2
    bench.figure(rows, tmp_path / "pareto.png", "test")
    assert (tmp_path / "pareto.png").stat().st_size > 1000


def test_time_series_leaves_the_case_as_it_was(scene: bench.Scene, runner: bench.Bench) -> None:
    """Three times of the same cloud in one process: the later two reuse the smoothing's
    operators, and the copied times (and their summaries) are removed again."""

    def times() -> list[str]:
        return sorted(p.name for p in scene.case.iterdir() if p.name[0].isdigit())

    before = times()
    series = runner.time_series(scene, bench.methods.DEFAULT, 6, 3)
    assert times() == before == ["0"]
    assert sorted(
        p.name for p in (scene.case / "postProcessing" / "diffusionAggregate").iterdir()
    ) == ["0"]
    assert series["times"] == 3 and series["reused"] == 2
    assert series["one_time"] == pytest.approx(series["seed"] + series["smooth"] + series["write"])
    assert series["wall_series"] > 0 and series["wall_one"] > 0


def _row(method: str, seed: float, smooth: float, wall: float, err: float, ranks: int = 1):
    row = bench.Row("routes", "box64", 64**3, 1, 6, "ε+u+F", method, "x", ranks, None, 0)
    row.seed, row.smooth, row.wall, row.aggregation = seed, smooth, wall, seed + smooth
    row.read = row.locate = row.write = 0.0
    row.err_alpha = row.err_momentum = row.err_force = err
    return row


def test_user_wait_targets() -> None:
    """Aggregation and whole-run ratios against the baseline, the seeding's share and the
    2-rank seeding, each graded from the rows it names (no timing measured here)."""
    from diffagg.bench.targets import default_targets

    rows = {
        "box64 b=6": _row(bench.methods.DEFAULT.label, 0.1, 0.4, 1.0, 1e-3),
        "box64 baseline": _row("baseline", 0.05, 9.95, 12.0, 7e-3),
        "box64 np": _row(bench.methods.DEFAULT.label, 0.08, 0.3, 0.9, 1e-3, ranks=2),
    }
    series = {"times": 6.0, "wall_series": 3.0, "wall_one": 1.0, "per_extra": 0.4,
              "one_time": 0.5, "seed": 0.1, "smooth": 0.3, "write": 0.1,
              "extra_total": 0.45, "reused": 5.0}  # fmt: skip
    targets = {t.name: t for t in default_targets(rows, {}, {1: 10.0}, {}, "box64", True, series)}
    aggregation = next(t for n, t in targets.items() if n.startswith("the default's aggregation"))
    assert aggregation.ratio == pytest.approx(20.0) and aggregation.verdict == "PASS"
    whole = next(t for n, t in targets.items() if n.startswith("the default's whole run"))
    assert whole.ratio == pytest.approx(12.0) and whole.verdict == "PASS"
    assert "start-up + mesh 0.50 s (50 %)" in whole.limits  # no startUp in these rows
    seeding = next(t for n, t in targets.items() if n.startswith("the default's seeding ≤"))
    assert seeding.ratio == pytest.approx(0.25) and seeding.verdict == "PASS"
    two = next(t for n, t in targets.items() if "seeding on 2 ranks" in n)
    assert two.ratio == pytest.approx(0.8) and two.verdict == "FAIL"
    assert "--quick" in two.where
    per_time = next(t for n, t in targets.items() if n.startswith("a time series"))
    assert per_time.ratio == pytest.approx(0.8) and per_time.verdict == "PASS"
    # with the utility's own start-up timed, the rest is the libraries, the commit and the exit
    rows["box64 b=6"].mesh, rows["box64 b=6"].setup = 0.1, 0.15
    timed = default_targets(rows, {}, {1: 10.0}, {}, "box64", True)
    limits = next(t for t in timed if t.name.startswith("the default's whole run")).limits
    assert "mesh 0.10 s (10 %), set-up 0.15 s (15 %)" in limits
    assert "libraries + commit + exit 0.25 s (25 %)" in limits
    # an error above the baseline's is not comparable
    rows["box64 b=6"].err_alpha = 1e-2
    worse = default_targets(rows, {}, {1: 10.0}, {}, "box64", True)
    assert next(t for t in worse if t.name.startswith("the default's aggregation")).verdict == "n/a"


def test_readme_block_replaced_between_its_markers(tmp_path: Path) -> None:
    """The README summary is rewritten between its two markers and nowhere else; a README
    without them is left alone."""
    from diffagg.bench.report import README_BEGIN, README_END, write_readme_block
    from diffagg.bench.targets import Target

    result = {
        "info": {"date": "d", "commit": "0123456789", "dirty": False, "cores": 2,
                 "load_start": "0.0 0.0 0.0", "load_end": "0.0 0.0 0.0"},
        "quick": True,
        "elapsed": 60.0,
        "targets": [Target("mine", "1 s → 0.1 s", 10.0, 5.0, True, "box64"),
                    Target("other", "x", 2.0, 1.0, False, "box32")],
        "default_targets": 1,
    }  # fmt: skip
    readme = tmp_path / "README.md"
    readme.write_text(f"head\n{README_BEGIN}\nold\n{README_END}\ntail\n")
    assert write_readme_block(result, readme, "python3 -m diffagg.bench --quick")
    text = readme.read_text()
    assert text.startswith(f"head\n{README_BEGIN}\n") and text.endswith(f"{README_END}\ntail\n")
    assert "old" not in text and "| mine (≥ 5) | 1 s → 0.1 s | 10 | box64 | PASS |" in text
    assert "| other" not in text and "0 of 1 graded" not in text and "1 of 2 graded" in text
    plain = tmp_path / "plain.md"
    plain.write_text("no markers\n")
    assert not write_readme_block(result, plain, "cmd") and plain.read_text() == "no markers\n"
