/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Namespace
    Foam::dictionaryKeys

Description
    Refusal of unknown keys: a dictionary's keywords checked against the
    keys its reader knows, so that a misspelled optional key is an error
    (listing the valid keys and suggesting the nearest one) instead of a
    silently used default.

    linearSolverKeys() are the keys OpenFOAM's linear solvers, smoothers,
    preconditioners and GAMG agglomerations read from a solver dictionary.

Usage
    \verbatim
    dictionaryKeys::check(coeffs, {"nSteps"}, "implicitEulerCoeffs");
    \endverbatim

SourceFiles
    dictionaryKeys.C

\*---------------------------------------------------------------------------*/

#ifndef dictionaryKeys_H
#define dictionaryKeys_H

#include "dictionary.H"
#include "wordList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace dictionaryKeys
{

//- The edit (Levenshtein) distance between two words
label distance(const word& a, const word& b);

//- The key of valid nearest to key (empty if none is within a third of
//  its length, at least 2 edits)
word nearest(const word& key, const wordList& valid);

//- A FatalIOError for the first keyword of dict that is not in valid,
//  naming where (e.g. "implicitEulerCoeffs"), the valid keys and the
//  nearest one
void check
(
    const dictionary& dict,
    const wordList& valid,
    const word& where
);

//- A keyword with two allowed words: false for the default (also when
//  the key is absent), true for the other, a FatalIOError naming both for
//  anything else
bool twoWay
(
    const dictionary& dict,
    const word& key,
    const word& dflt,
    const word& other
);

//- The keys of an OpenFOAM linear-solver dictionary
wordList linearSolverKeys();

//- The keys OpenFOAM's function objects read (type, libs, enabled, log,
//  region, time controls ...)
wordList functionObjectKeys();

} // End namespace dictionaryKeys
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
