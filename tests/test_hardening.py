"""Bad input and failures (issue #10): no crash, no traceback, no silently wrong answer."""

import csv
import subprocess
import sys

import numpy as np
import pytest


def run_cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "vffs_mj.cli", *args], capture_output=True, text=True, **kw)


# Ctrl-C during a sweep, a map, a Monte Carlo, a run-up and a fit: tests/test_interrupts.py


def test_stiff_panels_the_step_resolves_the_fastest_mode(paper):
    # k3 = 1e9 N/m: the stretched screen's fastest mode is at 2029 rad/s (M^-1 K of eq. 9 with
    # k2x + k3). With the step from the excitation period alone (48 steps), MuJoCo gave B2 =
    # 10-27 mm at 100-145 rad/s where Newmark-beta gives 6.2-6.4 mm. Reference: Newmark-beta at
    # 2048 steps a period (3e-5 from 8192 steps); RK4 at 16 steps a mode period was measured
    # within 1.1e-4 of it: tolerance 1e-3.
    from vffs_mj.mj.model import highest_natural_frequency
    from vffs_mj.mj.engine import MujocoSettings, Stepper
    from vffs_mj.mj.model import build
    from vffs_mj.marching.newmark import NewmarkSettings, newmark_steady

    params = paper.replace(**{"panels.k3": 1e9})
    assert highest_natural_frequency(params) == pytest.approx(2028.6, rel=1e-3)
    omega = np.array([100.0, 145.0])
    ref, _ = newmark_steady(params, omega, settings=NewmarkSettings(steps_per_period=2048))
    screen = build(params)
    for settings, ok in ((MujocoSettings(), True), (MujocoSettings(steps_per_mode_period=3), False)):
        stepper = Stepper(screen, settings)
        errs = []
        for w, r in zip(omega, ref):
            got, _ = stepper.steady_point(stepper.rest_state(), float(w))
            errs.append(np.max(np.abs(got.amplitude / r.amplitude - 1)))
        assert (max(errs) < 1e-3) == ok, errs
    assert 6.1e-3 < ref[0].amplitude[1] < 6.5e-3


def test_quiet_keeps_the_not_converged_warnings(tmp_path):
    r = run_cli("sweep", "--omega", "2990:3000:2", "--method", "mujoco", "--direction", "up", "--quiet",
                "--out", str(tmp_path))
    assert r.returncode == 0 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert lines and all(line.startswith("vffs: warning: ") for line in lines)
    assert "not converged" in lines[0] and "2990" in lines[0]


def test_analytic_memory_is_linear_in_the_grid_with_a_small_constant(paper):
    # Before: a (n_omega, 3000) bracketing grid and several like it, ~150 MB at 2000 frequencies
    # (1.45 GB at 5000 through the CLI); now batches of 128 frequencies.
    import tracemalloc

    from vffs_mj.analytic import solve_at_frequency

    omega = np.linspace(1.0, 150.0, 2000)
    tracemalloc.start()
    try:
        sol = solve_at_frequency(omega, paper)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 40e6, peak
    # The batches join up: the same solutions as one frequency at a time.
    for k in (0, 127, 128, 1999):
        one = solve_at_frequency(omega[k:k + 1], paper)
        np.testing.assert_allclose(sol.B2[k, :one.B2.shape[1]], one.B2[0], rtol=1e-12)


