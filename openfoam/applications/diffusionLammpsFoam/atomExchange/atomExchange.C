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

#include "atomExchange.H"
#include "PstreamBuffers.H"
#include "globalIndex.H"
#include "UIndirectList.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::atomExchange::atomExchange
(
    const fvMesh& mesh,
    const cellLocator& locator,
    const bool dropOutside
)
:
    mesh_(mesh),
    locator_(locator),
    dropOutside_(dropOutside),
    procBb_(Pstream::nProcs()),
    nDropped_(0)
{
    const boundBox global(mesh.points(), true);
    const scalar tol = 1e-6*global.mag();

    boundBox local(mesh.points(), false);
    local.min() -= vector::uniform(tol);
    local.max() += vector::uniform(tol);
    procBb_[Pstream::myProcNo()] = local;
    Pstream::gatherList(procBb_);
    Pstream::scatterList(procBb_);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::atomExchange::distribute
(
    const vectorField& x,
    const vectorField& v,
    const scalarField& d,
    const labelList& ids,
    const boolList& coupled
)
{
    const label nProcs = Pstream::nProcs();
    const label myProc = Pstream::myProcNo();

    // Candidates: every rank whose sub-mesh box holds the atom
    List<DynamicList<label>> sendIdx(nProcs);
    forAll(x, i)
    {
        if (!coupled[i]) continue;
        forAll(procBb_, proci)
        {
            if (procBb_[proci].contains(x[i]))
            {
                sendIdx[proci].append(i);
            }
        }
    }

    // What each rank received: origin rank, index there, data
    DynamicList<label> rProc, rIdx, rId;
    DynamicList<point> rX;
    DynamicList<vector> rV;
    DynamicList<scalar> rD;

    auto receive = [&]
    (
        const label proci,
        const labelList& idx,
        const UList<point>& px,
        const UList<vector>& pv,
        const UList<scalar>& pd,
        const labelList& pid
    )
    {
        forAll(idx, k)
        {
            rProc.append(proci);
            rIdx.append(idx[k]);
            rX.append(px[k]);
            rV.append(pv[k]);
            rD.append(pd[k]);
            rId.append(pid[k]);
        }
    };

    {
        const labelList& mine = sendIdx[myProc];
        receive
        (
            myProc, mine, pointField(x, mine), vectorField(v, mine),
            scalarField(d, mine), labelList(UIndirectList<label>(ids, mine))
        );
    }

    if (Pstream::parRun())
    {
        PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
        for (label proci = 0; proci < nProcs; ++proci)
        {
            if (proci == myProc || sendIdx[proci].empty()) continue;
            const labelList idx(sendIdx[proci]);
            UOPstream os(proci, pBufs);
            os  << idx << pointField(x, idx) << vectorField(v, idx)
                << scalarField(d, idx) << labelList(UIndirectList<label>(ids, idx));
        }
        labelList recvSizes;
        pBufs.finishedSends(recvSizes);
        for (label proci = 0; proci < nProcs; ++proci)
        {
            if (proci == myProc || !recvSizes[proci]) continue;
            UIPstream is(proci, pBufs);
            labelList idx, pid;
            pointField px;
            vectorField pv;
            scalarField pd;
            is >> idx >> px >> pv >> pd >> pid;
            receive(proci, idx, px, pv, pd, pid);
        }
    }

    // Place them: the nudged point lies in one cell of one rank
    const labelList found(locator_.locateLocal(rX));

    DynamicList<label> cells(found.size());
    DynamicList<label> keep(found.size());
    forAll(found, k)
    {
        if (found[k] >= 0)
        {
            keep.append(k);
            cells.append(found[k]);
        }
    }

    label nCoupled = 0;
    forAll(coupled, i)
    {
        if (coupled[i]) ++nCoupled;
    }
    reduce(nCoupled, sumOp<label>());
    const label nPlaced = returnReduce(keep.size(), sumOp<label>());

    // The rest (walls, corners, outside): to every rank, full tie-break
    DynamicList<label> extraProc, extraIdx, extraId;
    DynamicList<point> extraX;
    DynamicList<vector> extraV;
    DynamicList<scalar> extraD;
    nDropped_ = 0;
    if (nPlaced < nCoupled)
    {
        // Which of this rank's atoms were placed: ask back
        boolList placed(x.size(), false);
        {
            List<DynamicList<label>> claims(nProcs);
            forAll(keep, j)
            {
                claims[rProc[keep[j]]].append(rIdx[keep[j]]);
            }
            for (const label i : claims[myProc])
            {
                placed[i] = true;
            }
            if (Pstream::parRun())
            {
                PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
                for (label proci = 0; proci < nProcs; ++proci)
                {
                    if (proci == myProc || claims[proci].empty()) continue;
                    UOPstream os(proci, pBufs);
                    os << labelList(claims[proci]);
                }
        labelList recvSizes;
        pBufs.finishedSends(recvSizes);
                for (label proci = 0; proci < nProcs; ++proci)
                {
                    if (proci == myProc || !recvSizes[proci]) continue;
                    UIPstream is(proci, pBufs);
                    labelList idx(is);
                    for (const label i : idx)
                    {
                        placed[i] = true;
                    }
                }
            }
        }

        labelList unplaced;
        {
            DynamicList<label> u;
            forAll(x, i)
            {
                if (coupled[i] && !placed[i]) u.append(i);
            }
            unplaced.transfer(u);
        }

        // Every rank the same list (the few unplaced atoms only)
        List<labelList> allIdx(nProcs), allId(nProcs);
        List<pointField> allX(nProcs);
        List<vectorField> allV(nProcs);
        List<scalarField> allD(nProcs);
        allIdx[myProc] = unplaced;
        allId[myProc] = labelList(UIndirectList<label>(ids, unplaced));
        allX[myProc] = pointField(x, unplaced);
        allV[myProc] = vectorField(v, unplaced);
        allD[myProc] = scalarField(d, unplaced);
        Pstream::gatherList(allIdx); Pstream::scatterList(allIdx);
        Pstream::gatherList(allId); Pstream::scatterList(allId);
        Pstream::gatherList(allX); Pstream::scatterList(allX);
        Pstream::gatherList(allV); Pstream::scatterList(allV);
        Pstream::gatherList(allD); Pstream::scatterList(allD);

        DynamicList<point> pts;
        DynamicList<label> ptProc, ptK;
        forAll(allX, proci)
        {
            forAll(allX[proci], k)
            {
                pts.append(allX[proci][k]);
                ptProc.append(proci);
                ptK.append(k);
            }
        }
        boolList located;
        const labelList owner(locator_.locate(pts, located));
        forAll(pts, j)
        {
            const label proci = ptProc[j];
            const label k = ptK[j];
            if (!located[j])
            {
                if (!dropOutside_)
                {
                    FatalErrorInFunction
                        << "LAMMPS atom " << allId[proci][k] << " at "
                        << allX[proci][k] << " is in no cell of the mesh"
                        << " (" << pts.size() << " such atoms; bounds of the"
                        << " mesh " << mesh_.bounds() << "): keep the atoms"
                        << " in the mesh, or set outsideParticles drop in"
                        << " constant/diffusionAggregateDict" << nl
                        << "    nothing written" << exit(FatalError);
                }
                ++nDropped_;
            }
            else if (owner[j] >= 0)
            {
                extraProc.append(proci);
                extraIdx.append(allIdx[proci][k]);
                extraId.append(allId[proci][k]);
                extraX.append(pts[j]);
                extraV.append(allV[proci][k]);
                extraD.append(allD[proci][k]);
                cells.append(owner[j]);
            }
        }
    }

    const label n = keep.size() + extraIdx.size();
    cells_.transfer(cells);
    x_.setSize(n);
    v_.setSize(n);
    d_.setSize(n);
    ids_.setSize(n);
    originProc_.setSize(n);
    originIndex_.setSize(n);
    label j = 0;
    for (const label k : keep)
    {
        x_[j] = rX[k];
        v_[j] = rV[k];
        d_[j] = rD[k];
        ids_[j] = rId[k];
        originProc_[j] = rProc[k];
        originIndex_[j] = rIdx[k];
        ++j;
    }
    forAll(extraIdx, k)
    {
        x_[j] = extraX[k];
        v_[j] = extraV[k];
        d_[j] = extraD[k];
        ids_[j] = extraId[k];
        originProc_[j] = extraProc[k];
        originIndex_[j] = extraIdx[k];
        ++j;
    }

    const label nOwned = returnReduce(n, sumOp<label>());
    if (nOwned + nDropped_ != nCoupled)
    {
        FatalErrorInFunction
            << "Atom ownership: " << nOwned << " owned + " << nDropped_
            << " dropped != " << nCoupled << " coupled atoms"
            << exit(FatalError);
    }
}


Foam::tmp<Foam::vectorField> Foam::atomExchange::collect
(
    const vectorField& ownedF,
    const label nLocal
) const
{
    const label nProcs = Pstream::nProcs();
    const label myProc = Pstream::myProcNo();

    auto tf = tmp<vectorField>::New(nLocal, Zero);
    vectorField& f = tf.ref();

    List<DynamicList<label>> idx(nProcs);
    List<DynamicList<vector>> val(nProcs);
    forAll(ownedF, j)
    {
        idx[originProc_[j]].append(originIndex_[j]);
        val[originProc_[j]].append(ownedF[j]);
    }
    forAll(idx[myProc], k)
    {
        f[idx[myProc][k]] = val[myProc][k];
    }

    if (Pstream::parRun())
    {
        PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
        for (label proci = 0; proci < nProcs; ++proci)
        {
            if (proci == myProc || idx[proci].empty()) continue;
            UOPstream os(proci, pBufs);
            os << labelList(idx[proci]) << vectorField(val[proci]);
        }
        labelList recvSizes;
        pBufs.finishedSends(recvSizes);
        for (label proci = 0; proci < nProcs; ++proci)
        {
            if (proci == myProc || !recvSizes[proci]) continue;
            UIPstream is(proci, pBufs);
            labelList i(is);
            vectorField v(is);
            forAll(i, k)
            {
                f[i[k]] = v[k];
            }
        }
    }

    return tf;
}


// ************************************************************************* //
