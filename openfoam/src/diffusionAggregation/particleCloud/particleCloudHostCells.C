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
    The host cells of an x cloud's cell file (written by diffagg import from
    an OpenFOAM cloud of the same mesh): its header's mesh signature checked,
    the global cells mapped to this rank's (cellProcAddressing).

\*---------------------------------------------------------------------------*/

#include "particleCloud.H"
#include "IFstream.H"
#include "IOList.H"
#include "SHA1.H"
#include "polyMesh.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::labelList Foam::particleCloud::hostCells() const
{
    const fileName file(dir_/"cell");
    const Time& runTime = mesh_.time();

    Field<label> cells;
    readFile(file, true, cells);
    if (cells.size() != nTotal_)
    {
        FatalErrorInFunction
            << "List lengths disagree in cloud " << dir_ << ": x has "
            << nTotal_ << " entries, cell has " << cells.size()
            << exit(FatalError);
    }

    // The mesh the cells were written for (header entries)
    label fileCells = -1;
    string fileSHA1;
    {
        IFstream hs(file);
        const token first(hs);
        const dictionary header(hs);
        fileCells = header.getOrDefault<label>("nCells", -1);
        fileSHA1 = header.getOrDefault<string>("pointsSHA1", "");
    }

    // This case's mesh: cell count and SHA-1 of the undecomposed points
    const label nCells = returnReduce(mesh_.nCells(), sumOp<label>());
    const fileName pointsFile
    (
        runTime.globalPath()/mesh_.pointsInstance()/polyMesh::meshSubDir
       /"points"
    );
    string meshSHA1;
    if (Pstream::master())
    {
        pointField points;
        readFile(pointsFile, true, points);
        SHA1 sha;
        sha.append(reinterpret_cast<const char*>(points.cdata()), points.byteSize());
        meshSHA1 = sha.digest().str();
    }
    Pstream::scatter(meshSHA1);

    if (fileCells != nCells || fileSHA1 != meshSHA1)
    {
        FatalErrorInFunction
            << "Host-cell file " << file << " was written for another mesh ("
            << fileCells << " cells, points SHA1 " << fileSHA1
            << "); this case's mesh has " << nCells << " cells, points SHA1 "
            << meshSHA1 << " (" << pointsFile << ")." << nl
            << "    Import the cloud again for this mesh, or delete the cell"
            << " file to locate the particles by their positions"
            << exit(FatalError);
    }

    forAll(cells, i)
    {
        if (cells[i] < 0 || cells[i] >= nCells)
        {
            FatalErrorInFunction
                << "Host cell " << cells[i] << " of particle " << i << " in "
                << file << " is not a cell of the mesh (" << nCells
                << " cells)" << exit(FatalError);
        }
    }

    if (!Pstream::parRun())
    {
        return labelList(std::move(cells));
    }

    // Global cell -> this rank's cell
    const labelIOList addressing
    (
        IOobject
        (
            "cellProcAddressing",
            mesh_.facesInstance(),
            polyMesh::meshSubDir,
            mesh_,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        )
    );
    labelList toLocal(nCells, -1);
    forAll(addressing, celli)
    {
        toLocal[addressing[celli]] = celli;
    }

    labelList local(cells.size());
    forAll(cells, i)
    {
        local[i] = toLocal[cells[i]];
    }
    return local;
}


// ************************************************************************* //
