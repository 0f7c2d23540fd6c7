/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Description
    coarseGraining: seeding the volume, the momentum and the force (one
    deposit per quantity, with the particles' weights computed once).

\*---------------------------------------------------------------------------*/

#include "coarseGraining.H"
#include "compensatedSum.H"

// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::coarseGraining::seedVolume
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const scalarField& nParticle
)
{
    clockTime clock;

    alphaPtr_.clear();
    UPtr_.clear();
    FPtr_.clear();
    momentumSeed_.clear();
    forceSeed_.clear();
    seededU_ = false;
    seededF_ = false;

    const particleAmount Vp(particleAmount::volume(d, nParticle));
    volumeSum_ = accurateSum(Vp);

    // The weights once, for the volume and every quantity seeded after it
    haveStencil_ = seeding_->makeStencil(cells, positions, stencil_);
    if (haveStencil_)
    {
        scalarField cell;
        scalarField face;
        seeding_->accumulators(cell, face);
        seeding_->deposit(stencil_, Vp, cell, face);
        alphaSeed_ = seeding_->density(cell, face);
    }
    else
    {
        alphaSeed_ = seeding_->seed(cells, positions, Vp);
    }

    seedTime_ = clock.elapsedTime();
}


void Foam::coarseGraining::seedComponents
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorChunks& source,
    const componentAmount& amount,
    const particleScale& size,
    vectorField& seeded,
    vector& total,
    scalar& scale
) const
{
    if (haveStencil_ && stencil_.size() != cells.size())
    {
        FatalErrorInFunction
            << "Seeding " << cells.size() << " particles, but seedVolume was"
            << " given " << stencil_.size() << ": call seedVolume first, with"
            << " the same particles" << exit(FatalError);
    }

    // One deposit per component, added to chunk by chunk; with a stencil
    // the three in one pass, into vector accumulators (split at the end)
    PtrList<scalarField> cell(vector::nComponents);
    PtrList<scalarField> face(vector::nComponents);
    List<runningSum> sums(vector::nComponents);
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        cell.set(c, new scalarField);
        face.set(c, new scalarField);
        if (!haveStencil_ || c == 0)
        {
            seeding_->accumulators(cell[c], face[c]);
        }
    }
    // With a stencil, the amounts gathered in its row order (24 B a
    // particle), then deposited row by row: the mesh walked in order
    vectorField qRows(haveStencil_ ? stencil_.size() : 0);
    const label* __restrict__ rowOf = stencil_.rows.cdata();
    scale = 0;

    source
    (
        [&](const UList<vector>& values, const label start)
        {
            const label m = values.size();
            const SubList<label> ci(cells, m, start);
            const SubList<point> xi(positions, m, start);
            const particleAmount qx(amount(values, start, 0));
            const particleAmount qy(amount(values, start, 1));
            const particleAmount qz(amount(values, start, 2));
            const particleAmount* q[] = {&qx, &qy, &qz};
            for (direction c = 0; c < vector::nComponents; ++c)
            {
                for (label i = 0; i < m; ++i)
                {
                    sums[c].add((*q[c])[i]);
                }
                if (!haveStencil_)
                {
                    seeding_->deposit(ci, xi, *q[c], cell[c], face[c]);
                }
            }
            if (haveStencil_)
            {
                for (label i = 0; i < m; ++i)
                {
                    if (i + 16 < m)
                    {
                        __builtin_prefetch(&qRows[rowOf[start + i + 16]], 1);
                    }
                    qRows[rowOf[start + i]] = vector(qx[i], qy[i], qz[i]);
                }
            }
            for (label i = 0; i < m; ++i)
            {
                scale += size(values, start, i);
            }
        }
    );

    vectorField cellV;
    vectorField faceV;
    if (haveStencil_)
    {
        cellV.setSize(cell[0].size(), Zero);
        faceV.setSize(face[0].size(), Zero);
        cell[0].clear();
        face[0].clear();
        seeding_->deposit(stencil_, qRows, cellV, faceV);
        qRows.clear();
    }

    seeded.setSize(mesh_.nCells());
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (haveStencil_)
        {
            // One component at a time: no more memory than three scalars
            cell[c] = cellV.component(c);
            face[c] = faceV.component(c);
        }
        total[c] = sums[c].total();
        seeded.replace(c, seeding_->density(cell[c], face[c]));
    }
    reduce(scale, sumOp<scalar>());
}


void Foam::coarseGraining::seedMomentum
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const scalarField& nParticle,
    const vectorChunks& U
)
{
    clockTime clock;

    // V_p u_p of the chunk's particles, and the scale of the momentum
    // error, sum(V_p |u_p|) (summed as gSum does)
    const bool weighted = nParticle.size();
    const auto volumes = [&](const label start, const label m)
    {
        return particleAmount::volume
        (
            SubList<scalar>(d, m, start),
            SubList<scalar>(nParticle, weighted ? m : 0, weighted ? start : 0)
        );
    };
    seedComponents
    (
        cells, positions, U,
        [&](const UList<vector>& Ui, const label start, const direction c)
        {
            const label m = Ui.size();
            return particleAmount::volumeTimes
            (
                SubList<scalar>(d, m, start),
                SubList<scalar>
                (
                    nParticle, weighted ? m : 0, weighted ? start : 0
                ),
                Ui,
                c
            );
        },
        [&](const UList<vector>& Ui, const label start, const label i)
        {
            return volumes(start + i, 1)[0]*mag(Ui[i]);
        },
        momentumSeed_, momentumSum_, momentumScale_
    );
    seededU_ = true;

    seedTime_ += clock.elapsedTime();
}


void Foam::coarseGraining::seedMomentum
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const vectorField& U,
    const scalarField& nParticle
)
{
    seedMomentum
    (
        cells, positions, d, nParticle,
        [&U](const vectorChunk& receive) { receive(U, 0); }
    );
}


void Foam::coarseGraining::seedForce
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorChunks& f
)
{
    clockTime clock;

    // The force on the fluid, -f_p (a compensated sum of -f_p is exactly
    // minus that of f_p), and the scale sum(|f_p|)
    seedComponents
    (
        cells, positions, f,
        [](const UList<vector>& fi, const label, const direction c)
        {
            return particleAmount::component(fi, c, true);
        },
        [](const UList<vector>& fi, const label, const label i)
        {
            return mag(fi[i]);
        },
        forceSeed_, forceSum_, forceScale_
    );
    seededF_ = true;

    seedTime_ += clock.elapsedTime();
}


void Foam::coarseGraining::seedForce
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorField& f
)
{
    seedForce
    (
        cells, positions,
        [&f](const vectorChunk& receive) { receive(f, 0); }
    );
}


void Foam::coarseGraining::seedCellForce(const vectorField& cellForce)
{
    forceSum_ = accurateSum(cellForce);
    forceScale_ = gSum(mag(cellForce));
    forceSeed_ = cellForce/mesh_.V().field();
    seededF_ = true;
}


// ************************************************************************* //
