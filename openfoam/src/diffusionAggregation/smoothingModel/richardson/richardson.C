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

#include "richardson.H"
#include "clockTime.H"
#include "fvmSup.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(richardson, 0);
    addToRunTimeSelectionTable(smoothingModel, richardson, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::richardson::richardson
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    smoothingModel(typeName, dict, mesh),
    nSteps_(readSteps(6, 2, true)),
    limit_(coeffs_.getOrDefault<bool>("limit", true))
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"nSteps", "limit"}),
        typeName + "Coeffs"
    );
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::label Foam::smoothingModels::richardson::euler
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau,
    const label n
) const
{
    return thetaSteps(psi, gammaf, tau, n, 1.0);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::smoothingModels::richardson::nSteps() const
{
    return nSteps_ + nSteps_/2;
}


Foam::label Foam::smoothingModels::richardson::trialStep
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau,
    const label maxIter,
    scalar& assemblySeconds,
    scalar& solveSeconds
) const
{
    const scalarField seed(psi.primitiveField());
    const label n = nSteps_/2;

    clockTime clock;
    {
        // The operator thetaSteps takes (cached when the matrix is reused)
        tmp<fvScalarMatrix> storage;
        implicitOperator
        (
            gammaf,
            psi,
            dimensionedScalar("rDeltaT", dimless/dimTime, n/tau),
            1.0,
            storage
        );
    }
    const scalar assembly = clock.timeIncrement();

    dictionary controls(solverDict_);
    controls.set("maxIter", maxIter);
    const label nIter = thetaSteps(psi, gammaf, tau, n, 1.0, &controls, 1);
    const scalar solve = clock.timeIncrement();

    psi.primitiveFieldRef() = seed;
    psi.correctBoundaryConditions();

    assemblySeconds = returnReduce(assembly, maxOp<scalar>());
    solveSeconds = returnReduce(solve, maxOp<scalar>());
    return nIter;
}


Foam::label Foam::smoothingModels::richardson::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    // Both sequences run on psi itself, so the cached operators (one per
    // step size) are built on one field and reused
    const scalarField seed(psi.primitiveField());

    label nIter = euler(psi, gammaf, tau, nSteps_/2);
    const scalarField coarse(psi.primitiveField());

    psi.primitiveFieldRef() = seed;
    psi.correctBoundaryConditions();
    nIter += euler(psi, gammaf, tau, nSteps_);

    scalarField& u = psi.primitiveFieldRef();
    const scalarField c(u - coarse);

    // The limiter keeps a non-negative field non-negative; a signed field
    // (a momentum or force component) gets the plain extrapolation
    if (!limit_ || gMin(u) < 0)
    {
        u += c;
        psi.correctBoundaryConditions();
        return nIter;
    }

    // Conservative positivity limiter
    const scalarField& V = mesh_.V().field();
    scalarField cl(c);
    scalar excess = 0;      // mass left by limiting negative corrections
    scalar positive = 0;    // mass of the positive corrections
    forAll(u, i)
    {
        if (c[i] < 0)
        {
            const scalar uf = max(u[i], scalar(0));
            if (uf + c[i] < 0)
            {
                cl[i] = -uf;
                excess += (cl[i] - c[i])*V[i];
            }
        }
        else
        {
            positive += c[i]*V[i];
        }
    }
    reduce(excess, sumOp<scalar>());
    reduce(positive, sumOp<scalar>());

    if (excess > 0 && positive > 0)
    {
        const scalar f = max(scalar(0), 1 - excess/positive);
        forAll(cl, i)
        {
            if (c[i] > 0) cl[i] *= f;
        }
    }
    u += cl;
    psi.correctBoundaryConditions();

    return nIter;
}


// ************************************************************************* //
