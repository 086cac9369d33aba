"""Calibration (vffs_mj.calibration.fitting, vffs fit) on synthetic measurements of the MuJoCo model.

The measurements come from stepped sweeps of the MuJoCo model (an independent integration of
eq. (9)-(10), not the exact periodic model that the fit uses), with seeded noise; the expected
values are the parameters of the synthetic screen.
"""

import csv
import subprocess
import sys

import numpy as np
import pytest

from vffs_mj.cli import main
from vffs_mj.errors import ParamError
from vffs_mj.calibration.fitting import MeasuredCurve, _noise as data_noise, fit, model_amplitudes, read_measured
from vffs_mj.mj.engine import mujoco_sweep
from vffs_mj.params import PRESETS, load

# The synthetic screen: the paper's screen (Table 2) with k2x +20 %, c2x -20 %, k3 +25 % and
# the slack 6 -> 7.5 mm (+25 %).
TRUTH = {"screen.k2x": 3.24e6, "screen.c2x": 2084.0, "panels.k3": 605000.0, "panels.slack": 0.0075}
NOISE = 0.1e-3  # standard deviation of the added noise [m]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "vffs_mj.cli", *args], capture_output=True, text=True)


def noisy_csv(path, params, grid, seed=0, noise=NOISE):
    """A measured file of a MuJoCo up-sweep with Gaussian noise of ``noise`` [m] on B1 and B2."""
    curve = mujoco_sweep(params, grid, ("up",))[0]
    rng = np.random.default_rng(seed)
    B1 = curve.B1 + noise * rng.standard_normal(len(grid))
    B2 = curve.B2 + noise * rng.standard_normal(len(grid))
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["method", "direction", "omega_rad_s", "B1_mm", "B2_mm"])
        for i in range(len(grid)):
            w.writerow(["measured", "up", f"{curve.omega[i]:.6f}", f"{B1[i] * 1e3:.6f}", f"{B2[i] * 1e3:.6f}"])
    return path


@pytest.fixture(scope="module")
def recovered(tmp_path_factory):
    truth = PRESETS["paper"].replace(**TRUTH)
    path = noisy_csv(tmp_path_factory.mktemp("fit") / "measured.csv", truth, np.linspace(60.0, 130.0, 30))
    data = read_measured(path)
    return fit(data, PRESETS["paper"], list(TRUTH))


def test_recovers_the_synthetic_screen_within_its_intervals(recovered):
    r = recovered
    true = np.array([TRUTH[k] for k in r.keys])
    z = (r.values - true) / r.stderr
    # Each within 3 standard errors rather than its 95 % interval: four parameters are checked at
    # once (with 95 % each, one in five noise draws would fail one of them) and k2x and k3 are
    # correlated -0.96, so they err together. Measured for seed 0: z = -2.5, +0.8, +2.9, -1.1.
    assert np.all(np.abs(z) <= 3.0), dict(zip(r.keys, z))
    assert np.all((r.ci_low < r.values) & (r.values < r.ci_high))
    # Jointly: the Mahalanobis distance of the truth, chi-square with 4 degrees of freedom
    # (99.9 % quantile 18.47).
    cov = r.correlation * np.outer(r.stderr, r.stderr)
    d = r.values - true
    assert d @ np.linalg.solve(cov, d) < 18.47
    rel = {key: abs(r.value(key) / t - 1) for key, t in TRUTH.items()}
    # Measured relative errors (seed 0): k2x 0.63 %, c2x 0.10 %, k3 3.7 %, e 1.9 %; tolerances
    # about 2x these (k3 and e are the least determined: only the points beyond the slack see them).
    assert rel["screen.k2x"] < 0.015 and rel["screen.c2x"] < 0.01, rel
    assert rel["panels.k3"] < 0.07 and rel["panels.slack"] < 0.04, rel
    # The residual is the noise (measured s = 0.084 mm for 0.1 mm): no systematic misfit.
    assert r.rms < 1.3 * NOISE
    assert r.minima == 1 and r.starts == 1


