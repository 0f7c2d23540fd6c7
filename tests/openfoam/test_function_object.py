"""The coarseGraining function object on stock DPMFoam and MPPICFoam (Debian's binaries).

References, independent of the function object: the same solver run without it (its own fields
and cloud, byte for byte), diffusionAggregate reading the cloud the solver wrote at the same
time (cloudFormat openfoam) with the same keys, and the momentum source the solver wrote itself
(``<time>/kinematicCloud:UTrans``) for the force on the fluid F.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import diffagg

from ._helpers import TUTORIALS, tutorial_case

TUTORIAL = {
    "DPMFoam": TUTORIALS / "DPMFoam" / "Goldschmidt",
    "MPPICFoam": TUTORIALS / "MPPICFoam" / "column",
}
TIMES = ["2e-05", "4e-05"]
OUTPUTS = ["alpha.kinematicCloud", "U.kinematicCloud", "F.kinematicCloud"]
F = "F.kinematicCloud"
UTRANS = "kinematicCloud:UTrans"
DELTA_T = 2e-5  # tutorial_case's fixed time step
KEYS = {
    "cloud": "kinematicCloud",
    "bandwidth": 3,
    "seeding": "centroid",
    "smoothing": "implicitEuler",
    "implicitEulerCoeffs": {"nSteps": 2},
    "solver": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-14, "relTol": 0},
}

pytestmark = pytest.mark.skipif(
    not TUTORIAL["DPMFoam"].is_dir(), reason="openfoam-examples is not installed"
)


def _run(
    solver: str, case: Path, nprocs: int, function_object: bool, keys: dict[str, Any] = KEYS
) -> Path:
    """The tutorial for two steps of 2e-5 s, both written, with or without the function; in
    binary, so that the utility reads the cloud the function object saw to the last bit."""
    functions = ""
    if function_object:
        body = diffagg.format_entries(
            {
                "type": "coarseGraining",
                "libs": '("libdiffusionAggregationFunctionObjects.so")',
                **keys,
            },
            "        ",
        )
        functions = f"functions\n{{\n    coarseGraining1\n    {{\n{body}\n    }}\n}}\n"
    tutorial_case(
        TUTORIAL[solver], case, end=TIMES[-1], write=TIMES[0], binary=True, functions=functions
    )
    if nprocs > 1:
        diffagg.write_decompose_par_dict(case, nprocs, divisions=(1, 1, nprocs))
        diffagg.run_application(case, "decomposePar")
    diffagg.run_application(case, solver, nprocs=nprocs)
    return case


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str, int], tuple[Path, Path]]:
    """The solver without and with the function object (run once per solver and ranks)."""
    done: dict[tuple[str, int], tuple[Path, Path]] = {}

    def get(solver: str, nprocs: int) -> tuple[Path, Path]:
        if (solver, nprocs) not in done:
            root = tmp_path_factory.mktemp(f"{solver}-{nprocs}")
            done[solver, nprocs] = (
                _run(solver, root / "plain", nprocs, function_object=False),
                _run(solver, root / "with", nprocs, function_object=True),
            )
        return done[solver, nprocs]

    return get


def _roots(case: Path, nprocs: int) -> list[Path]:
    return [case / f"processor{r}" for r in range(nprocs)] if nprocs > 1 else [case]


def _files(root: Path, time: str) -> dict[str, bytes]:
    folder = root / time
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in OUTPUTS
    }


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("solver", ["DPMFoam", "MPPICFoam"])
def test_function_object_leaves_solver_unchanged_and_equals_utility(
    runs: Callable[[str, int], tuple[Path, Path]], solver: str, nprocs: int
) -> None:
    plain, case = runs(solver, nprocs)
    for root_plain, root in zip(_roots(plain, nprocs), _roots(case, nprocs)):
        for time in TIMES:
            # the solver's fields, cloud and uniform data, byte for byte
            reference = _files(root_plain, time)
            assert len(reference) > 10
            assert _files(root, time) == reference
            assert not any((root_plain / time / f).exists() for f in OUTPUTS)
            assert all((root / time / f).is_file() for f in OUTPUTS)
    produced = {
        (r, t, f): diffagg.read_field(r, t, f)
        for r in _roots(case, nprocs)
        for t in TIMES
        for f in OUTPUTS
        if f != F  # the utility has no force for a solver's cloud
    }
    for time in TIMES:
        fo = (case / "postProcessing" / "coarseGraining1" / time / "summary.json").read_text()
        assert '"particleSum"' in fo
    # the utility on the clouds the solver wrote, same keys
    diffagg.write_aggregate_dict(case, cloudFormat="openfoam", outputs=["alpha", "U"], **KEYS)
    for root, time, name in produced:
        (root / time / name).unlink()
    diffagg.run_application(case, "diffusionAggregate", [], nprocs=nprocs)
    for (root, time, name), values in produced.items():
        utility = diffagg.read_field(root, time, name)
        scale = max(np.abs(utility).max(), 1e-300)
        assert np.abs(values - utility).max() <= 1e-12 * scale, (root, time, name)
        if name.startswith("alpha"):
            assert utility.max() > 0


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("solver", ["DPMFoam", "MPPICFoam"])
def test_force_on_fluid_integrates_to_the_solvers_momentum_source(
    runs: Callable[[str, int], tuple[Path, Path]], solver: str, nprocs: int
) -> None:
    """Conservation of the smoothing, from both sides: the integral of F.<cloud> over the mesh
    (summed over the ranks) equals the solver's own sum of UTrans / deltaT."""
    _, case = runs(solver, nprocs)
    for time in TIMES:
        integral = np.zeros(3)
        source = np.zeros(3)
        scale = 0.0
        for root in _roots(case, nprocs):
            integral += diffagg.cell_volumes(root) @ diffagg.read_field(root, time, F)
            u_trans = diffagg.read_field(root, time, UTRANS)
            source += u_trans.sum(axis=0) / DELTA_T
            scale += np.linalg.norm(u_trans, axis=1).sum() / DELTA_T
        # (MPPICFoam's parcels, at rest in still air, exchange nothing over the first step)
        assert scale > 0 or time != TIMES[-1], (case, time)
        assert np.linalg.norm(integral - source) <= 1e-12 * scale, (time, integral, source)


