#include "createFluidFields.H"

const word kinematicCloudName
(
    args.get<word>("cloud", "kinematicCloud")
);

Info<< "Constructing kinematicCloud " << kinematicCloudName << endl;
basicKinematicTypeCloud kinematicCloud
(
    kinematicCloudName,
    rhoc,
    Uc,
    muc,
    g
);

#include "wallVelocity.H"

// Particle fraction upper limit
scalar alphacMin
(
    1.0
  - (
        kinematicCloud.particleProperties().subDict("constantProperties")
       .get<scalar>("alphaMax")
    )
);


Info<< "Reading diffusionAggregateDict\n" << endl;
IOdictionary diffusionAggregateDict
(
    IOobject
    (
        "diffusionAggregateDict",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// Aggregation of the cloud's coupling fields (theta, Su, Sp)
// Its keys, and interpolation (carrierInterpolation's)
coarseGraining aggregation
(
    mesh,
    diffusionAggregateDict,
    carrierInterpolation::dictKeys()
);

// Whether the smoothed coupling fields replace the stock PCM ones
// (smoothing none: stock DPMFoam, bit for bit)
const bool smoothCoupling(aggregation.smoothing().type() != "none");

Info<< "Coupling aggregation: smoothing "
    << aggregation.smoothing().type()
    << (smoothCoupling ? "" : " (PCM, stock DPMFoam)") << nl << endl;

// Interpolation: the carrier fields the cloud samples, smoothed alike
// before it evolves (sub-dictionary interpolation; absent: the raw fields)
carrierInterpolation carrier(diffusionAggregateDict, aggregation, Uc, alphac);

// Face diffusivity, updated every coupling step
surfaceScalarField Df
(
    IOobject
    (
        "coarseGraining:Df",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE,
        false
    ),
    mesh,
    dimensionedScalar(dimViscosity, Zero)
);

// Wall-clock time of the aggregation and of the whole step
clockTime couplingClock;
scalar couplingTime = 0;
scalar totalCouplingTime = 0;
scalar totalStepTime = 0;
clockTime interpolationClock;
scalar interpolationTime = 0;
scalar totalInterpolationTime = 0;
clockTime stepClock;

// Number of parcels (all ranks) at the last aggregation
label nParcels = 0;

// Update alphac from the particle locations
#include "updateAlphac.H"

#include "createFluidTurbulence.H"
