/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Class
    Foam::seedingModels::centroid

Description
    The particle centroid method (PCM): each particle's quantity goes to
    its host cell, divided by the cell volume.

Usage
    \verbatim
    seeding     centroid;
    \endverbatim

SourceFiles
    centroid.C

\*---------------------------------------------------------------------------*/

#ifndef seedingModels_centroid_H
#define seedingModels_centroid_H

#include "seedingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{

/*---------------------------------------------------------------------------*\
                          Class centroid Declaration
\*---------------------------------------------------------------------------*/

class centroid
:
    public seedingModel
{
public:

    //- Runtime type information
    TypeName("centroid");


    // Constructors

        //- Construct from dictionary and mesh
        centroid(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~centroid() = default;


    // Member Functions

        //- Host-cell deposit (amounts; divided by the cell volumes in
        //  density)
        virtual void deposit
        (
            const labelUList& cells,
            const UList<point>& positions,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace seedingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
