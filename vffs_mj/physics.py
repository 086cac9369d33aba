"""Eq. (9)-(10) of the paper, written once: the screen's matrices, its forcing and the panel force law.

In the coordinates of the paper, x1 (the main frame) and x2 = x1 - x3 (the relative displacement
of the frames, which stretches the panels), eq. (9) reads

    M q'' + C q' + K q + [0, Fk(x2)] = [m0 r w^2 sin(w t), 0],      q = (x1, x2),

    M = [[m1 + m2 + m3, -(m2 + m3/2)],      C = diag(c1x, c2x),     K = diag(k1x, k2x),
         [-(m2 + m3/2),   m2 + m3/2 ]],

the panels' mass m3 carried half by each frame, and eq. (10) is the dead-zone panel force

    Fk(x2) = k3 (x2 - e) for x2 > e,  0 for |x2| <= e,  k3 (x2 + e) for x2 < -e,

k3 the global stiffness of the panels that pull at a time (half of them: each side's panels pull
one way). On each region the system is linear with the stiffness K + |s| k3 [0 0; 0 1] and a
constant force [0, s k3 e] (s = +1 above e, -1 below -e, 0 in the dead zone). The reading of the
paper's garbled equations behind this is in docs/equations.md.

Every solver takes the matrices and the panel law from here (the exact periodic orbits,
Newmark-beta, the natural frequencies that bound the time steps, the rotor model's checks; the
standard gravity of every result in g). Two codes stay apart on purpose: the MJCF model keeps its
own structure (bodies, joints, tendons) and is checked against these matrices
(tests/test_model.py), and ``vffs_mj.marching.reference``, the scipy integration that the tests hold the
solvers to, is written from the paper directly so that it stays an independent check. The
equivalent linearization (eq. 11-19) writes its closed-form coefficients from the same masses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import Params, loaded_screen

__all__ = ["G", "Equations", "equations", "panel_force", "exciter_force", "natural_frequencies",
           "highest_natural_frequency"]

G = 9.80665
"""Standard gravity [m/s^2] (ISO 80000-3): accelerations are reported in g at the edges."""


def panel_force(x2, k3: float, e: float):
    """The panels' restoring force, eq. (10): k3 (x2 - e) above e, k3 (x2 + e) below -e, 0 between.

    Parameters
    ----------
    x2 : array_like
        Relative displacement of the frames [m].
    k3 : float
        Global panel stiffness [N/m] (half the panels pull at a time).
    e : float
        Slack length [m] (0: a linear spring k3 x2).

    Returns
    -------
    ndarray
        Fk(x2) [N].
    """
    x2 = np.asarray(x2, dtype=float)
    return k3 * (np.maximum(x2 - e, 0.0) + np.minimum(x2 + e, 0.0))


@dataclass(frozen=True, eq=False)
class Equations:
    """The data of eq. (9)-(10) for one screen.

    Build it with :func:`equations`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    M : ndarray (2, 2)
        Mass matrix in (x1, x2) [kg].
    C : ndarray (2, 2)
        Damping matrix diag(c1x, c2x) [N s/m].
    K : ndarray (2, 2)
        Stiffness matrix without the panels diag(k1x, k2x) [N/m].
    k3 : float
        Global panel stiffness [N/m]; 0 for a screen without panels.
    e : float
        Slack length [m].
    unbalance : float
        m0 r [kg m]: the exciter's force is unbalance w^2 sin(w t) on the main frame [N].

    Notes
    -----
    Eq. (9) in q = (x1, x2) reads M q'' + C q' + K q + [0, Fk(x2)] = [m0 r w^2 sin(w t), 0], with
    M = [[m1 + m2 + m3, -(m2 + m3/2)], [-(m2 + m3/2), m2 + m3/2]] and Fk the dead-zone force of
    eq. (10) (:func:`panel_force`).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    k3: float
    e: float
    unbalance: float

    @property
    def linear(self) -> bool:
        """No dead zone: no panels (k3 = 0) or no slack (e = 0, Fk = k3 x2)."""
        return self.k3 == 0.0 or self.e == 0.0

    def stiffness(self, region: int) -> np.ndarray:
        """K + ``|s|`` k3 [0 0; 0 1]: the stiffness on region s in {-1, 0, +1} [N/m] (s = 0 with e = 0
        is the linear screen Fk = k3 x2, whose stiffness includes k3)."""
        K = self.K.copy()
        K[1, 1] += self.k3 if (region != 0 or self.e == 0.0) else 0.0
        return K

    def region_force(self, region: int) -> np.ndarray:
        """The constant part of the panel force moved to the right-hand side on region s: [0, s k3 e] [N]."""
        return np.array([0.0, region * self.k3 * self.e])

    def panel_force(self, x2):
        """Eq. (10) for this screen: Fk(x2) [N]."""
        return panel_force(x2, self.k3, self.e)

    def forcing(self, omega, t):
        """The right-hand side of eq. (9), [m0 r w^2 sin(w t), 0] [N]; shape (2, ...) of t."""
        t = np.asarray(t, dtype=float)
        f1 = self.unbalance * np.asarray(omega, dtype=float) ** 2 * np.sin(omega * t)
        return np.stack([f1, np.zeros_like(f1)])

    def natural_frequencies(self, stretched: bool = False) -> np.ndarray:
        """Undamped natural frequencies [rad/s], lowest first: det(K_s - w^2 M) = 0 with the panels
        slack (K, ``stretched=False``) or one side's panels pulling (K + k3, ``stretched=True``)."""
        K = self.stiffness(1) if stretched else self.K
        w2 = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(self.M, K))))
        return np.sqrt(np.maximum(w2, 0.0))


