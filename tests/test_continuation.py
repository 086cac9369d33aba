"""Continuation of the exact periodic orbits (vffs_mj.exact.continuation): folds, grazing, symmetry
breaking, period doubling, parameter continuation, every solution on a frequency grid."""

import time

import numpy as np
import pytest

from vffs_mj.analytic import linear_response
from vffs_mj.exact.continuation import (
    ContinuationResult,
    ContinuationSettings,
    continue_frequency,
    continue_parameter,
    solutions_at,
)
from vffs_mj.errors import ParamError, SimulationError
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import PeriodMap, ScreenSystem, periodic_orbit

PAPER = PRESETS["paper"]
STRONG = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})  # Fig. 9, strong case
RIGID = PAPER.replace(**{"panels.k3": 1e9})  # near-rigid panels, e = 6 mm


@pytest.fixture(scope="module")
def strong():
    return continue_frequency(STRONG, 1.0, 150.0)


@pytest.fixture(scope="module")
def rigid():
    return continue_frequency(RIGID, 1.0, 150.0)


def _det_minus(result, i):
    """det(Phi - I) = prod(mu - 1) of row i."""
    return float(np.prod(result.multipliers[i] - 1.0).real)


def _largest_real(result, i):
    mu = result.multipliers[i]
    real = mu[np.abs(mu.imag) <= 1e-9 * np.abs(mu)].real
    return real.max()


# --- the strong case of Fig. 9: the whole S-curve in one run --------------------------------------
def test_strong_case_s_curve_in_one_run(strong):
    assert strong.complete and strong.omega[0] == 1.0 and strong.omega[-1] == 150.0
    folds = strong.events("fold")
    assert len(folds) == 2
    upper, lower = sorted(folds, key=lambda b: -b.omega)
    # Stepped time-marching sweeps of this screen jump down at about 121.25 rad/s (going up) and
    # up at about 111.25 rad/s (going down); the equivalent linearization folds at 111.1 and
    # 117.1 rad/s. The exact folds must lie near the sweeps' jumps.
    assert 120.0 < upper.omega < 123.0
    assert 110.0 < lower.omega < 113.0
    assert upper.index < lower.index  # the upper fold comes first along the curve
    # between the folds w runs backwards along the curve, on the unstable middle branch
    middle = slice(upper.index + 1, lower.index + 1)
    assert np.all(np.diff(strong.omega[middle]) < 0)
    assert not np.any(strong.stable[middle])
    assert np.all(strong.max_multiplier[middle] > 1.0)
    # on both outer branches near the folds the orbits are stable
    assert strong.stable[upper.index - 1] and strong.stable[lower.index + 2]


def test_a_real_multiplier_crosses_plus_one_at_each_fold(strong):
    for fold in strong.events("fold"):
        i = fold.index
        assert np.sign(_det_minus(strong, i)) != np.sign(_det_minus(strong, i + 1))
        assert np.sign(_largest_real(strong, i) - 1.0) != np.sign(_largest_real(strong, i + 1) - 1.0)
        # at the located fold a multiplier is 1 to the location accuracy (measured 1.9e-9;
        # bound 1e-6, 500x)
        assert np.min(np.abs(fold.multipliers - 1.0)) < 1e-6


def test_grazing_points_lie_on_the_slack(strong):
    grazing = strong.events("grazing")
    assert len(grazing) == 2
    for g in grazing:
        # a symmetric orbit grazes when its extreme x2 = B2 touches e (located by bisection to
        # 1e-7 of the step; measured |B2 - e| <= 4.1e-11 m; bound 1e-9 m)
        assert g.B2 == pytest.approx(0.03, abs=1e-9)
        assert not g.stability_change


def test_solutions_at_lines_up_with_a_grid(strong):
    grid = np.array([100.0, 111.0, 112.0, 115.0, 120.0, 122.0, 140.0])
    sol = solutions_at(STRONG, grid)
    assert sol.B2.shape == (len(grid), 3)
    assert list(sol.count) == [1, 1, 3, 3, 3, 1, 1]
    for i in np.nonzero(sol.count == 3)[0]:
        assert list(sol.stable[i]) == [True, False, True]  # sorted by B2: lower, middle, upper
        assert np.all(np.diff(sol.B2[i]) > 0)
    # every solution is a periodic orbit at its own frequency and lies on the continued curve
    for i, w in enumerate(grid):
        for orbit in sol.orbits[i]:
            assert orbit.omega == w and orbit.converged and orbit.residual < 1e-11
            near = np.abs(strong.omega - w) < 3.0
            assert np.min(np.abs(strong.B2[near] - orbit.B2)) < 0.1 * orbit.B2
    assert np.all(np.isnan(sol.B2[sol.count == 1, 1:]))