def test_fit_files_round_trip(recovered, tmp_path):
    written = recovered.write(tmp_path)
    assert {p.name for p in written} == {"fit.toml", "fit_params.csv", "fit.csv", "fit.png"}
    back = load(tmp_path / "fit.toml")
    assert back.panels.k3 == pytest.approx(recovered.value("panels.k3"), rel=1e-12)
    assert back.screen.k2x == pytest.approx(recovered.value("screen.k2x"), rel=1e-12)
    rows = list(csv.DictReader(open(tmp_path / "fit.csv")))
    assert list(rows[0]) [:8] == ["omega_rad_s", "direction", "B1_mm", "B2_mm", "B1_fit_mm", "B2_fit_mm",
                                  "B1_residual_mm", "B2_residual_mm"]
    res = np.array([float(r["B2_fit_mm"]) - float(r["B2_mm"]) for r in rows])
    assert np.allclose(res, [float(r["B2_residual_mm"]) for r in rows], atol=2e-4)  # 6 digits of ~50 mm
    params = list(csv.DictReader(open(tmp_path / "fit_params.csv")))
    assert [p["key"] for p in params] == list(TRUTH) and "corr_panels.slack" in params[0]
    assert (tmp_path / "fit.png").read_bytes()[:4] == b"\x89PNG"


def test_the_fit_figures_title_gives_the_units(recovered):
    # Issue #33 item 11: the title lists each fitted value with its unit (k2x in N/m, e in m).
    import matplotlib.pyplot as plt

    fig = recovered.plot()
    title = fig._suptitle.get_text()
    plt.close(fig)
    assert "k2x = " in title and " N/m" in title and " N s/m" in title and title.rstrip().endswith(" m")


