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

#include "centroid.H"
#include "volFields.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{
    defineTypeNameAndDebug(centroid, 0);
    addToRunTimeSelectionTable(seedingModel, centroid, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::seedingModels::centroid::centroid
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    seedingModel(typeName, dict, mesh)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList(),
        typeName + "Coeffs"
    );
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::seedingModels::centroid::deposit
(
    const labelUList& cells,
    const UList<point>& positions,
    const particleAmount& q,
    scalarField& cell,
    scalarField& face
) const
{
    forAll(cells, i)
    {
        cell[cells[i]] += q[i];
    }
}


// ************************************************************************* //
