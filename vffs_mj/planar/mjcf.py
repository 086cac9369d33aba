"""The planar screen as MJCF: two rigid frames with three joints each on an inclined deck, springs as
fixed tendons, panels as spatial tendons with a dead band, the exciter as a force at a site.

``mjcf/planar/planar.xml`` (the mechanism) and ``mjcf/planar/scene.xml`` (floor, light, camera)
are this module's output for the ``paper-planar`` preset (``python -m vffs_mj.planar.mjcf``
writes them; a test checks that they are up to date). Layout and the reading of every element:
``mjcf/planar/README.md``.

Kinematics. A body ``deck`` (no joints) is turned by the deck angle about the cross axis y, so
that its x axis runs down the deck towards the discharge end and its z axis is the deck's normal.
Each frame is its child with the joints ``<frame>_along`` (slide x), ``<frame>_normal`` (slide
z) and ``<frame>_pitch`` (hinge y) at its centre of mass, qpos = (u, w, theta) of
:mod:`vffs_mj.planar.model`. The isolation and shear springs are fixed tendons: their lengths are
the linear combinations of the joints that :func:`~vffs_mj.planar.model.planar_model` uses
(small rotations), with the springs' stiffness and damping. The panels are spatial tendons
between sites on the beams, so their stretch follows the frames' finite rotations; the dead band
``springlength="0 L0+e"`` makes each a one-sided spring (eq. 10 per panel). The exciter is a
``general`` actuator on a site of the main frame with gear (m0 r) (cos b, 0, sin b) in the
frame's axes, so that its force turns with the frame; ctrl = w^2 sin(w t).

With ``planar.exciter_drive = "rotor"`` or ``"twin-motors"`` (:func:`rotor_layout`) the exciter is
instead a pair of counter-rotating rotors at that site, each with m0/2 at the radius r on its own
hinge about the cross axis. ``rotor``: geared together (a joint equality, rotor 2's angle = rotor
1's, as stiff as the step allows) and turned by the ``[exciter]`` table's induction motor on rotor
1 (``velocity`` actuator ``motor``, ctrl = the converter frequency [rad/s], as in
``mjcf/exciter/``); ``twin-motors``: each on its own motor of half that size (``motor1``,
``motor2``), not geared. Rotor 1 turns about +y, rotor 2 about -y, both from an angle phi
at which their blocks sit at +-r e_p (e_p normal to the exciter's line e_b): their centre of
mass is then r sin(phi) e_b from the shaft when both angles are phi, and the pair's inertia force
m0 r (phi'^2 sin(phi) - phi'' cos(phi)) lies along e_b; at phi = w t it is the force of the
``force`` drive. The main frame body keeps m1 + m3/2 - m0 with its centre of mass and inertia
moved so that the frame with its rotors has the mass, centre of mass and pitch inertia of
:mod:`vffs_mj.planar.model` (the joints stay at that centre of mass).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParamError
from ..files import MJCF_DIR as _ROOT, write_data_atomic
from ..params import EXCITER_DRIVES, PRESETS, Params, loaded_screen
from .model import beams, planar_model

__all__ = ["MJCF_DIR", "planar_xml", "scene_xml", "write_planar_mjcf", "JOINTS", "ROTOR_JOINTS", "RotorLayout",
           "rotor_layout"]

MJCF_DIR = _ROOT / "planar"
"""The package's copy of ``mjcf/planar/`` (installed with the wheel)."""

JOINTS = ("main_along", "main_normal", "main_pitch", "floating_along", "floating_normal", "floating_pitch")
"""The joints in qpos order: the absolute coordinates (u1, w1, theta1, u2, w2, theta2)."""

ROTOR_JOINTS = ("rotor1", "rotor2")
"""The rotor drive's hinges: rotor 1 about +y, rotor 2 about -y (counter-rotating at equal angles)."""

_G = 9.80665
ROTOR_SPACING = 0.25
"""The rotors' offset across the frame, +-y [m]: drawing only (the motion is in the x-z plane)."""


