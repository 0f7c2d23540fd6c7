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

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class seedingModel Declaration
\*---------------------------------------------------------------------------*/

class seedingModel
{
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


    //- Destructor
    virtual ~seedingModel() = default;


    // Member Functions

        //- Deposit the per-particle quantity q of particles with host cells
        //  'cells' and positions 'positions'; returns the cell density
        //  (amount per unit volume).  The deposit conserves sum(q) exactly.
        virtual tmp<scalarField> seed
        (
            const labelUList& cells,
            const vectorField& positions,
            const particleAmount& q
        ) const = 0;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
