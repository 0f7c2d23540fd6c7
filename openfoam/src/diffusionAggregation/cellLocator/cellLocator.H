/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM.

    diffagg is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

Class
    Foam::cellLocator

Description
    Finds the owner cell of points with an octree of the cells (face-plane
    test, then polyMesh's tet-decomposition search for the points it does
    not place), with a deterministic tie-break that does not depend
    on the decomposition: a point on a face, edge or vertex (including
    processor faces and walls) is owned by exactly one cell on exactly one
    processor.

    Rule: the point is located after a tiny nudge h*t along a fixed,
    generic direction t (h = 1e-9 of the global bounding-box diagonal).
    Points the nudge pushes out of the domain (on a wall, edge or corner)
    are retried with the other seven sign patterns of t, then unnudged.
    After each pass, the lowest processor that found a point owns it
    (a reduction over the points still unlocated).  Every rank must call
    locate() with the same points.

    Periodic (translational cyclic) meshes: a point that no cell holds is
    retried, in the same pass, at its periodic images (the point moved by
    sums of up to three of the cyclic patches' separation vectors, fewest
    first).  A point on a cyclic patch, or a little outside it, is thereby
    owned exactly like its image on the other side, and locate() moves it
    to that image (the position the seeding needs relative to its cell).
    Rotational cyclics are not wrapped.

SourceFiles
    cellLocator.C

\*---------------------------------------------------------------------------*/

#ifndef cellLocator_H
#define cellLocator_H

#include "polyMesh.H"
#include "boundBox.H"
#include "indexedOctree.H"
#include "treeDataCell.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class cellLocator Declaration
\*---------------------------------------------------------------------------*/

class cellLocator
{
    // Private Data

        //- The mesh
        const polyMesh& mesh_;

        //- Nudge length
        scalar h_;

        //- Local mesh bounds, grown by a few nudges
        boundBox localBb_;

        //- Periodic shifts: sums of up to three cyclic separation vectors,
        //  the same on every rank, fewest vectors first
        vectorField shifts_;

        //- Octree of the cells with cached bounding boxes and the face-plane
        //  inside test; points it does not place go to polyMesh's
        //  tet-decomposition search (non-convex cells, warped faces)
        autoPtr<indexedOctree<treeDataCell>> tree_;


    // Private Member Functions

        //- The local cell holding p (-1: none on this rank)
        label findCell(const point& p) const;

        //- Lowest owner code of each point over the ranks
        static void reduceOwners(labelList& owner);


public:

    // Constructors

        //- Construct for a mesh
        explicit cellLocator(const polyMesh& mesh);

        //- No copy construct
        cellLocator(const cellLocator&) = delete;

        //- No copy assignment
        void operator=(const cellLocator&) = delete;


    // Member Functions

        //- Locate points (the same list on every rank).
        //  Returns the local cell of each point this rank owns, -1 for the
        //  others; located[i] is true on every rank when some rank owns i.
        //  A point found at a periodic image is moved to that image on
        //  the rank that owns it.
        labelList locate(UList<point>& points, boolList& located) const;

        //- The periodic shifts tried for points outside every cell
        const vectorField& shifts() const { return shifts_; }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
