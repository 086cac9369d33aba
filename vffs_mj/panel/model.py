"""One flip-flow screen panel in MuJoCo: the chain model of mjcf/panel, prescribed end motion, end force."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParamError
from ..files import MJCF_DIR, write_table
from ..params import PanelParams, check_value
from . import accelerometer
from . import kinematics
from . import material
from . import spectral

__all__ = [
    "PANEL_XML",
    "PANEL_SCENE_XML",
    "Panel",
    "Drive",
    "PanelRun",
    "build_panel_spec",
    "build_panel_model",
    "initial_qpos",
    "qpos_of_nodes",
    "simulate_panel",
    "free_vibration",
    "transverse_frequencies",
    "fit_stiffness",
]

PANEL_XML = MJCF_DIR / "panel" / "panel.xml"
"""The panel model (mechanism only)."""
PANEL_SCENE_XML = PANEL_XML.with_name("scene.xml")
"""The panel model with floor, light and cameras."""

_XML_LINKS = 16  # number of links written out in panel.xml
MIN_LINKS = 4
"""Fewest links of the chain: with fewer its first bending mode is off by more than 10 % and no
mid-span node lies between two bending hinges."""
INTEGRATORS = {"Euler": mujoco.mjtIntegrator.mjINT_EULER, "RK4": mujoco.mjtIntegrator.mjINT_RK4,
               "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
               "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT}


@dataclass(frozen=True)
class Panel:
    """One polyurethane screen panel and its discretisation (Table 1 of the paper).

    Parameters
    ----------
    length : float
        Panel length L0 along the span, clamp to clamp [m] (Table 1: 328 mm).
    width : float
        Panel width b [m] (Table 1: 800 mm).
    thickness : float
        Panel thickness t [m] (Table 1: 4 mm).
    density : float
        Density of the polyurethane rho [kg/m^3] (Table 1: 1200).
    shore_a : float
        Shore A hardness [-] (Table 1: 89); E follows from eq. (3).
    slot_width : float
        Aperture width across the span [m] (Table 1: 3 mm).
    slot_length : float
        Aperture length along the span [m] (Table 1: 20 mm).
    slot_pitch_across : float
        Centre distance of the slots across the span [m]. Not in the paper: assumed 8 mm
        (5 mm ligaments); see mjcf/panel/README.md.
    slot_pitch_along : float
        Centre distance of the slots along the span [m]. Not in the paper: assumed 26 mm
        (6 mm bridges); open area 60 / (8 x 26) = 28.8 %.
    loss_factor : float
        Loss factor eta of the polyurethane at ``loss_reference_hz`` [-], in [0, 2) (default
        ``panels.loss_factor``). The law is Kelvin-Voigt: every joint's damping is
        beta = eta / (2 pi f_ref) times its stiffness (:attr:`damping_time`), so the loss factor
        eta f / f_ref grows in proportion to the frequency f, for the axial and the bending
        deformation alike.
    loss_reference_hz : float
        The frequency f_ref at which ``loss_factor`` holds [Hz] (default ``panels.loss_reference_hz``).
    n_links : int
        Number of rigid links of the chain, at least :data:`MIN_LINKS`. 24 by default: with 16
        (the links panel.xml writes out) the always-stretched case of Fig. 6, which reaches zero
        tension once a period, does not sag there and comes out 9 % stiffer than with 20-64 links,
        which agree within 0.5 % (``analysis/panel_convergence.py``).
    timestep : float
        Integration step [s]; must divide the 0.5 ms sampling period.
    gravity : float
        Gravitational acceleration, perpendicular to the panel plane [m/s^2]; 0 removes it.
    integrator : str
        MuJoCo integrator: ``"Euler"`` (semi-implicit, panel.xml's), ``"RK4"``,
        ``"implicitfast"`` or ``"implicit"``.
    """

    length: float = 0.328
    width: float = 0.8
    thickness: float = 0.004
    density: float = 1200.0
    shore_a: float = 89.0
    slot_width: float = 0.003
    slot_length: float = 0.020
    slot_pitch_across: float = 0.008
    slot_pitch_along: float = 0.026
    loss_factor: float = PanelParams.loss_factor
    loss_reference_hz: float = PanelParams.loss_reference_hz
    n_links: int = 24
    timestep: float = 5e-5
    gravity: float = 9.81
    integrator: str = "Euler"

    def __post_init__(self):
        if self.integrator not in INTEGRATORS:
            raise ParamError(f"integrator '{self.integrator}': allowed: {', '.join(INTEGRATORS)}")
        n = self.n_links
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < MIN_LINKS:
            raise ParamError(f"n_links = {n!r}: must be an integer >= {MIN_LINKS} (the links of the panel's chain)")
        check_value("panels.loss_factor", self.loss_factor)
        check_value("panels.loss_reference_hz", self.loss_reference_hz)

    @classmethod
    def of(cls, params, **changes) -> "Panel":
        """The Table 1 panel with the damping of ``params.panels`` (``loss_factor``, ``loss_reference_hz``).

        Parameters
        ----------
        params : Params
            The screen's parameters.
        **changes
            Other fields of the panel (``n_links=32``, ...).
        """
        return cls(loss_factor=params.panels.loss_factor, loss_reference_hz=params.panels.loss_reference_hz,
                   **changes)

    @property
    def damping_time(self) -> float:
        """Kelvin-Voigt coefficient beta = eta / (2 pi f_ref) [s]: each joint's damping over its stiffness.

        A mode of frequency f then has the damping ratio zeta = pi f beta = (eta f / f_ref) / 2 and
        the logarithmic decrement 2 pi zeta / sqrt(1 - zeta^2), pi times its loss factor for small
        zeta.
        """
        return self.loss_factor / (2.0 * math.pi * self.loss_reference_hz)

    def loss_factor_at(self, freq_hz):
        """The loss factor eta f / f_ref of the Kelvin-Voigt law at ``freq_hz`` [-]."""
        return self.loss_factor * np.asarray(freq_hz, dtype=float) / self.loss_reference_hz

    @property
    def open_area(self) -> float:
        """Open-area fraction phi = w s / (p_across p_along) [-]."""
        return self.slot_width * self.slot_length / (self.slot_pitch_across * self.slot_pitch_along)

    @property
    def ligament_efficiency(self) -> float:
        """Ratio eta of the slotted sheet's tensile (and bending) stiffness to the solid one's [-].

        Notes
        -----
        The plane-stress finite-element homogenisation of one slot's cell
        (:mod:`vffs_mj.panel.homogenise`): E* / E along the span under uniaxial mean stress, 0.652
        for the default slots and pitch. The same factor scales the bending stiffness (the slots
        run through the thickness; an assumption).
        """
        from .homogenise import efficiency

        return efficiency(self.slot_width, self.slot_length, self.slot_pitch_across, self.slot_pitch_along)

    @property
    def net_section_efficiency(self) -> float:
        """The net-section estimate of :attr:`ligament_efficiency` that it replaced (0.684 by default) [-].

        Notes
        -----
        In-line slots with their long side along the span: over the slot length s the load runs
        through ligaments that fill 1 - w/p_across of the section; over the bridge p_along - s
        the section is solid. In series, 1/eta = (s/p_along) / (1 - w/p_across) + (1 - s/p_along).
        It leaves out the stress's detour around the slot's ends, which the finite elements see.
        """
        ligament = 1.0 - self.slot_width / self.slot_pitch_across
        f = self.slot_length / self.slot_pitch_along
        return 1.0 / (f / ligament + (1.0 - f))

    @property
    def youngs_modulus(self) -> float:
        """Young's modulus of the solid polyurethane E [Pa] (eq. 3)."""
        return material.from_shore(self.shore_a).youngs_modulus

    @property
    def effective_modulus(self) -> float:
        """Young's modulus of the homogenised slotted sheet eta E [Pa]."""
        return self.ligament_efficiency * self.youngs_modulus

    @property
    def mass(self) -> float:
        """Mass of the slotted panel rho (1 - phi) L0 b t [kg]."""
        return self.density * (1.0 - self.open_area) * self.length * self.width * self.thickness

    @property
    def nominal_stiffness(self) -> float:
        """Quasi-static tensile stiffness eta E b t / L0 of a straight strip [N/m].

        The input the chain is built from; the stiffness the study reports is identified from
        the simulated force (:func:`fit_stiffness`).
        """
        return self.effective_modulus * self.width * self.thickness / self.length


@dataclass(frozen=True)
class Drive:
    """Prescribed relative motion of the moving end, x2 = A2 sin(w t - alpha2) (eq. 5).

    Parameters
    ----------
    slack : float
        Slack length e [m]: the panel's length beyond the beam distance; negative e stretches
        it by -e at x2 = 0 (Section II.B).
    amplitude : float
        Relative amplitude A2 [m].
    omega : float
        Angular frequency w [rad/s].
    phase : float
        Phase alpha2 [rad].
    harmonics : tuple of (k, a_k, b_k), optional
        A periodic motion instead of the sine: x2 = sum of a_k cos(k th) + b_k sin(k th),
        th = w t - alpha2 [m] (e.g. the relative motion of an exact periodic orbit of the screen,
        :func:`vffs_mj.panel.studies.operating_drive`). ``amplitude`` is then its half
        peak-to-peak, for the regime.
    """

    slack: float
    amplitude: float
    omega: float
    phase: float = 0.0
    harmonics: tuple = ()

    @property
    def freq_hz(self) -> float:
        """Frequency w / 2 pi [Hz]."""
        return self.omega / (2.0 * math.pi)

    @property
    def tension(self) -> float:
        """Tension value Delta L [m] (eq. 8)."""
        return float(kinematics.tension_value(self.amplitude, self.phase, self.slack))

    @property
    def regime(self) -> str:
        """Regime of Section II.B, decided at 1 nm resolution."""
        dl = round(self.tension, 9)
        return str(kinematics.regime(dl, round(self.amplitude, 9)))


@dataclass(frozen=True)
class PanelRun:
    """Steady-state record of one simulation, sampled at 2000 Hz.

    Parameters
    ----------
    panel : Panel
        The panel simulated.
    drive : Drive
        Its prescribed motion.
    time : ndarray
        Sample times [s], from the start of the simulation.
    x2 : ndarray
        Prescribed displacement of the moving end [m].
    force : ndarray
        Force of the panel on the fixed beam along the span, positive when it pulls [N].
    fs_hz : float
        Sampling frequency [Hz].
    warnings : tuple of str
        MuJoCo warnings raised during the run (empty when clean).
    mid_acc : ndarray (n, 3) or None
        With ``mid_span=True``: the acceleration of the panel's mid-span node in world axes at
        each sample [m/s^2] as an accelerometer channel of ``bandwidth_hz`` gives it
        (:func:`vffs_mj.panel.accelerometer.channel`): the second difference of its position over
        the simulation's steps, low-passed, sampled.
    bandwidth_hz : float or None
        The channel's bandwidth [Hz]; None: sampled without a filter.
    mid_acc_steps : ndarray (m, 3) or None
        With ``mid_span=True``: the mid-span acceleration at every step from the simulation's start
        [m/s^2] (:meth:`mid_acc_at` filters it to another bandwidth).
    """

    panel: Panel
    drive: Drive
    time: np.ndarray
    x2: np.ndarray
    force: np.ndarray
    fs_hz: float = spectral.FS_HZ
    warnings: tuple = field(default=())
    mid_acc: np.ndarray | None = field(default=None, repr=False)
    bandwidth_hz: float | None = None
    mid_acc_steps: np.ndarray | None = field(default=None, repr=False)

    @property
    def steps_per_sample(self) -> int:
        """Simulation steps per recorded sample."""
        return int(round(1.0 / (self.fs_hz * self.panel.timestep)))

    def mid_acc_at(self, bandwidth_hz: float | None) -> np.ndarray:
        """The mid-span acceleration at the record's samples through a channel of ``bandwidth_hz`` [m/s^2].

        Parameters
        ----------
        bandwidth_hz : float or None
            The low-pass's corner [Hz], at most half the sampling rate; None: unfiltered.

        Raises
        ------
        ParamError
            For a run without ``mid_span``, or a bandwidth outside (0, fs/2].
        """
        if self.mid_acc_steps is None:
            raise ParamError("this panel run recorded no mid-span acceleration: simulate it with mid_span=True")
        every = self.steps_per_sample
        start = int(round(self.time[0] * self.fs_hz))
        return accelerometer.channel(self.mid_acc_steps, self.panel.timestep, bandwidth_hz, every, start,
                                     len(self.time), self.fs_hz)

    def mid_acc_stats(self, bandwidth_hz: float | None = None) -> accelerometer.AccelerationStats:
        """The mid-span acceleration's rms and per-period peak statistics [g]
        (:func:`vffs_mj.panel.accelerometer.statistics`), at ``bandwidth_hz`` or the run's own."""
        if bandwidth_hz is None:
            acc, bw = self.mid_acc, self.bandwidth_hz
        else:
            acc, bw = self.mid_acc_at(bandwidth_hz), bandwidth_hz
        if acc is None:
            raise ParamError("this panel run recorded no mid-span acceleration: simulate it with mid_span=True")
        return accelerometer.statistics(acc, self.fs_hz, self.drive.freq_hz, math.nan if bw is None else bw)

    def spectrum(self) -> spectral.Spectrum:
        """Welch PSD of the force with the paper's settings (Section II)."""
        return spectral.welch_psd(self.force, self.fs_hz)

    def harmonics(self, orders=(1, 2, 3)) -> np.ndarray:
        """PSD at the fundamental and its harmonics [N^2/Hz] (see :func:`spectral.harmonic_psd`)."""
        return spectral.harmonic_psd(self.spectrum(), self.drive.freq_hz, orders)

    def harmonic_stats(self, orders=(1, 2, 3)) -> spectral.HarmonicStats:
        """The harmonics' PSD over the record's Welch segments: mean, spread and the Welch value.

        In the mixed and slack regimes the panel's motion is chaotic (README, "One screen
        panel"): one record's PSD is one realisation, and these statistics are what it means.
        """
        return spectral.harmonic_stats(self.force, self.drive.freq_hz, orders, self.fs_hz)

    def to_csv(self, path) -> Path:
        """Write ``time_s,x2_mm,force_N`` atomically."""
        rows = ({"time_s": f"{t:.6f}", "x2_mm": f"{x * 1e3:.6f}", "force_N": f"{f:.6f}"}
                for t, x, f in zip(self.time, self.x2, self.force))
        return write_table(path, ("time_s", "x2_mm", "force_N"), rows)


def _remesh(spec: mujoco.MjSpec, n: int) -> None:
    """Rebuild the chain of panel.xml with ``n`` links, keeping names and classes."""
    clamp = spec.body("clamp_fixed")
    spec.delete(spec.body("link_1"))  # removes its subtree, the weld and nothing of the beams
    for eq in list(spec.equalities):
        spec.delete(eq)
    cls = {c: spec.find_default(c) for c in ("panel", "tip", "stretch", "bend", "clamp_hinge", "end_site")}
    parent = clamp
    for i in range(1, n + 1):
        body = parent.add_body(name=f"link_{i}", pos=[0, 0, 0] if i == 1 else [1.0, 0, 0])
        if i == 1:
            body.add_joint(cls["clamp_hinge"], name="bend_0")
        else:
            body.add_joint(cls["stretch"], name=f"stretch_{i - 1}")
            body.add_joint(cls["bend"], name=f"bend_{i - 1}")
        body.add_geom(cls["panel"], name=f"link_{i}")
        parent = body
    tip = parent.add_body(name="panel_tip", pos=[1.0, 0, 0])
    tip.add_joint(cls["stretch"], name=f"stretch_{n}")
    tip.add_joint(cls["clamp_hinge"], name=f"bend_{n}")
    tip.add_geom(cls["tip"], name="panel_tip")
    tip.add_site(cls["end_site"], name="moving_end")
    weld = spec.add_equality(name="moving_clamp", type=mujoco.mjtEq.mjEQ_WELD,
                             objtype=mujoco.mjtObj.mjOBJ_BODY, name1="panel_tip", name2="beam_moving")
    weld.data[3:10] = [0, 0, 0, 1, 0, 0, 0]  # relpose: node N on the beam's clamp line
    weld.solimp = [0.9999, 0.9999, 0.001, 0.5, 2.0]


def build_panel_spec(panel: Panel, slack: float) -> mujoco.MjSpec:
    """Load panel.xml and apply ``panel`` and the slack length ``slack`` [m] through MjSpec.

    Every stiffness, damping, mass and length of the chain is recomputed from the parameters
    (the arithmetic is in the comments of panel.xml): element length l = L0 / n, axial spring
    eta E b t / l, bending spring eta E I / l (2 eta E I / l at the clamps), damping beta times
    stiffness, sheet density rho (1 - phi); the moving beam stands at D = L0 - e.

    Parameters
    ----------
    panel : Panel
        The panel and its discretisation.
    slack : float
        Slack length e [m]: the moving beam stands at D = L0 - e; negative e stretches the panel
        by -e at x2 = 0 (Section II.B).

    Returns
    -------
    mujoco.MjSpec
        The spec of ``mjcf/panel/panel.xml`` with every value applied, not compiled.
    """
    spec = mujoco.MjSpec.from_file(str(PANEL_XML))
    n = int(panel.n_links)
    if n != _XML_LINKS:
        _remesh(spec, n)
    l = panel.length / n
    ea = panel.effective_modulus * panel.width * panel.thickness
    ei = panel.effective_modulus * panel.width * panel.thickness**3 / 12.0
    beta = panel.damping_time
    if panel.integrator == "RK4":
        # RK4 takes the joints' damping explicitly: the stiffest (axial) mode's damping rate
        # beta w_max^2, w_max^2 = 4 k_s / m_link, must stay inside its stability bound 2.78 / dt
        w2 = 4.0 * (ea / l) / (panel.mass / n)
        if beta * w2 * panel.timestep >= 2.78:
            raise ParamError(f"timestep {panel.timestep:g} s: RK4 with the loss factor {panel.loss_factor:g} at "
                             f"{panel.loss_reference_hz:g} Hz and {n} links needs a step below "
                             f"{2.78 / (beta * w2):.3g} s (or the Euler integrator, implicit in the damping)")
    spec.option.timestep = panel.timestep
    spec.option.integrator = INTEGRATORS[panel.integrator]
    spec.option.gravity = [0.0, 0.0, -panel.gravity]
    for j in spec.joints:
        if j.name.startswith("stretch_"):
            j.stiffness[0], j.damping[0] = ea / l, beta * ea / l
        elif j.name in ("bend_0", f"bend_{n}"):
            j.stiffness[0], j.damping[0] = 2 * ei / l, beta * 2 * ei / l
        elif j.name.startswith("bend_"):
            j.stiffness[0], j.damping[0] = ei / l, beta * ei / l
    rho = panel.density * (1.0 - panel.open_area)
    for i in range(1, n + 1):
        g = spec.geom(f"link_{i}")
        g.size = [l / 2, panel.width / 2, panel.thickness / 2]
        g.pos = [l / 2, 0, 0]
        g.density = rho
        if i > 1:
            spec.body(f"link_{i}").pos = [l, 0, 0]
    spec.body("panel_tip").pos = [l, 0, 0]
    beam = spec.body("beam_moving")
    beam.pos = [panel.length - slack, beam.pos[1], beam.pos[2]]
    weld = spec.equality("moving_clamp")
    weld.solref = [2.0 * panel.timestep, 1.0]
    return spec


def build_panel_model(panel: Panel, slack: float) -> mujoco.MjModel:
    """Compiled model of ``panel`` at slack length ``slack`` [m] (see :func:`build_panel_spec`).

    Parameters
    ----------
    panel : Panel
        The panel and its discretisation.
    slack : float
        Slack length e [m] (negative: stretched at x2 = 0).

    Returns
    -------
    mujoco.MjModel
        The compiled chain model.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> model = vf.panel.build_panel_model(vf.panel.Panel(), 0.006)
    """
    return build_panel_spec(panel, slack).compile()


def _buckled_nodes(length: float, span: float, n: int) -> np.ndarray:
    """Nodes (x, z) of a clamped-clamped first buckling shape of arc length ``length`` over ``span``.

    z = -(a/2) (1 - cos(2 pi x / D)), sagging down; a is found by bisection so that the arc
    length is L0, and the nodes sit at equal arc-length intervals L0 / n.
    """
    x = np.linspace(0.0, span, 4001)

    def shape(a):
        z = -0.5 * a * (1.0 - np.cos(2 * np.pi * x / span))
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(z)))])
        return z, s

    lo, hi = 0.0, span
    for _ in range(80):
        a = 0.5 * (lo + hi)
        lo, hi = (a, hi) if shape(a)[1][-1] < length else (lo, a)
    z, s = shape(0.5 * (lo + hi))
    si = np.linspace(0.0, s[-1], n + 1)
    return np.column_stack([np.interp(si, s, x), np.interp(si, s, z)])


