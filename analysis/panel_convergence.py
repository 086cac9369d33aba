"""Convergence of the panel chain model (mjcf/panel) in the number of links and the time step.

Usage: python analysis/panel_convergence.py --out DIR [--quick] [--markdown FILE]

Two tables, each over (n_links, timestep) for 8, 16, 24 (the default, at three steps), 32 and 64 links:

1. The paper's panel tests at 12 Hz, A2 = 6 mm: the stiffness identified at e = -6 mm (Fig. 6)
   and the clamp force's PSD at f0, 2 f0, 3 f0 for e = -6, 0, 6 mm (the three regimes of Section
   II.B): ``panel_convergence.csv``.
2. The panel at the paper screen's operating point (w = 98.6 rad/s, the first panel's own stretch
   on the exact orbit, ``vffs panel operating``): the mid-span acceleration's rms and its
   per-period peaks (median, 95th percentile, largest) through the default accelerometer channel
   (900 Hz), the largest clamp force, each with its 95 % interval, and the change against the
   finest discretisation: ``panel_operating_convergence.csv``. A statistic has converged when it
   is within 2 % of the finest, or within its 95 % interval where that is larger (the chaotic
   regime's statistics are draws of a record).

The semi-implicit Euler step must stay below 2 / w_max of the stiffest axial mode,
w_max = 2 sqrt(k_s / m_link), which grows as n: 64 links need 25 us or less. --markdown writes
both tables as a page (``docs/generated/panel_convergence.md``). --quick runs a reduced grid with
short records (a smoke test).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

from vffs_mj import Params, panel
from vffs_mj.files import write_data_atomic, write_table
from vffs_mj.panel.accelerometer import DEFAULT_BANDWIDTH_HZ
from vffs_mj.panel.studies import operating_drive
from vffs_mj.provenance import command_line, provenance

FULL = [(8, 5e-5), (16, 5e-5), (24, 1e-4), (24, 5e-5), (24, 2.5e-5), (32, 5e-5), (64, 2.5e-5)]
QUICK = [(8, 5e-5), (16, 5e-5)]
SLACKS_MM = (-6.0, 0.0, 6.0)
OPERATING_OMEGA = 98.6
"""The paper screen's operating point of ``vffs panel operating`` [rad/s]."""
TOLERANCE = 0.02
OP_COLUMNS = ("n_links", "timestep_s", "mid_acc_rms_g", "mid_acc_rms_ci_g", "mid_acc_p50_g", "mid_acc_p50_ci_g",
              "mid_acc_p95_g", "mid_acc_p95_ci_g", "mid_acc_max_g", "force_peak_N", "stiffness_N_per_m",
              "record_s", "wall_s")


def _tests(grid, duration) -> list[dict]:
    rows = []
    print(f"{'n':>3} {'dt [s]':>8} {'e [mm]':>6} {'k [N/m]':>9} {'psd_f1':>10} {'psd_f2':>10}"
          f" {'psd_f3':>10} {'wall [s]':>8}")
    slacks = SLACKS_MM if duration > 4 else SLACKS_MM[:1]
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
            rows.append({"n_links": n, "timestep_s": f"{dt:g}", "slack_mm": f"{e:g}", "stiffness_N_per_m": f"{k:.1f}",
                         "psd_f1": f"{h[0]:.6g}", "psd_f2": f"{h[1]:.6g}", "psd_f3": f"{h[2]:.6g}",
                         "wall_s": f"{wall:.2f}"})
            print(f"{n:>3} {dt:>8.2g} {e:>6g} {k:>9.0f} {h[0]:>10.4g} {h[1]:>10.4g} {h[2]:>10.4g}"
                  f" {wall:>8.1f}", flush=True)
    return rows


def _operating(grid, duration) -> list[dict]:
    drive = operating_drive(Params.preset("paper"), OPERATING_OMEGA)
    stretched = panel.Drive(-6e-3, 6e-3, 2 * math.pi * 12.0)
    rows = []
    for n, dt in grid:
        pm = dataclasses.replace(panel.Panel(), n_links=n, timestep=dt)
        t0 = time.perf_counter()
        run = panel.simulate_panel(pm, drive, duration=duration, transient=2.0, mid_span=True)
        st = run.mid_acc_stats()
        k = panel.fit_stiffness(panel.simulate_panel(pm, stretched, duration=min(duration, 4.096), transient=2.0))
        rows.append({"n_links": n, "timestep_s": dt, "mid_acc_rms_g": st.rms, "mid_acc_rms_ci_g": st.rms_ci,
                     "mid_acc_p50_g": st.p50, "mid_acc_p50_ci_g": st.p50_ci, "mid_acc_p95_g": st.p95,
                     "mid_acc_p95_ci_g": st.p95_ci, "mid_acc_max_g": st.max, "force_peak_N": float(run.force.max()),
                     "stiffness_N_per_m": k, "record_s": st.record_s, "wall_s": time.perf_counter() - t0})
        r = rows[-1]
        print(f"{n:>3} {dt:>8.2g}  rms {st.rms:6.2f} +- {st.rms_ci:.2f} g  p50 {st.p50:6.1f}  p95 {st.p95:6.1f}"
              f" +- {st.p95_ci:.1f}  max {st.max:6.1f} g  F {r['force_peak_N']:7.1f} N  k {k:8.0f} N/m"
              f"  {r['wall_s']:.1f} s", flush=True)
    return rows


