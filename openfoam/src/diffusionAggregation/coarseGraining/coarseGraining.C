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

static List<scalar> toList(const vector& v)
{
    return List<scalar>({v.x(), v.y(), v.z()});
}

// A keyword with two allowed words: false for the default, true for the
// other, a fatal error naming both for anything else
static bool twoWay
(
    const dictionary& dict,
    const word& key,
    const word& dflt,
    const word& other
)
{
    const word value(dict.getOrDefault<word>(key, dflt));
    if (value != dflt && value != other)
    {
        FatalIOErrorInFunction(dict)
            << key << " must be " << dflt << " or " << other << ", got "
            << value << exit(FatalIOError);
    }
    return value == other;
}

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

    dropOutside_ = twoWay(dict, "outsideParticles", "error", "drop");
    octreeOnly_ = twoWay(dict, "cellSearch", "auto", "octree");

    if (!(alphaMin_ >= 0))
    {
        FatalIOErrorInFunction(dict)
            << "alphaMin must be >= 0, got " << alphaMin_
            << exit(FatalIOError);
    }

    seeding_ = seedingModel::New(dict, mesh);
    smoothing_ = smoothingModel::New(dict, mesh);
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


void Foam::coarseGraining::seedVolume
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const scalarField& nParticle
)
{
    clockTime clock;

    alphaPtr_.clear();
    UPtr_.clear();
    FPtr_.clear();
    momentumSeed_.clear();
    forceSeed_.clear();
    seededU_ = false;
    seededF_ = false;

    const particleAmount Vp(particleAmount::volume(d, nParticle));
    volumeSum_ = accurateSum(Vp);

    // The weights once, for the volume and every quantity seeded after it
    haveStencil_ = seeding_->makeStencil(cells, positions, stencil_);
    if (haveStencil_)
    {
        scalarField cell;
        scalarField face;
        seeding_->accumulators(cell, face);
        seeding_->deposit(stencil_, 0, Vp, cell, face);
        alphaSeed_ = seeding_->density(cell, face);
    }
    else
    {
        alphaSeed_ = seeding_->seed(cells, positions, Vp);
    }

    seedTime_ = clock.elapsedTime();
}


void Foam::coarseGraining::seedComponents
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorChunks& source,
    const componentAmount& amount,
    const particleScale& size,
    vectorField& seeded,
    vector& total,
    scalar& scale
) const
{
    if (haveStencil_ && stencil_.size() != cells.size())
    {
        FatalErrorInFunction
            << "Seeding " << cells.size() << " particles, but seedVolume was"
            << " given " << stencil_.size() << ": call seedVolume first, with"
            << " the same particles" << exit(FatalError);
    }

    // One deposit per component, added to chunk by chunk
    PtrList<scalarField> cell(vector::nComponents);
    PtrList<scalarField> face(vector::nComponents);
    List<runningSum> sums(vector::nComponents);
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        cell.set(c, new scalarField);
        face.set(c, new scalarField);
        seeding_->accumulators(cell[c], face[c]);
    }
    scale = 0;

    source
    (
        [&](const UList<vector>& values, const label start)
        {
            const label m = values.size();
            const SubList<label> ci(cells, m, start);
            const SubList<point> xi(positions, m, start);
            for (direction c = 0; c < vector::nComponents; ++c)
            {
                const particleAmount q(amount(values, start, c));
                for (label i = 0; i < m; ++i)
                {
                    sums[c].add(q[i]);
                }
                if (haveStencil_)
                {
                    seeding_->deposit(stencil_, start, q, cell[c], face[c]);
                }
                else
                {
                    seeding_->deposit(ci, xi, q, cell[c], face[c]);
                }
            }
            for (label i = 0; i < m; ++i)
            {
                scale += size(values, start, i);
            }
        }
    );

    seeded.setSize(mesh_.nCells());
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        total[c] = sums[c].total();
        seeded.replace(c, seeding_->density(cell[c], face[c]));
    }
    reduce(scale, sumOp<scalar>());
}


