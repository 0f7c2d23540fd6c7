// DPMFoam v1912's continuous-phase solve, shared by diffusionDPMFoam and
// diffusionLammpsFoam: needs cloudSU (the particles' semi-implicit momentum
// source, an fvVectorMatrix on Uc) and cloudVolSUSu (its explicit part per
// unit volume) of the step

// --- Pressure-velocity PIMPLE corrector loop
while (pimple.loop())
{
    #include "UcEqn.H"

    // --- PISO loop
    while (pimple.correct())
    {
        #include "pEqn.H"
    }

    if (pimple.turbCorr())
    {
        continuousPhaseTurbulence->correct();
    }
}
