"""The bed's [bed] table, its map and its Monte Carlo (#36 item 5): vf.bed_map, vf.bed_robust,
vffs map --bed, vffs robust --bed.

Each cell and sample is one bed run; the expected values are the same beds run directly with
vf.bed (the runs are seeded and deterministic, so a cell must equal its direct run exactly: a cell
that ran the nominal bed, or another cell's, differs by far more than round-off), and the drawn
parameters come from numpy's generator drawn here independently of draw_samples."""

import math
import subprocess
import sys

import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.sizing.bed_studies import BED_STUDY_COLUMNS

PLANAR = vf.Params.preset("paper-planar")
OMEGA = 100.0
RUNS = vf.BedRuns(duration=0.13, warmup=0.0, start="empty", empty=False)  # 2 periods: ~3 s a run


def direct(params):
    """The bed of ``params`` run with vf.bed, as a cell runs it."""
    row = vf.bed(params, OMEGA, deck="screen", duration=RUNS.duration, warmup=RUNS.warmup, start=RUNS.start,
                 empty=RUNS.empty).summary_row()
    return np.array([float(row[c]) for c in BED_STUDY_COLUMNS])


def test_the_bed_table_reads_back_and_checks_its_values():
    p = PLANAR.replace(**{"bed.feed_rate": 2.0, "bed.friction": 0.4, "bed.restitution": 0.1})
    assert p.bed == vf.BedParams(feed_rate=2.0, friction=0.4, restitution=0.1)
    back = vf.params.from_mapping(__import__("tomllib").loads(vf.to_toml(p)), base=PLANAR)
    assert back == p
    assert "[bed]" not in vf.to_toml(PLANAR)  # the defaults are not written
    # the default feed is the bed's documented 5 t/h
    from vffs_mj.particles.screen import DEFAULT_FEED_T_H

    assert math.isclose(3.6 * vf.BedParams().feed_rate, DEFAULT_FEED_T_H)
    for key, value, words in (("bed.restitution", 1.0, "[0, 1)"), ("bed.feed_rate", -1.0, "[0, 100)"),
                              ("bed.density", 0.0, "> 0"), ("bed.contact_time", 0.5, "(0, 0.01)"),
                              ("bed.friction", math.nan, "finite")):
        with pytest.raises(vf.ParamError) as e:
            PLANAR.replace(**{key: value})
        assert key in str(e.value) and words in str(e.value), str(e.value)


def test_the_bed_takes_its_table_and_its_arguments_win():
    p = PLANAR.replace(**{"bed.feed_rate": 0.5, "bed.friction": 0.3, "bed.density": 2000.0,
                          "bed.restitution": 0.2, "bed.contact_time": 2e-4})
    from vffs_mj.particles.result import screen_case

    case, _ = screen_case(p, OMEGA)
    assert (case.feed_rate, case.friction, case.density, case.restitution, case.contact_time) == \
        (0.5, 0.3, 2000.0, 0.2, 2e-4)
    case, _ = screen_case(p, OMEGA, friction=0.8, feed_rate=1.0)
    assert (case.feed_rate, case.friction, case.density) == (1.0, 0.8, 2000.0)
    # the rigid deck too: a plastic landing without sliding from the table is the throw theory's
    rigid = vf.Params.preset("paper").replace(**{"bed.friction": 100.0, "bed.restitution": 0.0})
    r = vf.bed(rigid, 100.0, deck="rigid", amplitude=2e-3, particles=1, periods=14)
    assert r.deck.friction == 100.0 and r.deck.restitution == 0.0


def test_commands_of_the_orbits_refuse_a_bed_key():
    # the exact orbits do not read [bed]: a design, chart or continuation over it would be flat
    for call in (lambda: vf.design(PLANAR, OMEGA, "B2_mm=3", vary="bed.friction=0.2:0.6"),
                 lambda: vf.operating_chart(vf.Params.preset("paper"), "bed.friction", 0.2, 0.6),
                 lambda: vf.continue_parameter(vf.Params.preset("paper"), "bed.friction", 0.2, 0.6, OMEGA),
                 lambda: vf.robust(vf.Params.preset("paper"), OMEGA, 2, scatter={"bed.friction": "10%"}),
                 lambda: vf.design_map(vf.Params.preset("paper"), OMEGA,
                                       vary=["bed.friction=0.2:0.6:2", "panels.slack=0.01:0.02:2"])):
        with pytest.raises(vf.ParamError, match="bed.friction: a parameter of the particle bed"):
            call()


@pytest.fixture(scope="module")
def feed_map():
    return vf.bed_map(PLANAR, OMEGA, ["bed.feed_rate=0.3:1.4:2"], RUNS)


def test_each_cell_of_the_bed_map_is_its_own_bed(feed_map):
    m = feed_map
    assert m.key2 is None and m.data["bed_mass_kg"].shape == (1, 2)
    for i, feed in enumerate((0.3, 1.4)):
        expected = direct(PLANAR.replace(**{"bed.feed_rate": feed}))
        got = np.array([m.data[c][0, i] for c in BED_STUDY_COLUMNS])
        np.testing.assert_allclose(got, expected, rtol=1e-12, equal_nan=True)
    # what the feed does: more is fed in the same time
    fed = m.data["fed_kg"][0]
    assert fed[1] > fed[0] > 0


