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
    Foam::coarseGraining

Description
    Diffusion-based coarse graining (Sun & Xiao 2015) of a particle cloud:
    seed (firstMoment by default), then smooth each field (auto: chebyshev by
    default) by solving
    d(phi)/dt = div(D grad(phi)) to the pseudo-time tau = 1 with
    D = b^2/4 (D*tau = b^2/4, i.e. Gaussian smoothing of variance b^2/2;
    the method note's Eq. (15), D = 1/(9 d_p^2), is dimensionally inverted
    and not used).

    Fields (only those requested are computed):
      - alpha.<cloud>  solid volume fraction eps_s
      - U.<cloud>      smoothed (eps_s u_p) / smoothed eps_s where
                       eps_s > alphaMin, zero elsewhere
      - F.<cloud>      force per unit volume on the fluid, -sum(f_p)/V smoothed

    This is the class a solver links: construct once from the dictionary,
    then call aggregate() every coupling step with the owned particles.

Usage
    system/diffusionAggregateDict:
    \verbatim
    cloud            particles;     // <time>/lagrangian/<cloud>/
    cloudFormat      auto;          // auto | x (diffagg's x, d, U, f files)
                                    // | openfoam (a solver's Cloud: host
                                    // cells, nParticle); auto: x if there
                                    // is one, else openfoam
    outputs          (alpha U F);   // any subset; default: alpha, and U, F
                                    // when the cloud has U, f
    outsideParticles error;         // error | drop
    cellSearch       auto;          // auto (lattice arithmetic on box-cell
                                    // meshes, else octree) | octree
    bandwidth        6;             // b: times d_p (relative), m (absolute)
    bandwidthMode    relative;      // relative | absolute
    diameter         mean;          // mean | max: the d_p of relative mode
    perCellBandwidth false;         // relative: D per cell from local d_p
    alphaMin         1e-12;         // U.<cloud> defined where eps_s > alphaMin
    packingLimit     0.64;          // reported: volume of eps_s above it
    seeding          firstMoment;   // centroid (PCM) | firstMoment | gaussianKernel
    smoothing        auto;          // auto|chebyshev|richardson|implicitEuler|
                                    // crankNicolson|explicitEuler|none
    autoCoeffs       { tolerance 1e-3; maxStages 400; }
    laplacian        "Gauss linear uncorrected";
    solver           { solver PCG; preconditioner DIC; tolerance 1e-12; relTol 0; }
                                    // (auto's implicit fallback: 1e-6)
    \endverbatim

SourceFiles
    coarseGraining.C
    coarseGrainingSeed.C
    coarseGrainingFinish.C

\*---------------------------------------------------------------------------*/

#ifndef coarseGraining_H
#define coarseGraining_H

#include "fvMesh.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "seedingModel.H"
#include "smoothingModel.H"
#include "runSummary.H"
#include "bandwidth.H"
#include "clockTime.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class particleCloud;
class outputTransaction;

/*---------------------------------------------------------------------------*\
                       Class coarseGraining Declaration
\*---------------------------------------------------------------------------*/

class coarseGraining
{
    // Private Data

        //- The mesh
        const fvMesh& mesh_;

        //- Cloud name
        word cloudName_;

        //- Cloud format: auto | x | openfoam
        word cloudFormat_;

        //- Requested outputs
        bool doAlpha_;
        bool doU_;
        bool doF_;

        //- Outputs not given: U and F follow the cloud's U and f files
        bool autoOutputs_;

        //- Drop particles outside the mesh (else fatal)
        bool dropOutside_;

        //- Particle location by the octree only (cellSearch octree)
        bool octreeOnly_;

        //- The bandwidth and its diffusivity
        bandwidth bandwidth_;

        //- Threshold of eps_s for U
        scalar alphaMin_;

        //- Packing limit (reported)
        scalar packingLimit_;

        //- Models
        autoPtr<seedingModel> seeding_;
        autoPtr<smoothingModel> smoothing_;

        //- Results
        autoPtr<volScalarField> alphaPtr_;
        autoPtr<volVectorField> UPtr_;
        autoPtr<volVectorField> FPtr_;

        //- Face diffusivity of the last aggregation
        autoPtr<surfaceScalarField> DfPtr_;

        //- The cell diffusivity the smoothing's cached operators are for
        mutable scalarField lastD_;

        //- Work fields with zero-flux boundaries (one per field smoothed
        //  together)
        mutable PtrList<volScalarField> work_;

