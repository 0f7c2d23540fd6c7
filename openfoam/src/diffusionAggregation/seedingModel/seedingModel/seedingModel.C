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

#include "seedingModel.H"
#include "volFields.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(seedingModel, 0);
    defineRunTimeSelectionTable(seedingModel, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::seedingModel::seedingModel
(
    const word& type,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    mesh_(mesh),
    coeffs_(dict.subOrEmptyDict(type + "Coeffs"))
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::scalarField> Foam::seedingModel::density
(
    scalarField& cell,
    scalarField& face
) const
{
    cell /= mesh_.V().field();
    return tmp<scalarField>::New(std::move(cell));
}


void Foam::seedingModel::accumulators
(
    scalarField& cell,
    scalarField& face
) const
{
    cell.setSize(mesh_.nCells());
    cell = Zero;
    face.setSize(mesh_.nBoundaryFaces());
    face = Zero;
}


Foam::tmp<Foam::scalarField> Foam::seedingModel::seed
(
    const labelUList& cells,
    const UList<point>& positions,
    const particleAmount& q
) const
{
    scalarField cell;
    scalarField face;
    accumulators(cell, face);
    deposit(cells, positions, q, cell, face);
    return density(cell, face);
}


// ************************************************************************* //
