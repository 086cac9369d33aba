"""Where must the exciter sit? Its position along and normal to the deck and its angle against the
uniformity of the motion along the deck and the largest panel force (issue #23 item 6).

On the ``paper-planar`` screen at w = 100 rad/s (955 rpm, just above the paper's sweep to 98.6
rad/s), for each exciter position (along, normal) and angle, the exact periodic orbit
(``vffs_mj.exact.periodic.periodic_orbit``, Newton from the slack response, checked converged and
stable) and its measures at the feed end, the centre and the discharge end of the main frame (the
screen's columns, ``Screen.quantities``): the stroke (the trajectory's major half-axis), the throw
angle (its angle to the deck) and the largest panel force.
Uniformity is the ratio of the smallest to the largest stroke of the three places and the spread
of the three throw angles (the narrowest arc that holds the three axes, ``axis_spread``: -89 and
+89 degrees are 2 degrees apart): straight-line motion, the same along the whole deck, has ratio 1
and spread 0.

Also times the continued curve of ``paper-planar`` over 1-150 rad/s with stability
(``continue_frequency``, best of 5, one process): the speed the issue asks for ("a few seconds on one
core").

    python analysis/planar_exciter_study.py [--quick] [--out DIR]

writes DIR/planar_exciter_study.csv and DIR/planar_exciter_study.png and prints the finding.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.exact.periodic import orbit_motion, periodic_orbit
from vffs_mj.files import save_figure, write_table
from vffs_mj.params import PRESETS
from vffs_mj.planar.measures import axis_spread
from vffs_mj.planar.model import PLACES
from vffs_mj.screens import screen_model

OMEGA = 100.0
COLUMNS = ("exciter_angle_rad", "exciter_along_m", "exciter_normal_m", "stroke_ratio", "angle_spread_rad",
           "centre_angle_rad", "centre_stroke_mm", "panel_force_max_N", "main_pitch_mrad", "stable")


SAMPLES = 720
"""Samples of the orbit's period the measures are read from (the closed form, :func:`orbit_motion`)."""


def cell(params):
    o = periodic_orbit(params, OMEGA)
    if not o.converged:
        return None
    # the screen's columns of one period of the exact orbit: the planar screen's are its measuring points'
    m = screen_model(params).quantities(orbit_motion(o, SAMPLES))
    strokes = [m[f"{p}_main_major_mm"] * 1e-3 for p in PLACES]
    angles = [m[f"{p}_main_angle_rad"] for p in PLACES]
    return {"stroke_ratio": min(strokes) / max(strokes), "angle_spread_rad": axis_spread(angles),
            "centre_angle_rad": angles[1], "centre_stroke_mm": strokes[1] * 1e3,
            "panel_force_max_N": m["panel_force_max_N"], "main_pitch_mrad": m["main_pitch_mrad"],
            "stable": o.stable}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a coarse grid (smoke test)")
    ap.add_argument("--out", default="results/planar_exciter_study")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = PRESETS["paper-planar"]
    n = 5 if args.quick else 13
    alongs = np.linspace(-0.6, 0.6, n)
    normals = np.linspace(-0.3, 0.9, n)
    angles = [math.radians(a) for a in ((45,) if args.quick else (30, 45, 60))]
    rows = []
    t0 = time.perf_counter()
    for b in angles:
        for s in alongs:
            for h in normals:
                p = base.replace(**{"planar.exciter_angle": b, "planar.exciter_along": float(s),
                                    "planar.exciter_normal": float(h)})
                r = cell(p)
                if r is not None:
                    rows.append({"exciter_angle_rad": b, "exciter_along_m": float(s), "exciter_normal_m": float(h), **r})
    grid_time = time.perf_counter() - t0
    write_table(out / "planar_exciter_study.csv", COLUMNS, rows)
    # the curve's speed
    best = math.inf
    for _ in range(1 if args.quick else 5):
        t = time.perf_counter()
        c = continue_frequency(base, 1.0, 150.0)
        best = min(best, time.perf_counter() - t)
    print(f"{len(rows)} exciter placements at w = {OMEGA:g} rad/s in {grid_time:.2f} s")
    print(f"paper-planar's continued curve over 1-150 rad/s with stability: {best:.3f} s (best of "
          f"{1 if args.quick else 5}), {len(c.omega)} points, events: "
          + (", ".join(f"{e.type} {e.omega:.2f}" for e in c.bifurcations) or "none"))
    # the finding: the most uniform placement per angle, and the preset's
    for b in angles:
        sub = [r for r in rows if r["exciter_angle_rad"] == b and r["stable"]]
        good = min(sub, key=lambda r: (r["angle_spread_rad"], -r["stroke_ratio"]))
        print(f"angle {math.degrees(b):.0f} deg: most uniform at along {good['exciter_along_m']:+.2f} m, normal "
              f"{good['exciter_normal_m']:+.2f} m: throw angles within {math.degrees(good['angle_spread_rad']):.2f} deg, "
              f"stroke ratio {good['stroke_ratio']:.3f}, throw {math.degrees(good['centre_angle_rad']):.1f} deg, "
              f"largest panel force {good['panel_force_max_N']:.0f} N")
    ref = cell(base)
    print(f"the preset (45 deg, along 0, normal +0.45 m): throw angles within "
          f"{math.degrees(ref['angle_spread_rad']):.2f} deg, stroke ratio {ref['stroke_ratio']:.3f}, largest panel "
          f"force {ref['panel_force_max_N']:.0f} N")
    # figure: the angle spread and the stroke ratio over (along, normal) at 45 deg, and the panel force
    import matplotlib.figure

    b = math.radians(45)
    sub = [r for r in rows if r["exciter_angle_rad"] == b]
    fig = matplotlib.figure.Figure(figsize=(12, 3.6), layout="constrained")
    axes = fig.subplots(1, 3)
    X = np.array([r["exciter_along_m"] for r in sub])
    Y = np.array([r["exciter_normal_m"] for r in sub])
    for a, key, label, scale in ((axes[0], "angle_spread_rad", "throw-angle spread [deg]", 180 / math.pi),
                                 (axes[1], "stroke_ratio", "stroke ratio feed/centre/discharge", 1.0),
                                 (axes[2], "panel_force_max_N", "largest panel force [N]", 1.0)):
        Z = np.array([r[key] for r in sub]) * scale
        sc = a.tricontourf(X, Y, Z, levels=14, cmap="viridis")
        fig.colorbar(sc, ax=a)
        a.plot([0.0], [0.45], "r*", ms=10, label="preset")
        a.set_xlabel("exciter along the deck [m]")
        a.set_title(label, fontsize=9)
    axes[0].set_ylabel("exciter above the centre of mass [m]")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"paper-planar at w = {OMEGA:g} rad/s, exciter at 45 deg to the deck", fontsize=10)
    save_figure(fig, out / "planar_exciter_study.png")
    print(f"wrote {out / 'planar_exciter_study.csv'} and {out / 'planar_exciter_study.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
