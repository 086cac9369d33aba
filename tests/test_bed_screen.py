"""Issue #36 items 1, 4 and 5: the particle bed on the planar screen's own deck and flexible panels."""

import csv
import math

import mujoco
import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.cli import main
from vffs_mj.errors import ParamError
from vffs_mj.mj.flexible import flexible_simulate
from vffs_mj.particles.screen import (DISCHARGED, LOST, PASSED, SPILLED, ScreenBed, _activate, _start_bed, bed_force,
                                      bed_timestep, build_screen_bed, passage_probability, run_screen_bed)
from vffs_mj.particles.screen_result import ALONG_COLUMNS, SCREEN_BED_COLUMNS, SCREEN_SUMMARY_COLUMNS
from vffs_mj.screens import screen_model

W = 100.0
T = 2 * math.pi / W
PLANAR = vf.Params.preset("paper-planar")
FLEXIBLE = PLANAR.replace(**{"panels.model": "flexible"})


def test_gaudins_passage_probability():
    # Gaudin (1939): a sphere of diameter d passes a square aperture a with wire w with probability
    # ((a - d) / (a + w))^2; the slot's reading (a - d)(l - d) / (p_a p_l) must reduce to it for a
    # square slot (l = a, pitches a + w), be the open area for d -> 0, and 0 from d = a.
    a, w = 0.004, 0.001
    for d in (0.0, 0.001, 0.0025, 0.0039):
        assert passage_probability(d, a, a, a + w, a + w) == pytest.approx(((a - d) / (a + w)) ** 2, rel=1e-12)
    # the panel's slots (Table 1: 3 x 20 mm; the pitches 8 x 26 mm assumed, mjcf/panel/README.md)
    assert passage_probability(0.0, 0.003, 0.020, 0.008, 0.026) == pytest.approx(60 / 208, rel=1e-12)
    assert passage_probability(0.003, 0.003, 0.020, 0.008, 0.026) == 0.0


@pytest.fixture(scope="module")
def run():
    """One short run of the default bed at 100 rad/s: 0.4 s after a 0.2 s warm-up, the empty screen beside it."""
    return vf.bed(PLANAR, W, deck="screen", duration=0.45, warmup=0.2)


def test_the_empty_bed_model_is_the_flexible_screen():
    # The bed's model with every particle parked (no contacts, gravity compensated) and the screen's
    # weight compensated (paper-planar has none) must move as the flexible screen of
    # vffs_mj.mj.flexible at the same step: the same MJCF but for what the bed adds. Measured:
    # 2.5e-14 m over 0.3 s; bound 1e-9 m (rounding in the compensated weight, far below any motion).
    bed = ScreenBed(feed_rate=0.2, contact_time=1.2e-4)
    sb = build_screen_bed(FLEXIBLE, bed, W, 0.3)
    loaded, empty = run_screen_bed(sb, W, 0.3, warmup=0.0, samples_per_period=8, timestep=T / 1256)
    series = flexible_simulate(FLEXIBLE, W, 0.3)
    q = series.q @ screen_model(FLEXIBLE).joint_map.T
    n = min(len(empty.frames), len(q) - 1)
    assert np.max(np.abs(empty.frames[:n] - q[1:n + 1])) < 1e-9
    # and the bed moves the frames (a test that the comparison can fail): 26-260 micrometres here
    assert np.max(np.abs(loaded.frames[:n] - q[1:n + 1])) > 1e-5


def test_the_bed_force_is_the_sum_of_the_contact_forces_on_the_screen():
    # bed_force takes Newton's law on the particles in play, sum m (g - a); MuJoCo's contact forces
    # between particles and the screen's geoms (the panels' links, the beams), summed here
    # independently, must give the same force. Measured: 1e-10 relative; bound 1e-6.
    bed = ScreenBed(feed_rate=0.3, restitution=0.0)  # plastic: the bed settles onto the panels
    sb = build_screen_bed(FLEXIBLE, bed, W, 0.05)
    m = sb.model
    m.opt.timestep = bed_timestep(sb)
    d = mujoco.MjData(m)
    d.qpos[:] = sb.flexible.rest_qpos()
    placed = _start_bed(sb, d, 1.0, FLEXIBLE.planar.deck_length)
    for k in range(len(sb.diameters)):
        if k < placed:
            _activate(m, sb, k)
        else:  # parked far away: they must add nothing
            d.qpos[sb.qx[k]], d.qpos[sb.qz[k]] = -8.0, 3.0
    active = np.arange(len(sb.diameters)) < placed
    particle = set(sb.geoms[:placed].tolist())
    f6 = np.zeros(6)
    checked = 0
    for i in range(3000):
        d.ctrl[0] = 0.1 * W * W * math.sin(W * i * m.opt.timestep)  # a tenth of the drive
        mujoco.mj_step(m, d)
        if i < 1800 or i % 200 != 199:
            continue  # the start's bed falls its 0.5 mm onto the panels first (10 ms at 1e-5 s)
        world = np.zeros(3)
        for j in range(d.ncon):
            c = d.contact[j]
            a, b = int(c.geom1) in particle, int(c.geom2) in particle
            if a == b:
                continue  # particle on particle cancels; no screen-screen contacts exist
            mujoco.mj_contactForce(m, d, j, f6)
            on_geom2 = np.asarray(c.frame).reshape(3, 3).T @ f6[:3]
            world += on_geom2 if a else -on_geom2  # the force on the screen's geom
        expected = (world @ sb.deck_rotation)[[0, 2]]
        got = bed_force(sb, d, active)
        assert np.linalg.norm(expected) > 0.05  # the bed lands on the panels (its weight: 9 N)
        assert np.allclose(got, expected, rtol=1e-6, atol=1e-6 * np.linalg.norm(expected))
        checked += 1
    assert checked == 6


