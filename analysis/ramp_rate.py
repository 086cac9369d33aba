"""How slow a run-up must be for its amplitudes to be the steady curve, and for ``vffs measure``.

Usage: python analysis/ramp_rate.py [--quick] [--out DIR] [--ramps S,S,...]

For each converter ramp time (0 -> 98.6 rad/s, the paper's test range) the rotor-driven paper
screen is run up (``vffs_mj.machine.exciter.run_up``). Its accelerations get the sensor errors of
``tests/test_measure.py`` (0.005 g RMS white noise, offsets +0.05 g and -0.03 g) and go through
``vffs_mj.machine.measurement``. Over 40-95 rad/s (issue #12's band) the script prints the worst relative
distance from the exact steady curve (the periodic orbits of eq. 9-10) of

* ``run``: the run's own per-revolution half peak-to-peak of the true x1, x2 (``RunResult.envelope``);
* ``measured``: the curve recovered from the noisy accelerations (the rotor speed column used);
* ``run_el``: the run against the equivalent linearization (eq. 17-19) instead.

A swept response lags the steady one by about the sweep rate times the response's time constant,
so the distance falls roughly as 1/ramp time where the curve changes fast (B1 near its
antiresonance at 91-94 rad/s); B2's 3.3 % at 40 rad/s does not fall: the rotor's speed ripple puts
a third harmonic of the force on the second resonance there, an effect of the non-ideal source.
Writes DIR/ramp_rate.csv.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

from vffs_mj.machine.exciter import G, run_up  # noqa: E402
from vffs_mj.files import write_table  # noqa: E402
from vffs_mj.sweeps import analytic_curve, periodic_curves  # noqa: E402
from vffs_mj.machine.measurement import AccelerationRecord, measure  # noqa: E402
from vffs_mj.params import Params  # noqa: E402

TARGET = 98.6
BAND = (40.0, 95.0)
NOISE_G = 0.005
OFFSETS_G = (0.05, -0.03)
COLUMNS = ("ramp_time_s", "wall_s", "run_B1_pct", "run_B1_at_rad_s", "run_B2_pct", "run_B2_at_rad_s",
           "measured_B1_pct", "measured_B2_pct", "run_el_B1_pct", "run_el_B2_pct")


def worst(w, got, ref_omega, ref):
    """Largest |got / ref - 1| over the band, in %, and the speed where it is."""
    order = np.argsort(ref_omega)
    inside = (w >= BAND[0]) & (w <= BAND[1])
    err = got[inside] / np.interp(w[inside], ref_omega[order], ref[order]) - 1
    i = int(np.argmax(np.abs(err)))
    return 100 * float(err[i]), float(w[inside][i])


def one(params: Params, ramp: float, exact, el, seed: int = 12) -> dict:
    t0 = time.perf_counter()
    run = run_up(params, TARGET, ramp_time=ramp, progress=False)
    wall = time.perf_counter() - t0
    env = run.envelope()
    rng = np.random.default_rng(seed)
    noisy = [(a / G + off + NOISE_G * rng.standard_normal(len(a))) * G for a, off in zip((run.a1, run.a3), OFFSETS_G)]
    got = measure(AccelerationRecord(time=run.time, a1=noisy[0], a3=noisy[1], speed=run.rotor_speed), params).curve
    row = {"ramp_time_s": ramp, "wall_s": wall}
    for key in ("B1", "B2"):
        row[f"run_{key}_pct"], row[f"run_{key}_at_rad_s"] = worst(env.omega, getattr(env, key), exact.omega,
                                                                  getattr(exact, key))
        row[f"measured_{key}_pct"] = worst(got.omega, getattr(got, key), exact.omega, getattr(exact, key))[0]
        row[f"run_el_{key}_pct"] = worst(env.omega, getattr(env, key), el.omega, getattr(el, key))[0]
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the 10 s and 30 s ramps only")
    ap.add_argument("--ramps", help="comma-separated ramp times [s] (default 5,10,20,30,60,120)")
    ap.add_argument("--out", default="out/ramp_rate", type=Path, help="output folder")
    args = ap.parse_args(argv)
    if args.ramps:
        ramps = [float(r) for r in args.ramps.split(",")]
    else:
        ramps = [10.0, 30.0] if args.quick else [5.0, 10.0, 20.0, 30.0, 60.0, 120.0]
    args.out.mkdir(parents=True, exist_ok=True)
    params = Params()
    grid = np.linspace(30.0, 100.0, 141)
    exact = periodic_curves(params, grid)[0]
    el = analytic_curve(params, grid)
    print(f"worst distance from the steady curve over {BAND[0]:g}-{BAND[1]:g} rad/s, run-up to {TARGET:g} rad/s")
    print("| ramp [s] | run B1 | at [rad/s] | run B2 | at [rad/s] | measured B1 | measured B2 "
          "| run vs EL: B1 | B2 | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    for ramp in ramps:
        r = one(params, ramp, exact, el)
        rows.append(r)
        print(f"| {ramp:g} | {r['run_B1_pct']:+.2f} % | {r['run_B1_at_rad_s']:.1f} | {r['run_B2_pct']:+.2f} % "
              f"| {r['run_B2_at_rad_s']:.1f} | {r['measured_B1_pct']:+.2f} % | {r['measured_B2_pct']:+.2f} % "
              f"| {r['run_el_B1_pct']:+.2f} % | {r['run_el_B2_pct']:+.2f} % | {r['wall_s']:.1f} |")
    write_table(args.out / "ramp_rate.csv", COLUMNS, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
