"""Neimark-Sacker bifurcations of the exact periodic orbits (vffs_mj.exact.continuation), checked
against an independent time integration.

The case: the paper's screen (Table 2) with 0.3 x its damping, panels 100 x stiffer
(k3 = 5e7 N/m), a slack of e = 30 mm and 4 x the unbalance (m0 = 195.12 kg). On the frequency
curve the symmetric orbit loses stability near 87.8 rad/s and regains it near 93.4 rad/s, each
time through a complex pair of Floquet multipliers crossing the unit circle. The checks that do
not use the package's solvers integrate eq. (9)-(10) with scipy's DOP853 and a right-hand side
written here from docs/equations.md:

* the monodromy by the variational equation integrated along one period: at the located points the
  critical pair has modulus 1, and a little either side it lies on either side of 1;
* on the stable side a perturbed orbit decays back onto it, at the rate and with the rotation of
  the critical pair;
* on the unstable side of the upper point the stroboscopic points at t = kT settle on a closed
  curve (a quasi-periodic response), whose size grows like the square root of the distance from
  the bifurcation (a supercritical Neimark-Sacker point): extrapolating its size to zero gives the
  bifurcation frequency again. Past the lower point the response leaves the orbit for a distant
  one (at 88.0 rad/s a period-3 orbit, docs/periodic.md).

The measured numbers behind the tolerances are in docs/periodic.md; analysis/neimark_sacker.py
prints them.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vffs_mj.exact.continuation import (
    ContinuationSettings,
    CurvePoint,
    EventTracer,
    continue_frequency,
    continue_parameter,
)
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import periodic_orbit

PAPER = PRESETS["paper"]
CASE = PAPER.replace(**{"screen.c1x": 2959.8, "screen.c2x": 781.5, "panels.k3": 5e7,
                        "panels.slack": 0.03, "screen.m0": 195.12})


# --- the independent reference ----------------------------------------------------------------
def _rhs(params, w):
    """Eq. (9)-(10) as y' = f(t, y), y = (x1, x2, v1, v2), written out from docs/equations.md:

        M x1'' - m x2'' + c1x x1' + k1x x1 = m0 r w^2 sin(w t)
        -m x1'' + m x2'' + c2x x2' + k2x x2 + Fk(x2) = 0

    with M = m1 + m2 + m3, m = m2 + m3/2 and Fk of eq. (10); the mass matrix [[M, -m], [-m, m]]
    is inverted by hand: its inverse is [[m, m], [m, M]] / (m (M - m)).
    """
    s, p = params.screen, params.panels
    M, m = s.m1 + s.m2 + s.m3, s.m2 + 0.5 * s.m3
    det = m * (M - m)
    a11, a12, a22 = m / det, m / det, M / det
    F0 = s.m0 * s.r * w * w
    k3, e = 0.5 * p.count * p.stiffness, p.slack
    c1, k1, c2, k2 = s.c1x, s.k1x, s.c2x, s.k2x
    sin = math.sin

    def f(t, y):
        x1, x2, v1, v2 = y
        fk = k3 * (x2 - e) if x2 > e else (k3 * (x2 + e) if x2 < -e else 0.0)
        r1 = F0 * sin(w * t) - c1 * v1 - k1 * x1
        r2 = -c2 * v2 - k2 * x2 - fk
        return [v1, v2, a11 * r1 + a12 * r2, a12 * r1 + a22 * r2]

    return f


def _strobe(w, y0, periods, per_period=1, rtol=1e-9):
    """The states at t = kT / per_period, k = 0 ... periods * per_period, by DOP853 from
    y(0) = y0 (every per_period-th row is a stroboscopic point)."""
    T = 2 * math.pi / w
    t = np.arange(periods * per_period + 1) * (T / per_period)
    sol = solve_ivp(_rhs(CASE, w), (0.0, t[-1]), y0, method="DOP853", rtol=rtol,
                    atol=1e-3 * rtol, t_eval=t)
    assert sol.success, sol.message
    return sol.y.T


def _fd_monodromy(w, y0):
    """d y(T) / d y(0) by DOP853 on eq. (9)-(10) together with its variational equation
    Phi' = Df(y) Phi, restarted at every crossing of x2 = +-e (solve_ivp's events): Df is
    constant on each side and the panel force is continuous, so Phi passes a crossing unchanged.
    Returns the monodromy and the residual |y(T) - y0| (weights 1, 1, 1/w, 1/w, relative).

    (Central differences of one-period runs are no reference here: the step-size control across
    the kinks makes y(T) jitter at 1e-12 between initial states 1e-15 apart, which the
    differences turn into errors up to 1e-5 in the multipliers.)"""
    s, p = CASE.screen, CASE.panels
    f = _rhs(CASE, w)
    e, k3 = p.slack, 0.5 * p.count * p.stiffness
    M, m = s.m1 + s.m2 + s.m3, s.m2 + 0.5 * s.m3
    det = m * (M - m)
    Minv = np.array([[m, m], [m, M]]) / det

    def jac(x2):
        K = np.diag([s.k1x, s.k2x + (k3 if abs(x2) > e else 0.0)])
        A = np.zeros((4, 4))
        A[:2, 2:] = np.eye(2)
        A[2:, :2] = -Minv @ K
        A[2:, 2:] = -Minv @ np.diag([s.c1x, s.c2x])
        return A

    def rhs(t, z):
        y, P = z[:4], z[4:].reshape(4, 4)
        return np.concatenate([f(t, y), (jac(y[1]) @ P).ravel()])

    events = [lambda t, z: z[1] - e, lambda t, z: z[1] + e]
    for ev in events:
        ev.terminal = True
    T = 2 * math.pi / w
    t, z = 0.0, np.concatenate([y0, np.eye(4).ravel()])
    while True:
        sol = solve_ivp(rhs, (t, T), z, method="DOP853", rtol=1e-12, atol=1e-15, events=events)
        assert sol.success, sol.message
        z = sol.y[:, -1]
        if sol.status != 1:
            break
        # just past the crossing (on the other side's field), then on
        t_next = min(sol.t[-1] + 1e-12 * T, T)
        z = z + (t_next - sol.t[-1]) * rhs(sol.t[-1], z + 1e-12 * T * rhs(sol.t[-1], z))
        t = t_next
    D = np.array([1.0, 1.0, 1.0 / w, 1.0 / w])
    residual = np.linalg.norm(D * (z[:4] - y0)) / np.linalg.norm(D * y0)
    return z[4:].reshape(4, 4), residual


def _critical(mu):
    """The complex multiplier of largest modulus (upper half plane)."""
    mu = np.asarray(mu)
    c = mu[(mu.imag > 1e-9 * np.abs(mu))]
    return c[np.argmax(np.abs(c))]


def _ns_gap(w, guess):
    """|mu| - 1 of the critical complex pair of the orbit at w, by Newton at fixed w (not the
    continuation), and the orbit."""
    orbit = periodic_orbit(CASE, w, state0=guess, symmetric=True)
    assert orbit.converged and orbit.asymmetry < 1e-10
    return abs(_critical(orbit.multipliers)) - 1.0, orbit


# --- the continuation --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def curve():
    return continue_frequency(CASE, 1.0, 150.0)


@pytest.fixture(scope="module")
def points(curve):
    """The two located Neimark-Sacker points, (lower, upper), each with its orbit."""
    ns = sorted(curve.events("neimark_sacker"), key=lambda b: b.omega)
    assert len(ns) == 2
    out = []
    for b in ns:
        out.append((b, _ns_gap(b.omega, curve.state0[b.index])[1]))
    return out


def test_continuation_reports_two_neimark_sacker_points(curve, points):
    assert curve.complete
    assert {b.type for b in curve.bifurcations} == {"neimark_sacker", "grazing"}
    (lower, _), (upper, _) = points
    # Brackets from the DOP853 runs (docs/periodic.md), not from the continuation: a perturbed
    # orbit decays at 87.6 rad/s and not at 87.85; a closed invariant curve at 93.3 rad/s, none
    # at 93.45.
    assert 87.6 < lower.omega < 87.85 and 93.3 < upper.omega < 93.45
    for b in (lower, upper):
        assert b.stability_change
        i = b.index
        mu = b.multipliers
        pair = mu[np.abs(mu.imag) > 1e-9 * np.abs(mu)]
        crit = _critical(mu)
        # a complex conjugate pair of modulus 1 (located to 1e-7 of the step; measured
        # |mu| - 1 = -5.5e-9 and +5.2e-9; bound 1e-6), the other pair well inside
        assert np.sum(np.abs(np.abs(pair) - 1.0) < 1e-6) == 2
        assert np.isclose(np.conj(crit), mu, rtol=0, atol=1e-12).any()
        assert abs(abs(crit) - 1.0) < 1e-6 and 0.1 < abs(np.angle(crit)) < math.pi - 0.1
        assert np.sort(np.abs(mu))[:2].max() < 0.9
        # the rows either side: the critical pair on either side of the unit circle
        before, after = (abs(_critical(curve.multipliers[k])) for k in (i, i + 1))
        assert (before - 1.0) * (after - 1.0) < 0
    # unstable between the two points, stable just outside
    assert not np.any(curve.stable[lower.index + 1:upper.index + 1])
    assert curve.stable[lower.index] and curve.stable[upper.index + 1]


def test_location_agrees_with_a_bisection_at_fixed_frequency(curve, points):
    """Bisection in w on |mu| - 1 of orbits computed by Newton at fixed w (no continuation)."""
    for b, _ in points:
        lo, hi = curve.omega[b.index], curve.omega[b.index + 1]
        guess = curve.state0[b.index]
        g_lo, _ = _ns_gap(lo, guess)
        g_hi, _ = _ns_gap(hi, guess)
        assert g_lo * g_hi < 0
        while hi - lo > 1e-10:
            mid = 0.5 * (lo + hi)
            g, orbit = _ns_gap(mid, guess)
            guess = orbit.state0
            if (g < 0) == (g_lo < 0):
                lo = mid
            else:
                hi = mid
        w_bisect = 0.5 * (lo + hi)
        # the continuation locates the event to 1e-7 of its step in arclength (<= 2.5e-7 rad/s
        # here); measured 7.2e-8 and 6.8e-8 rad/s; bound 1e-6 rad/s
        print(f"\nNS at {b.omega:.9f} rad/s (continuation), {w_bisect:.9f} (bisection)")
        assert abs(w_bisect - b.omega) < 1e-6
        # the modulus at 1e-4 rad/s either side brackets 1
        gaps = [_ns_gap(b.omega + d, guess)[0] for d in (-1e-4, 1e-4)]
        assert gaps[0] * gaps[1] < 0


def test_dop853_multipliers_cross_the_unit_circle_at_the_located_points(curve, points):
    """The monodromy by DOP853 on the variational equation along one period: at the located
    point the critical pair has modulus 1 and the argument the continuation reports; 0.1 rad/s
    either side the moduli lie on either side of 1."""
    for b, orbit in points:
        J, residual = _fd_monodromy(b.omega, orbit.state0)
        # the orbit of the exact map is periodic for DOP853 too (measured 9e-13 and 1e-13)
        assert residual < 1e-9
        crit = _critical(np.linalg.eigvals(J))
        ref = _critical(b.multipliers)
        # measured |mu| - 1 = -5.45e-9 and +5.22e-9, the exact monodromy's to 1e-12 (rtol 1e-12);
        # bound 1e-6, i.e. the NS point to ~1.5e-5 rad/s (d|mu|/dw = 0.075 s)
        print(f"\nw = {b.omega:.6f}: DOP853 |mu| - 1 = {abs(crit) - 1:.2e}, arg {np.angle(crit):.7f}"
              f" (continuation {np.angle(ref):.7f})")
        assert abs(abs(crit) - 1.0) < 1e-6
        assert abs(np.angle(crit) - np.angle(ref)) < 1e-5
        sides = []
        for d in (-0.1, 0.1):
            _, o = _ns_gap(b.omega + d, orbit.state0)
            J, residual = _fd_monodromy(b.omega + d, o.state0)
            assert residual < 1e-9
            sides.append(abs(_critical(np.linalg.eigvals(J))) - 1.0)
        # measured +-0.0073..0.0079 at the upper point: far beyond the difference error
        print(f"  0.1 rad/s below and above: |mu| - 1 = {sides[0]:+.5f}, {sides[1]:+.5f}")
        assert sides[0] * sides[1] < 0 and min(abs(s) for s in sides) > 1e-3


# --- the response either side, by long DOP853 runs ----------------------------------------------
def _distance(w, ys, y_ref):
    D = np.array([1.0, 1.0, 1.0 / w, 1.0 / w])
    return np.linalg.norm(D * (ys - y_ref), axis=1) / np.linalg.norm(D * y_ref)


def test_stable_side_decays_onto_the_orbit(points):
    """0.3 rad/s on the stable side of each point a perturbed orbit returns to it, by |mu| each
    period, turning by arg(mu) about it."""
    for (b, orbit), dw in zip(points, (-0.3, 0.3)):
        w = b.omega + dw
        gap, o = _ns_gap(w, orbit.state0)
        crit = _critical(o.multipliers)
        n = 200
        ys = _strobe(w, o.state0 * (1 + 1e-3 * np.array([1.0, -1.0, 1.0, -1.0])), n)
        d = _distance(w, ys, o.state0)
        k = np.arange(50, n + 1)  # the other pair (|mu| < 0.85) has died out by k = 50
        rate = math.exp(np.polyfit(k, np.log(d[k]), 1)[0])
        x = ys[k, 1] - o.state0[1]
        spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
        nu = np.fft.rfftfreq(len(x))[np.argmax(spec)]
        print(f"\nw = {w:.4f}: |mu| = {abs(crit):.5f}, DOP853 decay {rate:.5f}/period, "
              f"d = {d[0]:.1e} -> {d[-1]:.1e}; rotation {nu:.4f} vs arg/2pi "
              f"{abs(np.angle(crit)) / (2 * math.pi):.4f}")
        # measured d[-1] / d[0] = 0.043 (87.49 rad/s) and 0.0049 (93.69 rad/s)
        assert gap < 0 and d[-1] < 0.1 * d[0]
        # the fitted decay per period is |mu| (measured differences 1e-6 and 2.9e-4: the
        # distance wobbles as the deviation turns; bound 2e-3, while |mu| - 1 = -0.019, -0.026)
        assert abs(rate - abs(crit)) < 2e-3
        # the spectral line of the stroboscopic x2 is arg(mu) / 2 pi (bins of 1/151; measured
        # within 0.45 bins)
        assert abs(nu - abs(np.angle(crit)) / (2 * math.pi)) < 1.5 / len(x)


def _invariant_curve(w, guess, transient=100, measured=200, per_period=16):
    """The response at w after a transient (sampled per_period times a period), and the orbit."""
    _, o = _ns_gap(w, guess)
    ys = _strobe(w, o.state0 * (1 + 0.05 * np.array([1.0, -1.0, 1.0, -1.0])),
                 transient + measured, per_period)
    return ys[transient * per_period:], o


def test_unstable_side_of_the_upper_point_is_quasi_periodic(points):
    """Inside the unstable band, 0.6 and 0.3 rad/s below the upper point, the stroboscopic points
    fill a thin closed curve around the unstable orbit, turning by about arg(mu) each period,
    and x2(t) has a secondary frequency; the curve's size squared falls linearly to zero at the
    bifurcation (supercritical), which an extrapolation finds again."""
    b, orbit = points[1]
    nu_ns = abs(np.angle(_critical(b.multipliers))) / (2 * math.pi)
    amplitude, rotation = {}, {}
    n_per = 16
    for w in (b.omega - 0.6, b.omega - 0.3):
        dense, o = _invariant_curve(w, orbit.state0, per_period=n_per)
        ys = dense[::n_per]
        d = _distance(w, ys, o.state0)
        # the angle about the unstable orbit in the (x2, v2) plane, each scaled by its spread
        u = (ys[:, 1] - o.state0[1]) / ys[:, 1].std()
        v = (ys[:, 3] - o.state0[3]) / ys[:, 3].std()
        phi, r = np.arctan2(v, u), np.hypot(u, v)
        order = np.argsort(phi)
        gap = np.diff(np.concatenate([phi[order], [phi[order[0]] + 2 * math.pi]])).max()
        rs = r[order]
        thickness = np.sqrt(np.mean((rs[1:-1] - 0.5 * (rs[:-2] + rs[2:])) ** 2)) / r.mean()
        closest = np.hypot(u[1:] - u[0], v[1:] - v[0]).min() / r.mean()
        nu = np.diff(np.unwrap(phi)).mean() / (2 * math.pi)
        # the spectrum of x2(t) over the 200 periods (bins of w / 200), harmonics of w removed
        x = dense[:-1, 1]
        spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
        f = np.fft.rfftfreq(len(x), d=1.0 / n_per)  # in multiples of w
        spec[np.abs(f - np.round(f)) < 3.0 / 200] = 0.0
        f2 = f[np.argmax(spec)]
        side = min(abs((f2 % 1.0) - nu), abs((f2 % 1.0) - (1.0 - nu)))
        print(f"\nw = {w:.4f}: d {d.min():.4f}..{d.max():.4f}, largest angle gap {gap:.3f}, "
              f"thickness {thickness:.1e}, closest return {closest:.1e}, rotation {nu:.5f} "
              f"(arg/2pi at the NS {nu_ns:.5f}); strongest non-harmonic line {f2:.4f} w")
        # a ring about the unstable orbit, not a decay onto it (measured min/max 0.28, 0.30)
        assert d.min() > 0.15 * d.max() and d.min() > 0.01
        # a thin closed curve: the angle covers the circle (200 points; measured largest gap
        # 0.09 and 0.08 rad) and the radius is smooth in it (second difference of the radius
        # between angular neighbours, measured 3.5e-3 and 2.1e-3 of the radius; a filled ring of
        # this width would give ~0.2)
        assert gap < 0.3 and thickness < 0.02
        # not a locked (periodic) response: no point comes back onto the first (measured 0.026
        # and 0.020 of the radius; a periodic one returns to rounding)
        assert closest > 1e-3
        # the rotation number tends to arg(mu) / 2 pi at the bifurcation, linearly in the
        # distance from it (1000-period runs: 0.0032 above it 0.6 rad/s away, 0.0016 at 0.3);
        # measured here 0.0030 and 0.0017, 200 points estimate it to ~1e-3
        assert abs(nu - nu_ns) < 0.006
        rotation[w] = nu
        # x2(t) has a secondary frequency of the rotation number times w (bins of 0.005 w;
        # measured 0.265 w, within 0.2 and 0.5 bins)
        assert side < 1.5 / 200
        amplitude[w] = 0.5 * (ys[:, 1].max() - ys[:, 1].min())
    (wa, Aa), (wb, Ab) = amplitude.items()
    assert abs(rotation[wb] - nu_ns) < abs(rotation[wa] - nu_ns)
    # Supercritical: the size squared is linear in the distance from the bifurcation; the zero
    # of the line through the two points (measured 93.3896 rad/s, 0.0029 below the continuation's
    # point: the quadratic term of the law; pairs closer to the point come closer) must be the
    # continuation's point to 0.01 rad/s.
    w_ext = (Aa**2 * wb - Ab**2 * wa) / (Aa**2 - Ab**2)
    print(f"amplitudes {Aa * 1e3:.4f}, {Ab * 1e3:.4f} mm; extrapolated NS {w_ext:.5f} rad/s "
          f"(continuation {b.omega:.5f})")
    assert Aa > Ab > 0 and abs(w_ext - b.omega) < 0.01


def test_past_the_lower_point_the_response_leaves_the_orbit(points):
    """0.2 rad/s past the lower point a small deviation from the orbit grows and the response
    stays far from it (it settles on a period-3 orbit, docs/periodic.md)."""
    b, orbit = points[0]
    w = b.omega + 0.2
    _, o = _ns_gap(w, orbit.state0)
    ys = _strobe(w, o.state0 * (1 + 1e-3 * np.array([1.0, -1.0, 1.0, -1.0])), 250)
    d = _distance(w, ys, o.state0)
    print(f"\nw = {w:.4f}: d {d[0]:.1e} -> last 50 {d[-50:].min():.3f}..{d[-50:].max():.3f}")
    # measured: from 1e-3 to 0.054...0.35 over the last 50 periods
    assert d[-50:].min() > 10 * d[0]


def test_parameter_continuation_crosses_the_same_point(points):
    """Continuing in k3 at the frequency of the upper point finds a Neimark-Sacker point at the
    case's k3: the frequency and the parameter runs meet the same curve of NS points."""
    b, orbit = points[1]
    run = continue_parameter(CASE, "panels.k3", 4.5e7, 6e7, omega=b.omega, state0=orbit.state0)
    ns = run.events("neimark_sacker")
    assert run.complete and len(ns) == 1 and ns[0].stability_change
    # the frequency is located to ~1e-7 rad/s, the k3 run to 1e-7 of its step; measured
    # k3 = 4.99999997e7 (relative 7e-9); bound 1e-6 relative
    assert ns[0].value == pytest.approx(5e7, rel=1e-6)
    assert abs(abs(_critical(ns[0].multipliers)) - 1.0) < 1e-6


