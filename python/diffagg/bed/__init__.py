"""Fluidised-bed statistics of coupled CFD-DEM runs (``diffusionDPMFoam``: Case 4;
``diffusionLammpsFoam``: Case 5), for any bed: the particles' size and density, the fluid's
density, gravity, the box and the inlet are read from the run (:mod:`diffagg.bed.case`).

``diffagg bed RUN...`` (:func:`report`), for each run folder:

- the bed pressure drop ``dp(t) = rho_f (p_bottom - p_top) - rho_f |g| h_top`` in Pa: ``p``
  is the solvers' kinematic pressure, ``p_bottom`` the bottom patch's area average
  (``postProcessing/pBottom``), ``p_top`` the last probe, above the bed
  (``postProcessing/probes``), the last term the fluid's own hydrostatic head (h_top the
  probe's height above the bottom);
- its mean against the bed's buoyant weight per unit area
  ``W' = N <pi d^3/6 (rho_p - rho_f)> |g| / A`` (N the particles the solver's log counts at
  its last step, the mean over the particles at the last written time, A the box's
  cross-section normal to gravity), the standard error of that mean from batch
  means (the signal is correlated in time), its standard deviation, the power-weighted mean
  frequency (0.5-10 Hz; the primary frequency statistic) each with a batch standard error
  too, and the dominant frequency (peak of the Hann-windowed periodogram, zero-padded 8x,
  0.5-20 Hz; informative: it jumps between the peaks of a broad spectrum), all over
  ``t_start <= t <= t_end``;
- the mean bed height ``2 <h_p>`` over the written times (h above the bottom; exact for a
  uniform bed; batch standard error), and the share of the particles in the top fifth of
  the box (a bed thrown against the outlet); per written time in ``times.md`` with
  ``--perTime``;
- the drag's share of the weight: the mean upward force of the fluid on the particles
  (minus the upward component of the logged ``aggregation Su`` particle sum, the momentum
  the particles give the fluid per second) per unit area over ``W'``. The fluid's momentum
  balance makes the mean dp equal to it (``dp/drag`` ≈ 1); the particles' leaves
  ``1 - drag/W' + accel`` to their contacts with the walls, ``accel`` the bed's mean upward
  acceleration over the window (the mean particle velocity's change between the window's
  first and last written times) as a share of the buoyant weight's;
- the same from the cloud's side, over the window's written times (diffusionDPMFoam's
  OpenFOAM cloud; nan for LAMMPS's particles, whose contacts LAMMPS computes): the upward
  sum of the collision force ``f`` the solver writes for each parcel (pair forces cancel,
  so it is the walls' contact force), and of it the bottom's, from the run's wall model
  (``wallSpringSliderDashpot``): the spring ``(4/3) E* sqrt(d/2) delta^b`` of the
  particles pressed ``delta = d/2 - h`` onto it, and the dashpot, whose wall velocity the
  model takes from the boundary value of the field ``pairCollisionCoeffs U`` names: zero
  with Case 4's ``U.walls``; with U.air, at an inlet, the inflow
  (``interstitialInletVelocity``: its inletVelocity over alpha.air of the host cell), so
  the dashpot pushes the particles resting on the inlet upwards (nan with another wall
  model); and the voidage of the host cells of the particles on the bottom, unsmoothed
  (PCM, from the particles) and the fluid's (alpha.<phase>, which the drag reads by
  default), the measure of how much the smoothing loosens the packed particles the inlet
  carries;
- from the solver log: the largest smoothed solid fraction, the cells clipped at the
  solver's floor of the fluid fraction, the largest Courant number, the aggregation's and
  the carrier interpolation's shares of the step, the median relative power imbalance of
  the drag;
- a run continued from a written time (Case 4's ``Allrun --continue``: the function
  objects write into ``postProcessing/<name>/<restart time>/``, the log goes on) is read
  as one run, its CPU and wall time summed over the log's runs;
- ``DIVERGED`` (written by the case's Allrun when the Courant number passes its limit): the
  run is reported as diverged, without statistics.

Runs are paired across meshes by their label and Δx/d_p: from a name with a part
``dx<Δx/d_p>`` (Case 4's ``dx1-diffusion``, Case 5's ``U0.6-dx1-diffusion``), the label the
name without it; else the run's name and the mesh's Δx (the cells' width across the bed)
over the particles' mean diameter, taken as 3, 1.5 or 1 d_p within 5 %. The changes are
judged (PASS/FAIL) for the runs that smooth (``smoothing`` not ``none`` in
``constant/diffusionAggregateDict``); PCM's are informative.
A change or a deviation is judged against its criterion with its 2-standard-error band:
PASS only if the whole band is inside, FAIL only if it is all outside; otherwise it is
reported as not resolved, with the window that would resolve it (the band shrinks as
1/sqrt(window)).

``diffagg profiles RUN...`` (:func:`profiles`, :mod:`diffagg.bed.averaged`): the
time-averaged voidage and particle-velocity profiles across the width from the runs'
fieldAverage means, their batch standard errors, and a summary per run.

Modules: :mod:`~diffagg.bed.case` (reading a run), :mod:`~diffagg.bed.signal` (the signal
statistics, batch standard errors, the verdict: one implementation for both commands),
:mod:`~diffagg.bed.analysis` (one run's statistics), :mod:`~diffagg.bed.report`
(``results.md`` and figures), :mod:`~diffagg.bed.averaged`, :mod:`~diffagg.bed.written` (what a profile reads of a written
time, kept when its fields are dropped), :mod:`~diffagg.bed.cli`.
"""

from .analysis import _per_time, analyse, bottom_by_phase, buoyant_weight, drag_series
from .averaged import batch_means, profile, profiles
from .case import LOGS, Bed, pressure_drop, read_bed
from .cli import add_arguments, add_profile_arguments, main, run, run_profiles
from .report import report
from .signal import N_BATCHES, batch_error, signal_statistics, verdict

__all__ = [
    "LOGS",
    "N_BATCHES",
    "Bed",
    "_per_time",
    "add_arguments",
    "add_profile_arguments",
    "analyse",
    "batch_error",
    "batch_means",
    "bottom_by_phase",
    "buoyant_weight",
    "drag_series",
    "main",
    "pressure_drop",
    "profile",
    "profiles",
    "read_bed",
    "report",
    "run",
    "run_profiles",
    "signal_statistics",
    "verdict",
]
