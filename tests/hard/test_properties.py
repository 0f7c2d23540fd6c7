"""Item 12: a property-based test over random small box meshes (wall or cyclic per axis,
anisotropic cells), random clouds (0 to 40 particles, diameters up to 1.5 cells, or a lattice
with one particle per cell), bandwidths, step counts and 2-rank decompositions.

Properties, each against a reference computed here: conservation from both sides (1e-12);
positivity and the discrete maximum principle (min PCM <= eps_s <= max PCM); a lattice stays
exactly uniform (1e-12); serial = parallel (1e-10); and serial = the independent numpy
finite-volume scheme (1e-9).
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import diffagg

from ._hard import ALPHA, Box, F, U, aggregate_dict, conservation, rel_diff, tight_solver


@dataclass
class Scene:
    n: tuple[int, int, int]
    lengths: tuple[float, float, float]
    cyclic: tuple[bool, bool, bool]
    lattice: bool
    n_particles: int
    d_cells: float  # diameter / smallest cell size
    bandwidth: float
    n_steps: int
    split_axis: int  # simple decomposition along this axis; -1: manual random
    seed: int


@st.composite
def scenes(draw) -> Scene:
    n = tuple(draw(st.integers(2, 6)) for _ in range(3))
    lengths = tuple(draw(st.sampled_from([0.5e-3, 1e-3, 2e-3])) * k for k in n)
    return Scene(
        n=n,
        lengths=lengths,
        cyclic=tuple(draw(st.booleans()) for _ in range(3)),
        lattice=draw(st.booleans()),
        n_particles=draw(st.sampled_from([0, 1, 7, 40])),
        d_cells=draw(st.floats(0.2, 1.5)),
        bandwidth=draw(st.floats(0.5, 6.0)),
        n_steps=draw(st.integers(1, 8)),
        split_axis=draw(st.sampled_from([-1, 0, 1, 2])),
        seed=draw(st.integers(0, 2**16)),
    )


def _cloud(box: Box, scene: Scene) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(scene.seed)
    d = scene.d_cells * float(box.dx.min())
    if scene.lattice:
        x, _ = diffagg.lattice_cloud(tuple(int(v) for v in box.n), d,
                                     lengths=tuple(float(v) for v in box.lengths))  # fmt: skip
    else:
        x = rng.uniform(0.01, 0.99, (scene.n_particles, 3)) * box.lengths
    return {
        "positions": x,
        "diameters": np.full(len(x), d),
        "velocities": rng.normal(size=(len(x), 3)),
        "forces": rng.normal(size=(len(x), 3)),
    }


def _fields(case: Path) -> dict[str, np.ndarray]:
    a = diffagg.read_field(case, "0", ALPHA)
    return {
        ALPHA: a,
        U: a[:, None] * diffagg.read_field(case, "0", U),
        F: diffagg.read_field(case, "0", F),
    }


@settings(
    max_examples=6,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(scene=scenes())
def test_random_scenes_conserve_stay_bounded_and_ignore_the_decomposition(scene: Scene) -> None:
    """Random boxes, clouds, bandwidths, steps, 2-rank decompositions: conservative to 1e-12,
    min PCM <= eps_s <= max PCM, a lattice exactly uniform, serial = parallel to 1e-10,
    serial = the independent FV scheme to 1e-9."""
    box = Box(scene.n, scene.lengths, cyclic=scene.cyclic)
    tmp = Path(tempfile.mkdtemp(prefix="diffagg-property-"))
    try:
        case = box.mesh(tmp / "serial")
        p = _cloud(box, scene)
        diffagg.write_cloud(case, **p)
        aggregate_dict(case, bandwidth=scene.bandwidth, solver=tight_solver(),
                       implicitEulerCoeffs={"nSteps": scene.n_steps})  # fmt: skip
        diffagg.run_aggregate(case)
        serial = _fields(case)
        a = serial[ALPHA]
        vp = np.pi / 6 * p["diameters"] ** 3
        pcm = box.pcm(p["positions"], vp) if len(vp) else np.zeros(box.n_cells)

        if len(vp):
            errs = conservation(case, p)
            assert max(errs.values()) <= 1e-12, errs
            D = (scene.bandwidth * p["diameters"].mean()) ** 2 / 4
            ref = box.smooth(pcm, D, "implicitEuler", scene.n_steps)
            assert rel_diff(a, ref) <= 1e-9
        assert pcm.min() * (1 - 1e-12) <= a.min() and a.max() <= pcm.max() * (1 + 1e-12)
        assert a.min() >= 0
        if scene.lattice:
            assert np.abs(a / pcm.mean() - 1).max() <= 1e-12

        par = tmp / "parallel"
        shutil.copytree(case / "constant", par / "constant")
        shutil.copytree(case / "system", par / "system")
        diffagg.write_cloud(par, **p)
        if scene.split_axis < 0:
            owner = np.random.default_rng(scene.seed).integers(0, 2, box.n_cells)
            owner[:2] = (0, 1)  # both ranks get cells
            diffagg.write_decompose_par_dict(par, 2, "manual", cell_decomposition=owner)
        else:
            div = [1, 1, 1]
            div[scene.split_axis] = 2
            diffagg.write_decompose_par_dict(par, 2, "simple", divisions=div)
        s = diffagg.run_aggregate(par, nprocs=2)
        assert s["particles"]["located"] == len(vp)
        for name, values in _fields(par).items():
            scale = max(float(np.abs(serial[name]).max()), 1e-300)
            assert float(np.abs(values - serial[name]).max()) <= 1e-10 * scale, name
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
