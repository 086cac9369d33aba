"""Convergence study that chooses the engine's integrator and time step (and Newmark-beta's).

What it measures
----------------
Each point is one frequency integrated from rest to a tight steady state
(``SteadyState(tol=1e-7, max_periods=2000)``) with the engine's ``Stepper`` (MuJoCo, time step
T/N) or with ``newmark_steady``, then compared with an exact or independent answer:

(i)   linear case (``panels.count = 0``): the largest relative error of the first harmonics
      B1_h1, B2_h1 and of the half peak-to-peak amplitudes B1, B2 against eq. (13)
      (``analytic.linear_response``, exact there);
(ii)  paper case (8 panels, e = 6 mm): the largest relative difference of B1, B2, B1_h1, B2_h1
      against a reference integration written in this script (scipy DOP853, rtol 1e-11, its own
      steady-state test at 1e-10; checked against eq. (13) in the linear case);
(iii) cost: wall time per point (best of ``--repeat``) and per simulated period.

Engine grid: rk4 with N in {16, 32, 64, 128}, euler and implicitfast with N in {64, 256, 1024},
at 40, 70, 90, 105, 120, 140 rad/s (linear) and 70, 100, 113, 140 rad/s (paper), with
dt_max = 1 s so that the step is T/N exactly. A dt_max study at 2, 5, 10, 20 rad/s for rk4, N = 64,
dt_max in {1e-3, 2e-3, 4e-3, 8e-3} s (and 1.6e-2 s as a probe of the stability limit). Newmark-beta
with N in {64, 128, 256, 512} (dt_max 0.02 s) on the same frequencies. The printed conclusion picks
the cheapest setting (wall time per period) whose error is below 1e-3 in both cases.

Run
---
    .venv/bin/python analysis/convergence.py            # full study (about a minute on 2 cores)
    .venv/bin/python analysis/convergence.py --quick    # reduced grid (smoke test)
    .venv/bin/python analysis/convergence.py --out DIR  # also write DIR/convergence.md

All quantities are SI inside (rad/s, m, s).
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from vffs_mj.analytic import linear_response
from vffs_mj.errors import SimulationError
from vffs_mj.files import write_data_atomic
from vffs_mj.provenance import command_line, provenance
from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoSettings as EngineSettings
from vffs_mj.mj.engine import Stepper
from vffs_mj.mj.engine import mujoco_sweep as engine_sweep
from vffs_mj.marching.newmark import NewmarkSettings, newmark_steady, newmark_sweep
from vffs_mj.params import PRESETS, Params
from vffs_mj.marching.reference import eq9_rhs  # the independent eq. 9 right-hand side of the tests
from vffs_mj.marching.steady import SteadyState

ACCURACY = 1e-3
"""The accuracy a setting must meet (relative, every amplitude, both cases)."""

TIGHT = SteadyState(tol=1e-7, max_periods=2000)
"""The steady-state test of the study: tight, so that the discretisation error dominates."""

DEFAULT_ENGINE = (EngineSettings().integrator, EngineSettings().steps_per_period, EngineSettings().dt_max)
"""The library's defaults, which the study judges."""
DEFAULT_NEWMARK = (NewmarkSettings().steps_per_period, NewmarkSettings().dt_max)


@dataclass(frozen=True)
class Grid:
    """Frequencies [rad/s] and settings of one run of the study."""

    linear_omega: tuple
    paper_omega: tuple
    engine: tuple  # (integrator, N) pairs
    low_omega: tuple
    dt_max: tuple
    newmark: tuple
    ref_tol: float
    ref_rtol: float
    band: tuple = (100.0, 125.0, 51)  # resonance band of the sweep study: (from, to, points) [rad/s]
    band_n: tuple = (32, 48, 64, 128)  # rk4 steps per period tried there


