"""The planar screen's exciter as rotors (issue #23 item 1): a counter-rotating pair of eccentric
rotors on the main frame, geared on the [exciter] motor or on twin motors, in the MJCF of
vffs_mj.planar.mjcf; at a constant speed the geared pair is the force drive."""

import csv
import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from vffs_mj.exact.periodic import orbit_motion, periodic_orbit
from vffs_mj.mj.engine import simulate
from vffs_mj.params import PRESETS, ParamError
from vffs_mj.planar.mjcf import planar_xml
from vffs_mj.results import ROTOR_COLUMNS


def planar_simulate(params, omega, duration):
    """A rotor drive's run from the exact orbit (the one stable orbit at w: branch 'lower')."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="branch 'lower'")
        return simulate(params, omega, duration, branch="lower")

PLANAR = PRESETS["paper-planar"]
STIFF = {"exciter.kv": 1000.0, "exciter.torque_limit": 1e4}
"""A motor stiff enough to hold the speed (ripple +-0.04 %), soft enough for RK4 at 96 steps a period."""


def _amplitude_error(series, params, omega, angle_turn=0.0):
    """Largest difference of the six first-harmonic amplitudes of the run's last period from the exact
    orbit of the force drive at the rotors' mean speed (its line turned by ``angle_turn``), over the
    largest; pitches times the half deck (metres at the ends)."""
    n = round(2 * math.pi / omega / (series.time[1] - series.time[0]))
    speed = float(series.rotor[-n:, 1:3].mean())
    ref = params.replace(**{"planar.exciter_drive": "force",
                            "planar.exciter_angle": params.planar.exciter_angle + angle_turn})
    orbit = periodic_orbit(ref, speed)
    exact = orbit_motion(orbit, n=n).q
    arm = np.array([1, 1, 0.5 * params.planar.deck_length, 1, 1, 0.5 * params.planar.deck_length])
    got = np.abs(np.fft.rfft(series.q[-n:], axis=0)[1]) * arm
    want = np.abs(np.fft.rfft(exact, axis=0)[1]) * arm
    return float(np.abs(got - want).max() / want.max())


def test_the_frame_with_its_rotors_keeps_the_models_mass_centre_and_inertia():
    # mjcf/planar/README.md: the main body keeps m1 + m3/2 - m0, moved so that with the rotors at
    # angle phi the frame's centre of mass is (m0 r sin(phi) / (m1 + m3/2)) e_b from the joints
    # and its pitch inertia I1 + 2 m0 r sin(phi) (s . e_b); MuJoCo's composite inertia against that.
    params = PLANAR.replace(**{"planar.exciter_drive": "rotor"})
    m = mujoco.MjModel.from_xml_string(planar_xml(params))
    d = mujoco.MjData(m)
    s, p = params.screen, params.planar
    e_b = np.array([math.cos(p.exciter_angle), 0.0, math.sin(p.exciter_angle)])
    shaft = np.array([p.exciter_along, 0.0, p.exciter_normal])
    pitch = m.joint("main_pitch").dofadr[0]
    for phi in (0.0, 0.7, 2.0, -1.3):
        d.qpos[m.joint("rotor1").qposadr[0]] = d.qpos[m.joint("rotor2").qposadr[0]] = phi
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        deck = m.body("deck").id
        centre = d.xmat[deck].reshape(3, 3).T @ (d.subtree_com[m.body("main_frame").id] - d.xpos[deck])
        assert np.allclose(centre, s.m0 * s.r * math.sin(phi) / s.main_mass * e_b, atol=1e-12)
        assert M[0, 0] == pytest.approx(s.main_mass, rel=1e-12)
        assert M[pitch, pitch] == pytest.approx(p.main_inertia + 2 * s.m0 * s.r * math.sin(phi) * (shaft @ e_b), rel=1e-10)


def test_the_geared_pair_on_a_stiff_motor_is_the_force_drive():
    # Started on the exact orbit with the rotors at angle 0 turning at w: after 30 periods the six
    # first harmonics are the exact orbit's at the rotors' mean speed (the force drive's model).
    # Measured 2.2e-5 of the largest (finite rotations and RK4, as the force drive's own MuJoCo
    # run: tests/test_planar.py); bound 2e-4. The gears hold to 5e-6 rad (MuJoCo's equality at its
    # stiffest, a time constant of two steps); bound 2e-5.
    omega = 100.0
    params = PLANAR.replace(**{"planar.exciter_drive": "rotor", **STIFF})
    series = planar_simulate(params, omega, 30 * 2 * math.pi / omega)
    assert np.abs(series.rotor[:, 3]).max() < 2e-5
    assert _amplitude_error(series, params, omega) < 2e-4
    # and it starts on the orbit, in phase: the first period's complex first harmonics are the
    # exact orbit's (measured 2.1e-3 of the largest, the motor's slip setting in; the rotors
    # started 0.5 rad off give 14 %); bound 1e-2
    n = round(2 * math.pi / omega / (series.time[1] - series.time[0]))
    exact = np.roll(orbit_motion(periodic_orbit(params, omega), n=n).q, -1, axis=0)
    arm = np.array([1, 1, 0.5 * params.planar.deck_length, 1, 1, 0.5 * params.planar.deck_length])
    got, want = np.fft.rfft(series.q[:n], axis=0)[1] * arm, np.fft.rfft(exact, axis=0)[1] * arm
    assert np.abs(got - want).max() < 1e-2 * np.abs(want).max()
    # the pair's force along the line: m0 r w^2 sin(phi) at the speed it turns (measured 1.1e-4)
    amplitude = 2 * np.abs(np.fft.rfft(series.exciter_force[-n:]))[1] / n
    assert amplitude == pytest.approx(params.screen.unbalance * series.rotor[-n:, 1].mean() ** 2, rel=1e-3)


def test_twin_motors_drive_the_force_turned_by_half_their_phase_difference():
    # Not geared, the rotors drift apart in phase; a phase difference d turns the pair's resultant
    # by -d/2 (rotor 2 lagging). With stiff motors the drift is slow, and the motion after 3 s is
    # the exact orbit of the force drive on the turned line: measured 4.6e-4 of the largest
    # harmonic (the drift: the orbit is not quite periodic) at a phase difference of 0.19 rad;
    # bound 3e-3. On the unturned line the difference is 6.6 %, on the line turned the other way 15 %.
    omega = 100.0
    params = PLANAR.replace(**{"planar.exciter_drive": "twin-motors", **STIFF})
    series = planar_simulate(params, omega, 3.0)
    n = round(2 * math.pi / omega / (series.time[1] - series.time[0]))
    drift = float(series.rotor[-n:, 3].mean())
    assert drift > 0.1
    assert _amplitude_error(series, params, omega, -drift / 2) < 3e-3
    assert _amplitude_error(series, params, omega) > 10 * 3e-3


def test_cli_simulate_with_the_rotor_and_export(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "simulate", "--preset", "paper-planar", "--set",
                           "planar.exciter_drive=rotor", "--omega", "100", "--duration", "0.2", "--out", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "over the last period, the rotors on its motor: rotor 1 at" in proc.stdout
    with open(out / "simulation.csv") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0])[-len(ROTOR_COLUMNS):] == ROTOR_COLUMNS
    assert float(rows[-1]["converter_rad_s"]) == 100.0 and 95 < float(rows[-1]["rotor1_speed_rad_s"]) < 100
    xml = tmp_path / "rotor.xml"
    proc = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "export-mjcf", "--preset", "paper-planar", "--set",
                           "planar.exciter_drive=twin-motors", "-o", str(xml)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    m = mujoco.MjModel.from_xml_path(str(xml))
    assert m.nq == 8 and m.nu == 2 and m.neq == 0


@pytest.mark.parametrize("overrides, words", [
    ({"planar.exciter_drive": "gears"}, "planar.exciter_drive"),
    ({"planar.exciter_drive": "rotor", "planar.main_inertia": 5.0}, "planar.main_inertia = 5.0: too small"),
    ({"planar.exciter_drive": "rotor", "exciter.motor": "dcmotor"}, "induction motor only"),
])
def test_rotor_drive_bad_input(overrides, words):
    with pytest.raises(ParamError, match=words.replace("(", r"\(").replace(".", r"\.")):
        planar_xml(PLANAR.replace(**overrides))
