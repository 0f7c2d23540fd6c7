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
    (same dictionary keys), and alpha.<cloud>, U.<cloud> and F.<cloud> are
    written beside the solver's fields, with a JSON summary in
    postProcessing/<name>/<time>/summary.json.  The solver's own fields are
    only read.

    F.<cloud> [N/m^3] is the force per unit volume the parcels exert on the
    fluid, smoothed with the same diffusivity as alpha and U: the cloud's
    momentum source UTrans (the momentum the parcels gave each cell's fluid
    over the last time step, kg m/s) over V*deltaT, i.e. the explicit part
    of KinematicCloud::SU, with its sign (positive along the force on the
    fluid; a settling parcel drags the fluid down).  UTrans is already a
    per-cell (PCM) deposit, so it is smoothed but not re-seeded: the seeding
    model applies to alpha and U only.  With "U semiImplicit" (the DPMFoam
    and MPPICFoam tutorials) the solver adds to it the implicit part
    -UCoeff/(V deltaT) (U_new - U), which depends on the fluid velocity it
    is solving for; F does not contain it (it vanishes as the coupling
    converges, and the explicit part is what the parcels saw).  A cloud with
    "coupled false" exerts no force: F is not written by default, and an
    explicit outputs entry with F is an error.  deltaT is the step the
    cloud was evolved over (the function object runs before the next
    step's time step is set).

    Parcel types: basicKinematicParcel, basicKinematicCollidingParcel
    (DPMFoam) and basicKinematicMPPICParcel (MPPICFoam).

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
            outputs         (alpha U F);  // default (alpha U F), F only if
                                          // the cloud is coupled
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
        outputs      | any of alpha, U, F                   | no  | (alpha U F)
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

        //- No outputs given: F only when the cloud is coupled
        bool autoF_;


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
