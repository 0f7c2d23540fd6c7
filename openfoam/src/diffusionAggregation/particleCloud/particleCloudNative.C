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
    Reading a cloud written by an OpenFOAM solver (Cloud<passiveParticle>):
    host cells and full-precision positions from the barycentric coordinates,
    this rank's processor part in parallel, checked against the mesh.

\*---------------------------------------------------------------------------*/

#include "particleCloud.H"
#include "passiveParticleCloud.H"
#include "IFstream.H"
#include "OSspecific.H"
#include "clockTime.H"
#include "volMesh.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

// The parcel centres and cells of a Cloud's positions file
static void readPositionsFile
(
    const objectRegistry& db,
    const fileName& file,
    pointField& points,
    labelList& cells
)
{
    IFstream is(file);
    const IOobject io(particleCloud::readHeader(db, is, file));
    particleCloud::checkBinarySizes(io, is, file);

    const label n = readLabel(is);
    points.setSize(n);
    cells.setSize(n);
    is.readBeginList("positions");
    for (label i = 0; i < n; ++i)
    {
        if (is.format() == IOstream::ASCII)
        {
            is >> points[i] >> cells[i];
        }
        else
        {
            is.beginRawRead();
            is.readRaw(reinterpret_cast<char*>(points[i].data()), sizeof(vector));
            is.readRaw(reinterpret_cast<char*>(&cells[i]), sizeof(label));
            is.endRawRead();
        }
    }
    is.readEndList("positions");

    if (is.bad() || is.fail())
    {
        FatalIOErrorInFunction(is)
            << "Truncated or malformed list in " << file
            << exit(FatalIOError);
    }
}

