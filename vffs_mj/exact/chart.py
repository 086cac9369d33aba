"""The operating chart: curves of folds and of grazing in (w, a design parameter).

Mathematics
-----------
A fold of the frequency curve is an orbit where w turns back. With the half-period map H of
:mod:`vffs_mj.exact.periodic` (the orbits with the odd symmetry; on a screen without the
symmetry, gravity or one-sided zones, the full period map P), F(y0; w, lam) = H(y0) - y0 = 0
and J = dF/dy0 = -Phi_half - I is singular there. Every screen model's orbits are charted the same
way, with n = 2m states (4 for the paper's screen). The bordered system

    [ J    b ] [v]   [0]
    [ c^T  0 ] [g] = [1]

with fixed border vectors b and c has a solution g(y0; w, lam) that is smooth and vanishes
exactly where J is singular. b and c are the left and right singular vectors of J at the fold
the trace starts from. The folds form the curve G(z) = (F, g) = 0 in z = (y0, w, lam): five
equations in six unknowns. The curve is followed by pseudo-arclength continuation in scaled
unknowns, as the orbits themselves are in :mod:`vffs_mj.exact.continuation`. dF/dy0 = J is
exact, and the other columns of the Jacobian are forward differences.

Grazing. An orbit that touches the slack +-e from inside spends its whole period in the slack
region, where eq. (9)-(10) is linear (Fk = 0). It is therefore the harmonic response of the slack
system, q = q_s + Re(Z^-1 f w^2 e^(i w t)) with Z = K - w^2 M + i w C (eq. 13 without panels) and
q_s the static offset (gravity's sag), and it touches exactly where a dead zone's stretch reaches
its slack: |h . q_s| + |h . X(w; lam)| = e (the paper's screen: |X2(w; lam)| = e). The grazing curve
is this level set, found in closed form, not by continuation: the period map is only C^1 at
grazing, and a corrector's Jacobian straddles the kink there. For ``panels.slack`` it is
e = |X2(w)|; for another key the roots in w of |X2(w; lam)| - e(lam), by Brent's method on a fine
grid.

Step control. A step is taken when the corrector converges near its predictor (within half the
step: further off it has jumped to another branch), the tangent turns by less than 0.2, and the
chord's midpoint lies within :data:`INTERPOLATION_TOL` of the curve in w, estimated as
ds |t_new - t| / 8 in scaled units. A straight line between neighbours is then that close to the
curve (checked by the tests at the midpoints).

A cusp is where a fold curve turns back in lam. The two folds of the S-shaped frequency curve
meet there, and the bistable band between them closes. The cusp reported is the traced point
where lam turns back; the steps are short there (on the strong case 2.7e-8 m of slack from the
extreme that a bisection on the arclength finds). The trace goes on through the cusp. Its
points beyond are labelled as the other fold: each point is ``fold_lower`` or ``fold_upper`` by
the side of the cusp it lies on. Traces start from the folds of frequency curves at the range's
start, middle and end. A seed that lies on a curve already traced is skipped, and a trace stops
where it leaves the ranges or reaches another trace.

This module imports errors, files, params, physics, protocol and the exact periodic orbits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..checks import number, frequency, integer
from ..errors import ParamError, SimulationError
from ..files import write_table
from ..panel.columns import PANEL_COLUMNS, PANEL_TARGETS, crossing_rows, met_within, panel_quantities
from ..params import Params, check_orbit_key
from ..protocol import Result
from ..screens import as_screen
from .periodic import PeriodMap, system_of

__all__ = ["CHART_COLUMNS", "INTERPOLATION_TOL", "TARGET_VALUES", "BAND_VALUES", "ChartPoint", "OperatingChart",
           "operating_chart", "grazing_curve", "slack_amplitude", "target_curve", "bistable_intervals"]

INTERPOLATION_TOL = 0.01
"""Largest distance in w [rad/s] between a chart curve and the straight line between its neighbouring points."""

TARGET_VALUES = 41
"""Values of the parameter, evenly over its range, at which a chart's target curve is found."""

PANEL_TARGET_VALUES = 9
"""The same for a panel target (``mid_acc_rms_g``, ``mid_acc_p95_g``), each of whose orbits is a
panel simulation (:mod:`vffs_mj.panel.columns`): 9 values take 10-20 minutes on the paper's screen."""

PANEL_TARGET_SAMPLES = 12
"""Orbits of each frequency curve at which a panel target is evaluated before its sign changes are
bisected (:func:`vffs_mj.panel.columns.crossing_rows`)."""

BAND_VALUES = 41
"""Values of the parameter, evenly over its range, at which a chart's bistable band is found (the
frequency continuation at each: where two stable orbits coexist)."""

CHART_COLUMNS = ("curve", "omega_rad_s", "B1_mm", "B2_mm")
"""Columns of ``chart.csv`` after ``curve`` come the parameter's column (its key, SI) and these."""


