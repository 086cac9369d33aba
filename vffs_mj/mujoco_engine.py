"""The ``mujoco`` method: stepped-sine sweeps and single runs of the MuJoCo screen model (``mujoco.rollout``)."""

from __future__ import annotations

import copy
import math
import threading
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from .errors import ParamError, SimulationError
from .model import ScreenModel, build, exciter_control, exciter_force
from .params import Params
from .progress import Progress
from .results import Curve, TimeSeries
from .steady import PointResult, SteadyState, march_to_steady, points_to_curve

__all__ = [
    "MujocoSettings",
    "EngineSettings",
    "Stepper",
    "mujoco_sweep",
    "engine_sweep",
    "sweep_direction",
    "simulate",
]

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}


@dataclass(frozen=True)
class MujocoSettings:
    """How the MuJoCo method integrates a point.

    Parameters
    ----------
    integrator : str
        MuJoCo integrator: ``rk4``, ``euler``, ``implicitfast`` or ``implicit``.
    steps_per_period : int
        Fewest steps per excitation period; the time step is T / N with N an integer, so that a
        period is a whole number of steps.
    dt_max : float
        Largest time step [s]; at low frequencies N grows to keep dt <= dt_max (the natural
        frequencies, up to ~130 rad/s here, must stay resolved).
    steady : SteadyState
        Convergence test and measurement.

    Notes
    -----
    The defaults come from the convergence study in ``analysis/convergence.py`` (README): RK4 at
    48 steps a period is within 1e-3 of the reference everywhere it was tested, including a
    stepped sweep through the second resonance, where the panels' kink falling anywhere inside a
    step makes the error vary from one frequency to the next (32 steps: 2.3e-3 there).
    """

    integrator: str = "rk4"
    steps_per_period: int = 48
    dt_max: float = 4e-3
    steady: SteadyState = SteadyState()

    def steps_for(self, omega: float) -> int:
        """Steps per excitation period at ``omega`` [rad/s]."""
        period = 2 * math.pi / omega
        return max(self.steps_per_period, math.ceil(period / self.dt_max - 1e-9))


EngineSettings = MujocoSettings
"""Former name of :class:`MujocoSettings`."""


