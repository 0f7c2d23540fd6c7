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
    Foam::particleCloud

Description
    A particle cloud read from files, validated, and reduced to the particles
    this processor owns, with the host cell of each.  Two formats
    (cloudFormat auto | x | openfoam):

    x: IOField files, in the (undecomposed) case:
    \verbatim
        <time>/lagrangian/<cloud>/x    vectorField   positions [m]
        <time>/lagrangian/<cloud>/d    scalarField   diameters [m]
        <time>/lagrangian/<cloud>/U    vectorField   velocities [m/s]  (optional)
        <time>/lagrangian/<cloud>/f    vectorField   force of the fluid on
                                                     each particle [N] (optional)
        <time>/lagrangian/<cloud>/cell labelField    host cells (optional)
    \endverbatim
    ASCII or binary (the FoamFile header says which).  The name \c x, not
    \c positions, keeps OpenFOAM's own Cloud readers (barycentric
    \c positions / \c coordinates) away from it.  Without \c cell the
    particles are located (cellLocator, with its tie-break); in parallel
    every rank reads the whole cloud, locates it in its own sub-mesh and
    keeps the particles it owns.  With \c cell (diffagg import of an
    OpenFOAM cloud on the same mesh) the host cells are taken as they are:
    its header's nCells and pointsSHA1 (SHA-1 of the points of
    constant/polyMesh/points as little-endian doubles) must match the mesh.
    A decomposed x cloud (diffagg's write_cloud(..., nprocs=N): parts in
    processor<r>/<time>/lagrangian/<cloud>/, nProcs in the header of x) is
    read part by part: each rank keeps the particles it finds in its own
    cells and sends the rest to every rank, where the full ownership rule
    gives each to one rank.

    Whatever the format, only the positions, diameters (nParticle) and host
    cells of the owned particles are held (36 B per particle): the U and f
    files are read later, chunk by chunk, by readOwned, whose caller
    (coarseGraining) seeds each chunk as it is read.

    openfoam: a cloud written by an OpenFOAM solver (DPMFoam, MPPICFoam ...),
    read with OpenFOAM's Cloud<passiveParticle>: barycentric \c coordinates
    (v1706+) or the older \c positions, with \c d, optional \c U and
    \c nParticle (particles per parcel, the weight of each parcel's volume
    and momentum).  The host cell and the full-precision position come from
    the cloud: no search, no tie-break.  In parallel each rank reads its own
    processor<N>/<time>/lagrangian/<cloud>/ (decomposePar splits the cloud
    with the mesh).  Each parcel's cell, tet face and tet point are checked
    against the mesh, and the position against the cloud's \c positions
    file when it is there, so a cloud of another mesh (or another
    decomposition) is refused, naming its file.

SourceFiles
    particleCloud.C
    particleCloudHostCells.C
    particleCloudNative.C
    particleCloudDecomposed.C
    particleCloudOwned.C

\*---------------------------------------------------------------------------*/

#ifndef particleCloud_H
#define particleCloud_H

#include "fvMesh.H"
#include "vectorField.H"
#include "scalarField.H"
#include "labelList.H"
#include "particleAmount.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class IFstream;

/*---------------------------------------------------------------------------*\
                        Class particleCloud Declaration
\*---------------------------------------------------------------------------*/

class particleCloud
{
    // Private Data

        //- The mesh
        const fvMesh& mesh_;

        //- Cloud name (lagrangian/<name>)
        word name_;

        //- Global cloud folder for the current time
        fileName dir_;

        //- Number of particles in the files
        label nTotal_;

        //- Number of particles in the files this rank reads (its part of a
        //  decomposed or native cloud, else the whole cloud)
        label nLocal_;

        //- Number of particles dropped (outside the mesh)
        label nDropped_;

        //- Volume of the dropped particles
        scalar droppedVolume_;

        //- Input index of each owned particle (empty for a decomposed x
        //  cloud: its parts have no common input order)
        labelList index_;

        //- Host cell of each owned particle
        labelList cells_;

        //- Owned particle positions, diameters, velocities, forces
        vectorField positions_;
        scalarField d_;

        //- Particles per parcel (empty: one each)
        scalarField nParticle_;

        //- Owned forces, when read by readF()
        vectorField f_;
        bool hasU_;
        bool hasF_;

        //- Format of the position file (output files follow it)
        IOstream::streamFormat format_;

