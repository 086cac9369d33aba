"""One screen model (issue #32): every capability is written once against the screen protocol
(:mod:`vffs_mj.screens`), so that

* the planar screen's special case (``examples/planar-special-case.toml``: exciter along the deck
  through the centre of mass, no normal offsets, symmetric springs, gravity off) gives the paper's
  2-DOF answer through each capability: sweep (analytic, periodic, Newmark, MuJoCo), chart, design
  (``tests/test_planar_design.py``), robust, run-up, measure and fit;
* the general parts hold against independent computations on both screens, and on an asymmetric
  planar screen with gravity (ASYM below), where the symmetric preset hides sign and offset errors:
  MuJoCo's own kinematics against the planar matrices, scipy's DOP853 against the exact orbits,
  closed forms of harmonic motion against the quantities, complex eigenvalues against the modes.

``analysis/mutations.py`` makes the mutations of the issue's review and runs these tests on them.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import vffs_mj as vf
from vffs_mj.params import PRESETS, load
from vffs_mj.physics import G
from vffs_mj.exact.periodic import orbit_motion
from vffs_mj.screens import as_screen, screen_model

ROOT = Path(__file__).resolve().parent.parent
PAPER = PRESETS["paper"]
PLANAR = PRESETS["paper-planar"]
SPECIAL = load(ROOT / "examples" / "planar-special-case.toml")
STRONG = {"panels.slack": 0.03, "panels.k3": 5e6}  # Fig. 9(b)'s strong case
# Asymmetric in every way the symmetric preset is not: isolation and shear springs off centre, the
# exciter off the centre of mass, gravity on (a constant force, a static sag, no odd symmetry).
ASYM = PLANAR.replace(**{"planar.isolation_along": [-1.0, 1.3], "planar.shear_along": [-0.7, 1.1],
                         "planar.exciter_along": 0.25, "planar.exciter_normal": 0.35, "planar.gravity": True,
                         "panels.slack": 0.004})
# and the floating frame's beams higher: inclined panel chords, each panel its own dead zone
INCLINED = ASYM.replace(**{"planar.beam_normal_floating": 0.08})


def test_each_preset_picks_its_screen_and_every_capability_takes_both():
    assert screen_model(PAPER).kind == "2dof" and screen_model(PLANAR).kind == "planar"
    assert screen_model(PLANAR) is screen_model(PLANAR)  # one model per parameters, cached
    # the planar screen's own answer: all six natural frequencies, where the 2-DOF screen has two
    assert len(vf.natural_frequencies(PLANAR)) == 6 and len(vf.natural_frequencies(PAPER)) == 2
    op = vf.operating_point(vf.periodic_orbit(PLANAR, 100.0))
    assert "centre_main_normal_mm" in op.columns and op.title == screen_model(PLANAR).title
    assert "centre_main_normal_mm" not in vf.operating_point(vf.periodic_orbit(PAPER, 100.0)).columns


# --- the special case through every capability ------------------------------------------------


def test_the_special_case_periodic_sweep_is_the_paper_sweep_in_every_common_column():
    # The exact orbits of the 12-state system whose normal and pitch motion decouple: the same
    # closed form. Measured: B1, B2 4e-15 relative; the quantity columns 5e-9 (the screens read
    # their orbits at 2048 and 720 samples a period: the parabolas' error, (pi/720)^4 = 4e-10 of a
    # sinusoid's peak, more at the panels' kinks).
    omegas = [40.0, 98.6, 115.0, 130.0]
    a = vf.sweep(PAPER, omegas, method="periodic").curve("periodic", "grid")
    b = vf.sweep(SPECIAL, omegas, method="periodic").curve("periodic", "grid")
    np.testing.assert_allclose(b.B1, a.B1, rtol=1e-9)
    np.testing.assert_allclose(b.B2, a.B2, rtol=1e-9)
    for name in a.quantity_columns:
        np.testing.assert_allclose(b.quantity(name), a.quantity(name), rtol=3e-8, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(b.panels, a.panels, rtol=3e-8, atol=1e-12)


@pytest.mark.parametrize("method,rtol,rtol_q", [("newmark", 1e-9, 1e-9), ("mujoco", 2e-4, 3e-3)])
def test_the_special_case_marching_sweeps_are_the_paper_sweeps(method, rtol, rtol_q):
    # One method marching the two models of one motion. Newmark integrates the screens' equations,
    # which decouple: measured identical (0.0). MuJoCo steps two MJCFs (six joints with hinges, the
    # planar one; two slides): measured 1.5e-5 on B1 and B2 and 6e-4 on the quantities (from the
    # samples of the last period, whose step the fastest mode sets differently in each MJCF).
    omegas = [60.0, 100.0, 120.0]
    a = vf.sweep(PAPER, omegas, method=method, direction="up").curve(method, "up")
    b = vf.sweep(SPECIAL, omegas, method=method, direction="up").curve(method, "up")
    assert np.all(a.converged) and np.all(b.converged)
    np.testing.assert_allclose(b.B1, a.B1, rtol=rtol)
    np.testing.assert_allclose(b.B2, a.B2, rtol=rtol)
    for name in ("a1_g", "a2_g", "F_foundation_N", "F_panel_N"):
        np.testing.assert_allclose(b.quantity(name), a.quantity(name), rtol=rtol_q, err_msg=name)


@pytest.mark.parametrize("extra", [{}, STRONG], ids=["paper", "strong"])
def test_the_general_linearization_is_the_papers_closed_form(extra):
    # vffs_mj.linearization (any screen: pseudo-arclength continuation of |h . X| = S)
    # on the paper's screen and on the planar special case, against eq. (17)-(19)'s closed form
    # (vffs_mj.analytic: the roots of a quartic in w^2), every branch at every grid frequency.
    # Measured: 2e-15 relative (both solve |h . X(S)| = S to round-off at the grid frequencies).
    from vffs_mj.analytic import analytic_curve as closed_form
    from vffs_mj.linearization import general_curve as general

    omegas = np.array([60.0, 100.0, 110.0, 115.0, 118.0, 130.0])
    ref = closed_form(PAPER.replace(**extra), omegas)
    for params in (PAPER.replace(**extra), SPECIAL.replace(**extra)):
        got = general(as_screen(params), omegas)
        for w in omegas:
            r, g = ref.omega == w, got.omega == w
            assert r.sum() == g.sum() and r.sum() in (1, 3), (w, r.sum(), g.sum())
            for field in ("B1", "B2"):
                np.testing.assert_allclose(np.sort(getattr(got, field)[g]), np.sort(getattr(ref, field)[r]),
                                           rtol=1e-8, err_msg=(params.kind, field, w))
            order_r, order_g = np.argsort(ref.B2[r]), np.argsort(got.B2[g])
            assert list(got.stable[g][order_g]) == list(ref.stable[r][order_r])


def test_the_analytic_rows_are_the_harmonic_motions_quantities():
    # The equivalent linearization's rows of any screen (the planar special case here) carry the
    # quantities of the harmonic motion x = Im(X e^(i w t)). In closed form from its amplitudes:
    # |x''| peaks at w^2 B; the isolation springs' force at B1 |k1x + i w c1x|; the panels at
    # k (B2 - e) each. Measured: 1.4e-10 relative (parabolic peaks of 720 samples of a sinusoid:
    # (pi/720)^4 = 3.6e-10); the pulling fraction to its four crossings' sampling, 4/720.
    s = PAPER.screen
    k, e = PAPER.panels.stiffness, PAPER.panels.slack
    c = vf.sweep(SPECIAL, [60.0, 100.0, 130.0], method="analytic").curve("analytic")
    w = c.omega
    X1 = c.B1 * np.exp(-1j * c.beta1)
    X2 = c.B2 * np.exp(-1j * c.beta2)
    want = {"a1_g": w ** 2 * c.B1 / G, "a2_g": w ** 2 * c.B2 / G, "a3_g": w ** 2 * np.abs(X1 - X2) / G,
            "X3_mm": np.abs(X1 - X2) * 1e3, "F_foundation_N": c.B1 * np.abs(s.k1x + 1j * w * s.c1x),
            "F_shear_N": c.B2 * np.abs(s.k2x + 1j * w * s.c2x), "F_panel_N": k * np.maximum(c.B2 - e, 0.0),
            # some panel pulls while |x2| > e: all of the period but 4 arcsin(e/B2) / (2 pi) of it
            "stretched_fraction": np.where(c.B2 > e, 1 - 2 * np.arcsin(np.minimum(e / c.B2, 1)) / np.pi, 0.0)}
    for name, value in want.items():
        # the panel's force k (B2 - e) carries B2's error, k B2 (pi/720)^4, as an absolute one
        atol = 4 / 720 if "fraction" in name else (k * c.B2.max() * 1e-9 if name == "F_panel_N" else 0)
        np.testing.assert_allclose(c.quantity(name), value, rtol=1e-9, atol=atol,
                                   err_msg=name)


def test_the_special_case_chart_has_the_paper_charts_cusp():
    # Fig. 9(b)'s jump closes at a cusp in (slack, w): the fold curves of both screens meet there.
    # Measured: the same cusp to 3e-14 (slack) and 2e-14 (w) relative.
    from vffs_mj.exact.chart import operating_chart

    charts = [operating_chart(p.replace(**STRONG), "panels.slack", 0.025, 0.04, (95.0, 130.0), operating=115.0)
              for p in (PAPER, SPECIAL)]
    (a,), (b,) = (c.cusps for c in charts)
    assert 0.03 < a.value < 0.04
    assert b.value == pytest.approx(a.value, rel=1e-9) and b.omega == pytest.approx(a.omega, rel=1e-9)


def test_the_special_case_robust_study_has_the_paper_statistics():
    # The same seed draws the same screens; each sample's orbit is the paper's. Measured: 1e-14.
    scatter = {"screen.k2x": "10%", "panels.slack": 0.001}
    a = vf.robust(PAPER, 100.0, 4, scatter=scatter, seed=2, workers=0)
    b = vf.robust(SPECIAL, 100.0, 4, scatter=scatter, seed=2, workers=0)
    np.testing.assert_array_equal(a.values, b.values)
    for name in ("B1_mm", "B2_mm", "a1_g", "F_foundation_N"):
        np.testing.assert_allclose([r[name] for r in b.rows], [r[name] for r in a.rows], rtol=1e-9, err_msg=name)
    assert a.p_multi_valued == b.p_multi_valued


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same run-up (10 s to 98.6 rad/s) of the paper's screen and of the special case, and the
    paper-planar screen's, each with its accelerometer file."""
    out = tmp_path_factory.mktemp("runs")
    result = {}
    for name, params in (("paper", PAPER), ("special", SPECIAL), ("planar", PLANAR)):
        run = vf.run_up(params, to_omega=98.6, ramp_time=10.0)
        result[name] = (run, run.to_csv(out / f"{name}.csv"))
    return result