        //- The aggregation in progress: the particles' deposit weights
        //  (computed by seedVolume, reused by seedMomentum and seedForce;
        //  empty if the seeding model has none)
        seedingModel::stencil stencil_;
        bool haveStencil_;

        //- The aggregation in progress: the seeded densities (before
        //  smoothing), which of U and F were seeded, and the sums of what
        //  was seeded (the smoothed fields' conservation references)
        scalarField alphaSeed_;
        vectorField momentumSeed_;
        vectorField forceSeed_;
        bool seededU_;
        bool seededF_;
        scalar volumeSum_;
        vector momentumSum_;
        scalar momentumScale_;
        vector forceSum_;
        scalar forceScale_;
        scalar seedTime_;


    // Private Member Functions

        //- The i-th work field
        volScalarField& work(const label i) const;

        //- Smooth these internal fields together (one integrator call:
        //  the explicit integrators step all of them in one pass);
        //  returns each one's linear-solver iterations
        labelList smoothTogether
        (
            UPtrList<scalarField>& fields,
            const surfaceScalarField& Df
        ) const;

        //- The amount of component c of a chunk's particles (values: the
        //  chunk of the vector field, start: its first particle)
        typedef std::function
        <
            particleAmount(const UList<vector>&, const label, const direction)
        > componentAmount;

        //- The size of particle i of a chunk (for an error scale)
        typedef std::function
        <
            scalar(const UList<vector>&, const label, const label)
        > particleScale;

        //- Seed the three components of a per-particle vector quantity
        //  given chunk by chunk: seeded (densities), total (compensated
        //  sum of the amounts, all ranks), scale (sum of the sizes)
        void seedComponents
        (
            const labelUList& cells,
            const UList<point>& positions,
            const vectorChunks& source,
            const componentAmount& amount,
            const particleScale& size,
            vectorField& seeded,
            vector& total,
            scalar& scale
        ) const;

        //- Smooth the seeded densities together; the iterations of alpha,
        //  of U's and of F's components; clipped: the negative volume a
        //  monotone smoother's round-off left (removed conservatively)
        labelList smoothSeeds(const surfaceScalarField& Df, scalar& clipped);

        //- A zero vector field of the mesh with zero-gradient boundaries
        volVectorField* newVectorField
        (
            const word& name,
            const dimensionSet& dims
        ) const;

        //- The alpha field (if asked) and its report
        void finishAlpha
        (
            dictionary& fields,
            const label nIter,
            const scalar clipped
        );

        //- U from the smoothed momentum (the momentum of cells at or
        //  below alphaMin handed to the others) and its report
        void finishU
        (
            dictionary& fields,
            const label nIter,
            const bool anyParticles
        );

        //- F and its report
        void finishF
        (
            dictionary& fields,
            const label nIter,
            const bool anyParticles
        );

        //- What auto chose, into the summary and the log
        void reportChoices(runSummary& summary) const;

        //- What firstMoment's per-particle weights cost
        void reportSeedingWeights(runSummary& summary) const;

        //- Statistics of a smoothed scalar density into the summary
        void report
        (
            dictionary& dict,
            const scalarField& phi,
            const scalar particleSum,
            const scalar scale
        ) const;


public:

    //- Runtime type information
    ClassName("coarseGraining");


    // Constructors

        //- Construct from the mesh and the aggregation dictionary;
        //  validates every key: a key that is neither this class's, the
        //  seeding and smoothing models' nor one of otherKeys (those its
        //  caller reads, e.g. interpolation) is refused
        coarseGraining
        (
            const fvMesh& mesh,
            const dictionary& dict,
            const wordList& otherKeys = wordList()
        );

        //- The keys this class reads (with the models' dictKeys)
        static wordList dictKeys();

        //- No copy construct
        coarseGraining(const coarseGraining&) = delete;

        //- No copy assignment
        void operator=(const coarseGraining&) = delete;


    // Member Functions

        // Access

            const word& cloudName() const { return cloudName_; }
            const word& cloudFormat() const { return cloudFormat_; }
            bool needU() const { return doU_; }
            bool anyOutput() const { return doAlpha_ || doU_ || doF_; }
            bool needF() const { return doF_; }
            bool dropOutside() const { return dropOutside_; }

            //- Lattice arithmetic allowed for particle location
            bool latticeSearch() const { return !octreeOnly_; }
            const smoothingModel& smoothing() const { return smoothing_(); }
            const seedingModel& seeding() const { return seeding_(); }

