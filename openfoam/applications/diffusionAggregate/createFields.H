Info<< "Reading " << dictName << nl << endl;

IOdictionary aggregateDict
(
    IOobject
    (
        dictName,
        runTime.system(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE,
        false
    )
);

coarseGraining aggregator(mesh, aggregateDict);