# --- the paper's screen: speed, grazing ---------------------------------------------------------
def test_paper_screen_curve_is_fast_and_complete():
    continue_frequency(PAPER, 1.0, 150.0)  # warm-up (imports, caches)
    start = time.perf_counter()
    result = continue_frequency(PAPER, 1.0, 150.0)
    elapsed = time.perf_counter() - start
    print(f"\npaper screen 1-150 rad/s: {len(result.omega)} points, "
          f"{len(result.bifurcations)} events, {elapsed:.3f} s")
    assert result.complete and np.all(result.stable)
    assert [b.type for b in result.bifurcations] == ["grazing"]
    assert result.bifurcations[0].B2 == pytest.approx(PAPER.panels.slack, abs=1e-8)
    # measured 0.25-0.35 s on one core; a straightforward expm + brentq shooting takes ~5 s.
    # The bound leaves room for a loaded test machine.
    assert elapsed < 2.0


def test_linear_screen_curve_equals_eq13():
    params = PAPER.replace(**{"panels.count": 0})
    result = continue_frequency(params, 1.0, 150.0)
    ref = linear_response(result.omega, params)
    # measured 3.1e-15 relative (the linear map is solved exactly by one Newton step);
    # bound 1e-10, the accuracy asked of the solver
    assert np.allclose(result.B1, ref.B1, rtol=1e-10, atol=0)
    assert np.allclose(result.B2, ref.B2, rtol=1e-10, atol=0)
    assert result.bifurcations == () and np.all(result.stable)


# --- near-rigid panels: grazing-induced loss of stability ---------------------------------------
def test_rigid_panels_lose_stability_at_grazing(rigid):
    assert rigid.complete and rigid.omega[-1] == 150.0
    unstable = rigid.omega[~rigid.stable]
    assert len(unstable) and np.all((unstable > 79.0) & (unstable < 99.5))
    assert np.any((unstable > 80.0) & (unstable < 98.0))
    grazing = [g for g in rigid.events("grazing") if g.stability_change]
    assert len(grazing) == 1
    g = grazing[0]
    assert 79.0 < g.omega < 80.0 and g.B2 == pytest.approx(0.006, abs=1e-8)
    # the multipliers jump: 0.01 rad/s before the grazing the largest is 0.74, 0.05 rad/s past
    # it above 10 (measured 0.741 and 97)
    sol = solutions_at(RIGID, [g.omega - 0.01, g.omega + 0.05])
    assert list(sol.count) == [1, 1]
    assert sol.max_multiplier[0, 0] < 0.8 and sol.max_multiplier[1, 0] > 10.0


def test_rigid_band_ends_in_symmetry_breaking(rigid):
    """The symmetric orbit regains stability where a real multiplier returns through +1 while w
    does not turn back: a symmetry-breaking pitchfork (an eigenvalue +1 of the half-period
    monodromy)."""
    sb = rigid.events("symmetry_breaking")
    assert len(sb) == 1 and 98.0 < sb[0].omega < 99.5
    assert np.min(np.abs(sb[0].multipliers - 1.0)) < 1e-5
    assert rigid.events("fold") == ()


def test_instability_of_the_symmetric_orbit_releases_an_asymmetric_one(rigid):
    """Independent of the continuation: iterating the period map from the unstable symmetric
    orbit (a time marching with the exact map) leaves it for an orbit without the symmetry."""
    w = 85.0
    sym = solutions_at(RIGID, [w]).orbits[0][0]
    assert not sym.stable and sym.asymmetry < 1e-12
    pmap = PeriodMap(ScreenSystem(RIGID), w)
    y = sym.state0 * (1 + 1e-6 * np.array([1.0, -1.0, 1.0, -1.0]))
    for _ in range(300):
        y = pmap.flow(y)[0]
    asym = periodic_orbit(RIGID, w, state0=y)
    assert asym.converged and asym.asymmetry > 0.1


