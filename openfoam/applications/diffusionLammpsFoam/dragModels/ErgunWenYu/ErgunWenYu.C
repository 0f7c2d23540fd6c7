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

#include "ErgunWenYu.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(ErgunWenYu, 0);
    addToRunTimeSelectionTable(dragModel, ErgunWenYu, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::ErgunWenYu::ErgunWenYu(const dictionary& dict)
:
    dragModel(dict)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::ErgunWenYu::K
(
    const scalar d,
    const scalar alpha,
    const scalar magUr,
    const scalar rho,
    const scalar mu
) const
{
    const scalar Vp = constant::mathematical::pi/6*pow3(d);
    const scalar Re = dragModel::Re(d, magUr, rho, mu);
    if (alpha < 0.8)
    {
        return Vp*(150.0*(1.0 - alpha)/alpha + 1.75*Re)*mu/(alpha*sqr(d));
    }
    const scalar aRe = alpha*Re;
    const scalar CdRe = aRe > 1000 ? 0.44*aRe : 24.0*(1.0 + 0.15*pow(aRe, 0.687));
    return Vp*0.75*CdRe*mu*pow(alpha, -2.65)/(alpha*sqr(d));
}


// ************************************************************************* //
