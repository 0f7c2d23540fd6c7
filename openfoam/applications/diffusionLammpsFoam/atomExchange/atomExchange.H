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
    Foam::atomExchange

Description
    The many-to-many exchange between LAMMPS's decomposition and
    OpenFOAM's: each rank sends each of its LAMMPS atoms (position,
    velocity, diameter, ID) to the OpenFOAM ranks whose sub-mesh bounding
    box holds it (PstreamBuffers, no rank gathers the atoms); each such
    rank places it with the cellLocator's nudged search (locateLocal), so
    an atom on a processor face is owned once.  Only the atoms that no rank
    placed (on a wall or corner, where the nudge leaves the mesh) go to
    every rank, for the locator's full tie-break.  Atoms in no cell at all
    are refused, or dropped with outsideParticles drop.

    collect() sends each owned atom's force back to the rank that holds
    it in LAMMPS, in the order of that rank's local atoms.

SourceFiles
    atomExchange.C

\*---------------------------------------------------------------------------*/

#ifndef atomExchange_H
#define atomExchange_H

#include "fvMesh.H"
#include "cellLocator.H"
#include "boundBox.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class atomExchange Declaration
\*---------------------------------------------------------------------------*/

class atomExchange
{
    // Private Data

        //- The mesh and its locator
        const fvMesh& mesh_;
        const cellLocator& locator_;

        //- Drop atoms outside the mesh (else fatal)
        bool dropOutside_;

        //- Bounding box of each rank's sub-mesh (slightly enlarged)
        List<boundBox> procBb_;

        //- Owned atoms: host cell, position, velocity, diameter, LAMMPS ID
        labelList cells_;
        vectorField x_;
        vectorField v_;
        scalarField d_;
        labelList ids_;

        //- Where each owned atom is in LAMMPS: rank, local index
        labelList originProc_;
        labelList originIndex_;

        //- Atoms dropped (all ranks) at the last distribute()
        label nDropped_;


public:

    // Constructors

        //- Construct for a mesh and its locator
        atomExchange
        (
            const fvMesh& mesh,
            const cellLocator& locator,
            const bool dropOutside
        );

        //- No copy construct
        atomExchange(const atomExchange&) = delete;

        //- No copy assignment
        void operator=(const atomExchange&) = delete;


    // Member Functions

        //- Hand the local LAMMPS atoms marked coupled to the ranks owning
        //  their cells (collective)
        void distribute
        (
            const vectorField& x,
            const vectorField& v,
            const scalarField& d,
            const labelList& ids,
            const boolList& coupled
        );

        //- Forces of the owned atoms back to LAMMPS's ranks: the force on
        //  each of this rank's nLocal LAMMPS atoms (zero if not coupled)
        tmp<vectorField> collect
        (
            const vectorField& ownedF,
            const label nLocal
        ) const;

        //- The owned atoms
        const labelList& cells() const { return cells_; }
        const vectorField& x() const { return x_; }
        const vectorField& v() const { return v_; }
        const scalarField& d() const { return d_; }
        const labelList& ids() const { return ids_; }
        label size() const { return cells_.size(); }

        //- Atoms dropped at the last distribute() (all ranks)
        label nDropped() const { return nDropped_; }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