def test_period_doubling_on_the_asymmetric_branch():
    """Full-map continuation of the asymmetric orbit of the near-rigid screen finds a real
    multiplier through -1; beyond it (where |mu| > 1) iterating the exact period map settles on a
    period-2 orbit, as a period-doubling bifurcation requires."""
    w0 = 85.0
    sym = periodic_orbit(RIGID, w0, state0=solutions_at(RIGID, [w0]).orbits[0][0].state0,
                         symmetric=True)
    pmap = PeriodMap(ScreenSystem(RIGID), w0)
    y = sym.state0 * (1 + 1e-6 * np.array([1.0, -1.0, 1.0, -1.0]))
    for _ in range(300):
        y = pmap.flow(y)[0]
    asym = periodic_orbit(RIGID, w0, state0=y)
    result = continue_frequency(RIGID, w0, 97.0, state0=asym.state0, symmetric=False)
    pd = result.events("period_doubling")
    assert len(pd) == 1 and 93.0 < pd[0].omega < 95.0
    assert np.min(np.abs(pd[0].multipliers + 1.0)) < 1e-5
    i = pd[0].index
    real_min = [result.multipliers[k].real[np.abs(result.multipliers[k].imag) < 1e-9].min()
                for k in (i, i + 1)]
    assert real_min[0] < -1.0 < real_min[1]
    # Time marching with the exact map on either side: a small deviation along the flip
    # eigenvector changes sign every period, and grows below the PD but decays above it.
    growth = {}
    for dw in (-0.3, 0.3):
        w = pd[0].omega + dw
        pm = PeriodMap(ScreenSystem(RIGID), w)
        k = np.argmin(np.abs(result.omega - w))
        one = periodic_orbit(RIGID, w, state0=result.state0[k])
        mu, vec = np.linalg.eig(one.monodromy)
        v = vec[:, np.argmin(mu.real)].real
        D = pm.scale(None)
        eps = 1e-7 * np.linalg.norm(D * one.state0) / np.linalg.norm(D * v)
        y = one.state0 + eps * v
        proj = []
        for _ in range(40):
            y = pm.flow(y)[0]
            proj.append(float(np.dot(D * (y - one.state0), D * v)))
        proj = np.array(proj)
        assert np.all(np.sign(proj[1:]) != np.sign(proj[:-1]))
        growth[dw] = abs(proj[-1] / proj[0])
    assert growth[-0.3] > 1.0 > growth[0.3]


# --- continuation in a design parameter ----------------------------------------------------------
def test_parameter_continuation_folds_match_frequency_folds():
    """Continuing in the slack e at w = 115 rad/s finds two folds; at the slack of each, the
    frequency continuation has a fold at 115 rad/s (the same fold curve in the (w, e) plane)."""
    result = continue_parameter(STRONG, "panels.slack", 0.05, 0.005, omega=115.0)
    assert result.complete and result.parameter == "panels.slack"
    assert np.all(result.omega == 115.0)
    folds = result.events("fold")
    assert len(folds) == 2
    for fold in folds:
        assert np.min(np.abs(fold.multipliers - 1.0)) < 1e-5
        curve = continue_frequency(STRONG.replace(**{"panels.slack": fold.value}), 1.0, 150.0)
        w_folds = [b.omega for b in curve.events("fold")]
        # measured 0 and 1.7e-13 rad/s; each fold is located to 1e-7 of its step (<= 2.5e-8
        # rad/s), so bound 1e-6 rad/s
        assert np.min(np.abs(np.array(w_folds) - 115.0)) < 1e-6


