"""The statistics of a bed's signals: batch standard errors, the pressure drop's spectrum and
moments, and the verdict of a change against its criterion with its band.

One implementation for every bed and every quantity: :func:`batch_error` (the standard error
of a mean from the spread of batch means) serves the pressure signal, the bed height and the
time-averaged profiles (their batch means from fieldAverage's running means).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .._exceptions import ConfigError

__all__ = ["N_BATCHES", "batch_error", "batch_se", "signal_statistics", "verdict"]

#: batches of the standard errors
N_BATCHES = 6


def batch_se(means: npt.ArrayLike) -> Any:
    """Standard error of the mean of equal batches from their means (axis 0): their sample
    standard deviation over sqrt(number of batches)."""
    values = np.asarray(means, dtype=float)
    return np.std(values, axis=0, ddof=1) / np.sqrt(len(values))


def batch_error(x: npt.NDArray[np.float64], stat: Any = np.mean) -> float:
    """Standard error of ``stat(x)`` from ``N_BATCHES`` equal batches of ``x`` (nan with
    fewer than 2 samples a batch)."""
    if len(x) < 2 * N_BATCHES:
        return float("nan")
    return float(batch_se([stat(b) for b in np.array_split(x, N_BATCHES)]))


def periodogram(
    y: npt.NDArray[np.float64], dt: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Frequencies and Hann-windowed periodogram of ``y - mean``, zero-padded 8x."""
    x = y - y.mean()
    n_fft = 8 * len(x)  # the peak on a grid finer than 1/window
    return np.fft.rfftfreq(n_fft, dt), np.abs(np.fft.rfft(x * np.hanning(len(x)), n_fft)) ** 2


def f_mean(f: npt.NDArray[np.float64], P: npt.NDArray[np.float64]) -> float:
    """Power-weighted mean frequency over 0.5-10 Hz."""
    low = (f >= 0.5) & (f <= 10)
    return float((f[low] * P[low]).sum() / P[low].sum()) if P[low].sum() > 0 else float("nan")


def signal_statistics(
    t: npt.ArrayLike, dp: npt.ArrayLike, t_start: float = 0.5, t_end: float | None = None
) -> dict[str, Any]:
    """Statistics of a pressure-drop signal over ``t_start <= t <= t_end`` (default: to its end).

    If the signal ends before ``1.5 t_start`` (a short or diverged run) the window starts at
    ``0.3 t_end`` instead. Returns ``mean``, ``se`` (standard error of the mean), ``std``,
    ``se_std``, ``f_mean``, ``se_f_mean`` (batch standard errors), ``f_dom``, ``f_res``
    (1/window, the spectral resolution), the window ``t_start``/``t_end`` and the
    periodogram ``f``, ``P``.
    """
    t = np.asarray(t, dtype=float)
    dp = np.asarray(dp, dtype=float)
    if t.ndim != 1 or t.shape != dp.shape or len(t) < 2:
        raise ConfigError(f"a signal needs matching 1-D t and dp of >= 2 samples, not {t.shape}")
    te = float(t[-1]) if t_end is None else min(float(t_end), float(t[-1]))
    ts = t_start if te > 1.5 * t_start else 0.3 * te
    inside = (t >= ts) & (t <= te + 1e-9)
    if inside.sum() < 2:
        raise ConfigError(f"the window {ts:g}-{te:g} s holds fewer than 2 samples")
    y, tw = dp[inside], t[inside]
    dt = float(np.median(np.diff(t)))
    f, P = periodogram(y, dt)
    band = (f >= 0.5) & (f <= 20)
    span = float(tw[-1] - tw[0])
    return {
        "t_start": ts,
        "t_end": float(tw[-1]),
        "mean": float(y.mean()),
        "se": batch_error(y),
        "std": float(y.std()),
        "se_std": batch_error(y, np.std),
        "f": f,
        "P": P,
        "f_dom": float(f[band][np.argmax(P[band])]) if band.any() else float("nan"),
        "f_mean": f_mean(f, P),
        "se_f_mean": batch_error(y, lambda b: f_mean(*periodogram(b, dt))),
        "f_res": 1 / span if span > 0 else float("nan"),
    }


def verdict(value: float, band: float, criterion: float, window: float) -> str:
    """PASS if ``|value| + band <= criterion``, FAIL if ``|value| - band > criterion``, else
    not resolved, naming the window that would resolve it (band ~ 1/sqrt(window))."""
    if not np.isfinite(band):
        return "not resolved (no band: the window holds fewer than 12 samples)"
    if abs(value) + band <= criterion:
        return "PASS"
    if abs(value) - band > criterion:
        return "FAIL"
    margin = abs(abs(value) - criterion)
    need = window * (band / margin) ** 2 if margin > 0 else float("inf")
    wide = "wider than" if band > criterion else "straddling"
    return f"not resolved (band ± {band:.1f} % {wide} the {criterion:g} % criterion; ≈ {need:.3g} s window)"
