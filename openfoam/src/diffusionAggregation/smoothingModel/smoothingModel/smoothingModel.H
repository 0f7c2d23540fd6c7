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
    Foam::smoothingModel

Description
    Base class of the smoothing models: integrate the diffusion equation
    d(psi)/dt = div(gamma grad(psi)) over a pseudo-time tau, with zero flux
    through walls and open boundaries (cyclic, processor and empty patches
    are handled by OpenFOAM).  With gamma*tau = b^2/4 the result is the
    Gaussian smoothing of bandwidth b (variance b^2/2 per direction).

    Every model conserves sum(psi V) to round-off whatever the linear
    solver tolerance: after each solve the residual r (whose sum is exactly
    the conservation error) is returned to the cells as r/(V/dt).

Usage
    In system/diffusionAggregateDict:
    \verbatim
    smoothing       auto;               // auto | none | implicitEuler |
                                        // crankNicolson | explicitEuler |
                                        // richardson | chebyshev
    implicitEulerCoeffs { nSteps 8; }
    laplacian       "Gauss linear uncorrected";
    solver
    {
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-12;
        relTol          0;
    }
    \endverbatim

    Keys:
    \table
        Property     | Description                          | Default
        smoothing    | model name                           | auto
        laplacian    | Laplacian scheme (Gauss interp snGrad) | Gauss linear uncorrected
        solver       | linear-solver dictionary (fvSolution syntax) | PCG/DIC 1e-12
        reuseMatrix  | assemble the operator once per diffusivity | true
        log          | print every linear solve's residuals    | true
    \endtable

SourceFiles
    smoothingModel.C
    smoothingModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModel_H
#define smoothingModel_H

#include "fvMesh.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "fvMatrices.H"
#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "latticeStencil.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                       Class smoothingModel Declaration
\*---------------------------------------------------------------------------*/

class smoothingModel
{
protected:

    // Protected Data

        //- The mesh
        const fvMesh& mesh_;

        //- Model coefficients (<type>Coeffs)
        dictionary coeffs_;

        //- Laplacian scheme specification
        string laplacian_;

        //- Linear solver controls
        dictionary solverDict_;

        //- Print the linear solver's performance line for every solve
        bool log_;

        //- Assemble the implicit operator once and reuse it for every step
        //  and component (only when the scheme has no explicit correction)
        bool reuseMatrix_;

        //- The cached operators (one per step size and theta), and the
        //  field they were built on
        mutable PtrList<fvScalarMatrix> matrices_;
        mutable DynamicList<scalar> matrixRDeltaT_;
        mutable DynamicList<scalar> matrixTheta_;
        mutable const volScalarField* matrixPsi_;

        //- The Laplacian scheme has no explicit correction (uncorrected or
        //  orthogonal snGrad): its matrix does not depend on the field
        bool linearMatrix_;

        //- spectralBound of the Laplacian (-1: not computed since the
        //  last clearCache())
        mutable scalar lambdaMax_;


    // Protected Member Functions

        //- Implicit Laplacian of psi with face diffusivity gammaf
        tmp<fvScalarMatrix> fvmLaplacian
        (
            const surfaceScalarField& gammaf,
            volScalarField& psi
        ) const;

        //- Explicit Laplacian of psi with face diffusivity gammaf
        tmp<volScalarField> fvcLaplacian
        (
            const surfaceScalarField& gammaf,
            const volScalarField& psi
        ) const;

        //- Solve eqn, the theta-scheme step
        //      rDeltaT*(psi - psi0) = theta*lap(psi) + (1 - theta)*lap(psi0)
        //  given rhs = rDeltaT*psi0 + (1 - theta)*lap(psi0), and restore
        //  exact conservation: the step's residual, evaluated explicitly,
        //  sums to the mass error and is returned to the cells.
        //  Returns the linear-solver iterations.
        label solveConservative
        (
            fvScalarMatrix& eqn,
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalarField& rhs,
            const scalar rDeltaT,
            const scalar theta,
            const dictionary* controls = nullptr
        ) const;

        //- Add scale*(M psi) in flux form, M a Laplacian-type matrix (its
        //  diagonal the negated sum of its off-diagonals, plus any part
        //  proportional to the cell volume, which is left out): each face
        //  adds coefficient*(difference), so the sum over cells is zero to
        //  round-off and smooth fields lose no digits to cancellation.
        //  Coupled patches need psi's boundary values up to date.
        void addFluxForm
        (
            const fvScalarMatrix& M,
            const volScalarField& psi,
            scalarField& y,
            const scalar scale
        ) const;

        //- The same for several fields at once: each face's addressing and
        //  coefficient is read once for all of them (fields on the same
        //  mesh with the same patch types as the one M was built on)
        //  With a valid lattice stencil its internal faces are stepped by
        //  the stencil (no index arrays), the patches as before.
        void addFluxForm
        (
            const fvScalarMatrix& M,
            const UPtrList<volScalarField>& psis,
            UPtrList<scalarField>& ys,
            const scalar scale,
            const latticeStencil* stencil = nullptr
        ) const;

