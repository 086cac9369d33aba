"""The slotted sheet's homogenised stiffness: a plane-stress finite-element computation of one slot's cell.

The panel's 3 x 20 mm slots (Table 1) sit in a rectangular array whose pitch the paper does not
give (assumed 8 mm across, 26 mm along the span: :class:`vffs_mj.panel.Panel`). A cell of the array
is cut by its planes of symmetry into four equal quarters, so one quarter with symmetry on its
four edges is the whole sheet under a uniform mean strain: the slot's quarter at the corner
(0, 0), the edges x = 0 and y = 0 held normal to themselves where there is material, the edges
x = a and y = b (half the pitches) moved uniformly. Two load cases (a mean strain along the span,
then across) give the cell's mean stresses, so its homogenised plane-stress stiffness C (2 x 2 in
the normal components), and the modulus along the span under uniaxial stress,
E* = C11 - C12^2 / C22. The efficiency E* / E replaces the net-section estimate of
:attr:`vffs_mj.panel.Panel.net_section_efficiency`.

The slots are taken as rectangles (their ends' rounding is not in the paper); the mesh is the
tensor grid that has the slot's edges among its lines, of biquadratic quadrilaterals
(scikit-fem), refined until the efficiency changes by less than :data:`MESH_TOLERANCE` (:func:`slot_efficiency`
reports the change of its last refinement).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError

__all__ = ["POISSON", "TABLE1_SLOTS", "TABLE1_EFFICIENCY", "efficiency", "MESH_TOLERANCE", "CellStiffness", "cell_stiffness", "slot_efficiency"]

MESH_TOLERANCE = 2.5e-4
"""Relative change of the efficiency between two meshes at which :func:`slot_efficiency` stops."""

POISSON = 0.45
"""Poisson's ratio of the polyurethane in the plane-stress computation (nearly incompressible
elastomers: 0.45-0.5). The efficiency hardly depends on it: 0.651885, 0.651888 and 0.651891 at
0.40, 0.45 and 0.49 (``analysis/panel_homogenisation.py``)."""

TABLE1_SLOTS = (0.003, 0.020, 0.008, 0.026)
"""The default slot and pitch [m]: width and length (Table 1), pitch across and along (assumed)."""

TABLE1_EFFICIENCY = 0.6518882659729235
""":func:`slot_efficiency` of :data:`TABLE1_SLOTS`, kept so that a panel of the default geometry does not
mesh its cell in every process (2 s); ``tests/test_panel_references.py`` recomputes it."""


@dataclass(frozen=True)
class CellStiffness:
    """The homogenised plane-stress stiffness of the slotted sheet over E (dimensionless).

    Made by :func:`cell_stiffness`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    c11, c12, c22 : float
        Mean stresses over E per unit mean strain: x along the span, y across it.
    elements : int
        Elements of the quarter cell's mesh.
    """

    c11: float
    c12: float
    c22: float
    elements: int

    @property
    def uniaxial(self) -> float:
        """E* / E along the span under uniaxial mean stress (free contraction across): C11 - C12^2 / C22."""
        return self.c11 - self.c12 ** 2 / self.c22


def _axis(length: float, cut: float, per_mm: float) -> np.ndarray:
    """Grid coordinates on [0, length] with ``cut`` among them, about ``per_mm`` lines per millimetre."""
    n1 = max(2, int(math.ceil(cut * 1e3 * per_mm)))
    n2 = max(2, int(math.ceil((length - cut) * 1e3 * per_mm)))
    return np.concatenate([np.linspace(0.0, cut, n1 + 1), np.linspace(cut, length, n2 + 1)[1:]])


def cell_stiffness(slot_width: float, slot_length: float, pitch_across: float, pitch_along: float,
                   poisson: float = POISSON, per_mm: float = 4.0) -> CellStiffness:
    """The slotted sheet's homogenised plane-stress stiffness (over E) from one quarter cell.

    Parameters
    ----------
    slot_width, slot_length : float
        The slot's size across and along the span [m].
    pitch_across, pitch_along : float
        Centre distances of the slots across and along the span [m], larger than the slot.
    poisson : float
        Poisson's ratio, in [0, 0.5).
    per_mm : float
        Mesh lines per millimetre.

    Returns
    -------
    CellStiffness

    Raises
    ------
    ParamError
        For a slot that does not fit its pitch, or a Poisson's ratio outside [0, 0.5).
    """
    from skfem import Basis, ElementQuad2, ElementVector, MeshQuad, asm, condense, solve
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    if not (0 < slot_width < pitch_across and 0 < slot_length < pitch_along):
        raise ParamError(f"slot {slot_width * 1e3:g} x {slot_length * 1e3:g} mm in a pitch of "
                         f"{pitch_across * 1e3:g} x {pitch_along * 1e3:g} mm: each side must be > 0 and below its pitch")
    if not 0.0 <= poisson < 0.5:
        raise ParamError(f"poisson = {poisson!r}: must be in [0, 0.5)")
    a, b = pitch_along / 2, pitch_across / 2
    sx, sy = slot_length / 2, slot_width / 2
    mesh = MeshQuad.init_tensor(_axis(a, sx, per_mm), _axis(b, sy, per_mm))
    centre = mesh.p[:, mesh.t].mean(axis=1)
    keep = ~((centre[0] < sx) & (centre[1] < sy))
    t = mesh.t[:, keep]
    used = np.unique(t)
    renumber = np.full(mesh.p.shape[1], -1)
    renumber[used] = np.arange(used.size)
    mesh = MeshQuad(np.ascontiguousarray(mesh.p[:, used]), np.ascontiguousarray(renumber[t]))

    basis = Basis(mesh, ElementVector(ElementQuad2()))
    lam, mu = lame_parameters(1.0, poisson)
    lam = 2 * lam * mu / (lam + 2 * mu)  # plane stress
    stiffness = asm(linear_elasticity(lam, mu), basis)
    tol = 1e-12
    faces = {
        "x0": mesh.facets_satisfying(lambda x: np.isclose(x[0], 0.0, atol=tol)),
        "y0": mesh.facets_satisfying(lambda x: np.isclose(x[1], 0.0, atol=tol)),
        "xa": mesh.facets_satisfying(lambda x: np.isclose(x[0], a, atol=tol)),
        "yb": mesh.facets_satisfying(lambda x: np.isclose(x[1], b, atol=tol)),
    }
    dofs = {k: basis.get_dofs(facets=f) for k, f in faces.items()}
    fixed_x0, fixed_y0 = dofs["x0"].all("u^1"), dofs["y0"].all("u^2")
    moved_xa, moved_yb = dofs["xa"].all("u^1"), dofs["yb"].all("u^2")
    d = np.concatenate([fixed_x0, fixed_y0, moved_xa, moved_yb])
    stresses = []
    for ex, ey in ((1.0, 0.0), (0.0, 1.0)):
        u = np.zeros(basis.N)
        u[moved_xa] = ex * a
        u[moved_yb] = ey * b
        u = solve(*condense(stiffness, np.zeros(basis.N), x=u, D=d))
        r = stiffness @ u  # the reactions on the held and moved degrees of freedom
        stresses.append((r[moved_xa].sum() / b, r[moved_yb].sum() / a))
    (c11, c21), (c12, c22) = stresses
    return CellStiffness(c11=float(c11), c12=float(0.5 * (c12 + c21)), c22=float(c22), elements=int(mesh.t.shape[1]))


@functools.lru_cache(maxsize=64)
def slot_efficiency(slot_width: float, slot_length: float, pitch_across: float, pitch_along: float,
                    poisson: float = POISSON) -> tuple[float, float]:
    """E* / E of the slotted sheet along the span, mesh-converged, and the change of its last refinement.

    Refines the mesh (2, 4, 8, ... lines per millimetre) until two successive values differ by less
    than :data:`MESH_TOLERANCE` (relative). The slot's corners make the stress singular, so the
    value converges as about h^1.1: for the default slots 0.65238, 0.65204, 0.65189, 0.65182 at 2,
    4, 8 and 16 lines per millimetre, whose extrapolated limit 0.65176 lies 1.3e-4 below the 8 per
    millimetre value that this returns.

    Returns
    -------
    efficiency : float
        The finest mesh's E* / E.
    change : float
        Its relative change from the mesh before.
    """
    prev = None
    per_mm = 2.0
    while True:
        eff = cell_stiffness(slot_width, slot_length, pitch_across, pitch_along, poisson, per_mm).uniaxial
        if prev is not None and (abs(eff / prev - 1) < MESH_TOLERANCE or per_mm >= 32):
            return eff, abs(eff / prev - 1)
        prev, per_mm = eff, 2 * per_mm


def efficiency(slot_width: float, slot_length: float, pitch_across: float, pitch_along: float) -> float:
    """E* / E along the span for a slot and its pitch [m]: :data:`TABLE1_EFFICIENCY` for the default
    geometry, else :func:`slot_efficiency` (meshed once per geometry and process)."""
    key = (slot_width, slot_length, pitch_across, pitch_along)
    if key == TABLE1_SLOTS:
        return TABLE1_EFFICIENCY
    return slot_efficiency(*key)[0]
