"""The MuJoCo model of any screen: its MJCF compiled, the addresses of its coordinates and panels.

Every screen model writes its own MJCF (:meth:`vffs_mj.screens.Screen.mjcf_spec`: the paper's
``mjcf/screen/`` through MjSpec, the planar ``mjcf/planar/``); this module compiles it and keeps
what the simulations need: the qpos and dof addresses of the joints whose positions are the
screen's coordinates (qpos[joints] = :attr:`~vffs_mj.screens.Screen.joint_map` q), the panels'
tendons and, for a rotor drive, the rotors' hinges and the motors.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParamError
from ..params import Params
from ..physics import exciter_force, highest_natural_frequency, panel_force  # eq. (9)-(10), written once
from ..screens import Screen, as_screen

__all__ = [
    "ScreenModel",
    "build",
    "compiled",
    "export_xml",
    "panel_force",
    "exciter_force",
    "exciter_control",
    "highest_natural_frequency",
]


@dataclass(frozen=True, eq=False)
class ScreenModel:
    """A compiled screen model and the addresses that the simulations need.

    Made by :func:`build`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled MJCF with the parameters applied.
    params : Params
        The parameters it was built from.
    screen : Screen
        Its screen model (coordinates, panels, the map from q to the joints).
    drive : str
        The exciter: ``force`` (ctrl = w^2 sin(w t)), ``rotor`` or ``twin-motors`` (ctrl = the
        converter's frequency).
    qpos, dof : ndarray of int
        The qpos and dof addresses of the screen's :attr:`~vffs_mj.screens.Screen.joints`.
    panels : tuple of int
        Tendon ids of the panels, in order along the screen.
    rotors : tuple of int
        The rotors' hinge joints (a rotor drive; empty for the force drive).
    motors : tuple of int
        The motors' actuator ids (a rotor drive).
    """

    model: mujoco.MjModel
    params: Params
    screen: Screen = field(repr=False)
    drive: str
    qpos: np.ndarray
    dof: np.ndarray
    panels: tuple
    rotors: tuple = ()
    motors: tuple = ()

    @property
    def qpos_x1(self) -> int:
        """The qpos address of x1 where a joint is x1 itself (the paper's screen: ``main``); a
        :class:`ParamError` for a screen whose joints are not its coordinates (as :attr:`qpos_x2`)."""
        return self._own_joint(self.screen.main, "x1")

    @property
    def qpos_x2(self) -> int:
        """The qpos address of x2 where a joint is x2 itself (the paper's screen: ``shear``).

        Raises
        ------
        ParamError
            For a screen whose joints are not its coordinates (the planar screen's floating frame
            slides by x1 - x2): set ``qpos_of(q)`` instead.
        """
        return self._own_joint(self.screen.relative, "x2")

    def _own_joint(self, c: int, name: str) -> int:
        J = self.screen.joint_map
        e = np.zeros(len(J))
        e[c] = 1.0
        if not (np.array_equal(J[:, c], e) and np.array_equal(J[c], e)):
            raise ParamError(f"the {self.screen.title} has no joint that is {name} itself (its joints are "
                             f"{', '.join(self.screen.joints)}): set the joints with qpos_of(q)")
        return int(self.qpos[c])

    @property
    def to_joints(self) -> np.ndarray:
        """The matrix from q to the joints' positions (:attr:`vffs_mj.screens.Screen.joint_map`)."""
        return self.screen.joint_map

    @property
    def to_coordinates(self) -> np.ndarray:
        """The matrix from the joints' positions back to q."""
        return np.linalg.inv(self.screen.joint_map)

    def panel_forces(self, ten_length) -> np.ndarray:
        """Tension of each panel [N] from the tendon lengths: ``data.ten_length`` of an ``MjData``
        (or the ``MjData`` itself), or an array of them (last axis: every tendon of the model).

        A panel pulls with its stiffness times the stretch beyond the top of its dead band
        [0, L0 + e] (eq. 10 for one panel); it never pushes.

        Raises
        ------
        ParamError
            When the last axis is not the model's ``ntendon`` tendon lengths.
        """
        if hasattr(ten_length, "ten_length"):  # an MjData
            ten_length = ten_length.ten_length
        lengths = np.asarray(ten_length, dtype=float)
        if lengths.ndim == 0 or lengths.shape[-1] != self.model.ntendon:
            raise ParamError(f"ten_length of shape {lengths.shape}: expected the model's {self.model.ntendon} tendon "
                             "lengths on the last axis (data.ten_length)")
        m = self.model
        ids = list(self.panels)
        upper = m.tendon_lengthspring[ids, 1]
        k = m.tendon_stiffness[ids]
        if k.ndim > 1:
            k = k[:, 0]
        return k * np.maximum(lengths[..., ids] - upper, 0.0)

    def panel_forces_at(self, q) -> np.ndarray:
        """Tension of each panel [N] at states q (n, m): k_p max(h_p . q - e_p, 0) of the screen's rows
        (the MJCF's tendons of the paper's screen stretch exactly so; the planar screen's see the
        frames' finite rotations, a second-order difference)."""
        screen = self.screen
        return screen.panel_forces(screen.stretch(np.atleast_2d(q)))

    def qpos_of(self, q) -> np.ndarray:
        """Full qpos arrays (n, nq) with the screen's joints set from states q (n, m), the rest at rest."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.tile(self.model.qpos0, (len(q), 1))
        out[:, self.qpos] = q @ self.to_joints.T
        return out


def build(params, xml: str | Path | None = None, *, scene: bool = False, drive: str | None = None) -> ScreenModel:
    """Compile a screen's MJCF with its parameters applied.

    Parameters
    ----------
    params : Params or Screen
        The screen (its MJCF from :meth:`vffs_mj.screens.Screen.mjcf_spec`).
    xml : str or Path, optional
        An MJCF file of the paper's screen to load instead of ``mjcf/screen/screen.xml`` (e.g.
        its ``scene.xml``, :data:`vffs_mj.screens.two_dof_mjcf.SCREEN_SCENE_XML`); the planar
        screen's is written from its parameters.
    scene : bool, keyword only
        The mechanism with floor, lights and camera (for ``mujoco.viewer.launch(screen.model)``).
    drive : str, keyword only
        The exciter, one of the screen's :attr:`~vffs_mj.screens.Screen.drives`; default the
        screen's :attr:`~vffs_mj.screens.Screen.default_drive` (the paper's screen: ``force``; the
        planar one: ``planar.exciter_drive``).

    Raises
    ------
    ParamError
        For ``scene=True`` with an ``xml`` of its own, an ``xml`` for the planar screen, or a drive
        the screen does not have.

    Returns
    -------
    ScreenModel
        The compiled model with the addresses of the coordinates, the panels and the rotors.

    Notes
    -----
    The paper's screen: the main frame body carries m1 + m3/2, the floating frame body m2 + m3/2
    on a slide joint whose coordinate is x2 = x1 - x3, so the mass matrix in (x1, x2) is that of
    eq. (9); each panel is a tendon with the dead band of eq. (10). The planar screen: both frames
    with three joints each (:mod:`vffs_mj.planar.mjcf`).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> screen = vf.build(vf.Params.preset("paper"))
    >>> len(screen.panels)
    8
    """
    screen = as_screen(params)
    drive = screen.check_drive(screen.default_drive if drive is None else drive)
    if xml is not None:
        if scene:
            raise ParamError(f"scene=True and xml = {str(xml)!r}: give one of them (scene loads the screen's scene file)")
        spec = screen.mjcf_spec(drive, xml=xml)
    else:
        spec = screen.mjcf_spec(drive, scene=scene)
    model = spec.compile()
    return compiled(model, screen, drive)


def compiled(model: mujoco.MjModel, screen: Screen, drive: str) -> ScreenModel:
    """The :class:`ScreenModel` of a model compiled from ``screen``'s MJCF with ``drive``."""
    joints = [model.joint(j).id for j in screen.joints]
    panels = tuple(sorted((i for i in range(model.ntendon) if model.tendon(i).name.startswith("panel")),
                          key=lambda i: int(model.tendon(i).name[len("panel"):])))
    rotors = tuple(model.joint(j).id for j in screen.rotor_joints.get(drive, ()))
    motors = tuple(model.actuator(a).id for a in screen.motor_actuators.get(drive, ()))
    return ScreenModel(model=model, params=screen.params, screen=screen, drive=drive,
                       qpos=np.array([model.jnt_qposadr[j] for j in joints], dtype=int),
                       dof=np.array([model.jnt_dofadr[j] for j in joints], dtype=int), panels=panels,
                       rotors=rotors, motors=motors)


def export_xml(params, path: str | Path, scene: bool = True, drive: str | None = None) -> Path:
    """Write a standalone MJCF of a screen with its parameters applied (with floor and lights if ``scene``).

    The paper's screen: the default classes carry the applied values, and a comment at the top
    gives them and says how to drive the exciter (ctrl = w^2 sin(w t); with the rotor, the
    converter's frequency), which the file alone cannot do. The planar screen: ``mjcf/planar/``'s
    file for these parameters.

    Parameters
    ----------
    params : Params or Screen
        The parameters to apply (as :func:`build`).
    path : str or Path
        The file to write, atomically.
    scene : bool
        Include the floor, lights and camera (for MuJoCo's viewer); False: the mechanism alone.
    drive : str, optional
        The exciter (:func:`build`).

    Returns
    -------
    Path
        The path written.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> vf.export_xml(vf.Params.preset("paper"), "screen.xml")  # doctest: +SKIP
    PosixPath('screen.xml')
    """
    from ..files import write_data_atomic

    screen = as_screen(params)
    text = screen.mjcf_text(screen.check_drive(screen.default_drive if drive is None else drive), scene=scene)
    return write_data_atomic(path, text)


def exciter_control(omega: float, n: int) -> np.ndarray:
    """Control of the ``exciter`` motor over one period of ``n`` steps, held over each step [1/s^2].

    The gear m0 r turns the control into the force. MuJoCo holds a control constant over a step;
    holding the mid-step sample w^2 sin(w (k + 1/2) dt) removes the hold's half-step delay, and
    dividing by sinc(w dt / 2) its loss of amplitude, so that the held signal's fundamental is
    exactly w^2 sin(w t) (a zero-order hold scales the fundamental by that sinc). What remains
    are images at N w +- w, far above the screen's modes.
    """
    k = np.arange(n)
    return omega * omega * np.sin(2 * np.pi * (k + 0.5) / n) / np.sinc(1.0 / n)