def initial_qpos(model: mujoco.MjModel, panel: Panel, slack: float) -> np.ndarray:
    """Joint positions that put node N on the moving beam's clamp at x2 = 0.

    Taut (e <= 0): a straight chain, every element stretched by -e / n. Slack (e > 0): the first
    buckling shape of a clamped-clamped strip with arc length L0 over D = L0 - e.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled panel model (:func:`build_panel_model` of the same ``panel`` and ``slack``).
    panel : Panel
        The panel and its discretisation.
    slack : float
        Slack length e [m].

    Returns
    -------
    ndarray
        ``model.qpos0`` with the stretch and bend joints of the chain set.
    """
    n = int(panel.n_links)
    span = panel.length - slack
    if slack > 0:
        nodes = _buckled_nodes(panel.length, span, n)
    else:
        nodes = np.column_stack([np.linspace(0.0, span, n + 1), np.zeros(n + 1)])
    return qpos_of_nodes(model, panel, nodes)


def qpos_of_nodes(model: mujoco.MjModel, panel: Panel, nodes: np.ndarray) -> np.ndarray:
    """Joint positions that put the chain's nodes at ``nodes`` (n + 1, 2): (x, z) in the panel's plane [m].

    The first node must be the fixed clamp's (0, 0) and the last on the moving beam's clamp line
    for the weld to hold; the chain leaves and meets the clamps along x.
    """
    n = int(panel.n_links)
    l = panel.length / n
    c = np.diff(np.asarray(nodes, dtype=float), axis=0)
    phi = np.arctan2(-c[:, 1], c[:, 0])  # hinge about +y turns x towards -z
    qpos = model.qpos0.copy()
    for i in range(1, n + 1):
        qpos[model.joint(f"stretch_{i}").qposadr[0]] = np.hypot(*c[i - 1]) - l
    bends = np.concatenate([[phi[0]], np.diff(phi), [-phi[-1]]])
    for i, b in enumerate(bends):
        qpos[model.joint(f"bend_{i}").qposadr[0]] = b
    return qpos


