// The cloud's momentum coupling passed through the aggregation: the
// explicit part Su = UTrans/(V dt) and, semi-implicit, the implicit
// coefficient Sp = UCoeff/(V dt) are smoothed separately (both are sums over
// particles per unit volume), then recombined as KinematicCloud::SU() does:
// Su + Sp*U explicitly, -Sp*U implicitly
if (kinematicCloud.solution().coupled())
{
    couplingClock.timeIncrement();

    const scalar deltaT = runTime.deltaTValue();
    const scalarField& V = mesh.V().field();
    const bool semiImplicit = kinematicCloud.solution().semiImplicit("U");

    const vectorField& UTrans = kinematicCloud.UTrans().field();
    const scalarField& UCoeff = kinematicCloud.UCoeff().field();

    vectorField Su(UTrans/(V*deltaT));
    scalarField Sp(UCoeff/(V*deltaT));

    label nIter = 0;
    if (nParcels)
    {
        nIter += aggregation.smooth(Su, Df);
        if (semiImplicit)
        {
            nIter += aggregation.smooth(Sp, Df);
        }
    }

    if (smoothCoupling)
    {
        if (semiImplicit)
        {
            cloudVolSUSu.primitiveFieldRef() = Su + Sp*Uc.primitiveField();
            cloudSU.diag() = -Sp*V;
        }
        else
        {
            cloudVolSUSu.primitiveFieldRef() = Su;
        }
        cloudVolSUSu.correctBoundaryConditions();
    }

    // Conservation: sum over cells of the smoothed sources = sum over
    // particles of the cloud's own sources
    const vector SuParticles(gSum(UTrans)/deltaT);
    const vector SuCells(gSum(Su*V));
    const scalar SuScale(gSum(mag(UTrans))/deltaT);
    const scalar SpParticles(gSum(UCoeff)/deltaT);
    const scalar SpCells(gSum(Sp*V));

    // Power balance of the coupled forces (the adjoint identity): what the
    // parcels receive, sum_p f_p.u~(x_p) with f_p = -dUTrans_p/dt at the
    // carrier velocity u~ of the host cell they were made in (what a parcel
    // samples with cell interpolation; cellPoint's departure from it is not
    // seen), against what the fluid gives up, -sum_c F_c.U_c V_c with F = Su
    // (U before the solve)
    const vectorField& sampledU = carrier.sampledU();
    const scalar powerParticles(-gSum(UTrans & sampledU)/deltaT);
    const scalar powerFluid(-gSum((Su & Uc.primitiveField())*V));
    const scalar powerScale(gSum(mag(UTrans)*mag(sampledU))/deltaT);

    couplingTime += couplingClock.timeIncrement();

    Info<< "aggregation Su: particleSum " << num(SuParticles).c_str()
        << " cellSum " << num(SuCells).c_str()
        << " relError " << num(mag(SuCells - SuParticles)/max(SuScale, VSMALL)).c_str()
        << " iterations " << nIter << nl
        << "aggregation Sp: particleSum " << num(SpParticles).c_str()
        << " cellSum " << num(SpCells).c_str()
        << " relError "
        << num(mag(SpCells - SpParticles)/max(SpParticles, VSMALL)).c_str()
        << nl
        << "power balance: particles " << num(powerParticles).c_str()
        << " fluid " << num(powerFluid).c_str()
        << " relDifference "
        << num(mag(powerParticles - powerFluid)/max(powerScale, VSMALL)).c_str()
        << endl;
}
