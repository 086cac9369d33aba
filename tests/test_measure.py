"""vffs measure: from the accelerations that vffs runup writes back to the amplitude curves."""

import csv

import numpy as np
import pytest

from vffs_mj.cli import main
from vffs_mj.exact.curves import periodic_curves
from vffs_mj.machine.measurement import G, estimate_speed, integrate_twice, read_accelerations
from vffs_mj.params import Params
from vffs_mj.results import CSV_COLUMNS

# Sensor errors added to the simulated accelerations: white noise of 0.005 g RMS at the 1 kHz
# sample rate (a MEMS-class accelerometer, about 0.3 mg/sqrt(Hz)), and offsets of +0.05 g and
# -0.03 g (a sensor mounted slightly off level, or its bias).
NOISE_G = 0.005
OFFSETS_G = (0.05, -0.03)


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return rows


@pytest.fixture(scope="module")
def runup_dir(tmp_path_factory):
    # The default ramp (30 s) to the paper's 98.6 rad/s, as the paper's test swept 0-98.6 rad/s.
    out = tmp_path_factory.mktemp("runup")
    assert main(["runup", "--to", "98.6", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def truth(runup_dir):
    """Per-revolution half peak-to-peak of the true x1, x2 columns (computed here, independently)."""
    d = np.genfromtxt(runup_dir / "runup.csv", delimiter=",", names=True)
    rev = np.floor(d["rotor_angle_rad"] / (2 * np.pi))
    bounds = np.nonzero(np.diff(rev))[0] + 1
    w, b1, b2 = [], [], []
    for s, e in zip(bounds[:-1], bounds[1:]):
        w.append(d["rotor_speed_rad_s"][s:e].mean())
        b1.append(0.5 * np.ptp(d["x1_mm"][s:e + 1]) * 1e-3)
        b2.append(0.5 * np.ptp(d["x2_mm"][s:e + 1]) * 1e-3)
    return np.array(w), np.array(b1), np.array(b2), d


def _noisy_copy(runup_dir, tmp_path, drop_speed=False):
    rows = _read(runup_dir / "runup.csv")
    rng = np.random.default_rng(12)
    out = tmp_path / "accelerometers.csv"
    cols = [c for c in rows[0] if not (drop_speed and c == "rotor_speed_rad_s")]
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, cols, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            for key, off in zip(("a1_g", "a3_g"), OFFSETS_G):
                row[key] = repr(float(row[key]) + off + NOISE_G * rng.standard_normal())
            w.writerow(row)
    return out


def _measured(path):
    rows = [r for r in _read(path) if r["method"] == "measured"]
    return (np.array([float(r["omega_rad_s"]) for r in rows]), np.array([float(r["B1_mm"]) for r in rows]) * 1e-3,
            np.array([float(r["B2_mm"]) for r in rows]) * 1e-3)


@pytest.mark.parametrize("drop_speed", [False, True], ids=["speed column", "speed from zero crossings"])
def test_measure_recovers_the_run_up_curves(runup_dir, truth, tmp_path, drop_speed):
    src = _noisy_copy(runup_dir, tmp_path, drop_speed)
    out = tmp_path / "measured"
    assert main(["measure", str(src), "--out", str(out), "--quiet"]) == 0
    with open(out / "sweep.csv") as fh:
        assert fh.readline().strip().split(",") == list(CSV_COLUMNS)
    assert (out / "sweep.png").exists()
    w, B1, B2 = _measured(out / "sweep.csv")
    band = (w >= 40) & (w <= 95)
    assert band.sum() > 30

    # 1. The pipeline against the true displacements of the same run: measured worst 0.4 %
    # (speed column) and 0.8 % (zero crossings) over 40-95 rad/s (0.8 % and 1.1 % on a 10 s
    # ramp); tolerance 3 %.
    tw, tb1, tb2, _ = truth
    for got, ref in ((B1, tb1), (B2, tb2)):
        err = got[band] / np.interp(w[band], tw, ref) - 1
        assert np.max(np.abs(err)) < 0.03, err

    # 2. Against the steady curve, issue #12's criterion: within 5 % over 40-95 rad/s at the
    # default ramp. The steady curve is the exact periodic one (its own check: tests/test_periodic.py);
    # the equivalent linearization is itself 1.5 % below it in B1 at 96 rad/s.
    # Measured worst: B1 2.6 % (speed column) / 3.1 % (zero crossings), B2 3.6 % / 3.9 %. Most of
    # it is the run's own distance from the steady curve (analysis/ramp_rate.py): B1 2.6 % near
    # its antiresonance at 92.5 rad/s, where the swept response lags (7.4 % with a 10 s ramp, so
    # the default ramp matters), and B2 3.3 % at 40 rad/s, where the rotor's speed ripple puts a
    # third harmonic of the force on the second resonance (at any ramp).
    ref, _, _ = periodic_curves(Params(), np.linspace(30.0, 100.0, 141))
    order = np.argsort(ref.omega)
    steady1 = np.interp(w, ref.omega[order], ref.B1[order])
    steady2 = np.interp(w, ref.omega[order], ref.B2[order])
    assert np.max(np.abs(B2[band] / steady2[band] - 1)) < 0.05
    assert np.max(np.abs(B1[band] / steady1[band] - 1)) < 0.05


def test_speed_from_zero_crossings(truth):
    # The floating frame's displacement crosses zero once a revolution; three-cycle averages of
    # the crossing rate follow the true speed: measured within 1.15 % over 40-95 rad/s (at 40
    # rad/s, where the true speed ripples by about 1 % within a revolution); tolerance 2 %.
    *_, d = truth
    t, dt = d["time_s"], float(np.median(np.diff(d["time_s"])))
    a2 = (d["a1_g"] - d["a3_g"]) * G
    x3 = integrate_twice(d["a1_g"] * G, dt, 1.0) - integrate_twice(a2, dt, 1.0)
    inner = t < t[-1] - 4.0
    speed, _ = estimate_speed(t[inner], x3[inner])
    true = d["rotor_speed_rad_s"][inner]
    sel = (true > 40) & (true < 95) & np.isfinite(speed)
    assert np.max(np.abs(speed[sel] / true[sel] - 1)) < 0.02


def test_integrate_twice_removes_an_offset():
    # x = A sin(w t) sampled at 1 kHz, acceleration with an offset of 0.1 g: the double integral
    # recovers x more than 4 high-pass periods from the ends (where MeasureSettings.edge_periods
    # drops the samples) within 0.5 % of A (closed form; measured 2.2e-3 A at 4 s from the ends,
    # 6e-4 A beyond 6 s, the trapezoidal rule's (w dt)^2 / 12 twice; at 2-4 s from the ends the
    # filter's start-up leaves 7 %).
    t = np.arange(0, 20, 1e-3)
    w, A = 60.0, 2e-3
    a = -A * w * w * np.sin(w * t) + 0.1 * G
    x = integrate_twice(a, 1e-3, 1.0)
    inner = (t > 4) & (t < 16)
    assert np.max(np.abs(x[inner] - A * np.sin(w * t[inner]))) < 5e-3 * A
    middle = (t > 6) & (t < 14)
    assert np.max(np.abs(x[middle] - A * np.sin(w * t[middle]))) < 1e-3 * A


def _write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    return path


@pytest.mark.parametrize("case, message", [
    ("missing", "does not exist"),
    ("no_a3", "needs the columns a1_g and a3_g (or a1_m_s2 and a3_m_s2)"),
    ("no_time", "no column time_s"),
    ("short", "10 rows, need at least 200"),
    ("text", "line 7, column a1_g: 'abc' is not a number"),
    ("backwards", "time_s must increase"),
])
def test_bad_files_are_one_line_errors(tmp_path, capsys, case, message):
    t = np.arange(500) * 1e-3
    good = [(ti, 0.1 * np.sin(60 * ti), 0.2 * np.sin(60 * ti)) for ti in t]
    path = tmp_path / f"{case}.csv"
    if case == "no_a3":
        _write(path, ["time_s", "a1_g"], [r[:2] for r in good])
    elif case == "no_time":
        _write(path, ["t", "a1_g", "a3_g"], good)
    elif case == "short":
        _write(path, ["time_s", "a1_g", "a3_g"], good[:10])
    elif case == "text":
        rows = list(good)
        rows[5] = (rows[5][0], "abc", rows[5][2])
        _write(path, ["time_s", "a1_g", "a3_g"], rows)
    elif case == "backwards":
        rows = list(good)
        rows[100] = (rows[98][0], rows[100][1], rows[100][2])
        _write(path, ["time_s", "a1_g", "a3_g"], rows)
    out = tmp_path / "never"
    assert main(["measure", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("vffs: error: ") and message in err, err
    assert not out.exists()


def test_reads_m_s2_columns(tmp_path):
    t = np.arange(0, 8, 1e-3)
    path = _write(tmp_path / "si.csv", ["time_s", "a1_m_s2", "a3_m_s2"],
                  [(ti, -1e-3 * 3600 * np.sin(60 * ti), 2e-3 * 3600 * np.sin(60 * ti)) for ti in t])
    rec = read_accelerations(path)
    assert rec.speed is None and np.max(np.abs(rec.a1)) == pytest.approx(3.6, rel=1e-3)