def equations(params: Params) -> Equations:
    """Eq. (9)-(10) of ``params`` (SI units).

    Parameters
    ----------
    params : Params
        The screen and its panels.

    Returns
    -------
    Equations
        M, C, K, k3 (0 without panels), e and m0 r of the screen.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> eq = vf.equations(vf.Params.preset("paper"))
    >>> eq.M  # [[m1 + m2 + m3, -(m2 + m3/2)], [-(m2 + m3/2), m2 + m3/2]] [kg]
    array([[1265. , -329.5],
           [-329.5,  329.5]])
    """
    s, p = loaded_screen(params), params.panels  # the [load] in m3 and c1x
    m = s.floating_mass  # m2 + m3/2
    return Equations(M=np.array([[s.total_mass, -m], [-m, m]]), C=np.diag([s.c1x, s.c2x]),
                     K=np.diag([s.k1x, s.k2x]), k3=float(p.k3) if p.count else 0.0, e=float(p.slack),
                     unbalance=float(s.unbalance))


def exciter_force(params: Params, omega, t):
    """The exciter's force on the main frame, m0 r w^2 sin(w t) [N] (eq. 9)."""
    omega = np.asarray(omega, dtype=float)
    return params.screen.unbalance * omega * omega * np.sin(omega * np.asarray(t, dtype=float))


def natural_frequencies(params: Params) -> tuple[float, float]:
    """Undamped natural frequencies of eq. (9) without panels [rad/s], lowest first.

    Parameters
    ----------
    params : Params
        The screen; its panels are left out (the slack regime, Fk = 0).

    Returns
    -------
    tuple of float
        (w_1, w_2) [rad/s]: the roots of det(K - w^2 M) = 0 with K = diag(k1x, k2x).

    See Also
    --------
    vffs_mj.physics.Equations.natural_frequencies : With the panels of one side pulling as well.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> w1, w2 = vf.natural_frequencies(vf.Params.preset("paper"))
    """
    w = equations(params).natural_frequencies(stretched=False)
    return float(w[0]), float(w[1])


def highest_natural_frequency(params: Params, stretched: bool = True) -> float:
    """The highest natural frequency of the screen in its stiffest regime [rad/s].

    With the panels of one side stretched eq. (9) is linear with the stiffness K + k3 [0 0; 0 1];
    this is the square root of the larger eigenvalue of M^-1 (K + k3). It bounds the time step of
    the integrators: 115 rad/s on the paper's screen, 2029 rad/s with k3 = 1e9 N/m. With
    ``stretched=False``, the slack regime's (k3 left out): 106 rad/s.
    """
    return float(equations(params).natural_frequencies(stretched=stretched)[-1])
