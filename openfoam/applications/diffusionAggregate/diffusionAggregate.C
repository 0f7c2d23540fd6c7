/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Application
    diffusionAggregate

Group
    grpPostProcessingUtilities

Description
    Diffusion-based aggregation of a particle cloud onto the mesh
    (Sun & Xiao 2015): seeding (firstMoment by default), then diffusion to
    the pseudo-time tau with D*tau = b^2/4 (auto: chebyshev by default).  Writes alpha.<cloud>, U.<cloud>, F.<cloud> in
    each selected time that holds the cloud <time>/lagrangian/<cloud>/{x,d,U,f},
    and a JSON summary in postProcessing/diffusionAggregate/<time>/, all of
    a time's outputs published as one set (outputTransaction).
    Optionally samples cell fields, diffused to the same bandwidth, at the
    particles: <time>/lagrangian/<cloud>/<field>@p.

    The cloud is diffagg's x format (x, d, U, f files), or a cloud written by
    an OpenFOAM solver (cloudFormat openfoam, or auto-detected: barycentric
    coordinates or positions, d, U, nParticle) whose host cells are used as
    they are.

    Serial or parallel (decomposePar, then -parallel): every rank reads an x
    cloud from the undecomposed case and keeps the particles it owns; an
    OpenFOAM cloud (split by decomposePar) and a decomposed x cloud (diffagg
    import --np N) are read per processor.

Usage
    \b diffusionAggregate [OPTION]

    Options:
      - \par -dict \<file\>
        Alternative dictionary (default system/diffusionAggregateDict)

      - \par -time \<ranges\>, -latestTime, -noZero
        Select times (default: every time that holds the cloud)

      - \par -listModels
        Print the seeding and smoothing models and the dictionary keys this
        build has ("seeding: ...", "smoothing: ...", "keys: ..."), then exit

      - \par -recover
        Only finish what an interrupted run left: publish its outputs if
        it had committed them, else restore or remove them (every run
        does this first)

\*---------------------------------------------------------------------------*/

#include "heapReuse.H"
#include "fvCFD.H"
#include "timeSelector.H"
#include "particleCloud.H"
#include "coarseGraining.H"
#include "particleSampling.H"
#include "runSummary.H"
#include "outputTransaction.H"
#include "clockTime.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

// The postProcessing folder of the summaries and of the output transaction
static const Foam::word outputOwner("diffusionAggregate");

// The keys of the aggregation dictionary that particleSampling reads
static const Foam::wordList samplingKeys({"interpolation"});

// The models and keys this build has, one line each ("seeding: ..."), for
// tools that ask the utility (no case needed)
static void listModels()
{
    const auto line = [](const char* what, wordList names)
    {
        Foam::sort(names);
        std::cout << what << ":";
        for (const word& n : names)
        {
            std::cout << " " << n;
        }
        std::cout << std::endl;
    };
    line("seeding", seedingModel::dictionaryConstructorTablePtr_->toc());
    line("smoothing", smoothingModel::dictionaryConstructorTablePtr_->toc());
    wordList keys(coarseGraining::dictKeys());
    keys.append(samplingKeys);
    line("keys", keys);
}


