"""Frequency sweeps: run the requested methods over a grid and write the table and the plot."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .analytic import amplitude_curve
from .params import ParamError, Params
from .results import Curve, SweepResult

__all__ = ["METHODS", "comparison_of", "MIN_TIME_MARCHING_OMEGA", "check_time_marching_frequency", "run", "analytic_curve",
           "write_outputs", "summary_lines"]

METHODS = ("analytic", "mujoco", "newmark")


MIN_TIME_MARCHING_OMEGA = 0.5
"""Lowest frequency the time-marching methods accept [rad/s]: a period there is 12.6 s, 3000
engine steps, and a stepped point needs at least six of them."""


def check_time_marching_frequency(omega_min: float) -> None:
    """Raise :class:`ParamError` for a frequency too low to march through whole periods."""
    if omega_min < MIN_TIME_MARCHING_OMEGA:
        raise ParamError(
            f"omega = {omega_min:g} rad/s: time marching needs omega >= {MIN_TIME_MARCHING_OMEGA:g} rad/s "
            "(the analytic method takes any omega > 0)"
        )


def analytic_curve(params: Params, omega) -> Curve:
    """The equivalent-linearization curve over [min(omega), max(omega)], every branch.

    Every solution at each grid frequency is included, plus the points of the B2-prescribed
    solve (eq. 19) that resolve the peak and the turning points; rows follow the curve.
    """
    omega = np.asarray(omega, dtype=float)
    curve = amplitude_curve(params, extra_omega=omega)
    return curve.in_range(float(omega.min()), float(omega.max())).as_curve()


def run(params: Params, omega, method: str = "analytic", direction: str = "both",
        progress: bool = False) -> SweepResult:
    """Amplitude-frequency curves of ``params`` on the grid ``omega`` [rad/s].

    Parameters
    ----------
    method : {"analytic", "mujoco", "newmark", "all"}
    direction : {"up", "down", "both"}
        Sweep directions of the time-marching methods.
    progress : bool
        Show a progress bar on stderr (only when stderr is a terminal).
    """
    methods = METHODS if method == "all" else (method,)
    for m in methods:
        if m not in METHODS:
            raise ParamError(f"method '{m}': allowed: {', '.join(METHODS)}, all")
    if direction not in ("up", "down", "both"):
        raise ParamError(f"direction '{direction}': allowed: up, down, both")
    directions = ("up", "down") if direction == "both" else (direction,)
    if any(m != "analytic" for m in methods):
        check_time_marching_frequency(float(np.min(omega)))
    curves: list[Curve] = []
    for m in methods:
        if m == "analytic":
            curves.append(analytic_curve(params, omega))
        elif m == "mujoco":
            from .engine import engine_sweep

            curves.extend(engine_sweep(params, omega, directions, progress=progress))
        elif m == "newmark":
            from .newmark import newmark_sweep

            curves.extend(newmark_sweep(params, omega, directions, progress=progress))
    return SweepResult(params=params, curves=tuple(curves))


def comparison_of(result: SweepResult):
    """The engine-vs-analytic :class:`~vffs_mj.compare.Comparison`, or None without both kinds of curve."""
    if result.curve("analytic") is None or all(c.method == "analytic" for c in result.curves):
        return None
    from .compare import compare

    return compare(result)


def write_outputs(result: SweepResult, out: str | Path, rrd: str | Path | None = None,
                  comparison=None) -> list[Path]:
    """Write ``sweep.csv`` and ``sweep.png`` (and ``compare.*`` with engine and analytic) to ``out``.

    ``comparison`` is :func:`comparison_of` ``(result)``, computed here if not given.
    """
    out = Path(out)
    written = [result.to_csv(out / "sweep.csv"), result.plot(out / "sweep.png")]
    comparison = comparison if comparison is not None else comparison_of(result)
    if comparison is not None:
        written.append(comparison.to_csv(out / "compare.csv"))
        written.append(comparison.plot(out / "compare.png"))
    else:
        # A comparison left from an earlier run would no longer match sweep.csv.
        for stale in (out / "compare.csv", out / "compare.png"):
            stale.unlink(missing_ok=True)
    if rrd is not None:
        from .recording import log_sweep

        written.append(log_sweep(result, rrd))
    return written


def summary_lines(result: SweepResult, comparison=None) -> list[str]:
    """Extra lines for the terminal: unconverged points, and the comparison's largest differences."""
    lines = []
    for c in result.curves:
        if c.converged is not None and not np.all(c.converged):
            bad = c.omega[~c.converged]
            lines.append(f"{c.label}: {len(bad)} point(s) not converged at the cap, e.g. w = {bad[0]:.2f} rad/s")
    if comparison is not None:
        lines.extend(comparison.summary_lines())
    return lines
