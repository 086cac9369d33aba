"""Steady-state helpers against closed forms."""

import numpy as np
import pytest

from vffs_mj.marching.steady import SteadyState, first_harmonic, half_peak_to_peak, is_converged, period_amplitudes


@pytest.mark.parametrize("n", [16, 64, 257])
def test_first_harmonic_of_a_sinusoid(n):
    A, lag = 0.0123, 2.1
    j = np.arange(3 * n)
    x = A * np.sin(2 * np.pi * (j + 1) / n - lag) + 0.3 * A * np.sin(2 * 2 * np.pi * (j + 1) / n)
    amp, got = first_harmonic(x, n)
    assert amp == pytest.approx(A, rel=1e-12)
    assert np.cos(got - lag) == pytest.approx(1.0, abs=1e-12)


def test_half_peak_to_peak_is_refined_between_samples():
    # 16 samples a period with the crest between two samples: plain max falls short by up to
    # 1 - cos(pi/16) = 1.9 %; the parabola recovers the amplitude to ~1e-4.
    n, A = 16, 2.0
    t = (np.arange(4 * n) + 0.5) / n
    x = A * np.sin(2 * np.pi * t + 0.3)
    assert abs(0.5 * (x.max() - x.min()) / A - 1) > 1e-3
    assert half_peak_to_peak(x)[0] == pytest.approx(A, rel=3e-4)


def test_convergence_test():
    st = SteadyState(tol=1e-3, window=3, min_periods=6)
    grow = 1 - 0.5 ** np.arange(1, 20)  # changes halve every period
    amps = np.vstack([grow, grow])
    assert not is_converged(amps[:, :5], st)
    # The change between periods k-1 and k is 0.5^k / (1 - 0.5^k): below 1e-3 from k = 10 on.
    assert not is_converged(amps[:, :11], st)
    assert is_converged(amps[:, :13], st)
    assert period_amplitudes(np.sin(2 * np.pi * np.arange(40) / 8), 8).shape == (5,)
