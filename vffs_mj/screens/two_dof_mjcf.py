"""The paper's screen (eq. 9-10) as MJCF: ``mjcf/screen/`` with the parameters applied through MjSpec.

The mechanism file is the source of the structure (frames, springs, beams, panels, exciter); this
module sets the masses, springs, dampers, the exciter's m0 r and the panels from the parameters
(:func:`build_spec`). With the ``rotor`` drive the exciter is the rotor of ``mjcf/exciter/`` on its
motor, attached to the main frame (the run-up and run-down of :mod:`vffs_mj.machine.exciter`).
:class:`vffs_mj.screens.two_dof.TwoDofScreen` builds its MJCF here; :mod:`vffs_mj.mj.model` compiles
any screen's.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParamError
from ..files import MJCF_DIR
from ..params import Params, loaded_screen

__all__ = ["MJCF_DIR", "SCREEN_XML", "SCREEN_SCENE_XML", "ROTOR_XML", "ROTOR_SCENE_XML", "PREFIX", "build_spec",
           "attach_rotor", "export_text", "PAPER_SLACK"]

SCREEN_XML = MJCF_DIR / "screen" / "screen.xml"
"""The mechanism: frames, springs, beams, panels, exciter."""
SCREEN_SCENE_XML = MJCF_DIR / "screen" / "scene.xml"
"""The mechanism with floor, lights and camera, for MuJoCo's viewer."""
ROTOR_XML = MJCF_DIR / "exciter" / "rotor.xml"
"""The exciter rotor and its motor (the mechanism attached to the screen's main frame)."""
ROTOR_SCENE_XML = MJCF_DIR / "exciter" / "scene.xml"
"""The rotor on a fixed stand with floor, lights and camera, for MuJoCo's viewer."""
PREFIX = "exciter_"
"""Prefix of the rotor's names once attached to the screen (``exciter_rotor``, ``exciter_motor``)."""


def _panel_tendons(spec: mujoco.MjSpec):
    return [t for t in spec.tendons if t.name.startswith("panel")]


def _rebuild_panels(spec: mujoco.MjSpec, count: int) -> None:
    """Replace the beams, anchors and panels of the MJCF by ``count`` panels over the same span.

    Beams alternate between the main frame (even index) and the floating frame (odd index), so
    adjacent panels pull in opposite directions as in the XML.
    """
    main, floating = spec.body("main_frame"), spec.body("floating_frame")
    anchors = sorted((s for s in spec.sites if s.name.startswith("anchor")), key=lambda s: s.pos[0])
    x0, x1 = anchors[0].pos[0], anchors[-1].pos[0]
    anchor_height = anchors[0].pos[2]
    templates = {}
    for g in spec.geoms:
        if g.name in ("beam0", "beam1"):
            templates[g.name] = (g.fromto.copy(), g.size.copy(), g.material)
    for t in _panel_tendons(spec):
        spec.delete(t)
    for g in [g for g in spec.geoms if g.name.startswith("beam")]:
        spec.delete(g)
    for s in anchors:
        spec.delete(s)
    if count == 0:
        return
    beam_class = spec.find_default("beam")
    site_class = spec.find_default("vffs")
    panel_class = spec.find_default("panel")
    xs = np.linspace(x0, x1, count + 1)
    for i, x in enumerate(xs):
        body = main if i % 2 == 0 else floating
        fromto, size, material = templates["beam0" if i % 2 == 0 else "beam1"]
        fromto = fromto.copy()
        fromto[0] = fromto[3] = x
        body.add_geom(name=f"beam{i}", default=beam_class, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                      fromto=fromto, size=size, material=material)
        body.add_site(name=f"anchor{i}", default=site_class, pos=[x, 0.0, anchor_height])
    for i in range(count):
        tendon = spec.add_tendon(name=f"panel{i + 1}", default=panel_class)
        tendon.wrap_site(f"anchor{i}")
        tendon.wrap_site(f"anchor{i + 1}")


