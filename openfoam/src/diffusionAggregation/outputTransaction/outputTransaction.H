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
    Foam::outputTransaction

Description
    Every output of one written time (fields on every rank, the values
    sampled at the particles, the JSON summary) published as one set: a run
    killed or failing at any instant leaves the complete old set or the
    complete new one.

    1. stage:  each file is written whole to a staging folder outside the
               inputs, postProcessing/<owner>/.transaction-<time>/new/<path>
               (<path> relative to the case), with every write(), fsync()
               and close() checked; any failure on any rank: the staging
               folder is removed, nothing in the case changed.
    2. commit: the destinations' folders made and checked writable; each
               file already in place hard-linked into .../old/<path> (the
               old set, for a roll back); then the master writes the file
               COMMIT (the list of paths, written whole, then renamed into
               place): from here on the new set is the result.
    3. publish: each rank renames its staged files into place; the master
               removes the staging folder.  A rename that fails rolls every
               rank back to the old set (a file ROLLBACK marks it) and the
               run stops with an error.

    A staging folder left by a killed run is finished by the next run of
    the same owner on the case (recover(), called before anything is
    read): with COMMIT the new set is published, with ROLLBACK the old one
    is restored, with neither the staging folder is removed.  The Python
    readers refuse a case whose staging folder holds COMMIT or ROLLBACK.

    Fault injection for tests: the environment variable DIFFAGG_FAULT,
    "fail:N[:rank]" (the N-th step fails as if the disk were full) or
    "kill:N[:rank]" (SIGKILL before the N-th step); rank defaults to 0.
    A step is one file written, linked, renamed or removed, or a folder
    made or checked.  With DIFFAGG_FAULT set, reportSteps() prints each
    rank's count ("fault injection: N steps") at the end of a run.

SourceFiles
    outputTransaction.C

\*---------------------------------------------------------------------------*/

#ifndef outputTransaction_H
#define outputTransaction_H

#include "Time.H"
#include "regIOobject.H"
#include "DynamicList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                     Class outputTransaction Declaration
\*---------------------------------------------------------------------------*/

class outputTransaction
{
    // Private Data

        //- The case (the undecomposed one in parallel)
        const fileName root_;

        //- The time written
        const word timeName_;

        //- The staging folder
        const fileName stage_;

        //- This rank's staged files: paths relative to root_
        DynamicList<fileName> files_;

        //- The first failure on this rank
        string error_;


    // Private Member Functions

        //- The path of file relative to root_ (fatal if outside)
        fileName relative(const fileName& file) const;

        //- Every rank: was there a failure anywhere?  The messages go to
        //  the master
        bool anyFailed(string& messages) const;

        //- Remove the staging folder (master) and stop with the messages
        void abort
        (
            const string& what,
            const string& fate,
            const string& messages
        ) const;


public:

    // Static Member Functions

        //- The staging folder of an owner and a time in a case
        static fileName stagingFolder
        (
            const fileName& root,
            const word& owner,
            const word& timeName
        );

        //- Finish what killed runs of this owner left in the case (master;
        //  collective: every rank waits); returns the folders handled
        static label recover(const Time& runTime, const word& owner);

        //- Write one file on its own: whole to <file>.partial (every
        //  write, fsync and close checked), then renamed into place;
        //  false (and nothing changed) on failure
        static bool writeFile(const fileName& file, const std::string& bytes);

        //- With DIFFAGG_FAULT set: print this rank's number of steps
        static void reportSteps();


    // Constructors

        //- Start a transaction for the current time of runTime; owner:
        //  the program or function object (its postProcessing folder)
        outputTransaction(const Time& runTime, const word& owner);

        //- No copy construct
        outputTransaction(const outputTransaction&) = delete;

        //- No copy assignment
        void operator=(const outputTransaction&) = delete;


    //- Destructor: an uncommitted transaction's staged files are removed
    ~outputTransaction();


    // Member Functions

        //- Stage the bytes of a file (this rank) for its final path
        void stage(const fileName& file, const std::string& bytes);

        //- Stage an object (a field) as its own write would: header, data,
        //  end divider, in the time's write format, for its objectPath()
        void stage(const regIOobject& io);

        //- Check that every rank staged everything, then commit and
        //  publish (collective); stops with an error, the old set intact,
        //  on any failure
        void commit();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
