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
    Foam::runningSum

Description
    Compensated (Neumaier) sums of this rank's values, totalled over all
    ranks: the conservation checks must measure round-off, not the error of
    a naive sum over 10^6 cells.  accurateSum(): the compensated total of a
    list of scalars or vectors, or of a particleAmount.

SourceFiles
    (header only)

\*---------------------------------------------------------------------------*/

#ifndef compensatedSum_H
#define compensatedSum_H

#include "Pstream.H"
#include "vectorField.H"
#include "particleAmount.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

// Compensated (Neumaier) running sum of this rank's values
class runningSum
{
    scalar sum_ = 0;
    scalar c_ = 0;

public:

    void add(const scalar v)
    {
        const scalar t = sum_ + v;
        c_ += (mag(sum_) >= mag(v)) ? (sum_ - t) + v : (v - t) + sum_;
        sum_ = t;
    }

    //- The sum over all ranks, compensated too
    scalar total() const
    {
        List<scalar> parts(Pstream::nProcs(), Zero);
        parts[Pstream::myProcNo()] = sum_ + c_;
        Pstream::gatherList(parts);
        Pstream::scatterList(parts);
        runningSum all;
        for (const scalar v : parts)
        {
            all.add(v);
        }
        return all.sum_ + all.c_;
    }
};

// Compensated sum over all ranks: the conservation checks must measure
// round-off, not the error of a naive sum over 10^6 cells.
// Values: a list of scalars or a particleAmount.
template<class Values>
inline scalar compensatedSum(const Values& values)
{
    runningSum s;
    for (label i = 0; i < values.size(); ++i)
    {
        s.add(values[i]);
    }
    return s.total();
}

inline scalar accurateSum(const UList<scalar>& values)
{
    return compensatedSum(values);
}

inline scalar accurateSum(const particleAmount& values)
{
    return compensatedSum(values);
}

inline vector accurateSum(const UList<vector>& values)
{
    const vectorField v(values);
    return vector
    (
        accurateSum(v.component(0)()),
        accurateSum(v.component(1)()),
        accurateSum(v.component(2)())
    );
}

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
