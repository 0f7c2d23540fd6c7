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

#include "chebyshev.H"
#include "clockTime.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(chebyshev, 0);
    addToRunTimeSelectionTable(smoothingModel, chebyshev, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::chebyshev::chebyshev
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    smoothingModel(typeName, dict, mesh),
    tolerance_(coeffs_.getOrDefault<scalar>("tolerance", 1e-3)),
    maxStages_(coeffs_.getOrDefault<label>("maxStages", 100000)),
    limit_(coeffs_.getOrDefault<bool>("limit", true)),
    useLattice_(true),
    stencil_(),
    rows_(),
    nStagesUsed_(0),
    aUsed_(0),
    limited_(0)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"tolerance", "maxStages", "limit", "stencil"}),
        typeName + "Coeffs"
    );

    if (!(tolerance_ > 0 && tolerance_ < 0.5))
    {
        FatalIOErrorInFunction(coeffs_)
            << "tolerance must be in (0, 0.5), got " << tolerance_
            << exit(FatalIOError);
    }
    if (maxStages_ < 1)
    {
        FatalIOErrorInFunction(coeffs_)
            << "maxStages must be >= 1, got " << maxStages_
            << exit(FatalIOError);
    }
    const word stencil(coeffs_.getOrDefault<word>("stencil", "auto"));
    if (stencil == "ldu")
    {
        useLattice_ = false;
    }
    else if (stencil != "auto")
    {
        FatalIOErrorInFunction(coeffs_)
            << "stencil must be auto or ldu, got " << stencil
            << exit(FatalIOError);
    }
    if (!matrixIsLinear())
    {
        FatalIOErrorInFunction(dict)
            << "chebyshev needs a Laplacian without explicit correction"
            << " (snGrad uncorrected or orthogonal), got \"" << laplacian_
            << "\": its spectrum is not bounded by the matrix coefficients;"
            << " use richardson or implicitEuler" << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalarList Foam::smoothingModels::chebyshev::weights
(
    const scalar a,
    const scalar tol
)
{
    if (!(a > 0))
    {
        return scalarList(1, scalar(1));
    }

    // Miller's backward recurrence I(k-1) = I(k+1) + (2k/a) I(k), started
    // far enough above the order where e^-a Ik(a) ~ exp(-k^2/(2a)) is below
    // round-off, rescaled as it grows; normalised by I0 + 2 sum Ik = e^a
    const label M = label(a + 12*std::sqrt(a) + 40);
    scalarList w(M + 2, Zero);
    w[M] = 1e-300;
    for (label k = M; k > 0; --k)
    {
        w[k - 1] = w[k + 1] + (2*k/a)*w[k];
        if (w[k - 1] > 1e250)
        {
            for (label j = k - 1; j <= M; ++j)
            {
                w[j] *= 1e-250;
            }
        }
    }
    scalar sum = w[0];
    for (label k = 1; k <= M; ++k)
    {
        w[k] *= 2;
        sum += w[k];
    }

    // The first K whose tail sum(w_k, k > K) is below tol
    scalar tail = 0;
    label K = M;
    for (label k = M; k >= 1; --k)
    {
        tail += w[k]/sum;
        if (tail > tol)
        {
            K = k;
            break;
        }
    }

    scalarList wK(K + 1);
    scalar sumK = 0;
    for (label k = 0; k <= K; ++k)
    {
        sumK += w[k];
    }
    for (label k = 0; k <= K; ++k)
    {
        wK[k] = w[k]/sumK;
    }
    return wK;
}


const Foam::fvScalarMatrix&
Foam::smoothingModels::chebyshev::laplacianMatrix
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    tmp<fvScalarMatrix>& storage
) const
{
    // The operator rDeltaT V - theta L with rDeltaT = 0, theta = -1: the
    // Laplacian itself (positive upper), through the base class's cache
    return implicitOperator
    (
        gammaf,
        psi,
        dimensionedScalar("rDeltaT", dimless/dimTime, Zero),
        -1,
        storage
    );
}


Foam::scalar Foam::smoothingModels::chebyshev::spectralWidth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    tmp<fvScalarMatrix> storage;
    return tau*spectralBound(laplacianMatrix(psi, gammaf, storage), psi)/2;
}


void Foam::smoothingModels::chebyshev::clearCache() const
{
    smoothingModel::clearCache();
    stencil_.clear();
    rows_.clear();
}


Foam::label Foam::smoothingModels::chebyshev::nSteps() const
{
    return nStagesUsed_;
}


