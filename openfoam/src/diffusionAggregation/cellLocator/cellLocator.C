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

#include "cellLocator.H"
#include "Pstream.H"
#include "ops.H"
#include "Random.H"
#include "coupledPolyPatch.H"
#include "processorPolyPatch.H"
#include "ListOps.H"

// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

// Append s unless it is (near) zero or already in the list
static void appendUnique(DynamicList<vector>& list, const vector& s, const scalar tol)
{
    if (mag(s) <= tol) return;
    for (const vector& t : list)
    {
        if (mag(t - s) <= tol) return;
    }
    list.append(s);
}


// Separation vectors of the translational coupled patches (cyclic, and
// processorCyclic in parallel), both signs, gathered from every rank
static vectorField cyclicSeparations(const polyMesh& mesh, const scalar tol)
{
    DynamicList<vector> seps;
    const auto addUnique = [&](const vector& s) { appendUnique(seps, s, tol); };

    for (const polyPatch& pp : mesh.boundaryMesh())
    {
        const auto* cpp = isA<coupledPolyPatch>(pp);
        if (!cpp || !cpp->separated()) continue;
        // plain processor patches have no separation; processorCyclic do
        for (const vector& s : cpp->separation())
        {
            addUnique(s);
            addUnique(-s);
        }
    }

    List<vectorField> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = seps;
    Pstream::gatherList(all);
    Pstream::scatterList(all);

    seps.clear();
    for (const vectorField& f : all)
    {
        for (const vector& s : f) addUnique(s);
    }
    return vectorField(seps);
}


// Sums of one, two and three separations (no vector with its opposite or
// twice), in that order, without duplicates
static vectorField periodicShifts(const vectorField& seps, const scalar tol)
{
    DynamicList<vector> shifts;
    const auto addUnique = [&](const vector& s) { appendUnique(shifts, s, tol); };
    const auto independent = [&](const vector& a, const vector& b)
    {
        return mag(a - b) > tol && mag(a + b) > tol;
    };

    for (const vector& a : seps) addUnique(a);
    forAll(seps, i)
    {
        for (label j = i + 1; j < seps.size(); ++j)
        {
            if (independent(seps[i], seps[j])) addUnique(seps[i] + seps[j]);
        }
    }
    forAll(seps, i)
    {
        for (label j = i + 1; j < seps.size(); ++j)
        {
            if (!independent(seps[i], seps[j])) continue;
            for (label k = j + 1; k < seps.size(); ++k)
            {
                if
                (
                    independent(seps[i], seps[k])
                 && independent(seps[j], seps[k])
                )
                {
                    addUnique(seps[i] + seps[j] + seps[k]);
                }
            }
        }
    }
    return vectorField(shifts);
}

} // End namespace Foam

// * * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * //

Foam::cellLocator::cellLocator(const polyMesh& mesh, const bool useLattice)
:
    mesh_(mesh),
    h_(1e-9*mag(mesh.bounds().span())),
    localBb_(mesh.points(), false),
    shifts_(periodicShifts(cyclicSeparations(mesh, h_), h_)),
    lattice_(false),
    origin_(Zero),
    delta_(Zero),
    nLattice_(Zero),
    latticeCell_()
{
    if (useLattice)
    {
        detectLattice();
    }

    localBb_.inflate(1e-6);
    localBb_.min() -= vector::uniform(4*h_);
    localBb_.max() += vector::uniform(4*h_);

    // Off the lattice: the octree, then the tet search.  The tet
    // decomposition's base points are built with a parallel
    // synchronisation: build them on every rank now, not lazily inside a
    // search that only some ranks reach (that deadlocks); not needed when
    // every rank's mesh is a lattice
    if (!returnReduce(lattice_, andOp<bool>()))
    {
        (void)mesh.tetBasePtIs();
    }
    if (!lattice_)
    {
        buildTree();
    }
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::cellLocator::buildTree()
{
    if (!mesh_.nCells()) return;

    Random rndGen(261782);
    treeBoundBox overallBb(mesh_.points());
    overallBb = overallBb.extend(rndGen, 1e-4);
    overallBb.min() -= point::uniform(ROOTVSMALL);
    overallBb.max() += point::uniform(ROOTVSMALL);

    tree_.reset
    (
        new indexedOctree<treeDataCell>
        (
            treeDataCell(true, mesh_, polyMesh::FACE_PLANES),
            overallBb,
            10,     // maxLevel
            10,     // leafsize
            3.0     // duplicity
        )
    );
}


void Foam::cellLocator::detectLattice()
{
    const label nCells = mesh_.nCells();
    if (!nCells) return;

    const pointField& pts = mesh_.points();
    const faceList& faces = mesh_.faces();
    const cellList& cells = mesh_.cells();
    const scalarField& V = mesh_.cellVolumes();

    // Point bounds of every cell: each must be an axis-aligned box (six
    // faces, its volume the box's)
    pointField lo(nCells);
    pointField hi(nCells);
    bool uniform = true;
    forAll(cells, celli)
    {
        if (cells[celli].size() != 6) return;
        point mn(point::max), mx(point::min);
        for (const label facei : cells[celli])
        {
            for (const label pointi : faces[facei])
            {
                mn = min(mn, pts[pointi]);
                mx = max(mx, pts[pointi]);
            }
        }
        const vector span(mx - mn);
        if (celli == 0)
        {
            delta_ = span;
            if (cmptMin(delta_) <= 0) return;
        }
        if (mag(V[celli] - cmptProduct(span)) > 1e-9*cmptProduct(span))
        {
            return;
        }
        uniform = uniform && mag(span - delta_) <= 1e-9*mag(delta_);
        lo[celli] = mn;
        hi[celli] = mx;
    }

    if (uniform)
    {
        // One cell size: the cell of a point by arithmetic
        origin_ = min(lo);
        point top(max(lo) + delta_);
        for (direction d = 0; d < vector::nComponents; ++d)
        {
            nLattice_[d] =
                label(std::round((top[d] - origin_[d])/delta_[d]));
        }
    }
    else
    {
        // Cell widths that differ (a mesh written to 6 or 10 digits, a
        // graded block): the planes of each axis, the cells' corners
        // exactly (neighbouring cells share their points)
        for (direction d = 0; d < vector::nComponents; ++d)
        {
            scalarList& pl = planes_[d];
            pl.setSize(2*nCells);
            forAll(lo, celli)
            {
                pl[2*celli] = lo[celli][d];
                pl[2*celli + 1] = hi[celli][d];
            }
            Foam::sort(pl);
            label n = 0;
            forAll(pl, i)
            {
                if (!n || pl[i] != pl[n - 1]) pl[n++] = pl[i];
            }
            pl.setSize(n);
            nLattice_[d] = n - 1;
        }
    }
    const scalar nAll = scalar(nLattice_.x())*nLattice_.y()*nLattice_.z();
    if (nAll > 8.0*nCells) return;   // too sparse a piece of a lattice

    latticeCell_.setSize(label(nAll), -1);
    forAll(lo, celli)
    {
        labelVector ijk;
        for (direction d = 0; d < vector::nComponents; ++d)
        {
            bool fits;
            if (uniform)
            {
                const scalar s = (lo[celli][d] - origin_[d])/delta_[d];
                ijk[d] = label(std::round(s));
                fits = mag(s - ijk[d]) <= 1e-6;
            }
            else
            {
                // the cell spans exactly one gap between two planes
                const scalarList& pl = planes_[d];
                ijk[d] = label
                (
                    std::lower_bound(pl.cbegin(), pl.cend(), lo[celli][d])
                  - pl.cbegin()
                );
                fits =
                    ijk[d] < pl.size() - 1
                 && pl[ijk[d]] == lo[celli][d]
                 && pl[ijk[d] + 1] == hi[celli][d];
            }
            if (!fits || ijk[d] < 0 || ijk[d] >= nLattice_[d])
            {
                latticeCell_.clear();
                return;
            }
        }
        label& slot =
            latticeCell_[ijk.x() + nLattice_.x()*(ijk.y() + nLattice_.y()*ijk.z())];
        if (slot != -1)
        {
            latticeCell_.clear();
            return;
        }
        slot = celli;
    }
    lattice_ = true;
}


Foam::label Foam::cellLocator::findCell(const point& p) const
{
    if (!mesh_.nCells() || !localBb_.contains(p))
    {
        return -1;
    }
    if (lattice_)
    {
        // The cell whose half-open box [lo, lo + delta) holds p, by
        // arithmetic; the lattice's closed outer faces belong to its end
        // cells (as in the face-plane test), up to 1e-9 cells of round-off,
        // far below the nudge.  -1: a box where this rank has no cell, or
        // outside the lattice -- every local cell is in it, so no octree
        labelVector ijk;
        for (direction d = 0; d < vector::nComponents; ++d)
        {
            const scalarList& pl = planes_[d];
            if (pl.empty())
            {
                const scalar s = (p[d] - origin_[d])/delta_[d];
                if (s < -1e-9 || s > nLattice_[d] + 1e-9)
                {
                    return -1;
                }
                ijk[d] =
                    min(max(label(std::floor(s)), label(0)), nLattice_[d] - 1);
                continue;
            }
            // the gap [pl[i], pl[i + 1]) holding p, the outer planes within
            // 1e-9 of the end cells' widths
            const label n = nLattice_[d];
            if
            (
                p[d] < pl[0] - 1e-9*(pl[1] - pl[0])
             || p[d] > pl[n] + 1e-9*(pl[n] - pl[n - 1])
            )
            {
                return -1;
            }
            const label i = label
            (
                std::upper_bound(pl.cbegin(), pl.cend(), p[d]) - pl.cbegin()
            ) - 1;
            ijk[d] = min(max(i, label(0)), n - 1);
        }
        return
            latticeCell_
            [
                ijk.x() + nLattice_.x()*(ijk.y() + nLattice_.y()*ijk.z())
            ];
    }

    // Face planes first: cheap, and for a point inside all the inner
    // half-spaces of a cell's faces, certain (that is the cell's kernel).
    // Otherwise the tet decomposition.
    const label celli = tree_->findInside(p);
    return celli >= 0 ? celli : mesh_.findCell(p, polyMesh::CELL_TETS);
}


void Foam::cellLocator::reduceOwners(labelList& owner)
{
    if (Pstream::parRun())
    {
        Pstream::listCombineGather(owner, minEqOp<label>());
        Pstream::listCombineScatter(owner);
    }
}


Foam::vector Foam::cellLocator::nudgeDirection()
{
    // A generic direction: no mesh face is likely to contain it
    return normalised(vector(1.0, 0.7548776662466927, 0.5698402909980532));
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::labelList Foam::cellLocator::locateLocal
(
    const UList<point>& points
) const
{
    const vector nudge(h_*nudgeDirection());
    labelList cells(points.size(), -1);
    forAll(points, i)
    {
        cells[i] = findCell(points[i] + nudge);
    }
    return cells;
}


Foam::labelList Foam::cellLocator::locate
(
    UList<point>& points,
    boolList& located
) const
{
    const vector t(nudgeDirection());

    // Sign patterns tried in turn; the last (zero) is the unnudged point
    static const scalar signs[9][3] =
    {
        { 1,  1,  1}, {-1, -1, -1},
        { 1,  1, -1}, {-1, -1,  1},
        { 1, -1,  1}, {-1,  1, -1},
        {-1,  1,  1}, { 1, -1, -1},
        { 0,  0,  0}
    };

    const label myProc = Pstream::myProcNo();
    labelList cells(points.size(), -1);
    located.setSize(points.size());
    located = false;

    labelList todo(identity(points.size()));

    for (label pass = 0; pass < 9 && returnReduce(todo.size(), maxOp<label>()); ++pass)
    {
        const vector nudge
        (
            h_*signs[pass][0]*t.x(),
            h_*signs[pass][1]*t.y(),
            h_*signs[pass][2]*t.z()
        );

        labelList candidate(todo.size(), -1);
        labelList owner(todo.size(), labelMax);

        forAll(todo, i)
        {
            candidate[i] = findCell(points[todo[i]] + nudge);
            if (candidate[i] >= 0)
            {
                owner[i] = myProc;
            }
        }

        reduceOwners(owner);

        // Not in any cell: the periodic images, in the same pass.  The
        // owner code shift*nProcs + rank makes the fewest-shift image win,
        // then the lowest rank
        if (shifts_.size())
        {
            const label nProcs = Pstream::nProcs();
            forAll(todo, i)
            {
                if (owner[i] != labelMax) continue;
                const point p(points[todo[i]] + nudge);
                forAll(shifts_, k)
                {
                    const point q(p + shifts_[k]);
                    const label celli = findCell(q);
                    if (celli >= 0)
                    {
                        candidate[i] = celli;
                        owner[i] = (k + 1)*nProcs + myProc;
                        break;
                    }
                }
            }
            reduceOwners(owner);
            forAll(todo, i)
            {
                if (owner[i] != labelMax && owner[i] >= nProcs)
                {
                    if (owner[i] % nProcs == myProc)
                    {
                        points[todo[i]] += shifts_[owner[i]/nProcs - 1];
                    }
                    owner[i] = owner[i] % nProcs;
                }
            }
        }

        DynamicList<label> remaining(todo.size());
        forAll(todo, i)
        {
            if (owner[i] == labelMax)
            {
                remaining.append(todo[i]);
            }
            else
            {
                located[todo[i]] = true;
                if (owner[i] == myProc)
                {
                    cells[todo[i]] = candidate[i];
                }
            }
        }
        todo.transfer(remaining);
    }

    return cells;
}


// ************************************************************************* //
