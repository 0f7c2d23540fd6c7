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
    Foam::dragModels::DiFelice

Description
    Di Felice (1994), as CFDEMcoupling's DiFeliceDrag: with
    Re = alpha rho |u - v| d/mu,
        Cd = (0.63 + 4.8/sqrt(Re))^2,
        chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2/2),
        K = Cd rho pi d^2 |u - v| alpha^(2 - chi)/8.
    At alpha = 1 the single sphere of Dallavalle's Cd.

SourceFiles
    DiFelice.C

\*---------------------------------------------------------------------------*/

#ifndef dragModels_DiFelice_H
#define dragModels_DiFelice_H

#include "dragModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{

/*---------------------------------------------------------------------------*\
                           Class DiFelice Declaration
\*---------------------------------------------------------------------------*/

class DiFelice
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("DiFelice");


    // Constructors

        //- Construct from the coupling dictionary
        explicit DiFelice(const dictionary& dict);


    //- Destructor
    virtual ~DiFelice() = default;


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