def test_the_special_case_run_up_is_the_paper_run_up(runs):
    # One rotor on the paper's frame, a geared pair of half the unbalance each on the planar one
    # (their normal forces cancel): the same motion. Measured: rotor speed 3e-7 relative, x1 and x2
    # 1.8e-6 of their peaks, the final speed 1e-10 (the two MJCFs' round-off through 10 s of RK4).
    (a, _), (b, _) = runs["paper"], runs["special"]
    np.testing.assert_array_equal(a.time, b.time)
    assert np.abs(b.rotor_speed - a.rotor_speed).max() <= 1e-5 * a.rotor_speed.max()
    for x, y in ((a.x1, b.x1), (a.x2, b.x2)):
        assert np.abs(y - x).max() <= 1e-4 * np.abs(x).max()
    assert abs(b.final_speed() - a.final_speed()) <= 1e-5 * a.final_speed()


def _per_revolution(run):
    """Half the peak-to-peak of x1 and x2 over each revolution of the rotor (computed here)."""
    rev = np.floor(run.rotor_angle / (2 * np.pi))
    edges = np.nonzero(np.diff(rev))[0] + 1
    w = np.array([run.rotor_speed[s:e].mean() for s, e in zip(edges[:-1], edges[1:])])
    b1 = np.array([0.5 * np.ptp(run.x1[s:e + 1]) for s, e in zip(edges[:-1], edges[1:])])
    b2 = np.array([0.5 * np.ptp(run.x2[s:e + 1]) for s, e in zip(edges[:-1], edges[1:])])
    return w, b1, b2


