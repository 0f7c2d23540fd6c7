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

#define LAMMPS_LIB_MPI
#include <mpi.h>
#include <lammps/library.h>

#include "lammpsEngine.H"
#include "Pstream.H"
#include "IFstream.H"
#include "OSspecific.H"
#include "error.H"
#include "mathematicalConstants.H"

#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <string>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- The script and log of the LAMMPS instance whose errors are forwarded
std::string forwardScript;
std::string forwardLog;
bool forwardActive = false;
bool forwardMaster = true;

//- At exit while LAMMPS runs (LAMMPS ended the process on an error): the
//  ERROR and Last command lines of its log to stderr
void forwardLammpsError()
{
    if (!forwardActive || !forwardMaster)
    {
        return;
    }
    std::ifstream is(forwardLog.c_str());
    std::string line, err, last;
    while (std::getline(is, line))
    {
        if (line.compare(0, 5, "ERROR") == 0)
        {
            err = line;
        }
        else if (line.compare(0, 13, "Last command:") == 0)
        {
            last = line;
        }
    }
    std::fprintf
    (
        stderr,
        "\n--> FOAM FATAL ERROR:\nLAMMPS stopped on the input script %s\n"
        "    %s\n    %s\n    (LAMMPS log: %s)\n\n",
        forwardScript.c_str(),
        err.empty() ? "(no ERROR line in the log)" : err.c_str(),
        last.c_str(),
        forwardLog.c_str()
    );
    std::fflush(stderr);
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::lammpsEngine::fail(const std::string& msg) const
{
    FatalErrorInFunction
        << "LAMMPS input script " << script_ << ": " << msg.c_str() << nl
        << "    nothing written" << exit(FatalError);
}


void Foam::lammpsEngine::command(const std::string& cmd)
{
    forwardActive = true;
    lammps_command(lmp_, cmd.c_str());
    forwardActive = false;
}


double** Foam::lammpsEngine::atom2(const char* name) const
{
    return static_cast<double**>(lammps_extract_atom(lmp_, name));
}


double* Foam::lammpsEngine::atom1(const char* name) const
{
    return static_cast<double*>(lammps_extract_atom(lmp_, name));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::lammpsEngine::lammpsEngine
(
    const fileName& script,
    const fileName& log,
    const word& group,
    const fileName& restart
)
:
    lmp_(nullptr),
    script_(script),
    log_(log),
    group_(group),
    fixId_("diffusionLammpsFoam_fluid"),
    nRun_(0),
    setup_(true)
{
    if (!isFile(script_))
    {
        FatalErrorInFunction
            << "LAMMPS input script " << script_ << " not found"
            << " (key inputScript of constant/lammpsCouplingDict)" << nl
            << "    nothing written" << exit(FatalError);
    }

    std::string logArg(log_);
    std::string restartArg(restart.empty() ? "none" : restart.c_str());
    const char* args[] =
        {"diffusionLammpsFoam", "-log", logArg.c_str(), "-screen", "none",
         "-nocite", "-var", "restart", restartArg.c_str(),
         "-var", "restarting", restart.empty() ? "0" : "1"};
    const int nArgs = 12;

    forwardScript = script_;
    forwardLog = log_;
    forwardMaster = Pstream::master();
    static bool registered = false;
    if (!registered)
    {
        std::atexit(forwardLammpsError);
        registered = true;
    }

    forwardActive = true;
    if (Pstream::parRun())
    {
        lmp_ = lammps_open(nArgs, const_cast<char**>(args), MPI_COMM_WORLD, nullptr);
    }
    else
    {
        lmp_ = lammps_open_no_mpi(nArgs, const_cast<char**>(args), nullptr);
    }
    forwardActive = false;
    if (!lmp_)
    {
        fail("LAMMPS could not be started");
    }

    forwardActive = true;
    lammps_file(lmp_, script_.c_str());
    forwardActive = false;

    const char* units =
        static_cast<const char*>(lammps_extract_global(lmp_, "units"));
    if (!units || std::string(units) != "si")
    {
        fail
        (
            "units " + std::string(units ? units : "(none)")
          + ": the coupling needs units si (OpenFOAM's SI fields)"
        );
    }
    if (!lammps_extract_atom(lmp_, "radius"))
    {
        fail("no per-atom radius: the coupling needs atom_style sphere");
    }
    if (nAtoms() < 1)
    {
        fail("no atoms after the script (create or read atoms in it)");
    }
    if (lammps_has_id(lmp_, "group", group_.c_str()) != 1)
    {
        fail("no group " + group_ + " (key group of lammpsCouplingDict)");
    }

    command
    (
        "fix " + fixId_ + " " + group_ + " external pf/array 1"
    );

    // Membership of the coupled group, evaluated per step
    command("variable " + fixId_ + "_in atom gmask(" + group_ + ")");
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::lammpsEngine::~lammpsEngine()
{
    if (lmp_)
    {
        lammps_close(lmp_);

        // Serial: LAMMPS started MPI (lammps_open_no_mpi), so it ends it
        if (!Pstream::parRun())
        {
            lammps_mpi_finalize();
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::lammpsEngine::deltaT() const
{
    return *static_cast<double*>(lammps_extract_global(lmp_, "dt"));
}


Foam::label Foam::lammpsEngine::stepsPer(const scalar deltaT) const
{
    const scalar ratio = deltaT/this->deltaT();
    const label n = std::lround(ratio);
    if (n < 1 || mag(ratio - n) > 1e-9*ratio)
    {
        FatalErrorInFunction
            << "The fluid time step " << deltaT << " s is not a whole number"
            << " of LAMMPS timesteps " << this->deltaT() << " s (ratio "
            << ratio << "): set deltaT in system/controlDict or timestep in "
            << script_ << " so that it is" << nl
            << "    nothing written" << exit(FatalError);
    }
    return n;
}


Foam::label Foam::lammpsEngine::nAtoms() const
{
    return label(lammps_get_natoms(lmp_) + 0.5);
}


Foam::boundBox Foam::lammpsEngine::box() const
{
    double lo[3], hi[3], xy, yz, xz;
    int periodic[3], changes;
    lammps_extract_box(lmp_, lo, hi, &xy, &yz, &xz, periodic, &changes);
    return boundBox(point(lo[0], lo[1], lo[2]), point(hi[0], hi[1], hi[2]));
}


Foam::label Foam::lammpsEngine::nLocal() const
{
    return lammps_extract_setting(lmp_, "nlocal");
}


void Foam::lammpsEngine::atoms
(
    vectorField& x,
    vectorField& v,
    scalarField& d,
    labelList& id
) const
{
    const label n = nLocal();
    double** xp = atom2("x");
    double** vp = atom2("v");
    double* rp = atom1("radius");
    const int* ip = static_cast<int*>(lammps_extract_atom(lmp_, "id"));

    x.setSize(n);
    v.setSize(n);
    d.setSize(n);
    id.setSize(n);
    for (label i = 0; i < n; ++i)
    {
        x[i] = vector(xp[i][0], xp[i][1], xp[i][2]);
        v[i] = vector(vp[i][0], vp[i][1], vp[i][2]);
        d[i] = 2*rp[i];
        id[i] = ip[i];
    }
}


Foam::scalarField Foam::lammpsEngine::densities() const
{
    const label n = nLocal();
    const double* mp = atom1("rmass");
    const double* rp = atom1("radius");
    if (!mp)
    {
        fail("no per-atom mass rmass: the coupling needs atom_style sphere");
    }
    scalarField rho(n);
    for (label i = 0; i < n; ++i)
    {
        rho[i] = mp[i]/(4.0/3.0*constant::mathematical::pi*pow3(rp[i]));
    }
    return rho;
}


Foam::boolList Foam::lammpsEngine::inGroup() const
{
    const label n = nLocal();
    boolList in(n, true);
    if (group_ == "all")
    {
        return in;
    }
    const std::string name(fixId_ + "_in");
    double* mask = static_cast<double*>
    (
        lammps_extract_variable(lmp_, name.c_str(), group_.c_str())
    );
    for (label i = 0; i < n; ++i)
    {
        in[i] = mask[i] > 0.5;
    }
    lammps_free(mask);
    return in;
}


void Foam::lammpsEngine::setForce(const vectorField& f)
{
    double** fe = lammps_fix_external_get_force(lmp_, fixId_.c_str());
    if (!fe && f.size())
    {
        fail("the fix " + fixId_ + " has no force array");
    }
    // A run without setup (pre no) starts from the forces of the last
    // step, which hold the previous fluid force: swap it for the new one
    // there too, so that the first half-kick uses it (as a setup would)
    double** fa = setup_ ? nullptr : atom2("f");
    forAll(f, i)
    {
        for (direction d = 0; d < 3; ++d)
        {
            if (fa)
            {
                fa[i][d] += f[i][d] - fe[i][d];
            }
            fe[i][d] = f[i][d];
        }
    }
}


void Foam::lammpsEngine::run(const label n)
{
    // The first run, and the first after a restart file was written (which
    // re-neighbours), set LAMMPS up (neighbour lists, forces); the others
    // continue without a new setup, so that a sequence of runs is one run
    command
    (
        "run " + std::to_string(n)
      + (setup_ ? " post no" : " pre no post no")
    );
    setup_ = false;
    nRun_ += n;
}


void Foam::lammpsEngine::writeRestart(const fileName& file)
{
    command("write_restart " + file);
    setup_ = true;
}


// ************************************************************************* //