# --- jumps of the NS test are no Neimark-Sacker points -------------------------------------------
def _stub_point(mu):
    """A point of a curve with given multipliers, w increasing along it and no other sign change."""
    mu = np.asarray(mu, dtype=complex)
    orbit = SimpleNamespace(multipliers=mu, stable=bool(np.abs(mu).max() < 1 - 1e-9))
    return CurvePoint(z=np.zeros(5), tangent=np.array([0.0, 0.0, 0.0, 0.0, 1.0]), orbit=orbit,
                  signature=(), det_minus=1.0, det_plus=1.0, det_sb=1.0)


class _StubTracer(EventTracer):
    """A tracer whose trial point at arclength s has the multipliers multipliers(s)."""

    def __init__(self, multipliers):
        super().__init__(SimpleNamespace(symmetric=True), "omega", ContinuationSettings())
        self.multipliers = multipliers

    def _trial(self, a, s):
        return _stub_point(self.multipliers(s))


def _events(multipliers):
    tracer = _StubTracer(multipliers)
    a, b = _stub_point(multipliers(0.0)), _stub_point(multipliers(1.0))
    found = tracer._smooth_events(a, b, 1.0)  # (type, point, detail)
    return [(e[0], abs(_critical(e[1].orbit.multipliers)), e[2] if len(e) > 2 else "") for e in found]


