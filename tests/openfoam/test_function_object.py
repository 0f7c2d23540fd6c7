"""The coarseGraining function object on stock DPMFoam and MPPICFoam (Debian's binaries).

References, independent of the function object: the same solver run without it (its own fields
and cloud, byte for byte), and diffusionAggregate reading the cloud the solver wrote at the same
time (cloudFormat openfoam) with the same keys.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._helpers import TUTORIALS, tutorial_case

TUTORIAL = {
    "DPMFoam": TUTORIALS / "DPMFoam" / "Goldschmidt",
    "MPPICFoam": TUTORIALS / "MPPICFoam" / "column",
}
TIMES = ["2e-05", "4e-05"]
OUTPUTS = ["alpha.kinematicCloud", "U.kinematicCloud"]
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


def _run(solver: str, case: Path, nprocs: int, function_object: bool) -> Path:
    """The tutorial for two steps of 2e-5 s, both written, with or without the function; in
    binary, so that the utility reads the cloud the function object saw to the last bit."""
    functions = ""
    if function_object:
        body = diffagg.format_entries(
            {"type": "coarseGraining", "libs": '("libdiffusionAggregation.so")', **KEYS},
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
    tmp_path: Path, solver: str, nprocs: int
) -> None:
    plain = _run(solver, tmp_path / "plain", nprocs, function_object=False)
    case = _run(solver, tmp_path / "with", nprocs, function_object=True)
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
