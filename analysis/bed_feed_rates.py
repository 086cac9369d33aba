"""A study of feed rates on the screen, one bed run per feed rate, on Dask (#36 item 6).

Each feed rate is one task of :func:`vffs_mj.sizing.maps.run_rows`: ``vffs bed --deck screen`` on
``paper-planar`` at ``--omega`` for ``--duration`` after ``--warmup``, the empty screen beside
it. The tasks run in this process (``--workers 0``), on a local cluster of ``--workers``
processes on 127.0.0.1, or on a running scheduler (``--scheduler ADDRESS``); the rows are the same
wherever they run (each run is seeded). What a designer reads per feed rate: the bed's mass,
its transport velocity and residence time, the panels' throw index and mid-span acceleration,
the frames with and without the bed, the load as an added mass and damping, and the screening
efficiency. The cost: each task's wall time, the study's wall time, and their ratio (the speed-up
over running the tasks one after the other).

    python analysis/bed_feed_rates.py --workers 2                       # 2, 5, 10, 20 t/h, 2 s each
    python analysis/bed_feed_rates.py --quick --workers 2 --out DIR      # 2 feed rates, 2 periods

Writes DIR/bed_feed_rates.csv (COLUMNS) and DIR/bed_feed_rates.png.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

SHOWN = ("bed_mass_kg", "transport_velocity_m_s", "residence_time_s", "throw_index_centre", "mid_acc_rms_g",
         "w1_mm", "w1_empty_mm", "w2_mm", "w2_empty_mm", "load_mass_kg", "load_damping_N_s_m",
         "screening_efficiency")
COLUMNS = ("feed_rate_t_h", *SHOWN, "wall_s")
"""One row per feed rate: the summary's columns of SHOWN and the task's wall time [s]."""


def one(feed_t_h: float, omega: float, duration: float, warmup: float, empty: bool):
    """One feed rate's bed: (its summary row's SHOWN, wall seconds)."""
    import vffs_mj as vf

    t0 = time.perf_counter()
    res = vf.bed(vf.Params.preset("paper-planar"), omega, deck="screen", feed_rate=feed_t_h / 3.6, duration=duration,
                 warmup=warmup, empty=empty)
    s = res.summary_row()
    return {name: s[name] for name in SHOWN}, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--feed-rates", default="2,5,10,20", help="[t/h], comma-separated")
    ap.add_argument("--omega", type=float, default=100.0)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--warmup", type=float, default=None, help="[s] (default: the frames' settling time)")
    ap.add_argument("--workers", type=int, default=0, help="local cluster processes (0: this process)")
    ap.add_argument("--scheduler", default=None, help="the address of a running Dask scheduler")
    ap.add_argument("--quick", action="store_true", help="2 and 5 t/h over 2 periods, no warm-up, no empty run")
    ap.add_argument("--out", default="results/bed_feed_rates")
    args = ap.parse_args(argv)

    from vffs_mj.files import write_table
    from vffs_mj.sizing.maps import run_rows

    feeds = [float(x) for x in args.feed_rates.split(",")]
    duration, warmup, empty = args.duration, args.warmup, True
    if args.quick:
        feeds, duration, warmup, empty = [2.0, 5.0], 2 * 2 * math.pi / args.omega + 1e-6, 0.0, False
    t0 = time.perf_counter()
    outs = run_rows(one, [(f, args.omega, duration, warmup, empty) for f in feeds], scheduler=args.scheduler,
                    workers=args.workers)
    study = time.perf_counter() - t0
    rows = [{"feed_rate_t_h": f, **row, "wall_s": wall} for f, (row, wall) in zip(feeds, outs)]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "bed_feed_rates.csv", COLUMNS, rows)
    serial = sum(r["wall_s"] for r in rows)
    for r in rows:
        print(f"{r['feed_rate_t_h']:6.1f} t/h: {r['bed_mass_kg']:6.1f} kg on the deck, transport "
              f"{r['transport_velocity_m_s']:.3f} m/s, w2 {r['w2_mm']:.3f} mm (empty {r['w2_empty_mm']:.3f}), load "
              f"{r['load_mass_kg']:.1f} kg / {r['load_damping_N_s_m']:.0f} N s/m, efficiency "
              f"{r['screening_efficiency']:.3f} ({r['wall_s']:.0f} s)")
    print(f"study: {study:.1f} s on {args.workers or 1} worker(s) against {serial:.1f} s of tasks: speed-up "
          f"{serial / study:.2f}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), layout="constrained")
    x = [r["feed_rate_t_h"] for r in rows]
    axes[0].plot(x, [r["transport_velocity_m_s"] for r in rows], "o-")
    axes[0].set_ylabel("transport velocity [m/s]")
    axes[1].plot(x, [r["w2_mm"] for r in rows], "o-", label="with the bed")
    axes[1].plot(x, [r["w2_empty_mm"] for r in rows], "s--", label="empty")
    axes[1].set_ylabel("floating frame, normal [mm]")
    axes[1].legend(fontsize=8)
    axes[2].plot(x, [r["screening_efficiency"] for r in rows], "o-")
    axes[2].set_ylabel("screening efficiency [-]")
    for a in axes:
        a.set_xlabel("feed rate [t/h over the panel's width]")
        a.grid(alpha=0.3)
    fig.savefig(out / "bed_feed_rates.png", dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
