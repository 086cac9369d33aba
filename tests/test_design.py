"""vffs design / map: every solution of a target, its margins, and bad input (one line, exit 2)."""

import csv
import math
import subprocess
import sys

import numpy as np
import pytest

from vffs_mj.cli import main
from vffs_mj.errors import ParamError
from vffs_mj.exact.continuation import continue_parameter, solutions_at
from vffs_mj.sizing.targets import design
from vffs_mj.exact.operating import operating_point
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import periodic_orbit

PAPER = PRESETS["paper"]
STRONG = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})


def test_paper_target_met_and_sensitivity():
    r = design(PAPER, 100.0, "B2_mm", 15.0, "panels.slack", 0.0, 0.03)
    assert len(r.designs) == 1
    d = r.designs[0]
    # the orbit at the found slack, by an independent Newton shooting from eq. (13)'s guess
    orbit = periodic_orbit(PAPER.replace(**{"panels.slack": d.value}), 100.0)
    assert orbit.B2 * 1e3 == pytest.approx(15.0, rel=1e-8)
    assert d.stable and orbit.stable
    h = 1e-5
    up = periodic_orbit(PAPER.replace(**{"panels.slack": d.value + h}), 100.0).B2 * 1e3
    dn = periodic_orbit(PAPER.replace(**{"panels.slack": d.value - h}), 100.0).B2 * 1e3
    assert d.sensitivity == pytest.approx((up - dn) / (2 * h), rel=1e-4)
    # the paper's screen has no fold at 50-150 rad/s (docs/periodic.md): no jump on either side
    assert math.isnan(d.fold_below) and math.isnan(d.fold_above)
    assert d.quantities["a3_g"] == pytest.approx(operating_point(orbit).row()["a3_g"], rel=1e-6)


def test_strong_case_every_branch_and_fold_margins():
    # docs/periodic.md: folds of the strong case at 121.2549 and 111.3209 rad/s
    sol = solutions_at(STRONG, [115.0])
    B2 = sorted(o.B2 for o in sol.orbits[0])
    assert len(B2) == 3
    target = 1e3 * B2[2]  # the upper branch's amplitude at e = 30 mm
    r = design(STRONG, 115.0, "B2_mm", target, "panels.slack", 0.029, 0.031)
    upper = [d for d in r.designs if abs(d.value - 0.03) < 1e-7]
    assert len(upper) == 1
    d = upper[0]
    assert d.stable
    assert d.fold_above == pytest.approx(121.2549, abs=2e-3)
    assert math.isnan(d.fold_below)  # the upper branch runs down in w without a fold
    assert d.margin_above == pytest.approx(121.2549 - 115.0, abs=2e-3)