@dataclass(frozen=True)
class ChartPoint:
    """A point of a chart curve: the orbit's state at phase 0, w [rad/s], the parameter [SI],
    the orbit's amplitudes [m]."""

    state0: np.ndarray = field(repr=False)
    omega: float
    value: float
    B1: float
    B2: float


class _CurveSystem:
    """G(z) = (H(y0) - y0, g) and its Jacobian for z = (y0, w, lam), g the bordered fold test."""

    def __init__(self, params: Params, key: str, scale: np.ndarray):
        self.params, self.key, self.scale = params, key, scale
        self.n = len(scale) - 2
        self.iw, self.il = self.n, self.n + 1
        self.base = system_of(params)
        self.symmetric = self.base.symmetric
        self.b = self.c = None

    def _map(self, omega: float, lam: float) -> PeriodMap:
        changed = self.params.replace(**{self.key: float(lam)})
        if self.key == "panels.slack" and lam > 0:  # the regions' modes do not depend on the slack: shared
            return PeriodMap(self.base.with_slack(changed), float(omega))
        return PeriodMap(changed, float(omega))

    def _parts(self, z):
        n = self.n
        y = np.asarray(z[:n], dtype=float)
        pm = self._map(z[self.iw], z[self.il])
        H, JH = pm.shoot(y, symmetric=self.symmetric)
        return pm, y, H - y, JH - np.eye(n)

    def border(self, z) -> None:
        _, _, _, J = self._parts(z)
        U, _, Vt = np.linalg.svd(J)
        self.b, self.c = U[:, -1].copy(), Vt[-1].copy()

    def _g(self, pm, y, J, lam) -> float:
        n = self.n
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n], M[n, :n] = J, self.b, self.c
        rhs = np.zeros(n + 1)
        rhs[n] = 1.0
        return float(np.linalg.solve(M, rhs)[n])

    def G(self, z) -> np.ndarray:
        pm, y, F, J = self._parts(z)
        return np.concatenate([F, [self._g(pm, y, J, z[self.il])]])

    def jacobian(self, z):
        """(G(z), dG/dz, (n + 1) x (n + 2))."""
        n = self.n
        z = np.asarray(z, dtype=float)
        pm, y, F, J = self._parts(z)
        G0 = np.concatenate([F, [self._g(pm, y, J, z[self.il])]])
        D = np.zeros((n + 1, n + 2))
        D[:n, :n] = J
        for j in range(n + 2):
            h = 1e-7 * max(abs(z[j]), self.scale[j])
            zp = z.copy()
            zp[j] += h
            if j < n:  # dF/dy0 is J already: only g's column
                pmp, yp, _, Jp = self._parts(zp)
                D[n, j] = (self._g(pmp, yp, Jp, zp[self.il]) - G0[n]) / h
            else:
                D[:, j] = (self.G(zp) - G0) / h
        return G0, D

    def point(self, z) -> ChartPoint:
        n = self.n
        try:
            orbit = self._map(z[self.iw], z[self.il]).orbit(np.asarray(z[:n], dtype=float))
            b1, b2 = float(orbit.B1), float(orbit.B2)
        except (SimulationError, ParamError):
            b1 = b2 = math.nan
        return ChartPoint(state0=np.array(z[:n], dtype=float), omega=float(z[self.iw]), value=float(z[self.il]),
                          B1=b1, B2=b2)

    def locate(self, z, fixed: int | None = None, tol: float = 1e-11, max_iter: int = 20) -> np.ndarray:
        """Newton on G = 0 with component ``fixed`` of z held (default the parameter; ``iw``: w)."""
        fixed = self.il if fixed is None else fixed
        z = np.array(z, dtype=float)
        free = [j for j in range(self.n + 2) if j != fixed]
        for _ in range(max_iter):
            G0, D = self.jacobian(z)
            dz = np.linalg.solve(D[:, free], -G0)
            z[free] += dz
            if np.linalg.norm(dz / self.scale[free]) <= tol:
                return z
        raise SimulationError(f"no fold found near w = {z[self.iw]:.6g} rad/s, {self.key} = {z[self.il]:.6g}")

    def correct(self, a, t, ds, D_a=None):
        """The point on the curve at pseudo-arclength ``ds`` from a along t, with its Jacobian
        (z, D) or None. Chord Newton: the Jacobian of the predictor, refreshed once if that does
        not converge; a point further than half the step from the predictor has jumped to another
        branch and is refused."""
        S = self.scale
        u_pred = a / S + ds * t
        z = u_pred * S
        try:
            for refresh in range(2):
                _, D = self.jacobian(z) if (D_a is None or refresh) else (None, D_a)
                A = np.vstack([D * S, t])
                for _ in range(10):
                    G0 = self.G(z)
                    du = np.linalg.solve(A, -np.concatenate([G0, [t @ (z / S - u_pred)]]))
                    z = z + du * S
                    if np.linalg.norm(du) <= 1e-10:
                        if np.linalg.norm(z / S - u_pred) > 0.5 * ds:
                            return None
                        _, D = self.jacobian(z)
                        return z, D
        except (ParamError, SimulationError, np.linalg.LinAlgError):
            pass  # a wild step (a negative frequency or slack): a shorter one
        return None


