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
    Foam::rowStencil

Description
    The internal-face part of a Laplacian matrix on any mesh as rows: each
    cell's face neighbours and their coefficients (compressed rows, built
    once from the LDU addressing), for a Chebyshev stage of several fields
    stored interleaved in one pass over the cells -- each row read once for
    all the fields, a neighbour's values in one cache line, each value read
    and written once a cell -- where the LDU face loop reads the addressing
    and scatters into a work array, then an update loop reads it back.
    Only where no boundary face adds to the matrix (closed(): no coupled
    patch, every patch coefficient zero -- walls and empty patches of a
    serial run); elsewhere the caller keeps the LDU face loop.

SourceFiles
    rowStencil.C

\*---------------------------------------------------------------------------*/

#ifndef rowStencil_H
#define rowStencil_H

#include "fvMesh.H"
#include "fvMatrices.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class rowStencil Declaration
\*---------------------------------------------------------------------------*/

class rowStencil
{
    // Private Data

        //- True if the boundary adds nothing to the matrix
        bool closed_;

        //- Row i's entries are [start_[i], start_[i+1])
        labelList start_;

        //- The neighbour cell of each entry
        labelList neighbour_;

        //- The face coefficient of each entry
        scalarField coeff_;


public:

    // Constructors

        //- The rows of the Laplacian matrix M on mesh (empty unless closed)
        rowStencil(const fvMesh& mesh, const fvScalarMatrix& M);

        //- No copy construct
        rowStencil(const rowStencil&) = delete;

        //- No copy assignment
        void operator=(const rowStencil&) = delete;


    // Member Functions

        //- True if no boundary face adds to the matrix: fusedStageInterleaved
        //  applies
        bool closed() const { return closed_; }

        //- Memory held [bytes]
        label bytes() const
        {
            return sizeof(label)*(start_.size() + neighbour_.size())
              + sizeof(scalar)*coeff_.size();
        }

        //- One Chebyshev stage of nf fields stored interleaved (field j of
        //  cell i at i*nf + j: a neighbour's values in one cache line), in
        //  one pass: next = c (x + r L x) - d p, p = next, y += w next.  x
        //  is only read: the caller swaps x and p
        void fusedStageInterleaved
        (
            const label nf,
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