void Foam::coarseGraining::seedMomentum
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const scalarField& nParticle,
    const vectorChunks& U
)
{
    clockTime clock;

    // V_p u_p of the chunk's particles, and the scale of the momentum
    // error, sum(V_p |u_p|) (summed as gSum does)
    const bool weighted = nParticle.size();
    const auto volumes = [&](const label start, const label m)
    {
        return particleAmount::volume
        (
            SubList<scalar>(d, m, start),
            SubList<scalar>(nParticle, weighted ? m : 0, weighted ? start : 0)
        );
    };
    seedComponents
    (
        cells, positions, U,
        [&](const UList<vector>& Ui, const label start, const direction c)
        {
            const label m = Ui.size();
            return particleAmount::volumeTimes
            (
                SubList<scalar>(d, m, start),
                SubList<scalar>
                (
                    nParticle, weighted ? m : 0, weighted ? start : 0
                ),
                Ui,
                c
            );
        },
        [&](const UList<vector>& Ui, const label start, const label i)
        {
            return volumes(start + i, 1)[0]*mag(Ui[i]);
        },
        momentumSeed_, momentumSum_, momentumScale_
    );
    seededU_ = true;

    seedTime_ += clock.elapsedTime();
}


void Foam::coarseGraining::seedMomentum
(
    const labelUList& cells,
    const UList<point>& positions,
    const scalarField& d,
    const vectorField& U,
    const scalarField& nParticle
)
{
    seedMomentum
    (
        cells, positions, d, nParticle,
        [&U](const vectorChunk& receive) { receive(U, 0); }
    );
}


void Foam::coarseGraining::seedForce
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorChunks& f
)
{
    clockTime clock;

    // The force on the fluid, -f_p (a compensated sum of -f_p is exactly
    // minus that of f_p), and the scale sum(|f_p|)
    seedComponents
    (
        cells, positions, f,
        [](const UList<vector>& fi, const label, const direction c)
        {
            return particleAmount::component(fi, c, true);
        },
        [](const UList<vector>& fi, const label, const label i)
        {
            return mag(fi[i]);
        },
        forceSeed_, forceSum_, forceScale_
    );
    seededF_ = true;

    seedTime_ += clock.elapsedTime();
}


void Foam::coarseGraining::seedForce
(
    const labelUList& cells,
    const UList<point>& positions,
    const vectorField& f
)
{
    seedForce
    (
        cells, positions,
        [&f](const vectorChunk& receive) { receive(f, 0); }
    );
}


void Foam::coarseGraining::seedCellForce(const vectorField& cellForce)
{
    forceSum_ = accurateSum(cellForce);
    forceScale_ = gSum(mag(cellForce));
    forceSeed_ = cellForce/mesh_.V().field();
    seededF_ = true;
}


Foam::labelList Foam::coarseGraining::smoothSeeds
(
    const surfaceScalarField& Df,
    scalar& clipped
)
{
    // alpha, the momentum and the force components smoothed together (the
    // explicit integrators read each face once per stage for all of them)
    const bool doU = seededU_;
    const bool doF = seededF_;
    PtrList<scalarField> parts(6);
    UPtrList<scalarField> fields(7);
    label nf = 0;
    fields.set(nf++, &alphaSeed_);
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doU)
        {
            parts.set(c, new scalarField(momentumSeed_.component(c)));
            fields.set(nf++, &parts[c]);
        }
    }
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doF)
        {
            parts.set(3 + c, new scalarField(forceSeed_.component(c)));
            fields.set(nf++, &parts[3 + c]);
        }
    }
    fields.resize(nf);
    const labelList it(smoothTogether(fields, Df));

    // Iterations of alpha, of U's components and of F's
    labelList nIter(3, Zero);
    nIter[0] = it[0];
    label j = 1;
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doU)
        {
            momentumSeed_.replace(c, parts[c]);
            nIter[1] += it[j++];
        }
    }
    for (direction c = 0; c < vector::nComponents; ++c)
    {
        if (doF)
        {
            forceSeed_.replace(c, parts[3 + c]);
            nIter[2] += it[j++];
        }
    }

    // A monotone scheme cannot make negatives: any are linear-solver
    // round-off.  Remove them conservatively (scale the positive part).
    clipped = 0;
    if (smoothing_->monotone())
    {
        scalarField& alpha = alphaSeed_;
        const scalarField& V = mesh_.V().field();
        clipped = -gSum(V*min(alpha, scalar(0)));
        if (clipped > 0)
        {
            const scalar positive = gSum(V*max(alpha, scalar(0)));
            alpha = max(alpha, scalar(0))*((positive - clipped)/positive);
        }
    }
    return nIter;
}


