"""A misspelled key is an error listing the valid keys and the nearest, in every dictionary the
utility reads (diffusionAggregateDict, its <model>Coeffs, solver, interpolation), before any
file is written. (The function object: test_function_object; diffusionDPMFoam: test_dpmfoam.)"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

import diffagg
from diffagg import FoamError

BASE = {"bandwidth": 3, "outputs": ["alpha"]}
CHEBYSHEV = (
    "Unknown key 'tolerence' in chebyshevCoeffs (did you mean 'tolerance'?); valid keys: "
    "(limit maxStages stencil tolerance)"
)
INTERPOLATION = (
    "Unknown key 'feilds' in interpolation (did you mean 'fields'?); valid keys: "
    "(fields scheme smooth)"
)

CASES = [
    # (entries on top of BASE, message)
    (
        {"seedng": "centroid"},
        "Unknown key 'seedng' in diffusionAggregateDict (did you mean 'seeding'?)",
    ),
    (
        {"bandwith": 3},
        "Unknown key 'bandwith' in diffusionAggregateDict (did you mean 'bandwidth'?)",
    ),
    ({"chebyshevCoefs": {"tolerance": 1e-6}}, "(did you mean 'chebyshevCoeffs'?)"),
    (
        {"smoothing": "chebyshev", "chebyshevCoeffs": {"tolerence": 1e-6}},
        CHEBYSHEV,
    ),
    (
        {"autoCoeffs": {"maxStage": 10}},
        "Unknown key 'maxStage' in autoCoeffs (did you mean 'maxStages'?)",
    ),
    (
        {"smoothing": "implicitEuler", "implicitEulerCoeffs": {"nStep": 2}},
        "Unknown key 'nStep' in implicitEulerCoeffs (did you mean 'nSteps'?)",
    ),
    (
        {"smoothing": "crankNicolson", "crankNicolsonCoeffs": {"steps": 2}},
        "Unknown key 'steps' in crankNicolsonCoeffs (did you mean 'nSteps'?)",
    ),
    (
        {"smoothing": "richardson", "richardsonCoeffs": {"limiter": True}},
        "Unknown key 'limiter' in richardsonCoeffs (did you mean 'limit'?)",
    ),
    (
        {"smoothing": "explicitEuler", "explicitEulerCoeffs": {"stabilitylimit": "error"}},
        "Unknown key 'stabilitylimit' in explicitEulerCoeffs (did you mean 'stabilityLimit'?)",
    ),
    (
        {"smoothing": "none", "noneCoeffs": {"nSteps": 2}},
        "Unknown key 'nSteps' in noneCoeffs; valid keys: ()",
    ),
    (
        {"seeding": "firstMoment", "firstMomentCoeffs": {"nIters": 2}},
        "Unknown key 'nIters' in firstMomentCoeffs (did you mean 'nIter'?)",
    ),
    (
        {"seeding": "gaussianKernel", "smoothing": "none", "gaussianKernelCoeffs": {"cutoff": 2}},
        "Unknown key 'cutoff' in gaussianKernelCoeffs (did you mean 'cutOff'?)",
    ),
    (
        {"seeding": "centroid", "centroidCoeffs": {"x": 1}},
        "Unknown key 'x' in centroidCoeffs; valid keys: ()",
    ),
    (
        {"solver": {"solver": "PCG", "preconditioner": "DIC", "tolerence": 1e-9}},
        "Unknown key 'tolerence' in solver (did you mean 'tolerance'?)",
    ),
    (
        {"interpolation": {"feilds": ["U.particles"]}},
        INTERPOLATION,
    ),
]


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return diffagg.make_scene(tmp_path_factory.mktemp("keys") / "box", cells=3).case


def _times(case: Path) -> set[str]:
    return {p.name for p in case.iterdir() if re.fullmatch(r"[0-9.e+-]+", p.name)}


@pytest.mark.parametrize(("entries", "message"), CASES, ids=[m[:40] for _, m in CASES])
def test_misspelled_key_is_refused(case: Path, entries: dict, message: str) -> None:
    diffagg.write_dictionary(case / "system" / "diffusionAggregateDict", {**BASE, **entries})
    before = sorted(p.relative_to(case) for p in (case / "0").rglob("*"))
    with pytest.raises(FoamError) as info:
        diffagg.run_application(case, "diffusionAggregate")
    text = " ".join(str(info.value).split())
    assert message in text, text
    assert "diffusionAggregateDict" in text
    assert sorted(p.relative_to(case) for p in (case / "0").rglob("*")) == before
    assert _times(case) == {"0"}


def test_valid_keys_are_the_python_settings(case: Path) -> None:
    """The keys the utility lists are the keys of diffagg.AggregateSettings (one list each
    side, kept equal here)."""
    diffagg.write_dictionary(case / "system" / "diffusionAggregateDict", {**BASE, "nosuchkey": 1})
    with pytest.raises(FoamError) as info:
        diffagg.run_application(case, "diffusionAggregate")
    text = " ".join(str(info.value).split())
    listed = re.search(r"valid keys: \(([^)]*)\)", text)
    assert listed, text
    assert set(listed.group(1).split()) == set(diffagg.AggregateSettings.key_names())


def test_every_openfoam_solver_key_is_accepted(case: Path) -> None:
    solver = {
        "solver": "PCG",
        "preconditioner": "DIC",
        "tolerance": 1e-12,
        "relTol": 0,
        "maxIter": 500,
        "minIter": 1,
        "nSweeps": 1,
        "smoother": "GaussSeidel",
    }
    diffagg.write_dictionary(
        case / "system" / "diffusionAggregateDict",
        {**BASE, "smoothing": "implicitEuler", "solver": solver},
    )
    diffagg.run_application(case, "diffusionAggregate")


def test_list_models_names_what_the_utility_has(tmp_path: Path) -> None:
    """``diffusionAggregate -listModels`` (run outside any case) lists the seeding and smoothing
    models this build selects and the dictionary's keys, which are diffagg.AggregateSettings'."""
    env = dict(os.environ)
    env.update(diffagg.apply_foam_environment())
    r = subprocess.run(
        ["diffusionAggregate", "-listModels"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    lines = dict(line.split(":", 1) for line in r.stdout.splitlines() if ":" in line)
    listed = {k.strip(): v.split() for k, v in lines.items()}
    assert {"centroid", "firstMoment", "gaussianKernel"} <= set(listed["seeding"])
    assert {"auto", "chebyshev", "richardson", "implicitEuler", "none"} <= set(listed["smoothing"])
    assert set(listed["keys"]) == set(diffagg.AggregateSettings.key_names())
    assert list(tmp_path.iterdir()) == []


def test_integrator_coefficients_under_auto_are_named_as_not_read(case: Path) -> None:
    """smoothing auto sets chebyshev's and richardson's coefficients itself: a user's
    chebyshevCoeffs is valid (the model's own key) but not read, and the log says so."""
    diffagg.write_dictionary(
        case / "system" / "diffusionAggregateDict",
        {**BASE, "chebyshevCoeffs": {"tolerance": 1e-6}},
    )
    diffagg.run_application(case, "diffusionAggregate")
    log = " ".join((case / "log.diffusionAggregate").read_text().split())
    assert "smoothing auto sets chebyshev's and richardson's coefficients itself" in log
    assert "chebyshevCoeffs in" in log and "is not read" in log
