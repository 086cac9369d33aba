"""The periodic method in sweeps and on the command line: rows, bifurcations, the folds against
the time-marching jumps, ``vffs continue`` and its bad input."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.sweeps import sweep
from vffs_mj.mj.engine import mujoco_sweep
from vffs_mj.marching.newmark import newmark_sweep

from data.paper import FIG9_K3_STRONG, FIG9_SLACK_M


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "vffs_mj.cli", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def strong():
    from vffs_mj.params import PRESETS

    return PRESETS["paper"].replace(**{"panels.slack": FIG9_SLACK_M, "panels.k3": FIG9_K3_STRONG})


def _jump_bracket(curve):
    """The consecutive pair of sweep frequencies with the largest relative change of B2."""
    order = np.argsort(curve.omega) if curve.direction == "up" else np.argsort(-curve.omega)
    w, b = curve.omega[order], curve.B2[order]
    k = int(np.argmax(np.abs(np.diff(b)) / np.minimum(b[:-1], b[1:])))
    return sorted((w[k], w[k + 1]))


def test_exact_folds_lie_inside_the_jump_brackets_of_both_time_integrations(strong):
    # A stepped up-sweep leaves the upper branch at the upper fold, a down-sweep the lower branch
    # at the lower fold: each exact fold must lie between the two sweep points around the jump,
    # on a 0.25 rad/s grid, for MuJoCo and for Newmark-beta.
    folds = sorted(b.omega for b in continue_frequency(strong, 60.0, 150.0).events("fold"))
    assert len(folds) == 2
    grid = np.arange(100.0, 124.01, 0.25)
    for up, down in (mujoco_sweep(strong, grid), newmark_sweep(strong, grid)):
        lo, hi = _jump_bracket(up)
        assert lo <= folds[1] <= hi, (up.method, lo, hi, folds)
        lo, hi = _jump_bracket(down)
        assert lo <= folds[0] <= hi, (down.method, lo, hi, folds)


def test_periodic_rows_line_up_with_the_grid(strong):
    grid = np.linspace(105.0, 125.0, 21)
    r = sweep(strong, grid, method="periodic")
    on_grid = r.curve("periodic", "grid")
    counts = {w: int(np.sum(on_grid.omega == w)) for w in grid}
    # Three orbits between the folds (111.32-121.25 rad/s), one outside.
    assert all(counts[w] == (3 if 111.4 < w < 121.2 else 1) for w in grid), counts
    # At three orbits the middle one (sorted by B2) is unstable, the others stable.
    for w in grid:
        if counts[w] == 3:
            st = on_grid.stable[on_grid.omega == w]
            assert list(st) == [True, False, True], w
    assert {b.type for _, b in r.bifurcations} >= {"fold"}


def test_cli_periodic_sweep_files(tmp_path, strong):
    out = tmp_path / "o"
    r = run_cli("sweep", "--method", "periodic", "--set", "panels.slack=0.03", "--set", "panels.k3=5e6",
                "--omega", "100:125:26", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    periodic = [x for x in rows if x["method"] == "periodic"]
    assert {x["direction"] for x in periodic} == {"", "grid"}
    assert {x["stable"] for x in periodic} == {"true", "false"}
    assert all(float(x["max_multiplier"]) > 0 for x in periodic)
    assert all((x["branch"] == "stable") == (x["stable"] == "true") for x in periodic)
    bif = list(csv.DictReader(open(out / "bifurcations.csv")))
    assert sorted(x["type"] for x in bif if x["type"] == "fold") == ["fold", "fold"]
    assert all(x["method"] == "periodic" for x in bif)


def test_cli_continue_in_the_slack(tmp_path):
    out = tmp_path / "c"
    r = run_cli("continue", "--vary", "panels.slack=0.0:0.03", "--omega", "100", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "continuation.csv")))
    assert list(rows[0])[:4] == ["panels.slack", "method", "direction", "omega_rad_s"]
    slack = np.array([float(x["panels.slack"]) for x in rows])
    assert slack[0] == 0.0 and slack[-1] == pytest.approx(0.03)
    assert all(float(x["omega_rad_s"]) == 100.0 for x in rows)
    header = (out / "bifurcations.csv").read_text().splitlines()[0]
    assert header == "type,omega_rad_s,B1_mm,B2_mm,method,stability_change,detail,panels.slack"
    assert (out / "continuation.png").stat().st_size > 10000


@pytest.mark.parametrize("args, needle", [
    (["--vary", "panels.slak=0:0.03", "--omega", "100"], "did you mean 'slack'"),
    (["--vary", "panels.slack=-0.01:0.03", "--omega", "100"], "panels.slack"),
    (["--vary", "panels.slack=0.01", "--omega", "100"], "KEY=MIN:MAX"),
    (["--vary", "panels.slack=0.01:0.01", "--omega", "100"], "two different"),
    (["--vary", "panels.slack=0:0.03", "--omega", "1e7"], "--omega"),
    (["--vary", "panels.slack=0:0.03", "--omega", "-5"], "--omega"),
])
def test_cli_continue_bad_input(tmp_path, args, needle):
    out = tmp_path / "o"
    r = run_cli("continue", *args, "--out", str(out))
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


def test_time_marching_never_reports_a_period_1_amplitude_where_the_orbit_is_unstable():
    # Near-rigid panels (k3 = 1e9 N/m): the exact symmetric period-1 orbit is unstable over
    # 79.4-98.9 rad/s (grazing, then symmetry breaking). Newmark-beta there must not converge to
    # a period-1 amplitude, and must say what it found instead.
    from vffs_mj.marching.newmark import newmark_steady
    from vffs_mj.params import PRESETS
    from vffs_mj.exact.periodic import periodic_orbit

    from vffs_mj.exact.continuation import solutions_at

    params = PRESETS["paper"].replace(**{"panels.k3": 1e9})
    inside, outside = [86.0, 96.0], [70.0, 105.0]
    orbits = solutions_at(params, inside + outside, omega_start=20.0, omega_stop=120.0)
    assert list(orbits.count) == [1, 1, 1, 1]  # the symmetric period-1 orbit
    assert list(orbits.stable[:, 0]) == [False, False, True, True]
    # An orbit that Newton did not reach is never flagged stable (from a poor start at 96 rad/s).
    o = periodic_orbit(params, 96.0)
    assert o.converged or not o.stable
    results, _ = newmark_steady(params, inside + outside)
    for r in results[:2]:
        assert not r.converged and r.response != "period-1", (r.omega, r.response)
    for r in results[2:]:
        assert r.converged and r.response == "period-1", r.omega
