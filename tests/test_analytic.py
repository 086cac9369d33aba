"""Analytic solutions against the paper's numbers and against independent computations."""

import numpy as np
import pytest
from scipy import integrate

from vffs_mj.analytic import amplitude_curve, equivalent_stiffness, linear_response, solve_at_frequency

from data.paper import B2_AT_80_8_MM, FIG9_K3_STRONG, FIG9_K3_WEAK, FIG9_SLACK_M, SLACK_PEAKS

# The paper prints one decimal of rad/s and two of mm: a reproduction agrees to half a unit of
# the last printed digit (with 1e-9 for round-off).
HALF_RAD_S, HALF_MM = 0.05 + 1e-9, 0.005 + 1e-9


@pytest.mark.parametrize("e_mm", sorted(SLACK_PEAKS))
def test_slack_study_peaks_match_paper(paper, e_mm):
    # Section IV.B.2 (Fig. 14), k3 = 484,000 N/m.
    w_peak, B1_peak_mm, B2_peak_mm = SLACK_PEAKS[e_mm]
    params = paper.replace(**{"panels.slack": e_mm * 1e-3})
    peaks = amplitude_curve(params).peaks()
    assert abs(peaks["B1_peak"] * 1e3 - B1_peak_mm) <= HALF_MM
    assert abs(peaks["B2_peak"] * 1e3 - B2_peak_mm) <= HALF_MM
    assert abs(peaks["B1_peak_omega"] - w_peak) <= HALF_RAD_S
    # docs/equations.md: B2 peaks about 2 rad/s below B1.
    assert 1.0 < w_peak - peaks["B2_peak_omega"] < 3.0


def test_relative_amplitude_at_80_8(paper):
    # Section IV.A.3: B2 = 6.44 mm at 80.8 rad/s (proposed model, e = 6 mm), printed to 0.01 mm.
    sol = solve_at_frequency([80.8], paper)
    b2 = sol.B2[0][np.isfinite(sol.B2[0])]
    assert len(b2) == 1
    assert abs(b2[0] * 1e3 - B2_AT_80_8_MM) <= HALF_MM


def _direct_linear(omega, params, K):
    """Steady state of eq. (11) by solving the complex 2x2 system (independent of eq. 13)."""
    s = params.screen
    M = np.array([[s.total_mass, -s.floating_mass], [-s.floating_mass, s.floating_mass]])
    C = np.diag([s.c1x, s.c2x])
    Kmat = np.diag([s.k1x, K])
    out = []
    for w in omega:
        # Second row of eq. (11) times -1: -(m2+m3/2) x1'' + (m2+m3/2) x2'' + c2x x2' + k x2 = 0.
        Z = -w * w * M + 1j * w * C + Kmat
        X = np.linalg.solve(Z, np.array([s.unbalance * w * w, 0.0]))
        out.append(X)
    X = np.array(out)
    # x = Im(X e^{iwt}) = |X| sin(wt + arg X): the lag is -arg X.
    return np.abs(X[:, 0]), np.abs(X[:, 1]), -np.angle(X[:, 0]), -np.angle(X[:, 1])


def test_eq13_against_direct_solution(paper):
    w = np.linspace(1, 200, 97)
    r = linear_response(w, paper)
    A1, A2, a1, a2 = _direct_linear(w, paper, paper.screen.k2x)
    np.testing.assert_allclose(r.B1, A1, rtol=1e-10)
    np.testing.assert_allclose(r.B2, A2, rtol=1e-10)
    np.testing.assert_allclose(np.cos(r.beta1 - a1), 1.0, atol=1e-10)
    np.testing.assert_allclose(np.cos(r.beta2 - a2), 1.0, atol=1e-10)


def test_no_panels_gives_eq13(paper):
    params = paper.replace(**{"panels.count": 0})
    curve = amplitude_curve(params).response
    A1, A2, _, _ = _direct_linear(curve.omega[::50], params, params.screen.k2x)
    np.testing.assert_allclose(curve.B2[::50], A2, rtol=1e-8)
    np.testing.assert_allclose(curve.B1[::50], A1, rtol=1e-8)
    w = np.linspace(5, 150, 30)
    sol = solve_at_frequency(w, params)
    assert np.all(np.sum(np.isfinite(sol.B2), axis=1) == 1)
    np.testing.assert_allclose(sol.B2[:, 0], _direct_linear(w, params, params.screen.k2x)[1], rtol=1e-9)


@pytest.mark.parametrize("ratio", [1.01, 1.5, 3.0, 20.0])
def test_equivalent_stiffness_minimises_eq16(ratio):
    # eq. (16): k_e = int F_k x^3 dx / int x^4 dx over [-B2, B2], by quadrature.
    k3, e = 484000.0, 0.006
    B2 = ratio * e

    def Fk(x):
        return k3 * (np.sign(x) * max(abs(x) - e, 0.0))

    num = integrate.quad(lambda x: Fk(x) * x**3, -B2, B2, points=[-e, e], epsabs=0, epsrel=1e-12)[0]
    den = 2 * B2**5 / 5
    assert equivalent_stiffness(B2, k3, e) == pytest.approx(num / den, rel=1e-9)
    assert equivalent_stiffness(0.9 * e, k3, e) == 0.0


def test_curve_is_self_consistent_and_phase_ordered(paper):
    for params in (paper, paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})):
        c = amplitude_curve(params, extra_omega=np.linspace(1, 150, 100))
        r = c.response
        ke = equivalent_stiffness(r.B2, params.panels.k3, params.panels.slack)
        np.testing.assert_allclose(linear_response(r.omega, params, ke).B2, r.B2, rtol=1e-8)
        assert np.all(np.diff(r.beta2) >= 0)
        # Ordered along the curve: neighbouring points are close in the (w, B2) plane.
        sel = r.omega < 150
        assert np.max(np.abs(np.diff(r.omega[sel]))) < 1.0
        assert np.max(np.abs(np.diff(r.B2[sel]))) < 0.5e-3


def test_strong_nonlinearity_is_multivalued(paper):
    # Fig. 9(b): e = 30 mm, k3 = 5e6 N/m bends the second resonance into a multi-valued region.
    params = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})
    c = amplitude_curve(params)
    lo, hi = c.multivalued_range
    assert 100 < lo < hi < 130
    mid = 0.5 * (lo + hi)
    sol = solve_at_frequency([mid, hi + 2.0, lo - 2.0], params)
    n = np.sum(np.isfinite(sol.B2), axis=1)
    assert list(n) == [3, 1, 1]
    # The three solutions at mid lie on the curve.
    for b in sol.B2[0]:
        on_curve = np.abs(c.response.omega - mid) < 0.2
        assert np.min(np.abs(c.response.B2[on_curve] - b)) < 1e-3
    # Weak case (Fig. 9a, k3 = 5e5 N/m) is single-valued.
    weak = paper.replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_WEAK})
    assert amplitude_curve(weak).multivalued_range is None


def test_bad_frequencies_rejected(paper):
    with pytest.raises(ValueError):
        solve_at_frequency([0.0, 10.0], paper)