void Foam::smoothingModels::chebyshev::describe(dictionary& dict) const
{
    dict.add("model", typeName);
    dict.add("stages", nStagesUsed_);
    dict.add("tauLambdaMaxHalf", aUsed_);
    dict.add("tolerance", tolerance_);
    dict.add("limitedMass", limited_);
    // lattice only if every rank's piece is one (collective)
    dict.add
    (
        "stencil",
        word
        (
            returnReduce(stencil_.valid() && stencil_->valid(), andOp<bool>())
          ? "lattice"
          : returnReduce(rows_.valid() && rows_->closed(), andOp<bool>())
          ? "rows" : "ldu"
        )
    );
    // each stage in one pass (a lattice box; or the rows, no boundary face
    // adding to the matrix)
    dict.add("fusedStage", fused());
    // a lattice's coefficients: one per direction, or each face's (a mesh
    // whose widths differ in the last digits, a per-cell bandwidth)
    if (returnReduce(stencil_.valid() && stencil_->valid(), andOp<bool>()))
    {
        dict.add
        (
            "latticeCoefficients",
            word
            (
                returnReduce(stencil_->uniform(), andOp<bool>())
              ? "uniform" : "perFace"
            )
        );
    }
}


bool Foam::smoothingModels::chebyshev::onRows(const label nf) const
{
    return rows_.valid() && rows_->closed() && nf <= 64;
}


bool Foam::smoothingModels::chebyshev::fused() const
{
    const bool here =
        (stencil_.valid() && stencil_->valid())
     || (rows_.valid() && rows_->closed());
    return returnReduce(here, andOp<bool>());
}


void Foam::smoothingModels::chebyshev::buildStencil
(
    const fvScalarMatrix& L
) const
{
    // The lattice stencil of this matrix, detected once per diffusivity
    // (its coefficients are the matrix's; clearCache() forgets it)
    if (useLattice_ && !stencil_.valid())
    {
        stencil_.reset(new latticeStencil(mesh_, L));
        if (!stencil_->valid())
        {
            rows_.reset(new rowStencil(mesh_, L));
        }
    }
}


void Foam::smoothingModels::chebyshev::stage
(
    const fvScalarMatrix& L,
    UPtrList<volScalarField>& psis,
    PtrList<scalarField>& prev,
    PtrList<scalarField>& lap,
    PtrList<scalarField>& result,
    const scalarField& r,
    const label k,
    const scalar wk
) const
{
    const label nf = psis.size();
    const label n = mesh_.nCells();
    const scalar c = k ? 2 : 1;
    const scalar d = k ? 1 : 0;

    if (stencil_.valid() && stencil_->valid())
    {
        // A box: each field's stage in one pass, the new iterate written
        // over T(k-1), then the two swapped.  Where the boundary adds to
        // the matrix (processor, cyclic patches) its terms l_b are summed
        // from the stage's x first and the boundary cells corrected after
        // the pass, next += c r l_b (the same result to round-off; a box
        // whose walls add nothing: the same bits as the flux form)
        const bool closed = stencil_->closed();
        forAll(psis, j)
        {
            scalarField& x = psis[j].primitiveFieldRef();
            if (!closed)
            {
                addBoundaryTerms(L, psis[j], lap[j]);
            }
            stencil_->fusedStage
            (
                x.cdata(), prev[j].data(), result[j].data(), r.cdata(),
                c, d, wk
            );
            if (!closed)
            {
                scalarField& lb = lap[j];
                scalarField& next = prev[j];
                scalarField& y = result[j];
                forAll(mesh_.boundary(), patchi)
                {
                    for (const label i : mesh_.boundary()[patchi].faceCells())
                    {
                        if (lb[i] != 0)
                        {
                            const scalar delta = c*r[i]*lb[i];
                            next[i] += delta;
                            y[i] += wk*delta;
                            lb[i] = 0;
                        }
                    }
                }
            }
            x.swap(prev[j]);
            psis[j].correctBoundaryConditions();
        }
        return;
    }

    UPtrList<scalarField> lapRefs(nf);
    List<scalar*> xp(nf);
    List<scalar*> pp(nf);
    List<scalar*> lp(nf);
    List<scalar*> rp(nf);
    forAll(psis, j)
    {
        lapRefs.set(j, &lap[j]);
    }

    addFluxForm(L, psis, lapRefs, 1, stencil_.get());

    forAll(psis, j)
    {
        xp[j] = psis[j].primitiveFieldRef().data();
        pp[j] = prev[j].data();
        lp[j] = lap[j].data();
        rp[j] = result[j].data();
    }
    // One field at a time: four contiguous streams the compiler vectorises
    // (cells outer, fields inner interleaved 4 nf streams; the same
    // arithmetic, so the same bits)
    const scalar* __restrict__ rr = r.cdata();
    for (label j = 0; j < nf; ++j)
    {
        scalar* __restrict__ x = xp[j];
        scalar* __restrict__ p = pp[j];
        scalar* __restrict__ l = lp[j];
        scalar* __restrict__ y = rp[j];
        for (label i = 0; i < n; ++i)
        {
            const scalar xi = x[i];
            const scalar next = c*(xi + rr[i]*l[i]) - d*p[i];
            p[i] = xi;
            x[i] = next;
            y[i] += wk*next;
            l[i] = 0;
        }
    }
    forAll(psis, j)
    {
        psis[j].correctBoundaryConditions();
    }
}


