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
    Foam::particleSampling

Description
    Eulerian-to-Lagrangian interpolation by diffusion (method note, 2.3):
    a temporary copy of each requested cell field is diffused to the same
    bandwidth with the same smoothing model as the aggregation, then sampled
    at every particle with an OpenFOAM interpolation scheme (\c cell: the
    host-cell value, "direct mapping"; \c cellPoint: neighbour-weighted).
    The original field is never modified.

    With \c cell sampling the two transfers are exact adjoints (implicit
    Euler smoothing is self-adjoint in the volume-weighted inner product):
        sum_p f_p . u(x_p) = sum_c F_c . u_c V_c   (F = aggregated -f)
    which the run summary checks for every sampled vector field when F is
    aggregated in the same run.

    Values are written next to the cloud as <time>/lagrangian/<cloud>/<field>@p,
    in the input order and format of the cloud's x file, by the master
    (each particle's value comes from the rank that owns it).  Particles
    dropped as outside the mesh get 0.

Usage
    \verbatim
    interpolation
    {
        fields      (U.air alpha.air alpha.particles);  // scalar or vector
        scheme      cellPoint;      // cell | cellPoint | any OpenFOAM scheme
        smooth      true;           // diffuse the copy first (default true)
    }
    \endverbatim

SourceFiles
    particleSampling.C

\*---------------------------------------------------------------------------*/

#ifndef particleSampling_H
#define particleSampling_H

#include "coarseGraining.H"
#include "particleCloud.H"
#include "runSummary.H"
#include "HashPtrTable.H"
#include "outputTransaction.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                      Class particleSampling Declaration
\*---------------------------------------------------------------------------*/

class particleSampling
{
    // Private Data

        //- The mesh
        const fvMesh& mesh_;

        //- Fields to sample
        wordList fields_;

        //- Interpolation scheme
        word scheme_;

        //- Diffuse before sampling
        bool smooth_;

        //- Sampled values (global, input order; master only)
        HashPtrTable<scalarField> scalarValues_;
        HashPtrTable<vectorField> vectorValues_;


    // Private Member Functions

        //- Sample one field type; false if the field is not of this type
        template<class Type>
        bool sampleType
        (
            const word& fieldName,
            const coarseGraining& aggregator,
            const particleCloud& cloud,
            const surfaceScalarField& Df,
            dictionary& summary,
            HashPtrTable<Field<Type>>& values
        );

        //- Gather owned values into the input order on the master
        template<class Type>
        tmp<Field<Type>> gather
        (
            const particleCloud& cloud,
            const Field<Type>& owned
        ) const;

        //- Stage one per-particle field (master) in the transaction
        template<class Type>
        void writeField
        (
            const particleCloud& cloud,
            const word& fieldName,
            const Field<Type>& values,
            outputTransaction& output
        ) const;


public:

    //- Runtime type information
    ClassName("particleSampling");


    // Constructors

        //- Construct from the aggregation dictionary (sub-dictionary
        //  interpolation, optional); validates the scheme
        particleSampling(const fvMesh& mesh, const dictionary& dict);

        //- No copy construct
        particleSampling(const particleSampling&) = delete;

        //- No copy assignment
        void operator=(const particleSampling&) = delete;


    // Member Functions

        //- Any field requested?
        bool active() const { return fields_.size() > 0; }

        //- The requested fields
        const wordList& fields() const { return fields_; }

        //- Check that every requested field exists at the current time as
        //  a volScalarField or volVectorField (or is computed by the
        //  aggregator); fatal error otherwise.  Call before writing anything.
        void check(const coarseGraining& aggregator) const;

        //- Sample every requested field at the cloud's particles
        void sample
        (
            const coarseGraining& aggregator,
            const particleCloud& cloud,
            runSummary& summary
        );

        //- Stage the sampled values, published next to the cloud
        void write(const particleCloud& cloud, outputTransaction& output) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
