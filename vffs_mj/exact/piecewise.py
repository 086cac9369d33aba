"""A linear mechanical system with dead-zone springs, its regions and its period map.

    M q'' + C q' + K q + sum_p h_p Fk_p(h_p . q) = f w^2 sin(w t),

q the m coordinates, h_p (m,) the row that gives panel p's stretch h_p . q, and Fk_p the dead-zone
force of eq. (10) with the panel's own stiffness k_p and slack e_p. The paper's screen is m = 2,
one panel group, h = (0, 1) (:class:`vffs_mj.exact.periodic.ScreenSystem`); a model with several
panels along a deck is the same with more coordinates and one row per panel
(:class:`vffs_mj.planar.exact.PlanarSystem`). A dead zone may pull with a different stiffness on
its two sides, k_p^+ beyond +e_p and k_p^- beyond -e_p (a single panel pulls on one side only:
k_p^- = 0); the law is then Fk_p = k_p^+ (x - e_p) for x > e_p, k_p^- (x + e_p) for x < -e_p.

On a region, the set of the panels' states s_p in {-1, 0, +1}, the system is linear:

    M q'' + C q' + K_r q = f w^2 sin(w t) + sum_p s_p k_p e_p h_p,   K_r = K + sum_{s_p != 0} k_p h_p h_p^T,

with the state matrix A_r = [[0, I], [-M^-1 K_r, -M^-1 C]], diagonalised once when the region is
first met (its modes do not depend on w). :class:`PeriodMapCore` adds, at one frequency, the
particular solution of each region and calls the compiled flow of :mod:`vffs_mj.exact.kernel`.
A panel with zero slack is a linear spring and goes into K; one with zero stiffness is left out.
"""

from __future__ import annotations

import copy

import math

import numpy as np

from ..errors import ParamError, SimulationError
from . import kernel

__all__ = ["DeadZoneSystem", "PeriodMapCore", "MAX_PANELS"]

_HARMONICS = np.array([1.0, 2.0, 3.0])

MAX_PANELS = 8
"""The regions are kept in arrays of 3^P entries; beyond eight panels that is too much memory."""

_EIG_CACHE: dict = {}  # state matrix bytes -> (eigenvalues, eigenvectors, inverse); a few entries
_MODAL: dict = {}  # everything of a system but its slacks (see DeadZoneSystem), for eager systems


def _eig(A: np.ndarray, name: str):
    key = A.tobytes()
    if key in _EIG_CACHE:
        return _EIG_CACHE[key]
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > 1e10:
        raise ParamError(
            f"{name} is (nearly) defective (eigenvector condition {cond:.1e}): critically damped "
            "modes are not supported"
        )
    Vinv = np.linalg.inv(V)
    if len(_EIG_CACHE) >= 64:
        _EIG_CACHE.pop(next(iter(_EIG_CACHE)))
    _EIG_CACHE[key] = (lam, V, Vinv)
    return lam, V, Vinv


