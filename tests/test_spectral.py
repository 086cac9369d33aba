"""Welch PSD with the paper's settings against closed forms (docs/equations.md, Section II)."""

import numpy as np
import pytest

from vffs_mj.panel import spectral

FS = 2000.0


def _t(n=20480):
    return np.arange(n) / FS


def test_enbw_of_hamming():
    # Hamming window: ENBW = 1.36 bins of fs/N (Harris 1978, Table 1); 1.363 x 2000/4096 = 0.666 Hz
    assert spectral.enbw_hz() == pytest.approx(1.3628 * FS / 4096, rel=1e-3)


def test_sinusoid_at_bin_centre():
    # closed form (docs/equations.md): a sinusoid of amplitude F peaks at F^2 / (2 ENBW)
    f = 50 * FS / spectral.NFFT  # exactly on a bin
    sp = spectral.welch_psd(700.0 * np.sin(2 * np.pi * f * _t()))
    peak = spectral.harmonic_psd(sp, f, orders=(1,), halfwidth_bins=0)[0]
    assert peak == pytest.approx(700.0**2 / (2 * spectral.enbw_hz()), rel=1e-3)


def test_sinusoid_at_12_hz_and_harmonics():
    # k x 12 Hz lies 0.15, 0.3, 0.45 bins off the grid of 2000/8192 Hz: the Hamming window's
    # scalloping loss (a quarter bin of the 4096-sample window at most) keeps every value within
    # 8 % below the closed form and never above it
    x = 700 * np.sin(2 * np.pi * 12 * _t()) + 70 * np.sin(2 * np.pi * 24 * _t()) + 7 * np.cos(2 * np.pi * 36 * _t())
    p = spectral.harmonic_psd(spectral.welch_psd(x), 12.0)
    closed = np.array([700.0, 70.0, 7.0]) ** 2 / (2 * spectral.enbw_hz())
    assert np.all(p <= closed * 1.001) and np.all(p >= closed * 0.92)


def test_parseval():
    # the integral of the one-sided density is the variance of a zero-mean signal
    rng = np.random.default_rng(1)
    x = rng.normal(0, 3.0, 40960)
    sp = spectral.welch_psd(x)
    assert np.sum(sp.psd) * sp.resolution_hz == pytest.approx(9.0, rel=0.05)


def test_settings():
    sp = spectral.welch_psd(np.ones(4096))
    assert sp.freq_hz.size == 8192 // 2 + 1 and sp.resolution_hz == pytest.approx(FS / 8192)
    assert np.allclose(sp.psd, 0)  # the mean is removed per window


def test_too_short():
    with pytest.raises(ValueError):
        spectral.welch_psd(np.zeros(4095))
