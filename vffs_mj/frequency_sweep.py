"""Frequency sweeps: the amplitude-frequency curves of one screen by one or several methods."""

from __future__ import annotations

import numpy as np

from .analytic import amplitude_curve
from .errors import Interrupted, ParamError, warn
from .params import Params
from .results import Curve, SweepResult

__all__ = ["METHODS", "DEFAULT_OMEGA", "warn_unconverged", "MIN_TIME_MARCHING_OMEGA", "check_time_marching_frequency", "sweep",
           "analytic_curve", "comparison_of"]

METHODS = ("analytic", "mujoco", "newmark")
"""The methods of :func:`sweep` (``all`` runs every one)."""

DEFAULT_OMEGA = (1.0, 150.0, 300)
"""The default grid: 300 frequencies from 1 to 150 rad/s inclusive (``--omega 1:150:300``)."""

MIN_TIME_MARCHING_OMEGA = 0.5
"""Lowest frequency the time-marching methods accept [rad/s]: a period there is 12.6 s, 3000
MuJoCo steps, and a stepped point needs at least six of them."""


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


def sweep(params: Params, omega=None, method: str = "analytic", direction: str = "both",
          progress: bool = False) -> SweepResult:
    """Amplitude-frequency curves of ``params`` on the grid ``omega`` [rad/s].

    Parameters
    ----------
    params : Params
        The screen (e.g. ``Params.preset("paper")``).
    omega : array_like, optional
        Frequencies [rad/s]; default :data:`DEFAULT_OMEGA`, 300 points from 1 to 150 rad/s.
    method : {"analytic", "mujoco", "newmark", "all"}
        The equivalent linearization (every branch), stepped-sine sweeps of the MuJoCo model or
        of Newmark-beta, or all three.
    direction : {"up", "down", "both"}
        Sweep directions of the time-marching methods.
    progress : bool
        Show a progress bar on stderr (only when stderr is a terminal).

    Returns
    -------
    SweepResult
        ``.plot()``, ``.to_csv(path)``, ``.to_pandas()``, ``.curve(method, direction)``.

    Raises
    ------
    Interrupted
        On Ctrl-C; ``partial`` is a SweepResult of what finished (or None).
    """
    if omega is None:
        lo, hi, n = DEFAULT_OMEGA
        omega = np.linspace(lo, hi, n)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.size == 0 or not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise ParamError("omega: the frequencies must be finite and > 0 [rad/s]")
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
    try:
        for m in methods:
            if m == "analytic":
                curves.append(analytic_curve(params, omega))
            elif m == "mujoco":
                from .mujoco_engine import mujoco_sweep

                curves.extend(mujoco_sweep(params, omega, directions, progress=progress))
            elif m == "newmark":
                from .newmark import newmark_sweep

                curves.extend(newmark_sweep(params, omega, directions, progress=progress))
    except KeyboardInterrupt as exc:
        # Ctrl-C: what finished (whole methods, and a MuJoCo sweep's finished points).
        if isinstance(exc, Interrupted) and exc.partial:
            curves.extend(exc.partial)
        raise Interrupted(SweepResult(params=params, curves=tuple(curves)) if curves else None) from None
    warn_unconverged(curves)
    _warn_slack(params, omega, next((c for c in curves if c.method == "analytic"), None))
    return SweepResult(params=params, curves=tuple(curves))


def _warn_slack(params: Params, omega, analytic: Curve | None) -> None:
    """A warning when the panels never pull on the grid: the slack exceeds every B2 the analytic
    curve reaches there (likely a slack typed in mm as metres)."""
    p = params.panels
    if not p.count or p.k3 <= 0 or p.slack <= 0:
        return
    if analytic is None:
        analytic = analytic_curve(params, omega)
    if not len(analytic.B2):
        return
    top = float(np.nanmax(analytic.B2))
    if p.slack > top:
        hint = f"; did you mean {p.slack / 1000:g} ({p.slack:g} mm)?" if p.slack / 1000 < top else ""
        warn(f"panels.slack = {p.slack:g} m is larger than any relative amplitude on the grid (largest B2 = "
             f"{top * 1e3:.3g} mm): the panels never pull{hint}")


def warn_unconverged(curves) -> None:
    """A :class:`~vffs_mj.errors.VffsWarning` for every time-marching curve with points that hit the cap."""
    for c in curves:
        if c.converged is not None and not np.all(c.converged):
            bad = c.omega[~c.converged]
            warn(f"{c.label}: {len(bad)} of {len(c.omega)} point(s) not converged at the cap of "
                 f"{int(np.max(c.periods))} periods, e.g. w = {bad[0]:.2f} rad/s: their amplitudes are "
                 "not steady (converged=false in sweep.csv, red in the plot)")


def comparison_of(result: SweepResult):
    """The engine-vs-analytic :class:`~vffs_mj.comparison.Comparison`, or None without both kinds of curve."""
    if result.curve("analytic") is None or all(c.method == "analytic" for c in result.curves):
        return None
    from .comparison import compare

    return compare(result)
