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

#include "particleSampling.H"
#include "interpolation.H"
#include "zeroGradientFvPatchFields.H"
#include "IOField.H"
#include "OStringStream.H"
#include "outputTransaction.H"
#include "Pstream.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(particleSampling, 0);
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

// sum_p f_p.u_p, -sum_c F_c.u_c V_c, and sum_p |f_p||u_p| (vectors only)
static void adjointSums
(
    const vectorField& fp,
    const vectorField& up,
    const vectorField& F,
    const vectorField& uc,
    const scalarField& V,
    scalar& lhs,
    scalar& rhs,
    scalar& scale
)
{
    forAll(fp, i)
    {
        lhs += fp[i] & up[i];
        scale += mag(fp[i])*mag(up[i]);
    }
    forAll(F, celli)
    {
        rhs -= (F[celli] & uc[celli])*V[celli];
    }
}

static void adjointSums
(
    const vectorField&,
    const scalarField&,
    const vectorField&,
    const scalarField&,
    const scalarField&,
    scalar&,
    scalar&,
    scalar&
)
{}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

template<class Type>
Foam::tmp<Foam::Field<Type>> Foam::particleSampling::gather
(
    const particleCloud& cloud,
    const Field<Type>& owned
) const
{
    auto tall = tmp<Field<Type>>::New();

    if (!Pstream::parRun())
    {
        auto& all = tall.ref();
        all.setSize(cloud.nTotal(), Zero);
        forAll(owned, i)
        {
            all[cloud.index()[i]] = owned[i];
        }
        return tall;
    }

    List<labelList> procIndex(Pstream::nProcs());
    List<Field<Type>> procValues(Pstream::nProcs());
    procIndex[Pstream::myProcNo()] = cloud.index();
    procValues[Pstream::myProcNo()] = owned;
    Pstream::gatherList(procIndex);
    Pstream::gatherList(procValues);

    if (Pstream::master())
    {
        auto& all = tall.ref();
        all.setSize(cloud.nTotal(), Zero);
        forAll(procIndex, proci)
        {
            forAll(procIndex[proci], i)
            {
                all[procIndex[proci][i]] = procValues[proci][i];
            }
        }
    }
    return tall;
}


template<class Type>
void Foam::particleSampling::writeField
(
    const particleCloud& cloud,
    const word& fieldName,
    const Field<Type>& values,
    outputTransaction& output
) const
{
    if (!Pstream::master())
    {
        return;
    }

    const word name(fieldName + "@p");
    OStringStream os(cloud.format());
    IOobject io
    (
        name,
        mesh_.time().timeName(),
        "lagrangian"/cloud.name(),
        mesh_,
        IOobject::NO_READ,
        IOobject::NO_WRITE,
        false
    );
    io.note() = "sampled at the particles by diffusionAggregate";
    io.writeHeader(os, IOField<Type>::typeName);
    os  << values;
    IOobject::writeEndDivider(os);
    output.stage(cloud.dir()/name, os.str());
}


