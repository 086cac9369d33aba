"""Benchmark of the stepped-sine sweeps of the paper's screen (PRESETS["paper"], Table 2).

What it measures
----------------
(a) Wall time of the MuJoCo engine sweep (``engine_sweep``), up and down over
    ``np.linspace(1, 150, 301)`` rad/s at the default ``EngineSettings`` (the two directions run
    concurrently, one thread each), best of ``--repeat``; also the up sweep alone (one thread).
(b) The baseline a user would otherwise write: scipy ``solve_ivp`` (RK45, rtol 1e-6, atol 1e-6
    of the linear amplitude of each state component) of eq. (9)-(10), written here from the
    paper, run with the same steady-state contract (``SteadyState()``: period by period from
    the previous point's final state until the estimated remaining change of the per-period
    half peak-to-peak of x1 and x2 is below ``tol``, ``vffs_mj.marching.steady.is_converged``, the
    criterion the engine applies), a stepped sweep up then down, sequentially, in one thread. It is run on a
    subset of the grid (every 10th frequency: 31 points per direction). Each timed point is
    preceded by an untimed lead-in point at its neighbour on the full grid, so that it starts from
    a state one grid step away, as in the full sweep. The full-sweep time is extrapolated per
    direction as (time of the first point, which starts from rest) + (mean time of the other
    timed points) x (number of grid points - 1). The amplitudes of the timed points are checked
    against the engine's at the same frequencies.
(c) The speed-up of each method over the baseline.
(d) Simulated steps per wall second of the engine sweep (sum over points of
    ``Curve.periods x steps_for(omega)``) against the raw throughput of ``mujoco.rollout`` on the
    same compiled model: one long open-loop rollout (200,000 steps) on one thread, and two of
    them at once (two MjData, nbatch = 2) on two threads.
(e) The same for the Newmark-beta sweep (``newmark_sweep``, numpy, vectorised over frequencies);
    its steps are lane-steps (one frequency advanced by one step), counting the re-runs of its
    sweep rounds.
(f) Memory: the peak resident set size of ``vffs sweep`` (a fresh process per grid size, read
    with ``resource.getrusage(RUSAGE_CHILDREN)``), by method and number of frequencies, its own
    table; a process that only imports the package is the floor.

Run
---
    .venv/bin/python analysis/benchmark.py              # the full benchmark (about a minute)
    .venv/bin/python analysis/benchmark.py --quick      # reduced grid, one repetition (smoke test)
    .venv/bin/python analysis/benchmark.py --out DIR    # also write DIR/benchmark.md, .csv

All quantities are SI inside (rad/s, m, s); printed amplitudes are in mm.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout
from scipy.integrate import solve_ivp

from vffs_mj.mj import engine as engine_mod
from vffs_mj.marching import newmark as newmark_mod
from vffs_mj.files import write_data_atomic
from vffs_mj.provenance import command_line, provenance
from vffs_mj.mj.model import build
from vffs_mj.mj.engine import MujocoSettings as EngineSettings
from vffs_mj.mj.engine import Stepper
from vffs_mj.mj.engine import mujoco_sweep as engine_sweep
from vffs_mj.marching.newmark import NewmarkSettings, newmark_sweep
from vffs_mj.params import PRESETS, Params
from vffs_mj.marching.reference import eq9_rhs  # the independent eq. 9 right-hand side of the tests
from vffs_mj.marching.steady import SteadyState, half_peak_to_peak, is_converged

TABLE_HEADER = "| method | wall time [s] | points | steps | steps/s | speed-up vs baseline [x] |"
"""First line of the printed table (the smoke test looks for it)."""


# --------------------------------------------------------------------------------------------
# Timing helpers
# --------------------------------------------------------------------------------------------

def against_transient(new_curves, old_curves):
    """Each direction's largest relative B1/B2 difference of the newton sweep from the transient one
    (both converged; refined points, at 2N or 4N steps, left out) and its largest jump
    (direction, w before, w after, whether the transient sweep's is at the same place)."""
    rel, jumps = [], []
    for a, b in zip(new_curves, old_curves):
        ok = a.converged & b.converged & (a.accuracy != "refined")
        rel.append(float(np.max(np.maximum(np.abs(a.B1 - b.B1) / b.B1, np.abs(a.B2 - b.B2) / b.B2)[ok])))
        ja, jb = int(np.argmax(np.abs(np.diff(a.B2)))), int(np.argmax(np.abs(np.diff(b.B2))))
        jumps.append((a.direction, float(a.omega[ja]), float(a.omega[ja + 1]), ja == jb))
    return rel, jumps


def best_of(fn, repeat: int):
    """Call ``fn()`` ``repeat`` times; return (smallest wall time [s], all times, last result)."""
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), times, result


