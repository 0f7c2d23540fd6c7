/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

\*---------------------------------------------------------------------------*/

#include "cloudCoarseGraining.H"
#include "basicKinematicParcel.H"
#include "basicKinematicCollidingParcel.H"
#include "basicKinematicMPPICParcel.H"
#include "Cloud.H"
#include "KinematicCloud.H"
#include "runSummary.H"
#include "outputTransaction.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(cloudCoarseGraining, 0);

    addToRunTimeSelectionTable
    (
        functionObject,
        cloudCoarseGraining,
        dictionary
    );
}
}


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

// The owned parcels of a kinematic cloud of parcel type ParcelType, if it
// is one, and its momentum source (null if the cloud is not coupled)
template<class ParcelType>
static bool collect
(
    const cloud& c,
    labelList& cells,
    vectorField& positions,
    scalarField& d,
    vectorField& U,
    scalarField& nParticle,
    const DimensionedField<vector, volMesh>*& UTrans
)
{
    const auto* parcels =
        dynamic_cast<const KinematicCloud<Cloud<ParcelType>>*>(&c);
    if (!parcels)
    {
        return false;
    }
    const label n = parcels->size();
    cells.setSize(n);
    positions.setSize(n);
    d.setSize(n);
    U.setSize(n);
    nParticle.setSize(n);
    label i = 0;
    for (const ParcelType& p : *parcels)
    {
        cells[i] = p.cell();
        positions[i] = p.position();
        d[i] = p.d();
        U[i] = p.U();
        nParticle[i] = p.nParticle();
        ++i;
    }
    UTrans = parcels->solution().coupled() ? &parcels->UTrans() : nullptr;
    return true;
}

} // End namespace Foam


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::cloudCoarseGraining::cloudCoarseGraining
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    autoF_(true)
{
    // A solver killed while publishing this object's outputs: finish it
    outputTransaction::recover(runTime, name);
    read(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::cloudCoarseGraining::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);

    // Default outputs: alpha and U, and F when the cloud is coupled (known
    // once the cloud is found)
    dictionary keys(dict);
    autoF_ = !keys.found("outputs");
    if (autoF_)
    {
        keys.add("outputs", wordList({"alpha", "U", "F"}));
    }

    Info<< type() << " " << name() << ":" << nl;
    aggregator_.reset
    (
        new Foam::coarseGraining
        (
            mesh_,
            keys,
            dictionaryKeys::functionObjectKeys()
        )
    );
    Info<< endl;

    // The cloud is constructed before the function objects (at the first
    // time step): a wrong name fails now, not at the first write time
    const word& cloudName = aggregator_->cloudName();
    if (!mesh_.foundObject<cloud>(cloudName))
    {
        FatalIOErrorInFunction(dict)
            << "No cloud " << cloudName << " in the registry of "
            << mesh_.name() << "; clouds: " << mesh_.sortedNames<cloud>()
            << exit(FatalIOError);
    }

    return true;
}


bool Foam::functionObjects::cloudCoarseGraining::execute()
{
    return true;
}


bool Foam::functionObjects::cloudCoarseGraining::write()
{
    const word& cloudName = aggregator_->cloudName();
    const cloud* c = mesh_.findObject<cloud>(cloudName);
    if (!c)
    {
        FatalErrorInFunction
            << "No cloud " << cloudName << " in the registry of "
            << mesh_.name() << "; clouds: " << mesh_.sortedNames<cloud>()
            << exit(FatalError);
    }

    labelList cells;
    vectorField positions;
    scalarField d;
    vectorField U;
    scalarField nParticle;
    const DimensionedField<vector, volMesh>* UTrans = nullptr;
    if
    (
        !collect<basicKinematicCollidingParcel>
        (
            *c, cells, positions, d, U, nParticle, UTrans
        )
     && !collect<basicKinematicMPPICParcel>
        (
            *c, cells, positions, d, U, nParticle, UTrans
        )
     && !collect<basicKinematicParcel>
        (
            *c, cells, positions, d, U, nParticle, UTrans
        )
    )
    {
        FatalErrorInFunction
            << "Cloud " << cloudName << " (" << c->type() << ") is not a"
            << " kinematic cloud of basicKinematicParcel,"
            << " basicKinematicCollidingParcel or basicKinematicMPPICParcel"
            << exit(FatalError);
    }

    const bool doF = aggregator_->needF() && (UTrans || !autoF_);
    if (doF && !UTrans)
    {
        FatalErrorInFunction
            << "outputs asks for F but the cloud " << cloudName << " is not"
            << " coupled (solution { coupled false; } in constant/"
            << cloudName << "Properties): it exerts no force on the fluid"
            << exit(FatalError);
    }

    clockTime clock;
    runSummary summary;
    summary.addHeader
    (
        mesh_,
        cloudName,
        aggregator_->seeding().type(),
        aggregator_->smoothing().type()
    );
    dictionary particles;
    particles.add("total", returnReduce(cells.size(), sumOp<label>()));
    particles.add("search", word("cloud"));
    particles.add("format", word("registry"));
    summary.add("particles", particles);

    aggregator_->seedVolume(cells, positions, d, nParticle);
    if (aggregator_->needU())
    {
        aggregator_->seedMomentum(cells, positions, d, U, nParticle);
    }
    if (doF)
    {
        // The force the parcels exerted on the fluid over the last step
        // [N per cell]: the momentum they gave it over the time step, as in
        // the explicit part of KinematicCloud::SU
        aggregator_->seedCellForce(UTrans->field()/time_.deltaTValue());
    }
    aggregator_->finish(cells, d, summary);
    summary.subDictOrAdd("timing").add("total", clock.elapsedTime());
    summary.add("peakMemoryMB", runSummary::peakMemoryPerRank());

    // The fields and the summary published as one set
    outputTransaction output(time_, name());
    aggregator_->write(output);
    if (Pstream::master())
    {
        output.stage
        (
            time_.globalPath()/"postProcessing"/name()/time_.timeName()
           /"summary.json",
            summary.json()
        );
    }
    output.commit();

    Info<< type() << " " << name() << ": " << aggregator_->alphaName()
        << " of " << returnReduce(cells.size(), sumOp<label>())
        << " parcels written" << endl;

    return true;
}


// ************************************************************************* //