FULL = Grid(
    linear_omega=(40.0, 70.0, 90.0, 105.0, 120.0, 140.0),
    paper_omega=(70.0, 100.0, 113.0, 140.0),
    engine=tuple([("rk4", n) for n in (16, 32, 48, 64, 128)]
                 + [("euler", n) for n in (64, 256, 1024)]
                 + [("implicitfast", n) for n in (64, 256, 1024)]),
    low_omega=(2.0, 5.0, 10.0, 20.0),
    dt_max=(1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2),
    newmark=(64, 128, 256, 512),
    ref_tol=1e-10,
    ref_rtol=1e-11,
)
QUICK = Grid(
    linear_omega=(70.0, 120.0),
    paper_omega=(113.0,),
    engine=(("rk4", 32), ("rk4", 64), ("euler", 256), ("implicitfast", 256)),
    low_omega=(5.0, 20.0),
    dt_max=(4e-3, 8e-3),
    newmark=(128, 256),
    ref_tol=1e-8,
    band=(105.0, 120.0, 11),
    band_n=(32, 64),
    ref_rtol=1e-9,
)


# --------------------------------------------------------------------------------------------
# The independent reference: eq. (9)-(10) with scipy DOP853, from rest, to a tight steady state
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Amplitudes:
    """Half peak-to-peak (B1, B2) and first-harmonic (B1_h1, B2_h1) amplitudes [m]."""

    B1: float
    B2: float
    B1_h1: float
    B2_h1: float

    def rel_error(self, ref: "Amplitudes", which=("B1", "B2", "B1_h1", "B2_h1")) -> float:
        """Largest relative difference to ``ref`` over the named amplitudes."""
        return max(abs(getattr(self, k) - getattr(ref, k)) / abs(getattr(ref, k)) for k in which)


