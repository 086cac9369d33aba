"""The panel at the screen's operating point (issue #22 item 3): the panel of Section II driven by
the relative motion of the screen's exact periodic orbit."""

import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.cli import main
from vffs_mj.exact.continuation import solutions_at
from vffs_mj.exact.operating import pick_orbit
from vffs_mj.exact.periodic import orbit_time_series
from vffs_mj.panel.model import Drive, Panel, simulate_panel
from vffs_mj.panel.studies import operating_drive

PAPER = vf.Params.preset("paper")
W12 = 2 * np.pi * 12.0  # the paper's panel excitation (Section II.C)

pytestmark = pytest.mark.xdist_group("panel")


def test_the_drive_is_the_screens_relative_motion():
    # The drive's 15 harmonics against the orbit's closed form at 777 instants (not the 2048 the
    # harmonics were taken from). The first panel of the paper's screen is one of those that pull
    # when x2 < -delta (eq. 9: half the panels each way), so its stretch is -x2. Measured: 4.7e-6 of B2.
    d = operating_drive(PAPER, 98.6)
    orbit = pick_orbit(solutions_at(PAPER, [98.6]).orbits[0])
    ts = orbit_time_series(orbit, n=777)
    th = 98.6 * ts.t
    x = sum(a * np.cos(k * th) + b * np.sin(k * th) for k, a, b in d.harmonics)
    assert np.abs(x + ts.x2).max() < 1e-5 * orbit.B2
    # the orbit is odd-symmetric (eq. 9), so the stretch has no mean: measured 2e-18 m
    assert d.slack == pytest.approx(PAPER.panels.slack, abs=1e-12) and d.amplitude == pytest.approx(orbit.B2)


def test_a_pure_sine_through_the_harmonic_drive_is_todays_panel():
    # Always stretched (e = -6 mm): the same record to round-off (measured: 1e-11 of the force).
    sine = Drive(slack=-0.006, amplitude=0.006, omega=W12)
    same = Drive(slack=-0.006, amplitude=0.006, omega=W12, harmonics=((1, 0.0, 0.006),))
    a = simulate_panel(Panel(), sine, duration=2.048, transient=0.5)
    b = simulate_panel(Panel(), same, duration=2.048, transient=0.5)
    assert np.abs(a.force - b.force).max() <= 1e-9 * np.abs(a.force).max()
    # Mixed regime (e = +3 mm): chaotic, so the records part; the harmonics' PSD agree within the
    # spread over the records' Welch segments (3 standard errors; measured |z| = 1.18, 0.88, 1.75).
    sine = Drive(slack=0.003, amplitude=0.006, omega=W12)
    same = Drive(slack=0.003, amplitude=0.006, omega=W12, harmonics=((1, 0.0, 0.006),))
    sa = simulate_panel(Panel(), sine, duration=8.192, transient=2.0).harmonic_stats()
    sb = simulate_panel(Panel(), same, duration=8.192, transient=2.0).harmonic_stats()
    z = (sa.mean - sb.mean) / np.sqrt(sa.sem ** 2 + sb.sem ** 2)
    assert np.all(np.abs(z) < 3.0), z


def test_the_mid_span_acceleration_follows_a_stretched_panel():
    # A pre-stretched panel driven slowly (2 Hz) stretches uniformly: along the span its mid-span
    # node moves with half the moving end, so its x acceleration is -A w^2 sin(w t) / 2.
    # Measured: correlation 0.9998, peak 0.498 against 0.474 m/s^2.
    w = 2 * np.pi * 2.0
    run = simulate_panel(Panel(), Drive(slack=-0.006, amplitude=0.006, omega=w), duration=2.048, transient=2.0,
                         ramp=1.5, mid_span=True)
    expect = -0.5 * 0.006 * w ** 2 * np.sin(w * run.time)
    ax = run.mid_acc[:, 0]
    assert np.corrcoef(ax, expect)[0, 1] > 0.999
    assert np.abs(ax).max() == pytest.approx(np.abs(expect).max(), rel=0.10)


def test_vffs_panel_operating_prints_the_mid_span_acceleration(tmp_path, capsys):
    out = tmp_path / "op"
    assert main(["panel", "operating", "--omega", "98.6", "--duration-s", "2.048", "--transient-s", "0.5",
                 "--out", str(out), "--quiet"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("panel mid-span: ") and " g peak, " in line and "98.6 rad/s" in line
    header = (out / "panel_operating.csv").read_text().splitlines()[0]
    assert header == "time_s,x2_mm,force_N,mid_acc_g"
    assert (out / "panel_operating.png").stat().st_size > 0
