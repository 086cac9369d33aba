"""The MuJoCo panel model (mjcf/panel, vffs_mj.panel) against Section II.C of the paper.

Each case is simulated once (module-scoped fixture) with a 4.096 s record after a 1.5 s
transient: three 4096-sample Welch windows. The force is periodic in the steady state, so the
PSD at the harmonics does not depend on how many windows are averaged; one would do, three
show that the record is steady.
"""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from vffs_mj import cli, panel
from vffs_mj.panel import spectral

MM = 1e-3
W12 = 2 * math.pi * 12.0
PANEL = panel.Panel()
CASES = {  # (slack e, amplitude A2) [mm], Fig. 4 and Fig. 5 of the paper
    "stretched": (-6, 6), "mixed_-3": (-3, 6), "mixed_0": (0, 6), "mixed_3": (3, 6),
    "slack_6": (6, 6), "slack_A4": (6, 4),
}


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, (e, a) in CASES.items():
        out[name] = panel.simulate_panel(PANEL, panel.Drive(e * MM, a * MM, W12), duration=4.096,
                                   transient=1.5)
    return out


@pytest.mark.parametrize("path", [panel.PANEL_XML, panel.PANEL_SCENE_XML])
def test_scenes_load_and_step(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    d.qpos[:] = panel.initial_qpos(m, PANEL, 0.0)
    for _ in range(2000):
        mujoco.mj_step(m, d)
    assert not any(w.number for w in d.warning)
    for name in ("beam_fixed", "clamp_fixed", "link_1", "panel_tip", "beam_moving"):
        m.body(name)
    m.joint("drive"), m.site("fixed_end"), m.sensor("fixed_end_force"), m.equality("moving_clamp")


def test_mass_and_remesh():
    # Table 1: 328 x 800 x 4 mm at 1200 kg/m^3, less the open area of the slots
    for n in (8, 16, 24):
        pm = dataclasses.replace(PANEL, n_links=n)
        m = panel.build_panel_model(pm, 0.0)
        links = sum(m.body(f"link_{i}").mass[0] for i in range(1, n + 1))
        assert links == pytest.approx(1200 * 0.328 * 0.8 * 0.004 * (1 - PANEL.open_area), rel=1e-9)
        assert m.njnt == 2 * n + 2


def test_static_stretch_matches_strip_formula():
    # no gravity, pre-stretch 6 mm, no motion: force = eta E b t / L0 x 6 mm (a strip in tension)
    pm = dataclasses.replace(PANEL, gravity=0.0)
    run = panel.simulate_panel(pm, panel.Drive(-6 * MM, 0.0, W12), duration=0.1, transient=0.5)
    expected = PANEL.ligament_efficiency * 17.22e6 * 0.8 * 0.004 / 0.328 * 6 * MM
    assert np.allclose(run.force, expected, rtol=2e-3)


def test_no_warnings(runs):
    assert all(not r.warnings for r in runs.values())


def test_stiffness_is_reported_not_tested_against_the_paper(runs):
    # The chain model's stiffness (106,700 N/m) is 12 % below the paper's FE value of 121,000 N/m
    # (Section II.C.3): a result for the README's accuracy section, not a tolerance. Here only
    # that it is a tensile stiffness of the right order: below the straight strip's eta E b t / L0
    # (bending and sag can only soften it) and above half of it.
    k = panel.fit_stiffness(runs["stretched"])
    assert 0.5 * PANEL.nominal_stiffness < k < PANEL.nominal_stiffness


def test_stretched_psd_equals_its_first_harmonic(runs):
    run = runs["stretched"]
    p1, p2, p3 = run.harmonics()
    # The Welch PSD at 12 Hz against the force's own first harmonic, taken by a direct Fourier
    # sum over whole periods (independent of Welch): F^2 / (2 ENBW) for a sinusoid of amplitude
    # F (docs/equations.md). 12 Hz lies 0.15 bins off the grid: the Hamming window's scalloping
    # costs at most 1.2 % there; tolerance 3 %.
    periods = int(run.time.size * run.drive.freq_hz / run.fs_hz)
    n = int(round(periods * run.fs_hz / run.drive.freq_hz))  # whole periods, to within one sample
    f, t = run.force[:n], run.time[:n]
    w = run.drive.omega
    amp = 2.0 / n * abs(np.sum(f * np.exp(-1j * w * t)))
    assert p1 == pytest.approx(spectral.sinusoid_peak_psd(amp), rel=0.03)
    # Section V.1: in the always-stretched regime only the excitation frequency shows
    assert p2 < 0.05 * p1 and p3 < 0.05 * p1


def test_mixed_regimes_have_harmonics(runs):
    # Section II.C.1: with both tension and slack the force has 2nd and 3rd harmonics
    slack = runs["slack_A4"].harmonics()  # Delta L = -2 mm: always slack
    for name in ("mixed_0", "mixed_3"):
        p = runs[name].harmonics()
        assert p[1] > 5 * slack[1] and p[2] > 5 * slack[2], name
        assert p[0] > p[1] > p[2], name  # fundamental highest, then 2nd, then 3rd (Section V.1)


def test_always_slack_is_small(runs):
    # Section II.C.2: always slack, PSD nearly zero compared with the stretched case
    assert runs["slack_A4"].harmonics()[0] < 0.01 * runs["stretched"].harmonics()[0]


def test_fundamental_rises_as_slack_falls(runs):
    # Fig. 4: PSD at 12 Hz 0.13e5, 0.31e5, 1.37e5, 2.71e5, 3.65e5 for e = 6, 3, 0, -3, -6 mm
    order = ["slack_6", "mixed_3", "mixed_0", "mixed_-3", "stretched"]
    p1 = [runs[n].harmonics()[0] for n in order]
    assert all(a < b for a, b in zip(p1, p1[1:]))


def test_cli_spectrum_writes_peaks(tmp_path, capsys):
    out = tmp_path / "new" / "dir"
    rc = cli.main(["panel", "spectrum", "--slack-mm", "6", "--amplitude-mm", "4", "--duration-s",
                   "2.048", "--transient-s", "0.5", "--out", str(out), "--quiet"])
    assert rc == 0
    lines = (out / "panel_peaks.csv").read_text().splitlines()
    assert lines[0] == "slack_mm,amplitude_mm,tension_mm,regime,psd_f1,psd_f2,psd_f3"
    assert lines[1].startswith("6,4,-2,always_slack,")
    assert (out / "panel_spectrum.png").stat().st_size > 0
    assert not list(out.glob(".*.part"))  # results.write_atomic's temporary names


@pytest.mark.parametrize("argv", [
    ["panel", "spectrum", "--slack-mm", "1,x"],
    ["panel", "spectrum", "--amplitude-mm", "nan"],
    ["panel", "spectrum", "--amplitude-mm", "0"],
    ["panel", "spectrum", "--duration-s", "1"],
    ["panel", "stiffness", "--freq-hz", "-3"],
])
def test_cli_bad_input(argv, tmp_path, capsys):
    assert cli.main(argv + ["--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("vffs: error:") and len(err.splitlines()) == 1


def test_cli_negative_slack_list_parses():
    # the issue's own spelling: "--slack-mm -6,-3,0,3,6" (a value, not an option)
    args = cli.build_parser().parse_args(["panel", "spectrum", "--slack-mm", "-6,-3,0,3,6",
                                          "--out", "x"])
    assert args.slack_mm == "-6,-3,0,3,6"
