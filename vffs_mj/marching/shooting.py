"""Period maps of time integrations, their difference-quotient monodromy, and shooting stepped points.

A time integration with a whole number N of steps a period (MuJoCo's, Newmark-beta's) has a
period map y(0) -> y(T) on the state y = (q, q') at exciter phase 0 (x1, x2, v1, v2 for the paper's
screen), like the exact piecewise-linear system (:class:`vffs_mj.exact.periodic.PeriodMap`). :class:`DifferenceMap` gives it
the same interface (``shoot``, ``guess``, ``scale``), so that Newton shooting
(:func:`vffs_mj.exact.periodic.newton`) and the continuation (:mod:`vffs_mj.exact.continuation`) run on it;
a subclass brings only ``integrate``, which runs several initial states in one batched call.

Jacobian. The monodromy is a difference quotient of the state: the nominal state and 2m
(forward) or 2 x 2m (central) perturbed ones run in ONE call. Column j is perturbed by
dy_j = eps |D y0| / D_j, D = (1, ..., 1, 1/w, ..., 1/w). A fixed-step integration of the piecewise-linear
panel force is piecewise polynomial in y0, with kinks where a stage crosses x2 = +-e; a quotient
across a kink errs by the kink's share of the perturbation, rounding by 1e-16 / eps. The
measured error of the multipliers against the exact monodromy (``analysis/mujoco_periodic.py``,
README "Periodic orbits of the MuJoCo model"; strong case, RK4 at 48 steps a period) is flat at
the integration's own error from eps = 1e-3 to 1e-9 (stable orbit at 117.7 rad/s: 1.98e-5;
unstable at 116.3 rad/s: 2.81e-2, flat in the steps a period as well, i.e. the model's, not
the quotient's); it grows at 1e-2 (1.7e-3 on the stable orbit: the perturbation straddles
many kinks) and rounding shows from 1e-10. DEFAULT_EPS = 1e-4 lies a decade inside the large
end of the flat range: a quotient over a larger step averages the kinks. At 1e-6 the strong
case's curve once stopped at a corner at 120.52 rad/s; since the corrector's corner steps it
completes at both. Measured 2026-12-16 (``mujoco_continuation`` of the strong case over 100-130
rad/s, unrefined): at 1e-4, 309 points in 27.5 s with every fold of docs/guide/mujoco-periodic.md (121.27, the step's Z pairs at
121.23/121.24 and 120.52/120.59, 111.32); at 1e-6, 232 points in 15.9 s without the lower Z
pair. No test tells the two apart: 1e-4 is a choice, not a requirement.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ParamError, SimulationError
from ..exact.periodic import STABILITY_MARGIN, PeriodMap, newton
from ..screens import as_screen
from .steady import measure

__all__ = ["DEFAULT_EPS", "SECANT_TRUST", "REFRESH_POINTS", "DifferenceMap", "shoot_orbit", "shoot_or_march",
           "stepped_sweep"]

DEFAULT_EPS = 1e-4
"""Relative perturbation of the difference-quotient monodromy (see the module docstring)."""


class DifferenceMap:
    """The period map of a time integration at one frequency, with a difference-quotient Jacobian.

    Subclasses implement :meth:`integrate`.

    Parameters
    ----------
    params : Params or Screen
        The screen.
    omega : float
        Excitation frequency [rad/s].
    n : int
        Steps a period.
    eps : float
        Relative perturbation size of the Jacobian.
    central : bool
        Central differences (2 x 2m perturbed states) or forward (2m).

    Attributes
    ----------
    pair : (int, int)
        The state's indices of x1 and x2.
    """

    def __init__(self, params, omega: float, n: int, eps: float = DEFAULT_EPS, central: bool = True):
        omega = float(omega)
        if not math.isfinite(omega) or omega <= 0:
            raise ParamError(f"omega = {omega!r}: must be a finite number > 0 [rad/s]")
        self.screen = as_screen(params)
        self.params = self.screen.params
        self.omega = omega
        self.T = 2 * math.pi / omega
        self.n = int(n)
        self.eps = float(eps)
        self.central = central
        self.size = 2 * self.screen.m
        self.pair = (self.screen.main, self.screen.relative)
        self._exact = PeriodMap(self.screen, omega)
        self.periods_run = 0.0  # periods integrated, perturbed trajectories included

    def integrate(self, rows, nstep: int):
        """Integrate every row (q, q') at phase 0 for ``nstep`` steps, in one call.

        Returns (x, end): the states after each step, shape (k, 2m, nstep), and the final states
        (k, 2m). Adds the periods to ``periods_run``.
        """
        raise NotImplementedError

    def guess(self) -> np.ndarray:
        """The slack screen's harmonic response (eq. 13) at phase 0, as the exact map's."""
        return self._exact.guess()

    def scale(self, y0) -> np.ndarray:
        """Weights (1, ..., 1, 1/w, ..., 1/w)."""
        return self._exact.scale(y0)

    def perturbed(self, y0):
        """The nominal state and its perturbations (rows), and the perturbation sizes (2m,)."""
        D = self.scale(None)
        size = max(np.linalg.norm(D * y0), np.linalg.norm(D * self.guess()), 1e-300)
        h = self.eps * size / D
        rows = [y0]
        for j in range(self.size):
            e = np.zeros(self.size)
            e[j] = h[j]
            rows.append(y0 + e)
            if self.central:
                rows.append(y0 - e)
        return np.array(rows), h

    def jacobian(self, ends, h) -> np.ndarray:
        """The difference quotient from the end states of :meth:`perturbed`'s rows."""
        J = np.empty((self.size, self.size))
        for j in range(self.size):
            if self.central:
                J[:, j] = (ends[1 + 2 * j] - ends[2 + 2 * j]) / (2 * h[j])
            else:
                J[:, j] = (ends[1 + j] - ends[0]) / h[j]
        return J

    def shoot(self, y0, symmetric: bool = False):
        """P(y0) and its Jacobian (or -y(T/2) and -Phi_half with ``symmetric``), as ``PeriodMap.shoot``."""
        y0 = np.asarray(y0, dtype=float)
        rows, h = self.perturbed(y0)
        _, ends = self.integrate(rows, self.n // 2 if symmetric else self.n)
        J = self.jacobian(ends, h)
        if symmetric:
            return -ends[0], -J
        return ends[0], J


SECANT_TRUST = 0.95
"""Largest |multiplier| of the secant (Broyden) monodromy that :func:`shoot_orbit` trusts for the
stability of an orbit; above it, and when asked, the difference quotient is computed."""

REFRESH_POINTS = 8
"""A stepped shooting sweep recomputes the difference-quotient monodromy at least every this many
points (in between, the secant one carried from point to point serves, see ``shoot_orbit``)."""


def shoot_orbit(pmap: DifferenceMap, y0, jacobian=None, tol: float = 1e-8, max_iter: int = 8,
                fresh: bool = True):
    """A stable periodic orbit of ``pmap`` from the predicted state y0, or None.

    Parameters
    ----------
    pmap : DifferenceMap
    y0 : array_like (2m,)
        Predicted state at phase 0.
    jacobian : ndarray (2m, 2m), optional
        A monodromy near the orbit's (the previous point's); default one computed at y0.
    tol : float
        Relative weighted step at which the iteration stops.
    max_iter : int
    fresh : bool
        Always compute the difference-quotient monodromy at the orbit; otherwise only where the
        secant one has a multiplier above SECANT_TRUST (or Newton ran).

    Returns
    -------
    (x, y_end, monodromy, fresh) or None
        The states over one period from the orbit (2m, n), the state after it, the monodromy there
        and whether it is a difference quotient (False: the secant one); None when the
        iteration does not converge or the orbit is not stable.

    Notes
    -----
    Broyden's method from y0: (J - I) dy = y - P(y) starting with J the given monodromy,
    updated by rank one along each step (weights D), one nominal period an iteration; where that
    does not converge in ``max_iter`` (near grazing the secant model can stall), up to four
    Newton iterations with fresh difference Jacobians. Then the nominal and the perturbed states
    run one period in one call: the nominal one is the measured period and the perturbed ones
    give the orbit's monodromy, whose multipliers must all lie inside the unit circle. Away from
    a fold (secant multipliers below SECANT_TRUST, when ``fresh`` is False) the perturbed
    states are skipped and the secant monodromy stands in: the stability of an orbit with
    |mu| < 0.95 does not hang on the secant model's error (~1e-2 at most).
    """
    y = np.array(y0, dtype=float)
    D = pmap.scale(None)
    n = pmap.n
    ok = False
    try:
        if jacobian is None:
            _, jacobian = pmap.shoot(y)
        I = np.eye(len(y))
        A = jacobian - I
        F = pmap.integrate(y[None], n)[1][0] - y
        for _ in range(max_iter):
            dy = np.linalg.solve(A, -F)
            y = y + dy
            if np.linalg.norm(D * dy) <= tol * max(np.linalg.norm(D * y), 1e-300):
                ok = True
                break
            F_new = pmap.integrate(y[None], n)[1][0] - y
            A = A + np.outer(F_new - F - A @ dy, D * D * dy) / float((D * dy) @ (D * dy))
            F = F_new
        if not ok:
            y, _, _, ok, _ = newton(pmap, y, tol=tol, max_iter=4)
            fresh = True
        if not ok:
            return None
        Phi = A + I
        fresh = fresh or float(np.abs(np.linalg.eigvals(Phi)).max()) > SECANT_TRUST
        if fresh:
            rows, h = pmap.perturbed(y)
            x, ends = pmap.integrate(rows, n)
            Phi = pmap.jacobian(ends, h)
        else:
            x, ends = pmap.integrate(y[None], n)
    except (np.linalg.LinAlgError, SimulationError):
        return None  # a wild step can make the integration diverge: time marching decides
    size = max(np.linalg.norm(D * y), 1e-300)
    if np.linalg.norm(D * (ends[0] - y)) > 1e3 * tol * size:
        return None
    if float(np.abs(np.linalg.eigvals(Phi)).max()) >= 1.0 - STABILITY_MARGIN:
        return None
    return x[0], ends[0], Phi, fresh


def shoot_or_march(pmap: DifferenceMap, y0, jacobian, fresh: bool, steady, march, to_state=None):
    """One stepped point by shooting on ``pmap`` from ``y0``; time marching where it cannot stand in.

    Parameters
    ----------
    pmap : DifferenceMap
        The engine's period map at the point's frequency.
    y0, jacobian, fresh
        As :func:`shoot_orbit`.
    steady : SteadyState
        How the orbit's period is measured (:func:`vffs_mj.marching.steady.measure`).
    march : callable
        ``march() -> (PointResult, state)``: the point time-marched from the previous state.
    to_state : callable, optional
        The engine's state from an orbit's (q, q') (default: that vector itself).

    Returns
    -------
    (PointResult, state, monodromy or None, fresh)
        A stable orbit is the point, measured on one period from it. Otherwise (no convergence,
        or an unstable orbit: the branch ended at a fold) the point is time-marched, so that the
        sweep jumps where a physical run-up does; its ``periods`` count the shooting's too.
    """
    found = shoot_orbit(pmap, y0, jacobian, fresh=fresh)
    spent = int(math.ceil(pmap.periods_run - 1e-9))
    if found is not None:
        x, y_end, Phi, fresh = found
        r = dataclasses.replace(measure(x, pmap.n, pmap.omega, spent, True, steady, orbit=True, pair=pmap.pair),
                                steady="shooting")
        return r, (y_end if to_state is None else to_state(y_end)), Phi, fresh
    r, state = march()
    total = r.periods + spent
    return dataclasses.replace(r, periods=total, steps=total * pmap.n), state, None, False


def stepped_sweep(grid, state, march, shoot=None, project=None, stop=None, progress=None, out=None) -> list:
    """The stepped-sine sweep of every time-marching engine: each point from the previous one.

    Parameters
    ----------
    grid : sequence of float
        Frequencies [rad/s] in sweep order.
    state : ndarray
        The engine's state at the start (at rest).
    march : callable
        ``march(w, state) -> (PointResult or None, state)``: the point by time marching.
    shoot : callable, optional
        ``shoot(w, state, predictor, jacobian, fresh) -> (PointResult, state, jacobian, fresh)``
        (see :func:`shoot_or_march`). Every point after the first is shot from a secant predictor
        through the two previous points' orbits (the previous orbit at the second point:
        ``predictor`` None). The jacobian is carried from point to point and recomputed as a
        difference quotient at least every :data:`REFRESH_POINTS` points.
    project : callable, optional
        The (q, q') of an engine state, for the predictor (default: the state itself).
    stop : threading.Event, optional
        Ends the sweep before the next point.
    progress : Progress, optional
    out : list, optional
        The points are appended here as they finish (so that they survive an error).
    """
    out = [] if out is None else out
    history: list[tuple[float, np.ndarray]] = []
    jacobian, age = None, 0
    for w in grid:
        if stop is not None and stop.is_set():
            break
        w = float(w)
        if shoot is not None and history:
            predictor = None
            if len(history) >= 2:
                (w0, y0), (w1, y1) = history[-2], history[-1]
                predictor = y1 + (y1 - y0) * (w - w1) / (w1 - w0)
            result, state, jacobian, fresh = shoot(w, state, predictor, jacobian, age >= REFRESH_POINTS)
            age = 0 if fresh else age + 1
        else:
            result, state = march(w, state)
        history.append((w, np.array(state if project is None else project(state), dtype=float)))
        if result is not None:
            out.append(result)
        if progress is not None:
            progress.advance()
    return out