Foam::volVectorField* Foam::coarseGraining::newVectorField
(
    const word& name,
    const dimensionSet& dims
) const
{
    return new volVectorField
    (
        IOobject
        (
            name,
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh_,
        dimensioned<vector>(dims, Zero),
        zeroGradientFvPatchVectorField::typeName
    );
}


void Foam::coarseGraining::finishAlpha
(
    dictionary& fields,
    const label nIter,
    const scalar clipped
)
{
    const scalarField& alpha = alphaSeed_;
    dictionary a;
    report(a, alpha, volumeSum_, volumeSum_);
    a.add("iterations", nIter);
    a.add("solverNegativesRemoved", clipped);

    const scalarField& V = mesh_.V().field();
    scalar aboveVolume = 0;
    label nAbove = 0;
    forAll(alpha, i)
    {
        if (alpha[i] > packingLimit_)
        {
            ++nAbove;
            aboveVolume += (alpha[i] - packingLimit_)*V[i];
        }
    }
    dictionary above;
    above.add("limit", packingLimit_);
    above.add("cells", returnReduce(nAbove, sumOp<label>()));
    above.add("volume", returnReduce(aboveVolume, sumOp<scalar>()));
    a.add("abovePackingLimit", above);
    fields.add(alphaName(), a);

    if (doAlpha_)
    {
        alphaPtr_.reset
        (
            new volScalarField
            (
                IOobject
                (
                    alphaName(),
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
        alphaPtr_->primitiveFieldRef() = alpha;
        alphaPtr_->correctBoundaryConditions();
    }
}


void Foam::coarseGraining::finishU
(
    dictionary& fields,
    const label nIter,
    const bool anyParticles
)
{
    const scalarField& alpha = alphaSeed_;
    vectorField& momentum = momentumSeed_;
    const scalarField& V = mesh_.V().field();

    // Momentum in cells where eps_s <= alphaMin cannot be carried by U
    // (U is zero there): hand it to the other cells in proportion to
    // their eps_s V, so that sum(eps_s U V) = sum(V_p u_p) exactly.
    // It is linear-solver noise or far Gaussian tails; its size is
    // reported as momentumRedistributed.
    scalarField w(V*alpha);
    vector orphan(Zero);
    forAll(alpha, i)
    {
        if (!(alpha[i] > alphaMin_))
        {
            orphan += momentum[i]*V[i];
            momentum[i] = Zero;
            w[i] = 0;
        }
    }
    reduce(orphan, sumOp<vector>());
    const scalar wSum = accurateSum(w);
    if (wSum > 0)
    {
        forAll(alpha, i)
        {
            if (w[i] > 0)
            {
                momentum[i] += orphan*(w[i]/wSum)/V[i];
            }
        }
    }

    UPtr_.reset(newVectorField(UName(), dimVelocity));
    vectorField& Uc = UPtr_->primitiveFieldRef();
    forAll(Uc, i)
    {
        Uc[i] = alpha[i] > alphaMin_ ? momentum[i]/alpha[i] : Zero;
    }
    UPtr_->correctBoundaryConditions();

    // Conservation of what is written: sum(eps_s U V)
    dictionary u;
    const vector integral(accurateSum(alpha*V*Uc));
    u.add("momentumIntegral", toList(integral));
    u.add("momentumParticleSum", toList(momentumSum_));
    u.add
    (
        "momentumRelativeError",
        mag(integral - momentumSum_)/max(momentumScale_, VSMALL)
    );
    u.add("momentumRedistributed", mag(orphan)/max(momentumScale_, VSMALL));
    u.add("iterations", nIter);
    u.add("min", toList(anyParticles ? gMin(Uc) : Zero));
    u.add("max", toList(anyParticles ? gMax(Uc) : Zero));
    fields.add(UName(), u);
}


void Foam::coarseGraining::finishF
(
    dictionary& fields,
    const label nIter,
    const bool anyParticles
)
{
    const vectorField& force = forceSeed_;
    dictionary fd;
    const vector integral(accurateSum(force*mesh_.V().field()));
    fd.add("integral", toList(integral));
    fd.add("particleSum", toList(forceSum_));
    fd.add("relativeError", mag(integral - forceSum_)/max(forceScale_, VSMALL));
    fd.add("iterations", nIter);

    FPtr_.reset(newVectorField(FName(), dimForce/dimVolume));
    FPtr_->primitiveFieldRef() = force;
    FPtr_->correctBoundaryConditions();
    fd.add("min", toList(anyParticles ? gMin(force) : Zero));
    fd.add("max", toList(anyParticles ? gMax(force) : Zero));
    fields.add(FName(), fd);
}


void Foam::coarseGraining::reportChoices(runSummary& summary) const
{
    // What the smoothing picked for this diffusivity (auto) and did
    dictionary choice;
    smoothing_->describe(choice);
    if (choice.size())
    {
        summary.add("smoothingChoice", choice);
        if (choice.found("reason"))
        {
            Info<< "    smoothing: " << choice.get<word>("model") << ", "
                << choice.get<string>("reason").c_str() << endl;
        }
    }
}


void Foam::coarseGraining::reportSeedingWeights(runSummary& summary) const
{
    // What the particles' weights cost (held from seedVolume to finish)
    const label nP = returnReduce(stencil_.size(), sumOp<label>());
    const scalar entries =
        returnReduce(scalar(stencil_.targets.size()), sumOp<scalar>());
    const scalar bytes = returnReduce(scalar(stencil_.bytes()), sumOp<scalar>());
    dictionary w;
    w.add("entriesPerParticle", nP ? entries/nP : 0.0);
    w.add("bytesPerParticle", nP ? bytes/nP : 0.0);
    summary.add("seedingWeights", w);
}


void Foam::coarseGraining::finish
(
    const labelUList& cells,
    const scalarField& d,
    runSummary& summary
)
{
    clockTime clock;

    const label nParticles = returnReduce(d.size(), sumOp<label>());
    DfPtr_.reset(diffusivity(cells, d, summary).ptr());

    labelList nIter(3, Zero);
    scalar clipped = 0;
    if (nParticles)
    {
        nIter = smoothSeeds(DfPtr_(), clipped);
        reportChoices(summary);
    }

    dictionary fields;
    finishAlpha(fields, nIter[0], clipped);
    if (seededU_)
    {
        finishU(fields, nIter[1], nParticles > 0);
    }
    if (seededF_)
    {
        finishF(fields, nIter[2], nParticles > 0);
    }
    summary.add("fields", fields);

    dictionary& timing = summary.subDictOrAdd("timing");
    timing.add("seed", seedTime_);
    timing.add("smooth", clock.timeIncrement());

    if (haveStencil_)
    {
        reportSeedingWeights(summary);
    }

    alphaSeed_.clear();
    momentumSeed_.clear();
    forceSeed_.clear();
    stencil_.clear();
    haveStencil_ = false;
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