        //- Add scale*(the boundary faces' part of M psi) for each field:
        //  coupled patches ic x - bc x_neighbour (their boundary values up
        //  to date), others ic x - bc (what addFluxForm adds after the
        //  internal faces)
        void addBoundaryTerms
        (
            const fvScalarMatrix& M,
            const UPtrList<volScalarField>& psis,
            const List<scalar*>& y,
            const scalar scale
        ) const;

        //- The same for one field, scale 1
        void addBoundaryTerms
        (
            const fvScalarMatrix& M,
            const volScalarField& psi,
            scalarField& y
        ) const;

        //- True if the Laplacian scheme has no explicit (non-orthogonal)
        //  correction, so its matrix does not depend on the field
        bool matrixIsLinear() const;

        //- The implicit operator rDeltaT*V - laplacian, cached when
        //  reuseMatrix and the scheme allow (call clearCache() when gammaf
        //  or rDeltaT change)
        fvScalarMatrix& implicitOperator
        (
            const surfaceScalarField& gammaf,
            volScalarField& psi,
            const dimensionedScalar& rDeltaT,
            const scalar theta,
            tmp<fvScalarMatrix>& storage
        ) const;

        //- n theta-scheme steps of tau/n (theta = 1: implicit Euler,
        //  0.5: Crank-Nicolson); returns the iterations.  controls, if
        //  given, replace the solver dictionary; nTake >= 0 stops after
        //  that many of the n steps (auto's trial solve)
        label thetaSteps
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau,
            const label n,
            const scalar theta,
            const dictionary* controls = nullptr,
            const label nTake = -1
        ) const;

        //- Read nSteps from the coefficients (default dflt); fatal below
        //  nMin or, with even, when odd
        label readSteps(const label dflt, const label nMin, const bool even)
            const;

        //- Largest explicit step that keeps psi non-negative:
        //  min over cells of V/sum(face coefficients)
        scalar explicitStepLimit
        (
            const surfaceScalarField& gammaf,
            volScalarField& psi
        ) const;

        //- Per cell, the sum of the magnitudes of the Laplacian matrix L's
        //  face coefficients (coupled patches included)
        scalarField faceCoeffSum
        (
            const fvScalarMatrix& L,
            const volScalarField& psi
        ) const;

        //- Power iterations of |V^-1 L| behind spectralBound: at most
        //  nBoundIterations, until one lowers the bound by less than
        //  boundTolerance (relative)
        static const label nBoundIterations = 20;
        static constexpr scalar boundTolerance = 1e-3;

        //- A rigorous upper bound of the spectral radius of V^-1 L (over
        //  all ranks): the smallest of the Collatz-Wielandt bounds of
        //  |V^-1 L| along power iterations from V^-1/2,
        //  whose first is the symmetric form's Gershgorin bound, and the
        //  rows' Gershgorin bound.  L is the Laplacian of the current
        //  diffusivity: the bound is kept until clearCache()
        scalar spectralBound
        (
            const fvScalarMatrix& L,
            const volScalarField& psi
        ) const;


public:

    //- Runtime type information
    TypeName("smoothingModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            smoothingModel,
            dictionary,
            (
                const dictionary& dict,
                const fvMesh& mesh
            ),
            (dict, mesh)
        );


    // Constructors

        //- Construct from the aggregation dictionary and the mesh
        smoothingModel
        (
            const word& type,
            const dictionary& dict,
            const fvMesh& mesh
        );

        //- No copy construct
        smoothingModel(const smoothingModel&) = delete;

        //- No copy assignment
        void operator=(const smoothingModel&) = delete;


    // Selectors

        //- Select from the keyword \c smoothing
        static autoPtr<smoothingModel> New
        (
            const dictionary& dict,
            const fvMesh& mesh
        );

        //- The keys the smoothing models read from the aggregation
        //  dictionary: smoothing, laplacian, log, reuseMatrix, solver and <model>Coeffs of every model
        static wordList dictKeys();


    //- Destructor
    virtual ~smoothingModel() = default;


    // Member Functions

        //- Number of pseudo-time steps (0 if not applicable)
        virtual label nSteps() const = 0;

        //- True if the discrete scheme maps non-negative fields to
        //  non-negative fields (negatives can then only come from the
        //  linear-solver tolerance)
        virtual bool monotone() const { return false; }

        //- Diffuse several fields with the same diffusivity over tau;
        //  returns each one's linear-solver iterations.  By default one
        //  field after the other; the explicit integrators step them
        //  together (one face loop per stage for all)
        virtual labelList smoothAll
        (
            UPtrList<volScalarField>& psis,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;

        //- What the last smooth() chose and did (stages, reasons), for
        //  the run summary; nothing by default
        virtual void describe(dictionary&) const {}

        //- Forget the cached operator (the diffusivity changed)
        virtual void clearCache() const
        {
            matrices_.clear();
            matrixRDeltaT_.clear();
            matrixTheta_.clear();
            matrixPsi_ = nullptr;
            lambdaMax_ = -1;
        }

        //- Diffuse psi over the pseudo-time tau with face diffusivity
        //  gammaf; returns the linear-solver iterations spent
        virtual label smooth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const = 0;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
