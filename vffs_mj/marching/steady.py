"""The steady state of time marching: the march-to-steady loop, convergence, amplitudes, curves.

The MuJoCo (:mod:`vffs_mj.mj.engine`) and Newmark-beta (:mod:`vffs_mj.marching.newmark`) sweeps share
this contract and this loop (:func:`march_to_steady`); each brings only its own stepping, for any
screen model (:mod:`vffs_mj.screens`). A point is integrated in whole excitation periods of N
samples each, and it has reached its steady state when the estimated distance of its amplitudes
to their steady values is below ``tol`` (relative): the last changes times q / (1 - q), with q the
decay ratio of the changes per period (:func:`is_converged`). The amplitudes tested are those of
x1 and x2 (the main frame and the relative motion along the deck, the paper's B1 and B2: every
screen has them); the screen's other coordinates decay with the same modes. A point keeps the
whole state (the coordinates and their rates) over its last periods, from which its quantities
are measured (:func:`points_to_curve`).
"""

from __future__ import annotations

import math

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from ..peaks import refined_max
from ..results import Curve, Trace
from ..screens import Motion

__all__ = [
    "SteadyState",
    "SimulationError",
    "march_to_steady",
    "response_kind",
    "points_to_curve",
    "sweep_trace",
    "period_amplitudes",
    "period_extremes",
    "is_converged",
    "remaining_change",
    "first_harmonic",
    "half_peak_to_peak",
    "measure",
    "PointResult",
    "point_motion",
]


@dataclass(frozen=True)
class SteadyState:
    """When a stepped-sine point counts as steady, and what is measured there.

    Parameters
    ----------
    tol : float
        Largest estimated relative distance of the per-period amplitudes (half peak-to-peak) of
        x1 and x2 to their steady values [-].
    window : int
        Periods per block of changes from which the decay ratio is estimated (two blocks).
    min_periods : int
        Fewest periods run at a point.
    max_periods : int
        The cap: a point that has not converged after this many periods is flagged.
    measure_periods : int
        Periods at the end of a point over which amplitudes and first harmonics are taken.
    chunk_periods : int
        Periods integrated between two convergence checks.
    max_ratio : float
        Estimated per-period decay ratio of the transient at or above which a point counts as not
        decaying, whatever its last change [-] (see :func:`remaining_change`).
    noise : float
        Fraction of ``tol``: changes below ``noise * tol`` that do not decay are a persistent
        fluctuation (the panels' kinks from one period to the next), not a transient, and pass [-].
    """

    tol: float = 1e-4
    window: int = 3
    min_periods: int = 6
    max_periods: int = 400
    measure_periods: int = 3
    chunk_periods: int = 3
    max_ratio: float = 0.98
    noise: float = 0.01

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


