"""Start-up and shut-down of the screen driven by a rotor on a motor of limited torque (``mjcf/exciter/``).

The paper's model (eq. 9) prescribes the exciter force m0 r w^2 sin(w t). Here the eccentric
blocks are a rotor body on the main frame, turned by a motor whose converter ramps its frequency;
the rotor's reaction on the frames acts through the MuJoCo model, and the motor's limited torque
lets the screen hold back the rotor (Sommerfeld effect).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from ..errors import Interrupted, ParamError, SimulationError
from . import MAX_OMEGA, MAX_RAMP_TIME  # the limits of a run, in the light subpackage face
from ..protocol import Result, array_to_pandas
from ..mj.model import MJCF_DIR, ScreenModel, build_spec as build_screen_spec
from ..params import Params
from ..physics import G, natural_frequencies
from ..progress import Progress

__all__ = [
    "ROTOR_XML",
    "ROTOR_SCENE_XML",
    "G",
    "RUN_COLUMNS",
    "MAX_OMEGA",
    "MAX_RAMP_TIME",
    "RunSettings",
    "RotorModel",
    "RunResult",
    "Envelope",
    "build_spec",
    "build",
    "export_xml",
    "natural_frequencies",
    "run_up",
    "run_down",
    "run_at_speed",
]

ROTOR_XML = MJCF_DIR / "exciter" / "rotor.xml"
"""The exciter rotor and its motor (the mechanism attached to the screen's main frame)."""
ROTOR_SCENE_XML = MJCF_DIR / "exciter" / "scene.xml"
"""The rotor on a fixed stand with floor, lights and camera, for MuJoCo's viewer."""
PREFIX = "exciter_"
"""Prefix of the rotor's names once attached to the screen (``exciter_rotor``, ``exciter_motor``)."""


RUN_COLUMNS = ("time_s", "rotor_speed_rad_s", "motor_torque_Nm", "x1_mm", "x2_mm", "a1_g", "a3_g",
               "converter_rad_s", "rotor_angle_rad", "v1_mm_s", "v2_mm_s")
"""Columns of ``runup.csv`` / ``rundown.csv``: the first seven are the contract of issue #12; a1 is
the main frame's acceleration and a3 the floating frame's (x3 = x1 - x2), both at the frames'
centroids (the frames only translate, so every point of a frame has the same acceleration)."""



@dataclass(frozen=True)
class RunSettings:
    """How a run-up or run-down is integrated and when it is steady.

    Parameters
    ----------
    steps_per_revolution : int
        Fewest RK4 steps per revolution at the run's highest converter frequency.
    dt_max : float
        Largest time step [s].
    chunk : float
        Length of the pieces in which the hold after the ramp is integrated and tested [s].
    steady_tol : float
        The hold ends when the half peak-to-peak of x1 and x2 and the mean rotor speed over a chunk
        change by less than this, relative, from the previous chunk, twice in a row (or the
        amplitudes are below ``rest_amplitude``).
    rest_amplitude : float
        Amplitude below which the screen counts as at rest [m].
    max_hold : float
        Longest hold after the ramp [s].
    coast_stop : float
        A coasting run-down ends when the rotor is slower than this fraction of the start speed.
    max_coast : float
        Longest coast [s].
    """

    steps_per_revolution: int = 64
    dt_max: float = 1e-3
    chunk: float = 1.0
    steady_tol: float = 2e-3
    rest_amplitude: float = 1e-6
    max_hold: float = 60.0
    coast_stop: float = 0.05
    max_coast: float = 300.0

    def timestep(self, omega_max: float) -> float:
        """Time step [s] for a run up to ``omega_max`` [rad/s]."""
        return min(self.dt_max, 2 * math.pi / (self.steps_per_revolution * omega_max))


def build_spec(params: Params, xml: str | Path | None = None) -> mujoco.MjSpec:
    """The screen of :func:`vffs_mj.mj.model.build_spec` with the rotor of ``rotor.xml`` attached.

    Parameters
    ----------
    params : Params
        Screen, panels and ``params.exciter`` (rotor inertia, motor).
    xml : path, optional
        The screen's MJCF (default ``mjcf/screen/screen.xml``; its ``scene.xml`` for viewing).

    Returns
    -------
    mujoco.MjSpec

    Raises
    ------
    ParamError
        If m0 is not smaller than m1 + m3/2 (the main frame body would have no mass left).

    Notes
    -----
    In eq. (9) m0 appears only in the force: the moving mass is m1 + m2 + m3, so the paper's m1
    most likely includes the exciter. The rotor body carries m0 at the radius r and the main frame
    body keeps m1 + m3/2 - m0, so that the mass moving along x is still m1 + m2 + m3. The x
    equation of the main frame is then

        (m1 + m2 + m3) x1'' - (m2 + m3/2) x2'' + c1x x1' + k1x x1
            = m0 r (phi'^2 sin(phi) - phi'' cos(phi)),

    which at a constant speed phi = w t is eq. (9) exactly; the floating frame's equation is
    unchanged.
    """
    s, e = params.screen, params.exciter
    frame_mass = s.main_mass - s.m0
    if frame_mass <= 0:
        raise ParamError(f"screen.m0 = {s.m0!r}: must be < m1 + m3/2 = {s.main_mass:g} kg "
                         "(the rotor's mass is taken off the main frame body)")
    kwargs = {} if xml is None else {"xml": xml}
    spec = build_screen_spec(params, **kwargs)
    # The ideal force of eq. (9) is replaced by the rotor.
    spec.delete(spec.actuator("exciter"))
    spec.delete(spec.sensor("exciter_force"))
    spec.body("main_frame").mass = frame_mass

    rotor = mujoco.MjSpec.from_file(str(ROTOR_XML))
    body = rotor.body("rotor")
    body.mass = s.m0
    body.ipos = [0.0, -s.r, 0.0]
    body.inertia = [e.inertia, e.inertia, e.inertia]
    rotor.geom("eccentric_block").pos = [0.0, -s.r, 0.0]
    rotor.joint("rotor").damping[0] = e.bearing_damping
    motor = rotor.actuator("motor")
    if e.motor == "induction":
        motor.gainprm[0] = e.kv
        motor.biasprm[2] = -e.kv
        motor.forcerange = [-e.torque_limit, e.torque_limit]
    else:
        # K = 1 V s/rad, so the voltage in volts equals the no-load speed in rad/s and
        # R = K^2 / kv gives the torque K (V - K w) / R = kv (V - w), the same line.
        motor.set_to_dcmotor(motorconst=[1.0, 1.0], resistance=1.0 / e.kv,
                             saturation=[e.torque_limit, 0.0, 0.0])
    spec.site("exciter").attach_body(body, PREFIX, "")
    return spec


@dataclass(frozen=True)
class RotorModel:
    """The compiled screen with its rotor, and the addresses a run needs.

    Attributes
    ----------
    model : mujoco.MjModel
    params : Params
    screen : ScreenModel
        The same model seen as the screen (panel forces, anchors, x1 and x2 addresses).
    qpos_phi, dof_x1, dof_x2, dof_phi : int
        Addresses of the rotor angle and of the three velocities.
    actuator : int
        Id of the motor.
    """

    model: mujoco.MjModel
    params: Params
    screen: ScreenModel = field(repr=False)
    qpos_phi: int
    dof_x1: int
    dof_x2: int
    dof_phi: int
    actuator: int

    def motor_torque(self, ctrl, speed) -> np.ndarray:
        """Motor torque [N m] at converter frequency ``ctrl`` and rotor speed ``speed`` [rad/s].

        kv (W - w) clipped to the torque limit: the actuator's force in MuJoCo for both motors
        (a velocity actuator, or a dcmotor without inductance, K = 1 V s/rad).
        """
        e = self.params.exciter
        return np.clip(e.kv * (np.asarray(ctrl) - np.asarray(speed)), -e.torque_limit, e.torque_limit)


def build(params: Params) -> RotorModel:
    """Compile the screen with its rotor (see :func:`build_spec`)."""
    model = build_spec(params).compile()
    panels = tuple(
        sorted((i for i in range(model.ntendon) if model.tendon(i).name.startswith("panel")),
               key=lambda i: int(model.tendon(i).name[len("panel"):]))
    )
    screen = ScreenModel(model=model, params=params,
                         qpos_x1=int(model.jnt_qposadr[model.joint("main").id]),
                         qpos_x2=int(model.jnt_qposadr[model.joint("shear").id]), panels=panels)
    rotor = model.joint(PREFIX + "rotor").id
    return RotorModel(model=model, params=params, screen=screen,
                      qpos_phi=int(model.jnt_qposadr[rotor]),
                      dof_x1=int(model.jnt_dofadr[model.joint("main").id]),
                      dof_x2=int(model.jnt_dofadr[model.joint("shear").id]),
                      dof_phi=int(model.jnt_dofadr[rotor]),
                      actuator=int(model.actuator(PREFIX + "motor").id))


def export_xml(params: Params, path: str | Path, scene: bool = True) -> Path:
    """Write the screen with its rotor as one standalone MJCF (with floor and lights if ``scene``).

    ``python -m mujoco.viewer --mjcf FILE.xml`` opens it; the motor's control is the converter
    frequency [rad/s].
    """
    from ..files import write_data_atomic
    from ..mj.model import SCREEN_SCENE_XML, SCREEN_XML

    spec = build_spec(params, SCREEN_SCENE_XML if scene else SCREEN_XML)
    spec.compile()
    return write_data_atomic(path, spec.to_xml())


@dataclass(frozen=True)
class Envelope:
    """Amplitudes per rotor revolution: half the peak-to-peak of x1 and x2 over each revolution.

    Attributes
    ----------
    time : ndarray
        Middle of each revolution [s].
    omega : ndarray
        Mean rotor speed over the revolution [rad/s].
    B1, B2 : ndarray
        Half peak-to-peak of x1 and x2 [m].
    """

    time: np.ndarray
    omega: np.ndarray
    B1: np.ndarray
    B2: np.ndarray


@dataclass(frozen=True)
class RunResult(Result):
    """One run-up or run-down of the rotor-driven screen, sampled after every step.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is :data:`RUN_COLUMNS`, one
    row per step; ``write(out)`` makes ``KIND.csv`` and ``KIND.png`` (KIND: ``runup``,
    ``rundown`` or ``hold``).

    Attributes
    ----------
    kind : str
        ``runup`` or ``rundown``.
    omega : float
        The converter's target (run-up) or start (run-down) frequency [rad/s].
    ramp_time : float
        Duration of the converter's ramp [s] (0 for a coasting run-down).
    coast : bool
        Run-down with the motor switched off.
    time, converter, rotor_speed, rotor_angle, motor_torque : ndarray
        [s], the converter's frequency [rad/s], the rotor's speed [rad/s] and angle [rad], the
        motor's torque [N m].
    x1, x2, v1, v2, a1, a3 : ndarray
        Main-frame displacement x1 and relative displacement x2 [m], their velocities [m/s], and
        the accelerations of the main frame x1'' and of the floating frame x3'' = x1'' - x2''
        [m/s^2].
    kinetic, potential : ndarray
        Kinetic energy of frames and rotor, and the energy stored in the springs and panels [J].
    rotor : RotorModel
    step_ctrl : ndarray
        The converter frequency held over each integration step [rad/s].
    interrupted : bool
        The run was cut short by Ctrl-C: it ends at the last finished chunk.
    """

    kind: str
    omega: float
    ramp_time: float
    coast: bool
    time: np.ndarray
    converter: np.ndarray
    rotor_speed: np.ndarray
    rotor_angle: np.ndarray
    motor_torque: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    a1: np.ndarray
    a3: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    rotor: RotorModel = field(repr=False)
    step_ctrl: np.ndarray = field(repr=False, default=None)
    interrupted: bool = False

    @property
    def params(self) -> Params:
        return self.rotor.params

    # ----- derived quantities -----

    def envelope(self) -> Envelope:
        """Half peak-to-peak of x1 and x2 over each whole rotor revolution."""
        rev = np.floor(self.rotor_angle / (2 * np.pi)).astype(np.int64)
        bounds = np.nonzero(np.diff(rev) != 0)[0] + 1
        t, w, b1, b2 = [], [], [], []
        for s, e in zip(bounds[:-1], bounds[1:]):
            if e - s < 3:
                continue
            t.append(0.5 * (self.time[s] + self.time[e - 1]))
            w.append(float(np.mean(self.rotor_speed[s:e])))
            b1.append(0.5 * float(np.ptp(self.x1[s:e + 1])))
            b2.append(0.5 * float(np.ptp(self.x2[s:e + 1])))
        return Envelope(*(np.asarray(v, dtype=float) for v in (t, w, b1, b2)))

    def steady_curve(self):
        """The steady state of the ideal-force model up to the top speed: the exact periodic curve
        (:func:`vffs_mj.exact.curves.steady_curve`)."""
        from ..exact.curves import steady_curve

        top = max(float(np.max(self.rotor_speed)), 1.0) * 1.05
        return steady_curve(self.params, 1.0, top)

    def first_resonance(self) -> dict[str, float]:
        """The largest amplitudes through the first resonance against the steady values there.

        The first resonance is the region below the geometric mean of the two natural frequencies
        (:func:`natural_frequencies`); the transient is the largest per-revolution amplitude while
        the rotor is slower than that, the steady value the largest of the exact steady curve there.

        Returns
        -------
        dict
            ``omega_split`` [rad/s]; ``B1_transient``, ``B2_transient`` [m] and the speeds where
            they occur ``omega_B1``, ``omega_B2`` [rad/s]; ``B1_steady``, ``B2_steady`` [m] and
            ``omega_B1_steady`` [rad/s]; ``x1_max`` = max |x1| below the split [m].
        """
        w1, w2 = natural_frequencies(self.params)
        split = math.sqrt(w1 * w2)
        env = self.envelope()
        below = env.omega < split
        curve = self.steady_curve()
        low = curve.omega < split
        out = {"omega_split": split}
        if np.any(below):
            i = int(np.argmax(np.where(below, env.B1, -1)))
            j = int(np.argmax(np.where(below, env.B2, -1)))
            out.update(B1_transient=float(env.B1[i]), omega_B1=float(env.omega[i]),
                       B2_transient=float(env.B2[j]), omega_B2=float(env.omega[j]))
        else:
            out.update(B1_transient=math.nan, omega_B1=math.nan, B2_transient=math.nan, omega_B2=math.nan)
        k = int(np.argmax(np.where(low, curve.B1, -1)))
        out.update(B1_steady=float(curve.B1[k]), omega_B1_steady=float(curve.omega[k]),
                   B2_steady=float(np.max(np.where(low, curve.B2, -1))))
        slow = self.rotor_speed < split
        out["x1_max"] = float(np.max(np.abs(self.x1[slow]))) if np.any(slow) else math.nan
        return out

    def final_speed(self) -> float:
        """Mean rotor speed over the last second of the run [rad/s]."""
        last = self.time >= self.time[-1] - 1.0
        return float(np.mean(self.rotor_speed[last]))

    def time_to_speed(self, band: float = 0.01) -> float:
        """Time after which the rotor speed stays within ``band`` of its final value [s].

        For a run-up, the time to reach the operating speed; for a run-down, to come to rest
        (within ``band`` of the start speed around the final speed). NaN if never.
        """
        final = self.final_speed()
        scale = abs(final) if self.kind == "runup" else self.omega
        outside = np.nonzero(np.abs(self.rotor_speed - final) > band * max(scale, 1e-9))[0]
        if len(outside) == 0:
            return 0.0
        if outside[-1] == len(self.time) - 1:
            return math.nan
        return float(self.time[outside[-1] + 1])

    def energy_balance(self) -> dict[str, float]:
        """Work of the motor against the energy dissipated and stored over the run [J].

        The motor's work is the trapezoidal integral of torque x speed over each step with the
        converter frequency that was held over that step (0 when coasting); the dissipation the integral of
        c1x x1'^2 + c2x x2'^2 + (bearing) w^2. ``error`` is work - dissipated - stored change,
        ``relative`` that over the work.
        """
        s, e = self.params.screen, self.params.exciter
        t, w = self.time, self.rotor_speed
        dt = np.diff(t)
        c = self.step_ctrl
        if self.coast:
            work = 0.0
        else:
            start = self.rotor.motor_torque(c, w[:-1]) * w[:-1]
            end = self.rotor.motor_torque(c, w[1:]) * w[1:]
            work = float(np.sum(0.5 * dt * (start + end)))
        loss = s.c1x * self.v1 ** 2 + s.c2x * self.v2 ** 2 + e.bearing_damping * w ** 2
        dissipated = float(np.sum(0.5 * dt * (loss[:-1] + loss[1:])))
        stored = float(self.kinetic[-1] + self.potential[-1] - self.kinetic[0] - self.potential[0])
        err = work - dissipated - stored
        return {"work": work, "dissipated": dissipated, "stored": stored, "error": err,
                "relative": err / max(abs(work), 1e-12)}

    def summary_lines(self) -> list[str]:
        """The lines ``vffs runup`` / ``vffs rundown`` print."""
        if self.interrupted:
            return [f"interrupted at t = {self.time[-1]:.2f} s: converter {self.converter[-1]:.2f} rad/s, rotor "
                    f"{self.rotor_speed[-1]:.2f} rad/s"]
        r = self.first_resonance()
        lines = [
            f"first resonance (rotor below {r['omega_split']:.1f} rad/s): largest B1 {r['B1_transient'] * 1e3:.3f} mm "
            f"at {r['omega_B1']:.1f} rad/s against the steady {r['B1_steady'] * 1e3:.3f} mm at "
            f"{r['omega_B1_steady']:.1f} rad/s ({r['B1_transient'] / r['B1_steady']:.2f} x); largest B2 "
            f"{r['B2_transient'] * 1e3:.3f} mm against the steady {r['B2_steady'] * 1e3:.3f} mm"
        ]
        t = self.time_to_speed()
        final = self.final_speed()
        if self.kind == "runup":
            lines.append(f"operating speed {final:.2f} rad/s (converter {self.omega:g} rad/s) within 1 % "
                         f"after {t:.2f} s (ramp {self.ramp_time:g} s)")
        else:
            how = "coasting" if self.coast else f"converter ramp {self.ramp_time:g} s"
            band = 0.01 * self.omega
            lines.append(f"run-down from {self.omega:g} rad/s ({how}): the rotor within {band:.3g} rad/s (1 % of "
                         f"{self.omega:g}) of its final speed, {abs(final) if abs(final) < 5e-3 else final:.2f} rad/s, "
                         f"after {t:.2f} s; run ends at {self.time[-1]:.2f} s")
        steady = self.envelope()
        if len(steady.B1):
            lines.append(f"end of run: B1 {steady.B1[-1] * 1e3:.3f} mm, B2 {steady.B2[-1] * 1e3:.3f} mm")
        return lines

    # ----- presentation -----

    @property
    def columns(self) -> tuple[str, ...]:
        return RUN_COLUMNS

    def table(self) -> np.ndarray:
        """The columns of :data:`RUN_COLUMNS` in their units (rows: samples)."""
        return np.column_stack([self.time, self.rotor_speed, self.motor_torque, self.x1 * 1e3, self.x2 * 1e3,
                                self.a1 / G, self.a3 / G, self.converter, self.rotor_angle,
                                self.v1 * 1e3, self.v2 * 1e3])

    CSV_NAME = property(lambda self: f"{self.kind}.csv")
    PNG_NAME = property(lambda self: f"{self.kind}.png")
    PNG_DPI = 120

    def table_rows(self):
        """``time_s,rotor_speed_rad_s,motor_torque_Nm,x1_mm,x2_mm,a1_g,a3_g,...``, to 9 digits."""
        cols = self.columns
        return (dict(zip(cols, (f"{v:.9g}" for v in row))) for row in self.table())

    def to_pandas(self):
        """The columns of ``KIND.csv`` as a pandas DataFrame (needs pandas)."""
        return array_to_pandas(self.columns, self.table())

    def summary(self) -> str:
        """The lines ``vffs runup`` / ``vffs rundown`` print (:meth:`summary_lines`)."""
        return "".join(line + "\n" for line in self.summary_lines())

    def __repr__(self) -> str:
        """One line: the kind of run, its length, the converter's frequency."""
        cut = ", interrupted" if self.interrupted else ""
        span = float(self.time[-1] - self.time[0]) if len(self.time) else 0.0
        return (f"<RunResult {self.kind}: {len(self.time)} samples over {span:.4g} s, converter "
                f"{self.omega:g} rad/s{cut}>")

    def plot(self, ax=None):
        """Speeds and torque, displacements against time, and the envelope over the steady curve.

        Parameters
        ----------
        ax : sequence of three matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes, plot_branches

        fig, axes = new_axes(ax, 3, 1, figsize=(8, 9.5))
        a = axes[0]
        a.plot(self.time, self.converter, color="0.5", lw=1, ls="--", label="converter frequency")
        a.plot(self.time, self.rotor_speed, color="tab:blue", lw=1.2, label="rotor speed")
        a.set_xlabel("time [s]")
        a.set_ylabel("speed [rad/s]")
        tw = a.twinx()
        tw.plot(self.time, self.motor_torque, color="tab:red", lw=0.6, alpha=0.6, label="motor torque")
        tw.set_ylabel("motor torque [N m]", color="tab:red")
        h1, l1 = a.get_legend_handles_labels()
        h2, l2 = tw.get_legend_handles_labels()
        a.legend(h1 + h2, l1 + l2, fontsize=8, loc="best")
        a.set_title(f"{'run-up to' if self.kind == 'runup' else 'run-down from'} {self.omega:g} rad/s"
                    + (", coasting" if self.coast else f", converter ramp {self.ramp_time:g} s"))
        b = axes[1]
        b.plot(self.time, self.x2 * 1e3, lw=0.5, color="tab:orange", label="$x_2$ (relative)")
        b.plot(self.time, self.x1 * 1e3, lw=0.5, color="tab:blue", label="$x_1$ (main frame)")
        b.set_xlabel("time [s]")
        b.set_ylabel("displacement [mm]")
        b.legend(fontsize=8, loc="upper left")
        c = axes[2]
        curve = self.steady_curve()
        plot_branches(c, curve, "B1", color="tab:blue", lw=1.0, ls="-", label="$B_1$ steady (exact periodic)")
        plot_branches(c, curve, "B2", color="tab:orange", lw=1.0, label="$B_2$ steady (exact periodic)")
        env = self.envelope()
        c.plot(env.omega, env.B1 * 1e3, ".", ms=2, color="navy", label="$B_1$ of each revolution")
        c.plot(env.omega, env.B2 * 1e3, ".", ms=2, color="darkred", label="$B_2$ of each revolution")
        c.set_xlabel("rotor speed $\\omega$ [rad/s]")
        c.set_ylabel("amplitude [mm]")
        c.set_xlim(0, max(float(np.max(self.rotor_speed)) * 1.05, 1.0))
        c.legend(fontsize=8, loc="upper left")
        fig.set_layout_engine("constrained")
        return fig


class _Integrator:
    """Integrates the rotor model with ``mujoco.rollout`` from a state, one control per step."""

    def __init__(self, rotor: RotorModel, dt: float):
        self.rotor = rotor
        self.model = copy.copy(rotor.model)
        self.model.opt.timestep = dt
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
        self.data = mujoco.MjData(self.model)
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.model, self.spec)
        self.dt = dt
        m = self.model
        self.iq = 1 + np.array([rotor.screen.qpos_x1, rotor.screen.qpos_x2, rotor.qpos_phi])
        self.iv = 1 + m.nq + np.array([rotor.dof_x1, rotor.dof_x2, rotor.dof_phi])

    def coast(self) -> None:
        """Switch the motor off: its torque clamped to zero."""
        self.model.actuator_forcelimited[self.rotor.actuator] = 1
        self.model.actuator_forcerange[self.rotor.actuator] = 0.0

    def initial(self, speed: float = 0.0) -> np.ndarray:
        state = np.zeros(self.nstate)
        state[self.iv[2]] = speed
        return state

    def run(self, state: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
        nstep = len(ctrl)
        out = np.empty((1, nstep, self.nstate))
        self.data.warning.number[:] = 0
        rollout.rollout([self.model], [self.data], state.reshape(1, -1).copy(),
                        np.asarray(ctrl, dtype=float).reshape(1, nstep, 1), state=out, nstep=nstep,
                        skip_checks=True)
        states = out[0]
        if not np.all(np.isfinite(states[-1])):
            raise SimulationError(f"MuJoCo diverged in the rotor-driven run (time step {self.dt:.3g} s)")
        if np.any(self.data.warning.number):
            which = [mujoco.mjtWarning(i).name for i in np.nonzero(self.data.warning.number)[0]]
            raise SimulationError(f"MuJoCo warned {', '.join(which)} in the rotor-driven run")
        return states


def _amplitudes(states: np.ndarray, it: _Integrator) -> np.ndarray:
    x = states[:, it.iq[:2]]
    return 0.5 * np.ptp(x, axis=0)


def _hold(it: _Integrator, state, ctrl_value: float, settings: RunSettings, limit: float,
          stop=None, bar: Progress | None = None, pieces: list | None = None, ctrls: list | None = None):
    """Integrate at a constant converter frequency in chunks until steady (or ``stop``/``limit``).

    The chunks are appended to ``pieces`` and ``ctrls`` (new lists by default) as they finish, so
    that they survive an interrupt."""
    n = max(1, int(round(settings.chunk / it.dt)))
    pieces = [] if pieces is None else pieces
    ctrls = [] if ctrls is None else ctrls
    prev, calm = None, 0
    held = 0.0
    while held < limit - 1e-12:
        ctrl = np.full(n, ctrl_value)
        states = it.run(state, ctrl)
        pieces.append(states)
        ctrls.append(ctrl)
        state = states[-1]
        held += n * it.dt
        if bar is not None:
            bar.advance()
        if stop is not None:
            if stop(states):
                break
            continue
        amp = _amplitudes(states, it)
        speed = float(np.mean(states[:, it.iv[2]]))
        now = np.array([*amp, speed])
        if np.all(amp < settings.rest_amplitude) and abs(speed) < 1e-3 * max(abs(ctrl_value), 1.0):
            break
        if prev is not None:
            scale = np.maximum(np.abs(prev), [settings.rest_amplitude] * 2 + [1.0])
            calm = calm + 1 if np.all(np.abs(now - prev) <= settings.steady_tol * scale) else 0
            if calm >= 2:
                break
        prev = now
    return pieces, ctrls, state


def _assemble(kind, omega, ramp_time, coast, rotor: RotorModel, it: _Integrator, start, pieces, ctrls) -> RunResult:
    states = np.concatenate([start.reshape(1, -1), *pieces])
    ctrl = np.concatenate(ctrls)
    m, d = it.model, mujoco.MjData(it.model)
    n = len(states)
    qacc = np.empty((n, 2))
    kinetic = np.empty(n)
    torque = np.empty(n)
    mv = np.empty(m.nv)
    dofs = [rotor.dof_x1, rotor.dof_x2]
    # The control held from each sample on (the last sample keeps the last step's).
    sample_ctrl = np.append(ctrl, ctrl[-1])
    for k in range(n):
        mujoco.mj_setState(m, d, states[k], it.spec)
        d.ctrl[0] = sample_ctrl[k]
        mujoco.mj_forward(m, d)
        qacc[k] = d.qacc[dofs]
        torque[k] = d.actuator_force[rotor.actuator]
        mujoco.mj_mulM(m, d, mv, d.qvel)
        kinetic[k] = 0.5 * float(d.qvel @ mv)
    q = states[:, it.iq]
    v = states[:, it.iv]
    s = rotor.params.screen
    potential = 0.5 * s.k1x * q[:, 0] ** 2 + 0.5 * s.k2x * q[:, 1] ** 2
    if rotor.screen.panels:
        k_panel = rotor.params.panels.stiffness
        if k_panel > 0:
            forces = rotor.screen.panel_forces_at(q[:, 0], q[:, 1])
            potential = potential + np.sum(forces ** 2, axis=1) / (2 * k_panel)
    time = states[:, 0] - states[0, 0]
    return RunResult(kind=kind, omega=omega, ramp_time=ramp_time, coast=coast, time=time,
                     converter=sample_ctrl, rotor_speed=v[:, 2], rotor_angle=q[:, 2], motor_torque=torque,
                     x1=q[:, 0], x2=q[:, 1], v1=v[:, 0], v2=v[:, 1], a1=qacc[:, 0], a3=qacc[:, 0] - qacc[:, 1],
                     kinetic=kinetic, potential=potential, rotor=rotor, step_ctrl=ctrl)


def _check_omega(value, name: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParamError(f"{name} {value!r}: must be a number [rad/s]") from None
    if not math.isfinite(value) or value <= 0 or value > MAX_OMEGA:
        raise ParamError(f"{name} = {value:g}: must be > 0 and <= {MAX_OMEGA:g} [rad/s]")
    return value


def _check_ramp(value, name: str = "ramp time") -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParamError(f"{name} {value!r}: must be a number [s]") from None
    if not math.isfinite(value) or value <= 0 or value > MAX_RAMP_TIME:
        raise ParamError(f"{name} = {value:g}: must be > 0 and <= {MAX_RAMP_TIME:g} [s]")
    return value


def _ramp(omega_from: float, omega_to: float, ramp_time: float, dt: float) -> np.ndarray:
    """Converter frequency held over each step of a linear ramp: its mid-step value [rad/s]."""
    n = max(1, int(math.ceil(ramp_time / dt - 1e-9)))
    frac = np.minimum((np.arange(n) + 0.5) * dt / ramp_time, 1.0)
    return omega_from + (omega_to - omega_from) * frac


def _run_ramp(it: _Integrator, state: np.ndarray, ramp: np.ndarray, settings: RunSettings, bar,
              pieces: list | None = None, ctrls: list | None = None):
    """Integrate the converter's ramp (one control a step) in chunks of ``settings.chunk``
    seconds, advancing the bar after each; returns (state pieces, their controls, last state).
    The chunks are appended to ``pieces`` and ``ctrls`` as they finish (see :func:`_hold`)."""
    pieces = [] if pieces is None else pieces
    ctrls = [] if ctrls is None else ctrls
    per_chunk = max(1, int(round(settings.chunk / it.dt)))
    for k in range(0, len(ramp), per_chunk):
        c = ramp[k:k + per_chunk]
        states = it.run(state, c)
        pieces.append(states)
        ctrls.append(c)
        state = states[-1]
        bar.advance()
    return pieces, ctrls, state


def run_up(params: Params, to_omega: float, ramp_time: float | None = None,
           settings: RunSettings | None = None, progress: bool = False) -> RunResult:
    """Start the screen from rest: the converter ramps linearly from 0 to ``to_omega``, then holds.

    Parameters
    ----------
    params : Params
        The screen and its exciter (``params.exciter``: rotor inertia, motor).
    to_omega : float
        The converter's final frequency, the motor's synchronous speed [rad/s].
    ramp_time : float, optional
        Duration of the ramp [s]; default ``params.exciter.ramp_time``.
    settings : RunSettings, optional
    progress : bool
        Progress bar on stderr (only when it is a terminal).

    Returns
    -------
    RunResult

    Raises
    ------
    ParamError
        For a frequency or ramp time that is not a finite positive number within limits.
    """
    settings = settings or RunSettings()
    to_omega = _check_omega(to_omega, "to_omega")
    ramp_time = _check_ramp(params.exciter.ramp_time if ramp_time is None else ramp_time)
    rotor = build(params)
    it = _Integrator(rotor, settings.timestep(to_omega))
    start = it.initial()
    bar = Progress(total=int(ramp_time / settings.chunk) + 1 + int(settings.max_hold / settings.chunk),
                   label="run-up", enabled=progress)
    pieces, ctrls = [], []
    try:
        _, _, state = _run_ramp(it, start, _ramp(0.0, to_omega, ramp_time, it.dt), settings, bar, pieces, ctrls)
        _hold(it, state, to_omega, settings, settings.max_hold, bar=bar, pieces=pieces, ctrls=ctrls)
    except KeyboardInterrupt:
        bar.close()
        raise _interrupted("runup", to_omega, ramp_time, False, rotor, it, start, pieces, ctrls) from None
    bar.advance(max(0, bar.total - bar.done))  # a hold that ended early leaves the bar short
    bar.close()
    return _assemble("runup", to_omega, ramp_time, False, rotor, it, start, pieces, ctrls)


def run_down(params: Params, from_omega: float, ramp_time: float | None = None, coast: bool = False,
             settings: RunSettings | None = None, progress: bool = False) -> RunResult:
    """Stop the screen from its steady state at ``from_omega``: ramp the converter to 0, or coast.

    The screen is first brought to its steady state at the converter frequency ``from_omega``
    (rotor started at that speed, held until steady; not recorded); time 0 is the start of the
    ramp-down.

    Parameters
    ----------
    params : Params
    from_omega : float
        The converter's frequency before the stop [rad/s].
    ramp_time : float, optional
        Duration of the ramp to 0 [s] (default ``params.exciter.ramp_time``); ignored when coasting.
    coast : bool
        Switch the motor off instead: the rotor runs down against the frames and its bearings,
        until it is slower than ``settings.coast_stop`` x ``from_omega`` (or ``settings.max_coast``).
    settings : RunSettings, optional
    progress : bool

    Returns
    -------
    RunResult
    """
    settings = settings or RunSettings()
    from_omega = _check_omega(from_omega, "from_omega")
    ramp_time = _check_ramp(params.exciter.ramp_time if ramp_time is None else ramp_time)
    rotor = build(params)
    it = _Integrator(rotor, settings.timestep(from_omega))
    total = int(settings.max_hold / settings.chunk) * 2 + int(ramp_time / settings.chunk) + 1
    bar = Progress(total=total, label="run-down", enabled=progress)
    pieces, ctrls = [], []
    start = None
    ramp_time = 0.0 if coast else ramp_time
    try:
        _, _, start = _hold(it, it.initial(from_omega), from_omega, settings, settings.max_hold, bar=bar)
        start = start.copy()
        if coast:
            it.coast()
            stop_speed = settings.coast_stop * from_omega
            _hold(it, start, 0.0, settings, settings.max_coast, stop=lambda st: bool(st[-1, it.iv[2]] < stop_speed),
                  bar=bar, pieces=pieces, ctrls=ctrls)
        else:
            _, _, state = _run_ramp(it, start, _ramp(from_omega, 0.0, ramp_time, it.dt), settings, bar, pieces, ctrls)
            _hold(it, state, 0.0, settings, settings.max_hold, bar=bar, pieces=pieces, ctrls=ctrls)
    except KeyboardInterrupt:
        bar.close()
        raise _interrupted("rundown", from_omega, ramp_time, coast, rotor, it, start, pieces, ctrls) from None
    bar.advance(max(0, bar.total - bar.done))  # a hold that ended early leaves the bar short
    bar.close()
    return _assemble("rundown", from_omega, ramp_time, coast, rotor, it, start, pieces, ctrls)


def _interrupted(kind, omega, ramp_time, coast, rotor, it, start, pieces, ctrls) -> Interrupted:
    """Ctrl-C during a run: the run up to the last finished chunk, flagged ``interrupted``."""
    if start is None or not pieces:
        return Interrupted(None)
    run = _assemble(kind, omega, ramp_time, coast, rotor, it, start, pieces, ctrls)
    return Interrupted(dataclasses.replace(run, interrupted=True))


def run_at_speed(params: Params, omega: float, duration: float, settings: RunSettings | None = None) -> RunResult:
    """Hold the converter at ``omega`` for ``duration`` seconds, the rotor started at that speed.

    With a stiff motor (large ``exciter.kv`` and ``exciter.inertia``) the rotor turns at a constant
    speed and the run reduces to the ideal-force model of eq. (9).
    """
    settings = settings or RunSettings()
    omega = _check_omega(omega, "omega")
    rotor = build(params)
    it = _Integrator(rotor, settings.timestep(omega))
    start = it.initial(omega)
    ctrl = np.full(max(1, int(round(duration / it.dt))), omega)
    states = it.run(start, ctrl)
    return _assemble("hold", omega, 0.0, False, rotor, it, start, [states], [ctrl])
