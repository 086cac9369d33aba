"""The planar screen's linear mechanics: mass, damping and stiffness of six coordinates, the panels'
stretch rows, the exciter's and gravity's forces, and the points a designer reads.

Coordinates
-----------
The deck's axes: ``along`` (s, towards the discharge end) and ``normal`` (n, away from the deck),
origin at the main frame's centre of mass at rest; the cross axis y = n x s completes them, so a
rotation theta about it moves a point at (s, n) from the centre of mass by (n theta, -s theta)
(small rotations; the MJCF model's hinges turn about the same axis). Each frame has the
displacements of its centre of mass along (u) and normal (w) to the deck and its pitch theta. The
coordinates of the equations are

    q = (x1, w1, theta1, x2, w2, theta2),    x1 = u1,  x2 = u1 - u2,

the main frame's along-deck displacement and the frames' relative one, as in the paper (eq. 9,
x2 = x1 - x3), so that the 2-DOF model's B1 and B2 are amplitudes of q itself.

Elements
--------
A point P of frame b moves by d = G_b(P) q (2 x 6: along, normal). A spring group between a frame
and the ground (isolation) or between the frames (shear) at P, of stiffnesses (k_s, k_n) along and
normal to the deck, adds G^T diag(k_s, k_n) G to K (and its dampings to C), G the relative
displacement of its two ends. Panel p runs from anchor A on one frame to anchor B on the other
(beams alternate: even on the main frame, odd on the floating one); its stretch is t . (d_B - d_A),
t the unit chord from A to B, a row h_p of six numbers, and its force is one-sided (a panel pulls,
it does not push): F_p = k_p max(h_p . q - e_p, 0) (eq. 10 per panel), acting with -h_p F_p on q.
The exciter's force (m0 r w^2 sin(w t) along the unit vector at ``exciter_angle`` to the deck,
at its point on the main frame) and gravity (each frame's weight at its centre of mass, the deck
inclined at ``deck_angle``, the discharge end lower) are generalised forces of the same Jacobians.
The paper's masses carry m3 half on each frame (eq. 9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError
from ..params import Params, loaded_screen
from ..physics import G as GRAVITY

__all__ = ["COORDINATES", "UNITS", "PLACES", "FRAMES", "TO_JOINTS", "PlanarModel", "planar_model", "beams"]

COORDINATES = ("x1", "w1", "theta1", "x2", "w2", "theta2")
"""The six coordinates q [m, m, rad, m, m, rad] (module docstring)."""
PLACES = {"feed": -0.5, "centre": 0.0, "discharge": 0.5}
"""The places a designer reads, as fractions of the deck length along it."""
UNITS = ("m", "m", "rad", "m", "m", "rad")
"""The units of the six coordinates."""
FRAMES = ("main", "floating")

# q -> the absolute coordinates (u1, w1, theta1, u2, w2, theta2): u2 = x1 - x2
_T = np.eye(6)
_T[3, 0], _T[3, 3] = 1.0, -1.0
TO_JOINTS = _T
"""The matrix from q to the MJCF's joint positions (u1, w1, theta1, u2, w2, theta2) (u2 = x1 - x2)."""


@dataclass(frozen=True, eq=False)
class PlanarModel:
    """The linear mechanics of one planar screen (module docstring), in SI units.

    Attributes
    ----------
    params : Params
    M, C, K : ndarray (6, 6)
        Mass [kg, kg m^2], damping and stiffness without the panels in q.
    forcing : ndarray (6,)
        f: the exciter's generalised force is f w^2 sin(w t) [kg m].
    weight : ndarray (6,)
        Gravity's generalised force [N] (zero with gravity off).
    rows : ndarray (P, 6)
        Each panel's stretch h_p . q [m].
    stiffness, slack : ndarray (P,)
        Each panel's k_p [N/m] and e_p [m].
    anchors : ndarray (P, 2, 2)
        Each panel's anchors A, B as (along, normal) at rest [m].
    anchor_frames : ndarray (P, 2) of int
        The frame (0 main, 1 floating) of each anchor.
    isolation : ndarray (I, 2, 6)
        Displacement of each isolation spring's upper end, along and normal [m per q].
    isolation_stiffness, isolation_damping : ndarray (2,)
        Of one isolation spring, along and normal [N/m, N s/m].
    shear : ndarray (J, 2, 6)
        The relative displacement of each shear spring's ends (floating less main), along and normal.
    shear_stiffness, shear_damping : ndarray (2,)
        Of one shear spring, along and normal [N/m, N s/m].
    centres : ndarray (2, 2)
        Each frame's centre of mass at rest [m].
    """

    params: Params
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    forcing: np.ndarray
    weight: np.ndarray
    rows: np.ndarray
    stiffness: np.ndarray
    slack: np.ndarray
    anchors: np.ndarray
    anchor_frames: np.ndarray
    isolation: np.ndarray
    isolation_stiffness: np.ndarray
    isolation_damping: np.ndarray
    shear: np.ndarray
    shear_stiffness: np.ndarray
    shear_damping: np.ndarray
    centres: np.ndarray

    @property
    def n_panels(self) -> int:
        return len(self.slack)

    def point(self, frame: int, along: float, normal: float) -> np.ndarray:
        """G_b(P) in q: the displacement (along, normal) of the point (along, normal) of ``frame`` (2, 6)."""
        return _point(self.centres, frame, along, normal) @ _T

    def place(self, name: str, frame: int) -> np.ndarray:
        """G of a designer's place (feed, centre, discharge) on ``frame``, at the deck (the beams' anchors)."""
        p = self.params.planar
        normal = p.beam_normal_main if frame == 0 else p.beam_normal_floating
        return self.point(frame, PLACES[name] * p.deck_length, normal)

    def panel_forces(self, stretch) -> np.ndarray:
        """The panels' tensions k_p max(stretch - e_p, 0) [N] (last axis: the panels)."""
        return self.stiffness * np.maximum(np.asarray(stretch) - self.slack, 0.0)


