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

#include "gaussianKernel.H"
#include "bandwidth.H"
#include "mathematicalConstants.H"
#include "DynamicList.H"
#include "volFields.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{
    defineTypeNameAndDebug(gaussianKernel, 0);
    addToRunTimeSelectionTable(seedingModel, gaussianKernel, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::seedingModels::gaussianKernel::gaussianKernel
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    seedingModel(typeName, dict, mesh),
    b_(-1),
    cutOff_(coeffs_.getOrDefault<scalar>("cutOff", 3)),
    normalise_(coeffs_.getOrDefault<bool>("normalise", true))
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"cutOff", "normalise", "bandwidth"}),
        typeName + "Coeffs"
    );

    if (coeffs_.found("bandwidth"))
    {
        b_ = coeffs_.get<scalar>("bandwidth");
        if (!(b_ > 0) || !std::isfinite(b_))
        {
            FatalIOErrorInFunction(coeffs_)
                << "bandwidth must be > 0, got " << b_ << exit(FatalIOError);
        }
    }
    else
    {
        // The aggregation's own bandwidth, with its keys' checks
        const bandwidth bw(dict);
        if (bw.relative())
        {
            FatalIOErrorInFunction(dict)
                << "gaussianKernel needs an absolute bandwidth [m]: give "
                << "gaussianKernelCoeffs { bandwidth <b>; } or bandwidthMode "
                << "absolute (seeding models do not see the particle"
                << " diameters)" << exit(FatalIOError);
        }
        b_ = bw.value();
    }
    if (!(cutOff_ > 0))
    {
        FatalIOErrorInFunction(coeffs_)
            << "cutOff must be > 0, got " << cutOff_ << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::seedingModels::gaussianKernel::deposit
(
    const labelUList& cells,
    const UList<point>& positions,
    const particleAmount& q,
    scalarField& density,
    scalarField& face
) const
{
    const vectorField& C = mesh_.cellCentres();
    const scalarField& V = mesh_.V().field();
    const labelListList& cellCells = mesh_.cellCells();

    const scalar sigma = b_/Foam::sqrt(2.0);
    const scalar r2Max = sqr(cutOff_*sigma);
    const scalar rb2 = 1/sqr(b_);

    // Analytical normalisation, over the solution directions
    const label nD = mesh_.nSolutionD();
    scalar analytic = Foam::pow(b_*Foam::sqrt(constant::mathematical::pi), nD);
    if (nD < 3)
    {
        // 2D/1D: spread over the thickness of the mesh's empty directions
        const boundBox& bb = mesh_.bounds();
        const Vector<label>& sD = mesh_.solutionD();
        for (direction k = 0; k < vector::nComponents; ++k)
        {
            if (sD[k] < 0) analytic *= bb.span()[k];
        }
    }

    // Visit marks, reset after each particle
    labelList visited(mesh_.nCells(), -1);
    DynamicList<label> found(64);
    DynamicList<scalar> weight(64);
    DynamicList<label> front(64);
    DynamicList<label> next(64);

    forAll(cells, i)
    {
        const vector& x = positions[i];
        found.clear();
        weight.clear();
        front.clear();
        front.append(cells[i]);
        visited[cells[i]] = i;

        while (front.size())
        {
            next.clear();
            for (const label c : front)
            {
                const scalar r2 = magSqr(C[c] - x);
                if (r2 > r2Max && c != cells[i])
                {
                    continue;
                }
                if (r2 <= r2Max)
                {
                    found.append(c);
                    weight.append(Foam::exp(-r2*rb2));
                }
                for (const label nb : cellCells[c])
                {
                    if (visited[nb] != i)
                    {
                        visited[nb] = i;
                        next.append(nb);
                    }
                }
            }
            front.transfer(next);
        }

        const scalar qi = q[i];
        if (found.empty())
        {
            // Host centre beyond the cut-off (cells larger than 3 sigma)
            density[cells[i]] += qi/V[cells[i]];
            continue;
        }

        scalar norm = analytic;
        if (normalise_)
        {
            norm = 0;
            forAll(found, k)
            {
                norm += weight[k]*V[found[k]];
            }
        }
        forAll(found, k)
        {
            density[found[k]] += qi*weight[k]/norm;
        }
    }
}


Foam::tmp<Foam::scalarField> Foam::seedingModels::gaussianKernel::density
(
    scalarField& cell,
    scalarField& face
) const
{
    return tmp<scalarField>::New(std::move(cell));
}


// ************************************************************************* //
