"""Newmark-beta against scipy, against eq. (13), against the MuJoCo method, and on both branches."""

import numpy as np
import pytest

from vffs_mj.analytic import linear_response
from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoSettings, Stepper
from vffs_mj.analytic import solve_at_frequency
from vffs_mj.marching.newmark import branch_states, harmonic_state, newmark_steady, newmark_sweep
from vffs_mj.marching.reference import scipy_steady

from data.paper import FIG9_K3_STRONG, FIG9_SLACK_M

FREQS = [60.0, 85.0, 105.0, 114.0]


@pytest.fixture(scope="module")
def paper_newmark():
    from vffs_mj.params import PRESETS

    res, _ = newmark_steady(PRESETS["paper"], FREQS)
    return res


@pytest.mark.parametrize("k", range(len(FREQS)))
def test_newmark_matches_scipy_and_engine(paper, paper_newmark, k):
    # Measured: Newmark within 7.0e-4 of scipy DOP853 (rtol 1e-10), and within 6.3e-4 of the
    # MuJoCo method; tolerance 1.5e-3 for both (2x).
    w = FREQS[k]
    nm = paper_newmark[k]
    assert nm.converged
    B1, B2 = scipy_steady(paper, w)
    assert nm.amplitude[0] == pytest.approx(B1, rel=1.5e-3)
    assert nm.amplitude[1] == pytest.approx(B2, rel=1.5e-3)
    stepper = Stepper(build(paper), MujocoSettings())
    eng, _ = stepper.steady_point(stepper.rest_state(), w)
    np.testing.assert_allclose(nm.amplitude, eng.amplitude, rtol=1.5e-3)


def test_newmark_linear_case_matches_eq13(paper):
    # Measured on this grid: amplitudes within 9.0e-4 (the trapezoidal rule's frequency warping,
    # (w dt)^2 / 12 = 5e-5, amplified near the resonances), phases within 1.0e-3 rad.
    # Tolerances 2e-3 and 3e-3 rad.
    params = paper.replace(**{"panels.count": 0})
    w = np.linspace(5, 150, 30)
    c = newmark_sweep(params, w, ("up",))[0]
    exact = linear_response(w, params)
    np.testing.assert_allclose(c.B2, exact.B2, rtol=2e-3)
    np.testing.assert_allclose(c.B1, exact.B1, rtol=2e-3)
    np.testing.assert_allclose(c.B2_h1, exact.B2, rtol=2e-3)
    for got, want in ((c.beta1, exact.beta1), (c.beta2, exact.beta2)):
        assert np.max(np.abs(np.angle(np.exp(1j * (got - want))))) < 3e-3


def _engine_from(params, state4, omega):
    stepper = Stepper(build(params), MujocoSettings())
    s = stepper.rest_state()
    s[stepper.iq] = state4[:2]
    s[stepper.iv] = state4[2:]
    return stepper.steady_point(s, omega)[0]


def test_both_branches_of_the_strong_case(paper):
    # Fig. 9(b): e = 30 mm, k3 = 5e6 N/m; at 115 rad/s the curve has three branches. Start each
    # method on the lower and on the upper branch (analytic harmonic states) and compare.
    # Measured: Newmark within 4.3e-4 of scipy, MuJoCo within 1.1e-3 (the upper branch, whose
    # transient decays slowest); tolerance 2.5e-3.
    params = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})
    w = 115.0
    # the analytic (equivalent-linearization) harmonic states, not the exact orbits that
    # branch_states gives: each method must itself converge from a state off its orbit
    sol = solve_at_frequency([w], params)
    ok = np.isfinite(sol.B2[0])
    states = harmonic_state(w, sol.B1[0][ok], sol.B2[0][ok], sol.beta1[0][ok], sol.beta2[0][ok])
    assert len(states) == 3
    lower, upper = states[0], states[2]
    exact = branch_states(params, w)  # the stable exact orbits: the lower and the upper branch
    assert len(exact) == 2
    nm, _ = newmark_steady(params, [w, w], np.stack([lower, upper]))
    assert all(r.converged for r in nm)
    ref_lower = scipy_steady(params, w, y0=lower)
    ref_upper = scipy_steady(params, w, y0=upper)
    assert ref_upper[1] > 1.3 * ref_lower[1]  # two distinct steady states
    np.testing.assert_allclose(nm[0].amplitude, ref_lower, rtol=2.5e-3)
    np.testing.assert_allclose(nm[1].amplitude, ref_upper, rtol=2.5e-3)
    np.testing.assert_allclose(_engine_from(params, lower, w).amplitude, ref_lower, rtol=2.5e-3)
    np.testing.assert_allclose(_engine_from(params, upper, w).amplitude, ref_upper, rtol=2.5e-3)
    on_orbit, _ = newmark_steady(params, [w, w], exact)  # started on the branches' exact orbits
    np.testing.assert_allclose(on_orbit[0].amplitude, ref_lower, rtol=2.5e-3)
    np.testing.assert_allclose(on_orbit[1].amplitude, ref_upper, rtol=2.5e-3)


