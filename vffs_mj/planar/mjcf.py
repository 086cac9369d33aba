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
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..files import write_data_atomic
from ..params import PRESETS, Params
from .model import beams, planar_model

__all__ = ["MJCF_DIR", "planar_xml", "scene_xml", "write_planar_mjcf", "JOINTS"]

MJCF_DIR = Path(__file__).resolve().parent.parent / "mjcf" / "planar"
"""The package's copy of ``mjcf/planar/`` (installed with the wheel)."""

JOINTS = ("main_along", "main_normal", "main_pitch", "floating_along", "floating_normal", "floating_pitch")
"""The joints in qpos order: the absolute coordinates (u1, w1, theta1, u2, w2, theta2)."""

_G = 9.80665


def _f(x: float) -> str:
    return f"{float(x):.12g}"


def planar_xml(params: Params, timestep: float = 0.0005) -> str:
    """The mechanism's MJCF text for ``params`` (a planar screen)."""
    p = params.planar
    s, panels = params.screen, params.panels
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
        f"  {panels.count} panels; gravity {'on' if p.gravity else 'off'}. See mjcf/planar/README.md.",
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
        '        <joint name="main_normal" type="slide" axis="0 0 1"/>',
        '        <joint name="main_pitch" type="hinge" axis="0 1 0"/>',
        f'        <inertial pos="0 0 0" mass="{_f(s.main_mass)}" diaginertia="{_f(p.main_inertia)} '
        f'{_f(p.main_inertia)} {_f(p.main_inertia)}"/>',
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
    lines += [
        "  </tendon>",
        "  <actuator>",
        f'    <general name="exciter" site="exciter" gear="{_f(g[0])} 0 {_f(g[2])} 0 0 0" ctrllimited="false"/>',
        "  </actuator>",
        "  <sensor>",
        *[f'    <jointpos name="{j}" joint="{j}"/>' for j in JOINTS],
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
    print(f"wrote {out / 'planar.xml'} and {out / 'scene.xml'}")