def test_vffs_map_bed_writes_the_cells_it_ran(feed_map, tmp_path):
    import csv

    import xarray as xr

    out = tmp_path / "m"
    r = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "map", "--preset", "paper-planar", "--omega", "100",
                        "--vary", "bed.feed_rate=0.3:1.4:2", "--duration", "0.13", "--warmup", "0", "--start", "empty",
                        "--no-empty", "--workers", "0", "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert {p.name for p in out.iterdir()} == {"map.csv", "map.nc", "map.png"}
    with open(out / "map.csv", newline="") as f:
        reader = csv.DictReader(f)
        columns, rows = reader.fieldnames, list(reader)
    assert columns[0] == "bed.feed_rate" and tuple(columns[1:]) == BED_STUDY_COLUMNS
    assert [float(x["bed.feed_rate"]) for x in rows] == [0.3, 1.4]
    for i, row in enumerate(rows):
        for c in ("bed_mass_kg", "transport_velocity_m_s", "w2_mm", "fed_kg"):
            assert math.isclose(float(row[c]), feed_map.data[c][0, i], rel_tol=1e-5), c
    ds = xr.open_dataset(out / "map.nc", engine="scipy")
    np.testing.assert_allclose(ds["w2_mm"].values, feed_map.data["w2_mm"][0], rtol=1e-12)


def test_each_sample_of_the_bed_monte_carlo_is_its_own_bed():
    r = vf.bed_robust(PLANAR, OMEGA, 2, {"bed.friction": "20%"}, RUNS, seed=7)
    drawn = 0.5 + 0.2 * 0.5 * np.random.default_rng(7).standard_normal(2)  # nominal 0.5, sigma 20 % of it
    np.testing.assert_allclose(r.values[:, 0], drawn, rtol=1e-15)
    for k in range(2):
        expected = direct(PLANAR.replace(**{"bed.friction": float(drawn[k])}))
        np.testing.assert_allclose([r.rows[k][c] for c in BED_STUDY_COLUMNS], expected, rtol=1e-12, equal_nan=True)
    rows = r.table_rows()
    assert [x["sample"] for x in rows] == [0, 1] and rows[1]["bed.friction"] == drawn[1]


def test_an_interrupted_bed_map_keeps_its_finished_cells(monkeypatch):
    import vffs_mj.sizing.bed_studies as bs

    calls = []

    def fake(params, omega, runs):  # the first cell finishes, the second is cut by Ctrl-C
        calls.append(params.bed.feed_rate)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return {c: float(len(calls)) for c in BED_STUDY_COLUMNS}

    monkeypatch.setattr(bs, "bed_cell", fake)
    with pytest.raises(vf.Interrupted) as e:
        bs.bed_map(PLANAR, OMEGA, ["bed.feed_rate=0.3:1.4:2", "bed.friction=0.4:0.6:2"], RUNS)
    m = e.value.partial
    assert m.partial and m.cells_finished.tolist() == [[True, False], [False, False]]
    assert [row["bed.feed_rate"] for row in m.rows()] == ["0.3"] and m.rows()[0]["bed_mass_kg"] == 1.0


def test_a_ctrl_c_inside_a_bed_run_ends_the_study_not_the_cell(monkeypatch):
    import vffs_mj.particles.result as pr
    from vffs_mj.sizing.bed_studies import bed_cell

    def cut(*a, **k):
        raise vf.Interrupted(None)

    monkeypatch.setattr(pr, "bed", cut)
    with pytest.raises(KeyboardInterrupt):  # run_rows turns it into Interrupted with the cells that finished
        bed_cell(PLANAR, OMEGA, RUNS)


@pytest.mark.parametrize("argv, words", [
    (["map", "--preset", "paper", "--omega", "100", "--vary", "bed.friction=0.2:0.6:2"], "needs the planar screen"),
    (["map", "--preset", "paper-planar", "--omega", "100", "--vary", "bed.friction=0.2:0.6:2", "--duration", "0.01"],
     "duration = 0.01"),
    (["map", "--preset", "paper-planar", "--omega", "100", "--vary", "bed.friction=0.2:0.6:2", "--target", "B2_mm=3"],
     "--target: belongs to the orbits' map"),
    (["map", "--preset", "paper-planar", "--omega", "100", "--vary", "bed.friction=0.2:0.6"], "a map needs N"),
    (["map", "--preset", "paper-planar", "--omega", "100", "--vary", "bed.restitution=0.2:1.2:2"],
     "bed.restitution = 1.2"),
    (["map", "--preset", "paper-planar", "--omega", "100", "--vary", "bed.contact_time=1e-4:2e-4:2", "--timestep",
      "1e-4"], "timestep"),
    (["map", "--omega", "100", "--vary", "panels.slack=0.01:0.02:2", "--vary", "panels.k3=1e6:2e6:2", "--warmup", "1"],
     "--warmup: belongs to --bed"),
    (["robust", "--preset", "paper-planar", "--omega", "100", "--samples", "2", "--scatter", "bed.friction=10%",
      "--panel"], "--panel: belongs to the orbits'"),
    (["robust", "--preset", "paper-planar", "--omega", "100", "--samples", "2", "--scatter", "bed.friction=10%",
      "--sizes-mm", "300"], "larger than the gap between the beams"),
    (["design", "--omega", "100", "--target", "B2_mm=15", "--vary", "bed.friction=0.1:0.5"],
     "a parameter of the particle bed"),
    (["bed", "--preset", "paper-planar", "--omega", "100", "--set", "bed.restitution=1.5"], "bed.restitution = 1.5"),
])
def test_bad_bed_studies_get_one_line(argv, words, tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "vffs_mj.cli", *argv, "--out", str(out)], capture_output=True,
                       text=True)
    assert r.returncode == 2, r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()
