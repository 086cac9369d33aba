"""How long an operating chart takes: the strong case over a parameter range of 10x, on one core.

Usage: python analysis/chart_benchmark.py [--quick] [--out DIR]

Runs ``vf.operating_chart`` in this process (one core) for the strong case of Fig. 9 (k3 = 5e6 N/m,
e = 30 mm) over w = 60-150 rad/s. The ranges are panels.slack = 4-40 mm and panels.k3 = 1-10 MN/m.
It prints the wall time, the points on the fold and grazing curves, and the cusps. ``--quick`` runs
a narrow slack range only (smoke test). Writes DIR/chart_benchmark.csv and DIR/chart_benchmark.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import vffs_mj as vf  # noqa: E402
from vffs_mj.provenance import command_line, provenance  # noqa: E402
from vffs_mj.files import write_data_atomic, write_table  # noqa: E402

RANGE = (60.0, 150.0)
CASES = (("panels.slack", 0.004, 0.040), ("panels.k3", 1e6, 1e7))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a narrow slack range only (smoke test)")
    ap.add_argument("--out", default="results/chart_benchmark", help="output folder")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    strong = vf.Params.preset("paper").replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    cases = (("panels.slack", 0.028, 0.032),) if args.quick else CASES
    rows = []
    for key, lo, hi in cases:
        t = time.perf_counter()
        chart = vf.operating_chart(strong, key, lo, hi, RANGE)
        wall = time.perf_counter() - t
        folds = sum(len(p) for label, p in chart.curves if label.startswith("fold"))
        grazing = sum(len(p) for label, p in chart.curves if label == "grazing")
        cusps = "; ".join(f"{key} = {c.value:.6g} at {c.omega:.5g} rad/s" for c in chart.cusps) or "none"
        rows.append({"key": key, "range": f"{lo:g}-{hi:g}", "wall_s": wall, "fold_points": folds,
                     "grazing_points": grazing, "cusps": cusps})
        print(f"{key} {lo:g}-{hi:g}: {wall:.2f} s, {folds} fold points, {grazing} grazing points, cusps: {cusps}",
              flush=True)
    lines = [f"load average {os.getloadavg()[0]:.2f}, one core (this process)", "",
             "| parameter | range [SI] | wall [s] | fold points | grazing points | cusps |", "|---|---|---:|---:|---:|---|"]
    lines += [f"| {r['key']} | {r['range']} | {r['wall_s']:.2f} | {r['fold_points']} | {r['grazing_points']} | {r['cusps']} |"
              for r in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    out = Path(args.out)
    write_table(out / "chart_benchmark.csv", ("key", "range", "wall_s", "fold_points", "grazing_points", "cusps"), rows)
    write_data_atomic(out / "chart_benchmark.md", made_by + "\n\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
