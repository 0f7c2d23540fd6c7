/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

Description
    num(): a number written in full precision (17 digits), independent of
    the Info precision, for the coupled solvers' balance lines.

\*---------------------------------------------------------------------------*/

#ifndef fullPrecision_H
#define fullPrecision_H

#include "OStringStream.H"

namespace Foam
{

//- A number written in full precision, independent of the Info precision
template<class Type>
inline std::string num(const Type& val)
{
    OStringStream os;
    os.precision(17);
    os << val;
    return os.str();
}

} // End namespace Foam

#endif

// ************************************************************************* //
