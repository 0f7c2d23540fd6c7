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
    Foam::seedingModels::gaussianKernel

Description
    The statistical kernel method (Xiao & Sun 2011) as a seeding model, so
    that kernel and diffusion aggregation run through the same I/O: each
    particle spreads its quantity over the cells whose centres lie within
    cutOff*sigma of it (sigma = b/sqrt(2), variance b^2/2 per direction as
    the diffusion models), with weights exp(-r^2/b^2), normalised per
    particle so that sum(weight*V) = 1: exactly conservative, no mass lost at
    walls (which the normalisation pushes back into the domain -- the
    kernel's boundary abnormality).  Use with \c smoothing none.

    The cells are found by a breadth-first walk over face neighbours from
    the host cell, stopped where the centres leave the cut-off sphere.

    Parallel limitation: the walk does not cross processor boundaries, so a
    particle within cutOff*sigma of one spreads only over its own
    processor's cells (still normalised, so still conservative, but the
    result depends on the decomposition).  Cyclic patches are not crossed
    either.  Cost O(N_p (b/dx)^d).

Usage
    \verbatim
    seeding     gaussianKernel;
    smoothing   none;
    gaussianKernelCoeffs
    {
        bandwidth   0.006;  // b [m]; default: the top-level bandwidth
                            // when bandwidthMode is absolute
        cutOff      3;      // in sigma
        normalise   true;   // false: analytical normalisation (loses
                            // mass at walls; for the boundary study)
    }
    \endverbatim

    \table
        Property  | Description                          | Default
        bandwidth | kernel bandwidth b [m]               | top-level (absolute)
        cutOff    | cut-off radius in sigma = b/sqrt(2)  | 3
        normalise | normalise per particle               | true
    \endtable

SourceFiles
    gaussianKernel.C

\*---------------------------------------------------------------------------*/

#ifndef seedingModels_gaussianKernel_H
#define seedingModels_gaussianKernel_H

#include "seedingModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{

/*---------------------------------------------------------------------------*\
                        Class gaussianKernel Declaration
\*---------------------------------------------------------------------------*/

class gaussianKernel
:
    public seedingModel
{
    // Private Data

        //- Bandwidth b [m]
        scalar b_;

        //- Cut-off radius in sigma
        scalar cutOff_;

        //- Normalise per particle
        bool normalise_;


public:

    //- Runtime type information
    TypeName("gaussianKernel");


    // Constructors

        //- Construct from dictionary and mesh
        gaussianKernel(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~gaussianKernel() = default;


    // Member Functions

        //- Kernel-weighted deposit over the cells within the cut-off
        //  (densities)
        virtual void deposit
        (
            const labelUList& cells,
            const UList<point>& positions,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const;

        //- The accumulated densities as they are
        virtual tmp<scalarField> density
        (
            scalarField& cell,
            scalarField& face
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace seedingModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
