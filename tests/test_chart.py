"""The operating chart (issue #22 item 1): fold and grazing curves in (w, a parameter), checked
against independent frequency continuations at fixed parameter values."""

import csv

import numpy as np
import pytest

from vffs_mj.cli import main
from vffs_mj.exact.chart import INTERPOLATION_TOL, _CurveSystem, operating_chart, slack_amplitude
from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.params import PRESETS

PAPER = PRESETS["paper"]
STRONG = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})  # Fig. 9's strong case
RANGE = (60.0, 150.0)


@pytest.fixture(scope="module")
def chart():
    return operating_chart(STRONG, "panels.slack", 0.005, 0.04, RANGE, operating=115.0)


def _folds_at(e):
    # over a wider range than the chart's: a fold inside the chart can lie beyond the other fold,
    # which a curve over the chart's range alone never reaches
    curve = continue_frequency(STRONG.replace(**{"panels.slack": float(e)}), 60.0, 300.0)
    return sorted(b.omega for b in curve.events("fold"))


def test_every_fold_point_is_a_fold_of_the_frequency_curve_there(chart):
    # The frequency continuation at the point's slack, an independent method (its folds located on
    # the arclength by regula falsi), lands on the fold curve. Measured: within 2e-12 rad/s.
    for label in ("fold_lower", "fold_upper"):
        e, w = chart.curve(label)
        for k in np.linspace(0, len(e) - 1, 4).astype(int)[1:-1]:
            folds = _folds_at(e[k])
            assert folds, (label, e[k])
            assert min(abs(f - w[k]) for f in folds) < 1e-6, (label, e[k], w[k], folds)
    # at 25 mm the lower fold lies below the upper one in frequency
    lower = [w for v, w in zip(*chart.curve("fold_lower")) if abs(v - 0.025) < 5e-4]
    upper = [w for v, w in zip(*chart.curve("fold_upper")) if abs(v - 0.025) < 5e-4]
    assert lower and upper and max(lower) < min(upper)


def test_the_cusp_is_where_the_family_of_frequency_curves_stops_folding(chart):
    assert len(chart.cusps) == 1
    cusp = chart.cusps[0]
    assert 0.03 < cusp.value < 0.04
    # The cusp is the traced point where the parameter turns back; near it the steps are short
    # (measured: 2.7e-8 m from the extreme located by bisection on the arclength). 0.01 mm below it
    # the family of frequency curves is still an S, 0.01 mm above it is single-valued. 1 um below,
    # the continuation in w no longer resolves the two folds, which lie closer than its steps.
    assert len(_folds_at(cusp.value - 1e-5)) == 2
    assert _folds_at(cusp.value + 1e-5) == []


def test_neighbouring_points_are_close_enough_to_interpolate(chart):
    # The fold at the midpoint's slack, by Newton from the linear interpolation, against the
    # interpolated frequency, for every pair of neighbours: within INTERPOLATION_TOL (measured over
    # the 175 pairs of the strong case: at most 0.0095 rad/s, median 0.001).
    system = _CurveSystem(STRONG, "panels.slack", np.array([1e-2, 1e-2, 1.0, 1.0, 6.0, 2.3e-3]))
    worst = 0.0
    for label, pts in chart.curves:
        if not label.startswith("fold") or len(pts) < 6:
            continue
        for k in range(len(pts) - 1):
            a, b = pts[k], pts[k + 1]
            if abs(b.value - a.value) < 1e-7:
                continue  # at the cusp the curve runs along w
            z = np.concatenate([0.5 * (a.state0 + b.state0), [0.5 * (a.omega + b.omega), 0.5 * (a.value + b.value)]])
            system.b = system.c = None
            system.border(z)
            z = system.locate(z)
            worst = max(worst, abs(z[4] - 0.5 * (a.omega + b.omega)))
    assert 0 < worst <= INTERPOLATION_TOL, worst


def test_the_grazing_curve_is_where_the_frequency_curves_graze(chart):
    # The continuation's grazing events at e = 20 mm (an orbit's extreme of x2 reaching e, located
    # on the arclength) against the chart's closed form: the slack system's |X2(w)| = e there.
    curve = continue_frequency(STRONG.replace(**{"panels.slack": 0.02}), *RANGE)
    events = [b.omega for b in curve.events("grazing")]
    assert len(events) == 2
    for w in events:
        assert slack_amplitude(STRONG, w)[0] == pytest.approx(0.02, rel=1e-6)
    e, w = chart.curve("grazing")
    for event in events:
        near = np.argmin(np.abs(w - event))
        assert abs(e[near] - 0.02) < 1e-4  # the chart's curve passes there