def test_the_passage_draws_follow_gaudins_probability(run):
    # Each contact of a fine with a panel that begins is one draw, passed with probability p: the
    # fines passed are binomial (draws, p). Bound: 4 standard deviations. p doubled would be off
    # by 9 of them at the ~2000 draws of the run.
    r = run.run
    p = run.summary_row()["passage_probability"]
    n = r.draws
    passed = int(np.sum(r.exit == PASSED))
    assert n > 500
    assert abs(passed - n * p) < 4 * math.sqrt(n * p * (1 - p)), (passed, n * p)
    assert np.all(r.diameters[r.exit == PASSED] < 0.003)  # only the fines pass the 3 mm slots


def test_the_bed_s_mass_balance(run):
    # Every particle fed is in play at the end or left one way: fed = in play + discharged + passed +
    # spilled + lost, particle by particle; and the feed released its rate: over the run the mass fed
    # is feed_rate x t within one particle (the chute's place checks delay a release by a step).
    r, s = run.run, run.summary_row()
    fed = ~np.isnan(r.released)  # -inf: the start's bed
    in_play = fed & (r.exit == 0)
    assert np.sum(in_play) == np.sum(np.isfinite(r.xz[-1, :, 0]))
    assert set(np.unique(r.exit[fed])) <= {0, DISCHARGED, PASSED, SPILLED, LOST}
    assert abs(s["fed_kg"] - run.bed.feed_rate * r.time[-1]) <= 2 * r.masses.max()
    total = s["discharged_kg"] + s["passed_kg"] + s["spilled_kg"] + float(np.sum(r.masses[fed & (r.exit == LOST)]))
    assert s["start_bed_kg"] + s["fed_kg"] == pytest.approx(float(np.sum(r.masses[in_play])) + total, rel=1e-12)
    assert s["start_bed_kg"] > 0.9 * run.bed.feed_rate * PLANAR.planar.deck_length / 0.3
    assert s["lost_particles"] <= 3  # through the panels' clamps or links: at most 1 in 500 here


def test_the_screen_bed_result_and_its_files(run, tmp_path):
    s = run.summary_row()
    assert list(s) == list(SCREEN_SUMMARY_COLUMNS)
    assert s["deck"] == "screen" and s["bed_mass_kg"] > 5
    assert s["transport_velocity_m_s"] > 0.1  # towards the discharge
    assert 0 < s["flight_fraction"] < 1 and 0 < s["screening_efficiency"] <= 1
    # the bed's weight reaches the frames: its mean normal force within 15 % of its weight over
    # this short window (the bed's momentum changes by what is in flight; the mean over 2 s: 2 %)
    assert s["mean_deck_force_normal_N"] == pytest.approx(s["bed_weight_normal_N"], rel=0.15)
    assert not math.isnan(s["w1_empty_mm"]) and s["w1_mm"] > 0
    written = run.write(tmp_path)
    names = {p.name for p in written}
    assert names == {"bed.csv", "bed_summary.csv", "bed_along.csv", "bed.png"}
    rows = list(csv.DictReader(open(tmp_path / "bed.csv")))
    assert tuple(rows[0]) == SCREEN_BED_COLUMNS and len(rows) == len(run.run.time)
    along = list(csv.DictReader(open(tmp_path / "bed_along.csv")))
    assert tuple(along[0]) == ALONG_COLUMNS and len(along) == PLANAR.panels.count
    assert float(along[-1]["screening_efficiency"]) == pytest.approx(s["screening_efficiency"], rel=1e-5)  # 6 digits
    assert "bed on the screen" in run.summary() and "ScreenBedResult" in repr(run)