// True if the parcels of the cloud in dir carry nParticle: the class of
// its position file names a parcel of OpenFOAM's intermediate library
// (KinematicParcel and those derived from it: colliding, MPPIC, thermo,
// reacting, spray), or the folder holds KinematicParcel's other fields
// (decomposePar writes the parts' position files as Cloud<passiveParticle>)
static bool carriesNParticle(const objectRegistry& db, const fileName& dir)
{
    if (isFile(dir/"dTarget") || (isFile(dir/"rho") && isFile(dir/"age")))
    {
        return true;
    }
    const fileName file
    (
        dir/(isFile(dir/"coordinates") ? "coordinates" : "positions")
    );
    if (!isFile(file))
    {
        return false;
    }
    IFstream is(file);
    const word cls(particleCloud::readHeader(db, is, file).headerClassName());
    for (const char* kind : {"Kinematic", "Thermo", "Reacting", "Spray", "MPPIC"})
    {
        if (cls.find(kind) != string::npos)
        {
            return true;
        }
    }
    return false;
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::particleCloud::checkNative(const passiveParticleCloud& cloud) const
{
    const label nCells = mesh_.nCells();
    const label nFaces = mesh_.nFaces();
    const cellList& meshCells = mesh_.cells();
    const faceList& faces = mesh_.faces();
    const fileName file
    (
        dir_/(isFile(dir_/"coordinates") ? "coordinates" : "positions")
    );

    label i = 0;
    for (const passiveParticle& p : cloud)
    {
        const label c = p.cell();
        const label tf = p.tetFace();
        const label tp = p.tetPt();
        const bool ok =
            c >= 0 && c < nCells
         && tf >= 0 && tf < nFaces
         && meshCells[c].found(tf)
         && tp >= 1 && tp < faces[tf].size() - 1;
        if (!ok)
        {
            FatalErrorInFunction
                << "Parcel " << i << " of " << file << " lies in cell " << c
                << " (tet face " << tf << ", tet point " << tp
                << "), which is not a tet of this mesh (" << nCells
                << " cells, " << nFaces << " faces): the cloud was written"
                << " on another mesh or decomposition; nothing written"
                << exit(FatalError);
        }

        // Inside its tet: barycentric coordinates >= 0 summing to 1, within
        // the round-off of a file written with 6 significant digits
        const barycentric& y = p.coordinates();
        const scalar tol = 1e-5;
        const scalar sum = y.a() + y.b() + y.c() + y.d();
        if
        (
            !(min(min(y.a(), y.b()), min(y.c(), y.d())) >= -tol)
         || !(mag(sum - 1) <= tol)
        )
        {
            FatalErrorInFunction
                << "Parcel " << i << " of " << file << " has barycentric"
                << " coordinates " << y << " (sum " << sum << ") in cell "
                << c << ": not inside its tet (each must be >= 0 and their"
                << " sum 1, to " << tol << "); nothing written"
                << exit(FatalError);
        }
        ++i;
    }

    // The solver's own positions (writeLagrangianPositions): each parcel's
    // cell, and its position within round-off of >= 6 significant digits
    const fileName posFile(dir_/"positions");
    if (!isFile(posFile))
    {
        return;
    }
    pointField written;
    labelList writtenCells;
    readPositionsFile(mesh_, posFile, written, writtenCells);
    if (written.size() != cloud.size())
    {
        FatalErrorInFunction
            << posFile << " holds " << written.size() << " parcels, "
            << file << " " << cloud.size() << exit(FatalError);
    }

    const scalarField& V = mesh_.V();
    i = 0;
    for (const passiveParticle& p : cloud)
    {
        const point x(p.position());
        const scalar tol = 1e-3*cbrt(V[p.cell()]) + 1e-5*mag(written[i]);
        if (writtenCells[i] != p.cell() || mag(x - written[i]) > tol)
        {
            FatalErrorInFunction
                << "Parcel " << i << " of " << file << " is at " << x
                << " in cell " << p.cell() << " on this mesh, but "
                << posFile << " has it at " << written[i] << " in cell "
                << writtenCells[i] << ": the cloud was written on another"
                << " mesh; nothing written" << exit(FatalError);
        }
        ++i;
    }
}


void Foam::particleCloud::checkNParticle(const bool here) const
{
    boolList have(Pstream::nProcs(), false);
    have[Pstream::myProcNo()] = here;
    Pstream::gatherList(have);
    Pstream::scatterList(have);

    OStringStream missing;
    label nMissing = 0;
    forAll(have, proci)
    {
        if (!have[proci])
        {
            const fileName file
            (
                Pstream::parRun()
              ? mesh_.time().globalPath()/("processor" + Foam::name(proci))
               /mesh_.time().timeName()/"lagrangian"/name_/"nParticle"
              : dir_/"nParticle"
            );
            missing << "    " << file << nl;
            ++nMissing;
        }
    }
    if (nMissing)
    {
        FatalErrorInFunction
            << "Missing nParticle (particles per parcel) of the OpenFOAM"
            << " cloud " << name_ << " at time " << mesh_.time().timeName()
            << ":" << nl << missing.str().c_str()
            << "    its parcels carry one (their volume and momentum are"
            << " nParticle times a particle's)"
            << (nMissing < have.size() ? ", and the other parts have it" : "")
            << ": without it every parcel would count as one particle."
            << " Write the cloud again (or decomposePar it again); nothing"
            << " written" << exit(FatalError);
    }
}


void Foam::particleCloud::readNative(const bool readU)
{
    clockTime clock;
    const Time& runTime = mesh_.time();
    const fileName local(localDir(runTime, name_));

    if (Pstream::parRun())
    {
        if (!returnReduce(nativeIn(local), orOp<bool>()))
        {
            FatalErrorInFunction
                << "The OpenFOAM cloud " << dir_ << " is not decomposed:"
                << " run decomposePar (it splits the cloud with the mesh),"
                << " then diffusionAggregate -parallel; nothing written"
                << exit(FatalError);
        }
        // decomposePar writes a part (possibly empty) on every processor
        checkParts("coordinates", nativeIn(local));
        decomposed_ = true;
    }
    dir_ = local;

    const passiveParticleCloud cloud(mesh_, name_, false);
    checkNative(cloud);

    const label n = cloud.size();
    nLocal_ = n;
    nTotal_ = returnReduce(n, sumOp<label>());
    index_ = identity(n);
    cells_.setSize(n);
    positions_.setSize(n);
    {
        label i = 0;
        for (const passiveParticle& p : cloud)
        {
            cells_[i] = p.cell();
            positions_[i] = p.position();
            ++i;
        }
    }

    readFile(dir_/"d", true, d_, &format_);
    checkLength("d", d_.size(), n);
    checkPositive("d", d_);

    // A parcel stands for nParticle particles: where the parcel type has it,
    // every part of the cloud must (one particle per parcel would be a
    // silently wrong volume and momentum)
    const bool hasN = isFile(dir_/"nParticle");
    if (returnReduce(hasN || carriesNParticle(mesh_, dir_), orOp<bool>()))
    {
        checkNParticle(hasN);
    }
    if (readFile(dir_/"nParticle", false, nParticle_))
    {
        checkLength("nParticle", nParticle_.size(), n);
        checkPositive("nParticle", nParticle_);
    }

    // U is read on demand (readU)
    hasU_ = readU && returnReduce(isFile(dir_/"U"), orOp<bool>());

    search_ = "cloud";
    readTime_ = clock.timeIncrement();
}


// ************************************************************************* //
