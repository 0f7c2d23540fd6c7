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

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::latticeStencil::latticeStencil
(
    const fvMesh& mesh,
    const fvScalarMatrix& M
)
:
    valid_(false),
    n_(1, 1, 1),
    c_(Zero)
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
    }
    forAll(l, facei)
    {
        const direction d = dir[facei];
        const label a = l[facei];
        const label ijk = (a/stride[d]) % n_[d];  // position along d
        if
        (
            u[facei] - a != stride[d]
         || ijk == n_[d] - 1
         || used[d][a]
         || mag(upper[facei] - c_[d]) > 1e-12*mag(c_[d])
        )
        {
            return;
        }
        used[d][a] = true;
        ++count[d];
    }
    valid_ = (count == expected);
}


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
                    const scalar flux = cx*(xj[c + 1] - xj[c]);
                    yj[c] += flux;
                    yj[c + 1] -= flux;
                }
                if (jj < ny - 1)
                {
                    for (label i = 0; i < nx; ++i)
                    {
                        const label c = row + i;
                        const scalar flux = cy*(xj[c + sy] - xj[c]);
                        yj[c] += flux;
                        yj[c + sy] -= flux;
                    }
                }
                if (k < nz - 1)
                {
                    for (label i = 0; i < nx; ++i)
                    {
                        const label c = row + i;
                        const scalar flux = cz*(xj[c + sz] - xj[c]);
                        yj[c] += flux;
                        yj[c + sz] -= flux;
                    }
                }
            }
        }
    }
}


// ************************************************************************* //