        //- Wall time spent reading and locating [s]
        scalar readTime_;
        scalar locateTime_;

        //- lattice | octree | cloud (host cells from the cloud files)
        word search_;

        //- x | openfoam
        word cloudFormat_;

        //- Each rank read its own part of the cloud
        bool decomposed_;

        //- Decomposed x cloud: particles (all ranks) that the rank they
        //  were written to did not find, sent to every rank to locate
        label nHandedOn_;

        //- Decomposed x cloud: the entries of this rank's part it hands on
        //  (increasing), and those of all ranks' handed-on particles
        //  (concatenated in rank order) that it owns
        labelList away_;
        labelList gained_;


    // Private Member Functions

        //- Read one IOField file; false if absent and optional
        template<class Type>
        bool readField
        (
            const word& fieldName,
            const bool mandatory,
            Field<Type>& values,
            IOstream::streamFormat* format = nullptr
        ) const;

        //- Read one IOField file at a path; false if absent and optional
        template<class Type>
        bool readFile
        (
            const fileName& file,
            const bool mandatory,
            Field<Type>& values,
            IOstream::streamFormat* format = nullptr
        ) const;

        //- Fatal error unless a list of the cloud has n entries, like x
        void checkLength(const word& fieldName, const label size, const label n)
        const;

        //- Fatal error unless every value of a list of the cloud is > 0
        void checkPositive(const word& fieldName, const scalarField& values)
        const;

        //- Read an x cloud: locate its particles (or take its cell file)
        void readX
        (
            const bool readU,
            const bool readF,
            const bool dropOutside,
            const bool latticeSearch
        );

        //- Open a cloud file and check its header (class IOField<Type>,
        //  byte order, binary sizes); null if absent and optional
        template<class Type>
        autoPtr<IFstream> openFile
        (
            const fileName& file,
            const bool mandatory,
            IOstream::streamFormat* format = nullptr
        ) const;

        //- Fatal error if the stream failed, or on a non-finite value
        //  (values: entries start... of the file)
        template<class Type>
        static void checkValues
        (
            const Istream& is,
            const fileName& file,
            const UList<Type>& values,
            const label start
        );

        //- Fatal error unless only the end of the file follows
        static void checkEnd(Istream& is, const fileName& file);

        //- Read the vector list of a cloud file (n entries) chunk by chunk,
        //  passing each chunk to receive
        void readChunks
        (
            const fileName& file,
            const label n,
            const vectorChunk& receive
        ) const;

        //- Decomposed x cloud: the values of the particles handed on to
        //  this rank, from the values of those it hands on (collective)
        vectorField handedOn(const UList<vector>& awayValues) const;

        //- Read this rank's part of a decomposed x cloud
        //  (processor<N>/<time>/lagrangian/<cloud>/): particles located
        //  here are kept, the others are located on every rank and go to
        //  the rank that owns them
        void readDecomposedX
        (
            const bool readU,
            const bool readF,
            const bool dropOutside,
            const bool latticeSearch
        );

        //- Fatal error if the cloud is both whole (in the undecomposed
        //  case) and decomposed (processor parts), naming both, unless the
        //  parts are decomposePar's split of the same OpenFOAM cloud (as
        //  many parcels in all); collective
        void checkWholeAndParts() const;

        //- The number of entries of a list file, from the count after its
        //  header
        static label listLength(const objectRegistry& db, const fileName& file);

        //- Fatal error naming the processor parts of a decomposed cloud
        //  that are missing (here: this rank has its part; file: the
        //  part's file to name)
        void checkParts(const word& file, const bool here) const;

        //- Count (and drop, or fail on) the particles no rank located
        //  (located: the same on every rank)
        void dropOutsideParticles
        (
            const UList<point>& x,
            const scalarField& d,
            const boolList& located,
            const bool dropOutside
        );

        //- The local cells of the global host cells of the x cloud's cell
        //  file (-1: another rank's), after checking its mesh signature
        labelList hostCells() const;

        //- Read an OpenFOAM cloud (this rank's part in parallel)
        void readNative(const bool readU);

        //- Check the parcels of an OpenFOAM cloud against the mesh: tets of
        //  the mesh, barycentric coordinates inside them, positions as in
        //  the positions file (when there is one)
        void checkNative(const class passiveParticleCloud& cloud) const;

