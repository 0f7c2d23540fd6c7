/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Namespace
    Foam::cellOrder

Description
    How well the mesh's cells are ordered for the smoothing's matrix
    products: the bandwidth of the face addressing (the largest
    neighbour - owner of an internal face, renumberMesh's "band") over the
    cell count, the largest over the ranks.  A mesh in a good order (a
    blockMesh, or any mesh after renumberMesh) has a small relative band
    (a blockMesh box: one layer of cells, nx ny/(nx ny nz)); a mesh whose
    cells come in no order (gmshToFoam's) has a band close to 1, and every
    product then misses the cache: measured on a 148k-tet mesh of a bed,
    382 ns per cell and product against 157 ns after renumberMesh
    -overwrite, the same products (a box of 138k hexes: 140 ns).

SourceFiles
    (header only)

\*---------------------------------------------------------------------------*/

#ifndef cellOrder_H
#define cellOrder_H

#include "fvMesh.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace cellOrder
{

//- The face addressing's bandwidth over the cell count, the largest over
//  the ranks (0 for a mesh without internal faces)
inline scalar relativeBand(const fvMesh& mesh)
{
    const labelUList& own = mesh.lduAddr().lowerAddr();
    const labelUList& nei = mesh.lduAddr().upperAddr();
    label band = 0;
    forAll(nei, facei)
    {
        band = max(band, nei[facei] - own[facei]);
    }
    return returnReduce
    (
        scalar(band)/max(mesh.nCells(), label(1)),
        maxOp<scalar>()
    );
}

//- Above this relative band the cells are taken to be in no order
inline constexpr scalar unordered()
{
    return 0.5;
}

} // End namespace cellOrder
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
