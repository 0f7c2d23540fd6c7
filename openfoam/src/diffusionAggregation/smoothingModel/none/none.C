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

#include "none.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(none, 0);
    addToRunTimeSelectionTable(smoothingModel, none, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::none::none(const dictionary& dict, const fvMesh& mesh)
:
    smoothingModel(typeName, dict, mesh)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList(),
        typeName + "Coeffs"
    );
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::smoothingModels::none::nSteps() const
{
    return 0;
}


Foam::label Foam::smoothingModels::none::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    return 0;
}


// ************************************************************************* //
