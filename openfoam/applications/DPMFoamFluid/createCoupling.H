// The coupling's aggregation and carrier interpolation, shared by the coupled
// solvers: constant/diffusionAggregateDict (coarseGraining's keys and the
// interpolation sub-dictionary), the carrier fields the particles sample,
// smoothed alike (absent sub-dictionary: the raw fields), and the face
// diffusivity, updated every coupling step.  Before it: the solver's
// couplingNote (appended to the log line naming the smoothing)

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

// Its keys, and interpolation (carrierInterpolation's)
coarseGraining aggregation
(
    mesh,
    diffusionAggregateDict,
    carrierInterpolation::dictKeys()
);

// Whether the fields are smoothed (smoothing none: PCM, the host cell)
const bool smoothCoupling(aggregation.smoothing().type() != "none");

Info<< "Coupling aggregation: smoothing "
    << aggregation.smoothing().type()
    << (smoothCoupling ? "" : couplingNote) << nl << endl;

carrierInterpolation carrier(diffusionAggregateDict, aggregation, Uc, alphac);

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
