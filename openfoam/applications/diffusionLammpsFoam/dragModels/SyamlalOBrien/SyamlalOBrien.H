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
    Foam::dragModels::SyamlalOBrien

Description
    Syamlal & O'Brien (1988) per particle of volume V_p (beta V_p/(1 - alpha)
    of the interphase coefficient beta), Re = rho |u - v| d/mu:
        A = alpha^4.14,  B = 0.8 alpha^1.28 (alpha <= 0.85), alpha^2.65 above,
        Vr = (A - 0.06 Re + sqrt((0.06 Re)^2 + 0.12 Re (2B - A) + A^2))/2,
        Cd = (0.63 + 4.8 sqrt(Vr/Re))^2,
        K = 0.75 V_p alpha rho |u - v| Cd/(Vr^2 d).
    At alpha = 1, Vr = 1: the single sphere of Dallavalle's Cd.

SourceFiles
    SyamlalOBrien.C

\*---------------------------------------------------------------------------*/

#ifndef dragModels_SyamlalOBrien_H
#define dragModels_SyamlalOBrien_H

#include "dragModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{

/*---------------------------------------------------------------------------*\
                           Class SyamlalOBrien Declaration
\*---------------------------------------------------------------------------*/

class SyamlalOBrien
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("SyamlalOBrien");


    // Constructors

        //- Construct from the coupling dictionary
        explicit SyamlalOBrien(const dictionary& dict);


    //- Destructor
    virtual ~SyamlalOBrien() = default;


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
