"""``vffs simulate`` and ``vffs view``: one run at a fixed frequency, and the rerun viewer."""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from .params import ParamError
from .results import prepare_dir, prepare_file, write_atomic
from .sweep import check_time_marching_frequency

__all__ = ["register", "write_time_series"]

MAX_SIMULATE_STEPS = 5_000_000
"""Most steps ``vffs simulate`` takes (the series is kept in memory: ~40 bytes a step)."""

TIME_SERIES_COLUMNS = ("time_s", "x1_mm", "x2_mm", "panel_force_N", "exciter_force_N", "v1_mm_s", "v2_mm_s")


def write_time_series(series, path: str | Path) -> Path:
    """``time_s,x1_mm,x2_mm,panel_force_N,exciter_force_N,v1_mm_s,v2_mm_s,panel1_N,...``."""
    names = [series.screen.model.tendon(t).name for t in series.screen.panels]
    total = series.panel_forces.sum(axis=1) if series.panel_forces.size else np.zeros(len(series.time))

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow([*TIME_SERIES_COLUMNS, *(f"{n}_N" for n in names)])
            cols = np.column_stack([series.time, series.x1 * 1e3, series.x2 * 1e3, total, series.exciter_force,
                                    series.v1 * 1e3, series.v2 * 1e3, series.panel_forces])
            for row in cols:
                w.writerow([f"{v:.9g}" for v in row])

    return write_atomic(path, write)


def _plot_time_series(series, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    axes[0].plot(series.time, series.x1 * 1e3, label="$x_1$")
    axes[0].plot(series.time, series.x2 * 1e3, label="$x_2$")
    e = series.screen.params.panels.slack
    if series.screen.panels:
        for s in (e, -e):
            axes[0].axhline(s * 1e3, color="tab:purple", ls=":", lw=1)
    axes[0].set_ylabel("displacement [mm]")
    axes[0].legend(loc="upper right")
    total = series.panel_forces.sum(axis=1) if series.panel_forces.size else np.zeros(len(series.time))
    axes[1].plot(series.time, total, color="tab:red")
    axes[1].set_ylabel("panel force [N]")
    axes[2].plot(series.time, series.exciter_force, color="tab:purple")
    axes[2].set_ylabel("exciter force [N]")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(f"MuJoCo model at w = {series.omega:g} rad/s")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    finally:
        plt.close(fig)


def _cmd_simulate(args) -> int:
    from .cli import _params, _positive
    from .engine import EngineSettings, simulate

    params = _params(args)
    omega = _positive("--omega", "rad/s")(args.omega)
    duration = _positive("--duration", "s")(args.duration)
    check_time_marching_frequency(omega)
    if duration < 2 * math.pi / omega:
        raise ParamError(f"--duration {args.duration}: shorter than one period at w = {omega:g} rad/s "
                         f"({2 * math.pi / omega:.4g} s)")
    steps = math.ceil(duration * omega / (2 * math.pi)) * EngineSettings().steps_for(omega)
    if steps > MAX_SIMULATE_STEPS:
        raise ParamError(f"--duration {args.duration}: {steps:,} steps at w = {omega:g} rad/s, more than "
                         f"{MAX_SIMULATE_STEPS:,}; shorten it")
    if args.rrd:
        prepare_file(args.rrd, "--rrd")
    out = prepare_dir(args.out)
    series = simulate(params, omega, duration, from_rest=args.from_rest)
    written = [write_time_series(series, out / "simulation.csv"), _plot_time_series(series, out / "simulation.png")]
    if args.rrd:
        from .recording import log_simulation

        written.append(log_simulation(series, args.rrd))
    if not args.quiet:
        n = len(series.time) // 2
        print(f"w = {omega:g} rad/s: over the second half, x1 in [{series.x1[n:].min() * 1e3:.3f}, "
              f"{series.x1[n:].max() * 1e3:.3f}] mm, x2 in [{series.x2[n:].min() * 1e3:.3f}, "
              f"{series.x2[n:].max() * 1e3:.3f}] mm")
        for p in written:
            print(f"wrote {p}")
    return 0


def _cmd_view(args) -> int:
    path = Path(args.file)
    if not path.is_file():
        raise ParamError(f"recording '{path}' does not exist")
    exe = shutil.which("rerun")
    cmd = [exe, str(path)] if exe else [sys.executable, "-m", "rerun", str(path)]
    return subprocess.call(cmd)


def register(sub) -> None:
    """Add ``simulate`` and ``view`` to the ``vffs`` sub-commands."""
    from .cli import _add_params_options

    p = sub.add_parser(
        "simulate",
        help="run the MuJoCo model at one frequency: DIR/simulation.csv, DIR/simulation.png",
        description="Integrate the MuJoCo model at one excitation frequency and write the time series "
        "(time_s,x1_mm,x2_mm,panel_force_N,exciter_force_N,v1_mm_s,v2_mm_s, one column per panel).",
    )
    _add_params_options(p)
    p.add_argument("--omega", required=True, metavar="W", help="excitation frequency [rad/s]")
    p.add_argument("--duration", required=True, metavar="S", help="simulated time [s]")
    p.add_argument("--from-rest", action="store_true",
                   help="start from rest (default: from the steady state reached by a stepped point at W)")
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    p.add_argument("--rrd", metavar="FILE", help="also write a rerun recording")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("view", help="open a recording in the rerun viewer",
                       description="Open a .rrd recording written with --rrd in the rerun viewer.")
    p.add_argument("file", metavar="FILE.rrd")
    p.set_defaults(func=_cmd_view)
