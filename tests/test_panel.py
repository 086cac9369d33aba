"""The MuJoCo panel model (mjcf/panel, vffs_mj.panel) against Section II.C of the paper.

Each case is simulated once (module-scoped fixture) after a 1.5 s transient. Always stretched,
the force is periodic and one short record (4.096 s, three Welch windows) gives its spectrum. In
the mixed and slack regimes the panel's motion can be chaotic (with the loss factor 0.1 at e = 3 mm
and A2 = 4 mm at e = 6 mm, where a 1e-12 rad change of one hinge angle at the start has grown to
the size of the force after 2-3 s: analysis/panel_chaos.py), so a record's PSD is one
realisation: those cases and e = 0 get 32.768 s records (31 Welch segments) and the
claims of Section II.C are tested on the segments' statistics, with margins of three standard
errors of the mean (``HarmonicStats.sem``, counting only the 16 non-overlapping segments as
independent).
"""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from vffs_mj import cli, panel
from vffs_mj.panel import spectral

pytestmark = pytest.mark.xdist_group("panel")  # one worker simulates the cases once

MM = 1e-3
W12 = 2 * math.pi * 12.0
PANEL = panel.Panel()
CASES = {  # (slack e, amplitude A2) [mm], Fig. 4 and Fig. 5 of the paper
    "stretched": (-6, 6), "mixed_-3": (-3, 6), "mixed_0": (0, 6), "mixed_3": (3, 6),
    "slack_6": (6, 6), "slack_A4": (6, 4),
}
LONG = {"mixed_0", "mixed_3", "slack_A4"}  # the chaotic cases the harmonic claims are about
SIGMAS = 3.0  # margins: three standard errors of the segments' mean


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, (e, a) in CASES.items():
        out[name] = panel.simulate_panel(PANEL, panel.Drive(e * MM, a * MM, W12),
                                         duration=32.768 if name in LONG else 4.096, transient=1.5)
    return out


def low(st, k):
    """Lower bound of harmonic k's mean PSD: mean - 3 standard errors."""
    return st.mean[k] - SIGMAS * st.sem[k]


def high(st, k):
    return st.mean[k] + SIGMAS * st.sem[k]


