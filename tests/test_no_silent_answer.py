"""No silent wrong answer (issue #33): the Python API checks what the command line checks, a reversed
range gives the forward range's answer, an absolute scatter that looks like a forgotten % is
warned about, and a recording that cannot be written is one error."""

import math
import warnings

import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.cli import main
from vffs_mj.machine.measurement import AccelerationRecord
from vffs_mj.params import PanelParams, ScreenParams

P = vf.Params.preset("paper")


@pytest.mark.parametrize("make, words", [
    (lambda: vf.Params(screen=ScreenParams(m1=math.nan)), "screen.m1 = nan: must be a finite number"),
    (lambda: vf.Params(screen=ScreenParams(m1=-1.0)), "screen.m1 = -1.0: must be > 0"),
    (lambda: vf.Params(screen=ScreenParams(r=-0.1)), "screen.r = -0.1: must be > 0"),
    (lambda: vf.Params(panels=PanelParams(count=7)), "panels.count = 7: must be even"),
    (lambda: vf.Params(panels=PanelParams(slack=-1.0)), "panels.slack = -1.0: must be >= 0"),
    (lambda: vf.Params(screen="abc"), "screen = 'abc': must be a ScreenParams"),
    (lambda: vf.Params(screen=ScreenParams(c1x=0.0, c2x=0.0)), "an undamped screen"),
    (lambda: vf.Params.preset(None), "unknown preset None; allowed: paper, paper-planar"),
], ids=["nan mass", "negative mass", "negative r", "odd count", "negative slack", "a string", "undamped",
        "preset None"])
def test_parameters_made_in_python_are_checked_as_a_config_is(make, words):
    # vf.Params(...) built field by field took all of these (issue #33 item 3): a negative r gave
    # B1 = -1.27 mm, m1 = nan a sweep of no rows.
    with pytest.raises(vf.ParamError, match=words.replace("(", r"\(").replace(")", r"\)")):
        make()


@pytest.fixture(scope="module")
def exact_data():
    return vf.sweep(P, np.linspace(70.0, 120.0, 6), method="periodic")


CALLS = [
    ("sweep text grid", lambda d: vf.sweep(P, "abc"), "omega = 'abc': must be numbers"),
    ("sweep 1e30", lambda d: vf.sweep(P, [1e30]), "is not a frequency > 0 and <= 10000"),
    ("robust inf", lambda d: vf.robust(P, math.inf, 2, scatter={"screen.k2x": "10%"}), "omega = inf"),
    ("robust 1.5 samples", lambda d: vf.robust(P, 100.0, 1.5, scatter={"screen.k2x": "10%"}),
     "samples = 1.5: must be an integer"),
    ("robust batch 0", lambda d: vf.robust(P, 100.0, 2, scatter={"screen.k2x": "10%"}, batch=0),
     "batch = 0: must be >= 1"),
    ("robust seed text", lambda d: vf.robust(P, 100.0, 2, scatter={"screen.k2x": "10%"}, seed="abc"),
     "seed = 'abc': must be an integer"),
    ("fit step 0", lambda d: vf.fit(d, P, ["screen.k2x"], step=0), "step = 0: must be > 0"),
    ("fit tol -1", lambda d: vf.fit(d, P, ["screen.k2x"], tol=-1), "tol = -1: must be > 0"),
    ("map empty values", lambda d: vf.design_map(P, 98.6, "panels.slack", [], "screen.k2x", [2e6, 3e6]),
     "values1: give at least one value"),
    ("empty record", lambda d: vf.measure(AccelerationRecord(time=np.zeros(0), a1=np.zeros(0), a3=np.zeros(0))),
     "0 samples, need at least 200"),
    ("unsorted record", lambda d: vf.measure(AccelerationRecord(time=np.arange(300)[::-1] * 1e-3,
                                                                 a1=np.zeros(300), a3=np.zeros(300))),
     "time must increase"),
    ("mismatched record", lambda d: AccelerationRecord(time=np.arange(300) * 1e-3, a1=np.zeros(299)),
     "channel a1 has 299 samples, time has 300"),
    ("simulate omega 0", lambda d: vf.simulate(P, 0.0, 1.0), "omega = 0.0: must be a finite number > 0"),
    ("simulate duration -1", lambda d: vf.simulate(P, 100.0, -1.0), "duration = -1.0"),
    ("chart max_points 0", lambda d: vf.operating_chart(P, "panels.slack", 0.005, 0.01, (60, 150), max_points=0),
     "max_points = 0: must be >= 2"),
    ("orbit at text", lambda d: vf.periodic_orbit(P, "abc"), "omega = 'abc': must be a number"),
    ("design B2 -15", lambda d: vf.design(P, 98.6, "B2_mm", -15.0, "panels.slack", 0.001, 0.03),
     "VALUE must be > 0"),
    ("compare nothing", lambda d: vf.compare(vf.SweepResult(params=P, curves=())), "the sweep holds no curve"),
    ("solutions at none", lambda d: vf.solutions_at(P, []), "omegas: give at least one value"),
]


