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
    coarseGraining: finishing an aggregation: the seeds smoothed together,
    alpha, U (the orphan momentum handed on) and F, and their reports.

\*---------------------------------------------------------------------------*/

#include "coarseGraining.H"
#include "compensatedSum.H"
#include "zeroGradientFvPatchFields.H"

// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

static List<scalar> toList(const vector& v)
{
    return List<scalar>({v.x(), v.y(), v.z()});
}

} // End namespace Foam


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::labelList Foam::coarseGraining::smoothSeeds
(
    const surfaceScalarField& Df,
    scalar& clipped
)
{
    // alpha, the momentum and the force components smoothed together (the
    // explicit integrators read each face once per stage for all of them)
    const bool doU = seededU_;
    const bool doF = seededF_;
    PtrList<scalarField> parts(6);
    UPtrList<scalarField> fields(7);
    label nf = 0;
    fields.set(nf++, &alphaSeed_);
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doU)
        {
            parts.set(c, new scalarField(momentumSeed_.component(c)));
            fields.set(nf++, &parts[c]);
        }
    }
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doF)
        {
            parts.set(3 + c, new scalarField(forceSeed_.component(c)));
            fields.set(nf++, &parts[3 + c]);
        }
    }
    fields.resize(nf);
    const labelList it(smoothTogether(fields, Df));

    // Iterations of alpha, of U's components and of F's
    labelList nIter(3, Zero);
    nIter[0] = it[0];
    label j = 1;
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doU)
        {
            momentumSeed_.replace(c, parts[c]);
            nIter[1] += it[j++];
        }
    }
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doF)
        {
            forceSeed_.replace(c, parts[3 + c]);
            nIter[2] += it[j++];
        }
    }

    // A monotone scheme cannot make negatives: any are linear-solver
    // round-off.  Remove them conservatively (scale the positive part).
    clipped = 0;
    if (smoothing_->monotone())
    {
        scalarField& alpha = alphaSeed_;
        const scalarField& V = mesh_.V().field();
        clipped = -gSum(V*min(alpha, scalar(0)));
        if (clipped > 0)
        {
            const scalar positive = gSum(V*max(alpha, scalar(0)));
            alpha = max(alpha, scalar(0))*((positive - clipped)/positive);
        }
    }
    return nIter;
}


