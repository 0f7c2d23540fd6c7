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
    Foam::seedingModels::firstMoment

Description
    First-moment-corrected seeding: each particle's quantity goes to its host
    cell and the host's face neighbours so that the deposit's centre of mass
    is the particle position (PCM puts it at the cell centre, an O(dx) shift
    that smoothing cannot remove).

    With d = x_p - C_host and the neighbour offsets e_f = C_nb(f) - C_host,
    the neighbour weights are w_f = max(0, e_f & g)/|e_f|^2 with g solving
    sum_f w_f e_f = d (a few active-set Newton steps on a 3x3 system; on a
    Cartesian grid g = d and w_f = |d_a|/dx_a for the one neighbour on the
    particle's side along each axis).  The host keeps 1 - sum(w_f).  The
    weights are non-negative by construction; if they sum above 1 (only
    possible in 3D near a cell corner) they are scaled down to sum to 1, so
    the deposit is always conservative and non-negative and keeps the shift
    direction.  Components of d that no neighbour can represent (towards a
    wall, along an empty direction) are dropped: depositing into a mirror
    ghost cell is the same as keeping the amount in the host.

    Neighbours across processor and cyclic patches are used: their cell
    centres are swapped once at construction (transformed for cyclics) and
    the deposits on coupled faces are exchanged with
    syncTools::swapBoundaryFaceList, so the result does not depend on the
    decomposition.

Usage
    \verbatim
    seeding     firstMoment;
    firstMomentCoeffs
    {
        nIter       5;      // active-set iterations (optional)
    }
    \endverbatim

    \table
        Property | Description                              | Default
        nIter    | active-set Newton iterations per particle | 5
    \endtable

SourceFiles
    firstMoment.C

\*---------------------------------------------------------------------------*/

#ifndef seedingModels_firstMoment_H
#define seedingModels_firstMoment_H

#include "seedingModel.H"
#include "vectorField.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace seedingModels
{

/*---------------------------------------------------------------------------*\
                         Class firstMoment Declaration
\*---------------------------------------------------------------------------*/

class firstMoment
:
    public seedingModel
{
    // Private Data

        //- Active-set iterations
        label nIter_;

        //- Neighbour cell centre across each boundary face (coupled faces
        //  only; transformed into this side's frame for cyclics)
        vectorField nbrCentres_;


    // Private Member Functions

        //- The face neighbours of a cell: targets (a cell, or -1 - the
        //  coupled boundary face) and the offsets e to their centres
        void neighbours
        (
            const label celli,
            DynamicList<label>& targets,
            DynamicList<vector>& e
        ) const;

        //- One particle's neighbour weights w (e.size() of them) for its
        //  offset d from the host's centre
        void solveWeights
        (
            const UList<vector>& e,
            const vector& d,
            scalar* w
        ) const;


public:

    //- Runtime type information
    TypeName("firstMoment");


    // Constructors

        //- Construct from dictionary and mesh
        firstMoment(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~firstMoment() = default;


    // Member Functions

        //- Each particle's host and face-neighbour weights (the host's
        //  last); about 4 entries of 12 bytes per particle on hex meshes
        virtual bool makeStencil
        (
            const labelUList& cells,
            const UList<point>& positions,
            stencil& s
        ) const;

        //- Host and face-neighbour deposit with the exact first moment
        //  (amounts; across coupled faces into face), by the stencil
        virtual void deposit
        (
            const labelUList& cells,
            const UList<point>& positions,
            const particleAmount& q,
            scalarField& cell,
            scalarField& face
        ) const;

        //- Hand the coupled-face deposits to the cells across, divide by
        //  the cell volumes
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
