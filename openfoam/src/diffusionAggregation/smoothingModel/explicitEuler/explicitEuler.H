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
    Foam::smoothingModels::explicitEuler

Description
    Explicit (forward) Euler steps.  Positivity and stability need
    dt <= min(V/sum of face coefficients) (= dx^2/(2 d D) on a uniform grid).
    At that limit the grid-scale (checkerboard) mode is not damped at all
    (amplification -1 a step), so nSteps 0 takes slightly smaller steps,
    dt = f*dtMax with the largest f in 0.5 ... 0.95 for which that mode is
    damped by 1e-3 over the pseudo-time (60 steps instead of 54 for
    b = 6 dx in 3D, 17 instead of 14 for b = 3 dx).  A requested N past
    the limit is sub-stepped to the needed N with a warning
    (stabilityLimit subStep, the default) or refused with the limit and
    the needed N (stabilityLimit error).

Usage
    \verbatim
    smoothing           explicitEuler;
    explicitEulerCoeffs
    {
        nSteps          0;          // 0: automatic
        stabilityLimit  subStep;    // subStep | error
        maxSteps        100000;     // refuse a limit needing more steps
    }
    \endverbatim

SourceFiles
    explicitEuler.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_explicitEuler_H
#define smoothingModels_explicitEuler_H

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                          Class explicitEuler Declaration
\*---------------------------------------------------------------------------*/

class explicitEuler
:
    public smoothingModel
{
    // Private Data

        //- Requested number of steps (0: automatic)
        label nSteps_;

        //- Refuse (true) or sub-step (false) past the stability limit
        bool refuse_;

        //- Refuse step counts above this
        label maxSteps_;

        //- Steps taken by the last smooth() (0 before the first)
        mutable label nStepsUsed_;

        //- Largest stable step for which the warning was given
        mutable scalar warnedFor_;

public:

    //- Runtime type information
    TypeName("explicitEuler");


    // Constructors

        //- Construct from dictionary and mesh
        explicitEuler(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~explicitEuler() = default;


    // Member Functions

        //- Number of pseudo-time steps
        virtual label nSteps() const;

        //- Automatic step count for n0 = tau/dtMax (see Description)
        static label dampedSteps(const scalar n0);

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
