"""The rotor-driven screen (mjcf/exciter, vffs_mj.machine.exciter): masses, energy, limits, the CLI."""

import math

import mujoco
import numpy as np
import pytest

from vffs_mj.machine import exciter
from vffs_mj.analytic import linear_response
from vffs_mj.cli import main
from vffs_mj.errors import ParamError
from vffs_mj.mj.engine import MujocoSettings, Stepper
from vffs_mj.mj.model import build as build_screen
from vffs_mj.params import Params

# A rotor so heavy and a motor so stiff that the speed is constant to ~1e-6: the ideal source of
# eq. (9). kv / (J + m0 r^2) ~ 1 1/s keeps the explicit RK4 far from its stability limit.
STIFF = {"exciter.inertia": 1e5, "exciter.kv": 1e5, "exciter.torque_limit": 1e9}


@pytest.fixture(scope="module")
def paper():
    return Params.preset("paper")


@pytest.fixture(scope="module")
def default_runup(paper):
    return exciter.run_up(paper, 98.6)


def test_mass_matrix_keeps_the_moving_mass_of_eq_9(paper):
    # Closed form: with the rotor's mass m0 at radius r (x = r sin(phi)), the mass matrix in
    # (x1, x2, phi) is [[m1+m2+m3, -(m2+m3/2), m0 r cos(phi)], [., m2+m3/2, 0],
    # [., 0, J + m0 r^2]] (eq. 9 for the frames: the main frame body carries m1 + m3/2 - m0).
    s, e = paper.screen, paper.exciter
    rm = exciter.build(paper)
    m, d = rm.model, mujoco.MjData(rm.model)
    assert m.body("main_frame").mass[0] == pytest.approx(s.m1 + s.m3 / 2 - s.m0, rel=1e-12)
    for phi in (0.0, 0.7, 2.0):
        d.qpos[rm.qpos_phi] = phi
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        i, j, k = rm.dof_x1, rm.dof_x2, rm.dof_phi
        assert M[i, i] == pytest.approx(s.m1 + s.m2 + s.m3, rel=1e-12)
        assert M[i, j] == pytest.approx(-(s.m2 + s.m3 / 2), rel=1e-12)
        assert M[j, j] == pytest.approx(s.m2 + s.m3 / 2, rel=1e-12)
        assert M[i, k] == pytest.approx(s.m0 * s.r * math.cos(phi), rel=1e-9, abs=1e-12)
        assert M[j, k] == pytest.approx(0.0, abs=1e-12)
        assert M[k, k] == pytest.approx(e.inertia + s.m0 * s.r ** 2, rel=1e-12)


def test_rotor_heavier_than_the_frame_is_refused(paper):
    with pytest.raises(ParamError, match=r"^screen\.m0 = 950\.0: must be < m1 \+ m3/2"):
        exciter.build(paper.replace(**{"screen.m0": 950.0}))


def test_energy_balance_over_the_default_run_up(default_runup):
    # Motor work = dissipated + change of kinetic and potential energy (springs, panels). The
    # trapezoidal quadrature of the sampled power converges with the step: the error measured on
    # this run (30 s ramp) is 3.0e-6 of the work at its 1 ms step (9.2e-7 at 0.5 ms; on a 10 s
    # ramp 1.5e-6 at 1 ms, 1.1e-5 at 2 ms); 1e-5 is the 1 ms value times a margin of ~3. Leaving
    # out the panels' energy (14 J at the end of the run) would break it by a factor of 40.
    bal = default_runup.energy_balance()
    assert bal["work"] > 1e4  # about 22 kJ: 19.2 kJ dissipated, 2.9 kJ stored
    assert abs(bal["relative"]) < 1e-5, bal