@dataclass(frozen=True)
class RotorLayout:
    """The rotor drive's masses (module docstring), SI units.

    Attributes
    ----------
    body_mass : float
        The main frame body without the rotors, m1 + m3/2 - m0 [kg].
    body_centre : ndarray (3,)
        Its centre of mass in the frame's axes, -m0 s / (m1 + m3/2 - m0) for the shaft at s [m].
    body_inertia : float
        Its moment of inertia about the cross axis through that centre [kg m^2].
    shaft : ndarray (3,)
        The shafts' position s in the frame's axes [m] (their mean, where they differ).
    block : ndarray (3,)
        Rotor 1's centre of mass from its shaft at angle 0, r e_p (rotor 2's is -r e_p) [m].
    shafts : ndarray (2, 3)
        Each rotor's shaft [m]: both at ``shaft`` unless :func:`rotor_layout` was given positions.
    """

    body_mass: float
    body_centre: np.ndarray
    body_inertia: float
    shaft: np.ndarray
    block: np.ndarray
    shafts: np.ndarray | None = None


def rotor_layout(params: Params, positions=None) -> RotorLayout:
    """The rotor drive's masses for ``params``; ParamError if the frame cannot carry the rotors.

    ``positions`` ((along, normal) of each shaft [m]) places the two rotors apart (the layouts of
    ``vffs sync``); by default both sit at the exciter's point.

    The frame with its rotors keeps the model's mass m1 + m3/2, centre of mass (the origin) and
    pitch inertia I1: I_body = I1 - m_body |c|^2 - m0 (|s|^2 + r^2) - J, J the rotating parts'
    own inertia (``exciter.inertia``) shared by the two rotors; at angle phi the pair's
    inertia about the centre oscillates by 2 m0 r sin(phi) (s . e_b) around it, which the
    force drive lacks.
    """
    p, s, ex = params.planar, loaded_screen(params, damping=False), params.exciter
    if ex.motor != "induction":
        raise ParamError(f"exciter.motor = {ex.motor!r}: the planar rotor drive has the induction motor only "
                         "(planar.exciter_drive = 'rotor')")
    m0, r = s.m0, s.r
    body_mass = s.main_mass - m0
    if body_mass <= 0:
        raise ParamError(f"screen.m0 = {m0!r}: the main frame without its rotors would weigh {body_mass:g} kg "
                         "(planar.exciter_drive = 'rotor' needs m1 + m3/2 > m0)")
    if positions is None:
        positions = p.rotor_positions()
    shafts = np.array([[float(a), 0.0, float(n)] for a, n in positions])
    shaft = shafts.mean(axis=0)
    centre = -m0 * shaft / body_mass
    b = p.exciter_angle
    block = r * np.array([-math.sin(b), 0.0, math.cos(b)])
    own = 0.5 * m0 * float(sum(s @ s for s in shafts)) + m0 * r * r
    inertia = p.main_inertia - body_mass * float(centre @ centre) - own - ex.inertia
    if inertia <= 0:
        raise ParamError(f"planar.main_inertia = {p.main_inertia!r}: too small to carry the rotors at "
                         f"{[tuple(float(v) for v in x) for x in positions]} m; the frame's own part would be {inertia:.4g} kg m^2 "
                         "(planar.exciter_drive = 'rotor')")
    return RotorLayout(body_mass=body_mass, body_centre=centre, body_inertia=inertia, shaft=shaft, block=block,
                       shafts=shafts)


def _rotor_lines(params: Params, layout: RotorLayout) -> list[str]:
    """The two rotor bodies, children of the main frame body."""
    ex, s = params.exciter, params.screen
    half_inertia = ex.inertia / 2
    lines = []
    for k, (axis, sign, y) in enumerate(((1, 1, -ROTOR_SPACING), (-1, -1, ROTOR_SPACING))):
        c = sign * layout.block
        lines += [
            f'        <body name="rotor{k + 1}" pos="{_f(layout.shafts[k][0])} {_f(y)} {_f(layout.shafts[k][2])}">',
            f'          <joint name="rotor{k + 1}" type="hinge" axis="0 {axis} 0" damping="{_f(ex.bearing_damping / 2)}"/>',
            f'          <inertial pos="{_f(c[0])} 0 {_f(c[2])}" mass="{_f(s.m0 / 2)}" diaginertia="{_f(half_inertia)} '
            f'{_f(half_inertia)} {_f(half_inertia)}"/>',
            '          <geom type="cylinder" size="0.035 0.06" euler="1.5708 0 0" rgba="0.55 0.55 0.58 1"/>',
            f'          <geom name="eccentric_block{k + 1}" type="box" pos="{_f(c[0])} 0 {_f(c[2])}" size="0.05 0.05 0.05" '
            'rgba="0.85 0.20 0.12 1"/>',
            "        </body>",
        ]
    return lines


def _f(x: float) -> str:
    return f"{float(x):.12g}"


