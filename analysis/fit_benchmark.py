"""Speed and accuracy of the calibration (``vffs fit``) on a synthetic MuJoCo measurement.

Usage: python analysis/fit_benchmark.py [--quick] [--out DIR]

The measured curve is a MuJoCo up-sweep (60 points, 60-130 rad/s; 20 with --quick) of the
paper's screen with k2x +20 %, c2x -20 %, k3 +25 %, e = 7.5 mm, with 0.1 mm of seeded Gaussian
noise on B1 and B2. From the paper's values as the start the script fits four parameters
(k2x, c2x, k3, e) and all six (k1x, c1x as well) and prints a table of wall time, model curves computed and the largest error against the
truth in standard errors. Writes DIR/fit_benchmark.csv and DIR/fit_benchmark.md (the table with
the command, date and machine, which the benchmarks page includes: ``make docs-tables``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

from vffs_mj.files import write_data_atomic, write_table  # noqa: E402
from vffs_mj.provenance import command_line, provenance  # noqa: E402
from vffs_mj.calibration.fitting import MeasuredCurve, fit  # noqa: E402
from vffs_mj.mj.engine import mujoco_sweep  # noqa: E402
from vffs_mj.params import PRESETS  # noqa: E402

TRUTH = {"screen.k1x": 630000.0, "screen.c1x": 9866.0, "screen.k2x": 3.24e6, "screen.c2x": 2084.0,
         "panels.k3": 605000.0, "panels.slack": 0.0075}
NOISE = 0.1e-3  # [m]
COLUMNS = ("parameters", "points", "wall_s", "cpu_s", "curves", "max_abs_z", "max_rel_error")


def measured(n: int, seed: int = 0) -> MeasuredCurve:
    truth = PRESETS["paper"].replace(**TRUTH)
    curve = mujoco_sweep(truth, np.linspace(60.0, 130.0, n), ("up",))[0]
    rng = np.random.default_rng(seed)
    return MeasuredCurve(omega=curve.omega, direction=np.array(["up"] * n, dtype=object),
                         B1=curve.B1 + NOISE * rng.standard_normal(n), B2=curve.B2 + NOISE * rng.standard_normal(n))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="20 points instead of 60")
    ap.add_argument("--out", default="out/fit_benchmark", type=Path, help="output folder")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    args.out.mkdir(parents=True, exist_ok=True)
    n = 20 if args.quick else 60
    data = measured(n)
    four = ["screen.k2x", "screen.c2x", "panels.k3", "panels.slack"]
    rows = []
    lines = ["| parameters | points | wall time [s] | CPU time [s] | model curves | max abs (fit - truth)/se | "
             "max rel. error |", "|---|---|---|---|---|---|---|"]
    for line in lines:
        print(line)
    cases = [four, list(TRUTH)] if not args.quick else [four]
    for keys in cases:
        t, c = time.perf_counter(), time.process_time()
        r = fit(data, PRESETS["paper"], keys)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        true = np.array([TRUTH[k] for k in keys])
        z = np.max(np.abs((r.values - true) / r.stderr))
        rel = np.max(np.abs(r.values / true - 1))
        rows.append(dict(zip(COLUMNS, (len(keys), n, wall, cpu, r.evaluations, z, rel))))
        worst = keys[int(np.argmax(np.abs(r.values / true - 1)))]
        lines.append(f"| {len(keys)} ({', '.join(k.split('.')[1] for k in keys)}) | {n} | {wall:.2f} | {cpu:.2f} | "
                     f"{r.evaluations} | {z:.2f} | {100 * rel:.1f} % ({worst.split('.')[1]}) |")
        print(lines[-1])
        if keys is cases[-1]:
            print()
            print(r.table())
    write_table(args.out / "fit_benchmark.csv", COLUMNS, rows)
    write_data_atomic(args.out / "fit_benchmark.md", made_by + f"\n\nload average at the end {os.getloadavg()[0]:.2f}\n\n"
                      + "\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