def test_default_run_up_passes_the_first_resonance(default_runup, paper):
    r = default_runup.first_resonance()
    w1, w2 = exciter.natural_frequencies(paper)
    # Undamped first mode of eq. (9): sqrt(k1x / (m1+m2+m3)) corrected by the shear mode, ~22 rad/s.
    assert 21.0 < w1 < 23.0
    # The analytic steady peak of B1 near the first resonance: eq. (13) at 22.8 rad/s, 9.48 mm.
    assert r["B1_steady"] == pytest.approx(linear_response(np.array([r["omega_B1_steady"]]), paper).B1[0], rel=1e-3)
    assert r["B1_transient"] > 0.5 * r["B1_steady"]
    # The motor reaches its operating speed, a slip below the converter's 98.6 rad/s: at a steady
    # speed the slip torque kv (W - w) carries the mean resistive torque (about 24 N m).
    final = default_runup.final_speed()
    assert 90.0 < final < 98.6
    # It comes within 1 % of it when the ramp's setpoint, one slip ahead, is there:
    # t ~ ramp (0.99 w_final + slip) / W ~ 29.7 s for the default 30 s ramp.
    slip = 98.6 - final
    ramp = paper.exciter.ramp_time
    assert default_runup.time_to_speed() == pytest.approx(ramp * (0.99 * final + slip) / 98.6, abs=0.3)


def test_constant_speed_with_a_stiff_motor_is_eq_13(paper):
    # Without panels the rotor at a constant speed is eq. (9) exactly; its steady amplitudes are
    # eq. (13) at the rotor's speed (a slip of T_res / kv below the converter's, up to 1e-3 rad/s
    # near the second resonance, where it matters). Measured difference (first harmonic by least
    # squares over the last 2 s): < 2e-6 at 40-100 rad/s; the tolerance 2e-5 is 10 times that.
    p = paper.replace(**{"panels.count": 0, **STIFF})
    for w in (40.0, 70.0, 100.0):
        run = exciter.run_at_speed(p, w, duration=8.0)
        last = run.time > run.time[-1] - 2.0
        speed = float(np.mean(run.rotor_speed[last]))
        assert np.ptp(run.rotor_speed[last]) < 1e-6 * w and abs(speed - w) < 2e-5 * w
        phi = run.rotor_angle[last]
        A = np.column_stack([np.sin(phi), np.cos(phi), np.ones(last.sum())])
        b1 = np.hypot(*np.linalg.lstsq(A, run.x1[last], rcond=None)[0][:2])
        b2 = np.hypot(*np.linalg.lstsq(A, run.x2[last], rcond=None)[0][:2])
        ref = linear_response(np.array([speed]), p)
        assert b1 == pytest.approx(ref.B1[0], rel=2e-5)
        assert b2 == pytest.approx(ref.B2[0], rel=2e-5)


def test_constant_speed_with_a_stiff_motor_matches_the_ideal_force_model(paper):
    # With panels: the ideal-force MuJoCo model's steady point (Stepper.steady_point, eq. 9-10, at
    # 256 steps a period and a steady tolerance of 1e-7) against the rotor model held at the same
    # speed (256 steps a revolution), half peak-to-peak over the last 2 s. Measured difference
    # -6.9e-5 (B1) / -4.0e-5 (B2) at 100 rad/s, the size of the rotor run's unrefined sampling
    # of the extremes (1 - cos(pi/256) = 7.5e-5); tolerance 2e-4, about 3 times that. (With the
    # engine's defaults, 48 steps and tol 1e-4, the reference itself is off by 2.4e-4.)
    from vffs_mj.marching.steady import SteadyState

    w = 100.0
    p = paper.replace(**STIFF)
    stepper = Stepper(build_screen(p), MujocoSettings(steps_per_period=256,
                                                      steady=SteadyState(tol=1e-7, max_periods=1000)))
    point, _ = stepper.steady_point(stepper.rest_state(), w)
    assert point.converged
    run = exciter.run_at_speed(p, w, duration=10.0, settings=exciter.RunSettings(steps_per_revolution=256))
    last = run.time > run.time[-1] - 2.0
    assert 0.5 * np.ptp(run.x1[last]) == pytest.approx(point.amplitude[0], rel=2e-4)
    assert 0.5 * np.ptp(run.x2[last]) == pytest.approx(point.amplitude[1], rel=2e-4)


