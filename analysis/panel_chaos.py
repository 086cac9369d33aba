"""How chaotic the panel is, and what its force spectra mean as statistics (Section II.C).

Usage: python analysis/panel_chaos.py [--out DIR] [--quick] [--loss-factor ETA]

1. Sensitivity: for each case of Fig. 4/5, two runs whose starts differ by 1e-12 rad in the first
   inner hinge angle (``bend_1``). The per-period maximum of |F_a - F_b| grows exponentially in
   the mixed and slack regimes; its least-squares growth rate lambda [1/s] over the growth phase
   (from 100 times its first value to 1 % of the force's standard deviation) gives the
   Lyapunov-like time 1/lambda, and t_sat the time it reaches 10 % of that standard deviation
   (after which the two runs are unrelated). In the always-stretched regime it decays.
2. Statistics: one long record per case, split into the paper's Welch segments (4096 samples,
   50 % overlap); for each harmonic the Welch value (the PSD of the mean spectrum) and the mean
   and standard deviation of the segments' peaks, and the ratios mixed / always slack that the
   Section II claims are about.
3. The always-stretched regime across solver settings (time step 25/50/100 us, the implicit
   integrator, RK4 at a step inside its bound for the Kelvin-Voigt damping): its harmonics are
   deterministic.

--loss-factor ETA sets the panel's loss factor at 12 Hz (default: the panels' 0.1); the chain's
damping before the Kelvin-Voigt law (issue #34) was beta = 1e-4 s, the loss factor 0.0075 at 12 Hz.

Writes DIR/panel_sensitivity.csv, DIR/panel_harmonic_stats.csv, DIR/panel_solver_settings.csv
and prints the tables. --quick runs short records (a smoke test).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from vffs_mj import panel
from vffs_mj.files import write_table

W12 = 2 * math.pi * 12.0
CASES = {  # (slack e, amplitude A2) [mm], Fig. 4 and Fig. 5 of the paper
    "stretched": (-6, 6), "mixed_-3": (-3, 6), "mixed_0": (0, 6), "mixed_3": (3, 6),
    "slack_6": (6, 6), "slack_A4": (6, 4),
}
PERTURBATION = 1e-12
"""Difference of the two starts in the hinge angle bend_1 [rad]."""
PANEL = panel.Panel()
"""The panel of every run (main() sets its loss factor)."""


def sensitivity(name: str, duration: float) -> dict:
    e, a = CASES[name]
    d = panel.Drive(e * 1e-3, a * 1e-3, W12)
    pm = PANEL
    ra = panel.simulate_panel(pm, d, duration=duration, transient=0.5)
    rb = panel.simulate_panel(pm, d, duration=duration, transient=0.5, perturbation=PERTURBATION)
    per = int(round(ra.fs_hz / d.freq_hz))
    diff = np.abs(rb.force - ra.force)
    n = diff.size // per
    env = diff[: n * per].reshape(n, per).max(axis=1)
    t = ra.time[: n * per : per] + 0.5 * per / ra.fs_hz
    sd = float(np.std(ra.force))
    start = np.flatnonzero(env > 100 * env[0])
    lam = t_sat = math.nan
    if start.size:
        i0 = int(start[0])
        past = np.flatnonzero(env[i0:] > 0.01 * sd)
        i1 = i0 + int(past[0]) if past.size else n
        if i1 - i0 >= 3:
            lam = float(np.polyfit(t[i0:i1], np.log(env[i0:i1]), 1)[0])
    else:  # decay (or no growth): the rate over the whole record
        lam = float(np.polyfit(t, np.log(np.maximum(env, 1e-300)), 1)[0])
    sat = np.flatnonzero(env > 0.1 * sd)
    if sat.size:
        t_sat = float(t[sat[0]])
    return {"case": name, "slack_mm": e, "amplitude_mm": a, "force_std_N": sd,
            "first_diff_N": float(env[0]), "growth_rate_per_s": lam,
            "lyapunov_time_s": 1.0 / lam if lam > 0 else math.nan, "t_saturated_s": t_sat}


def statistics(name: str, duration: float) -> tuple[dict, panel.PanelRun]:
    e, a = CASES[name]
    run = panel.simulate_panel(PANEL, panel.Drive(e * 1e-3, a * 1e-3, W12), duration=duration,
                               transient=2.0)
    st = run.harmonic_stats()
    row = {"case": name, "slack_mm": e, "amplitude_mm": a, "segments": st.segments}
    for k in range(3):
        row[f"psd_f{k + 1}"] = st.welch[k]
        row[f"psd_f{k + 1}_mean"] = st.mean[k]
        row[f"psd_f{k + 1}_std"] = st.std[k]
    return row, run


def solver_settings(duration: float) -> list[dict]:
    e, a = CASES["stretched"]
    d = panel.Drive(e * 1e-3, a * 1e-3, W12)
    rows = []
    for label, changes in (("dt 50 us, Euler", {}), ("dt 25 us, Euler", {"timestep": 2.5e-5}),
                           ("dt 100 us, Euler", {"timestep": 1e-4}), ("dt 50 us, implicit", {"integrator": "implicit"}),
                           ("dt 5 us, RK4", {"integrator": "RK4", "timestep": 5e-6})):
        pm = dataclasses.replace(PANEL, **changes)
        h = panel.simulate_panel(pm, d, duration=duration, transient=2.0).harmonics()
        rows.append({"setting": label, "psd_f1": h[0], "psd_f2": h[1], "psd_f3": h[2]})
    base = rows[0]
    for r in rows:
        for k in (1, 2, 3):
            r[f"psd_f{k}_diff_pct"] = 100 * (r[f"psd_f{k}"] / base[f"psd_f{k}"] - 1)
    return rows


def _fmt(row: dict) -> dict:
    return {k: (f"{v:.6g}" if isinstance(v, float) else str(v)) for k, v in row.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/panel_chaos", help="output folder")
    ap.add_argument("--quick", action="store_true", help="short records, two cases (a smoke test)")
    ap.add_argument("--loss-factor", type=float, default=panel.Panel().loss_factor,
                    help="the panel's loss factor at 12 Hz (default %(default)s; 0.0075 the damping before issue #34)")
    args = ap.parse_args(argv)
    global PANEL
    PANEL = panel.Panel(loss_factor=args.loss_factor)
    out = Path(args.out)
    names = ["stretched", "mixed_0"] if args.quick else list(CASES)
    t_sens, t_stats, t_solver = (2.048, 4.096, 2.048) if args.quick else (12.0, 65.536, 8.192)
    t0 = time.perf_counter()

    sens = [sensitivity(n, t_sens) for n in names]
    write_table(out / "panel_sensitivity.csv", tuple(sens[0]), (_fmt(r) for r in sens))
    print(f"1. sensitivity to {PERTURBATION:g} rad in bend_1 at the start ({t_sens:g} s records)")
    print(f"{'case':<10} {'std F [N]':>9} {'|dF| first [N]':>14} {'lambda [1/s]':>12} {'1/lambda [s]':>12}"
          f" {'t_sat [s]':>9}")
    for r in sens:
        print(f"{r['case']:<10} {r['force_std_N']:>9.1f} {r['first_diff_N']:>14.2e} {r['growth_rate_per_s']:>12.2f}"
              f" {r['lyapunov_time_s']:>12.3f} {r['t_saturated_s']:>9.2f}")

    stats = [statistics(n, t_stats)[0] for n in names]
    write_table(out / "panel_harmonic_stats.csv", tuple(stats[0]), (_fmt(r) for r in stats))
    print(f"\n2. harmonics over the Welch segments of one {t_stats:g} s record [N^2/Hz]: "
          "Welch value, segments' mean +- std")
    for r in stats:
        cells = "  ".join(f"f{k}: {r[f'psd_f{k}']:9.3g} ({r[f'psd_f{k}_mean']:9.3g} +- {r[f'psd_f{k}_std']:8.2g})"
                          for k in (1, 2, 3))
        print(f"{r['case']:<10} n={r['segments']:<3} {cells}")
    by = {r["case"]: r for r in stats}
    if "slack_A4" in by:
        for name in ("mixed_0", "mixed_3"):
            m, s = by[name], by["slack_A4"]
            ratios = "  ".join(f"f{k}: {m[f'psd_f{k}'] / s[f'psd_f{k}']:.1f}" for k in (2, 3))
            print(f"   {name} / slack_A4 (Welch values): {ratios}")

    solver = solver_settings(t_solver)
    write_table(out / "panel_solver_settings.csv", tuple(solver[0]), (_fmt(r) for r in solver))
    print(f"\n3. always stretched (e = -6 mm, A2 = 6 mm) across solver settings ({t_solver:g} s records)")
    for r in solver:
        print(f"{r['setting']:<18} " + "  ".join(
            f"f{k}: {r[f'psd_f{k}']:9.4g} ({r[f'psd_f{k}_diff_pct']:+.2f} %)" for k in (1, 2, 3)))
    print(f"\nwrote {out}/panel_sensitivity.csv, panel_harmonic_stats.csv, panel_solver_settings.csv"
          f" ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