def test_measure_takes_each_screens_accelerometers(runs):
    # The special case's record through the special screen is the paper's record through the
    # paper's screen (the same channels a1, a3; measured 5e-7). The planar screen's record, read
    # through its twelve feed/centre/discharge channels (a1 and a3 dropped), gives back the run's
    # own x1 and x2 per revolution: measured worst 1.1 % over 40-95 rad/s (tolerance 3 %, that of
    # tests/test_measure.py on the paper's screen).
    from vffs_mj.machine.measurement import AccelerationRecord

    m = {name: vf.measure(vf.read_accelerations(path, p), p)
         for name, p in (("paper", PAPER), ("special", SPECIAL)) for path in [runs[name][1]]}
    np.testing.assert_allclose(m["special"].curve.B1, m["paper"].curve.B1, rtol=1e-5)
    np.testing.assert_allclose(m["special"].curve.B2, m["paper"].curve.B2, rtol=1e-5)

    run, path = runs["planar"]
    record = vf.read_accelerations(path, PLANAR)
    assert len(record.channels) == 12
    record = AccelerationRecord(time=record.time, a1=None, a3=None, speed=record.speed, source=record.source,
                                channels=record.channels)
    c = vf.measure(record, PLANAR).curve
    tw, tb1, tb2 = _per_revolution(run)
    band = (c.omega >= 40) & (c.omega <= 95)
    assert band.sum() > 30
    for got, ref in ((c.B1, tb1), (c.B2, tb2)):
        err = got[band] / np.interp(c.omega[band], tw, ref) - 1
        assert np.abs(err).max() < 0.03, np.abs(err).max()


