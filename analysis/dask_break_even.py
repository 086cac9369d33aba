"""Where a local dask cluster starts to pay: design maps and Monte Carlo runs, in this process and on 2 workers.

Usage: python analysis/dask_break_even.py [--quick] [--out DIR]

The jobs are the paper's screen at its operating speed 98.6 rad/s. The maps have ROWS rows
(screen.k2x = 2.0-3.4 MN/m, one task a row) of 25 cells (panels.slack = 0-30 mm, continued
along the row). The Monte Carlo runs have SAMPLES samples of screen.k2x +-10 % and
panels.slack +-1 mm, in batches of 8. Each job runs once in this process (``workers=0``) and
once on a fresh LocalCluster of 2 worker processes. The cluster's wall time includes its
start-up and the workers' first imports, as a command pays them. The table prints both wall
times and their ratio. The break-even is the smallest job on which the cluster is faster.
``vffs map`` and ``vffs robust`` start a cluster by default only from that size
(``vffs_mj.cli.design.MAP_CLUSTER_MIN_CELLS``, ``ROBUST_CLUSTER_MIN_SAMPLES``). Writes
DIR/dask_break_even.csv and DIR/dask_break_even.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

from vffs_mj.provenance import command_line, provenance  # noqa: E402
from vffs_mj.files import write_data_atomic, write_table  # noqa: E402
from vffs_mj.params import Params  # noqa: E402
from vffs_mj.sizing.maps import design_map  # noqa: E402
from vffs_mj.sizing.robustness import parse_scatter, robust  # noqa: E402

OMEGA = 98.6
CELLS_PER_ROW = 25
ROWS = (1, 2, 4, 8, 16, 32, 64, 128, 256)
SAMPLES = (8, 16, 32, 64, 128, 256, 512)


def _timed(run) -> float:
    t = time.perf_counter()
    run()
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the smallest size of each job (smoke test)")
    ap.add_argument("--out", default="results/dask_break_even", help="output folder")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    out = Path(args.out)
    p = Params.preset("paper")
    rows_grid = ROWS[:1] if args.quick else ROWS
    samples_grid = SAMPLES[:1] if args.quick else SAMPLES
    slack = np.linspace(0.0, 0.03, CELLS_PER_ROW)
    scatters = [parse_scatter("screen.k2x=10%", p), parse_scatter("panels.slack=0.001", p)]
    table = []
    for rows in rows_grid:
        k2x = np.linspace(2.0e6, 3.4e6, rows)

        def map_job(workers, k2x=k2x):
            return design_map(p, OMEGA, "panels.slack", slack, "screen.k2x", k2x, workers=workers)

        serial, cluster = _timed(lambda: map_job(0)), _timed(lambda: map_job(2))
        table.append({"job": "map", "size": rows * CELLS_PER_ROW, "unit": "cells", "serial_s": serial,
                      "cluster_s": cluster, "speedup": serial / cluster})
        print(f"map {rows * CELLS_PER_ROW:5d} cells: serial {serial:6.2f} s, cluster {cluster:6.2f} s", flush=True)
    for n in samples_grid:
        def robust_job(workers, n=n):
            return robust(p, OMEGA, n, scatters, seed=0, workers=workers)

        serial, cluster = _timed(lambda: robust_job(0)), _timed(lambda: robust_job(2))
        table.append({"job": "robust", "size": n, "unit": "samples", "serial_s": serial, "cluster_s": cluster,
                      "speedup": serial / cluster})
        print(f"robust {n:4d} samples: serial {serial:6.2f} s, cluster {cluster:6.2f} s", flush=True)
    lines = [f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores", "",
             "| job | size | serial [s] | cluster of 2 [s] | speed-up |", "|---|---:|---:|---:|---:|"]
    for r in table:
        lines.append(f"| {r['job']} | {r['size']} {r['unit']} | {r['serial_s']:.2f} | {r['cluster_s']:.2f} | "
                     f"{r['speedup']:.2f} |")
    lines.append("")
    for job in ("map", "robust"):
        wins = [r for r in table if r["job"] == job and r["speedup"] > 1.0]
        unit = "cells" if job == "map" else "samples"
        lines.append(f"{job}: the cluster wins from {wins[0]['size']} {unit}" if wins
                     else f"{job}: the cluster never wins up to {max(r['size'] for r in table if r['job'] == job)} {unit}")
    text = "\n".join(lines) + "\n"
    print(text)
    write_table(out / "dask_break_even.csv", ("job", "size", "unit", "serial_s", "cluster_s", "speedup"), table)
    write_data_atomic(out / "dask_break_even.md", made_by + "\n\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
