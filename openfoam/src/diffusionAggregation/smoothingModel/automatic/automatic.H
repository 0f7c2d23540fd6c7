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
    Foam::smoothingModels::automatic

Description
    The default smoothing (\c smoothing auto): picks the integrator and its
    stage count from the diffusivity and the mesh at every aggregation.

    With a = tau lambdaMax/2 (lambdaMax the Gershgorin bound of the
    Laplacian per unit volume, set by the smallest cells: a = (nD/2)(b/dx)^2
    on a uniform grid of nD dimensions), the Chebyshev expansion of
    exp(tau A) needs K ~ sqrt(a ln(1/tol)) ~ b/dx matrix products
    (chebyshev: K = 12, 24, 48 for b = 3, 6, 12 dx in 3D at tol 1e-3).
    It is picked when K <= maxStages; past that (strongly graded meshes,
    whose few small cells set lambdaMax, or b far above dx) and with a
    Laplacian that has an explicit correction, Richardson-extrapolated
    implicit Euler (N = 6, 9 solves per component) with a PCG tolerance of
    1e-14 unless \c solver is given: conservation is restored whatever the
    tolerance, but DIC factorises each processor's block, so a solve
    stopped early is decomposition-dependent (serial vs 2 ranks up to 4e-3
    at 1e-6); at 1e-14 both are the converged solution, equal to 1e-10.

    The run summary's smoothingChoice names the model picked, K or the
    solves, a, the equivalent b/dx and the reason.

Usage
    \verbatim
    smoothing           auto;
    autoCoeffs
    {
        tolerance       1e-3;   // chebyshev: tail of the expansion
        maxStages       400;    // chebyshev up to this many products
    }
    \endverbatim

    \table
        Property  | Description                                 | Default
        tolerance | chebyshev's expansion tail                  | 1e-3
        maxStages | largest K for which chebyshev is picked     | 400
    \endtable

SourceFiles
    automatic.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_automatic_H
#define smoothingModels_automatic_H

#include "smoothingModel.H"
#include "chebyshev.H"
#include "richardson.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                         Class automatic Declaration
\*---------------------------------------------------------------------------*/

class automatic
:
    public smoothingModel
{
    // Private Data

        //- Largest number of matrix products for which chebyshev is picked
        label maxStages_;

        //- The super-time-stepping integrator (null with a corrected
        //  Laplacian)
        autoPtr<chebyshev> chebyshev_;

        //- The implicit fallback
        autoPtr<richardson> richardson_;

        //- The model used by the last smooth(), and why
        mutable const smoothingModel* chosen_;
        mutable string reason_;
        mutable scalar aUsed_;


    // Private Member Functions

        //- Pick the integrator for this diffusivity; records why
        const smoothingModel& choose
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;


public:

    //- Runtime type information
    TypeName("auto");


    // Constructors

        //- Construct from dictionary and mesh
        automatic(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~automatic() = default;


    // Member Functions

        //- Matrix products (chebyshev) or linear solves per component
        //  (richardson) of the last smooth()
        virtual label nSteps() const;

        //- Forget the cached operators of both integrators
        virtual void clearCache() const;

        //- Diffuse psi over tau with the integrator picked for gammaf;
        //  returns the linear-solver iterations
        virtual label smooth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- Diffuse several fields with the integrator picked for gammaf
        virtual labelList smoothAll
        (
            UPtrList<volScalarField>& psis,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- The model picked, its stages and the reason
        virtual void describe(dictionary& dict) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace smoothingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
