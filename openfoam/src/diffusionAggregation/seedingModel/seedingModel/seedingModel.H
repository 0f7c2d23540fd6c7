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
    //  applied to every quantity seeded (volume, momentum, force): particle
    //  i sends weights[k] of its amount to targets[k] for k in
    //  [offsets[i], offsets[i+1]); a target >= 0 is a cell, a target < 0
    //  the coupled boundary face -1 - target (for the cell across it)
    struct stencil
    {
        labelList offsets;
        DynamicList<label> targets;
        DynamicList<scalar> weights;

        //- Number of particles
        label size() const { return offsets.empty() ? 0 : offsets.size() - 1; }

        //- Memory held [bytes]
        label bytes() const
        {
            return sizeof(label)*(offsets.size() + targets.capacity())
              + sizeof(scalar)*weights.capacity();
        }

        void clear()
        {
            offsets.clear();
            targets.clearStorage();
            weights.clearStorage();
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

        //- Add the deposits of the particles [start, start + q.size()) by
        //  their stencil (accumulators as for deposit)
        void deposit
        (
            const stencil& s,
            const label start,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const;

        //- The deposits of three amounts of the particles [start, start +
        //  q.size()) (a vector quantity's components) by their stencil, in
        //  one pass over it into vector accumulators: each component's sums
        //  in deposit's order, bit for bit, and a cell's three components
        //  in one cache line instead of three
        void deposit
        (
            const stencil& s,
            const label start,
            const particleAmount& qx,
            const particleAmount& qy,
            const particleAmount& qz,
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
