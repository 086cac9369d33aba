"""Pseudo-arclength continuation of the periodic orbits of a screen, with bifurcation location.

Mathematics
-----------
The periodic orbits of a screen (eq. 9-10 for the paper's, any model of :mod:`vffs_mj.screens`)
at a value lam of the continued scalar (the excitation frequency w, or one design parameter at
fixed w) are the zeros of the shooting function

    F(y0, lam) = P(y0; lam) - y0,            F : R^n x R -> R^n (n = 4 for the paper's screen),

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

Symmetric orbits. On a screen with the odd symmetry (:attr:`vffs_mj.screens.Screen.symmetric`:
no gravity, every dead zone pulling equally on its two sides) the curve through the
low-frequency response consists of orbits with the symmetry y(t + T/2) = -y(t). By default the shooting function is the
half-period one, F = -y(T/2; y0) - y0, whose Jacobian is -Phi_half - I with Phi_half the
monodromy over half a period; the full monodromy is Phi = Phi_half^2, so the multipliers are
mu = lambda^2 for the eigenvalues lambda of Phi_half. A multiplier mu = +1 comes either from
lambda = -1 (a fold: -Phi_half - I is singular and w turns back) or from lambda = +1 (a
symmetry-breaking pitchfork, invisible to the half-period problem, which continues straight
through it on the symmetric branch). A symmetric orbit cannot have a single real multiplier
below -1 (lambda would be imaginary, and come with its conjugate); it can period-double only
through a complex pair of Phi_half crossing the unit circle at +-i.

Events between two accepted points (folds, symmetry breaking, period doubling, Neimark-Sacker,
grazing) are detected and located in :mod:`vffs_mj.exact.events`; the corrector is
:mod:`vffs_mj.exact.corrector`.

Every orbit at given values (``solutions_at``) is found during the run: wherever a step
crosses a requested value, Newton's method at that value starts from the state interpolated
between the step's ends, and when it fails or lands on another branch, regula falsi on the
arclength (with corrected trial points) brings the start close enough first.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..checks import frequencies
from ..errors import ParamError, SimulationError
from ..params import Params, check_orbit_key
from ..files import write_table
from ..protocol import Result
from ..results import BIFURCATION_COLUMNS, CSV_COLUMNS, Curve, bifurcation_row, curve_rows
from ..screens import as_screen
from .operating import _SAMPLES, OperatingPoint, orbit_quantities, pick_orbit
from .operating import operating_point as _operating_point
from .corrector import ArclengthCurve, ContinuationSettings, CurvePoint
from .events import BIFURCATION_TYPES, Bifurcation, EventTracer, point_stable
from . import kernel
from .periodic import PeriodMap, ScreenSystem, newton, system_of

__all__ = [
    "BIFURCATION_TYPES",
    "ContinuationSettings",
    "Bifurcation",
    "ContinuationResult",
    "SolutionsAt",
    "continue_frequency",
    "continue_parameter",
    "solutions_at",
    "operating_point",
    "state_scale",
    "BRANCHES",
]

@dataclass(frozen=True, eq=False)
class ContinuationResult(Result):
    """A continued curve of periodic orbits, ordered along the arclength.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is the columns of
    ``sweep.csv`` (method ``periodic``), after a column of the continued parameter when that is
    not w; ``write(out)`` makes ``continuation.csv``, ``bifurcations.csv`` and ``continuation.png``.
    Made by :func:`continue_frequency` and :func:`continue_parameter`; each parameter is kept as
    the attribute of the same name.

    Parameters
    ----------
    parameter : str
        "omega" or the dotted key of the continued parameter.
    value : ndarray
        The continued value along the curve (SI units of ``parameter``; [rad/s] for w).
    omega : ndarray
        Excitation frequency [rad/s].
    B1, B2, B1_h1, B2_h1 : ndarray
        Exact and first-harmonic amplitudes [m].
    beta1, beta2 : ndarray
        Phase lags of the first harmonics [rad].
    harmonics : ndarray (n, 2, 3)
        Harmonic amplitudes at w, 2w, 3w of x1 (row 0) and x2 (row 1) [m].
    stable : ndarray of bool
        Whether each orbit is asymptotically stable (every Floquet multiplier inside the unit
        circle by ``STABILITY_MARGIN``).
    max_multiplier : ndarray
        Largest modulus of the Floquet multipliers of each orbit.
    multipliers : ndarray (n, 2m) complex
        Floquet multipliers of each orbit, by decreasing modulus.
    state0 : ndarray (n, 2m)
        States (q, q') at exciter phase 0 [m, m/s] ((x1, x2, v1, v2) for the paper's screen).
    n_switches : ndarray of int
        Switches per period.
    asymmetry : ndarray
        Distance from the odd symmetry (see ``PeriodicOrbit.asymmetry``).
    bifurcations : tuple of Bifurcation
        The events located along the curve (folds, period doubling, Neimark-Sacker, symmetry
        breaking, grazing), in curve order.
    complete : bool
        The curve reached the end of the range.
    message : str
        Why the continuation stopped early ("" when complete).
    params : Params or None
        The parameters at the curve's first point (the continued one takes its own values along it).
    exact : bool
        The orbits are the exact map's (False for another period map, e.g. the MuJoCo model's,
        whose orbits carry no region record): only then are the operating quantities computed
        from them.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> curve = vf.periodic_curve(vf.Params.preset("paper"), 1.0, 150.0)
    >>> folds = curve.events("fold")
    >>> fig = curve.plot()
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
    exact: bool = True

    CSV_NAME = "continuation.csv"
    PNG_NAME = "continuation.png"

    def events(self, type: str | None = None) -> tuple:
        """The bifurcations of one type (``fold``, ``grazing``, ...; every one without ``type``)."""
        return tuple(b for b in self.bifurcations if type is None or b.type == type)

    @property
    def screen(self):
        """The screen model at the curve's first point (None without ``params``)."""
        return None if self.params is None else as_screen(self.params)

    @property
    def quantity_columns(self) -> tuple[str, ...]:
        """The screen's columns after B1_mm and B2_mm (:meth:`vffs_mj.screens.Screen.quantities`)."""
        return () if self.params is None else self.screen.columns[2:]

    @functools.cached_property
    def quantities(self) -> np.ndarray | None:
        """The quantities of every orbit, (n, k) in their columns' units, one column per
        :attr:`quantity_columns` entry (computed on first use; None without ``params`` or for
        another map's orbits, see ``exact``)."""
        if self.params is None or not self.exact:
            return None
        rows = []
        cols = self.quantity_columns
        for v, w, y in zip(self.value, self.omega, self.state0):
            p = self.params if self.parameter == "omega" else self.params.replace(**{self.parameter: float(v)})
            q = orbit_quantities(p, float(w), y)
            rows.append([q[c] for c in cols])
        return np.array(rows, dtype=float).reshape(len(self.value), len(cols))

    def as_curve(self):
        """The curve as a :class:`~vffs_mj.results.Curve` of method ``periodic`` (in curve order),
        with the quantities of its orbits."""
        return Curve(method="periodic", direction="", omega=self.omega, B1=self.B1, B2=self.B2, beta1=self.beta1,
                     beta2=self.beta2, B1_h1=self.B1_h1, B2_h1=self.B2_h1, stable=self.stable,
                     max_multiplier=self.max_multiplier, quantities=self.quantities,
                     quantity_columns=self.quantity_columns if self.quantities is not None else (),
                     state0=self.state0)

    def _key_column(self) -> tuple[str, ...]:
        return () if self.parameter == "omega" else (self.parameter,)

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``continuation.csv``: the continued parameter (unless w), then ``sweep.csv``'s
        (with the screen's own columns)."""
        extra = () if self.params is None else self.screen.extra_columns
        return (*self._key_column(), *CSV_COLUMNS, *extra)

    def table_rows(self) -> list[dict]:
        """The rows of ``continuation.csv``, one per orbit in curve order, as formatted text."""
        rows = curve_rows(self.as_curve())
        if self.parameter == "omega":
            return list(rows)
        return [{self.parameter: f"{v:.9g}", **row} for v, row in zip(self.value, rows)]

    def bifurcation_columns(self) -> tuple[str, ...]:
        """The columns of ``bifurcations.csv``: ``BIFURCATION_COLUMNS``, then the parameter's."""
        return (*BIFURCATION_COLUMNS, *self._key_column())

    def bifurcation_rows(self) -> list[dict]:
        """Rows of ``bifurcations.csv``; the continued parameter's value in the last column."""
        key = self._key_column()
        return [{**bifurcation_row("periodic", b), **({key[0]: f"{b.value:.9g}"} if key else {})}
                for b in self.bifurcations]

    def other_files(self, out) -> list:
        """``bifurcations.csv`` (:meth:`bifurcation_rows`)."""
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



def _corner(curve: ArclengthCurve, tracer: EventTracer, a: CurvePoint, settings: ContinuationSettings):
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
    back[-1] = -back[-1]  # the curve turning back in lam: the tangent reflected in lam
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
        turned = np.signbit(a.tangent[-1]) != np.signbit(p.tangent[-1])
        if turned and not any(e.type == "fold" for e in tracer.events[before:]):
            tracer._event("fold", a, index, point_stable(a) != point_stable(p), "corner of the curve")
        tracer.points.append(p)
        return ds
    return None


def _run(curve: ArclengthCurve, lam0: float, lam_end: float, y_guess, name: str,
         settings: ContinuationSettings, targets=None):
    direction = 1.0 if lam_end >= lam0 else -1.0
    L = curve.L
    pm = curve.pmap(lam0)
    y0 = pm.guess() if y_guess is None else np.asarray(y_guess, dtype=float)
    y0, _, it, ok, res = newton(pm, y0, symmetric=curve.symmetric)
    if not ok:
        raise SimulationError(f"no periodic orbit found at the start, {name} = {lam0:.6g} (Newton failed)")
    tracer = EventTracer(curve, name, settings)
    if targets is not None:
        tracer.target_values = np.asarray(targets, dtype=float)
        tracer.targets = tracer.target_values / L
        for k in np.nonzero(tracer.target_values == lam0)[0]:
            tracer.hits.append((k, pm.orbit(y0)))
    z = np.concatenate([y0 / curve.S, [lam0 / L]])
    _, J, _, _ = curve.evaluate(z)
    e5 = np.zeros(len(z))
    e5[-1] = direction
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
                message = (f"continuation stopped at {name} = {a.z[-1] * L:.6g}, w = {o.omega:.6g} rad/s, "
                           f"B2 = {o.B2 * 1e3:.4g} mm: the corrector fails at the step floor "
                           f"{settings.ds_min:g}")
                break
            ds = max(ds * 0.5, settings.ds_min)
            continue
        lam_new = z[-1]
        beyond = (lam_new - lam_stop) * direction > 0
        before = (lam_new - lam_start) * direction < 0
        if beyond or before:
            # land exactly on the end of the range: intersect the step with lam = end
            target = lam_stop if beyond else lam_start
            for k in tracer.targets_between(a.z[-1], target):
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
        for k in tracer.targets_between(a.z[-1], z[-1]):
            tracer.hit(a, z, ds, k)
        tracer.points.append(p)
        if it <= 3:
            ds = min(ds * 1.6, settings.ds_max)
        elif it >= 6:
            ds = max(ds * 0.6, settings.ds_min)
    else:
        o = tracer.points[-1].orbit
        message = (f"continuation stopped after {settings.max_points} points at {name} = "
                   f"{tracer.points[-1].z[-1] * L:.6g}, w = {o.omega:.6g} rad/s, B2 = {o.B2 * 1e3:.4g} mm")
    result = _result(tracer, name, complete, message)
    if not complete:
        err = SimulationError(message)
        err.partial = result
        raise err
    if targets is not None:
        return result, tracer.hits
    return result


def _result(tracer: EventTracer, name: str, complete: bool, message: str) -> ContinuationResult:
    pts = tracer.points
    orbits = [p.orbit for p in pts]
    L = tracer.curve.L
    events = sorted(tracer.events, key=lambda b: (b.index, abs(b.value - pts[b.index].z[-1] * L)))
    return ContinuationResult(
        parameter=name,
        value=np.array([p.z[-1] * L for p in pts]),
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
        exact=bool(orbits and orbits[0].regions),
    )


def _amplitude_scale(system: ScreenSystem, omegas) -> float:
    """The largest linear amplitude of a displacement coordinate of the slack and of the stretched screen
    over ``omegas`` [m], and at least the largest slack: the scale of the displacements in the arclength."""
    screen = system.screen
    top = float(np.max(screen.zones.slack)) if screen.zones.count else 0.0
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    disp = np.array([u == "m" for u in screen.units])
    core = system.core
    for w in omegas:  # every computed region's particular solution
        ready = np.nonzero(core.ready)[0]
        if not ready.size:  # lazy regions, none computed yet: the linear responses below
            break
        Y, _ = kernel.api.map_data(core.Kr[ready], core.M, core.C, core.forcing, float(w), core.shortest[ready])
        top = max(top, float(np.abs(Y[:, :screen.m][:, disp]).max()))
    if not system.linear:
        X = screen.linear_response(omegas, screen.stretched_stiffness())
        top = max(top, float(np.abs(X[:, disp]).max()))
    return top


def state_scale(system: ScreenSystem, a: float, w_ref: float) -> np.ndarray:
    """The scales S of the state's components in the arclength: ``a`` [m] for a displacement, a / l for
    a rotation (l the screen's :attr:`~vffs_mj.screens.Screen.length_scale`), times w_ref for the rates."""
    screen = system.screen
    u = np.array([1.0 if unit == "m" else 1.0 / screen.length_scale for unit in screen.units])
    return np.concatenate([a * u, a * u * w_ref])


def continue_frequency(params, omega_min: float = 1.0, omega_max: float = 150.0,
                       state0=None, settings: ContinuationSettings | None = None,
                       reverse: bool = False, symmetric: bool = True,
                       _targets=None, period_map=None) -> ContinuationResult:
    """Continue the periodic orbit in w from ``omega_min`` to ``omega_max`` through every fold.

    Parameters
    ----------
    params : Params or Screen
        The screen and its panels (eq. 9-10 for the paper's; any screen model).
    omega_min, omega_max : float
        Range [rad/s]. The curve starts at ``omega_min`` (``omega_max`` with ``reverse``), which
        should be a frequency with a single periodic orbit (low enough), and ends when w leaves
        the range.
    state0 : array_like (2m,), optional
        Starting guess (q, q') at the first frequency [m, m/s] (default: the harmonic response
        with every panel slack, eq. 13, with the static offset).
    settings : ContinuationSettings, optional
        Step control of the continuation; default ``ContinuationSettings()``.
    reverse : bool
        Start at ``omega_max`` and go down.
    symmetric : bool
        Continue in the space of orbits with the odd symmetry y(t + T/2) = -y(t) by shooting on
        the half-period map (default, on a screen that has the symmetry): the curve cannot jump
        onto an asymmetric branch where one leaves it (symmetry breaking, or grazing of a
        near-rigid panel), and each shot costs half a period. False, or a screen without the
        symmetry (gravity, one-sided dead zones), shoots on the full period map (any orbit).
    period_map : callable, optional
        w -> a period map with the interface of :class:`~vffs_mj.exact.periodic.PeriodMap`
        (``shoot(y0, symmetric)``, ``guess()``, ``scale(y0)``, ``orbit(y0, ...)``), e.g. the
        MuJoCo model's (:func:`vffs_mj.mj.periodic.mujoco_map_family`); default the exact
        map of ``params``. A map whose orbits carry no region record (``regions=()``) has no
        grazing events.

    Returns
    -------
    ContinuationResult
        The orbits along the curve (``parameter="omega"``) and its bifurcations.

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
    The unknowns are scaled by S = (a, a, a w_ref, a w_ref) for the paper's state (a / l for a
    rotation, :func:`state_scale`) and L = range / 15 for w, with a the largest linear amplitude
    of a displacement of the slack and of the taut screen over the range (eq. 13 with k2x and
    with k2x + k3) and at least the slack e, and w_ref the middle of the range. Each row of the result is polished to a relative residual below
    ``settings.rel_residual`` and evaluated exactly (amplitudes from the zeros of the
    velocities, harmonics in closed form, multipliers of the exact monodromy of eq. 9-10).

    ``vffs_mj.periodic_curve`` is this function under a clearer name.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> curve = vf.continue_frequency(vf.Params.preset("paper"), 1.0, 150.0)
    >>> print(curve.summary())  # doctest: +SKIP
    """
    if not (0 < omega_min < omega_max) or not math.isfinite(omega_max):
        raise ParamError(f"omega range [{omega_min!r}, {omega_max!r}]: need 0 < omega_min < omega_max")
    settings = settings or ContinuationSettings()
    system = system_of(params)
    symmetric = bool(symmetric and system.symmetric)
    grid = np.linspace(omega_min, omega_max, 200)
    a = _amplitude_scale(system, grid)
    S = state_scale(system, a, 0.5 * (omega_min + omega_max))
    L = (omega_max - omega_min) / 15.0
    make = period_map or (lambda w: PeriodMap(system, w))
    curve = ArclengthCurve(make, S, L, settings, symmetric, exact=system.core if period_map is None else None)
    lam0, lam1 = (omega_max, omega_min) if reverse else (omega_min, omega_max)
    return _run(curve, lam0, lam1, state0, "omega", settings, _targets)


def continue_parameter(params, key: str, start: float, stop: float, omega: float,
                       state0=None, settings: ContinuationSettings | None = None,
                       symmetric: bool = True, targets=None) -> ContinuationResult:
    """Continue the periodic orbit at fixed w in a design parameter from ``start`` to ``stop``.

    Parameters
    ----------
    params : Params
        The screen (any screen model); every value but ``key`` stays fixed.
    key : str
        Any dotted key that :meth:`Params.replace` accepts with a float value, e.g.
        "panels.slack", "panels.k3", "panels.stiffness", "screen.k2x", "screen.c2x", and a planar
        screen's ``planar.*`` (``planar.exciter_angle`` [rad], ``planar.exciter_along`` [m], ...).
    start, stop : float
        Range of the parameter (SI units of the key); the curve starts at ``start``.
    omega : float
        Excitation frequency [rad/s].
    state0 : array_like (2m,), optional
        Starting guess (q, q') at ``start`` [m, m/s] (default: the harmonic response with every
        panel slack, eq. 13).
    settings : ContinuationSettings, optional
        Step control of the continuation; default ``ContinuationSettings()``.
    symmetric : bool
        As in :func:`continue_frequency`.
    targets : array_like, optional
        Parameter values at which every orbit the curve passes is returned too.

    Returns
    -------
    ContinuationResult
        ``value`` holds the parameter, ``omega`` is constant (and, with ``targets``, the list of
        (index of the target, PeriodicOrbit) hits).

    Raises
    ------
    ParamError
        For an unknown key or a value the key does not accept.
    SimulationError
        As :func:`continue_frequency`, with ``exc.partial``.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> curve = vf.continue_parameter(vf.Params.preset("paper"), "panels.slack", 0.0, 0.03, 100.0)
    """
    settings = settings or ContinuationSettings()
    check_orbit_key(key, "the exact orbits")
    params.replace(**{key: float(start)})  # validates the key
    params.replace(**{key: float(stop)})
    if start == stop:
        raise ParamError(f"{key}: start and stop are both {start!r}")

    base = system_of(params)

    def make(p):
        if (p - start) * (stop - start) < -1e-12 * abs(stop - start) and p < 0:
            raise SimulationError(f"{key} = {p!r} left the range")
        changed = params.replace(**{key: float(p)})
        if key == "panels.slack" and p > 0:  # the regions' modes do not depend on the slack: shared
            return PeriodMap(base.with_slack(changed), omega)
        return PeriodMap(changed, omega)

    ends = [system_of(params.replace(**{key: float(v)})) for v in (start, stop)]
    if ends[0].symmetric != ends[1].symmetric:
        raise ParamError(f"{key} from {start!r} to {stop!r}: the screen's symmetry changes over the range "
                         "(a dead zone becomes one-sided, or gravity switches)", "vary")
    symmetric = bool(symmetric and ends[0].symmetric)
    a = max(_amplitude_scale(sys_, [omega]) for sys_ in ends)
    S = state_scale(ends[0], a, omega)
    L = abs(stop - start) / 15.0
    curve = ArclengthCurve(make, S, L, settings, symmetric)
    try:
        result = _run(curve, float(start), float(stop), state0, key, settings, targets)
    except SimulationError as exc:
        if getattr(exc, "partial", None) is not None:
            exc.partial = _without_degenerate_grazing(exc.partial)
        raise
    if targets is not None:
        result, hits = result
        return _without_degenerate_grazing(result), hits
    return _without_degenerate_grazing(result)


def _without_degenerate_grazing(result: ContinuationResult) -> ContinuationResult:
    """The result without a "grazing" at panels.slack = 0. At e = 0 the slack region is empty, so
    the orbit's sequence of regions loses its slack segments there without any extreme of x2
    touching +-e: not a grazing of the orbit."""
    if result.parameter != "panels.slack":
        return result
    kept = tuple(b for b in result.bifurcations if not (b.type == "grazing" and abs(b.value) <= 1e-12))
    return result if len(kept) == len(result.bifurcations) else dataclasses.replace(result, bifurcations=kept)


SOLUTIONS_COLUMNS = ("omega_rad_s", "solution", "count", "B1_mm", "B2_mm", "B1_h1_mm", "B2_h1_mm", "beta1_rad",
                     "beta2_rad", "max_multiplier", "stable")
"""Columns of ``solutions.csv``: one row per orbit, ``solution`` 0, 1, ... by increasing B2 at its
frequency, ``count`` the orbits there."""


@dataclass(frozen=True, eq=False)
class SolutionsAt(Result):
    """Every periodic orbit at each frequency of a grid: arrays (n_omega, n_max), NaN-padded.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``solutions.csv``
    (:data:`SOLUTIONS_COLUMNS`, one row per orbit) and ``solutions.png``. Made by
    :func:`solutions_at`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    omega : ndarray (n_omega,)
        The grid frequencies [rad/s].
    count : ndarray of int (n_omega,)
        Number of orbits found at each frequency.
    B1, B2, B1_h1, B2_h1, beta1, beta2, max_multiplier : ndarray (n_omega, n_max)
        Amplitudes [m], phase lags [rad] and the largest Floquet multiplier's modulus of each
        orbit, sorted by B2 at each frequency.
    stable : ndarray of bool (n_omega, n_max)
        False in the padding.
    orbits : tuple of tuple of PeriodicOrbit
        The orbits at each frequency, sorted by B2.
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

    CSV_NAME = "solutions.csv"
    PNG_NAME = "solutions.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``solutions.csv`` (:data:`SOLUTIONS_COLUMNS`)."""
        return SOLUTIONS_COLUMNS

    def table_rows(self) -> list[dict]:
        """One row per orbit, by frequency then B2, in the columns' units."""
        rows = []
        for i, w in enumerate(self.omega):
            for j in range(int(self.count[i])):
                rows.append({"omega_rad_s": float(w), "solution": j, "count": int(self.count[i]),
                             "B1_mm": self.B1[i, j] * 1e3, "B2_mm": self.B2[i, j] * 1e3,
                             "B1_h1_mm": self.B1_h1[i, j] * 1e3, "B2_h1_mm": self.B2_h1[i, j] * 1e3,
                             "beta1_rad": self.beta1[i, j], "beta2_rad": self.beta2[i, j],
                             "max_multiplier": self.max_multiplier[i, j], "stable": bool(self.stable[i, j])})
        return rows

    def summary(self) -> str:
        """One line per frequency: how many orbits, their B2 and stability."""
        lines = []
        for i, w in enumerate(self.omega):
            n = int(self.count[i])
            each = ", ".join(f"B2 {self.B2[i, j] * 1e3:.4g} mm {'stable' if self.stable[i, j] else 'unstable'}"
                             for j in range(n))
            lines.append(f"w = {w:g} rad/s: {n} orbit{'s' if n != 1 else ''}" + (f" ({each})" if n else ""))
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """B1 and B2 of every orbit against w over the continued curve (unstable hollow).

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes

        fig, axes = new_axes(ax, 2, 1, figsize=(7, 6), sharex=True)
        for a, name, curve_y, y in ((axes[0], "B1", self.curve.B1, self.B1), (axes[1], "B2", self.curve.B2, self.B2)):
            a.plot(self.curve.omega, curve_y * 1e3, color="0.6", lw=1, label="continued curve")
            w = np.repeat(self.omega[:, None], y.shape[1], axis=1)
            a.plot(w[self.stable], y[self.stable] * 1e3, "o", color="C0", label="stable orbit")
            unstable = ~self.stable & np.isfinite(y)
            a.plot(w[unstable], y[unstable] * 1e3, "o", mfc="white", color="C3", label="unstable orbit")
            a.set_ylabel(f"${name[0]}_{name[1]}$ [mm]")
            a.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        axes[1].set_xlabel("excitation frequency $\\omega$ [rad/s]")
        return fig

    def __repr__(self) -> str:
        return (f"<SolutionsAt: {len(self.omega)} frequencies, {int(self.count.sum())} orbits, "
                f"at most {int(self.count.max()) if len(self.count) else 0} at one frequency>")


def solutions_at(params, omegas, omega_start: float | None = None,
                 omega_stop: float | None = None,
                 settings: ContinuationSettings | None = None, symmetric: bool = True) -> SolutionsAt:
    """Every periodic orbit on the continued curve at each frequency of ``omegas``.

    Parameters
    ----------
    params : Params
        The screen and its panels (eq. 9-10).
    omegas : array_like
        Frequencies [rad/s], > 0.
    omega_start, omega_stop : float, optional
        Range of the continuation (default half the lowest and 1.25 times the highest
        frequency); it starts at ``omega_start``, where the orbit should be unique.
    settings : ContinuationSettings, optional
        Step control of the continuation; default ``ContinuationSettings()``.
    symmetric : bool
        As in :func:`continue_frequency` (the polishing Newton iteration uses the same map).

    Returns
    -------
    SolutionsAt
        The orbits at each frequency and the continued curve.

    Raises
    ------
    ParamError
        For ``omegas`` that are not a 1-D array of finite frequencies > 0.
    SimulationError
        As :func:`continue_frequency`.

    Notes
    -----
    The curve is intersected with each w: wherever two successive points enclose w, the state
    interpolated between them is polished by Newton shooting at that w. Orbits that are not on
    the curve through the low-frequency orbit (isolas) are not found.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> sol = vf.solutions_at(vf.Params.preset("paper"), [80.0, 110.0])
    >>> sol.count  # orbits at each frequency  # doctest: +SKIP
    """
    omegas = frequencies(omegas, "omegas")
    lo = 0.5 * omegas.min() if omega_start is None else omega_start
    hi = 1.25 * omegas.max() if omega_stop is None else omega_stop
    curve, hits = continue_frequency(params, lo, hi, settings=settings, symmetric=symmetric,
                                     _targets=omegas)
    found = []
    for i, w in enumerate(omegas):
        here = [o for k, o in hits if k == i and o is not None]
        distinct = []
        for o in here:
            D = np.concatenate([np.ones(len(o.state0) // 2), np.full(len(o.state0) // 2, 1.0 / w)])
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


BRANCHES = ("worst", "lower", "middle", "upper")
"""Names of the orbits at one frequency: ``worst`` as :func:`pick_orbit` (what ``vffs design``
reports), then by increasing B2 (``middle`` where there are three)."""


def operating_point(orbit, omega: float | None = None, branch="worst", n: int = _SAMPLES) -> OperatingPoint:
    """The operating quantities of an exact periodic orbit, or of one branch at a frequency.

    Parameters
    ----------
    orbit : PeriodicOrbit or Params
        The orbit, e.g. from :func:`~vffs_mj.exact.periodic.periodic_orbit`; or the screen's
        parameters, with ``omega`` and ``branch``: the orbit is then found on the continued curve
        (:func:`solutions_at`).
    omega : float, optional
        Excitation frequency [rad/s], with ``Params`` only.
    branch : {"worst", "lower", "middle", "upper"} or int, optional
        Which orbit at ``omega``, with ``Params`` only. ``worst`` (default): the stable orbit of
        largest B2, the one ``vffs design`` reports (:func:`~vffs_mj.exact.operating.pick_orbit`).
        By increasing B2: ``lower`` the smallest, ``upper`` the largest (the same orbit where
        there is one), ``middle`` the unstable one of three; an int is the index in that order.
    n : int
        Samples of the period (peaks refined by a parabola: relative error about (pi/n)^4).

    Returns
    -------
    OperatingPoint
        The floating frame's amplitude, peak accelerations and forces, and the stretched
        fraction of the period (:func:`vffs_mj.exact.operating.operating_point`).

    Raises
    ------
    ParamError
        For ``Params`` without a positive ``omega``, an ``omega`` with an orbit, or a branch that
        the frequency does not have.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> op = vf.operating_point(vf.periodic_orbit(vf.Params.preset("paper"), 100.0))
    >>> strong = vf.Params.preset("paper").replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    >>> top = vf.operating_point(strong, 115.0, branch="upper")  # doctest: +SKIP
    """
    if isinstance(orbit, Params):
        orbit = _orbit_on_branch(orbit, omega, branch)
    elif omega is not None:
        raise ParamError(f"omega = {omega!r}: give the frequency with the parameters, not with an orbit (its own "
                         f"is {orbit.omega:g} rad/s)")
    return _operating_point(orbit, n)


def _orbit_on_branch(params: Params, omega, branch):
    """The orbit of ``branch`` at ``omega`` on the continued curve of ``params``."""
    if omega is None or not (isinstance(omega, (int, float)) and math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: with parameters, operating_point needs the frequency [rad/s], > 0")
    orbits = solutions_at(params, [float(omega)]).orbits[0]
    n = len(orbits)
    if isinstance(branch, str):
        if branch not in BRANCHES:
            raise ParamError(f"branch {branch!r}: one of {', '.join(BRANCHES)} or an index")
        if branch == "worst":
            return pick_orbit(orbits)
        if branch == "middle" and n != 3:
            raise ParamError(f"branch 'middle': w = {omega:g} rad/s has {n} orbit(s), not three")
        index = {"lower": 0, "middle": 1, "upper": n - 1}[branch]
    else:
        index = int(branch)
        if not 0 <= index < n:
            raise ParamError(f"branch {branch!r}: w = {omega:g} rad/s has {n} orbit(s), indices 0 to {n - 1}")
    return orbits[index]
