"""The MuJoCo model of the screen: load the MJCF, apply parameters through MjSpec, compile."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from .params import Params

__all__ = [
    "MJCF_DIR",
    "SCREEN_XML",
    "SCENE_XML",
    "ScreenModel",
    "build_spec",
    "build",
    "export_xml",
    "exciter_control",
]

MJCF_DIR = Path(__file__).resolve().parent.parent / "mjcf"
"""Folder of the MJCF models (the repository's top-level ``mjcf/``)."""
SCREEN_XML = MJCF_DIR / "screen" / "screen.xml"
"""The mechanism: frames, springs, beams, panels, exciter."""
SCENE_XML = MJCF_DIR / "screen" / "scene.xml"
"""The mechanism with floor, lights and camera, for MuJoCo's viewer."""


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


def build_spec(params: Params, xml: str | Path = SCREEN_XML) -> mujoco.MjSpec:
    """Load the screen MJCF and apply ``params`` (masses, springs, exciter, panels).

    Parameters
    ----------
    params : Params
    xml : path
        ``screen.xml`` (the mechanism) or ``scene.xml`` (with floor and lights).

    Notes
    -----
    The main frame body carries m1 + m3/2 and the floating frame body m2 + m3/2 (eq. 9). Each
    panel's dead band is [0, L0 + e] with L0 its length at rest, so it pulls with the panel
    stiffness once stretched by more than e (eq. 10).
    """
    spec = mujoco.MjSpec.from_file(str(xml))
    s, p = params.screen, params.panels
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
    return spec


@dataclass(frozen=True)
class ScreenModel:
    """A compiled screen model and the addresses that the simulations need.

    Attributes
    ----------
    model : mujoco.MjModel
    params : Params
        The parameters it was built from.
    qpos_x1, qpos_x2 : int
        qpos addresses of x1 (main joint) and x2 (shear joint, = x1 - x3).
    panels : tuple of int
        Tendon ids of the panels, in order along the screen.
    """

    model: mujoco.MjModel
    params: Params
    qpos_x1: int
    qpos_x2: int
    panels: tuple[int, ...]

    def panel_forces(self, ten_length) -> np.ndarray:
        """Tension of each panel [N] from tendon lengths (last axis: the panels)."""
        m = self.model
        L = np.asarray(ten_length)[..., list(self.panels)]
        upper = m.tendon_lengthspring[list(self.panels), 1]
        k = m.tendon_stiffness[list(self.panels)]
        if k.ndim > 1:
            k = k[:, 0]
        return k * np.maximum(L - upper, 0.0)


def build(params: Params, xml: str | Path = SCREEN_XML) -> ScreenModel:
    """Compile the screen with ``params`` applied."""
    spec = build_spec(params, xml)
    model = spec.compile()
    panels = tuple(
        sorted(
            (model.tendon(i).id for i in range(model.ntendon) if model.tendon(i).name.startswith("panel")),
            key=lambda i: int(model.tendon(i).name[len("panel"):]),
        )
    )
    return ScreenModel(
        model=model,
        params=params,
        qpos_x1=int(model.jnt_qposadr[model.joint("main").id]),
        qpos_x2=int(model.jnt_qposadr[model.joint("shear").id]),
        panels=panels,
    )


def export_xml(params: Params, path: str | Path, scene: bool = True) -> Path:
    """Write a standalone MJCF with ``params`` applied (with floor and lights if ``scene``)."""
    from .results import write_data_atomic

    spec = build_spec(params, SCENE_XML if scene else SCREEN_XML)
    spec.compile()
    return write_data_atomic(path, spec.to_xml())


def exciter_control(omega: float, t) -> np.ndarray:
    """Control of the ``exciter`` motor, w^2 sin(w t) [1/s^2]; the gear m0 r makes it a force."""
    return omega * omega * np.sin(omega * np.asarray(t, dtype=float))
