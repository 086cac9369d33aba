"""Periodic orbits of the MuJoCo screen model: its period map, shooting, continuation, shooting sweeps.

The MuJoCo model integrated with a whole number N of steps a period (``MujocoSettings``) has a
period map y(0) -> y(T) on the state y = (x1, x2, v1, v2) at exciter phase 0, like the exact
piecewise-linear system (:class:`vffs_mj.periodic.PeriodMap`). :class:`MujocoPeriodMap` gives it
the same interface (``shoot``, ``guess``, ``scale``, ``orbit``), so that Newton shooting
(:func:`vffs_mj.periodic.newton`) and the continuation with its event detection
(:mod:`vffs_mj.continuation`) run on it unchanged.

Jacobian. The monodromy is a difference quotient of the state: the 2 x 4 (central) or 4
(forward) perturbed initial states and the nominal one run in ONE ``mujoco.rollout`` call,
across threads. A perturbation of column j is dy_j = eps |D y0| / D_j, D = (1, 1, 1/w, 1/w) the
weights of ``PeriodMap.scale``. The RK4 map of the piecewise-linear panel force is piecewise
polynomial in y0 with kinks where a stage crosses x2 = +-e: a difference quotient across a kink
errs by the kink's share of the step, rounding by 1e-16 / eps. ``eps`` (DEFAULT_EPS) is the value
that minimised the error of the multipliers against the exact monodromy in
``analysis/mujoco_periodic.py`` (README, "Periodic orbits of the MuJoCo model").
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParamError, SimulationError
from .mujoco_engine import MujocoSettings, Stepper
from .model import build
from .params import Params
from .periodic import STABILITY_MARGIN, PeriodicOrbit, PeriodMap, ScreenSystem, newton
from .steady import PointResult, first_harmonic, half_peak_to_peak, measure

__all__ = ["DEFAULT_EPS", "MujocoPeriodMap", "mujoco_map_family", "mujoco_continuation", "shooting_point"]

DEFAULT_EPS = 1e-6
"""Relative perturbation of the difference-quotient monodromy (see the module docstring)."""


class MujocoPeriodMap:
    """The period map of the MuJoCo model at one frequency, with a difference-quotient Jacobian.

    Parameters
    ----------
    stepper : Stepper
        Model and settings (integrator, steps a period); its model's time step is set per call.
    omega : float
        Excitation frequency [rad/s].
    eps : float
        Relative perturbation size of the Jacobian.
    central : bool
        Central differences (8 perturbed states) or forward (4).
    nthread : int
        Threads of the batched rollout.
    n : int, optional
        Steps a period; default ``settings.steps_for(omega)`` rounded up to an even count (the
        half-period map of the symmetric continuation needs one).
    """

    def __init__(self, stepper: Stepper, omega: float, eps: float = DEFAULT_EPS, central: bool = True,
                 nthread: int = 2, n: int | None = None):
        omega = float(omega)
        if not math.isfinite(omega) or omega <= 0:
            raise ParamError(f"omega = {omega!r}: must be a finite number > 0 [rad/s]")
        self.stepper = stepper
        self.omega = omega
        self.T = 2 * math.pi / omega
        if n is None:
            n = stepper.settings.steps_for(omega)
            n += n % 2  # the half-period map needs an even count
        self.n = int(n)
        self.eps = float(eps)
        self.central = central
        self.nthread = nthread
        self._exact = PeriodMap(ScreenSystem(stepper.screen.params), omega)
        self.periods_run = 0.0  # periods integrated, perturbed trajectories included

    def guess(self) -> np.ndarray:
        """The slack screen's harmonic response (eq. 13) at phase 0, as the exact map's."""
        return self._exact.guess()

    def scale(self, y0) -> np.ndarray:
        """Weights (1, 1, 1/w, 1/w)."""
        return self._exact.scale(y0)

    def _perturbations(self, y0):
        D = self.scale(None)
        size = max(np.linalg.norm(D * y0), np.linalg.norm(D * self.guess()), 1e-300)
        h = self.eps * size / D
        rows = [y0]
        for j in range(4):
            e = np.zeros(4)
            e[j] = h[j]
            rows.append(y0 + e)
            if self.central:
                rows.append(y0 - e)
        return np.array(rows), h

    def _jacobian(self, ends, h):
        J = np.empty((4, 4))
        for j in range(4):
            if self.central:
                J[:, j] = (ends[1 + 2 * j] - ends[2 + 2 * j]) / (2 * h[j])
            else:
                J[:, j] = (ends[1 + j] - ends[0]) / h[j]
        return J

    def integrate(self, rows, nstep: int) -> np.ndarray:
        """All rows for ``nstep`` steps in one rollout: (k, nstep, 4)."""
        self.periods_run += len(rows) * nstep / self.n
        return self.stepper.run_batch(rows, self.omega, self.n, nstep, self.nthread)

    def shoot(self, y0, symmetric: bool = False):
        """P(y0) and its Jacobian (or -y(T/2) and -Phi_half with ``symmetric``), as ``PeriodMap.shoot``."""
        y0 = np.asarray(y0, dtype=float)
        rows, h = self._perturbations(y0)
        nstep = self.n // 2 if symmetric else self.n
        ends = self.integrate(rows, nstep)[:, -1]
        J = self._jacobian(ends, h)
        if symmetric:
            return -ends[0], -J
        return ends[0], J

    def flow(self, y0, record: bool = False, **_):
        """y(T) and the monodromy (no segments: the MuJoCo orbit has no region record)."""
        yT, J = self.shoot(y0)
        return (yT, J, []) if record else (yT, J)

    def orbit(self, y0, iterations: int = 0, converged: bool = True, residual: float = math.nan) -> PeriodicOrbit:
        """The orbit through y0: amplitudes sampled after each step as the stepped sweeps sample
        them (:func:`vffs_mj.steady.half_peak_to_peak`, :func:`~vffs_mj.steady.first_harmonic`),
        multipliers of the difference-quotient monodromy."""
        y0 = np.asarray(y0, dtype=float)
        rows, h = self._perturbations(y0)
        traj = self.integrate(rows, self.n)
        half = self.n // 2
        Phi = self._jacobian(traj[:, -1], h)
        Phi_half = self._jacobian(traj[:, half - 1], h)
        x = traj[0, :, :2].T
        D = self.scale(None)
        size = max(np.linalg.norm(D * y0), np.linalg.norm(D * self.guess()), 1e-300)
        if math.isnan(residual):
            residual = float(np.linalg.norm(D * (traj[0, -1] - y0)) / size)
        amp = half_peak_to_peak(x)
        harm = np.empty((2, 3))
        for k in (1, 2, 3):
            harm[:, k - 1] = first_harmonic(x, self.n / k)[0]
        _, lag = first_harmonic(x, self.n)
        mu = np.linalg.eigvals(Phi)
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
        mmax = float(np.abs(mu).max())
        return PeriodicOrbit(
            omega=self.omega, state0=y0.copy(), B1=float(amp[0]), B2=float(amp[1]),
            B1_h1=float(harm[0, 0]), B2_h1=float(harm[1, 0]), beta1=float(lag[0]), beta2=float(lag[1]),
            harmonics=harm, multipliers=mu, monodromy=Phi, stable=bool(mmax < 1.0 - STABILITY_MARGIN),
            max_multiplier=mmax, switch_times=(), regions=(),
            asymmetry=float(np.linalg.norm(D * (traj[0, half - 1] + y0)) / size),
            half_monodromy=Phi_half, iterations=int(iterations), converged=bool(converged),
            residual=float(residual), params=self.stepper.screen.params)


def mujoco_map_family(params: Params, settings: MujocoSettings | None = None, eps: float = DEFAULT_EPS,
                      central: bool = True, nthread: int = 2):
    """A function w -> MujocoPeriodMap on one model (the family the continuation follows)."""
    stepper = Stepper(build(params), settings or MujocoSettings())

    def make(omega):
        return MujocoPeriodMap(stepper, omega, eps=eps, central=central, nthread=nthread)

    return make


def mujoco_continuation(params: Params, omega_min: float, omega_max: float,
                        settings: MujocoSettings | None = None, continuation=None, eps: float = DEFAULT_EPS):
    """The MuJoCo model's periodic orbits continued in w over [omega_min, omega_max].

    The continuation of :func:`vffs_mj.continuation.continue_frequency` (its predictor-corrector
    and event detection) on :class:`MujocoPeriodMap`, with corner steps on (the fixed-step
    integration of the panels' kink makes the curve piecewise smooth). When the curve stops
    early, the curve traced so far is returned (``complete=False``, ``message`` says where).

    Returns
    -------
    ContinuationResult
    """
    from .continuation import ContinuationSettings, continue_frequency
    from .errors import SimulationError

    st = continuation or ContinuationSettings(ds_min=1e-5, max_angle=0.5, tol=1e-7, rel_residual=1e-9,
                                              corner_steps=True)
    make = mujoco_map_family(params, settings, eps=eps)
    try:
        return continue_frequency(params, omega_min, omega_max, settings=st, period_map=make)
    except SimulationError as exc:
        if getattr(exc, "partial", None) is None:
            raise
        return exc.partial


def shooting_point(stepper: Stepper, state: np.ndarray, omega: float, predictor=None, jacobian=None,
                   eps: float = DEFAULT_EPS, tol: float = 1e-9, max_iter: int = 8):
    """One stepped-sweep point by shooting, time marching where shooting cannot stand in.

    Parameters
    ----------
    stepper : Stepper
    state : ndarray
        The previous point's final full-physics state (phase 0).
    omega : float
        [rad/s].
    predictor : array_like (4,), optional
        Predicted (x1, x2, v1, v2) of the orbit (default: that of ``state``).
    jacobian : ndarray (4, 4), optional
        A monodromy near the orbit's (the previous point's), for the chord iteration; default
        one computed at the predictor.
    eps : float
        Perturbation of the forward-difference monodromy.
    tol : float
        Relative weighted step at which the iteration stops.
    max_iter : int

    Returns
    -------
    result : PointResult
        ``periods`` counts every period integrated at the point, perturbed ones included.
    state : ndarray
        Final full-physics state.
    monodromy : ndarray (4, 4) or None
        At the orbit, when it is the point (None after time marching).

    Notes
    -----
    The fixed point of the period map (N steps, as the time marching) is found from the
    predictor by Broyden's method: (J - I) dy = y - P(y) starting with J the given monodromy,
    updated by rank one along each step, one nominal period an iteration; where that does not
    converge in ``max_iter`` (near grazing), by up to four Newton iterations with fresh
    difference Jacobians. Then the nominal and four perturbed states run one period in one
    batched rollout: the nominal one is the measured period (sampled as
    :func:`vffs_mj.steady.march_to_steady` samples, :func:`vffs_mj.steady.measure`) and the
    perturbed ones give the orbit's monodromy. A fixed point whose multipliers are all inside
    the unit circle is the point. Otherwise (no convergence, or an unstable orbit: the branch
    ended at a fold) the point is time-marched from ``state`` (:meth:`Stepper.steady_point`),
    so that the sweep jumps where a physical run-up does.
    """
    n = stepper.settings.steps_for(omega)
    pmap = MujocoPeriodMap(stepper, omega, eps=eps, central=False, n=n)
    sel = np.concatenate([stepper.iq, stepper.iv])
    y = state[sel].copy() if predictor is None else np.array(predictor, dtype=float)
    D = pmap.scale(None)
    ok = False
    try:
        if jacobian is None:
            _, jacobian = pmap.shoot(y)
        A = jacobian - np.eye(4)
        F = pmap.integrate(y[None], n)[0, -1] - y
        for _ in range(max_iter):
            dy = np.linalg.solve(A, -F)
            y = y + dy
            size = max(np.linalg.norm(D * y), 1e-300)
            if np.linalg.norm(D * dy) <= tol * size:
                ok = True
                break
            F_new = pmap.integrate(y[None], n)[0, -1] - y
            # Broyden's update of A = J - I along the step (weighted by D)
            A = A + np.outer(F_new - F - A @ dy, D * D * dy) / float((D * dy) @ (D * dy))
            F = F_new
        if not ok:
            # near grazing the secant model can stall: Newton with fresh difference Jacobians
            y, _, _, ok, _ = newton(pmap, y, tol=tol, max_iter=4)
            size = max(np.linalg.norm(D * y), 1e-300)
        if ok:
            rows, h = pmap._perturbations(y)
            traj = pmap.integrate(rows, n)
            Phi = pmap._jacobian(traj[:, -1], h)
            resid = np.linalg.norm(D * (traj[0, -1] - y)) / size
            ok = resid <= 1e3 * tol and float(np.abs(np.linalg.eigvals(Phi)).max()) < 1.0 - STABILITY_MARGIN
    except (np.linalg.LinAlgError, SimulationError):
        ok = False  # a wild step can make MuJoCo diverge: time marching decides
    spent = int(math.ceil(pmap.periods_run - 1e-9))
    if ok:
        x = traj[0, :, :2].T
        r = measure(x, n, omega, spent, True, stepper.settings.steady)
        return r, stepper.state_of(traj[0, -1])[0], Phi
    r, final = stepper.steady_point(state, omega)
    r = PointResult(omega=r.omega, amplitude=r.amplitude, h1=r.h1, lag=r.lag, converged=r.converged,
                    periods=r.periods + spent, steps=(r.periods + spent) * n, trace=r.trace, dt=r.dt)
    return r, final, None
