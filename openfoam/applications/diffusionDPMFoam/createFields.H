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


// Smoothing none: stock DPMFoam, bit for bit (the smoothed coupling fields
// replace the stock PCM ones only when smoothCoupling)
const char* couplingNote = " (PCM, stock DPMFoam)";
#include "createCoupling.H"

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