template<class Type>
bool Foam::particleSampling::sampleType
(
    const word& fieldName,
    const coarseGraining& aggregator,
    const particleCloud& cloud,
    const surfaceScalarField& Df,
    dictionary& summary,
    HashPtrTable<Field<Type>>& values
)
{
    typedef GeometricField<Type, fvPatchField, volMesh> FieldType;

    // The field: computed in this run, or read from the time directory
    const FieldType* computed = aggregator.findField<Type>(fieldName);
    autoPtr<FieldType> readPtr;

    if (!computed)
    {
        IOobject io
        (
            fieldName,
            mesh_.time().timeName(),
            mesh_,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        );
        if (!io.typeHeaderOk<FieldType>(true))
        {
            return false;
        }
        readPtr.reset(new FieldType(io, mesh_));
    }
    const FieldType& original = computed ? *computed : readPtr();

    // A temporary, diffused copy (the original is never touched)
    autoPtr<FieldType> smoothedPtr;
    label nIter = 0;
    if (smooth_)
    {
        Field<Type> internal(original.primitiveField());
        nIter = aggregator.smooth(internal, Df);

        smoothedPtr.reset
        (
            new FieldType
            (
                IOobject
                (
                    fieldName + ":smoothed",
                    mesh_.time().timeName(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE,
                    false
                ),
                mesh_,
                dimensioned<Type>(original.dimensions(), Zero),
                zeroGradientFvPatchField<Type>::typeName
            )
        );
        smoothedPtr->primitiveFieldRef() = internal;
        smoothedPtr->correctBoundaryConditions();
    }
    const FieldType& field = smooth_ ? smoothedPtr() : original;

    autoPtr<interpolation<Type>> interp
    (
        interpolation<Type>::New(scheme_, field)
    );

    Field<Type> owned(cloud.size());
    forAll(owned, i)
    {
        owned[i] = interp->interpolate(cloud.positions()[i], cloud.cells()[i]);
    }

    dictionary d;
    d.add("type", FieldType::typeName);
    d.add("scheme", scheme_);
    d.add("smoothed", word(smooth_ ? "true" : "false"));
    d.add("iterations", nIter);
    d.add("file", word(fieldName + "@p"));

    // Adjoint check against the aggregated force: sum_p f_p.u(x_p) and
    // -sum_c F_c.u_c V_c, with u_c the original field
    if (pTraits<Type>::nComponents == 3 && aggregator.hasF() && cloud.hasF())
    {
        scalar lhs = 0;
        scalar rhs = 0;
        scalar scale = 0;
        adjointSums
        (
            cloud.f(), owned, aggregator.F().primitiveField(),
            original.primitiveField(), mesh_.V().field(), lhs, rhs, scale
        );
        reduce(lhs, sumOp<scalar>());
        reduce(rhs, sumOp<scalar>());
        reduce(scale, sumOp<scalar>());

        dictionary adj;
        adj.add("particles", lhs);
        adj.add("cells", rhs);
        adj.add("relativeDifference", mag(lhs - rhs)/max(scale, VSMALL));
        d.add("adjoint", adj);
    }

    summary.add(fieldName, d);

    values.set(fieldName, gather(cloud, owned).ptr());
    return true;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::particleSampling::particleSampling
(
    const fvMesh& mesh,
    const dictionary& dict
)
:
    mesh_(mesh),
    fields_(),
    scheme_("cell"),
    smooth_(true)
{
    const dictionary* ptr = dict.findDict("interpolation");
    if (!ptr)
    {
        return;
    }
    const dictionary& d = *ptr;
    dictionaryKeys::check
    (
        d,
        wordList({"fields", "scheme", "smooth"}),
        "interpolation"
    );

    fields_ = d.get<wordList>("fields");
    scheme_ = d.getOrDefault<word>("scheme", "cell");
    smooth_ = d.getOrDefault<bool>("smooth", true);

    const auto* table = interpolation<scalar>::dictionaryConstructorTablePtr_;
    if (!table->found(scheme_))
    {
        FatalIOErrorInLookup
        (
            d,
            "interpolation scheme",
            scheme_,
            *table
        ) << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::particleSampling::check(const coarseGraining& aggregator) const
{
    for (const word& name : fields_)
    {
        if (aggregator.computes(name))
        {
            continue;
        }

        IOobject io
        (
            name,
            mesh_.time().timeName(),
            mesh_,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        );

        if
        (
            !io.typeHeaderOk<volScalarField>(false)
         && !io.typeHeaderOk<volVectorField>(false)
        )
        {
            const bool exists = returnReduce(isFile(io.objectPath()), orOp<bool>());
            FatalErrorInFunction
                << "Cannot sample field " << name << ": "
                << (exists ? "not a volScalarField or volVectorField"
                           : "no such field")
                << " in " << io.objectPath() << exit(FatalError);
        }
    }
}


void Foam::particleSampling::sample
(
    const coarseGraining& aggregator,
    const particleCloud& cloud,
    runSummary& summary
)
{
    scalarValues_.clear();
    vectorValues_.clear();

    clockTime clock;
    dictionary d;
    const surfaceScalarField& Df = aggregator.Df();

    for (const word& name : fields_)
    {
        if
        (
            !sampleType<scalar>(name, aggregator, cloud, Df, d, scalarValues_)
         && !sampleType<vector>(name, aggregator, cloud, Df, d, vectorValues_)
        )
        {
            FatalErrorInFunction
                << "Cannot sample field " << name
                << ": not a volScalarField or volVectorField"
                << exit(FatalError);
        }
    }

    summary.add("sampled", d);
    summary.subDictOrAdd("timing").add("sample", clock.timeIncrement());
}


void Foam::particleSampling::write
(
    const particleCloud& cloud,
    outputTransaction& output
) const
{
    for (const word& name : fields_)
    {
        if (scalarValues_.found(name))
        {
            writeField(cloud, name, *scalarValues_[name], output);
        }
        else if (vectorValues_.found(name))
        {
            writeField(cloud, name, *vectorValues_[name], output);
        }
    }
}


// ************************************************************************* //
