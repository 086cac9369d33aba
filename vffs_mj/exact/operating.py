"""Operating-point quantities of an exact periodic orbit: amplitudes, accelerations and forces.

The quantities a designer reads off a running screen, from one period of the exact orbit
(:func:`vffs_mj.exact.periodic.orbit_motion`): its screen's columns
(:meth:`vffs_mj.screens.Screen.quantities`), which every screen begins with B1, B2 and the
:data:`OPERATING_COLUMNS` (x1 the main frame along the deck, x2 the relative motion of the two
frames, the paper's B2, and x3 = x1 - x2 the floating frame's own displacement), and the planar
screen continues with its measuring points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..peaks import refined_max
from ..physics import G
from ..protocol import Result
from ..results import OPERATING_COLUMNS, OPERATING_UNITS  # the table's columns: results owns them
from ..screens import as_screen
from .periodic import PeriodicOrbit, PeriodMap, orbit_motion

__all__ = ["G", "OPERATING_COLUMNS", "OPERATING_UNITS", "OperatingPoint", "operating_point", "pick_orbit",
           "operating_from_state", "orbit_quantities", "orbit_tables", "peak"]


_SAMPLES = 2048


@dataclass(frozen=True)
class OperatingPoint(Result):
    """The quantities of one periodic orbit, in the units of their columns.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one row, ``omega_rad_s``
    and the screen's columns (:meth:`vffs_mj.screens.Screen.quantities`: B1_mm, B2_mm, the
    :data:`OPERATING_COLUMNS`, then a planar screen's measuring points); ``write(out)`` makes
    ``operating.csv`` and ``operating.png``. Made by :func:`operating_point`. The SI values of the
    operating columns are attributes as well (``op.a1`` [m/s^2], ``op.F_panel`` [N], ...).

    Parameters
    ----------
    omega : float
        Excitation frequency [rad/s].
    values : dict
        Column -> value in the column's unit.
    columns : tuple of str
        The columns in order.
    title : str
        The screen's name, for the figure.

    Attributes
    ----------
    X3 : float
        Half peak-to-peak of the floating frame's displacement x3 = x1 - x2 [m].
    a1, a3, a2 : float
        Peak ``|x1''|``, ``|x3''| = |x1'' - x2''|`` and ``|x2''|`` [m/s^2] (main frame, floating frame,
        relative motion, along the deck).
    F_foundation : float
        Peak resultant force of the isolation springs on the foundation [N] (the paper's screen:
        ``|k1x x1 + c1x x1'|``).
    F_shear : float
        Peak resultant force of the shear springs [N] (the paper's screen: ``|k2x x2 + c2x x2'|``).
    F_panel : float
        The largest panel's peak tension [N] (the paper's screen: the peak ``|Fk|`` of eq. 10
        divided by count/2, half the panels pulling at a time); NaN without panels.
    stretched_fraction : float
        Fraction of the period during which some panel pulls (the paper's screen: ``|x2| > e``).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> op = vf.operating_point(vf.periodic_orbit(vf.Params.preset("paper"), 100.0))
    >>> op.value("a1_g")  # the main frame's peak acceleration [g]  # doctest: +SKIP
    """

    omega: float
    values: dict = field(repr=False)
    columns: tuple = field(default=("B1_mm", "B2_mm", *OPERATING_COLUMNS), repr=False)
    title: str = ""

    CSV_NAME = "operating.csv"
    PNG_NAME = "operating.png"

    def __getattr__(self, name: str):
        for col, (attr, f) in OPERATING_UNITS.items():
            if attr == name:
                return self.values[col] / f
        if name in ("B1", "B2"):
            return self.values[f"{name}_mm"] * 1e-3
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``operating.csv``: ``omega_rad_s``, then the screen's columns."""
        return ("omega_rad_s", *self.columns)

    def table_rows(self) -> list[dict]:
        """One row: the frequency and :meth:`row`."""
        return [{"omega_rad_s": self.omega, **self.row()}]

    def summary(self) -> str:
        """B1 and B2, then every other quantity, one a line, in their columns' units."""
        lines = [f"at w = {self.omega:g} rad/s ({self.omega / (2 * math.pi):.4g} Hz):"]
        lines += [f"  {col:<28} {value:.6g}" for col, value in self.row().items()]
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        """One line: the frequency, the amplitudes, the accelerations in g and the largest force."""
        q = self.values
        return (f"<OperatingPoint at w = {self.omega:g} rad/s: B1 {q['B1_mm']:.4g} mm, B2 {q['B2_mm']:.4g} mm, "
                f"a1 {q['a1_g']:.3g} g, a3 {q['a3_g']:.3g} g, F_foundation {q['F_foundation_N']:.4g} N, "
                f"F_panel {q['F_panel_N']:.4g} N>")

    def plot(self, ax=None):
        """The peak accelerations [g] and forces [kN] as bars, side by side. Returns the Figure.

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw (a new figure otherwise).
        """
        from ..plotting import new_axes

        fig, ax = new_axes(ax, 1, 2, figsize=(8, 3.2))
        q = self.row()
        acc = ("a1_g", "a3_g", "a2_g")
        ax[0].bar(["main frame a1", "floating frame a3", "relative a2"], [q[c] for c in acc], color="C0")
        ax[0].set_ylabel("peak acceleration [g]")
        forces = ("F_foundation_N", "F_shear_N", "F_panel_N")
        ax[1].bar(["foundation", "shear springs", "largest panel"], [q[c] / 1e3 for c in forces], color="C1")
        ax[1].set_ylabel("peak force [kN]")
        for a in ax:
            a.grid(alpha=0.3, axis="y")
            a.tick_params(axis="x", labelsize=8)
        fig.suptitle(f"operating point at w = {self.omega:g} rad/s ({self.title}): B1 {q['B1_mm']:.3g} mm, "
                     f"B2 {q['B2_mm']:.3g} mm; some panel taut {100 * q['stretched_fraction']:.0f} % of the period",
                     fontsize=10)
        return fig

    def row(self) -> dict:
        """The columns as numbers in their units."""
        return {c: float(self.values[c]) for c in self.columns}

    def value(self, column: str) -> float:
        """One column's value in its unit (e.g. ``"a3_g"``)."""
        return float(self.values[column])


def peak(values: np.ndarray) -> float:
    """Largest |value| of a periodic sampled signal (the samples cover one period, the end point
    left out), refined by parabolas (:func:`vffs_mj.peaks.refined_max`)."""
    return refined_max(np.abs(np.asarray(values, dtype=float)), periodic=True)


def pick_orbit(orbits):
    """The orbit whose quantities a design reports among those coexisting at one operating point.

    The stable orbit of largest B2 (the worst case of the responses the screen can settle on),
    else, none being stable, the least unstable one (smallest largest multiplier); None for none.
    """
    if not orbits:
        return None
    stable = [o for o in orbits if o.stable]
    return max(stable, key=lambda o: o.B2) if stable else min(orbits, key=lambda o: o.max_multiplier)


def _point(orbit: PeriodicOrbit, values: dict) -> OperatingPoint:
    screen = as_screen(orbit.params)
    return OperatingPoint(omega=float(orbit.omega), values=values, columns=screen.columns, title=screen.title)


def operating_point(orbit: PeriodicOrbit, n: int = _SAMPLES) -> OperatingPoint:
    """The operating quantities of an exact periodic orbit.

    ``vf.operating_point`` is :func:`vffs_mj.exact.continuation.operating_point`, which also takes
    the parameters, a frequency and a branch.

    Parameters
    ----------
    orbit : PeriodicOrbit
        The orbit, e.g. from :func:`~vffs_mj.exact.periodic.periodic_orbit`.
    n : int
        Samples of the period (peaks refined by a parabola: relative error about (pi/n)^4).

    Returns
    -------
    OperatingPoint
        The screen's columns: the amplitudes, peak accelerations and forces, the stretched
        fraction of the period (and a planar screen's measuring points).

    Notes
    -----
    x3 = x1 - x2 and x3'' = x1'' - x2'' with the accelerations from the equations of motion; the
    foundation force is that of the isolation springs (k1x x1 + c1x x1' on the paper's screen),
    the shear force that of the shear springs (k2x x2 + c2x x2'), and a panel pulls with
    k_p max(h_p . q - e_p, 0) (``|Fk(x2)| / (count / 2)`` of eq. 10 on the paper's screen). B1, B2
    and the stretched fraction are exact: the extremes of the closed form and the durations of the
    segments in which some dead zone pulls.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.periodic_orbit(vf.Params.preset("paper"), 100.0)
    >>> op = vf.operating_point(orbit)
    >>> op.F_panel  # peak tension of one panel [N]  # doctest: +SKIP
    """
    return _point(orbit, as_screen(orbit.params).quantities(orbit_motion(orbit, n)))


def orbit_quantities(params, omega: float, state0, n: int = _SAMPLES, pmap: PeriodMap | None = None,
                     segments=None, orbit=None) -> dict:
    """The screen's columns (:meth:`vffs_mj.screens.Screen.quantities`) of the periodic orbit through
    ``state0`` at phase 0 (no Newton), in their units; ``pmap``, ``segments`` and ``orbit`` (the
    orbit's period map, the segments of its period and the orbit) save computing them again."""
    pmap = pmap or PeriodMap(params, float(omega))
    if orbit is None or segments is None:
        orbit, segments = _orbit_and_segments(pmap, state0)
    return pmap.system.screen.quantities(orbit_motion(orbit, n, pmap=pmap, segments=segments))


def operating_from_state(params, omega: float, state0, n: int = _SAMPLES, pmap: PeriodMap | None = None,
                         segments=None) -> OperatingPoint:
    """:func:`operating_point` of the periodic orbit through ``state0`` at phase 0 (no Newton).

    ``pmap`` (the orbit's period map) saves building it again when the caller has it.
    """
    pmap = pmap or PeriodMap(params, float(omega))
    orbit, segs = _orbit_and_segments(pmap, state0)
    values = pmap.system.screen.quantities(orbit_motion(orbit, n, pmap=pmap, segments=segments or segs))
    return _point(orbit, values)


def _orbit_and_segments(pmap: PeriodMap, state0):
    from .periodic import _orbit_and_segments as pair

    return pair(pmap, np.asarray(state0, dtype=float))


def orbit_tables(params, omegas, states, n: int | None = None):
    """The quantities and panel measures of the orbits through ``states`` (rows, at phase 0) at ``omegas``,
    each from ``n`` samples of its period (default the screen's :attr:`~vffs_mj.screens.Screen.orbit_samples`).

    Returns
    -------
    quantities : ndarray (k, c)
        The screen's columns after B1_mm and B2_mm, in their units (:meth:`vffs_mj.screens.Screen.quantities`).
    panels : ndarray (k, P, 3)
        Per orbit and panel: stretch amplitude [m], peak tension [N], fraction of the period pulling.
    """
    screen = as_screen(params)
    n = screen.orbit_samples if n is None else int(n)
    cols = screen.columns[2:]
    Q = np.empty((len(omegas), len(cols)))
    panels = np.empty((len(omegas), screen.n_panels, 3))
    maps: dict = {}
    motions = []
    for w, y in zip(omegas, states):
        pmap = maps.get(float(w)) or maps.setdefault(float(w), PeriodMap(params, float(w)))
        orbit, segments = _orbit_and_segments(pmap, y)
        motions.append(orbit_motion(orbit, n, pmap=pmap, segments=segments))
    for k, (q, pm) in enumerate(screen.measures_of(motions)):
        Q[k] = [q[c] for c in cols]
        panels[k] = np.column_stack([pm.stretch, pm.peak_force, pm.stretched_fraction]).reshape(screen.n_panels, 3)
    return Q, panels
