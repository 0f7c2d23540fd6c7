// Carrier fraction from the atoms' volume fraction theta: PCM seed in the
// host cells, smoothed by the aggregation (as diffusionDPMFoam)
{
    costClock.timeIncrement();

    const labelList& cells = exchange.cells();
    const scalarField& d = exchange.d();
    const scalarField& V = mesh.V().field();

    dictionary summary;
    Df = aggregation.diffusivity(cells, d, summary);

    scalarField theta(mesh.nCells(), Zero);
    scalar atomVolume = 0;
    forAll(cells, j)
    {
        const scalar Vp = constant::mathematical::pi/6*pow3(d[j]);
        theta[cells[j]] += Vp;
        atomVolume += Vp;
    }
    theta /= V;
    reduce(atomVolume, sumOp<scalar>());

    label nIter = aggregation.smooth(theta, Df);

    if (solidFields)
    {
        const vectorField& v = exchange.v();
        vectorField thetaU(mesh.nCells(), Zero);
        forAll(cells, j)
        {
            thetaU[cells[j]] += constant::mathematical::pi/6*pow3(d[j])*v[j];
        }
        thetaU /= V;
        nIter += aggregation.smooth(thetaU, Df);

        alphaSolid().primitiveFieldRef() = theta;
        alphaSolid().correctBoundaryConditions();
        alphaUSolid().primitiveFieldRef() = thetaU;
        alphaUSolid().correctBoundaryConditions();
    }

    // As DPMFoam's cloud theta: zero-gradient at the boundaries
    volScalarField thetaField
    (
        IOobject("theta", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(dimless, Zero),
        zeroGradientFvPatchScalarField::typeName
    );
    thetaField.primitiveFieldRef() = theta;
    thetaField.correctBoundaryConditions();

    alphac = max(1.0 - thetaField, alphacMin);
    alphac.correctBoundaryConditions();

    const scalar cellVolume = gSum(theta*V);
    label nClipped = 0;
    forAll(theta, celli)
    {
        if (1.0 - theta[celli] < alphacMin) ++nClipped;
    }
    reduce(nClipped, sumOp<label>());

    aggregationTime = costClock.timeIncrement();

    const label nAtoms = returnReduce(exchange.size(), sumOp<label>());
    if (logStep)
    {
        // Where the largest solid fraction is (the first such cell of the
        // rank holding it)
        List<Tuple2<scalar, point>> largest(Pstream::nProcs());
        largest[Pstream::myProcNo()] = Tuple2<scalar, point>(-GREAT, Zero);
        if (theta.size())
        {
            const label at = findMax(theta);
            largest[Pstream::myProcNo()] =
                Tuple2<scalar, point>(theta[at], mesh.C()[at]);
        }
        Pstream::gatherList(largest);
        Pstream::scatterList(largest);
        Tuple2<scalar, point> maxAt = largest[0];
        for (const auto& l : largest)
        {
            if (l.first() > maxAt.first()) maxAt = l;
        }

        Info<< "aggregation theta: atoms " << nAtoms
            << " particleSum " << num(atomVolume).c_str()
            << " cellSum " << num(cellVolume).c_str()
            << " relError "
            << num(mag(cellVolume - atomVolume)/max(atomVolume, VSMALL)).c_str()
            << " min " << gMin(theta) << " max " << gMax(theta)
            << " clipped " << nClipped
            << " iterations " << nIter
            << " maxAt " << maxAt.second() << endl;
    }
}