def test_fit_calibrates_either_screen():
    # Noise-free exact orbits of a known screen as the data. The special case's fit is the paper's
    # (measured identical); the planar fit returns the planar screen's own exciter angle and shear
    # stiffness (measured 1.0e-6 and 1.1e-7 relative; tolerance 1e-4, as tests/test_fit.py's exact-data fit).
    grid = np.linspace(70.0, 125.0, 12)
    data = vf.sweep(PAPER.replace(**{"screen.k2x": 3.0e6}), grid, method="periodic")
    a = vf.fit(data, PAPER, ["screen.k2x"], starts=0)
    b = vf.fit(data, SPECIAL, ["screen.k2x"], starts=0)
    assert b.value("screen.k2x") == pytest.approx(a.value("screen.k2x"), rel=1e-8)
    truth = PLANAR.replace(**{"planar.exciter_angle": 0.9, "screen.k2x": 3.0e6})
    planar = vf.fit(vf.sweep(truth, grid, method="periodic"), PLANAR, ["planar.exciter_angle", "screen.k2x"],
                    starts=0)
    assert planar.value("planar.exciter_angle") == pytest.approx(0.9, rel=1e-4)
    assert planar.value("screen.k2x") == pytest.approx(3.0e6, rel=1e-4)


# --- the general parts against independent computations -----------------------------------------


def _mujoco_linearization(params):
    """M, K, C, the gravity force at rest and the exciter's force direction in the MJCF's joint
    coordinates, and the panel tendons' length change per joint motion, all from MuJoCo's own
    kinematics of the MJCF (finite differences of its passive forces and tendon lengths)."""
    import mujoco

    from vffs_mj.planar.mjcf import planar_xml

    m = mujoco.MjModel.from_xml_string(planar_xml(params, drive="force"))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    gravity = -d.qfrc_bias.copy()  # at rest: gravity's generalised force only
    K, C, R = np.zeros((m.nv, m.nv)), np.zeros((m.nv, m.nv)), np.zeros((params.panels.count, m.nv))
    h = 1e-7
    for j in range(m.nv):
        f, lengths = [], []
        for s in (h, -h):
            d.qpos[:], d.qvel[:] = 0, 0
            d.qpos[j] = s
            mujoco.mj_forward(m, d)
            f.append(d.qfrc_passive.copy())
            lengths.append(d.ten_length[-params.panels.count:].copy())
        K[:, j] = -(f[0] - f[1]) / (2 * h)
        R[:, j] = (lengths[0] - lengths[1]) / (2 * h)
        d.qpos[:], d.qvel[:] = 0, 0
        d.qvel[j] = 1e-3
        mujoco.mj_forward(m, d)
        C[:, j] = -d.qfrc_passive / 1e-3
    d.qpos[:], d.qvel[:] = 0, 0
    d.ctrl[:] = 1.0
    mujoco.mj_forward(m, d)
    force = d.qfrc_actuator.copy()
    return M, K, C, gravity, force, R