def test_cli_design_writes_and_unreached_target(tmp_path, capsys):
    assert main(["design", "--omega", "100", "--target", "B2_mm=15", "--vary", "panels.slack=0:0.03",
                 "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader(open(tmp_path / "design.csv")))
    assert len(rows) == 1 and rows[0]["stable"] == "true"
    assert list(rows[0])[:2] == ["panels.slack", "omega_rad_s"]
    # issue #33 item 13: the key, its margin and the sensitivity again with their units in the
    # names, at the end (the columns before them keep their places)
    assert list(rows[0])[-3:] == ["panels.slack_m", "parameter_margin_m", "sensitivity_mm_per_m"]
    for plain, named in (("panels.slack", "panels.slack_m"), ("parameter_margin", "parameter_margin_m"),
                         ("sensitivity", "sensitivity_mm_per_m")):
        assert rows[0][plain] == rows[0][named]
    assert (tmp_path / "design.png").stat().st_size > 0
    assert len(list(csv.DictReader(open(tmp_path / "design_curve.csv")))) > 10
    capsys.readouterr()
    assert main(["design", "--omega", "100", "--target", "B2_mm=50", "--vary", "panels.slack=0:0.03",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "not reached; B2_mm spans 13.33" in out


@pytest.mark.parametrize("argv, words", [
    (["--target", "Q_mm=1", "--vary", "panels.slack=0:0.03"], "unknown column 'Q_mm'"),
    (["--target", "B2_mm", "--vary", "panels.slack=0:0.03"], "expected COLUMN=VALUE"),
    (["--target", "B2_mm=abc", "--vary", "panels.slack=0:0.03"], "VALUE must be a number"),
    (["--target", "B2_mm=15", "--vary", "panels.slak=0:0.03"], "unknown key"),
    (["--target", "B2_mm=15", "--vary", "panels.slack=0"], "expected KEY=MIN:MAX"),
    (["--target", "B2_mm=15", "--vary", "panels.slack=-1:0.03"], "panels.slack"),
    (["--target", "B2_mm=15", "--vary", "panels.slack=0:0.03", "--omega", "-3"], "--omega"),
])
def test_design_bad_input(tmp_path, capsys, argv, words):
    full = ["design", "--omega", "100", *argv, "--out", str(tmp_path)]
    if argv[-2] == "--omega":
        full = ["design", *argv, "--out", str(tmp_path)]
    assert main(full) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("vffs: error:") and words in err, err


# --- vffs map ---------------------------------------------------------------------------------
MAP_ARGS = ["map", "--omega", "100", "--vary", "panels.slack=0.004:0.008:4", "--vary", "screen.k2x=2.6e6:2.8e6:2",
            "--target", "B2_mm=16"]


def test_map_in_process_and_files(tmp_path):
    import xarray as xr

    from vffs_mj.sizing.maps import design_map

    assert main([*MAP_ARGS, "--workers", "0", "--quiet", "--out", str(tmp_path)]) == 0
    ds = xr.open_dataset(tmp_path / "map.nc", engine="scipy")
    assert ds["B2_mm"].shape == (2, 4)
    rows = list(csv.DictReader(open(tmp_path / "map.csv")))
    assert len(rows) == 8 and list(rows[0])[:2] == ["screen.k2x", "panels.slack"]
    # the cell at e = 30 mm, k3 = 5e6 N/m: the strong case at 115 rad/s has three orbits, two stable
    # (docs/periodic.md: unstable between the folds 111.32 and 121.25 rad/s)
    m = design_map(STRONG, 115.0, "panels.slack", [0.025, 0.03], "panels.k3", [5e6], workers=0)
    sol = solutions_at(STRONG, [115.0])
    assert m.data["n_orbits"][0, 1] == 3 and m.data["n_stable"][0, 1] == 2
    top = max((o for o in sol.orbits[0] if o.stable), key=lambda o: o.B2)
    assert m.data["B2_mm"][0, 1] == pytest.approx(top.B2 * 1e3, rel=1e-8)
    # The cell's operating quantities (computed from the flow the cell's orbit already has) equal
    # those of the orbit's own operating point (a fresh flow; checked against DOP853 in
    # tests/test_operating.py): peaks of 512 samples against 2048, refined by a parabola. Measured:
    # 1.2e-8 (a1_g), 8e-10 (a3_g), 2.6e-9 (F_panel_N), 6e-16 (stretched_fraction), 8.1e-6
    # (F_foundation_N, the sharpest-cornered peak); tolerances 1e-6 and 5e-5 for the latter.
    op = operating_point(top).row()
    for col in ("a1_g", "a3_g", "F_panel_N", "stretched_fraction", "F_foundation_N"):
        rel = 5e-5 if col == "F_foundation_N" else 1e-6
        assert m.data[col][0, 1] == pytest.approx(op[col], rel=rel), col
    assert (tmp_path / "map.png").stat().st_size > 0


def _start_cluster(tmp_path):
    import subprocess
    import sys
    import time

    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    deadline = time.time() + 30
    while not sched_file.exists() and time.time() < deadline:
        time.sleep(0.2)
    import json

    address = json.loads(sched_file.read_text())["address"]
    for _ in range(2):
        # each worker (a nanny and its worker process) in its own session, so that a test can
        # kill one whole, as a machine that drops out
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                       "--no-dashboard", "--nworkers", "1", "--host", "127.0.0.1",
                                       "--local-directory", str(tmp_path / f"dask-worker-{len(procs)}")],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
    from distributed import Client

    with Client(address, timeout="20s") as c:
        c.wait_for_workers(2, timeout=30)
    return address, procs


def _stop(procs):
    import os
    import signal

    for p in procs:
        try:
            os.killpg(p.pid, signal.SIGKILL) if p is not procs[0] else p.kill()
        except (ProcessLookupError, PermissionError):
            pass
    for p in procs:
        p.wait(timeout=10)


@pytest.mark.xdist_group("dask")  # one cluster at a time: side by side they compete for 2 cores
def test_map_on_a_remote_cluster_matches_the_local_run(tmp_path):
    local, remote = tmp_path / "local", tmp_path / "remote"
    assert main([*MAP_ARGS, "--workers", "0", "--quiet", "--out", str(local)]) == 0
    address, procs = None, []
    try:
        address, procs = _start_cluster(tmp_path)
        assert main([*MAP_ARGS, "--scheduler", address, "--quiet", "--out", str(remote)]) == 0
        assert main([*ROBUST_ARGS, "--scheduler", address, "--quiet", "--out", str(remote)]) == 0
        # issue #22 item 4: a study's sweeps on the scheduler too
        assert main(["study", "classical", "--quick", "--scheduler", address, "--quiet", "--out", str(remote)]) == 0
    finally:
        _stop(procs)
    assert (local / "map.csv").read_text() == (remote / "map.csv").read_text()
    assert main([*ROBUST_ARGS, "--workers", "0", "--quiet", "--out", str(local)]) == 0
    assert (local / "robust.csv").read_text() == (remote / "robust.csv").read_text()
    assert main(["study", "classical", "--quick", "--workers", "0", "--quiet", "--out", str(local)]) == 0
    for name in ("classical.csv", "classical_table.csv"):
        assert (local / name).read_text() == (remote / name).read_text(), name


def test_map_unreachable_scheduler(tmp_path, capsys):
    import time

    t = time.perf_counter()
    assert main([*MAP_ARGS, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path)]) == 2
    assert time.perf_counter() - t < 8
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler 'tcp://127.0.0.1:9': cannot connect" in err


@pytest.mark.parametrize("vary, words", [
    (["--vary", "panels.slack=0:0.03:4"], "give exactly two"),
    (["--vary", "panels.slack=0:0.03", "--vary", "screen.k2x=2e6:3e6:3"], "a map needs N"),
    (["--vary", "panels.slack=0:0.03:4", "--vary", "screen.k2=2e6:3e6:3"], "unknown key"),
    (["--vary", "panels.slack=0:0.03:1", "--vary", "screen.k2x=2e6:3e6:3"], "N = 1"),
    (["--vary", "panels.slack=0:0.03:4", "--vary", "panels.slack=0:0.02:3"], "must differ"),
    (["--vary", "panels.slack=0:0.03:4", "--vary", "screen.k2x=2e6:3e6:3", "--target", "nope=1"],
     "unknown column"),
    (["--vary", "panels.slack=0:0.03:4", "--vary", "screen.k2x=2e6:3e6:3", "--workers", "x"], "--workers"),
])
def test_map_bad_input(tmp_path, capsys, vary, words):
    assert main(["map", "--omega", "100", *vary, "--workers", "0", "--out", str(tmp_path)] if "--workers" not in vary
                else ["map", "--omega", "100", *vary, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("vffs: error:") and words in err, err


# --- vffs robust ------------------------------------------------------------------------------
ROBUST_ARGS = ["robust", "--omega", "100", "--samples", "4", "--scatter", "screen.k2x=10%",
               "--scatter", "panels.slack=uniform:0.001", "--seed", "3"]


def test_robust_seeded_and_independent(tmp_path):
    from vffs_mj.sizing.robustness import parse_scatter, robust

    sc = [parse_scatter("screen.k2x=10%", PAPER), parse_scatter("panels.slack=uniform:0.001", PAPER)]
    r = robust(PAPER, 100.0, 3, sc, seed=3, workers=0, batch=2)
    rng = __import__("numpy").random.default_rng(3)
    k2x = PAPER.screen.k2x * (1 + 0.1 * rng.standard_normal(3))
    e = PAPER.panels.slack + rng.uniform(-0.001, 0.001, 3)
    assert r.values[:, 0] == pytest.approx(k2x) and r.values[:, 1] == pytest.approx(e)
    orbit = periodic_orbit(PAPER.replace(**{"screen.k2x": k2x[1], "panels.slack": e[1]}), 100.0)
    assert r.rows[1]["B2_mm"] == pytest.approx(orbit.B2 * 1e3, rel=1e-8)
    assert r.p_multi_valued == 0.0  # the paper's screen is single-valued at 100 rad/s
    r.write(tmp_path)
    assert len(list(csv.DictReader(open(tmp_path / "robust.csv")))) == 3


@pytest.mark.parametrize("argv, words", [
    (["--scatter", "screen.k2x"], "expected KEY=SPREAD"),
    (["--scatter", "screen.k2x=ten%"], "SPREAD must be a number"),
    (["--scatter", "screen.k2x=-1%"], ">= 0"),
    (["--scatter", "screen.kx=1%"], "unknown key"),
    (["--scatter", "screen.k2x=1%", "--samples", "0"], "--samples = 0"),
    (["--scatter", "screen.k2x=1%", "--seed", "x"], "--seed"),
])
def test_robust_bad_input(tmp_path, capsys, argv, words):
    full = ["robust", "--omega", "100", "--workers", "0", "--out", str(tmp_path), *argv]
    if "--samples" not in argv:
        full += ["--samples", "2"]
    assert main(full) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("vffs: error:") and words in err, err


def test_robust_redraws_samples_outside_the_allowed_values_and_says_so(tmp_path):
    # Issue #20 item 5: screen.k2x=500% kept negative stiffnesses (-4.5e6 N/m) in robust.csv
    # without a word. A normal scatter of 500 % puts P(k2x < 0) = P(z < -0.2) = 42 % of the draws
    # below zero; each is drawn again: every sample allowed, and a warning says the distribution is
    # truncated.
    import numpy as np

    from vffs_mj.errors import VffsWarning
    from vffs_mj.sizing.robustness import draw_samples, parse_scatter, robust

    sc = [parse_scatter("screen.k2x=500%", PAPER)]
    values, refused = draw_samples(PAPER, sc, 400, seed=1)
    assert np.all(values[:, 0] >= 0)
    assert 0.30 < refused / 400 < 0.90  # 42 % of the first draw, then of the redraws: ~0.42/0.58 = 0.72
    with pytest.warns(VffsWarning, match="truncated"):
        r = robust(PAPER, 100.0, 4, sc, seed=1, workers=0)
    assert np.all(r.values >= 0)
    # A stiffness must lie in [0, 1e12] N/m (params.MAX_VALUE): a uniform +-1e14 N/m scatter is
    # allowed in 0.5 % of the draws; after 100 rounds each sample is still refused with
    # probability 0.995^100 = 0.61, so one of 20 is all but certain to be
    with pytest.raises(ParamError, match="smaller spread"):
        draw_samples(PAPER, [parse_scatter("screen.k2x=uniform:1e14", PAPER)], 20, 0)


def test_robust_plot_of_identical_samples_does_not_lose_the_samples(tmp_path):
    # Issue #20 item 5: --scatter panels.slack=1 (panels that never pull: every sample the same
    # linear screen) ended in "ValueError: Too many bins" from the histogram, and robust.csv was lost.
    from vffs_mj.sizing.robustness import parse_scatter, robust

    from vffs_mj.errors import VffsWarning

    with pytest.warns(VffsWarning, match="truncated"):  # a 1 m normal spread around 6 mm: half below 0
        r = robust(PAPER, 100.0, 4, [parse_scatter("panels.slack=1", PAPER)], seed=0, workers=0)
    written = r.write(tmp_path)
    assert {p.name for p in written} == {"robust.csv", "robust.png"}
    assert len(list(csv.DictReader(open(tmp_path / "robust.csv")))) == 4


def test_parameter_margin_is_the_distance_to_the_nearer_fold_along_the_curve():
    # Issue #19 item 6. The strong case at 115 rad/s, continued in the slack over 20-40 mm, is an
    # S: folds at e = 24.08 and 32.02 mm (continue_parameter, independently of design). B2 = 30 mm
    # is met on the middle, unstable branch between them, 3.1 mm from the lower fold and 4.8 mm
    # from the upper one: its margin is the nearer, 3.1 mm (the farther, 4.8 mm, was a mutation
    # no test caught). The stable solution at 21.6 mm lies on the branch that runs up to the
    # 32.02 mm fold: its margin is 10.4 mm, not the 2.5 mm to the other fold, which is not on
    # its way along the curve.
    c = continue_parameter(STRONG, "panels.slack", 0.02, 0.04, 115.0)
    folds = sorted(b.value for b in c.bifurcations if b.type == "fold")
    assert len(folds) == 2
    r = design(STRONG, 115.0, "B2_mm", 30.0, "panels.slack", 0.02, 0.04)
    middle = [d for d in r.designs if not d.stable and folds[0] < d.value < folds[1]]
    assert len(middle) == 1
    d = middle[0]
    near, far = sorted(abs(f - d.value) for f in folds)
    assert far > 1.3 * near
    assert d.parameter_margin == pytest.approx(near, abs=1e-6)
    (low,) = [d for d in r.designs if d.stable and d.value < folds[0]]
    assert low.parameter_margin == pytest.approx(folds[1] - low.value, abs=1e-6)


def test_maps_and_monte_carlo_run_in_process_by_default_in_the_library(tmp_path):
    # Issue #20 item 3: design_map and robust started a local cluster by default, so a 10-cell map in
    # a notebook took 14.7 s (about 1 s in this process), and a script without a __main__ guard ran
    # again in every worker ("Nanny failed to start"). This script has no guard on purpose.
    script = tmp_path / "notebook_like.py"
    script.write_text(
        "import sys\nimport vffs_mj as vf\nfrom vffs_mj.sizing.robustness import parse_scatter\n"
        "p = vf.Params.preset('paper')\n"
        "m = vf.design_map(p, 100.0, 'panels.slack', [0.005, 0.007], 'panels.k3', [4e5, 5e5])\n"
        "r = vf.robust(p, 100.0, 2, [parse_scatter('panels.slack=0.001', p)], seed=0)\n"
        "print(len(m.rows()), len(r.rows), 'distributed' in sys.modules)\n")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["4", "2", "False"], proc.stdout  # no dask loaded at all


def test_the_command_line_starts_a_cluster_only_for_a_large_job():
    from types import SimpleNamespace

    from vffs_mj.cli.design import MAP_CLUSTER_MIN_CELLS, _workers_for

    auto = SimpleNamespace(workers=None)
    assert _workers_for(auto, MAP_CLUSTER_MIN_CELLS - 1, MAP_CLUSTER_MIN_CELLS) == 0
    assert _workers_for(auto, MAP_CLUSTER_MIN_CELLS, MAP_CLUSTER_MIN_CELLS) == -1  # one per core
    assert _workers_for(SimpleNamespace(workers="2"), 4, MAP_CLUSTER_MIN_CELLS) == 2
    assert _workers_for(SimpleNamespace(workers="0"), 10**6, MAP_CLUSTER_MIN_CELLS) == 0


def test_an_unstable_solution_is_not_called_a_design():
    # Issue #20 item 7: the README's strong-case example printed "1 solution(s)", and that one was
    # unstable. At 115 rad/s, a3 = 30 g lies only on the middle (unstable) branch of the slack
    # curve over 20-40 mm: the upper stable branch stays above 36.3 g and the lower one near 20 g.
    import warnings

    from vffs_mj.errors import VffsWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = design(STRONG, 115.0, "a3_g", 30.0, "panels.slack", 0.02, 0.04)
    assert len(r.designs) == 1 and not r.designs[0].stable and r.stable_designs == ()
    lines = [str(w.message) for w in caught if issubclass(w.category, VffsWarning)]
    assert any(line.startswith("no stable design meets a3_g = 30") for line in lines), lines
    assert "0 stable" in r.summary() and "no stable design meets" in r.summary()
    # the nearest stable orbit, checked on its own: a Newton orbit from the continuation's state
    # at that slack, stable by its own multipliers, with a3 from operating_point (6 digits)
    value, a3 = r.nearest_stable()
    curve = r.curves[0]
    k = int(np.argmin(np.abs(curve.value - value)))
    orbit = periodic_orbit(STRONG.replace(**{"panels.slack": value}), 115.0, state0=curve.state0[k])
    assert orbit.stable
    from vffs_mj.physics import G

    assert operating_point(orbit).a3 / G == pytest.approx(a3, rel=1e-5)
    assert abs(a3 - 30.0) < 10.0  # nearer than the lower branch (about 20 g)


def test_the_python_api_takes_the_command_lines_forms():
    # Issue #20 item 2: design, design_map and robust each took a target, a range and a scatter
    # differently, and a wrong type ended in "AttributeError: 'str' object has no attribute 'key'".
    import vffs_mj as vf

    forms = [vf.design(PAPER, 100.0, target="B2_mm=15", vary="panels.slack=0:0.03"),
             vf.design(PAPER, 100.0, target=("B2_mm", 15), vary=("panels.slack", 0, 0.03)),
             vf.design(PAPER, 100.0, "B2_mm", 15, "panels.slack", 0, 0.03)]
    values = [[d.value for d in r.designs] for r in forms]
    assert values[0] == values[1] == values[2] and len(values[0]) == 1
    df = forms[0].to_pandas()  # the table of solutions, the rows of design.csv
    assert list(df.columns[:2]) == ["panels.slack", "omega_rad_s"]
    assert df["panels.slack"].iloc[0] == pytest.approx(values[0][0], rel=1e-8)  # 9 digits in design.csv

    by_text = vf.design_map(PAPER, 100.0, vary=["panels.slack=0.004:0.008:3", "panels.k3=4e5:5e5:2"],
                            target="B2_mm=15")
    by_grid = vf.design_map(PAPER, 100.0, "panels.slack", np.linspace(0.004, 0.008, 3), "panels.k3", [4e5, 5e5],
                            target=("B2_mm", 15))
    np.testing.assert_array_equal(by_text.data["B2_mm"], by_grid.data["B2_mm"])

    a = vf.robust(PAPER, 100.0, 3, scatter={"screen.k2x": "10%", "panels.slack": 0.001}, seed=2)
    b = vf.robust(PAPER, 100.0, 3, ["screen.k2x=10%", "panels.slack=0.001"], seed=2)
    np.testing.assert_array_equal(a.values, b.values)


@pytest.mark.parametrize("call, name", [
    (lambda vf: vf.design(PAPER, 100.0, target=15, vary="panels.slack=0:0.03"), "target"),
    (lambda vf: vf.design(PAPER, 100.0, target="B2_mm=15"), "vary"),
    (lambda vf: vf.design(PAPER, 100.0, target="B2_mm=15", vary=("panels.slak", 0, 0.03)), "vary"),
    (lambda vf: vf.design_map(PAPER, 100.0, vary=["panels.slack=0:0.01", "panels.k3=1e5:2e5"]), "vary"),
    (lambda vf: vf.robust(PAPER, 100.0, 3, scatter=[1, 2]), "scatter"),
    (lambda vf: vf.robust(PAPER, 100.0, 3, scatter="screen.k2x"), "scatter"),
    (lambda vf: vf.fit(42, PAPER, ["screen.k2x"]), "data"),
])
def test_a_wrong_form_is_one_line_naming_the_argument(call, name):
    import vffs_mj as vf

    with pytest.raises(ParamError) as info:
        call(vf)
    assert "\n" not in str(info.value) and str(info.value).startswith(name), str(info.value)
    assert info.value.parameter == name


def test_plots_label_quantities_with_their_units():
    # Issue #20 item 11: axes read "a3_g", "panels.slack [SI]", a 1e6 offset on k3, fold_margin
    # without a unit; n_stable had a continuous colour bar; the hatching stopped at the cell
    # centres; the robust histograms could show fractional counts.
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm
    from matplotlib.ticker import MaxNLocator

    import vffs_mj as vf
    from vffs_mj.plotting import cell_edges

    m = vf.design_map(STRONG, 115.0, vary=["panels.slack=0.02:0.04:5", "panels.k3=3e6:6e6:3"], target="B2_mm=30")
    fig = m.plot()
    heat = fig.axes[:3]
    assert [a.get_xlabel() for a in heat] == ["slack e [mm]"] * 3
    assert [a.get_ylabel() for a in heat] == ["panel stiffness k3 [MN/m]"] * 3
    assert heat[1].collections[0].norm.__class__ is BoundaryNorm  # whole numbers of responses
    bars = [a.get_ylabel() for a in fig.axes[3:]]
    assert "relative amplitude B2 [mm]" in bars and "distance to the nearest fold in slack e [mm]" in bars
    assert np.any(m.multi_valued)
    hatched = [c for c in heat[0].collections if c.get_hatch() == "//"][0]
    xe, ye = cell_edges(m.values1 * 1e3), cell_edges(m.values2 * 1e-6)
    corners = np.vstack([p.vertices for p in hatched.get_paths()])
    assert set(np.round(corners[:, 0], 9)) <= set(np.round(xe, 9))  # the hatch runs from edge to edge
    assert set(np.round(corners[:, 1], 9)) <= set(np.round(ye, 9))
    plt.close(fig)

    fig = design(STRONG, 115.0, "a3_g", 30.0, "panels.slack", 0.02, 0.04).plot()
    assert fig.axes[0].get_xlabel() == "slack e [mm]"
    assert fig.axes[0].get_ylabel() == "floating-frame acceleration a3 [g]"
    plt.close(fig)

    fig = vf.robust(PAPER, 100.0, 5, scatter={"panels.slack": 0.002}).plot()
    assert all(isinstance(a.yaxis.get_major_locator(), MaxNLocator) for a in fig.axes)
    assert fig.axes[0].get_xlabel() == "relative amplitude B2 [mm]"
    plt.close(fig)


LONG_MAP_ARGS = ["map", "--omega", "100", "--vary", "panels.slack=0.004:0.012:25",
                 "--vary", "screen.k2x=2.4e6:3.0e6:12", "--target", "B2_mm=16"]


@pytest.mark.xdist_group("dask")
def test_a_map_survives_a_lost_worker(tmp_path):
    # Issue #22 item 5: one of two workers is killed (nanny and worker process, as a machine that
    # drops out) while the map's rows are running; the scheduler gives its rows to the other and the
    # map completes, value for value the in-process map.
    import os
    import signal
    import time

    from distributed import Client

    local, remote = tmp_path / "local", tmp_path / "remote"
    assert main([*LONG_MAP_ARGS, "--workers", "0", "--quiet", "--out", str(local)]) == 0
    procs = []
    try:
        address, procs = _start_cluster(tmp_path)
        run = subprocess.Popen([sys.executable, "-m", "vffs_mj.cli", *LONG_MAP_ARGS, "--scheduler", address, "--quiet",
                                "--out", str(remote)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        with Client(address, timeout="20s") as c:
            deadline = time.time() + 60
            while time.time() < deadline and not any(c.processing().values()):
                time.sleep(0.05)
            busy = [w for w, tasks in c.processing().items() if tasks]
            assert busy, "no row ever ran"
            os.killpg(procs[1].pid, signal.SIGKILL)  # a worker lost in the middle of the map
            out, err = run.communicate(timeout=300)
            workers_left = len(c.scheduler_info()["workers"])
        assert run.returncode == 0, err[-2000:]
        assert workers_left == 1  # the lost worker was really gone while the map completed
    finally:
        _stop(procs)
    assert (local / "map.csv").read_text() == (remote / "map.csv").read_text()


def test_a_design_reports_its_distance_to_every_resonance():
    # Issue #33 item 10: the design gave margins to folds only (all "-" on the paper's screen, which
    # has none). Each solution lists the natural frequencies (an eigen-solve of the slack and the
    # stretched screen, here with numpy) and the response's resonance peaks (a dense exact sweep of
    # the solution's screen, here), nearest the operating frequency first.
    import vffs_mj as vf
    from vffs_mj.screens import as_screen
    from vffs_mj.sizing.targets import design

    r = design(PAPER, 98.6, "B2_mm", 15.0, "panels.slack", 0.001, 0.03)
    (d,) = r.designs
    p = PAPER.replace(**{"panels.slack": d.value})
    s = as_screen(p)
    modes = {f"mode {k + 1}, panels slack": w
             for k, w in enumerate(np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(s.M, s.K)).real)))}
    modes.update({f"mode {k + 1}, panels stretched": w for k, w in enumerate(
        np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(s.M, s.stretched_stiffness())).real)))})
    got = dict(d.resonances)
    for name, w in modes.items():
        assert got[name] == pytest.approx(w, rel=1e-9), name
    grid = np.linspace(0.5 * 98.6, 1.5 * 98.6, 801)
    c = vf.sweep(p, grid, method="periodic").curve("periodic", "grid")
    assert got["B2 peak"] == pytest.approx(grid[np.argmax(c.B2)], abs=0.2)  # the grid's step: 0.12 rad/s
    dist = [abs(w - 98.6) for _, w in d.resonances]
    assert dist == sorted(dist) and d.nearest_resonance == pytest.approx(modes["mode 2, panels slack"])
    assert "resonances nearest w = 98.6 rad/s: mode 2, panels slack at 106.1 rad/s (-7.53)" in r.summary()