def test_vffs_bed_on_the_screen_runs_and_refuses_bad_input(tmp_path, capsys):
    out = tmp_path / "b"
    argv = ["bed", "--preset", "paper-planar", "--omega", "100", "--duration", "0.13", "--warmup", "0",
            "--no-empty", "--feed-rate", "2", "--out", str(out), "--rrd", str(out / "bed.rrd"), "--quiet"]
    assert main(argv) == 0
    row = next(csv.DictReader(open(out / "bed_summary.csv")))
    assert float(row["feed_rate_t_h"]) == 2.0 and row["w1_empty_mm"] == ""  # --no-empty: NaN, an empty cell
    assert (out / "bed.rrd").stat().st_size > 0
    base = ["bed", "--preset", "paper-planar", "--omega", "100", "--out"]
    for extra, word in ((["--feed-rate", "-1"], "--feed-rate -1"),
                        (["--restitution", "1.5"], "--restitution 1.5"),
                        (["--sizes-mm", "300", "--fractions", "1"], "larger than the gap between the beams"),
                        (["--timestep", "1e-4"], "stable steps are at most"),
                        (["--sizes-mm", "2,8"], "need --fractions"),
                        (["--sizes-mm", "2,8", "--fractions", "0.5,0.6"], "sum to 1"),
                        (["--amplitude-mm", "2"], "--amplitude-mm: belongs to --deck rigid"),
                        (["--engine", "yade"], "--engine yade")):
        where = tmp_path / f"bad{abs(hash(tuple(extra)))}"
        code = main([*base, str(where), *extra])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and word in err[0], err
        assert not where.exists()
    code = main(["bed", "--omega", "100", "--out", str(tmp_path / "two")])  # the 2-DOF screen has no deck
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "planar" in err[0] and not (tmp_path / "two").exists()


def test_the_python_api_refuses_what_the_cli_refuses():
    with pytest.raises(ParamError, match="feed_rate"):
        vf.bed(PLANAR, W, deck="screen", feed_rate=-1.0)
    with pytest.raises(ParamError, match="restitution"):
        vf.bed(PLANAR, W, deck="screen", restitution=1.0)
    with pytest.raises(ParamError, match="planar"):
        vf.bed(vf.Params.preset("paper"), W, deck="screen")
    with pytest.raises(ParamError, match="stable steps are at most"):
        vf.bed(PLANAR, W, deck="screen", timestep=1e-4, duration=0.2)


def test_a_feed_that_falls_behind_its_rate_is_said():
    # A pool built for 0.02 s of feed, run for 0.15 s: the feed runs out of particles and says so,
    # not a bed silently short of its feed rate. (The default pool is built for the run, 5 % over.)
    bed = ScreenBed(feed_rate=20.0, start="empty")  # 72 t/h: the pool's 8 spare particles last 0.02 s
    sb = build_screen_bed(FLEXIBLE, bed, W, 0.02)
    with pytest.warns(vf.VffsWarning, match="the pool of particles ran out"):
        run_screen_bed(sb, W, 0.15, empty=False)


def test_the_equivalent_load_of_a_mass_and_a_dashpot(run):
    # A load that is a mass m and a dashpot c riding the frames' mean normal motion x puts
    # F = -m x'' - c x' on them. With the frames moving periodically (a first and a third harmonic)
    # and F built from x by central differences (Newton's law, not the fit's formula),
    # equivalent_load must give m and c back. Bound 1 %: the differences' error at 32 samples a
    # period is (w dt)^2 / 12 = 0.3 % on x''. (On the run's own frames, 0.2 s after a warm-up of
    # 0.2 s, the same test gives m 2.8 % low: their free transient is not periodic over the window.)
    import dataclasses

    r = run.run
    w = r.omega
    dt = r.dt
    t_step = dt * (np.arange(len(r.frames)) + 1)
    frames = np.zeros_like(r.frames)
    frames[:, 1] = 2e-3 * np.sin(w * t_step + 0.3) + 3e-4 * np.sin(3 * w * t_step)
    frames[:, 4] = 3e-3 * np.sin(w * t_step - 0.2)
    rows = np.arange(len(r.time))
    x = 0.5 * (frames[(rows + 1) * r.stride - 1, 1] + frames[(rows + 1) * r.stride - 1, 4])
    h = r.time[1] - r.time[0]
    v = np.gradient(x, h)
    a = np.concatenate([[0.0], (x[2:] - 2 * x[1:-1] + x[:-2]) / h ** 2, [0.0]])
    m, c = 40.0, 900.0
    force = np.column_stack([np.zeros(len(x)), -m * a - c * v])
    fake = dataclasses.replace(run, run=dataclasses.replace(r, force=force, frames=frames))
    got_m, got_c = fake.equivalent_load()["normal"]
    assert got_m == pytest.approx(m, rel=0.01) and got_c == pytest.approx(c, rel=0.01)
