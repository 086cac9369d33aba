"""The panel chain against independent references (issue #34 items 2, 3 and 6).

- its transverse natural frequencies, pre-stretched and not, against the clamped-clamped beam under
  tension (string with bending), whose characteristic equations are solved here with brentq;
- its static force at the clamp, slack and sagging under its weight, against the extensible heavy
  elastica, a boundary-value problem solved here with scipy's solve_bvp;
- the Kelvin-Voigt damping: the free decay's logarithmic decrement against pi times the loss factor
  at the decay's frequency;
- the accelerometer channel against the Butterworth filter's closed-form gain, and the record's
  statistics against values built into a synthetic signal.

The chain converges as 1/n^2 (measured below: the error falls by 3.5-4.5 times from 16 to 32 and
from 32 to 64 links), so Richardson's extrapolation of two chains, f_2n + (f_2n - f_n) / 3, is the
chain's own limit, and that limit is what must equal the continuum.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.optimize import brentq
from scipy.signal import find_peaks

from vffs_mj.errors import ParamError
from vffs_mj.panel import accelerometer
from vffs_mj.panel.model import Drive, Panel, free_vibration, simulate_panel, transverse_frequencies
from vffs_mj.physics import G

BARE = Panel(gravity=0.0, loss_factor=0.0)
EA = BARE.effective_modulus * BARE.width * BARE.thickness
EI = BARE.effective_modulus * BARE.width * BARE.thickness ** 3 / 12.0


def tensioned_beam_frequencies(tension, ei, mu, span, count):
    """The clamped-clamped beam under tension, EI w'''' - T w'' + mu w_tt = 0: its lowest frequencies [Hz].

    w = A cosh(l1 x) + C cos(l2 x) (symmetric about mid-span) or B sinh(l1 x) + D sin(l2 x), with
    l1^2 - l2^2 = T / EI and l1^2 l2^2 = mu w^2 / EI; clamped ends at x = +-span/2 give
    l2 sin(b) cosh(a) + l1 sinh(a) cos(b) = 0 and l2 sinh(a) cos(b) - l1 cosh(a) sin(b) = 0
    (a = l1 span / 2, b = l2 span / 2), divided by cosh(a) against overflow.
    """
    def wavenumbers(w):
        s, p = tension / ei, mu * w * w / ei
        root = math.sqrt(s * s / 4 + p)
        return math.sqrt(s / 2 + root), math.sqrt(-s / 2 + root)

    def symmetric(w):
        l1, l2 = wavenumbers(w)
        a, b = l1 * span / 2, l2 * span / 2
        return l2 * math.sin(b) + l1 * math.tanh(a) * math.cos(b)

    def antisymmetric(w):
        l1, l2 = wavenumbers(w)
        a, b = l1 * span / 2, l2 * span / 2
        return l2 * math.tanh(a) * math.cos(b) - l1 * math.sin(b)

    grid = np.linspace(1.0, 2 * math.pi * 300.0, 20000)
    roots = []
    for f in (symmetric, antisymmetric):
        v = np.array([f(w) for w in grid])
        for i in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:])):
            roots.append(brentq(f, grid[i], grid[i + 1], xtol=1e-12))
    return np.sort(roots)[:count] / (2 * math.pi)


def test_the_beam_equation_reproduces_the_textbook_roots():
    # Without tension the clamped-clamped roots are beta L = 4.7300, 7.8532, 10.9956 (Euler-Bernoulli):
    # checks the characteristic equations themselves.
    mu, span = 1.0, 1.0
    f = tensioned_beam_frequencies(0.0, 1.0, mu, span, 3)
    beta_l = np.sqrt(2 * math.pi * f) * span
    assert beta_l == pytest.approx([4.7300, 7.8532, 10.9956], abs=1e-4)


@pytest.mark.parametrize("slack", [0.0, -0.006])
def test_transverse_frequencies_converge_to_the_tensioned_beam(slack):
    # The strip of span D = L0 - e stretched by -e: tension T = EA (-e) / L0 (the chain's axial springs),
    # its mass over the span, EI of the homogenised sheet. Measured, first three modes:
    # e = 0:  16 links -1.2 / -2.0 / -2.8 %, 32 links -0.31 / -0.54 / -0.77 %, 64 links -0.08 / -0.16
    # / -0.24 %, Richardson(32, 64) within 6.1e-4 (the third mode); e = -6 mm (T = 657 N): 16 links
    # -1.8 / -1.4 / -0.8 %, 32 links -0.70 / -0.62 / -0.48 %, Richardson within 7e-5.
    # Bound on the extrapolation 1e-3 (1.6x the largest measured); on the convergence order, a ratio
    # of errors from 32 to 64 links of at least 2.5 (1/n^2 gives 4).
    span = BARE.length - slack
    theory = tensioned_beam_frequencies(EA * (-slack) / BARE.length, EI, BARE.mass / span, span, 3)
    f = {n: transverse_frequencies(dataclasses.replace(BARE, n_links=n), slack, 3) for n in (16, 32, 64)}
    err = {n: f[n] / theory - 1 for n in f}
    assert np.all(np.abs(err[32]) < 0.01)
    assert np.all(np.abs(err[32]) / np.abs(err[64]) > 2.5)
    richardson = f[64] + (f[64] - f[32]) / 3
    assert richardson == pytest.approx(theory, rel=1e-3)


def heavy_elastica_force(slack, weight_per_length):
    """The horizontal force on the fixed clamp of an extensible, clamped-clamped heavy elastica [N].

    Reference arc length s in [0, L0]; the internal force (on the part before s from the part after)
    n = (-P, V0 + q s), the moment balance EI theta'' = z' n_x - x' n_z, the stretch
    (n . t) / EA; clamped level ends at (0, 0) and (L0 - e, 0). Unknowns P and V0.
    """
    l0, span, q = BARE.length, BARE.length - slack, weight_per_length

    def f(s, y, p):
        th, k, x, z = y
        nx, nz = -p[0], p[1] + q * s
        stretch = 1.0 + (nx * np.cos(th) + nz * np.sin(th)) / EA
        xs, zs = stretch * np.cos(th), stretch * np.sin(th)
        return np.vstack([k, (zs * nx - xs * nz) / EI, xs, zs])

    def bc(ya, yb, p):
        return np.array([ya[0], yb[0], ya[2], ya[3], yb[2] - span, yb[3]])

    s = np.linspace(0.0, l0, 201)
    a = 2 * math.sqrt(slack / l0)  # the sagging first mode's slope amplitude for a small slack
    guess = np.vstack([-a * np.sin(2 * np.pi * s / l0), -a * 2 * np.pi / l0 * np.cos(2 * np.pi * s / l0),
                       s * span / l0, -a * l0 / (2 * np.pi) * (1 - np.cos(2 * np.pi * s / l0))])
    sol = solve_bvp(f, bc, s, guess, p=[4 * np.pi ** 2 * EI / l0 ** 2, -q * l0 / 2], tol=1e-10, max_nodes=100000)
    assert sol.status == 0, sol.message
    return -sol.p[0]  # the panel's pull on the clamp along the span (negative: it pushes)


@pytest.mark.parametrize("slack", [0.0005, 0.006, 0.012])
def test_the_slack_strips_static_force_is_the_heavy_elastica(slack):
    # The slack strip at rest under gravity (the drive's amplitude 0; loss factor 1.5 to settle within
    # the transient), its force at the fixed clamp. Elastica: +14.78, -7.490, -10.813 N (from a pull
    # to a push as the slack grows). Measured chain errors: 16 links 0.45 / 0.30 / 0.28 N, 32 links
    # 0.11 / 0.075 / 0.070 N; Richardson(16, 32) 3.3e-3 / 9e-5 / 8e-5 N. Bound 0.01 N on the
    # extrapolation (3x the largest measured), the order as above.
    heavy = Panel(loss_factor=1.5)
    q = heavy.mass / heavy.length * heavy.gravity
    expect = heavy_elastica_force(slack, q)
    force = {}
    for n in (16, 32):
        run = simulate_panel(dataclasses.replace(heavy, n_links=n), Drive(slack=slack, amplitude=0.0, omega=75.0),
                             duration=0.1, transient=1.2, ramp=0.0)
        assert np.ptp(run.force) < 1e-3  # at rest
        force[n] = float(run.force.mean())
    assert abs(force[16] - expect) / abs(force[32] - expect) > 3.0
    assert force[32] + (force[32] - force[16]) / 3 == pytest.approx(expect, abs=0.01)


def _decrement(panel, slack=0.0):
    """The free decay's logarithmic decrement and damped frequency [Hz], from its refined peaks 2-12."""
    fs = 20000.0
    t, z = free_vibration(panel, slack, 1e-4, 3.2, fs_hz=fs)
    idx, _ = find_peaks(z)
    y0, y1, y2 = z[idx - 1], z[idx], z[idx + 1]
    d = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    tp, zp = t[idx] + d / fs, y1 - 0.25 * (y0 - y2) * d
    tp, zp = tp[2:12], zp[2:12]
    delta = -np.polyfit(np.arange(len(zp)), np.log(zp), 1)[0]
    return delta, 1.0 / np.mean(np.diff(tp))


@pytest.mark.parametrize("eta", [0.1, 0.3])
def test_the_free_decay_gives_back_the_loss_factor(eta):
    # Kelvin-Voigt: a mode of frequency f has the loss factor eta f / f_ref and the decrement
    # pi eta(f) / (1 - zeta^2) with zeta = eta(f_n) / 2. The straight, unstretched strip without
    # gravity rings in its first bending mode (4.33 Hz with 16 links; the beam: 4.38 Hz). Measured: against pi eta(f_d)
    # 3.4e-4 (eta 0.1) and 3.1e-3 (eta 0.3), which is the 1 / (1 - zeta^2) factor; against the exact
    # single-mode decrement 1.2e-6 and 1.3e-5. Bounds: 1e-3 and 1e-2 for pi eta, 1e-4 exact.
    panel = Panel(gravity=0.0, loss_factor=eta, n_links=16)
    delta, fd = _decrement(panel)
    bending = tensioned_beam_frequencies(0.0, EI, BARE.mass / BARE.length, BARE.length, 1)[0]
    assert fd == pytest.approx(bending, rel=0.02)  # the 16-link chain's first mode, 1.2 % low
    assert delta == pytest.approx(math.pi * float(panel.loss_factor_at(fd)), rel=1e-3 if eta < 0.2 else 1e-2)
    fn = fd
    for _ in range(50):
        zeta = math.pi * panel.damping_time * fn
        fn = fd / math.sqrt(1 - zeta * zeta)
    assert delta == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta * zeta), rel=1e-4)


def test_a_stretched_strip_rings_almost_undamped():
    # Under tension the transverse motion's restoring force is mostly the tension's, which the material's
    # damping does not touch (the stretch changes at second order only): only the bending part of the
    # stiffness is damped. e = -6 mm, eta = 0.3: measured decrement 0.079 at 20.2 Hz, 5 % of
    # pi eta(f) = 1.59. Bound: below 10 %, and above half the bending share of the mode's stiffness,
    # (f_bending / f)^2, times it (f_bending: the unstretched strip's first mode, 4.33 Hz).
    panel = Panel(gravity=0.0, loss_factor=0.3, n_links=16)
    delta, fd = _decrement(panel, slack=-0.006)
    full = math.pi * float(panel.loss_factor_at(fd))
    assert delta < 0.1 * full
    bending, _ = _decrement(panel)[::-1]
    assert delta > 0.5 * (bending / fd) ** 2 * full


def test_the_channel_is_a_fourth_order_butterworth():
    # |H(f)| = 1 / sqrt(1 + (f / fc)^8); sosfilt's steady state after the start-up. Measured gains
    # within 2e-4 of it at 0.5, 1 and 2 fc. Bound 2e-3.
    dt, fc = 5e-5, 300.0
    t = np.arange(int(2.0 / dt)) * dt
    for f in (150.0, 300.0, 600.0):
        acc = np.sin(2 * math.pi * f * t)
        out = accelerometer.channel(acc, dt, fc, every=10, start=2000, count=2000)  # the last second
        gain = np.sqrt(2 * np.mean(out ** 2))
        assert gain == pytest.approx(1 / math.sqrt(1 + (f / fc) ** 8), abs=2e-3)


def test_the_statistics_read_the_built_in_peaks():
    # One half-sine pulse per period with a known height, zero elsewhere: the per-period peaks are
    # those heights, and the rms is sqrt(mean(h^2) / 4) (a half-sine over half the period).
    fs, f = 2000.0, 10.0  # 200 samples a period
    rng = np.random.default_rng(1)
    heights = rng.uniform(10.0, 50.0, 64)
    t = np.arange(200) / fs
    pulse = np.where(t < 0.05, np.sin(2 * math.pi * f * t), 0.0)
    acc = np.concatenate([h * G * pulse for h in heights])
    st = accelerometer.statistics(acc, fs, f, 100.0)
    assert st.periods == 64
    assert st.max == pytest.approx(heights.max(), rel=1e-9)
    assert st.p50 == pytest.approx(np.percentile(heights, 50), rel=1e-3)
    assert st.p95 == pytest.approx(np.percentile(heights, 95), rel=1e-3)
    assert st.rms == pytest.approx(math.sqrt(np.mean(heights ** 2) / 4), rel=1e-2)
    assert np.percentile(heights, 95) - st.p95_ci <= st.p95 <= st.max
    assert st.rms_ci > 0


@pytest.mark.parametrize("bad, message", [
    (lambda: Panel(loss_factor=2.0), "panels.loss_factor = 2.0: must be in [0, 2)"),
    (lambda: Panel(loss_factor=-0.1), "panels.loss_factor = -0.1: must be in [0, 2)"),
    (lambda: Panel(n_links=3), "n_links = 3: must be an integer >= 4"),
    (lambda: accelerometer.check_bandwidth(1500.0), "bandwidth 1500.0 Hz: must be in (0, 1000]"),
    (lambda: accelerometer.check_bandwidth(float("nan")), "bandwidth nan Hz: must be in (0, 1000]"),
])
def test_bad_panel_input_is_one_line(bad, message):
    with pytest.raises(ParamError) as info:
        bad()
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_the_cell_of_a_solid_sheet_is_plane_stress():
    # A vanishing slot leaves the plane-stress stiffness E / (1 - nu^2) [[1, nu], [nu, 1]]:
    # measured 6e-7 relative (a 10 um slot). Bound 1e-5.
    from vffs_mj.panel.homogenise import cell_stiffness

    nu = 0.45
    c = cell_stiffness(1e-5, 1e-5, 0.008, 0.026, nu, per_mm=2)
    assert [c.c11, c.c12, c.c22] == pytest.approx([1 / (1 - nu ** 2), nu / (1 - nu ** 2), 1 / (1 - nu ** 2)], rel=1e-5)
    assert c.uniaxial == pytest.approx(1.0, rel=1e-5)


def test_the_slotted_sheets_efficiency_is_meshed_not_assumed():
    # The default slot's cell meshed again: the kept value is what the finite elements give
    # (bound 1e-12: the same computation), below the net-section estimate 0.684 that leaves out the
    # stress's detour around the slot's ends; and the stiffer sheet of a wider ligament (9 mm pitch
    # across: 0.691) and the softer of a narrower (7 mm: 0.602). Between the two estimates lies a
    # net-section's 0.684 - 0.652 = 5 %; a sheet with the slots' detour removed (slots as long as
    # the pitch, the ligaments alone) must give the ligament fraction 5/8 exactly (measured 8e-8).
    from vffs_mj.panel.homogenise import TABLE1_EFFICIENCY, TABLE1_SLOTS, cell_stiffness, slot_efficiency

    eff, change = slot_efficiency(*TABLE1_SLOTS)
    assert eff == pytest.approx(TABLE1_EFFICIENCY, rel=1e-12) and change < 2.5e-4
    assert Panel().ligament_efficiency == TABLE1_EFFICIENCY < Panel().net_section_efficiency - 0.02
    assert slot_efficiency(0.003, 0.020, 0.007, 0.026)[0] < eff < slot_efficiency(0.003, 0.020, 0.009, 0.026)[0]
    strips = cell_stiffness(0.003, 0.026 - 1e-9, 0.008, 0.026, per_mm=4)
    assert strips.uniaxial == pytest.approx(5 / 8, rel=1e-4)