class Stepper:
    """One MjModel/MjData pair that integrates whole periods with ``mujoco.rollout``.

    The exciter's control is :func:`~vffs_mj.model.exciter_control`: held constant over each step
    at w^2 sin(w (k + 1/2) dt) / sinc(w dt/2), so that the held force has exactly the right first
    harmonic.
    """

    def __init__(self, screen: ScreenModel, settings: MujocoSettings):
        self.screen = screen
        self.settings = settings
        self.model = copy.copy(screen.model)
        self.model.opt.integrator = _INTEGRATORS[settings.integrator]
        # Sensors are not read during sweeps.
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
        self.data = mujoco.MjData(self.model)
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.model, self.spec)
        # Offsets in the full-physics state: time, then qpos, then qvel.
        self.iq = 1 + np.array([screen.qpos_x1, screen.qpos_x2])
        self.iv = 1 + self.model.nq + np.array([screen.qpos_x1, screen.qpos_x2])

    def rest_state(self) -> np.ndarray:
        return np.zeros(self.nstate)

    def run(self, state: np.ndarray, omega: float, n: int, periods: int) -> np.ndarray:
        """Integrate ``periods`` periods of ``n`` steps from ``state``; returns the states."""
        nstep = n * periods
        self.model.opt.timestep = 2 * math.pi / omega / n
        control = np.tile(exciter_control(omega, n), periods).reshape(1, nstep, 1)
        out = np.empty((1, nstep, self.nstate))
        init = state.reshape(1, -1).copy()
        init[0, 0] = 0.0
        self.data.warning.number[:] = 0
        rollout.rollout([self.model], [self.data], init, control, state=out, nstep=nstep, skip_checks=True)
        if not np.all(np.isfinite(out[0, -1])) or not np.all(np.isfinite(out[0, :, self.iq])):
            raise SimulationError(
                f"MuJoCo diverged at w = {omega:.3f} rad/s (time step {self.model.opt.timestep:.3g} s): "
                "reduce EngineSettings.dt_max or raise steps_per_period, or check the parameters"
            )
        if np.any(self.data.warning.number):
            which = [mujoco.mjtWarning(i).name for i in np.nonzero(self.data.warning.number)[0]]
            raise SimulationError(f"MuJoCo warned {', '.join(which)} at w = {omega:.3f} rad/s")
        return out[0]

    def state_of(self, y) -> np.ndarray:
        """Full-physics states of (x1, x2, v1, v2) rows [m, m/s]: shape (k, nstate)."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        out = np.zeros((len(y), self.nstate))
        out[:, self.iq] = y[:, :2]
        out[:, self.iv] = y[:, 2:]
        return out

    def run_batch(self, y, omega: float, n: int, nstep: int, nthread: int = 2) -> np.ndarray:
        """Integrate ``nstep`` steps (period of ``n`` steps) from every row of ``y`` in one rollout.

        The rows (x1, x2, v1, v2) at exciter phase 0 run in one ``mujoco.rollout`` call across
        ``nthread`` threads (one MjData each). Returns (k, nstep, 4): x1, x2, v1, v2 after each step.
        """
        init = self.state_of(y)
        k = len(init)
        self.model.opt.timestep = 2 * math.pi / omega / n
        periods = math.ceil(nstep / n)
        control = np.tile(exciter_control(omega, n), periods)[:nstep].reshape(1, nstep, 1)
        nthread = max(1, min(nthread, k))
        pool = getattr(self, "_pool", None)
        if pool is None or len(pool) < nthread:
            pool = self._pool = [mujoco.MjData(self.model) for _ in range(nthread)]
        for d in pool:
            d.warning.number[:] = 0
        out = np.empty((k, nstep, self.nstate))
        rollout.rollout([self.model] * k, pool[:nthread], init, np.broadcast_to(control, (k, nstep, 1)).copy(),
                        state=out, nstep=nstep, skip_checks=True)
        sel = np.concatenate([self.iq, self.iv])
        traj = out[:, :, sel]
        if not np.all(np.isfinite(traj)):
            raise SimulationError(f"MuJoCo diverged at w = {omega:.3f} rad/s (time step "
                                  f"{self.model.opt.timestep:.3g} s)")
        if any(np.any(d.warning.number) for d in pool[:nthread]):
            raise SimulationError(f"MuJoCo warned at w = {omega:.3f} rad/s")
        return traj

    def steady_point(self, state: np.ndarray, omega: float) -> tuple[PointResult, np.ndarray]:
        """Run one frequency until steady (or the cap); returns the result and the final state."""
        n = self.settings.steps_for(omega)
        box = [state]

        def advance(active, periods):
            states = self.run(box[0], omega, n, periods)
            box[0] = states[-1]
            return states[:, self.iq].T[None]

        (result,) = march_to_steady(advance, [omega], n, self.settings.steady)
        return result, box[0]


STEADY_MODES = ("transient", "shooting")
"""How a stepped point reaches its steady state: time marching, or Newton shooting with time
marching as the fallback (:func:`vffs_mj.mujoco_periodic.shooting_point`)."""


def sweep_direction(stepper: Stepper, omega: np.ndarray, progress: Progress | None = None,
                    steady: str = "transient") -> list[PointResult]:
    """Stepped-sine sweep over ``omega`` in the given order, each point from the previous state.

    With ``steady="shooting"`` each point is Newton shooting from a secant predictor through
    the two previous points' orbits (the previous orbit at the second point), falling back to
    time marching from the previous state where the orbit is not found or is unstable.
    """
    if steady not in STEADY_MODES:
        raise ParamError(f"steady '{steady}': allowed: {', '.join(STEADY_MODES)}")
    state = stepper.rest_state()
    out = []
    sel = np.concatenate([stepper.iq, stepper.iv])
    history: list[tuple[float, np.ndarray]] = []
    Phi = None
    for w in omega:
        w = float(w)
        if steady == "shooting" and history:
            from .mujoco_periodic import shooting_point

            predictor = None
            if len(history) >= 2:
                (w0, y0), (w1, y1) = history[-2], history[-1]
                predictor = y1 + (y1 - y0) * (w - w1) / (w1 - w0)
            result, state, Phi = shooting_point(stepper, state, w, predictor, Phi)
        else:
            result, state = stepper.steady_point(state, w)
        history.append((w, state[sel].copy()))
        out.append(result)
        if progress is not None:
            progress.advance()
    return out


def mujoco_sweep(params: Params, omega, directions=("up", "down"), settings: MujocoSettings | None = None,
                 progress: bool = False, steady: str = "transient") -> list[Curve]:
    """Stepped-sine sweeps of the MuJoCo model, the directions run concurrently (one thread each).

    Parameters
    ----------
    params : Params
    omega : array_like
        Grid [rad/s]; swept in increasing order for ``up`` and decreasing for ``down``.
    directions : sequence of {"up", "down"}
    settings : EngineSettings, optional
    progress : bool
        Progress bar on stderr (shown only when stderr is a terminal).
    steady : {"transient", "shooting"}
        How each point reaches its steady state (see :func:`sweep_direction`).

    Returns
    -------
    list of Curve
        One per direction, rows in sweep order; ``B1``/``B2`` are half peak-to-peak.
    """
    settings = settings or MujocoSettings()
    screen = build(params)
    grid = np.sort(np.asarray(omega, dtype=float))
    bar = Progress(total=len(grid) * len(directions), label="mujoco sweep", enabled=progress)
    results: dict[str, list[PointResult]] = {}
    errors: list[BaseException] = []

    def work(direction):
        try:
            order = grid if direction == "up" else grid[::-1]
            results[direction] = sweep_direction(Stepper(screen, settings), order, bar, steady)
        except BaseException as exc:  # re-raised in the calling thread
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(d,), daemon=True) for d in directions]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    bar.close()
    if errors:
        raise errors[0]
    return [points_to_curve(results[d], d, method="mujoco") for d in directions]


engine_sweep = mujoco_sweep
"""Former name of :func:`mujoco_sweep`."""


def simulate(params: Params, omega: float, duration: float, from_rest: bool = True,
             settings: MujocoSettings | None = None) -> TimeSeries:
    """Integrate the MuJoCo model at one frequency for ``duration`` seconds.

    Parameters
    ----------
    params : Params
    omega : float
        Excitation frequency [rad/s].
    duration : float
        Simulated time [s] (whole periods are integrated, the samples up to ``duration`` kept).
    from_rest : bool
        Start from rest; with False, start from the steady state found by a stepped point at
        ``omega`` from rest (the branch reached from rest).
    settings : MujocoSettings, optional

    Returns
    -------
    TimeSeries
    """
    settings = settings or MujocoSettings()
    screen = build(params)
    stepper = Stepper(screen, settings)
    state = stepper.rest_state()
    if not from_rest:
        _, state = stepper.steady_point(state, omega)
    n = settings.steps_for(omega)
    periods = max(1, math.ceil(duration * omega / (2 * math.pi)))
    states = stepper.run(state, omega, n, periods)
    dt = 2 * math.pi / omega / n
    nkeep = min(len(states), max(1, int(round(duration / dt))))
    states = states[:nkeep]
    t = dt * np.arange(1, nkeep + 1)
    x1, x2 = states[:, stepper.iq[0]], states[:, stepper.iq[1]]
    # The rollout returns states only; the panels' lengths follow from x1 and x2.
    if screen.panels:
        forces = screen.panel_forces_at(x1, x2)
    else:
        forces = np.zeros((nkeep, 0))
    # The force at the sample times; the integrator holds it at its mid-step value in between.
    return TimeSeries(time=t, x1=x1, x2=x2, v1=states[:, stepper.iv[0]], v2=states[:, stepper.iv[1]],
                      panel_forces=forces, exciter_force=exciter_force(params, omega, t), omega=omega,
                      screen=screen)
