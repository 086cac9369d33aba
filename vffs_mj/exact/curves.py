"""The exact periodic curve as a :class:`~vffs_mj.results.Curve`: the continued curve and every orbit
on a frequency grid (the ``periodic`` method of the sweeps), and the steady curve a transient run
(run-up, run-down, measured records) is held to."""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError, warn
from ..linearization import analytic_curve
from ..params import Params
from ..results import Curve
from ..screens import as_screen
from .operating import orbit_tables

__all__ = ["CURVE_FIELDS", "periodic_curves", "steady_curve"]


CURVE_FIELDS = ("omega", "B1", "B2", "beta1", "beta2", "B1_h1", "B2_h1", "stable", "max_multiplier", "quantities",
                "panels", "state0")


def _along_curve(c, grid: Curve) -> np.ndarray:
    """Position of each grid orbit along the continued curve ``c``: k + fraction of segment k."""
    pos = np.empty(len(grid.omega))
    for i, (w, b2) in enumerate(zip(grid.omega, grid.B2)):
        k = np.nonzero((c.omega[:-1] - w) * (c.omega[1:] - w) <= 0)[0]
        dw = c.omega[k + 1] - c.omega[k]
        frac = np.where(dw == 0, 0.5, (w - c.omega[k]) / np.where(dw == 0, 1.0, dw))
        b_at = c.B2[k] + frac * (c.B2[k + 1] - c.B2[k])
        j = int(np.argmin(np.abs(b_at - b2))) if len(k) else 0
        pos[i] = k[j] + frac[j] if len(k) else np.searchsorted(c.omega, w)
    return pos


def periodic_curves(params, omega) -> tuple[Curve, Curve, tuple]:
    """The exact periodic orbits over the grid: the continued curve, every orbit at each grid
    frequency, and the bifurcations (see :mod:`vffs_mj.exact.continuation`).

    Returns
    -------
    curve : Curve
        ``method="periodic"``, ``direction=""``: the continued curve, in arclength order,
        clipped to [min(omega), max(omega)].
    grid : Curve
        ``direction="grid"``: every periodic orbit at each grid frequency (rows sorted by w,
        then B2), so that its rows line up with the time-marching methods'.
    bifurcations : tuple of (str, Bifurcation)
        ``("periodic", event)`` for every event inside the range.
    """
    from .continuation import solutions_at

    omega = np.sort(np.atleast_1d(np.asarray(omega, dtype=float)))
    lo, hi = float(omega.min()), float(omega.max())
    sol = solutions_at(params, omega, omega_start=0.5 * lo, omega_stop=max(1.25 * hi, lo + 1.0))
    c = sol.curve
    have = np.isfinite(sol.B2)
    rows, cols = np.nonzero(have)
    W = np.broadcast_to(sol.omega[:, None], sol.B2.shape)
    grid_states = np.array([sol.orbits[i][j].state0 for i, j in zip(rows, cols)]).reshape(len(rows), -1)
    columns = as_screen(params).columns[2:]
    g_quantities, g_panels = orbit_tables(params, W[rows, cols], grid_states)
    grid = Curve(method="periodic", direction="grid", omega=W[rows, cols], B1=sol.B1[rows, cols],
                 B2=sol.B2[rows, cols], beta1=sol.beta1[rows, cols], beta2=sol.beta2[rows, cols],
                 B1_h1=sol.B1_h1[rows, cols], B2_h1=sol.B2_h1[rows, cols], stable=sol.stable[rows, cols],
                 max_multiplier=sol.max_multiplier[rows, cols], quantities=g_quantities, quantity_columns=columns,
                 panels=g_panels, state0=grid_states)
    inside_c = (c.omega >= lo) & (c.omega <= hi)
    c_quantities = np.full((len(c.omega), len(columns)), np.nan)
    c_panels = np.full((len(c.omega), grid.panels.shape[1], 3), np.nan)
    c_quantities[inside_c], c_panels[inside_c] = orbit_tables(params, c.omega[inside_c], c.state0[inside_c])
    cont = {"quantities": c_quantities, "panels": c_panels}
    # The continued points and the grid's orbits, merged in arclength order: the curve is drawn
    # through every grid frequency, with the points where continuation took small steps.
    position = np.concatenate([np.arange(len(c.omega), dtype=float), _along_curve(c, grid)])
    order = np.argsort(position, kind="stable")
    merged = {f: np.concatenate([cont[f] if f in cont else getattr(c, f), getattr(grid, f)])[order]
              for f in CURVE_FIELDS}
    inside = (merged["omega"] >= lo) & (merged["omega"] <= hi)
    curve = Curve(method="periodic", direction="", quantity_columns=columns,
                  **{f: v[inside] for f, v in merged.items()})
    events = tuple(("periodic", b) for b in c.bifurcations if lo <= b.omega <= hi)
    return curve, grid, events


def steady_curve(params: Params, omega_min: float, omega_max: float, n: int = 160) -> Curve:
    """The steady state to compare a transient run against: the exact periodic curve.

    The continued curve of :func:`periodic_curves` on ``n`` frequencies from ``omega_min`` to
    ``omega_max`` (unstable branches flagged ``stable=False``). Where the continuation cannot
    trace the curve (it raises :class:`~vffs_mj.errors.SimulationError`), the equivalent
    linearization (eq. 17-19 on the paper's screen, :func:`vffs_mj.linearization.analytic_curve`) is
    returned instead, with a warning.
    """
    omega = np.linspace(omega_min, omega_max, n)
    try:
        return periodic_curves(params, omega)[0]
    except SimulationError as exc:
        warn(f"the exact periodic curve failed ({exc}); the steady curve is the equivalent linearization")
        return analytic_curve(as_screen(params), omega)
