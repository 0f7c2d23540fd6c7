/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Class
    Foam::runSummary

Description
    A machine-readable run summary: a dictionary of numbers, words, lists
    and sub-dictionaries (insertion order kept), written as JSON by the
    master processor, atomically (temporary file, then rename).

SourceFiles
    runSummary.C

\*---------------------------------------------------------------------------*/

#ifndef runSummary_H
#define runSummary_H

#include "dictionary.H"
#include "fileName.H"
#include "scalarList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class runSummary Declaration
\*---------------------------------------------------------------------------*/

class runSummary
:
    public dictionary
{
    // Private Member Functions

        //- Write a dictionary as a JSON object
        static void writeJSON(Ostream& os, const dictionary& dict, label indent);


public:

    // Constructors

        //- Default construct
        runSummary() = default;


    // Member Functions

        //- Write as JSON to file (master only; atomic)
        bool writeJSON(const fileName& file) const;

        //- Peak resident memory of each rank so far [MB] (VmHWM of
        //  /proc/self/status; 0 where it cannot be read), on every rank
        static List<scalar> peakMemoryPerRank();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