Foam::volVectorField* Foam::coarseGraining::newVectorField
(
    const word& name,
    const dimensionSet& dims
) const
{
    return new volVectorField
    (
        IOobject
        (
            name,
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh_,
        dimensioned<vector>(dims, Zero),
        zeroGradientFvPatchVectorField::typeName
    );
}


void Foam::coarseGraining::finishAlpha
(
    dictionary& fields,
    const label nIter,
    const scalar clipped
)
{
    const scalarField& alpha = alphaSeed_;
    dictionary a;
    report(a, alpha, volumeSum_, volumeSum_);
    a.add("iterations", nIter);
    a.add("solverNegativesRemoved", clipped);

    const scalarField& V = mesh_.V().field();
    scalar aboveVolume = 0;
    label nAbove = 0;
    forAll(alpha, i)
    {
        if (alpha[i] > packingLimit_)
        {
            ++nAbove;
            aboveVolume += (alpha[i] - packingLimit_)*V[i];
        }
    }
    dictionary above;
    above.add("limit", packingLimit_);
    above.add("cells", returnReduce(nAbove, sumOp<label>()));
    above.add("volume", returnReduce(aboveVolume, sumOp<scalar>()));
    a.add("abovePackingLimit", above);
    fields.add(alphaName(), a);

    if (doAlpha_)
    {
        alphaPtr_.reset
        (
            new volScalarField
            (
                IOobject
                (
                    alphaName(),
                    mesh_.time().timeName(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE,
                    false
                ),
                mesh_,
                dimensionedScalar(dimless, Zero),
                zeroGradientFvPatchScalarField::typeName
            )
        );
        alphaPtr_->primitiveFieldRef() = alpha;
        alphaPtr_->correctBoundaryConditions();
    }
}


void Foam::coarseGraining::finishU
(
    dictionary& fields,
    const label nIter,
    const bool anyParticles
)
{
    const scalarField& alpha = alphaSeed_;
    vectorField& momentum = momentumSeed_;
    const scalarField& V = mesh_.V().field();

    // Momentum in cells where eps_s <= alphaMin cannot be carried by U
    // (U is zero there): hand it to the other cells in proportion to
    // their eps_s V, so that sum(eps_s U V) = sum(V_p u_p) exactly.
    // It is linear-solver noise or far Gaussian tails; its size is
    // reported as momentumRedistributed.
    scalarField w(V*alpha);
    vector orphan(Zero);
    forAll(alpha, i)
    {
        if (!(alpha[i] > alphaMin_))
        {
            orphan += momentum[i]*V[i];
            momentum[i] = Zero;
            w[i] = 0;
        }
    }
    reduce(orphan, sumOp<vector>());
    const scalar wSum = accurateSum(w);
    if (wSum > 0)
    {
        forAll(alpha, i)
        {
            if (w[i] > 0)
            {
                momentum[i] += orphan*(w[i]/wSum)/V[i];
            }
        }
    }

    UPtr_.reset(newVectorField(UName(), dimVelocity));
    vectorField& Uc = UPtr_->primitiveFieldRef();
    forAll(Uc, i)
    {
        Uc[i] = alpha[i] > alphaMin_ ? momentum[i]/alpha[i] : Zero;
    }
    UPtr_->correctBoundaryConditions();

    // Conservation of what is written: sum(eps_s U V)
    dictionary u;
    const vector integral(accurateSum(alpha*V*Uc));
    u.add("momentumIntegral", toList(integral));
    u.add("momentumParticleSum", toList(momentumSum_));
    u.add
    (
        "momentumRelativeError",
        mag(integral - momentumSum_)/max(momentumScale_, VSMALL)
    );
    u.add("momentumRedistributed", mag(orphan)/max(momentumScale_, VSMALL));
    u.add("iterations", nIter);
    u.add("min", toList(anyParticles ? gMin(Uc) : Zero));
    u.add("max", toList(anyParticles ? gMax(Uc) : Zero));
    fields.add(UName(), u);
}


void Foam::coarseGraining::finishF
(
    dictionary& fields,
    const label nIter,
    const bool anyParticles
)
{
    const vectorField& force = forceSeed_;
    dictionary fd;
    const vector integral(accurateSum(force*mesh_.V().field()));
    fd.add("integral", toList(integral));
    fd.add("particleSum", toList(forceSum_));
    fd.add("relativeError", mag(integral - forceSum_)/max(forceScale_, VSMALL));
    fd.add("iterations", nIter);

    FPtr_.reset(newVectorField(FName(), dimForce/dimVolume));
    FPtr_->primitiveFieldRef() = force;
    FPtr_->correctBoundaryConditions();
    fd.add("min", toList(anyParticles ? gMin(force) : Zero));
    fd.add("max", toList(anyParticles ? gMax(force) : Zero));
    fields.add(FName(), fd);
}


void Foam::coarseGraining::reportChoices(runSummary& summary) const
{
    // What the smoothing picked for this diffusivity (auto) and did
    dictionary choice;
    smoothing_->describe(choice);
    if (choice.size())
    {
        summary.add("smoothingChoice", choice);
        if (choice.found("reason"))
        {
            Info<< "    smoothing: " << choice.get<word>("model") << ", "
                << choice.get<string>("reason").c_str() << endl;
        }
    }
}


void Foam::coarseGraining::reportSeedingWeights(runSummary& summary) const
{
    // What the particles' weights cost (held from seedVolume to finish)
    const label nP = returnReduce(stencil_.size(), sumOp<label>());
    const scalar entries =
        returnReduce(scalar(stencil_.targets.size()), sumOp<scalar>());
    const scalar bytes = returnReduce(scalar(stencil_.bytes()), sumOp<scalar>());
    dictionary w;
    w.add("entriesPerParticle", nP ? entries/nP : 0.0);
    w.add("bytesPerParticle", nP ? bytes/nP : 0.0);
    summary.add("seedingWeights", w);
}


void Foam::coarseGraining::finish
(
    const labelUList& cells,
    const scalarField& d,
    runSummary& summary
)
{
    clockTime clock;

    const label nParticles = returnReduce(d.size(), sumOp<label>());
    DfPtr_.reset(diffusivity(cells, d, summary).ptr());

    labelList nIter(3, Zero);
    scalar clipped = 0;
    if (nParticles)
    {
        nIter = smoothSeeds(DfPtr_(), clipped);
        reportChoices(summary);
    }

    dictionary fields;
    finishAlpha(fields, nIter[0], clipped);
    if (seededU_)
    {
        finishU(fields, nIter[1], nParticles > 0);
    }
    if (seededF_)
    {
        finishF(fields, nIter[2], nParticles > 0);
    }
    summary.add("fields", fields);

    dictionary& timing = summary.subDictOrAdd("timing");
    timing.add("seed", seedTime_);
    timing.add("smooth", clock.timeIncrement());

    if (haveStencil_)
    {
        reportSeedingWeights(summary);
    }

    alphaSeed_.clear();
    momentumSeed_.clear();
    forceSeed_.clear();
    stencil_.clear();
    haveStencil_ = false;
}


// ************************************************************************* //
