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

#include "runSummary.H"
#include <fstream>
#include <cstdlib>
#include "OStringStream.H"
#include "fvMesh.H"
#include "outputTransaction.H"
#include "OSspecific.H"
#include "Pstream.H"
#include "primitiveEntry.H"
#include "cellOrder.H"
#include <cmath>

// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

static void writeJSONNumber(Ostream& os, const scalar s)
{
    if (std::isfinite(s))
    {
        os << s;
    }
    else
    {
        os << "null";
    }
}

static void writeJSONString(Ostream& os, const std::string& s)
{
    std::string out("\"");
    for (const char c : s)
    {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    out += '"';
    os << out.c_str();
}

static void writeJSONToken(Ostream& os, const token& tok)
{
    if (tok.isNumber())
    {
        writeJSONNumber(os, tok.number());
    }
    else if (tok.isWord() && (tok.wordToken() == "true" || tok.wordToken() == "false"))
    {
        os << tok.wordToken().c_str();
    }
    else if (tok.isStringType())
    {
        writeJSONString(os, tok.stringToken());
    }
    else
    {
        OStringStream oss;
        oss << tok;
        writeJSONString(os, oss.str());
    }
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::runSummary::writeJSON
(
    Ostream& os,
    const dictionary& dict,
    label indent
)
{
    const std::string pad(2*(indent + 1), ' ');
    os << "{";
    bool first = true;
    for (const entry& e : dict)
    {
        os << (first ? "\n" : ",\n") << pad.c_str();
        first = false;
        writeJSONString(os, e.keyword());
        os << ": ";
        if (e.isDict())
        {
            writeJSON(os, e.dict(), indent + 1);
        }
        else
        {
            const ITstream& is = e.stream();
            // A list: ( a b c ) or N( a b c )
            label start = -1;
            forAll(is, i)
            {
                if (is[i].isPunctuation() && is[i].pToken() == token::BEGIN_LIST)
                {
                    start = i;
                    break;
                }
            }
            // A uniform list written compactly: N{v}
            if
            (
                is.size() == 4 && is[0].isLabel() && is[1].isPunctuation()
             && is[1].pToken() == token::BEGIN_BLOCK
            )
            {
                os << "[";
                for (label i = 0; i < is[0].labelToken(); ++i)
                {
                    os << (i ? ", " : "");
                    writeJSONToken(os, is[2]);
                }
                os << "]";
            }
            else if (start >= 0)
            {
                os << "[";
                bool firstItem = true;
                for (label i = start + 1; i < is.size(); ++i)
                {
                    if (is[i].isPunctuation()) continue;
                    os << (firstItem ? "" : ", ");
                    firstItem = false;
                    writeJSONToken(os, is[i]);
                }
                os << "]";
            }
            else if (is.size())
            {
                writeJSONToken(os, is[0]);
            }
            else
            {
                os << "null";
            }
        }
    }
    os << (first ? "" : "\n") << std::string(2*indent, ' ').c_str() << "}";
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

std::string Foam::runSummary::json() const
{
    OStringStream os;
    os.precision(17);
    writeJSON(os, *this, 0);
    os << nl;
    return os.str();
}


bool Foam::runSummary::writeJSON(const fileName& file) const
{
    if (!Pstream::master())
    {
        return true;
    }
    return outputTransaction::writeFile(file, json());
}


void Foam::runSummary::addHeader
(
    const fvMesh& mesh,
    const word& cloudName,
    const word& seeding,
    const word& smoothing
)
{
    add("time", mesh.time().timeName());
    add("cloud", cloudName);
    add("nProcs", Pstream::nProcs());
    add("nCells", returnReduce(mesh.nCells(), sumOp<label>()));
    add("cellOrderBand", cellOrder::relativeBand(mesh));
    add("seeding", seeding);
    add("smoothing", smoothing);
}


Foam::List<Foam::scalar> Foam::runSummary::peakMemoryPerRank()
{
    List<scalar> peak(Pstream::nProcs(), Zero);
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
    {
        if (line.compare(0, 6, "VmHWM:") == 0)
        {
            peak[Pstream::myProcNo()] = std::atof(line.c_str() + 6)/1024;
            break;
        }
    }
    Pstream::gatherList(peak);
    Pstream::scatterList(peak);
    return peak;
}


// ************************************************************************* //
