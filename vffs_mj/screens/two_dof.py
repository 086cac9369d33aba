"""The paper's screen, eq. (9)-(10): two frames along one line, the panels a dead-zone spring.

The coordinates are the paper's q = (x1, x2): the main frame's displacement along the screen
surface and the relative displacement of the frames (x2 = x1 - x3, the panels' and the shear
springs' elongation). The matrices are those of :func:`vffs_mj.physics.equations`. Each of the
``panels.count`` panels is a one-sided spring of ``panels.stiffness`` on the stretch -x2 (odd
panels, from a main-frame beam to the floating frame's beam after it) or +x2 (even ones), slack
``panels.slack``: together they are the dead-zone force of eq. (10) with k3 = count/2 x stiffness
on each side, one dead zone on x2. The foundation force is k1x x1 + c1x x1', the shear springs'
k2x x2 + c2x x2'. The MJCF is ``mjcf/screen/`` (:mod:`vffs_mj.screens.two_dof_mjcf`).
"""

from __future__ import annotations

import numpy as np

from ..params import Params
from ..physics import equations
from .base import ForceRows, Screen

__all__ = ["TwoDofScreen"]


class TwoDofScreen(Screen):
    """The screen of eq. (9)-(10) (module docstring).

    Parameters
    ----------
    params : Params
        Without a ``[planar]`` table (``Params.preset("paper")``).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> screen = vf.screen_model(vf.Params.preset("paper"))
    >>> screen.zones.above  # k3 = 4 x 121,000 N/m beyond +e
    array([484000.])
    """

    kind = "2dof"
    title = "paper's screen (eq. 9)"
    coordinates = ("x1", "x2")
    units = ("m", "m")
    main, relative = 0, 1
    joints = ("main", "shear")
    drives = ("force", "rotor")
    rotor_joints = {"rotor": ("exciter_rotor",)}
    motor_actuators = {"rotor": ("exciter_motor",)}
    closed_form = True  # the equivalent linearization of eq. (17)-(19) (vffs_mj.analytic)

    def _build(self) -> None:
        p: Params = self.params
        eq = equations(p)
        s = p.screen
        self.M, self.C, self.K = eq.M, eq.C, eq.K
        self.forcing = np.array([s.unbalance, 0.0])
        self.weight = np.zeros(2)
        n = p.panels.count
        self.rows = np.array([[0.0, -1.0 if i % 2 == 0 else 1.0] for i in range(n)]).reshape(n, 2)
        self.stiffness = np.full(n, float(p.panels.stiffness))
        self.slack = np.full(n, float(p.panels.slack))
        self.foundation = ForceRows(Kq=np.array([[s.k1x, 0.0]]), Cv=np.array([[s.c1x, 0.0]]))
        self.shear = ForceRows(Kq=np.array([[0.0, s.k2x]]), Cv=np.array([[0.0, s.c2x]]))

    def mjcf_spec(self, drive: str = "force", scene: bool = False, xml=None):
        """``mjcf/screen/screen.xml`` (or its ``scene.xml``, or the file ``xml``) with the parameters and
        ``drive`` applied (:func:`vffs_mj.screens.two_dof_mjcf.build_spec`)."""
        from .two_dof_mjcf import SCREEN_SCENE_XML, SCREEN_XML, build_spec

        xml = xml if xml is not None else (SCREEN_SCENE_XML if scene else SCREEN_XML)
        return build_spec(self.params, xml, drive=self.check_drive(drive))

    def mjcf_text(self, drive: str = "force", scene: bool = True) -> str:
        """A standalone MJCF with the parameters applied and a note on driving the exciter."""
        from .two_dof_mjcf import export_text

        return export_text(self.params, scene=scene, drive=self.check_drive(drive))
