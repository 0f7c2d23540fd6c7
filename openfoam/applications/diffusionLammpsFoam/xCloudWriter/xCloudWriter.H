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
    Foam::xCloudWriter

Description
    Writes atoms as diffagg's x cloud (the files x, d, U, f, rho of
    <time>/lagrangian/<cloud>/, read by diffusionAggregate and diffagg):
    serial, in the case; in parallel, each rank its own atoms in
    processor<r>/<time>/lagrangian/<cloud>/ with nProcs in the header of x
    (a decomposed x cloud).  Each file is written to a temporary name and
    renamed, the atoms sorted by LAMMPS ID.

SourceFiles
    xCloudWriter.C

\*---------------------------------------------------------------------------*/

#ifndef xCloudWriter_H
#define xCloudWriter_H

#include "Time.H"
#include "vectorField.H"
#include "scalarField.H"
#include "labelList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class xCloudWriter Declaration
\*---------------------------------------------------------------------------*/

class xCloudWriter
{
    // Private Data

        const Time& runTime_;
        word cloud_;


    // Private Member Functions

        //- One IOField file, written to a temporary and renamed
        template<class Type>
        void writeFile
        (
            const fileName& dir,
            const word& name,
            const word& className,
            const UList<Type>& values
        ) const;


public:

    // Constructors

        xCloudWriter(const Time& runTime, const word& cloud);


    // Member Functions

        //- Write the atoms at the current time
        void write
        (
            const labelList& ids,
            const vectorField& x,
            const scalarField& d,
            const vectorField& U,
            const vectorField& f,
            const scalarField& rho
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
