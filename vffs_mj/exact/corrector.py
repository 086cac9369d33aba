"""The pseudo-arclength corrector of the continuation: the shooting function in scaled unknowns,
Newton's method on the arclength hyperplane, the tangent (see :mod:`vffs_mj.exact.continuation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError, SimulationError
from .kernel import OK, api, det, solve
from .periodic import PeriodicOrbit, PeriodMap
from .piecewise import DeadZoneSystem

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





def _norm(v) -> float:
    """The 2-norm of a small vector (np.linalg.norm without its overhead)."""
    return math.sqrt(float(v @ v))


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

    def __init__(self, make_map, S, L, settings: ContinuationSettings, symmetric: bool,
                 exact: DeadZoneSystem | None = None):
        self.symmetric = symmetric
        self.make_map = make_map
        self.S = np.asarray(S, dtype=float)
        n = len(self.S)  # the states: 4 for the paper's screen, 12 for the planar one
        self._I = np.eye(n)
        self._E = np.zeros(n + 1)
        self._E[n] = 1.0
        self.L = float(L)
        self.settings = settings
        # ``exact``: lam is the frequency of this system's exact period map; the map at lam + h then
        # comes from the same compiled call, and so does the whole residual once every region is known
        self.frequency = exact is not None
        self._exact = exact
        self._cache = (None, None)

    def _fused(self):
        """The system arguments of the compiled residual (:func:`~vffs_mj.exact.kernel.arclength_residual`),
        or None when it does not apply."""
        c = self._exact
        if c is None or not c.complete:
            return None
        return (self.symmetric, c.lam, c.V, c.Vinv, c.static, c.ready, c.Hx, c.Hv, c.e, c.axis, c.Kr, c.M, c.C,
                c.forcing, c.shortest)

    def pmap(self, lam: float) -> PeriodMap:
        if self._cache[0] != lam:
            self._cache = (lam, self.make_map(lam))
        return self._cache[1]

    def evaluate(self, z):
        """F(z) = (P(y0) - y0) / S, its Jacobian (n x n+1) and the monodromy."""
        S, L = self.S, self.L
        y, lam = z[:-1] * S, z[-1] * L
        pm = self.pmap(lam)
        h = 1e-7 * max(abs(lam), L)
        if self.frequency:
            yT, Phi, yT2 = pm.shoot_pair(y, h, self.symmetric)
        else:
            yT, Phi = pm.shoot(y, self.symmetric)
            yT2, _ = self.make_map(lam + h).shoot(y, self.symmetric)
        F, J = api.jacobian(yT, Phi, yT2, y, S, h, L)
        return F, J, Phi, pm

    def correct(self, z_pred, t, ds=None):
        """Newton on F = 0, t . (z - z_pred) = 0. Returns (z, J, iterations) or None.

        A step that does not reduce the residual is halved (up to six times): near a grazing
        point of a stiff panel the map's derivative changes over a tiny distance and full
        Newton steps can cycle. The iterate may not wander further than max(4 ds, 0.1) from
        the predictor (scaled).
        """
        st = self.settings
        reach = 0.1 if ds is None else max(4 * ds, 0.1)
        fused = self._fused()
        if fused is not None:
            def residual(z):
                status, G, J = api.arclength_residual(z, t, z_pred, self.S, self.L, *fused)
                if status != OK:
                    raise SimulationError(f"the period map failed (status {status})")
                return G, J
        else:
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
            dz, ok = api.corrector_step(J, t, G)
            if not ok:
                return None
            if _norm(dz) <= st.tol:
                return z + dz, J, it
            size = _norm(G)
            step = 1.0
            for _ in range(7):
                z_try = z + step * dz
                if _norm(z_try - z_pred) <= reach:
                    try:
                        G_try, J_try = residual(z_try)
                    except (SimulationError, ParamError):
                        G_try = None
                    if G_try is not None and _norm(G_try) < size:
                        break
                step *= 0.5
            else:
                return None
            z, G, J = z_try, G_try, J_try
        return None

    def tangent(self, J, previous):
        t = solve(api.bordered(J, previous), self._E)
        t /= _norm(t)
        return t if t @ previous >= 0 else -t

    def point(self, z, J, previous_t) -> CurvePoint:
        lam = z[-1] * self.L
        pm = self.pmap(lam)
        y0 = z[:-1] * self.S
        orbit = pm.orbit(y0, converged=True)
        if orbit.residual > self.settings.rel_residual:
            # one more Newton step at fixed lam, so that the row is a fixed point to rounding
            G, DG = pm.shoot(y0, self.symmetric)
            y0 = y0 - solve(DG - self._I, G - y0)
            orbit = pm.orbit(y0, converged=True)
            z = np.concatenate([y0 / self.S, [z[-1]]])
        Phi = orbit.monodromy
        t = self.tangent(J, previous_t)
        I = self._I
        det_minus = det(Phi - I)
        det_sb = det(orbit.half_monodromy - I) if self.symmetric else det_minus
        return CurvePoint(z=z, tangent=t, orbit=orbit, signature=region_signature(orbit.regions),
                          det_minus=det_minus, det_plus=det(Phi + I), det_sb=det_sb)


