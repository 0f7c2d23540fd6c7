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
    Foam::smoothingModels::richardson

Description
    Richardson extrapolation of implicit Euler: u = 2 u(N) - u(N/2), with
    u(M) the result of M implicit Euler steps of tau/M from the same seed.
    Implicit Euler's error is first order in 1/N, (1 + k^2 D tau/N)^-N =
    exp(-k^2 D tau)(1 + (k^2 D tau)^2/(2N) + ...), so the extrapolation
    cancels the leading term: second order in 1/N for 3N/2 linear solves
    (N = 6: 9 solves, against implicit Euler's 1/(2N) error at N = 9).

    Both sequences conserve sum(psi V) to round-off, so the extrapolation
    does too.  It is not positivity preserving by itself (its kernel has
    small negative tails far from isolated particles), so a conservative
    local limiter is applied (\c limit true): with c = u(N) - u(N/2) and
    u(N) >= 0, cells where u(N) + c < 0 take only the part of c that brings
    them to zero, and the mass this leaves is taken from the positive part
    of c in proportion (c > 0 scaled by one global factor in [0, 1]), so the
    result stays exactly conservative and non-negative.  A signed field
    (u(N) < 0 somewhere: a momentum or force component) is extrapolated
    without the limiter.  A uniform field
    stays uniform (c = 0).  The limiter makes the operator non-linear where
    it acts (it is inactive wherever the tails are covered by other
    particles, e.g. in a dense bed).

Usage
    \verbatim
    smoothing           richardson;
    richardsonCoeffs
    {
        nSteps      6;      // fine sequence N (even); N/2 + N solves
        limit       true;   // conservative positivity limiter
    }
    \endverbatim

    \table
        Property | Description                             | Default
        nSteps   | implicit Euler steps of the fine sequence (even) | 6
        limit    | conservative positivity limiter          | true
    \endtable

SourceFiles
    richardson.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_richardson_H
#define smoothingModels_richardson_H

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                         Class richardson Declaration
\*---------------------------------------------------------------------------*/

class richardson
:
    public smoothingModel
{
    // Private Data

        //- Implicit Euler steps of the fine sequence
        label nSteps_;

        //- Apply the conservative positivity limiter
        bool limit_;


    // Private Member Functions

        //- n implicit Euler steps of tau/n in place; returns iterations
        label euler
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau,
            const label n
        ) const;


public:

    //- Runtime type information
    TypeName("richardson");


    // Constructors

        //- Construct from dictionary and mesh
        richardson(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~richardson() = default;


    // Member Functions

        //- Linear solves per field: N + N/2
        virtual label nSteps() const;

        //- The first step of the coarse sequence (tau/(N/2), the one of
        //  the most iterations) on psi as smooth() takes it, with at most
        //  maxIter linear-solver iterations; psi is left as it was and the
        //  step's operator stays cached for smooth().  Returns the
        //  iterations; the operator's assembly and the solve's seconds
        //  (the slowest rank's) in the last two arguments
        label trialStep
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau,
            const label maxIter,
            scalar& assemblySeconds,
            scalar& solveSeconds
        ) const;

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
