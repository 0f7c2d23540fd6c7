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
    Foam::seedingModel

Description
    Base class of the seeding models: how particle quantities are deposited
    into cells before smoothing.  Run-time selectable by the keyword
    \c seeding; coefficients in \c <type>Coeffs.

SourceFiles
    seedingModel.C
    seedingModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef seedingModel_H
#define seedingModel_H

#include "fvMesh.H"
#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "particleAmount.H"
#include "DynamicList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class seedingModel Declaration
\*---------------------------------------------------------------------------*/

class seedingModel
{
public:

    //- Each particle's deposit weights, computed once per aggregation and
    //  applied to every quantity seeded (volume, momentum, force).  Its
    //  rows are the particles in the order of their host cells (particle
    //  particles[r] at row r; particle i at row rows[i]): row r sends
    //  weights[k] of its particle's amount to targets[k] for k in
    //  [offsets[r], offsets[r+1]); a target >= 0 is a cell, a target < 0
    //  the coupled boundary face -1 - target (for the cell across it).  A
    //  deposit row by row walks the mesh in order, whatever the particles'
    //  order: a random cloud of 1.2 M particles on 128^3 cells seeded about
    //  2x faster than in the particles' order
    struct stencil
    {
        labelList offsets;
        DynamicList<label> targets;
        DynamicList<scalar> weights;
        labelList particles;
        labelList rows;

        //- Number of particles
        label size() const { return offsets.empty() ? 0 : offsets.size() - 1; }

        //- Memory held [bytes]
        label bytes() const
        {
            return sizeof(label)
               *(offsets.size() + targets.capacity() + particles.size()
               + rows.size())
              + sizeof(scalar)*weights.capacity();
        }

        void clear()
        {
            offsets.clear();
            targets.clearStorage();
            weights.clearStorage();
            particles.clear();
            rows.clear();
        }
    };


protected:

    // Protected Data

        //- The mesh
        const fvMesh& mesh_;

        //- Model coefficients
        dictionary coeffs_;


public:

    //- Runtime type information
    TypeName("seedingModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            seedingModel,
            dictionary,
            (
                const dictionary& dict,
                const fvMesh& mesh
            ),
            (dict, mesh)
        );


    // Constructors

        //- Construct from the aggregation dictionary and the mesh
        seedingModel
        (
            const word& type,
            const dictionary& dict,
            const fvMesh& mesh
        );

        //- No copy construct
        seedingModel(const seedingModel&) = delete;

        //- No copy assignment
        void operator=(const seedingModel&) = delete;


    // Selectors

        //- Select from the keyword \c seeding
        static autoPtr<seedingModel> New
        (
            const dictionary& dict,
            const fvMesh& mesh
        );

        //- The keys the seeding models read from the aggregation
        //  dictionary: seeding and <model>Coeffs of every model
        static wordList dictKeys();


    //- Destructor
    virtual ~seedingModel() = default;


    // Member Functions

        //- Add the deposits of particles with host cells 'cells',
        //  positions 'positions' and amounts q to the accumulators: cell
        //  (one per cell; an amount or a density, the model's choice) and
        //  face (one per boundary face: the amount for the cell across a
        //  coupled face).  Local to this rank; may be called for the
        //  particles in chunks, in order, with the same accumulators.
        virtual void deposit
        (
            const labelUList& cells,
            const UList<point>& positions,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const = 0;

        //- The particles' deposit weights, once for all the quantities;
        //  false if the model has none (deposit() is then called for each
        //  quantity).  Default: false.
        virtual bool makeStencil
        (
            const labelUList& cells,
            const UList<point>& positions,
            stencil& s
        ) const
        {
            return false;
        }

        //- Add the deposits of all the particles (q: every particle's
        //  amount) by their stencil, row by row (accumulators as for
        //  deposit)
        void deposit
        (
            const stencil& s,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const;

        //- Add the deposits of a vector amount by the stencil, row by row:
        //  qRows[r] the amount of row r's particle (gathered chunk by chunk
        //  with s.rows); a cell's three components in one cache line
        void deposit
        (
            const stencil& s,
            const UList<vector>& qRows,
            vectorField& cell,
            vectorField& face
        ) const;

        //- The density (amount per unit volume) of the finished deposits
        //  (collective); the accumulators are consumed.  Default: cell
        //  amounts over the cell volumes.
        virtual tmp<scalarField> density
        (
            scalarField& cell,
            scalarField& face
        ) const;

        //- Accumulators for deposit: cell (zero per cell) and face (zero
        //  per boundary face)
        void accumulators(scalarField& cell, scalarField& face) const;

        //- The density of the deposit of all the particles at once.  The
        //  deposit conserves sum(q) exactly.
        tmp<scalarField> seed
        (
            const labelUList& cells,
            const UList<point>& positions,
            const particleAmount& q
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
