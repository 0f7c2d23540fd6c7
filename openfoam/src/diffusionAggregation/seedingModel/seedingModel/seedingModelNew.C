/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

\*---------------------------------------------------------------------------*/

#include "seedingModel.H"

// * * * * * * * * * * * * * * * * Selector  * * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::seedingModel> Foam::seedingModel::New
(
    const dictionary& dict,
    const fvMesh& mesh
)
{
    const word modelType(dict.getOrDefault<word>("seeding", "firstMoment"));

    Info<< "Selecting seeding model " << modelType << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "seeding",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<seedingModel>(cstrIter()(dict, mesh));
}


Foam::wordList Foam::seedingModel::dictKeys()
{
    wordList keys({"seeding"});
    for (const word& model : dictionaryConstructorTablePtr_->sortedToc())
    {
        keys.append(model + "Coeffs");
    }
    return keys;
}


// ************************************************************************* //
