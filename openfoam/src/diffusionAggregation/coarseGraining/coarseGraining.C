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

#include "coarseGraining.H"
#include "compensatedSum.H"
#include "cellOrder.H"
#include "dictionaryKeys.H"
#include "particleCloud.H"
#include "zeroGradientFvPatchFields.H"
#include "surfaceInterpolate.H"
#include "linear.H"
#include "outputTransaction.H"
#include "Pstream.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(coarseGraining, 0);
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{



// Refuse a key of the aggregation dictionary nobody reads (a typo)
static void checkKeys(const dictionary& dict, const wordList& otherKeys)
{
    wordList valid(coarseGraining::dictKeys());
    valid.append(otherKeys);
    dictionaryKeys::check(dict, valid, dict.name().name());
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::volScalarField& Foam::coarseGraining::work(const label i) const
{
    if (work_.size() <= i)
    {
        work_.resize(i + 1);
    }
    if (!work_.set(i))
    {
        work_.set
        (
            i,
            new volScalarField
            (
                IOobject
                (
                    "coarseGraining:work" + Foam::name(i),
                    mesh_.time().timeName(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE,
                    false
                ),
                mesh_,
                dimensionedScalar(dimless, Zero),
                zeroGradientFvPatchScalarField::typeName
            )
        );
    }
    return work_[i];
}


Foam::labelList Foam::coarseGraining::smoothTogether
(
    UPtrList<scalarField>& fields,
    const surfaceScalarField& Df
) const
{
    UPtrList<volScalarField> w(fields.size());
    forAll(fields, j)
    {
        w.set(j, &work(j));
        w[j].primitiveFieldRef() = fields[j];
        w[j].correctBoundaryConditions();
    }
    const labelList nIter(smoothing_->smoothAll(w, Df, 1.0));
    forAll(fields, j)
    {
        fields[j] = w[j].primitiveField();
    }
    return nIter;
}


void Foam::coarseGraining::report
(
    dictionary& dict,
    const scalarField& phi,
    const scalar particleSum,
    const scalar scale
) const
{
    const scalarField& V = mesh_.V().field();
    const scalar integral = accurateSum(phi*V);
    const label nCells = returnReduce(phi.size(), sumOp<label>());

    label nNeg = 0;
    scalar negVolume = 0;
    forAll(phi, i)
    {
        if (phi[i] < 0)
        {
            ++nNeg;
            negVolume -= phi[i]*V[i];
        }
    }
    reduce(nNeg, sumOp<label>());
    reduce(negVolume, sumOp<scalar>());

    dict.add("integral", integral);
    dict.add("particleSum", particleSum);
    dict.add
    (
        "relativeError",
        mag(integral - particleSum)/max(scale, VSMALL)
    );
    dict.add("min", nCells ? gMin(phi) : 0.0);
    dict.add("max", nCells ? gMax(phi) : 0.0);

    dictionary neg;
    neg.add("cells", nNeg);
    neg.add("cellFraction", scalar(nNeg)/max(nCells, 1));
    neg.add("volume", negVolume);
    dict.add("negative", neg);
}


// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

Foam::wordList Foam::coarseGraining::dictKeys()
{
    wordList keys
    ({
        "cloud", "cloudFormat", "outputs", "outsideParticles", "cellSearch",
        "alphaMin", "packingLimit"
    });
    keys.append(bandwidth::dictKeys());
    keys.append(seedingModel::dictKeys());
    keys.append(smoothingModel::dictKeys());
    return keys;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::coarseGraining::coarseGraining
(
    const fvMesh& mesh,
    const dictionary& dict,
    const wordList& otherKeys
)
:
    // The keys are checked first, before any is read
    mesh_((checkKeys(dict, otherKeys), mesh)),
    cloudName_(dict.getOrDefault<word>("cloud", "particles")),
    cloudFormat_(dict.getOrDefault<word>("cloudFormat", "auto")),
    doAlpha_(false),
    doU_(false),
    doF_(false),
    autoOutputs_(!dict.found("outputs")),
    dropOutside_(false),
    octreeOnly_(false),
    bandwidth_(dict),
    alphaMin_(dict.getOrDefault<scalar>("alphaMin", 1e-12)),
    packingLimit_(dict.getOrDefault<scalar>("packingLimit", 0.64)),
    haveStencil_(false),
    seededU_(false),
    seededF_(false),
    volumeSum_(0),
    momentumSum_(Zero),
    momentumScale_(0),
    forceSum_(Zero),
    forceScale_(0),
    seedTime_(0)
{
    // Default: alpha, plus U and F when the cloud has U and f
    const wordList outputs
    (
        dict.getOrDefault<wordList>("outputs", wordList({"alpha", "U", "F"}))
    );
    for (const word& o : outputs)
    {
        if (o == "alpha") doAlpha_ = true;
        else if (o == "U") doU_ = true;
        else if (o == "F") doF_ = true;
        else
        {
            FatalIOErrorInFunction(dict)
                << "Unknown output '" << o << "' in outputs; valid: (alpha U F)"
                << exit(FatalIOError);
        }
    }

    if
    (
        cloudFormat_ != "auto" && cloudFormat_ != "x"
     && cloudFormat_ != "openfoam"
    )
    {
        FatalIOErrorInFunction(dict)
            << "cloudFormat must be auto, x or openfoam, got " << cloudFormat_
            << exit(FatalIOError);
    }

    dropOutside_ =
        dictionaryKeys::twoWay(dict, "outsideParticles", "error", "drop");
    octreeOnly_ = dictionaryKeys::twoWay(dict, "cellSearch", "auto", "octree");

    if (!(alphaMin_ >= 0))
    {
        FatalIOErrorInFunction(dict)
            << "alphaMin must be >= 0, got " << alphaMin_
            << exit(FatalIOError);
    }

    seeding_ = seedingModel::New(dict, mesh);
    smoothing_ = smoothingModel::New(dict, mesh);

    // Cells in no order make every matrix product of the smoothing miss the
    // cache (2-3 times slower); renumberMesh puts them in order
    const scalar band(cellOrder::relativeBand(mesh));
    if (band > cellOrder::unordered() && smoothing_->type() != "none")
    {
        WarningInFunction
            << "The mesh's cells are in no order (face addressing bandwidth "
            << band << " of the cell count): the smoothing's matrix products"
            << " run 2-3 times slower than on the same mesh in order; run"
            << " renumberMesh -overwrite on the case first" << endl;
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::surfaceScalarField> Foam::coarseGraining::diffusivity
(
    const labelUList& cells,
    const scalarField& d,
    dictionary& summary
) const
{
    dictionary bw;
    const tmp<volScalarField> tD(bandwidth_.diffusivity(mesh_, cells, d, bw));
    const volScalarField& D = tD();

    // A new diffusivity: operators cached for the old one are stale.  The
    // same one (the next time of a series, a solver's next step): they
    // are kept, with everything built from them (lambda_max, the lattice
    // stencil)
    const bool same =
        returnReduce
        (
            lastD_.size() == D.size()
         && std::equal(lastD_.begin(), lastD_.end(), D.primitiveField().begin()),
            andOp<bool>()
        );
    bw.add("operatorsReused", word(same ? "true" : "false"));
    summary.add("bandwidth", bw);
    if (!same)
    {
        smoothing_->clearCache();
        lastD_ = D.primitiveField();
    }

    return linearInterpolate(D);
}


Foam::label Foam::coarseGraining::smooth
(
    scalarField& psi,
    const surfaceScalarField& Df
) const
{
    UPtrList<scalarField> fields(1);
    fields.set(0, &psi);
    return smoothTogether(fields, Df)[0];
}


Foam::label Foam::coarseGraining::smooth
(
    vectorField& psi,
    const surfaceScalarField& Df
) const
{
    PtrList<scalarField> c(vector::nComponents);
    UPtrList<scalarField> fields(vector::nComponents);
    for (direction cmpt = 0; cmpt < vector::nComponents; ++cmpt)
    {
        c.set(cmpt, new scalarField(psi.component(cmpt)));
        fields.set(cmpt, &c[cmpt]);
    }
    const labelList nIter(smoothTogether(fields, Df));
    for (direction cmpt = 0; cmpt < vector::nComponents; ++cmpt)
    {
        psi.replace(cmpt, c[cmpt]);
    }
    return sum(nIter);
}


void Foam::coarseGraining::aggregate
(
    const labelUList& cells,
    const vectorField& positions,
    const scalarField& d,
    const vectorField& U,
    const vectorField& f,
    runSummary& summary,
    const scalarField& nParticle
)
{
    seedVolume(cells, positions, d, nParticle);
    if (doU_)
    {
        seedMomentum(cells, positions, d, U, nParticle);
    }
    if (doF_)
    {
        seedForce(cells, positions, f);
    }
    finish(cells, d, summary);
}


void Foam::coarseGraining::aggregate
(
    particleCloud& cloud,
    runSummary& summary
)
{
    if (autoOutputs_)
    {
        doU_ = cloud.hasU();
        doF_ = cloud.hasF();
    }
    if (doU_ && !cloud.hasU())
    {
        FatalErrorInFunction
            << "outputs asks for U but the cloud " << cloud.dir()
            << " has no U file" << exit(FatalError);
    }
    if (doF_ && !cloud.hasF())
    {
        FatalErrorInFunction
            << "outputs asks for F but the cloud " << cloud.dir()
            << " has no f file" << exit(FatalError);
    }

    // Beside x, d and the cells, only a chunk of U, then of f, is held:
    // each is seeded as it is read
    const labelList& cells = cloud.cells();
    const vectorField& x = cloud.positions();
    seedVolume(cells, x, cloud.d(), cloud.nParticle());
    if (doU_)
    {
        seedMomentum
        (
            cells, x, cloud.d(), cloud.nParticle(),
            [&cloud](const vectorChunk& receive)
            {
                cloud.readOwned("U", receive);
            }
        );
    }
    if (doF_)
    {
        seedForce
        (
            cells, x,
            [&cloud](const vectorChunk& receive)
            {
                cloud.readOwned("f", receive);
            }
        );
    }
    finish(cells, cloud.d(), summary);
}



bool Foam::coarseGraining::computes(const word& name) const
{
    return
        (doAlpha_ && name == alphaName())
     || (doU_ && name == UName())
     || (doF_ && name == FName());
}


void Foam::coarseGraining::write(outputTransaction& output) const
{
    if (alphaPtr_.valid()) output.stage(alphaPtr_());
    if (UPtr_.valid()) output.stage(UPtr_());
    if (FPtr_.valid()) output.stage(FPtr_());
}


// ************************************************************************* //
