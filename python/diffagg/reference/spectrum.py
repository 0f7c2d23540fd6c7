"""The spectrum of the utility's smoothing operator on an OpenFOAM mesh.

The operator is A = V^-1 L, L the matrix of ``fvm::laplacian`` with ``uncorrected`` snGrad: each
internal or cyclic face couples its two cells with ``|S_f| / max(n.d, 0.05 |d|)`` per unit
diffusivity (d the vector between the cell centres, across a cyclic the two halves' sum), walls
add nothing. It is assembled here from ``constant/polyMesh`` and OpenFOAM's cell centres and
volumes, independently of the C++ code, to check its bound of the spectral radius
(``smoothingChoice.tauLambdaMaxHalf``) against the largest eigenvalue (Lanczos, scipy).
"""

from __future__ import annotations

import os
from typing import Union

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
import scipy.sparse.linalg as sla

PathLike = Union[str, "os.PathLike[str]"]
Array = npt.NDArray[np.float64]


def face_geometry(points: Array, faces: list[npt.NDArray[np.int64]]) -> tuple[Array, Array]:
    """Area vectors and centres of ``faces``, as OpenFOAM computes them (triangles about the
    vertex mean; the centre the triangles' area-weighted centroid)."""
    areas = np.zeros((len(faces), 3))
    centres = np.zeros((len(faces), 3))
    for i, f in enumerate(faces):
        p = points[f]
        mid = p.mean(axis=0)
        q = np.roll(p, -1, axis=0)
        n = np.cross(q - p, mid - p)
        a = np.linalg.norm(n, axis=1)
        areas[i] = 0.5 * n.sum(axis=0)
        centres[i] = (a[:, None] * (p + q + mid)).sum(axis=0) / (3 * max(a.sum(), 1e-300))
    return areas, centres


def laplacian(case: PathLike) -> tuple[sp.csr_matrix, Array]:
    """The face coefficients of L per unit diffusivity as a symmetric matrix W (the couplings;
    L = W - diag(W 1)) and the cell volumes V."""
    from .._foamio import read_boundary, read_poly_mesh
    from .._runner import cell_centres, cell_volumes

    points, faces, owner, neighbour = read_poly_mesh(case)
    volumes, centres = cell_volumes(case), cell_centres(case)
    areas, fcentres = face_geometry(points, faces)
    ni = len(neighbour)
    own, nei = owner[:ni], neighbour
    d = centres[nei] - centres[own]
    sf = areas[:ni]
    patches = read_boundary(case)
    for patch in patches.values():
        if patch["type"] != "cyclic":
            continue
        start, n = int(patch["startFace"]), int(patch["nFaces"])
        partner = patches[patch["neighbourPatch"]]
        pstart = int(partner["startFace"])
        this, other = np.arange(start, start + n), np.arange(pstart, pstart + n)
        half = (fcentres[this] - centres[owner[this]]) - (fcentres[other] - centres[owner[other]])
        if start < pstart:  # each pair once
            own = np.r_[own, owner[this]]
            nei = np.r_[nei, owner[other]]
            d = np.r_[d, half]
            sf = np.r_[sf, areas[this]]
    mag_sf = np.linalg.norm(sf, axis=1)
    nd = np.einsum("ij,ij->i", sf / mag_sf[:, None], d)
    w = mag_sf / np.maximum(nd, 0.05 * np.linalg.norm(d, axis=1))
    n_cells = volumes.size
    rows, cols = np.r_[own, nei], np.r_[nei, own]
    return sp.csr_matrix((np.r_[w, w], (rows, cols)), shape=(n_cells, n_cells)), volumes


def spectral_radius(case: PathLike, diffusivity: float = 1.0) -> dict[str, float]:
    """The largest eigenvalue of -V^-1 L (``lambdaMax``, Lanczos on its symmetric form
    V^-1/2 L V^-1/2) and its Gershgorin bounds (``rows``: 2 max s_i/V_i; ``symmetric``: the
    symmetric form's), s_i the cell's coefficient sum, for a uniform ``diffusivity``."""
    w, volumes = laplacian(case)
    w = diffusivity * w
    s = np.asarray(w.sum(axis=1)).ravel()
    root = np.sqrt(volumes)
    couple = sp.diags(1 / root) @ w @ sp.diags(1 / root)
    sym = sp.diags(s / volumes) - couple
    if volumes.size < 200:
        lam = float(np.linalg.eigvalsh(sym.toarray())[-1])
    else:
        lam = float(sla.eigsh(sym, k=1, which="LA", return_eigenvectors=False, tol=1e-10)[0])
    return {
        "lambdaMax": lam,
        "rows": float(2 * np.max(s / volumes)),
        "symmetric": float(np.max(s / volumes + np.asarray(couple.sum(axis=1)).ravel())),
    }
