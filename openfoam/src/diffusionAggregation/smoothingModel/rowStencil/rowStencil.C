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
#include "latticeStencil.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::rowStencil::rowStencil
(
    const fvMesh& mesh,
    const fvScalarMatrix& M
)
:
    closed_(boundaryAddsNothing(mesh, M))
{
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


// ************************************************************************* //