def test_a_map_without_a_fold_says_so_instead_of_a_blank_panel():
    # Issue #33 item 11: the fold-distance panel was blank with a -0.1..0.1 colour bar.
    from vffs_mj.sizing.maps import design_map

    m = design_map(PAPER, 98.6, "panels.slack", [0.002, 0.006, 0.012], "screen.k2x", [2e6, 3e6], workers=0)
    assert not np.any(np.isfinite(m.data["fold_margin"]))
    fig = m.plot()
    texts = [t.get_text() for a in fig.axes for t in a.texts]
    assert any("no fold in range" in t for t in texts)
    assert len(fig.axes) == 5  # three panels, colour bars for the two with values only


def test_the_design_figure_names_only_what_it_draws():
    """#33 item 11: design.png listed "unstable" on the paper's screen, whose parameter curve is
    stable throughout. The legend names only the line styles drawn: the strong case has an unstable
    branch between two folds (the exact orbits' Floquet multipliers), the paper's none."""
    import matplotlib.pyplot as plt

    paper = design(PAPER, 100.0, "B2_mm", 15.0, "panels.slack", 0.0, 0.03)
    assert all(all(c.stable) for c in paper.curves)
    fig = paper.plot()
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "stable" in labels and "unstable" not in labels and "fold" not in labels
    plt.close(fig)
    strong = design(STRONG, 115.0, "a3_g", 30.0, "panels.slack", 0.02, 0.04)
    fig = strong.plot()
    labels = fig.axes[0].get_legend_handles_labels()[1]
    drew_unstable = any(not all(c.stable) for c in strong.curves)
    assert ("unstable" in labels) == drew_unstable
    assert ("fold" in labels) == any(len(c.events("fold")) for c in strong.curves)
    plt.close(fig)


