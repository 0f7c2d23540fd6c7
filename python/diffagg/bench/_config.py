"""Constants of the benchmark scenes and rows, and small helpers shared by its modules."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..reference import l2_error

Array = npt.NDArray[np.float64]


#: particle diameter (m); the box cells are d_p wide
D_P = 1e-3


#: mean solid volume fraction of every scene
ALPHA_MEAN = 0.30


#: random seed of the clouds
SEED = 1


#: runs of the default on the big scene, 1 and 2 ranks (the fastest kept): the 2-rank seeding
#: target is a ratio of two single runs, whose seeding varies by ~20 % on a shared machine
BIG_DEFAULT_REPEAT = 3


#: mean particle velocity (m/s) and force (N) of the clouds, plus N(0, 1) x the scales below
U_MEAN, U_SCALE = np.array([0.1, 0.0, -0.05]), 0.05


F_MEAN, F_SCALE = np.array([0.0, 0.0, 2e-6]), 1e-6


_SQRT2 = math.sqrt(2.0)


#: internal faces per cell of a PCG/DIC byte model on a hex box
HEX_FACES_PER_CELL = 3.0


ALPHA, MOMENTUM, FORCE = "alpha.particles", "U.particles", "F.particles"


#: "equal error": within this relative margin of the baseline's error (three digits)
EQUAL_ERROR = 1e-3


#: loosest solver tolerance a route may have to be chosen as the fastest: looser solves are
#: measured and shown, but their answer depends on how far the solver got (IE N = 1 at 1e-2
#: is tens of per cent off), so they are not a setting to recommend
LOOSEST_TOLERANCE = 1e-3


def relative_l2(field: npt.ArrayLike, reference: npt.ArrayLike, volumes: npt.ArrayLike) -> float:
    """:func:`diffagg.reference.l2_error` with the volumes broadcast over a vector field's
    components (``sqrt(sum V |f - r|^2 / sum V |r|^2)``)."""
    f = np.asarray(field, dtype=np.float64)
    v = np.asarray(volumes, dtype=np.float64)
    return l2_error(f, reference, np.broadcast_to(v[:, None], f.shape) if f.ndim == 2 else v)


def _fmt(v: float, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}"


def _pct(v: float) -> str:
    if math.isnan(v):
        return "–"
    return f"{100 * v:.3g}"
