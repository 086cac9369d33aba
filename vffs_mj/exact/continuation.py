"""Pseudo-arclength continuation of the periodic orbits of eq. (9)-(10), with bifurcation location.

Mathematics
-----------
The periodic orbits of eq. (9)-(10) at a value lam of the continued scalar (the excitation
frequency w, or one design parameter at fixed w) are the zeros of the shooting function

    F(y0, lam) = P(y0; lam) - y0,            F : R^4 x R -> R^4,

with P the period map of :mod:`vffs_mj.exact.periodic` (closed form, exact monodromy Phi = dP/dy0).
The zeros form curves in R^5. In scaled unknowns z = (y0 / S, lam / L) (S: displacement and
velocity scales, L: a scale of lam, both fixed for a run) the curve is followed by
pseudo-arclength continuation: from a point z_k with unit tangent t_k (the null vector of
dF/dz, oriented like the previous one), the predictor z_k + ds t_k is corrected by Newton's
method on

    F(z) = 0,   t_k . (z - z_k - ds t_k) = 0,

whose Jacobian [[dF/dz], [t_k]] stays regular at folds, where dF/dy0 = Phi - I is singular. dF/dlam
is a forward difference. The step ds shrinks when the corrector fails or needs many iterations,
or when the tangent turns by more than a set angle, and grows when the corrector converges in
at most two iterations; it is bounded by a floor and a ceiling.

Symmetric orbits. The curve through the low-frequency response consists of orbits with the odd
symmetry y(t + T/2) = -y(t) of eq. (9)-(10). By default the shooting function is the
half-period one, F = -y(T/2; y0) - y0, whose Jacobian is -Phi_half - I with Phi_half the
monodromy over half a period; the full monodromy is Phi = Phi_half^2, so the multipliers are
mu = lambda^2 for the eigenvalues lambda of Phi_half. A multiplier mu = +1 comes either from
lambda = -1 (a fold: -Phi_half - I is singular and w turns back) or from lambda = +1 (a
symmetry-breaking pitchfork, invisible to the half-period problem, which continues straight
through it on the symmetric branch). A symmetric orbit cannot have a single real multiplier
below -1 (lambda would be imaginary, and come with its conjugate); it can period-double only
through a complex pair of Phi_half crossing the unit circle at +-i.

Events between two accepted points are detected from test functions and located by regula
falsi (Illinois) or bisection on the arclength, each trial point being corrected on the same
hyperplanes as above:

* fold (turning point): the lam-component of the tangent changes sign; there a real multiplier
  goes through +1, so det(Phi - I) changes sign as well;
* symmetry breaking (pitchfork): det(Phi_half - I) changes sign (symmetric runs), or
  det(Phi - I) changes sign while lam does not turn back (full-period runs);
* period doubling: det(Phi + I) changes sign (a real multiplier through -1);
* Neimark-Sacker: a complex pair of multipliers crosses the unit circle (the test is
  max |mu| - 1 over the complex multipliers; it jumps where a pair turns real, so a sign change
  counts only where the located point brings it to zero, see ``NS_RESIDUAL``);
* grazing: the cyclic sequence of regions of the orbit changes (an extreme of x2 touches +-e).
  When the stability differs on the two sides of the located grazing point, the multipliers
  have jumped across the unit circle there (the period map is only C^1 at grazing, with a
  square-root-like singularity of its derivative): the event is flagged ``stability_change``
  and the sign changes of the smooth test functions across it are attributed to it.

Every orbit at given values (``solutions_at``) is found during the run: wherever a step
crosses a requested value, Newton's method at that value starts from the state interpolated
between the step's ends, and when it fails or lands on another branch, regula falsi on the
arclength (with corrected trial points) brings the start close enough first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError, SimulationError
from ..params import Params
from ..files import write_table
from ..protocol import Result
from ..results import BIFURCATION_COLUMNS, CSV_COLUMNS, Curve, bifurcation_row, curve_rows
from .periodic import (
    PeriodicOrbit,
    PeriodMap,
    ScreenSystem,
    newton,
)

__all__ = [
    "BIFURCATION_TYPES",
    "ContinuationSettings",
    "Bifurcation",
    "ContinuationResult",
    "SolutionsAt",
    "continue_frequency",
    "continue_parameter",
    "solutions_at",
]

BIFURCATION_TYPES = ("fold", "period_doubling", "neimark_sacker", "symmetry_breaking", "grazing")


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control of the pseudo-arclength continuation (arclength in scaled unknowns).

    Parameters
    ----------
    ds0, ds_min, ds_max : float
        First, smallest and largest step. With the default scales a step of 1 is a change of
        the continued value by 1/15 of its range, or of an amplitude by its scale.
    max_angle : float
        Largest angle between successive tangents [rad].
    max_drift : float
        Largest distance of the corrected point from the predictor, as a fraction of the step.
    max_iter : int
        Corrector iterations before the step is halved.
    tol : float
        Corrector tolerance on the scaled Newton update (the error after that update is of its
        square).
    rel_residual : float
        Relative residual |P(y0) - y0| / |y0| (weights of PeriodMap.scale) required of every
        row; a row above it gets one more Newton step at its fixed value.
    max_points : int
        Most points on the curve.
    locate_tol : float
        Events are located to this fraction of the step that contains them.
    grazing_window : float
        A stability change at a smooth crossing closer than this (scaled arclength; 1e-3 is
        about 0.01 rad/s over 1-150 rad/s) to a grazing point is attributed to the grazing:
        past grazing the multipliers of a continuous piecewise-linear system grow like the
        square root of the distance, with a coefficient that grows with k3, so for a stiff
        panel they jump across the unit circle there.
    corner_steps : bool
        Where the corrector fails at the step floor, try longer steps across a corner of the
        curve before giving up (for piecewise-smooth maps such as the MuJoCo model's; the exact
        map does not need it).
    """

    ds0: float = 0.05
    ds_min: float = 1e-7
    ds_max: float = 0.25
    max_angle: float = 0.25
    max_drift: float = 0.25
    max_iter: int = 8
    tol: float = 1e-8
    rel_residual: float = 1e-11
    max_points: int = 3000
    locate_tol: float = 1e-7
    grazing_window: float = 1e-3
    corner_steps: bool = False


