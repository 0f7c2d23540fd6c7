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

#include "firstMoment.H"
#include "syncTools.H"
#include "meshTools.H"
#include "volFields.H"
#include "addToRunTimeSelectionTable.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{
    defineTypeNameAndDebug(firstMoment, 0);
    addToRunTimeSelectionTable(seedingModel, firstMoment, dictionary);
}
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

//- Minimum-norm solution of M g = d for a symmetric positive semi-definite M:
//  cyclic Jacobi eigen-decomposition, directions with eigenvalues below
//  1e-9 of the largest dropped (robust for repeated and zero eigenvalues)
static vector pseudoSolve(const symmTensor& S, const vector& d)
{
    scalar a[3][3] =
    {
        {S.xx(), S.xy(), S.xz()},
        {S.xy(), S.yy(), S.yz()},
        {S.xz(), S.yz(), S.zz()}
    };
    scalar v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

    for (label sweep = 0; sweep < 20; ++sweep)
    {
        const scalar off = sqr(a[0][1]) + sqr(a[0][2]) + sqr(a[1][2]);
        const scalar diag = sqr(a[0][0]) + sqr(a[1][1]) + sqr(a[2][2]);
        if (off <= 1e-30*max(diag, VSMALL)) break;

        for (label p = 0; p < 2; ++p)
        {
            for (label q = p + 1; q < 3; ++q)
            {
                if (mag(a[p][q]) < VSMALL) continue;
                const scalar theta = (a[q][q] - a[p][p])/(2*a[p][q]);
                const scalar t =
                    sign(theta)/(mag(theta) + sqrt(sqr(theta) + 1));
                const scalar c = 1/sqrt(sqr(t) + 1);
                const scalar s = t*c;
                for (label k = 0; k < 3; ++k)
                {
                    const scalar akp = a[k][p], akq = a[k][q];
                    a[k][p] = c*akp - s*akq;
                    a[k][q] = s*akp + c*akq;
                }
                for (label k = 0; k < 3; ++k)
                {
                    const scalar apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c*apk - s*aqk;
                    a[q][k] = s*apk + c*aqk;
                }
                for (label k = 0; k < 3; ++k)
                {
                    const scalar vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c*vkp - s*vkq;
                    v[k][q] = s*vkp + c*vkq;
                }
            }
        }
    }

    const scalar lMax = max(max(a[0][0], a[1][1]), a[2][2]);
    vector g(Zero);
    for (label k = 0; k < 3; ++k)
    {
        if (a[k][k] > 1e-9*lMax && lMax > 0)
        {
            const vector qk(v[0][k], v[1][k], v[2][k]);
            g += ((qk & d)/a[k][k])*qk;
        }
    }
    return g;
}

} // End namespace Foam


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::seedingModels::firstMoment::firstMoment
(
    const dictionary& dict,
    const fvMesh& mesh
)
:
    seedingModel(typeName, dict, mesh),
    nIter_(coeffs_.getOrDefault<label>("nIter", 5)),
    nbrCentres_(mesh.nBoundaryFaces(), Zero)
{
    dictionaryKeys::check
    (
        coeffs_,
        wordList({"nIter"}),
        typeName + "Coeffs"
    );

    if (nIter_ < 1)
    {
        FatalIOErrorInFunction(coeffs_)
            << "nIter must be >= 1, got " << nIter_ << exit(FatalIOError);
    }

    syncTools::swapBoundaryCellPositions(mesh, mesh.cellCentres(), nbrCentres_);
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::seedingModels::firstMoment::weights
(
    const label celli,
    const vector& d,
    DynamicList<label>& faces,
    DynamicList<scalar>& w
) const
{
    faces.clear();
    w.clear();

    const labelUList& own = mesh_.faceOwner();
    const labelUList& nei = mesh_.faceNeighbour();
    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const vectorField& C = mesh_.cellCentres();
    const cell& cFaces = mesh_.cells()[celli];

    // Offsets to the face neighbours (internal and coupled faces)
    DynamicList<vector> e(cFaces.size());
    for (const label facei : cFaces)
    {
        if (mesh_.isInternalFace(facei))
        {
            const label nb = (own[facei] == celli ? nei[facei] : own[facei]);
            faces.append(facei);
            e.append(C[nb] - C[celli]);
        }
        else
        {
            const label patchi = pbm.whichPatch(facei);
            if (pbm[patchi].coupled())
            {
                faces.append(facei);
                e.append
                (
                    nbrCentres_[facei - mesh_.nInternalFaces()] - C[celli]
                );
            }
        }
    }

    w.setSize(faces.size());
    w = Zero;
    if (magSqr(d) < VSMALL || faces.empty())
    {
        return;
    }

    // Active-set Newton: g such that sum_f max(0, e_f & g) e_f/|e_f|^2 = d
    vector g(d);
    for (label iter = 0; iter < nIter_; ++iter)
    {
        symmTensor M(Zero);
        bool any = false;
        forAll(e, i)
        {
            if ((e[i] & g) > 0)
            {
                M += sqr(e[i])/magSqr(e[i]);
                any = true;
            }
        }
        if (!any)
        {
            break;
        }

        // Pseudo-inverse: drop directions no active neighbour represents
        const vector gNew(pseudoSolve(M, d));
        if (mag(gNew - g) <= 1e-12*mag(d))
        {
            g = gNew;
            break;
        }
        g = gNew;
    }

    scalar sumW = 0;
    forAll(e, i)
    {
        w[i] = max(e[i] & g, scalar(0))/magSqr(e[i]);
        sumW += w[i];
    }
    if (sumW > 1)
    {
        forAll(w, i)
        {
            w[i] /= sumW;
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::seedingModels::firstMoment::deposit
(
    const labelUList& cells,
    const UList<point>& positions,
    const particleAmount& q,
    scalarField& amount,
    scalarField& faceAmount
) const
{
    // faceAmount: deposits onto coupled boundary faces, for the cell on the
    // other side

    const labelUList& own = mesh_.faceOwner();
    const labelUList& nei = mesh_.faceNeighbour();
    const vectorField& C = mesh_.cellCentres();

    DynamicList<label> faces(8);
    DynamicList<scalar> w(8);

    forAll(cells, i)
    {
        const label celli = cells[i];
        vector d(positions[i] - C[celli]);
        meshTools::constrainDirection(mesh_, mesh_.solutionD(), d);

        weights(celli, d, faces, w);

        const scalar qi = q[i];
        scalar kept = qi;
        forAll(faces, k)
        {
            if (w[k] <= 0) continue;
            const label facei = faces[k];
            const scalar dq = w[k]*qi;
            kept -= dq;
            if (mesh_.isInternalFace(facei))
            {
                amount[own[facei] == celli ? nei[facei] : own[facei]] += dq;
            }
            else
            {
                faceAmount[facei - mesh_.nInternalFaces()] += dq;
            }
        }
        amount[celli] += kept;
    }
}


Foam::tmp<Foam::scalarField> Foam::seedingModels::firstMoment::density
(
    scalarField& amount,
    scalarField& faceAmount
) const
{
    // Hand the coupled-face deposits to the neighbouring cells
    syncTools::swapBoundaryFaceList(mesh_, faceAmount);
    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    forAll(pbm, patchi)
    {
        const polyPatch& pp = pbm[patchi];
        if (!pp.coupled()) continue;
        const labelUList& fc = pp.faceCells();
        forAll(fc, j)
        {
            amount[fc[j]] += faceAmount[pp.start() + j - mesh_.nInternalFaces()];
        }
    }

    amount /= mesh_.V().field();

    return tmp<scalarField>::New(std::move(amount));
}


// ************************************************************************* //
