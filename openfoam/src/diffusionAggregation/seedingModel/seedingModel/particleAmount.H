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
    // Private Data

        //- Number of particles
        label size_;

        //- Diameters (nullptr: no volume factor)
        const UList<scalar>* d_;

        //- Particles per parcel (nullptr or empty: one)
        const UList<scalar>* nParticle_;

        //- Vector quantity (nullptr: none)
        const UList<vector>* v_;

        //- Its component
        direction cmpt_;

        //- Negate the component
        bool negate_;


    // Private Constructor

        particleAmount
        (
            const label size,
            const UList<scalar>* d,
            const UList<scalar>* nParticle,
            const UList<vector>* v,
            const direction cmpt,
            const bool negate
        )
        :
            size_(size),
            d_(d),
            nParticle_(nParticle && nParticle->size() ? nParticle : nullptr),
            v_(v),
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
            return particleAmount(d.size(), &d, &nParticle, nullptr, 0, false);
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
            return particleAmount(d.size(), &d, &nParticle, &v, cmpt, false);
        }

        //- A component of v (negated if asked)
        static particleAmount component
        (
            const UList<vector>& v,
            const direction cmpt,
            const bool negate = false
        )
        {
            return particleAmount(v.size(), nullptr, nullptr, &v, cmpt, negate);
        }


    // Member Functions

        //- Number of particles
        label size() const
        {
            return size_;
        }

        //- The amount of particle i
        scalar operator[](const label i) const
        {
            if (!d_)
            {
                const scalar c = (*v_)[i][cmpt_];
                return negate_ ? -c : c;
            }
            scalar V = (constant::mathematical::pi/6)*pow3((*d_)[i]);
            if (nParticle_)
            {
                V *= (*nParticle_)[i];
            }
            return v_ ? V*(*v_)[i][cmpt_] : V;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
