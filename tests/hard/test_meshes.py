"""Items 3 and 4: non-orthogonal meshes and stretched cells.

Non-orthogonal meshes (raw gmsh tets ~88 deg, sheared polyhedra ~73 deg, skewed hexes ~78 deg,
and the orthogonal hex box as the control): with the default Laplacian every field is
conservative to 1e-12 and eps_s >= 0. Each of the uncorrected / corrected / limited 0.5
schemes is then measured for positivity (implicitEuler with 1 and 8 steps) and accuracy (L2
error against the exact Gaussian of the PCM deposit -- the deposit placed at its host-cell
centroid, so that only the diffusion operator is measured -- and against the exact Gaussian of
the true particle positions). docs/robustness.md states what the evidence favours.

Stretched cells: a rod whose cells have aspect ratio 100 and 1000, and a 10x jump in cell
size between neighbouring cells. The cross-section average of the 3D field obeys exactly the
1D finite-volume scheme along the rod (the transverse Laplacian averages to zero between
walls), which is re-implemented here as the independent reference.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import diffagg
from diffagg import _awkward_meshes as _meshes
from diffagg.reference.box import fv_1d, gaussian_at

from ._hard import (
    ALPHA,
    aggregate_dict,
    alpha_summary,
    conservation,
    random_particles,
    tight_solver,
)

B_ABS = 0.004  # absolute bandwidth (m): sigma = b / sqrt(2) = 2.8 cells of 1 mm
SCHEMES = ["uncorrected", "corrected", "limited 0.5"]
MESHES = {
    "orthogonal hex (control)": _meshes.hex_box,
    "raw tets": _meshes.raw_tets,
    "sheared polyhedra": _meshes.sheared_polyhedra,
    "skewed hex": _meshes.skewed_hex,
}


@pytest.fixture(scope="module", params=list(MESHES))
def mesh(request, tmp_path_factory) -> dict:
    name = request.param
    case, domain = MESHES[name](tmp_path_factory.mktemp("mesh") / "case")
    quality = _meshes.check(case)
    rng = np.random.default_rng(5)
    # four particles near the centre, far (> 3.5 sigma) from every wall
    p = random_particles(4, -0.0015, 0.0015, 1e-3, seed=5)
    p["positions"] = np.asarray(domain.centre) + rng.uniform(-0.0015, 0.0015, (4, 3))
    diffagg.write_cloud(case, **p)
    aggregate_dict(case, absolute=B_ABS, smoothing="none",
                   outputs=["alpha"])  # fmt: skip
    diffagg.run_aggregate(case)
    pcm = diffagg.read_field(case, "0", ALPHA)
    C, V = diffagg.cell_centres(case), diffagg.cell_volumes(case)
    host = np.flatnonzero(pcm)
    sigma = B_ABS / np.sqrt(2)
    vp = np.pi / 6 * p["diameters"] ** 3
    return {
        "name": name,
        "case": case,
        "p": p,
        "V": V,
        "quality": quality,
        "ref_operator": gaussian_at(C, C[host], pcm[host] * V[host], sigma, domain),
        "ref_true": gaussian_at(C, p["positions"], vp, sigma, domain),
    }


def _l2(a: np.ndarray, ref: np.ndarray, V: np.ndarray) -> float:
    return float(np.sqrt((V * (a - ref) ** 2).sum() / (V * ref**2).sum()))


def test_mesh_is_as_awkward_as_claimed(mesh) -> None:
    """The non-orthogonal meshes really reach 70 degrees or more and pass checkMesh."""
    q = mesh["quality"]
    if mesh["name"].startswith("orthogonal"):
        assert q["maxNonOrtho"] < 1e-6
    else:
        assert q["maxNonOrtho"] >= 70, q


@pytest.mark.parametrize("n_steps", [None, 1])
def test_default_laplacian_conservative_and_positive(mesh, record, n_steps) -> None:
    """Default Laplacian (Gauss linear uncorrected), default 8 or 1 implicit step: alpha,
    momentum and force conservative to 1e-12 from both sides, eps_s >= 0, nothing clipped
    beyond round-off."""
    case, p = mesh["case"], mesh["p"]
    entries = {"absolute": B_ABS, "implicitEulerCoeffs": None}
    if n_steps is not None:
        entries["implicitEulerCoeffs"] = {"nSteps": n_steps}
    aggregate_dict(case, **entries)
    summary = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    errs = conservation(case, p)
    err = max(errs.values())
    q = mesh["quality"]
    record(f"{mesh['name']} ({q['cells']} cells, max non-ortho {q['maxNonOrtho']:.0f} deg), "
           f"default scheme, {n_steps or 8} step(s)", conservation=err,
           alpha_min=a.min(), alpha_max=a.max())  # fmt: skip
    vp = (np.pi / 6 * p["diameters"] ** 3).sum()
    assert set(errs) == {"alpha", "momentum", "force"}
    assert err <= 1e-12, errs
    assert a.min() >= 0
    assert alpha_summary(summary)["negative"]["cells"] == 0
    assert alpha_summary(summary).get("solverNegativesRemoved", 0) <= 1e-12 * vp


@pytest.mark.parametrize("scheme", SCHEMES)
def test_laplacian_scheme_positivity_and_accuracy(mesh, record, scheme) -> None:
    """Every Laplacian scheme conserves to 1e-12; only uncorrected is required to stay
    >= 0 (an M-matrix); the L2 errors and the negatives are measured for the table."""
    case, V = mesh["case"], mesh["V"]
    out = {}
    for n_steps in (8, 1):
        aggregate_dict(case, absolute=B_ABS, outputs=["alpha"],
                       laplacian=f'"Gauss linear {scheme}"', solver=tight_solver(1e-13),
                       implicitEulerCoeffs={"nSteps": n_steps})  # fmt: skip
        summary = diffagg.run_aggregate(case)
        a = diffagg.read_field(case, "0", ALPHA)
        out[n_steps] = {
            "a": a,
            "err": conservation(case, mesh["p"])["alpha"],
            "negFraction": float((a < 0).mean()),
            "clipped": alpha_summary(summary).get("solverNegativesRemoved", 0),
        }
    a8, a1 = out[8]["a"], out[1]["a"]
    err_op = _l2(a8, mesh["ref_operator"], V)
    err_true = _l2(a8, mesh["ref_true"], V)
    err = max(out[8]["err"], out[1]["err"])
    record(f"{mesh['name']}, Gauss linear {scheme}", conservation=err,
           alpha_min=min(a8.min(), a1.min()), alpha_max=max(a8.max(), a1.max()),
           expectation="conservation <= 1e-12" + (", eps_s >= 0" if scheme == "uncorrected"
                                                  else "; positivity and accuracy measured"),
           mesh=mesh["name"], scheme=scheme, l2Operator=err_op, l2True=err_true,
           min8=a8.min(), min1=a1.min(), negFraction1=out[1]["negFraction"],
           negFraction8=out[8]["negFraction"],
           clipped=max(out[8]["clipped"], out[1]["clipped"]))  # fmt: skip
    assert err <= 1e-12
    if scheme == "uncorrected":
        assert min(a8.min(), a1.min()) >= 0
    assert err_op < 1.0  # a sanity bound: the field is a smoothed bump, not noise


# ---------------------------------------------------------------------------------- stretched
D_P, B_REL = 1e-3, 3.0
RODS = {
    "aspect ratio 100": ([(0.04, 40)], 3e-5),
    "aspect ratio 1000": ([(0.04, 40)], 3e-6),
    "10x cell-size jump": ([(0.02, 20), (0.02, 2)], 3e-3),
}


@pytest.mark.parametrize("name", list(RODS))
def test_stretched_cells_match_the_1d_scheme(tmp_path: Path, record, name: str) -> None:
    """Aspect ratio 100 / 1000 and a 10x jump in cell size: conservative to 1e-12, eps_s >= 0,
    uniform across a thin rod, the linear solves converge, and the cross-section average
    equals the independent 1D finite-volume scheme to 1e-8."""
    blocks, width = RODS[name]
    case = _meshes.rod(tmp_path / "rod", blocks, width)
    quality = _meshes.check(case, allow=("High aspect ratio",))
    length = sum(b[0] for b in blocks)
    p = random_particles(100, (0, 0, 0), (length, width, width), D_P, seed=8)
    diffagg.write_cloud(case, **p)
    aggregate_dict(
        case, bandwidth=B_REL, solver=tight_solver(1e-14, 1000), implicitEulerCoeffs={"nSteps": 8}
    )
    summary = diffagg.run_aggregate(case)
    a = diffagg.read_field(case, "0", ALPHA)
    C, V = diffagg.cell_centres(case), diffagg.cell_volumes(case)

    x_edges = np.concatenate(
        [[0.0]] + [np.linspace(sum(b[0] for b in blocks[:i]), sum(b[0] for b in blocks[: i + 1]),
                               cells + 1)[1:] for i, (_, cells) in enumerate(blocks)]
    )  # fmt: skip
    slab = np.searchsorted(x_edges, C[:, 0]) - 1
    n_slabs = len(x_edges) - 1
    mean = np.bincount(slab, V * a, n_slabs) / np.bincount(slab, V, n_slabs)
    spread = max(float(np.ptp(a[slab == s])) for s in range(n_slabs)) / a.max()
    vp = np.pi / 6 * p["diameters"] ** 3
    bins = np.searchsorted(x_edges, p["positions"][:, 0]) - 1
    pcm1d = np.bincount(bins, vp, n_slabs) / (np.diff(x_edges) * width**2)
    ref = fv_1d(x_edges, pcm1d, (B_REL * D_P) ** 2 / 4, 8)
    dev = float(np.abs(mean - ref).max() / ref.max())
    errs = conservation(case, p)
    it = alpha_summary(summary)["iterations"]
    dx = np.diff(x_edges)
    aspect = dx.max() / (width / 3)
    record(f"rod, {name} (dx/dy up to {aspect:.0f}; checkMesh {quality['maxAspect']:.0f})",
           conservation=max(errs.values()), alpha_min=a.min(), alpha_max=a.max(),
           deviation1d=dev, spread=spread, iterations=it)  # fmt: skip

    assert max(errs.values()) <= 1e-12, errs
    assert a.min() >= 0
    assert it < 1000 * 8  # alpha: 8 solves, none of them at maxIter
    if width / 3 <= dx.min() / 100:  # a thin rod: no transverse structure survives
        assert spread <= 1e-6
    assert dev <= 1e-8
