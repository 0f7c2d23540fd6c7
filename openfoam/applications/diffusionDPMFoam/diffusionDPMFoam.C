/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2013-2016 OpenFOAM Foundation
    Modified for diffagg: the cloud's coupling fields pass through the
    diffusion-based aggregation (coarseGraining)
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Application
    diffusionDPMFoam

Group
    grpLagrangianSolvers

Description
    Transient solver for the coupled transport of a single kinematic particle
    cloud including the effect of the volume fraction of particles on the
    continuous phase.

    DPMFoam (OpenFOAM v1912) with the cloud's volume fraction theta and its
    momentum coupling (explicit source Su and implicit coefficient Sp)
    passed through Foam::coarseGraining every step.  With smoothing none
    this is stock DPMFoam, bit for bit; with a diffusion model each coupled
    field is smoothed conservatively (sum over cells of the smoothed field
    times V = sum over particles), and each step logs these sums.

    With an interpolation sub-dictionary (Foam::carrierInterpolation) the
    other direction is smoothed alike: before the cloud evolves, the carrier
    fields it samples (U, alpha of the carrier by default) are replaced by
    copies smoothed with the same model, bandwidth and face diffusivity, the
    velocity as S(alpha U)/S(alpha) (velocity weighted) or S(U) (plain);
    the originals are put back for the fluid solve.

Usage
    constant/diffusionAggregateDict (the keys of Foam::coarseGraining):
    \verbatim
    bandwidth        6;              // b = 6 d_p
    bandwidthMode    relative;       // relative | absolute
    diameter         mean;           // mean | max
    smoothing        implicitEuler;  // none (stock DPMFoam) | implicitEuler
                                     // | crankNicolson | explicitEuler
    implicitEulerCoeffs { nSteps 8; }
    interpolation                    // optional: smooth what the cloud samples
    {
        fields      (U.air);         // + alpha.air: the drag reads S(alpha)
        smooth      true;
        velocity    weighted;        // weighted | plain
    }
    \endverbatim

    Log, every step (for tests and post-processing):
    \verbatim
    aggregation theta: parcels N particleSum .. cellSum .. relError .. min ..
        max .. clipped .. iterations ..
    aggregation Su: particleSum (..) cellSum (..) relError .. iterations ..
    aggregation Sp: particleSum .. cellSum .. relError ..
    power balance: particles .. fluid .. relDifference ..
    aggregation time: .. s of step .. s
    interpolation: fields (..) iterations ..     (with interpolation)
    interpolation time: .. s of step .. s
    \endverbatim

\*---------------------------------------------------------------------------*/

#include "heapReuse.H"
#include "fvCFD.H"
#include "singlePhaseTransportModel.H"
#include "PhaseIncompressibleTurbulenceModel.H"
#include "pimpleControl.H"
#include "fullPrecision.H"
#include "coarseGraining.H"
#include "carrierInterpolation.H"
#include "clockTime.H"
#include "OStringStream.H"

#ifdef MPPIC
    #include "basicKinematicMPPICCloud.H"
    #define basicKinematicTypeCloud basicKinematicMPPICCloud
#else
    #include "basicKinematicCollidingCloud.H"
    #define basicKinematicTypeCloud basicKinematicCollidingCloud
#endif

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    heapReuse::keepFreedMemory();

    argList::addNote
    (
        "Transient solver for the coupled transport of a"
        " single kinematic particle cloud including the effect"
        " of the volume fraction of particles on the continuous phase."
    );
    argList::addOption
    (
        "cloud",
        "name",
        "specify alternative cloud name. default is 'kinematicCloud'"
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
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

        const bool logStep = true;      // every step's lines

        #include "readTimeControls.H"
        #include "CourantNo.H"
        #include "setDeltaT.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        continuousPhaseTransport.correct();
        muc = rhoc*continuousPhaseTransport.nu();

        Info<< "Evolving " << kinematicCloud.name() << endl;
        if (carrier.active())
        {
            // The cloud samples smoothed copies; the fluid keeps its own
            interpolationClock.timeIncrement();
            const label nIter = carrier.smooth(Df);
            interpolationTime = interpolationClock.timeIncrement();

            kinematicCloud.evolve();

            interpolationClock.timeIncrement();
            carrier.restore();
            interpolationTime += interpolationClock.timeIncrement();
            Info<< "interpolation: fields " << flatOutput(carrier.fields())
                << " iterations " << nIter << endl;
        }
        else
        {
            kinematicCloud.evolve();
        }

        // Update continuous phase volume fraction field
        #include "updateAlphac.H"
        alphacf = fvc::interpolate(alphac);
        alphaPhic = alphacf*phic;

        fvVectorMatrix cloudSU(kinematicCloud.SU(Uc));
        volVectorField cloudVolSUSu
        (
            IOobject
            (
                "cloudVolSUSu",
                runTime.timeName(),
                mesh
            ),
            mesh,
            dimensionedVector(cloudSU.dimensions()/dimVolume, Zero),
            zeroGradientFvPatchVectorField::typeName
        );

        cloudVolSUSu.primitiveFieldRef() = -cloudSU.source()/mesh.V();
        cloudVolSUSu.correctBoundaryConditions();
        cloudSU.source() = Zero;

        #include "updateCloudSU.H"

        #include "fluidSolve.H"

        runTime.write();

        {
            const scalar stepTime = stepClock.timeIncrement();
            totalCouplingTime += couplingTime;
            totalStepTime += stepTime;
            Info<< "aggregation time: " << couplingTime
                << " s of step " << stepTime << " s" << endl;
            if (carrier.active())
            {
                totalInterpolationTime += interpolationTime;
                Info<< "interpolation time: " << interpolationTime
                    << " s of step " << stepTime << " s" << endl;
            }
        }

        runTime.printExecutionTime(Info);
    }

    Info<< "aggregation total time: " << totalCouplingTime
        << " s of " << totalStepTime << " s ("
        << 100*totalCouplingTime/max(totalStepTime, VSMALL) << " %)" << nl
        << endl;
    if (carrier.active())
    {
        Info<< "interpolation total time: " << totalInterpolationTime
            << " s of " << totalStepTime << " s ("
            << 100*totalInterpolationTime/max(totalStepTime, VSMALL) << " %)"
            << nl << endl;
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
