"""Issue #36 item 3: the throw theory, and particles on a rigid deck in MuJoCo against it."""

import csv
import math

import pytest

import vffs_mj as vf
from vffs_mj.cli import main
from vffs_mj.errors import ParamError
from vffs_mj.particles.rigid import damping_ratio, rebound
from vffs_mj.particles.throw import G, ONE_PERIOD_KV, march, throw

W, BETA = 100.0, math.pi / 4


def _amplitude(kv, incline=0.0):
    return kv * G * math.cos(incline) / (W ** 2 * math.sin(BETA))


def test_the_flight_lasts_one_period_at_kv_sqrt_1_plus_pi_squared():
    # h(2 pi) = 0 with sin(phi) = 1/Kv gives cos(phi) = pi/Kv, so Kv = sqrt(1 + pi^2) = 3.297:
    # the closed form's flight just below it is a whole period to 1e-6; the lift-off phase is
    # asin(1/Kv) (the sin(phi) = 1/Kv).
    th = throw(_amplitude(ONE_PERIOD_KV * (1 - 1e-9)), W, BETA)
    assert th.flight_phase / (2 * math.pi) == pytest.approx(1.0, abs=1e-6)
    assert ONE_PERIOD_KV == pytest.approx(3.2969, abs=1e-4)
    th = throw(_amplitude(2.0), W, BETA)
    assert math.sin(th.liftoff_phase) == pytest.approx(1 / 2.0, rel=1e-12)
    assert throw(_amplitude(0.9), W, BETA).transport_velocity == 0.0  # it never leaves the deck
    with pytest.raises(ParamError, match="march"):
        throw(_amplitude(3.5), W, BETA)


@pytest.mark.parametrize("kv", [1.2, 1.6, 2.0, 2.4, 2.8, 3.2])
@pytest.mark.parametrize("incline", [0.0, math.radians(10.0)])
def test_the_closed_form_equals_the_event_driven_march(kv, incline):
    # Two computations of the point mass: the closed form of one flight a period and a march of
    # stick and flight phases over 200 periods that does not assume one flight a period
    # (positions, not the closed form's transport formula). Measured: equal to 1e-12; bound 1e-9.
    A = _amplitude(kv, incline)
    a, b = throw(A, W, BETA, incline), march(A, W, BETA, incline)
    assert a.transport_velocity == pytest.approx(b.transport_velocity, rel=1e-9)
    assert a.flight_fraction == pytest.approx(b.flight_fraction, rel=1e-9)
    assert a.throw_index == pytest.approx(kv, rel=1e-12)


def test_the_restitution_of_the_clipped_contact():
    # A contact that cannot pull rebounds at 0.135 with critical damping (the linear spring-damper
    # released where its force vanishes: x = t e^-t, F = 0 at t = 2, v = -e^-2); damping_ratio
    # inverts it.
    assert rebound(1.0) == pytest.approx(math.exp(-2.0), rel=1e-6)
    for e in (0.1, 0.3, 0.6):
        assert rebound(damping_ratio(e)) == pytest.approx(e, rel=1e-6)
    assert rebound(damping_ratio(0.0)) < 0.01


@pytest.mark.parametrize("kv, incline, transport, flight", [
    (1.2, 0.0, 0.06, 0.012), (2.0, 0.0, 0.03, 0.012), (3.2, 0.0, 0.025, 0.012), (2.0, math.radians(10.0), 0.03, 0.012)])
def test_one_particle_on_the_rigid_deck_moves_as_the_throw_theory_says(kv, incline, transport, flight):
    # MuJoCo (friction 100, restitution 0: the theory's plastic, non-sliding landing) against the
    # closed form. Measured at the default contact time 1e-4 s: transport -5.0 / -2.3 / -1.8 / -2.2 %,
    # flight fraction -0.0095 / -0.0081 / -0.0053 / -0.0079; bounds 6 / 3 / 2.5 / 3 % and 0.012. The
    # particle is slow to leave a soft contact; the error halves with the contact time (below). The
    # mean force on the deck is the particle's weight normal to it (measured within 0.5 %).
    r = vf.bed(omega=W, amplitude=_amplitude(kv, incline), incline=incline, friction=100.0, restitution=0.0)
    s = r.summary_row()
    th = throw(_amplitude(kv, incline), W, BETA, incline)
    assert s["transport_velocity_m_s"] == pytest.approx(th.transport_velocity, rel=transport)
    assert s["transport_velocity_m_s"] < th.transport_velocity  # the soft contact's late lift-off
    assert abs(s["flight_fraction"] - th.flight_fraction) < flight
    assert s["mean_deck_force_normal_N"] == pytest.approx(s["bed_weight_normal_N"], rel=0.01)


def test_the_error_against_the_theory_halves_with_the_contact_time():
    # Kv = 1.2, the most sensitive case: -5.04 % at 1e-4 s, -2.67 % at 5e-5 s (ratio 0.53); a first
    # order convergence to the rigid contact of the theory. Bounds: ratio in [0.4, 0.65].
    A = _amplitude(1.2)
    th = throw(A, W, BETA).transport_velocity
    errs = [vf.bed(omega=W, amplitude=A, friction=100.0, restitution=0.0, contact_time=ct).transport_velocity / th - 1
            for ct in (1e-4, 5e-5)]
    assert 0.4 < errs[1] / errs[0] < 0.65, errs