def test_slow_ramp_envelope_converges_to_the_steady_amplitudes(paper):
    # A heavy rotor (no speed ripple) ramped slowly without panels: the per-revolution envelope
    # against eq. (13). The error is the sweep-rate lag, first order in the ramp rate: measured
    # 1.85 % (60 s ramp) and 0.93 % (120 s) for B1 near its antiresonance at 89 rad/s, 1.0 % and
    # 0.53 % for B2. Tolerances: 1.5 % at 120 s (0.93 % with a margin of 1.6), and the error must
    # halve with the rate (ratio 1.6-2.4).
    p = paper.replace(**{"panels.count": 0, "exciter.inertia": 20.0, "exciter.kv": 200.0,
                         "exciter.torque_limit": 1e6})
    errors = []
    for ramp in (60.0, 120.0):
        run = exciter.run_up(p, 100.0, ramp_time=ramp, settings=exciter.RunSettings(max_hold=2.0))
        env = run.envelope()
        sel = (env.omega > 30) & (env.omega < 95)
        ref = linear_response(env.omega[sel], p)
        errors.append(max(np.max(np.abs(env.B1[sel] / ref.B1 - 1)), np.max(np.abs(env.B2[sel] / ref.B2 - 1))))
    assert errors[1] < 0.015, errors
    assert 1.6 < errors[0] / errors[1] < 2.4, errors


def test_dcmotor_is_the_same_torque_speed_line(paper):
    # MuJoCo's dcmotor with K = 1 V s/rad and R = 1/kv gives K (V - K w) / R = kv (V - w), the
    # induction motor's line (closed form); the runs agree to rounding.
    a = exciter.run_up(paper, 60.0, ramp_time=3.0, settings=exciter.RunSettings(max_hold=1.0))
    b = exciter.run_up(paper.replace(**{"exciter.motor": "dcmotor"}), 60.0, ramp_time=3.0,
                       settings=exciter.RunSettings(max_hold=1.0))
    n = min(len(a.time), len(b.time))
    np.testing.assert_allclose(b.rotor_speed[:n], a.rotor_speed[:n], rtol=0, atol=1e-9)


def test_coast_down_passes_the_resonance_and_balances_energy(paper):
    run = exciter.run_down(paper, 98.6, coast=True, settings=exciter.RunSettings(coast_stop=0.15))
    assert run.rotor_speed[-1] < 0.15 * 98.6
    assert np.all(run.motor_torque == 0.0)
    # No motor: the kinetic energy lost is what the dampers and bearings took (same quadrature).
    bal = run.energy_balance()
    assert bal["work"] == 0.0
    # Measured 2.3e-5 of the dissipated energy over the 88 s coast; 1e-4 is that times ~4.
    assert abs(bal["error"]) < 1e-4 * bal["dissipated"], bal


def test_cli_runup_writes_the_contract(tmp_path):
    out = tmp_path / "run"
    assert main(["runup", "--to", "60", "--ramp-time", "3", "--out", str(out), "--quiet"]) == 0
    header = (out / "runup.csv").read_text().splitlines()[0].split(",")
    assert header[:7] == ["time_s", "rotor_speed_rad_s", "motor_torque_Nm", "x1_mm", "x2_mm", "a1_g", "a3_g"]
    assert (out / "runup.png").stat().st_size > 10000


