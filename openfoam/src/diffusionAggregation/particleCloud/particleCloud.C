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

#include "particleCloud.H"
#include "cellLocator.H"
#include "IFstream.H"
#include "IOobject.H"
#include "IOField.H"
#include "OSspecific.H"
#include "mathematicalConstants.H"
#include "clockTime.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

static inline bool finiteValue(const label)
{
    return true;
}

static inline bool finiteValue(const scalar s)
{
    return std::isfinite(s);
}

static inline bool finiteValue(const vector& v)
{
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

template<class Type>
static Field<Type> subset(const Field<Type>& all, const labelUList& idx)
{
    Field<Type> result(idx.size());
    forAll(idx, i)
    {
        result[i] = all[idx[i]];
    }
    return result;
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

template<class Type>
bool Foam::particleCloud::readField
(
    const word& fieldName,
    const bool mandatory,
    Field<Type>& values,
    IOstream::streamFormat* format
) const
{
    return readFile(dir_/fieldName, mandatory, values, format);
}


template<class Type>
Foam::autoPtr<Foam::IFstream> Foam::particleCloud::openFile
(
    const fileName& file,
    const bool mandatory,
    IOstream::streamFormat* format
) const
{
    if (!isFile(file))
    {
        if (mandatory)
        {
            FatalErrorInFunction
                << "Missing cloud file " << file << nl
                << "    A cloud needs x (vectorField of positions) and"
                << " d (scalarField of diameters)"
                << exit(FatalError);
        }
        return nullptr;
    }

    autoPtr<IFstream> isPtr(new IFstream(file));
    IFstream& is = *isPtr;
    const IOobject io(readHeader(mesh_, is, file));

    if (io.headerClassName() != IOField<Type>::typeName)
    {
        FatalIOErrorInFunction(is)
            << "Cloud file " << file << " has class "
            << io.headerClassName() << ", expected "
            << IOField<Type>::typeName << exit(FatalIOError);
    }

    if (is.format() == IOstream::BINARY)
    {
        // Byte order: this build reads little-endian only
        IFstream hs(file);
        const token first(hs);
        const dictionary header(hs);
        const string arch(header.getOrDefault<string>("arch", "LSB"));
        if (arch.find("MSB") != string::npos)
        {
            FatalIOErrorInFunction(is)
                << "Binary cloud file " << file << " is big-endian (arch \""
                << arch.c_str() << "\"); this build reads little-endian (LSB)"
                << exit(FatalIOError);
        }
    }

    checkBinarySizes(io, is, file);

    if (format)
    {
        *format = is.format();
    }

    return isPtr;
}


template<class Type>
void Foam::particleCloud::checkValues
(
    const Istream& is,
    const fileName& file,
    const UList<Type>& values,
    const label start
)
{
    if (is.bad() || is.fail())
    {
        FatalIOErrorInFunction(is)
            << "Truncated or malformed list in " << file
            << exit(FatalIOError);
    }

    forAll(values, i)
    {
        if (!finiteValue(values[i]))
        {
            FatalIOErrorInFunction(is)
                << "Non-finite value " << values[i] << " at index "
                << start + i << " in " << file << exit(FatalIOError);
        }
    }
}


void Foam::particleCloud::checkEnd(Istream& is, const fileName& file)
{
    // Nothing but the end of the file may follow
    token tok(is);
    if (!tok.isPunctuation() && tok.good())
    {
        FatalIOErrorInFunction(is)
            << "Unexpected content after the list in " << file
            << exit(FatalIOError);
    }
}


template<class Type>
bool Foam::particleCloud::readFile
(
    const fileName& file,
    const bool mandatory,
    Field<Type>& values,
    IOstream::streamFormat* format
) const
{
    autoPtr<IFstream> isPtr(openFile<Type>(file, mandatory, format));
    if (!isPtr)
    {
        return false;
    }
    IFstream& is = *isPtr;

    is >> values;
    checkValues(is, file, values, 0);
    checkEnd(is, file);

    return true;
}


// * * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * //

Foam::fileName Foam::particleCloud::cloudDir
(
    const Time& runTime,
    const word& cloudName
)
{
    return runTime.globalPath()/runTime.timeName()/"lagrangian"/cloudName;
}


Foam::fileName Foam::particleCloud::localDir
(
    const Time& runTime,
    const word& cloudName
)
{
    return runTime.timePath()/"lagrangian"/cloudName;
}


bool Foam::particleCloud::nativeIn(const fileName& dir)
{
    return isFile(dir/"coordinates") || isFile(dir/"positions");
}


Foam::label Foam::particleCloud::xParts(const fileName& dir)
{
    if (!isFile(dir/"x"))
    {
        return -1;
    }
    IFstream hs(dir/"x");
    const token first(hs);
    const dictionary header(hs);
    return header.getOrDefault<label>("nProcs", -1);
}


Foam::word Foam::particleCloud::findFormat
(
    const Time& runTime,
    const word& cloudName,
    const word& requested
)
{
    const bool x = returnReduce
    (
        isFile(cloudDir(runTime, cloudName)/"x")
     || xParts(localDir(runTime, cloudName)) >= 0,
        orOp<bool>()
    );
    const bool native = returnReduce
    (
        nativeIn(localDir(runTime, cloudName))
     || nativeIn(cloudDir(runTime, cloudName)),
        orOp<bool>()
    );

    if (requested == "x")
    {
        return x ? word("x") : word::null;
    }
    if (requested == "openfoam")
    {
        return native ? word("openfoam") : word::null;
    }
    // auto: an x cloud (diffagg's own, imported on purpose) first
    return x ? word("x") : native ? word("openfoam") : word::null;
}


bool Foam::particleCloud::found
(
    const Time& runTime,
    const word& cloudName,
    const word& requested
)
{
    return !findFormat(runTime, cloudName, requested).empty();
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::particleCloud::particleCloud
(
    const fvMesh& mesh,
    const word& cloudName,
    const bool readU,
    const bool readF,
    const bool dropOutside,
    const bool latticeSearch,
    const word& cloudFormat
)
:
    mesh_(mesh),
    name_(cloudName),
    dir_(cloudDir(mesh.time(), cloudName)),
    nTotal_(0),
    nLocal_(0),
    nDropped_(0),
    droppedVolume_(0),
    hasU_(false),
    hasF_(false),
    format_(IOstream::BINARY),
    readTime_(0),
    locateTime_(0),
    search_("octree"),
    cloudFormat_(findFormat(mesh.time(), cloudName, cloudFormat)),
    decomposed_(false),
    nHandedOn_(0)
{
    if (cloudFormat_ == "openfoam")
    {
        readNative(readU);
    }
    else if (cloudFormat_ == "x")
    {
        readX(readU, readF, dropOutside, latticeSearch);
    }
    else
    {
        FatalErrorInFunction
            << "No cloud " << cloudName << " (" << cloudFormat
            << " format) in " << dir_ << exit(FatalError);
    }

    // After the parts' own checks, which name a missing or foreign part
    checkWholeAndParts();
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::particleCloud::checkLength
(
    const word& fieldName,
    const label size,
    const label n
) const
{
    if (size != n)
    {
        FatalErrorInFunction
            << "List lengths disagree in cloud " << dir_ << ": x has "
            << n << " entries, " << fieldName << " has " << size
            << exit(FatalError);
    }
}


void Foam::particleCloud::checkPositive
(
    const word& fieldName,
    const scalarField& values
) const
{
    forAll(values, i)
    {
        if (!(values[i] > 0))
        {
            FatalErrorInFunction
                << fieldName << "[" << i << "] = " << values[i] << " <= 0 in "
                << dir_/fieldName << exit(FatalError);
        }
    }
}


Foam::IOobject Foam::particleCloud::readHeader
(
    const objectRegistry& db,
    Istream& is,
    const fileName& file
)
{
    IOobject io
    (
        file.name(),
        db.time().timeName(),
        db,
        IOobject::MUST_READ,
        IOobject::NO_WRITE,
        false
    );
    if (!io.readHeader(is))
    {
        FatalIOErrorInFunction(is)
            << "Cannot read the FoamFile header of " << file
            << exit(FatalIOError);
    }
    return io;
}


void Foam::particleCloud::checkBinarySizes
(
    const IOobject& io,
    const Istream& is,
    const fileName& file
)
{
    if
    (
        is.format() == IOstream::BINARY
     && (
            io.scalarByteSize() != sizeof(scalar)
         || io.labelByteSize() != sizeof(label)
        )
    )
    {
        FatalIOErrorInFunction(is)
            << "Binary cloud file " << file << " was written with label="
            << 8*io.labelByteSize() << " scalar=" << 8*io.scalarByteSize()
            << " bits; this build uses label=" << 8*sizeof(label)
            << " scalar=" << 8*sizeof(scalar) << exit(FatalIOError);
    }
}


void Foam::particleCloud::dropOutsideParticles
(
    const UList<point>& x,
    const scalarField& d,
    const boolList& located,
    const bool dropOutside
)
{
    DynamicList<label> outside;
    forAll(located, i)
    {
        if (!located[i])
        {
            outside.append(i);
        }
    }

    if (outside.size())
    {
        nDropped_ = outside.size();
        forAll(outside, i)
        {
            droppedVolume_ +=
                constant::mathematical::pi/6*pow3(d[outside[i]]);
        }

        if (!dropOutside)
        {
            OStringStream first;
            first.precision(8);
            for (label i = 0; i < min(outside.size(), label(5)); ++i)
            {
                first << "    particle " << outside[i] << " at "
                    << x[outside[i]] << nl;
            }
            FatalErrorInFunction
                << nDropped_ << " of " << nTotal_ << " particles in "
                << dir_ << " are outside the mesh; the first:" << nl
                << first.str().c_str()
                << "Set 'outsideParticles drop;' to drop them with a warning"
                << exit(FatalError);
        }

        WarningInFunction
            << "Dropped " << nDropped_ << " of " << nTotal_
            << " particles outside the mesh (volume " << droppedVolume_
            << ") from " << dir_ << endl;
    }
}


void Foam::particleCloud::readX
(
    const bool readU,
    const bool readF,
    const bool dropOutside,
    const bool latticeSearch
)
{
    // A decomposed x cloud: parts with diffagg's nProcs header entry (an x
    // that decomposePar split along with an OpenFOAM cloud is not one)
    if
    (
        Pstream::parRun()
     && returnReduce(xParts(localDir(mesh_.time(), name_)) >= 0, orOp<bool>())
    )
    {
        readDecomposedX(readU, readF, dropOutside, latticeSearch);
        return;
    }

    clockTime clock;

    // Every rank reads the whole cloud from the undecomposed case: x and d
    // first (to locate), then U and f one at a time, each reduced to the
    // owned particles at once, so at most one full optional list is held
    vectorField x;
    scalarField d;

    readField(word("x"), true, x, &format_);
    readField(word("d"), true, d);

    nTotal_ = x.size();
    nLocal_ = nTotal_;

    checkLength("d", d.size(), nTotal_);
    checkPositive("d", d);

    readTime_ = clock.timeIncrement();

    // Locate: every particle is owned by exactly one cell on one rank;
    // the host cells of an imported OpenFOAM cloud are taken as they are
    boolList located;
    labelList allCells;
    if (isFile(dir_/"cell"))
    {
        allCells = hostCells();
        located.setSize(nTotal_, true);
        search_ = "cloud";
    }
    else
    {
        const cellLocator locator(mesh_, latticeSearch);
        allCells = locator.locate(x, located);
        if (returnReduce(locator.lattice(), andOp<bool>()))
        {
            search_ = "lattice";
        }
    }
    locateTime_ = clock.timeIncrement();

    dropOutsideParticles(x, d, located, dropOutside);

    DynamicList<label> mine(nTotal_/max(Pstream::nProcs(), 1) + 1);
    forAll(allCells, i)
    {
        if (allCells[i] >= 0)
        {
            mine.append(i);
        }
    }

    index_.transfer(mine);
    cells_ = labelList(UIndirectList<label>(allCells, index_));
    positions_ = subset(x, index_);
    d_ = subset(d, index_);
    x.clear();
    d.clear();

    // U and f are read on demand (readOwned), one at a time
    hasU_ = readU && returnReduce(isFile(dir_/"U"), orOp<bool>());
    hasF_ = readF && returnReduce(isFile(dir_/"f"), orOp<bool>());
    readTime_ += clock.timeIncrement();
}


// * * * * * * * * * * * * * Explicit Instantiation  * * * * * * * * * * * //

// readFile is used by the other source files of the class
template bool Foam::particleCloud::readFile<Foam::label>
(
    const fileName&, const bool, Field<label>&, IOstream::streamFormat*
) const;
template bool Foam::particleCloud::readFile<Foam::scalar>
(
    const fileName&, const bool, Field<scalar>&, IOstream::streamFormat*
) const;
template bool Foam::particleCloud::readFile<Foam::vector>
(
    const fileName&, const bool, Field<vector>&, IOstream::streamFormat*
) const;

// and openFile, checkValues by the chunked reader of vector files
template Foam::autoPtr<Foam::IFstream>
Foam::particleCloud::openFile<Foam::vector>
(
    const fileName&, const bool, IOstream::streamFormat*
) const;
template void Foam::particleCloud::checkValues<Foam::vector>
(
    const Istream&, const fileName&, const UList<vector>&, const label
);


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::scalarField> Foam::particleCloud::volumes() const
{
    tmp<scalarField> tV((constant::mathematical::pi/6)*pow3(d_));
    if (nParticle_.size())
    {
        tV.ref() *= nParticle_;
    }
    return tV;
}


// ************************************************************************* //
