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
    maxStages_(coeffs_.getOrDefault<label>("maxStages", 400)),
    chebyshev_(),
    richardson_(),
    chosen_(nullptr),
    reason_(),
    aUsed_(0)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"tolerance", "maxStages"}),
        typeName + "Coeffs"
    );

    const scalar tol = coeffs_.getOrDefault<scalar>("tolerance", 1e-3);
    if (!(tol > 0 && tol < 0.5))
    {
        FatalIOErrorInFunction(coeffs_)
            << "tolerance must be in (0, 0.5), got " << tol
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
                << " maxStages } are auto's keys; select that model to use"
                << " its coefficients)" << endl;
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
}


const Foam::smoothingModel& Foam::smoothingModels::automatic::choose
(
    volScalarField& psi,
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

    const scalar a = chebyshev_->spectralWidth(psi, gammaf, tau);
    const label K = chebyshev_->stages(a);
    aUsed_ = a;

    OStringStream os;
    os  << "tau*lambdaMax/2 = " << a << " (b/dx = "
        << std::sqrt(2*a/max(mesh_.nSolutionD(), 1)) << " at the smallest"
        << " cells): chebyshev needs " << K << " matrix products";
    if (K <= maxStages_)
    {
        chosen_ = &chebyshev_();
        reason_ = os.str() + ", within maxStages " + Foam::name(maxStages_);
    }
    else
    {
        chosen_ = &richardson_();
        reason_ =
            os.str() + ", above maxStages " + Foam::name(maxStages_)
          + ": richardson (9 implicit solves, PCG adapts to the spectrum)";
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
    return choose(psi, gammaf, tau).smooth(psi, gammaf, tau);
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
    return choose(psis[0], gammaf, tau).smoothAll(psis, gammaf, tau);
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
    dict.add("reason", reason_);
}


// ************************************************************************* //