def test_a_complex_pair_through_the_circle_is_located():
    def mu(s):  # a pair through the unit circle at s = 0.4
        r = 0.96 + 0.1 * s
        return [r * np.exp(1j), r * np.exp(-1j), 0.5, 0.4]

    (event,) = _events(mu)
    assert event[0] == "neimark_sacker" and abs(event[1] - 1.0) < 1e-9 and event[2] == ""


def test_a_pair_turning_real_off_the_circle_is_no_event():
    """Two real multipliers outside the circle meet and leave the real axis as a pair outside it:
    max |mu| - 1 over the complex multipliers jumps from -0.05 to +0.05 with no pair crossing
    the circle (as at 18.0747 rad/s on the screen of the next test)."""
    def mu(s):
        inner = [0.95 * np.exp(1j), 0.95 * np.exp(-1j)]
        return ([1.1, 1.02] if s < 0.5 else [1.06 * np.exp(0.1j), 1.06 * np.exp(-0.1j)]) + inner

    assert _events(mu) == []


def test_a_jump_with_a_change_of_stability_is_reported_unlocated():
    """The same jump, the orbit stable before it and unstable after, nothing else in the step:
    the step holds a crossing it does not resolve (seen over 23.01-23.38 rad/s on a screen with
    0.1 x the damping, k3 = 5e7 N/m, e = 3 mm, m0 x 4, m2 x 3: with steps of 0.05 a pair
    crosses at 23.056 rad/s and the curve folds twice within 0.04 rad/s)."""
    def mu(s):
        inner = [0.95 * np.exp(1j), 0.95 * np.exp(-1j)]
        return ([0.9, 0.8] if s < 0.5 else [1.06 * np.exp(0.1j), 1.06 * np.exp(-0.1j)]) + inner

    (event,) = _events(mu)
    assert event[0] == "neimark_sacker" and event[2] == "not located to tolerance"