def test_vffs_chart_writes_its_files(tmp_path):
    out = tmp_path / "chart"
    assert main(["chart", "--set", "panels.k3=5e6", "--vary", "panels.slack=0.025:0.035", "--omega", "100:130",
                 "--out", str(out), "--quiet"]) == 0
    rows = list(csv.DictReader(open(out / "chart.csv")))
    assert list(rows[0]) == ["curve", "panels.slack", "omega_rad_s", "B1_mm", "B2_mm", "piece"]
    assert {r["curve"] for r in rows} == {"fold_lower", "fold_upper", "grazing"}
    # values, not only headers (issue #33 item 14): a grazing orbit touches the slack, so its B2 is
    # the slack (eq. 10: the panels start to pull at |x2| = e), to the CSV's 6 digits; the two
    # grazing branches (below and above the resonance) are told apart by their piece
    graze = [r for r in rows if r["curve"] == "grazing"]
    assert graze and all(abs(float(r["B2_mm"]) - 1e3 * float(r["panels.slack"])) <= 1e-5 * float(r["B2_mm"])
                         for r in graze)
    by_piece = {}
    for r in graze:
        by_piece.setdefault(r["piece"], []).append(float(r["omega_rad_s"]))
    assert len(by_piece) == 2 and max(by_piece["1"]) < min(by_piece["2"])
    assert list(csv.DictReader(open(out / "cusps.csv")))[0].keys() == {"panels.slack", "omega_rad_s", "B2_mm"}
    assert (out / "chart.png").stat().st_size > 0
    assert main(["chart", "--vary", "panels.slack=0.025:0.035:5", "--out", str(out)]) == 2


def test_a_chart_in_the_panel_stiffness():
    # Another key: k3 at e = 30 mm. The slack system has no panels, so the grazing curves are the
    # two frequencies where |X2(w)| = 30 mm, whatever k3: the grazing events of the strong case's
    # frequency continuation, located on its arclength, an independent method.
    params = PAPER.replace(**{"panels.slack": 0.03})
    chart = operating_chart(params, "panels.k3", 1e6, 8e6, RANGE)
    grazing = [np.array([p.omega for p in pts]) for label, pts in chart.curves if label == "grazing"]
    assert len(grazing) == 2 and all(np.ptp(w) < 1e-9 for w in grazing)
    events = sorted(b.omega for b in continue_frequency(STRONG, *RANGE).events("grazing"))
    np.testing.assert_allclose(sorted(float(w[0]) for w in grazing), events, atol=1e-6)
    assert len(chart.cusps) == 1
    k3 = chart.cusps[0].value

    def folds(value):
        curve = continue_frequency(params.replace(**{"panels.k3": float(value)}), 60.0, 300.0)
        return sorted(b.omega for b in curve.events("fold"))

    assert len(folds(k3 * 1.01)) == 2 and folds(k3 * 0.99) == []
    e, w = chart.curve("fold_upper")
    k = len(e) // 2
    assert min(abs(f - w[k]) for f in folds(e[k])) < 1e-6


def test_a_maps_margin_in_w_is_read_off_the_rows_fold_curves():
    # Issue #22 item 1: vffs map's fold_margin_omega_rad_s from the fold curves of each row, against
    # a frequency continuation at every cell (over the same 0.5-1.5 W window). Measured: within
    # 0.0018 rad/s (the fold curves' interpolation; INTERPOLATION_TOL = 0.01).
    import vffs_mj as vf

    params = PAPER.replace(**{"panels.k3": 5e6})
    slack = np.linspace(0.02, 0.034, 4)
    m = vf.design_map(params, 115.0, "panels.slack", slack, "screen.k2x", [2.7e6], omega_margins=True)
    for i, e in enumerate(slack):
        curve = continue_frequency(params.replace(**{"panels.slack": float(e)}), 57.5, 172.5)
        folds = [b.omega for b in curve.events("fold")]
        assert folds
        assert m.data["fold_margin_omega_rad_s"][0, i] == pytest.approx(min(abs(f - 115.0) for f in folds),
                                                                       abs=INTERPOLATION_TOL)
    plain = vf.design_map(params, 115.0, "panels.slack", slack, "screen.k2x", [2.7e6])
    assert np.all(np.isnan(plain.data["fold_margin_omega_rad_s"]))  # only when asked


@pytest.mark.parametrize("preset,column,value", [("paper", "a2_g", 15.0), ("paper-planar", "feed_main_a_g", 4.8)])
def test_a_target_curve_is_where_independent_orbits_meet_the_target(preset, column, value):
    # Issue #32 item 3: any column of the screen's output as the chart's target. Each point of the
    # target curve, solved again by Newton from the default start at its (slack, w), has the
    # column at the value and is stable. Measured: 9.5e-10 relative at most.
    from vffs_mj.exact.chart import target_curve
    from vffs_mj.exact.periodic import periodic_orbit
    from vffs_mj.exact.operating import operating_point

    params = PRESETS[preset]
    (curve,) = target_curve(params, "panels.slack", 0.002, 0.012, 80.0, 130.0, column, value, n=4)
    assert len(curve) == 4
    for point in curve:
        orbit = periodic_orbit(params.replace(**{"panels.slack": point.value}), point.omega)
        assert orbit.converged and orbit.stable
        assert operating_point(orbit).values[column] == pytest.approx(value, rel=1e-8)
    # the target moves with the slack: a stiffer-pulling screen (smaller slack) meets it higher
    assert curve[0].omega > curve[-1].omega