def test_unidentifiable_slack_is_warned_about(tmp_path):
    # Below 80 rad/s the paper's screen moves less than 10 mm: a slack of 25 mm never closes.
    truth = PRESETS["paper"].replace(**{"panels.slack": 0.025})
    path = noisy_csv(tmp_path / "m.csv", truth, np.linspace(60.0, 80.0, 12))
    proc = run_cli("fit", str(path), "--fit", "panels.slack,panels.k3", "--set", "panels.slack=0.025",
                   "--out", str(tmp_path / "o"), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    assert "vffs: warning: no measured B2 exceeds the fitted slack" in proc.stderr
    assert "unidentifiable" in proc.stderr


def test_each_sweep_direction_follows_its_own_branch():
    # A strong screen (docs/periodic.md: folds at 111.32 and 121.25 rad/s): up and down sweeps
    # of MuJoCo differ between the folds; the model must put each point on its sweep's branch.
    strong = PRESETS["paper"].replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    grid = np.linspace(100.0, 130.0, 16)
    up, down = mujoco_sweep(strong, grid, ("up", "down"))
    omega = np.concatenate([up.omega, down.omega])
    data = MeasuredCurve(omega=omega, direction=np.array(["up"] * 16 + ["down"] * 16, dtype=object),
                         B1=np.concatenate([up.B1, down.B1]), B2=np.concatenate([up.B2, down.B2]))
    B1, B2, _, jump = model_amplitudes(strong, data)
    between = (omega > 112) & (omega < 121)
    assert between.sum() >= 4
    # the two sweeps differ between the folds ...
    assert np.max(np.abs(up.B2[(up.omega > 112) & (up.omega < 121)]
                         - down.B2[(down.omega > 112) & (down.omega < 121)][::-1])) > 5e-3
    # ... and each model point matches its own sweep: measured largest relative differences
    # 3.4e-4 (B2) and 1.0e-3 (B1), the MuJoCo model's own error; tolerance 5x the larger.
    assert np.max(np.abs(B2 / data.B2 - 1)) < 5e-3 and np.max(np.abs(B1 / data.B1 - 1)) < 5e-3
    # The up-sweep's Newton iteration fails past the fold at 121.25 rad/s: the fall-back to the
    # lower branch is flagged. (Down the sweep, Newton from 112 rad/s lands on the upper branch
    # at 110 by itself: the orbit it left no longer exists.)
    assert list(omega[jump]) == [122.0]
    assert B2[omega == 110.0][1] > 0.03


def run_main(capsys, *args):
    """``vffs ARGS`` in this process (the subprocess start-up costs ~3 s a run): (status, stderr)."""
    status = main(list(args))
    return status, capsys.readouterr().err


@pytest.mark.parametrize("text, message", [
    ("omega_rad_s,B1_mm\n90,1\n100,2\n", "missing column(s) B2_mm"),
    ("omega_rad_s,B1_mm,B2_mm\n90,1,1\n100,-2,3\n", "B1_mm = -2 in data row 2: must be a finite number > 0"),
    ("omega_rad_s,B1_mm,B2_mm\n90,1,1\n", "1 measured point(s): a fit needs at least 2"),
    ("omega_rad_s,B1_mm,B2_mm\n90,1,1\n100,x,3\n", "B1_mm 'x' in data row 2 is not a number"),
    ("omega_rad_s,B1_mm,B2_mm\n90,1,1\n100,nan,3\n", "B1_mm = nan in data row 2: must be a finite number > 0"),
    ("omega_rad_s,B1_mm,B2_mm\n0,1,1\n100,2,3\n", "omega_rad_s = 0 in data row 1"),
    ("", "no data rows"),
])
def test_bad_files_give_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    status, err = run_main(capsys, "fit", str(path), "--fit", "screen.k2x", "--out", str(tmp_path / "o"))
    assert status == 2
    assert err.startswith("vffs: error:") and err.count("\n") == 1, err
    assert message in err


def test_missing_file_and_bad_options_give_one_line(tmp_path, capsys):
    ok = tmp_path / "ok.csv"
    ok.write_text("omega_rad_s,B1_mm,B2_mm\n90,1,1\n100,2,3\n110,2,4\n")
    cases = [
        (("fit", str(tmp_path / "none.csv"), "--fit", "screen.k2x"), "does not exist"),
        (("fit", str(ok), "--fit", "screen.k2"), "'screen.k2' cannot be fitted (did you mean 'screen.k2x'?)"),
        (("fit", str(ok), "--fit", "screen.m1"), "--fit: 'screen.m1' cannot be fitted"),
        (("fit", str(ok), "--fit", "screen.k2x", "--bounds", "screen.k2x=5:1"), "--bounds 'screen.k2x=5:1'"),
        (("fit", str(ok), "--fit", "screen.k2x", "--bounds", "panels.k3=1:5"), "'panels.k3' is not fitted"),
        (("fit", str(ok), "--fit", "screen.k2x", "--bounds", "screen.k2x=1e7:2e7"), "outside --bounds"),
        (("fit", str(ok), "--fit", "screen.k2x", "--bounds", "screen.k2x"), "expected KEY=MIN:MAX"),
        (("fit", str(ok), "--fit", "panels.k3,panels.stiffness"), "same parameter"),
    ]
    for args, message in cases:
        status, err = run_main(capsys, *args, "--out", str(tmp_path / "o"))
        assert status == 2, args
        assert err.startswith("vffs: error:") and err.count("\n") == 1, err
        assert message in err, err
    # argparse's own errors (a missing --fit) keep the one-line form too
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(ok)])
    assert exc.value.code == 2 and "--fit" in capsys.readouterr().err


def test_library_errors():
    data = MeasuredCurve(omega=np.array([90.0, 100.0]), direction=np.array(["up", "up"], dtype=object),
                         B1=np.array([1e-3, 2e-3]), B2=np.array([1e-3, 2e-3]))
    with pytest.raises(ParamError, match="too few for 6"):
        fit(data, PRESETS["paper"], ["screen.k1x", "screen.c1x", "screen.k2x", "screen.c2x", "panels.k3",
                                     "panels.slack"])
    with pytest.raises(ParamError, match="^measure 'rms'"):
        fit(data, PRESETS["paper"], ["screen.k2x"], measure="rms")


