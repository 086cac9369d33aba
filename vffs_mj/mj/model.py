"""The MuJoCo model of the screen: load the MJCF, apply parameters through MjSpec, compile."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParamError
from ..params import Params
from ..physics import exciter_force, highest_natural_frequency, panel_force  # eq. (9)-(10), written once

__all__ = [
    "MJCF_DIR",
    "SCREEN_XML",
    "SCREEN_SCENE_XML",
    "ScreenModel",
    "build_spec",
    "build",
    "export_xml",
    "panel_force",
    "exciter_force",
    "exciter_control",
    "highest_natural_frequency",
]

MJCF_DIR = Path(str(resources.files("vffs_mj") / "mjcf"))
"""Folder of the MJCF models. In a checkout ``vffs_mj/mjcf`` is a link to the repository's
top-level ``mjcf/`` (the source); a wheel carries a copy as package data."""
SCREEN_XML = MJCF_DIR / "screen" / "screen.xml"
"""The mechanism: frames, springs, beams, panels, exciter."""
SCREEN_SCENE_XML = MJCF_DIR / "screen" / "scene.xml"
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

    Made by :func:`build`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled MJCF of ``mjcf/screen/`` with ``params`` applied.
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
        return self._tensions(lengths[..., list(self.panels)])

    def panel_forces_at(self, x1, x2) -> np.ndarray:
        """Tension of each panel [N] at displacements x1, x2 [m], shape (n, npanels)."""
        return self._tensions(self.panel_lengths(x1, x2))

    def _tensions(self, lengths: np.ndarray) -> np.ndarray:
        m = self.model
        upper = m.tendon_lengthspring[list(self.panels), 1]
        k = m.tendon_stiffness[list(self.panels)]
        if k.ndim > 1:
            k = k[:, 0]
        return k * np.maximum(lengths - upper, 0.0)

    def panel_lengths(self, x1, x2) -> np.ndarray:
        """Panel (tendon) lengths [m] at displacements x1, x2 (shape (n, npanels)).

        Every anchor lies on a line along x, on a body that only slides along x, so a panel's
        length is the distance of its anchors' x coordinates: rest positions plus x1 for the
        main frame's anchors and x1 - x2 for the floating frame's (the shear joint's axis is -x).
        """
        ends = self.panel_endpoints(x1, x2)
        return np.linalg.norm(ends[:, :, 1] - ends[:, :, 0], axis=-1)

    def panel_endpoints(self, x1, x2) -> np.ndarray:
        """World positions of each panel's two anchors, shape (n, npanels, 2, 3) [m]."""
        m = self.model
        x1 = np.atleast_1d(np.asarray(x1, dtype=float))
        x2 = np.atleast_1d(np.asarray(x2, dtype=float))
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        floating = m.body("floating_frame").id
        out = np.empty((len(x1), len(self.panels), 2, 3))
        for j, t in enumerate(self.panels):
            adr = m.tendon_adr[t]
            for k in range(2):
                site = m.wrap_objid[adr + k]
                out[:, j, k, :] = d.site_xpos[site]
                out[:, j, k, 0] += x1 - x2 if m.site_bodyid[site] == floating else x1
        return out


def build(params: Params, xml: str | Path = SCREEN_XML, *, scene: bool = False) -> ScreenModel:
    """Compile the screen with ``params`` applied.

    Parameters
    ----------
    params : Params
        Masses, springs, dampers, the exciter's m0 r and the panels applied to the MJCF.
    xml : str or Path
        The MJCF to load: :data:`SCREEN_XML` (the mechanism, default) or :data:`SCREEN_SCENE_XML`
        (with floor and lights).
    scene : bool, keyword only
        Load :data:`SCREEN_SCENE_XML`, the mechanism with floor, lights and camera, as
        :func:`export_xml` writes it by default (for ``mujoco.viewer.launch(screen.model)``).

    Raises
    ------
    ParamError
        For ``scene=True`` with an ``xml`` of its own.

    Returns
    -------
    ScreenModel
        The compiled model with the qpos addresses of x1 and x2 and the panels' tendon ids.

    Notes
    -----
    The main frame body carries m1 + m3/2, the floating frame body m2 + m3/2 on a slide joint
    whose coordinate is x2 = x1 - x3, so the mass matrix in (x1, x2) is that of eq. (9); each
    panel is a tendon with the dead band of eq. (10) (:func:`build_spec`).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> screen = vf.build(vf.Params.preset("paper"))
    >>> len(screen.panels)
    8
    """
    if scene:
        if Path(xml) != Path(SCREEN_XML):
            raise ParamError(f"scene=True and xml = {str(xml)!r}: give one of them (scene loads {SCREEN_SCENE_XML})")
        xml = SCREEN_SCENE_XML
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


PAPER_SLACK = 0.006
"""The slack e of the XML's ``panel`` default class [m] (its springlength is L0 + e)."""


def export_xml(params: Params, path: str | Path, scene: bool = True) -> Path:
    """Write a standalone MJCF with ``params`` applied (with floor and lights if ``scene``).

    The default classes carry the applied values, and a comment at the top gives them and says
    how to drive the exciter (ctrl = w^2 sin(w t)), which the file alone cannot do.

    Parameters
    ----------
    params : Params
        The parameters to apply (as :func:`build`).
    path : str or Path
        The file to write, atomically.
    scene : bool
        Include the floor, lights and camera of ``scene.xml`` (for MuJoCo's viewer); False: the
        mechanism alone.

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

    spec = build_spec(params, SCREEN_SCENE_XML if scene else SCREEN_XML)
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
    note = (f"<!-- Exported by vffs-mj with k1x = {s.k1x:g} N/m, c1x = {s.c1x:g} N s/m, k2x = {s.k2x:g} N/m, "
            f"c2x = {s.c2x:g} N s/m, {p.count} panels of {p.stiffness:g} N/m (k3 = {p.k3:g} N/m), "
            f"slack e = {p.slack:g} m.\n"
            f"     The exciter is a motor with gear m0 r = {s.unbalance:g} kg m: set its control every step to\n"
            "     data.ctrl[exciter] = w^2 sin(w t) (w in rad/s) for the force m0 r w^2 sin(w t) of eq. (9);\n"
            "     without it (as in MuJoCo's viewer) the screen rests. -->\n")
    head_end = xml.index(">", xml.index("<mujoco")) + 1
    xml = xml[:head_end] + "\n" + note + xml[head_end:].lstrip("\n")
    return write_data_atomic(path, xml)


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
