"""Benchmark of the exact periodic orbits against the MuJoCo stepped sweep on the same grid.

    python analysis/periodic_benchmark.py [--quick] [--out DIR] [--repeat N]

(a) The continued curve of the paper's screen from 1 to 150 rad/s with stability and
    bifurcations (``continuation.continue_frequency``), on one core (``taskset`` is not used:
    the continuation is single-threaded), best of ``--repeat``; the same for the strong case of
    Fig. 9 (e = 30 mm, k3 = 5e6 N/m), the near-rigid panels (k3 = 1e9 N/m) and the planar screen
    (``paper-planar``: the same function on its 12 states).
(b) In the same run, the MuJoCo stepped sweep up and down over ``np.linspace(1, 150, 301)``
    (two threads) and the ratio of the two wall times.
(c) One period map with its monodromy (``PeriodMap.shoot``) at the paper's operating speed
    98.6 rad/s on the paper's orbit, and one half-period map: the mean over 20,000 calls, in us.
(d) The command line as a user runs it: ``vffs sweep --method periodic`` against
    ``vffs sweep --method analytic`` on the default grid (300 points), imports and plots
    included, best of ``--repeat`` runs each, and their ratio (the goal: at most 2).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.exact.periodic import PeriodMap, ScreenSystem, periodic_orbit
from vffs_mj.files import write_data_atomic
from vffs_mj.provenance import command_line, provenance
from vffs_mj.mj.engine import mujoco_sweep
from vffs_mj.params import PRESETS


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def cli_wall(args, repeat) -> float:
    exe = [sys.executable, "-m", "vffs_mj.cli"]
    env = dict(os.environ, MPLBACKEND="Agg")
    with tempfile.TemporaryDirectory() as tmp:
        return best(lambda: subprocess.run([*exe, *args, "--out", tmp, "--quiet"], check=True, env=env), repeat)[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one repetition, a 61-point engine grid (smoke test)")
    ap.add_argument("--out", type=Path, default=None, help="also write OUT/periodic_benchmark.md")
    ap.add_argument("--repeat", type=int, default=10)
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    repeat = 1 if args.quick else args.repeat
    paper = PRESETS["paper"]
    cases = {"paper's screen": paper,
             "strong case (e = 30 mm, k3 = 5e6 N/m)": paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6}),
             "near-rigid panels (k3 = 1e9 N/m)": paper.replace(**{"panels.k3": 1e9})}
    lines = ["| what | wall time [s] | points | bifurcations |", "|---|---:|---:|---|"]
    continued = {}
    for name, params in cases.items():
        t, r = best(lambda p=params: continue_frequency(p, 1.0, 150.0), repeat)
        continued[name] = t
        events = ", ".join(f"{b.type} {b.omega:.2f}" for b in r.bifurcations)
        lines.append(f"| continued curve 1-150 rad/s, {name} | {t:.3f} | {len(r.omega)} | {events} |")
    # The screen in its plane (issue #23): 6 DOF, 12 states, one dead zone per group of panels; the same
    # continuation as the paper's screen (continue_frequency takes any screen).
    planar = PRESETS["paper-planar"]
    t, r = best(lambda: continue_frequency(planar, 1.0, 150.0), repeat)
    events = ", ".join(f"{b.type} {b.omega:.2f}" for b in r.bifurcations)
    lines.append(f"| continued curve 1-150 rad/s, paper-planar (12 states, {planar.panels.count} panels) | {t:.3f} | "
                 f"{len(r.omega)} | {events} |")
    pm = PeriodMap(ScreenSystem(paper), 98.6)
    y0 = periodic_orbit(paper, 98.6).state0
    calls = 2000 if args.quick else 20000
    for name, half in (("period map and monodromy", False), ("half-period map and its Jacobian", True)):
        pm.shoot(y0, half)
        t0 = time.perf_counter()
        for _ in range(calls):
            pm.shoot(y0, half)
        per = (time.perf_counter() - t0) / calls
        lines.append(f"| {name} at 98.6 rad/s, paper's screen [us a call] | {per * 1e6:.1f} | {calls} calls | |")
    grid = np.linspace(1.0, 150.0, 61 if args.quick else 301)
    t_eng, _ = best(lambda: mujoco_sweep(paper, grid, ("up", "down")), repeat)
    lines.append(f"| MuJoCo stepped sweep up and down, {len(grid)} points, paper's screen | {t_eng:.3f} | "
                 f"{2 * len(grid)} | |")
    ratio = t_eng / continued["paper's screen"]
    lines.append("")
    lines.append(f"The continued curve is {ratio:.1f} times faster than the stepped sweep of the same range "
                 "(and gives the unstable branch and the bifurcations, which the sweep cannot).")
    t_per = cli_wall(["sweep", "--method", "periodic"], repeat)
    t_ana = cli_wall(["sweep", "--method", "analytic"], repeat)
    lines.append("")
    lines.append("| command (default grid, 300 points) | wall time [s] |")
    lines.append("|---|---:|")
    lines.append(f"| vffs sweep --method analytic | {t_ana:.2f} |")
    lines.append(f"| vffs sweep --method periodic | {t_per:.2f} |")
    lines.append(f"| ratio periodic / analytic | {t_per / t_ana:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out is not None:
        write_data_atomic(args.out / "periodic_benchmark.md", "# Periodic orbits benchmark\n\n" + made_by + "\n\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
