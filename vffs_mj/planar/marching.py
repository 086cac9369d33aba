"""Time integration of the planar screen to its steady state: the MuJoCo model of ``mjcf/planar/`` and
an n-DOF Newmark-beta, in stepped-sine sweeps up and down in frequency.

Both march whole excitation periods (the step T/N, N at least :data:`STEPS_PER_PERIOD` and 16
steps in the period of the highest mode) from the previous frequency's final state, and stop at a
steady period-1 orbit: the change of the state over one period, |y(T) - y(0)|, is below
:data:`TOLERANCE` of the orbit's size in the weighted norm of the exact map (velocities divided
by w). Since |y(T) - y(0)| >= (1 - |mu|max) |y(0) - y*| near a stable orbit y*, a point that
passes is within TOLERANCE / (1 - |mu|max) of the engine's own periodic orbit (1e-6 for |mu|
below 0.9). A point that does not pass after :data:`MAX_PERIODS` is flagged not converged.

Newmark-beta (average acceleration, beta = 1/4, gamma = 1/2) solves each step's equations
M a + C v + K q + sum_p h_p F_p(h_p . q) = f w^2 sin(w t) + weight by Newton's method on the
one-sided panel forces (tangent stiffness K + the pulling panels' k_p h_p h_p^T); the forces are
piecewise linear, so Newton ends when the set of pulling panels repeats, exactly. It is compiled
with numba where numba is installed. It is independent of the exact method (no closed form, no
switch location): the check of the exact orbits by time integration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exact.kernel import jit
from .measures import Motion, accelerations
from .model import PlanarModel

__all__ = ["STEPS_PER_PERIOD", "TOLERANCE", "MAX_PERIODS", "SteadyPoint", "steps_per_period", "newmark_period",
           "NewmarkStepper", "MujocoStepper", "stepped_sweep"]

STEPS_PER_PERIOD = 96
"""Fewest steps per excitation period."""
STEPS_PER_MODE = 16
"""Fewest steps per period of the highest natural frequency (panels pulling)."""
TOLERANCE = 1e-7
"""Steady state: |y(T) - y(0)| below this fraction of |y| (weighted norm)."""
MAX_PERIODS = 600
"""Most periods marched at one frequency."""


def steps_per_period(model: PlanarModel, omega: float, at_least: int = STEPS_PER_PERIOD) -> int:
    """Steps in one period at w: at least ``at_least`` and :data:`STEPS_PER_MODE` per highest mode's period."""
    import scipy.linalg

    top = float(np.sqrt(max(scipy.linalg.eigh(model.stretched_stiffness(), model.M, eigvals_only=True).max(), 0.0)))
    return max(at_least, math.ceil(STEPS_PER_MODE * top / omega - 1e-9))


@jit
def newmark_period(M, C, K, rows, k, e, forcing, weight, omega, t0, dt, n, q, v, a, record):
    """March n Newmark steps from (q, v, a) at t0; returns (q, v, a, Q, V) with the states of each step
    (Q, V of shape (n, m) when ``record``, else empty)."""
    m = q.shape[0]
    P = rows.shape[0]
    b, g = 0.25, 0.5
    c0 = 1.0 / (b * dt * dt)
    c1 = g / (b * dt)
    Q = np.empty((n if record else 0, m))
    V = np.empty((n if record else 0, m))
    pulling = np.zeros(P, dtype=np.bool_)
    for i in range(n):
        t = t0 + (i + 1) * dt
        f = forcing * (omega * omega * math.sin(omega * t)) + weight
        # predictor terms: q_{n+1} = q + dt v + dt^2 ((1/2 - b) a + b a_{n+1})
        qp = q + dt * v + dt * dt * (0.5 - b) * a
        vp = v + dt * (1.0 - g) * a
        qn = q.copy()
        for it in range(30):
            Kt = K + c0 * M + c1 * C
            rhs = f + M @ (c0 * qp) + C @ (c1 * qp - vp)
            for p in range(P):
                s = 0.0
                for j in range(m):
                    s += rows[p, j] * qn[j]
                on = s > e[p]
                pulling[p] = on
                if on:
                    for r in range(m):
                        rhs[r] += k[p] * e[p] * rows[p, r]
                        for c in range(m):
                            Kt[r, c] += k[p] * rows[p, r] * rows[p, c]
            q_new = np.linalg.solve(Kt, rhs)
            same = True
            for p in range(P):
                s = 0.0
                for j in range(m):
                    s += rows[p, j] * q_new[j]
                if (s > e[p]) != pulling[p]:
                    same = False
            qn = q_new
            if same:
                break
        a_new = c0 * (qn - qp)
        v = vp + dt * g * a_new
        q = qn
        a = a_new
        if record:
            Q[i] = q
            V[i] = v
    return q, v, a, Q, V


@dataclass
class SteadyPoint:
    """The steady state reached at one frequency: its last period, and how it was reached."""

    omega: float
    motion: Motion
    state: np.ndarray  # (q, v) at the end of the last period, phase 0
    periods: int
    converged: bool
    change: float  # |y(T) - y(0)| / |y| of the last period


