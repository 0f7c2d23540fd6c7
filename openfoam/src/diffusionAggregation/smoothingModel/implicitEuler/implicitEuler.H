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
    Foam::smoothingModels::implicitEuler

Description
    N implicit (backward) Euler steps of tau/N.  Unconditionally stable and
    positivity preserving with an M-matrix Laplacian (orthogonal meshes, or
    the uncorrected scheme); Fourier symbol (1 + k^2 D tau/N)^-N, variance
    exact for any N.  The default.

Usage
    \verbatim
    smoothing           implicitEuler;
    implicitEulerCoeffs
    {
        nSteps      8;      // >= 1
    }
    \endverbatim

SourceFiles
    implicitEuler.C

\*---------------------------------------------------------------------------*/

#ifndef smoothingModels_implicitEuler_H
#define smoothingModels_implicitEuler_H

#include "smoothingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace smoothingModels
{

/*---------------------------------------------------------------------------*\
                          Class implicitEuler Declaration
\*---------------------------------------------------------------------------*/

class implicitEuler
:
    public smoothingModel
{
    // Private Data

        //- Number of pseudo-time steps
        label nSteps_;

public:

    //- Runtime type information
    TypeName("implicitEuler");


    // Constructors

        //- Construct from dictionary and mesh
        implicitEuler(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~implicitEuler() = default;


    // Member Functions

        //- Number of pseudo-time steps
        virtual label nSteps() const;

        //- Positivity preserving with an M-matrix Laplacian
        virtual bool monotone() const;

        //- Diffuse psi over tau; returns the linear-solver iterations
        virtual label smooth
        (
            volScalarField& psi,
            const surfaceScalarField& gammaf,
            const scalar tau
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace smoothingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