def test_first_harmonic_measure():
    # A MuJoCo sweep's first harmonics, fitted with --measure h1: one parameter, no noise.
    truth = PRESETS["paper"].replace(**{"screen.k2x": 3.24e6})
    curve = mujoco_sweep(truth, np.linspace(80.0, 130.0, 12), ("up",))[0]
    data = MeasuredCurve(omega=curve.omega, direction=np.array(["up"] * 12, dtype=object),
                         B1=curve.B1_h1, B2=curve.B2_h1)
    r = fit(data, PRESETS["paper"], ["screen.k2x"], measure="h1")
    # Measured error 1.8e-5 (MuJoCo's own error against the exact model); tolerance 5x.
    assert r.value("screen.k2x") == pytest.approx(3.24e6, rel=1e-4)
    # The same data read as half peak-to-peak leave a 7x larger residual (measured 2.0e-5 m
    # against 2.8e-6 m): the measure matters and is the one used.
    wrong = fit(data, PRESETS["paper"], ["screen.k2x"], measure="pp")
    assert r.rms < 0.3 * wrong.rms


def test_a_local_minimum_is_detected_and_left(tmp_path):
    # From k2x at a third of the truth, the first descent stops in a local minimum whose residual
    # is far above the noise the data show by themselves; the spread starts find the true one.
    truth = PRESETS["paper"].replace(**TRUTH)
    data = read_measured(noisy_csv(tmp_path / "m.csv", truth, np.linspace(60.0, 130.0, 30)))
    # The noise from the second differences alone (no model): 0.1 mm added, measured 0.11 mm
    # (fewer points, farther apart, and the curvature of the curve dominates); within 50 %.
    assert 0.5 * NOISE < data_noise(data) < 1.5 * NOISE
    start = truth.replace(**{"screen.k2x": 1.08e6})
    single = fit(data, start, ["screen.k2x"], bounds={"screen.k2x": (5e5, 6e6)}, starts=0)
    # stuck, and says so (by default this test starts 4 more fits; 2 here, to save time)
    assert single.value("screen.k2x") < 2e6 and "times the noise of the data" in " ".join(single.warnings)
    r = fit(data, start, ["screen.k2x"], bounds={"screen.k2x": (5e5, 6e6)}, starts=2)
    assert r.starts == 3 and r.minima >= 2 and not r.warnings
    # Measured 0.03 % off the truth (30 points); tolerance 1 %.
    assert r.value("screen.k2x") == pytest.approx(3.24e6, rel=0.01)


def test_standard_errors_scale_with_the_noise_and_intervals_are_95_percent(tmp_path):
    # Issue #19 item 6. The covariance s^2 (J^T J)^-1: twice the noise (the same seeded draw,
    # doubled) doubles the residual s and, J being the same, every standard error. Measured: s x
    # 2.001, standard errors x 1.90-2.01 (the slack's 1.90: the model is not linear in it over
    # that range); tolerance 10 %. Without s^2 the ratio would be 1. The interval: value +-
    # t_{0.975, 2m - n} standard errors, Student's quantile from scipy (a 90 % quantile, 1.67,
    # would be 17 % narrower).
    from scipy.stats import t as student_t

    truth = PRESETS["paper"].replace(**TRUTH)
    grid = np.linspace(60.0, 130.0, 30)
    curve = mujoco_sweep(truth, grid, ("up",))[0]
    rng = np.random.default_rng(0)
    z1, z2 = rng.standard_normal(len(grid)), rng.standard_normal(len(grid))
    fits = []
    for noise in (0.1e-3, 0.2e-3):
        path = tmp_path / f"m{noise}.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["omega_rad_s", "B1_mm", "B2_mm"])
            for i in range(len(grid)):
                w.writerow([f"{curve.omega[i]:.6f}", f"{(curve.B1[i] + noise * z1[i]) * 1e3:.6f}",
                            f"{(curve.B2[i] + noise * z2[i]) * 1e3:.6f}"])
        fits.append(fit(read_measured(path), PRESETS["paper"], list(TRUTH)))
    one, two = fits
    assert two.rms / one.rms == pytest.approx(2.0, rel=0.02)
    np.testing.assert_allclose(two.stderr / one.stderr, 2.0, rtol=0.10)
    q = student_t.ppf(0.975, 2 * len(grid) - len(TRUTH))
    np.testing.assert_allclose((one.ci_high - one.values) / one.stderr, q, rtol=1e-9)
    np.testing.assert_allclose((one.values - one.ci_low) / one.stderr, q, rtol=1e-9)