@dataclass(frozen=True, eq=False)
class Bifurcation:
    """A located event on a continued curve.

    Attributes
    ----------
    type : str
        One of "fold", "period_doubling", "neimark_sacker", "symmetry_breaking", "grazing".
    omega : float
        Excitation frequency [rad/s].
    value : float
        The continued value (w itself, or the parameter) at the event.
    B1, B2 : float
        Exact amplitudes (half peak-to-peak) there [m].
    multipliers : ndarray (4,) complex
        Floquet multipliers at the located point.
    index : int
        The event lies between rows ``index`` and ``index + 1`` of the curve.
    stability_change : bool
        The orbit's stability differs on the two sides of the event.
    detail : str
        For grazing: what the multipliers did across it ("+1", "-1", "complex", or the type of
        the smooth crossing attributed to the grazing), and "not located to tolerance" when the
        bisection could not shrink the bracket (the event then lies between rows ``index`` and
        ``index + 1`` only). For neimark_sacker: "not located to tolerance" when the stability
        changes between the two rows and the NS test changes sign there, but jumps (a complex
        pair turns real off the unit circle) instead of crossing zero: the step holds a crossing
        it does not resolve, and the reported point and multipliers are not on it.
    """

    type: str
    omega: float
    value: float
    B1: float
    B2: float
    multipliers: np.ndarray
    index: int
    stability_change: bool
    detail: str = ""


@dataclass(frozen=True, eq=False)
class ContinuationResult(Result):
    """A continued curve of periodic orbits, ordered along the arclength.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is the columns of
    ``sweep.csv`` (method ``periodic``), after a column of the continued parameter when that is
    not w; ``write(out)`` makes ``continuation.csv``, ``bifurcations.csv`` and ``continuation.png``.

    Attributes
    ----------
    parameter : str
        "omega" or the dotted key of the continued parameter.
    value : ndarray
        The continued value along the curve.
    omega : ndarray
        Excitation frequency [rad/s].
    B1, B2, B1_h1, B2_h1 : ndarray
        Exact and first-harmonic amplitudes [m].
    beta1, beta2 : ndarray
        Phase lags of the first harmonics [rad].
    harmonics : ndarray (n, 2, 3)
        Harmonic amplitudes at w, 2w, 3w of x1 (row 0) and x2 (row 1) [m].
    stable : ndarray of bool
    max_multiplier : ndarray
    multipliers : ndarray (n, 4) complex
    state0 : ndarray (n, 4)
        States at exciter phase 0.
    n_switches : ndarray of int
        Switches per period.
    asymmetry : ndarray
        Distance from the odd symmetry (see ``PeriodicOrbit.asymmetry``).
    bifurcations : tuple of Bifurcation
    complete : bool
        The curve reached the end of the range.
    message : str
        Why the continuation stopped early ("" when complete).
    params : Params or None
        The parameters at the curve's first point (the continued one takes its own values along it).
    """

    parameter: str
    value: np.ndarray
    omega: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    B1_h1: np.ndarray
    B2_h1: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray
    harmonics: np.ndarray
    stable: np.ndarray
    max_multiplier: np.ndarray
    multipliers: np.ndarray
    state0: np.ndarray
    n_switches: np.ndarray
    asymmetry: np.ndarray
    bifurcations: tuple
    complete: bool
    message: str = ""
    params: Params | None = None

    CSV_NAME = "continuation.csv"
    PNG_NAME = "continuation.png"

    def events(self, type: str) -> tuple:
        """The bifurcations of one type."""
        return tuple(b for b in self.bifurcations if b.type == type)

    def as_curve(self):
        """The curve as a :class:`~vffs_mj.results.Curve` of method ``periodic`` (in curve order)."""
        return Curve(method="periodic", direction="", omega=self.omega, B1=self.B1, B2=self.B2, beta1=self.beta1,
                     beta2=self.beta2, B1_h1=self.B1_h1, B2_h1=self.B2_h1, stable=self.stable,
                     max_multiplier=self.max_multiplier)

    def _key_column(self) -> tuple[str, ...]:
        return () if self.parameter == "omega" else (self.parameter,)

    def table_columns(self) -> tuple[str, ...]:
        return (*self._key_column(), *CSV_COLUMNS)

    def table_rows(self) -> list[dict]:
        rows = curve_rows(self.as_curve())
        if self.parameter == "omega":
            return list(rows)
        return [{self.parameter: f"{v:.9g}", **row} for v, row in zip(self.value, rows)]

    def bifurcation_columns(self) -> tuple[str, ...]:
        return (*BIFURCATION_COLUMNS, *self._key_column())

    def bifurcation_rows(self) -> list[dict]:
        """Rows of ``bifurcations.csv``; the continued parameter's value in the last column."""
        key = self._key_column()
        return [{**bifurcation_row("periodic", b), **({key[0]: f"{b.value:.9g}"} if key else {})}
                for b in self.bifurcations]

    def other_files(self, out) -> list:
        return [write_table(out / "bifurcations.csv", self.bifurcation_columns(), self.bifurcation_rows())]

    def plot(self, ax=None):
        """B1 and B2 along the curve against the continued value, unstable parts dashed, events
        marked; returns the figure (``ax``: two Axes, optional)."""
        from ..plotting import plot_continuation

        return plot_continuation(self, axes=ax)

    def summary(self) -> str:
        """The range, the number of (stable) orbits, each event, and why it stopped if it did."""
        unit = " rad/s" if self.parameter == "omega" else ""
        if not len(self.value):
            return f"{self.parameter}: no orbit\n"
        lines = [f"{self.parameter} from {self.value[0]:.6g} to {self.value[-1]:.6g}{unit}"
                 + ("" if self.parameter == "omega" else f" at w = {self.omega[0]:g} rad/s")
                 + f": {len(self.value)} orbits, {int(np.sum(self.stable))} stable"]
        for b in self.bifurcations:
            lines.append(f"  {b.type:<18} {self.parameter} = {b.value:.6g}  B2 = {b.B2 * 1e3:.4g} mm"
                         + ("  (stability changes)" if b.stability_change else ""))
        if not self.complete:
            lines.append(f"  incomplete: {self.message}")
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        """One line: what was continued, over what, how many orbits and events."""
        if not len(self.value):
            return f"<ContinuationResult in {self.parameter}: no orbit>"
        return (f"<ContinuationResult in {self.parameter}: {len(self.value)} orbits, {self.value.min():.4g}-"
                f"{self.value.max():.4g}, {len(self.bifurcations)} event(s)"
                + ("" if self.complete else ", incomplete") + ">")


