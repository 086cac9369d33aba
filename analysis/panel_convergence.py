"""Convergence of the panel chain model (mjcf/panel) in the number of links and the time step.

Usage: python analysis/panel_convergence.py --out DIR [--quick]

For each (n_links, timestep) it simulates three cases at 12 Hz, A2 = 6 mm (e = -6, 0, 6 mm: the
three regimes of Section II.B) and reports the identified stiffness and the PSD at f0, 2 f0,
3 f0; writes OUT_DIR/panel_convergence.csv and prints the table. --quick runs a reduced grid
with a short record (a smoke test).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

from vffs_mj import panel
from vffs_mj.files import write_data_atomic

FULL = [(8, 5e-5), (16, 1e-4), (16, 5e-5), (16, 2.5e-5), (32, 5e-5), (32, 2.5e-5)]
QUICK = [(8, 5e-5), (16, 5e-5)]
SLACKS_MM = (-6.0, 0.0, 6.0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/panel_convergence", help="output folder")
    ap.add_argument("--quick", action="store_true", help="reduced grid, 2.048 s records")
    args = ap.parse_args(argv)
    grid = QUICK if args.quick else FULL
    duration = 2.048 if args.quick else 10.24
    slacks = SLACKS_MM[:1] if args.quick else SLACKS_MM
    header = "n_links,timestep_s,slack_mm,stiffness_N_per_m,psd_f1,psd_f2,psd_f3,wall_s"
    rows = [header]
    print(f"{'n':>3} {'dt [s]':>8} {'e [mm]':>6} {'k [N/m]':>9} {'psd_f1':>10} {'psd_f2':>10}"
          f" {'psd_f3':>10} {'wall [s]':>8}")
    for n, dt in grid:
        pm = dataclasses.replace(panel.Panel(), n_links=n, timestep=dt)
        for e in slacks:
            t0 = time.perf_counter()
            run = panel.simulate_panel(pm, panel.Drive(e * 1e-3, 6e-3, 2 * math.pi * 12.0),
                                 duration=duration, transient=2.0)
            wall = time.perf_counter() - t0
            if run.warnings:
                print(f"n={n} dt={dt} e={e}: {run.warnings}")
            k = panel.fit_stiffness(run)
            h = run.harmonics()
            rows.append(f"{n},{dt:g},{e:g},{k:.1f},{h[0]:.6g},{h[1]:.6g},{h[2]:.6g},{wall:.2f}")
            print(f"{n:>3} {dt:>8.2g} {e:>6g} {k:>9.0f} {h[0]:>10.4g} {h[1]:>10.4g} {h[2]:>10.4g}"
                  f" {wall:>8.1f}", flush=True)
    path = write_data_atomic(Path(args.out) / "panel_convergence.csv", "\n".join(rows) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
