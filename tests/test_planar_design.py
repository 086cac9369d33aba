"""vffs design on the planar screen (issue #23 item 5): its special case finds the paper's designs,
its solutions on the rocking screen meet their targets on independently shot orbits, and the
command line takes a planar config with the planar target columns."""

import csv
import math
import subprocess
import sys
from pathlib import Path

import pytest

from vffs_mj.cli import main
from vffs_mj.exact.periodic import orbit_motion, periodic_orbit
from vffs_mj.params import PRESETS, load
from vffs_mj.screens import screen_model
from vffs_mj.sizing.targets import design

ROOT = Path(__file__).resolve().parent.parent
PAPER = PRESETS["paper"]
PLANAR = PRESETS["paper-planar"]
SPECIAL = load(ROOT / "examples" / "planar-special-case.toml")
STRONG = {"panels.slack": 0.03, "panels.k3": 5e6}


def _measured(params, omega, column):
    """The column of the orbit shot from the default guess (not from the design's curve)."""
    orbit = periodic_orbit(params, omega)
    assert orbit.converged
    return screen_model(params).quantities(orbit_motion(orbit))[column]


def test_the_special_case_designs_are_the_paper_designs():
    # item 2 through design: the planar special case is the paper's model, so the slack that gives
    # B2 = 15 mm at 100 rad/s, its sensitivity and stability are those of the 2-DOF design (a
    # separate model: 4 states, half-period shooting). Measured 1e-14 relative; bound 1e-9.
    ref = design(PAPER, 100.0, target="B2_mm=15", vary="panels.slack=0:0.03")
    got = design(SPECIAL, 100.0, target="B2_mm=15", vary="panels.slack=0:0.03")
    assert len(ref.designs) == len(got.designs) == 1
    a, b = ref.designs[0], got.designs[0]
    assert b.value == pytest.approx(a.value, rel=1e-9)
    assert b.sensitivity == pytest.approx(a.sensitivity, rel=1e-6)
    assert b.stable and a.stable and b.max_multiplier == pytest.approx(a.max_multiplier, rel=1e-9)
    assert got.table_columns()[:12] == ref.table_columns()[:12]
    assert "feed_main_a_g" in got.table_columns()


def test_the_special_case_finds_the_strong_case_fold():
    # docs/theory/periodic.md: the strong case (e = 30 mm, k3 = 5e6 N/m) folds at 121.2549 rad/s on
    # its upper branch; the planar special case's design on that branch sees the same jump above it.
    params = SPECIAL.replace(**STRONG)
    upper = max(o.B2 for o in planar_curve_orbits(params, 115.0))
    r = design(params, 115.0, "B2_mm", 1e3 * upper, "panels.slack", 0.029, 0.031)
    (d,) = [d for d in r.designs if abs(d.value - 0.03) < 1e-7]
    assert d.stable and math.isnan(d.fold_below)
    assert d.fold_above == pytest.approx(121.2549, abs=2e-3)


def planar_curve_orbits(params, omega):
    from vffs_mj.exact.continuation import solutions_at

    return solutions_at(params, [omega]).orbits[0]


def test_a_rocking_screen_design_meets_its_target_on_an_independent_orbit():
    # The paper-planar screen pitches (1.8 mrad at 100 rad/s); where along the deck must the exciter
    # sit for a peak acceleration of 4.5 g at the feed end of the main frame?
    omega, column, target = 100.0, "feed_main_a_g", 4.5
    r = design(PLANAR, omega, target=f"{column}={target}", vary="planar.exciter_along=-0.3:0.3")
    assert len(r.designs) == 1
    d = r.designs[0]
    at = PLANAR.replace(**{"planar.exciter_along": d.value})
    # Brent's tolerance is 1e-12 in the parameter; the measure's own refinement error (a parabola
    # through samples 0.5 degree apart) is common to both sides. Measured 0 (to rounding); bound 1e-8.
    assert _measured(at, omega, column) == pytest.approx(target, rel=1e-8)
    assert d.stable == periodic_orbit(at, omega).stable
    # the sensitivity against a central difference of independently shot orbits (h = 1e-4 m; the
    # design's own step is 6e-6 m): measured 3e-10 relative (2.5e-8 with h = 1e-3 m: truncation,
    # h^2 q''' / 6); bound 1e-6
    h = 1e-4
    up = _measured(PLANAR.replace(**{"planar.exciter_along": d.value + h}), omega, column)
    dn = _measured(PLANAR.replace(**{"planar.exciter_along": d.value - h}), omega, column)
    assert d.sensitivity == pytest.approx((up - dn) / (2 * h), rel=1e-6)
    assert r.columns == screen_model(PLANAR).columns


