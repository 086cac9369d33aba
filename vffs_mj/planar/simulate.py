"""The planar screen's MJCF model (``mjcf/planar/``) run at one frequency: ``vffs simulate`` with a
planar config (issue #23 item 5).

The run starts on the exact periodic orbit (the steady state, :func:`~vffs_mj.planar.exact.planar_orbit`)
or from rest, and records every step of MuJoCo's RK4 (:class:`~vffs_mj.planar.marching.MujocoStepper`,
96 or more steps a period) in the coordinates q = (x1, w1, theta1, x2, w2, theta2) of
:mod:`vffs_mj.planar.model`.

With ``planar.exciter_drive = "rotor"`` or ``"twin-motors"`` the exciter is the MJCF's pair of
counter-rotating rotors on their induction motor(s) (:mod:`vffs_mj.planar.mjcf`), and w is the
converter's frequency, the motors' synchronous speed: the rotors run below it by their slip, and their speed ripples over a
revolution with the load. On the orbit the rotors start at angle 0 turning at w; from rest the
converter ramps from 0 to w in ``exciter.ramp_time`` (a start-up through the rocking modes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError
from ..params import Params
from ..protocol import Result
from ..results import TIME_SERIES_COLUMNS

__all__ = ["PlanarTimeSeries", "planar_simulate", "PLANAR_TIME_SERIES_COLUMNS"]

PLANAR_TIME_SERIES_COLUMNS = ("main_normal_mm", "main_pitch_mrad", "floating_normal_mm", "floating_pitch_mrad")
"""The columns of a planar ``simulation.csv`` after :data:`~vffs_mj.results.TIME_SERIES_COLUMNS`
(the frames' centres of mass: normal displacements, pitch); one ``panelN_N`` column per panel follows."""

ROTOR_COLUMNS = ("converter_rad_s", "rotor1_speed_rad_s", "rotor2_speed_rad_s", "rotor_phase_difference_rad",
                 "motor_torque_N_m")
"""The last columns of a rotor-driven run's ``simulation.csv``: the converter's frequency, each
rotor's speed, rotor 1's angle less rotor 2's (0: the force along the exciter's line) and the two
motors' torque together."""


@dataclass(frozen=True, eq=False)
class PlanarTimeSeries(Result):
    """One MuJoCo run of the planar screen at a fixed frequency, sampled after every step.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``simulation.csv``
    (the 2-DOF file's columns, then :data:`PLANAR_TIME_SERIES_COLUMNS`, then one column a panel) and
    ``simulation.png``. Made by :func:`planar_simulate`.

    Parameters
    ----------
    time : ndarray (n,)
        Time since the start of the run [s].
    q, v : ndarray (n, 6)
        The coordinates (x1, w1, theta1, x2, w2, theta2) [m, m, rad, m, m, rad] and their rates.
    panel_forces : ndarray (n, P)
        Tension of each panel [N], k_p max(h_p . q - e_p, 0) of MuJoCo's coordinates (the linearized
        stretch; MuJoCo's own tendons see the finite rotations, 2.6 mrad at most on paper-planar).
    exciter_force : ndarray (n,)
        m0 r w^2 sin(w t) [N].
    omega : float
        Excitation frequency w [rad/s] (the rotor drive: the converter's frequency at the end).
    params : Params
        The planar screen.
    rotor : ndarray (n, 5), optional
        The rotor drive's :data:`ROTOR_COLUMNS` in SI units; None for the force drive.
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    panel_forces: np.ndarray
    exciter_force: np.ndarray
    omega: float
    params: Params = field(repr=False)
    rotor: np.ndarray | None = None

    CSV_NAME = "simulation.csv"
    PNG_NAME = "simulation.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``simulation.csv``."""
        return (*TIME_SERIES_COLUMNS, *PLANAR_TIME_SERIES_COLUMNS,
                *(f"panel{k + 1}_N" for k in range(self.panel_forces.shape[1])),
                *(ROTOR_COLUMNS if self.rotor is not None else ()))

    def table(self) -> np.ndarray:
        """The columns of ``simulation.csv`` as one array (rows: samples), in its units."""
        q, v = self.q, self.v
        total = self.panel_forces.sum(axis=1) if self.panel_forces.size else np.zeros(len(self.time))
        return np.column_stack([self.time, q[:, 0] * 1e3, q[:, 3] * 1e3, total, self.exciter_force, v[:, 0] * 1e3,
                                v[:, 3] * 1e3, q[:, 1] * 1e3, q[:, 2] * 1e3, q[:, 4] * 1e3, q[:, 5] * 1e3,
                                self.panel_forces, *(() if self.rotor is None else (self.rotor,))])

    def table_rows(self) -> list[dict]:
        """The rows of ``simulation.csv`` as formatted text."""
        columns = self.table_columns()
        return [dict(zip(columns, (f"{x:.9g}" for x in row))) for row in self.table()]

    def summary(self) -> str:
        """The ranges of x2 and of the main frame's pitch over the second half of the run."""
        n = len(self.time) // 2
        x2, th = self.q[n:, 3] * 1e3, self.q[n:, 2] * 1e3
        text = (f"w = {self.omega:g} rad/s, {len(self.time)} steps over {self.time[-1]:.4g} s: over the second half, "
                f"x2 in [{x2.min():.3f}, {x2.max():.3f}] mm, main frame pitch in [{th.min():.3f}, {th.max():.3f}] mrad\n")
        if self.rotor is not None:
            last = max(1, round(2 * math.pi / self.omega / (self.time[1] - self.time[0]))) if len(self.time) > 1 else 1
            r = self.rotor[-last:]
            text += (f"over the last period, rotors on their motors: rotor 1 at {r[:, 1].mean():.3f} rad/s (ripple "
                     f"{r[:, 1].min():.3f} to {r[:, 1].max():.3f}) for a converter at {r[-1, 0]:g} rad/s, phase "
                     f"difference {r[:, 3].mean():.4g} rad, motors {r[:, 4].mean():.2f} N m together on average\n")
        return text

    def plot(self, ax=None):
        """x1 and x2, the normal motions and the pitches, the panels' forces (and the rotors' speeds
        with the converter's frequency, for a rotor drive), against time.

        Parameters
        ----------
        ax : sequence of three (rotor drive: four) matplotlib Axes, optional
            Where to draw (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes

        rows = 3 if self.rotor is None else 4
        fig, ax = new_axes(ax, rows, 1, figsize=(9, 2.5 * rows), sharex=True)
        t = self.time
        ax[0].plot(t, self.q[:, 0] * 1e3, label="x1 (main frame, along the deck)")
        ax[0].plot(t, self.q[:, 3] * 1e3, label="x2 (relative, along the deck)")
        ax[0].set_ylabel("along [mm]")
        ax[1].plot(t, self.q[:, 1] * 1e3, label="w1 (main frame, normal)")
        ax[1].plot(t, self.q[:, 4] * 1e3, label="w2 (floating frame, normal)")
        twin = ax[1].twinx()
        twin.plot(t, self.q[:, 2] * 1e3, "k--", lw=0.8, label="main frame pitch")
        twin.plot(t, self.q[:, 5] * 1e3, "k:", lw=0.8, label="floating frame pitch")
        twin.set_ylabel("pitch [mrad]")
        ax[1].set_ylabel("normal [mm]")
        for k in range(self.panel_forces.shape[1]):
            ax[2].plot(t, self.panel_forces[:, k] / 1e3, lw=0.8, label=f"panel {k + 1}")
        ax[2].set_ylabel("panel force [kN]")
        if self.rotor is not None:
            ax[3].plot(t, self.rotor[:, 0], "k--", lw=0.8, label="converter (synchronous speed)")
            ax[3].plot(t, self.rotor[:, 1], lw=0.8, label="rotor 1")
            ax[3].plot(t, self.rotor[:, 2], lw=0.8, label="rotor 2")
            ax[3].set_ylabel("speed [rad/s]")
            ax[3].legend(loc="lower right", fontsize=7)
        ax[-1].set_xlabel("time [s]")
        ax[0].legend(loc="upper right", fontsize=7)
        ax[1].legend(loc="upper left", fontsize=7)
        twin.legend(loc="upper right", fontsize=7)
        if self.panel_forces.shape[1] <= 10 and self.panel_forces.shape[1]:
            ax[2].legend(loc="upper right", fontsize=7, ncol=2)
        for a in ax:
            a.grid(alpha=0.3)
        drive = "" if self.rotor is None else f", the exciter {self.params.planar.exciter_drive}"
        fig.suptitle(f"the planar screen in MuJoCo at w = {self.omega:g} rad/s{drive}")
        return fig

    def __repr__(self) -> str:
        return (f"<PlanarTimeSeries: {len(self.time)} steps over {self.time[-1]:.4g} s at w = {self.omega:g} rad/s, "
                f"{self.panel_forces.shape[1]} panels>")


def planar_simulate(params: Params, omega: float, duration: float, from_rest: bool = False) -> PlanarTimeSeries:
    """Run the planar MJCF model at one frequency for a whole number of periods.

    Parameters
    ----------
    params : Params
        A planar screen (``params.planar`` set).
    omega : float
        Excitation frequency w [rad/s].
    duration : float
        Length of the run [s], rounded up to whole periods 2 pi / w.
    from_rest : bool, optional
        Start from rest (the MJCF's rest position, static sag included with gravity) instead of on
        the exact periodic orbit. Default False: the run starts in the steady state.

    Returns
    -------
    PlanarTimeSeries
        Every step of the run (the first sample one step after the start).

    Raises
    ------
    ParamError
        For a screen that is not planar, a frequency or duration that is not positive.
    """
    from .exact import planar_orbit
    from .marching import MujocoStepper
    from .model import planar_model

    if not params.is_planar:
        raise ParamError("planar_simulate needs a planar screen (a [planar] table, or preset 'paper-planar')")
    if not (math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: the excitation frequency must be positive [rad/s]")
    if not (math.isfinite(duration) and duration > 0):
        raise ParamError(f"duration = {duration!r}: must be positive [s]")
    model = planar_model(params)
    if params.planar.exciter_drive != "force":
        return _rotor_run(params, model, omega, duration, from_rest)
    stepper = MujocoStepper(model)
    stepper.start(omega)
    periods = max(1, math.ceil(duration * omega / (2 * math.pi) - 1e-9))
    y = np.zeros(12) if from_rest else planar_orbit(params, omega).state0.copy()
    Q, V = [], []
    for _ in range(periods):
        y, (q, v) = stepper.period(y, True)
        Q.append(q)
        V.append(v)
    q, v = np.concatenate(Q), np.concatenate(V)
    T = 2 * math.pi / omega
    time = np.arange(1, len(q) + 1) * (T / stepper.n)
    forces = model.panel_forces(q @ model.rows.T) if model.n_panels else np.zeros((len(q), 0))
    exciter = params.screen.unbalance * omega**2 * np.sin(omega * time)
    return PlanarTimeSeries(time=time, q=q, v=v, panel_forces=forces, exciter_force=exciter, omega=float(omega),
                            params=params)


def _rotor_run(params: Params, model, omega: float, duration: float, from_rest: bool) -> PlanarTimeSeries:
    """The rotor drive's run (module docstring): every step of MuJoCo's RK4 at the force drive's step."""
    import mujoco

    from .exact import planar_orbit
    from .marching import steps_per_period
    from .mjcf import JOINTS, ROTOR_JOINTS, planar_xml
    from .model import _T

    mj = mujoco.MjModel.from_xml_string(planar_xml(params))
    n = steps_per_period(model, omega)
    dt = 2 * math.pi / omega / n
    mj.opt.timestep = dt
    d = mujoco.MjData(mj)
    qa = np.array([mj.joint(j).qposadr[0] for j in JOINTS])
    va = np.array([mj.joint(j).dofadr[0] for j in JOINTS])
    ra = np.array([mj.joint(j).qposadr[0] for j in ROTOR_JOINTS])
    rv = np.array([mj.joint(j).dofadr[0] for j in ROTOR_JOINTS])
    if not from_rest:
        y = planar_orbit(params, omega).state0
        d.qpos[qa] = _T @ y[:6]
        d.qvel[va] = _T @ y[6:]
        d.qvel[rv] = omega
    steps = max(1, math.ceil(duration * omega / (2 * math.pi) - 1e-9)) * n
    ramp = params.exciter.ramp_time
    Tinv = np.linalg.inv(_T)
    Q, V = np.empty((steps, 6)), np.empty((steps, 6))
    phi, dphi, ddphi = np.empty((steps, 2)), np.empty((steps, 2)), np.empty((steps, 2))
    converter, torque = np.empty(steps), np.empty(steps)
    for i in range(steps):  # the loop only steps and records
        converter[i] = omega * min(1.0, (i + 0.5) * dt / ramp) if from_rest else omega
        d.ctrl[:] = converter[i]
        mujoco.mj_step(mj, d)
        Q[i], V[i] = d.qpos[qa], d.qvel[va]
        phi[i], dphi[i], ddphi[i] = d.qpos[ra], d.qvel[rv], d.qacc[rv]
        torque[i] = d.actuator_force.sum()
    # the pair's inertia force along the exciter's line, m0/2 r (phi'^2 sin phi - phi'' cos phi) each
    force = 0.5 * params.screen.unbalance * (dphi**2 * np.sin(phi) - ddphi * np.cos(phi)).sum(axis=1)
    rotor = np.column_stack([converter, dphi, phi[:, 0] - phi[:, 1], torque])
    q, v = Q @ Tinv.T, V @ Tinv.T
    time = np.arange(1, steps + 1) * dt
    forces = model.panel_forces(q @ model.rows.T) if model.n_panels else np.zeros((steps, 0))
    return PlanarTimeSeries(time=time, q=q, v=v, panel_forces=forces, exciter_force=force, omega=float(omega),
                            params=params, rotor=rotor)
