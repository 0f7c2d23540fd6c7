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
    Foam::dragModels::none

Description
    No drag: K = 0 (with pressureGradient false, the coupling is off and
    the atoms move as in LAMMPS alone).

SourceFiles
    none.C

\*---------------------------------------------------------------------------*/

#ifndef dragModels_none_H
#define dragModels_none_H

#include "dragModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{

/*---------------------------------------------------------------------------*\
                           Class none Declaration
\*---------------------------------------------------------------------------*/

class none
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("none");


    // Constructors

        //- Construct from the coupling dictionary
        explicit none(const dictionary& dict);


    //- Destructor
    virtual ~none() = default;


    // Member Functions

        //- K [kg/s] of f = K (u - v)
        virtual scalar K
        (
            const scalar d,
            const scalar alpha,
            const scalar magUr,
            const scalar rho,
            const scalar mu
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace dragModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