def reference(params: Params, omega: float, tol: float = 1e-10, rtol: float = 1e-11,
              samples: int = 2048, max_periods: int = 4000) -> Amplitudes:
    """Steady amplitudes at ``omega`` [rad/s] from rest, by scipy DOP853 one period at a time.

    The point is steady once the per-period half peak-to-peak of x1 and x2 (``samples`` per
    period from the dense output) changes by less than ``tol`` for 3 periods in a row. The last
    period is then measured: half peak-to-peak from ``samples`` points refined by the exact
    extremes of the interpolant near the sampled ones, and the first harmonic by the rectangle
    rule (spectrally accurate for a periodic signal).
    """
    T = 2.0 * math.pi / omega
    rhs = eq9_rhs(params, omega)
    t = T * np.arange(samples) / samples
    y = np.zeros(4)
    hist = []
    for _ in range(max_periods):
        sol = solve_ivp(rhs, (0.0, T), y, method="DOP853", rtol=rtol, atol=rtol * 1e-4 * _scale(params, omega),
                        dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference failed at w = {omega}: {sol.message}")
        y = sol.y[:, -1]
        x = sol.sol(t)[:2]
        hist.append(0.5 * (x.max(axis=1) - x.min(axis=1)))
        if len(hist) >= 6:
            last = np.array(hist[-4:])
            if np.all(np.abs(np.diff(last, axis=0)) < tol * np.abs(last[1:])):
                break
    else:
        raise RuntimeError(f"reference not steady at w = {omega} after {max_periods} periods")
    amp = []
    for row in range(2):
        ext = []
        for sign in (1.0, -1.0):
            i = int(np.argmax(sign * x[row]))
            # golden-section search of the interpolant around the sampled extreme
            a, b = t[i] - T / samples, t[i] + T / samples
            g = (math.sqrt(5) - 1) / 2
            for _ in range(60):
                c1, c2 = b - g * (b - a), a + g * (b - a)
                if sign * sol.sol(c1)[row] > sign * sol.sol(c2)[row]:
                    b = c2
                else:
                    a = c1
            ext.append(sol.sol(0.5 * (a + b))[row])
        amp.append(0.5 * abs(ext[0] - ext[1]))
    phase = omega * t
    h1 = [2.0 * math.hypot(np.mean(x[r] * np.sin(phase)), np.mean(x[r] * np.cos(phase))) for r in range(2)]
    return Amplitudes(B1=amp[0], B2=amp[1], B1_h1=h1[0], B2_h1=h1[1])


def _scale(params: Params, omega: float) -> np.ndarray:
    """Amplitudes of (x1, x2, v1, v2) of the linear system (no panels) [m, m/s], for atol."""
    r = linear_response(omega, params.replace(**{"panels.count": 0}))
    B1, B2 = float(r.B1), float(r.B2)
    return np.array([B1, B2, omega * B1, omega * B2])


def exact_linear(params: Params, omega: float) -> Amplitudes:
    """Eq. (13): the exact steady amplitudes of the linear case (count = 0) [m]."""
    r = linear_response(omega, params)
    return Amplitudes(B1=float(r.B1), B2=float(r.B2), B1_h1=float(r.B1), B2_h1=float(r.B2))


# --------------------------------------------------------------------------------------------
# The methods under test
# --------------------------------------------------------------------------------------------

@dataclass
class Run:
    """One setting at one frequency: amplitudes, periods, steps and wall time [s]."""

    amps: Amplitudes | None
    periods: int
    steps: int
    wall: float
    converged: bool
    error: str = ""


def engine_point(params: Params, omega: float, integrator: str, n: int, dt_max: float,
                 repeat: int) -> Run:
    """Engine steady state at ``omega`` from rest (Stepper.steady_point), best of ``repeat``."""
    settings = EngineSettings(integrator=integrator, steps_per_period=n, dt_max=dt_max, steady=TIGHT)
    stepper = Stepper(build(params), settings)
    best, res = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            res, _ = stepper.steady_point(stepper.rest_state(), omega)
        except SimulationError as exc:
            return Run(None, 0, 0, math.nan, False, error=str(exc).split(":")[0])
        best = min(best, time.perf_counter() - t0)
    a = Amplitudes(B1=res.amplitude[0], B2=res.amplitude[1], B1_h1=res.h1[0], B2_h1=res.h1[1])
    return Run(a, res.periods, res.steps, best, res.converged)


def newmark_points(params: Params, omega, n: int, dt_max: float, repeat: int) -> list[Run]:
    """Newmark-beta steady states at every ``omega`` from rest (vectorised), best of ``repeat``.

    The wall time of the vectorised call is shared equally among the points.
    """
    settings = NewmarkSettings(steps_per_period=n, dt_max=dt_max, steady=TIGHT)
    omega = np.asarray(omega, dtype=float)
    best, res = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res, _ = newmark_steady(params, omega, None, settings)
        best = min(best, time.perf_counter() - t0)
    return [Run(Amplitudes(B1=r.amplitude[0], B2=r.amplitude[1], B1_h1=r.h1[0], B2_h1=r.h1[1]),
                r.periods, r.steps, best / len(omega), r.converged) for r in res]


# --------------------------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------------------------

@dataclass
class Row:
    """One setting summarised over the test frequencies."""

    label: str
    lin_err: float
    paper_err: float
    wall_point: float  # mean wall time per point [s] (linear case)
    wall_period: float  # mean wall time per simulated period [s] (linear case)
    steps_point: float
    all_converged: bool
    note: str = ""

    @property
    def err(self) -> float:
        return max(self.lin_err, self.paper_err)


def summarise(label: str, lin_runs, lin_refs, pap_runs, pap_refs) -> Row:
    """Errors and costs of one setting; a diverged run makes the error infinite."""
    bad = [r.error for r in lin_runs + pap_runs if r.amps is None]
    if bad:
        return Row(label, math.inf, math.inf, math.nan, math.nan, math.nan, False, note=bad[0])
    lin = max(r.amps.rel_error(ref) for r, ref in zip(lin_runs, lin_refs))
    pap = max((r.amps.rel_error(ref) for r, ref in zip(pap_runs, pap_refs)), default=math.nan)
    walls = [r.wall for r in lin_runs]
    per = [r.wall / r.periods for r in lin_runs]
    conv = all(r.converged for r in lin_runs + pap_runs)
    return Row(label, lin, pap, float(np.mean(walls)), float(np.mean(per)),
               float(np.mean([r.steps for r in lin_runs])), conv)


def table(rows: list[Row], first_col: str) -> str:
    head = (f"| {first_col} | max rel. error, linear vs eq. (13) | max rel. error, paper vs reference "
            "| wall per point [ms] | wall per period [ms] | steps per point | converged | note |")
    out = [head, "|---|---:|---:|---:|---:|---:|:---:|---|"]
    for r in rows:
        def e(v):
            return "diverged" if math.isinf(v) else ("-" if math.isnan(v) else f"{v:.2e}")

        def f(v, k=2):
            return "-" if math.isnan(v) else f"{v:.{k}f}"

        out.append(f"| {r.label} | {e(r.lin_err)} | {e(r.paper_err)} | {f(1e3 * r.wall_point)} | "
                   f"{f(1e3 * r.wall_period, 3)} | {f(r.steps_point, 0)} | {'yes' if r.all_converged else 'NO'} "
                   f"| {r.note} |")
    return "\n".join(out)


def cheapest(rows: list[Row]):
    """The row with the smallest wall time per period among those within ``ACCURACY``."""
    ok = [r for r in rows if r.err <= ACCURACY and r.all_converged]
    return min(ok, key=lambda r: r.wall_period) if ok else None


def _relmax(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description="Convergence of the engine (MuJoCo integrator, steps per period, dt_max) and of "
                    "Newmark-beta against eq. (13) and an independent scipy reference.")
    ap.add_argument("--quick", action="store_true", help="reduced grid and looser reference (smoke test)")
    ap.add_argument("--out", type=Path, default=None, help="also write OUT/convergence.md")
    ap.add_argument("--repeat", type=int, default=None, help="timing repetitions, best taken (default 3, quick 1)")
    args = ap.parse_args(argv)
    made_by = provenance(command_line())
    g = QUICK if args.quick else FULL
    repeat = args.repeat or (1 if args.quick else 3)
    t_start = time.perf_counter()

    paper = PRESETS["paper"]
    linear = paper.replace(**{"panels.count": 0})
    lin_refs = [exact_linear(linear, w) for w in g.linear_omega]

    out: list[str] = []

    def emit(line: str = "") -> None:
        print(line, flush=True)
        out.append(line)

    emit(f"# Convergence study{' (QUICK grid)' if args.quick else ''}")
    emit()
    emit(f"Steady state: SteadyState(tol={TIGHT.tol:g}, window={TIGHT.window}, max_periods={TIGHT.max_periods}), "
         f"every point from rest; timings best of {repeat}. Accuracy target: {ACCURACY:g} (relative, "
         "every amplitude). Errors: linear case (count=0) max over B1, B2 (half peak-to-peak) and B1_h1, "
         f"B2_h1 against eq. (13) at w = {', '.join(f'{w:g}' for w in g.linear_omega)} rad/s; paper case "
         f"(count=8) max over the same four against the DOP853 reference at w = "
         f"{', '.join(f'{w:g}' for w in g.paper_omega)} rad/s. Costs are the means over the linear points.")
    emit()

    # The reference: its own accuracy first (linear case against eq. 13), then the paper case.
    t0 = time.perf_counter()
    ref_check = max(reference(linear, w, g.ref_tol, g.ref_rtol).rel_error(exact_linear(linear, w))
                    for w in g.paper_omega)
    pap_refs = [reference(paper, w, g.ref_tol, g.ref_rtol) for w in g.paper_omega]
    emit(f"Reference (scipy DOP853, rtol={g.ref_rtol:g}, steady tol={g.ref_tol:g}): max rel. error against "
         f"eq. (13) in the linear case {ref_check:.1e}; {time.perf_counter() - t0:.1f} s for "
         f"{2 * len(g.paper_omega)} points.")
    emit("Paper-case reference amplitudes [mm]: " + "; ".join(
        f"w={w:g}: B1={1e3 * r.B1:.4f}, B2={1e3 * r.B2:.4f}" for w, r in zip(g.paper_omega, pap_refs)))
    emit()

    # (i)-(iii) engine integrators and N.
    rows = []
    for integ, n in g.engine:
        lin = [engine_point(linear, w, integ, n, 1.0, repeat) for w in g.linear_omega]
        pap = [engine_point(paper, w, integ, n, 1.0, repeat) for w in g.paper_omega]
        rows.append(summarise(f"{integ}, N={n}", lin, lin_refs, pap, pap_refs))
    emit("## Engine: integrator and steps per period N (dt_max = 1 s: the step is T/N)")
    emit()
    emit(table(rows, "integrator, N"))
    emit()

    # dt_max at low frequencies, rk4 N=64.
    low_lin_refs = [exact_linear(linear, w) for w in g.low_omega]
    low_pap_refs = [reference(paper, w, g.ref_tol, g.ref_rtol) for w in g.low_omega]
    dt_rows = []
    for dt_max in g.dt_max:
        lin = [engine_point(linear, w, "rk4", 64, dt_max, repeat) for w in g.low_omega]
        pap = [engine_point(paper, w, "rk4", 64, dt_max, repeat) for w in g.low_omega]
        row = summarise(f"{dt_max:g}", lin, low_lin_refs, pap, low_pap_refs)
        if not row.note:
            row.note = "N = " + ", ".join(str(EngineSettings(steps_per_period=64, dt_max=dt_max).steps_for(w))
                                           for w in g.low_omega)
        dt_rows.append(row)
    emit(f"## Engine: dt_max at low frequencies (rk4, N=64, w = {', '.join(f'{w:g}' for w in g.low_omega)} "
         "rad/s; note: steps per period at each w)")
    emit()
    emit(table(dt_rows, "dt_max [s]"))
    emit()

    # Newmark-beta.
    nm_rows = []
    for n in g.newmark:
        lin = newmark_points(linear, g.linear_omega, n, DEFAULT_NEWMARK[1], repeat)
        pap = newmark_points(paper, g.paper_omega, n, DEFAULT_NEWMARK[1], repeat)
        nm_rows.append(summarise(f"N={n}", lin, lin_refs, pap, pap_refs))
    emit(f"## Newmark-beta (average acceleration): steps per period N (dt_max = {DEFAULT_NEWMARK[1]:g} s; "
         "wall time of the vectorised call shared among its points)")
    emit()
    emit(table(nm_rows, "Newmark, N"))
    emit()

    # Near the resonance, sweeps: the panels' kink falls anywhere inside a step, so the error varies
    # from one frequency to the next; a few frequencies (above) can miss its worst case.
    lo, hi, npts = g.band
    band = np.linspace(lo, hi, npts)
    t0 = time.perf_counter()
    ref_band = newmark_sweep(paper, band, ("up",), settings=NewmarkSettings(steps_per_period=1024))[0]
    chk_band = newmark_sweep(paper, band, ("up",), settings=NewmarkSettings(steps_per_period=512))[0]
    ref_err = max(_relmax(chk_band.B1, ref_band.B1), _relmax(chk_band.B2, ref_band.B2))
    emit(f"## Engine near the second resonance: stepped up-sweep over {lo:g}-{hi:g} rad/s ({npts} points), "
         "paper's screen")
    emit()
    emit(f"Reference: the Newmark-beta up-sweep at N=1024 (its distance to N=512: {ref_err:.1e}; "
         f"{time.perf_counter() - t0:.1f} s). Steady tolerance: the default, {SteadyState().tol:g}.")
    emit()
    emit("| rk4, N | max rel. error B1 | max rel. error B2 | at w [rad/s] |")
    emit("|---|---:|---:|---:|")
    band_rows = {}
    for n in g.band_n:
        c = engine_sweep(paper, band, ("up",), settings=EngineSettings(steps_per_period=n, dt_max=1.0))[0]
        e1, e2 = np.abs(c.B1 / ref_band.B1 - 1), np.abs(c.B2 / ref_band.B2 - 1)
        band_rows[n] = max(e1.max(), e2.max())
        emit(f"| {n} | {e1.max():.2e} | {e2.max():.2e} | {band[int(np.argmax(np.maximum(e1, e2)))]:.2f} |")
    emit()

    # A setting's error is the worst of every test it took part in, the resonance band included.
    for r in rows:
        integ, _, n = r.label.partition(", N=")
        if integ == "rk4" and int(n) in band_rows:
            r.paper_err = max(r.paper_err, band_rows[int(n)])

    # Conclusion.
    emit("## Conclusion")
    emit()
    best = cheapest(rows)
    d_integ, d_n, d_dt = DEFAULT_ENGINE
    default_row = next((r for r in rows if r.label == f"{d_integ}, N={d_n}"), None)
    if best is None:
        emit(f"- engine: no tested setting meets {ACCURACY:g}.")
    else:
        emit(f"- engine: the cheapest setting within {ACCURACY:g} is {best.label} (error {best.err:.2e}, "
             f"{1e3 * best.wall_period:.3f} ms per period).")
    if default_row is not None:
        verdict = "supported" if best is not None and best.label == default_row.label else (
            "meets the target but is not the cheapest" if default_row.err <= ACCURACY else "NOT within the target")
        emit(f"- engine default {d_integ}, N={d_n}: error {default_row.err:.2e}, "
             f"{1e3 * default_row.wall_period:.3f} ms per period -> {verdict}.")
    else:
        emit(f"- engine default {d_integ}, N={d_n}: not in this (quick) grid.")
    for n, err in band_rows.items():
        emit(f"- resonance band sweep, rk4 N={n}: largest error {err:.2e} -> "
             + ("within" if err <= ACCURACY else "NOT within") + f" {ACCURACY:g}.")
    ok_dt = [r for r in dt_rows if r.err <= ACCURACY and r.all_converged]
    if ok_dt:
        largest = max(ok_dt, key=lambda r: float(r.label))
        emit(f"- dt_max: the largest value within {ACCURACY:g} at low frequencies is {largest.label} s "
             f"(error {largest.err:.2e}); default {d_dt:g} s: " + next(
                 (f"error {r.err:.2e}" for r in dt_rows if math.isclose(float(r.label), d_dt)), "not tested") + ".")
    else:
        emit(f"- dt_max: no tested value meets {ACCURACY:g}.")
    nm_best = cheapest(nm_rows)
    nm_default = next((r for r in nm_rows if r.label == f"N={DEFAULT_NEWMARK[0]}"), None)
    if nm_best is None:
        emit(f"- Newmark-beta: no tested N meets {ACCURACY:g}.")
    else:
        emit(f"- Newmark-beta: the smallest N within {ACCURACY:g} is {nm_best.label} (error {nm_best.err:.2e}).")
    if nm_default is not None:
        emit(f"- Newmark-beta default N={DEFAULT_NEWMARK[0]}: error {nm_default.err:.2e} -> "
             + ("supported." if nm_best is not None and nm_best.label == nm_default.label else
                ("meets the target, but a smaller N does too." if nm_default.err <= ACCURACY else
                 "NOT within the target.")))
    emit()
    emit(f"Total run time {time.perf_counter() - t_start:.1f} s.")
    if args.out is not None:
        write_data_atomic(args.out / "convergence.md", made_by + "\n\n" + "\n".join(out) + "\n")
        print(f"wrote {args.out / 'convergence.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