# ----------------------------------------------------------------------------------------------
def _signature(regions) -> tuple:
    """Cyclic sequence of regions of an orbit, independent of where the period starts."""
    seq = [r for k, r in enumerate(regions) if k == 0 or r != regions[k - 1]]
    if len(seq) > 1 and seq[0] == seq[-1]:
        seq = seq[:-1]
    if not seq:
        return ()
    rotations = [tuple(seq[i:] + seq[:i]) for i in range(len(seq))]
    return min(rotations)


@dataclass
class _Point:
    z: np.ndarray  # scaled unknowns (y0 / S, lam / L)
    tangent: np.ndarray
    orbit: PeriodicOrbit
    signature: tuple
    det_minus: float  # det(Phi - I)
    det_plus: float  # det(Phi + I)
    det_sb: float  # symmetric runs: det(Phi_half - I); otherwise det(Phi - I)


class _Curve:
    """The shooting function in scaled unknowns for a family lam -> PeriodMap."""

    def __init__(self, make_map, S, L, settings: ContinuationSettings, symmetric: bool):
        self.symmetric = symmetric
        self.make_map = make_map
        self.S = np.asarray(S, dtype=float)
        self.L = float(L)
        self.settings = settings
        self._cache = (None, None)

    def pmap(self, lam: float) -> PeriodMap:
        if self._cache[0] != lam:
            self._cache = (lam, self.make_map(lam))
        return self._cache[1]

    def evaluate(self, z):
        """F(z) = (P(y0) - y0) / S, its Jacobian (4 x 5) and the monodromy."""
        S, L = self.S, self.L
        y, lam = z[:4] * S, z[4] * L
        pm = self.pmap(lam)
        yT, Phi = pm.shoot(y, self.symmetric)
        h = 1e-7 * max(abs(lam), L)
        yT2, _ = self.make_map(lam + h).shoot(y, self.symmetric)
        J = np.empty((4, 5))
        J[:, :4] = (Phi - np.eye(4)) * S[None, :] / S[:, None]
        J[:, 4] = (yT2 - yT) / h * L / S
        return (yT - y) / S, J, Phi, pm

    def correct(self, z_pred, t, ds=None):
        """Newton on F = 0, t . (z - z_pred) = 0. Returns (z, J, iterations) or None.

        A step that does not reduce the residual is halved (up to six times): near a grazing
        point of a stiff panel the map's derivative changes over a tiny distance and full
        Newton steps can cycle. The iterate may not wander further than max(4 ds, 0.1) from
        the predictor (scaled).
        """
        st = self.settings
        reach = 0.1 if ds is None else max(4 * ds, 0.1)

        def residual(z):
            F, J, _, _ = self.evaluate(z)
            G = np.concatenate([F, [t @ (z - z_pred)]])
            return G, J

        z = z_pred.copy()
        try:
            G, J = residual(z)
        except (SimulationError, ParamError):
            return None
        for it in range(1, st.max_iter + 1):
            try:
                dz = np.linalg.solve(np.vstack([J, t]), -G)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dz)):
                return None
            if np.linalg.norm(dz) <= st.tol:
                return z + dz, J, it
            size = np.linalg.norm(G)
            step = 1.0
            for _ in range(7):
                z_try = z + step * dz
                if np.linalg.norm(z_try - z_pred) <= reach:
                    try:
                        G_try, J_try = residual(z_try)
                    except (SimulationError, ParamError):
                        G_try = None
                    if G_try is not None and np.linalg.norm(G_try) < size:
                        break
                step *= 0.5
            else:
                return None
            z, G, J = z_try, G_try, J_try
        return None

    def tangent(self, J, previous):
        A = np.vstack([J, previous])
        t = np.linalg.solve(A, np.concatenate([np.zeros(4), [1.0]]))
        t /= np.linalg.norm(t)
        return t if t @ previous >= 0 else -t

    def point(self, z, J, previous_t) -> _Point:
        lam = z[4] * self.L
        pm = self.pmap(lam)
        y0 = z[:4] * self.S
        orbit = pm.orbit(y0, converged=True)
        if orbit.residual > self.settings.rel_residual:
            # one more Newton step at fixed lam, so that the row is a fixed point to rounding
            G, DG = pm.shoot(y0, self.symmetric)
            y0 = y0 - np.linalg.solve(DG - np.eye(4), G - y0)
            orbit = pm.orbit(y0, converged=True)
            z = np.concatenate([y0 / self.S, [z[4]]])
        Phi, I = orbit.monodromy, np.eye(4)
        t = self.tangent(J, previous_t)
        det_minus = float(np.linalg.det(Phi - I))
        det_sb = float(np.linalg.det(orbit.half_monodromy - I)) if self.symmetric else det_minus
        return _Point(z=z, tangent=t, orbit=orbit, signature=_signature(orbit.regions),
                      det_minus=det_minus, det_plus=float(np.linalg.det(Phi + I)), det_sb=det_sb)


