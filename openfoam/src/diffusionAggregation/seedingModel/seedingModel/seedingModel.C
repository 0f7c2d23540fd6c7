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


void Foam::seedingModel::deposit
(
    const stencil& s,
    const particleAmount& q,
    scalarField& cell,
    scalarField& face
) const
{
    const label n = s.size();
    const label* __restrict__ off = s.offsets.cdata();
    const label* __restrict__ target = s.targets.cdata();
    const scalar* __restrict__ w = s.weights.cdata();
    const label* __restrict__ particle = s.particles.cdata();
    scalar* __restrict__ c = cell.data();
    scalar* __restrict__ f = face.data();
    for (label r = 0; r < n; ++r)
    {
        const scalar qi = q[particle[r]];
        for (label k = off[r]; k < off[r + 1]; ++k)
        {
            const label t = target[k];
            if (t >= 0)
            {
                c[t] += w[k]*qi;
            }
            else
            {
                f[-1 - t] += w[k]*qi;
            }
        }
    }
}


void Foam::seedingModel::deposit
(
    const stencil& s,
    const UList<vector>& qRows,
    vectorField& cell,
    vectorField& face
) const
{
    const label n = s.size();
    const label* __restrict__ off = s.offsets.cdata();
    const label* __restrict__ target = s.targets.cdata();
    const scalar* __restrict__ w = s.weights.cdata();
    const vector* __restrict__ q = qRows.cdata();
    vector* __restrict__ c = cell.data();
    vector* __restrict__ f = face.data();
    for (label r = 0; r < n; ++r)
    {
        const scalar ax = q[r].x(), ay = q[r].y(), az = q[r].z();
        for (label k = off[r]; k < off[r + 1]; ++k)
        {
            const label t = target[k];
            vector& to = (t >= 0 ? c[t] : f[-1 - t]);
            to.x() += w[k]*ax;
            to.y() += w[k]*ay;
            to.z() += w[k]*az;
        }
    }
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
