"""The MuJoCo method against eq. (13), against an independent scipy integration, and on both branches."""

import numpy as np
import pytest

from vffs_mj.analytic import amplitude_curve, linear_response, solve_at_frequency
from vffs_mj.errors import SimulationError
from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoSettings, Stepper, mujoco_sweep
from vffs_mj.marching.reference import scipy_steady

from data.paper import FIG9_K3_STRONG, FIG9_SLACK_M

GRID = np.linspace(2.0, 150.0, 75)


def _phase_error(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


@pytest.fixture(scope="module")
def linear_sweeps():
    from vffs_mj.params import PRESETS

    params = PRESETS["paper"].replace(**{"panels.count": 0})
    return params, mujoco_sweep(params, GRID, ("up", "down"))


def test_linear_case_amplitudes_match_eq13(linear_sweeps):
    # count = 0: the model is linear and eq. (13) is its exact steady state. Measured on this grid:
    # first harmonics within 5.7e-5; half peak-to-peak within 9.9e-4 (the down-sweep's B1, whose
    # sampled extremes carry the most error). Tolerances: 2.5e-4 on the first harmonic (4x) and
    # 1.5e-3 on half peak-to-peak (1.5x). Dropping the exciter's held-control correction (mid-step sample and sinc
    # factor) moves the first harmonics to 7.6e-4.
    params, curves = linear_sweeps
    exact = linear_response(GRID, params)
    for c in curves:
        order = np.argsort(c.omega)
        assert c.converged.all()
        np.testing.assert_allclose(c.B1_h1[order], exact.B1, rtol=2.5e-4)
        np.testing.assert_allclose(c.B2_h1[order], exact.B2, rtol=2.5e-4)
        np.testing.assert_allclose(c.B1[order], exact.B1, rtol=1.5e-3)
        np.testing.assert_allclose(c.B2[order], exact.B2, rtol=1.5e-3)


def test_linear_case_phases_match_eq13(linear_sweeps):
    # The phase lags alpha1, alpha2 of eq. (13). Measured: within 7.9e-5 rad; tolerance 1e-3 rad.
    # A control held half a step late shifts every phase by pi / N = 0.065 rad at N = 48.
    params, curves = linear_sweeps
    exact = linear_response(GRID, params)
    for c in curves:
        order = np.argsort(c.omega)
        assert np.max(_phase_error(c.beta1[order], exact.beta1)) < 1e-3
        assert np.max(_phase_error(c.beta2[order], exact.beta2)) < 1e-3


def test_paper_case_matches_equivalent_linearization_where_single_valued(paper):
    # The equivalent linearization is an approximation: measured against time marching on the
    # paper's screen, B1 differs by at most 1.66 % (near the antiresonance, about 90 rad/s, where
    # B1 is 1 mm) and B2 by 0.51 % (README, accuracy). Tolerances 2 % and 1 %.
    curves = mujoco_sweep(paper, GRID, ("up",))
    sol = solve_at_frequency(GRID, paper)
    assert (np.sum(np.isfinite(sol.B2), axis=1) == 1).all()  # e = 6 mm: single-valued everywhere
    c = curves[0]
    np.testing.assert_allclose(c.B2, sol.B2[:, 0], rtol=0.01)
    np.testing.assert_allclose(c.B1, sol.B1[:, 0], rtol=0.02)


@pytest.mark.parametrize("omega", [60.0, 85.0, 105.0, 114.0])
def test_engine_matches_independent_integration(paper, omega):
    # scipy DOP853 at rtol 1e-10 from rest against a stepped point from rest. Measured: within
    # 5.5e-4 (at 114 rad/s, close to the resonance, where the steady-state test's last change of
    # 1e-4 leaves the most behind); tolerance 1.5e-3.
    stepper = Stepper(build(paper), MujocoSettings())
    result, _ = stepper.steady_point(stepper.rest_state(), omega)
    B1, B2 = scipy_steady(paper, omega)
    assert result.converged
    assert result.amplitude[0] == pytest.approx(B1, rel=1.5e-3)
    assert result.amplitude[1] == pytest.approx(B2, rel=1.5e-3)


def test_strong_nonlinearity_up_and_down_sweeps_part_inside_the_multivalued_region(paper):
    # Fig. 9(b): e = 30 mm, k3 = 5e6 N/m.
    params = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})
    lo, hi = amplitude_curve(params).multivalued_range
    grid = np.arange(100.0, 130.01, 1.0)
    up, down = mujoco_sweep(params, grid, ("up", "down"))
    B2_up = dict(zip(up.omega, up.B2))
    B2_down = dict(zip(down.omega, down.B2))
    inside = [w for w in grid if lo + 0.5 < w < hi - 0.5]
    # Time marching holds the upper branch ~4 rad/s beyond the analytic fold hi (the paper's
    # Fig. 9(b): the equivalent linearization misses the top of the strongly bent peak), so
    # "outside" starts 8 rad/s above it.
    outside = [w for w in grid if w < lo - 1.5 or w > hi + 8.0]
    assert len(inside) >= 3 and len(outside) >= 10
    # The run-up stays on the upper branch, the run-down on the lower one.
    for w in inside:
        assert B2_up[w] > 1.2 * B2_down[w], w
    for w in outside:
        assert B2_up[w] == pytest.approx(B2_down[w], rel=2e-3), w


def test_divergence_is_reported(paper):
    settings = MujocoSettings(steps_per_period=8, dt_max=1.0, steps_per_mode_period=1)  # far too coarse
    with pytest.raises(SimulationError, match="rad/s"):
        mujoco_sweep(paper, [10.0], ("up",), settings=settings)
