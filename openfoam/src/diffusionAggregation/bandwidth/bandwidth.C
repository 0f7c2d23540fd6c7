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

#include "bandwidth.H"
#include "dictionaryKeys.H"
#include "zeroGradientFvPatchFields.H"

// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

Foam::wordList Foam::bandwidth::dictKeys()
{
    return wordList({"bandwidth", "bandwidthMode", "diameter", "perCellBandwidth"});
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bandwidth::bandwidth(const dictionary& dict)
:
    value_(dict.get<scalar>("bandwidth")),
    relative_
    (
        !dictionaryKeys::twoWay(dict, "bandwidthMode", "relative", "absolute")
    ),
    useMaxDiameter_(dictionaryKeys::twoWay(dict, "diameter", "mean", "max")),
    perCell_(dict.getOrDefault<bool>("perCellBandwidth", false))
{
    if (!(value_ > 0) || !std::isfinite(value_))
    {
        FatalIOErrorInFunction(dict)
            << "bandwidth must be > 0, got " << value_ << exit(FatalIOError);
    }
    if (perCell_ && !relative_)
    {
        FatalIOErrorInFunction(dict)
            << "perCellBandwidth needs bandwidthMode relative"
            << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::volScalarField> Foam::bandwidth::diffusivity
(
    const fvMesh& mesh,
    const labelUList& cells,
    const scalarField& d,
    dictionary& bw
) const
{
    const label nParticles = returnReduce(d.size(), sumOp<label>());
    const scalar dMean = nParticles ? gSum(d)/nParticles : 0;
    const scalar dMax = nParticles ? gMax(d) : 0;
    const scalar dRef = useMaxDiameter_ ? dMax : dMean;

    const scalar b = relative_ ? value_*dRef : value_;

    bw.add("mode", word(relative_ ? "relative" : "absolute"));
    bw.add("value", value_);
    bw.add("dMean", dMean);
    bw.add("dMax", dMax);
    bw.add("b", b);
    bw.add("tau", 1.0);
    bw.add("D", sqr(b)/4);
    bw.add("perCell", word(perCell_ ? "true" : "false"));

    auto tD = tmp<volScalarField>::New
    (
        IOobject
        (
            "coarseGraining:D",
            mesh.time().timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh,
        dimensionedScalar("D", dimViscosity, sqr(b)/4),
        zeroGradientFvPatchScalarField::typeName
    );
    volScalarField& D = tD.ref();

    if (perCell_)
    {
        // Volume-weighted mean diameter of each cell's particles
        scalarField sumV(mesh.nCells(), Zero);
        scalarField sumVd(mesh.nCells(), Zero);
        forAll(cells, i)
        {
            const scalar v = pow3(d[i]);
            sumV[cells[i]] += v;
            sumVd[cells[i]] += v*d[i];
        }
        forAll(sumV, celli)
        {
            if (sumV[celli] > 0)
            {
                D[celli] = sqr(value_*sumVd[celli]/sumV[celli])/4;
            }
        }
        D.correctBoundaryConditions();
        bw.add("bMin", 2*sqrt(gMin(D.primitiveField())));
        bw.add("bMax", 2*sqrt(gMax(D.primitiveField())));
    }

    // Past D*tau ~ 10 L^2 (L the domain's diagonal) the field is uniform
    // to round-off, while the implicit matrix becomes singular: cap it
    const scalar Dcap = 10*magSqr(mesh.bounds().span());
    label nCapped = 0;
    forAll(D, celli)
    {
        if (D[celli] > Dcap)
        {
            D[celli] = Dcap;
            ++nCapped;
        }
    }
    D.correctBoundaryConditions();
    bw.add("DCap", Dcap);
    bw.add("cappedCells", returnReduce(nCapped, sumOp<label>()));

    return tD;
}


// ************************************************************************* //
