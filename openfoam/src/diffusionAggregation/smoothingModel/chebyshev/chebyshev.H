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
    Foam::smoothingModels::chebyshev

Description
    Super-time-stepping explicit integrator: the Chebyshev expansion of the
    exact semi-discrete solution exp(tau A) psi, A = V^-1 L the Laplacian
    matrix per unit volume, in K matrix products with K ~ sqrt(tau lambdaMax)
    ~ b/dx (explicit Euler needs ~ (b/dx)^2 steps).

    The spectrum of A lies in [-lambdaMax, 0], lambdaMax a rigorous upper
    bound of its spectral radius (smoothingModel::spectralBound: the
    Gershgorin bounds, 2 max over cells of (sum of the cell's face
    coefficients)/V and its symmetric form's, lowered by power iterations
    of |A| until they settle; reduced over ranks).  With Z = I + (2/lambdaMax) A (spectrum in [-1, 1]) and
    a = tau lambdaMax/2,
    \verbatim
        exp(tau A) = e^-a [I0(a) + 2 sum_k Ik(a) Tk(Z)]
    \endverbatim
    The weights w0 = e^-a I0(a), wk = 2 e^-a Ik(a) come from Miller's
    backward recurrence of the modified Bessel functions (normalised by
    their sum, which is exactly 1), and the series is cut at the first K
    whose tail sum(w_k, k > K) is below \c tolerance.  The K + 1 weights are
    rescaled to sum 1: each Tk(Z) psi preserves sum(psi V) (each step adds
    face fluxes in pairs), so the result conserves it to round-off, and the
    polynomial is exact at lambda = 0.  Over the whole spectrum the error of
    the polynomial is below 2 tol/(1 - tol), the grid-scale (checkerboard)
    mode included (it is damped to that level, not left undamped as at
    explicit Euler's stability limit).  The stages are the three-term
    recurrence T(k+1) = 2 Z Tk - T(k-1), each one flux-form Laplacian
    product from the matrix coefficients (assembled once per diffusivity);
    no global dot products (the only reductions: lambdaMax per call and the
    limiter's two sums).

    smoothAll steps several fields (coarseGraining: eps_s, the momentum and
    the force components) together.  Counted traffic per cell and stage on
    a hex mesh (3 internal faces per cell, 4-byte labels): one field alone
    moves 48 B of face addressing and coefficients, 24 B of field values
    in the face loop and 72 B in the cell update (x, r, lap, prev, result),
    144 B; seven fields one after the other 1008 B, together
    48 + 8 + 7*(24 + 64) = 672 B (the addressing, coefficients and r read
    once for all).

    Positivity is not guaranteed by a polynomial.  Measured on the hard
    meshes (tets, polyhedra, skewed hexes, graded rods) at tol 1e-3 the
    unlimited result stayed >= 0 (on a uniform lattice Tk(Z) of a single
    cell is a sum of shifts, so it cannot go negative); at tol 0.3 on tets
    it reached -5 % of the maximum.  So a conservative limiter acts on a
    field whose seed is non-negative up to round-off (min >= -1e-12
    max|seed|; \c limit true): negative cells are set to zero and the
    positive cells scaled by one factor (1 - negative mass/positive mass),
    so the result is non-negative and conserves exactly; the mass moved is
    reported (smoothingChoice limitedMass).  A signed seed (a momentum or
    force component) is left unlimited.

    Needs a Laplacian without explicit correction (uncorrected or
    orthogonal snGrad): with a corrected scheme the operator is neither the
    matrix nor bounded by its Gershgorin bound, and the model refuses with
    a fatal error (use richardson or implicitEuler there).

Usage
    \verbatim
    smoothing           chebyshev;
    chebyshevCoeffs
    {
        tolerance       1e-3;   // tail of the expansion left out
        maxStages       100000; // refuse more matrix products than this
        limit           true;   // conservative positivity limiter
        stencil         auto;   // auto (lattice on box meshes) | ldu
    }
    \endverbatim

    \table
        Property  | Description                                | Default
        tolerance | weight tail cut off (error <= 2 tol/(1 - tol)) | 1e-3
        maxStages | largest number of matrix products allowed  | 100000
        limit     | conservative positivity limiter            | true
        stencil   | auto: constant-coefficient lattice stencil on box meshes (else the LDU face loop); ldu: always the face loop | auto
    \endtable

SourceFiles
    chebyshev.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_chebyshev_H
#define smoothingModels_chebyshev_H

#include "smoothingModel.H"
#include "rowStencil.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                         Class chebyshev Declaration
\*---------------------------------------------------------------------------*/

class chebyshev
:
    public smoothingModel
{
    // Private Data

        //- Tail of the expansion's weights left out
        scalar tolerance_;

        //- Refuse more matrix products than this
        label maxStages_;

        //- Conservative positivity limiter
        bool limit_;

        //- Use the lattice stencil on box meshes (stencil auto) or always
        //  the LDU face loop (stencil ldu)
        bool useLattice_;

        //- The lattice stencil of the cached matrix (null: not built yet)
        mutable autoPtr<latticeStencil> stencil_;

        //- Off a lattice, the matrix's rows (null: not built, or a lattice)
        mutable autoPtr<rowStencil> rows_;

        //- smoothAll on the rows (rows_ closed): the fields interleaved
        labelList smoothRows
        (
            UPtrList<volScalarField>& psis,
            const scalarList& w,
            const scalarField& r
        ) const;

        //- True if nf fields are smoothed by smoothRows
        bool onRows(const label nf) const;

        //- The fields interleaved: field j of cell i at i*nf + j
        tmp<scalarField> interleaved
        (
            const UPtrList<volScalarField>& psis
        ) const;

        //- A smoothed field's end: the limiter (field j = 0's moved mass
        //  kept for the summary) and its boundary values
        void finishField
        (
            volScalarField& psi,
            const bool nonNegative,
            const label j
        ) const;

        //- The stencil each stage runs on (collective): a fused lattice
        //  or rows stage where one applies on every rank
        bool fused() const;

        //- Matrix products of the last smooth() (0 before the first)
        mutable label nStagesUsed_;

        //- a = tau lambdaMax/2 of the last smooth()
        mutable scalar aUsed_;

        //- Mass moved by the limiter in the last smooth() from its first
        //  field (alpha in coarseGraining), relative to the field's total
        mutable scalar limited_;


    // Private Member Functions

        //- Conservative positivity limiter; returns the moved mass
        //  relative to the field's total
        scalar limitPositive(volScalarField& psi) const;

        //- Detect the matrix's lattice stencil once (stencil auto)
        void buildStencil(const fvScalarMatrix& L) const;

        //- Stage k of the recurrence for every field: psis hold T(k) and
        //  get T(k+1), prev T(k-1) and gets T(k), result adds wk T(k+1);
        //  lap is zero on entry and on return
        void stage
        (
            const fvScalarMatrix& L,
            UPtrList<volScalarField>& psis,
            PtrList<scalarField>& prev,
            PtrList<scalarField>& lap,
            PtrList<scalarField>& result,
            const scalarField& r,
            const label k,
            const scalar wk
        ) const;

        //- The Laplacian matrix (cached per diffusivity)
        const fvScalarMatrix& laplacianMatrix
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            tmp<fvScalarMatrix>& storage
        ) const;


public:

    //- Runtime type information
    TypeName("chebyshev");


    // Constructors

        //- Construct from dictionary and mesh
        chebyshev(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~chebyshev() = default;


    // Member Functions

        //- The rescaled weights w0 ... wK of exp(a(z - 1)) in Chebyshev
        //  polynomials Tk(z), K the first order whose tail is below tol
        static scalarList weights(const scalar a, const scalar tol);

        //- tau lambdaMax/2 for this diffusivity (the Laplacian matrix
        //  assembled, or taken from the cache)
        scalar spectralWidth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- Matrix products smooth() takes for a = tau lambdaMax/2
        label stages(const scalar a) const
        {
            return weights(a, tolerance_).size() - 1;
        }

        //- Seconds one stage of smoothAll takes for these fields (one
        //  matrix product and update of each, on copies; the slowest
        //  rank's): what auto compares with an implicit solve
        scalar stageSeconds
        (
            UPtrList<volScalarField>& psis,
            const surfaceScalarField& gammaf
        ) const;

        //- Matrix products of the last smooth()
        virtual label nSteps() const;

        //- Forget the cached operator and its stencil
        virtual void clearCache() const;

        //- Diffuse psi over tau; returns 0 (no linear solves)
        virtual label smooth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- Diffuse several fields together: each stage is one face loop
        //  (addressing and coefficient read once for all fields) and one
        //  cell loop; returns zeros (no linear solves)
        virtual labelList smoothAll
        (
            UPtrList<volScalarField>& psis,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- What the last smooth() did (stages, a, the limiter's moved
        //  mass of the first field)
        virtual void describe(dictionary& dict) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace smoothingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
