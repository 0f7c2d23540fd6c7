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
    Foam::heapReuse

Description
    Keep freed memory in the process for the next allocation of the same
    size.  glibc maps every block above its mmap threshold (128 kB to
    32 MB) afresh and returns it on free, so each of the aggregation's
    field-sized work arrays (and the solver's, every step) costs a page
    fault and the kernel's zeroing of every page: on a 128^3 box with 524k
    particles the kernel's clear_page was 23 % of the utility's time.  With
    mmap off and the heap never trimmed the blocks are reused: measured
    there, seed + smooth + write 6.0 -> 5.4 s, the peak memory the same
    (2.06 against 2.08 GB).  Called first thing by the applications; the
    library itself leaves the allocator alone (a stock solver loading the
    function object keeps its own settings).

SourceFiles
    (header only)

\*---------------------------------------------------------------------------*/

#ifndef heapReuse_H
#define heapReuse_H

#include <climits>
#include <malloc.h>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace heapReuse
{

//- Every allocation from the heap, and the heap never trimmed
inline void keepFreedMemory()
{
#ifdef M_MMAP_MAX
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
#endif
}

} // End namespace heapReuse
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
