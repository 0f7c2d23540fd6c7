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

#include "explicitEuler.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(explicitEuler, 0);
    addToRunTimeSelectionTable(smoothingModel, explicitEuler, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::explicitEuler::explicitEuler
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    smoothingModel(typeName, dict, mesh),
    nSteps_(coeffs_.getOrDefault<label>("nSteps", 0)),
    refuse_(false),
    maxSteps_(coeffs_.getOrDefault<label>("maxSteps", 100000)),
    nStepsUsed_(0),
    warnedFor_(-1)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"nSteps", "maxSteps", "stabilityLimit"}),
        typeName + "Coeffs"
    );

    if (nSteps_ < 0)
    {
        FatalIOErrorInFunction(coeffs_)
            << "nSteps must be >= 0 (0: automatic), got " << nSteps_
            << exit(FatalIOError);
    }

    const word limit(coeffs_.getOrDefault<word>("stabilityLimit", "subStep"));
    if (limit == "error")
    {
        refuse_ = true;
    }
    else if (limit != "subStep")
    {
        FatalIOErrorInFunction(coeffs_)
            << "stabilityLimit must be subStep or error, got " << limit
            << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::smoothingModels::explicitEuler::nSteps() const
{
    return nStepsUsed_ ? nStepsUsed_ : nSteps_;
}


Foam::label Foam::smoothingModels::explicitEuler::dampedSteps
(
    const scalar n0
)
{
    // At dt = dtMax the grid-scale (checkerboard) mode has amplification
    // -1 a step: PCM noise at the cell scale is never damped.  A step
    // dt = f*dtMax gives |1 - 2f| a step, (1 - 2f)^(n0/f) over the whole
    // pseudo-time: the largest f in 0.5 ... 0.95 that damps it to 1e-3
    // (f = 0.5 kills it in one step)
    for (scalar f = 0.95; f > 0.5; f -= 0.05)
    {
        const scalar n = std::ceil(n0/f*(1 - 1e-12));
        if (n*std::log(mag(1 - 2*f)) <= std::log(1e-3))
        {
            return max(label(1), label(n));
        }
    }
    return max(label(1), label(std::ceil(2*n0*(1 - 1e-12))));
}


Foam::label Foam::smoothingModels::explicitEuler::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    const scalar dtMax = explicitStepLimit(gammaf, psi);
    const scalar neededSteps = std::ceil(tau/dtMax*(1 - 1e-12));
    if (!(neededSteps <= maxSteps_))
    {
        FatalErrorInFunction
            << "explicitEuler: the stability limit dt <= " << dtMax
            << " needs nSteps " << neededSteps << ", above maxSteps "
            << maxSteps_ << "; use implicitEuler or richardson"
            << exit(FatalError);
    }
    const label needed = max(label(1), label(neededSteps));

    label n = nSteps_;
    if (n == 0)
    {
        n = dampedSteps(tau/dtMax);
        if (n > maxSteps_)
        {
            FatalErrorInFunction
                << "explicitEuler: nSteps 0 needs " << n << " steps (limit dt <= "
                << dtMax << "), above maxSteps " << maxSteps_
                << "; use implicitEuler or richardson" << exit(FatalError);
        }
    }
    else if (n < needed)
    {
        if (refuse_)
        {
            FatalErrorInFunction
                << "explicitEuler: nSteps " << n << " gives dt = " << tau/n
                << " above the stability limit " << dtMax
                << "; needs nSteps >= " << needed
                << " (or stabilityLimit subStep)" << exit(FatalError);
        }
        if (warnedFor_ != dtMax)
        {
            WarningInFunction
                << "explicitEuler: nSteps " << n << " is past the stability"
                << " limit dt <= " << dtMax << "; sub-stepping with nSteps "
                << needed << endl;
            warnedFor_ = dtMax;
        }
        n = needed;
    }

    nStepsUsed_ = n;

    if (!matrixIsLinear())
    {
        // The explicit non-orthogonal correction is not in the matrix
        const scalar dt = tau/n;
        for (label step = 0; step < n; ++step)
        {
            psi.primitiveFieldRef() +=
                dt*fvcLaplacian(gammaf, psi)().primitiveField();
            psi.correctBoundaryConditions();
        }
        return 0;
    }

    // psi += dt/V*laplacian(psi), the Laplacian in flux form from its
    // matrix coefficients, assembled once
    tmp<fvScalarMatrix> tL(fvmLaplacian(gammaf, psi));
    const scalarField w(tau/n/mesh_.V().field());
    scalarField lap(psi.size(), Zero);
    for (label step = 0; step < n; ++step)
    {
        addFluxForm(tL(), psi, lap, 1);
        scalarField& x = psi.primitiveFieldRef();
        forAll(x, celli)
        {
            x[celli] += w[celli]*lap[celli];
            lap[celli] = 0;     // ready for the next step, in the same pass
        }
        psi.correctBoundaryConditions();
    }

    return 0;
}


// ************************************************************************* //
