"""Periodic orbits of the MuJoCo model against the exact ones, and shooting against transient sweeps.

Prints markdown tables and writes them to OUT/mujoco_periodic.md:

1. the perturbation size of the difference-quotient monodromy: the error of the MuJoCo
   monodromy and multipliers against the exact ones (``vffs_mj.exact.periodic``) for several eps;
2. the MuJoCo model's continued curve against the exact one (strong case of Fig. 9): orbits
   (half peak-to-peak and first harmonic) along the whole curve, multipliers, and folds;
3. stepped sweeps with ``steady="shooting"`` against ``"transient"``: agreement, jumps and the
   error of both against the exact orbits;
4. the benchmark: the 301-point up+down sweep of the paper's screen with both, their ratio,
   and the scipy baseline (read from docs/generated/benchmark.csv, see BASELINE_CSV).

5. with ``--folds`` only: the step's own folds (the curve's folds at 48, 96 and 192 steps a period
   without the refinement of ``vffs_mj.mj.periodic.refine_stability``, then with it).

Usage: python analysis/mujoco_periodic.py [--quick] [--folds] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

from vffs_mj.provenance import command_line, provenance
from vffs_mj.exact.continuation import continue_frequency
from vffs_mj.mj.engine import MujocoSettings, Stepper, mujoco_sweep
from vffs_mj.mj.periodic import MujocoPeriodMap, mujoco_continuation
from vffs_mj.mj.model import build
from vffs_mj.params import PRESETS
from vffs_mj.exact.continuation import solutions_at
from vffs_mj.exact.periodic import newton, periodic_orbit

BASELINE_CSV = Path(__file__).resolve().parent.parent / "docs" / "generated" / "benchmark.csv"
"""The engine-sweeps benchmark as ``analysis/benchmark.py --out docs/generated`` last wrote it (its
provenance line is in ``benchmark.md`` beside it): its baseline row is the scipy integration of the
301-point up+down sweep (39 s; the script is not rerun here)."""


SWEEPS_MARK = "<!-- the stepped sweeps: docs/benchmarks.md includes the report from here -->"
"""A comment line before the sweeps' sections (invisible in Markdown), where the benchmarks page starts its include."""


def baseline_seconds() -> float:
    """The wall time of the scipy baseline row of :data:`BASELINE_CSV` [s]."""
    with open(BASELINE_CSV, newline="") as f:
        for row in csv.DictReader(f):
            if row["method"].startswith("baseline scipy"):
                return float(row["wall_s"])
    raise SystemExit(f"{BASELINE_CSV}: no baseline row (run python analysis/benchmark.py --out docs/generated)")


