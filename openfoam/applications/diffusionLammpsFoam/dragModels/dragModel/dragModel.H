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
    Foam::dragModel

Description
    The fluid's drag on one sphere in diffusionLammpsFoam, selected by the
    key drag of constant/lammpsCouplingDict: the force on the particle is
        f = K (u - v)
    with u the carrier velocity it sees, v its own, and K [kg/s] from the
    model given the diameter d, the carrier fraction alpha it sees, the
    slip |u - v|, the carrier density rho and dynamic viscosity mu.  K is
    also the implicit coefficient of the reaction on the fluid (the
    semi-implicit coupling of DPMFoam).

SourceFiles
    dragModel.C
    dragModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef dragModel_H
#define dragModel_H

#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class dragModel Declaration
\*---------------------------------------------------------------------------*/

class dragModel
{
public:

    //- Runtime type information
    TypeName("dragModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            dragModel,
            dictionary,
            (const dictionary& dict),
            (dict)
        );


    // Constructors

        //- Construct from the coupling dictionary
        explicit dragModel(const dictionary& dict);

        //- No copy construct
        dragModel(const dragModel&) = delete;

        //- No copy assignment
        void operator=(const dragModel&) = delete;


    // Selectors

        //- The model named by the key drag of dict
        static autoPtr<dragModel> New(const dictionary& dict);


    //- Destructor
    virtual ~dragModel() = default;


    // Member Functions

        //- The particle Reynolds number rho |u - v| d/mu
        static scalar Re
        (
            const scalar d,
            const scalar magUr,
            const scalar rho,
            const scalar mu
        )
        {
            return rho*magUr*d/mu;
        }

        //- K [kg/s] of f = K (u - v)
        virtual scalar K
        (
            const scalar d,
            const scalar alpha,
            const scalar magUr,
            const scalar rho,
            const scalar mu
        ) const = 0;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
