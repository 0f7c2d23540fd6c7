// Continuous-phase volume fraction from the cloud's particle volume
// fraction theta, passed through the aggregation (PCM seed, then smoothing)
{
    couplingClock.timeIncrement();

    // Host cells and diameters of the parcels on this rank
    labelList parcelCells(kinematicCloud.size());
    scalarField parcelD(kinematicCloud.size());
    scalar parcelVolume = 0;
    {
        label i = 0;
        for (const auto& p : kinematicCloud)
        {
            parcelCells[i] = p.cell();
            parcelD[i] = p.d();
            parcelVolume += p.nParticle()*p.volume();
            ++i;
        }
    }
    reduce(parcelVolume, sumOp<scalar>());
    nParcels = returnReduce(kinematicCloud.size(), sumOp<label>());

    dictionary summary;
    Df = aggregation.diffusivity(parcelCells, parcelD, summary);

    volScalarField theta(kinematicCloud.theta());

    // Smoothed copy: with smoothing none the stock field is used as is
    scalarField thetaS(theta.primitiveField());
    label nIter = 0;
    if (nParcels)
    {
        nIter = aggregation.smooth(thetaS, Df);
    }
    if (smoothCoupling)
    {
        theta.primitiveFieldRef() = thetaS;
        theta.correctBoundaryConditions();
    }

    alphac = max(1.0 - theta, alphacMin);
    alphac.correctBoundaryConditions();

    // Conservation: sum over cells of theta*V = sum over parcels of volume
    const scalar cellVolume = gSum(thetaS*mesh.V().field());

    label nClipped = 0;
    forAll(thetaS, celli)
    {
        if (1.0 - thetaS[celli] < alphacMin)
        {
            ++nClipped;
        }
    }
    reduce(nClipped, sumOp<label>());

    couplingTime = couplingClock.timeIncrement();

    Info<< "aggregation theta: parcels " << nParcels
        << " particleSum " << num(parcelVolume).c_str()
        << " cellSum " << num(cellVolume).c_str()
        << " relError "
        << num(mag(cellVolume - parcelVolume)/max(parcelVolume, VSMALL)).c_str()
        << " min " << gMin(thetaS) << " max " << gMax(thetaS)
        << " clipped " << nClipped
        << " iterations " << nIter << endl;
}
