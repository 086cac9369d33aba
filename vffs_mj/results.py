"""Result objects: amplitude-frequency curves of several methods and single time series.

They hold arrays in SI units and present themselves: ``to_csv(path)`` (millimetres and Hz only in
the file's columns, the unit in each name), ``plot(ax=None)`` that draws into the caller's axes or
a new figure and returns it, and ``to_pandas()`` where pandas is installed. Nothing is written
unless asked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import numpy as np

from .files import write_table
from .protocol import Result, array_to_pandas, to_pandas
from .params import Params
from .screens.base import OPERATING_COLUMNS, OPERATING_UNITS  # the screens own their columns

__all__ = ["AlongDeck", "Trace", "Curve", "SweepResult", "TimeSeries", "CSV_COLUMNS", "BIFURCATION_COLUMNS", "TIME_SERIES_COLUMNS",
           "PANEL_TABLE_COLUMNS", "ROTOR_COLUMNS", "OPERATING_COLUMNS", "OPERATING_UNITS", "curve_rows",
           "bifurcation_row", "curves_table", "write_curves_csv", "to_pandas", "coordinate_columns",
           "coordinate_values"]


PEAK_PROMINENCE = 0.02
"""A resonance peak stands out by at least this fraction of its height (see
:meth:`Curve.resonance_peaks`): the two resonances of a screen do, a time-marching curve's
round-off and stop-test ripples (1e-4 relative) do not."""

CSV_COLUMNS = (
    "method",
    "direction",
    "omega_rad_s",
    "freq_hz",
    "B1_mm",
    "B2_mm",
    "beta1_rad",
    "beta2_rad",
    "B1_h1_mm",
    "B2_h1_mm",
    "branch",
    "converged",
    "periods",
    "stable",
    "max_multiplier",
    "response",
    "steady",
    "accuracy",
    "accuracy_error_pct",
    *OPERATING_COLUMNS,
)
"""Columns of ``sweep.csv``. ``B1_mm``/``B2_mm`` are amplitudes: for time marching and the exact
periodic orbits, half the peak-to-peak (of the last periods, or of the orbit); ``B*_h1_mm`` and
``beta*_rad`` are the first harmonic (phase lag behind the exciter force). ``branch`` (analytic
and periodic) is ``stable`` or ``unstable``; ``converged`` and ``periods`` (time marching only) say
whether the steady-state test passed and after how many excitation periods; ``stable`` (true or
false) and ``max_multiplier`` (the largest modulus of the Floquet multipliers) come with the
periodic orbits (``stable`` also with the analytic curve's branches); ``response`` (time
marching) is ``period-1`` where the point converged and otherwise what the response is
(``period-2``, ... or ``not periodic``): its B1, B2 are then not period-1 amplitudes. ``steady`` (time
marching) says how the point reached its steady state: ``transient`` (marched from the previous
point), ``shooting`` (Newton from the previous points) or ``newton`` (Newton on the engine's own
period map, started from the exact orbit of the branch the sweep follows: still the engine's
response). ``accuracy`` (time marching) is ``fine`` (within 0.05 % of the exact orbit),
``refined`` (``newton`` points recomputed at 2N or 4N steps a period) or ``coarse``, and
``accuracy_error_pct`` the point's relative distance from the exact orbit (see
:func:`vffs_mj.marching.warm.check_accuracy` and :func:`~vffs_mj.marching.warm.label_by_exact`). The last columns are the
operating quantities of :mod:`vffs_mj.exact.operating` (``X3_mm``, ``a1_g``, ..., ``stretched_fraction``),
computed for the periodic orbits and the time-marching points (from their last period) and empty for
the analytic curve. A screen with more coordinates than x1 and x2 adds its own columns after them
(:attr:`vffs_mj.screens.Screen.extra_columns`: the planar screen's measuring points)."""

PANEL_TABLE_COLUMNS = ("method", "direction", "omega_rad_s", "branch", "panel", "stretch_amplitude_mm", "peak_force_N",
                       "stretched_fraction")
"""Columns of ``panels.csv``: one row per panel and row of ``sweep.csv`` that has them (the periodic
orbits and the time-marching points); ``branch`` numbers the orbits at one frequency (0: smallest
B2) of the periodic grid, the others 0."""

ROTOR_COLUMNS = ("converter_rad_s", "rotor1_speed_rad_s", "rotor2_speed_rad_s", "rotor_phase_difference_rad",
                 "motor_torque_N_m")
"""The last columns of a rotor-driven run's ``simulation.csv``: the converter's frequency, each
rotor's speed (a single rotor: rotor 2's equal to rotor 1's), rotor 1's angle less rotor 2's, each
in its own sense of rotation (0: the force along the exciter's line), and the motors' torque
together."""

BIFURCATION_COLUMNS = ("type", "omega_rad_s", "B1_mm", "B2_mm", "method", "stability_change", "detail")
"""Columns of ``bifurcations.csv``: ``type`` is ``fold``, ``period_doubling``, ``neimark_sacker``,
``symmetry_breaking`` or ``grazing`` (and, for ``mujoco-periodic``, ``fold_unresolved``: a pair of
folds the MuJoCo model's step does not tell apart, :func:`vffs_mj.mj.periodic.refine_stability`); ``stability_change`` whether the orbit's stability differs
on the two sides; ``detail`` for a grazing point what the multipliers did across it."""

TIME_SERIES_COLUMNS = ("time_s", "x1_mm", "x2_mm", "panel_force_N", "exciter_force_N", "v1_mm_s", "v2_mm_s")
"""First columns of ``simulation.csv``; the screen's other coordinates follow
(:func:`coordinate_columns`), then one ``panelN_N`` column per panel (and, for a rotor drive,
:data:`ROTOR_COLUMNS`). ``panel_force_N`` is the sum of the panels' tensions (never negative: a
panel only pulls)."""


def coordinate_columns(screen) -> tuple[str, ...]:
    """The columns of a screen's coordinates other than x1 and x2, in their units (``main_pitch_mrad``):
    the names of :attr:`vffs_mj.screens.Screen.coordinate_labels`, in the order of the coordinates."""
    out = []
    for i, (c, unit) in enumerate(zip(screen.coordinates, screen.units)):
        if i in (screen.main, screen.relative):
            continue
        out.append(f"{screen.coordinate_labels.get(c, c)}_{'mm' if unit == 'm' else 'mrad'}")
    return tuple(out)


def coordinate_values(screen, q) -> np.ndarray:
    """The values of :func:`coordinate_columns` at states q (n, m), in millimetres and milliradians."""
    keep = [i for i in range(len(screen.coordinates)) if i not in (screen.main, screen.relative)]
    return np.asarray(q, dtype=float)[:, keep] * 1e3


class AlongDeck:
    """x1 and x2, the main frame's and the relative displacement along the deck, and their rates, of a
    record of coordinates ``q`` and rates ``v`` (n, m) with the indices ``main`` and ``relative``."""

    @property
    def x1(self) -> np.ndarray:
        """The main frame's displacement along the deck [m]."""
        return self.q[:, self.main]

    @property
    def x2(self) -> np.ndarray:
        """The frames' relative displacement along the deck [m]."""
        return self.q[:, self.relative]

    @property
    def v1(self) -> np.ndarray:
        """The main frame's velocity along the deck [m/s]."""
        return self.v[:, self.main]

    @property
    def v2(self) -> np.ndarray:
        """The frames' relative velocity along the deck [m/s]."""
        return self.v[:, self.relative]



@dataclass(frozen=True)
class Trace:
    """Motion kept from a time-marching sweep: the last periods of every point, back to back.

    Attributes
    ----------
    time : ndarray
        Simulated time since the start of the sweep [s] (with gaps where transients were dropped).
    omega : ndarray
        Excitation frequency of each sample [rad/s].
    q : ndarray (n, m)
        The screen's coordinates at each sample [m, rad].
    main, relative : int
        The indices of x1 and x2 in q.
    """

    time: np.ndarray
    omega: np.ndarray
    q: np.ndarray
    main: int = 0
    relative: int = 1

    @property
    def x1(self) -> np.ndarray:
        """Main-frame displacement along the deck [m]."""
        return self.q[:, self.main]

    @property
    def x2(self) -> np.ndarray:
        """Relative displacement along the deck [m]."""
        return self.q[:, self.relative]


@dataclass(frozen=True)
class Curve:
    """One amplitude-frequency curve: one method, one sweep direction.

    Frozen; each parameter is kept as the attribute of the same name. The optional arrays are
    None where the method does not compute them.

    Parameters
    ----------
    method : str
        ``analytic``, ``periodic``, ``mujoco``, ``newmark``, ``mujoco-periodic``, or ``measured``
        (recovered from accelerations, :func:`vffs_mj.measure`).
    direction : str
        ``up`` or ``down`` for a stepped sweep; ``""`` for a curve ordered along itself (the
        analytic curve, a continued periodic curve); ``grid`` for the exact periodic orbits at each
        grid frequency.
    omega : ndarray
        Excitation frequency [rad/s].
    B1, B2 : ndarray
        Amplitudes of x1 and x2 [m] (time marching and periodic orbits: half the peak-to-peak).
    beta1, beta2 : ndarray
        Phase lags of the first harmonics behind the exciter force [rad].
    B1_h1, B2_h1 : ndarray or None
        First-harmonic amplitudes [m] (time marching and periodic orbits).
    stable : ndarray of bool or None
        Analytic curve and periodic orbits: whether the point is on a stable branch.
    converged : ndarray of bool or None
        Time marching: whether the steady-state test passed before the cap.
    periods : ndarray of int or None
        Time marching: excitation periods run at the point.
    trace : Trace or None
        Time marching: the motion over the measured periods of every point (for recordings).
    max_multiplier : ndarray or None
        Periodic orbits: the largest modulus of the Floquet multipliers.
    response : ndarray of str or None
        Time marching: ``period-1``, ``period-2``, ... or ``not periodic`` (see ``steady.response_kind``).
    steady, accuracy : ndarray of str or None
        Time marching: how each point reached its steady state, and its accuracy check (see
        :class:`~vffs_mj.marching.steady.PointResult`).
    accuracy_error : ndarray or None
        Time marching: the estimated relative error where the accuracy was checked (NaN elsewhere).
    quantities : ndarray (n, k) or None
        Periodic orbits and time-marching points: the screen's quantities after B1_mm and B2_mm
        in their columns' units, one column per ``quantity_columns`` entry (the
        :data:`OPERATING_COLUMNS`, then the screen's own, :meth:`vffs_mj.screens.Screen.quantities`).
    quantity_columns : tuple of str
        The names of ``quantities``' columns.
    panels : ndarray (n, P, 3) or None
        Per row and panel: stretch amplitude [m], peak tension [N], fraction of the period pulling.
    state0 : ndarray (n, 2m) or None
        Periodic orbits: each orbit's state at phase 0 (to draw its motion again).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> result = vf.sweep(vf.Params.preset("paper"), method="analytic")
    >>> curve = result.curve("analytic")
    >>> b2_peak = curve.peaks()["B2_peak"]  # the largest B2 on the curve [m]
    """

    method: str
    direction: str
    omega: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray
    B1_h1: np.ndarray | None = None
    B2_h1: np.ndarray | None = None
    stable: np.ndarray | None = None
    converged: np.ndarray | None = None
    periods: np.ndarray | None = None
    trace: Trace | None = field(default=None, repr=False, compare=False)
    max_multiplier: np.ndarray | None = None
    response: np.ndarray | None = None
    quantities: np.ndarray | None = field(default=None, repr=False)
    steady: np.ndarray | None = None
    accuracy: np.ndarray | None = None
    accuracy_error: np.ndarray | None = None
    quantity_columns: tuple = ()
    panels: np.ndarray | None = field(default=None, repr=False, compare=False)
    state0: np.ndarray | None = field(default=None, repr=False, compare=False)

    def quantity(self, column: str) -> np.ndarray | None:
        """One quantity's column (its unit), or None where the curve has none."""
        if self.quantities is None or column not in self.quantity_columns:
            return None
        return self.quantities[:, self.quantity_columns.index(column)]

    @property
    def label(self) -> str:
        """``method`` or ``method direction``, as in legends and tables."""
        return self.method if not self.direction else f"{self.method} {self.direction}"

    def __repr__(self) -> str:
        """One line: what the curve holds (not its arrays)."""
        label = self.method + (f" {self.direction}" if self.direction else "")
        if not len(self.omega):
            return f"<Curve {label}: no points>"
        return (f"<Curve {label}: {len(self.omega)} points, {float(np.min(self.omega)):.4g}-"
                f"{float(np.max(self.omega)):.4g} rad/s, largest B2 {float(np.nanmax(self.B2)) * 1e3:.4g} mm>")

    def peaks(self) -> dict[str, float]:
        """Largest B1 and B2 and their frequencies [m, rad/s]."""
        i, j = int(np.nanargmax(self.B1)), int(np.nanargmax(self.B2))
        return {
            "B1_peak": float(self.B1[i]),
            "B1_peak_omega": float(self.omega[i]),
            "B2_peak": float(self.B2[j]),
            "B2_peak_omega": float(self.omega[j]),
        }

    def resonance_peak(self, name: str) -> tuple[float, float, bool]:
        """(value, omega, is_peak) of ``B1`` or ``B2``: the largest interior maximum, where the curve
        turns [m, rad/s, -]; without one, the largest value (at the end of the range) and False.

        Time-marching curves are taken in order of frequency, the analytic one along the curve.
        """
        b = np.asarray(getattr(self, name), dtype=float)
        w = np.asarray(self.omega, dtype=float)
        if self.direction:
            order = np.argsort(w, kind="stable")
            b, w = b[order], w[order]
        if len(b) >= 3:
            inner = np.nonzero((b[1:-1] >= b[:-2]) & (b[1:-1] >= b[2:]) & ((b[1:-1] > b[:-2]) | (b[1:-1] > b[2:])))[0] + 1
            if len(inner):
                k = int(inner[np.nanargmax(b[inner])])
                return float(b[k]), float(w[k]), True
        k = int(np.nanargmax(b))
        return float(b[k]), float(w[k]), False

    def resonance_peaks(self, name: str, prominence: float = PEAK_PROMINENCE) -> list[tuple[float, float]]:
        """Every resonance peak of ``B1`` or ``B2``: (value, omega) of each interior maximum that
        stands out by at least ``prominence`` of its height above the lowest point between it and
        a higher one (or the end of the range) on either side, in order of frequency [m, rad/s].

        A screen has two resonances. Both are listed, where :meth:`resonance_peak` gives only the
        largest. Time-marching curves are taken in order of frequency, the analytic one along the
        curve.
        """
        b = np.asarray(getattr(self, name), dtype=float)
        w = np.asarray(self.omega, dtype=float)
        if self.direction:
            order = np.argsort(w, kind="stable")
            b, w = b[order], w[order]
        out = []
        for k in range(1, len(b) - 1):
            if not (np.isfinite(b[k]) and b[k] >= b[k - 1] and b[k] > b[k + 1]):
                continue
            left = b[:k][::-1]
            higher = np.nonzero(left > b[k])[0]
            low_left = np.nanmin(left[: higher[0]] if len(higher) else left)
            right = b[k + 1:]
            higher = np.nonzero(right > b[k])[0]
            low_right = np.nanmin(right[: higher[0]] if len(higher) else right)
            if b[k] - max(low_left, low_right) >= prominence * b[k]:
                out.append((float(b[k]), float(w[k])))
        return sorted(out, key=lambda vw: vw[1])

    def listed_peaks(self, name: str) -> list[tuple[float, float, bool]]:
        """(value, omega, is_peak) of every resonance peak (:meth:`resonance_peaks`) and, where the
        largest value lies at an end of the range above every peak, that value too, with
        ``is_peak`` False; in order of frequency [m, rad/s]."""
        out = [(v, w, True) for v, w in self.resonance_peaks(name)]
        b = np.asarray(getattr(self, name), dtype=float)
        if len(b) and np.any(np.isfinite(b)):
            k = int(np.nanargmax(b))
            w = float(self.omega[k])
            ends = (float(np.min(self.omega)), float(np.max(self.omega)))
            if w in ends and all(b[k] > v for v, _, _ in out):
                out.append((float(b[k]), w, False))
        return sorted(out, key=lambda x: x[1])

    def rows(self):
        """The curve's rows of ``sweep.csv`` (:data:`CSV_COLUMNS`), as formatted strings."""
        return curve_rows(self)


def curve_rows(c: Curve):
    """Rows of :data:`CSV_COLUMNS` for one curve, in millimetres and Hz, formatted as text."""

    def opt(arr, i, fmt):
        return "" if arr is None or not np.isfinite(arr[i]) else fmt(arr[i])

    for i in range(len(c.omega)):
        yield {
            "method": c.method,
            "direction": c.direction,
            "omega_rad_s": f"{c.omega[i]:.6f}",
            "freq_hz": f"{c.omega[i] / (2 * np.pi):.6f}",
            "B1_mm": f"{c.B1[i] * 1e3:.6g}",
            "B2_mm": f"{c.B2[i] * 1e3:.6g}",
            "beta1_rad": opt(c.beta1, i, lambda v: f"{v:.6f}"),
            "beta2_rad": opt(c.beta2, i, lambda v: f"{v:.6f}"),
            "B1_h1_mm": opt(c.B1_h1, i, lambda v: f"{v * 1e3:.6g}"),
            "B2_h1_mm": opt(c.B2_h1, i, lambda v: f"{v * 1e3:.6g}"),
            "branch": "" if c.stable is None else ("stable" if c.stable[i] else "unstable"),
            "converged": "" if c.converged is None else str(bool(c.converged[i])).lower(),
            "periods": "" if c.periods is None else str(int(c.periods[i])),
            "stable": "" if c.stable is None else str(bool(c.stable[i])).lower(),
            "max_multiplier": opt(c.max_multiplier, i, lambda v: f"{v:.6g}"),
            "response": "" if c.response is None else str(c.response[i]),
            "steady": "" if c.steady is None else str(c.steady[i]),
            "accuracy": "" if c.accuracy is None else str(c.accuracy[i]),
            "accuracy_error_pct": opt(c.accuracy_error, i, lambda v: f"{v * 100:.3g}"),
            **_operating_cells(c, i),
        }


def _operating_cells(c: Curve, i: int) -> dict:
    """The quantity columns of row ``i`` in their units ('' where not computed)."""
    if c.quantities is None:
        return {}
    return {col: ("" if not np.isfinite(v) else f"{v:.6g}") for col, v in zip(c.quantity_columns, c.quantities[i])}


def panel_rows(curves) -> list[dict]:
    """Rows of ``panels.csv`` (:data:`PANEL_TABLE_COLUMNS`) of every curve with panel measures."""
    out = []
    for c in curves:
        if c.panels is None:
            continue
        branch = np.zeros(len(c.omega), dtype=int)
        if c.direction == "grid":  # the orbits at one frequency, by increasing B2
            for i in range(1, len(c.omega)):
                branch[i] = branch[i - 1] + 1 if c.omega[i] == c.omega[i - 1] else 0
        for i, w in enumerate(c.omega):
            for p, (stretch, force, frac) in enumerate(c.panels[i]):
                out.append({"method": c.method, "direction": c.direction, "omega_rad_s": f"{w:.9g}",
                            "branch": int(branch[i]), "panel": p + 1, "stretch_amplitude_mm": f"{stretch * 1e3:.9g}",
                            "peak_force_N": f"{force:.9g}", "stretched_fraction": f"{frac:.6g}"})
    return out


def bifurcation_row(method: str, b) -> dict:
    """One row of ``bifurcations.csv`` (:data:`BIFURCATION_COLUMNS`) for an event of ``method``."""
    return {"type": b.type, "omega_rad_s": f"{b.omega:.6f}", "B1_mm": f"{b.B1 * 1e3:.6g}",
            "B2_mm": f"{b.B2 * 1e3:.6g}", "method": method,
            "stability_change": str(bool(b.stability_change)).lower(), "detail": b.detail}


def curves_table(parts) -> tuple[tuple[str, ...], list[dict]]:
    """The columns and rows of several results in one table: ``parts`` is a list of
    (extra columns, SweepResult), every part with the same extra column names (e.g. the varied
    parameter of a study) and the same screen."""
    parts = list(parts)
    extra_names = tuple(parts[0][0]) if parts else ()
    screen_cols = parts[0][1].table_columns()[len(CSV_COLUMNS):] if parts else ()
    rows = [{**row, **extra} for extra, result in parts for row in result.rows()]
    return (*CSV_COLUMNS, *screen_cols, *extra_names), rows


def write_curves_csv(path: str | Path, parts) -> Path:
    """Write several results into one CSV (see :func:`curves_table`)."""
    return write_table(path, *curves_table(parts))


@dataclass(frozen=True)
class SweepResult(Result):
    """The amplitude-frequency curves of one screen, from one or several methods.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``sweep.csv``,
    ``sweep.png`` and, with exact periodic orbits, ``bifurcations.csv``. Made by
    :func:`vffs_mj.sweep`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    params : Params
        The screen the curves belong to.
    curves : tuple of Curve
        The curves in the order the methods ran: the analytic curve, the exact periodic curve and
        its ``grid`` rows, one curve per time-marching method and sweep direction.
    bifurcations : tuple of (str, Bifurcation)
        ``(method, event)`` for every fold, period doubling, Neimark-Sacker, symmetry-breaking
        or grazing point of the exact periodic orbits inside the range (empty without them).
    motion : Motion, optional
        One period of the row :meth:`operating_row` picks (the trajectories a screen's figures
        draw), when the sweep computed it.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> result = vf.sweep(vf.Params.preset("paper"), method="analytic")
    >>> print(result.summary())  # the peak table  # doctest: +SKIP
    >>> fig = result.plot()
    """

    params: Params
    curves: tuple[Curve, ...] = field(default_factory=tuple)
    bifurcations: tuple = ()
    motion: object = field(default=None, repr=False, compare=False)

    CSV_NAME = "sweep.csv"
    PNG_NAME = "sweep.png"

    def reference_curve(self) -> Curve | None:
        """The rows a designer's figures read: the exact orbits on the grid where there are, else the first
        curve with quantities (a time-marching sweep's), else None."""
        grid = self.curve("periodic", "grid")
        if grid is not None and len(grid.omega):
            return grid
        return next((c for c in self.curves if c.quantities is not None and len(c.omega)), None)

    def operating_row(self, omega: float | None = None) -> tuple[Curve, int] | None:
        """(curve, row) of the row the trajectories show: among :meth:`reference_curve`'s stable rows (all,
        where none is), the one nearest ``omega`` [rad/s] (default: three quarters up the grid), the
        smallest B2 first; None without quantities."""
        c = self.reference_curve()
        if c is None:
            return None
        w = np.asarray(c.omega, dtype=float)
        if omega is None:
            omega = float(w.min() + 0.75 * (w.max() - w.min()))
        rows = np.arange(len(w))
        if c.stable is not None and np.any(c.stable):
            rows = rows[np.asarray(c.stable, bool)]
        elif c.converged is not None and np.any(c.converged):
            rows = rows[np.asarray(c.converged, bool)]
        k = min(rows, key=lambda i: (abs(w[i] - omega), float(c.B2[i])))
        return c, int(k)

    def figures(self) -> dict:
        """The figures ``write`` makes besides ``sweep.png``: ``panel_forces.png`` where the rows have panel
        measures, and the screen's own (:meth:`vffs_mj.screens.Screen.sweep_figures`: the planar
        screen's ``trajectories.png`` and ``deck.png``); name -> function(result) -> Figure."""
        out = {}
        ref = self.reference_curve()
        if ref is not None and ref.panels is not None and ref.panels.shape[1]:
            from .plotting import plot_panel_forces

            out["panel_forces.png"] = plot_panel_forces
        if ref is not None:
            out.update(self.screen.sweep_figures())
        return out

    def write(self, out, plot: bool = True) -> list[Path]:
        """Write ``sweep.csv``, ``bifurcations.csv``, ``panels.csv`` and, with ``plot``, ``sweep.png`` and
        :meth:`figures` into ``out``; returns the paths. Without ``plot``, figures left from an earlier
        run are removed."""
        from .files import save_figure

        written = super().write(out, plot=plot)
        out = Path(out)
        figures = self.figures()
        for name in dict.fromkeys(("panel_forces.png", "trajectories.png", "deck.png", *figures)):
            if name in figures and plot:
                import matplotlib.pyplot as plt

                fig = figures[name](self)
                try:
                    written.append(save_figure(fig, out / name))
                finally:
                    plt.close(fig)
            elif name not in figures or not plot:
                (out / name).unlink(missing_ok=True)
        return list(dict.fromkeys(written))

    @property
    def screen(self):
        """The screen model the curves belong to (:func:`vffs_mj.screens.screen_model`)."""
        from .screens import screen_model

        return screen_model(self.params)

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``sweep.csv``: :data:`CSV_COLUMNS`, then the screen's own
        (:attr:`vffs_mj.screens.Screen.extra_columns`; none for the paper's screen)."""
        return (*CSV_COLUMNS, *self.screen.extra_columns)

    def panel_rows(self) -> list[dict]:
        """Rows of ``panels.csv`` (:data:`PANEL_TABLE_COLUMNS`)."""
        return panel_rows(self.curves)

    def other_files(self, out: Path) -> list[Path]:
        """``bifurcations.csv`` where the sweep has exact periodic orbits, ``panels.csv`` where its rows
        have panel measures (a stale file of either is removed)."""
        out = Path(out)
        files = []
        if self.curve("periodic") is not None or self.curve("mujoco-periodic") is not None:
            files.append(self.bifurcations_to_csv(out / "bifurcations.csv"))
        else:
            (out / "bifurcations.csv").unlink(missing_ok=True)
        rows = self.panel_rows()
        if rows:
            files.append(write_table(out / "panels.csv", PANEL_TABLE_COLUMNS, rows))
        else:
            (out / "panels.csv").unlink(missing_ok=True)
        return files

    def summary(self) -> str:
        """The peak table (:meth:`peak_table`)."""
        return self.peak_table()

    def bifurcation_rows(self) -> list[dict]:
        """Rows of ``bifurcations.csv`` (:data:`BIFURCATION_COLUMNS`): ``(method, Bifurcation)`` pairs."""
        return [bifurcation_row(method, b) for method, b in self.bifurcations]

    def bifurcations_to_csv(self, path: str | Path) -> Path:
        """Write ``bifurcations.csv`` (:data:`BIFURCATION_COLUMNS`)."""
        return write_table(path, BIFURCATION_COLUMNS, self.bifurcation_rows())

    def __repr__(self) -> str:
        """One line: the curves it holds."""
        parts = ", ".join(f"{c.method}{' ' + c.direction if c.direction else ''} ({len(c.omega)})" for c in self.curves)
        return f"<SweepResult: {len(self.curves)} curve(s): {parts}>"

    def curve(self, method: str, direction: str = "") -> Curve | None:
        """The curve of ``method`` (and ``direction`` for time marching), or None."""
        for c in self.curves:
            if c.method == method and c.direction == direction:
                return c
        return None

    def rows(self) -> list[dict]:
        """Every curve's rows of ``sweep.csv`` (on a grid of one frequency the continued periodic curve
        is the grid's orbits themselves: its rows are left out, the grid's kept)."""
        grid = self.curve("periodic", "grid")
        return [row for c in self.curves
                if not (grid is not None and c.method == "periodic" and c.direction == ""
                        and np.unique(c.omega).size == 1 and np.array_equal(np.unique(c.omega), np.unique(grid.omega)))
                for row in c.rows()]

    def to_csv(self, path: str | Path, extra: dict[str, str] | None = None) -> Path:
        """Write every curve's rows to ``path`` (:meth:`table_columns` plus ``extra``)."""
        return write_curves_csv(path, [(dict(extra or {}), self)])

    def peak_table(self) -> str:
        """A text table of every resonance peak of B1 and B2 of every curve, one row per peak in
        order of frequency (:meth:`Curve.listed_peaks`); a largest value at the end of the grid,
        above every peak, is listed too and marked ``*``."""
        lines = [f"{'curve':<16} {'B1 peak [mm]':>12} {'at [rad/s]':>10} {'B2 peak [mm]':>12} {'at [rad/s]':>10}"]
        at_end = False
        for c in self.curves:
            if c.direction == "grid":  # the same orbits as the continued curve
                continue
            columns = []
            for name in ("B1", "B2"):
                listed = c.listed_peaks(name)
                at_end |= not all(peak for _, _, peak in listed)
                columns.append([f"{v * 1e3:12.3f} {w:9.2f}{' ' if peak else '*'}" for v, w, peak in listed])
            for k in range(max(len(col) for col in columns)):
                cells = [col[k] if k < len(col) else " " * 23 for col in columns]
                lines.append(f"{c.label if k == 0 else '':<16} {cells[0]} {cells[1]}".rstrip())
        if at_end:
            lines.append("* not a peak: the largest value, at the end of the grid")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None, title: str | None = None):
        """Fig. 11 style: (a) B1 and (b) B2 against w, the slack length marked on (b).

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw (B1, B2); a new figure when omitted.
        title : str, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_sweep

        return plot_sweep(self, axes=ax, title=title)


@dataclass(frozen=True, eq=False)
class TimeSeries(AlongDeck, Result):
    """One run of a screen at a fixed frequency, sampled after every step.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``simulation.csv``
    (:data:`TIME_SERIES_COLUMNS`, the screen's other coordinates, one column a panel and, for a
    rotor drive, :data:`ROTOR_COLUMNS`) and ``simulation.png``. Made by :func:`vffs_mj.simulate`;
    each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    time : ndarray (n,)
        Time since the start of the run [s].
    q, v : ndarray (n, m)
        The screen's coordinates and their rates [m, rad; m/s, rad/s] (the paper's screen: x1, x2).
    panel_forces : ndarray, shape (n, npanels)
        Tension of each panel [N].
    exciter_force : ndarray (n,)
        m0 r w^2 sin(w t), or the rotors' inertia force along the exciter's line [N].
    omega : float
        Excitation frequency w [rad/s] (a rotor drive: the converter's frequency at the end).
    params : Params
        The screen's parameters.
    rotor : ndarray (n, 5), optional
        A rotor drive's :data:`ROTOR_COLUMNS` in SI units; None for the force drive.
    drive : str
        The exciter drive of the run (``force``, ``rotor``, ``twin-motors``).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> series = vf.simulate(vf.Params.preset("paper"), omega=100.0, duration=1.0)
    >>> series.to_csv("simulation.csv")  # doctest: +SKIP
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    panel_forces: np.ndarray
    exciter_force: np.ndarray
    omega: float
    params: Params = field(repr=False)
    rotor: np.ndarray | None = None
    drive: str = "force"

    CSV_NAME = "simulation.csv"
    PNG_NAME = "simulation.png"
    PNG_DPI = 120

    @property
    def screen(self):
        """The screen model of the run (:func:`vffs_mj.screens.screen_model`)."""
        from .screens import screen_model

        return screen_model(self.params)

    @property
    def main(self) -> int:
        """The index of x1 in q (:attr:`vffs_mj.screens.Screen.main`)."""
        return self.screen.main

    @property
    def relative(self) -> int:
        """The index of x2 in q (:attr:`vffs_mj.screens.Screen.relative`)."""
        return self.screen.relative

    @property
    def panel_names(self) -> list[str]:
        """The panels' names (the MJCF's tendons), in the order of ``panel_forces``."""
        return [f"panel{k + 1}" for k in range(self.panel_forces.shape[1])]

    @property
    def total_panel_force(self) -> np.ndarray:
        """Sum of the panels' tensions [N] (``panel_force_N``)."""
        if self.panel_forces.size:
            return self.panel_forces.sum(axis=1)
        return np.zeros(len(self.time))

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns of ``simulation.csv`` (the class docstring)."""
        return (*TIME_SERIES_COLUMNS, *coordinate_columns(self.screen), *(f"{n}_N" for n in self.panel_names),
                *(ROTOR_COLUMNS if self.rotor is not None else ()))

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``simulation.csv`` (:attr:`columns`; the result protocol's name)."""
        return self.columns

    def table(self) -> np.ndarray:
        """The columns of ``simulation.csv`` as one array (rows: samples), in its units."""
        return np.column_stack([self.time, self.x1 * 1e3, self.x2 * 1e3, self.total_panel_force,
                                self.exciter_force, self.v1 * 1e3, self.v2 * 1e3,
                                coordinate_values(self.screen, self.q), self.panel_forces,
                                *(() if self.rotor is None else (self.rotor,))])

    def __repr__(self) -> str:
        """One line: the run it holds."""
        return (f"<TimeSeries: {len(self.time)} samples over {float(self.time[-1] - self.time[0]):.4g} s at "
                f"w = {self.omega:g} rad/s, {self.panel_forces.shape[1]} panels>") if len(self.time) else \
            "<TimeSeries: empty>"

    def rows(self):
        """The rows of ``simulation.csv``, as mappings from column to formatted text."""
        for row in self.table():
            yield dict(zip(self.columns, (f"{v:.9g}" for v in row)))

    def table_rows(self) -> list[dict]:
        """The rows of ``simulation.csv``, one dict per sample (the result protocol's name)."""
        return list(self.rows())

    def to_csv(self, path: str | Path) -> Path:
        """``time_s,x1_mm,x2_mm,panel_force_N,exciter_force_N,v1_mm_s,v2_mm_s,...,panel1_N,...``."""
        return write_table(path, self.columns, self.rows())

    def to_pandas(self):
        """The columns of ``simulation.csv`` as a pandas DataFrame (needs pandas)."""
        return array_to_pandas(self.columns, self.table())

    def summary(self) -> str:
        """The ranges of x1 and x2 (and of every other coordinate) over the second half of the run (the
        steady part of a long one), and the rotors' speeds over its last period."""
        if not len(self.time):
            return "empty run\n"
        n = len(self.time) // 2
        screen = self.screen
        parts = []
        for i, (c, unit) in enumerate(zip(screen.coordinates, screen.units)):
            x = self.q[n:, i] * 1e3
            parts.append(f"{c} in [{x.min():.3f}, {x.max():.3f}] {'mm' if unit == 'm' else 'mrad'}")
        text = f"w = {self.omega:g} rad/s: over the second half, " + ", ".join(parts) + "\n"
        if self.rotor is not None:
            last = max(1, round(2 * np.pi / self.omega / (self.time[1] - self.time[0]))) if len(self.time) > 1 else 1
            r = self.rotor[-last:]
            text += (f"over the last period, the rotor{'s' if r.shape[1] and np.any(r[:, 2] != r[:, 1]) else ''} on "
                     f"{'their' if self.drive == 'twin-motors' else 'its'} motor: rotor 1 at {r[:, 1].mean():.3f} rad/s "
                     f"(ripple {r[:, 1].min():.3f} to {r[:, 1].max():.3f}) for a converter at {r[-1, 0]:g} rad/s, "
                     f"phase difference {r[:, 3].mean():.4g} rad, motor torque {r[:, 4].mean():.2f} N m on average\n")
        return text

    def plot(self, ax=None):
        """Displacements, the panels' total force and the exciter force against time (and the other
        coordinates, and the rotors' speeds, where there are).

        Returns the matplotlib Figure (``ax``: the Axes to draw into, optional).
        """
        from .plotting import plot_time_series

        return plot_time_series(self, axes=ax)
