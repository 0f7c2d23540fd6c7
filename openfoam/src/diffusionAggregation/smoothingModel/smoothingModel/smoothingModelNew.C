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

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * Selector  * * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::smoothingModel> Foam::smoothingModel::New
(
    const dictionary& dict,
    const fvMesh& mesh
)
{
    const word modelType
    (
        dict.getOrDefault<word>("smoothing", "auto")
    );

    Info<< "Selecting smoothing model " << modelType << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "smoothing",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<smoothingModel>(cstrIter()(dict, mesh));
}


Foam::wordList Foam::smoothingModel::dictKeys()
{
    wordList keys({"smoothing", "laplacian", "log", "reuseMatrix", "solver"});
    for (const word& model : dictionaryConstructorTablePtr_->sortedToc())
    {
        keys.append(model + "Coeffs");
    }
    return keys;
}


// ************************************************************************* //
