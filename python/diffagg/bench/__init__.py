"""Speed against error: every aggregation method on one Pareto chart, and the speed targets.

Run ``python3 -m diffagg.bench [--quick]`` (or ``diffagg bench``). It builds a fixed set of
scenes, runs every method on them in one go, computes each result's L2 error against the exact
reference, prints a table and the speed targets (measured ratio, PASS/FAIL), and writes
``docs/benchmarks.md`` and ``docs/benchmarks-pareto.png``.

Scenes (all with walls on every side, particles of one diameter ``d_p``, random positions,
mean solid fraction 0.3):

* ``box32``, ``box64``, ``box128``: blockMesh cubes of 32^3, 64^3, 128^3 cells, ``dx = d_p``;
* ``tet``: a gmsh tetrahedral cube (about 10^6 cells in the full set) whose mean cell volume is
  ``d_p^3``.

Rows (``--quick`` runs a subset on ``box32``/``box64`` only):

* the utility with every seeding/smoothing model it has (as ``diffusionAggregate -listModels`` lists them),
  ``N`` from 1 to 64, and the solver routes (matrix reuse, tolerance, PCG/DIC or GAMG);
* the SediFoam-style peer baseline: implicit Euler, ``N = 6``, every component solved on its own,
  PCG/DIC at 1e-10, matrix re-assembled for every solve (``reuseMatrix false``);
* direct Gaussian kernel summation (the utility's ``gaussianKernel`` seeding, no smoothing);
* the hand-made pipeline: numpy PCM, ``write_vol_field``, ``laplacianFoam`` for ``N`` steps
  (one run per component), read back -- timed as whole processes;
* ``scipy.ndimage.gaussian_filter`` on the PCM field (context: Cartesian grids only, serial).

Definitions
-----------
Error
    Relative, volume-weighted L2 error ``||f - f_ref|| / ||f_ref||`` of the cell field against
    the exact cell average of the Gaussian kernel field (variance ``b^2/2`` per axis) of the
    true particle positions, with mirror images at the walls. ``eps`` is the solid fraction;
    ``max`` is the largest of the errors of ``eps``, ``eps u_s`` (the smoothed momentum, i.e.
    ``alpha * U``) and ``F`` when all three are computed.
Exact reference on boxes
    Separable: ``sum_p w_p f_x(x_p) f_y(y_p) f_z(z_p)`` with ``f`` the 1D cell fractions (erf
    differences, all images). The dependence of ``f`` on the particle's offset inside its cell
    is interpolated at ``M`` Chebyshev nodes (``M`` chosen so that the 1D interpolation error is
    below 1e-6 of the largest fraction), which turns the sum over particles into dense matrix
    products: exact to ~1e-6 relative, ~10^3 times below the errors measured.
Exact reference on the tet mesh
    The same separable sum for point values on a Cartesian grid of spacing ``d_p / 2``
    (cubic-spline interpolated, mirror symmetric at the walls), averaged over every tetrahedron
    with a 27-point degree-3 rule (``eps`` only).
Times
    ``wall`` is the wall time of the whole process (``mpirun`` included); ``read``, ``locate``,
    ``seed``, ``smooth``, ``write`` come from the utility's summary; ``aggregation`` is
    ``seed + smooth`` (kernel: its seeding; scipy: PCM + filter; pipeline: the laplacianFoam
    processes). Peak RSS is the largest resident set of the process tree (``wait4``).
Byte model of one PCG/DIC iteration on an LDU matrix
    Minimum traffic per cell, each array streamed once per loop, neighbour gathers hit in cache,
    no write-allocate, ``f`` = internal faces per cell (3 on a hex box, 2 on tets); per face
    ``upper`` (8 B) + ``lowerAddr`` + ``upperAddr`` (4 + 4 B). Amul: diag, x, y + f faces
    = 24 + 16 f. DIC: ``wA = rD rA`` (24) + forward and backward face sweeps (each 16 f + 24)
    = 72 + 32 f. PCG vector work: two dot products (32), ``pA = wA + beta pA`` (24),
    ``psi += alpha pA`` and ``rA -= alpha wA`` (48), residual norm (8) = 112.
    Total ``208 + 48 f`` bytes per cell per iteration (352 B on a hex box). Assembly, the
    initial residual and the conservation correction are not counted, so the bandwidth quoted
    is a lower bound of the traffic really moved.

    One explicit Euler step (the Laplacian in flux form from the matrix coefficients, then
    ``x += w lap``): the face loop (16 f, ``lap`` updated in cache) and the update reading
    ``lap``, ``w`` and ``x`` and writing ``x`` and ``lap = 0`` (40): ``40 + 16 f`` bytes per
    cell per step (88 B on a hex box).
"""

from __future__ import annotations

from ..reference import exact_box_reference, separable_gaussian
from ._config import D_P, relative_l2
from .cli import main
from .measure import Bench, explicit_step_bytes_per_cell, pcg_dic_bytes_per_cell, stream_triad
from .methods import BASELINE, Method, Row, pcg
from .report import figure, markdown_table, pareto_front
from .scenes import Scene, build_box, build_tet

__all__ = [
    "BASELINE",
    "D_P",
    "Bench",
    "Method",
    "Row",
    "Scene",
    "build_box",
    "build_tet",
    "exact_box_reference",
    "explicit_step_bytes_per_cell",
    "figure",
    "main",
    "markdown_table",
    "pareto_front",
    "pcg",
    "pcg_dic_bytes_per_cell",
    "relative_l2",
    "separable_gaussian",
    "stream_triad",
]
