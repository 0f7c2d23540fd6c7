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

#include "carrierInterpolation.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

template<class Type>
Foam::List<Foam::Field<Type>> Foam::carrierInterpolation::save
(
    const GeometricField<Type, fvPatchField, volMesh>& fld
)
{
    List<Field<Type>> values(1 + fld.boundaryField().size());
    values[0] = fld.primitiveField();
    forAll(fld.boundaryField(), patchi)
    {
        values[1 + patchi] = fld.boundaryField()[patchi];
    }
    return values;
}


template<class Type>
void Foam::carrierInterpolation::put
(
    GeometricField<Type, fvPatchField, volMesh>& fld,
    const List<Field<Type>>& values
)
{
    fld.primitiveFieldRef() = values[0];
    auto& bf = fld.boundaryFieldRef();
    forAll(bf, patchi)
    {
        bf[patchi] == values[1 + patchi];
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::carrierInterpolation::carrierInterpolation
(
    const dictionary& dict,
    const coarseGraining& aggregation,
    volVectorField& U,
    const volScalarField& alpha
)
:
    aggregation_(aggregation),
    U_(U),
    alpha_(alpha),
    active_(false),
    weighted_(true),
    fields_({U.name()})
{
    const dictionary* ptr = dict.findDict("interpolation");
    if (!ptr)
    {
        return;
    }
    const dictionary& d = *ptr;

    // (the sampling scheme is the cloud's interpolationSchemes)
    dictionaryKeys::check
    (
        d,
        wordList({"fields", "smooth", "velocity"}),
        "interpolation"
    );

    active_ = d.getOrDefault<bool>("smooth", true);

    const word velocity(d.getOrDefault<word>("velocity", "weighted"));
    if (velocity != "weighted" && velocity != "plain")
    {
        FatalIOErrorInFunction(d)
            << "velocity must be weighted or plain, got " << velocity
            << exit(FatalIOError);
    }
    weighted_ = (velocity == "weighted");

    d.readIfPresent("fields", fields_);

    // Only what the cloud samples: the carrier velocity, density and
    // viscosity its parcels interpolate, and the carrier fraction its drag
    // reads.  A solved field such as p is not sampled, and its boundary
    // conditions (fixedFluxPressure) cannot be evaluated outside its
    // equation.
    const fvMesh& mesh = U.mesh();
    wordList sampled;
    for
    (
        const word& name
      : {
            U.name(),
            alpha.name(),
            IOobject::groupName("rho", U.group()),
            IOobject::groupName("mu", U.group())
        }
    )
    {
        if
        (
            mesh.foundObject<volScalarField>(name)
         || mesh.foundObject<volVectorField>(name)
        )
        {
            sampled.append(name);
        }
    }
    forAll(fields_, i)
    {
        const word& name = fields_[i];
        if (fields_.find(name) != i)
        {
            FatalIOErrorInFunction(d)
                << "Field " << name << " listed twice in fields"
                << exit(FatalIOError);
        }
        if (!sampled.found(name))
        {
            FatalIOErrorInFunction(d)
                << "Cannot interpolate " << name << ": not a carrier field"
                << " the cloud samples; valid: " << flatOutput(sampled)
                << exit(FatalIOError);
        }
    }

    if (aggregation.smoothing().type() == "none")
    {
        if (active_)
        {
            Info<< "Carrier interpolation: ignored with smoothing none"
                << " (stock DPMFoam)" << nl << endl;
        }
        active_ = false;
    }
    else if (active_)
    {
        Info<< "Carrier interpolation: " << flatOutput(fields_) << " smoothed before"
            << " the cloud evolves, velocity "
            << (weighted_ ? "S(alpha U)/S(alpha)" : "S(U)") << nl << endl;
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::carrierInterpolation::smooth(const surfaceScalarField& Df)
{
    const fvMesh& mesh = U_.mesh();
    label nIter = 0;

    // All smoothed values first, from the originals (the velocity's weight
    // is the original alpha whatever the order of the fields)
    const bool needAlphaS = weighted_ && fields_.found(U_.name());
    scalarField alphaS;
    if (needAlphaS)
    {
        alphaS = alpha_.primitiveField();
        nIter += aggregation_.smooth(alphaS, Df);
    }

    List<scalarField> scalarS(fields_.size());
    List<vectorField> vectorS(fields_.size());
    forAll(fields_, i)
    {
        const word& name = fields_[i];
        if (name == U_.name())
        {
            vectorField u(U_.primitiveField());
            if (weighted_)
            {
                u *= alpha_.primitiveField();
                nIter += aggregation_.smooth(u, Df);
                forAll(u, celli)
                {
                    if (alphaS[celli] > 0)
                    {
                        u[celli] /= alphaS[celli];
                    }
                    else
                    {
                        u[celli] = U_[celli];
                    }
                }
            }
            else
            {
                nIter += aggregation_.smooth(u, Df);
            }
            vectorS[i] = u;
        }
        else if (needAlphaS && name == alpha_.name())
        {
            scalarS[i] = alphaS;
        }
        else if (mesh.foundObject<volScalarField>(name))
        {
            scalarS[i] = mesh.lookupObject<volScalarField>(name);
            nIter += aggregation_.smooth(scalarS[i], Df);
        }
        else
        {
            vectorS[i] = mesh.lookupObject<volVectorField>(name);
            nIter += aggregation_.smooth(vectorS[i], Df);
        }
    }

    // Then swap them in
    savedScalar_.setSize(fields_.size());
    savedVector_.setSize(fields_.size());
    forAll(fields_, i)
    {
        const word& name = fields_[i];
        if (mesh.foundObject<volScalarField>(name))
        {
            auto& fld = mesh.lookupObjectRef<volScalarField>(name);
            savedScalar_[i] = save(fld);
            fld.primitiveFieldRef() = scalarS[i];
            fld.correctBoundaryConditions();
        }
        else
        {
            auto& fld = mesh.lookupObjectRef<volVectorField>(name);
            savedVector_[i] = save(fld);
            fld.primitiveFieldRef() = vectorS[i];
            fld.correctBoundaryConditions();
        }
    }

    sampledU_ = U_.primitiveField();
    return nIter;
}


void Foam::carrierInterpolation::restore()
{
    const fvMesh& mesh = U_.mesh();
    forAll(fields_, i)
    {
        const word& name = fields_[i];
        if (mesh.foundObject<volScalarField>(name))
        {
            put(mesh.lookupObjectRef<volScalarField>(name), savedScalar_[i]);
        }
        else
        {
            put(mesh.lookupObjectRef<volVectorField>(name), savedVector_[i]);
        }
    }
    savedScalar_.clear();
    savedVector_.clear();
}


const Foam::vectorField& Foam::carrierInterpolation::sampledU() const
{
    return active_ ? sampledU_ : U_.primitiveField();
}


// ************************************************************************* //
