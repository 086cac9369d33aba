"""Polyurethane of the screen panels: Shore A hardness to Young's modulus and Mooney-Rivlin constants."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParamError

__all__ = [
    "PSI",
    "SHORE_A_RANGE",
    "Material",
    "youngs_modulus_psi",
    "from_shore",
]

PSI = 6894.757
"""One pound-force per square inch [Pa]."""

SHORE_A_RANGE = (30.0, 100.0)
"""Shore A hardness accepted by :func:`from_shore` (inclusive).

The cubic of eq. (3) is positive for H > 0 (E/H = 11.427 - 0.445 H + 0.0071 H^2 has the
discriminant 0.445^2 - 4 x 0.0071 x 11.427 = -0.127 < 0) and increasing (dE/dH has the
discriminant 0.890^2 - 4 x 0.0213 x 11.427 = -0.182 < 0), so it never turns unphysical inside
the Shore A scale, which ends at 100. It is an empirical fit for polyurethane elastomers, though:
below Shore A 30 (E = 134 psi = 0.92 MPa by eq. 3) it would be extrapolated to materials softer
than any cast polyurethane, so 30 is taken as the lower end.
"""


@dataclass(frozen=True)
class Material:
    """Small-strain constants of a polyurethane of given hardness (eq. 1-4).

    Made by :func:`from_shore`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    shore_a : float
        Shore A hardness H_A [-].
    youngs_modulus : float
        Young's modulus E [Pa] (eq. 3).
    shear_modulus : float
        Shear modulus G = E / 3 [Pa] (eq. 3, incompressible).
    c10 : float
        Mooney-Rivlin constant C10 [Pa] (eq. 1, 2, 4).
    c01 : float
        Mooney-Rivlin constant C01 [Pa] (eq. 1, 2, 4).
    """

    shore_a: float
    youngs_modulus: float
    shear_modulus: float
    c10: float
    c01: float

    def describe(self) -> str:
        """Multi-line text in the units of Table 1 (MPa)."""
        return (
            f"shore_a: {self.shore_a:g}\n"
            f"youngs_modulus_mpa: {self.youngs_modulus / 1e6:.4g}\n"
            f"youngs_modulus_psi: {self.youngs_modulus / PSI:.4g}\n"
            f"shear_modulus_mpa: {self.shear_modulus / 1e6:.4g}\n"
            f"c10_mpa: {self.c10 / 1e6:.4g}\n"
            f"c01_mpa: {self.c01 / 1e6:.4g}"
        )


def youngs_modulus_psi(shore_a):
    """Young's modulus from Shore A hardness, eq. (3) of the paper [psi].

    Parameters
    ----------
    shore_a : float or array_like
        Shore A hardness H_A [-].

    Returns
    -------
    float or ndarray
        E = 11.427 H_A - 0.445 H_A^2 + 0.0071 H_A^3 [psi].

    Notes
    -----
    Eq. (3) of the paper (its reference [46]); no range check here, see :func:`from_shore`.
    """
    h = shore_a
    return 11.427 * h - 0.445 * h**2 + 0.0071 * h**3


def from_shore(shore_a: float) -> Material:
    """Material constants of a polyurethane of Shore A hardness ``shore_a`` (eq. 1-4).

    Parameters
    ----------
    shore_a : float
        Shore A hardness [-], within :data:`SHORE_A_RANGE`.

    Returns
    -------
    Material
        E (eq. 3, converted from psi), G = E/3 (eq. 3), and C10, C01 from C10 + C01 = G/2
        (eq. 4) and C10 = 4 C01 (eq. 2): C01 = G/10, C10 = 2G/5.

    Raises
    ------
    ParamError
        If ``shore_a`` is not a finite number within :data:`SHORE_A_RANGE`.

    Notes
    -----
    For an incompressible Mooney-Rivlin solid (eq. 1) the small-strain shear modulus is
    2 (C10 + C01) (eq. 4) and E = 3G = 6 (C10 + C01), so these constants and E describe the same
    material at small strain. Shore A 89 gives E = 2497 psi = 17.22 MPa, C10 = 2.30 MPa,
    C01 = 0.57 MPa (Table 1).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> m = vf.panel.from_shore(89.0)
    >>> round(m.youngs_modulus / 1e6, 2), round(m.c10 / 1e6, 2)  # [MPa], Table 1
    (17.22, 2.3)
    """
    try:
        h = float(shore_a)
    except (TypeError, ValueError):
        raise ParamError(f"shore hardness {shore_a!r} is not a number") from None
    lo, hi = SHORE_A_RANGE
    if not math.isfinite(h) or not lo <= h <= hi:
        raise ParamError(
            f"shore hardness {shore_a!r} is outside {lo:g}-{hi:g} Shore A, "
            "where eq. (3) is a valid fit"
        )
    e = float(youngs_modulus_psi(h)) * PSI
    g = e / 3.0
    c01 = g / 10.0  # C10 + C01 = G/2 with C10 = 4 C01: 5 C01 = G/2
    return Material(shore_a=h, youngs_modulus=e, shear_modulus=g, c10=4.0 * c01, c01=c01)
