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

class fvMesh;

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

        //- The summary as JSON text
        std::string json() const;

        //- Write as JSON to file (master only): written whole to a
        //  temporary file, checked, then renamed into place
        bool writeJSON(const fileName& file) const;

        //- The entries every run's summary starts with: time, cloud,
        //  nProcs, nCells, seeding, smoothing
        void addHeader
        (
            const fvMesh& mesh,
            const word& cloudName,
            const word& seeding,
            const word& smoothing
        );

        //- Peak resident memory of each rank so far [MB] (VmHWM of
        //  /proc/self/status; 0 where it cannot be read), on every rank
        static List<scalar> peakMemoryPerRank();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