def test_cli_design_with_a_planar_preset(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["design", "--preset", "paper-planar", "--omega", "100", "--target", "panel_force_max_N=900",
                 "--vary", "panels.slack=0.004:0.012", "--out", str(out), "--quiet"]) == 0
    rows = list(csv.DictReader(open(out / "design.csv")))
    assert len(rows) == 1 and rows[0]["stable"] == "true"
    assert float(rows[0]["panel_force_max_N"]) == pytest.approx(900.0, rel=1e-8)
    assert list(rows[0])[:2] == ["panels.slack", "omega_rad_s"]
    assert "discharge_floating_angle_rad" in rows[0] and "foundation2_normal_N" in rows[0]
    assert (out / "design.png").stat().st_size > 0
    curve = list(csv.DictReader(open(out / "design_curve.csv")))
    assert len(curve) > 10 and "centre_main_major_mm" in curve[0]


@pytest.mark.parametrize("argv, words", [
    (["--target", "a3_gg=4"], "unknown column 'a3_gg' (did you mean 'a3_g'?); allowed: B1_mm, B2_mm, X3_mm"),
    (["--target", "feed_main_a_g=4", "--vary", "planar.exciter_along=-3:3"], "planar.exciter_along"),
])
def test_planar_design_bad_input(tmp_path, argv, words):
    base = ["design", "--preset", "paper-planar", "--omega", "100", "--vary", "panels.slack=0.004:0.012"]
    proc = subprocess.run([sys.executable, "-m", "vffs_mj.cli", *base, *argv, "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert words in proc.stderr, proc.stderr


def test_the_special_case_map_is_the_paper_map():
    # vffs map on the planar special case: every cell's orbit count, stability, pick, fold margin and
    # operating quantities are the 2-DOF map's (one code on two screens of 4 and 12 states), on the
    # strong case at 115 rad/s where three orbits coexist. Measured 2e-13 mm; bound 1e-9 relative.
    import numpy as np

    from vffs_mj.sizing.maps import design_map

    vary = ["panels.slack=0.026:0.034:5", "panels.k3=4.5e6:5.5e6:2"]
    ref = design_map(PAPER.replace(**STRONG), 115.0, vary=vary)
    got = design_map(SPECIAL.replace(**STRONG), 115.0, vary=vary)
    assert np.array_equal(ref.data["n_orbits"], got.data["n_orbits"]) and ref.data["n_orbits"].max() == 3
    for v in ("n_stable", "stable"):
        assert np.array_equal(ref.data[v], got.data[v]), v
    for v in ("B1_mm", "B2_mm", "fold_margin", "X3_mm", "F_panel_N", "stretched_fraction"):
        np.testing.assert_allclose(got.data[v], ref.data[v], rtol=1e-9, atol=1e-12)
    # the accelerations and forces are peaks of 512 samples a period, refined: the same to 1e-6
    for v in ("a1_g", "a3_g", "F_foundation_N", "F_shear_N"):
        np.testing.assert_allclose(got.data[v], ref.data[v], rtol=1e-6)
    assert "discharge_main_normal_mm" in got.table_columns() and "a3_g" in got.table_columns()


def test_cli_map_with_a_planar_preset(tmp_path):
    out = tmp_path / "m"
    assert main(["map", "--preset", "paper-planar", "--omega", "100", "--vary", "panels.slack=0.004:0.012:3",
                 "--vary", "panels.stiffness=1e5:1.4e5:2", "--target", "feed_main_a_g=4.7", "--out", str(out),
                 "--quiet"]) == 0
    rows = list(csv.DictReader(open(out / "map.csv")))
    assert len(rows) == 6 and all(r["n_orbits"] == "1" for r in rows)
    # a cell against the orbit shot independently, to the 6 digits map.csv prints
    cell = rows[4]
    at = PLANAR.replace(**{"panels.slack": float(cell["panels.slack"]), "panels.stiffness": float(cell["panels.stiffness"])})
    assert float(cell["feed_main_a_g"]) == pytest.approx(_measured(at, 100.0, "feed_main_a_g"), rel=1e-6)
    assert (out / "map.nc").stat().st_size > 0 and (out / "map.png").stat().st_size > 0