def test_parameter_continuation_equals_orbits_at_fixed_parameter():
    result = continue_parameter(PAPER, "screen.k2x", 2.7e6, 1.5e6, omega=113.0)
    for i in (0, len(result.value) // 2, -1):
        orbit = periodic_orbit(PAPER.replace(**{"screen.k2x": float(result.value[i])}), 113.0,
                               state0=result.state0[i])
        assert orbit.B2 == pytest.approx(result.B2[i], rel=1e-10)
        assert orbit.stable == result.stable[i]


def test_unknown_parameter_is_rejected():
    with pytest.raises(ParamError):
        continue_parameter(PAPER, "panels.slak", 0.01, 0.02, omega=100.0)


# --- failure is reported with the partial curve --------------------------------------------------
def test_failure_keeps_the_partial_curve():
    with pytest.raises(SimulationError) as info:
        continue_frequency(STRONG, 1.0, 150.0, settings=ContinuationSettings(max_points=10))
    partial = info.value.partial
    assert isinstance(partial, ContinuationResult)
    assert not partial.complete and len(partial.omega) == 10
    assert "\n" not in str(info.value)


# --- the same curve by other routes ---------------------------------------------------------------
def test_full_period_shooting_finds_the_same_orbits():
    grid = [105.0, 115.0, 125.0]
    half = solutions_at(STRONG, grid)
    full = solutions_at(STRONG, grid, symmetric=False)
    assert list(full.count) == list(half.count) == [1, 3, 1]
    # measured 4.4e-16 relative: the same fixed points by two shooting maps; bound 1e-10
    np.testing.assert_allclose(full.B2[full.count > 0], half.B2[half.count > 0], rtol=1e-10)
    assert np.array_equal(full.stable, half.stable)
    for row in full.orbits:
        for orbit in row:
            assert orbit.asymmetry < 1e-10  # the strong case has only symmetric orbits here


def test_downward_run_finds_the_same_folds(strong):
    down = continue_frequency(STRONG, 1.0, 150.0, reverse=True)
    assert down.complete and down.omega[0] == 150.0 and down.omega[-1] == 1.0
    up_folds = sorted(b.omega for b in strong.events("fold"))
    down_folds = sorted(b.omega for b in down.events("fold"))
    # each run locates a fold to 1e-7 of its step (<= 2.5e-8 rad/s); measured 4.3e-14 rad/s
    np.testing.assert_allclose(down_folds, up_folds, rtol=0, atol=1e-6)


def test_the_drift_guard_keeps_the_corrector_on_its_branch(strong):
    # Issue #19 item 6: removing the corrector's drift guard survived the suite, because with the
    # default settings the limit on the tangent's turn rejects the same steps. With that limit
    # off (max_angle = pi) and long steps (ds_max = 1), the guard alone must keep the curve on
    # its branch. Measured without it: the corrector jumps from the upper branch to the lower one
    # across the S, one fold is lost and the first grazing moves from 102.09 to 97.89 rad/s.
    import math

    settings = ContinuationSettings(ds_max=1.0, max_angle=math.pi)
    r = continue_frequency(STRONG, 1.0, 150.0, settings=settings)
    assert r.complete
    folds = sorted(r.events("fold"), key=lambda b: -b.omega)
    assert len(folds) == 2
    # the jumps of the stepped time-marching sweeps (see test_strong_case_s_curve_in_one_run)
    assert 120.0 < folds[0].omega < 123.0 and 110.0 < folds[1].omega < 113.0
    # the grazing points are those of the default run, to its location tolerance
    graze = sorted(b.omega for b in r.events("grazing"))
    default = sorted(b.omega for b in strong.events("grazing"))
    assert np.allclose(graze, default, atol=1e-3), (graze, default)


def test_vffs_continue_fills_the_operating_columns_and_names_its_parameter(tmp_path):
    # Issue #20 item 10: continuation.csv had empty operating columns although its rows are exact
    # orbits; a grazing was reported at panels.slack = 0; the plot said "e = 6 mm" while e was
    # the varied parameter, on an axis "[SI units]"; --vary KEY=MIN:MAX:N accepted N and ignored it.
    import csv

    import matplotlib.pyplot as plt

    from vffs_mj.cli import main
    from vffs_mj.exact.operating import operating_point
    from vffs_mj.physics import G

    out = tmp_path / "c"
    assert main(["continue", "--omega", "100", "--vary", "panels.slack=0:0.04", "--out", str(out), "--quiet"]) == 0
    rows = list(csv.DictReader(open(out / "continuation.csv")))
    k = len(rows) // 2
    e = float(rows[k]["panels.slack"])
    orbit = periodic_orbit(PAPER.replace(**{"panels.slack": e}), 100.0)  # its own Newton orbit
    op = operating_point(orbit)
    assert float(rows[k]["a3_g"]) == pytest.approx(op.a3 / G, rel=1e-5)
    assert float(rows[k]["F_panel_N"]) == pytest.approx(op.F_panel, rel=1e-5)
    assert all(r["X3_mm"] for r in rows)
    # the grazing is where B2 = e (the extreme of x2 touches the slack), none at e = 0
    events = list(csv.DictReader(open(out / "bifurcations.csv")))
    assert [ev["type"] for ev in events] == ["grazing"]
    assert float(events[0]["panels.slack"]) == pytest.approx(float(events[0]["B2_mm"]) * 1e-3, rel=1e-5)  # 6 digits
    # the figure: the slack in mm on its axis, and "e varied" in the title
    r = continue_parameter(PAPER, "panels.slack", 0.0, 0.04, 100.0)
    fig = r.plot()
    assert fig.axes[1].get_xlabel() == "slack e [mm]" and "e varied" in fig.axes[0].get_title()
    assert max(line.get_xdata().max() for line in fig.axes[1].get_lines()) == pytest.approx(40.0)
    plt.close(fig)
    assert main(["continue", "--omega", "100", "--vary", "panels.slack=0:0.04:5", "--out", str(out)]) == 2
