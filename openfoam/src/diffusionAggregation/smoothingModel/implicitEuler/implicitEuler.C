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

#include "implicitEuler.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(implicitEuler, 0);
    addToRunTimeSelectionTable(smoothingModel, implicitEuler, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::implicitEuler::implicitEuler
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    smoothingModel(typeName, dict, mesh),
    nSteps_(readSteps(8, 1, false))
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"nSteps"}),
        typeName + "Coeffs"
    );
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::smoothingModels::implicitEuler::monotone() const
{
    return matrixIsLinear();
}


Foam::label Foam::smoothingModels::implicitEuler::nSteps() const
{
    return nSteps_;
}


Foam::label Foam::smoothingModels::implicitEuler::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    return thetaSteps(psi, gammaf, tau, nSteps_, 1.0);
}


// ************************************************************************* //
