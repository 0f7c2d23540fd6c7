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

// * * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * //

Foam::cellLocator::cellLocator(const polyMesh& mesh)
:
    mesh_(mesh),
    h_(1e-9*mag(mesh.bounds().span())),
    localBb_(mesh.points(), false)
{
    localBb_.inflate(1e-6);
    localBb_.min() -= vector::uniform(4*h_);
    localBb_.max() += vector::uniform(4*h_);

    // The tet decomposition's base points are built with a parallel
    // synchronisation: build them on every rank now, not lazily inside a
    // search that only some ranks reach (that deadlocks)
    (void)mesh.tetBasePtIs();

    if (mesh.nCells())
    {
        Random rndGen(261782);
        treeBoundBox overallBb(mesh.points());
        overallBb = overallBb.extend(rndGen, 1e-4);
        overallBb.min() -= point::uniform(ROOTVSMALL);
        overallBb.max() += point::uniform(ROOTVSMALL);

        tree_.reset
        (
            new indexedOctree<treeDataCell>
            (
                treeDataCell(true, mesh, polyMesh::FACE_PLANES),
                overallBb,
                10,     // maxLevel
                10,     // leafsize
                3.0     // duplicity
            )
        );
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::labelList Foam::cellLocator::locate
(
    const UList<point>& points,
    boolList& located
) const
{
    // A generic direction: no mesh face is likely to contain it
    const vector t
    (
        normalised(vector(1.0, 0.7548776662466927, 0.5698402909980532))
    );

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
            const point p(points[todo[i]] + nudge);

            if (tree_.valid() && localBb_.contains(p))
            {
                // Face planes first: cheap, and for a point inside all the
                // inner half-spaces of a cell's faces, certain (that is
                // the cell's kernel).  Otherwise the tet decomposition.
                candidate[i] = tree_->findInside(p);
                if (candidate[i] < 0)
                {
                    candidate[i] = mesh_.findCell(p, polyMesh::CELL_TETS);
                }
                if (candidate[i] >= 0)
                {
                    owner[i] = myProc;
                }
            }
        }

        if (Pstream::parRun())
        {
            Pstream::listCombineGather(owner, minEqOp<label>());
            Pstream::listCombineScatter(owner);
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
