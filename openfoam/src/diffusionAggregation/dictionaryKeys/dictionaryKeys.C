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

#include "dictionaryKeys.H"
#include "IOstreams.H"

#include <cctype>

// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

Foam::label Foam::dictionaryKeys::distance(const word& a, const word& b)
{
    labelList prev(b.size() + 1);
    labelList curr(b.size() + 1);
    forAll(prev, j)
    {
        prev[j] = j;
    }
    for (std::string::size_type i = 0; i < a.size(); ++i)
    {
        curr[0] = i + 1;
        for (std::string::size_type j = 0; j < b.size(); ++j)
        {
            const label cost =
                (std::tolower(a[i]) == std::tolower(b[j])) ? 0 : 1;
            curr[j + 1] =
                min(min(prev[j + 1] + 1, curr[j] + 1), prev[j] + cost);
        }
        prev = curr;
    }
    return prev[b.size()];
}


Foam::word Foam::dictionaryKeys::nearest
(
    const word& key,
    const wordList& valid
)
{
    const label allowed = max(label(2), label(key.size()/3));
    word best;
    label bestDistance = allowed + 1;
    for (const word& v : valid)
    {
        const label d = distance(key, v);
        if (d < bestDistance)
        {
            best = v;
            bestDistance = d;
        }
    }
    return best;
}


void Foam::dictionaryKeys::check
(
    const dictionary& dict,
    const wordList& valid,
    const word& where
)
{
    for (const entry& e : dict)
    {
        const word& key = e.keyword();
        if (key == "FoamFile" || valid.found(key))
        {
            continue;
        }

        const word near(nearest(key, valid));
        wordList sorted(valid);
        Foam::sort(sorted);
        string list("(");
        forAll(sorted, i)
        {
            if (!i || sorted[i] != sorted[i - 1])
            {
                list += (i ? " " : "") + sorted[i];
            }
        }
        list += ")";

        FatalIOErrorInFunction(dict)
            << "Unknown key '" << key << "' in " << where;
        if (!near.empty())
        {
            FatalIOError << " (did you mean '" << near << "'?)";
        }
        FatalIOError
            << "; valid keys: " << list.c_str()
            << exit(FatalIOError);
    }
}


bool Foam::dictionaryKeys::twoWay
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


Foam::wordList Foam::dictionaryKeys::linearSolverKeys()
{
    return wordList
    ({
        // lduMatrix::solver, smoothSolver, preconditioners
        "solver", "preconditioner", "smoother", "tolerance", "relTol",
        "maxIter", "minIter", "nSweeps", "log",
        // GAMGSolver
        "cacheAgglomeration", "nPreSweeps", "preSweepsLevelMultiplier",
        "maxPreSweeps", "nPostSweeps", "postSweepsLevelMultiplier",
        "maxPostSweeps", "nFinestSweeps", "interpolateCorrection",
        "scaleCorrection", "directSolveCoarsest", "nVcycles",
        // GAMG agglomeration
        "agglomerator", "nCellsInCoarsestLevel", "mergeLevels", "nLevels",
        "processorAgglomerator"
    });
}


Foam::wordList Foam::dictionaryKeys::functionObjectKeys()
{
    return wordList
    ({
        "type", "libs", "functionObjectLibs", "enabled", "log", "region",
        "subRegion", "executeControl", "executeInterval", "writeControl",
        "writeInterval", "outputControl", "outputInterval", "timeStart",
        "timeEnd", "triggerStart", "triggerEnd", "controlMode",
        "deltaTCoeff", "nStepsToStartTimeChange"
    });
}


// ************************************************************************* //
