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
    Foam::smoothingModels::none

Description
    No smoothing: the seeded (PCM) field is the result.

Usage
    \verbatim
    smoothing   none;
    \endverbatim

SourceFiles
    none.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_none_H
#define smoothingModels_none_H

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                          Class none Declaration
\*---------------------------------------------------------------------------*/

class none
:
    public smoothingModel
{


public:

    //- Runtime type information
    TypeName("none");


    // Constructors

        //- Construct from dictionary and mesh
        none(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~none() = default;


    // Member Functions

        //- Number of pseudo-time steps
        virtual label nSteps() const;

        //- Diffuse psi over tau; returns the linear-solver iterations
        virtual label smooth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace smoothingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
