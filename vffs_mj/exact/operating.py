"""Operating-point quantities of an exact periodic orbit: amplitudes, accelerations and forces.

The quantities a designer reads off a running screen, from one period of the exact orbit
(:func:`vffs_mj.exact.periodic.orbit_time_series`): x1 is the main frame, x2 the relative motion of
the two frames (the shear springs' and the panels' elongation, the paper's B2) and x3 = x1 - x2
the floating frame's own displacement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import Params
from ..peaks import refined_max, refined_maxima
from ..physics import G
from ..protocol import Result
from ..results import OPERATING_COLUMNS, OPERATING_UNITS  # the table's columns: results owns them
from .periodic import PeriodicOrbit, PeriodMap, ScreenSystem, orbit_time_series

__all__ = ["G", "OPERATING_COLUMNS", "OPERATING_UNITS", "OperatingPoint", "operating_point", "pick_orbit",
           "operating_from_state", "peak"]


_SAMPLES = 2048


@dataclass(frozen=True)
class OperatingPoint(Result):
    """Peak quantities of one periodic orbit (SI units).

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one row, ``omega_rad_s``
    and the :data:`OPERATING_COLUMNS`; ``write(out)`` makes ``operating.csv`` and
    ``operating.png``. Made by :func:`operating_point`; each parameter is kept as the attribute
    of the same name.

    Parameters
    ----------
    omega : float
        Excitation frequency [rad/s].
    X3 : float
        Half peak-to-peak of the floating frame's displacement x3 = x1 - x2 [m].
    a1, a3, a2 : float
        Peak ``|x1''|``, ``|x3''| = |x1'' - x2''|`` and ``|x2''|`` [m/s^2] (main frame, floating frame,
        relative motion).
    F_foundation : float
        Peak ``|k1x x1 + c1x x1'|``, the force of the isolation springs on the foundation [N].
    F_shear : float
        Peak ``|k2x x2 + c2x x2'|``, the force in the shear springs [N].
    F_panel : float
        Peak tension of one panel [N]: the peak ``|Fk|`` of eq. (10) divided by count/2 (half the
        panels pull at a time); NaN without panels.
    stretched_fraction : float
        Fraction of the period with ``|x2| > e`` (the panels taut).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> op = vf.operating_point(vf.periodic_orbit(vf.Params.preset("paper"), 100.0))
    >>> op.value("a1_g")  # the main frame's peak acceleration [g]  # doctest: +SKIP
    """

    omega: float
    X3: float
    a1: float
    a3: float
    a2: float
    F_foundation: float
    F_shear: float
    F_panel: float
    stretched_fraction: float

    CSV_NAME = "operating.csv"
    PNG_NAME = "operating.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``operating.csv``: ``omega_rad_s``, then :data:`OPERATING_COLUMNS`."""
        return ("omega_rad_s", *OPERATING_COLUMNS)

    def table_rows(self) -> list[dict]:
        """One row: the frequency and :meth:`row`."""
        return [{"omega_rad_s": self.omega, **self.row()}]

    def summary(self) -> str:
        """The quantities, one a line, in their columns' units."""
        lines = [f"at w = {self.omega:g} rad/s ({self.omega / (2 * math.pi):.4g} Hz):"]
        lines += [f"  {col:<20} {value:.6g}" for col, value in self.row().items()]
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        """One line: the frequency, the accelerations in g and the largest force."""
        q = self.row()
        return (f"<OperatingPoint at w = {self.omega:g} rad/s: a1 {q['a1_g']:.3g} g, a3 {q['a3_g']:.3g} g, "
                f"F_foundation {q['F_foundation_N']:.4g} N, F_panel {q['F_panel_N']:.4g} N>")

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
        ax[1].bar(["foundation", "shear springs", "one panel"], [q[c] / 1e3 for c in forces], color="C1")
        ax[1].set_ylabel("peak force [kN]")
        for a in ax:
            a.grid(alpha=0.3, axis="y")
            a.tick_params(axis="x", labelsize=8)
        fig.suptitle(f"operating point at w = {self.omega:g} rad/s; the panels taut {100 * q['stretched_fraction']:.0f} % "
                     "of the period", fontsize=10)
        return fig

    def row(self) -> dict:
        """The :data:`OPERATING_COLUMNS` as numbers in their columns' units."""
        return {col: getattr(self, attr) * f for col, (attr, f) in OPERATING_UNITS.items()}

    def value(self, column: str) -> float:
        """One column's value in its unit (e.g. ``"a3_g"``)."""
        attr, f = OPERATING_UNITS[column]
        return getattr(self, attr) * f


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
        The floating frame's amplitude, peak accelerations and forces, and the stretched
        fraction of the period.

    Notes
    -----
    x3 = x1 - x2 and x3'' = x1'' - x2'' with the accelerations from eq. (9); the foundation force
    is that of the isolation springs, k1x x1 + c1x x1', the shear force k2x x2 + c2x x2', and one
    panel pulls with ``|Fk(x2)| / (count / 2)`` of eq. (10). The stretched fraction is exact: the
    durations of the segments outside ``|x2| <= e`` between the switching instants.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.periodic_orbit(vf.Params.preset("paper"), 100.0)
    >>> op = vf.operating_point(orbit)
    >>> op.F_panel  # peak tension of one panel [N]  # doctest: +SKIP
    """
    ts = orbit_time_series(orbit, n)
    return _from_series(orbit.params, orbit.omega, ts, orbit.state0)


def operating_from_state(params: Params, omega: float, state0, n: int = _SAMPLES,
                         pmap: PeriodMap | None = None, segments=None) -> OperatingPoint:
    """:func:`operating_point` of the periodic orbit through ``state0`` at phase 0 (no Newton).

    ``pmap`` and ``segments`` (the orbit's period map and the segments of its period, see
    :func:`vffs_mj.exact.periodic.orbit_time_series`) save computing them again when the caller has them.
    """
    orbit = _Bare(omega=float(omega), state0=np.asarray(state0, dtype=float), params=params)
    if pmap is None:
        pmap = PeriodMap(ScreenSystem(params), float(omega))
    if segments is None:
        _, _, segments = pmap.flow(orbit.state0, record=True)
    ts = orbit_time_series(orbit, n, pmap=pmap, segments=segments)
    return _from_series(params, omega, ts, orbit.state0, pmap=pmap, segments=segments)


@dataclass(frozen=True)
class _Bare:
    """The fields of a PeriodicOrbit that :func:`orbit_time_series` reads."""

    omega: float
    state0: np.ndarray
    params: Params


def _from_series(params: Params, omega: float, ts, state0, pmap: PeriodMap | None = None,
                 segments=None) -> OperatingPoint:
    s, p = params.screen, params.panels
    x3 = ts.x1 - ts.x2
    a3 = ts.a1 - ts.a2
    mid = 0.5 * (x3.max() + x3.min())
    # x3 of a symmetric orbit has no mean; the centring keeps others exact. Every peak of a periodic
    # sampled signal refined by parabolas at once (vffs_mj.peaks.refined_maxima, as peak()).
    X3, a1, a3_, a2, F_foundation, F_shear, F_k = refined_maxima(np.abs(np.array([
        x3 - mid, ts.a1, a3, ts.a2, s.k1x * ts.x1 + s.c1x * ts.v1, s.k2x * ts.x2 + s.c2x * ts.v2,
        ts.panel_force])), periodic=True).tolist()
    system = pmap.system if pmap is not None else ScreenSystem(params)
    if system.linear:
        stretched = float(np.mean(np.abs(ts.x2) > p.slack)) if p.count else 0.0
        if p.count and p.slack == 0.0:
            stretched = 1.0
    else:
        if pmap is None:
            pmap = PeriodMap(system, omega)
        if segments is None:
            _, _, segments = pmap.flow(np.asarray(state0, dtype=float), record=True)
        stretched = sum(seg.t1 - seg.t0 for seg in segments if seg.s != 0) / pmap.T
    F_panel = F_k / (p.count / 2) if p.count else math.nan
    return OperatingPoint(
        omega=float(omega),
        X3=X3,
        a1=a1,
        a3=a3_,
        a2=a2,
        F_foundation=F_foundation,
        F_shear=F_shear,
        F_panel=F_panel,
        stretched_fraction=float(stretched),
    )
