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
    Foam::lammpsEngine

Description
    The DEM engine of diffusionLammpsFoam: one LAMMPS instance (Debian's
    liblammps, the C library interface of library.h) on the solver's ranks
    (MPI_COMM_WORLD in parallel, its own decomposition), driven by the
    user's input script.  The engine adds one

        fix <fixId> <group> external pf/array 1

    whose force array receives the fluid's force on each local atom, and
    advances LAMMPS by "run N pre no post no" per fluid step.

    A run that starts from a written time whose folder holds lammps.restart
    (written by writeRestart at every write time) gives the script the
    index variables restarting = 1 and restart = that file (else 0 and
    none); the script continues from it with, e.g.,
        if "${restarting}" then "read_restart ${restart}" "jump SELF model"

    The Debian library is built without C++ exceptions: an error in the
    script ends the process inside LAMMPS (exit code 1).  LAMMPS writes the
    message to its log file (log.lammps in the case), and an exit handler
    installed while LAMMPS runs forwards the ERROR and "Last command" lines
    of that log to standard error, naming the script.

SourceFiles
    lammpsEngine.C

\*---------------------------------------------------------------------------*/

#ifndef lammpsEngine_H
#define lammpsEngine_H

#include "fileName.H"
#include "vectorField.H"
#include "scalarField.H"
#include "labelList.H"
#include "boundBox.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class lammpsEngine Declaration
\*---------------------------------------------------------------------------*/

class lammpsEngine
{
    // Private Data

        //- The LAMMPS handle
        void* lmp_;

        //- The input script (absolute)
        fileName script_;

        //- The LAMMPS log file (absolute)
        fileName log_;

        //- The group the fluid acts on, and the fix's ID
        word group_;
        word fixId_;

        //- Steps run so far by the solver
        label nRun_;

        //- The next run sets LAMMPS up (pre yes)
        bool setup_;


    // Private Member Functions

        //- Fatal error naming the script
        void fail(const std::string& msg) const;

        //- A LAMMPS command (an error in it ends the process, forwarded)
        void command(const std::string& cmd);

        //- Per-atom double array (x, v: 3 columns; radius: 1)
        double** atom2(const char* name) const;
        double* atom1(const char* name) const;


public:

    // Constructors

        //- Open LAMMPS on the solver's ranks with the index variables
        //  restart (the restart file to continue from, or none) and
        //  restarting (1 or 0), run the
        //  input script, check units si, atom_style sphere, at least one
        //  atom, and add the fix
        lammpsEngine
        (
            const fileName& script,
            const fileName& log,
            const word& group,
            const fileName& restart
        );

        //- No copy construct
        lammpsEngine(const lammpsEngine&) = delete;

        //- No copy assignment
        void operator=(const lammpsEngine&) = delete;


    //- Destructor: closes LAMMPS
    ~lammpsEngine();


    // Member Functions

        //- LAMMPS's timestep [s]
        scalar deltaT() const;

        //- LAMMPS steps per fluid step deltaT: refused unless an integer
        label stepsPer(const scalar deltaT) const;

        //- Atoms in LAMMPS (all ranks)
        label nAtoms() const;

        //- The simulation box (global)
        boundBox box() const;

        //- Atoms on this rank
        label nLocal() const;

        //- Local atoms' positions, velocities, diameters, IDs
        void atoms
        (
            vectorField& x,
            vectorField& v,
            scalarField& d,
            labelList& id
        ) const;

        //- Local atoms' densities [kg/m3]: rmass over the sphere's volume
        scalarField densities() const;

        //- Local atoms in the coupled group
        boolList inGroup() const;

        //- Set the fix's force on each local atom [N]; before a run
        //  without setup, the atoms' force of the last step gets the
        //  change too, so that the new force acts from the run's first
        //  half-kick
        void setForce(const vectorField& f);

        //- Advance LAMMPS by n steps (the first run does LAMMPS's setup)
        void run(const label n);

        //- LAMMPS steps the solver has run
        label nRun() const { return nRun_; }

        //- Write a LAMMPS restart file (write_restart)
        void writeRestart(const fileName& file);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