def planar_xml(params: Params, timestep: float = 0.0005, drive: str | None = None, rotor_positions=None) -> str:
    """The mechanism's MJCF text for ``params`` (a planar screen).

    ``drive`` is ``force``, ``rotor`` or ``twin-motors`` (the module docstring); default
    ``planar.exciter_drive``. ``rotor_positions`` ((along, normal) of each shaft [m]) mounts the
    rotors apart (:func:`rotor_layout`); default ``planar.rotor1_along`` ... (the exciter's point
    where they are not set).
    """
    p = params.planar
    drive = p.exciter_drive if drive is None else drive
    if drive not in EXCITER_DRIVES:
        raise ParamError(f"drive = {drive!r}: must be one of {', '.join(EXCITER_DRIVES)}")
    rotor = rotor_layout(params, rotor_positions) if drive != "force" else None
    s, panels = loaded_screen(params, damping=False), params.panels  # the [load]'s mass, half on each frame
    model = planar_model(params)
    b = beams(params)
    L = p.deck_length
    gravity = f"0 0 {-_G:.6g}" if p.gravity else "0 0 0"
    lines = [
        "<!--",
        "  The vibrating flip-flow screen in its vertical plane (vffs_mj.planar): written by",
        "  vffs_mj/planar/mjcf.py from the parameters below; do not edit by hand (vffs export-mjcf).",
        f"  deck {L:g} m at {math.degrees(p.deck_angle):.4g} deg, exciter at {math.degrees(p.exciter_angle):.4g} deg "
        f"to the deck at ({p.exciter_along:g}, {p.exciter_normal:g}) m,",
        f"  {panels.count} panels; gravity {'on' if p.gravity else 'off'}; the exciter "
        + ("a pair of counter-rotating rotors on induction motors" if rotor else "a force") + ". See mjcf/planar/README.md.",
        *([f"  rotor shafts at {[tuple(round(float(v), 6) for v in (x[0], x[2])) for x in rotor.shafts]} m (along, normal)."]
          if rotor is not None else []),
        "-->",
        '<mujoco model="vffs_planar">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_f(timestep)}" integrator="RK4" gravity="{gravity}">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        '    <default class="vffs">',
        '      <geom contype="0" conaffinity="0" group="2"/>',
        '      <site group="3" size="0.012" rgba="1 0.8 0.2 1"/>',
        '      <joint armature="0" damping="0"/>',
        "    </default>",
        '    <default class="panel">',
        '      <tendon damping="0" width="0.012" rgba="0.95 0.55 0.1 1"/>',
        "    </default>",
        "  </default>",
        "  <worldbody>",
        f'    <body name="deck" pos="0 0 1.2" euler="0 {_f(p.deck_angle)} 0" childclass="vffs">',
        f'      <geom name="rack" type="box" pos="0 0 {_f(p.isolation_normal - 0.2)}" size="{_f(L / 2)} 0.5 0.02" '
        'rgba="0.3 0.3 0.32 1"/>',
    ]
    for i, a in enumerate(p.isolation_along):
        lines.append(f'      <geom name="isolation_spring{i + 1}" type="cylinder" pos="{_f(a)} 0 '
                     f'{_f(p.isolation_normal - 0.1)}" size="0.06 0.1" rgba="0.1 0.1 0.1 1"/>')
    lines += [
        '      <body name="main_frame" pos="0 0 0">',
        '        <joint name="main_along" type="slide" axis="1 0 0"/>',
        '        <joint name="main_normal" type="slide" axis="0 0 1"'
        + (f' damping="{_f(params.load.damping)}"' if params.load.damping else "") + "/>",  # the [load]'s dashpot
        '        <joint name="main_pitch" type="hinge" axis="0 1 0"/>',
        (f'        <inertial pos="0 0 0" mass="{_f(s.main_mass)}" diaginertia="{_f(p.main_inertia)} '
         f'{_f(p.main_inertia)} {_f(p.main_inertia)}"/>' if rotor is None else
         f'        <inertial pos="{_f(rotor.body_centre[0])} 0 {_f(rotor.body_centre[2])}" mass="{_f(rotor.body_mass)}" '
         f'diaginertia="{_f(rotor.body_inertia)} {_f(rotor.body_inertia)} {_f(rotor.body_inertia)}"/>'),
        f'        <geom name="main_side" type="box" pos="0 0.46 0" size="{_f(L / 2 + 0.1)} 0.015 0.18" '
        'rgba="0.45 0.5 0.56 1"/>',
        f'        <geom name="exciter" type="cylinder" pos="{_f(p.exciter_along)} 0 {_f(p.exciter_normal)}" '
        'size="0.12 0.5" euler="1.5708 0 0" rgba="0.7 0.15 0.12 1"/>',
        f'        <site name="exciter" pos="{_f(p.exciter_along)} 0 {_f(p.exciter_normal)}"/>',
    ]
    for i, a in enumerate(p.isolation_along):
        lines.append(f'        <site name="isolation{i + 1}" pos="{_f(a)} 0 {_f(p.isolation_normal)}"/>')
    heights = (p.beam_normal_main, p.beam_normal_floating)
    cf = model.centres[1]
    if rotor is not None:
        lines += _rotor_lines(params, rotor)
    for i in range(0, len(b), 2):
        lines.append(f'        <geom name="beam{i}" type="cylinder" fromto="{_f(b[i])} -0.445 {_f(heights[0] - 0.03)} '
                     f'{_f(b[i])} 0.445 {_f(heights[0] - 0.03)}" size="0.03" rgba="0.2 0.22 0.25 1"/>')
        lines.append(f'        <site name="anchor{i}" pos="{_f(b[i])} 0 {_f(heights[0])}"/>')
    lines += [
        "      </body>",
        f'      <body name="floating_frame" pos="{_f(cf[0])} 0 {_f(cf[1])}">',
        '        <joint name="floating_along" type="slide" axis="1 0 0"/>',
        '        <joint name="floating_normal" type="slide" axis="0 0 1"/>',
        '        <joint name="floating_pitch" type="hinge" axis="0 1 0"/>',
        f'        <inertial pos="0 0 0" mass="{_f(s.floating_mass)}" diaginertia="{_f(p.floating_inertia)} '
        f'{_f(p.floating_inertia)} {_f(p.floating_inertia)}"/>',
        f'        <geom name="floating_side" type="box" pos="0 0.41 0.1" size="{_f(L / 2 - 0.15)} 0.01 0.06" '
        'rgba="0.62 0.66 0.72 1"/>',
    ]
    for i in range(1, len(b), 2):
        z = heights[1] - cf[1]
        lines.append(f'        <geom name="beam{i}" type="cylinder" fromto="{_f(b[i] - cf[0])} -0.4 {_f(z - 0.03)} '
                     f'{_f(b[i] - cf[0])} 0.4 {_f(z - 0.03)}" size="0.03" rgba="0.62 0.66 0.72 1"/>')
        lines.append(f'        <site name="anchor{i}" pos="{_f(b[i] - cf[0])} 0 {_f(z)}"/>')
    for j, a in enumerate(p.shear_along):
        lines.append(f'        <geom name="shear_spring{j + 1}" type="box" pos="{_f(a - cf[0])} 0.435 '
                     f'{_f(p.shear_normal - cf[1])}" size="0.05 0.03 0.05" rgba="0.1 0.1 0.1 1"/>')
    lines += ["      </body>", "    </body>", "  </worldbody>", "  <tendon>"]
    # springs: fixed tendons, the small-rotation displacements of planar_model (module docstring)
    k_iso, c_iso = model.isolation_stiffness, model.isolation_damping
    for i, a in enumerate(p.isolation_along):
        n = p.isolation_normal
        for d, coef in (("along", (("main_along", 1.0), ("main_pitch", n))),
                        ("normal", (("main_normal", 1.0), ("main_pitch", -a)))):
            k = k_iso[0 if d == "along" else 1]
            c = c_iso[0 if d == "along" else 1]
            lines.append(f'    <fixed name="isolation{i + 1}_{d}" stiffness="{_f(k)}" damping="{_f(c)}" springlength="0">')
            lines += [f'      <joint joint="{j}" coef="{_f(v)}"/>' for j, v in coef if v != 0.0]
            lines.append("    </fixed>")
    nk = len(p.shear_along)
    k_sh = np.array([s.k2x, p.k2n]) / nk
    c_sh = np.array([s.c2x, p.c2n]) / nk
    for j, a in enumerate(p.shear_along):
        n = p.shear_normal
        for d, coef in (("along", (("floating_along", 1.0), ("floating_pitch", n - cf[1]), ("main_along", -1.0),
                                   ("main_pitch", -n))),
                        ("normal", (("floating_normal", 1.0), ("floating_pitch", -(a - cf[0])), ("main_normal", -1.0),
                                    ("main_pitch", a)))):
            k = k_sh[0 if d == "along" else 1]
            c = c_sh[0 if d == "along" else 1]
            lines.append(f'    <fixed name="shear{j + 1}_{d}" stiffness="{_f(k)}" damping="{_f(c)}" springlength="0">')
            lines += [f'      <joint joint="{jn}" coef="{_f(v)}"/>' for jn, v in coef if v != 0.0]
            lines.append("    </fixed>")
    for i in range(model.n_panels):
        A, B = model.anchors[i]
        L0 = float(np.linalg.norm(B - A))
        k, e = model.stiffness[i], model.slack[i]
        lines.append(f'    <spatial name="panel{i + 1}" class="panel" stiffness="{_f(k)}" springlength="0 {_f(L0 + e)}">'
                     f'<site site="anchor{i}"/><site site="anchor{i + 1}"/></spatial>')
    beta = p.exciter_angle
    g = np.array([math.cos(beta), 0.0, math.sin(beta)]) * s.unbalance
    gears: list[str] = []
    if rotor is None:
        actuators = [f'    <general name="exciter" site="exciter" gear="{_f(g[0])} 0 {_f(g[2])} 0 0 0" ctrllimited="false"/>']
        sensors = []

    else:
        # induction motors as in mjcf/exciter: torque kv (W - w), limited; the twins half the size each
        ex = params.exciter
        share, names = (1.0, ("",)) if drive == "rotor" else (0.5, ("1", "2"))
        actuators = [f'    <velocity name="motor{k}" joint="rotor{k or 1}" kv="{_f(ex.kv * share)}" forcelimited="true" '
                     f'forcerange="{_f(-ex.torque_limit * share)} {_f(ex.torque_limit * share)}" ctrllimited="false"/>'
                     for k in names]
        sensors = [f'    <jointvel name="rotor{k}_speed" joint="rotor{k}"/>' for k in (1, 2)]
        if drive == "rotor":
            # the gearbox: rotor 2's angle = rotor 1's (counter-rotating: their axes are opposite);
            # timeconst below two steps is raised to two by MuJoCo, the stiffest it integrates
            gears = ["  <equality>", '    <joint name="gears" joint1="rotor2" joint2="rotor1" polycoef="0 1 0 0 0" '
                     'solref="0.001 1" solimp="0.99 0.999 0.001"/>', "  </equality>"]
    lines += [
        "  </tendon>",
        "  <actuator>",
        *actuators,
        "  </actuator>",
        *gears,
        "  <sensor>",
        *[f'    <jointpos name="{j}" joint="{j}"/>' for j in JOINTS],
        *sensors,
        "  </sensor>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"


def scene_xml(mechanism: str = "planar.xml") -> str:
    """A scene that includes the mechanism file: floor, light and a camera from the side."""
    return f"""<!-- The planar screen of {mechanism} with a floor, a light and a camera, for MuJoCo's viewer. -->
<mujoco model="vffs_planar_scene">
  <include file="{mechanism}"/>
  <statistic center="0 0 1.1" extent="2.2"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="90" elevation="-10"/>
  </visual>
  <worldbody>
    <light pos="0 -3 4" dir="0 0.6 -0.8" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" rgba="0.2 0.3 0.4 1" contype="0" conaffinity="0"/>
    <camera name="side" pos="0 -5.5 1.3" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>
"""


def write_planar_mjcf(params: Params, path: str | Path, scene: bool = True) -> Path:
    """Write a standalone MJCF of a planar screen: the mechanism, with (``scene``) a floor, light and camera."""
    text = planar_xml(params)
    if scene:
        extra = scene_xml().split("<include", 1)[1].split("/>", 1)[1].rsplit("</mujoco>", 1)[0]
        text = text.rsplit("</mujoco>", 1)[0] + extra + "</mujoco>\n"
    return write_data_atomic(path, text)


if __name__ == "__main__":  # python -m vffs_mj.planar.mjcf: the files of mjcf/planar/ for paper-planar
    out = Path(__file__).resolve().parents[2] / "mjcf" / "planar"
    out.mkdir(parents=True, exist_ok=True)
    (out / "planar.xml").write_text(planar_xml(PRESETS["paper-planar"]))
    (out / "scene.xml").write_text(scene_xml())
    (out / "planar_rotor.xml").write_text(planar_xml(PRESETS["paper-planar"], drive="rotor"))
    (out / "scene_rotor.xml").write_text(scene_xml("planar_rotor.xml"))
    print(f"wrote {out / 'planar.xml'}, {out / 'scene.xml'}, {out / 'planar_rotor.xml'} and {out / 'scene_rotor.xml'}")
