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
    The default smoothing (\c smoothing auto): picks the integrator by its
    cost for the diffusivity and the mesh.

    With a = tau lambdaMax/2 (lambdaMax the upper bound of the spectral
    radius of the Laplacian per unit volume, smoothingModel::spectralBound,
    set by the smallest cells: a = (nD/2)(b/dx)^2
    on a uniform grid of nD dimensions), the Chebyshev expansion of
    exp(tau A) needs K ~ sqrt(a ln(1/tol)) ~ b/dx matrix products
    (chebyshev: K = 12, 24, 48 for b = 3, 6, 12 dx in 3D at tol 1e-3).
    The alternative is Richardson-extrapolated implicit Euler (N = 6, 9
    solves a field) with a PCG tolerance of 1e-14 unless \c solver is
    given: its cost follows PCG's iterations, not the smallest cell.
    Conservation is restored whatever the tolerance, but DIC factorises
    each processor's block, so a solve stopped early is
    decomposition-dependent (serial vs 2 ranks up to 4e-3 at 1e-6); at
    1e-14 both are the converged solution, equal to 1e-10.

    - K <= measureAbove: chebyshev (an implicit solve to 1e-14 takes more
      iterations than K/9 on every mesh measured: 15-60).
    - K > maxStages: richardson.
    - Otherwise measured, once per diffusivity (kept over a time series):
      one chebyshev stage of the fields being smoothed (seconds), and
      richardson's first implicit step (tau/3, its hardest) of the first
      field with at most ceil(K/9) iterations.  A PCG iteration costs at
      least one matrix product, so a step that does not converge within
      that makes richardson dearer: chebyshev.  Else richardson if
      assembly + 9*fields*solve < costRatio K*stage.  costRatio 0.5:
      richardson N = 6 is less accurate (box64, b = 6 d_p, eps + u + F
      against the exact Gaussian: 0.18 % against chebyshev's 0.04 %), its
      time error falls as N^-2, so at the same error it needs about twice
      the solves; the margin also keeps timing noise from making a serial
      and a parallel run pick differently (near the crossover they would
      differ by the integrators' errors; select the model to pin it).
      The trial's operator is the one richardson then uses.

    The run summary's smoothingChoice names the model picked, K or the
    solves, a, the equivalent b/dx, the measured seconds (measured) and the
    reason.

Usage
    \verbatim
    smoothing           auto;
    autoCoeffs
    {
        tolerance       1e-3;   // chebyshev: tail of the expansion
        measureAbove    48;     // measure both above this many products
        costRatio       0.5;    // richardson below this share of chebyshev
        maxStages       100000; // richardson above this many products
    }
    \endverbatim

    \table
        Property     | Description                                | Default
        tolerance    | chebyshev's expansion tail                 | 1e-3
        measureAbove | chebyshev unmeasured up to this many products | 48
        costRatio    | richardson below this share of chebyshev's cost | 0.5
        maxStages    | richardson unmeasured above this many      | 100000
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

        //- Above this many matrix products richardson, unmeasured
        label maxStages_;

        //- Up to this many matrix products chebyshev, unmeasured
        label measureAbove_;

        //- richardson when its measured cost is below this share of
        //  chebyshev's
        scalar costRatio_;

        //- The super-time-stepping integrator (null with a corrected
        //  Laplacian)
        autoPtr<chebyshev> chebyshev_;

        //- The implicit fallback
        autoPtr<richardson> richardson_;

        //- The model used by the last smooth(), and why
        mutable const smoothingModel* chosen_;
        mutable string reason_;
        mutable scalar aUsed_;

        //- What the measured choice measured (empty when not measured)
        mutable dictionary costs_;


    // Private Member Functions

        //- Pick the integrator for this diffusivity and these fields
        //  (measured once per diffusivity); records why
        const smoothingModel& choose
        (
            UPtrList<volScalarField>& psis,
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
