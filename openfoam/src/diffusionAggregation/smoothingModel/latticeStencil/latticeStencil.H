/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Class
    Foam::latticeStencil

Description
    The internal-face part of a Laplacian matrix on a box mesh (a blockMesh
    box or a processor piece of one) as a constant-coefficient 7-point
    stencil: cell (i, j, k) is cell i + nx (j + ny k), its neighbours are at
    the strides 1, nx, nx ny, and each direction has one coefficient.  No
    index arrays are read; boundary faces (walls, processor and cyclic
    patches) stay with the caller's patch loop and OpenFOAM's interface
    updates.

    Detected from the matrix itself: every internal face must be axis
    aligned, join cells at its direction's stride, and the faces of each
    direction must be exactly the lattice's pairs (count and no repeats).
    Where the coefficients of each direction are equal to 1e-12 relative
    (a uniform diffusivity on a mesh whose points are written to full
    precision) the stencil keeps one per direction; otherwise it keeps
    each face's, 3 values a cell (24 B a cell, read once a stage for all
    the fields): a blockMesh box written with writePrecision 6 or 10, whose
    cell widths differ from each other by 1e-9 to 1e-4, or a per-cell
    bandwidth.  Anything else: valid() is false and the caller keeps the
    LDU face loop.

SourceFiles
    latticeStencil.C

\*---------------------------------------------------------------------------*/

#ifndef latticeStencil_H
#define latticeStencil_H

#include "fvMesh.H"
#include "fvMatrices.H"
#include "UPtrList.H"
#include "labelVector.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

//- True if no boundary face of mesh adds to the Laplacian matrix M: no
//  coupled patch, every patch coefficient zero (walls with zero flux, empty
//  patches)
bool boundaryAddsNothing(const fvMesh& mesh, const fvScalarMatrix& M);


/*---------------------------------------------------------------------------*\
                       Class latticeStencil Declaration
\*---------------------------------------------------------------------------*/

class latticeStencil
{
    // Private Data

        //- True if the matrix is a lattice stencil
        bool valid_;

        //- Cells per direction
        labelVector n_;

        //- Face coefficient per direction (a uniform stencil)
        vector c_;

        //- True if every face of a direction has its coefficient c_
        bool uniform_;

        //- Otherwise, per direction, the coefficient of the face between
        //  cell a and a + stride at a (the rest zero)
        FixedList<scalarField, 3> faceCoeffs_;

        //- True if no boundary face adds to the matrix (no coupled patch,
        //  every patch coefficient zero: a box with zero-flux walls)
        bool closed_;


public:

    // Constructors

        //- Detect the stencil of the Laplacian matrix M on mesh
        latticeStencil(const fvMesh& mesh, const fvScalarMatrix& M);

        //- No copy construct
        latticeStencil(const latticeStencil&) = delete;

        //- No copy assignment
        void operator=(const latticeStencil&) = delete;


    // Member Functions

        //- True if the matrix's internal faces are a lattice stencil
        bool valid() const { return valid_; }

        //- Cells per direction
        const labelVector& n() const { return n_; }

        //- True if each direction has one coefficient
        bool uniform() const { return uniform_; }

        //- True if the boundary adds nothing: the stencil is the whole
        //  matrix, and fusedStage applies
        bool closed() const { return valid_ && closed_; }

        //- For every field j: y_j += scale*(sum over internal faces of
        //  coefficient*(difference)), in flux form (the sum is zero)
        void addFlux
        (
            const List<const scalar*>& x,
            const List<scalar*>& y,
            const scalar scale
        ) const;

        //- One Chebyshev stage of one field on a closed box, in one pass:
        //  next = c (x + r L x) - d p, then p = next and y += w next, with
        //  L x each cell's sum in addFlux's order (the same bits as addFlux
        //  into a zeroed array and the update after it).  x is only read:
        //  the caller swaps x and p.  Reads x, r and p and writes p and y
        //  once a cell: half the memory traffic of addFlux and the update
        void fusedStage
        (
            const scalar* x,
            scalar* p,
            scalar* y,
            const scalar* r,
            const scalar c,
            const scalar d,
            const scalar w
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