def _point(centres, frame: int, along: float, normal: float) -> np.ndarray:
    """Displacement of a point of ``frame`` in the absolute coordinates (u1, w1, theta1, u2, w2, theta2)."""
    s, n = along - centres[frame, 0], normal - centres[frame, 1]
    G = np.zeros((2, 6))
    j = 3 * frame
    G[0, j], G[0, j + 2] = 1.0, n
    G[1, j + 1], G[1, j + 2] = 1.0, -s
    return G


def beams(params: Params) -> np.ndarray:
    """The along-deck positions of the count + 1 beams [m] (``planar.beams``, or evenly over the deck)."""
    p, n = params.planar, params.panels.count
    if p.beams:
        return np.array(p.beams, dtype=float)
    return np.linspace(-p.deck_length / 2, p.deck_length / 2, n + 1)


def planar_model(params: Params) -> PlanarModel:
    """The :class:`PlanarModel` of a planar screen.

    Parameters
    ----------
    params : Params
        With a ``planar`` table (``Params.preset("paper-planar")``).

    Returns
    -------
    PlanarModel

    Raises
    ------
    ParamError
        For parameters without a ``planar`` table.
    """
    p = params.planar
    if p is None:
        raise ParamError("these parameters have no [planar] table: use the preset paper-planar or add a [planar] "
                         "table to the config")
    s, panels = params.screen, params.panels
    centres = np.array([[0.0, 0.0], [p.floating_along, p.floating_normal]])
    loaded = loaded_screen(params, damping=False)  # the [load]'s mass, half on each frame
    m_main, m_float = loaded.main_mass, loaded.floating_mass
    Mu = np.diag([m_main, m_main, p.main_inertia, m_float, m_float, p.floating_inertia])
    Ku, Cu = np.zeros((6, 6)), np.zeros((6, 6))
    iso = [_point(centres, 0, a, p.isolation_normal) for a in p.isolation_along]
    k_iso = np.array([s.k1x, p.k1n]) / len(iso)
    c_iso = np.array([s.c1x, p.c1n]) / len(iso)
    for G in iso:
        Ku += G.T @ np.diag(k_iso) @ G
        Cu += G.T @ np.diag(c_iso) @ G
    k_sh = np.array([s.k2x, p.k2n]) / len(p.shear_along)
    c_sh = np.array([s.c2x, p.c2n]) / len(p.shear_along)
    shear = [_point(centres, 1, a, p.shear_normal) - _point(centres, 0, a, p.shear_normal) for a in p.shear_along]
    for D in shear:
        Ku += D.T @ np.diag(k_sh) @ D
        Cu += D.T @ np.diag(c_sh) @ D
    Cu[1, 1] += params.load.damping  # the [load]'s dashpot on w1, normal to the deck (not the foundation's)
    # the exciter: along the unit vector at exciter_angle to the deck, at its point of the main frame
    direction = np.array([math.cos(p.exciter_angle), math.sin(p.exciter_angle)])
    fu = _point(centres, 0, p.exciter_along, p.exciter_normal).T @ direction * s.unbalance
    g = np.array([math.sin(p.deck_angle), -math.cos(p.deck_angle)]) * GRAVITY if p.gravity else np.zeros(2)
    weight_u = np.concatenate([m_main * g, [0.0], m_float * g, [0.0]])
    # panels: panel i from beam i-1 to beam i, even beams on the main frame
    n = panels.count
    b = beams(params)
    heights = (p.beam_normal_main, p.beam_normal_floating)
    rows, anchors, frames = [], [], []
    for i in range(1, n + 1):
        fa, fb = (i - 1) % 2, i % 2
        A = np.array([b[i - 1], heights[fa]])
        B = np.array([b[i], heights[fb]])
        t = (B - A) / np.linalg.norm(B - A)
        rows.append(t @ (_point(centres, fb, *B) - _point(centres, fa, *A)))
        anchors.append((A, B))
        frames.append((fa, fb))
    stiffness = np.array(p.panel_stiffness or [panels.stiffness] * n, dtype=float)
    slack = np.array(p.panel_slack or [panels.slack] * n, dtype=float)
    T = _T
    return PlanarModel(
        params=params, M=T.T @ Mu @ T, C=T.T @ Cu @ T, K=T.T @ Ku @ T, forcing=T.T @ fu, weight=T.T @ weight_u,
        rows=(np.array(rows).reshape(-1, 6) @ T), stiffness=stiffness, slack=slack,
        anchors=np.array(anchors).reshape(-1, 2, 2), anchor_frames=np.array(frames, dtype=int).reshape(-1, 2),
        isolation=np.array([G @ T for G in iso]), isolation_stiffness=k_iso, isolation_damping=c_iso,
        shear=np.array([D @ T for D in shear]), shear_stiffness=k_sh, shear_damping=c_sh, centres=centres)
