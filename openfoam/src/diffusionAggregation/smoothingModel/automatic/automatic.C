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

#include "automatic.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{
    defineTypeNameAndDebug(automatic, 0);
    addToRunTimeSelectionTable(smoothingModel, automatic, dictionary);
}
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

// The aggregation dictionary as the integrators read it: their
// coefficients from autoCoeffs, the fallback's solver tolerance 1e-14
// unless the user gave a solver.  DIC is an incomplete factorisation of
// each processor's block, so a solve stopped early stops at an iterate that
// depends on the decomposition: measured serial vs 2 ranks on a graded box
// (36000 cells, corrected Laplacian, b = 10 d_p), 3.3e-4 at tolerance 1e-6,
// 3.4e-11 at 1e-13, 4.8e-12 at 1e-14 (2.5 times the iterations of 1e-6);
// on a rod of aspect ratio 100 4e-3 at 1e-6, 7.6e-11 at 1e-14 and no less
// at 1e-16 (the round-off of that ill-conditioned system)
static dictionary delegateDict
(
    const dictionary& dict,
    const dictionary& autoCoeffs
)
{
    dictionary d(dict);

    dictionary cheb;
    cheb.add("tolerance", autoCoeffs.getOrDefault<scalar>("tolerance", 1e-3));
    cheb.add("limit", true);
    d.set("chebyshevCoeffs", cheb);

    dictionary rich;
    rich.add("nSteps", 6);
    rich.add("limit", true);
    d.set("richardsonCoeffs", rich);

    if (!dict.found("solver"))
    {
        dictionary solver;
        solver.add("solver", "PCG");
        solver.add("preconditioner", "DIC");
        solver.add("tolerance", 1e-14);
        solver.add("relTol", 0.0);
        d.set("solver", solver);
    }
    return d;
}

} // End namespace Foam


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModels::automatic::automatic
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    smoothingModel(typeName, dict, mesh),
    maxStages_(coeffs_.getOrDefault<label>("maxStages", 100000)),
    measureAbove_(coeffs_.getOrDefault<label>("measureAbove", 48)),
    costRatio_(coeffs_.getOrDefault<scalar>("costRatio", 0.5)),
    chebyshev_(),
    richardson_(),
    chosen_(nullptr),
    reason_(),
    aUsed_(0),
    costs_()
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"tolerance", "maxStages", "measureAbove", "costRatio"}),
        typeName + "Coeffs"
    );

    const scalar tol = coeffs_.getOrDefault<scalar>("tolerance", 1e-3);
    if (!(tol > 0 && tol < 0.5))
    {
        FatalIOErrorInFunction(coeffs_)
            << "tolerance must be in (0, 0.5), got " << tol
            << exit(FatalIOError);
    }
    if (!(costRatio_ > 0))
    {
        FatalIOErrorInFunction(coeffs_)
            << "costRatio must be > 0, got " << costRatio_
            << exit(FatalIOError);
    }
    if (measureAbove_ < 0)
    {
        FatalIOErrorInFunction(coeffs_)
            << "measureAbove must be >= 0, got " << measureAbove_
            << exit(FatalIOError);
    }
    if (maxStages_ < 1)
    {
        FatalIOErrorInFunction(coeffs_)
            << "maxStages must be >= 1, got " << maxStages_
            << exit(FatalIOError);
    }

    // The integrators' own coefficients are auto's to set: a user's are not
    // read (say so rather than drop them silently)
    for (const char* key : {"chebyshevCoeffs", "richardsonCoeffs"})
    {
        if (dict.found(key))
        {
            WarningInFunction
                << "smoothing auto sets chebyshev's and richardson's"
                << " coefficients itself: " << key << " in "
                << dict.name() << " is not read (autoCoeffs { tolerance"
                << " measureAbove costRatio maxStages } are auto's keys;"
                << " select that"
                << " model to use its coefficients)" << endl;
        }
    }

    const dictionary d(delegateDict(dict, coeffs_));
    if (matrixIsLinear())
    {
        chebyshev_.reset(new chebyshev(d, mesh));
    }
    richardson_.reset(new richardson(d, mesh));
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::smoothingModels::automatic::nSteps() const
{
    return chosen_ ? chosen_->nSteps() : 0;
}


void Foam::smoothingModels::automatic::clearCache() const
{
    smoothingModel::clearCache();
    if (chebyshev_.valid()) chebyshev_->clearCache();
    richardson_->clearCache();
    chosen_ = nullptr;
}