@pytest.mark.parametrize("params", [PLANAR, ASYM, INCLINED], ids=["paper-planar", "asymmetric-gravity", "inclined"])
def test_the_planar_matrices_are_mujocos_kinematics(params):
    # The planar model (vffs_mj.planar.model: small-rotation Jacobians of the spring, panel and
    # exciter points) against MuJoCo's own kinematics of the MJCF (hinges, slides, sites, a tilted
    # deck under world gravity). Measured: M, K, C to 2e-16 of their largest entries (the springs
    # are fixed tendons, linear in the joints); gravity 1.5e-13; the exciter's force 8e-13; the
    # panels' rows 1.4e-9 of the largest (second order in the 1e-7 displacement).
    from vffs_mj.planar.model import TO_JOINTS

    screen = screen_model(params)
    Ti = np.linalg.inv(TO_JOINTS)
    M, K, C, gravity, force, R = _mujoco_linearization(params)
    to_joints = lambda A: Ti.T @ A @ Ti  # noqa: E731  (q = T^-1 u: the joints' matrices)
    np.testing.assert_allclose(M, to_joints(screen.M), rtol=1e-10, atol=1e-9)
    assert np.abs(K - to_joints(screen.K)).max() <= 1e-10 * np.abs(screen.K).max()
    assert np.abs(C - to_joints(screen.C)).max() <= 1e-10 * np.abs(screen.C).max()
    np.testing.assert_allclose(gravity, Ti.T @ screen.weight, rtol=1e-9, atol=1e-9)
    assert bool(params.planar.gravity) == bool(np.any(screen.weight))
    # the actuator's gear is m0 r along the exciter's line, its ctrl w^2 sin(w t): ctrl 1 gives f
    np.testing.assert_allclose(force, Ti.T @ screen.forcing, rtol=1e-9, atol=1e-12)
    assert np.abs(R - screen.rows @ Ti).max() <= 1e-7 * np.abs(screen.rows).max()


def _rhs(screen, w):
    """The screen's equations as a first-order system, each panel's one-sided force written here
    from its row (not through the dead zones the exact method groups)."""
    m = screen.m
    Minv = np.linalg.inv(screen.M)

    def rhs(t, y):
        q, v = y[:m], y[m:]
        tension = screen.stiffness * np.maximum(screen.rows @ q - screen.slack, 0.0)
        f = screen.forcing * w * w * np.sin(w * t) + screen.weight - screen.C @ v - screen.K @ q - tension @ screen.rows
        return np.concatenate([v, Minv @ f])

    return rhs


def _dop853_period(screen, w, y0):
    """One period of the screen's equations (:func:`_rhs`) integrated by scipy's DOP853."""
    T = 2 * np.pi / w
    return solve_ivp(_rhs(screen, w), (0, T), y0, method="DOP853", rtol=1e-12, atol=1e-15, max_step=T / 400).y[:, -1]


@pytest.mark.parametrize("params,w", [(PAPER, 100.0), (PAPER.replace(**STRONG), 118.0), (ASYM, 100.0),
                                      (ASYM, 125.0), (INCLINED, 105.0)],
                         ids=["paper", "paper-strong", "asym-100", "asym-125", "inclined"])
