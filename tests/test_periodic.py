"""Exact periodic orbits (vffs_mj.exact.periodic) against eq. (13), a tight DOP853 integration and
finite differences of the period map."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vffs_mj.analytic import linear_response
from vffs_mj.errors import SimulationError
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import (
    PeriodMap,
    ScreenSystem,
    newton,
    orbit_time_series,
    periodic_orbit,
)

from vffs_mj.marching.reference import eq9_rhs

PAPER = PRESETS["paper"]
STRONG = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})  # Fig. 9, strong case
RIGID = PAPER.replace(**{"panels.k3": 1e9})


_CACHE = {}


def _orbit(params, omega, branch=-1):
    """The orbit on the continued curve at w (branch: index by increasing B2; -1 the largest)."""
    from vffs_mj.exact.continuation import solutions_at

    key = (params, omega)
    if key not in _CACHE:
        _CACHE[key] = solutions_at(params, [omega]).orbits[0]
    return _CACHE[key][branch]


def _wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


# --- the linear case equals eq. (13) -----------------------------------------------------------
@pytest.mark.parametrize("params", [PAPER.replace(**{"panels.count": 0}),
                                    PAPER.replace(**{"panels.slack": 1.0})],
                         ids=["no panels", "slack beyond every amplitude"])
@pytest.mark.parametrize("omega", [5.0, 60.0, 105.8, 113.0, 149.0])
def test_linear_case_equals_eq13(params, omega):
    orbit = periodic_orbit(params, omega)
    ref = linear_response(omega, params)
    assert orbit.converged
    assert orbit.regions == (0,)
    # Measured: largest relative error in B1, B2, B1_h1, B2_h1 and phase error 8.9e-16 (rounding
    # of the closed form); 1e-10, the accuracy asked of the solver, leaves five orders of margin.
    for got, want in [(orbit.B1, ref.B1), (orbit.B2, ref.B2), (orbit.B1_h1, ref.B1),
                      (orbit.B2_h1, ref.B2)]:
        assert got == pytest.approx(float(want), rel=1e-10)
    assert abs(_wrap(orbit.beta1 - ref.beta1)) < 1e-10
    assert abs(_wrap(orbit.beta2 - ref.beta2)) < 1e-10
    # a linear response has no higher harmonics: only rounding, relative to B1
    assert np.all(orbit.harmonics[:, 1:] < 1e-12 * orbit.B1)
    assert orbit.stable


# --- against a long, tight scipy DOP853 integration of eq. (9) ---------------------------------
def _dop853_state(params, omega, y0, periods):
    T = 2 * np.pi / omega
    sol = solve_ivp(eq9_rhs(params, omega), (0.0, periods * T), list(y0), method="DOP853",
                    rtol=1e-12, atol=1e-15, max_step=T / 40)
    assert sol.success, sol.message
    return sol.y[:, -1]


@pytest.mark.parametrize(
    "params, omega, branch",
    [(PAPER, 60.0, 0), (PAPER, 113.0, 0), (STRONG, 105.0, 0), (STRONG, 115.0, 0),
     (STRONG, 115.0, -1), (STRONG, 130.0, 0)],
    ids=["paper-60", "paper-113", "strong-105", "strong-115-lower", "strong-115-upper",
         "strong-130"],
)
def test_stable_orbits_equal_dop853(params, omega, branch):
    if params is STRONG and omega == 115.0:
        assert len(_CACHE.get((params, omega), ())) in (0, 3)
        orbit = _orbit(params, omega, branch)  # sorted by B2: lower (0) and upper (-1) branch
    else:
        orbit = periodic_orbit(params, omega)
    assert orbit.converged and orbit.stable
    D = np.array([1, 1, 1 / omega, 1 / omega])
    # Perturb the orbit by 1e-4 of its size and integrate until the perturbation has decayed
    # below 1e-13 of it (|mu|^N <= 1e-9): the reference then sits on the attracting orbit.
    n = math.ceil(math.log(1e-9) / math.log(orbit.max_multiplier))
    y0 = orbit.state0 * (1 + 1e-4 * np.array([1.0, -1.0, 0.5, -0.5]))
    ref = _dop853_state(params, omega, y0, n)
    err = np.linalg.norm(D * (ref - orbit.state0)) / np.linalg.norm(D * orbit.state0)
    # Measured: 1.4e-13 .. 1.8e-10 (the DOP853 error accumulated over 53-114 periods at rtol 1e-12;
    # the kinks of eq. 10 cost it accuracy). Bound 1e-8: the accuracy asked, 50x the worst case.
    assert err < 1e-8


def test_time_series_consistent_with_orbit():
    orbit = _orbit(STRONG, 117.0, -1)  # the upper branch: all three regions
    ts = orbit_time_series(orbit, 4096)
    assert np.allclose([ts.x1[0], ts.x2[0], ts.v1[0], ts.v2[0]], orbit.state0, rtol=0, atol=1e-15)
    # the sampled extremes can only fall short of the exact ones, by O((w dt)^2)
    assert 0 <= orbit.B2 - 0.5 * (ts.x2.max() - ts.x2.min()) < 1e-5 * orbit.B2
    # first and third harmonic by FFT of 4096 samples (an independent quadrature: the
    # trapezoidal rule on a periodic signal). Measured: 4.4e-16 (h1), 1.6e-14 (h3) relative and
    # 4.4e-15 rad; bounds 100x and more above, below the 1e-12 asked of the quadrature.
    X = np.fft.rfft(ts.x2) / len(ts.t)
    assert 2 * abs(X[1]) == pytest.approx(orbit.B2_h1, rel=1e-13)
    assert 2 * abs(X[3]) == pytest.approx(orbit.B2_h3, rel=1e-11)
    assert -np.angle(1j * X[1]) == pytest.approx(orbit.beta2, abs=1e-12)
    # accelerations from eq. (9) against the derivative of the velocity (spectral)
    k = np.fft.rfftfreq(len(ts.t), d=ts.t[1] - ts.t[0]) * 2 * np.pi
    dv = np.fft.irfft(1j * k * np.fft.rfft(ts.v2), n=len(ts.t))
    assert np.max(np.abs(dv - ts.a2)) < 1e-3 * np.max(np.abs(ts.a2))


# --- the monodromy ----------------------------------------------------------------------------
@pytest.mark.parametrize("params, omega, branch", [(PAPER, 113.0, 0), (STRONG, 118.0, 1),
                                                   (RIGID, 90.0, 0)],
                         ids=["paper", "strong-middle-branch", "rigid-unstable"])
def test_monodromy_equals_finite_differences(params, omega, branch):
    orbit = _orbit(params, omega, branch)
    assert orbit.converged
    pmap = PeriodMap(ScreenSystem(params), omega)
    D = pmap.scale(None)
    h = 1e-7 * np.linalg.norm(D * orbit.state0) / D
    fd = np.empty((4, 4))
    for j in range(4):
        dy = np.zeros(4)
        dy[j] = h[j]
        fd[:, j] = (pmap.flow(orbit.state0 + dy)[0] - pmap.flow(orbit.state0 - dy)[0]) / (2 * h[j])
    # scale rows and columns so that every entry is O(|Phi|)
    W = np.diag(D)
    Winv = np.diag(1 / D)
    err = np.abs(W @ (fd - orbit.monodromy) @ Winv).max() / np.abs(W @ orbit.monodromy @ Winv).max()
    # Measured: 1.5e-9 (paper), 4.4e-10 (strong, middle branch), 1.3e-9 (rigid, unstable).
    # Central differences with h = 1e-7 of the orbit size: rounding eps/h ~ 1e-9 dominates;
    # bound 1e-7, 60x the worst case.
    assert err < 1e-7


@pytest.mark.parametrize("params, omega, branch", [(PAPER, 113.0, 0), (STRONG, 118.0, 1),
                                                   (RIGID, 90.0, 0)])
def test_liouville(params, omega, branch):
    orbit = _orbit(params, omega, branch)
    system = ScreenSystem(params)
    want = math.exp(system.trace_A * orbit.period)
    # Measured: <= 1.7e-15 relative (rounding of the 4 x 4 products); bound 1e-12.
    assert np.linalg.det(orbit.monodromy) == pytest.approx(want, rel=1e-12)
    assert np.prod(orbit.multipliers).real == pytest.approx(want, rel=1e-12)


def test_symmetric_orbit_half_monodromy_squares_to_monodromy():
    orbit = _orbit(STRONG, 116.0, 1)
    assert orbit.asymmetry < 1e-12
    P = orbit.half_monodromy @ orbit.half_monodromy
    assert np.allclose(P, orbit.monodromy, rtol=0, atol=1e-10 * np.abs(orbit.monodromy).max())


def test_switching_on_the_thresholds():
    orbit = _orbit(STRONG, 117.0, -1)
    ts = orbit_time_series(orbit, 8)
    assert set(orbit.regions) == {-1, 0, 1}
    pmap = PeriodMap(ScreenSystem(STRONG), 117.0)
    _, _, segs = pmap.flow(orbit.state0, record=True)
    for seg in segs[1:]:
        x2 = pmap._state(seg, seg.t0)[1]
        # the switch is where x2 = +-e, to the rounding of the closed form (measured 1e-18 m)
        assert abs(abs(x2) - 0.03) < 1e-15
    assert len(ts.t) == 8


def test_grazing_excursion_is_not_missed():
    """A short excursion beyond e that begins and ends between two samples is found."""
    system = ScreenSystem(RIGID)
    pmap = PeriodMap(system, 79.4245)  # just past grazing (continuation: 79.4241 rad/s)
    orbit = periodic_orbit(RIGID, 79.4245, symmetric=True)
    assert len(orbit.switch_times) == 4
    excursion = orbit.switch_times[1] - orbit.switch_times[0]
    assert excursion < pmap.step[0]  # shorter than the sampling step of the slack region


def test_newton_failure_is_reported():
    pmap = PeriodMap(ScreenSystem(STRONG), 115.0)
    y, _, it, ok, res = newton(pmap, pmap.guess() * 50, max_iter=2)
    assert not ok and it == 2
    with pytest.raises(SimulationError):
        pmap.flow([np.nan, 0, 0, 0])