def _prescribed(t, drive: Drive, ramp: float):
    """x2, its velocity and acceleration with a half-cosine amplitude ramp over ``ramp`` [s]."""
    w, a = drive.omega, drive.amplitude
    th = w * t - drive.phase
    if drive.harmonics:
        f, f1, f2 = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
        for k, ak, bk in drive.harmonics:
            ck, sk = np.cos(k * th), np.sin(k * th)
            f += ak * ck + bk * sk
            f1 += k * w * (bk * ck - ak * sk)
            f2 -= (k * w) ** 2 * (ak * ck + bk * sk)
    s, c = np.sin(th), np.cos(th)
    if ramp > 0:
        u = np.clip(t / ramp, 0.0, 1.0)
        inside = t < ramp
        r = 0.5 * (1 - np.cos(np.pi * u))
        r1 = np.where(inside, 0.5 * np.pi / ramp * np.sin(np.pi * u), 0.0)
        r2 = np.where(inside, 0.5 * (np.pi / ramp) ** 2 * np.cos(np.pi * u), 0.0)
    else:
        r, r1, r2 = np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
    if drive.harmonics:
        return r * f, r1 * f + r * f1, r2 * f + 2 * r1 * f1 + r * f2
    x = a * r * s
    v = a * (r1 * s + r * w * c)
    acc = a * (r2 * s + 2 * r1 * w * c - r * w * w * s)
    return x, v, acc