Foam::scalar Foam::smoothingModels::chebyshev::stageSeconds
(
    UPtrList<volScalarField>& psis,
    const surfaceScalarField& gammaf
) const
{
    const label nf = psis.size();
    if (!nf)
    {
        return 0;
    }

    // Copies of the fields (their patches, unregistered) and the stage's
    // work arrays, made before the clock starts
    PtrList<volScalarField> copies(nf);
    UPtrList<volScalarField> copyRefs(nf);
    PtrList<scalarField> prev(nf);
    PtrList<scalarField> lap(nf);
    PtrList<scalarField> result(nf);
    forAll(psis, j)
    {
        copies.set
        (
            j,
            new volScalarField
            (
                IOobject
                (
                    "chebyshevStageTrial" + Foam::name(j),
                    mesh_.time().timeName(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE,
                    false
                ),
                psis[j]
            )
        );
        copyRefs.set(j, &copies[j]);
        prev.set(j, new scalarField(psis[j].primitiveField()));
        lap.set(j, new scalarField(mesh_.nCells(), Zero));
        result.set(j, new scalarField(mesh_.nCells(), Zero));
    }
    // The matrix of the fields themselves (the cache smooth() uses)
    tmp<fvScalarMatrix> storage;
    const fvScalarMatrix& L = laplacianMatrix(psis[0], gammaf, storage);
    buildStencil(L);
    const scalarField r(mesh_.nCells(), scalar(1e-30));

    if (onRows(nf))
    {
        // The stage smoothRows runs: the fields interleaved
        const scalarField x(interleaved(psis));
        scalarField p(x);
        scalarField y(x.size(), Zero);
        clockTime clock;
        rows_->fusedStageInterleaved
        (
            nf, x.cdata(), p.data(), y.data(), r.cdata(), 2, 1, 0.5
        );
        return returnReduce(scalar(clock.elapsedTime()), maxOp<scalar>());
    }

    clockTime clock;
    stage(L, copyRefs, prev, lap, result, r, 1, 0.5);
    return returnReduce(scalar(clock.elapsedTime()), maxOp<scalar>());
}


Foam::label Foam::smoothingModels::chebyshev::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    UPtrList<volScalarField> psis(1);
    psis.set(0, &psi);
    return smoothAll(psis, gammaf, tau)[0];
}


Foam::labelList Foam::smoothingModels::chebyshev::smoothAll
(
    UPtrList<volScalarField>& psis,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    const label nf = psis.size();
    const labelList noSolves(nf, Zero);
    if (!nf)
    {
        return noSolves;
    }

    tmp<fvScalarMatrix> storage;
    const fvScalarMatrix& L = laplacianMatrix(psis[0], gammaf, storage);
    const scalar lambdaMax = spectralBound(L, psis[0]);
    const scalar a = tau*lambdaMax/2;
    const scalarList w(weights(a, tolerance_));
    const label K = w.size() - 1;
    if (K > maxStages_)
    {
        FatalErrorInFunction
            << "chebyshev: tau*lambdaMax/2 = " << a << " needs " << K
            << " matrix products, above maxStages " << maxStages_
            << "; use richardson" << exit(FatalError);
    }
    nStagesUsed_ = K;
    aUsed_ = a;
    limited_ = 0;
    if (K == 0)
    {
        return noSolves;
    }

    // Z x = x + r*lap(x), r = (2/lambdaMax)/V; T0 = seed, T1 = Z seed,
    // T(k+1) = 2 Z Tk - T(k-1); psis hold Tk (their coupled boundary values
    // kept up to date), prev holds T(k-1).  All fields advance together:
    // one face loop and one cell loop per stage.
    const label n = mesh_.nCells();
    const scalarField r((2/lambdaMax)/mesh_.V().field());
    buildStencil(L);
    if (onRows(nf))
    {
        return smoothRows(psis, w, r);
    }
    PtrList<scalarField> result(nf);
    PtrList<scalarField> prev(nf);
    PtrList<scalarField> lap(nf);
    boolList nonNegative(nf);
    forAll(psis, j)
    {
        const scalarField& seed = psis[j].primitiveField();
        // A non-negative seed (up to round-off: a seeding's 1 - sum of
        // its weights)
        nonNegative[j] = gMin(seed) >= -1e-12*gMax(mag(seed));
        result.set(j, new scalarField(w[0]*seed));
        prev.set(j, new scalarField(seed));
    }

    // A closed lattice's one-pass stage needs no work array
    const bool onePass = stencil_.valid() && stencil_->closed();
    forAll(psis, j)
    {
        lap.set(j, new scalarField(onePass ? 0 : n, Zero));
    }
    for (label k = 0; k < K; ++k)
    {
        stage(L, psis, prev, lap, result, r, k, w[k + 1]);
    }

    forAll(psis, j)
    {
        psis[j].primitiveFieldRef() = result[j];
        finishField(psis[j], nonNegative[j], j);
    }

    return noSolves;
}


