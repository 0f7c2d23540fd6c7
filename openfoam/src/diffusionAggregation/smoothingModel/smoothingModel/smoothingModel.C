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

#include "smoothingModel.H"
#include "laplacianScheme.H"
#include "surfaceInterpolationScheme.H"
#include "snGradScheme.H"
#include "fvmSup.H"
#include "IStringStream.H"
#include "dictionaryKeys.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(smoothingModel, 0);
    defineRunTimeSelectionTable(smoothingModel, dictionary);
}


// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

static dictionary defaultSolverDict()
{
    dictionary d;
    d.add("solver", "PCG");
    d.add("preconditioner", "DIC");
    d.add("tolerance", 1e-12);
    d.add("relTol", 0.0);
    d.add("maxIter", 1000);
    return d;
}

} // End namespace Foam


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::smoothingModel::smoothingModel
(
    const word& type,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    mesh_(mesh),
    coeffs_(dict.subOrEmptyDict(type + "Coeffs")),
    laplacian_
    (
        dict.getOrDefault<string>("laplacian", "Gauss linear uncorrected")
    ),
    solverDict_(defaultSolverDict()),
    log_(dict.getOrDefault<bool>("log", true)),
    reuseMatrix_(dict.getOrDefault<bool>("reuseMatrix", true)),
    matrices_(),
    matrixRDeltaT_(),
    matrixTheta_(),
    matrixPsi_(nullptr),
    linearMatrix_(false),
    lambdaMax_(-1)
{
    if (dict.found("solver"))
    {
        dictionaryKeys::check
        (
            dict.subDict("solver"),
            dictionaryKeys::linearSolverKeys(),
            "solver"
        );
        solverDict_.merge(dict.subDict("solver"));
    }

    // Fail now, not after the cloud is read, on a bad scheme: check each
    // word against its selection table (OpenFOAM's own message from a
    // string stream comes out empty), then construct it
    wordList words;
    {
        IStringStream ws(laplacian_);
        while (true)
        {
            token tok(ws);
            if (!ws.good() && !tok.good()) break;
            if (tok.isWord()) words.append(tok.wordToken());
            if (ws.eof()) break;
        }
    }
    if (words.empty() || words[0] != "Gauss")
    {
        FatalIOErrorInFunction(dict)
            << "laplacian must be 'Gauss <interpolation> <snGrad>', got \""
            << laplacian_ << "\"" << exit(FatalIOError);
    }
    if (words.size() >= 2)
    {
        const auto* interp =
            surfaceInterpolationScheme<scalar>::MeshConstructorTablePtr_;
        if (!interp->found(words[1]))
        {
            FatalIOErrorInLookup
            (
                dict, "laplacian interpolation", words[1], *interp
            ) << exit(FatalIOError);
        }
    }
    if (words.size() >= 3)
    {
        const auto* sn = fv::snGradScheme<scalar>::MeshConstructorTablePtr_;
        if (!sn->found(words[2]))
        {
            FatalIOErrorInLookup
            (
                dict, "laplacian snGrad", words[2], *sn
            ) << exit(FatalIOError);
        }
    }

    IStringStream all(laplacian_);
    (void)fv::laplacianScheme<scalar, scalar>::New(mesh_, all);

    linearMatrix_ =
        words.size() == 3
     && (words[2] == "uncorrected" || words[2] == "orthogonal");
}


// * * * * * * * * * * * * * Protected Member Functions  * * * * * * * * * * //

Foam::tmp<Foam::fvScalarMatrix> Foam::smoothingModel::fvmLaplacian
(
    const surfaceScalarField& gammaf,
    volScalarField& psi
) const
{
    IStringStream is(laplacian_);
    tmp<fv::laplacianScheme<scalar, scalar>> scheme
    (
        fv::laplacianScheme<scalar, scalar>::New(mesh_, is)
    );
    return scheme.ref().fvmLaplacian(gammaf, psi);
}


Foam::tmp<Foam::volScalarField> Foam::smoothingModel::fvcLaplacian
(
    const surfaceScalarField& gammaf,
    const volScalarField& psi
) const
{
    IStringStream is(laplacian_);
    tmp<fv::laplacianScheme<scalar, scalar>> scheme
    (
        fv::laplacianScheme<scalar, scalar>::New(mesh_, is)
    );
    return scheme.ref().fvcLaplacian(gammaf, psi);
}


Foam::label Foam::smoothingModel::solveConservative
(
    fvScalarMatrix& eqn,
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalarField& rhs,
    const scalar rDeltaT,
    const scalar theta,
    const dictionary* controls
) const
{
    // What fvMatrix<scalar>::solveSegregated (v1912) does (its
    // addBoundaryDiag/addBoundarySource are protected), without recording
    // the solver performance in the mesh and with the per-solve log line
    // under the log switch
    scalarField saveDiag(eqn.diag());
    scalarField totalSource(eqn.source());
    {
        scalarField& diag = eqn.diag();
        forAll(psi.boundaryField(), patchi)
        {
            const labelUList& fc = mesh_.boundary()[patchi].faceCells();
            const scalarField& ic = eqn.internalCoeffs()[patchi];
            const scalarField& bc = eqn.boundaryCoeffs()[patchi];
            const bool coupled = psi.boundaryField()[patchi].coupled();
            forAll(fc, i)
            {
                diag[fc[i]] += ic[i];
                if (!coupled)
                {
                    totalSource[fc[i]] += bc[i];
                }
            }
        }
    }
    const lduInterfaceFieldPtrsList interfaces
    (
        psi.boundaryField().scalarInterfaces()
    );

    const SolverPerformance<scalar> perf = lduMatrix::solver::New
    (
        psi.name(),
        eqn,
        eqn.boundaryCoeffs(),
        eqn.internalCoeffs(),
        interfaces,
        controls ? *controls : solverDict_
    )->solve(psi.primitiveFieldRef(), totalSource);

    if (log_ && SolverPerformance<scalar>::debug)
    {
        perf.print(Info.masterStream(mesh_.comm()));
    }

    eqn.diag() = saveDiag;
    psi.correctBoundaryConditions();

    // Residual of the step per unit volume.  Its volume integral is exactly
    // rDeltaT*(mass before - mass after), the Laplacian's face fluxes
    // cancelling in pairs: adding residual/rDeltaT restores the mass to
    // round-off whatever the solver tolerance.
    scalarField r(psi.size());
    if (linearMatrix_)
    {
        // The matrix is rDeltaT*V - theta*laplacian: its Laplacian part in
        // flux form, coefficient times difference (as accurate as
        // fvc::laplacian, without its face fields)
        const scalarField& V = mesh_.V().field();
        r = eqn.source() - rDeltaT*V*psi.primitiveField();
        addFluxForm(eqn, psi, r, -1);
        r /= V;
    }
    else
    {
        // A corrected snGrad: the solve saw only the matrix (orthogonal)
        // part, thetaSteps having replaced the source that held the
        // explicit correction C.  The residual of the fully corrected
        // step, r = theta*C(psi) at the solved psi, adds it explicitly at
        // the new level.  (Keeping C(psi0) in the source as well made r
        // = theta*C(psi - psi0), which at large steps grows the grid-scale
        // modes by about dt*|C| per step.  In v1912 fvMatrix::residual()
        // counts coupled-patch contributions twice.)
        r =
            rhs - rDeltaT*psi.primitiveField()
          + theta*fvcLaplacian(gammaf, psi)().primitiveField();
    }

    psi.primitiveFieldRef() += r/rDeltaT;
    psi.correctBoundaryConditions();

    return perf.nIterations();
}


void Foam::smoothingModel::addFluxForm
(
    const fvScalarMatrix& M,
    const volScalarField& psi,
    scalarField& y,
    const scalar scale
) const
{
    UPtrList<volScalarField> psis(1);
    psis.set(0, const_cast<volScalarField*>(&psi));
    UPtrList<scalarField> ys(1);
    ys.set(0, &y);
    addFluxForm(M, psis, ys, scale);
}


void Foam::smoothingModel::addFluxForm
(
    const fvScalarMatrix& M,
    const UPtrList<volScalarField>& psis,
    UPtrList<scalarField>& ys,
    const scalar scale,
    const latticeStencil* stencil
) const
{
    const label nf = psis.size();
    const labelUList& l = M.lduAddr().lowerAddr();
    const labelUList& u = M.lduAddr().upperAddr();
    const scalarField& upper = M.upper();

    List<const scalar*> x(nf);
    List<scalar*> y(nf);
    forAll(psis, j)
    {
        x[j] = psis[j].primitiveField().cdata();
        y[j] = ys[j].data();
    }

    if (stencil && stencil->valid())
    {
        stencil->addFlux(x, y, scale);
    }
    else forAll(l, facei)
    {
        const label a = l[facei];
        const label b = u[facei];
        const scalar c = scale*upper[facei];
        for (label j = 0; j < nf; ++j)
        {
            const scalar flux = c*(x[j][b] - x[j][a]);
            y[j][a] += flux;
            y[j][b] -= flux;
        }
    }

    addBoundaryTerms(M, psis, y, scale);
}


void Foam::smoothingModel::addBoundaryTerms
(
    const fvScalarMatrix& M,
    const UPtrList<volScalarField>& psis,
    const List<scalar*>& y,
    const scalar scale
) const
{
    List<const scalar*> x(psis.size());
    forAll(psis, j)
    {
        x[j] = psis[j].primitiveField().cdata();
    }
    forAll(mesh_.boundary(), patchi)
    {
        const labelUList& fc = mesh_.boundary()[patchi].faceCells();
        const scalarField& ic = M.internalCoeffs()[patchi];
        const scalarField& bc = M.boundaryCoeffs()[patchi];
        forAll(psis, j)
        {
            const fvPatchScalarField& pf = psis[j].boundaryField()[patchi];
            const scalar* xj = x[j];
            scalar* yj = y[j];
            if (pf.coupled())
            {
                // ic*x - bc*x_neighbour, with ic = bc for a Laplacian
                const scalarField xn(pf.patchNeighbourField());
                forAll(fc, i)
                {
                    const scalar xc = xj[fc[i]];
                    yj[fc[i]] +=
                        scale*(bc[i]*(xc - xn[i]) + (ic[i] - bc[i])*xc);
                }
            }
            else
            {
                forAll(fc, i)
                {
                    yj[fc[i]] += scale*(ic[i]*xj[fc[i]] - bc[i]);
                }
            }
        }
    }
}


Foam::labelList Foam::smoothingModel::smoothAll
(
    UPtrList<volScalarField>& psis,
    const surfaceScalarField& gammaf,
    const scalar tau
) const
{
    // One field after the other, each through the first field's storage,
    // so that an operator cached on that field is reused for all of them
    labelList nIter(psis.size(), Zero);
    if (psis.empty())
    {
        return nIter;
    }
    volScalarField& carrier = psis[0];
    for (label j = 1; j < psis.size(); ++j)
    {
        carrier.primitiveFieldRef().swap(psis[j].primitiveFieldRef());
        carrier.correctBoundaryConditions();
        nIter[j] = smooth(carrier, gammaf, tau);
        carrier.primitiveFieldRef().swap(psis[j].primitiveFieldRef());
        psis[j].correctBoundaryConditions();
    }
    carrier.correctBoundaryConditions();
    nIter[0] = smooth(carrier, gammaf, tau);
    return nIter;
}


bool Foam::smoothingModel::matrixIsLinear() const
{
    return linearMatrix_;
}


Foam::fvScalarMatrix& Foam::smoothingModel::implicitOperator
(
    const surfaceScalarField& gammaf,
    volScalarField& psi,
    const dimensionedScalar& rDeltaT,
    const scalar theta,
    tmp<fvScalarMatrix>& storage
) const
{
    const dimensionedScalar th("theta", dimless, theta);

    if (reuseMatrix_ && matrixIsLinear())
    {
        if (matrixPsi_ != &psi)
        {
            clearCache();
            matrixPsi_ = &psi;
        }
        forAll(matrices_, i)
        {
            if
            (
                matrixRDeltaT_[i] == rDeltaT.value()
             && matrixTheta_[i] == theta
            )
            {
                return matrices_[i];
            }
        }
        matrices_.append
        (
            new fvScalarMatrix
            (
                fvm::Sp(rDeltaT, psi) - th*fvmLaplacian(gammaf, psi)
            )
        );
        matrixRDeltaT_.append(rDeltaT.value());
        matrixTheta_.append(theta);
        return matrices_.last();
    }

    storage = fvm::Sp(rDeltaT, psi) - th*fvmLaplacian(gammaf, psi);
    return storage.ref();
}


Foam::label Foam::smoothingModel::thetaSteps
(
    volScalarField& psi,
    const surfaceScalarField& gammaf,
    const scalar tau,
    const label n,
    const scalar theta,
    const dictionary* controls,
    const label nTake
) const
{
    const dimensionedScalar rDeltaT("rDeltaT", dimless/dimTime, n/tau);

    label nIter = 0;
    const label nRun = nTake < 0 ? n : min(n, nTake);
    for (label step = 0; step < nRun; ++step)
    {
        scalarField rhs(rDeltaT.value()*psi.primitiveField());
        if (theta < 1)
        {
            rhs += (1 - theta)*fvcLaplacian(gammaf, psi)().primitiveField();
        }

        tmp<fvScalarMatrix> storage;
        fvScalarMatrix& eqn =
            implicitOperator(gammaf, psi, rDeltaT, theta, storage);
        // Replaces the matrix's own source: a corrected snGrad's explicit
        // part is then added by solveConservative at the new level
        eqn.source() = rhs*mesh_.V().field();

        nIter += solveConservative
        (
            eqn, psi, gammaf, rhs, rDeltaT.value(), theta, controls
        );
    }

    return nIter;
}


Foam::label Foam::smoothingModel::readSteps
(
    const label dflt,
    const label nMin,
    const bool even
) const
{
    const label n = coeffs_.getOrDefault<label>("nSteps", dflt);
    if (n < nMin || (even && n % 2))
    {
        FatalIOErrorInFunction(coeffs_)
            << "nSteps must be " << (even ? "even and " : "") << ">= "
            << nMin << ", got " << n << exit(FatalIOError);
    }
    return n;
}


Foam::scalar Foam::smoothingModel::explicitStepLimit
(
    const surfaceScalarField& gammaf,
    volScalarField& psi
) const
{
    tmp<fvScalarMatrix> tL(fvmLaplacian(gammaf, psi));
    return gMin(mesh_.V().field()/max(faceCoeffSum(tL(), psi), VSMALL));
}


Foam::scalarField Foam::smoothingModel::faceCoeffSum
(
    const fvScalarMatrix& L,
    const volScalarField& psi
) const
{
    scalarField coeffSum(mesh_.nCells(), Zero);

    const labelUList& own = mesh_.owner();
    const labelUList& nei = mesh_.neighbour();
    const scalarField& upper = L.upper();
    forAll(own, facei)
    {
        coeffSum[own[facei]] += mag(upper[facei]);
        coeffSum[nei[facei]] += mag(upper[facei]);
    }
    forAll(mesh_.boundary(), patchi)
    {
        if (psi.boundaryField()[patchi].coupled())
        {
            const labelUList& fc = mesh_.boundary()[patchi].faceCells();
            const scalarField& ic = L.internalCoeffs()[patchi];
            forAll(fc, i)
            {
                coeffSum[fc[i]] += mag(ic[i]);
            }
        }
    }
    return coeffSum;
}


Foam::scalar Foam::smoothingModel::spectralBound
(
    const fvScalarMatrix& L,
    const volScalarField& psi
) const
{
    // |lambda| <= rho(|A|) for every eigenvalue of A = V^-1 L, |A| its
    // entries' magnitudes, and rho(|A|) <= max_i (|A| x)_i/x_i for every
    // positive x (Collatz-Wielandt): each x gives a rigorous bound.  x = 1
    // is the rows' Gershgorin bound 2 max s_i/V_i (s_i the cell's face
    // coefficients' magnitudes), x = V^-1/2 the symmetric form's, s_i/V_i +
    // sum_j c_ij/sqrt(V_i V_j) (about half the first where a small cell
    // sits among larger ones); power iterations of |A| from there lower it
    // towards rho(|A|).  On a gmsh tet mesh of a 44 x 120 x 10 mm bed
    // (131 k tets of 1.2 mm) the symmetric bound is 1.35 times the largest
    // eigenvalue (Lanczos), ten iterations 1.004 times: a quarter off
    // lambdaMax, 14 % off the chebyshev stages.  The iterations stop when
    // one lowers the bound by less than boundTolerance (a reduced value:
    // every rank stops together, and a decomposition the same as serial
    // but for round-off at the threshold): on a uniform lattice after the
    // first (the interior's bound is the rows' one, the checkerboard
    // mode's eigenvalue)
    if (lambdaMax_ >= 0)
    {
        return lambdaMax_;
    }
    const scalarField& V = mesh_.V().field();
    const scalarField coeffSum(faceCoeffSum(L, psi));
    scalar bound = 2*gMax(coeffSum/V);

    volScalarField x
    (
        IOobject
        (
            "spectralBoundVector",
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh_,
        dimensionedScalar(dimless, Zero),
        psi.boundaryField().types()
    );
    x.primitiveFieldRef() = 1/sqrt(V);
    scalarField& xi = x.primitiveFieldRef();
    scalarField y(mesh_.nCells());
    const labelUList& own = mesh_.owner();
    const labelUList& nei = mesh_.neighbour();
    const scalarField& upper = L.upper();
    for (label iter = 0; iter <= nBoundIterations; ++iter)
    {
        x.correctBoundaryConditions();
        y = coeffSum*xi;
        forAll(own, facei)
        {
            const scalar c = mag(upper[facei]);
            y[own[facei]] += c*xi[nei[facei]];
            y[nei[facei]] += c*xi[own[facei]];
        }
        forAll(mesh_.boundary(), patchi)
        {
            if (psi.boundaryField()[patchi].coupled())
            {
                const labelUList& fc = mesh_.boundary()[patchi].faceCells();
                const scalarField& ic = L.internalCoeffs()[patchi];
                const scalarField xn
                (
                    x.boundaryField()[patchi].patchNeighbourField()
                );
                forAll(fc, i)
                {
                    y[fc[i]] += mag(ic[i])*xn[i];
                }
            }
        }
        y /= V;
        const scalar next = min(bound, gMax(y/xi));
        const bool settled = iter > 0 && next > (1 - boundTolerance)*bound;
        bound = next;
        const scalar yMax = gMax(y);
        if (iter == nBoundIterations || settled || yMax <= 0)
        {
            break;      // done, or no coupling at all (zero diffusivity)
        }
        // The next x: y normalised, kept positive (every positive x bounds)
        xi = max(y/yMax, VSMALL);
    }
    lambdaMax_ = bound;
    return lambdaMax_;
}


void Foam::smoothingModel::addBoundaryTerms
(
    const fvScalarMatrix& M,
    const volScalarField& psi,
    scalarField& y
) const
{
    UPtrList<volScalarField> psis(1);
    psis.set(0, const_cast<volScalarField*>(&psi));
    addBoundaryTerms(M, psis, List<scalar*>(1, y.data()), 1);
}


// ************************************************************************* //
