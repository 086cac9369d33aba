"""Periodic orbits of the MuJoCo screen model: its period map, continuation, and shooting points.

:class:`MujocoPeriodMap` is one period of ``mujoco.rollout`` from a state (x1, x2, v1, v2) at
exciter phase 0 (a :class:`vffs_mj.shooting.DifferenceMap`: the monodromy is a difference
quotient, the perturbed states batched in one rollout call across threads). The continuation
of :mod:`vffs_mj.continuation` runs on it (:func:`mujoco_continuation`), and the stepped sweeps
use it to shoot each point (:func:`shooting_point`).
"""

from __future__ import annotations

import math

import numpy as np

from .mujoco_engine import MujocoSettings, Stepper
from .model import build
from .params import Params
from .periodic import STABILITY_MARGIN, PeriodicOrbit
from .shooting import DEFAULT_EPS, DifferenceMap, shoot_orbit
from .steady import PointResult, first_harmonic, half_peak_to_peak, measure

__all__ = ["DEFAULT_EPS", "MujocoPeriodMap", "mujoco_map_family", "mujoco_continuation", "shooting_point"]


class MujocoPeriodMap(DifferenceMap):
    """The period map of the MuJoCo model at one frequency, with a difference-quotient Jacobian.

    Parameters
    ----------
    stepper : Stepper
        Model and settings (integrator, steps a period); its model's time step is set per call.
    omega : float
        Excitation frequency [rad/s].
    eps : float
        Relative perturbation size of the Jacobian (see :mod:`vffs_mj.shooting`).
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
        if n is None:
            n = stepper.settings.steps_for(float(omega))
            n += n % 2
        super().__init__(stepper.screen.params, omega, n, eps, central)
        self.stepper = stepper
        self.nthread = nthread

    def trajectories(self, rows, nstep: int) -> np.ndarray:
        """All rows for ``nstep`` steps in one rollout: (k, nstep, 4) states after each step."""
        self.periods_run += len(rows) * nstep / self.n
        return self.stepper.run_batch(rows, self.omega, self.n, nstep, self.nthread)

    def integrate(self, rows, nstep: int):
        traj = self.trajectories(rows, nstep)
        return traj[:, :, :2].transpose(0, 2, 1), traj[:, -1]

    def flow(self, y0, record: bool = False, **_):
        """y(T) and the monodromy (no segments: the MuJoCo orbit has no region record)."""
        yT, J = self.shoot(y0)
        return (yT, J, []) if record else (yT, J)

    def orbit(self, y0, iterations: int = 0, converged: bool = True, residual: float = math.nan) -> PeriodicOrbit:
        """The orbit through y0: amplitudes sampled after each step as the stepped sweeps sample
        them (:func:`vffs_mj.steady.half_peak_to_peak`, :func:`~vffs_mj.steady.first_harmonic`),
        multipliers of the difference-quotient monodromy."""
        y0 = np.asarray(y0, dtype=float)
        rows, h = self.perturbed(y0)
        traj = self.trajectories(rows, self.n)
        half = self.n // 2
        Phi = self.jacobian(traj[:, -1], h)
        Phi_half = self.jacobian(traj[:, half - 1], h)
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
    integration of the panels' kink makes the curve piecewise smooth), a step floor of 1e-5
    and a corrector tolerance of 1e-7 (the difference Jacobian is good to ~1e-5). When the curve stops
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
                   eps: float = DEFAULT_EPS):
    """One stepped-sweep point of the MuJoCo model by shooting, time marching where it cannot stand in.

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
        The previous point's monodromy (see :func:`vffs_mj.shooting.shoot_orbit`).
    eps : float
        Perturbation of the forward-difference monodromy.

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
    :func:`~vffs_mj.shooting.shoot_orbit` on the full period map (N steps, as the time marching).
    A stable orbit is the point, measured on one period from it sampled as
    :func:`vffs_mj.steady.march_to_steady` samples (:func:`vffs_mj.steady.measure`).
    Otherwise (no convergence, or an unstable orbit: the branch ended at a fold) the point is
    time-marched from ``state`` (:meth:`Stepper.steady_point`), so that the sweep jumps where a
    physical run-up does.
    """
    n = stepper.settings.steps_for(omega)
    pmap = MujocoPeriodMap(stepper, omega, eps=eps, central=False, n=n)
    sel = np.concatenate([stepper.iq, stepper.iv])
    y0 = state[sel] if predictor is None else predictor
    found = shoot_orbit(pmap, y0, jacobian)
    spent = int(math.ceil(pmap.periods_run - 1e-9))
    if found is not None:
        x, y_end, Phi = found
        r = measure(x, n, omega, spent, True, stepper.settings.steady)
        return r, stepper.state_of(y_end)[0], Phi
    r, final = stepper.steady_point(state, omega)
    r = PointResult(omega=r.omega, amplitude=r.amplitude, h1=r.h1, lag=r.lag, converged=r.converged,
                    periods=r.periods + spent, steps=(r.periods + spent) * n, trace=r.trace, dt=r.dt)
    return r, final, None
