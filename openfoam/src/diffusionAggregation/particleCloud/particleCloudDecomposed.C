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

// values without the entries at the increasing indices skip, followed by
// extra[take]: in place, reallocated only when the size changes
template<class Type>
static void compactAppend
(
    List<Type>& values,
    const labelUList& skip,
    const UList<Type>& extra,
    const labelUList& take
)
{
    label k = 0;
    label s = 0;
    forAll(values, i)
    {
        if (s < skip.size() && skip[s] == i)
        {
            ++s;
            continue;
        }
        values[k++] = values[i];
    }
    if (k + take.size() != values.size())
    {
        values.setSize(k + take.size());
    }
    forAll(take, j)
    {
        values[k + j] = extra[take[j]];
    }
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::vectorField Foam::particleCloud::handedOn
(
    const UList<vector>& awayValues
) const
{
    const vectorField all(allGather(vectorField(awayValues)));
    return vectorField(all, gained_);
}


Foam::label Foam::particleCloud::listLength
(
    const objectRegistry& db,
    const fileName& file
)
{
    IFstream is(file);
    readHeader(db, is, file);
    const label n = readLabel(is);
    if (is.bad() || is.fail() || n < 0)
    {
        FatalIOErrorInFunction(is)
            << "No list length after the header of " << file
            << exit(FatalIOError);
    }
    return n;
}


void Foam::particleCloud::checkWholeAndParts() const
{
    const Time& runTime = mesh_.time();
    const fileName whole(cloudDir(runTime, name_));
    const bool wholeX = isFile(whole/"x") && xParts(whole) < 0;
    const bool wholeNative = nativeIn(whole);
    if (!wholeX && !wholeNative)
    {
        return;
    }

    // The parts: this rank's in parallel; serial, every processor folder's
    const fileName root(runTime.globalPath());
    DynamicList<fileName> dirs;
    if (Pstream::parRun())
    {
        dirs.append(localDir(runTime, name_));
    }
    else
    {
        for (label proci = 0; isDir(root/("processor" + Foam::name(proci))); ++proci)
        {
            dirs.append
            (
                root/("processor" + Foam::name(proci))/runTime.timeName()
               /"lagrangian"/name_
            );
        }
    }
    bool partsX = false;
    bool partsNative = false;
    label nParts = 0;
    label nInParts = 0;
    for (const fileName& dir : dirs)
    {
        if (xParts(dir) >= 0)
        {
            partsX = true;
            ++nParts;
        }
        else if (nativeIn(dir))
        {
            partsNative = true;
            ++nParts;
            nInParts += listLength
            (
                mesh_,
                dir/(isFile(dir/"coordinates") ? "coordinates" : "positions")
            );
        }
    }
    reduce(partsX, orOp<bool>());
    reduce(partsNative, orOp<bool>());
    if (!partsX && !partsNative)
    {
        return;
    }
    reduce(nParts, sumOp<label>());
    reduce(nInParts, sumOp<label>());
    if (Pstream::parRun() && nParts != Pstream::nProcs())
    {
        // Parts missing: the reader names them (checkParts)
        return;
    }

    // Serial and parallel runs read the same cloud when the parts are
    // decomposePar's split of the whole OpenFOAM cloud (the same parcels,
    // as many in all), or when the whole cloud is an x cloud and the parts
    // are not (every rank reads the whole x cloud; decomposePar also splits
    // an x cloud beside an OpenFOAM one into parts that are never read)
    if (wholeX && !partsX)
    {
        return;
    }
    label nWhole = -1;
    if (wholeNative && !wholeX)
    {
        nWhole = listLength
        (
            mesh_,
            whole/(isFile(whole/"coordinates") ? "coordinates" : "positions")
        );
        if (partsNative && !partsX && nWhole == nInParts)
        {
            return;
        }
    }

    FatalErrorInFunction
        << "The cloud " << name_ << " at time " << runTime.timeName()
        << " is there twice:" << nl
        << "    whole, in " << whole << " ("
        << (wholeX ? "an x cloud" : "an OpenFOAM cloud");
    if (nWhole >= 0)
    {
        FatalError << ", " << nWhole << " parcels";
    }
    FatalError
        << ")" << nl
        << "    decomposed, in " << root/"processor*"/runTime.timeName()
          /"lagrangian"/name_ << " (" << nParts << " parts, "
        << (partsX ? "an x cloud" : "an OpenFOAM cloud");
    if (partsNative && !partsX)
    {
        FatalError << ", " << nInParts << " parcels";
    }
    FatalError
        << ")" << nl
        << "    A serial run would read the first, a parallel one the"
        << " second: remove the one that is not meant; nothing written"
        << exit(FatalError);
}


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

    // x and d only (to locate and seed the volume): U and f are read later,
    // chunk by chunk (readOwned).  The owned particles are kept in place.
    vectorField x;
    scalarField d;
    readFile(dir_/"x", true, x, &format_);
    readFile(dir_/"d", true, d);
    nLocal_ = x.size();

    checkLength("d", d.size(), nLocal_);
    checkPositive("d", d);
    nTotal_ = returnReduce(nLocal_, sumOp<label>());
    readTime_ = clock.timeIncrement();

    const cellLocator locator(mesh_, latticeSearch);
    if (returnReduce(locator.lattice(), andOp<bool>()))
    {
        search_ = "lattice";
    }

    // Found here by the first nudge: owned here (see cellLocator)
    labelList here(locator.locateLocal(x));
    {
        DynamicList<label> away;
        forAll(here, i)
        {
            if (here[i] < 0)
            {
                away.append(i);
            }
        }
        away_.transfer(away);
    }

    // The others: to every rank, located there with the full rule
    vectorField awayX(allGather(vectorField(x, away_)));
    const scalarField awayD(allGather(scalarField(d, away_)));
    boolList located;
    const labelList awayCells(locator.locate(awayX, located));
    nHandedOn_ = awayX.size();
    locateTime_ = clock.timeIncrement();

    dropOutsideParticles(awayX, awayD, located, dropOutside);

    {
        DynamicList<label> gained;
        forAll(awayCells, i)
        {
            if (awayCells[i] >= 0)
            {
                gained.append(i);
            }
        }
        gained_.transfer(gained);
    }

    compactAppend<label>(here, away_, awayCells, gained_);
    compactAppend<vector>(x, away_, awayX, gained_);
    compactAppend<scalar>(d, away_, awayD, gained_);
    cells_.transfer(here);
    positions_.transfer(x);
    d_.transfer(d);

    hasU_ = readU && returnReduce(isFile(dir_/"U"), orOp<bool>());
    hasF_ = readF && returnReduce(isFile(dir_/"f"), orOp<bool>());

    reduce(nDropped_, maxOp<label>());
    readTime_ += clock.timeIncrement();
}


// ************************************************************************* //