Foam::labelList Foam::smoothingModels::chebyshev::smoothRows
(
    UPtrList<volScalarField>& psis,
    const scalarList& w,
    const scalarField& r
) const
{
    // As smoothAll, on the rows of a mesh whose boundary adds nothing: the
    // fields interleaved (cell i's field j at i*nf + j) for the K stages,
    // no boundary values needed between them; the same arithmetic per
    // field as the LDU face loop, so the same bits
    const label nf = psis.size();
    const label n = mesh_.nCells();
    const label K = w.size() - 1;
    scalarField x(interleaved(psis));
    boolList nonNegative(nf);
    forAll(psis, j)
    {
        const scalarField& seed = psis[j].primitiveField();
        nonNegative[j] = gMin(seed) >= -1e-12*gMax(mag(seed));
    }
    scalarField prev(x);
    scalarField result(w[0]*x);
    for (label k = 0; k < K; ++k)
    {
        rows_->fusedStageInterleaved
        (
            nf, x.cdata(), prev.data(), result.data(), r.cdata(),
            k ? 2 : 1, k ? 1 : 0, w[k + 1]
        );
        x.swap(prev);
    }
    x.clear();
    prev.clear();

    forAll(psis, j)
    {
        scalarField& u = psis[j].primitiveFieldRef();
        for (label i = 0; i < n; ++i)
        {
            u[i] = result[i*nf + j];
        }
        finishField(psis[j], nonNegative[j], j);
    }
    return labelList(nf, Zero);
}


void Foam::smoothingModels::chebyshev::finishField
(
    volScalarField& psi,
    const bool nonNegative,
    const label j
) const
{
    const scalar moved = (limit_ && nonNegative) ? limitPositive(psi) : 0;
    if (j == 0)
    {
        limited_ = moved;
    }
    psi.correctBoundaryConditions();
}


Foam::tmp<Foam::scalarField> Foam::smoothingModels::chebyshev::interleaved
(
    const UPtrList<volScalarField>& psis
) const
{
    const label nf = psis.size();
    const label n = mesh_.nCells();
    tmp<scalarField> tx(new scalarField(n*nf));
    scalarField& x = tx.ref();
    forAll(psis, j)
    {
        const scalarField& f = psis[j].primitiveField();
        for (label i = 0; i < n; ++i)
        {
            x[i*nf + j] = f[i];
        }
    }
    return tx;
}


Foam::scalar Foam::smoothingModels::chebyshev::limitPositive
(
    volScalarField& psi
) const
{
    // Negatives to zero, the positive part scaled by one factor so that
    // the total is unchanged; returns the moved mass over the total
    scalarField& u = psi.primitiveFieldRef();
    const scalarField& V = mesh_.V().field();
    scalar negative = 0;
    scalar positive = 0;
    forAll(u, i)
    {
        if (u[i] < 0)
        {
            negative -= u[i]*V[i];
        }
        else
        {
            positive += u[i]*V[i];
        }
    }
    reduce(negative, sumOp<scalar>());
    reduce(positive, sumOp<scalar>());
    if (!(negative > 0 && positive > 0))
    {
        return 0;
    }
    const scalar f = max(scalar(0), (positive - negative)/positive);
    forAll(u, i)
    {
        u[i] = u[i] < 0 ? 0 : f*u[i];
    }
    return negative/max(positive - negative, VSMALL);
}


// ************************************************************************* //