def curve_steps(curve, settings: EngineSettings) -> int:
    """Integration steps of one engine sweep direction: sum of periods x steps per period."""
    return int(sum(int(p) * settings.steps_for(float(w)) for p, w in zip(curve.periods, curve.omega)))


# --------------------------------------------------------------------------------------------
# (b) The scipy baseline, written from eq. (9)-(10) of the paper
# --------------------------------------------------------------------------------------------

def linear_scale(params: Params, omega: float) -> np.ndarray:
    """Amplitudes of (x1, x2, v1, v2) of eq. (9) without panels at ``omega`` [m, m/s].

    The steady harmonic solution of the linear system, from the complex 2x2 system
    (K - w^2 M + i w C) X = F; used only to scale the absolute tolerance of the baseline.
    """
    s = params.screen
    M, m = s.total_mass, s.floating_mass
    w = omega
    # Rows of eq. (9) with F_k = 0: M x1'' - m x2'' + c1x x1' + k1x x1 = F0 sin(wt),
    #                               m x1'' - m x2'' - c2x x2' - k2x x2 = 0.
    A = np.array([[-M * w * w + 1j * w * s.c1x + s.k1x, m * w * w],
                  [-m * w * w, m * w * w - 1j * w * s.c2x - s.k2x]])
    X = np.abs(np.linalg.solve(A, np.array([s.unbalance * w * w, 0.0])))
    return np.array([X[0], X[1], w * X[0], w * X[1]])


@dataclass
class BaselinePoint:
    """One steady point of the baseline: amplitudes [m], final state, periods, wall time [s]."""

    omega: float
    amplitude: np.ndarray
    state: np.ndarray
    periods: int
    converged: bool
    nfev: int
    wall: float


