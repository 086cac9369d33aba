"""The bed on the screen against Yade on the screen's own deck motion, and its cost (#36 items 2 and 6).

The case: ``paper-planar`` with flexible panels at 100 rad/s, one size class (8 mm; the Yade
comparison takes one, :mod:`vffs_mj.particles.yade_screen`), the feed of ``--feed-rate`` t/h with
the deck covered at the start, friction 0.5 and restitution 0.3. MuJoCo marches the screen and its
bed (two-way coupled) and records every panel link's pose and every beam at 128 samples a period;
Yade then runs the same particles, placed where and when MuJoCo placed them, on that recorded
deck motion (one-way) with its Hertz-Mindlin contact, and so does MuJoCo
(:mod:`vffs_mj.particles.replay`): Yade against MuJoCo one-way compares the contact laws on the same
deck, MuJoCo two-way against one-way measures the coupling. Both runs go through the same
:class:`~vffs_mj.particles.screen_result.ScreenBedResult`, side by side: the transport velocity,
the flight fraction, the mean height above the panels, the bed's depth, the mean normal force
against the weight and the first harmonics of the bed's force on the screen. The spread of each is
the standard deviation of its values period by period over the measured window; the agreement is
stated against it.

The cost (``--cost``): beds of about 100, 1,000 and 10,000 particles (the start's bed sized by the
feed rate) for ``--cost-periods`` periods, MuJoCo with the screen two-way and, up to
``--yade-max`` particles, Yade on the recorded deck: wall seconds per simulated second and
particle-steps per second; the empty screen alone is the baseline.

    python analysis/bed_screen_yade.py                    # 0.8 s, about 15 minutes with Yade
    python analysis/bed_screen_yade.py --cost             # and the cost (about 20 minutes)
    python analysis/bed_screen_yade.py --quick --out DIR  # a small bed over 3 periods (the smoke test)

Writes DIR/bed_screen_yade.csv (COLUMNS), DIR/bed_screen_yade.png and, with --cost,
DIR/bed_screen_cost.csv (COST_COLUMNS). Needs Debian's yade (the Yade rows are skipped without it).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

QUANTITIES = ("transport_velocity_m_s", "flight_fraction", "mean_height_mm", "bed_depth_mm",
              "mean_deck_force_normal_N", "deck_force_normal_h1_N", "deck_force_along_h1_N")
COLUMNS = ("quantity", "mujoco", "mujoco_spread", "mujoco_one_way", "mujoco_one_way_spread", "yade", "yade_spread",
           "difference", "difference_over_spread", "coupling", "coupling_over_spread")
"""One row per quantity: each run's value over the window and its spread (the standard deviation of
its per-period values): ``mujoco`` the bed two-way on the screen, ``mujoco_one_way`` MuJoCo's bed on
the recorded deck motion (:mod:`vffs_mj.particles.replay`), ``yade`` Yade's on the same; the
``difference`` Yade less MuJoCo one-way (the contact laws on the same deck) and the ``coupling``
MuJoCo two-way less one-way (what the panels' yielding to the bed changes), each also over the
two spreads' root sum of squares."""
COST_COLUMNS = ("engine", "particles", "simulated_s", "steps", "wall_s", "wall_per_simulated_s",
                "particle_steps_per_s")
"""One row per engine and bed; ``screen`` is the empty screen (the baseline), ``particles`` the mean
number in play."""

W = 100.0


def _per_period(result):
    """Each of QUANTITIES of ``result`` period by period over its window: {name: (values,)}."""
    import dataclasses

    import numpy as np

    run = result.run
    per = result._spp
    r = result._rows(run)
    out = []
    for k in range(r.start, r.stop, per):
        sub = dataclasses.replace(result, settle=0)
        rows = slice(k, k + per)
        steps = slice((k // per) * run.steps_per_period, (k // per + 1) * run.steps_per_period)
        part = dataclasses.replace(run, time=run.time[rows], xz=run.xz[rows], vxz=run.vxz[rows],
                                   contact=run.contact[rows], on_panel=run.on_panel[rows], force=run.force[rows],
                                   bed_mass=run.bed_mass[rows], surface=run.surface[rows], links=run.links[rows],
                                   beams=run.beams[rows], frames=run.frames[steps], mid=run.mid[steps])
        row = dataclasses.replace(sub, run=part).summary_row()
        out.append([row[name] for name in QUANTITIES])
    values = np.array(out).reshape(-1, len(QUANTITIES))
    return {name: values[:, j] for j, name in enumerate(QUANTITIES)}


def _compare(params, bed, duration, warmup, quick):
    import numpy as np

    from vffs_mj.particles.result import screen_bed_settle
    from vffs_mj.particles.screen import build_screen_bed, run_screen_bed
    from vffs_mj.particles.screen_result import ScreenBedResult
    from vffs_mj.particles.yade import yade_available
    from vffs_mj.particles.yade_screen import run_yade_screen

    sb = build_screen_bed(params, bed, W, duration)
    t0 = time.perf_counter()
    run, _ = run_screen_bed(sb, W, duration, warmup=warmup, samples_per_period=128, empty=False)
    wall_mj = time.perf_counter() - t0
    settle = screen_bed_settle(len(run.frames) // run.steps_per_period)
    results = {"mujoco": ScreenBedResult(params=sb.flexible.screen.params, bed=bed, run=run, empty=None,
                                         warmup=warmup, settle=settle)}
    walls = {"mujoco": wall_mj}
    from vffs_mj.particles.replay import replay_mujoco

    t0 = time.perf_counter()
    one = replay_mujoco(run, bed, sb.flexible.screen.params)
    walls["mujoco_one_way"] = time.perf_counter() - t0
    results["mujoco_one_way"] = ScreenBedResult(params=sb.flexible.screen.params, bed=bed, run=one, empty=None,
                                                warmup=warmup, settle=settle)
    if yade_available():
        t0 = time.perf_counter()
        y = run_yade_screen(run, bed, sb.flexible.screen.params)
        walls["yade"] = time.perf_counter() - t0
        results["yade"] = ScreenBedResult(params=sb.flexible.screen.params, bed=bed, run=y, empty=None, warmup=warmup,
                                          settle=settle)
    else:
        print("yade is not installed: MuJoCo only", file=sys.stderr)
    periods = {engine: _per_period(res) for engine, res in results.items()}
    rows = []
    for name in QUANTITIES:
        row = {"quantity": name}
        for engine, res in results.items():
            row[engine] = res.summary_row()[name]
            per = periods[engine][name]
            row[f"{engine}_spread"] = float(np.std(per, ddof=1)) if len(per) > 1 else math.nan
        for name_, a, b in (("difference", "yade", "mujoco_one_way"), ("coupling", "mujoco", "mujoco_one_way")):
            if a in results:
                row[name_] = row[a] - row[b]
                spread = math.hypot(row[f"{a}_spread"], row[f"{b}_spread"])
                row[f"{name_}_over_spread"] = row[name_] / spread if spread > 0 else math.nan
        rows.append(row)
    return rows, results, walls


def _cost(params, counts, periods, yade_max):
    from vffs_mj.particles.screen import START_SPEED, ScreenBed, build_screen_bed, run_screen_bed
    from vffs_mj.particles.yade import yade_available
    from vffs_mj.particles.yade_screen import run_yade_screen
    import numpy as np

    from vffs_mj.screens.flexible import flexible_panel

    duration = periods * 2 * math.pi / W
    width, length = flexible_panel(params).width, params.planar.deck_length
    rows = []
    for n in [0, *counts]:
        probe = ScreenBed(sizes=(0.008,), fractions=(1.0,))
        feed = n * probe.row_mass(0.008, width) * START_SPEED / length
        bed = ScreenBed(sizes=(0.008,), fractions=(1.0,), feed_rate=feed, start="full" if n else "empty")
        sb = build_screen_bed(params, bed, W, duration)
        t0 = time.perf_counter()
        run, _ = run_screen_bed(sb, W, duration, warmup=0.0, samples_per_period=128, empty=False)
        wall = time.perf_counter() - t0
        played = float(np.mean(np.sum(np.isfinite(run.xz[:, :, 0]), axis=1))) if n else 0.0
        steps = len(run.frames)
        rows.append({"engine": "mujoco" if n else "screen", "particles": played, "simulated_s": float(run.time[-1]),
                     "steps": steps, "wall_s": wall, "wall_per_simulated_s": wall / float(run.time[-1]),
                     "particle_steps_per_s": played * steps / wall})
        print(f"cost: {rows[-1]['engine']} {played:.0f} particles: {wall:.1f} s", file=sys.stderr)
        if n and n <= yade_max and yade_available():
            t0 = time.perf_counter()
            y = run_yade_screen(run, bed, sb.flexible.screen.params)
            wall = time.perf_counter() - t0
            dt = 0.2 * 0.004 * math.sqrt(2700.0 / 1e9)  # the script's step: the grains' P-wave step
            ysteps = int(math.ceil(float(run.time[-1]) / dt))
            yplayed = float(np.mean(np.sum(np.isfinite(y.xz[:, :, 0]), axis=1)))
            rows.append({"engine": "yade", "particles": yplayed, "simulated_s": float(run.time[-1]), "steps": ysteps,
                         "wall_s": wall, "wall_per_simulated_s": wall / float(run.time[-1]),
                         "particle_steps_per_s": yplayed * ysteps / wall})
            print(f"cost: yade {yplayed:.0f} particles: {wall:.1f} s", file=sys.stderr)
    return rows


def _plot(results, rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
    a, b = axes
    for engine, res in results.items():
        along = res.along_rows()
        x = [r["x_m"] for r in along]
        a.plot(x, [r["transport_velocity_m_s"] for r in along], "o-", label=f"{engine}: transport velocity [m/s]")
        a.plot(x, [r["mean_height_mm"] / 100 for r in along], "s--", label=f"{engine}: mean height [100 mm]")
    a.set_xlabel("along the deck [m]")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    a.set_title("the bed along the deck: MuJoCo two-way, and MuJoCo and Yade on its recorded deck", fontsize=9)
    for engine, res in results.items():
        r = res._rows(res.run)
        b.plot(res.run.time[r], -res.run.force[r, 1], lw=0.7, label=f"{engine}")
    b.axhline(results["mujoco"].summary_row()["bed_weight_normal_N"], color="k", lw=0.8, ls=":", label="bed weight")
    b.set_xlabel("time [s]")
    b.set_ylabel("the bed's normal force on the screen [N]")
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=0.8, help="the compared run [s] (default 0.8)")
    ap.add_argument("--warmup", type=float, default=0.5, help="the empty screen's march before the bed [s]")
    ap.add_argument("--feed-rate", type=float, default=5.0, help="[t/h] (default 5)")
    ap.add_argument("--cost", action="store_true", help="also the cost of 100, 1,000 and 10,000 particles")
    ap.add_argument("--cost-particles", default="100,1000,10000")
    ap.add_argument("--cost-periods", type=float, default=1.0)
    ap.add_argument("--yade-max", type=int, default=1000, help="the largest bed run in Yade for the cost")
    ap.add_argument("--quick", action="store_true", help="1 t/h over 3 periods, no warm-up; cost of 30 particles")
    ap.add_argument("--out", default="results/bed_screen_yade")
    args = ap.parse_args(argv)

    import vffs_mj as vf
    from vffs_mj.files import write_table
    from vffs_mj.particles.screen import ScreenBed

    params = vf.Params.preset("paper-planar").replace(**{"panels.model": "flexible"})
    duration, warmup, feed = args.duration, args.warmup, args.feed_rate
    counts, periods = [int(x) for x in args.cost_particles.split(",")], args.cost_periods
    if args.quick:
        duration, warmup, feed, counts, periods = 3 * 2 * math.pi / W, 0.0, 1.0, [30], 0.5
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bed = ScreenBed(sizes=(0.008,), fractions=(1.0,), feed_rate=feed / 3.6)
    rows, results, walls = _compare(params, bed, duration, warmup, args.quick)
    write_table(out / "bed_screen_yade.csv", COLUMNS, rows)
    _plot(results, rows, out / "bed_screen_yade.png")
    for r in rows:
        line = (f"{r['quantity']:>26}: mujoco {r['mujoco']:.4g} (+-{r['mujoco_spread']:.2g}), one-way "
                f"{r['mujoco_one_way']:.4g} (+-{r['mujoco_one_way_spread']:.2g})")
        if "yade" in r:
            line += f", yade {r['yade']:.4g} (+-{r['yade_spread']:.2g}): yade - one-way {r['difference_over_spread']:+.2f} spreads"
        line += f"; coupling {r['coupling_over_spread']:+.2f} spreads"
        print(line)
    print("wall: " + ", ".join(f"{k} {v:.1f} s" for k, v in walls.items()))
    if args.cost or args.quick:
        cost = _cost(params, counts, periods, args.yade_max)
        write_table(out / "bed_screen_cost.csv", COST_COLUMNS, cost)
        for r in cost:
            print(f"cost: {r['engine']:>6} {r['particles']:7.0f} particles: {r['wall_per_simulated_s']:8.1f} wall s per "
                  f"simulated s, {r['particle_steps_per_s']:.3g} particle-steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
