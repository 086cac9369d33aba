"""Design-map throughput: cells per second serially and on a local dask cluster of 2 workers.

Usage: python analysis/design_benchmark.py [--quick] [--out DIR]

The map is the paper's screen at its operating speed 98.6 rad/s over e = 0-30 mm (panels.slack,
continued along each row) and k2x = 2.0-3.4 MN/m (screen.k2x, one task a row): the whole 200 x 200
map (40,000 cells), once in this process and once on a LocalCluster(n_workers=2,
threads_per_worker=1, processes=True), whose start-up is timed apart. The two maps must be
identical value for value. Memory per worker is the resident set size of each worker process
after the run. Writes DIR/design_benchmark.csv and DIR/design_benchmark.md and prints the table.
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
from vffs_mj.sizing.maps import design_map  # noqa: E402
from vffs_mj.files import write_data_atomic, write_table  # noqa: E402
from vffs_mj.params import Params  # noqa: E402

OMEGA = 98.6


def _rss():
    import psutil

    return psutil.Process().memory_info().rss


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/design_benchmark", help="output folder")
    ap.add_argument("--quick", action="store_true", help="2 rows of 10 cells (smoke test)")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, cols = (2, 10) if args.quick else (200, 200)
    params = Params.preset("paper")
    v1 = np.linspace(0.0, 0.03, cols)
    v2 = np.linspace(2.0e6, 3.4e6, rows)
    results = []

    t = time.perf_counter()
    serial = design_map(params, OMEGA, "panels.slack", v1, "screen.k2x", v2, workers=0)
    wall_serial = time.perf_counter() - t
    results.append(("serial, this process", wall_serial, rows * cols, math_nan(), ""))

    from distributed import Client, LocalCluster

    t = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0")
    client = Client(cluster)
    startup = time.perf_counter() - t
    try:
        t = time.perf_counter()
        par = design_map(params, OMEGA, "panels.slack", v1, "screen.k2x", v2, scheduler=cluster.scheduler_address)
        wall_par = time.perf_counter() - t
        mem = client.run(_rss)
    finally:
        client.close()
        cluster.close()
    same = all(np.array_equal(serial.data[k], par.data[k], equal_nan=True) for k in serial.data)
    mem_mb = max(mem.values()) / 2**20
    results.append(("local cluster, 2 workers", wall_par, rows * cols, startup, f"{mem_mb:.0f}"))

    table = ["| run | wall [s] | cells | cells/s | parallel efficiency | cluster start [s] | memory per worker [MB] |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    csv_rows = []
    rate_serial = rows * cols / wall_serial
    for name, wall, cells, start, memory in results:
        rate = cells / wall
        eff = rate / (2 * rate_serial) if "2 workers" in name else 1.0
        table.append(f"| {name} | {wall:.2f} | {cells} | {rate:.1f} | {eff:.2f} | "
                     f"{'' if start != start else f'{start:.2f}'} | {memory} |")
        csv_rows.append({"run": name, "wall_s": wall, "cells": cells, "cells_per_s": rate,
                         "parallel_efficiency": eff, "cluster_start_s": start, "memory_per_worker_MB": memory})
    table.append("")
    table.append(f"serial and cluster maps identical value for value: {str(same).lower()}; "
                 f"load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    text = "\n".join(table) + "\n"
    print(text, end="")
    write_table(out / "design_benchmark.csv", ("run", "wall_s", "cells", "cells_per_s", "parallel_efficiency",
                                                "cluster_start_s", "memory_per_worker_MB"),
                csv_rows)
    write_data_atomic(out / "design_benchmark.md", made_by + "\n\n" + text)
    return 0 if same else 1


def math_nan() -> float:
    return float("nan")


if __name__ == "__main__":
    sys.exit(main())