def test_force_on_fluid_without_smoothing_is_the_momentum_source_per_volume(
    tmp_path: Path,
) -> None:
    """With smoothing none, F.<cloud> = UTrans / (V deltaT) in every cell, with the sign of the
    force on the fluid: the settling parcels drag the air down (along g)."""
    keys = {**KEYS, "smoothing": "none", "outputs": ["F"]}
    case = _run("DPMFoam", tmp_path / "case", 1, function_object=True, keys=keys)
    volumes = diffagg.cell_volumes(case)
    value = re.search(r"value\s*\(([^)]*)\)", (case / "constant" / "g").read_text())
    assert value, case / "constant" / "g"
    g = np.array(value.group(1).split(), dtype=float)
    for time in TIMES:
        expected = diffagg.read_field(case, time, UTRANS) / (volumes[:, None] * DELTA_T)
        force = diffagg.read_field(case, time, F)
        assert np.abs(force - expected).max() <= 1e-12 * np.abs(expected).max()
        assert not (case / time / "alpha.kinematicCloud").exists()
        assert (volumes @ force) @ g > 0


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ({**KEYS, "cloud": "kinematicClod"}, "No cloud kinematicClod in the registry"),
        (
            {**{k: v for k, v in KEYS.items() if k != "bandwidth"}, "bandwith": 3},
            (
                "Unknown key 'bandwith' in controlDict.functions.coarseGraining1 (did you mean "
                "'bandwidth'?)"
            ),
        ),
        (
            {**KEYS, "implicitEulerCoeffs": {"nStep": 2}},
            "Unknown key 'nStep' in implicitEulerCoeffs (did you mean 'nSteps'?)",
        ),
        ({**KEYS, "writeControll": "timeStep"}, "(did you mean 'writeControl'?)"),
    ],
)
def test_bad_function_entry_fails_before_the_first_step(
    tmp_path: Path, keys: dict[str, Any], message: str
) -> None:
    """A wrong cloud name or key stops the solver when the function object is built, before
    it computes a step (not at the first write time)."""
    with pytest.raises(diffagg.FoamError) as info:
        _run("DPMFoam", tmp_path / "case", 1, function_object=True, keys=keys)
    text = " ".join(str(info.value).split())
    assert message in text, text
    log = (tmp_path / "case" / "log.DPMFoam").read_text()
    assert "Evolving kinematicCloud" not in log
    assert not any((tmp_path / "case" / t).exists() for t in TIMES)
