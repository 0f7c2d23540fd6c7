/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Description
    Reading a decomposed x cloud: each rank reads its processor part and
    keeps the particles it locates itself; the rest (near processor faces,
    or written to another rank) are located on every rank and kept by the
    rank the tie-break gives them to, so that ownership is that of the
    undecomposed cloud.

\*---------------------------------------------------------------------------*/

#include "particleCloud.H"
#include "cellLocator.H"
#include "IFstream.H"
#include "OSspecific.H"
#include "clockTime.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

// The values of every rank's list, concatenated in rank order
template<class Type>
static Field<Type> allGather(const Field<Type>& mine)
{
    List<Field<Type>> parts(Pstream::nProcs());
    parts[Pstream::myProcNo()] = mine;
    Pstream::gatherList(parts);
    Pstream::scatterList(parts);
    label n = 0;
    for (const Field<Type>& p : parts)
    {
        n += p.size();
    }
    Field<Type> all(n);
    n = 0;
    for (const Field<Type>& p : parts)
    {
        SubList<Type>(all, p.size(), n) = p;
        n += p.size();
    }
    return all;
}

// a[ia] followed by b[ib]
template<class Type>
static List<Type> join
(
    const UList<Type>& a,
    const labelUList& ia,
    const UList<Type>& b,
    const labelUList& ib
)
{
    List<Type> result(ia.size() + ib.size());
    forAll(ia, i)
    {
        result[i] = a[ia[i]];
    }
    forAll(ib, i)
    {
        result[ia.size() + i] = b[ib[i]];
    }
    return result;
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::particleCloud::checkParts(const word& file, const bool here) const
{
    const Time& runTime = mesh_.time();
    boolList have(Pstream::nProcs(), false);
    have[Pstream::myProcNo()] = here;
    Pstream::gatherList(have);
    Pstream::scatterList(have);

    OStringStream missing;
    forAll(have, proci)
    {
        if (!have[proci])
        {
            missing
                << "    "
                << runTime.globalPath()/("processor" + Foam::name(proci))
                  /runTime.timeName()/"lagrangian"/name_/file
                << nl;
        }
    }
    if (!missing.str().empty())
    {
        FatalErrorInFunction
            << "Missing part of the decomposed cloud " << name_
            << " at time " << runTime.timeName() << ":" << nl
            << missing.str().c_str()
            << "    (the other processors have theirs): decompose it"
            << " again; nothing written" << exit(FatalError);
    }
}


void Foam::particleCloud::readDecomposedX
(
    const bool readU,
    const bool readF,
    const bool dropOutside,
    const bool latticeSearch
)
{
    clockTime clock;

    const fileName local(localDir(mesh_.time(), name_));
    checkParts("x", xParts(local) >= 0);
    dir_ = local;
    decomposed_ = true;

    // The number of ranks the cloud was split for (diffagg's header entry)
    {
        const label nProcs = xParts(dir_);
        if (nProcs != Pstream::nProcs())
        {
            FatalErrorInFunction
                << "Cloud file " << dir_/"x" << " is part of a cloud"
                << " decomposed for " << nProcs << " ranks; this run has "
                << Pstream::nProcs() << ": write it again for "
                << Pstream::nProcs() << " ranks; nothing written"
                << exit(FatalError);
        }
    }

    // x and d first (to locate); U and f one at a time afterwards, each
    // reduced to the owned particles at once: at most one full optional
    // list is held beside the owned ones
    vectorField x;
    scalarField d;
    readFile(dir_/"x", true, x, &format_);
    readFile(dir_/"d", true, d);
    const label n = x.size();

    checkLength("d", d.size(), n);
    checkPositive("d", d);
    nTotal_ = returnReduce(n, sumOp<label>());
    readTime_ = clock.timeIncrement();

    const cellLocator locator(mesh_, latticeSearch);
    if (returnReduce(locator.lattice(), andOp<bool>()))
    {
        search_ = "lattice";
    }

    // Found here by the first nudge: owned here (see cellLocator)
    DynamicList<label> mine(n);
    DynamicList<label> away;
    {
        const labelList here(locator.locateLocal(x));
        forAll(here, i)
        {
            (here[i] >= 0 ? mine : away).append(i);
        }
        cells_ = labelList(UIndirectList<label>(here, mine));
    }

    // The others: to every rank, located there with the full rule
    vectorField awayX(allGather(vectorField(x, away)));
    const scalarField awayD(allGather(scalarField(d, away)));
    boolList located;
    const labelList awayCells(locator.locate(awayX, located));
    nHandedOn_ = awayX.size();
    locateTime_ = clock.timeIncrement();

    dropOutsideParticles(awayX, awayD, located, dropOutside);

    DynamicList<label> gained;
    forAll(awayCells, i)
    {
        if (awayCells[i] >= 0)
        {
            gained.append(i);
        }
    }

    const label nMine = mine.size();
    cells_.setSize(nMine + gained.size());
    forAll(gained, i)
    {
        cells_[nMine + i] = awayCells[gained[i]];
    }
    positions_ = join<vector>(x, mine, awayX, gained);
    x.clear();
    d_ = join<scalar>(d, mine, awayD, gained);
    d.clear();

    if (readU)
    {
        vectorField U;
        hasU_ = returnReduce(readFile(dir_/"U", false, U), orOp<bool>());
        if (hasU_)
        {
            checkLength("U", U.size(), n);
            U_ = join<vector>(U, mine, allGather(vectorField(U, away)), gained);
        }
    }
    if (readF)
    {
        vectorField f;
        hasF_ = returnReduce(readFile(dir_/"f", false, f), orOp<bool>());
        if (hasF_)
        {
            checkLength("f", f.size(), n);
            f_ = join<vector>(f, mine, allGather(vectorField(f, away)), gained);
        }
    }
    index_ = identity(cells_.size());

    reduce(nDropped_, maxOp<label>());
    readTime_ += clock.timeIncrement();
}


// ************************************************************************* //
