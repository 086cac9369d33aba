"""Exact periodic orbits of the planar screen: the piecewise-linear system of :mod:`vffs_mj.planar.model`
with one dead zone per group of panels, on the compiled closed-form flow of :mod:`vffs_mj.exact.kernel`.

The small-rotation model is linear on each region (the set of dead zones pulling, and on which
side), so everything of :mod:`vffs_mj.exact.periodic` holds with 12 states instead of 4: the flow
in closed form per region (eq. P1 there), the switches located on it for every dead zone, the
monodromy as the product of the regions' transition matrices (identity saltation: the panels'
force is continuous), the Floquet multipliers, and the pseudo-arclength continuation with its
events (folds, grazing of each zone, symmetry breaking, period doubling, Neimark-Sacker) of
:mod:`vffs_mj.exact.continuation`. A region's modes are computed when an orbit first enters it
(:class:`~vffs_mj.exact.piecewise.DeadZoneSystem`, lazy above three zones).

Symmetry. Without gravity and with every dead zone pulling equally on its two sides (the paper's
alternating panels), the equations are odd, y -> -y with t -> t + T/2, and the continuation
shoots on the half-period map as for the 2-DOF model; otherwise on the full period map. Gravity
is a constant force in every region's static offset: the dead zones' thresholds stay at the
panels' absolute stretches, so the static sag moves the orbit relative to them.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError, SimulationError
from ..exact.continuation import ContinuationResult, _run
from ..exact.corrector import ArclengthCurve, ContinuationSettings
from ..exact.periodic import STABILITY_MARGIN, PeriodMap, newton
from ..exact.piecewise import DeadZoneSystem, PeriodMapCore
from ..params import Params
from .model import PlanarModel, planar_model

__all__ = ["PlanarSystem", "PlanarPeriodMap", "PlanarOrbit", "planar_orbit", "planar_continuation",
           "PlanarCurve", "planar_curve", "linear_amplitudes"]

_HARMONICS = np.array([1.0, 2.0, 3.0])
EAGER_ZONES = 3
"""Up to this many dead zones every region is computed at once (3^3 = 27); beyond, when first met."""


class _Identity(dict):
    """Region code -> itself (the planar orbits name their regions by the kernel's codes)."""

    def __missing__(self, key):
        return key


class PlanarSystem:
    """The planar screen's matrices and regions for one parameter set, independent of w.

    Parameters
    ----------
    params : Params
        A planar screen (``Params.preset("paper-planar")``).

    Attributes
    ----------
    model : PlanarModel
    core : DeadZoneSystem
        The 12-state system with one dead zone per group of panels (:attr:`PlanarModel.zones`).
    symmetric : bool
        Whether its orbits may have the odd symmetry (no gravity, every zone pulling equally on both sides).
    slack_code : int
        The region with every zone slack.
    """

    def __init__(self, params: Params):
        self.params = params
        self.model: PlanarModel = planar_model(params)
        z = self.model.zones
        m = self.model
        self.core = DeadZoneSystem(m.M, m.C, m.K, m.forcing, rows=z.rows, stiffness=z.above, slack=z.slack,
                                   stiffness_below=z.below, constant=m.weight, eager=len(z.slack) <= EAGER_ZONES,
                                   names=self._region_name)
        self.symmetric = bool(self.core.symmetric and not np.any(m.weight))
        self.slack_code = int(sum(3**p for p in range(self.core.P)))
        self.signs = _Identity()
        self.linear = self.core.P == 0

    def _region_name(self, code: int) -> str:
        return f"planar region {code}"

    def stretch(self, q) -> np.ndarray:
        """Each panel's stretch h_p . q [m] (last axis: the panels)."""
        return np.asarray(q) @ self.model.rows.T


class PlanarPeriodMap(PeriodMap):
    """The period map of the planar screen at one frequency (12 states; the interface of
    :class:`~vffs_mj.exact.periodic.PeriodMap` that Newton and the continuation use)."""

    def __init__(self, system: PlanarSystem, omega: float):
        omega = float(omega)
        if not math.isfinite(omega) or omega <= 0:
            raise ParamError(f"omega = {omega!r}: must be a finite number > 0 [rad/s]")
        self.system = system
        self.omega = omega
        self.T = 2 * math.pi / omega
        self.core = PeriodMapCore(system.core, omega)
        self._sign = system.signs

    def scale(self, y0=None) -> np.ndarray:
        return self.weights

    @property
    def weights(self) -> np.ndarray:
        m = self.system.core.m
        return np.concatenate([np.ones(m), np.full(m, 1.0 / self.omega)])

    @property
    def guess_size(self) -> float:
        return float(np.linalg.norm(self.weights * self.guess()))

    def guess(self) -> np.ndarray:
        """The harmonic response with every panel slack at phase 0 (with the static sag)."""
        code = self.system.slack_code
        if not self.core.ready[code]:
            self.core._add(code)
        return self.core.Y[code].imag + self.system.core.static[code]

    def orbit(self, y0, iterations: int = 0, converged: bool = True, residual: float = math.nan):
        return _orbit(self, np.asarray(y0, dtype=float), iterations, converged, residual)


@dataclass(frozen=True, eq=False)
class PlanarOrbit:
    """One T-periodic response of the planar screen, T = 2 pi / w, with 12 states.

    The attributes of :class:`~vffs_mj.exact.periodic.PeriodicOrbit`, with 12 states.
    ``B1`` and ``B2`` are the half peak-to-peak of x1 (main frame along the deck, at its centre
    of mass) and x2 (the frames' relative along-deck displacement), the 2-DOF model's
    amplitudes. ``hi`` and ``lo`` are the extremes of the six coordinates, ``coef`` their complex
    Fourier coefficients at w, 2w, 3w. :func:`vffs_mj.planar.measures.orbit_measures` gives what a
    designer reads at the feed end, the centre and the discharge end.

    Made by :func:`planar_orbit`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    omega : float
        Excitation frequency w [rad/s].
    state0 : ndarray (12,)
        The six coordinates q = (x1, w1, theta1, x2, w2, theta2) [m, m, rad, m, m, rad] and their
        velocities at exciter phase 0.
    B1, B2 : float
        Exact half peak-to-peak of x1 and x2 [m].
    B1_h1, B2_h1 : float
        Amplitudes of the first harmonics of x1 and x2 [m].
    beta1, beta2 : float
        Phase lags of those first harmonics behind the exciter force, in (-pi, pi] [rad].
    harmonics : ndarray (2, 3)
        Amplitudes of the harmonics at w, 2w, 3w; row 0 x1, row 1 x2 [m].
    multipliers : ndarray (12,) complex
        Floquet multipliers, eigenvalues of the monodromy, sorted by decreasing modulus.
    monodromy : ndarray (12, 12)
        d y(T) / d y(0).
    stable : bool
        Newton converged and all ``|mu| < 1 - STABILITY_MARGIN``.
    max_multiplier : float
        Largest ``|mu|``.
    switch_times : tuple of float
        Instants in [0, T) at which the region changes [s].
    regions : tuple of int
        Region code of each segment (which dead zones pull, and on which side), in time order.
    asymmetry : float
        Distance of y(T/2) from -y(0), relative to ``|y(0)|`` in the weighted norm (zero for an
        orbit with the odd symmetry).
    half_monodromy : ndarray (12, 12)
        d y(T/2) / d y(0).
    iterations : int
        Newton iterations.
    converged : bool
        Whether Newton met the tolerance.
    residual : float
        Relative weighted residual ``|P(y0) - y0| / |y0|`` at ``state0``.
    hi, lo : ndarray (6,)
        Largest and smallest value of each coordinate over the period [m, m, rad, m, m, rad].
    coef : ndarray (6, 3) complex
        Complex Fourier coefficients of each coordinate at w, 2w, 3w [m or rad].
    params : Params
        The planar screen's parameters.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.planar_orbit(vf.Params.preset("paper-planar"), 100.0)
    >>> pitch = 0.5 * (orbit.hi[2] - orbit.lo[2])  # the main frame's pitch amplitude [rad]
    """

    omega: float
    state0: np.ndarray
    B1: float
    B2: float
    B1_h1: float
    B2_h1: float
    beta1: float
    beta2: float
    harmonics: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    max_multiplier: float
    switch_times: tuple
    regions: tuple
    asymmetry: float
    half_monodromy: np.ndarray
    iterations: int
    converged: bool
    residual: float
    hi: np.ndarray
    lo: np.ndarray
    coef: np.ndarray
    params: Params = field(repr=False)

    @property
    def period(self) -> float:
        """T = 2 pi / w [s]."""
        return 2 * math.pi / self.omega

    def __repr__(self) -> str:
        return (f"<PlanarOrbit at w = {self.omega:g} rad/s: B1 {self.B1 * 1e3:.4g} mm, B2 {self.B2 * 1e3:.4g} mm, "
                f"pitch {0.5 * (self.hi[2] - self.lo[2]) * 1e3:.3g} mrad, {'stable' if self.stable else 'unstable'}, "
                f"|mu|max {self.max_multiplier:.3g}" + ("" if self.converged else ", not converged") + ">")


def _orbit(pmap: PlanarPeriodMap, y0: np.ndarray, iterations, converged, residual) -> PlanarOrbit:
    y_half, Phi_half, yT, Phi_second, (codes, starts, _, _), hi, lo, coef = pmap.core.orbit(y0, _HARMONICS)
    Phi = Phi_second @ Phi_half
    regions, switches, last = [], [], None
    for code, t0 in zip(codes.tolist(), starts.tolist()):
        if code != last:
            if last is not None:
                switches.append(t0)
            regions.append(int(code))
            last = code
    D = pmap.weights
    size = max(float(np.linalg.norm(D * y0)), pmap.guess_size, 1e-300)
    if math.isnan(residual):
        residual = float(np.linalg.norm(D * (yT - y0))) / size
    mu = np.linalg.eigvals(Phi)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    mmax = float(np.abs(mu).max())
    harm = 2 * np.abs(coef[[0, 3]])
    beta = []
    for row in (0, 3):
        b = float(-cmath.phase(1j * coef[row, 0]))
        beta.append(b + 2 * math.pi if b <= -math.pi else b)
    return PlanarOrbit(
        omega=pmap.omega, state0=y0.copy(), B1=0.5 * float(hi[0] - lo[0]), B2=0.5 * float(hi[3] - lo[3]),
        B1_h1=float(harm[0, 0]), B2_h1=float(harm[1, 0]), beta1=beta[0], beta2=beta[1], harmonics=harm,
        multipliers=mu, monodromy=Phi, stable=bool(converged and mmax < 1.0 - STABILITY_MARGIN),
        max_multiplier=mmax, switch_times=tuple(switches), regions=tuple(regions),
        asymmetry=float(np.linalg.norm(D * (y_half + y0))) / size, half_monodromy=Phi_half,
        iterations=int(iterations), converged=bool(converged), residual=float(residual), hi=np.array(hi),
        lo=np.array(lo), coef=np.array(coef), params=pmap.system.params)


def planar_orbit(params: Params, omega: float, state0=None, tol: float = 1e-12, max_iter: int = 40,
                 system: PlanarSystem | None = None) -> PlanarOrbit:
    """The exact T-periodic response of the planar screen at w by Newton shooting.

    Parameters
    ----------
    params : Params
        A planar screen.
    omega : float
        Excitation frequency [rad/s].
    state0 : array_like (12,), optional
        Starting guess at phase 0; default the harmonic response with the panels slack.
    tol : float
        Relative tolerance on the Newton step.
    max_iter : int
        Most Newton iterations.
    system : PlanarSystem, optional
        The system of ``params``, when the caller has it.

    Returns
    -------
    PlanarOrbit
        Check ``converged``.

    Raises
    ------
    ParamError
        For a frequency that is not a finite number > 0.

    Notes
    -----
    The small-rotation planar model is linear on each region (the set of dead zones pulling, and
    on which side), so the period map is evaluated in closed form as for eq. (9)-(10)
    (:func:`vffs_mj.exact.periodic.periodic_orbit`), with 12 states instead of 4; each dead zone
    is the force law of eq. (10) for its panels.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> orbit = vf.planar_orbit(vf.Params.preset("paper-planar"), 100.0)
    >>> orbit.converged
    True
    """
    system = system or PlanarSystem(params)
    pmap = PlanarPeriodMap(system, omega)
    y0 = pmap.guess() if state0 is None else np.asarray(state0, dtype=float)
    y, _, it, ok, res = newton(pmap, y0, tol, max_iter, symmetric=False)
    return pmap.orbit(y, iterations=it, converged=ok)


def linear_amplitudes(model: PlanarModel, omegas, K=None) -> np.ndarray:
    """|X| of (K - w^2 M + i w C)^-1 f w^2 for every w (rows) and coordinate (columns) [m, rad]."""
    K = model.K if K is None else K
    w = np.atleast_1d(np.asarray(omegas, dtype=float))[:, None, None]
    Z = K - w * w * model.M + 1j * w * model.C
    F = (model.forcing[None, :, None] * w * w).astype(complex)
    return np.abs(np.linalg.solve(Z, F)[:, :, 0])


def _scales(system: PlanarSystem, lo: float, hi: float) -> np.ndarray:
    """Displacement and velocity scales of the 12 unknowns: the largest linear amplitude of each
    coordinate (slack and stretched) over the range, at least the slack for the displacements."""
    m = system.model
    omegas = np.linspace(lo, hi, 60)
    X = np.maximum(linear_amplitudes(m, omegas).max(axis=0), linear_amplitudes(m, omegas, m.stretched_stiffness()).max(axis=0))
    disp = max(float(X[[0, 1, 3, 4]].max()), float(m.slack.max()) if m.n_panels else 0.0, 1e-9)
    arm = 0.5 * system.params.planar.deck_length
    floor = np.array([disp, disp, disp / arm, disp, disp, disp / arm]) * 1e-2
    S = np.maximum(X, floor)
    return np.concatenate([S, S * 0.5 * (lo + hi)])


def planar_continuation(params: Params, omega_min: float = 1.0, omega_max: float = 150.0, targets=None,
                        settings: ContinuationSettings | None = None, system: PlanarSystem | None = None):
    """Continue the planar screen's periodic orbit in w through every fold, with its stability and events.

    Parameters
    ----------
    params : Params
        A planar screen.
    omega_min, omega_max : float
        Range [rad/s]; the curve starts at ``omega_min`` (low enough for a single orbit).
    targets : array_like, optional
        Frequencies at which every orbit the curve passes is returned too.
    settings : ContinuationSettings, optional
        Step control of the continuation; default ``ContinuationSettings()``.
    system : PlanarSystem, optional
        The system of ``params``, when the caller has it (built otherwise).

    Returns
    -------
    ContinuationResult
        (and, with ``targets``, the list of (index of the target, PlanarOrbit) hits).

    Raises
    ------
    ParamError
        For a frequency range that is not 0 < ``omega_min`` < ``omega_max``, finite.
    SimulationError
        When the corrector fails at the step floor (``exc.partial`` has the curve so far).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> curve = vf.planar_continuation(vf.Params.preset("paper-planar"), 1.0, 150.0)
    >>> print(curve.summary())  # doctest: +SKIP
    """
    if not (math.isfinite(omega_min) and math.isfinite(omega_max) and 0 < omega_min < omega_max):
        raise ParamError(f"frequency range {omega_min!r}..{omega_max!r}: need 0 < min < max [rad/s]")
    system = system or PlanarSystem(params)
    settings = settings or ContinuationSettings()
    S = _scales(system, omega_min, omega_max)
    curve = ArclengthCurve(lambda w: PlanarPeriodMap(system, w), S, (omega_max - omega_min) / 15.0, settings,
                           symmetric=system.symmetric, exact=system.core)
    return _run(curve, omega_min, omega_max, None, "omega", settings, targets)


@dataclass(frozen=True, eq=False)
class PlanarCurve:
    """The continued curve of a planar screen and every orbit at each grid frequency.

    Attributes
    ----------
    continuation : ContinuationResult
        The curve in arclength order with its events.
    omega : ndarray
        The grid [rad/s].
    orbits : list of list of PlanarOrbit
        Every orbit at each grid frequency (by increasing B2).
    system : PlanarSystem
    """

    continuation: ContinuationResult
    omega: np.ndarray
    orbits: list
    system: PlanarSystem = field(repr=False)

    def grid(self):
        """(omega, orbit) of every orbit on the grid, by frequency then B2."""
        return [(float(w), o) for w, row in zip(self.omega, self.orbits) for o in row]


def planar_curve(params: Params, omega, system: PlanarSystem | None = None) -> PlanarCurve:
    """The exact curve over the grid ``omega`` [rad/s]: continued from below the grid to above it.

    Raises
    ------
    SimulationError
        When the continuation stops before the end of the grid.
    """
    omega = np.sort(np.atleast_1d(np.asarray(omega, dtype=float)))
    if omega.size == 0 or not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise ParamError("omega: the frequencies must be finite and > 0 [rad/s]")
    lo, hi = float(omega.min()), float(omega.max())
    system = system or PlanarSystem(params)
    result, hits = planar_continuation(params, 0.5 * lo, max(1.25 * hi, lo + 1.0), targets=omega, system=system)
    rows: list[list] = [[] for _ in omega]
    for k, orbit in hits:
        if not orbit.converged:
            continue
        row = rows[k]
        if not any(abs(o.B2 - orbit.B2) <= 1e-9 * max(orbit.B2, 1e-12) + 1e-12 and
                   abs(o.B1 - orbit.B1) <= 1e-9 * max(orbit.B1, 1e-12) + 1e-12 for o in row):
            row.append(orbit)
    for row in rows:
        row.sort(key=lambda o: o.B2)
    missing = [float(w) for w, row in zip(omega, rows) if not row]
    if missing:
        raise SimulationError(f"the planar curve has no orbit at w = {missing[0]:.6g} rad/s")
    return PlanarCurve(continuation=result, omega=omega, orbits=rows, system=system)


def planar_continue_parameter(params: Params, key: str, start: float, stop: float, omega: float,
                              settings: ContinuationSettings | None = None, targets=None, state0=None):
    """Continue the planar screen's periodic orbit at fixed w in a parameter, through every fold.

    The planar counterpart of :func:`vffs_mj.exact.continuation.continue_parameter`: the same
    pseudo-arclength continuation, events (folds, grazing of each dead zone, period doubling,
    Neimark-Sacker) and stability, on the 12-state period map of :class:`PlanarPeriodMap`.

    Parameters
    ----------
    params : Params
        A planar screen; every value but ``key`` stays fixed.
    key : str
        Any dotted key that :meth:`Params.replace` accepts with a float value: those of the 2-DOF
        screen (``panels.slack``, ``panels.stiffness``, ``screen.k2x``, ...) and of the ``[planar]``
        table (``planar.exciter_angle`` [rad], ``planar.exciter_along`` [m], ...).
    start, stop : float
        Range of the parameter [SI units of the key]; the curve starts at ``start``.
    omega : float
        Excitation frequency w [rad/s].
    settings : ContinuationSettings, optional
        Step control of the continuation; default ``ContinuationSettings()``.
    targets : array_like, optional
        Parameter values at which every orbit the curve passes is returned too.
    state0 : array_like (12,), optional
        Starting guess of the orbit at ``start`` (a branch of several); default the harmonic
        response with the panels slack.

    Returns
    -------
    ContinuationResult
        ``value`` holds the parameter, ``omega`` is constant; the orbits are :class:`PlanarOrbit`
        (and, with ``targets``, the list of (index of the target, PlanarOrbit) hits).

    Raises
    ------
    ParamError
        For a screen that is not planar, an unknown key, a value the key does not accept, or
        ``start == stop``.
    SimulationError
        When the corrector fails at the step floor (``exc.partial`` has the curve so far).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper-planar")
    >>> curve = vf.planar_continue_parameter(p, "panels.slack", 0.004, 0.012, 100.0)  # doctest: +SKIP
    """
    if not params.is_planar:
        raise ParamError("planar_continue_parameter needs a planar screen (a [planar] table, preset 'paper-planar')")
    if not (math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: the excitation frequency must be positive [rad/s]")
    settings = settings or ContinuationSettings()
    first = PlanarSystem(params.replace(**{key: float(start)}))  # validates the key and both ends
    last = PlanarSystem(params.replace(**{key: float(stop)}))
    if start == stop:
        raise ParamError(f"{key}: start and stop are both {start!r}")
    if first.symmetric != last.symmetric:
        raise ParamError(f"{key} from {start!r} to {stop!r}: the screen's symmetry changes over the range")

    def make(p):
        return PlanarPeriodMap(PlanarSystem(params.replace(**{key: float(p)})), omega)

    S = np.maximum(_scales(first, omega, omega), _scales(last, omega, omega))
    curve = ArclengthCurve(make, S, abs(stop - start) / 15.0, settings, symmetric=first.symmetric)
    return _run(curve, float(start), float(stop), state0, key, settings, targets)
