/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).
    The fluid equations are DPMFoam's (OpenFOAM v1912, Copyright (C)
    2013-2016 OpenFOAM Foundation), shared with diffusionDPMFoam.

Application
    diffusionLammpsFoam

Group
    grpLagrangianSolvers

Description
    CFD-DEM with LAMMPS as the DEM engine: DPMFoam's continuous phase
    (carrier volume fraction, its flux, the momentum equation with the
    particles' semi-implicit source, PIMPLE; the same code as
    diffusionDPMFoam) coupled to the atoms of the user's LAMMPS input
    script (atom_style sphere, units si) through diffusion-based coarse
    graining, both ways:

      - atoms -> fluid: each step the atoms' positions, velocities and
        diameters go to the ranks owning their cells; their volume fraction
        and the reaction of the fluid's forces are seeded in the host cells
        and smoothed by Foam::coarseGraining (constant/diffusionAggregateDict,
        smoothing none: PCM);
      - fluid -> atoms: the carrier velocity and fraction they see are
        smoothed alike (Foam::carrierInterpolation, the interpolation
        sub-dictionary), sampled in the host cell; the drag model and the
        pressure-gradient force give each atom's force, written into a
        fix external pf/array; LAMMPS then runs deltaT/timestep steps.

Usage
    constant/lammpsCouplingDict (every key checked):
    \verbatim
    inputScript      in.lammps;     // LAMMPS input script (case-relative)
    group            all;           // atoms the fluid acts on (default all)
    drag             ErgunWenYu;    // ErgunWenYu | DiFelice | SyamlalOBrien
                                    // | none
    pressureGradient true;          // the force -V_p rho grad(p)
    alphaMax         0.63;          // packing limit: alpha.air >= 1 - alphaMax
    cloud            lammps;        // name of the x cloud written (default)
    solidFields      false;         // also alpha.<cloud> and alphaU.<cloud>:
                                    // the atoms' smoothed solid fraction and
                                    // momentum per volume, written (default
                                    // false)
    logEvery         1;             // the per-step lines every N steps
                                    // (default 1)
    \endverbatim
    Function objects of the controlDict run as in any solver (fieldAverage
    of alpha.air, p, alpha.<cloud>, alphaU.<cloud>; probes; ...).

    Log, every logEvery steps (with the time, the Courant number, the
    solvers' residuals and the execution time), the values of that step but
    the cost split, which sums the steps since the last logged one:
    \verbatim
    aggregation theta: atoms N particleSum .. cellSum .. relError .. min ..
        max .. clipped .. iterations .. maxAt (x y z)
    aggregation Su: particleSum (..) cellSum (..) relError .. iterations ..
    power balance: particles .. fluid .. relDifference ..
    cost: DEM .. locate+exchange .. aggregation .. interpolation .. fluid
        .. step .. s over N steps (LAMMPS steps .. a step)
    \endverbatim
    At each write time the atoms as the x cloud <time>/lagrangian/<cloud>
    and a LAMMPS restart file <time>/lammps.restart (in the case, not in
    processor<N>); at the end the JSON summary diffusionLammpsFoam.json in
    the case.  A run started from a written time with lammps.restart gives
    the script the variables restarting (1; else 0) and restart (the file).

\*---------------------------------------------------------------------------*/

#include "heapReuse.H"
#include "fvCFD.H"
#include "singlePhaseTransportModel.H"
#include "PhaseIncompressibleTurbulenceModel.H"
#include "pimpleControl.H"
#include "fullPrecision.H"
#include "coarseGraining.H"
#include "carrierInterpolation.H"
#include "cellLocator.H"
#include "atomExchange.H"
#include "lammpsEngine.H"
#include "dragModel.H"
#include "xCloudWriter.H"
#include "runSummary.H"
#include "clockTime.H"
#include "OStringStream.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    heapReuse::keepFreedMemory();

    argList::addNote
    (
        "CFD-DEM with LAMMPS as the DEM engine: DPMFoam's continuous phase"
        " coupled to the atoms of a LAMMPS input script through"
        " diffusion-based coarse graining (constant/lammpsCouplingDict,"
        " constant/diffusionAggregateDict)."
    );
    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "createTimeControls.H"
    #include "createFields.H"
    #include "initContinuityErrs.H"

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        stepClock.timeIncrement();

        // This step's lines in the log (every logEvery steps)
        const bool logStep = ((runTime.timeIndex() + 1) % logEvery == 0);
        SolverPerformance<scalar>::debug = logStep ? scalarSolverDebug : 0;
        SolverPerformance<vector>::debug = logStep ? vectorSolverDebug : 0;

        #include "readTimeControls.H"
        #include "CourantNo.H"
        #include "setDeltaT.H"

        ++runTime;

        if (logStep)
        {
            Info<< "Time = " << runTime.timeName() << nl << endl;
        }

        const label nDem = lammps.stepsPer(runTime.deltaTValue());

        continuousPhaseTransport.correct();
        muc = rhoc*continuousPhaseTransport.nu();

        #include "locateAtoms.H"
        #include "updateAlphac.H"
        alphacf = fvc::interpolate(alphac);
        alphaPhic = alphacf*phic;

        #include "couplingForces.H"

        costClock.timeIncrement();
        lammps.run(nDem);
        demTime = costClock.timeIncrement();

        #include "fluidSolve.H"
        fluidTime = costClock.timeIncrement();

        if (runTime.writeTime())
        {
            lammps.atoms(atomX, atomV, atomD, atomId);
            xCloud.write
            (
                atomId, atomX, atomD, atomV, atomF, lammps.densities()
            );
            // In the case's own time folder (LAMMPS's first rank writes it)
            if (Pstream::master())
            {
                mkDir(caseDir/runTime.timeName());
            }
            lammps.writeRestart
            (
                caseDir/runTime.timeName()/"lammps.restart"
            );
        }
        runTime.write();

        const scalar stepTime = stepClock.timeIncrement();
        totalDem += demTime;
        totalLocate += locateTime;
        totalAggregation += aggregationTime;
        totalInterpolation += interpolationTime;
        totalFluid += fluidTime;
        totalStep += stepTime;
        ++logged.steps;
        logged.dem += demTime;
        logged.locate += locateTime;
        logged.aggregation += aggregationTime;
        logged.interpolation += interpolationTime;
        logged.fluid += fluidTime;
        logged.step += stepTime;

        if (logStep)
        {
            // Summed over the steps since the last logged one
            Info<< "cost: DEM " << logged.dem
                << " locate+exchange " << logged.locate
                << " aggregation " << logged.aggregation
                << " interpolation " << logged.interpolation
                << " fluid " << logged.fluid << " step " << logged.step
                << " s over " << logged.steps << " steps"
                << " (LAMMPS steps " << nDem << " a step)" << endl;
            logged = stepCost();

            runTime.printExecutionTime(Info);
        }
    }

    {
        runSummary summary;
        summary.add("solver", word("diffusionLammpsFoam"));
        summary.add("nProcs", Pstream::nProcs());
        summary.add("atoms", lammps.nAtoms());
        summary.add("lammpsSteps", lammps.nRun());
        summary.add("lammpsTimestep", lammps.deltaT());
        summary.add("endTime", runTime.value());
        summary.add("drag", drag->type());
        summary.add("pressureGradient", pressureGradient);
        summary.add("smoothing", aggregation.smoothing().type());
        summary.add("coupledSteps", nCoupledSteps);
        summary.add("maxMomentumRelError", maxMomentumError);
        summary.add("maxPowerRelDifference", maxPowerError);
        dictionary cost;
        cost.add("DEM", totalDem);
        cost.add("locateExchange", totalLocate);
        cost.add("aggregation", totalAggregation);
        cost.add("interpolation", totalInterpolation);
        cost.add("fluid", totalFluid);
        cost.add("total", totalStep);
        summary.add("wallTime", cost);
        summary.writeJSON(caseDir/"diffusionLammpsFoam.json");
    }

    Info<< "cost total: DEM " << totalDem << " locate+exchange "
        << totalLocate << " aggregation " << totalAggregation
        << " interpolation " << totalInterpolation << " fluid " << totalFluid
        << " of " << totalStep << " s" << nl << endl;

    runTime.printExecutionTime(Info);

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
