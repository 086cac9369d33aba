"""Power spectra of panel forces: Welch's method with the paper's settings, harmonic peaks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "FS_HZ",
    "NPERSEG",
    "NOVERLAP",
    "NFFT",
    "Spectrum",
    "welch_psd",
    "enbw_hz",
    "sinusoid_peak_psd",
    "harmonic_psd",
    "segment_psds",
    "HarmonicStats",
    "harmonic_stats",
]

FS_HZ = 2000.0
"""Sampling frequency of the force signal [Hz] (Section II)."""
NPERSEG = 4096
"""Hamming window length N = 2^12 [samples] (Section II)."""
NOVERLAP = 2048
"""50 % overlap of the windows [samples] (Section II)."""
NFFT = 8192
"""Number of points of the discrete Fourier transform (Section II)."""


@dataclass(frozen=True)
class Spectrum:
    """One-sided power spectral density.

    Parameters
    ----------
    freq_hz : ndarray
        Frequencies of the bins [Hz].
    psd : ndarray
        Power spectral density of the force [N^2/Hz].
    """

    freq_hz: np.ndarray
    psd: np.ndarray

    @property
    def resolution_hz(self) -> float:
        """Bin spacing fs / nfft [Hz]."""
        return float(self.freq_hz[1] - self.freq_hz[0])


def _samples(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.size < NPERSEG:
        raise ValueError(f"{x.size} samples are fewer than one Welch window of {NPERSEG}")
    return x


def welch_psd(x, fs_hz: float = FS_HZ) -> Spectrum:
    """Welch PSD with the paper's settings (Section II).

    Parameters
    ----------
    x : array_like
        Force samples [N]; at least :data:`NPERSEG` of them.
    fs_hz : float
        Sampling frequency [Hz].

    Returns
    -------
    Spectrum
        One-sided density in N^2/Hz: Hamming window of 4096 samples, 50 % overlap, nfft = 8192,
        mean removed per segment (scipy's default ``detrend='constant'``).

    Raises
    ------
    ValueError
        If there are fewer than :data:`NPERSEG` samples.
    """
    from scipy import signal as sps  # imported on use: the command line starts without scipy

    x = _samples(x)
    f, p = sps.welch(
        x, fs=fs_hz, window="hamming", nperseg=NPERSEG, noverlap=NOVERLAP, nfft=NFFT,
        scaling="density", return_onesided=True,
    )
    return Spectrum(freq_hz=f, psd=p)


def enbw_hz(fs_hz: float = FS_HZ, nperseg: int = NPERSEG) -> float:
    """Equivalent noise bandwidth fs sum(w^2) / (sum w)^2 of the periodic Hamming window [Hz].

    About 1.363 fs / N = 0.666 Hz for the paper's settings.
    """
    from scipy import signal as sps  # imported on use: the command line starts without scipy

    w = sps.get_window("hamming", nperseg)
    return float(fs_hz * np.sum(w**2) / np.sum(w) ** 2)


def sinusoid_peak_psd(amplitude, fs_hz: float = FS_HZ, nperseg: int = NPERSEG):
    """Peak of the one-sided Welch PSD of a sinusoid of ``amplitude`` at a bin centre [N^2/Hz].

    Parameters
    ----------
    amplitude : float or array_like
        Amplitude F of the sinusoid [N].
    fs_hz : float
        Sampling frequency [Hz] (Section II: 2000 Hz).
    nperseg : int
        Length of the Hamming window [samples] (Section II: 4096).

    Returns
    -------
    float or ndarray
        F^2 / (2 ENBW): the power F^2/2 spread over the equivalent noise bandwidth.

    Notes
    -----
    From the density scaling S = 2 ``|sum w x e^{-i w t}|^2`` / (fs sum w^2); for x = F cos at a bin
    centre the sum is F sum(w) / 2, hence S = F^2 (sum w)^2 / (2 fs sum w^2) = F^2 / (2 ENBW).
    Off a bin centre the value is lower (scalloping): by up to about 8 % half-way between two bins
    of nfft = 8192 (a quarter bin of the 4096-sample window); 12 Hz, 0.15 bins off, loses 1 %.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> peak = vf.panel.sinusoid_peak_psd(697.0)  # about 3.65e5 N^2/Hz, the paper's peak at 12 Hz
    """
    return np.asarray(amplitude, dtype=float) ** 2 / (2.0 * enbw_hz(fs_hz, nperseg))


def harmonic_psd(spectrum: Spectrum, f0_hz: float, orders=(1, 2, 3), halfwidth_bins: int = 1):
    """PSD at the harmonics k f0 of the fundamental [N^2/Hz].

    Parameters
    ----------
    spectrum : Spectrum
        The PSD.
    f0_hz : float
        Fundamental frequency [Hz].
    orders : sequence of int
        Harmonic orders k.
    halfwidth_bins : int
        The value is the maximum over the bins within this many bins of the bin nearest to
        k f0; 1 makes the result insensitive to k f0 falling between bins (12 Hz lies at bin
        49.15 of 0.244 Hz), 0 takes the nearest bin only.

    Returns
    -------
    ndarray
        One value per order.
    """
    df = spectrum.resolution_hz
    out = []
    for k in orders:
        i = int(round(k * f0_hz / df))
        lo, hi = max(i - halfwidth_bins, 0), min(i + halfwidth_bins + 1, spectrum.psd.size)
        out.append(float(np.max(spectrum.psd[lo:hi])))
    return np.array(out)


def segment_psds(x, fs_hz: float = FS_HZ) -> Spectrum:
    """The periodogram of every Welch segment (the paper's window, overlap and nfft), unaveraged.

    Parameters
    ----------
    x : array_like
        Force samples [N]; at least :data:`NPERSEG` of them.
    fs_hz : float
        Sampling frequency [Hz].

    Returns
    -------
    Spectrum
        ``psd`` of shape (segments, bins) [N^2/Hz]; its mean over the segments is
        :func:`welch_psd`. The segments start every ``NPERSEG - NOVERLAP`` samples.
    """
    from scipy import signal as sps  # imported on use: the command line starts without scipy

    x = _samples(x)
    f, _, z = sps.spectrogram(
        x, fs=fs_hz, window="hamming", nperseg=NPERSEG, noverlap=NOVERLAP, nfft=NFFT,
        scaling="density", mode="psd", return_onesided=True, detrend="constant",
    )
    return Spectrum(freq_hz=f, psd=z.T)


@dataclass(frozen=True)
class HarmonicStats:
    """The PSD at the harmonics as statistics over the Welch segments of a record.

    A chaotic force (the panel in its mixed and slack regimes) has no single spectrum: each
    segment's periodogram is one realisation. ``welch`` is the PSD of the mean spectrum (the
    paper's Welch estimate), ``mean`` and ``std`` the mean and sample standard deviation of
    each segment's peak at the harmonic, over ``segments`` segments (50 % overlap: about
    ``segments / 2`` independent ones where the force decorrelates within a segment).

    Attributes
    ----------
    welch, mean, std : ndarray
        One value per harmonic order [N^2/Hz].
    segments : int
        Number of Welch segments.
    """

    welch: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    segments: int

    @property
    def relative_spread(self) -> np.ndarray:
        """``std / mean`` per harmonic [-]."""
        return self.std / self.mean

    @property
    def independent(self) -> int:
        """Segments counted as independent: the non-overlapping ones, ``(segments + 1) // 2``.

        Conservative: beside the 50 % overlap, nothing else ties two segments of a chaotic
        record together once it has lost its memory (1.5-3.4 s for the panel, README)."""
        return (self.segments + 1) // 2

    @property
    def sem(self) -> np.ndarray:
        """Standard error of ``mean``: ``std / sqrt(independent)`` [N^2/Hz]."""
        return self.std / np.sqrt(self.independent)


def harmonic_stats(x, f0_hz: float, orders=(1, 2, 3), fs_hz: float = FS_HZ) -> HarmonicStats:
    """Each harmonic's PSD peak per Welch segment, and the Welch (mean-spectrum) value.

    Parameters
    ----------
    x : array_like
        Force samples [N]; at least :data:`NPERSEG` of them.
    f0_hz : float
        Fundamental frequency [Hz].
    orders : sequence of int
        Harmonic orders k.
    fs_hz : float
        Sampling frequency [Hz].

    Returns
    -------
    HarmonicStats
        The peaks are taken as in :func:`harmonic_psd` (the largest bin within one bin of k f0).
    """
    seg = segment_psds(x, fs_hz)
    per = np.array([harmonic_psd(Spectrum(seg.freq_hz, p), f0_hz, orders) for p in seg.psd])
    welch = harmonic_psd(Spectrum(seg.freq_hz, seg.psd.mean(axis=0)), f0_hz, orders)
    n = per.shape[0]
    std = per.std(axis=0, ddof=1) if n > 1 else np.full(len(orders), np.nan)
    return HarmonicStats(welch=welch, mean=per.mean(axis=0), std=std, segments=n)