def build_spec(params: Params, xml: str | Path = SCREEN_XML, drive: str = "force") -> mujoco.MjSpec:
    """Load the screen MJCF and apply ``params`` (masses, springs, exciter, panels).

    Parameters
    ----------
    params : Params
    xml : path
        ``screen.xml`` (the mechanism) or ``scene.xml`` (with floor and lights).
    drive : {"force", "rotor"}
        The exciter: the force m0 r w^2 sin(w t) of eq. (9) (a motor on the main joint with gear
        m0 r, ctrl = w^2 sin(w t)), or the rotor of ``mjcf/exciter/rotor.xml`` on its motor
        (:func:`attach_rotor`, ctrl = the converter's frequency).

    Notes
    -----
    The main frame body carries m1 + m3/2 and the floating frame body m2 + m3/2 (eq. 9). Each
    panel's dead band is [0, L0 + e] with L0 its length at rest, so it pulls with the panel
    stiffness once stretched by more than e (eq. 10).
    """
    spec = mujoco.MjSpec.from_file(str(xml))
    s, p = loaded_screen(params), params.panels  # the [load] in m3 and c1x (the main joint's dashpot)
    spec.body("main_frame").mass = s.main_mass
    spec.body("floating_frame").mass = s.floating_mass
    spec.joint("main").stiffness[0] = s.k1x
    spec.joint("main").damping[0] = s.c1x
    spec.joint("shear").stiffness[0] = s.k2x
    spec.joint("shear").damping[0] = s.c2x
    spec.actuator("exciter").gear[0] = s.unbalance

    if len(_panel_tendons(spec)) != p.count:
        _rebuild_panels(spec, p.count)
    panels = _panel_tendons(spec)
    if panels:
        # Rest lengths L0 from the geometry at qpos0, then the dead band [0, L0 + e].
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_tendon(model, data)
        for t in panels:
            L0 = data.ten_length[model.tendon(t.name).id]
            t.stiffness[0] = p.stiffness
            t.springlength = [0.0, L0 + p.slack]
    if drive == "rotor":
        attach_rotor(spec, params)
    elif drive != "force":
        raise ParamError(f"drive = {drive!r}: the paper's screen has force, rotor")
    return spec


def attach_rotor(spec: mujoco.MjSpec, params: Params) -> None:
    """Replace the ideal exciter force of ``spec`` by the rotor of ``rotor.xml`` on its motor.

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
    s, e = loaded_screen(params), params.exciter
    frame_mass = s.main_mass - s.m0
    if frame_mass <= 0:
        raise ParamError(f"screen.m0 = {s.m0!r}: must be < m1 + m3/2 = {s.main_mass:g} kg "
                         "(the rotor's mass is taken off the main frame body)")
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


PAPER_SLACK = 0.006
"""The slack e of the XML's ``panel`` default class [m] (its springlength is L0 + e)."""


def export_text(params: Params, scene: bool = True, drive: str = "force") -> str:
    """A standalone MJCF text with ``params`` applied (with floor and lights if ``scene``).

    The default classes carry the applied values, and a comment at the top gives them and says
    how to drive the exciter (force drive: ctrl = w^2 sin(w t); rotor drive: ctrl = the
    converter's frequency [rad/s]), which the file alone cannot do.

    Parameters
    ----------
    params : Params
        The parameters to apply (as :func:`build_spec`).
    scene : bool
        Include the floor, lights and camera of ``scene.xml`` (for MuJoCo's viewer); False: the
        mechanism alone.
    drive : {"force", "rotor"}
        The exciter (:func:`build_spec`).

    Returns
    -------
    str
        The MJCF.
    """
    spec = build_spec(params, SCREEN_SCENE_XML if scene else SCREEN_XML, drive=drive)
    # The default classes carry the applied values too (not the paper's), so that the file reads
    # consistently; every element also has them set explicitly.
    s, p = params.screen, params.panels
    for cls, stiffness, damping in (("isolation_spring", s.k1x, s.c1x), ("shear_spring", s.k2x, s.c2x)):
        d = spec.find_default(cls)
        if d is not None:
            d.joint.stiffness[0], d.joint.damping[0] = stiffness, damping
    d = spec.find_default("panel")
    if d is not None and p.count:
        d.tendon.stiffness[0] = p.stiffness
        d.tendon.springlength = [0.0, float(d.tendon.springlength[1]) - PAPER_SLACK + p.slack]
    spec.compile()
    xml = spec.to_xml()
    if drive == "force":
        how = (f"     The exciter is a motor with gear m0 r = {s.unbalance:g} kg m: set its control every step to\n"
               "     data.ctrl[exciter] = w^2 sin(w t) (w in rad/s) for the force m0 r w^2 sin(w t) of eq. (9);\n"
               "     without it (as in MuJoCo's viewer) the screen rests. -->\n")
    else:
        how = ("     The exciter is a rotor (m0 at the radius r) on its motor: the control of exciter_motor is the\n"
               "     converter's frequency [rad/s], the motor's synchronous speed. -->\n")
    note = (f"<!-- Exported by vffs-mj with k1x = {s.k1x:g} N/m, c1x = {s.c1x:g} N s/m, k2x = {s.k2x:g} N/m, "
            f"c2x = {s.c2x:g} N s/m, {p.count} panels of {p.stiffness:g} N/m (k3 = {p.k3:g} N/m), "
            f"slack e = {p.slack:g} m.\n" + how)
    head_end = xml.index(">", xml.index("<mujoco")) + 1
    return xml[:head_end] + "\n" + note + xml[head_end:].lstrip("\n")