        //- Fatal error naming the parts of an OpenFOAM cloud whose parcels
        //  carry nParticle that have no nParticle file (here: this rank's
        //  part has it); collective
        void checkNParticle(const bool here) const;


public:

    // Static Member Functions

        //- The FoamFile header of a cloud file (fatal error if unreadable)
        static IOobject readHeader
        (
            const objectRegistry& db,
            Istream& is,
            const fileName& file
        );

        //- Fatal error unless a binary file's label and scalar sizes are
        //  this build's
        static void checkBinarySizes
        (
            const IOobject& io,
            const Istream& is,
            const fileName& file
        );

        //- The global folder of a cloud at the current time
        static fileName cloudDir(const Time& runTime, const word& cloudName);

        //- The folder of this rank's part of a cloud at the current time
        static fileName localDir(const Time& runTime, const word& cloudName);

        //- True if an OpenFOAM (barycentric or positions) cloud is in dir
        static bool nativeIn(const fileName& dir);

        //- The nProcs entry of the header of dir/x: the number of parts of
        //  a decomposed x cloud (diffagg's write_cloud), -1 if none
        static label xParts(const fileName& dir);

        //- The format of the cloud at the current time (all ranks):
        //  x, openfoam, or empty if there is none; requested is
        //  auto, x or openfoam
        static word findFormat
        (
            const Time& runTime,
            const word& cloudName,
            const word& requested = "auto"
        );

        //- True if the cloud exists at the current time
        static bool found
        (
            const Time& runTime,
            const word& cloudName,
            const word& requested = "auto"
        );


    // Constructors

        //- Read, validate and locate the cloud at the mesh's current time:
        //  positions, diameters (and nParticle); U and f (if readU, readF
        //  and the files exist) are read later, chunk by chunk, by
        //  readOwned (or whole by readF).  Particles outside
        //  the mesh are a fatal error, or are dropped with a warning when
        //  dropOutside.
        particleCloud
        (
            const fvMesh& mesh,
            const word& cloudName,
            const bool readU,
            const bool readF,
            const bool dropOutside,
            const bool latticeSearch = true,
            const word& cloudFormat = "auto"
        );

        //- No copy construct
        particleCloud(const particleCloud&) = delete;

        //- No copy assignment
        void operator=(const particleCloud&) = delete;


    // Member Functions

        const word& name() const { return name_; }
        IOstream::streamFormat format() const { return format_; }
        scalar readTime() const { return readTime_; }
        scalar locateTime() const { return locateTime_; }

        //- How the particles were located: lattice (on every rank), octree
        //  or cloud (host cells given by the cloud)
        const word& search() const { return search_; }

        //- x or openfoam
        const word& cloudFormat() const { return cloudFormat_; }

        //- True if each rank read only its own part of the cloud
        bool decomposed() const { return decomposed_; }

        //- Decomposed x cloud: particles located on every rank (all ranks)
        label nHandedOn() const { return nHandedOn_; }
        const fileName& dir() const { return dir_; }

        //- Particles in the files (all ranks)
        label nTotal() const { return nTotal_; }

        //- Particles dropped as outside the mesh (all ranks)
        label nDropped() const { return nDropped_; }
        scalar droppedVolume() const { return droppedVolume_; }

        //- Owned particles
        label size() const { return cells_.size(); }
        const labelList& index() const { return index_; }
        const labelList& cells() const { return cells_; }
        const vectorField& positions() const { return positions_; }
        const scalarField& d() const { return d_; }

        //- Particles per parcel (empty: one each)
        const scalarField& nParticle() const { return nParticle_; }
        //- The cloud has U (f) files (and the constructor was asked to
        //  read them)
        bool hasU() const { return hasU_; }
        bool hasF() const { return hasF_; }

        //- Read a per-particle vector file of the cloud ("U", "f") chunk
        //  by chunk: receive gets the owned particles' values in the
        //  owned order, each chunk with the owned index of its first
        //  value.  At most a chunk of the file is held.  Collective.
        void readOwned(const word& fieldName, const vectorChunk& receive);

        //- Read and hold the owned forces (if the cloud has them; f());
        //  collective
        void readF();

        //- The owned forces read by readF()
        const vectorField& f() const { return f_; }

        //- Owned particle volumes pi d^3/6 (times nParticle)
        tmp<scalarField> volumes() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
