"""The chebyshev integrator and the auto default on the hard meshes: raw tets (~88 deg),
sheared polyhedra (~73 deg), skewed hexes (~70 deg, cyclic), the orthogonal control, and
rods graded 1:100 (aspect ratio) and with a 10x cell-size jump.

Positivity is measured without the limiter (the polynomial is not positive by construction)
and required with it: eps_s >= 0, every field conservative to 1e-12 from both sides. auto
must pick chebyshev where its stage count is modest and richardson where the smallest cells
make it large, and say so in the summary.
"""

from __future__ import annotations

import numpy as np
import pytest

import diffagg
from diffagg import _awkward_meshes as _meshes
from diffagg.reference.spectrum import spectral_radius

from ._hard import ALPHA, aggregate_dict, conservation, random_particles

B_ABS = 0.004
MESHES = {
    "orthogonal hex (control)": _meshes.hex_box,
    "raw tets": _meshes.raw_tets,
    "sheared polyhedra": _meshes.sheared_polyhedra,
    "skewed hex": _meshes.skewed_hex,
}
RODS = {"graded 1:100 (aspect ratio)": ([(0.04, 40)], 3e-5), "10x cell-size jump": ([(0.02, 20), (0.02, 2)], 3e-3)}  # fmt: skip


@pytest.fixture(scope="module", params=list(MESHES) + list(RODS))
def mesh(request, tmp_path_factory) -> dict:
    name = request.param
    root = tmp_path_factory.mktemp("cheb") / "case"
    if name in MESHES:
        case, domain = MESHES[name](root)
        rng = np.random.default_rng(5)
        p = random_particles(4, -0.0015, 0.0015, 1e-3, seed=5)
        p["positions"] = np.asarray(domain.centre) + rng.uniform(-0.0015, 0.0015, (4, 3))
        entries = {"absolute": B_ABS}
    else:
        blocks, width = RODS[name]
        case = _meshes.rod(root, blocks, width)
        length = sum(b[0] for b in blocks)
        p = random_particles(20, (0, 0, 0), (length, width, width), 1e-3, seed=8)
        entries = {"bandwidth": 3}
    diffagg.write_cloud(case, **p)
    return {"name": name, "case": case, "p": p, "entries": entries}


def test_chebyshev_positivity_measured_and_limited(mesh, record) -> None:
    """chebyshev, default tolerance: the minimum without the limiter is recorded; with it
    eps_s >= 0 and alpha, momentum and force conservative to 1e-12."""
    case, p = mesh["case"], mesh["p"]
    aggregate_dict(case, smoothing="chebyshev", chebyshevCoeffs={"limit": False},
                   outputs=["alpha"], **mesh["entries"])  # fmt: skip
    raw = diffagg.read_field(case, "0", ALPHA) if diffagg.run_aggregate(case) else None
    aggregate_dict(case, smoothing="chebyshev", **mesh["entries"])
    summary = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    choice = summary["smoothingChoice"]
    record(f"{mesh['name']}, chebyshev ({choice['stages']} products)",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           rawMinOverMax=float(raw.min() / raw.max()), limitedMass=choice["limitedMass"],
           expectation="conservation <= 1e-12, eps_s >= 0 (limiter); raw minimum measured")  # fmt: skip
    assert set(errs) == {"alpha", "momentum", "force"}
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    assert a.min() >= -1e-12 * a.max()


def test_auto_default_on_hard_meshes(mesh, record) -> None:
    """The default (auto): conservative to 1e-12, eps_s >= 0, and the summary names the model
    and the reason; above measureAbove (48 products) the model whose measured cost is lower
    (richardson only below costRatio, 0.5, of chebyshev's), with what was measured."""
    case, p = mesh["case"], mesh["p"]
    aggregate_dict(case, smoothing=None, seeding=None, solver=None,
                   implicitEulerCoeffs=None, **mesh["entries"])  # fmt: skip
    summary = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    choice = summary["smoothingChoice"]
    record(f"{mesh['name']}, default (auto: {choice['model']})",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           reason=choice["reason"])  # fmt: skip
    assert summary["smoothing"] == "auto"
    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    needed = int(choice["reason"].split("chebyshev needs ")[1].split()[0])
    if needed <= 48:  # measureAbove: chebyshev, unmeasured
        assert choice["model"] == "chebyshev" and "measured" not in choice, choice
    else:  # measured: richardson only below costRatio of chebyshev's cost
        m = choice["measured"]
        cheaper = m.get("richardsonSeconds", float("inf")) < m["costRatio"] * m["chebyshevSeconds"]
        assert choice["model"] == ("richardson" if cheaper else "chebyshev"), choice
        assert (m["trialIterations"] >= m["trialIterationLimit"]) == ("richardsonSeconds" not in m)


def test_spectral_bound_holds_the_spectrum(mesh, record) -> None:
    """chebyshev's lambdaMax (2 tauLambdaMaxHalf/tau of the summary) is at least the operator's
    largest eigenvalue (Lanczos on the matrix assembled from the mesh in Python) and at most its
    Gershgorin bounds: a polynomial built on [0, lambdaMax] damps every mode. Recorded: the bound
    over the eigenvalue, and the symmetric Gershgorin bound's."""
    case = mesh["case"]
    aggregate_dict(case, smoothing="chebyshev", outputs=["alpha"], **mesh["entries"])
    summary = diffagg.run_aggregate(case)
    bw = summary["bandwidth"]
    assert not bw["perCell"], "a uniform diffusivity is assumed here"
    bound = 2 * summary["smoothingChoice"]["tauLambdaMaxHalf"] / bw["tau"]
    ref = spectral_radius(case, bw["D"])
    over, gershgorin = (
        bound / ref["lambdaMax"],
        min(ref["rows"], ref["symmetric"]) / ref["lambdaMax"],
    )
    record(f"{mesh['name']}, chebyshev's lambdaMax {over:.6g} x the largest eigenvalue "
           f"(Gershgorin's {gershgorin:.4g} x)", boundOverLambdaMax=over,
           gershgorinOverLambdaMax=gershgorin)  # fmt: skip
    assert ref["lambdaMax"] <= bound * (1 + 1e-9), (bound, ref)
    assert bound <= min(ref["rows"], ref["symmetric"]) * (1 + 1e-9), (bound, ref)