def simulate_panel(panel: Panel, drive: Drive, duration: float = 10.24, transient: float = 2.0,
                   ramp: float = 0.5, fs_hz: float = spectral.FS_HZ, perturbation: float = 0.0,
                   mid_span: bool = False,
                   bandwidth_hz: float | None = accelerometer.DEFAULT_BANDWIDTH_HZ) -> PanelRun:
    """Simulate the panel under the prescribed motion and sample the fixed-end force.

    Parameters
    ----------
    panel : Panel
        Panel and discretisation.
    drive : Drive
        Slack length and prescribed motion x2 = A2 sin(w t - alpha2) (eq. 5).
    duration : float
        Length of the steady-state record kept [s]; 10.24 s holds 9 Welch windows of 4096.
    transient : float
        Simulated time discarded before the record [s]; at least ``ramp``.
    ramp : float
        Duration of the half-cosine ramp of the amplitude from 0 to A2 [s].
    fs_hz : float
        Sampling frequency of the record [Hz].
    perturbation : float
        Added to the first inner hinge's angle ``bend_1`` at the start [rad]: the runs of an
        ensemble, or the sensitivity of the chaotic regimes (``analysis/panel_chaos.py``).
    mid_span : bool
        Also record the mid-span node's acceleration (``PanelRun.mid_acc``).
    bandwidth_hz : float or None
        The bandwidth of the mid-span acceleration's channel [Hz], at most fs_hz / 2
        (:data:`~vffs_mj.panel.accelerometer.DEFAULT_BANDWIDTH_HZ` by default); None samples it
        without a filter.

    Returns
    -------
    PanelRun
        The record of the steady part: time, x2 and the force on the fixed beam, sampled at
        ``fs_hz``.

    Raises
    ------
    ValueError
        For a ``transient`` shorter than ``ramp``, or a time step that does not divide the
        sampling period.

    Notes
    -----
    The moving beam is a heavy body on the slide joint ``drive``. Before every step its position
    and velocity are set to the prescribed x2(t), dx2/dt(t), and a feed-forward force M d2x2/dt2
    makes it follow the prescribed acceleration within the step; the weld ``moving_clamp`` holds
    the panel's last node on it. The force is read from the force sensor ``fixed_end_force``
    (the interaction force between the fixed beam and the panel, from mj_rnePostConstraint), at
    the state at the start of each sampled step.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> drive = vf.panel.Drive(slack=0.006, amplitude=0.006, omega=2 * 3.141592653589793 * 12)
    >>> run = vf.panel.simulate_panel(vf.panel.Panel(), drive)
    >>> spectrum = run.spectrum()
    """
    if transient < ramp:
        raise ValueError(f"transient {transient} s must cover the ramp {ramp} s")
    if mid_span and bandwidth_hz is not None:
        accelerometer.check_bandwidth(bandwidth_hz, fs_hz)
    model = build_panel_model(panel, drive.slack)
    data = mujoco.MjData(model)
    data.qpos[:] = initial_qpos(model, panel, drive.slack)
    data.qpos[model.joint("bend_1").qposadr[0]] += perturbation
    per = 1.0 / (fs_hz * model.opt.timestep)
    every = int(round(per))
    if abs(per - every) > 1e-6 or every < 1:
        raise ValueError(f"timestep {model.opt.timestep} s does not divide 1/{fs_hz:g} s")
    n_skip = int(round(transient * fs_hz))
    n_keep = int(round(duration * fs_hz))
    n_steps = (n_skip + n_keep) * every
    t = np.arange(n_steps) * model.opt.timestep
    x, v, acc = _prescribed(t, drive, ramp)
    jd = model.joint("drive")
    qa, da = int(jd.qposadr[0]), int(jd.dofadr[0])
    mass = float(model.body("beam_moving").mass[0])
    feed = mass * acc
    sadr = int(model.sensor("fixed_end_force").adr[0])
    rot = None
    out = np.empty(n_keep)
    first = n_skip * every
    qpos, qvel, qfrc, sens = data.qpos, data.qvel, data.qfrc_applied, data.sensordata
    step = mujoco.mj_step
    mid = None
    if mid_span:
        # the node at mid-span: the origin of the link after the middle hinge
        mid_body = model.body(f"link_{panel.n_links // 2 + 1}").id
        mid = np.empty((n_steps + 1, 3))
        mujoco.mj_kinematics(model, data)
        mid[0] = data.xpos[mid_body]
    for k in range(n_steps):
        qpos[qa] = x[k]
        qvel[da] = v[k]
        qfrc[da] = feed[k]
        step(model, data)
        if mid is not None:
            mid[k + 1] = data.xpos[mid_body]
        if k >= first and (k - first) % every == 0:
            if rot is None:
                rot = data.site("fixed_end").xmat.reshape(3, 3).copy()
            # sensor: force on the panel from the fixed beam, in site (= world) axes; the panel
            # pulls the beam towards +x with the opposite force
            out[(k - first) // every] = -(rot @ sens[sadr:sadr + 3])[0]
    warnings = tuple(
        f"{mujoco.mjtWarning(i).name}: {w.number}" for i, w in enumerate(data.warning) if w.number
    )
    idx = np.arange(n_skip, n_skip + n_keep) * every
    mid_acc = steps = None
    if mid is not None:
        # mj_step computes the kinematics of the state it starts from, so mid[k + 1] is the node
        # at state k, the state whose force sample step k reads: central second differences there
        dt = model.opt.timestep
        steps = (mid[2:] - 2 * mid[1:-1] + mid[:-2]) / (dt * dt)
        mid_acc = accelerometer.channel(steps, dt, bandwidth_hz, every, n_skip, n_keep, fs_hz)
    return PanelRun(panel=panel, drive=drive, time=t[idx], x2=x[idx], force=out, fs_hz=fs_hz,
                    warnings=warnings, mid_acc=mid_acc, bandwidth_hz=bandwidth_hz if mid_span else None,
                    mid_acc_steps=steps)


def fit_stiffness(run: PanelRun) -> float:
    """Least-squares slope of force against displacement [N/m] (Fig. 6).

    The slope of the straight line F = k x2 + F0 through all samples of the record.

    Parameters
    ----------
    run : PanelRun
        A record, best of a taut panel (e <= 0) that pulls throughout the cycle.

    Returns
    -------
    float
        k [N/m]; Section II.C.3 identifies 121,000 N/m.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> drive = vf.panel.Drive(slack=-0.006, amplitude=0.006, omega=2 * 3.141592653589793 * 12)
    >>> k = vf.panel.fit_stiffness(vf.panel.simulate_panel(vf.panel.Panel(), drive))  # [N/m]
    """
    k, _ = np.polyfit(run.x2, run.force, 1)
    return float(k)


def _held(panel: Panel, slack: float) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The model with the moving beam held at x2 = 0 (its slide joint at rest, with a huge mass) and the
    chain in :func:`initial_qpos`."""
    model = build_panel_model(panel, slack)
    data = mujoco.MjData(model)
    data.qpos[:] = initial_qpos(model, panel, slack)
    return model, data


def free_vibration(panel: Panel, slack: float, deflection: float, duration: float,
                   fs_hz: float = spectral.FS_HZ) -> tuple[np.ndarray, np.ndarray]:
    """The panel released from a small transverse deflection, the moving beam held: its mid-span motion.

    Parameters
    ----------
    panel : Panel
        The panel; ``panel.gravity = 0`` leaves the bending alone (no sag).
    slack : float
        Slack length e [m], at most 0 (straight between the clamps; negative pre-stretches it).
    deflection : float
        The mid-span's initial deflection [m], in the shape (1 - cos(2 pi x / D)) / 2 of the first
        clamped-clamped mode's neighbour; the nodes keep their positions along the span.
    duration : float
        Simulated time [s].
    fs_hz : float
        Sampling rate of the record [Hz]; the time step must divide its period.

    Returns
    -------
    time : ndarray
        Sample times [s] from the release.
    z : ndarray
        The mid-span node's transverse displacement from its rest [m].

    Raises
    ------
    ParamError
        For a slack panel (e > 0), which is not straight, or a panel with an odd number of links
        (no node at mid-span).
    """
    if slack > 0:
        raise ParamError(f"slack {slack!r} m: a free vibration starts from the straight panel, e <= 0")
    n = int(panel.n_links)
    if n % 2:
        raise ParamError(f"n_links = {n}: a free vibration needs a node at mid-span, an even number of links")
    model, data = _held(panel, slack)
    mid = model.body(f"link_{n // 2 + 1}").id
    mujoco.mj_kinematics(model, data)
    rest = float(data.xpos[mid][2])
    span = panel.length - slack
    x = np.linspace(0.0, span, n + 1)
    z = deflection * 0.5 * (1.0 - np.cos(2.0 * np.pi * x / span))
    data.qpos[:] = qpos_of_nodes(model, panel, np.column_stack([x, z]))
    every = int(round(1.0 / (fs_hz * model.opt.timestep)))
    count = int(round(duration * fs_hz))
    out = np.empty(count)
    for k in range(count):
        mujoco.mj_kinematics(model, data)
        out[k] = data.xpos[mid][2] - rest
        for _ in range(every):
            mujoco.mj_step(model, data)
    return np.arange(count) / fs_hz, out


def transverse_frequencies(panel: Panel, slack: float, count: int = 3) -> np.ndarray:
    """The straight panel's lowest transverse natural frequencies, linearised about its rest [Hz].

    The moving beam is held; MuJoCo's finite-difference transition matrix of one step
    (``mjd_transitionFD``) about the straight chain gives the discrete eigenvalues lambda, and a
    mode's frequency is arg(lambda) / (2 pi dt). The transverse modes are those whose eigenvector
    lies on the bending hinges (in the straight chain they decouple from the axial ones).

    Parameters
    ----------
    panel : Panel
        The panel; give it ``gravity = 0`` and ``loss_factor = 0`` for the undamped straight strip.
    slack : float
        Slack length e [m], at most 0 (-e pre-stretches the panel).
    count : int
        How many frequencies, lowest first.

    Returns
    -------
    ndarray
        The frequencies [Hz].
    """
    if slack > 0:
        raise ParamError(f"slack {slack!r} m: the transverse modes are those of the straight panel, e <= 0")
    model, data = _held(panel, slack)
    mujoco.mj_forward(model, data)
    nv = model.nv
    a = np.zeros((2 * nv, 2 * nv))
    mujoco.mjd_transitionFD(model, data, 1e-8, True, a, None, None, None)
    lam, vec = np.linalg.eig(a)
    bend = np.array([model.joint(j).dofadr[0] for j in range(model.njnt)
                     if model.joint(j).name.startswith("bend_")])
    share = np.linalg.norm(vec[bend], axis=0) ** 2 / np.linalg.norm(vec[:nv], axis=0) ** 2
    angle = np.abs(np.angle(lam))
    keep = (share > 0.99) & (angle > 1e-9)
    f = np.unique(np.round(angle[keep] / (2.0 * np.pi * model.opt.timestep), 9))
    return f[:count]
