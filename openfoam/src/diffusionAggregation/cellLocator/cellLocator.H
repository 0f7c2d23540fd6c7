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

    Lattice meshes (blockMesh boxes, and their processor pieces): when every
    cell is an axis-aligned box (checked from the cell's point bounds and
    its volume) and the boxes tile a grid of axis planes, a point's cell is
    the box [lo, hi) that holds it (the lattice's outer faces belong to its
    end cells; a box where this rank has no cell: not here), found by
    arithmetic where the cells are of one size, else by a binary search of
    each axis's planes (a box written to 6 or 10 digits, whose widths
    differ in the last digits; a graded block); no octree is built.

SourceFiles
    cellLocator.C

\*---------------------------------------------------------------------------*/

#ifndef cellLocator_H
#define cellLocator_H

#include "polyMesh.H"
#include "boundBox.H"
#include "indexedOctree.H"
#include "treeDataCell.H"
#include "labelVector.H"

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

        //- Lattice of equal axis-aligned box cells: origin, cell size,
        //  counts, and the cell at (i, j, k) (-1: none on this rank)
        bool lattice_;
        point origin_;
        vector delta_;
        labelVector nLattice_;
        labelList latticeCell_;

        //- Of a lattice whose cells differ in size, each axis's planes
        //  (nLattice + 1, ascending; empty for one cell size)
        FixedList<scalarList, 3> planes_;

        //- Octree of the cells with cached bounding boxes and the face-plane
        //  inside test; points it does not place go to polyMesh's
        //  tet-decomposition search (non-convex cells, warped faces)
        //  (not built on a lattice mesh)
        autoPtr<indexedOctree<treeDataCell>> tree_;


    // Private Member Functions

        //- The local cell holding p (-1: none on this rank)
        label findCell(const point& p) const;

        //- Build the octree of the cells
        void buildTree();

        //- Detect a lattice mesh and fill its cell map
        void detectLattice();

        //- Lowest owner code of each point over the ranks
        static void reduceOwners(labelList& owner);

        //- The fixed, generic direction of the nudge
        static vector nudgeDirection();


public:

    // Constructors

        //- Construct for a mesh; lattice arithmetic where the mesh allows
        //  it, unless useLattice is false
        explicit cellLocator(const polyMesh& mesh, const bool useLattice = true);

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

        //- The local cell of each point moved by the first nudge, -1 if
        //  it is not in this rank's cells; no communication.  A point
        //  placed here is owned here by locate() too (the first pass
        //  decides and the nudged point lies in one cell), so only the
        //  others need locate() on every rank (decomposed clouds).
        labelList locateLocal(const UList<point>& points) const;

        //- The periodic shifts tried for points outside every cell
        const vectorField& shifts() const { return shifts_; }

        //- True if cells are found by lattice arithmetic
        bool lattice() const { return lattice_; }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