def _stable(p: _Point) -> bool:
    return p.orbit.stable


def _ns_test(p: _Point) -> float:
    mu = p.orbit.multipliers
    cplx = mu[np.abs(mu.imag) > 1e-9 * np.abs(mu)]
    return float(np.abs(cplx).max() - 1.0) if len(cplx) else math.nan


NS_RESIDUAL = 1e-3
"""A sign change of the Neimark-Sacker test is reported only where the located point brings the
test below this fraction of its larger end value. The test jumps where a complex pair turns
into two real multipliers (or two reals into a pair) off the unit circle; across such a jump
it changes sign with no pair crossing the circle, and the regula falsi converges onto the jump,
where the test keeps the size of the jump. Measured before this check on the 99 located sign
changes of the screens of ``analysis/neimark_sacker.py --search`` with 0.3 to 0.01 x the paper's
damping (192 screens): 89 crossings, at most 4.5e-6 of the larger end value; 3 jumps, at least
0.04; 7 located points without a complex pair."""


def _ns_crossing(p: _Point, fa: float, fb: float) -> bool:
    """Whether the point located for a sign change (fa, fb) of the NS test is a crossing of the
    unit circle by a complex pair, not a jump of the test."""
    f = _ns_test(p)
    return math.isfinite(f) and abs(f) <= NS_RESIDUAL * max(abs(fa), abs(fb))


def _tests(p: _Point) -> dict:
    return {"fold": p.tangent[4], "+1": p.det_minus, "-1": p.det_plus, "sb": p.det_sb,
            "ns": _ns_test(p)}