def test_cli_rundown_prints_its_lines(tmp_path, capsys):
    out = tmp_path / "down"
    assert main(["rundown", "--from", "60", "--ramp-time", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "first resonance" in text and "rundown.csv" in text
    assert (out / "rundown.csv").exists() and (out / "rundown.png").exists()
    # issue #20 item 14: "within 1 % of 60 rad/s of its final -0.00 rad/s" said nothing clearly
    assert "-0.00" not in text and "within 0.6 rad/s (1 % of 60) of its final speed, 0.00 rad/s" in text


@pytest.mark.parametrize("argv, message", [
    (["runup", "--to", "-3"], "--to = -3: must be a finite number > 0 [rad/s]"),
    (["runup", "--to", "abc"], "--to 'abc': must be a number [rad/s]"),
    (["runup", "--to", "5000"], "--to = 5000: must be <= 1000 [rad/s]"),
    (["runup", "--to", "98.6", "--ramp-time", "0"], "--ramp-time = 0: must be a finite number > 0 [s]"),
    (["runup", "--to", "98.6", "--set", "exciter.kv=-1"], "exciter.kv = -1.0: must be > 0 [N m s/rad]"),
    (["runup", "--to", "98.6", "--set", "exciter.motor='steam'"], "exciter.motor = 'steam': allowed: induction, dcmotor"),
    (["runup", "--to", "98.6", "--set", "exciter.inertai=1"], "unknown key 'exciter.inertai' (did you mean 'inertia'?)"),
    (["runup", "--to", "98.6", "--set", "exciter.ramp_time=0"], "exciter.ramp_time = 0.0: must be > 0 [s]"),
    (["rundown", "--from", "0"], "--from = 0: must be a finite number > 0 [rad/s]"),
    (["rundown", "--from", "98.6", "--ramp-time", "-1"], "--ramp-time = -1: must be a finite number > 0 [s]"),
])
def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "never"
    assert main([*argv, "--out", str(out), "--rrd", str(tmp_path / "never.rrd")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("vffs: error: ") and message in err, err
    assert not out.exists() and not (tmp_path / "never.rrd").exists()


def test_runup_recording(tmp_path, default_runup):
    # Read back: the rotor's rotation about z is logged as a quaternion (sin, cos of phi/2), the
    # rotor speed on sim_time, one blueprint.
    import pyarrow as pa
    from rerun.chunk import RrdReader

    from vffs_mj.output.rerun import log_run

    path = log_run(default_runup, tmp_path / "runup.rrd", max_samples=2000)
    cols = {}
    for chunk in RrdReader(path).stream().to_chunks():
        cols.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())

    def values(entity, column):
        out = []
        for b in cols[entity]:
            if column in b.schema.names:
                c = b.column(column)
                while pa.types.is_list(c.type) or pa.types.is_large_list(c.type) or pa.types.is_fixed_size_list(c.type):
                    c = c.flatten()
                out.append(np.asarray(c.to_numpy(zero_copy_only=False), dtype=float))
        return np.concatenate(out)

    for entity in ("/screen/main_frame", "/screen/main_frame/exciter_rotor", "/screen/main_frame/exciter_rotor/boxes",
                   "/signals/rotor_speed_rad_s", "/signals/motor_torque_Nm", "/signals/x1_mm"):
        assert entity in cols, entity
    step = int(np.ceil(len(default_runup.time) / 2000))
    speed = values("/signals/rotor_speed_rad_s", "Scalars:scalars")
    np.testing.assert_allclose(speed, default_runup.rotor_speed[::step], rtol=1e-12)
    quat = values("/screen/main_frame/exciter_rotor", "Transform3D:quaternion").reshape(-1, 4)
    phi = default_runup.rotor_angle[::step]
    np.testing.assert_allclose(quat[:, 2], np.sin(phi / 2), atol=1e-6)  # stored as float32
    np.testing.assert_allclose(quat[:, 3], np.cos(phi / 2), atol=1e-6)
    assert len(RrdReader(path).blueprints()) == 1


def test_sommerfeld_script_quick(tmp_path):
    # Smoke test of analysis/sommerfeld.py on its reduced grid (3 torque limits).
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    proc = subprocess.run([sys.executable, str(root / "analysis" / "sommerfeld.py"), "--quick", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=root, env=dict(os.environ, MPLBACKEND="Agg"), timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "captured band" in proc.stdout and (tmp_path / "sommerfeld.png").exists()
    rows = (tmp_path / "sommerfeld.csv").read_text().splitlines()
    assert len(rows) == 4


def test_exciter_table_round_trips_through_toml(tmp_path, paper):
    from vffs_mj.params import load, to_toml

    p = paper.replace(**{"exciter.motor": "dcmotor", "exciter.kv": 3.5, "exciter.inertia": 0.4,
                         "exciter.torque_limit": 25.0, "exciter.bearing_damping": 0.0, "exciter.ramp_time": 4.0})
    f = tmp_path / "p.toml"
    f.write_text(to_toml(p))
    assert load(f) == p
    # A file without [exciter] keeps the defaults (the table is optional).
    f.write_text("[screen]\nm1 = 900.0\n")
    assert load(f).exciter == paper.exciter


def test_exported_screen_with_rotor_loads_and_steps_without_warnings(tmp_path, paper):
    path = exciter.export_xml(paper, tmp_path / "screen_rotor.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    assert m.nu == 1 and m.actuator(0).name == "exciter_motor"
    assert m.body("main_frame").mass[0] + m.body("exciter_rotor").mass[0] == pytest.approx(916 + 39 / 2)
    for _ in range(3000):
        d.ctrl[0] = 50.0
        mujoco.mj_step(m, d)
    assert np.all(d.warning.number == 0)
    assert 40.0 < d.qvel[m.jnt_dofadr[m.joint("exciter_rotor").id]] < 50.0


def test_the_held_ramp_integrates_to_the_linear_ramp(paper):
    # Issue #19 item 6: the converter frequency held over each step is the ramp's value at the
    # step's middle, the exact mean of the linear ramp over the step, so the converter's angle
    # (the sum of the held values times dt) is that of the linear ramp, W T / 2 at the ramp's end,
    # to rounding. Taken at the step's start, it lags by W dt / 2 (0.03 rad here with dt = 1 ms, 2.5e-4 of
    # the angle): the tolerance 1e-9 of the angle tells the two apart.
    settings = exciter.RunSettings(max_hold=0.2)
    W = 60.0
    dt = settings.timestep(W)
    n = 4000
    run = exciter.run_up(paper, W, ramp_time=n * dt, settings=settings)
    assert run.time[1] - run.time[0] == pytest.approx(dt, rel=1e-12)
    angle = float(np.sum(run.step_ctrl[:n]) * dt)
    assert angle == pytest.approx(W * n * dt / 2, rel=1e-9)
    assert np.all(run.step_ctrl[n:] == W)  # then held at W


@pytest.mark.parametrize("limit, start", [(5.0, "captured at "), (20.0, "did not reach 98.6 rad/s: torque-limited")])
def test_a_run_up_that_falls_short_says_so(paper, limit, start):
    # Issue #20 item 6: with exciter.torque_limit = 5 the run-up reported "operating speed 19.86 rad/s
    # (converter 98.6 rad/s) within 1 %" and nothing else: the rotor was captured below the first
    # resonance (the Sommerfeld effect). With 20 N m it stops short at 94.5 rad/s, torque-limited
    # above it (the default run at 96.1 rad/s needs 23.9 N m).
    import warnings

    from vffs_mj.errors import VffsWarning
    from vffs_mj.physics import natural_frequencies

    p = paper.replace(**{"exciter.torque_limit": limit})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = exciter.run_up(p, 98.6, ramp_time=10.0, settings=exciter.RunSettings(max_hold=4.0))
    text = run.speed_warning()
    assert text.startswith(start), text
    assert [str(w.message) for w in caught if issubclass(w.category, VffsWarning)] == [text]
    assert text in run.summary()
    # what the line says, checked on the samples themselves: the torque at its limit at the end,
    # the speed short of the converter's (and below the first resonance when captured)
    last = run.time >= run.time[-1] - 1.0
    assert np.all(np.abs(run.motor_torque[last]) > 0.999 * limit)
    w1, w2 = natural_frequencies(p)
    assert (run.final_speed() < math.sqrt(w1 * w2)) == (start == "captured at ")


def test_a_run_up_that_reaches_speed_warns_nothing(default_runup):
    assert default_runup.speed_warning() == ""
    last = default_runup.time >= default_runup.time[-1] - 1.0
    assert np.max(np.abs(default_runup.motor_torque[last])) < default_runup.params.exciter.torque_limit