class DeadZoneSystem:
    """Matrices and regions of a linear system with dead-zone springs, independent of w.

    Parameters
    ----------
    M, C, K : array_like (m, m)
        Mass [kg], damping [N s/m] and stiffness without the panels [N/m].
    forcing : array_like (m,)
        f: the excitation is f w^2 sin(w t) [kg m, so that f w^2 is in N].
    rows : array_like (P, m)
        Each panel's stretch h_p . q [m per unit of q].
    stiffness, slack : array_like (P,)
        k_p [N/m] and e_p [m] of each panel.
    stiffness_below : array_like (P,), optional
        k_p^- [N/m], the stiffness beyond -e_p; default ``stiffness`` (a symmetric dead zone).
    constant : array_like (m,), optional
        A constant force on q in every region (gravity) [N]; it joins each region's static offset.
    names : callable, optional
        ``names(code)`` gives a region's name for an error message.
    eager : bool
        Compute every region now (and so raise for a defective one now); otherwise each region is
        computed when an orbit first enters it.
    """

    def __init__(self, M, C, K, forcing, rows=(), stiffness=(), slack=(), names=None, eager=False,
                 stiffness_below=None, constant=None):
        self.M = np.array(M, dtype=float)
        self.C = np.array(C, dtype=float)
        K = np.array(K, dtype=float)
        m = self.M.shape[0]
        self.forcing = np.array(forcing, dtype=float)
        rows = np.array(rows, dtype=float).reshape(-1, m)
        stiffness = np.broadcast_to(np.asarray(stiffness, dtype=float), (len(rows),))
        slack = np.broadcast_to(np.asarray(slack, dtype=float), (len(rows),))
        below = stiffness if stiffness_below is None else np.broadcast_to(
            np.asarray(stiffness_below, dtype=float), (len(rows),))
        self._names = names or (lambda code: f"region {code}")
        keep = ((stiffness != 0.0) | (below != 0.0)) & (slack != 0.0)
        bilinear = (slack == 0.0) & (stiffness != below)
        if np.any(bilinear):
            raise ParamError(f"dead zone {int(np.argmax(bilinear))} has no slack and different stiffnesses on its two "
                             "sides (a bilinear spring): give it a slack > 0")
        self.e = np.array(slack[keep])
        self.constant = np.zeros(m) if constant is None else np.array(constant, dtype=float)
        # everything but the slacks: the same for every slack (a design map's row shares it)
        key = (self.M.tobytes(), self.C.tobytes(), K.tobytes(), rows.tobytes(), stiffness.tobytes(), below.tobytes(),
               keep.tobytes())
        modal = _MODAL.get(key) if eager else None
        if modal is None:
            modal = self._modal(K, rows, stiffness, below, slack, keep, eager)
            if eager:
                if len(_MODAL) >= 256:
                    _MODAL.pop(next(iter(_MODAL)))
                _MODAL[key] = modal
        self.__dict__.update(modal)
        self.static = np.zeros((3 ** self.P, self.n))
        if eager:
            # the static offsets of every region at once (they scale with the slacks)
            F = self.force_of(slice(None)) + self.constant  # every region
            try:
                self.static[:, :m] = np.linalg.solve(self.Kr, F[:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                raise ParamError(f"{self._names(0)} has a singular stiffness: its static offset is "
                                 "undefined") from None
        else:
            self.ready = np.zeros(3 ** self.P, dtype=np.bool_)
            self.complete = False

    def _modal(self, K, rows, stiffness, below, slack, keep, eager) -> dict:
        """The slack-independent data: panel rows, the kernel's rows and every region's modes (eager)."""
        m = self.M.shape[0]
        for h, k, e in zip(rows, stiffness, slack):
            if k != 0.0 and e == 0.0:  # no dead zone: a linear spring
                K = K + k * np.outer(h, h)
        P = int(np.count_nonzero(keep))
        if P > MAX_PANELS:
            raise ParamError(f"{P} panels with a dead zone: at most {MAX_PANELS} are supported")
        n, R = 2 * m, 3 ** P
        d = dict(K=K, m=m, n=n, P=P, rows=np.array(rows[keep]).reshape(P, m), k=np.array(stiffness[keep]),
                 k_below=np.array(below[keep]))
        d["symmetric"] = bool(np.all(d["k"] == d["k_below"]))
        d["Minv"] = Minv = np.linalg.inv(self.M)
        d["trace_A"] = float(-np.trace(Minv @ self.C))
        # the kernel's view: the stretch and its rate as rows on the state y = (q, q')
        Hx, Hv = np.zeros((P, n)), np.zeros((P, n))
        Hx[:, :m] = d["rows"]
        Hv[:, m:] = d["rows"]
        unit = (np.count_nonzero(d["rows"], axis=1) == 1) & np.any(d["rows"] == 1.0, axis=1)
        d.update(Hx=Hx, Hv=Hv, axis=np.where(unit, np.argmax(d["rows"] == 1.0, axis=1), -1).astype(np.int64))
        codes = np.arange(R)[:, None] // 3 ** np.arange(P)[None, :]
        d["signs"] = (codes % 3 - 1).astype(float)  # (R, P): the panels' states s_p of every region
        d.update(lam=np.zeros((R, n), dtype=complex), V=np.zeros((R, n, n), dtype=complex),
                 Vinv=np.zeros((R, n, n), dtype=complex), shortest=np.ones(R), Kr=np.zeros((R, m, m)),
                 ready=np.zeros(R, dtype=np.bool_), complete=False)
        self.__dict__.update(d)
        if eager:
            for code in range(R):
                self._modes(code)
            d["ready"][:] = True
            d["complete"] = True
        return d

    def with_slack(self, slack) -> "DeadZoneSystem | None":
        """The same system with the dead zones' slacks ``slack`` (one per kept zone, all > 0): a copy
        sharing every slack-independent array (the regions' modes), its static offsets solved again.
        None where that does not hold (a lazy system, a zone count or a zero slack that changes which
        zones are kept): build the system anew then."""
        slack = np.asarray(slack, dtype=float).reshape(-1)
        if not self.complete or slack.shape != self.e.shape or np.any(slack == 0.0):
            return None
        parts = self.__dict__.get("_static_parts")
        if parts is None:  # static = Kr^-1 (g + sum_p e_p s_p k_p h_p): its parts, once per system
            per_zone = (self.signs * self.side_stiffness(slice(None)))[:, :, None] * self.rows[None, :, :]  # (R, P, m)
            S_g = np.linalg.solve(self.Kr, self.constant[None, :, None].repeat(len(self.Kr), 0))[:, :, 0]
            S_z = np.linalg.solve(self.Kr[:, None], per_zone[..., None])[..., 0]  # (R, P, m)
            parts = self.__dict__["_static_parts"] = (S_g, S_z)
        new = copy.copy(self)
        new.e = slack.copy()
        new.static = np.zeros_like(self.static)
        new.static[:, :new.m] = parts[0] + np.einsum("p,rpm->rm", new.e, parts[1])
        return new

    def states(self, code: int) -> tuple[int, ...]:
        """The panels' states s_p in {-1, 0, +1} of region ``code``."""
        return tuple(int(v) for v in self.signs[code])

    def stiffness_of(self, code: int) -> np.ndarray:
        """K_r [N/m]."""
        K = self.K.copy()
        for h, k, kb, s in zip(self.rows, self.k, self.k_below, self.states(code)):
            if s != 0:
                K = K + (k if s > 0 else kb) * np.outer(h, h)
        return K

    def side_stiffness(self, code) -> np.ndarray:
        """Each panel's pulling stiffness in region ``code`` (or several: a slice): k_p^+, k_p^- or 0 [N/m]."""
        s = self.signs[code]
        return np.where(s > 0, self.k, np.where(s < 0, self.k_below, 0.0))

    def force_of(self, code) -> np.ndarray:
        """The constant force of region ``code`` (or of several: a slice), sum_p s_p k_p e_p h_p [N]
        (k_p the side's stiffness)."""
        return (self.signs[code] * self.side_stiffness(code) * self.e) @ self.rows

    def state_matrix(self, K: np.ndarray) -> np.ndarray:
        """A = [[0, I], [-M^-1 K, -M^-1 C]] for the stiffness K [1/s, 1/s^2]."""
        m = self.m
        A = np.zeros((self.n, self.n))
        A[:m, m:] = np.eye(m)
        A[m:, :m] = -self.Minv @ K
        A[m:, m:] = -self.Minv @ self.C
        return A

    def _modes(self, code: int) -> None:
        K = self.stiffness_of(code)
        lam, V, Vinv = _eig(self.state_matrix(K), self._names(code))
        self.lam[code], self.V[code], self.Vinv[code] = lam, V, Vinv
        self.shortest[code] = 2 * np.pi / float(np.max(np.abs(lam)))
        self.Kr[code] = K

    def fill(self, code: int) -> None:
        """Compute region ``code``'s modes and constant offset (once)."""
        if self.ready[code]:
            return
        self._modes(code)
        try:
            self.static[code, : self.m] = np.linalg.solve(self.Kr[code], self.force_of(code) + self.constant)
        except np.linalg.LinAlgError:
            raise ParamError(f"{self._names(code)} has a singular stiffness: its static offset is undefined") from None
        self.ready[code] = True
        self.complete = bool(self.ready.all())


class PeriodMapCore:
    """The period map of a :class:`DeadZoneSystem` at one frequency (the compiled flow).

    Parameters
    ----------
    system : DeadZoneSystem
    omega : float
        Excitation frequency w [rad/s], finite and > 0 (checked by the caller).
    """

    def __init__(self, system: DeadZoneSystem, omega: float):
        self.system = system
        self.omega = omega
        self.T = 2 * math.pi / omega
        self.Y, self.step = kernel.api.map_data(system.Kr, system.M, system.C, system.forcing, omega, system.shortest)
        # the regions whose particular solution this map holds (all of them: the system's own flags,
        # which then never change)
        self.ready = system.ready if system.complete else system.ready.copy()

    def _add(self, code: int) -> None:
        sys_ = self.system
        sys_.fill(code)
        Y, step = kernel.api.map_data(sys_.Kr[code:code + 1], sys_.M, sys_.C, sys_.forcing, self.omega,
                                  sys_.shortest[code:code + 1])
        self.Y[code], self.step[code] = Y[0], step[0]
        self.ready[code] = True
        if self.ready is not sys_.ready and self.ready.all():
            sys_.complete = bool(sys_.ready.all())

    def _check(self, status: int, y0) -> None:
        if status == kernel.NOT_FINITE:
            raise SimulationError(f"non-finite state {y0} at w = {self.omega:.6g} rad/s")
        if status == kernel.TOO_MANY_SWITCHES:
            raise SimulationError(f"more than {kernel.MAX_SEGMENTS} switches in one period at w = "
                                  f"{self.omega:.6g} rad/s")

    def run(self, y0, t_start: float, t_end: float, record: bool):
        """The compiled flow from y(t_start) = y0 to t_end: (y, Phi, segments or None).

        ``segments`` is (regions, t0, t1, c) arrays, one entry per segment.
        """
        s = self.system
        y0 = np.asarray(y0, dtype=float)
        while True:
            if record:
                status, code, y, Phi, r, t0, t1, c, count = kernel.api.flow(
                    y0, t_start, t_end, self.omega, s.lam, s.V, s.Vinv, s.static, self.Y, self.step, self.ready,
                    s.Hx, s.Hv, s.e, s.axis, True)
            else:
                status, code, y, Phi = kernel.api.shoot(
                    y0, t_start, t_end, self.omega, s.lam, s.V, s.Vinv, s.static, self.Y, self.step, self.ready,
                    s.Hx, s.Hv, s.e, s.axis)
            if status != kernel.NEEDS_REGION:
                break
            self._add(code)
        self._check(status, y0)
        if status != kernel.OK:
            raise SimulationError(f"the period map failed at w = {self.omega:.6g} rad/s (status {status})")
        return y, Phi, ((r[:count], t0[:count], t1[:count], c[:count]) if record else None)

    def shoot_pair(self, y0, h: float, half: bool):
        """The (half-)period map and its Jacobian at w, and the map at w + h, from y0: (y, Phi, y_h)."""
        s = self.system
        y0 = np.asarray(y0, dtype=float)
        if not self.ready.all():  # a region not met yet: the two maps one at a time
            y, Phi, _ = self.run(y0, 0.0, 0.5 * self.T if half else self.T, False)
            other = PeriodMapCore(s, self.omega + h)
            return y, Phi, other.run(y0, 0.0, 0.5 * other.T if half else other.T, False)[0]
        status, code, y, Phi, y2 = kernel.api.shoot_pair(y0, half, self.omega, h, s.lam, s.V, s.Vinv, s.static, self.Y,
                                                     self.step, self.ready, s.Hx, s.Hv, s.e, s.axis, s.Kr, s.M, s.C,
                                                     s.forcing, s.shortest)
        self._check(status, y0)
        return y, Phi, y2

    def orbit(self, y0, ks=_HARMONICS):
        """One period from y0 in two halves: (y_half, Phi_half, yT, Phi_second, segments, hi, lo, coef),
        ``hi``/``lo`` the extremes of every coordinate and ``coef`` the Fourier coefficients at ``ks``."""
        s = self.system
        y0 = np.asarray(y0, dtype=float)
        while True:
            (status, code, yh, Ph, yT, P2, r, t0, t1, c, count, hi, lo, coef) = kernel.api.orbit_data(
                y0, 0.5 * self.T, self.T, self.omega, s.lam, s.V, s.Vinv, s.static, self.Y, self.step,
                self.ready, s.Hx, s.Hv, s.e, s.axis, ks)
            if status != kernel.NEEDS_REGION:
                break
            self._add(code)
        self._check(status, y0)
        return yh, Ph, yT, P2, (r, t0, t1, c), hi, lo, coef

    def measures(self, segments, ks=_HARMONICS):
        """Extremes (hi, lo) of every coordinate and their Fourier coefficients at ``ks``."""
        r, t0, t1, c = segments
        s = self.system
        return kernel.api.orbit_measures(r, t0, t1, c, len(r), self.omega, self.T, s.lam, s.V, s.static, self.Y,
                                     self.step, np.asarray(ks, dtype=float))