def test_exact_orbits_return_under_dop853(params, w):
    # The orbit's state after one period of scipy's DOP853 on the equations: back where it
    # started, for every stable orbit. A gravity-loaded screen has no odd symmetry: an orbit shot
    # on the half-period map would not return. Measured: 2e-15 .. 1.8e-11 relative.
    screen = as_screen(params)
    if screen.zones.count == 1:
        stable = [o for o in vf.solutions_at(params, [w]).orbits[0] if o.stable]
    else:  # eight dead zones: one orbit (the frequency continuation to w would take 20 s)
        stable = [vf.periodic_orbit(params, w)]
    assert stable and all(o.stable and o.converged for o in stable)
    D = screen.weights(w)
    rhs = _rhs(screen, w)
    for o in stable:
        yT = _dop853_period(screen, w, o.state0)
        assert np.linalg.norm(D * (yT - o.state0)) <= 1e-8 * np.linalg.norm(D * o.state0)
        # the accelerations the quantities are read from (a1_g, a3_g, ...) are the equations' own at
        # the orbit's samples, the constant force (gravity) included. Measured: 6e-16 relative.
        motion = orbit_motion(o, 256)
        a_ref = np.array([rhs(t, np.concatenate([q, v]))[screen.m:] for t, q, v in zip(motion.t, motion.q, motion.v)])
        assert np.abs(motion.a - a_ref).max() <= 1e-9 * np.abs(a_ref).max()


@pytest.mark.parametrize("method,bound", [("newmark", 2e-3), ("mujoco", 2e-3)])
def test_marching_rows_of_the_asymmetric_screen_are_its_exact_orbits(method, bound):
    # B1, B2 and the normal motion at the centre of the main frame of the marching rows against the
    # exact orbits (the orbits themselves held by DOP853 above). Measured: Newmark 7.2e-4 on B1 and
    # 8.5e-4 on a1_g (100 rad/s, near B1's antiresonance); MuJoCo 9.0e-4 on B1 and B2, 1.3e-3 on
    # the normal motion. MuJoCo's error does not shrink with the step (1.86e-3 on B1 at 100 rad/s
    # with 48 and with 192 steps a period when the chords are inclined): the MJCF turns through
    # finite rotations (the exciter's line turns with the frame's 0.4-0.9 mrad pitch), the exact
    # model through small ones. On the symmetric preset: 4.5e-4 (tests/test_planar.py).
    omegas = [60.0, 100.0, 125.0]
    curve = vf.sweep(ASYM, omegas, method=method, direction="up").curve(method, "up")
    exact = vf.sweep(ASYM, omegas, method="periodic").curve("periodic", "grid")
    assert np.all(curve.converged)
    for name in ("B1", "B2"):
        np.testing.assert_allclose(getattr(curve, name), getattr(exact, name), rtol=bound, err_msg=name)
    for name in ("centre_main_normal_mm", "main_pitch_mrad", "a1_g"):
        np.testing.assert_allclose(curve.quantity(name), exact.quantity(name), rtol=2 * bound, err_msg=name)


@pytest.mark.parametrize("params", [PAPER, PLANAR, ASYM], ids=["paper", "paper-planar", "asymmetric"])
def test_modal_damping_ratios_against_the_complex_eigenvalues(params):
    # The modes' damping ratios v'Cv / (2 w v'Mv) on the undamped modes, against an independent
    # method: the eigenvalues lambda of the damped first-order system, zeta = -Re(lambda)/|lambda|.
    # They differ by the damping's coupling of the modes, second order in it. Measured: 1.2e-3
    # relative at most, tolerance 1e-2; doubling zeta is off by 100 %.
    screen = screen_model(params)
    modes = vf.modes(params)
    for state, K in (("slack", screen.slack_stiffness()), ("stretched", screen.stretched_stiffness())):
        n = screen.m
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(screen.M, K), -np.linalg.solve(screen.M, screen.C)]])
        lam = np.linalg.eigvals(A)
        lam = lam[lam.imag > 0]
        lam = lam[np.argsort(np.abs(lam))]
        zeta = -lam.real / np.abs(lam)
        got = np.array([z for s, z in zip(modes.state, modes.damping_ratio) if s == state])
        np.testing.assert_allclose(got, zeta, rtol=1e-2, err_msg=state)


def _linear(params):
    return params.replace(**{"panels.count": 0})