def test_vffs_chart_target_on_the_planar_screen(tmp_path, capsys):
    out = tmp_path / "chart"
    assert main(["chart", "--preset", "paper-planar", "--vary", "panels.slack=0.004:0.008", "--omega", "90:110",
                 "--target", "centre_main_normal_mm=2.2", "--out", str(out), "--quiet"]) == 0
    rows = [r for r in csv.DictReader(open(out / "chart.csv")) if r["curve"] == "target"]
    assert len(rows) == 41
    assert main(["chart", "--preset", "paper-planar", "--vary", "panels.slack=0.004:0.008",
                 "--target", "centre_main_normal=2.2", "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "did you mean 'centre_main_normal_mm'" in err and not (tmp_path / "bad").exists()


def test_the_bistable_band_is_where_two_stable_orbits_coexist(chart, tmp_path):
    # Issue #33 item 1: the band was shaded between the fold curves only, so below e = 18.6 mm, where
    # the upper fold leaves the window at 150 rad/s, nothing was shaded: yet at e = 15 mm two stable
    # orbits coexist at 135 and 145 rad/s (B2 11.5 and 32.7 mm, 9.6 and 41.1 mm). The chart's
    # answer against solutions_at (an independent count of the stable orbits) on a grid of points.
    from vffs_mj.exact.continuation import solutions_at

    assert chart.bistable([135.0, 145.0], 0.015).all()
    for e in (0.008, 0.015, 0.025, 0.036):
        omegas = np.array([70.0, 100.0, 112.0, 118.0, 125.0, 135.0, 148.0])
        sol = solutions_at(STRONG.replace(**{"panels.slack": e}), omegas)
        two = np.array([sum(o.stable for o in orbits) >= 2 for orbits in sol.orbits])
        np.testing.assert_array_equal(chart.bistable(omegas, e), two, err_msg=f"e = {e}")
    # the band drawn: at each of its values the same intervals, written to bistable.csv
    v, intervals = chart.bands[20]
    assert chart.bistable([0.5 * (intervals[0][0] + intervals[0][1])], v)[0]
    chart.write(tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "bistable.csv")))
    assert len(rows) == sum(len(i) for _, i in chart.bands) and rows[0].keys() == {
        "panels.slack", "omega_from_rad_s", "omega_to_rad_s"}


def test_a_maps_cells_in_the_band_below_the_upper_folds_exit_count_two_stable_orbits():
    # The map reads its own count of stable orbits (continued in the slack at the operating w), not
    # the fold curves: inside the band where the upper fold lies beyond 150 rad/s it counts two.
    from vffs_mj.sizing.maps import design_map

    m = design_map(STRONG, 135.0, "panels.slack", [0.012, 0.015, 0.018], "panels.k3", [5e6], workers=0)
    assert np.all(m.data["n_stable"] == 2)


def test_the_corrector_refuses_a_point_that_jumped_off_its_branch(chart):
    # Issue #33 item 14: the fold curves' corrector refuses a converged point further than half the
    # step from its predictor (it has left the branch the tangent follows). A tangent tilted by
    # atan(3) off the curve's puts the hyperplane of the pseudo-arclength condition across the curve
    # sqrt(10) steps along it: Newton converges there, 3 steps from the predictor, and the guard must
    # refuse it. Along the true tangent the same step lands within half a step (the curve reaches
    # sqrt(10) steps on: checked too, so the refusal is the guard's, not a missing curve's).
    system = _CurveSystem(STRONG, "panels.slack", np.array([1e-2, 1e-2, 1.0, 1.0, 6.0, 2.3e-3]))
    pts = max((pts for label, pts in chart.curves if label.startswith("fold")), key=len)
    p = pts[len(pts) // 2]
    z = np.concatenate([p.state0, [p.omega, p.value]])
    system.border(z)
    z0 = system.locate(z)
    S = system.scale
    _, D = system.jacobian(z0)
    t = np.linalg.svd(D * S)[2][-1]
    ds = 0.02
    good = system.correct(z0, t, ds, D)
    assert good is not None and np.linalg.norm(good[0] / S - (z0 / S + ds * t)) <= 0.5 * ds
    assert system.correct(z0, t, np.sqrt(10) * ds, D) is not None
    e_w = np.zeros_like(t)
    e_w[system.iw] = 1.0
    perp = e_w - (e_w @ t) * t
    tilted = (t + 3 * perp / np.linalg.norm(perp)) / np.sqrt(10)
    assert system.correct(z0, tilted, ds, D) is None
