/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

\*---------------------------------------------------------------------------*/

#include "xCloudWriter.H"
#include "OFstream.H"
#include "OSspecific.H"
#include "Pstream.H"
#include "SortableList.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

template<class Type>
void Foam::xCloudWriter::writeFile
(
    const fileName& dir,
    const word& name,
    const word& className,
    const UList<Type>& values
) const
{
    const fileName tmp(dir/("." + name + ".tmp"));
    {
        OFstream os(tmp);
        os.precision(17);
        os  << "FoamFile\n{\n"
            << "    version     2.0;\n"
            << "    format      ascii;\n"
            << "    class       " << className << ";\n"
            << "    location    \"" << runTime_.timeName() << "/lagrangian/"
            << cloud_ << "\";\n"
            << "    object      " << name << ";\n";
        if (Pstream::parRun() && name == "x")
        {
            os  << "    nProcs      " << Pstream::nProcs() << ";\n";
        }
        os  << "}\n\n" << values << nl;
        if (!os.good())
        {
            FatalErrorInFunction
                << "Cannot write " << tmp << exit(FatalError);
        }
    }
    if (!Foam::mv(tmp, dir/name))
    {
        FatalErrorInFunction
            << "Cannot rename " << tmp << " to " << dir/name
            << exit(FatalError);
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::xCloudWriter::xCloudWriter(const Time& runTime, const word& cloud)
:
    runTime_(runTime),
    cloud_(cloud)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::xCloudWriter::write
(
    const labelList& ids,
    const vectorField& x,
    const scalarField& d,
    const vectorField& U,
    const vectorField& f,
    const scalarField& rho
) const
{
    const fileName dir(runTime_.timePath()/"lagrangian"/cloud_);
    mkDir(dir);

    SortableList<label> sorted(ids);
    const labelList& order = sorted.indices();

    writeFile(dir, "d", "scalarField", scalarField(d, order));
    writeFile(dir, "U", "vectorField", vectorField(U, order));
    writeFile(dir, "f", "vectorField", vectorField(f, order));
    writeFile(dir, "rho", "scalarField", scalarField(rho, order));
    // x last: a cloud is complete when its x is there
    writeFile(dir, "x", "vectorField", vectorField(x, order));
}


// ************************************************************************* //
