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
    Foam::functionObjects::cloudCoarseGraining

Group
    grpLagrangianFunctionObjects

Description
    Diffusion-based aggregation of a running solver's cloud (stock DPMFoam,
    MPPICFoam, icoUncoupledKinematicParcelFoam ...): the cloud is taken from
    the object registry with each parcel's host cell, position, d, U and
    nParticle, aggregated by coarseGraining exactly as diffusionAggregate does
    (same dictionary keys), and alpha.<cloud> and U.<cloud> are written beside
    the solver's fields, with a JSON summary in
    postProcessing/<name>/<time>/summary.json.  The solver's own fields are
    only read.

    Parcel types: basicKinematicParcel, basicKinematicCollidingParcel
    (DPMFoam) and basicKinematicMPPICParcel (MPPICFoam).  A solver's cloud
    holds no per-parcel fluid force, so F is not an output here.

Usage
    In system/controlDict:
    \verbatim
    functions
    {
        coarseGraining1
        {
            type            coarseGraining;
            libs            ("libdiffusionAggregation.so");
            writeControl    writeTime;    // or timeStep; writeInterval N;
            cloud           kinematicCloud;
            outputs         (alpha U);    // default (alpha U)
            bandwidth       3;
            seeding         centroid;
            smoothing       implicitEuler;
            // ... any other key of diffusionAggregateDict
        }
    }
    \endverbatim

    \table
        Property     | Description                          | Required | Default
        type         | type name: coarseGraining            | yes |
        cloud        | the cloud's name in the registry     | no  | particles
        outputs      | alpha and/or U                       | no  | (alpha U)
    \endtable
    and the keys of coarseGraining (bandwidth, seeding, smoothing ...).

See also
    Foam::coarseGraining
    Foam::functionObjects::fvMeshFunctionObject

SourceFiles
    cloudCoarseGraining.C

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_cloudCoarseGraining_H
#define functionObjects_cloudCoarseGraining_H

#include "fvMeshFunctionObject.H"
#include "coarseGraining.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{

/*---------------------------------------------------------------------------*\
                    Class cloudCoarseGraining Declaration
\*---------------------------------------------------------------------------*/

class cloudCoarseGraining
:
    public fvMeshFunctionObject
{
    // Private Data

        //- The aggregation
        autoPtr<Foam::coarseGraining> aggregator_;


public:

    //- Runtime type information
    TypeName("coarseGraining");


    // Constructors

        //- Construct from Time and dictionary
        cloudCoarseGraining
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );

        //- No copy construct
        cloudCoarseGraining(const cloudCoarseGraining&) = delete;

        //- No copy assignment
        void operator=(const cloudCoarseGraining&) = delete;


    //- Destructor
    virtual ~cloudCoarseGraining() = default;


    // Member Functions

        //- Read the aggregation keys
        virtual bool read(const dictionary& dict);

        //- Nothing to do between writes
        virtual bool execute();

        //- Aggregate the cloud and write the fields
        virtual bool write();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace functionObjects
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
