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
    Foam::particleAmount

Description
    The amount each particle deposits, computed on the fly from the
    particle data instead of held in a per-particle array:

      - volume(d, nParticle):           V_i = (pi/6) d_i^3 nParticle_i
      - volumeTimes(d, nParticle, v, c): V_i v_i[c]  (momentum component)
      - component(v, c, negate):        v_i[c] or -v_i[c]  (force component)

    (nParticle empty: one particle per parcel.)  The lists may be sub-lists
    of the particles (a chunk of a file being read).  The values are those of
    the field expressions ((pi/6)*pow3(d)*nParticle, V*v, -v.component(c))
    to the last bit.

SourceFiles
    (header only)

\*---------------------------------------------------------------------------*/

#ifndef particleAmount_H
#define particleAmount_H

#include "scalarField.H"
#include "vectorField.H"
#include "mathematicalConstants.H"
#include <functional>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

//- A receiver of the particles' values of a vector field in consecutive
//  chunks: the values, and the particle index of values[0]
typedef std::function<void(const UList<vector>&, const label)> vectorChunk;

//- A source of one vector field's values: calls the receiver for each chunk
//  in turn
typedef std::function<void(const vectorChunk&)> vectorChunks;


/*---------------------------------------------------------------------------*\
                       Class particleAmount Declaration
\*---------------------------------------------------------------------------*/

class particleAmount
{
    // Private Data (views of the lists, not copies)

        //- Diameters (empty and unused: no volume factor)
        UList<scalar> d_;
        bool volume_;

        //- Particles per parcel (empty: one)
        UList<scalar> nParticle_;

        //- Vector quantity (unused: none)
        UList<vector> v_;
        bool vector_;

        //- Its component
        direction cmpt_;

        //- Negate the component
        bool negate_;


    // Private Constructor

        particleAmount
        (
            const UList<scalar>& d,
            const bool volume,
            const UList<scalar>& nParticle,
            const UList<vector>& v,
            const bool isVector,
            const direction cmpt,
            const bool negate
        )
        :
            d_(d),
            volume_(volume),
            nParticle_(nParticle),
            v_(v),
            vector_(isVector),
            cmpt_(cmpt),
            negate_(negate)
        {}


public:

    // Selectors

        //- Particle volumes (pi/6) d^3 nParticle
        static particleAmount volume
        (
            const UList<scalar>& d,
            const UList<scalar>& nParticle
        )
        {
            return particleAmount
            (
                d, true, nParticle, UList<vector>(), false, 0, false
            );
        }

        //- Particle volume times a component of v
        static particleAmount volumeTimes
        (
            const UList<scalar>& d,
            const UList<scalar>& nParticle,
            const UList<vector>& v,
            const direction cmpt
        )
        {
            return particleAmount(d, true, nParticle, v, true, cmpt, false);
        }

        //- A component of v (negated if asked)
        static particleAmount component
        (
            const UList<vector>& v,
            const direction cmpt,
            const bool negate = false
        )
        {
            return particleAmount
            (
                UList<scalar>(), false, UList<scalar>(), v, true, cmpt, negate
            );
        }


    // Member Functions

        //- Number of particles
        label size() const
        {
            return volume_ ? d_.size() : v_.size();
        }

        //- The amount of particle i
        scalar operator[](const label i) const
        {
            if (!volume_)
            {
                const scalar c = v_[i][cmpt_];
                return negate_ ? -c : c;
            }
            scalar V = (constant::mathematical::pi/6)*pow3(d_[i]);
            if (nParticle_.size())
            {
                V *= nParticle_[i];
            }
            return vector_ ? V*v_[i][cmpt_] : V;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
