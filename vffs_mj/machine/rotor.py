"""The exciter as a rotor on a motor in MJCF (``mjcf/exciter/``), attached to the screen's main frame.

The MJCF files are the source of the mechanism; this module reads them, sets the rotor's
unbalance and the motor's constants from the parameters, attaches the rotor to the screen's
model (:mod:`vffs_mj.mj.model`) and compiles the whole.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParamError
from ..mj.model import MJCF_DIR, ScreenModel, build_spec as build_screen_spec
from ..params import Params


__all__ = ["ROTOR_XML", "ROTOR_SCENE_XML", "PREFIX", "RotorModel", "build_spec", "build", "export_xml"]

ROTOR_XML = MJCF_DIR / "exciter" / "rotor.xml"
"""The exciter rotor and its motor (the mechanism attached to the screen's main frame)."""
ROTOR_SCENE_XML = MJCF_DIR / "exciter" / "scene.xml"
"""The rotor on a fixed stand with floor, lights and camera, for MuJoCo's viewer."""
PREFIX = "exciter_"
"""Prefix of the rotor's names once attached to the screen (``exciter_rotor``, ``exciter_motor``)."""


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
