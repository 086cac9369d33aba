"""MuJoCo sweeps against the analytic solution and against an independent scipy integration."""

import numpy as np
import pytest

from vffs_mj.analytic import amplitude_curve, solve_at_frequency
from vffs_mj.mujoco_engine import MujocoSettings as EngineSettings, Stepper, mujoco_sweep as engine_sweep
from vffs_mj.model import build
from vffs_mj.errors import SimulationError

from vffs_mj.reference import scipy_steady

GRID = np.linspace(2.0, 150.0, 75)


def test_linear_case_matches_eq13_within_half_a_percent(paper):
    # count = 0: the model is linear and eq. (13) is its exact steady state; the engine's error
    # (RK4 at >= 48 steps a period) is 3.3e-5 by the convergence study, far inside 0.5 %.
    params = paper.replace(**{"panels.count": 0})
    curves = engine_sweep(params, GRID, ("up", "down"))
    exact = solve_at_frequency(GRID, params)
    for c in curves:
        order = np.argsort(c.omega)
        assert c.converged.all()
        np.testing.assert_allclose(c.B1[order], exact.B1[:, 0], rtol=5e-3)
        np.testing.assert_allclose(c.B2[order], exact.B2[:, 0], rtol=5e-3)
        np.testing.assert_allclose(c.B2_h1[order], exact.B2[:, 0], rtol=5e-3)


def test_paper_case_matches_equivalent_linearization_where_single_valued(paper):
    # Equivalent linearization is an approximation; Fig. 9(a)/11 show it close to time marching.
    curves = engine_sweep(paper, GRID, ("up",))
    sol = solve_at_frequency(GRID, paper)
    single = np.sum(np.isfinite(sol.B2), axis=1) == 1
    assert single.all()  # e = 6 mm, k3 = 484,000 N/m: single-valued (checked against the curve)
    c = curves[0]
    np.testing.assert_allclose(c.B2, sol.B2[:, 0], rtol=0.02)
    np.testing.assert_allclose(c.B1, sol.B1[:, 0], rtol=0.02)


@pytest.mark.parametrize("omega", [60.0, 85.0, 105.0, 114.0])
def test_engine_matches_independent_integration(paper, omega):
    # scipy DOP853 at rtol 1e-10 from rest vs the engine's stepped point from rest.
    stepper = Stepper(build(paper), EngineSettings())
    result, _ = stepper.steady_point(stepper.rest_state(), omega)
    B1, B2 = scipy_steady(paper, omega)
    assert result.converged
    assert result.amplitude[0] == pytest.approx(B1, rel=5e-3)
    assert result.amplitude[1] == pytest.approx(B2, rel=5e-3)


def test_strong_nonlinearity_up_and_down_sweeps_part_inside_the_multivalued_region(paper):
    # Fig. 9(b): e = 30 mm, k3 = 5e6 N/m.
    params = paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    lo, hi = amplitude_curve(params).multivalued_range
    grid = np.arange(100.0, 130.01, 1.0)
    up, down = engine_sweep(params, grid, ("up", "down"))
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
    settings = EngineSettings(steps_per_period=8, dt_max=1.0, steps_per_mode_period=1)  # far too coarse
    with pytest.raises(SimulationError, match="rad/s"):
        engine_sweep(paper, [10.0], ("up",), settings=settings)
