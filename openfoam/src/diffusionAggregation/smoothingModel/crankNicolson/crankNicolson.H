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
    Foam::smoothingModels::crankNicolson

Description
    N Crank-Nicolson steps of tau/N: second order in the step, but not
    positivity preserving for few large steps (negative values are
    reported in the run summary).

Usage
    \verbatim
    smoothing           crankNicolson;
    crankNicolsonCoeffs
    {
        nSteps      8;      // >= 1
    }
    \endverbatim

SourceFiles
    crankNicolson.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_crankNicolson_H
#define smoothingModels_crankNicolson_H

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                          Class crankNicolson Declaration
\*---------------------------------------------------------------------------*/

class crankNicolson
:
    public smoothingModel
{
    // Private Data

        //- Number of pseudo-time steps
        label nSteps_;

public:

    //- Runtime type information
    TypeName("crankNicolson");


    // Constructors

        //- Construct from dictionary and mesh
        crankNicolson(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~crankNicolson() = default;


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