def test_a_late_write_error_names_the_users_file_and_leaves_nothing(tmp_path):
    from vffs_mj.files import write_atomic

    target = tmp_path / "sweep.csv"

    def fail(tmp):
        tmp.write_text("half")
        raise OSError(28, "No space left on device", str(tmp))

    with pytest.raises(OSError) as info:
        write_atomic(target, fail)
    assert info.value.filename == str(target) and ".part" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [
    ("sweep", "--rrd", "/proc/x.rrd"), ("sweep", "--out", "/proc"), ("export-mjcf", "-o", "/proc/x.xml"),
    ("simulate", "--omega", "100", "--duration", "1", "--rrd", "/proc/a.rrd"), ("study", "slack", "--out", "/proc"),
    ("panel", "stiffness", "--out", "/proc"),
])
def test_outputs_are_checked_before_computing(args, tmp_path):
    r = run_cli(*args, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("vffs: error: ") and r.stderr.count("\n") == 1
    assert "/proc" in r.stderr and ".part" not in r.stderr
    assert not (tmp_path / "results" / "sweep.csv").exists()


def test_studies_keep_the_users_values_and_compare_with_the_paper_only_on_its_screen(paper):
    from vffs_mj.params import load
    from vffs_mj.studies import run_study

    mine = paper.replace(**{"panels.k3": 500000.0})
    study = run_study("slack", mine)
    assert {row["k3_N_per_m"] for row in study.table} == {500000.0}
    assert not study.compares_with_paper and "Fig." not in study.title
    assert "paper_B1_peak_mm" not in study.columns and any("Not the paper's screen" in n for n in study.notes)
    assert "k3 = count/2 x stiffness = 500000 N/m" in study.params_toml()
    stiff = run_study("stiffness", paper.replace(**{"panels.slack": 0.02}))
    assert {row["slack_m"] for row in stiff.table} == {0.02} and "Fig." not in stiff.title
    ours = run_study("slack", paper)
    assert ours.compares_with_paper and ours.title.startswith("Fig. 14") and "paper_B1_peak_mm" in ours.columns
    # NAME_params.toml reads back as --config.
    import tempfile, pathlib
    f = pathlib.Path(tempfile.mkdtemp()) / "slack_params.toml"
    f.write_text(study.params_toml())
    assert load(f).panels.k3 == 500000.0


def test_view_refuses_a_csv_and_says_when_there_is_no_display(tmp_path):
    import os

    csv_file = tmp_path / "sweep.csv"
    csv_file.write_text("method,direction\n")
    r = run_cli("view", str(csv_file))
    assert r.returncode == 2 and "is not a rerun recording" in r.stderr and r.stderr.count("\n") == 1
    rrd = tmp_path / "x.rrd"
    rrd.write_bytes(b"RRF2" + bytes(60))
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = run_cli("view", str(rrd), env=env)
    assert r.returncode == 2 and "no display" in r.stderr and r.stderr.count("\n") == 1


def test_likely_unit_slips_are_warned_with_the_likely_intent(tmp_path):
    r = run_cli("sweep", "--set", "panels.slack=6", "--set", "screen.m1=0.916", "--omega", "60:130:20",
                "--out", str(tmp_path), "--quiet")
    assert r.returncode == 0
    assert "vffs: warning: panels.slack = 6 m is larger than any relative amplitude on the grid" in r.stderr
    assert "the panels never pull; did you mean 0.006 (6 mm)?" in r.stderr
    assert "vffs: warning: screen.m1 = 0.916 kg is below a kilogram" in r.stderr and "did you mean 916" in r.stderr


def test_a_mujoco_blow_up_is_one_error_line_and_leaves_no_log_file(tmp_path, paper):
    import mujoco

    from vffs_mj.errors import SimulationError
    from vffs_mj.mj.engine import MujocoSettings, mujoco_sweep

    before = mujoco.get_mju_user_warning()
    settings = MujocoSettings(steps_per_period=8, dt_max=1.0, steps_per_mode_period=1)  # far too coarse
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(SimulationError, match="newmark"):
            mujoco_sweep(paper, [10.0], ("up",), settings=settings)
    finally:
        os.chdir(cwd)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert mujoco.get_mju_user_warning() is before  # the handler is restored


@pytest.mark.parametrize("args, expected", [
    (("sweep", "--omega", "-1:150:10"), "--omega '-1:150:10': need 0 < MIN < MAX"),
    (("sweep", "--omega", "0"), "--omega '0': the frequency must be a finite number > 0"),
    (("sweep", "--omega", "99:101:1"), "N = 1 only with MIN = MAX"),
    (("material", "--shore", "abc"), "--shore: 'abc' is not a number"),
    (("panel",), "vffs panel needs a study"),
])
def test_one_line_errors(args, expected, tmp_path):
    r = run_cli(*args, cwd=tmp_path)
    assert r.returncode == 2 and expected in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_single_frequency_and_peaks_only_where_the_curve_turns(tmp_path, capsys):
    from vffs_mj.cli import main

    assert main(["sweep", "--omega", "100", "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    assert rows and all(float(r["omega_rad_s"]) == 100.0 for r in rows)
    capsys.readouterr()
    assert main(["sweep", "--omega", "99:101:3", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "101.00*" in out and "not a peak: the largest value, at the end of the grid" in out
    assert main(["sweep", "--omega", "60:130:40", "--out", str(tmp_path)]) == 0
    assert "*" not in capsys.readouterr().out.split("wrote")[0]


def test_bom_toml_is_read(tmp_path):
    from vffs_mj.params import load

    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf[screen]\nm1 = 900.0\n")
    assert load(f).screen.m1 == 900.0


def test_simulate_branch_starts_on_the_chosen_branch(paper):
    # Fig. 9's strong case at 115 rad/s is multi-valued: the stepped point from rest lands on the
    # lower branch (B2 ~ 24 mm); --branch upper starts from the analytic upper branch (~38 mm).
    from vffs_mj.mj.engine import simulate

    params = paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    up = simulate(params, 115.0, 0.2, branch="upper")
    low = simulate(params, 115.0, 0.2, branch="lower")
    assert np.ptp(up.x2) / 2 > 0.035 and np.ptp(low.x2) / 2 < 0.03


def test_slack_larger_than_any_amplitude_is_the_linear_screen(tmp_path):
    # e = 0.5 m: the panels never pull (the largest B2 on 60-120 rad/s is 36 mm), so every method
    # is eq. (13). This used to crash Newmark-beta (first_pull_frequency returned an unimported
    # math.inf). Measured: Newmark-beta 3.7e-4 (B2) from eq. 13 at its 256 steps a period,
    # MuJoCo 2.3e-5; tolerance 2e-3 for both (Newmark's error times ~5).
    import vffs_mj as vf
    from vffs_mj.analytic import first_pull_frequency, linear_response
    from vffs_mj.errors import VffsWarning

    p = vf.Params.preset("paper").replace(**{"panels.slack": 0.5})
    assert first_pull_frequency(p) == np.inf
    w = np.linspace(60.0, 120.0, 5)
    for method in ("newmark", "mujoco"):
        with pytest.warns(VffsWarning, match="never pull"):
            c = vf.sweep(p, w, method=method, direction="up").curves[0]
        exact = linear_response(c.omega, p)
        assert np.max(np.abs(c.B1 / exact.B1 - 1)) < 2e-3
        assert np.max(np.abs(c.B2 / exact.B2 - 1)) < 2e-3
    r = run_cli("sweep", "--method", "newmark", "--omega", "60:120:5", "--set", "panels.slack=0.5",
                "--out", str(tmp_path / "o"), "--quiet")
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
