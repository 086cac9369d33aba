"""Stepped-sine sweeps of the MuJoCo screen model, stepped in C with ``mujoco.rollout``."""

from __future__ import annotations

import copy
import math
import threading
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from .model import ScreenModel, build
from .params import Params
from .progress import Progress
from .results import Curve, Trace
from .steady import PointResult, SimulationError, SteadyState, is_converged, measure, period_amplitudes

__all__ = [
    "EngineSettings",
    "Stepper",
    "engine_sweep",
    "sweep_direction",
    "points_to_curve",
    "sweep_trace",
    "simulate",
    "TimeSeries",
]

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}


@dataclass(frozen=True)
class EngineSettings:
    """How the engine integrates a point.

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
        period = 2 * math.pi / omega
        return max(self.steps_per_period, math.ceil(period / self.dt_max - 1e-9))


class Stepper:
    """One MjModel/MjData pair that integrates whole periods with ``mujoco.rollout``.

    The exciter's control is held constant over each step at w^2 sin(w (k + 1/2) dt) / sinc(w dt/2):
    the mid-step sample removes the hold's half-step delay and the sinc factor its loss of
    amplitude, so the held force has exactly the right first harmonic; what remains are images at
    N w +- w, far above the screen's modes.
    """

    def __init__(self, screen: ScreenModel, settings: EngineSettings):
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
        k = np.arange(n)
        # Mid-step samples, held over each step; dividing by sinc(w dt / 2) makes the held
        # signal's fundamental exactly w^2 sin(w t) (a zero-order hold scales it by that factor).
        ctrl_period = omega * omega * np.sin(2 * math.pi * (k + 0.5) / n) / np.sinc(1.0 / n)
        control = np.tile(ctrl_period, periods).reshape(1, nstep, 1)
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

    def steady_point(self, state: np.ndarray, omega: float) -> tuple[PointResult, np.ndarray]:
        """Run one frequency until steady (or the cap); returns the result and the final state."""
        st = self.settings.steady
        n = self.settings.steps_for(omega)
        amps = np.empty((2, 0))
        tail = np.empty((2, 0))
        periods = 0
        converged = False
        while periods < st.max_periods:
            chunk = min(st.chunk_periods, st.max_periods - periods)
            states = self.run(state, omega, n, chunk)
            state = states[-1]
            x = states[:, self.iq].T
            tail = np.concatenate([tail, x], axis=1)[:, -st.measure_periods * n:]
            amps = np.concatenate([amps, period_amplitudes(x, n)], axis=1)
            periods += chunk
            if is_converged(amps, st):
                converged = True
                break
        return measure(tail, n, omega, periods, converged, st), state


def sweep_direction(stepper: Stepper, omega: np.ndarray, progress: Progress | None = None) -> list[PointResult]:
    """Stepped-sine sweep over ``omega`` in the given order, each point from the previous state."""
    state = stepper.rest_state()
    out = []
    for w in omega:
        result, state = stepper.steady_point(state, float(w))
        out.append(result)
        if progress is not None:
            progress.advance()
    return out


def sweep_trace(points: list[PointResult]) -> Trace:
    """The measured periods of each point, in sweep order, on the sweep's own clock."""
    times, omegas, xs = [], [], []
    clock = 0.0
    for p in points:
        clock += p.steps * p.dt
        m = p.trace.shape[1]
        times.append(clock - p.dt * np.arange(m - 1, -1, -1))
        omegas.append(np.full(m, p.omega))
        xs.append(p.trace)
    x = np.concatenate(xs, axis=1)
    return Trace(time=np.concatenate(times), omega=np.concatenate(omegas), x1=x[0], x2=x[1])


def points_to_curve(points: list[PointResult], direction: str, method: str = "mujoco") -> Curve:
    """A sweep's points (in sweep order) as a :class:`~vffs_mj.results.Curve`."""
    pts = points

    def col(f):
        return np.array([f(p) for p in pts])

    return Curve(
        method=method,
        direction=direction,
        omega=col(lambda p: p.omega),
        B1=col(lambda p: p.amplitude[0]),
        B2=col(lambda p: p.amplitude[1]),
        beta1=col(lambda p: p.lag[0]),
        beta2=col(lambda p: p.lag[1]),
        B1_h1=col(lambda p: p.h1[0]),
        B2_h1=col(lambda p: p.h1[1]),
        converged=col(lambda p: p.converged),
        periods=col(lambda p: p.periods),
        trace=sweep_trace(pts),
    )


def engine_sweep(params: Params, omega, directions=("up", "down"), settings: EngineSettings | None = None,
                 progress: bool = False) -> list[Curve]:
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

    Returns
    -------
    list of Curve
        One per direction, rows in sweep order; ``B1``/``B2`` are half peak-to-peak.
    """
    settings = settings or EngineSettings()
    screen = build(params)
    grid = np.sort(np.asarray(omega, dtype=float))
    bar = Progress(total=len(grid) * len(directions), label="mujoco sweep", enabled=progress)
    results: dict[str, list[PointResult]] = {}
    errors: list[BaseException] = []

    def work(direction):
        try:
            order = grid if direction == "up" else grid[::-1]
            results[direction] = sweep_direction(Stepper(screen, settings), order, bar)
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
    return [points_to_curve(results[d], d) for d in directions]


@dataclass(frozen=True)
class TimeSeries:
    """One run at a fixed frequency, sampled after every step.

    Attributes
    ----------
    time : ndarray
        [s] since the start of the run.
    x1, x2, v1, v2 : ndarray
        Displacements [m] and velocities [m/s] of the main frame and of the relative motion.
    panel_forces : ndarray, shape (n, npanels)
        Tension of each panel [N].
    exciter_force : ndarray
        m0 r w^2 sin(w t) [N].
    """

    time: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    panel_forces: np.ndarray  # (n, npanels) [N]
    exciter_force: np.ndarray
    omega: float
    screen: ScreenModel


def simulate(params: Params, omega: float, duration: float, from_rest: bool = True,
             settings: EngineSettings | None = None) -> TimeSeries:
    """Integrate the MuJoCo model at one frequency for ``duration`` seconds.

    With ``from_rest`` False the run starts from the steady state found by a stepped point at
    ``omega`` (the branch reached from rest), otherwise from rest.
    """
    settings = settings or EngineSettings()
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
    m = screen.model
    d = mujoco.MjData(m)
    lengths = np.empty((nkeep, m.ntendon))
    for i in range(nkeep):
        # Tendon lengths from the positions (the rollout returns states only).
        d.qpos[:] = states[i, 1:1 + m.nq]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_tendon(m, d)
        lengths[i] = d.ten_length
    forces = screen.panel_forces(lengths) if m.ntendon else np.zeros((nkeep, 0))
    # The force at the sample times; the integrator holds it at its mid-step value in between.
    exciter = params.screen.unbalance * omega * omega * np.sin(omega * t)
    return TimeSeries(time=t, x1=states[:, stepper.iq[0]], x2=states[:, stepper.iq[1]],
                      v1=states[:, stepper.iv[0]], v2=states[:, stepper.iv[1]],
                      panel_forces=forces, exciter_force=exciter, omega=omega, screen=screen)
