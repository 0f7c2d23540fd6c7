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

// Its keys, and interpolation (particleSampling's)
coarseGraining aggregator(mesh, aggregateDict, samplingKeys);

particleSampling sampling(mesh, aggregateDict);

if (!aggregator.anyOutput() && !sampling.active())
{
    FatalIOErrorInFunction(aggregateDict)
        << "Nothing to do: outputs is empty and no interpolation fields"
        << " are given" << exit(FatalIOError);
}