@pytest.mark.parametrize("path", [panel.PANEL_XML, panel.PANEL_SCENE_XML])
def test_scenes_load_and_step(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    d.qpos[:] = panel.initial_qpos(m, dataclasses.replace(PANEL, n_links=16), 0.0)  # the file's 16 links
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


def test_the_files_numbers_are_the_panels():
    # panel.xml writes out the defaults of a 16-link panel at e = 0 (its comments give the arithmetic):
    # every joint's stiffness and damping and every link's mass as Python recomputes them, to the
    # 4 digits the file holds.
    own = mujoco.MjModel.from_xml_path(str(panel.PANEL_XML))
    built = panel.build_panel_model(dataclasses.replace(PANEL, n_links=16), 0.0)
    assert np.allclose(own.jnt_stiffness, built.jnt_stiffness, rtol=2e-3)
    assert np.allclose(own.dof_damping, built.dof_damping, rtol=2e-3)
    assert np.allclose(own.body_mass, built.body_mass, rtol=2e-3)


def test_no_warnings(runs):
    assert all(not r.warnings for r in runs.values())


def test_stiffness_is_reported_not_tested_against_the_paper(runs):
    # The chain model's stiffness (100,500 N/m with 24 links) is 17 % below the paper's FE value of
    # 121,000 N/m (Section II.C.3): a result for the accuracy page (docs/accuracy.md), not a tolerance. Here only
    # that it is a tensile stiffness of the right order: above half the straight strip's
    # eta E b t / L0 and below it times the dynamic gain of a bar whose far end is driven,
    # (beta L) / sin(beta L) ~ 1 + (beta L)^2 / 6, beta = w / c, c = sqrt(EA / mu): 1.0074 at 12 Hz
    # (measured without gravity and 16 links: 1.0078; with gravity and 24 links the sag at the instant
    # of zero tension softens it to 0.918).
    k = panel.fit_stiffness(runs["stretched"])
    ea = PANEL.effective_modulus * PANEL.width * PANEL.thickness
    beta_l = W12 * PANEL.length / math.sqrt(ea / (PANEL.mass / PANEL.length))
    assert 0.5 * PANEL.nominal_stiffness < k < PANEL.nominal_stiffness * (beta_l / math.sin(beta_l) + 0.002)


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


def test_the_chaotic_regimes_are_chaotic_and_the_stretched_one_is_not():
    # Two starts 1e-12 rad apart in one hinge angle: always stretched the difference decays; in the
    # mixed regime at e = 3 mm it reaches the size of the force within the record (measured: 10 %
    # of its standard deviation after 1.9 s, analysis/panel_chaos.py). With the loss factor 0.1 the
    # mixed regime at e = 0 and -3 mm is periodic (the difference decays at 0.15 and 0.09 /s); with
    # the damping before issue #34 (0.0075) e = 0 was chaotic too.
    def gap(e_mm, duration):
        d = panel.Drive(e_mm * MM, 6 * MM, W12)
        a = panel.simulate_panel(PANEL, d, duration=duration, transient=0.5)
        b = panel.simulate_panel(PANEL, d, duration=duration, transient=0.5, perturbation=1e-12)
        return np.max(np.abs(a.force - b.force)[-500:]), np.std(a.force)

    g_stretched, _ = gap(-6, 2.5)
    g_mixed, sd = gap(3, 4.5)
    assert g_stretched < 1e-6  # N: the 1e-12 start stays a rounding-level difference
    assert g_mixed > 0.1 * sd  # the two runs are unrelated by the end


def test_segment_statistics_reproduce_welch(runs):
    # The Welch PSD is the mean of the segments' periodograms (scipy.signal.welch, independently)
    run = runs["mixed_0"]
    st = run.harmonic_stats()
    assert st.segments == 31
    assert np.allclose(st.welch, run.harmonics(), rtol=1e-12)
    assert np.all(st.mean >= st.welch * (1 - 1e-12))  # each segment's peak is its largest bin near k f0


def test_mixed_regimes_have_harmonics(runs):
    # Section II.C.1: with both tension and slack the force has 2nd and 3rd harmonics, well above
    # the always-slack case (Delta L = -2 mm), whose PSD the paper calls nearly zero. Measured over
    # 63 segments with the loss factor 0.1 and 24 links (analysis/panel_chaos.py): 2nd harmonic 32
    # and 60 x the slack case's (e = 0, 3 mm), 3rd 4.0 and 65 x. Tested at 3 standard errors: the
    # 2nd at least 5 x, the 3rd above. (With the damping before issue #34, 0.0075, and 16 links:
    # 99-122 x and 8-14 x.)
    slack = runs["slack_A4"].harmonic_stats()
    for name in ("mixed_0", "mixed_3"):
        st = runs[name].harmonic_stats()
        assert low(st, 1) > 5 * high(slack, 1), name
        assert low(st, 2) > high(slack, 2), name
        # fundamental highest, then 2nd, then 3rd (Section V.1)
        assert low(st, 0) > high(st, 1) and low(st, 1) > high(st, 2), name


def test_stretched_harmonics_are_deterministic_across_solver_settings(runs):
    # Always stretched the force is periodic: its harmonics do not depend on the integrator or the
    # step within 1 % (measured with the loss factor 0.1 and 24 links on 8.192 s records,
    # analysis/panel_chaos.py: 0.04 / 0.07 / 0.28 % at f0, 2 f0, 3 f0 for 100 us against 50 us;
    # 0.00 / 0.01 / 0.04 % with the implicit integrator; 0.04 / 0.13 / 0.37 % with RK4 at 5 us, left
    # out here for its cost: RK4 must step below 2.78 / (beta w_max^2) = 7 us with 24 links, as it
    # takes the Kelvin-Voigt damping explicitly).
    base = runs["stretched"].harmonics()
    d = panel.Drive(-6 * MM, 6 * MM, W12)
    for changes in ({"timestep": 1e-4}, {"integrator": "implicit"}):
        h = panel.simulate_panel(dataclasses.replace(PANEL, **changes), d, duration=4.096, transient=1.5).harmonics()
        assert np.allclose(h, base, rtol=0.01), changes


def test_always_slack_is_small(runs):
    # Section II.C.2: always slack, PSD nearly zero compared with the stretched case
    assert high(runs["slack_A4"].harmonic_stats(), 0) < 0.01 * runs["stretched"].harmonics()[0]


def test_fundamental_rises_as_slack_falls(runs):
    # Fig. 4: PSD at 12 Hz 0.13e5, 0.31e5, 1.37e5, 2.71e5, 3.65e5 for e = 6, 3, 0, -3, -6 mm;
    # each step at 3 standard errors of the segments' mean
    order = ["slack_6", "mixed_3", "mixed_0", "mixed_-3", "stretched"]
    stats = [runs[n].harmonic_stats() for n in order]
    assert all(high(a, 0) < low(b, 0) for a, b in zip(stats, stats[1:]))


def test_cli_spectrum_writes_peaks(tmp_path, capsys):
    out = tmp_path / "new" / "dir"
    rc = cli.main(["panel", "spectrum", "--slack-mm", "6", "--amplitude-mm", "4", "--duration-s",
                   "2.048", "--transient-s", "0.5", "--out", str(out), "--quiet"])
    assert rc == 0
    lines = (out / "panel_peaks.csv").read_text().splitlines()
    assert lines[0] == ",".join(panel.studies.PEAK_COLUMNS)
    assert lines[0].startswith("slack_mm,amplitude_mm,tension_mm,regime,psd_f1,psd_f2,psd_f3,")  # the contract, extended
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