def test_vffs_bed_rigid_writes_the_summary_and_refuses_bad_input(tmp_path, capsys):
    out = tmp_path / "bed"
    argv = ["bed", "--deck", "rigid", "--amplitude-mm", f"{1e3 * _amplitude(2.0):.6f}", "--throw-angle",
            f"{BETA:.12f}", "--incline", "0", "--omega", "100", "--particles", "1", "--friction", "100",
            "--restitution", "0", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    row = next(csv.DictReader(open(out / "bed_summary.csv")))
    assert float(row["transport_velocity_m_s"]) == pytest.approx(throw(_amplitude(2.0), W, BETA).transport_velocity,
                                                                 rel=0.03)
    assert 0 < float(row["flight_fraction"]) < 1
    assert float(row["duration_s"]) >= 30 * 2 * math.pi / 100 - 1e-3  # at least 30 periods by default
    assert (out / "bed.png").stat().st_size > 0 and (out / "bed.csv").stat().st_size > 0
    base = ["bed", "--deck", "rigid", "--amplitude-mm", "2", "--omega", "100", "--out"]
    for extra, word in ((["--restitution", "1"], "--restitution 1"), (["--restitution", "-0.1"], "--restitution -0.1"),
                        (["--friction", "x"], "--friction x"), (["--particles", "0"], "particles = 0"),
                        (["--periods", "5"], "at least 12 periods")):
        where = tmp_path / f"bad{len(extra[1])}{extra[0]}"
        code = main([*base, str(where), *extra])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and word in err[0], err
        assert not where.exists()
    code = main(["bed", "--omega", "100", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and "planar" in err[0] and not (tmp_path / "s").exists()  # the 2-DOF screen has no deck
    code = main(["bed", "--deck", "rigid", "--omega", "100", "--out", str(tmp_path / "a")])
    assert code == 2 and "amplitude" in capsys.readouterr().err


def test_the_rigid_deck_in_yade_agrees_with_the_theory_and_the_mujoco_bed():
    # Issue #36 item 2, the small case: Kv = 2, the plastic non-sliding contact, 14 periods, in Yade
    # (Hertz-Mindlin, its own process) and in MuJoCo. Measured: Yade's transport +0.06 % from the
    # theory, its mean height +0.02 %; MuJoCo's transport -2.3 % from Yade's (its softer contact
    # lifts off late), the mean height and the deck reaction's first harmonic within 0.1 %. Bounds
    # 1 %, 1 %, 4 %, 1 %, 1 %.
    from vffs_mj.particles.yade import yade_available

    if yade_available() is None:
        pytest.skip("yade is not installed (apt-get install -y yade; CI has it)")
    A = _amplitude(2.0)
    yade = vf.bed(omega=W, amplitude=A, friction=100.0, restitution=0.0, periods=14, engine="yade").summary_row()
    mj = vf.bed(omega=W, amplitude=A, friction=100.0, restitution=0.0, periods=14).summary_row()
    th = throw(A, W, BETA)
    assert yade["transport_velocity_m_s"] == pytest.approx(th.transport_velocity, rel=0.01)
    assert yade["mean_height_mm"] == pytest.approx(1e3 * th.mean_height, rel=0.01)
    assert mj["transport_velocity_m_s"] == pytest.approx(yade["transport_velocity_m_s"], rel=0.04)
    assert mj["mean_height_mm"] == pytest.approx(yade["mean_height_mm"], rel=0.01)
    assert mj["deck_force_normal_h1_N"] == pytest.approx(yade["deck_force_normal_h1_N"], rel=0.01)
    assert yade["mean_deck_force_normal_N"] == pytest.approx(yade["bed_weight_normal_N"], rel=0.01)


def test_a_bed_of_forty_particles_in_two_layers_agrees_with_yade():
    # 40 particles in 2 layers, friction 0.5 and restitution 0.3 (the defaults), Kv = 2, 14
    # periods: many bouncing, sliding grains. Measured: MuJoCo's transport -1.6 % from Yade's, the
    # mean height -7.0 %, the mean normal force on the deck 1.021 and 1.001 of the bed's weight.
    # Bounds 3 %, 12 % and 3 % (the bed is chaotic: its means over 4 periods scatter by a few %).
    from vffs_mj.particles.yade import yade_available

    if yade_available() is None:
        pytest.skip("yade is not installed (apt-get install -y yade; CI has it)")
    kw = dict(omega=W, amplitude=_amplitude(2.0), particles=40, layers=2, periods=14)
    mj = vf.bed(**kw).summary_row()
    yade = vf.bed(engine="yade", **kw).summary_row()
    assert mj["transport_velocity_m_s"] == pytest.approx(yade["transport_velocity_m_s"], rel=0.03)
    assert mj["mean_height_mm"] == pytest.approx(yade["mean_height_mm"], rel=0.12)
    for s in (mj, yade):
        assert s["mean_deck_force_normal_N"] == pytest.approx(s["bed_weight_normal_N"], rel=0.03)