def test_library_bounds_are_values_and_their_errors_name_parameters():
    # Issue #19 item 4: fit() formatted its bounds into KEY=MIN:MAX text and parsed it again, and
    # its messages named --bounds, a flag a notebook user never typed.
    from vffs_mj.calibration.fitting import complete_bounds

    start = PRESETS["paper"]
    b = complete_bounds({"screen.k2x": (1e6, 5e6)}, ["screen.k2x", "panels.k3"], start)
    assert b == {"screen.k2x": (1e6, 5e6), "panels.k3": (start.panels.k3 / 10, start.panels.k3 * 10)}
    for given, words in (({"screen.k2x": (5.0, 1.0)}, "bounds['screen.k2x'] = (5, 1): need finite min < max"),
                         ({"panels.k3": (1.0, 5.0)}, "'panels.k3' is not fitted"),
                         ({"screen.k2x": (1e7, 2e7)}, "outside its bounds")):
        with pytest.raises(ParamError) as err:
            complete_bounds(given, ["screen.k2x"], start)
        assert words in str(err.value) and "--" not in str(err.value), err.value


def test_fit_reads_a_periodic_sweep_as_a_steady_measurement(tmp_path):
    # Issue #20 item 4: vffs fit refused the sweep.csv of --method periodic ("direction 'grid':
    # allowed: up, down"). Its grid rows are taken as a steady measurement (stable orbits; where
    # two are stable the frequency is left out, with a warning). The data are the exact model's
    # own orbits at k3 = 5e6 N/m, so the fit from 4e6 returns 5e6 to its tolerance (measured
    # 5.00003e6, 6e-6 relative; tolerance 1e-4).
    truth = tmp_path / "truth"
    r = run_cli("sweep", "--method", "periodic", "--set", "panels.slack=0.03", "--set", "panels.k3=5e6",
                "--omega", "100:130:16", "--out", str(truth), "--quiet")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "fit"
    r = run_cli("fit", str(truth / "sweep.csv"), "--fit", "panels.k3", "--set", "panels.slack=0.03",
                "--set", "panels.k3=4e6", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "have two stable orbits" in r.stderr and "left out" in r.stderr
    (row,) = list(csv.DictReader(open(out / "fit_params.csv")))
    assert float(row["value"]) == pytest.approx(5e6, rel=1e-4)


def test_fit_takes_a_path_a_sweep_result_or_a_measured_curve(tmp_path):
    # Issue #20 item 2: fit() took only a MeasuredCurve.
    import vffs_mj as vf

    truth = PRESETS["paper"].replace(**{"screen.k2x": 3.0e6})
    sweep = vf.sweep(truth, np.linspace(70.0, 125.0, 12), method="periodic")
    path = sweep.to_csv(tmp_path / "sweep.csv")
    fits = [fit(x, PRESETS["paper"], ["screen.k2x"], starts=0) for x in (sweep, path, str(path), read_measured(path))]
    assert len({len(f.data) for f in fits}) == 1 and len(fits[0].data) == 12
    for f in fits[1:]:
        np.testing.assert_allclose(f.values, fits[0].values, rtol=1e-6)  # the CSV rounds to 6 digits
    assert fits[0].value("screen.k2x") == pytest.approx(3.0e6, rel=1e-4)  # noise-free exact orbits
