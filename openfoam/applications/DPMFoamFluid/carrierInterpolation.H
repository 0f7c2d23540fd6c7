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
    Foam::carrierInterpolation

Description
    The interpolation half of the coupling in diffusionDPMFoam: before the
    cloud evolves, the carrier fields its parcels and force models sample
    are replaced, in place, by copies smoothed with the aggregation's own
    coarseGraining (same model, same bandwidth, same face diffusivity Df of
    the step); after evolve() the originals are put back bit for bit, so the
    fluid solves for its own fields.

    The carrier velocity U is smoothed as the consistent pair
        weighted:  u~ = S(alpha U)/S(alpha)   (alpha the carrier fraction)
        plain:     u~ = S(U)
    and every other listed field f as S(f).  The drag's voidage is not listed
    by default: the fluid's alpha is already the particles' volume fraction
    smoothed at the bandwidth (the aggregation), so the drag and the fluid
    see it at one scale; listing alpha smooths it a second time (bandwidth
    sqrt(2) b), which lowers the drag in dense regions (Case 4: more of the
    bed rests on the inlet).  With plain velocity, a linear
    smoother and host-cell (\c cell) sampling the power the parcels receive
    from the coupled forces equals the power the fluid gives up (the
    adjoint identity of particleSampling), which the solver logs each step.

    Boundary values of a smoothed field follow its boundary conditions
    (processor patches: the neighbour's smoothed values); they are restored
    with the internal values.

Usage
    constant/diffusionAggregateDict:
    \verbatim
    interpolation
    {
        fields      (U.air);            // default: the cloud's U; add alpha.air
                                        // for the drag to read S(alpha.air);
                                        // valid: U, alpha, rho, mu of the
                                        // carrier (what the cloud samples)
        smooth      true;               // default true; false: the raw fields
        velocity    weighted;           // weighted | plain
    }
    \endverbatim

    The sampling scheme of each field is the cloud's own
    (interpolationSchemes in constant/<cloud>Properties).  With
    smoothing none the sub-dictionary is ignored (stock DPMFoam).

SourceFiles
    carrierInterpolation.C

\*---------------------------------------------------------------------------*/

#ifndef carrierInterpolation_H
#define carrierInterpolation_H

#include "coarseGraining.H"
#include "volFields.H"
#include "surfaceFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                    Class carrierInterpolation Declaration
\*---------------------------------------------------------------------------*/

class carrierInterpolation
{
    // Private Data

        //- The aggregation whose smoother is used
        const coarseGraining& aggregation_;

        //- The carrier velocity and volume fraction
        volVectorField& U_;
        const volScalarField& alpha_;

        //- Smooth before the cloud evolves
        bool active_;

        //- Velocity as S(alpha U)/S(alpha) (else S(U))
        bool weighted_;

        //- Fields replaced while the cloud evolves
        wordList fields_;

        //- Originals (internal values, then each patch's) while replaced
        List<List<scalarField>> savedScalar_;
        List<List<vectorField>> savedVector_;

        //- The velocity the parcels sampled (cell values)
        vectorField sampledU_;


    // Private Member Functions

        //- Keep the values of a field (internal, then patches)
        template<class Type>
        static List<Field<Type>> save
        (
            const GeometricField<Type, fvPatchField, volMesh>& fld
        );

        //- Put back values kept by save()
        template<class Type>
        static void put
        (
            GeometricField<Type, fvPatchField, volMesh>& fld,
            const List<Field<Type>>& values
        );


public:

    // Static Member Functions

        //- The key it reads from the aggregation dictionary (accepted
        //  beside coarseGraining's own)
        static wordList dictKeys()
        {
            return wordList({"interpolation"});
        }


    // Constructors

        //- Construct from the sub-dictionary interpolation of dict (the
        //  file's dictionary); validates every key and field
        carrierInterpolation
        (
            const dictionary& dict,
            const coarseGraining& aggregation,
            volVectorField& U,
            const volScalarField& alpha
        );

        //- No copy construct
        carrierInterpolation(const carrierInterpolation&) = delete;

        //- No copy assignment
        void operator=(const carrierInterpolation&) = delete;


    // Member Functions

        //- Smoothing before evolve() requested
        bool active() const { return active_; }

        //- Velocity weighted by the carrier fraction
        bool weighted() const { return weighted_; }

        //- The replaced fields
        const wordList& fields() const { return fields_; }

        //- Replace the fields by their smoothed copies (face diffusivity
        //  Df); returns the linear-solver iterations
        label smooth(const surfaceScalarField& Df);

        //- Put the originals back
        void restore();

        //- Cell values of the velocity the parcels sampled in the last
        //  evolve(): the smoothed copy, or U itself
        const vectorField& sampledU() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
