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

#include "SyamlalOBrien.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(SyamlalOBrien, 0);
    addToRunTimeSelectionTable(dragModel, SyamlalOBrien, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::SyamlalOBrien::SyamlalOBrien(const dictionary& dict)
:
    dragModel(dict)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::SyamlalOBrien::K
(
    const scalar d,
    const scalar alpha,
    const scalar magUr,
    const scalar rho,
    const scalar mu
) const
{
    const scalar Vp = constant::mathematical::pi/6*pow3(d);
    const scalar Re = max(dragModel::Re(d, magUr, rho, mu), VSMALL);
    const scalar A = pow(alpha, 4.14);
    const scalar B = alpha <= 0.85 ? 0.8*pow(alpha, 1.28) : pow(alpha, 2.65);
    const scalar Vr =
        0.5*(A - 0.06*Re + sqrt(sqr(0.06*Re) + 0.12*Re*(2*B - A) + sqr(A)));
    const scalar Cd = sqr(0.63 + 4.8*sqrt(Vr/Re));
    return 0.75*Vp*alpha*rho*magUr*Cd/(sqr(Vr)*d);
}


// ************************************************************************* //
