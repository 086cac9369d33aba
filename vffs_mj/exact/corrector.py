"""The pseudo-arclength corrector of the continuation: the shooting function in scaled unknowns,
Newton's method on the arclength hyperplane, the tangent (see :mod:`vffs_mj.exact.continuation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParamError, SimulationError
from .periodic import PeriodicOrbit, PeriodMap

__all__ = ["ContinuationSettings", "CurvePoint", "ArclengthCurve", "region_signature"]


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control of the pseudo-arclength continuation (arclength in scaled unknowns).

    Parameters
    ----------
    ds0, ds_min, ds_max : float
        First, smallest and largest step. With the default scales a step of 1 is a change of
        the continued value by 1/15 of its range, or of an amplitude by its scale.
    max_angle : float
        Largest angle between successive tangents [rad].
    max_drift : float
        Largest distance of the corrected point from the predictor, as a fraction of the step.
    max_iter : int
        Corrector iterations before the step is halved.
    tol : float
        Corrector tolerance on the scaled Newton update (the error after that update is of its
        square).
    rel_residual : float
        Relative residual |P(y0) - y0| / |y0| (weights of PeriodMap.scale) required of every
        row; a row above it gets one more Newton step at its fixed value.
    max_points : int
        Most points on the curve.
    locate_tol : float
        Events are located to this fraction of the step that contains them.
    grazing_window : float
        A stability change at a smooth crossing closer than this (scaled arclength; 1e-3 is
        about 0.01 rad/s over 1-150 rad/s) to a grazing point is attributed to the grazing:
        past grazing the multipliers of a continuous piecewise-linear system grow like the
        square root of the distance, with a coefficient that grows with k3, so for a stiff
        panel they jump across the unit circle there.
    corner_steps : bool
        Where the corrector fails at the step floor, try longer steps across a corner of the
        curve before giving up (for piecewise-smooth maps such as the MuJoCo model's; the exact
        map does not need it).
    """

    ds0: float = 0.05
    ds_min: float = 1e-7
    ds_max: float = 0.25
    max_angle: float = 0.25
    max_drift: float = 0.25
    max_iter: int = 8
    tol: float = 1e-8
    rel_residual: float = 1e-11
    max_points: int = 3000
    locate_tol: float = 1e-7
    grazing_window: float = 1e-3
    corner_steps: bool = False



def region_signature(regions) -> tuple:
    """Cyclic sequence of regions of an orbit, independent of where the period starts."""
    seq = [r for k, r in enumerate(regions) if k == 0 or r != regions[k - 1]]
    if len(seq) > 1 and seq[0] == seq[-1]:
        seq = seq[:-1]
    if not seq:
        return ()
    rotations = [tuple(seq[i:] + seq[:i]) for i in range(len(seq))]
    return min(rotations)


@dataclass
class CurvePoint:
    z: np.ndarray  # scaled unknowns (y0 / S, lam / L)
    tangent: np.ndarray
    orbit: PeriodicOrbit
    signature: tuple
    det_minus: float  # det(Phi - I)
    det_plus: float  # det(Phi + I)
    det_sb: float  # symmetric runs: det(Phi_half - I); otherwise det(Phi - I)


class ArclengthCurve:
    """The shooting function in scaled unknowns for a family lam -> PeriodMap."""

    def __init__(self, make_map, S, L, settings: ContinuationSettings, symmetric: bool):
        self.symmetric = symmetric
        self.make_map = make_map
        self.S = np.asarray(S, dtype=float)
        self.L = float(L)
        self.settings = settings
        self._cache = (None, None)

    def pmap(self, lam: float) -> PeriodMap:
        if self._cache[0] != lam:
            self._cache = (lam, self.make_map(lam))
        return self._cache[1]

    def evaluate(self, z):
        """F(z) = (P(y0) - y0) / S, its Jacobian (4 x 5) and the monodromy."""
        S, L = self.S, self.L
        y, lam = z[:4] * S, z[4] * L
        pm = self.pmap(lam)
        yT, Phi = pm.shoot(y, self.symmetric)
        h = 1e-7 * max(abs(lam), L)
        yT2, _ = self.make_map(lam + h).shoot(y, self.symmetric)
        J = np.empty((4, 5))
        J[:, :4] = (Phi - np.eye(4)) * S[None, :] / S[:, None]
        J[:, 4] = (yT2 - yT) / h * L / S
        return (yT - y) / S, J, Phi, pm

    def correct(self, z_pred, t, ds=None):
        """Newton on F = 0, t . (z - z_pred) = 0. Returns (z, J, iterations) or None.

        A step that does not reduce the residual is halved (up to six times): near a grazing
        point of a stiff panel the map's derivative changes over a tiny distance and full
        Newton steps can cycle. The iterate may not wander further than max(4 ds, 0.1) from
        the predictor (scaled).
        """
        st = self.settings
        reach = 0.1 if ds is None else max(4 * ds, 0.1)

        def residual(z):
            F, J, _, _ = self.evaluate(z)
            G = np.concatenate([F, [t @ (z - z_pred)]])
            return G, J

        z = z_pred.copy()
        try:
            G, J = residual(z)
        except (SimulationError, ParamError):
            return None
        for it in range(1, st.max_iter + 1):
            try:
                dz = np.linalg.solve(np.vstack([J, t]), -G)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dz)):
                return None
            if np.linalg.norm(dz) <= st.tol:
                return z + dz, J, it
            size = np.linalg.norm(G)
            step = 1.0
            for _ in range(7):
                z_try = z + step * dz
                if np.linalg.norm(z_try - z_pred) <= reach:
                    try:
                        G_try, J_try = residual(z_try)
                    except (SimulationError, ParamError):
                        G_try = None
                    if G_try is not None and np.linalg.norm(G_try) < size:
                        break
                step *= 0.5
            else:
                return None
            z, G, J = z_try, G_try, J_try
        return None

    def tangent(self, J, previous):
        A = np.vstack([J, previous])
        t = np.linalg.solve(A, np.concatenate([np.zeros(4), [1.0]]))
        t /= np.linalg.norm(t)
        return t if t @ previous >= 0 else -t

    def point(self, z, J, previous_t) -> CurvePoint:
        lam = z[4] * self.L
        pm = self.pmap(lam)
        y0 = z[:4] * self.S
        orbit = pm.orbit(y0, converged=True)
        if orbit.residual > self.settings.rel_residual:
            # one more Newton step at fixed lam, so that the row is a fixed point to rounding
            G, DG = pm.shoot(y0, self.symmetric)
            y0 = y0 - np.linalg.solve(DG - np.eye(4), G - y0)
            orbit = pm.orbit(y0, converged=True)
            z = np.concatenate([y0 / self.S, [z[4]]])
        Phi, I = orbit.monodromy, np.eye(4)
        t = self.tangent(J, previous_t)
        det_minus = float(np.linalg.det(Phi - I))
        det_sb = float(np.linalg.det(orbit.half_monodromy - I)) if self.symmetric else det_minus
        return CurvePoint(z=z, tangent=t, orbit=orbit, signature=region_signature(orbit.regions),
                      det_minus=det_minus, det_plus=float(np.linalg.det(Phi + I)), det_sb=det_sb)