def remaining_change(amplitudes: np.ndarray, settings: SteadyState) -> np.ndarray:
    """Estimated distance of the last measured periods to their steady values, relative, per row.

    The transient decays geometrically, by the largest Floquet multiplier q each period, so after a
    change d the quantity still has sum_k d q^k = d q / (1 - q) to go. q is estimated from the
    changes themselves: q = (D2 / D1)^(1/w), with D2 the largest relative change of the last
    w = ``window`` periods and D1 that of the w periods before (maxima, so that a beating
    transient from a complex pair of multipliers is not taken for a fast one). The measurement
    spans ``measure_periods``, so the changes within it are added. A ratio at or above
    ``max_ratio`` counts as not decaying: a drift of one sign over the last ``window`` periods
    is then unbounded (inf) unless it stays below ``noise * tol`` (bounded by d / noise as if q
    were 1 - noise); changes of both signs are a persistent fluctuation, counted at its size.

    ``amplitudes`` has shape (..., periods) with at least 2 * window + 1 periods; returns shape (...).
    """
    st = settings
    a = np.asarray(amplitudes, dtype=float)
    w = st.window
    last = a[..., -(2 * w + 1):]
    scale = np.maximum(np.abs(last[..., 1:]), 1e-15)
    change = np.abs(np.diff(last, axis=-1)) / scale
    d1 = change[..., :w].max(axis=-1)
    d2 = change[..., w:].max(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        q = np.where(d1 > 0, (d2 / np.where(d1 > 0, d1, 1.0)) ** (1.0 / w), 0.0)
        tail = d2 * q / (1.0 - np.minimum(q, st.max_ratio))
    within = change[..., change.shape[-1] - (st.measure_periods - 1):].sum(axis=-1) if st.measure_periods > 1 else 0.0
    # Not decaying: a drift in one direction is a transient too slow to bound (next to a fold);
    # changes of both signs without decay are a persistent fluctuation (the panels' kinks falling
    # differently from one period to the next), whose size is the measurement's uncertainty.
    signed = np.diff(last, axis=-1)[..., w:]
    drift = np.all(signed > 0, axis=-1) | np.all(signed < 0, axis=-1)
    rest = np.where(q < st.max_ratio, tail + within, np.where(drift, np.inf, d2 + within))
    # A fluctuation that does not decay is bounded as a transient with q = 1 - noise would be.
    return np.where(d2 <= st.noise * st.tol, np.minimum(rest, d2 / st.noise), rest)


def period_extremes(x: np.ndarray, n: int) -> np.ndarray:
    """Largest and smallest value of each whole period of ``x``: shape (..., 2, periods)."""
    x = np.asarray(x)
    periods = x.shape[-1] // n
    blocks = x[..., : periods * n].reshape(*x.shape[:-1], periods, n)
    return np.stack([blocks.max(axis=-1), blocks.min(axis=-1)], axis=-2)


def is_converged(amplitudes: np.ndarray, settings: SteadyState) -> bool:
    """Whether every row's estimated remaining change (:func:`remaining_change`) is below ``tol``.

    ``amplitudes`` has shape (..., periods); every leading row (x1, x2, ...) must pass. This
    bounds the distance to the steady state, not merely the last change: next to a fold, where
    the transient decays by a multiplier close to 1, a small change per period still leaves a
    large error, and the point runs on.
    """
    a = np.asarray(amplitudes)
    if a.shape[-1] < max(settings.min_periods, 2 * settings.window + 1):
        return False
    return bool(np.all(remaining_change(a, settings) < settings.tol))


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
    trace : ndarray, shape (2m, k)
        The state (the coordinates, then their rates) over the measured periods, sampled after each
        step (k = measure_periods x samples per period).
    dt : float
        Sample spacing of ``trace`` [s].
    response : str
        ``period-1`` for a converged point; for one at the cap what it is instead
        (:func:`response_kind`: ``period-2`` ... or ``not periodic``), so that no period-1
        amplitude is reported where the response is not period-1.
    steady : str
        How the point reached its steady state: ``transient`` (time marching from the previous
        point), ``shooting`` (Newton on the engine's period map from the previous points) or
        ``newton`` (Newton on the engine's period map from the exact orbit of the branch the
        sweep follows, see :mod:`vffs_mj.marching.warm`).
    accuracy : str
        ``""`` where not checked; ``fine`` within 0.05 % of the exact orbit; ``refined``
        (``newton`` points) where the point is now the orbit at 2N or 4N steps a period, two
        refinements agreeing; ``coarse`` otherwise (see :func:`vffs_mj.marching.warm.check_accuracy`
        and, for transient and shooting points, :func:`vffs_mj.marching.warm.label_by_exact`).
    accuracy_error : float
        The relative distance of B1, B2 from the exact orbit where checked (else the difference
        from the finest refinement, or NaN).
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
    response: str = "period-1"
    steady: str = "transient"
    accuracy: str = ""
    accuracy_error: float = math.nan
    pair: tuple = (0, 1)
    """The rows of ``trace`` that are x1 and x2."""

    @property
    def samples_per_period(self) -> int:
        """N, the samples of one period of ``trace``."""
        return int(round(2 * math.pi / self.omega / self.dt))


def response_kind(extremes: np.ndarray, tol: float = 1e-3, max_period: int = 4, repeats: int = 3) -> str:
    """What a response is, from the per-period extremes of its last periods (shape (rows, periods)).

    ``period-k`` for the smallest k <= ``max_period`` with which the extremes repeat, to ``tol``
    of their size, over the last ``repeats`` x k periods; ``not periodic`` when none does (a
    quasi-periodic or chaotic response, or one still drifting).
    """
    e = np.asarray(extremes, dtype=float)
    scale = max(float(np.max(np.abs(e[:, -repeats * max_period:]))) if e.size else 0.0, 1e-15)
    for k in range(1, max_period + 1):
        need = repeats * k + k
        if e.shape[1] < need:
            break
        last = e[:, -need:]
        if np.all(np.abs(last[:, k:] - last[:, :-k]) <= tol * scale):
            return f"period-{k}"
    return "not periodic"


def _extreme(y: np.ndarray, sign: float) -> float:
    """Largest value of sign*y, refined by parabolas (:func:`vffs_mj.peaks.refined_max`)."""
    return sign * refined_max(sign * np.asarray(y, dtype=float))


def half_peak_to_peak(x: np.ndarray) -> np.ndarray:
    """Half of (max - min) of each row of ``x``, the extremes refined by parabolas."""
    x = np.atleast_2d(x)
    return np.array([0.5 * (_extreme(row, 1.0) - _extreme(row, -1.0)) for row in x])


def measure(x: np.ndarray, n: int, omega: float, periods: int, converged: bool, settings: SteadyState,
            offset: float = 1.0, orbit: bool = False, pair=(0, 1)) -> PointResult:
    """Amplitudes and first harmonics of x1 and x2 (the rows ``pair`` of the states ``x``) over the last
    ``measure_periods`` of ``x``.

    ``orbit``: ``x`` is one period of a periodic orbit (shooting): it is repeated to
    ``measure_periods`` periods, as the orbit repeats, so that an extreme at the seam of the period
    is refined as it is inside a time-marched record (one period alone leaves the extreme at its
    ends unrefined, up to 1 - cos(pi/N) short: 2e-3 at 48 steps a period).
    """
    if orbit:
        x = np.tile(x[..., -n:], settings.measure_periods)
    tail = x[..., -settings.measure_periods * n:]
    two = tail[list(pair)]
    amp = half_peak_to_peak(two)
    h1, lag = first_harmonic(two, n, offset=offset)
    return PointResult(omega=float(omega), amplitude=amp, h1=h1, lag=lag, converged=converged,
                       periods=periods, steps=periods * n, trace=tail, dt=2 * np.pi / omega / n, pair=tuple(pair))


def march_to_steady(advance, omega, n: int, settings: SteadyState, offset: float = 1.0,
                    stop=None, pair=(0, 1)) -> list[PointResult]:
    """Integrate every lane in chunks of whole periods until it is steady or reaches the cap.

    Parameters
    ----------
    advance : callable
        ``advance(active, periods) -> x``: advances the lanes ``active`` (indices into ``omega``)
        by ``periods`` excitation periods and returns their states after each step, shape
        ``(len(active), 2m, periods * n)`` (the coordinates, then their rates). The integrator keeps
        the states.
    omega : array_like
        Frequency of each lane [rad/s].
    n : int
        Steps (samples) per period, the same for every lane.
    settings : SteadyState
    offset : float
        Position of the samples within their step, see :func:`first_harmonic`.
    stop : threading.Event, optional
        Checked before every chunk: once set, the lanes still running are measured from what
        they have and returned unconverged (a lane without a single period: None).
    pair : (int, int)
        The rows of the states that are x1 and x2, whose amplitudes decide convergence.

    Returns
    -------
    list of PointResult
        One per lane, in the order of ``omega``. A lane drops out of the integration as soon as
        it passes :func:`is_converged`; lanes at ``max_periods`` are returned unconverged.
    """
    st = settings
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    lanes = len(omega)
    keep = st.measure_periods * n
    amps: list[np.ndarray] = [np.empty((4, 0)) for _ in range(lanes)]
    tails: list[np.ndarray | None] = [None] * lanes
    results: list[PointResult | None] = [None] * lanes
    active = np.arange(lanes)
    periods = 0
    rows = list(pair)
    while len(active):
        if stop is not None and stop.is_set():
            for k in active:
                if tails[k] is not None and tails[k].shape[1] >= n:
                    results[k] = measure(tails[k], n, omega[k], periods, False, st, offset=offset, pair=pair)
            break
        chunk = min(st.chunk_periods, st.max_periods - periods)
        x = advance(active, chunk)
        periods += chunk
        still = []
        for j, k in enumerate(active):
            tails[k] = x[j][:, -keep:] if tails[k] is None else np.concatenate([tails[k], x[j]], axis=1)[:, -keep:]
            # Each period's largest and smallest x1 and x2: what the measurement takes its
            # amplitudes from (a drifting offset changes them, not the per-period amplitude).
            amps[k] = np.concatenate([amps[k], period_extremes(x[j][rows], n).reshape(4, -1)], axis=1)
            done = is_converged(amps[k], st)
            if done or periods >= st.max_periods:
                results[k] = measure(tails[k], n, omega[k], periods, done, st, offset=offset, pair=pair)
                if not done:
                    results[k] = dataclasses.replace(results[k], response=response_kind(amps[k]))
            else:
                still.append(k)
        active = np.array(still, dtype=int)
    return results


def sweep_trace(points: list[PointResult], m: int | None = None) -> Trace:
    """The measured periods of each point, in sweep order, on the sweep's own clock: the coordinates
    (the first ``m`` rows of each point's trace; all of them by default, half the rows)."""
    times, omegas, qs = [], [], []
    clock = 0.0
    pair = points[0].pair if points else (0, 1)
    for p in points:
        clock += p.steps * p.dt
        k = p.trace.shape[1]
        times.append(clock - p.dt * np.arange(k - 1, -1, -1))
        omegas.append(np.full(k, p.omega))
        qs.append(p.trace[: (m or p.trace.shape[0] // 2)].T)
    q = np.concatenate(qs) if qs else np.zeros((0, 2))
    return Trace(time=np.concatenate(times) if times else np.zeros(0), omega=np.concatenate(omegas) if omegas
                 else np.zeros(0), q=q, main=pair[0], relative=pair[1])


def point_motion(point: PointResult, screen) -> Motion:
    """The last period of a point as a :class:`~vffs_mj.screens.Motion` of ``screen``: its samples,
    rolled so that the first is at phase 0 (the samples are taken after each step), and the
    accelerations from the equations of motion."""
    n = point.samples_per_period
    m = screen.m
    x = point.trace[:, -n:]
    x = np.concatenate([x[:, -1:], x[:, :-1]], axis=1)  # the last sample (a whole period on) first
    q, v = x[:m].T, x[m:2 * m].T
    t = np.arange(n) * point.dt
    return Motion(omega=point.omega, t=t, q=q, v=v, a=screen.accelerations(point.omega, t, q, v))


def points_to_curve(points: list[PointResult], direction: str, method: str, screen=None) -> Curve:
    """A sweep's points (in sweep order) as a :class:`~vffs_mj.results.Curve` of ``method``; with
    ``screen``, each point's quantities and panel measures from its last period
    (:meth:`vffs_mj.screens.Screen.quantities`)."""

    def col(f):
        return np.array([f(p) for p in points])

    quantities = panels = None
    columns: tuple = ()
    if screen is not None and points:
        columns = screen.columns[2:]
        quantities = np.empty((len(points), len(columns)))
        panels = np.empty((len(points), screen.n_panels, 3))
        for k, (q, pm) in enumerate(screen.measures_of([point_motion(p, screen) for p in points])):
            quantities[k] = [q[c] for c in columns]
            panels[k] = np.column_stack([pm.stretch, pm.peak_force, pm.stretched_fraction]).reshape(-1, 3)
    return Curve(
        method=method,
        direction=direction,
        omega=col(lambda p: p.omega),
        B1=col(lambda p: p.amplitude[0]),
        B2=col(lambda p: p.amplitude[1]),
        beta1=col(lambda p: p.lag[0]),
        beta2=col(lambda p: p.lag[1]),
        B1_h1=col(lambda p: p.h1[0]),
        B2_h1=col(lambda p: p.h1[1]),
        converged=col(lambda p: p.converged),
        periods=col(lambda p: p.periods),
        response=col(lambda p: p.response),
        steady=col(lambda p: p.steady),
        accuracy=col(lambda p: p.accuracy),
        accuracy_error=col(lambda p: p.accuracy_error),
        trace=sweep_trace(points) if points else None,
        quantities=quantities,
        quantity_columns=columns,
        panels=panels,
    )