def test_shooting_sweep_shoots_and_agrees_with_the_transient_sweep(paper):
    # Issue #19 item 6: a Newmark shooting sweep that never shot (time marching at every point)
    # passed every test, since it then equals the transient sweep. Measured on the strong case
    # over 105-128 rad/s (1 rad/s steps, both folds crossed): the same jumps, B2 within 4.3e-5
    # of the transient sweep (the transient's own stop-test error; tolerance 5e-4), and 355-398
    # periods against 960-963 (0.39-0.41 of them; required: below 0.6).
    strong = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})
    grid = np.arange(105.0, 128.01, 1.0)
    transient = newmark_sweep(strong, grid, steady="transient")
    shooting = newmark_sweep(strong, grid, steady="shooting")
    for a, b in zip(transient, shooting):
        assert a.direction == b.direction
        ja, jb = int(np.argmax(np.abs(np.diff(a.B2)))), int(np.argmax(np.abs(np.diff(b.B2))))
        assert a.omega[ja] == b.omega[jb]
        np.testing.assert_allclose(b.B2, a.B2, rtol=5e-4)
        assert np.all(b.converged)
        assert np.sum(b.periods) < 0.6 * np.sum(a.periods), (np.sum(b.periods), np.sum(a.periods))


def test_shooting_never_calls_an_unstable_orbit_stable_on_a_carried_monodromy(paper):
    # Issue #19 item 6: trusting the secant monodromy up to |mu| = 1.5 (SECANT_TRUST) survived
    # the suite. A point flagged stable must be stable. Here the secant carried from the last
    # point says "stable" (every multiplier scaled into |mu| = 0.97) at an orbit of the middle,
    # unstable branch of the strong case's S-curve. shoot_orbit must then compute the
    # difference-quotient monodromy and refuse the orbit. With SECANT_TRUST = 1.5 it accepted it
    # with |mu| = 0.97 (measured; the orbit's own multiplier is 1.061).
    from vffs_mj.exact.continuation import continue_frequency
    from vffs_mj.exact.periodic import newton
    from vffs_mj.marching.newmark import NewmarkPeriodMap
    from vffs_mj.marching.shooting import shoot_orbit

    strong = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})
    curve = continue_frequency(strong, 100.0, 130.0)
    upper = max(curve.events("fold"), key=lambda b: b.omega)
    # the first orbit past the upper fold whose exact multiplier (closed-form monodromy) is
    # clearly outside the unit circle
    i = next(k for k in range(upper.index + 1, len(curve.omega)) if curve.max_multiplier[k] > 1.02)
    pmap = NewmarkPeriodMap(strong, float(curve.omega[i]), 256)
    y, *_ = newton(pmap, curve.state0[i], tol=1e-10, max_iter=10)
    _, J = pmap.shoot(y)
    mu = float(np.abs(np.linalg.eigvals(J)).max())
    assert mu > 1.02  # the Newmark orbit is as unstable as the exact one
    assert shoot_orbit(pmap, y, J * (0.97 / mu), fresh=False) is None
    # ... while a stable orbit before the fold is found from its own carried monodromy
    j = upper.index - 3
    assert curve.stable[j]
    stable_map = NewmarkPeriodMap(strong, float(curve.omega[j]), 256)
    y, *_ = newton(stable_map, curve.state0[j], tol=1e-10, max_iter=10)
    _, J = stable_map.shoot(y)
    assert shoot_orbit(stable_map, y, J, fresh=False) is not None