class _Tracer:
    def __init__(self, curve: _Curve, name: str, settings: ContinuationSettings):
        self.curve = curve
        self.name = name
        self.settings = settings
        self.points: list[_Point] = []
        self.events: list[Bifurcation] = []
        self.target_values = np.array([])  # values at which every orbit is wanted
        self.targets = np.array([])  # the same, scaled
        self.hits: list = []  # (target index, PeriodicOrbit or None)

    def targets_between(self, la: float, lb: float):
        """Indices of the targets t with la < t <= lb or lb <= t < la (each crossing once)."""
        t = self.targets
        lo, hi = min(la, lb), max(la, lb)
        if lb >= la:
            return np.nonzero((t > lo) & (t <= hi))[0]
        return np.nonzero((t >= lo) & (t < hi))[0]

    def hit(self, a: _Point, z_b, s_b: float, k: int):
        """Record the orbit at target k (None when it cannot be polished)."""
        value = float(self.target_values[k])
        y = self.intersect(a, z_b, s_b, value / self.curve.L)
        if y is None:
            self.hits.append((k, None))
            return
        pm = self.curve.pmap(value)
        self.hits.append((k, pm.orbit(y)))

    # --- trial points between two accepted ones ------------------------------------------------
    def _trial(self, a: _Point, s: float):
        res = self.curve.correct(a.z + s * a.tangent, a.tangent)
        if res is None:
            return None
        z, J, _ = res
        return self.curve.point(z, J, a.tangent)

    def _locate(self, a: _Point, b_s: float, f, fa: float, fb: float):
        """Regula falsi (Illinois) on s in (0, b_s) for the continuous test f(point)."""
        lo, hi = 0.0, b_s
        best = None
        tol = self.settings.locate_tol * b_s
        for _ in range(60):
            if hi - lo <= tol:
                break
            s = hi - fb * (hi - lo) / (fb - fa) if fb != fa and np.isfinite(fa * fb) else 0.5 * (lo + hi)
            if not (lo < s < hi):
                s = 0.5 * (lo + hi)
            p = self._trial(a, s)
            if p is None:
                break
            fs = f(p)
            best = p
            if not math.isfinite(fs):
                s_mid = 0.5 * (lo + hi)
                p = self._trial(a, s_mid)
                if p is None or not math.isfinite(f(p)):
                    break
                s, fs, best = s_mid, f(p), p
            if fs == 0.0:
                break
            if np.signbit(fs) == np.signbit(fa):
                lo, fa = s, fs
                fb = fb / 2
            else:
                hi, fb = s, fs
                fa = fa / 2
        return best

    def _locate_grazing(self, a: _Point, b: _Point, b_s: float):
        """Bisection on s for the change of the region sequence.

        The trial points are corrected but not evaluated in full (only their region sequence);
        the two points that bracket the grazing are. Returns (left, right, s_left, s_right).
        """
        lo, hi = 0.0, b_s
        z_lo = z_hi = None
        tol = self.settings.locate_tol * b_s
        curve = self.curve
        for _ in range(60):
            if hi - lo <= tol:
                break
            s = 0.5 * (lo + hi)
            res = curve.correct(a.z + s * a.tangent, a.tangent)
            if res is None:
                break
            z, J, _ = res
            pm = curve.pmap(z[4] * curve.L)
            _, _, segs = pm.flow(z[:4] * curve.S, record=True)
            if _signature(tuple(seg.s for seg in segs)) == a.signature:
                lo, z_lo = s, (z, J)
            else:
                hi, z_hi = s, (z, J)
        left = a if z_lo is None else curve.point(*z_lo, a.tangent)
        right = b if z_hi is None else curve.point(*z_hi, a.tangent)
        self._graze_located = hi - lo <= tol
        return left, right, lo, hi

    def _event(self, kind: str, p: _Point, index: int, change: bool, detail: str = ""):
        o = p.orbit
        lam = p.z[4] * self.curve.L
        self.events.append(Bifurcation(type=kind, omega=o.omega, value=float(lam), B1=o.B1, B2=o.B2,
                                       multipliers=o.multipliers, index=index,
                                       stability_change=change, detail=detail))

    def _smooth_events(self, a: _Point, b: _Point, s_b: float) -> list:
        """Events of the smooth test functions between a and b: a list of (type, point, detail).

        A sign change of the NS test whose located point is no crossing of the unit circle
        (:func:`_ns_crossing`: the test jumped) is dropped, unless the stability differs between
        a and b and no other event was found between them: then it is kept with the detail
        "not located to tolerance" (the step holds a change of stability through complex
        multipliers that it does not resolve).
        """
        ta, tb = _tests(a), _tests(b)
        found = []

        def crossed(key):
            fa, fb = ta[key], tb[key]
            return math.isfinite(fa) and math.isfinite(fb) and np.signbit(fa) != np.signbit(fb)

        fold = crossed("fold")
        checks = [("fold", fold, lambda q: q.tangent[4], "fold"),
                  ("symmetry_breaking", crossed("sb") and (self.curve.symmetric or not fold),
                   lambda q: q.det_sb, "sb"),
                  ("period_doubling", crossed("-1"), lambda q: q.det_plus, "-1"),
                  ("neimark_sacker", crossed("ns"), _ns_test, "ns")]
        for kind, hit, f, key in checks:
            if hit:
                p = self._locate(a, s_b, f, ta[key], tb[key])
                if p is None:
                    continue
                if key != "ns" or _ns_crossing(p, ta[key], tb[key]):
                    found.append((kind, p, ""))
                elif _stable(a) != _stable(b) and not found:
                    found.append((kind, p, "not located to tolerance"))
        return found

    def intersect(self, a: _Point, z_b: np.ndarray, s_b: float, target: float):
        """The state at lam = target (scaled) on the curve between a and z_b (a's step s_b).

        Newton at fixed lam from the linear interpolation first; when it fails or lands
        further from the interpolation than the two points are apart (another branch), regula
        falsi on the arclength with corrected trial points brings the start close enough.
        Returns the state y0 [m, m/s] or None.
        """
        curve = self.curve
        S = curve.S
        la, lb = a.z[4], z_b[4]
        frac = 0.5 if lb == la else (target - la) / (lb - la)
        guess = a.z[:4] + frac * (z_b[:4] - a.z[:4])
        span = float(np.linalg.norm(z_b[:4] - a.z[:4]))
        pm = curve.pmap(target * curve.L)

        def polish(z4, near):
            y, _, _, ok, _ = newton(pm, z4 * S, symmetric=curve.symmetric, max_iter=12)
            if ok and np.linalg.norm(y / S - z4) <= near:
                return y
            return None

        y = polish(guess, span + 1e-12)
        if y is not None:
            return y
        lo, hi, flo, fhi = 0.0, s_b, la - target, lb - target
        for _ in range(40):
            s = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
            if not (lo < s < hi):
                s = 0.5 * (lo + hi)
            res = curve.correct(a.z + s * a.tangent, a.tangent)
            if res is None:
                return None
            z = res[0]
            f = z[4] - target
            if abs(f) <= 1e-6 * (hi - lo) or abs(f) <= 1e-12 * max(1.0, abs(target)):
                return polish(z[:4], max(10 * abs(f), 1e-9))
            if np.signbit(f) == np.signbit(flo):
                lo, flo = s, f
                fhi /= 2
            else:
                hi, fhi = s, f
                flo /= 2
        return None

    def _crossing_kind(self, a: _Point, b: _Point) -> str:
        ta, tb = _tests(a), _tests(b)
        kinds = []
        if np.signbit(ta["+1"]) != np.signbit(tb["+1"]):
            kinds.append("+1")
        if np.signbit(ta["-1"]) != np.signbit(tb["-1"]):
            kinds.append("-1")
        if _stable(a) != _stable(b) and not kinds:
            kinds.append("complex")
        return ",".join(kinds)

    def detect(self, a: _Point, b: _Point, s_b: float, index: int):
        """Locate every event between the accepted points a and b (b = a's step of s_b).

        A grazing point splits the interval: the smooth test functions are searched on either
        side of it. A stability change across the grazing bracket, or at a smooth crossing
        within ``grazing_window`` of arclength from it, is a grazing-induced loss (or gain) of
        stability: it is reported on the grazing event (``stability_change``, ``detail`` = what
        the multipliers crossed) instead of as a separate event.
        """
        if a.signature == b.signature:
            for kind, p, note in self._smooth_events(a, b, s_b):
                self._event(kind, p, index, _stable(a) != _stable(b), note)
            return
        left, right, s_lo, s_hi = self._locate_grazing(a, b, s_b)
        window = self.settings.grazing_window
        change = _stable(left) != _stable(right)
        detail = self._crossing_kind(left, right) if change else ""
        before = self._smooth_events(a, left, s_lo) if left is not a else []
        after = []
        if right is not b:
            s_rb = float(right.tangent @ (b.z - right.z))
            if s_rb > 0:
                after = self._smooth_events(right, b, s_rb)
        kept = []
        candidates = [("before", left, e) for e in before] + [("after", right, e) for e in after]
        for side, ref, (kind, p, note) in candidates:
            near = float(np.linalg.norm(p.z - ref.z)) <= window
            flips = _stable(a if side == "before" else right) != _stable(left if side == "before" else b)
            if near and kind != "fold" and flips:
                change = True
                detail = ",".join(x for x in (detail, kind) if x)
            else:
                kept.append((kind, p, side, note))
        for kind, p, side, note in kept:
            if side == "before":
                self._event(kind, p, index, _stable(a) != _stable(left), note)
        graze_point = left if _stable(left) else right
        if not self._graze_located:
            # a trial point failed (e.g. a near-corner of the curve at the grazing point of a
            # stiff panel): the grazing lies between these two points only
            detail = ",".join(x for x in (detail, "not located to tolerance") if x)
        self._event("grazing", graze_point, index, change, detail)
        for kind, p, side, note in kept:
            if side == "after":
                self._event(kind, p, index, _stable(right) != _stable(b), note)


