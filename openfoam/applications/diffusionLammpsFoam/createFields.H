#include "createFluidFields.H"

Info<< "Reading lammpsCouplingDict\n" << endl;
IOdictionary lammpsCouplingDict
(
    IOobject
    (
        "lammpsCouplingDict",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);
{
    const wordList valid
    ({
        "inputScript", "group", "drag", "pressureGradient", "alphaMax",
        "cloud", "solidFields", "logEvery"
    });
    for (const word& key : lammpsCouplingDict.toc())
    {
        if (!valid.found(key))
        {
            FatalIOErrorInFunction(lammpsCouplingDict)
                << "Unknown key '" << key << "'; valid: "
                << flatOutput(valid) << nl << "    nothing written"
                << exit(FatalIOError);
        }
    }
}

// The input script, relative to the case (not to processor<N>)
fileName inputScript(lammpsCouplingDict.get<fileName>("inputScript"));
inputScript.expand();
const fileName caseDir(runTime.rootPath()/runTime.globalCaseName());
if (!inputScript.isAbsolute())
{
    inputScript = caseDir/inputScript;
}

const word lammpsGroup
(
    lammpsCouplingDict.getOrDefault<word>("group", "all")
);
autoPtr<dragModel> drag(dragModel::New(lammpsCouplingDict));
const bool pressureGradient
(
    lammpsCouplingDict.get<bool>("pressureGradient")
);
const bool fluidForces(drag->type() != "none" || pressureGradient);

// Carrier fraction lower limit (DPMFoam's 1 - alphaMax)
const scalar alphaMax(lammpsCouplingDict.get<scalar>("alphaMax"));
if (alphaMax <= 0 || alphaMax >= 1)
{
    FatalIOErrorInFunction(lammpsCouplingDict)
        << "alphaMax " << alphaMax << " must lie in (0, 1)"
        << exit(FatalIOError);
}
const scalar alphacMin(1.0 - alphaMax);

// The per-step lines (time, Courant number, the solvers' residuals, the
// balances, the cost split) every logEvery steps: a long run's log stays small
const label logEvery(lammpsCouplingDict.getOrDefault<label>("logEvery", 1));
if (logEvery < 1)
{
    FatalIOErrorInFunction(lammpsCouplingDict)
        << "logEvery " << logEvery << " must be at least 1" << nl
        << "    nothing written" << exit(FatalIOError);
}
// The solvers' residual lines as the user's switches have them, on logged
// steps
const int scalarSolverDebug = SolverPerformance<scalar>::debug;
const int vectorSolverDebug = SolverPerformance<vector>::debug;

const word xCloudName
(
    lammpsCouplingDict.getOrDefault<word>("cloud", "lammps")
);

// The atoms' smoothed solid fraction alpha.<cloud> and momentum per volume
// alphaU.<cloud> (sum V_p v_p / V, smoothed as theta), registered and
// written, for averaging and output only (the fluid equations do not use
// them)
const bool solidFields
(
    lammpsCouplingDict.getOrDefault<bool>("solidFields", false)
);
autoPtr<volScalarField> alphaSolid;
autoPtr<volVectorField> alphaUSolid;
if (solidFields)
{
    alphaSolid.reset
    (
        new volScalarField
        (
            IOobject
            (
                IOobject::groupName("alpha", xCloudName),
                runTime.timeName(),
                mesh,
                IOobject::NO_READ,
                IOobject::AUTO_WRITE
            ),
            mesh,
            dimensionedScalar(dimless, Zero),
            zeroGradientFvPatchScalarField::typeName
        )
    );
    alphaUSolid.reset
    (
        new volVectorField
        (
            IOobject
            (
                IOobject::groupName("alphaU", xCloudName),
                runTime.timeName(),
                mesh,
                IOobject::NO_READ,
                IOobject::AUTO_WRITE
            ),
            mesh,
            dimensionedVector(dimVelocity, Zero),
            zeroGradientFvPatchVectorField::typeName
        )
    );
}

const char* couplingNote = "";
#include "createCoupling.H"

const cellLocator locator(mesh, aggregation.latticeSearch());
atomExchange exchange(mesh, locator, aggregation.dropOutside());
const xCloudWriter xCloud(runTime, xCloudName);

Info<< "Starting LAMMPS on the input script " << inputScript
    << " (log: " << caseDir/"log.lammps" << ")" << nl << endl;
// Continuing from a written time: the LAMMPS restart file written there
fileName lammpsRestart;
{
    const fileName file
    (
        caseDir/runTime.timeName()/"lammps.restart"
    );
    if (isFile(file))
    {
        lammpsRestart = file;
        Info<< "LAMMPS restart file " << file << " (variable restart)" << endl;
    }
}
lammpsEngine lammps
(
    inputScript,
    caseDir/"log.lammps",
    lammpsGroup,
    lammpsRestart
);
{
    const boundBox meshBb(mesh.bounds());
    const boundBox box(lammps.box());
    const scalar tol = 1e-9*meshBb.mag();
    if
    (
        cmptMin(meshBb.min() - box.min()) < -tol
     || cmptMax(meshBb.max() - box.max()) > tol
    )
    {
        FatalErrorInFunction
            << "The LAMMPS box " << box << " of " << inputScript
            << " does not contain the mesh " << meshBb
            << ": the atoms must be able to reach every cell" << nl
            << "    nothing written" << exit(FatalError);
    }
}
Info<< "LAMMPS: " << lammps.nAtoms() << " atoms, timestep "
    << lammps.deltaT() << " s, group " << lammpsGroup
    << (fluidForces ? "" : " (no fluid forces: LAMMPS alone)") << nl << endl;

// The particles' momentum source of the step (force per unit volume)
volVectorField cloudVolSUSu
(
    IOobject
    (
        "cloudVolSUSu",
        runTime.timeName(),
        mesh
    ),
    mesh,
    dimensionedVector(dimForce/dimVolume, Zero),
    zeroGradientFvPatchVectorField::typeName
);

// Wall-clock cost split of a step and of the run
clockTime costClock;
scalar demTime = 0, locateTime = 0, aggregationTime = 0,
    interpolationTime = 0, fluidTime = 0;
scalar totalDem = 0, totalLocate = 0, totalAggregation = 0,
    totalInterpolation = 0, totalFluid = 0, totalStep = 0;
clockTime stepClock;
// The cost split since the last logged step
struct stepCost
{
    label steps = 0;
    scalar dem = 0, locate = 0, aggregation = 0, interpolation = 0,
        fluid = 0, step = 0;
};
stepCost logged;

// Balances of the run
scalar maxMomentumError = 0, maxPowerError = 0;
label nCoupledSteps = 0;

// The atoms, owned, and the fluid's force on each (this rank's LAMMPS
// atoms, for the x cloud)
vectorField atomX, atomV, atomF;
scalarField atomD;
labelList atomId;

// Alpha of the carrier from the atoms at the start; a run continued from a
// written time keeps the alpha written there (the one its last step used,
// from the atoms before that step's DEM run), so that ddt(alphac) of the next
// step is the uninterrupted run's
{
    const bool alphacRead
    (
        IOobject
        (
            alphac.name(),
            runTime.timeName(),
            mesh,
            IOobject::MUST_READ
        ).typeHeaderOk<volScalarField>(true)
    );
    const volScalarField alphacWritten("alphacWritten", alphac);

    const bool logStep = true;          // the start's lines
    #include "locateAtoms.H"
    #include "updateAlphac.H"

    if (alphacRead)
    {
        alphac = alphacWritten;
    }
}

#include "createFluidTurbulence.H"