def test_no_neimark_sacker_event_off_the_unit_circle():
    """A screen with 0.3 x the damping, k3 = 5e7 N/m, e = 3 mm and m2 x 3 has several genuine NS
    points near 17.6-18.1 rad/s; at 18.0747 rad/s a complex pair outside the circle (|mu| =
    1.0085) turns into two reals (1.164, 0.942), which made the NS test change sign: without the
    check of the located point this was reported as an NS point whose multipliers were a double
    real 1.0246 and a pair of modulus 0.42. Every reported NS point must have a complex pair on
    the unit circle."""
    s = PAPER.screen
    screen = PAPER.replace(**{"screen.c1x": 0.3 * s.c1x, "screen.c2x": 0.3 * s.c2x,
                              "panels.k3": 5e7, "panels.slack": 0.003, "screen.m2": 3 * s.m2})
    run = continue_frequency(screen, 1.0, 300.0)
    ns = run.events("neimark_sacker")
    assert len(ns) >= 2
    for b in ns:
        mu = b.multipliers
        pair = mu[np.abs(mu.imag) > 1e-9 * np.abs(mu)]
        print(f"\nNS at {b.omega:.5f} rad/s: complex |mu| {np.round(np.abs(pair), 9)}")
        # located to 1e-7 of the step: measured |mu| - 1 <= 1.2e-9 here; bound 1e-6
        assert b.detail == "" and np.sum(np.abs(np.abs(pair) - 1.0) < 1e-6) == 2