def _corner(curve: _Curve, tracer: _Tracer, a: _Point, settings: ContinuationSettings):
    """Step across a corner of the curve, where the corrector fails at the step floor.

    A period map that is only piecewise smooth in y0 (a fixed-step integration of the
    piecewise-linear panel force: its stages cross x2 = +-e) has a curve of zeros with corners;
    one near a fold can turn the curve back by more than 90 degrees, where no hyperplane
    normal to the old tangent meets it. Steps of 10 to 10,000 times the floor are tried along
    the tangent, then along the tangent reflected in lam (the curve turning back); the first
    corrected point that does not lie back along the curve already traced is accepted, its
    tangent oriented away from ``a``, and a fold is
    recorded at ``a`` when w turned back across the step and the regula falsi found none.
    Returns the step to go on with, or None.
    """
    back = a.tangent.copy()
    back[4] = -back[4]  # the curve turning back in lam: the tangent reflected in lam
    tries = [(k * settings.ds_min, t) for t in (a.tangent, back) for k in (10.0, 100.0, 1000.0, 10000.0)]
    for ds, t in tries:
        res = curve.correct(a.z + ds * t, t, ds)
        if res is None:
            continue
        z, J, _ = res
        away = z - a.z
        if float(np.linalg.norm(away)) <= 0.0:
            continue
        if len(tracer.points) > 1:
            # not back along the curve already traced (the chord to the last point at least as
            # far from a as the new one)
            dist = float(np.linalg.norm(away))
            back_z = next((q.z for q in reversed(tracer.points[:-1]) if np.linalg.norm(q.z - a.z) >= dist),
                          tracer.points[0].z)
            seg = back_z - a.z
            u = float(np.clip(away @ seg / max(float(seg @ seg), 1e-300), 0.0, 1.0))
            if np.linalg.norm(away - u * seg) < 0.3 * np.linalg.norm(away):
                continue
        p = curve.point(z, J, away / np.linalg.norm(away))
        index = len(tracer.points) - 1
        before = len(tracer.events)
        tracer.detect(a, p, ds, index)
        turned = np.signbit(a.tangent[4]) != np.signbit(p.tangent[4])
        if turned and not any(e.type == "fold" for e in tracer.events[before:]):
            tracer._event("fold", a, index, _stable(a) != _stable(p), "corner of the curve")
        tracer.points.append(p)
        return ds
    return None


def _run(curve: _Curve, lam0: float, lam_end: float, y_guess, name: str,
         settings: ContinuationSettings, targets=None):
    direction = 1.0 if lam_end >= lam0 else -1.0
    L = curve.L
    pm = curve.pmap(lam0)
    y0 = pm.guess() if y_guess is None else np.asarray(y_guess, dtype=float)
    y0, _, it, ok, res = newton(pm, y0, symmetric=curve.symmetric)
    if not ok:
        raise SimulationError(f"no periodic orbit found at the start, {name} = {lam0:.6g} (Newton failed)")
    tracer = _Tracer(curve, name, settings)
    if targets is not None:
        tracer.target_values = np.asarray(targets, dtype=float)
        tracer.targets = tracer.target_values / L
        for k in np.nonzero(tracer.target_values == lam0)[0]:
            tracer.hits.append((k, pm.orbit(y0)))
    z = np.concatenate([y0 / curve.S, [lam0 / L]])
    _, J, _, _ = curve.evaluate(z)
    e5 = np.zeros(5)
    e5[4] = direction
    first = curve.point(z, J, e5)
    tracer.points.append(first)
    ds = settings.ds0
    message = ""
    complete = False
    lam_stop = lam_end / L
    lam_start = lam0 / L
    while len(tracer.points) < settings.max_points:
        a = tracer.points[-1]
        res = curve.correct(a.z + ds * a.tangent, a.tangent, ds)
        ok = res is not None
        if ok:
            z, J, it = res
            t_new = curve.tangent(J, a.tangent)
            angle = math.acos(min(1.0, abs(float(t_new @ a.tangent))))
            # the corrector must stay near the predictor: a long way off it has jumped to
            # another branch (typically across a grazing point)
            drift = float(np.linalg.norm(z - a.z - ds * a.tangent)) / ds
            ok = (angle <= settings.max_angle and drift <= settings.max_drift) or ds <= settings.ds_min
        if not ok:
            if ds <= settings.ds_min and settings.corner_steps:
                corner = _corner(curve, tracer, a, settings)
                if corner is not None:
                    ds = corner
                    continue
            if ds <= settings.ds_min:
                o = a.orbit
                message = (f"continuation stopped at {name} = {a.z[4] * L:.6g}, w = {o.omega:.6g} rad/s, "
                           f"B2 = {o.B2 * 1e3:.4g} mm: the corrector fails at the step floor "
                           f"{settings.ds_min:g}")
                break
            ds = max(ds * 0.5, settings.ds_min)
            continue
        lam_new = z[4]
        beyond = (lam_new - lam_stop) * direction > 0
        before = (lam_new - lam_start) * direction < 0
        if beyond or before:
            # land exactly on the end of the range: intersect the step with lam = end
            target = lam_stop if beyond else lam_start
            for k in tracer.targets_between(a.z[4], target):
                tracer.hit(a, z, ds, k)
            y_e = tracer.intersect(a, z, ds, target)
            if y_e is not None:
                z_e = np.concatenate([y_e / curve.S, [target]])
                _, J_e, _, _ = curve.evaluate(z_e)
                p = curve.point(z_e, J_e, a.tangent)
                tracer.detect(a, p, float(a.tangent @ (p.z - a.z)), len(tracer.points) - 1)
                tracer.points.append(p)
            complete = beyond
            if not beyond:
                message = (f"the curve turned back and left the range at its start, {name} = "
                           f"{target * L:.6g}, without reaching {lam_end:.6g}")
            break
        p = curve.point(z, J, a.tangent)
        tracer.detect(a, p, ds, len(tracer.points) - 1)
        for k in tracer.targets_between(a.z[4], z[4]):
            tracer.hit(a, z, ds, k)
        tracer.points.append(p)
        if it <= 3:
            ds = min(ds * 1.6, settings.ds_max)
        elif it >= 6:
            ds = max(ds * 0.6, settings.ds_min)
    else:
        o = tracer.points[-1].orbit
        message = (f"continuation stopped after {settings.max_points} points at {name} = "
                   f"{tracer.points[-1].z[4] * L:.6g}, w = {o.omega:.6g} rad/s, B2 = {o.B2 * 1e3:.4g} mm")
    result = _result(tracer, name, complete, message)
    if not complete:
        err = SimulationError(message)
        err.partial = result
        raise err
    if targets is not None:
        return result, tracer.hits
    return result


