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
    Foam::dragModels::ErgunWenYu

Description
    DPMFoam's ErgunWenYuDrag (OpenFOAM v1912, ErgunWenYuDragForce::
    calcCoupled) per particle of volume V_p, Re = rho |u - v| d/mu:
        alpha < 0.8:  K = V_p (150 (1 - alpha)/alpha + 1.75 Re) mu/(alpha d^2)
        else:         K = V_p 0.75 CdRe(alpha Re) mu alpha^-2.65/(alpha d^2)
    CdRe(Re) = 24 (1 + 0.15 Re^0.687) (Re <= 1000), 0.44 Re above.  At
    alpha = 1: K = 3 pi mu d (1 + 0.15 Re^0.687), Schiller-Naumann.

SourceFiles
    ErgunWenYu.C

\*---------------------------------------------------------------------------*/

#ifndef dragModels_ErgunWenYu_H
#define dragModels_ErgunWenYu_H

#include "dragModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{

/*---------------------------------------------------------------------------*\
                           Class ErgunWenYu Declaration
\*---------------------------------------------------------------------------*/

class ErgunWenYu
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("ErgunWenYu");


    // Constructors

        //- Construct from the coupling dictionary
        explicit ErgunWenYu(const dictionary& dict);


    //- Destructor
    virtual ~ErgunWenYu() = default;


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
