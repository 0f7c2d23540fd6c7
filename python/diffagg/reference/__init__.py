"""Reference aggregation methods: exact answers, the rival methods and Python prototypes of the
C++ models, in numpy/scipy.

Everything here works on numpy arrays and needs no OpenFOAM run. Cartesian fields are arrays of
shape ``(nx, ny, nz)`` on a grid given by its cell edges per axis; :func:`to_cells` ravels them in
the order ``blockMesh`` numbers the cells of one block (x fastest).

Conventions (as the C++ utility): bandwidth ``b``, Gaussian variance ``b**2 / 2`` per direction
(``sigma = b / sqrt(2)``, ``D * tau = b**2 / 4``); densities are amounts per unit volume.

Contents (each name is importable from ``diffagg.reference``)
--------------------------------------------------------------
``exact``: exact references
    :func:`gaussian_cell_average` (cell averages on Cartesian grids: erf differences per axis,
    mirror images at walls -- the exact zero-flux solution, corners included -- and periodic
    images on cyclic axes); :func:`gaussian_density` (point values, same images);
    :func:`cell_average` (cell averages on any mesh by tetrahedral quadrature, see
    :func:`diffagg._foamio.read_poly_mesh` and :func:`cell_tets`); for scenes of 10^5-10^6
    particles the same sums with the particles' offsets inside their cells
    Chebyshev-interpolated (:func:`separable_gaussian`, :func:`exact_box_reference`; on tets
    :func:`exact_tet_reference`), exact to ~1e-6 relative.
``rivals``: competing methods
    :func:`pcm` / :func:`pcm_cartesian` (particle centroid method), :func:`kernel_method`
    (Xiao & Sun 2011: Gaussian cut at 3 sigma, normalised per particle), :func:`analytical_method`
    (exact sphere--cell overlap volumes, :func:`sphere_box_overlap`), :func:`two_grid_method`
    (Deb & Tafti 2013).
``prototypes``: diffusion prototypes
    :func:`first_moment_seed` (host + face neighbours, first moment exact, non-negative) and
    :func:`fv_diffusion` (the finite-volume scheme of the utility, implicit Euler / Richardson,
    on Cartesian grids with a sparse direct solver), used to design the C++ models.
``spectrum``: the smoothing operator's spectrum on an OpenFOAM mesh
    :func:`spectral_radius` (the largest eigenvalue of V^-1 L by Lanczos, with its Gershgorin
    bounds; the matrix assembled from ``constant/polyMesh``, cyclic patches included), the
    reference of chebyshev's bound.
``_grid``: grids and the error measure
    :func:`uniform_edges`, :func:`box_edges`, :func:`to_cells`; :func:`l2_error` (relative,
    volume weighted).
"""

from .._foamio import read_poly_mesh
from ._grid import box_edges, l2_error, to_cells, uniform_edges
from .exact import (
    cell_average,
    cell_tets,
    exact_box_reference,
    exact_tet_reference,
    gaussian_cell_average,
    gaussian_density,
    interpolation_order,
    separable_gaussian,
)
from .prototypes import first_moment_seed, fv_diffusion
from .rivals import (
    analytical_method,
    host_cells,
    kernel_method,
    pcm,
    pcm_cartesian,
    sphere_box_overlap,
    two_grid_method,
)
from .spectrum import spectral_radius

__all__ = [
    "analytical_method",
    "box_edges",
    "cell_average",
    "cell_tets",
    "exact_box_reference",
    "exact_tet_reference",
    "first_moment_seed",
    "fv_diffusion",
    "gaussian_cell_average",
    "gaussian_density",
    "host_cells",
    "interpolation_order",
    "kernel_method",
    "l2_error",
    "pcm",
    "pcm_cartesian",
    "read_poly_mesh",
    "separable_gaussian",
    "spectral_radius",
    "sphere_box_overlap",
    "to_cells",
    "two_grid_method",
    "uniform_edges",
]
