"""Parabola-refined extremes (vffs_mj.peaks): the one copy behind every amplitude and operating peak."""

import numpy as np
import pytest

from vffs_mj.exact.operating import peak
from vffs_mj.peaks import refined_max


@pytest.mark.parametrize("n", [32, 64, 512])
def test_a_sampled_cosine_peak_to_the_fourth_order(n):
    # cos sampled n times a period, at 50 random phases: the largest sample misses 1 by up to
    # 1 - cos(pi/n); the parabola through it and its neighbours by O((pi/n)^4) (measured largest:
    # 0.357-0.369 (pi/n)^4 for n = 32, 64, 512; the bound below is 0.5 (pi/n)^4).
    rng = np.random.default_rng(0)
    worst_raw = worst = 0.0
    for phase in rng.uniform(0, 2 * np.pi, 50):
        y = np.cos(2 * np.pi * np.arange(n) / n + phase)
        worst_raw = max(worst_raw, 1 - y.max())
        worst = max(worst, abs(refined_max(y, periodic=True) - 1))
    assert worst < 0.5 * (np.pi / n) ** 4
    assert worst_raw > 100 * worst  # the refinement matters


def test_a_peak_at_the_seam_of_a_periodic_record_is_refined():
    n = 64
    theta = 2 * np.pi * (np.arange(n) + 0.3) / n  # the largest sample is the first one
    y = np.cos(theta)
    assert refined_max(y, periodic=True) == pytest.approx(1.0, abs=1e-6)
    assert refined_max(y, periodic=False) == y.max()  # not periodic: an end sample is not refined


def test_two_nearly_equal_humps_give_the_true_maximum_whichever_sample_is_largest():
    # y = cos(2 theta) + 1e-4 cos(theta): two humps a period, 1 + 1e-4 at 0 and 1 - 1e-4 at pi,
    # closer than the sampling error at 127 samples (up to 1 - cos(2 pi / 127) = 1.2e-3; an odd count puts
    # the two humps at different offsets from the grid), so the largest
    # sample sits on either hump as the samples shift. Refining only the largest sample then
    # returns the lower hump's 1 - 1e-4 for some shifts; refining every local maximum gives the
    # true 1 + 1e-4 to the parabola's error (0.37 (2 pi / 127)^4 = 2e-6): tolerance 2e-5.
    n = 127
    true = 1 + 1e-4
    hits_lower = 0
    for shift in np.linspace(0, 1, 21):
        theta = 2 * np.pi * (np.arange(n) + shift) / n
        y = np.cos(2 * theta) + 1e-4 * np.cos(theta)
        hits_lower += abs(theta[np.argmax(y)] % (2 * np.pi) - np.pi) < 0.5
        assert refined_max(y, periodic=True) == pytest.approx(true, abs=2e-5), shift
        assert peak(y) == pytest.approx(true, abs=2e-5), shift
    assert hits_lower > 0  # the case the test is about does occur


def test_the_candidates_path_refines_as_every_sample_does():
    # refined_maxima refines every sample of a small array and only the candidates of a large one
    # (those within a quarter of the row's largest step of its maximum: no other sample can refine
    # above it). Rows of a large array, refined one at a time (the dense path), give the same
    # values: two humps, kinks, noise, one-sided and periodic ends. Measured: identical (0.0).
    from vffs_mj.peaks import refined_maxima

    rng = np.random.default_rng(3)
    t = np.arange(2048) / 2048 * 2 * np.pi
    Z = np.array([np.sin(t * k + rng.normal()) + 0.97 * np.sin(2 * t + 1) + 1e-3 * rng.normal(size=t.size) * (k % 2)
                  + np.minimum(np.sin(3 * t), 0.8) * (k % 3 == 0) for k in range(1, 13)])
    for periodic in (False, True):
        whole = refined_maxima(Z, periodic)
        rows = np.array([refined_maxima(z[None, :], periodic)[0] for z in Z])
        np.testing.assert_array_equal(whole, rows)
        assert np.all(whole >= Z.max(axis=1))
