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

#include "rowStencil.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::rowStencil::rowStencil
(
    const fvMesh& mesh,
    const fvScalarMatrix& M
)
:
    closed_(true)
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
            closed_ = false;
        }
    }
    if (!closed_)
    {
        return;
    }

    const label nCells = mesh.nCells();
    const labelUList& l = M.lduAddr().lowerAddr();
    const labelUList& u = M.lduAddr().upperAddr();
    const scalarField& upper = M.upper();

    start_.setSize(nCells + 1, Zero);
    forAll(l, facei)
    {
        ++start_[l[facei] + 1];
        ++start_[u[facei] + 1];
    }
    for (label i = 0; i < nCells; ++i)
    {
        start_[i + 1] += start_[i];
    }
    neighbour_.setSize(2*l.size());
    coeff_.setSize(2*l.size());
    labelList next(SubList<label>(start_, nCells));
    forAll(l, facei)
    {
        const label a = l[facei];
        const label b = u[facei];
        neighbour_[next[a]] = b;
        coeff_[next[a]++] = upper[facei];
        neighbour_[next[b]] = a;
        coeff_[next[b]++] = upper[facei];
    }
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

// The interleaved stage for NF fields known at compile time (nf runtime
// when NF is 0)
template<label NF>
static void interleavedStage
(
    const label nfRuntime,
    const label nCells,
    const label* __restrict__ start,
    const label* __restrict__ nbr,
    const scalar* __restrict__ coeff,
    const scalar* __restrict__ x,
    scalar* __restrict__ p,
    scalar* __restrict__ y,
    const scalar* __restrict__ r,
    const scalar c,
    const scalar d,
    const scalar w
)
{
    const label nf = NF ? NF : nfRuntime;
    scalar l[NF ? NF : 64];
    for (label i = 0; i < nCells; ++i)
    {
        const scalar* __restrict__ xi = x + i*nf;
        for (label j = 0; j < nf; ++j)
        {
            l[j] = 0;
        }
        for (label k = start[i]; k < start[i + 1]; ++k)
        {
            const scalar* __restrict__ xb = x + nbr[k]*nf;
            const scalar cf = coeff[k];
            for (label j = 0; j < nf; ++j)
            {
                l[j] += cf*(xb[j] - xi[j]);
            }
        }
        const scalar ri = r[i];
        scalar* __restrict__ pi = p + i*nf;
        scalar* __restrict__ yi = y + i*nf;
        for (label j = 0; j < nf; ++j)
        {
            const scalar next = c*(xi[j] + ri*l[j]) - d*pi[j];
            pi[j] = next;
            yi[j] += w*next;
        }
    }
}

} // End namespace Foam


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::rowStencil::fusedStageInterleaved
(
    const label nf,
    const scalar* x,
    scalar* p,
    scalar* y,
    const scalar* r,
    const scalar c,
    const scalar d,
    const scalar w
) const
{
    const label n = start_.size() - 1;
    const label* st = start_.cdata();
    const label* nb = neighbour_.cdata();
    const scalar* cf = coeff_.cdata();
    #define stageFor(NF)                                                      \
        interleavedStage<NF>(nf, n, st, nb, cf, x, p, y, r, c, d, w)
    switch (nf)
    {
        case 1: stageFor(1); break;
        case 3: stageFor(3); break;
        case 4: stageFor(4); break;
        case 7: stageFor(7); break;
        default:
            if (nf > 64)
            {
                FatalErrorInFunction
                    << nf << " fields: at most 64 at once" << exit(FatalError);
            }
            stageFor(0);
    }
    #undef stageFor
}


void Foam::rowStencil::fusedStage
(
    const List<const scalar*>& x,
    const List<scalar*>& p,
    const List<scalar*>& y,
    const scalar* r,
    const scalar c,
    const scalar d,
    const scalar w
) const
{
    // The fields in groups of up to 8, each row read once per group
    const label nf = x.size();
    const label nCells = start_.size() - 1;
    const label* __restrict__ start = start_.cdata();
    const label* __restrict__ nbr = neighbour_.cdata();
    const scalar* __restrict__ coeff = coeff_.cdata();
    for (label j0 = 0; j0 < nf; j0 += 8)
    {
        const label m = min(label(8), nf - j0);
        const scalar* xs[8];
        scalar* ps[8];
        scalar* ys[8];
        for (label j = 0; j < m; ++j)
        {
            xs[j] = x[j0 + j];
            ps[j] = p[j0 + j];
            ys[j] = y[j0 + j];
        }
        for (label i = 0; i < nCells; ++i)
        {
            scalar l[8];
            scalar xi[8];
            for (label j = 0; j < m; ++j)
            {
                l[j] = 0;
                xi[j] = xs[j][i];
            }
            for (label k = start[i]; k < start[i + 1]; ++k)
            {
                const label b = nbr[k];
                const scalar cf = coeff[k];
                for (label j = 0; j < m; ++j)
                {
                    l[j] += cf*(xs[j][b] - xi[j]);
                }
            }
            const scalar ri = r[i];
            for (label j = 0; j < m; ++j)
            {
                const scalar next = c*(xi[j] + ri*l[j]) - d*ps[j][i];
                ps[j][i] = next;
                ys[j][i] += w*next;
            }
        }
    }
}


// ************************************************************************* //
