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
    A particle cloud read from IOField files, validated, located on the mesh,
    and reduced to the particles this processor owns.

    Layout, in the (undecomposed) case:
    \verbatim
        <time>/lagrangian/<cloud>/x    vectorField   positions [m]
        <time>/lagrangian/<cloud>/d    scalarField   diameters [m]
        <time>/lagrangian/<cloud>/U    vectorField   velocities [m/s]  (optional)
        <time>/lagrangian/<cloud>/f    vectorField   force of the fluid on
                                                     each particle [N] (optional)
    \endverbatim
    ASCII or binary (the FoamFile header says which).  The name \c x, not
    \c positions, keeps OpenFOAM's own Cloud readers (barycentric
    \c positions / \c coordinates) away from it.

    In parallel every rank reads the whole cloud from the undecomposed case,
    locates it in its own sub-mesh, and keeps only the particles it owns
    (cellLocator's tie-break), so transiently each rank holds all particles.

SourceFiles
    particleCloud.C

\*---------------------------------------------------------------------------*/

#ifndef particleCloud_H
#define particleCloud_H

#include "fvMesh.H"
#include "vectorField.H"
#include "scalarField.H"
#include "labelList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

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

        //- Number of particles dropped (outside the mesh)
        label nDropped_;

        //- Volume of the dropped particles
        scalar droppedVolume_;

        //- Input index of each owned particle
        labelList index_;

        //- Host cell of each owned particle
        labelList cells_;

        //- Owned particle positions, diameters, velocities, forces
        vectorField positions_;
        scalarField d_;
        vectorField U_;
        vectorField f_;
        bool hasU_;
        bool hasF_;

        //- Format of the position file (output files follow it)
        IOstream::streamFormat format_;

        //- Wall time spent reading and locating [s]
        scalar readTime_;
        scalar locateTime_;

        //- lattice | octree
        word search_;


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


public:

    // Static Member Functions

        //- The global folder of a cloud at the current time
        static fileName cloudDir(const Time& runTime, const word& cloudName);

        //- True if the cloud exists at the current time
        static bool found(const Time& runTime, const word& cloudName);


    // Constructors

        //- Read, validate and locate the cloud at the mesh's current time.
        //  Particles outside the mesh are a fatal error, or are dropped
        //  with a warning when dropOutside.
        particleCloud
        (
            const fvMesh& mesh,
            const word& cloudName,
            const bool readU,
            const bool readF,
            const bool dropOutside,
            const bool latticeSearch = true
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

        //- How the particles were located: lattice (on every rank) or octree
        const word& search() const { return search_; }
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
        bool hasU() const { return hasU_; }
        bool hasF() const { return hasF_; }
        const vectorField& U() const { return U_; }
        const vectorField& f() const { return f_; }

        //- Owned particle volumes pi d^3/6
        tmp<scalarField> volumes() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