@pytest.mark.parametrize("params", [PAPER, PLANAR, ASYM], ids=["paper", "paper-planar", "asymmetric"])
def test_forces_of_a_linear_screen_in_closed_form(params):
    # Without panels the orbit is the linear response X = (K - w^2 M + i w C)^-1 f w^2 solved here,
    # and each spring group's force is (k + i w c) times its displacement's amplitude: the peak of a
    # rotating resultant is the largest singular value of [Re F, Im F] (sampled finely here); under
    # gravity the springs also carry the frames' weight, k times the static sag K^-1 g, solved here.
    # The damping carries 16 % of the isolation force at 100 rad/s, so leaving it out shows.
    # Measured: 4e-10 relative (the resultant's peak sampled at 20,001 angles here).
    from vffs_mj.planar.model import planar_model

    p = _linear(params)
    screen = screen_model(p)
    w = 100.0
    X = np.linalg.solve(screen.K - w * w * screen.M + 1j * w * screen.C, screen.forcing * w * w)
    op = vf.operating_point(vf.periodic_orbit(p, w))
    theta = np.linspace(0, 2 * np.pi, 20001)

    s = p.screen
    if p.planar is None:
        assert op.values["F_foundation_N"] == pytest.approx(abs(X[0]) * abs(s.k1x + 1j * w * s.c1x), rel=1e-6)
        assert op.values["F_shear_N"] == pytest.approx(abs(X[1]) * abs(s.k2x + 1j * w * s.c2x), rel=1e-6)
        return
    m = planar_model(p)
    k, c = m.isolation_stiffness, m.isolation_damping
    q0 = np.linalg.solve(m.K, m.weight)
    spring = [(k + 1j * w * c) * (G_i @ X) for G_i in m.isolation]
    static = [k * (G_i @ q0) for G_i in m.isolation]
    for i, (F, F0) in enumerate(zip(spring, static)):  # max |a + b cos(.)| = |a| + |b|
        assert op.values[f"foundation{i + 1}_along_N"] == pytest.approx(abs(F0[0]) + abs(F[0]), rel=1e-6)
        assert op.values[f"foundation{i + 1}_normal_N"] == pytest.approx(abs(F0[1]) + abs(F[1]), rel=1e-6)
    resultant = np.linalg.norm(sum(static) + np.real(np.outer(np.exp(1j * theta), sum(spring))), axis=1).max()
    assert op.values["F_foundation_N"] == pytest.approx(resultant, rel=1e-6)


@pytest.mark.parametrize("params", [PLANAR, ASYM], ids=["paper-planar", "asymmetric"])
def test_trajectory_ellipses_of_a_linear_screen(params):
    # The measuring points' first-harmonic ellipse: on a linear screen the motion is that ellipse,
    # so its half-axes are the largest and the smallest distance of the sampled path from its
    # centre, its angle that of the farthest point (computed here, from X, not through measures.py).
    # Measured: 8e-7 relative at most, on a minor axis (the path sampled at 200,001 angles here).
    from vffs_mj.planar.model import planar_model

    p = _linear(params)
    screen, m = screen_model(p), planar_model(p)
    w = 100.0
    X = np.linalg.solve(screen.K - w * w * screen.M + 1j * w * screen.C, screen.forcing * w * w)
    op = vf.operating_point(vf.periodic_orbit(p, w))
    theta = np.linspace(0, 2 * np.pi, 200001)
    for place in ("feed", "centre", "discharge"):
        for f, frame in enumerate(("main", "floating")):
            path = np.real(np.outer(np.exp(1j * theta), m.place(place, f) @ X))
            r = np.linalg.norm(path, axis=1)
            key = f"{place}_{frame}"
            assert op.values[f"{key}_major_mm"] == pytest.approx(r.max() * 1e3, rel=1e-6), key
            assert op.values[f"{key}_minor_mm"] == pytest.approx(r.min() * 1e3, rel=1e-5, abs=1e-9), key
            far = path[np.argmax(r)]
            angle = np.arctan2(far[1], far[0])
            angle = (angle + np.pi / 2) % np.pi - np.pi / 2  # an axis: in (-pi/2, pi/2]
            got = op.values[f"{key}_angle_rad"]
            assert min(abs(got - angle), np.pi - abs(got - angle)) < 1e-3, key
            assert op.values[f"{key}_along_mm"] == pytest.approx(np.abs(path[:, 0]).max() * 1e3, rel=1e-6)
            assert op.values[f"{key}_normal_mm"] == pytest.approx(np.abs(path[:, 1]).max() * 1e3, rel=1e-6)


