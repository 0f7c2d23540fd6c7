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
    Foam::bandwidth

Description
    The smoothing's bandwidth b and its diffusivity D = b^2/4 (tau = 1,
    Gaussian smoothing of variance b^2/2 per direction): the keys, their
    checks, b from the particles' diameters in relative mode, the per-cell
    diffusivity, and the cap past which the field is uniform to round-off.
    Read by coarseGraining and by the seeding models that need b.

Usage
    \verbatim
    bandwidth        6;             // b: times d_p (relative), m (absolute)
    bandwidthMode    relative;      // relative | absolute
    diameter         mean;          // mean | max: the d_p of relative mode
    perCellBandwidth false;         // relative: D per cell from local d_p
    \endverbatim

SourceFiles
    bandwidth.C

\*---------------------------------------------------------------------------*/

#ifndef bandwidth_H
#define bandwidth_H

#include "volFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                          Class bandwidth Declaration
\*---------------------------------------------------------------------------*/

class bandwidth
{
    // Private Data

        //- The value: times d_p (relative) or metres (absolute)
        scalar value_;

        //- Relative to the particles' diameter
        bool relative_;

        //- The max (not the mean) diameter in relative mode
        bool useMaxDiameter_;

        //- D per cell from the local diameter (relative mode)
        bool perCell_;


public:

    // Static Member Functions

        //- The keys read from the aggregation dictionary
        static wordList dictKeys();


    // Constructors

        //- Read and check the keys of the aggregation dictionary
        explicit bandwidth(const dictionary& dict);


    // Member Functions

        bool relative() const { return relative_; }

        //- The value as given (times d_p, or metres)
        scalar value() const { return value_; }

        //- The cell diffusivity b^2/4 for the owned particles (diameters d
        //  in cells 'cells'), per cell if asked, capped at 10 L^2 (L the
        //  mesh's diagonal; past it the implicit matrix becomes singular
        //  while the field is uniform to round-off); what was used goes
        //  into report
        tmp<volScalarField> diffusivity
        (
            const fvMesh& mesh,
            const labelUList& cells,
            const scalarField& d,
            dictionary& report
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
