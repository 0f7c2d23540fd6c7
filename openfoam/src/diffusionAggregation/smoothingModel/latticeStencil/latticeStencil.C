/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

\*---------------------------------------------------------------------------*/

#include "latticeStencil.H"

// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

bool Foam::boundaryAddsNothing(const fvMesh& mesh, const fvScalarMatrix& M)
{
    forAll(mesh.boundary(), patchi)
    {
        const scalarField& ic = M.internalCoeffs()[patchi];
        const scalarField& bc = M.boundaryCoeffs()[patchi];
        if
        (
            mesh.boundary()[patchi].coupled()
         || (ic.size() && max(mag(ic)) != 0)
         || (bc.size() && max(mag(bc)) != 0)
        )
        {
            return false;
        }
    }
    return true;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::latticeStencil::latticeStencil
(
    const fvMesh& mesh,
    const fvScalarMatrix& M
)
:
    valid_(false),
    n_(1, 1, 1),
    c_(Zero),
    uniform_(true),
    closed_(false)
{
    const label nCells = mesh.nCells();
    const labelUList& l = M.lduAddr().lowerAddr();
    const labelUList& u = M.lduAddr().upperAddr();
    const scalarField& upper = M.upper();
    const vectorField& Sf = mesh.Sf().primitiveField();
    const vectorField& C = mesh.C().primitiveField();
    if (!nCells || l.empty())
    {
        return;
    }

    // Direction of every internal face (axis aligned), and the cell
    // spacing per direction
    labelList dir(l.size());
    vector spacing(Zero);
    FixedList<bool, 3> seen(false);
    forAll(l, facei)
    {
        const vector& s = Sf[facei];
        const direction d =
            mag(s.x()) >= mag(s.y())
          ? (mag(s.x()) >= mag(s.z()) ? 0 : 2)
          : (mag(s.y()) >= mag(s.z()) ? 1 : 2);
        if (mag(s) - mag(s[d]) > 1e-9*mag(s))
        {
            return;
        }
        dir[facei] = d;
        if (!seen[d])
        {
            seen[d] = true;
            spacing[d] = mag(C[u[facei]][d] - C[l[facei]][d]);
            c_[d] = upper[facei];
        }
    }

    // Cells per direction from the centres' extent
    const boundBox bb(C, false);
    for (direction d = 0; d < vector::nComponents; ++d)
    {
        if (seen[d])
        {
            n_[d] = label(std::round(bb.span()[d]/spacing[d])) + 1;
        }
    }
    if (label(n_.x())*n_.y()*n_.z() != nCells)
    {
        return;
    }

    const labelVector stride(1, n_.x(), n_.x()*n_.y());
    const labelVector expected
    (
        (n_.x() - 1)*n_.y()*n_.z(),
        n_.x()*(n_.y() - 1)*n_.z(),
        n_.x()*n_.y()*(n_.z() - 1)
    );
    labelVector count(Zero);
    List<boolList> used(3);
    for (direction d = 0; d < vector::nComponents; ++d)
    {
        used[d].setSize(nCells, false);
        faceCoeffs_[d].setSize(nCells, Zero);
    }
    forAll(l, facei)
    {
        const direction d = dir[facei];
        const label a = l[facei];
        const label ijk = (a/stride[d]) % n_[d];  // position along d
        if (u[facei] - a != stride[d] || ijk == n_[d] - 1 || used[d][a])
        {
            faceCoeffs_ = scalarField();
            return;
        }
        used[d][a] = true;
        ++count[d];
        faceCoeffs_[d][a] = upper[facei];
        uniform_ =
            uniform_ && mag(upper[facei] - c_[d]) <= 1e-12*mag(c_[d]);
    }
    valid_ = (count == expected);
    if (!valid_ || uniform_)
    {
        faceCoeffs_ = scalarField();
    }

    closed_ = boundaryAddsNothing(mesh, M);
}


namespace Foam
{

// One stretch [i0, i1) of a row of fusedStage's cells: the neighbours below
// (k - 1), south (j - 1), west (i - 1), east (i + 1), north (j + 1) and
// above (k + 1) present or not for the whole stretch; the faces in
// addFlux's order (below, south, west, east, north, above)
//
// U: one coefficient per direction (cx, cy, cz); else each face's from
// fx, fy, fz (the face between a and a + stride at a)
template<bool U, bool B, bool S, bool W, bool E, bool N, bool T>
static inline void fusedCells
(
    const label i0,
    const label i1,
    const label sy,
    const label sz,
    const scalar cx,
    const scalar cy,
    const scalar cz,
    const scalar* __restrict__ fx,
    const scalar* __restrict__ fy,
    const scalar* __restrict__ fz,
    const scalar* __restrict__ x,
    scalar* __restrict__ p,
    scalar* __restrict__ y,
    const scalar* __restrict__ r,
    const scalar c,
    const scalar d,
    const scalar w
)
{
    for (label a = i0; a < i1; ++a)
    {
        const scalar xa = x[a];
        scalar l = 0;
        if (B) l -= (U ? cz : fz[a - sz])*(xa - x[a - sz]);
        if (S) l -= (U ? cy : fy[a - sy])*(xa - x[a - sy]);
        if (W) l -= (U ? cx : fx[a - 1])*(xa - x[a - 1]);
        if (E) l += (U ? cx : fx[a])*(x[a + 1] - xa);
        if (N) l += (U ? cy : fy[a])*(x[a + sy] - xa);
        if (T) l += (U ? cz : fz[a])*(x[a + sz] - xa);
        const scalar next = c*(xa + r[a]*l) - d*p[a];
        p[a] = next;
        y[a] += w*next;
    }
}


// One row of cells (first cell row, nx cells)
template<bool U, bool B, bool S, bool N, bool T>
static inline void fusedRow
(
    const label row,
    const label nx,
    const label sy,
    const label sz,
    const scalar cx,
    const scalar cy,
    const scalar cz,
    const scalar* __restrict__ fx,
    const scalar* __restrict__ fy,
    const scalar* __restrict__ fz,
    const scalar* __restrict__ x,
    scalar* __restrict__ p,
    scalar* __restrict__ y,
    const scalar* __restrict__ r,
    const scalar c,
    const scalar d,
    const scalar w
)
{
    #define fusedCellsCall(w0, e0, i0, i1)                                  \
        fusedCells<U, B, S, w0, e0, N, T>                                     \
        (i0, i1, sy, sz, cx, cy, cz, fx, fy, fz, x, p, y, r, c, d, w)
    if (nx == 1)
    {
        fusedCellsCall(false, false, row, row + 1);
        return;
    }
    fusedCellsCall(false, true, row, row + 1);
    fusedCellsCall(true, true, row + 1, row + nx - 1);
    fusedCellsCall(true, false, row + nx - 1, row + nx);
    #undef fusedCellsCall
}


// fusedStage's loop over the rows of cells
template<bool U>
static void fusedRows
(
    const labelVector& n,
    const vector& cs,
    const scalar* fx,
    const scalar* fy,
    const scalar* fz,
    const scalar* x,
    scalar* p,
    scalar* y,
    const scalar* r,
    const scalar c,
    const scalar d,
    const scalar w
)
{
    const label nx = n.x();
    const label ny = n.y();
    const label nz = n.z();
    const label sy = nx;
    const label sz = nx*ny;
    const scalar cx = cs.x();
    const scalar cy = cs.y();
    const scalar cz = cs.z();

    for (label k = 0; k < nz; ++k)
    {
        const bool B = k > 0;
        const bool T = k < nz - 1;
        for (label j = 0; j < ny; ++j)
        {
            const bool S = j > 0;
            const bool N = j < ny - 1;
            const label row = sy*j + sz*k;
            #define fusedRowCall(b, s, n, t)                                  \
                fusedRow<U, b, s, n, t>                                       \
                (row, nx, sy, sz, cx, cy, cz, fx, fy, fz, x, p, y, r, c, d, w)
            const int which = (B << 3) | (S << 2) | (N << 1) | T;
            switch (which)
            {
                case 0: fusedRowCall(false, false, false, false); break;
                case 1: fusedRowCall(false, false, false, true); break;
                case 2: fusedRowCall(false, false, true, false); break;
                case 3: fusedRowCall(false, false, true, true); break;
                case 4: fusedRowCall(false, true, false, false); break;
                case 5: fusedRowCall(false, true, false, true); break;
                case 6: fusedRowCall(false, true, true, false); break;
                case 7: fusedRowCall(false, true, true, true); break;
                case 8: fusedRowCall(true, false, false, false); break;
                case 9: fusedRowCall(true, false, false, true); break;
                case 10: fusedRowCall(true, false, true, false); break;
                case 11: fusedRowCall(true, false, true, true); break;
                case 12: fusedRowCall(true, true, false, false); break;
                case 13: fusedRowCall(true, true, false, true); break;
                case 14: fusedRowCall(true, true, true, false); break;
                default: fusedRowCall(true, true, true, true); break;
            }
            #undef fusedRowCall
        }
    }
}

} // End namespace Foam


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::latticeStencil::addFlux
(
    const List<const scalar*>& x,
    const List<scalar*>& y,
    const scalar scale
) const
{
    const label nf = x.size();
    const label nx = n_.x();
    const label ny = n_.y();
    const label nz = n_.z();
    const label sy = nx;
    const label sz = nx*ny;
    const scalar cx = scale*c_.x();
    const scalar cy = scale*c_.y();
    const scalar cz = scale*c_.z();
    const scalar* fx = uniform_ ? nullptr : faceCoeffs_[0].cdata();
    const scalar* fy = uniform_ ? nullptr : faceCoeffs_[1].cdata();
    const scalar* fz = uniform_ ? nullptr : faceCoeffs_[2].cdata();

    for (label j = 0; j < nf; ++j)
    {
        const scalar* xj = x[j];
        scalar* yj = y[j];
        for (label k = 0; k < nz; ++k)
        {
            for (label jj = 0; jj < ny; ++jj)
            {
                const label row = sy*jj + sz*k;
                for (label i = 0; i < nx - 1; ++i)
                {
                    const label c = row + i;
                    const scalar flux =
                        (uniform_ ? cx : scale*fx[c])*(xj[c + 1] - xj[c]);
                    yj[c] += flux;
                    yj[c + 1] -= flux;
                }
                if (jj < ny - 1)
                {
                    for (label i = 0; i < nx; ++i)
                    {
                        const label c = row + i;
                        const scalar flux =
                            (uniform_ ? cy : scale*fy[c])*(xj[c + sy] - xj[c]);
                        yj[c] += flux;
                        yj[c + sy] -= flux;
                    }
                }
                if (k < nz - 1)
                {
                    for (label i = 0; i < nx; ++i)
                    {
                        const label c = row + i;
                        const scalar flux =
                            (uniform_ ? cz : scale*fz[c])*(xj[c + sz] - xj[c]);
                        yj[c] += flux;
                        yj[c + sz] -= flux;
                    }
                }
            }
        }
    }
}


void Foam::latticeStencil::fusedStage
(
    const scalar* x,
    scalar* p,
    scalar* y,
    const scalar* r,
    const scalar c,
    const scalar d,
    const scalar w
) const
{
    if (uniform_)
    {
        fusedRows<true>
        (
            n_, c_, nullptr, nullptr, nullptr, x, p, y, r, c, d, w
        );
    }
    else
    {
        fusedRows<false>
        (
            n_, c_,
            faceCoeffs_[0].cdata(), faceCoeffs_[1].cdata(),
            faceCoeffs_[2].cdata(),
            x, p, y, r, c, d, w
        );
    }
}


// ************************************************************************* //