# --- what a user sees ---------------------------------------------------------------------------


@pytest.mark.parametrize("preset", ["paper", "paper-planar"])
def test_a_one_frequency_periodic_sweep_has_one_row_per_orbit_and_no_warning(preset, tmp_path):
    # Issue #32 ("Also"): the continued curve of a one-frequency grid is the grid's orbits; it
    # wrote each twice (direction "" and grid), and the planar figure warned "No artists".
    import csv
    import warnings

    from vffs_mj.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["sweep", "--preset", preset, "--method", "periodic", "--omega", "100", "--out",
                     str(tmp_path), "--quiet"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    assert len(rows) == len(vf.solutions_at(PRESETS[preset], [100.0]).orbits[0]) == 1
    assert rows[0]["direction"] == "grid"


def test_the_trajectories_figure_draws_the_frequency_it_names():
    # plot_trajectories(result, w) named w in its title but drew the sweep's operating motion (another
    # frequency): a w without that motion is drawn as its row's first-harmonic ellipse.
    from vffs_mj.planar.plotting import plot_trajectories

    r = vf.sweep(PLANAR, [60.0, 116.0], method="periodic")
    assert r.motion.omega == 116.0
    c = r.curve("periodic", "grid")
    fig = plot_trajectories(r, 60.0)
    x, y = fig.axes[0].lines[0].get_data()  # the feed end, main frame
    major = c.quantity("feed_main_major_mm")[0]
    assert np.hypot(x, y).max() == pytest.approx(major, rel=1e-3)
    fig = plot_trajectories(r)  # the operating motion itself
    x, y = fig.axes[0].lines[0].get_data()
    assert 0.5 * np.ptp(x) == pytest.approx(c.quantity("feed_main_along_mm")[1], rel=1e-3)


def test_every_command_takes_the_planar_screen(tmp_path):
    # Issue #32 item 3: chart, robust, study, runup, rundown, measure, fit and panel operating
    # refused a planar config. Each runs on paper-planar and writes its files; the values are the
    # capabilities' own (held above and in their tests): here the planar answer must be the
    # planar screen's, not the paper's.
    import csv

    from vffs_mj.cli import main

    def run(*argv):
        assert main([*argv, "--preset", "paper-planar", "--quiet"]) == 0, argv

    run("robust", "--omega", "100", "--samples", "3", "--scatter", "screen.k2x=5%", "--out", str(tmp_path / "rb"))
    rows = list(csv.DictReader(open(tmp_path / "rb" / "robust.csv")))
    assert len(rows) == 3 and "centre_main_normal_mm" in rows[0]
    run("runup", "--to", "98.6", "--ramp", "5", "--out", str(tmp_path / "ru"))
    run("rundown", "--from", "98.6", "--ramp", "5", "--out", str(tmp_path / "rd"))
    header = open(tmp_path / "ru" / "runup.csv").readline()
    assert "rotor2_speed_rad_s" in header and "feed_main_normal_g" in header  # the geared pair, the channels
    run("measure", str(tmp_path / "ru" / "runup.csv"), "--out", str(tmp_path / "me"))
    assert (tmp_path / "me" / "sweep.csv").exists()
    truth = PLANAR.replace(**{"planar.exciter_angle": 0.9})
    vf.sweep(truth, np.linspace(70.0, 125.0, 12), method="periodic").to_csv(tmp_path / "truth.csv")
    run("fit", str(tmp_path / "truth.csv"), "--fit", "planar.exciter_angle", "--out", str(tmp_path / "fit"))
    (row,) = list(csv.DictReader(open(tmp_path / "fit" / "fit_params.csv")))
    assert float(row["value"]) == pytest.approx(0.9, rel=1e-4)  # the planar parameter, fitted
    run("study", "slack", "--quick", "--out", str(tmp_path / "st"))
    run("panel", "operating", "--omega", "100", "--out", str(tmp_path / "po"))
    worst = list(csv.DictReader(open(tmp_path / "po" / "panels_operating.csv")))
    assert len(worst) == PLANAR.panels.count
