"""The steady-state stop test bounds the remaining error, not the last change (issue #10, item 12)."""

import dataclasses

import numpy as np
import pytest

from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoSettings, Stepper
from vffs_mj.marching.steady import SteadyState, is_converged, remaining_change


def test_slow_decay_is_not_converged_while_fast_decay_is():
    st = SteadyState(tol=1e-4, window=3, min_periods=6)
    k = np.arange(40)
    # a_k = 1 + c q^k: the distance to the steady value 1 is c q^k, the last change c q^(k-1) (1 - q).
    slow = 1 + 1e-3 * 0.95 ** k  # change 5e-5 per period at k ~ 20, distance still 4e-4
    kk = 20
    change = abs(slow[kk] - slow[kk - 1])
    assert change < st.tol and (slow[kk] - 1) > 3 * st.tol
    assert not is_converged(np.vstack([slow[: kk + 1]] * 2), st)
    est = remaining_change(slow[: kk + 1], st)
    # The estimate is the tail c q^k (plus the changes inside the measured periods), within 20 %.
    within = abs(slow[kk] - slow[kk - 2])
    assert est == pytest.approx((slow[kk] - 1) + within, rel=0.2)
    fast = 1 + 1e-2 * 0.3 ** k
    assert is_converged(np.vstack([fast[:12]] * 2), st)


def test_a_drift_that_does_not_decay_is_never_converged_but_a_small_fluctuation_is():
    st = SteadyState(tol=1e-4)
    k = np.arange(20)
    drift = 1 + 1e-3 * 0.995 ** k  # changes 5e-6 a period, all of one sign, still 1e-3 to go
    assert not is_converged(np.vstack([drift] * 2), st)
    settled = 1 + 1e-14 * np.cos(k * 2.0)  # round-off of a settled point
    assert is_converged(np.vstack([settled] * 2), st)
    # The panels' kinks make some points fluctuate from period to period without decaying: a
    # fluctuation of both signs counts at its size (changes plus the ones inside the measurement).
    small = 1 + 5e-6 * np.cos(k * 2.0)
    assert is_converged(np.vstack([small] * 2), st)
    large = 1 + 5e-5 * np.cos(k * 2.0)
    assert not is_converged(np.vstack([large] * 2), st)


STRONG = {"panels.slack": 0.03, "panels.k3": 5e6}  # Fig. 9, strong case


def test_next_to_the_fold_the_stepped_points_are_within_tol_of_the_steady_state(paper):
    # The strong case's upper branch, started from the analytic upper branch at 116 rad/s and
    # stepped up to 121 rad/s, next to the fold (~121.3 rad/s) where the transient's multiplier
    # approaches 1; each point is continued from its final state for hundreds of periods with
    # tol = 1e-12 as the reference. With the former test (three changes below 1e-4) stepped
    # points here were 1.2-1.9e-4 off; now the measured error is below 1.3e-5 (margin 7
    # against the promise tol = 1e-4).
    from vffs_mj.marching.newmark import branch_states

    params = paper.replace(**STRONG)
    settings = MujocoSettings()
    screen = build(params)
    stepper = Stepper(screen, settings)
    tight = Stepper(screen, dataclasses.replace(settings, steady=SteadyState(tol=1e-12, max_periods=1500)))
    state = stepper.rest_state()
    upper = branch_states(params, 116.0)[-1]
    state[stepper.iq], state[stepper.iv] = upper[:2], upper[2:]
    worst = 0.0
    for w in np.arange(116.0, 121.1, 0.5):
        r, state = stepper.steady_point(state, float(w))
        ref, _ = tight.steady_point(state, float(w))
        assert r.converged and ref.converged
        worst = max(worst, float(np.max(np.abs(r.amplitude / ref.amplitude - 1))))
    assert r.amplitude[1] > 0.04  # still on the upper branch at 121 rad/s (B2 = 41 mm)
    assert worst < settings.steady.tol