def _null(D) -> np.ndarray:
    return np.linalg.svd(D)[2][-1]


def _trace(system: _CurveSystem, z0, direction: float, box, others, max_points: int,
           ds0: float = 0.02, ds_min: float = 1e-6, ds_max: float = 0.2):
    """Pseudo-arclength from z0 towards ``direction`` in lam: (points z, index of a cusp or None,
    complete, message). ``box`` = (lo, hi, w_lo, w_hi); ``others``: scaled points already traced."""
    S = system.scale
    iw, il = system.iw, system.il
    lo, hi, w_lo, w_hi = box
    zs = [np.array(z0, dtype=float)]
    _, D = system.jacobian(zs[0])
    t = _null(D * S)
    if t[il] * direction < 0:
        t = -t
    ds, cusp, message, complete = ds0, None, f"stopped after {max_points} points", False
    while len(zs) < max_points:
        a = zs[-1]
        got = system.correct(a, t, ds, D)
        ok = got is not None
        if ok:
            z, D_new = got
            t_new = _null(D_new * S)
            if t_new @ t < 0:
                t_new = -t_new
            turn = float(np.linalg.norm(t_new - t))
            # the chord's midpoint departs from the curve by about ds |dt| / 8 (scaled units)
            ok = turn <= 0.2 and S[iw] * ds * turn / 8 <= INTERPOLATION_TOL
        if not ok:
            if ds <= ds_min:
                message = f"the corrector fails at {system.key} = {a[il]:.6g}, w = {a[iw]:.6g} rad/s"
                break
            ds = max(0.5 * ds, ds_min)
            continue
        if not (lo <= z[il] <= hi and w_lo <= z[iw] <= w_hi):
            zs.append(z)  # the first point outside: the curve leaves the chart between it and the last
            message, complete = "left the chart's ranges", True
            break
        if t_new[il] * t[il] < 0 and cusp is None:
            cusp = len(zs) if abs(z[il] - zs[0][il]) > abs(a[il] - zs[0][il]) else len(zs) - 1
        zs.append(z)
        t, D = t_new, D_new
        if others is not None and len(others) and len(zs) > 3:
            if np.min(np.linalg.norm(others - z / S, axis=1)) < 0.5 * ds:
                message, complete = "reached a curve already traced", True
                break
        ds = min(ds * 1.5, ds_max)
    return zs, cusp, complete, message


