"""The panel's acceleration as an accelerometer channel gives it: a band limit, then statistics over the record.

The chain's node moves at the simulation's step rate (20 kHz at 50 us), and its second difference
holds every mode of the chain up to that rate. A real channel does not: its anti-aliasing low-pass
stops it below half the sampling rate, and the numbers a designer compares (peak g on a panel)
depend on that bandwidth. :func:`channel` applies one (a causal Butterworth low-pass of
:data:`FILTER_ORDER`, as an analogue anti-aliasing filter acts, run over the whole simulation so
that its start-up is spent in the discarded transient), then samples at the record's rate.

In the mixed regime the panel is chaotic (Section II.B; ``analysis/panel_chaos.py``): one period's
peak is one draw. :func:`statistics` gives what a record means: the rms, the median and 95th
percentile of the per-period peaks, the largest peak, and the 95 % confidence interval of each
(batch means for the rms, the binomial order-statistic interval for the percentiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError
from ..physics import G
from .spectral import FS_HZ

__all__ = ["DEFAULT_BANDWIDTH_HZ", "BANDWIDTHS_HZ", "FILTER_ORDER", "SUMMARY_COLUMNS", "AccelerationStats",
           "check_bandwidth", "channel", "statistics"]

DEFAULT_BANDWIDTH_HZ = 900.0
"""The channel's bandwidth [Hz]: 0.45 of the 2000 Hz sampling of the paper's panel records (Section
II), the alias-free passband of a delta-sigma acquisition module sampling at that rate (0.45 fs, as
in NI's 9234 data sheet)."""

BANDWIDTHS_HZ = (100.0, 300.0, DEFAULT_BANDWIDTH_HZ)
"""The bandwidths of ``panel_operating_summary.csv``: the band a designer's frame accelerometers
cover (the first harmonics of a 15 Hz drive), a wider one, and the default."""

FILTER_ORDER = 4
"""Order of the Butterworth low-pass (-80 dB per decade beyond the bandwidth)."""

BATCHES = 8
"""Blocks of whole periods whose rms values give the rms's confidence interval."""

SUMMARY_COLUMNS = ("bandwidth_hz", "mid_acc_rms_g", "mid_acc_p50_g", "mid_acc_p95_g", "mid_acc_max_g",
                   "mid_acc_rms_ci_g", "mid_acc_p50_ci_g", "mid_acc_p95_ci_g", "periods", "record_s")
"""Columns of ``panel_operating_summary.csv``, one row per bandwidth: the mid-span acceleration's rms,
the median, 95th percentile and largest of its per-period peaks [g], the half-width of each
statistic's 95 % confidence interval [g], the number of whole periods and the record's length [s]."""


def check_bandwidth(bandwidth_hz, fs_hz: float = FS_HZ) -> float:
    """``bandwidth_hz`` as a float, if it is a finite number > 0 up to the sampling's Nyquist frequency.

    Raises
    ------
    ParamError
        One line naming the value and the allowed range.
    """
    nyquist = 0.5 * fs_hz
    ok = not isinstance(bandwidth_hz, bool) and isinstance(bandwidth_hz, (int, float, np.floating))
    if not ok or not (math.isfinite(bandwidth_hz) and 0.0 < bandwidth_hz <= nyquist):
        raise ParamError(f"bandwidth {bandwidth_hz!r} Hz: must be in (0, {nyquist:g}] Hz, the Nyquist frequency "
                         f"of the {fs_hz:g} Hz sampling", "bandwidth_hz")
    return float(bandwidth_hz)


def channel(acc: np.ndarray, dt: float, bandwidth_hz: float | None, every: int, start: int,
            count: int, fs_hz: float = FS_HZ) -> np.ndarray:
    """Band-limit an acceleration simulated at every step and sample it as a channel would.

    Parameters
    ----------
    acc : ndarray (n, ...)
        The acceleration at every step from the simulation's start [m/s^2].
    dt : float
        The time step [s].
    bandwidth_hz : float or None
        The low-pass's corner [Hz], at most fs_hz / 2; None samples without a filter (the chain's
        whole content, aliased).
    every : int
        Steps per sample.
    start, count : int
        The first sample kept (in samples from the start) and how many.
    fs_hz : float
        The sampling rate [Hz].

    Returns
    -------
    ndarray (count, ...)
        The channel at the kept samples [m/s^2].
    """
    from scipy import signal

    acc = np.asarray(acc, dtype=float)
    if bandwidth_hz is not None:
        check_bandwidth(bandwidth_hz, fs_hz)
        sos = signal.butter(FILTER_ORDER, bandwidth_hz, "lowpass", fs=1.0 / dt, output="sos")
        acc = signal.sosfilt(sos, acc, axis=0)
    idx = (start + np.arange(count)) * every
    return acc[np.minimum(idx, len(acc) - 1)]


@dataclass(frozen=True)
class AccelerationStats:
    """Statistics of an acceleration's magnitude over a record of whole periods.

    Made by :func:`statistics`; each parameter is kept as the attribute of the same name, all in g.

    Parameters
    ----------
    bandwidth_hz : float
        The channel's bandwidth [Hz] (nan: not filtered).
    rms, p50, p95, max : float
        The rms of the record; the median, 95th percentile and largest of the per-period peaks [g].
    rms_ci, p50_ci, p95_ci : float
        Half-widths of their 95 % confidence intervals [g].
    periods : int
        Whole periods in the record.
    record_s : float
        Their length [s].
    """

    bandwidth_hz: float
    rms: float
    p50: float
    p95: float
    max: float
    rms_ci: float
    p50_ci: float
    p95_ci: float
    periods: int
    record_s: float

    def row(self) -> dict:
        """The row of ``panel_operating_summary.csv`` (:data:`SUMMARY_COLUMNS`)."""
        values = (self.bandwidth_hz, self.rms, self.p50, self.p95, self.max, self.rms_ci, self.p50_ci, self.p95_ci)
        row = {c: f"{v:.6g}" for c, v in zip(SUMMARY_COLUMNS, values)}
        row.update(periods=str(self.periods), record_s=f"{self.record_s:.6g}")
        return row

    def line(self) -> str:
        """One line of text: the statistics with their 95 % intervals."""
        bw = "unfiltered" if math.isnan(self.bandwidth_hz) else f"{self.bandwidth_hz:g} Hz"
        return (f"{bw:>10}: rms {self.rms:.1f} +- {self.rms_ci:.1f} g, per-period peak median {self.p50:.1f} "
                f"+- {self.p50_ci:.1f} g, 95 % {self.p95:.1f} +- {self.p95_ci:.1f} g, largest {self.max:.1f} g "
                f"({self.periods} periods, {self.record_s:.2f} s)")


def _quantile_ci(sorted_peaks: np.ndarray, q: float) -> float:
    """Half-width of the distribution-free 95 % interval of the q-quantile: the order statistics at
    n q -+ 1.96 sqrt(n q (1 - q))."""
    n = len(sorted_peaks)
    half = 1.96 * math.sqrt(n * q * (1.0 - q))
    lo = int(np.clip(math.floor(n * q - half), 0, n - 1))
    hi = int(np.clip(math.ceil(n * q + half), 0, n - 1))
    return 0.5 * float(sorted_peaks[hi] - sorted_peaks[lo])


def statistics(acc: np.ndarray, fs_hz: float, freq_hz: float, bandwidth_hz: float = math.nan) -> AccelerationStats:
    """The rms and the per-period peak statistics of an acceleration's magnitude, in g.

    Parameters
    ----------
    acc : ndarray (n,) or (n, k)
        The channel's samples [m/s^2]; a vector per sample is taken by its magnitude.
    fs_hz : float
        Its sampling rate [Hz].
    freq_hz : float
        The drive's frequency [Hz]: the record is cut into whole periods of 1 / freq_hz.
    bandwidth_hz : float
        Recorded with the statistics [Hz].

    Returns
    -------
    AccelerationStats

    Raises
    ------
    ParamError
        For a record shorter than :data:`BATCHES` periods.
    """
    a = np.asarray(acc, dtype=float)
    mag = np.linalg.norm(a, axis=1) if a.ndim == 2 else np.abs(a)
    mag = mag / G
    per = fs_hz / freq_hz  # samples per period (not an integer)
    periods = int(math.floor(len(mag) / per))
    if periods < BATCHES:
        raise ParamError(f"a record of {len(mag) / fs_hz:g} s holds {periods} periods of {freq_hz:g} Hz: "
                         f"the statistics need at least {BATCHES}")
    edges = np.round(np.arange(periods + 1) * per).astype(int)
    peaks = np.maximum.reduceat(mag[:edges[-1]], edges[:-1])
    whole = mag[:edges[-1]]
    rms = float(np.sqrt(np.mean(whole ** 2)))
    blocks = np.array_split(np.arange(periods), BATCHES)
    ms = np.array([np.mean(mag[edges[b[0]]:edges[b[-1] + 1]] ** 2) for b in blocks])
    # the rms of each block; the interval of their mean by Student's t with BATCHES - 1 degrees of freedom
    block_rms = np.sqrt(ms)
    from scipy import stats

    t = float(stats.t.ppf(0.975, BATCHES - 1))
    rms_ci = t * float(np.std(block_rms, ddof=1)) / math.sqrt(BATCHES)
    s = np.sort(peaks)
    return AccelerationStats(bandwidth_hz=float(bandwidth_hz), rms=rms, p50=float(np.percentile(peaks, 50)),
                             p95=float(np.percentile(peaks, 95)), max=float(s[-1]), rms_ci=rms_ci,
                             p50_ci=_quantile_ci(s, 0.5), p95_ci=_quantile_ci(s, 0.95), periods=periods,
                             record_s=float(edges[-1] / fs_hz))
