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
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::scalarField> Foam::seedingModels::centroid::seed
(
    const labelUList& cells,
    const vectorField& positions,
    const particleAmount& q
) const
{
    auto tdensity = tmp<scalarField>::New(mesh_.nCells(), Zero);
    auto& density = tdensity.ref();

    forAll(cells, i)
    {
        density[cells[i]] += q[i];
    }

    density /= mesh_.V().field();

    return tdensity;
}


// ************************************************************************* //