int main(int argc, char *argv[])
{
    heapReuse::keepFreedMemory();

    for (int i = 1; i < argc; ++i)
    {
        if (std::string(argv[i]) == "-listModels")
        {
            listModels();
            return 0;
        }
    }
    argList::addNote
    (
        "Diffusion-based aggregation of a particle cloud onto the mesh:"
        " solid volume fraction, solid velocity and particle force fields"
    );

    timeSelector::addOptions(true, false);
    argList::addOption
    (
        "dict",
        "file",
        "Alternative diffusionAggregateDict (default: system/)"
    );

    argList::addBoolOption
    (
        "listModels",
        "List the seeding and smoothing models and the dictionary's keys"
        " this build has, then exit (no case needed)"
    );
    argList::addBoolOption
    (
        "recover",
        "Finish what an interrupted run left (publish or restore its"
        " outputs), then exit"
    );

    // The process's start-up before the first time, in every summary
    clockTime startClock;
    dictionary startUp;

    #include "setRootCase.H"
    #include "createTime.H"

    // A run killed while publishing its outputs: finish it first
    outputTransaction::recover(runTime, outputOwner);
    if (args.found("recover"))
    {
        Info<< "End\n" << endl;
        return 0;
    }

    // Times of the undecomposed case, which holds an x cloud (a processor
    // directory need not have them yet), and of the processor directories,
    // which hold a decomposed OpenFOAM cloud
    instantList allTimes
    (
        Time::findTimes(runTime.globalPath(), runTime.constant())
    );
    if (Pstream::parRun())
    {
        for (const instant& t : Time::findTimes(runTime.path(), runTime.constant()))
        {
            if (!allTimes.found(t))
            {
                allTimes.append(t);
            }
        }
        Foam::sort(allTimes);
    }
    const instantList timeDirs(timeSelector::select(allTimes, args));

    startUp.add("caseAndTimes", startClock.timeIncrement());

    #include "createMesh.H"
    startUp.add("mesh", startClock.timeIncrement());

    const word dictName(args.getOrDefault<word>("dict", "diffusionAggregateDict"));

    #include "createFields.H"
    startUp.add("setUp", startClock.timeIncrement());

    label nProcessed = 0;

    forAll(timeDirs, timei)
    {
        runTime.setTime(timeDirs[timei], timei);

        if
        (
            !particleCloud::found
            (
                runTime,
                aggregator.cloudName(),
                aggregator.cloudFormat()
            )
        )
        {
            continue;
        }

        Info<< "Time = " << runTime.timeName() << nl << endl;

        mesh.readUpdate();

        // Fail on a missing field to sample before anything is written
        sampling.check(aggregator);

        clockTime clock;
        runSummary summary;
        summary.addHeader
        (
            mesh,
            aggregator.cloudName(),
            aggregator.seeding().type(),
            aggregator.smoothing().type()
        );

        particleCloud cloud
        (
            mesh,
            aggregator.cloudName(),
            true,
            true,
            aggregator.dropOutside(),
            aggregator.latticeSearch(),
            aggregator.cloudFormat()
        );

        if (sampling.active() && cloud.decomposed())
        {
            FatalErrorInFunction
                << "Interpolation at the particles of a decomposed OpenFOAM"
                << " cloud (" << cloud.dir() << ") is not supported: run it"
                << " serially; nothing written" << exit(FatalError);
        }

        dictionary particles;
        particles.add("total", cloud.nTotal());
        particles.add("located", returnReduce(cloud.size(), sumOp<label>()));
        particles.add("dropped", cloud.nDropped());
        particles.add("droppedVolume", cloud.droppedVolume());
        particles.add("search", cloud.search());
        particles.add("format", cloud.cloudFormat());
        particles.add("decomposed", cloud.decomposed());
        particles.add("handedOn", cloud.nHandedOn());
        summary.add("particles", particles);

        // Peak so far: the reading and locating (the whole run's is below)
        summary.add("peakMemoryReadMB", runSummary::peakMemoryPerRank());

        dictionary& timing = summary.subDictOrAdd("timing");
        timing.add("startUp", startUp);
        timing.add("readLocate", clock.timeIncrement());
        timing.add("read", cloud.readTime());
        timing.add("locate", cloud.locateTime());

        Info<< "    particles: " << cloud.nTotal() << " read, "
            << returnReduce(cloud.size(), sumOp<label>()) << " located, "
            << cloud.nDropped() << " dropped" << endl;

        // U and f are read inside, one at a time, and freed once seeded
        const scalar readXd = cloud.readTime();
        aggregator.aggregate(cloud, summary);
        summary.add("nSteps", aggregator.smoothing().nSteps());
        summary.subDict("timing").add("readUf", cloud.readTime() - readXd);

        if (sampling.active())
        {
            // The adjoint check of the sampling needs the forces again
            cloud.readF();
            sampling.sample(aggregator, cloud, summary);
        }
        clock.timeIncrement();  // seed, smooth and sample timed inside

        // Every output of this time published as one set: the fields (on
        // every rank), the values sampled at the particles, the summary
        outputTransaction output(runTime, outputOwner);
        aggregator.write(output);
        sampling.write(cloud, output);
        summary.subDict("timing").add("write", clock.timeIncrement());
        summary.subDict("timing").add("total", clock.elapsedTime());
        summary.add("peakMemoryMB", runSummary::peakMemoryPerRank());

        const dictionary& fields = summary.subDict("fields");
        for (const entry& e : fields)
        {
            if (e.isDict() && e.dict().found("relativeError"))
            {
                Info<< "    " << e.keyword() << ": conservation error "
                    << e.dict().get<scalar>("relativeError") << endl;
            }
        }

        const fileName summaryFile
        (
            runTime.globalPath()/"postProcessing"/outputOwner
           /runTime.timeName()/"summary.json"
        );
        if (Pstream::master())
        {
            output.stage(summaryFile, summary.json());
        }
        output.commit();
        Info<< "    summary: " << summaryFile << nl << endl;

        ++nProcessed;
    }

    if (!nProcessed)
    {
        FatalErrorInFunction
            << "No cloud " << aggregator.cloudName() << " (file x, or an"
            << " OpenFOAM cloud's coordinates or positions; cloudFormat "
            << aggregator.cloudFormat() << ") found in "
            << runTime.globalPath()/"<time>"/"lagrangian"/aggregator.cloudName()
            << " for the selected times " << timeDirs << exit(FatalError);
    }

    outputTransaction::reportSteps();
    runTime.printExecutionTime(Info);

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