def baseline_point(params: Params, omega: float, y0, st: SteadyState, method: str = "RK45",
                   rtol: float = 1e-6, atol_scale: float = 1e-6, samples: int = 256) -> BaselinePoint:
    """Steady state at one frequency with ``solve_ivp``, one call per excitation period.

    Parameters
    ----------
    params : Params
    omega : float
        Excitation frequency [rad/s].
    y0 : array_like
        (x1, x2, v1, v2) at exciter phase 0 [m, m/s].
    st : SteadyState
        The contract: ``tol``, ``window``, ``min_periods``, ``max_periods``, ``measure_periods``.
    method, rtol
        Passed to ``solve_ivp``.
    atol_scale : float
        Absolute tolerance of each state component relative to its linear amplitude
        (:func:`linear_scale`): a fixed ``atol`` cannot serve both 1 rad/s (B2 ~ 1e-7 m) and the
        resonance (B2 ~ 4e-2 m).
    samples : int
        Output samples per period (``t_eval``) for the amplitudes.

    Returns
    -------
    BaselinePoint
        Amplitude = half peak-to-peak over the last ``measure_periods`` periods (parabola-refined
        extremes).
    """
    t0 = time.perf_counter()
    T = 2.0 * math.pi / omega
    rhs = eq9_rhs(params, omega)
    t_eval = T * np.arange(1, samples + 1) / samples
    atol = atol_scale * linear_scale(params, omega)
    y = np.asarray(y0, dtype=float)
    amps: list[np.ndarray] = []
    tail: list[np.ndarray] = []
    periods, nfev, converged = 0, 0, False
    while periods < st.max_periods:
        # The force is T-periodic, so every period can start at t = 0 (phase 0).
        sol = solve_ivp(rhs, (0.0, T), y, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at w = {omega} rad/s: {sol.message}")
        nfev += sol.nfev
        y = sol.y[:, -1]
        x = sol.y[:2]
        amps.append(0.5 * (x.max(axis=1) - x.min(axis=1)))
        tail = (tail + [x])[-st.measure_periods:]
        periods += 1
        # The engine's criterion (it bounds the distance to the steady state, not the last change).
        if is_converged(np.array(amps).T, st):
            converged = True
            break
    amp = half_peak_to_peak(np.concatenate(tail, axis=1))
    return BaselinePoint(omega=omega, amplitude=amp, state=y, periods=periods, converged=converged,
                         nfev=nfev, wall=time.perf_counter() - t0)


def baseline_sweep(params: Params, grid: np.ndarray, timed: np.ndarray, direction: str,
                   st: SteadyState, **kw) -> list[BaselinePoint]:
    """Stepped baseline sweep over the grid points ``timed`` (indices into the sorted ``grid``).

    Each timed point starts from the final state of an untimed lead-in point at its predecessor
    on the full grid (in sweep order), which itself starts from the previous timed point's final
    state; the first point of the direction starts from rest, as in the full sweep.
    """
    order = list(timed) if direction == "up" else list(timed[::-1])
    step = -1 if direction == "up" else 1
    state = np.zeros(4)
    out = []
    for k, i in enumerate(order):
        lead = i + step
        if k > 0 and 0 <= lead < len(grid):
            state = baseline_point(params, float(grid[lead]), state, st, **kw).state
        pt = baseline_point(params, float(grid[i]), state, st, **kw)
        state = pt.state
        out.append(pt)
    return out


def extrapolate(points: list[BaselinePoint], n_grid: int) -> float:
    """Wall time [s] of a full direction: first point (from rest) + mean of the rest x (n - 1)."""
    first = points[0].wall
    rest = [p.wall for p in points[1:]]
    return first + (float(np.mean(rest)) if rest else first) * (n_grid - 1)


# --------------------------------------------------------------------------------------------
# (d) Raw mujoco.rollout throughput and where the sweep's time goes
# --------------------------------------------------------------------------------------------

def raw_rollout(params: Params, settings: EngineSettings, nstep: int, nthread: int, repeat: int,
                omega: float = 100.0):
    """Best wall time [s] of ``nthread`` open-loop rollouts of ``nstep`` steps, run at once.

    The model is the engine's (``Stepper``: same integrator, sensors off), at the time step
    T/N of ``omega``, driven by the same mid-step sampled exciter control.
    """
    stepper = Stepper(build(params), settings)
    m = stepper.model
    n = settings.steps_for(omega)
    m.opt.timestep = 2.0 * math.pi / omega / n
    k = np.arange(nstep)
    ctrl = (omega * omega * np.sin(2.0 * math.pi * (k % n + 0.5) / n)).reshape(1, nstep, 1)
    control = np.repeat(ctrl, nthread, axis=0)
    init = np.zeros((nthread, stepper.nstate))
    out = np.empty((nthread, nstep, stepper.nstate))
    datas = [mujoco.MjData(m) for _ in range(nthread)]

    def run():
        rollout.rollout([m] * nthread, datas if nthread > 1 else datas[0], init, control, state=out,
                        nstep=nstep, skip_checks=True)

    best, times, _ = best_of(run, repeat)
    if not np.all(np.isfinite(out[:, -1])):
        raise RuntimeError("raw rollout diverged")
    return best, times


def rollout_share(params: Params, grid: np.ndarray, settings: EngineSettings) -> tuple[float, float]:
    """Run one instrumented two-direction sweep: (wall [s], summed time inside rollout [s]).

    ``engine.rollout.rollout`` is wrapped (for this run only) by a timer; the rest of the wall
    time of each thread is Python: control arrays, copies, convergence checks.
    """
    inside = [0.0]
    lock = threading.Lock()
    original = engine_mod.rollout.rollout

    def timed(*a, **kw):
        t0 = time.perf_counter()
        try:
            return original(*a, **kw)
        finally:
            dt = time.perf_counter() - t0
            with lock:
                inside[0] += dt

    engine_mod.rollout.rollout = timed
    try:
        t0 = time.perf_counter()
        engine_sweep(params, grid, settings=settings)
        wall = time.perf_counter() - t0
    finally:
        engine_mod.rollout.rollout = original
    return wall, inside[0]


class NewmarkCounter:
    """Context manager that counts the lane-steps that ``newmark.integrate`` executes."""

    def __enter__(self):
        self.steps = 0
        self._original = newmark_mod.integrate

        def counted(params, omega, state, n, periods):
            self.steps += len(np.atleast_1d(omega)) * int(n) * int(periods)
            return self._original(params, omega, state, n, periods)

        newmark_mod.integrate = counted
        return self

    def __exit__(self, *exc):
        newmark_mod.integrate = self._original
        return False


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------

def fmt_row(cells) -> str:
    return "| " + " | ".join(cells) + " |"


MEMORY_CASES = {
    # (method, --direction): grid sizes (the full run)
    ("analytic", "both"): (300, 5000, 10000, 100000),
    ("newmark", "up"): (300, 2000, 5000),
    ("mujoco", "up"): (300, 2000),
}


QUICK_MEMORY_CASES = {("analytic", "both"): (300,), ("newmark", "up"): (30,)}
"""--quick: two small runs, enough to exercise the table."""


def peak_rss_mb(args: list[str]) -> float:
    """Peak RSS [MB] of ``python -m vffs_mj.cli ARGS`` run in a fresh child process (alone)."""
    import subprocess

    code = ("import resource, subprocess, sys; "
            "r = subprocess.run([sys.executable, '-m', 'vffs_mj.cli', *sys.argv[1:]], capture_output=True); "
            "assert r.returncode == 0, r.stderr.decode()[-500:]; "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, check=True)
    return int(out.stdout.strip()) / 1024.0


def memory_table(quick: bool, workdir: Path) -> tuple[str, list[str]]:
    """(f): markdown table and CSV lines of the peak RSS by method and grid size."""
    floor = peak_rss_mb(["config"])
    lines = ["| method | direction | points | peak RSS [MB] | above the import floor [MB] | per point [kB] |",
             "|---|---|---:|---:|---:|---:|"]
    csv_lines = ["method,direction,points,peak_rss_mb"]
    cases = QUICK_MEMORY_CASES if quick else MEMORY_CASES
    for (method, direction), sizes in cases.items():
        for n in sizes:
            rss = peak_rss_mb(["sweep", "--method", method, "--direction", direction, "--omega", f"1:150:{n}",
                               "--out", str(workdir / f"mem_{method}_{n}"), "--quiet"])
            lines.append(fmt_row([method, direction, str(n), f"{rss:.0f}", f"{rss - floor:.0f}",
                                  f"{1024 * (rss - floor) / n:.1f}"]))
            csv_lines.append(f"{method},{direction},{n},{rss:.1f}")
    lines.append(f"\n(f) import floor (`vffs config`): {floor:.0f} MB; every row a fresh `vffs sweep` process "
                 "writing its usual files (csv, png).")
    return "\n".join(lines), csv_lines


def screens_side_by_side(quick: bool, repeat: int) -> tuple[str, list[str]]:
    """(g) The exact paths of both screen models, in this run: the continued exact curve from 1 to
    150 rad/s, a periodic sweep over 300 frequencies (orbits and every quantity column) and a design
    map in (slack, k2x) at 98.6 rad/s, serially. One code runs both (issue #32): the planar screen's
    12 states and 52 columns against the paper's 4 and 8."""
    from vffs_mj.exact.continuation import continue_frequency
    from vffs_mj.sizing.maps import design_map
    from vffs_mj.sweeps import sweep

    n_map = 6 if quick else 40
    n_sweep = 30 if quick else 300
    grid = np.linspace(1.0, 150.0, n_sweep)
    rows = []
    for name in ("paper", "paper-planar"):
        p = PRESETS[name]
        continue_frequency(p, 1.0, 150.0)  # warm: numba, the screen's caches
        t_curve, _, _ = best_of(lambda: continue_frequency(p, 1.0, 150.0), max(repeat, 3))
        t_sweep, _, _ = best_of(lambda: sweep(p, grid, method="periodic"), repeat)
        t_map, _, _ = best_of(lambda: design_map(p, 98.6, "panels.slack", np.linspace(0.0, 0.03, n_map), "screen.k2x",
                                                 np.linspace(2.0e6, 3.4e6, n_map), workers=0), 1)
        rows.append((name, t_curve, t_sweep, t_map))
    lines = [f"| screen | exact curve 1-150 rad/s [s] | periodic sweep, {n_sweep} frequencies [s] | "
             f"map {n_map} x {n_map} cells, serial [s] | map cells/s |", "|---|---:|---:|---:|---:|"]
    csv = ["screen,exact_curve_s,periodic_sweep_s,map_s,map_cells_per_s"]
    for name, tc, ts, tm in rows:
        lines.append(f"| {name} | {tc:.3f} | {ts:.3f} | {tm:.2f} | {n_map * n_map / tm:.0f} |")
        csv.append(f"{name},{tc:.6g},{ts:.6g},{tm:.6g},{n_map * n_map / tm:.6g}")
    (_, c0, s0, m0), (_, c1, s1, m1) = rows
    lines += ["", f"The planar screen costs {c1 / c0:.1f}x the paper's on the exact curve, {s1 / s0:.1f}x on the "
              f"periodic sweep and {m1 / m0:.1f}x on the map, in the same run (the 200 x 200 map of the paper's "
              "screen on 2 workers: `analysis/design_benchmark.py`)."]
    return "\n".join(lines), csv


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description="Wall time and throughput of the engine sweep of the paper's screen against a "
                    "scipy solve_ivp baseline, raw mujoco.rollout and the Newmark-beta sweep.")
    ap.add_argument("--quick", action="store_true",
                    help="reduced grid (31 points, 5 baseline points, 50k raw steps, 1 repetition)")
    ap.add_argument("--out", type=Path, default=None, help="also write OUT/benchmark.md and .csv")
    ap.add_argument("--repeat", type=int, default=None, help="repetitions, best taken (default 3, quick 1)")
    args = ap.parse_args(argv)

    made_by = provenance(command_line())
    quick = args.quick
    repeat = args.repeat or (1 if quick else 3)
    n_grid = 31 if quick else 301
    n_base = 5 if quick else 31
    raw_steps = 50_000 if quick else 200_000
    params = PRESETS["paper"]
    grid = np.linspace(1.0, 150.0, n_grid)
    settings = EngineSettings()
    st = settings.steady
    nm_settings = NewmarkSettings()
    base_kw = dict(method="RK45", rtol=1e-6, atol_scale=1e-6, samples=256)

    print(f"# Benchmark: the paper's screen (PRESETS['paper']), {'QUICK ' if quick else ''}"
          f"grid np.linspace(1, 150, {n_grid}) rad/s, up and down")
    print(f"machine: {os.cpu_count()} logical CPUs, load average at start {os.getloadavg()[0]:.2f}; "
          f"timings are the best of {repeat}")
    print(f"engine settings: integrator={settings.integrator}, steps_per_period={settings.steps_per_period}, "
          f"dt_max={settings.dt_max:g} s")
    print(f"steady-state contract (SteadyState()): tol={st.tol:g} (estimated remaining relative change of the "
          f"per-period half peak-to-peak), window={st.window}, min_periods={st.min_periods}, "
          f"max_periods={st.max_periods}, measure_periods={st.measure_periods}")
    print(flush=True)

    # Warm-up (imports, first model compile, the exact kernel's first calls) outside the timings.
    engine_sweep(params, grid[:3], settings=settings)
    engine_sweep(params, grid[:3], settings=settings, steady="newton")

    # (a) engine sweep, both directions concurrently, and the up direction alone.
    t_eng, t_eng_all, curves = best_of(lambda: engine_sweep(params, grid, settings=settings), repeat)
    steps_dir = {c.direction: curve_steps(c, settings) for c in curves}
    eng_steps = sum(steps_dir.values())
    t_up, t_up_all, up_curves = best_of(
        lambda: engine_sweep(params, grid, directions=("up",), settings=settings), repeat)
    up_steps = curve_steps(up_curves[0], settings)
    all_conv = all(bool(np.all(c.converged)) for c in curves)
    # (a') the same sweep with steady="newton" (started from the exact orbits, vffs_mj.marching.warm),
    # held to the transient sweep's converged points and its jumps
    t_nw, t_nw_all, nw_curves = best_of(lambda: engine_sweep(params, grid, settings=settings, steady="newton"),
                                        repeat)
    nw_steps = sum(curve_steps(c, settings) for c in nw_curves)
    nw_rel, nw_jumps = against_transient(nw_curves, curves)
    nw_kinds = {k: sum(int(np.sum(c.steady == k)) for c in nw_curves) for k in ("newton", "shooting", "transient")}
    # the same for the strong case of Fig. 9 (e = 30 mm, k3 = 5e6 N/m: two folds, a jump each way)
    strong = params.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    t_st, _, st_curves = best_of(lambda: engine_sweep(strong, grid, settings=settings), repeat)
    t_stn, _, stn_curves = best_of(lambda: engine_sweep(strong, grid, settings=settings, steady="newton"), repeat)
    st_acc = {k: sum(int(np.sum(c.accuracy == k)) for c in stn_curves) for k in ("fine", "refined", "coarse")}
    st_rel, st_jumps = against_transient(stn_curves, st_curves)
    nw_acc = {k: sum(int(np.sum(c.accuracy == k)) for c in nw_curves) for k in ("fine", "refined", "coarse")}
    periods_dir = {c.direction: int(np.sum(c.periods)) for c in curves}

    # (e) Newmark sweep.
    def run_nm():
        with NewmarkCounter() as cnt:
            cs = newmark_sweep(params, grid, settings=nm_settings)
        return cs, cnt.steps

    t_nm, t_nm_all, (nm_curves, nm_exec_steps) = best_of(run_nm, repeat)
    nm_sweep_steps = int(sum(int(p) * nm_settings.steps_for(float(w))
                             for c in nm_curves for p, w in zip(c.periods, c.omega)))

    # (d) raw rollout throughput.
    t_raw1, t_raw1_all = raw_rollout(params, settings, raw_steps, 1, repeat)
    t_raw2, t_raw2_all = raw_rollout(params, settings, raw_steps, 2, repeat)
    raw1 = raw_steps / t_raw1
    raw2 = 2 * raw_steps / t_raw2
    # The same model without the 8 spatial panel tendons, to see what they cost per step.
    t_raw0, _ = raw_rollout(params.replace(**{"panels.count": 0}), settings, raw_steps, 1, repeat)

    # Where the sweep's time goes (one extra, instrumented run).
    wall_i, inside_i = rollout_share(params, grid, settings)

    # (b) baseline on a subset.
    timed = np.unique(np.round(np.linspace(0, n_grid - 1, n_base)).astype(int))
    t0 = time.perf_counter()
    base = {d: baseline_sweep(params, grid, timed, d, st, **base_kw) for d in ("up", "down")}
    base_wall_spent = time.perf_counter() - t0
    t_base = sum(extrapolate(base[d], n_grid) for d in ("up", "down"))
    base_conv = all(p.converged for d in base for p in base[d])

    # Agreement on the subset (same frequency, same direction).
    rel = {"B1": [], "B2": []}
    rel_omega = []
    period_pairs = []
    for c in curves:
        for p in base[c.direction]:
            j = int(np.argmin(np.abs(c.omega - p.omega)))
            rel["B1"].append(abs(c.B1[j] - p.amplitude[0]) / abs(p.amplitude[0]))
            rel["B2"].append(abs(c.B2[j] - p.amplitude[1]) / abs(p.amplitude[1]))
            rel_omega.append(p.omega)
            period_pairs.append((int(c.periods[j]), p.periods))
    worst = {k: float(np.max(v)) for k, v in rel.items()}
    worst_b2_omega = rel_omega[int(np.argmax(rel["B2"]))]
    all_base = [p for d in ("up", "down") for p in base[d]]
    base_steps_note = int(np.mean([p.nfev / p.periods for p in all_base]))

    # ---- table
    rows = [
        ("engine sweep, MuJoCo rk4 (up and down at once, 2 threads)", t_eng, 2 * n_grid, eng_steps, eng_steps / t_eng,
         t_base / t_eng),
        ("engine sweep, up only (1 thread)", t_up, n_grid, up_steps, up_steps / t_up, 0.5 * t_base / t_up),
        ("engine sweep, `--steady newton` (from the exact orbits, up and down)", t_nw, 2 * n_grid, nw_steps,
         nw_steps / t_nw, t_base / t_nw),
        ("Newmark-beta sweep, numpy (up, down)", t_nm, 2 * n_grid, nm_exec_steps, nm_exec_steps / t_nm,
         t_base / t_nm),
        ("baseline scipy solve_ivp RK45, sequential (extrapolated)", t_base, 2 * n_grid, None, None, 1.0),
        (f"raw mujoco.rollout, 1 thread ({raw_steps} steps)", t_raw1, None, raw_steps, raw1, None),
        (f"raw mujoco.rollout, 2 threads (2 x {raw_steps} steps)", t_raw2, None, 2 * raw_steps, raw2, None),
    ]
    lines = [TABLE_HEADER, "|---|---:|---:|---:|---:|---:|"]
    csv_lines = ["method,wall_s,points,steps,steps_per_s,speedup_vs_baseline"]
    for name, wall, pts, steps, sps, ratio in rows:
        lines.append(fmt_row([
            name, f"{wall:.3f}", "-" if pts is None else str(pts), "-" if steps is None else f"{steps:,}",
            "-" if sps is None else f"{sps:,.0f}", "-" if ratio is None else f"{ratio:.1f}"]))
        csv_lines.append(",".join([
            f'"{name}"', f"{wall:.6g}", "" if pts is None else str(pts), "" if steps is None else str(steps),
            "" if sps is None else f"{sps:.6g}", "" if ratio is None else f"{ratio:.6g}"]))
    table = "\n".join(lines)

    def times(ts):
        return ", ".join(f"{t:.3f}" for t in ts)

    notes = [
        "## Sub-numbers",
        "",
        f"- (a) engine sweep wall times [s]: {times(t_eng_all)} (best {t_eng:.3f}); up only: {times(t_up_all)}; "
        f"all points converged: {all_conv}; periods up/down: {periods_dir.get('up')}/{periods_dir.get('down')}; "
        f"steps up/down: {steps_dir.get('up'):,}/{steps_dir.get('down'):,}",
        f"- (b) baseline: solve_ivp {base_kw['method']} rtol={base_kw['rtol']:g}, atol={base_kw['atol_scale']:g} x the linear "
        f"amplitude of each state component, one call "
        f"per period, {base_kw['samples']} output samples a period, same contract (tol={st.tol:g}, window={st.window}); "
        f"{len(timed)} timed points per direction (grid indices {timed[0]}..{timed[-1]}, each after an untimed "
        f"lead-in at its grid neighbour); all converged: {base_conv}; mean {base_steps_note} right-hand-side "
        f"evaluations per period",
        f"- (b) baseline per timed point: mean {1e3 * np.mean([p.wall for p in all_base]):.1f} ms, first point "
        f"(from rest) up {1e3 * base['up'][0].wall:.1f} ms / down {1e3 * base['down'][0].wall:.1f} ms; "
        f"extrapolated to {n_grid} points x 2 directions = first + mean(others) x {n_grid - 1}, per direction: "
        f"{t_base:.2f} s (wall actually spent on the subset incl. lead-ins: {base_wall_spent:.2f} s, run once)",
        f"- (b) agreement baseline vs engine on the timed points: max relative difference B1 "
        f"{worst['B1']:.2e}, B2 {worst['B2']:.2e} (worst B2 at {worst_b2_omega:.2f} "
        f"rad/s); periods to converge engine/baseline, mean: "
        f"{np.mean([a for a, _ in period_pairs]):.1f}/{np.mean([b for _, b in period_pairs]):.1f}",
        f"- (a') --steady newton [s]: {times(t_nw_all)} (best {t_nw:.3f}); points by how they were reached: "
        f"{nw_kinds}; accuracy checks {nw_acc}; largest relative difference of B1, B2 from the transient sweep's "
        f"converged points (refined ones left out): up {nw_rel[0]:.2e}, down {nw_rel[-1]:.2e}; largest jump "
        + "; ".join(f"{d} {w0:.2f} -> {w1:.2f} rad/s ({'the same' if same else 'NOT the same'} as the transient sweep's)"
                    for d, w0, w1, same in nw_jumps),
        f"- (a') strong case (e = 30 mm, k3 = 5e6 N/m), the same grid: transient {t_st:.3f} s, --steady newton "
        f"{t_stn:.3f} s ({t_st / t_stn:.1f}x; against the paper's screen's baseline {t_base / t_stn:.1f}x); accuracy "
        f"checks {st_acc}; largest relative difference from the transient sweep's converged points (the refined ones "
        f"left out): up {st_rel[0]:.2e}, down {st_rel[-1]:.2e}; "
        "jumps " + "; ".join(f"{d} {w0:.2f} -> {w1:.2f} rad/s ({'the same' if same else 'NOT the same'})"
                              for d, w0, w1, same in st_jumps),
        f"- (c) speed-up of the engine sweep over the baseline: {t_base / t_eng:.1f}x "
        f"(Newmark-beta: {t_base / t_nm:.1f}x)",
        f"- (d) raw rollout [s]: 1 thread {times(t_raw1_all)}, 2 threads {times(t_raw2_all)}; "
        f"{1e6 / raw1:.2f} us per {settings.integrator} step on one thread; two threads give "
        f"{raw2 / raw1:.2f}x one thread; without panels (count=0, no tendons) {1e6 * t_raw0 / raw_steps:.2f} us "
        f"per step, so the 8 spatial tendons take {100 * (1 - t_raw0 / t_raw1):.0f} % of a step",
        f"- (d) engine sweep throughput: {eng_steps / t_eng:,.0f} steps/s = {100 * eng_steps / t_eng / raw2:.0f} % "
        f"of raw 2-thread rollout; up only {up_steps / t_up:,.0f} steps/s = {100 * up_steps / t_up / raw1:.0f} % "
        f"of raw 1-thread rollout",
        f"- (d) instrumented sweep (one extra run, {wall_i:.3f} s wall): time inside mujoco.rollout summed over "
        f"both threads {inside_i:.3f} s = {100 * inside_i / (2 * wall_i):.0f} % of 2 x wall; the rest is Python "
        f"(control arrays, copies, convergence checks) and the imbalance of the two directions",
        f"- (e) Newmark-beta [s]: {times(t_nm_all)}; steps per period N={nm_settings.steps_per_period}, "
        f"dt_max={nm_settings.dt_max:g} s; lane-steps executed {nm_exec_steps:,} (of which the final sweep points "
        f"{nm_sweep_steps:,}; the rest are re-runs of its sweep rounds)",
    ]
    notes.append(f"- load average at the end: {os.getloadavg()[0]:.2f} (other processes on the 2 cores "
                 "inflate the 2-thread numbers)")
    import tempfile

    screens_table, screens_csv = screens_side_by_side(quick, repeat)
    with tempfile.TemporaryDirectory() as tmp:
        mem_table, mem_csv = memory_table(quick, Path(tmp))
    text = "\n".join([table, "", *notes, "", "## Both screens, one code", "", screens_table, "", "## Memory", "",
                      mem_table])
    print(text, flush=True)
    if args.out is not None:
        write_data_atomic(args.out / "benchmark.md", "# Benchmark\n\n" + made_by + "\n\n" + text + "\n")
        write_data_atomic(args.out / "benchmark.csv", "\n".join(csv_lines) + "\n")
        write_data_atomic(args.out / "memory.csv", "\n".join(mem_csv) + "\n")
        write_data_atomic(args.out / "screens.csv", "\n".join(screens_csv) + "\n")
        print(f"\nwrote {args.out / 'benchmark.md'}, {args.out / 'benchmark.csv'} and {args.out / 'memory.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