def test_the_target_search_refuses_a_solution_off_the_segments_branch():
    # Issue #33 item 14: between two points of a parameter curve the target's root is sought by
    # Newton from the chord; a solution more than 5 chord lengths from it lies on another branch and
    # is refused ("Newton left the branch"), not taken as the root. A model whose Newton lands
    # `jump` chord lengths off the chord: 1 is accepted (the root of q = f, 0.25, comes back), 10
    # is refused.
    from types import SimpleNamespace

    from vffs_mj.errors import SimulationError
    from vffs_mj.sizing.targets import _refine

    def model(jump):
        def solve(p, omega, guess):
            return guess + np.array([0.0, jump]), True  # the chord runs along the first coordinate
        return SimpleNamespace(solve=solve, scale=lambda params, omega: np.ones(2),
                               quantities=lambda p, omega, y: {"B2_mm": float(y[0])})

    curve = SimpleNamespace(value=np.array([0.01, 0.02]), state0=np.array([[0.0, 0.0], [1.0, 0.0]]))
    args = (PRESETS["paper"], "panels.slack", 100.0, "B2_mm", 0.25, curve, 0, -0.25, 0.75)
    value, _, y = _refine(model(1.0), *args)
    assert value == pytest.approx(0.0125, rel=1e-9) and y[0] == pytest.approx(0.25, rel=1e-9)
    with pytest.raises(SimulationError, match="left the branch"):
        _refine(model(10.0), *args)
