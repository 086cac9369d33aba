"""Steady-state detection for time marching: per-period amplitudes, convergence, first harmonics.

The engine (:mod:`vffs_mj.engine`) and Newmark-beta (:mod:`vffs_mj.newmark`) sweeps share this
contract: a point is integrated in whole excitation periods of N samples each, and it has reached
its steady state when the amplitude of every period differs from the previous one by less than
``tol`` (relative) for ``window`` periods in a row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SimulationError

__all__ = [
    "SteadyState",
    "SimulationError",
    "period_amplitudes",
    "is_converged",
    "first_harmonic",
    "half_peak_to_peak",
    "measure",
    "PointResult",
]


@dataclass(frozen=True)
class SteadyState:
    """When a stepped-sine point counts as steady, and what is measured there.

    Parameters
    ----------
    tol : float
        Largest relative change of the per-period amplitude (half peak-to-peak) of x1 and x2
        between consecutive periods [-].
    window : int
        Number of consecutive periods that must each satisfy ``tol``.
    min_periods : int
        Fewest periods run at a point.
    max_periods : int
        The cap: a point that has not converged after this many periods is flagged.
    measure_periods : int
        Periods at the end of a point over which amplitudes and first harmonics are taken.
    chunk_periods : int
        Periods integrated between two convergence checks.
    """

    tol: float = 1e-4
    window: int = 3
    min_periods: int = 6
    max_periods: int = 400
    measure_periods: int = 3
    chunk_periods: int = 6

    def __post_init__(self):
        if not (0 < self.tol < 1):
            raise ValueError(f"tol = {self.tol}: must be in (0, 1)")
        if self.measure_periods > self.min_periods or self.window >= self.min_periods:
            raise ValueError("measure_periods and window must not exceed min_periods")


def period_amplitudes(x: np.ndarray, n: int) -> np.ndarray:
    """Half peak-to-peak of each whole period of ``x`` (last axis: time, n samples a period)."""
    x = np.asarray(x)
    periods = x.shape[-1] // n
    blocks = x[..., : periods * n].reshape(*x.shape[:-1], periods, n)
    return 0.5 * (blocks.max(axis=-1) - blocks.min(axis=-1))


def is_converged(amplitudes: np.ndarray, settings: SteadyState) -> bool:
    """Whether the last ``window`` period-to-period changes are all below ``tol``.

    ``amplitudes`` has shape (..., periods); every leading row (x1, x2, ...) must pass.
    """
    a = np.asarray(amplitudes)
    if a.shape[-1] < max(settings.min_periods, settings.window + 1):
        return False
    last = a[..., -(settings.window + 1):]
    scale = np.maximum(np.abs(last[..., 1:]), 1e-15)
    change = np.abs(np.diff(last, axis=-1)) / scale
    return bool(np.all(change < settings.tol))


def first_harmonic(x: np.ndarray, n: int, offset: float = 1.0):
    """Amplitude and phase lag of the first harmonic over whole periods.

    Parameters
    ----------
    x : ndarray
        Samples (last axis: time), a whole number of periods of ``n`` samples, the first period
        starting where the exciter force sin(w t) has phase 0.
    n : int
        Samples per period.
    offset : float
        Position of sample j in its period, in samples: phase 2 pi (j + offset) / n. Samples taken
        after each step have offset 1.

    Returns
    -------
    amplitude, lag : ndarray
        x ~ amplitude sin(w t - lag).
    """
    x = np.asarray(x)
    m = x.shape[-1]
    phase = 2 * np.pi * (np.arange(m) + offset) / n
    s = 2.0 / m * np.sum(x * np.sin(phase), axis=-1)
    c = 2.0 / m * np.sum(x * np.cos(phase), axis=-1)
    # x = A sin(phi - lag) = A cos(lag) sin(phi) - A sin(lag) cos(phi)
    return np.hypot(s, c), np.arctan2(-c, s)


@dataclass(frozen=True)
class PointResult:
    """Steady state at one frequency of a sweep.

    Attributes
    ----------
    omega : float
        [rad/s].
    amplitude : ndarray, shape (2,)
        Half peak-to-peak of x1 and x2 over the last periods [m].
    h1 : ndarray, shape (2,)
        First-harmonic amplitudes of x1 and x2 [m].
    lag : ndarray, shape (2,)
        First-harmonic phase lags behind the exciter force [rad].
    converged : bool
    periods : int
    steps : int
        Integration steps taken at this point.
    trace : ndarray, shape (2, m)
        x1 and x2 over the measured periods (m = measure_periods x samples per period).
    dt : float
        Sample spacing of ``trace`` [s].
    """

    omega: float
    amplitude: np.ndarray
    h1: np.ndarray
    lag: np.ndarray
    converged: bool
    periods: int
    steps: int
    trace: np.ndarray
    dt: float


def _extreme(y: np.ndarray, sign: float) -> float:
    """Largest value of sign*y, refined by a parabola through the sample and its neighbours.

    Sampled extremes fall short of the true ones by up to 1 - cos(pi/N) of the amplitude
    (1.2e-3 at 64 samples a period); the parabola takes that to O(N^-4).
    """
    z = sign * np.asarray(y)
    i = int(np.argmax(z))
    if 0 < i < len(z) - 1:
        a, b, c = z[i - 1], z[i], z[i + 1]
        curv = a - 2 * b + c
        if curv < 0:
            return sign * (b - (c - a) ** 2 / (8 * curv))
    return sign * z[i]


def half_peak_to_peak(x: np.ndarray) -> np.ndarray:
    """Half of (max - min) of each row of ``x``, the extremes refined by parabolas."""
    x = np.atleast_2d(x)
    return np.array([0.5 * (_extreme(row, 1.0) - _extreme(row, -1.0)) for row in x])


def measure(x: np.ndarray, n: int, omega: float, periods: int, converged: bool, settings: SteadyState,
            offset: float = 1.0) -> PointResult:
    """Amplitudes and first harmonics of the last ``measure_periods`` of ``x`` (rows: x1, x2)."""
    tail = x[..., -settings.measure_periods * n:]
    amp = half_peak_to_peak(tail)
    h1, lag = first_harmonic(tail, n, offset=offset)
    return PointResult(omega=float(omega), amplitude=amp, h1=h1, lag=lag, converged=converged,
                       periods=periods, steps=periods * n, trace=tail, dt=2 * np.pi / omega / n)
