// The wall velocity the collision model reads: the field named by the
// collision model's coefficients (pairCollisionCoeffs { U U.walls; }).
// Stock DPMFoam can only name a field it solves for (U.air), whose value on
// an inlet is the inflow's: the wall model then treats a distributor plate as
// a wall moving upward with the gas. A field the solver does not solve for is
// read here from the time directory (e.g. 0/U.walls, zero on every wall for
// walls at rest) and written with the other fields, so a run can restart.
autoPtr<volVectorField> wallVelocityPtr;
{
    const dictionary& subModels =
        kinematicCloud.particleProperties().subDict("subModels");

    const dictionary* collisionCoeffsPtr = subModels.findDict
    (
        subModels.lookupOrDefault<word>("collisionModel", "none") + "Coeffs"
    );

    if (collisionCoeffsPtr && collisionCoeffsPtr->found("U"))
    {
        const word wallVelocityName(collisionCoeffsPtr->get<word>("U"));

        if (!mesh.foundObject<volVectorField>(wallVelocityName))
        {
            Info<< "Reading the collision model's wall velocity "
                << wallVelocityName << nl << endl;

            wallVelocityPtr.reset
            (
                new volVectorField
                (
                    IOobject
                    (
                        wallVelocityName,
                        runTime.timeName(),
                        mesh,
                        IOobject::MUST_READ,
                        IOobject::AUTO_WRITE
                    ),
                    mesh
                )
            );
        }
    }
}