def _result(tracer: _Tracer, name: str, complete: bool, message: str) -> ContinuationResult:
    pts = tracer.points
    orbits = [p.orbit for p in pts]
    L = tracer.curve.L
    events = sorted(tracer.events, key=lambda b: (b.index, abs(b.value - pts[b.index].z[4] * L)))
    return ContinuationResult(
        parameter=name,
        value=np.array([p.z[4] * L for p in pts]),
        omega=np.array([o.omega for o in orbits]),
        B1=np.array([o.B1 for o in orbits]),
        B2=np.array([o.B2 for o in orbits]),
        B1_h1=np.array([o.B1_h1 for o in orbits]),
        B2_h1=np.array([o.B2_h1 for o in orbits]),
        beta1=np.array([o.beta1 for o in orbits]),
        beta2=np.array([o.beta2 for o in orbits]),
        harmonics=np.array([o.harmonics for o in orbits]),
        stable=np.array([o.stable for o in orbits], dtype=bool),
        max_multiplier=np.array([o.max_multiplier for o in orbits]),
        multipliers=np.array([o.multipliers for o in orbits]),
        state0=np.array([o.state0 for o in orbits]),
        n_switches=np.array([len(o.switch_times) for o in orbits], dtype=int),
        asymmetry=np.array([o.asymmetry for o in orbits]),
        bifurcations=tuple(events),
        complete=complete,
        message=message,
        params=orbits[0].params if orbits else None,
    )


def _amplitude_scale(system: ScreenSystem, omegas) -> float:
    """Largest linear amplitude of x1, x2 of the slack and the taut screen over ``omegas`` [m],
    and at least the slack e: the scale of the displacements in the arclength."""
    top = system.e
    for w in np.atleast_1d(omegas):
        pm = PeriodMap(system, float(w))
        for Y in pm.Y.values():
            top = max(top, float(np.abs(Y[:2]).max()))
    if system.k3 > 0 and not system.linear:
        K = system.K.copy()
        K[1, 1] += system.k3
        for w in np.atleast_1d(omegas):
            Z = K - w * w * system.M + 1j * w * system.C
            X = np.linalg.solve(Z, np.array([system.unbalance * w * w, 0.0]))
            top = max(top, float(np.abs(X).max()))
    return top


def continue_frequency(params: Params, omega_min: float = 1.0, omega_max: float = 150.0,
                       state0=None, settings: ContinuationSettings | None = None,
                       reverse: bool = False, symmetric: bool = True,
                       _targets=None, period_map=None) -> ContinuationResult:
    """Continue the periodic orbit in w from ``omega_min`` to ``omega_max`` through every fold.

    Parameters
    ----------
    params : Params
    omega_min, omega_max : float
        Range [rad/s]. The curve starts at ``omega_min`` (``omega_max`` with ``reverse``), which
        should be a frequency with a single periodic orbit (low enough), and ends when w leaves
        the range.
    state0 : array_like (4,), optional
        Starting guess at the first frequency (default: the linear slack response, eq. 13).
    settings : ContinuationSettings, optional
    reverse : bool
        Start at ``omega_max`` and go down.
    symmetric : bool
        Continue in the space of orbits with the odd symmetry y(t + T/2) = -y(t) by shooting on
        the half-period map (default): the curve cannot jump onto an asymmetric branch where
        one leaves it (symmetry breaking, or grazing of a near-rigid panel), and each shot costs
        half a period. False shoots on the full period map (any orbit).
    period_map : callable, optional
        w -> a period map with the interface of :class:`~vffs_mj.exact.periodic.PeriodMap`
        (``shoot(y0, symmetric)``, ``guess()``, ``scale(y0)``, ``orbit(y0, ...)``), e.g. the
        MuJoCo model's (:func:`vffs_mj.mj.periodic.mujoco_map_family`); default the exact
        map of ``params``. A map whose orbits carry no region record (``regions=()``) has no
        grazing events.

    Returns
    -------
    ContinuationResult

    Raises
    ------
    ParamError
        For a bad frequency range.
    SimulationError
        When the corrector fails at the step floor, the point budget is spent, or the curve
        turns back out through its start; the curve traced so far is attached as
        ``exc.partial`` (a ContinuationResult with ``complete=False`` and the message).

    Notes
    -----
    The unknowns are scaled by S = (a, a, a w_ref, a w_ref) for the state and L = range / 15 for
    w, with a the largest linear amplitude of the slack and of the taut screen over the range
    (eq. 13 with k2x and with k2x + k3) and at least the slack e, and w_ref the middle of the
    range. Each row of the result is polished to a relative residual below
    ``settings.rel_residual`` and evaluated exactly (amplitudes from the zeros of the
    velocities, harmonics in closed form, multipliers of the exact monodromy of eq. 9-10).
    """
    if not (0 < omega_min < omega_max) or not math.isfinite(omega_max):
        raise ParamError(f"omega range [{omega_min!r}, {omega_max!r}]: need 0 < omega_min < omega_max")
    settings = settings or ContinuationSettings()
    system = ScreenSystem(params)
    grid = np.linspace(omega_min, omega_max, 200)
    a = _amplitude_scale(system, grid)
    w_ref = 0.5 * (omega_min + omega_max)
    S = np.array([a, a, a * w_ref, a * w_ref])
    L = (omega_max - omega_min) / 15.0
    make = period_map or (lambda w: PeriodMap(system, w))
    curve = _Curve(make, S, L, settings, symmetric)
    lam0, lam1 = (omega_max, omega_min) if reverse else (omega_min, omega_max)
    return _run(curve, lam0, lam1, state0, "omega", settings, _targets)