const Foam::smoothingModel& Foam::smoothingModels::automatic::choose
(
    UPtrList<volScalarField>& psis,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    if (!chebyshev_.valid())
    {
        chosen_ = &richardson_();
        aUsed_ = 0;
        reason_ =
            "the Laplacian \"" + laplacian_ + "\" has an explicit correction"
            " (chebyshev needs the matrix operator)";
        return *chosen_;
    }

    const scalar a = chebyshev_->spectralWidth(psis[0], gammaf, tau);
    if (chosen_ && a == aUsed_)
    {
        // The same operator as the last call (a time series, the next
        // step of a solver): the choice stands
        return *chosen_;
    }
    const label K = chebyshev_->stages(a);
    aUsed_ = a;
    costs_.clear();

    OStringStream os;
    os.precision(4);
    os  << "tau*lambdaMax/2 = " << a << " (b/dx = "
        << std::sqrt(2*a/max(mesh_.nSolutionD(), 1)) << " at the smallest"
        << " cells): chebyshev needs " << K << " matrix products";
    const label nSolves = richardson_->nSteps();

    if (K <= measureAbove_)
    {
        chosen_ = &chebyshev_();
        reason_ =
            os.str() + ", not above measureAbove "
          + Foam::name(measureAbove_) + ": chebyshev, not measured";
        return *chosen_;
    }
    if (K > maxStages_)
    {
        chosen_ = &richardson_();
        reason_ =
            os.str() + ", above maxStages " + Foam::name(maxStages_)
          + ": richardson (" + Foam::name(nSolves)
          + " implicit solves, PCG adapts to the spectrum), not measured";
        return *chosen_;
    }

    // Measured: one stage of chebyshev on these fields, and richardson's
    // first (largest) implicit step of the first field with at most
    // K/nSolves iterations.  A PCG iteration costs at least one matrix
    // product, so a step that needs more than that makes nSolves solves a
    // field dearer than K stages: chebyshev, without finishing the trial.
    const label nf = psis.size();
    const scalar stage = chebyshev_->stageSeconds(psis, gammaf);
    const label cap = max(label(1), label(std::ceil(scalar(K)/nSolves)));
    scalar assembly = 0;
    scalar solve = 0;
    const label nIter =
        richardson_->trialStep(psis[0], gammaf, tau, cap, assembly, solve);

    const scalar chebyshevCost = K*stage;
    costs_.add("chebyshevStageSeconds", stage);
    costs_.add("chebyshevSeconds", chebyshevCost);
    costs_.add("trialIterations", nIter);
    costs_.add("trialIterationLimit", cap);
    costs_.add("trialAssemblySeconds", assembly);
    costs_.add("trialSolveSeconds", solve);
    costs_.add("costRatio", costRatio_);

    os  << " (" << chebyshevCost << " s at " << stage << " s a stage of "
        << nf << " field(s))";
    if (nIter >= cap)
    {
        chosen_ = &chebyshev_();
        reason_ =
            os.str() + "; richardson's first implicit step did not converge"
            " within " + Foam::name(cap) + " iterations (K/"
          + Foam::name(nSolves) + "): its " + Foam::name(nSolves)
          + " solves a field cost more: chebyshev, measured";
        return *chosen_;
    }

    // The coarse step's operator is cached now; the fine one is assembled
    // once more.  The coarse step takes the most iterations, so this
    // overestimates richardson a little.
    const scalar richardsonCost = assembly + nSolves*nf*solve;
    costs_.add("richardsonSeconds", richardsonCost);
    OStringStream cmp;
    cmp.precision(4);
    cmp << "; richardson " << richardsonCost << " s (" << nSolves
        << " solves a field, its first step " << nIter << " iterations in "
        << solve << " s)";
    // richardson only below costRatio of chebyshev: at N = 6 its error is
    // about 4 times chebyshev's at 1e-3, so at the same error it needs about
    // twice the solves; the margin also keeps timing noise from making a
    // serial and a parallel run of one case pick differently
    if (richardsonCost < costRatio_*chebyshevCost)
    {
        chosen_ = &richardson_();
        reason_ = os.str() + cmp.str() + ": richardson, measured";
    }
    else
    {
        chosen_ = &chebyshev_();
        reason_ =
            os.str() + cmp.str()
          + ": chebyshev, measured (richardson only below costRatio "
          + Foam::name(costRatio_) + " of it)";
    }
    return *chosen_;
}


Foam::label Foam::smoothingModels::automatic::smooth
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    UPtrList<volScalarField> psis(1);
    psis.set(0, &psi);
    return choose(psis, gammaf, tau).smooth(psi, gammaf, tau);
}


Foam::labelList Foam::smoothingModels::automatic::smoothAll
(
    UPtrList<volScalarField>& psis,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    if (psis.empty())
    {
        return labelList();
    }
    return choose(psis, gammaf, tau).smoothAll(psis, gammaf, tau);
}


void Foam::smoothingModels::automatic::describe(dictionary& dict) const
{
    if (chosen_ == chebyshev_.get())
    {
        chebyshev_->describe(dict);
    }
    else
    {
        dict.add("model", richardson::typeName);
        dict.add("solves", richardson_->nSteps());
        dict.add("tauLambdaMaxHalf", aUsed_);
    }
    if (!costs_.empty())
    {
        dict.add("measured", costs_);
    }
    dict.add("reason", reason_);
}


// ************************************************************************* //