def _converged(rows) -> list[str]:
    """Per row, which statistics are off the finest row by more than max(2 %, their 95 % interval)."""
    ref = rows[-1]
    notes = []
    for r in rows:
        off = []
        for key, ci in (("mid_acc_rms_g", "mid_acc_rms_ci_g"), ("mid_acc_p50_g", "mid_acc_p50_ci_g"),
                        ("mid_acc_p95_g", "mid_acc_p95_ci_g"), ("mid_acc_max_g", None),
                        ("force_peak_N", None), ("stiffness_N_per_m", None)):
            allowed = max(TOLERANCE * abs(ref[key]), math.hypot(r[ci], ref[ci]) if ci else 0.0)
            if abs(r[key] - ref[key]) > allowed:
                off.append(f"{key} {100 * (r[key] / ref[key] - 1):+.1f} %")
        notes.append("; ".join(off) if off else "yes")
    return notes


def _markdown(test_rows, op_rows, notes, duration) -> str:
    lines = [provenance(command_line()), "", "### Panel chain: convergence in links and time step", "",
             f"The panel at the paper screen's operating point (w = {OPERATING_OMEGA} rad/s, the first panel's "
             f"stretch on the exact orbit), loss factor {panel.Panel().loss_factor:g} at "
             f"{panel.Panel().loss_reference_hz:g} Hz, the mid-span acceleration through the "
             f"{DEFAULT_BANDWIDTH_HZ:g} Hz channel over a {duration:g} s record; +- the 95 % intervals. "
             f"'converged': within {100 * TOLERANCE:g} % of the finest row (the last), or within the "
             "intervals where they are wider; otherwise the statistics that are off. The stiffness is "
             "the least-squares slope at e = -6 mm, A2 = 6 mm, 12 Hz (Fig. 6).", "",
             "| links | dt [us] | rms [g] | peak median [g] | peak 95 % [g] | largest [g] | clamp force [N] "
             "| stiffness [N/m] | wall [s] | converged |", "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r, note in zip(op_rows, notes):
        lines.append(f"| {r['n_links']} | {r['timestep_s'] * 1e6:g} | {r['mid_acc_rms_g']:.2f} +- "
                     f"{r['mid_acc_rms_ci_g']:.2f} | {r['mid_acc_p50_g']:.1f} +- {r['mid_acc_p50_ci_g']:.1f} | "
                     f"{r['mid_acc_p95_g']:.1f} +- {r['mid_acc_p95_ci_g']:.1f} | {r['mid_acc_max_g']:.1f} | "
                     f"{r['force_peak_N']:.1f} | {r['stiffness_N_per_m']:.0f} | {r['wall_s']:.1f} | {note} |")
    lines += ["", "The paper's tests at 12 Hz, A2 = 6 mm: the stiffness (e = -6 mm) and the clamp force's PSD "
              "at f0, 2 f0, 3 f0 [N^2/Hz] in the three regimes.", "",
              "| links | dt [us] | e [mm] | k [N/m] | psd f0 | psd 2 f0 | psd 3 f0 |",
              "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in test_rows:
        lines.append(f"| {r['n_links']} | {float(r['timestep_s']) * 1e6:g} | {r['slack_mm']} | {r['stiffness_N_per_m']} "
                     f"| {r['psd_f1']} | {r['psd_f2']} | {r['psd_f3']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/panel_convergence", help="output folder")
    ap.add_argument("--quick", action="store_true", help="reduced grid, 2.048 s records")
    ap.add_argument("--markdown", metavar="FILE", help="also write both tables as a Markdown page")
    args = ap.parse_args(argv)
    grid = QUICK if args.quick else FULL
    duration = 2.048 if args.quick else 10.24
    out = Path(args.out)
    test_rows = _tests(grid, duration)
    write_table(out / "panel_convergence.csv", tuple(test_rows[0]), test_rows)
    print(f"\nat the operating point w = {OPERATING_OMEGA} rad/s ({duration:g} s records)")
    op_rows = _operating(grid, duration)
    notes = _converged(op_rows)
    for r, note in zip(op_rows, notes):
        print(f"{r['n_links']:>3} {r['timestep_s']:>8.2g}  converged: {note}")
    write_table(out / "panel_operating_convergence.csv", OP_COLUMNS + ("converged",),
                ({**{k: (f"{v:.6g}" if isinstance(v, float) else str(v)) for k, v in r.items()}, "converged": note}
                 for r, note in zip(op_rows, notes)))
    if args.markdown:
        print(f"wrote {write_data_atomic(Path(args.markdown), _markdown(test_rows, op_rows, notes, duration))}")
    print(f"wrote {out / 'panel_convergence.csv'} and {out / 'panel_operating_convergence.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