def continue_parameter(params: Params, key: str, start: float, stop: float, omega: float,
                       state0=None, settings: ContinuationSettings | None = None,
                       symmetric: bool = True) -> ContinuationResult:
    """Continue the periodic orbit at fixed w in a design parameter from ``start`` to ``stop``.

    Parameters
    ----------
    params : Params
    key : str
        Any dotted key that :meth:`Params.replace` accepts with a float value, e.g.
        "panels.slack", "panels.k3", "panels.stiffness", "screen.k2x", "screen.c2x".
    start, stop : float
        Range of the parameter (SI units of the key); the curve starts at ``start``.
    omega : float
        Excitation frequency [rad/s].
    state0 : array_like (4,), optional
    settings : ContinuationSettings, optional
    symmetric : bool
        As in :func:`continue_frequency`.

    Returns
    -------
    ContinuationResult
        ``value`` holds the parameter, ``omega`` is constant.

    Raises
    ------
    ParamError
        For an unknown key or a value the key does not accept.
    SimulationError
        As :func:`continue_frequency`, with ``exc.partial``.
    """
    settings = settings or ContinuationSettings()
    params.replace(**{key: float(start)})  # validates the key
    params.replace(**{key: float(stop)})
    if start == stop:
        raise ParamError(f"{key}: start and stop are both {start!r}")

    def make(p):
        if (p - start) * (stop - start) < -1e-12 * abs(stop - start) and p < 0:
            raise SimulationError(f"{key} = {p!r} left the range")
        return PeriodMap(ScreenSystem(params.replace(**{key: float(p)})), omega)

    a = max(_amplitude_scale(ScreenSystem(params.replace(**{key: float(v)})), [omega])
            for v in (start, stop))
    S = np.array([a, a, a * omega, a * omega])
    L = abs(stop - start) / 15.0
    curve = _Curve(make, S, L, settings, symmetric)
    return _run(curve, float(start), float(stop), state0, key, settings)


@dataclass(frozen=True, eq=False)
class SolutionsAt:
    """Every periodic orbit at each frequency of a grid: arrays (n_omega, n_max), NaN-padded.

    Attributes
    ----------
    omega : ndarray (n_omega,)
    count : ndarray of int (n_omega,)
        Number of orbits found at each frequency.
    B1, B2, B1_h1, B2_h1, beta1, beta2, max_multiplier : ndarray (n_omega, n_max)
        Sorted by B2 at each frequency.
    stable : ndarray of bool (n_omega, n_max)
        False in the padding.
    orbits : tuple of tuple of PeriodicOrbit
    curve : ContinuationResult
        The continued curve that was intersected.
    """

    omega: np.ndarray
    count: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    B1_h1: np.ndarray
    B2_h1: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray
    max_multiplier: np.ndarray
    stable: np.ndarray
    orbits: tuple
    curve: ContinuationResult


def solutions_at(params: Params, omegas, omega_start: float | None = None,
                 omega_stop: float | None = None,
                 settings: ContinuationSettings | None = None, symmetric: bool = True) -> SolutionsAt:
    """Every periodic orbit on the continued curve at each frequency of ``omegas``.

    Parameters
    ----------
    params : Params
    omegas : array_like
        Frequencies [rad/s], > 0.
    omega_start, omega_stop : float, optional
        Range of the continuation (default half the lowest and 1.25 times the highest
        frequency); it starts at ``omega_start``, where the orbit should be unique.
    settings : ContinuationSettings, optional
    symmetric : bool
        As in :func:`continue_frequency` (the polishing Newton iteration uses the same map).

    Returns
    -------
    SolutionsAt

    Notes
    -----
    The curve is intersected with each w: wherever two successive points enclose w, the state
    interpolated between them is polished by Newton shooting at that w. Orbits that are not on
    the curve through the low-frequency orbit (isolas) are not found.
    """
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    if omegas.ndim != 1 or not np.all(np.isfinite(omegas)) or np.any(omegas <= 0):
        raise ParamError("omegas must be a 1-D array of finite frequencies > 0 [rad/s]")
    lo = 0.5 * omegas.min() if omega_start is None else omega_start
    hi = 1.25 * omegas.max() if omega_stop is None else omega_stop
    curve, hits = continue_frequency(params, lo, hi, settings=settings, symmetric=symmetric,
                                     _targets=omegas)
    found = []
    for i, w in enumerate(omegas):
        here = [o for k, o in hits if k == i and o is not None]
        distinct = []
        for o in here:
            D = np.array([1.0, 1.0, 1.0 / w, 1.0 / w])
            size = np.linalg.norm(D * o.state0)
            if all(np.linalg.norm(D * (o.state0 - q.state0)) > 1e-7 * size for q in distinct):
                distinct.append(o)
        distinct.sort(key=lambda o: o.B2)
        found.append(tuple(distinct))
    n_max = max(1, max(len(f) for f in found))
    shape = (len(omegas), n_max)

    def table(attr):
        out = np.full(shape, np.nan)
        for i, f in enumerate(found):
            for j, o in enumerate(f):
                out[i, j] = getattr(o, attr)
        return out

    stable = np.zeros(shape, dtype=bool)
    for i, f in enumerate(found):
        for j, o in enumerate(f):
            stable[i, j] = o.stable
    return SolutionsAt(omega=omegas, count=np.array([len(f) for f in found]), B1=table("B1"),
                       B2=table("B2"), B1_h1=table("B1_h1"), B2_h1=table("B2_h1"),
                       beta1=table("beta1"), beta2=table("beta2"),
                       max_multiplier=table("max_multiplier"), stable=stable,
                       orbits=tuple(found), curve=curve)