class NewmarkStepper:
    """Whole periods of the planar screen by :func:`newmark_period`."""

    name = "newmark"

    def __init__(self, model: PlanarModel):
        self.model = model
        z = model
        self._args = (z.M, z.C, z.K, np.ascontiguousarray(z.rows), z.stiffness, z.slack, z.forcing, z.weight)

    def start(self, omega: float):
        self.omega = omega
        # second order (RK4: fourth): twice the steps for a comparable error, at compiled speed
        self.n = steps_per_period(self.model, omega, 2 * STEPS_PER_PERIOD)
        self.dt = 2 * math.pi / omega / self.n

    def period(self, y, record: bool):
        """One period from the state y = (q, v) at phase 0: (y_end, q, v of each step or None)."""
        m = 6
        q, v = y[:m].copy(), y[m:].copy()
        a = accelerations(self.model, self.omega, np.zeros(1), q[None], v[None])[0]
        q, v, _, Q, V = newmark_period(*self._args, self.omega, 0.0, self.dt, self.n, q, v, a, record)
        return np.concatenate([q, v]), (Q, V) if record else None


class MujocoStepper:
    """Whole periods of the MJCF model of ``mjcf/planar/`` (RK4), the exciter's ctrl w^2 sin(w t)."""

    name = "mujoco"

    def __init__(self, model: PlanarModel):
        import mujoco

        from .mjcf import planar_xml

        self.model = model
        self.mj = mujoco.MjModel.from_xml_string(planar_xml(model.params, drive="force"))  # a prescribed speed
        self.data = mujoco.MjData(self.mj)
        self._mujoco = mujoco

    def start(self, omega: float):
        self.omega = omega
        self.n = steps_per_period(self.model, omega)
        self.mj.opt.timestep = 2 * math.pi / omega / self.n
        from ..mj.model import exciter_control

        # held over each step, as the 2-DOF model's exciter (exciter_control: mid-step sample, sinc-corrected)
        self._ctrl = exciter_control(omega, self.n)

    def period(self, y, record: bool):
        from .model import _T

        mj, d, mujoco = self.mj, self.data, self._mujoco
        d.time = 0.0
        d.qpos[:] = _T @ y[:6]
        d.qvel[:] = _T @ y[6:]
        d.act[:] = 0.0
        Q = np.empty((self.n, 6)) if record else None
        V = np.empty((self.n, 6)) if record else None
        ctrl = self._ctrl
        for i in range(self.n):
            d.ctrl[0] = ctrl[i]
            mujoco.mj_step(mj, d)
            if record:
                Q[i] = d.qpos
                V[i] = d.qvel
        Tinv = np.linalg.inv(_T)
        y_end = np.concatenate([Tinv @ d.qpos, Tinv @ d.qvel])
        if record:
            return y_end, (Q @ Tinv.T, V @ Tinv.T)
        return y_end, None


def _steady(stepper, omega: float, y0, max_periods: int = MAX_PERIODS) -> SteadyPoint:
    stepper.start(omega)
    W = np.concatenate([np.ones(6), np.full(6, 1.0 / omega)])
    y = np.asarray(y0, dtype=float).copy()
    change = math.inf
    for k in range(1, max_periods + 1):
        y_new, _ = stepper.period(y, False)
        size = max(float(np.linalg.norm(W * y_new)), 1e-12)
        change = float(np.linalg.norm(W * (y_new - y))) / size
        y = y_new
        if change < TOLERANCE:
            break
    y_end, (Q, V) = stepper.period(y, True)
    n = stepper.n
    t = np.arange(1, n + 1) * (2 * math.pi / omega / n)
    # the samples at t = T/n, ..., T: rolled so that they start at phase 0
    Q, V, t = np.roll(Q, 1, axis=0), np.roll(V, 1, axis=0), np.roll(t, 1)
    t[0] = 0.0
    A = accelerations(stepper.model, omega, t, Q, V)
    motion = Motion(omega=omega, t=t, q=Q, v=V, a=A)
    return SteadyPoint(omega=omega, motion=motion, state=y_end, periods=k + 1, converged=change < TOLERANCE,
                       change=change)


def stepped_sweep(stepper, omegas, direction: str, y0=None, progress=None, out=None) -> list[SteadyPoint]:
    """A stepped-sine sweep: the steady state at each frequency in the sweep's order, each started from
    the previous one's (the first from rest, or ``y0``). ``out``: a list the points are appended to
    as they finish (kept on Ctrl-C)."""
    order = np.sort(np.asarray(omegas, dtype=float))
    if direction == "down":
        order = order[::-1]
    y = np.zeros(12) if y0 is None else np.asarray(y0, dtype=float)
    out = [] if out is None else out
    for w in order:
        point = _steady(stepper, float(w), y)
        y = point.state
        out.append(point)
        if progress is not None:
            progress()
    return out
