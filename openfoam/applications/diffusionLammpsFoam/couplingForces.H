// The fluid's force on each owned atom, from the carrier fields it sees
// (smoothed alike by carrierInterpolation, sampled in its host cell), and
// the reaction on the fluid, aggregated (semi-implicit, as DPMFoam):
//     f_p = K_p (u~ - v_p) - V_p rho grad(p)
//     Su = -sum f_p/V (explicit), Sp = sum K_p/V (implicit coefficient)
// cloudSU: -Sp U implicitly; cloudVolSUSu: Su + Sp U explicitly
fvVectorMatrix cloudSU(Uc, dimForce);
{
    const labelList& cells = exchange.cells();
    const vectorField& v = exchange.v();
    const scalarField& d = exchange.d();
    const scalarField& V = mesh.V().field();
    const label n = exchange.size();

    // Interpolation: what the atoms see
    costClock.timeIncrement();
    label nInterpIter = 0;
    if (carrier.active())
    {
        nInterpIter = carrier.smooth(Df);
    }
    vectorField Up(n), gradPp(n, Zero);
    scalarField alphap(n), mup(n);
    {
        autoPtr<volVectorField> gradP;
        if (pressureGradient)
        {
            gradP.reset(new volVectorField(fvc::grad(p)));
        }
        forAll(cells, j)
        {
            Up[j] = Uc[cells[j]];
            alphap[j] = alphac[cells[j]];
            mup[j] = muc[cells[j]];
            if (pressureGradient)
            {
                gradPp[j] = gradP()[cells[j]];
            }
        }
    }
    const vectorField sampledU(carrier.sampledU());
    if (carrier.active())
    {
        carrier.restore();
        if (logStep)
        {
            Info<< "interpolation: fields " << flatOutput(carrier.fields())
                << " iterations " << nInterpIter << endl;
        }
    }
    interpolationTime = costClock.timeIncrement();

    // Forces, and the PCM-seeded sources
    vectorField f(n, Zero);
    vectorField Su(mesh.nCells(), Zero);
    scalarField Sp(mesh.nCells(), Zero);
    const scalar rho = rhoc[0];
    forAll(cells, j)
    {
        const vector Ur(Up[j] - v[j]);
        const scalar K = drag->K(d[j], alphap[j], mag(Ur), rho, mup[j]);
        f[j] = K*Ur;
        if (pressureGradient)
        {
            f[j] -= constant::mathematical::pi/6*pow3(d[j])*rho*gradPp[j];
        }
        Su[cells[j]] -= f[j];
        Sp[cells[j]] += K;
    }
    Su /= V;
    Sp /= V;

    label nIter = 0;
    if (fluidForces)
    {
        nIter += aggregation.smooth(Su, Df);
        nIter += aggregation.smooth(Sp, Df);
    }

    cloudVolSUSu.primitiveFieldRef() = Su + Sp*Uc.primitiveField();
    cloudVolSUSu.correctBoundaryConditions();
    cloudSU.diag() = -Sp*V;

    // Momentum: the fluid's share over cells = minus the atoms' over atoms
    const vector particleSum(-gSum(f));
    const vector cellSum(gSum(Su*V));
    const scalar scale(gSum(mag(f)));
    const scalar momentumError(mag(cellSum - particleSum)/max(scale, VSMALL));

    // Power: what the atoms receive at the velocity they saw, against what
    // the fluid gives up (equal for a linear smoother, plain velocity)
    scalar powerParticles = 0, powerScale = 0;
    forAll(cells, j)
    {
        powerParticles += f[j] & sampledU[cells[j]];
        powerScale += mag(f[j])*mag(sampledU[cells[j]]);
    }
    reduce(powerParticles, sumOp<scalar>());
    reduce(powerScale, sumOp<scalar>());
    const scalar powerFluid(-gSum((Su & Uc.primitiveField())*V));
    const scalar powerError
    (
        mag(powerParticles - powerFluid)/max(powerScale, VSMALL)
    );

    if (fluidForces)
    {
        maxMomentumError = max(maxMomentumError, momentumError);
        maxPowerError = max(maxPowerError, powerError);
        ++nCoupledSteps;
    }

    aggregationTime += costClock.timeIncrement();

    // Back to LAMMPS's ranks, into the fix's force array
    atomF = exchange.collect(f, atomX.size());
    lammps.setForce(atomF);
    locateTime += costClock.timeIncrement();

    if (logStep)
    {
        Info<< "aggregation Su: particleSum " << num(particleSum).c_str()
            << " cellSum " << num(cellSum).c_str()
            << " relError " << num(momentumError).c_str()
            << " iterations " << nIter << nl
            << "power balance: particles " << num(powerParticles).c_str()
            << " fluid " << num(powerFluid).c_str()
            << " relDifference " << num(powerError).c_str() << endl;
    }
}