def strong_case():
    return PRESETS["paper"].replace(**{"panels.slack": 0.03, "panels.k3": 5e6})


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def eps_study(params, exact_curve, quick):
    """Monodromy error against the exact one for several eps, at stable and unstable orbits."""
    stepper = Stepper(build(params), MujocoSettings())
    picks = []
    for want in (True, False):
        idx = np.nonzero(exact_curve.stable == want & (exact_curve.n_switches > 0))[0]
        if len(idx):
            picks.append(idx[len(idx) // 2])
    epss = (1e-3, 1e-6) if quick else (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
    rows = []
    for i in picks:
        w, y = float(exact_curve.omega[i]), exact_curve.state0[i]
        ex = periodic_orbit(params, w, state0=y)
        # the MuJoCo orbit near the exact one (its own fixed point)
        base = MujocoPeriodMap(stepper, w)
        y_mj, *_ = newton(base, ex.state0, tol=1e-11)
        mu_ex = np.sort(np.abs(ex.multipliers))
        for central in (True, False):
            for eps in epss:
                m = MujocoPeriodMap(stepper, w, eps=eps, central=central)
                o = m.orbit(y_mj)
                err_mu = float(np.abs(np.sort(np.abs(o.multipliers)) - mu_ex).max())
                err_phi = float(np.abs(o.monodromy - ex.monodromy).max() / np.abs(ex.monodromy).max())
                rows.append((f"{w:.3f}", "stable" if ex.stable else "unstable", "central" if central else "forward",
                             f"{eps:.0e}", f"{err_phi:.2e}", f"{err_mu:.2e}"))
    return table(("w [rad/s]", "orbit", "difference", "eps", "max rel. error of Phi", "max error of |mu|"), rows)


def curve_study(params, lo, hi):
    t0 = time.perf_counter()
    exact = continue_frequency(params, lo, hi)
    t_exact = time.perf_counter() - t0
    t0 = time.perf_counter()
    mj = mujoco_continuation(params, lo, hi)
    t_mj = time.perf_counter() - t0
    # every MuJoCo orbit against the exact orbit at its frequency on the same branch (the
    # nearest in B2); within 0.1 rad/s of an exact fold the branches are too close, or missing
    # on one side of the shifted MuJoCo fold, for "the same branch" to be defined
    folds_ex = sorted(b.omega for b in exact.events("fold"))
    sol = solutions_at(params, mj.omega, omega_start=lo, omega_stop=hi)
    groups = ("no panel contact", "panel contact")
    errs = {g: {"B1": [], "B2": [], "B1_h1": [], "B2_h1": [], "|mu|max": []} for g in groups}
    disagree, compared, skipped = [], 0, 0
    for k, w in enumerate(mj.omega):
        orbits = sol.orbits[k]
        if not orbits or min(abs(w - f) for f in folds_ex) < 0.1:
            skipped += 1
            continue
        o = min(orbits, key=lambda q: abs(q.B2 - mj.B2[k]))
        compared += 1
        e = errs[groups[len(o.switch_times) > 0]]
        for f in ("B1", "B2", "B1_h1", "B2_h1"):
            e[f].append(abs(getattr(mj, f)[k] - getattr(o, f)) / getattr(o, f))
        e["|mu|max"].append(abs(mj.max_multiplier[k] - o.max_multiplier) / o.max_multiplier)
        if bool(mj.stable[k]) != bool(o.stable):
            disagree.append(w)
    rows = [(g, f, len(v), f"{np.max(v):.2e}", f"{np.median(v):.2e}") for g in groups
            for f, v in errs[g].items() if v]
    t1 = table(("orbits", "quantity", "points", "max rel. error", "median rel. error"), rows)
    folds_mj = sorted(b.omega for b in mj.events("fold"))
    frows = []
    for f, outer in zip(folds_ex, (min, max)):
        g = outer(folds_mj) if folds_mj else float("nan")
        frows.append((f"{f:.4f}", f"{g:.4f}", f"{g - f:+.4f}"))
    t2 = table(("exact fold [rad/s]", "outermost MuJoCo fold [rad/s]", "difference [rad/s]"), frows)
    where = (f" (at {', '.join(f'{w:.3f}' for w in disagree[:6])}{' ...' if len(disagree) > 6 else ''})"
             if disagree else "")
    summary = (f"MuJoCo curve: {len(mj.omega)} points, complete={mj.complete}, {t_mj:.1f} s (exact: "
               f"{len(exact.omega)} points, {t_exact:.1f} s); {compared} compared ({skipped} within 0.1 rad/s "
               f"of an exact fold left out); stability differs at {len(disagree)}{where}; all MuJoCo folds: "
               f"{', '.join(f'{g:.4f}' for g in folds_mj)}; other events: "
               f"{', '.join(sorted({b.type for b in mj.bifurcations if b.type != 'fold'})) or 'none'}")
    return t1, t2, summary


def fold_study(params, lo, hi, steps=(48, 96, 192)):
    """The step's own folds: the MuJoCo curve's folds at each number of steps a period without the
    refinement, the widths of its inner fold pairs, then the refined curve's folds and artefacts
    (vffs_mj.mj.periodic.refine_stability)."""
    rows = []
    for n in steps:
        t0 = time.perf_counter()
        c = mujoco_continuation(params, lo, hi, settings=MujocoSettings(steps_per_period=n), refine=False)
        folds = [b.omega for b in c.events("fold")]
        pairs = [f"{a:.4f}/{b:.4f} ({abs(b - a):.4f})" for a, b in zip(folds[1:-1:2], folds[2:-1:2])]
        rows.append((str(n), ", ".join(f"{f:.4f}" for f in folds), "; ".join(pairs) or "none",
                     f"{time.perf_counter() - t0:.1f}"))
    t1 = table(("steps a period", "folds, along the curve [rad/s]", "inner pairs (width) [rad/s]", "wall [s]"), rows)
    t0 = time.perf_counter()
    c = mujoco_continuation(params, lo, hi)
    refined = time.perf_counter() - t0
    folds = ", ".join(f"{b.omega:.4f}" for b in c.events("fold"))
    artefacts = ", ".join(f"{b.omega:.4f}" for b in c.events("fold_unresolved")) or "none"
    return t1, (f"refined ({steps[0]} steps, near-critical orbits at 4x): folds {folds}; flagged fold_unresolved: "
                f"{artefacts}; {refined:.1f} s")


def _jump(c):
    order = np.argsort(c.omega) if c.direction == "up" else np.argsort(-c.omega)
    w, b = c.omega[order], c.B2[order]
    k = int(np.argmax(np.abs(np.diff(b)) / np.minimum(b[:-1], b[1:])))
    return f"{w[k]:.2f} -> {w[k + 1]:.2f}"


def _error_vs_exact(params, c):
    """Max relative error of B2 (half peak-to-peak) and B2_h1 against the exact orbit on the same branch."""
    sol = solutions_at(params, np.unique(c.omega))
    where = {w: i for i, w in enumerate(sol.omega)}
    e_b, e_h = [], []
    for w, b, h in zip(c.omega, c.B2, c.B2_h1):
        orbits = [o for o in sol.orbits[where[w]] if o.stable]
        if not orbits:
            continue
        o = min(orbits, key=lambda q: abs(q.B2 - b))
        e_b.append(abs(b - o.B2) / o.B2)
        e_h.append(abs(h - o.B2_h1) / o.B2_h1)
    return max(e_b), max(e_h)


def sweep_study(params, grid, label):
    out = {}
    rows = []
    for mode in ("transient", "shooting"):
        t0, c0 = time.perf_counter(), time.process_time()
        curves = mujoco_sweep(params, grid, steady=mode)
        out[mode] = (time.perf_counter() - t0, curves, time.process_time() - c0)
    for mode, (t, curves, cpu) in out.items():
        for c in curves:
            eb, eh = _error_vs_exact(params, c)
            rows.append((label, mode, c.direction, f"{t:.2f}", f"{cpu:.2f}", int(c.periods.sum()), _jump(c),
                         f"{eb:.2e}", f"{eh:.2e}", bool(np.all(c.converged))))
    diffs = []
    for a, b in zip(out["transient"][1], out["shooting"][1]):
        diffs.append(float(np.max(np.abs(a.B2 - b.B2) / b.B2)))
    ratio = out["transient"][0] / out["shooting"][0]
    cpu_ratio = out["transient"][2] / out["shooting"][2]
    per_ratio = (sum(int(c.periods.sum()) for c in out["transient"][1])
                 / sum(int(c.periods.sum()) for c in out["shooting"][1]))
    return rows, (ratio, cpu_ratio, per_ratio), max(diffs), (out["transient"][0], out["shooting"][0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="reduced grids (a smoke test)")
    ap.add_argument("--out", default="results/mujoco_periodic", metavar="DIR", help="output folder")
    ap.add_argument("--folds", action="store_true",
                    help="only the step's own folds: the curve at 48, 96 and 192 steps a period (96 with --quick) "
                         "unrefined, and refined (writes OUT/mujoco_folds.md)")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    params = strong_case()
    lo, hi = (105.0, 128.0) if args.quick else (50.0, 150.0)
    if args.folds:
        lo, hi = (110.0, 123.0) if args.quick else (100.0, 130.0)
        t1, line = fold_study(params, lo, hi, (48, 96) if args.quick else (48, 96, 192))
        text = "\n".join([f"# The MuJoCo curve's folds against its step, strong case, {lo:g}-{hi:g} rad/s", "", t1, "",
                          line, ""])
        print(text)
        (out / "mujoco_folds.md").write_text(made_by + "\n\n" + text + "\n")
        return 0
    parts = ["# Periodic orbits of the MuJoCo model", ""]
    exact = continue_frequency(params, lo, hi)
    parts += ["## Perturbation size of the monodromy (strong case, RK4, 48 steps a period)", "",
              eps_study(params, exact, args.quick), ""]
    t1, t2, summary = curve_study(params, lo, hi)
    parts += [f"## The continued curve against the exact one, w in [{lo:g}, {hi:g}] rad/s", "",
              "Each MuJoCo orbit against the exact orbit at its frequency on the same branch:", "", t1, "",
              t2, "",
              summary, ""]
    header = ("case", "steady", "direction", "wall [s]", "CPU [s]", "periods", "largest B2 step", "max rel. err. B2 vs exact",
              "max rel. err. B2_h1 vs exact", "all converged")
    rows, ratio_s, diff_s, _ = sweep_study(params, np.arange(lo, hi + 1e-9, 1.0 if args.quick else 0.5), "strong")
    parts += [SWEEPS_MARK, "",
              f"## Stepped sweeps: shooting against transient (strong case, steps of {1.0 if args.quick else 0.5} rad/s)",
              "",
              table(header, rows), "",
              "speed-up of shooting (wall / CPU / periods): " + " / ".join(f"{r:.2f}x" for r in ratio_s)
              + f"; largest relative B2 difference shooting vs transient: "
              f"{diff_s:.2e}", ""]
    paper = PRESETS["paper"]
    grid = np.linspace(1, 150, 31 if args.quick else 301)
    rows, ratio_b, diff_b, (t_tr, t_sh) = sweep_study(paper, grid, "paper")
    baseline = baseline_seconds()
    parts += [f"## Benchmark: {len(grid)}-point up+down sweep of the paper's screen", "",
              table(header, rows), "",
              "shooting against transient stepping (wall / CPU / periods): "
              + " / ".join(f"{r:.2f}x" for r in ratio_b) + "; largest relative B2 difference "
              + f"{diff_b:.2e}. Against the scipy baseline of the 301-point sweep ({baseline:.1f} s, read "
              f"from docs/generated/benchmark.csv): transient {baseline / t_tr:.1f}x, shooting "
              f"{baseline / t_sh:.1f}x" + (" (the quick grid has fewer points: not comparable)" if args.quick
                                              else "") + ".", ""]
    text = "\n".join(parts)
    print(text)
    (out / "mujoco_periodic.md").write_text(made_by + "\n\n" + text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
