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
    Reading a per-particle vector file of the cloud (U, f) chunk by chunk,
    handing on the owned particles' values as they are read: at most one
    chunk of the file is held, whatever the number of particles.

\*---------------------------------------------------------------------------*/

#include "particleCloud.H"
#include "IFstream.H"
#include "clockTime.H"

// * * * * * * * * * * * * * * * Local Data  * * * * * * * * * * * * * * * * //

namespace Foam
{
    //- Entries per chunk (1.5 MB of vectors)
    static const label chunkSize = 65536;
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::particleCloud::readChunks
(
    const fileName& file,
    const label n,
    const vectorChunk& receive
) const
{
    autoPtr<IFstream> isPtr(openFile<vector>(file, false));
    if (!isPtr)
    {
        checkLength(file.name(), 0, n);
        return;
    }
    IFstream& is = *isPtr;

    token first(is);
    if (!first.isLabel())
    {
        // Another form of list (a compound token): read it whole
        is.putBack(first);
        vectorField all;
        is >> all;
        checkValues(is, file, all, 0);
        checkEnd(is, file);
        checkLength(file.name(), all.size(), n);
        receive(all, 0);
        return;
    }

    const label len = first.labelToken();
    checkLength(file.name(), len, n);
    vectorField buffer(min(len, chunkSize));

    // The list's contents as OpenFOAM's List reader expects them: a raw
    // block in binary, else (...) or a uniform {value}
    if (is.format() == IOstream::BINARY)
    {
        if (len)
        {
            is.beginRawRead();
            for (label start = 0; start < len; start += chunkSize)
            {
                SubList<vector> part(buffer, min(chunkSize, len - start));
                is.readRaw
                (
                    reinterpret_cast<char*>(part.data()),
                    part.size()*sizeof(vector)
                );
                checkValues(is, file, part, start);
                receive(part, start);
            }
            is.endRawRead();
        }
    }
    else
    {
        const char delimiter = is.readBeginList("List");
        if (len && delimiter != token::BEGIN_LIST)
        {
            // Uniform content
            vector value;
            is >> value;
            buffer = value;
        }
        for (label start = 0; start < len; start += chunkSize)
        {
            SubList<vector> part(buffer, min(chunkSize, len - start));
            if (delimiter == token::BEGIN_LIST)
            {
                for (vector& v : part)
                {
                    is >> v;
                }
            }
            checkValues(is, file, part, start);
            receive(part, start);
        }
        is.readEndList("List");
    }

    checkValues(is, file, UList<vector>(), len);
    checkEnd(is, file);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::particleCloud::readOwned
(
    const word& fieldName,
    const vectorChunk& receive
)
{
    clockTime clock;

    // Which entries of the file are owned: the whole cloud's file, the
    // owned ones (index_); a decomposed x cloud's part, all but those
    // handed on (away_), followed by those handed on to this rank; a native
    // cloud's part, all
    const bool whole = (cloudFormat_ == "x" && !decomposed_);
    const bool handingOn = (cloudFormat_ == "x" && decomposed_);

    // The time spent in receive (the caller's seeding) is not reading
    scalar receiving = 0;
    const auto pass = [&](const UList<vector>& values, const label start)
    {
        clockTime inside;
        receive(values, start);
        receiving += inside.elapsedTime();
    };

    DynamicList<vector> kept(whole || handingOn ? chunkSize : 0);
    DynamicList<vector> away;
    label ki = 0;
    label ai = 0;
    label owned = 0;

    readChunks
    (
        dir_/fieldName,
        whole ? nTotal_ : nLocal_,
        [&](const UList<vector>& values, const label start)
        {
            if (!whole && !handingOn)
            {
                pass(values, owned);
                owned += values.size();
                return;
            }
            kept.clear();
            forAll(values, j)
            {
                const label filei = start + j;
                if (whole)
                {
                    if (ki < index_.size() && index_[ki] == filei)
                    {
                        kept.append(values[j]);
                        ++ki;
                    }
                }
                else if (ai < away_.size() && away_[ai] == filei)
                {
                    away.append(values[j]);
                    ++ai;
                }
                else
                {
                    kept.append(values[j]);
                }
            }
            if (kept.size())
            {
                pass(kept, owned);
                owned += kept.size();
            }
        }
    );

    if (handingOn)
    {
        const vectorField gained(handedOn(away));
        if (gained.size())
        {
            pass(gained, owned);
        }
    }

    readTime_ += clock.elapsedTime() - receiving;
}


void Foam::particleCloud::readF()
{
    if (hasF_)
    {
        f_.setSize(size());
        readOwned
        (
            "f",
            [this](const UList<vector>& values, const label start)
            {
                SubList<vector>(f_, values.size(), start) = values;
            }
        );
    }
}


// ************************************************************************* //