@pytest.mark.parametrize("name, call, words", CALLS, ids=[c[0] for c in CALLS])
def test_the_api_refuses_what_the_command_line_refuses(exact_data, name, call, words):
    # Each of these raised a raw TypeError/ValueError/LinAlgError or returned a result (issue #33
    # item 3); now one ParamError naming the value.
    with pytest.raises(vf.ParamError) as info:
        call(exact_data)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_a_reversed_map_range_gives_the_forward_maps_cells(tmp_path):
    # --vary panels.slack=0.03:0:3 gave NaN rows at slack 0 ("3 with none"), where 0:0.03:3 finds
    # one stable orbit in each: the row is continued upwards whichever way the grid runs.
    grid = np.linspace(0.0, 0.03, 3)
    forward = vf.design_map(P, 98.6, "panels.slack", grid, "screen.k2x", [2.7e6], workers=0)
    reverse = vf.design_map(P, 98.6, "panels.slack", grid[::-1], "screen.k2x", [2.7e6], workers=0)
    for name in ("n_orbits", "n_stable", "B2_mm", "a1_g"):
        np.testing.assert_array_equal(reverse.data[name][0], forward.data[name][0][::-1], err_msg=name)
    assert np.all(forward.data["n_stable"][0] == 1)


def test_a_reversed_continue_range_is_the_forward_one(tmp_path):
    # vffs continue --vary panels.slack=0.03:0 stopped at the step floor (exit 1), 0:0.03 succeeds.
    import csv

    for rng, name in (("0:0.03", "fwd"), ("0.03:0", "rev")):
        assert main(["continue", "--vary", f"panels.slack={rng}", "--omega", "100", "--out", str(tmp_path / name),
                     "--quiet"]) == 0
    rows = [list(csv.DictReader(open(tmp_path / n / "continuation.csv"))) for n in ("fwd", "rev")]
    assert rows[0] == rows[1]


def test_an_absolute_scatter_that_looks_like_a_forgotten_percent_is_warned_about():
    # --scatter screen.k2x=10 is 10 N/m on 2.7e6 N/m: a std of 4e-5 mm with no word (issue #33 item 5)
    from vffs_mj.sizing.forms import parse_scatter

    with pytest.warns(vf.VffsWarning, match="did you mean 10% "):
        parse_scatter("screen.k2x=10", P)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_scatter("panels.slack=0.001", P)  # 1 mm on 6 mm: a real absolute spread


def test_a_recording_into_a_folder_that_takes_no_file_is_one_error(tmp_path, capsys):
    # --rrd /proc/x.rrd said "No such file or directory" for a folder that exists; the library
    # raised rerun's RuntimeError naming its temporary file (issue #33 items 8, 13).
    result = vf.sweep(P, [100.0])
    with pytest.raises(OSError, match=r"the recording cannot be written") as info:
        vf.log_sweep(result, "/proc/x.rrd")
    assert info.value.filename == "/proc/x.rrd" and ".part" not in str(info.value)
    assert main(["sweep", "--omega", "100", "--rrd", "/proc/x.rrd", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the folder is not writable (it takes no new file)" in err


def test_panels_too_stiff_for_the_time_step_are_refused_at_once(tmp_path, capsys):
    # --set panels.stiffness=1e12 (the largest allowed) ran silently for minutes (issue #33 item 9):
    # the stretched screen's fastest mode (1.3e5 rad/s) needs 22,778 RK4 steps a period at 90 rad/s.
    import time

    t0 = time.perf_counter()
    assert main(["sweep", "--method", "mujoco", "--set", "panels.stiffness=1e12", "--omega", "90:100:3",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "steps a period at w = 90 rad/s (at most 4,096)" in err
    assert not (tmp_path / "o").exists() and time.perf_counter() - t0 < 30
    with pytest.raises(vf.ParamError, match="steps a period"):
        vf.simulate(P.replace(**{"panels.stiffness": 1e12}), 95.0, 0.1)


def test_a_one_segment_spectrum_says_it_has_no_spread():
    # Issue #33 item 11: at the shortest record (one Welch segment) the table printed
    # "+- nan / nan / nan (1 segments)"; it says that one segment has no spread.
    from vffs_mj.panel.studies import spectrum_study

    text = spectrum_study([0.0], [0.006], duration=2.048, transient=0.5).summary()
    assert "nan" not in text and "1 segment: no spread" in text