            //- Output field names
            word alphaName() const { return "alpha." + cloudName_; }
            word UName() const { return "U." + cloudName_; }
            word FName() const { return "F." + cloudName_; }


        // Smoothing

            //- Face diffusivity D = b^2/4 (tau = 1) for particles with
            //  diameters d in cells 'cells' (owned particles); sets
            //  bandwidth entries in the summary
            tmp<surfaceScalarField> diffusivity
            (
                const labelUList& cells,
                const scalarField& d,
                dictionary& summary
            ) const;

            //- Smooth the internal values of a scalar field in place;
            //  returns the linear-solver iterations
            label smooth(scalarField& psi, const surfaceScalarField& Df) const;

            //- Smooth each component of a vector field in place
            label smooth(vectorField& psi, const surfaceScalarField& Df) const;


        // Aggregation in steps: seedVolume, then any of seedMomentum,
        // seedForce or seedCellForce, then finish.  Each seeding step reads
        // its particle field once (possibly in chunks) and keeps only cell
        // fields, so a caller need not hold U and f, or all of either.
        // nParticle (particles per parcel, empty: one) weights each
        // particle's volume and momentum.

            //- Start an aggregation: seed the particle volumes
            void seedVolume
            (
                const labelUList& cells,
                const UList<point>& positions,
                const scalarField& d,
                const scalarField& nParticle = scalarField::null()
            );

            //- Seed the momentum V_p u_p, the velocities given in chunks
            //  (each deposited as it comes; collective)
            void seedMomentum
            (
                const labelUList& cells,
                const UList<point>& positions,
                const scalarField& d,
                const scalarField& nParticle,
                const vectorChunks& U
            );

            //- Seed the momentum V_p u_p
            void seedMomentum
            (
                const labelUList& cells,
                const UList<point>& positions,
                const scalarField& d,
                const vectorField& U,
                const scalarField& nParticle = scalarField::null()
            );

            //- Seed the force on the fluid from the particles: -f_p, with
            //  f_p the fluid's force on each particle [N], given in chunks
            void seedForce
            (
                const labelUList& cells,
                const UList<point>& positions,
                const vectorChunks& f
            );

            //- Seed the force on the fluid from the particles' forces f
            void seedForce
            (
                const labelUList& cells,
                const UList<point>& positions,
                const vectorField& f
            );

            //- Seed the force on the fluid from a force per cell [N]
            //  already deposited (a solver's momentum source over its time
            //  step); it is divided by the cell volume, not re-seeded
            void seedCellForce(const vectorField& cellForce);

            //- Smooth what was seeded (diffusivity from the particles'
            //  cells and diameters), derive U, report into the summary
            void finish
            (
                const labelUList& cells,
                const scalarField& d,
                runSummary& summary
            );

            //- Seed and smooth the requested fields from owned particles
            void aggregate
            (
                const labelUList& cells,
                const vectorField& positions,
                const scalarField& d,
                const vectorField& U,
                const vectorField& f,
                runSummary& summary,
                const scalarField& nParticle = scalarField::null()
            );

            //- Aggregate a particle cloud, reading its U and then its f
            //  chunk by chunk, each chunk seeded as it is read
            void aggregate(particleCloud& cloud, runSummary& summary);

            const volScalarField& alpha() const { return alphaPtr_(); }
            const volVectorField& U() const { return UPtr_(); }
            const volVectorField& F() const { return FPtr_(); }
            bool hasF() const { return FPtr_.valid(); }

            //- The face diffusivity of the last aggregation
            const surfaceScalarField& Df() const { return DfPtr_(); }

            //- True if the field name is one of the requested outputs
            bool computes(const word& name) const;

            //- A field computed by the last aggregation, or nullptr
            template<class Type>
            const GeometricField<Type, fvPatchField, volMesh>*
            findField(const word& name) const;


        // Output

            //- Stage the computed fields of the current time in the
            //  transaction that publishes every output of the time
            void write(outputTransaction& output) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

template<>
inline const volScalarField* coarseGraining::findField<scalar>
(
    const word& name
) const
{
    return (alphaPtr_.valid() && name == alphaPtr_->name())
        ? alphaPtr_.get() : nullptr;
}

template<>
inline const volVectorField* coarseGraining::findField<vector>
(
    const word& name
) const
{
    if (UPtr_.valid() && name == UPtr_->name()) return UPtr_.get();
    if (FPtr_.valid() && name == FPtr_->name()) return FPtr_.get();
    return nullptr;
}


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