@dataclass(frozen=True, eq=False)
class OperatingChart(Result):
    """Fold and grazing curves of the exact periodic orbits in (w, ``key``).

    The chart shows where the response is single-valued, where it can jump (between the fold
    curves) and where the panels pull (beyond the grazing curve).

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is ``chart.csv`` (``curve``, the
    key's column [SI], :data:`CHART_COLUMNS`); ``write(out)`` adds ``cusps.csv`` and the figure
    ``chart.png``. Made by :func:`operating_chart`; each parameter is kept as the attribute of the
    same name.

    Parameters
    ----------
    params : Params
        The screen the chart starts from (``key`` takes the chart's values).
    key : str
        The dotted key of the parameter (SI values).
    bounds, omega_range : (float, float)
        The chart's ranges of the parameter and of w [rad/s].
    curves : tuple of (str, tuple of ChartPoint)
        Labelled stretches: ``fold_lower`` (at each value the fold at the lower frequency),
        ``fold_upper``, ``grazing``; in the order traced.
    cusps : tuple of ChartPoint
        Where a fold curve turns back in the parameter: the bistable band closes there.
    messages : tuple of str
        How each trace ended.
    operating : float or None
        An operating frequency to mark [rad/s]; the figure marks the parameter values at which
        it crosses the fold and grazing curves (its margins).
    target : (str, float) or None
        A column of the screen's output and its value (in the column's unit): the chart's
        ``target`` curves are where a stable orbit meets it (:func:`target_curve`).
    bands : tuple of (float, tuple of (float, float))
        At :data:`BAND_VALUES` values of the parameter, the frequency intervals [rad/s] where two
        stable orbits coexist (:func:`bistable_intervals`): the bistable band, wherever the folds
        that bound it lie (one of them may be outside the chart's frequencies).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> stiff = vf.Params.preset("paper").replace(**{"panels.k3": 5e6})
    >>> chart = vf.operating_chart(stiff, "panels.slack", 0.025, 0.035, (80.0, 150.0))
    >>> slack, omega = chart.curve("fold_lower")  # [m], [rad/s]
    """

    params: Params
    key: str
    bounds: tuple
    omega_range: tuple
    curves: tuple
    cusps: tuple
    messages: tuple = ()
    operating: float | None = None
    target: tuple | None = None
    bands: tuple = ()

    CSV_NAME = "chart.csv"
    PNG_NAME = "chart.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``chart.csv``: ``curve``, the key's column, then w, B1 and B2, and ``piece``
        (which stretch of that curve a point lies on: the grazing curve's two branches, a fold
        curve's traces, the target's curves, numbered from 1)."""
        return ("curve", self.key, *CHART_COLUMNS[1:], "piece")

    def pieces(self) -> list[tuple[str, int, tuple]]:
        """(curve, piece number from 1, points) of every stretch, in the order traced."""
        seen: dict = {}
        out = []
        for label, pts in self.curves:
            seen[label] = seen.get(label, 0) + 1
            out.append((label, seen[label], pts))
        return out

    def table_rows(self) -> list[dict]:
        """The rows of ``chart.csv``: every point of every curve, in the order traced."""
        return [{"curve": label, self.key: f"{p.value:.9g}", "omega_rad_s": f"{p.omega:.9g}",
                 "B1_mm": f"{p.B1 * 1e3:.6g}", "B2_mm": f"{p.B2 * 1e3:.6g}", "piece": k}
                for label, k, pts in self.pieces() for p in pts]

    def cusp_rows(self) -> list[dict]:
        """The rows of ``cusps.csv``: the key's value, w [rad/s] and B2 [mm] of each cusp."""
        return [{self.key: f"{c.value:.9g}", "omega_rad_s": f"{c.omega:.9g}", "B2_mm": f"{c.B2 * 1e3:.6g}"}
                for c in self.cusps]

    def other_files(self, out: Path) -> list[Path]:
        """``cusps.csv`` (:meth:`cusp_rows`) and ``bistable.csv`` (the key's value and each interval of
        the band there, ``omega_from_rad_s`` to ``omega_to_rad_s``)."""
        rows = [{self.key: f"{v:.9g}", "omega_from_rad_s": f"{a:.9g}", "omega_to_rad_s": f"{b:.9g}"}
                for v, intervals in self.bands for a, b in intervals]
        return [write_table(out / "cusps.csv", (self.key, "omega_rad_s", "B2_mm"), self.cusp_rows()),
                write_table(out / "bistable.csv", (self.key, "omega_from_rad_s", "omega_to_rad_s"), rows)]

    def bistable(self, omega, value) -> np.ndarray:
        """Whether two stable orbits coexist at (``omega`` [rad/s], ``value`` of the key): the frequency
        continuation at each value asked (:func:`bistable_intervals`), exactly, not the band drawn."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        values = np.broadcast_to(np.asarray(value, dtype=float), omega.shape)
        out = np.zeros(omega.shape, dtype=bool)
        cache: dict = {}
        for k, (w, v) in enumerate(zip(omega.ravel(), values.ravel())):
            if v not in cache:
                cache[v] = bistable_intervals(self.params, self.key, float(v), *self.omega_range)
            out.flat[k] = any(a <= w <= b for a, b in cache[v])
        return out

    def curve(self, label: str) -> tuple[np.ndarray, np.ndarray]:
        """(parameter values, w) of every point labelled ``label``, in the order traced."""
        pts = [p for lab, ps in self.curves if lab == label for p in ps]
        return np.array([p.value for p in pts]), np.array([p.omega for p in pts])

    def plot(self, ax=None):
        """The (w, parameter) plane: fold curves, the bistable band between them shaded, the
        grazing curve, cusps, and the operating frequency if given. Returns the figure."""
        from ..plotting import plot_operating_chart

        return plot_operating_chart(self, ax=ax)

    def summary(self) -> str:
        """The ranges, the points of each curve, each cusp, the bistable band and the target curve (how
        each fold trace ended is in :attr:`messages`)."""
        lo, hi = self.bounds
        lines = [f"operating chart in {self.key} over [{lo:g}, {hi:g}] and w over "
                 f"[{self.omega_range[0]:g}, {self.omega_range[1]:g}] rad/s: "
                 + ", ".join(f"{label} {len(pts)} points" for label, pts in self.curves)]
        for c in self.cusps:
            lines.append(f"  cusp at {self.key} = {c.value:.6g}, w = {c.omega:.6g} rad/s, B2 = {c.B2 * 1e3:.4g} mm: "
                         "the bistable band closes there")
        banded = [v for v, intervals in self.bands if intervals]
        if self.bands:
            lines.append(f"  bistable (two stable responses, a jump possible) at {len(banded)} of {len(self.bands)} "
                         f"values of {self.key}" + (f", {min(banded):.6g} to {max(banded):.6g}" if banded else
                                                    ": nowhere in the chart's ranges (single-valued)"))
        if self.target is not None:
            found = sum(len(pts) for label, pts in self.curves if label == "target")
            n_sought = PANEL_TARGET_VALUES if self.target[0] in PANEL_TARGETS else TARGET_VALUES
            lines.append(f"  target curve: where a stable orbit has {self.target[0]} = {self.target[1]:g}: "
                         + (f"{found} points (sought at {n_sought} values of {self.key})" if found else
                            "no stable orbit in the chart's ranges meets it"))
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        return (f"<OperatingChart in {self.key}: {sum(len(p) for _, p in self.curves)} points on "
                f"{len(self.curves)} curve(s), {len(self.cusps)} cusp(s)>")


def slack_amplitude(params, omega) -> np.ndarray:
    """The largest reach of a dead zone's stretch in the slack screen's harmonic response,
    max over the zones of |h . q_s| + |h . X(w)| [m] (the paper's screen: |X2(w)| of eq. 13 without
    panels)."""
    screen = as_screen(params)
    z = screen.zones
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if not z.count:
        return np.zeros(len(w))
    X = screen.linear_response(w)
    reach = np.abs(X @ z.rows.T) + np.abs(z.rows @ screen.static_offset())[None, :]
    return reach.max(axis=1)


def _grazing_margin(params) -> callable:
    """f(w) = max over the zones of (reach - slack) of the slack response [m]: zero where an orbit grazes."""
    screen = as_screen(params)
    z = screen.zones
    offset = np.abs(z.rows @ screen.static_offset())

    def f(w):
        X = screen.linear_response(np.atleast_1d(w))
        return (np.abs(X @ z.rows.T) + offset[None, :] - z.slack[None, :]).max(axis=1)

    return f


def grazing_curve(params, key: str, lo: float, hi: float, w_lo: float, w_hi: float,
                  n: int = 400) -> list[list[ChartPoint]]:
    """The points of (w, ``key``) where the orbit touches a slack, the slack response's reach equal to
    it (:func:`slack_amplitude`), as connected pieces (a piece per stretch inside the range, or per
    root in w)."""
    from scipy.optimize import brentq

    pieces: list[list[tuple[float, float]]] = []
    if not as_screen(params).zones.count:
        return []
    if key == "panels.slack":
        w = np.linspace(w_lo, w_hi, 20 * n + 1)
        e = slack_amplitude(params, w)
        keep = (e >= lo) & (e <= hi)
        run: list[tuple[float, float]] = []
        for inside, a, b in zip(keep, w, e):
            if inside:
                run.append((float(a), float(b)))
            elif run:
                pieces.append(run)
                run = []
        if run:
            pieces.append(run)
    else:
        branches: dict[int, list[tuple[float, float]]] = {}
        w = np.linspace(w_lo, w_hi, 4 * n + 1)
        for lam in np.linspace(lo, hi, n):
            p = params.replace(**{key: float(lam)})
            margin = _grazing_margin(p)
            f = margin(w)
            crossings = np.nonzero(np.signbit(f[:-1]) != np.signbit(f[1:]))[0]
            for rank, k in enumerate(crossings):
                root = brentq(lambda x: float(margin(x)[0]), w[k], w[k + 1], xtol=1e-12)
                branches.setdefault(rank, []).append((root, float(lam)))
        pieces = [branches[r] for r in sorted(branches)]
    out = []
    base = system_of(params)
    for piece in pieces:
        pts = []
        for w_, v in piece:
            changed = params.replace(**{key: v})
            # a slack changes no region's modes: the screen's system shared (ScreenSystem.with_slack)
            pm = PeriodMap(base.with_slack(changed) if key == "panels.slack" and v > 0 else changed, w_)
            y = pm.guess()
            screen = pm.system.screen
            Y = pm.Y[pm.system.signs[pm.system.slack_code]]
            pts.append(ChartPoint(state0=y, omega=float(w_), value=float(v), B1=float(abs(Y[screen.main])),
                                  B2=float(abs(Y[screen.relative]))))
        out.append(pts)
    return out


def _seeds(params: Params, key: str, value: float, omega_range):
    """States of the folds of the frequency curve at ``key = value``."""
    from .continuation import continue_frequency

    try:
        curve = continue_frequency(params.replace(**{key: float(value)}), *omega_range)
    except SimulationError as exc:
        curve = getattr(exc, "partial", None)
        if curve is None:
            return []
    return [(b.omega, np.concatenate([curve.state0[b.index], [curve.omega[b.index], value]]))
            for b in curve.events("fold")]


def operating_chart(params: Params, key: str, lo: float, hi: float, omega_range=(1.0, 150.0),
                    operating: float | None = None, max_points: int = 600, target=None,
                    panel_record=None) -> OperatingChart:
    """The fold and grazing curves of the exact periodic orbits in (w, ``key``).

    Parameters
    ----------
    params : Params
        The screen; every value but ``key`` stays fixed.
    key : str
        A dotted parameter key (``panels.slack``, ``panels.k3``, ...).
    lo, hi : float
        The range of ``key`` [SI units of the key], ``lo < hi``.
    omega_range : (float, float)
        The chart's frequencies [rad/s].
    operating : float, optional
        An operating frequency to mark on the figure [rad/s].
    max_points : int
        Most points of each trace of a fold curve (a trace that reaches it stops there).
    target : (str, float), optional
        A column of the screen's output (any of :attr:`vffs_mj.screens.Screen.columns`, e.g.
        ``("a1_g", 4.5)`` or the planar screen's ``("feed_main_normal_mm", 4.0)``) and its value in
        the column's unit: the chart adds the curves where a stable orbit meets it
        (:func:`target_curve`); or a panel target, ``("mid_acc_rms_g", 30.0)`` or
        ``("mid_acc_p95_g", 80.0)`` (simulated: :data:`PANEL_TARGET_VALUES` values, minutes each).
    panel_record : PanelRecord, optional
        The record of a panel target (:class:`~vffs_mj.panel.columns.PanelRecord` by default).

    Returns
    -------
    OperatingChart
        The fold curves (``fold_lower``, ``fold_upper``), the grazing curve, the target curves, the
        cusps and how each trace ended.

    Raises
    ------
    ParamError
        For a key or a value :meth:`Params.replace` rejects, ``lo >= hi`` or a frequency range
        that is not 0 < min < max.

    Notes
    -----
    A fold is where the symmetric orbits' half-period shooting function F = H(y0) - y0 has a
    singular Jacobian; the folds are continued as the zeros of F and a bordered fold test in
    (y0, w, lam). Traces start from the folds of the frequency curves at ``lo``, the middle and
    ``hi``. The grazing curve is where the slack screen's harmonic response (eq. 13 without
    panels) has the amplitude ``|X2| = e``, found in closed form.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> stiff = vf.Params.preset("paper").replace(**{"panels.k3": 5e6})
    >>> chart = vf.operating_chart(stiff, "panels.slack", 0.025, 0.035, (80.0, 150.0), operating=115.0)
    >>> fig = chart.plot()
    """
    from .continuation import _amplitude_scale, state_scale

    check_orbit_key(key, "the operating chart's exact orbits")
    lo, hi = (number(v, "vary", f"SI unit of {key}") for v in (lo, hi))
    try:
        w_lo, w_hi = (frequency(w, "omega range") for w in omega_range)
    except TypeError:
        raise ParamError(f"omega_range = {omega_range!r}: expected (MIN, MAX) [rad/s]", "omega") from None
    max_points = integer(max_points, "max_points", 2)
    if operating is not None:
        operating = frequency(operating, "operating")
    for v in (lo, hi):
        params.replace(**{key: v})  # validates the key and the range
    if not lo < hi:
        raise ParamError(f"vary '{key}={lo:g}:{hi:g}': MIN must be below MAX", "vary")
    if not 0 < w_lo < w_hi:
        raise ParamError(f"omega range {w_lo:g}:{w_hi:g}: need 0 < MIN < MAX [rad/s]", "omega")
    if target is not None:
        target = _check_target(params, target)
    ends = [system_of(params.replace(**{key: v})) for v in (lo, hi)]
    if ends[0].symmetric != ends[1].symmetric:
        raise ParamError(f"vary '{key}={lo:g}:{hi:g}': the screen's symmetry changes over the range", "vary")
    a = max(_amplitude_scale(sys_, [w_lo, w_hi]) for sys_ in ends)
    w_mid = 0.5 * (w_lo + w_hi)
    scale = np.concatenate([state_scale(ends[0], a, w_mid), [(w_hi - w_lo) / 15.0, (hi - lo) / 15.0]])
    box = (lo, hi, w_lo, w_hi)
    traced: list[np.ndarray] = []
    curves, cusps, messages = [], [], []
    for value in (lo, 0.5 * (lo + hi), hi):
        seeds = sorted(_seeds(params, key, value, (w_lo, w_hi)), key=lambda s: s[0])
        for rank, (w, z) in enumerate(seeds):
            system = _CurveSystem(params, key, scale)
            try:
                system.border(z)
                z0 = system.locate(z)
            except (SimulationError, ParamError, np.linalg.LinAlgError):
                messages.append(f"fold near w = {w:.5g} rad/s at {key} = {value:g}: not located")
                continue
            others = np.array(traced) if traced else None
            if others is not None and np.min(np.linalg.norm(others - z0 / scale, axis=1)) < 0.1:
                continue  # on a curve already traced
            label = "fold_lower" if rank == 0 else "fold_upper"
            other = "fold_upper" if label == "fold_lower" else "fold_lower"
            for direction in (-1.0, 1.0):
                zs, cusp, complete, message = _trace(system, z0, direction, box, others, max_points)
                pts = [system.point(zz) for zz in zs]  # in the order traced, from z0 outwards
                if cusp is not None:
                    cusps.append(pts[cusp])
                    pieces = [(label, pts[:cusp + 1]), (other, pts[cusp:])]
                else:
                    pieces = [(label, pts)]
                if direction > 0:  # z0 is the first point of the other direction's trace already
                    pieces[0] = (pieces[0][0], pieces[0][1][1:])
                curves += [(lab, tuple(ps)) for lab, ps in pieces if ps]
                messages.append(f"{label} from w = {z0[system.iw]:.5g} rad/s at {key} = {value:g}, "
                                f"{'down' if direction < 0 else 'up'} in {key}: {message}")
                traced.extend(zz / scale for zz in zs)
    for piece in grazing_curve(params, key, lo, hi, w_lo, w_hi):
        curves.append(("grazing", tuple(piece)))
    if target is not None:
        curves += [("target", tuple(piece))
                   for piece in target_curve(params, key, lo, hi, w_lo, w_hi, *target, panel_record=panel_record)]
    bands = tuple((float(v), tuple(bistable_intervals(params, key, float(v), w_lo, w_hi)))
                  for v in np.linspace(lo, hi, BAND_VALUES))
    return OperatingChart(params=params, key=key, bounds=(lo, hi), omega_range=(w_lo, w_hi), curves=tuple(curves),
                          cusps=tuple(cusps), messages=tuple(messages), operating=operating, target=target,
                          bands=bands)


def bistable_intervals(params, key: str, value: float, w_lo: float, w_hi: float) -> list[tuple[float, float]]:
    """The frequency intervals in [w_lo, w_hi] where two or more stable periodic orbits coexist at
    ``key = value``: the frequency curve continued from 0.5 w_lo to 2 w_hi (through every fold: a
    branch inside the range may be reached only through a fold beyond it), its stable stretches as
    intervals in w, and where two of them overlap, cut to the range."""
    from .continuation import continue_frequency

    p = params.replace(**{key: float(value)})
    try:
        c = continue_frequency(p, 0.5 * float(w_lo), 2.0 * float(w_hi))
    except SimulationError as exc:
        c = getattr(exc, "partial", None)
        if c is None:
            return []
    w, stable = np.asarray(c.omega, dtype=float), np.asarray(c.stable, dtype=bool)
    runs, start = [], None
    for k in range(len(w)):
        if stable[k] and start is None:
            start = k
        if start is not None and (not stable[k] or k == len(w) - 1):
            end = k if stable[k] else k - 1
            if end > start:
                runs.append((float(w[start:end + 1].min()), float(w[start:end + 1].max())))
            start = None
    # where two stable stretches overlap in w
    edges = sorted({x for r in runs for x in r})
    out: list[tuple[float, float]] = []
    for a, b in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (a + b)
        if sum(lo_ <= mid <= hi_ for lo_, hi_ in runs) >= 2:
            if out and abs(out[-1][1] - a) <= 1e-12 * max(1.0, a):
                out[-1] = (out[-1][0], b)
            else:
                out.append((a, b))
    return [(max(a, w_lo), min(b, w_hi)) for a, b in out if b > w_lo and a < w_hi]


def _check_target(params, target) -> tuple[str, float]:
    """(column, value) of a chart's target after checking both against the screen's columns and the
    panel targets."""
    screen = as_screen(params)
    columns = (*screen.columns, *(PANEL_TARGETS if screen.n_panels else ()))
    try:
        column, value = target
        value = float(value)
    except (TypeError, ValueError):
        raise ParamError(f"target {target!r}: expected (COLUMN, VALUE), e.g. ('a1_g', 4.5)", "target") from None
    if column not in columns:
        import difflib

        close = difflib.get_close_matches(str(column), list(columns), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ParamError(f"target column '{column}'{hint}: allowed: {', '.join(columns)}", "target")
    if not math.isfinite(value):
        raise ParamError(f"target {column} = {value!r}: the value must be finite", "target")
    return str(column), value


def _column_of(params, omega, states, column: str, record=None) -> np.ndarray:
    """The values of one of the screen's columns on the orbits through ``states`` at ``omega``
    (a panel column on ``record``, :class:`~vffs_mj.panel.columns.PanelRecord` by default)."""
    from .operating import orbit_tables

    screen = as_screen(params)
    if column in PANEL_COLUMNS:
        return np.array([panel_quantities(params, float(w), y, record)[column] for w, y in zip(omega, states)])
    if column in ("B1_mm", "B2_mm"):
        i = screen.main if column == "B1_mm" else screen.relative
        # the amplitudes of the orbits themselves (their exact extremes)
        orbits = [PeriodMap(params, float(w)).orbit(np.asarray(y)) for w, y in zip(omega, states)]
        return np.array([0.5 * (o.hi[i] - o.lo[i]) * 1e3 for o in orbits])
    Q, _ = orbit_tables(params, np.asarray(omega, dtype=float), np.asarray(states, dtype=float))
    return Q[:, list(screen.columns[2:]).index(column)]


def target_curve(params, key: str, lo: float, hi: float, w_lo: float, w_hi: float, column: str, value: float,
                 n: int | None = None, panel_record=None) -> list[list[ChartPoint]]:
    """The curves in (w, ``key``) where a stable periodic orbit has ``column`` = ``value``.

    At ``n`` values of the parameter, evenly over [lo, hi], the frequency curve over [w_lo, w_hi]
    is continued (:func:`vffs_mj.exact.continuation.continue_frequency`) and the column evaluated
    on its orbits; wherever it crosses ``value`` between two neighbouring stable orbits the
    crossing is found by regula falsi in w on exact orbits (Newton from the neighbours' states)
    to 1e-9 of the value. The k-th crossing at each parameter value (in w) makes the k-th curve.

    A panel target (:mod:`vffs_mj.panel.columns`, a simulation an orbit) is evaluated at
    :data:`PANEL_TARGET_SAMPLES` orbits of each frequency curve and bisected to neighbouring
    orbits (:func:`~vffs_mj.panel.columns.crossing_rows`), at :data:`PANEL_TARGET_VALUES` values of
    the parameter unless ``n`` is given, and refined until the target lies within the statistic's
    95 % interval (or 0.1 % of the value).

    Returns
    -------
    list of list of ChartPoint
        The curves, each in increasing parameter.
    """
    from .continuation import continue_frequency
    from .periodic import periodic_orbit

    column, value = _check_target(params, (column, value))
    panel = column in PANEL_COLUMNS
    if n is None:
        n = PANEL_TARGET_VALUES if panel else TARGET_VALUES
    by_rank: dict[int, list[ChartPoint]] = {}
    for lam in np.linspace(float(lo), float(hi), int(n)):
        p = params.replace(**{key: float(lam)})
        try:
            cont = continue_frequency(p, w_lo, w_hi)
        except SimulationError:
            continue
        if len(cont.omega) < 2:
            continue
        if panel:
            def at(i, p=p, cont=cont):
                if not cont.stable[i]:
                    return math.nan  # a crossing is sought between stable orbits only
                return float(_column_of(p, [cont.omega[i]], [cont.state0[i]], column, panel_record)[0]) - value

            f = crossing_rows(len(cont.omega), at, PANEL_TARGET_SAMPLES)
        else:
            f = _column_of(p, cont.omega, cont.state0, column) - value
        crossings = []
        for k in np.nonzero((f[:-1] * f[1:] < 0) & cont.stable[:-1] & cont.stable[1:])[0]:
            point = _refine_target(p, column, value, cont.omega[k:k + 2], cont.state0[k:k + 2], f[k:k + 2],
                                   periodic_orbit, record=panel_record)
            if point is not None:
                crossings.append(ChartPoint(state0=point.state0, omega=point.omega, value=float(lam), B1=point.B1,
                                            B2=point.B2))
        for rank, cp in enumerate(sorted(crossings, key=lambda c: c.omega)):
            by_rank.setdefault(rank, []).append(cp)
    return [by_rank[r] for r in sorted(by_rank)]


def _refine_target(params, column, value, w, states, f, periodic_orbit, tol: float = 1e-9, max_iter: int = 30,
                   record=None):
    """The orbit between two stable orbits at w[0], w[1] (values f of column - value of opposite
    signs) where the column meets the value: regula falsi (Illinois) in w."""
    (wa, wb), (ya, yb), (fa, fb) = w, states, f
    best = None
    for _ in range(max_iter):
        s = fa / (fa - fb)
        wm = wa + s * (wb - wa)
        orbit = periodic_orbit(params, float(wm), state0=ya + s * (yb - ya))
        if not orbit.converged or not orbit.stable:
            return best
        best = orbit
        if column in PANEL_TARGETS:  # a panel statistic: met within its record's interval
            q = panel_quantities(params, float(wm), orbit.state0, record)
            fm, met = q[column] - value, met_within(q, column, value)
        else:
            fm = float(_column_of(params, [wm], [orbit.state0], column)[0]) - value
            met = abs(fm) <= tol * max(abs(value), 1e-12)
        if met or abs(wb - wa) <= 1e-12 * wm:
            return orbit
        if np.signbit(fm) == np.signbit(fa):
            wa, ya, fa = wm, orbit.state0, fm
            fb = fb / 2
        else:
            wb, yb, fb = wm, orbit.state0, fm
            fa = fa / 2
    return best
