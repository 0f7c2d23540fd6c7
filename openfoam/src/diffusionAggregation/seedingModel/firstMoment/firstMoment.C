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

//- M g = d: by Cholesky where M is clearly positive definite (its pivots
//  above 1e-6 of its largest diagonal entry), else by pseudoSolve
static inline vector solveMoment(const symmTensor& M, const vector& d)
{
    const scalar tol = 1e-6*max(max(M.xx(), M.yy()), M.zz());
    const scalar l11 = M.xx();
    if (!(l11 > tol)) return pseudoSolve(M, d);
    const scalar r1 = 1/sqrt(l11);
    const scalar l21 = M.xy()*r1;
    const scalar l31 = M.xz()*r1;
    const scalar p2 = M.yy() - l21*l21;
    if (!(p2 > tol)) return pseudoSolve(M, d);
    const scalar r2 = 1/sqrt(p2);
    const scalar l32 = (M.yz() - l31*l21)*r2;
    const scalar p3 = M.zz() - l31*l31 - l32*l32;
    if (!(p3 > tol)) return pseudoSolve(M, d);
    const scalar r3 = 1/sqrt(p3);
    // L y = d, then L^T g = y
    const scalar y1 = d.x()*r1;
    const scalar y2 = (d.y() - l21*y1)*r2;
    const scalar y3 = (d.z() - l31*y1 - l32*y2)*r3;
    const scalar g3 = y3*r3;
    const scalar g2 = (y2 - l32*g3)*r2;
    const scalar g1 = (y1 - l21*g2 - l31*g3)*r1;
    return vector(g1, g2, g3);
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

void Foam::seedingModels::firstMoment::neighbours
(
    const label celli,
    DynamicList<label>& targets,
    DynamicList<vector>& e
) const
{
    targets.clear();
    e.clear();

    const labelUList& own = mesh_.faceOwner();
    const labelUList& nei = mesh_.faceNeighbour();
    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const vectorField& C = mesh_.cellCentres();
    const label nInternal = mesh_.nInternalFaces();

    // Offsets to the face neighbours (internal and coupled faces)
    for (const label facei : mesh_.cells()[celli])
    {
        if (facei < nInternal)
        {
            const label nb = (own[facei] == celli ? nei[facei] : own[facei]);
            targets.append(nb);
            e.append(C[nb] - C[celli]);
        }
        else if (pbm[pbm.whichPatch(facei)].coupled())
        {
            targets.append(-1 - (facei - nInternal));
            e.append(nbrCentres_[facei - nInternal] - C[celli]);
        }
    }
}


void Foam::seedingModels::firstMoment::solveWeights
(
    const UList<vector>& e,
    const vector& d,
    scalar* w
) const
{
    const label n = e.size();
    for (label i = 0; i < n; ++i)
    {
        w[i] = 0;
    }
    if (magSqr(d) < VSMALL || !n)
    {
        return;
    }

    // Active-set Newton: g such that sum_f max(0, e_f & g) e_f/|e_f|^2 = d.
    // Given its active set the system is linear: once an update leaves the
    // active set as it was, g solves it (the next solve would return g).
    const bool masked = n <= 64;
    uint64_t previous = 0;
    vector g(d);
    for (label iter = 0; iter < nIter_; ++iter)
    {
        symmTensor M(Zero);
        uint64_t active = 0;
        bool any = false;
        for (label i = 0; i < n; ++i)
        {
            if ((e[i] & g) > 0)
            {
                M += sqr(e[i])/magSqr(e[i]);
                any = true;
                if (masked) active |= uint64_t(1) << i;
            }
        }
        if (!any || (masked && iter && active == previous))
        {
            break;
        }
        previous = active;

        // Drop directions no active neighbour represents
        const vector gNew(solveMoment(M, d));
        if (!masked && mag(gNew - g) <= 1e-12*mag(d))
        {
            g = gNew;
            break;
        }
        g = gNew;
    }

    scalar sumW = 0;
    for (label i = 0; i < n; ++i)
    {
        w[i] = max(e[i] & g, scalar(0))/magSqr(e[i]);
        sumW += w[i];
    }
    if (sumW > 1)
    {
        for (label i = 0; i < n; ++i)
        {
            w[i] /= sumW;
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::seedingModels::firstMoment::makeStencil
(
    const labelUList& cells,
    const UList<point>& positions,
    stencil& s
) const
{
    const vectorField& C = mesh_.cellCentres();
    const label nP = cells.size();

    // The particles in cell order (a counting sort): each cell's
    // neighbours found once, and the mesh read in its own order
    labelList start(mesh_.nCells() + 1, Zero);
    for (const label celli : cells)
    {
        ++start[celli + 1];
    }
    for (label c = 0; c < mesh_.nCells(); ++c)
    {
        start[c + 1] += start[c];
    }
    labelList order(nP);
    {
        labelList next(SubList<label>(start, mesh_.nCells()));
        forAll(cells, i)
        {
            order[next[cells[i]]++] = i;
        }
    }

    // The rows in cell order: row k is particle order[k]
    const label prefetchAhead = 16;
    s.targets.clear();
    s.weights.clear();
    s.targets.reserve(4*nP);
    s.weights.reserve(4*nP);
    s.offsets.setSize(nP + 1);
    s.offsets[0] = 0;
    DynamicList<label> nbr(32);
    DynamicList<vector> e(32);
    DynamicList<scalar> w(32);
    for (label celli = 0; celli < mesh_.nCells(); ++celli)
    {
        if (start[celli] == start[celli + 1]) continue;
        neighbours(celli, nbr, e);
        w.setSize(nbr.size());
        for (label k = start[celli]; k < start[celli + 1]; ++k)
        {
            const label i = order[k];
            // The particles come in random order: fetch ahead
            if (k + prefetchAhead < nP)
            {
                __builtin_prefetch(&positions[order[k + prefetchAhead]]);
            }
            vector d(positions[i] - C[celli]);
            meshTools::constrainDirection(mesh_, mesh_.solutionD(), d);
            solveWeights(e, d, w.data());

            scalar given = 0;
            forAll(nbr, j)
            {
                if (w[j] <= 0) continue;
                s.targets.append(nbr[j]);
                s.weights.append(w[j]);
                given += w[j];
            }
            s.targets.append(celli);
            s.weights.append(1 - given);
            s.offsets[k + 1] = s.targets.size();
        }
    }

    s.rows.setSize(nP);
    forAll(order, k)
    {
        s.rows[order[k]] = k;
    }
    s.particles.transfer(order);
    return true;
}


void Foam::seedingModels::firstMoment::deposit
(
    const labelUList& cells,
    const UList<point>& positions,
    const particleAmount& q,
    scalarField& amount,
    scalarField& faceAmount
) const
{
    stencil s;
    makeStencil(cells, positions, s);
    seedingModel::deposit(s, q, amount, faceAmount);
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
