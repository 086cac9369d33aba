"""The ``mujoco`` method: stepped-sine sweeps and single runs of the MuJoCo screen model (``mujoco.rollout``)."""

from __future__ import annotations

import contextlib
import copy
import math
import threading
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from .errors import Interrupted, ParamError, SimulationError, warn
from .analytic import first_pull_frequency
from .model import ScreenModel, build, exciter_control, exciter_force, highest_natural_frequency
from .params import Params
from .progress import Progress
from .results import Curve, TimeSeries
from .steady import PointResult, SteadyState, march_to_steady, points_to_curve

__all__ = [
    "MujocoSettings",
    "EngineSettings",
    "Stepper",
    "steps_per_period",
    "fastest_modes",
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
        Largest time step [s]; at low frequencies N grows to keep dt <= dt_max.
    steps_per_mode_period : int
        Fewest steps per period of the screen's fastest mode
        (:func:`~vffs_mj.model.highest_natural_frequency`, the panels stretched): the time step
        follows the model too, not only the excitation.
    steady : SteadyState
        Convergence test and measurement.

    Notes
    -----
    The defaults come from the convergence study in ``analysis/convergence.py`` (README): RK4 at
    48 steps a period is within 1e-3 of the reference everywhere it was tested, including a
    stepped sweep through the second resonance, where the panels' kink falling anywhere inside a
    step makes the error vary from one frequency to the next (32 steps: 2.3e-3 there).

    A stiff screen has a mode far above the excitation (k3 = 1e9 N/m: 2029 rad/s), which the
    kinks of the panel force excite every period; 48 steps of the excitation period do not resolve
    it (B2 10-27 mm instead of 6.2-6.4 mm at 100-145 rad/s). Measured against Newmark-beta at
    8192 steps a period (k3 = 1e9 N/m, 100, 120, 145 rad/s), RK4's largest error is 3.3e-2 at 4
    steps a period of that mode, 2.9e-3 at 6, 1.3e-3 at 8, 1.1e-3 at 12, 1.1e-4 at 16 and at most
    3.4e-4 at 24 and 32: hence 16. On the paper's screen (115 rad/s) the bound is dt <= 3.4 ms,
    close to ``dt_max``: it changes only the points below 38 rad/s.
    """

    integrator: str = "rk4"
    steps_per_period: int = 48
    dt_max: float = 4e-3
    steady: SteadyState = SteadyState()
    steps_per_mode_period: int = 16

    def steps_for(self, omega: float, omega_max: float = 0.0) -> int:
        """Steps per excitation period at ``omega`` [rad/s] for a model whose fastest mode is
        ``omega_max`` [rad/s] (:func:`~vffs_mj.model.highest_natural_frequency`)."""
        period = 2 * math.pi / omega
        dt = min(self.dt_max, 2 * math.pi / (self.steps_per_mode_period * omega_max)) if omega_max > 0 else self.dt_max
        return max(self.steps_per_period, math.ceil(period / dt - 1e-9))


EngineSettings = MujocoSettings
"""Former name of :class:`MujocoSettings`."""


_WARNINGS: list[str] = []
"""MuJoCo's warning texts while :func:`mujoco_warnings_captured` is active."""
_WARNINGS_LOCK = threading.Lock()
_WARNINGS_DEPTH = [0]


@contextlib.contextmanager
def mujoco_warnings_captured():
    """Route MuJoCo's warnings into :data:`_WARNINGS` instead of stderr and ``MUJOCO_LOG.TXT``.

    MuJoCo's handler is process-wide; it is set on entry and the previous one restored on exit
    (nested uses share one). Stepper.run turns a warning into a SimulationError with its text.
    """
    with _WARNINGS_LOCK:
        _WARNINGS_DEPTH[0] += 1
        if _WARNINGS_DEPTH[0] == 1:
            previous = mujoco.get_mju_user_warning()
            _WARNINGS_DEPTH.append(previous)
            _WARNINGS.clear()
            mujoco.set_mju_user_warning(lambda msg: _WARNINGS.append(str(msg).strip()))
    try:
        yield
    finally:
        with _WARNINGS_LOCK:
            _WARNINGS_DEPTH[0] -= 1
            if _WARNINGS_DEPTH[0] == 0:
                mujoco.set_mju_user_warning(_WARNINGS_DEPTH.pop())


def fastest_modes(params: Params) -> tuple[float, float, float]:
    """(stretched, slack, from): the fastest mode with the panels stretched and slack [rad/s], and
    the frequency from which the stretched one bounds the step [rad/s].

    RK4 must resolve the stretched screen's fastest mode wherever the panels may pull (its
    stability needs it, not only its accuracy); below half the first frequency at which they can
    pull (:func:`~vffs_mj.analytic.first_pull_frequency`) the screen is slack and its own fastest
    mode suffices.
    """
    return (highest_natural_frequency(params), highest_natural_frequency(params, stretched=False),
            0.5 * first_pull_frequency(params))


def steps_per_period(params: Params, omega: float, settings: MujocoSettings | None = None, modes=None) -> int:
    """Steps per excitation period of the MuJoCo method at ``omega`` [rad/s] for the screen ``params``."""
    settings = settings or MujocoSettings()
    stretched, slack, start = modes or fastest_modes(params)
    return settings.steps_for(omega, stretched if omega >= start else slack)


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
        self._modes = fastest_modes(screen.params)

    def steps_for(self, omega: float) -> int:
        """Steps per excitation period at ``omega`` for this model (see :func:`steps_per_period`)."""
        return steps_per_period(self.screen.params, omega, self.settings, modes=self._modes)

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
                "--method newmark (unconditionally stable) may get through; or reduce MujocoSettings.dt_max, "
                "raise steps_per_period, or check the parameters"
            )
        if np.any(self.data.warning.number):
            which = [mujoco.mjtWarning(i).name for i in np.nonzero(self.data.warning.number)[0]]
            text = f" ({_WARNINGS[-1]})" if _WARNINGS else ""
            raise SimulationError(
                f"MuJoCo warned {', '.join(which)} at w = {omega:.3f} rad/s{text}, time step "
                f"{self.model.opt.timestep:.3g} s; --method newmark (unconditionally stable) may get through, "
                "or check the parameters")
        return out[0]

    def steady_point(self, state: np.ndarray, omega: float, stop=None) -> tuple[PointResult | None, np.ndarray]:
        """Run one frequency until steady (or the cap); returns the result and the final state.

        With ``stop`` (a ``threading.Event``) set, the point ends after the chunk being run,
        unconverged (None if not one period was run)."""
        n = self.steps_for(omega)
        box = [state]

        def advance(active, periods):
            states = self.run(box[0], omega, n, periods)
            box[0] = states[-1]
            return states[:, self.iq].T[None]

        (result,) = march_to_steady(advance, [omega], n, self.settings.steady, stop=stop)
        return result, box[0]


def sweep_direction(stepper: Stepper, omega: np.ndarray, progress: Progress | None = None,
                    stop=None, out: list | None = None) -> list[PointResult]:
    """Stepped-sine sweep over ``omega`` in the given order, each point from the previous state.

    ``stop`` (a ``threading.Event``) ends the sweep after the chunk being run; the points are
    appended to ``out`` (a new list by default) as they finish, so that they survive an error.
    """
    state = stepper.rest_state()
    out = [] if out is None else out
    for w in omega:
        if stop is not None and stop.is_set():
            break
        result, state = stepper.steady_point(state, float(w), stop=stop)
        if result is not None:
            out.append(result)
        if progress is not None:
            progress.advance()
    return out


def mujoco_sweep(params: Params, omega, directions=("up", "down"), settings: MujocoSettings | None = None,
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

    Raises
    ------
    Interrupted
        On Ctrl-C, after every worker has stopped; ``partial`` is the list of curves of the points
        that finished (the one cut short flagged unconverged).
    """
    settings = settings or MujocoSettings()
    screen = build(params)
    grid = np.sort(np.asarray(omega, dtype=float))
    bar = Progress(total=len(grid) * len(directions), label="mujoco sweep", enabled=progress)
    results: dict[str, list[PointResult]] = {d: [] for d in directions}
    errors: list[BaseException] = []
    stop = threading.Event()

    def work(direction):
        try:
            order = grid if direction == "up" else grid[::-1]
            sweep_direction(Stepper(screen, settings), order, bar, stop=stop, out=results[direction])
        except BaseException as exc:  # re-raised in the calling thread
            errors.append(exc)
            stop.set()  # the other direction stops too

    threads = [threading.Thread(target=work, args=(d,), daemon=True) for d in directions]
    captured = mujoco_warnings_captured()
    captured.__enter__()
    for t in threads:
        t.start()
    interrupted = False
    # The workers must end before this thread does: Python exiting while a thread is inside
    # mujoco.rollout crashes the process. So Ctrl-C only sets ``stop``, and the workers, which
    # check it after every chunk of a few periods (milliseconds), return what they finished.
    while any(t.is_alive() for t in threads):
        try:
            for t in threads:
                t.join(0.05)
        except KeyboardInterrupt:
            interrupted = True
            stop.set()
    captured.__exit__(None, None, None)
    bar.close()
    if errors:
        raise errors[0]
    curves = [points_to_curve(results[d], d, method="mujoco") for d in directions if results[d]]
    if interrupted:
        raise Interrupted(curves)
    return curves


engine_sweep = mujoco_sweep
"""Former name of :func:`mujoco_sweep`."""


def simulate(params: Params, omega: float, duration: float, from_rest: bool = True,
             settings: MujocoSettings | None = None, branch: str | None = None) -> TimeSeries:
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
    branch : {"upper", "lower"}, optional
        Where the response is multi-valued: start the stepped point from the harmonic state of
        the analytic branch with the largest (``upper``) or smallest (``lower``) B2
        (:func:`~vffs_mj.newmark.branch_states`) instead of from rest, so that it settles on that
        branch (implies ``from_rest=False``).

    Returns
    -------
    TimeSeries
    """
    with mujoco_warnings_captured():
        return _simulate(params, omega, duration, from_rest, settings or MujocoSettings(), branch)


def _simulate(params, omega, duration, from_rest, settings, branch) -> TimeSeries:
    screen = build(params)
    stepper = Stepper(screen, settings)
    state = stepper.rest_state()
    if branch is not None:
        from .newmark import branch_states

        if branch not in ("upper", "lower"):
            raise ParamError(f"branch '{branch}': allowed: upper, lower")
        states = branch_states(params, omega)
        if len(states) < 2:
            warn(f"--branch {branch}: the analytic response at {omega:g} rad/s is single-valued; "
                 "the run starts from its one branch")
        if len(states):
            pick = states[-1] if branch == "upper" else states[0]
            state[stepper.iq] = pick[:2]
            state[stepper.iv] = pick[2:]
        from_rest = False
    if not from_rest:
        start, state = stepper.steady_point(state, omega)
        if not start.converged:
            warn(f"omega = {omega:g} rad/s: the stepped point from rest did not reach its steady state in "
                 f"{start.periods} periods (the free vibration of the screen's modes, at "
                 f"{highest_natural_frequency(params, False):.0f} rad/s and below, outlasts them); the run "
                 "starts from where it got, so x1 and x2 still carry that transient")
    n = stepper.steps_for(omega)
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
