"""Exact periodic responses of eq. (9)-(10) by shooting on the closed-form, piecewise-linear period map.

Mathematics
-----------
Eq. (9)-(10) with the state y = (x1, x2, v1, v2), q = (x1, x2) and

    M = [[Mt, -m], [-m, m]],   C = diag(c1x, c2x),   K = diag(k1x, k2x),
    Mt = m1 + m2 + m3,  m = m2 + m3/2,  F0 = m0 r w^2,

reads M q'' + C q' + K q + [0, Fk(x2)] = [F0 sin(w t), 0], with the dead-zone panel force
Fk = k3 (x2 - e) for x2 > e, k3 (x2 + e) for x2 < -e and 0 for |x2| <= e (eq. 10). In each
region s in {-1, 0, +1} (x2 < -e, |x2| <= e, x2 > e) the system is linear,

    M q'' + C q' + K_s q = [F0 sin(w t), s k3 e],     K_s = diag(k1x, k2x + |s| k3),

i.e. y' = A_s y + b_s(t) with A_s = [[0, I], [-M^-1 K_s, -M^-1 C]]. Its solution from
(t0, y(t0)) is

    y(t) = y_p(t) + V_s exp(Lambda_s (t - t0)) V_s^-1 (y(t0) - y_p(t0)),                  (P1)

with A_s = V_s Lambda_s V_s^-1 (eigendecomposition, complex) and the particular solution

    y_p(t) = Im(Y_s exp(i w t)) + (q_s, 0),
    Y_s = (X_s, i w X_s),   X_s = (K_s - w^2 M + i w C)^-1 [F0, 0],   q_s = K_s^-1 [0, s k3 e].

A switch happens where x2(t) - s' e changes sign (s' = +-1); it is located on (P1) to machine
precision: every segment is sampled on a step no longer than 1/12 of the shortest period of the
region's modes and of the excitation, intervals where x2 -+ e changes sign are refined by a
safeguarded Newton iteration, and so are local extremes of x2 (sign changes of v2) that come
close to the threshold, so that a short excursion that begins and ends between two samples
(near grazing) is not missed.

Monodromy. Fk is continuous, so at a switch both the state and the vector field are continuous:
the saltation matrix I + (f+ - f-) n^T / (n^T f-) is the identity. The derivative of the period
map P(y0) = y(T), T = 2 pi / w, is therefore the product of the regions' transition matrices,

    Phi = exp(A_{s_n} tau_n) ... exp(A_{s_1} tau_1),   exp(A_s tau) = V_s exp(Lambda_s tau) V_s^-1,

tau_k the durations of the segments. All A_s have the same trace, -trace(M^-1 C), so
det Phi = exp(trace(A) T) (Liouville). The Floquet multipliers are the eigenvalues of Phi; the
orbit is asymptotically stable when all have modulus below one.

Shooting. The T-periodic orbit through y0 at exciter phase 0 solves P(y0) = y0; Newton's
iteration (Phi - I) dy = y0 - P(y0) converges quadratically because Phi is exact.

Harmonics. On each segment x(t) is a sum of exponentials (P1), so the Fourier coefficients
X_k = (1/T) int_0^T x(t) exp(-i k w t) dt are integrated in closed form. Writing the k-th
harmonic as B_k sin(k w t - beta_k): B_k = 2 |X_k| and beta_k = -arg(i X_k). The exact amplitude
B (half the peak-to-peak) comes from the extremes of x(t), the zeros of v(t) located on (P1).

Symmetry. The equations are invariant under y -> -y, t -> t + T/2; a symmetric orbit satisfies
y(T/2) = -y(0). ``PeriodicOrbit.asymmetry`` measures how far an orbit is from it.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError, SimulationError
from ..params import Params
from ..physics import G, equations
from ..protocol import Result

__all__ = [
    "ORBIT_COLUMNS",
    "STABILITY_MARGIN",
    "ScreenSystem",
    "PeriodMap",
    "PeriodicOrbit",
    "OrbitTimeSeries",
    "periodic_orbit",
    "orbit_from_state",
    "orbit_time_series",
    "newton",
]

STABILITY_MARGIN = 1e-9
"""An orbit is flagged stable only when every multiplier has modulus below 1 - STABILITY_MARGIN:
the multipliers carry a rounding error of about 1e-12, so a point flagged stable is stable."""

_SAMPLES_PER_PERIOD = 12
_CHUNK = 48
_MAX_SEGMENTS = 10000
_EIG_CACHE: dict = {}  # state matrix bytes -> (eigenvalues, eigenvectors, inverse); a few entries


@dataclass(frozen=True, eq=False)
class _Region:
    """One linear region s of eq. (9)-(10): its modes and constant-force offset."""

    s: int
    K: np.ndarray  # 2 x 2 stiffness K_s [N/m]
    lam: np.ndarray  # (4,) eigenvalues of A_s [1/s]
    V: np.ndarray  # (4, 4) eigenvectors
    Vinv: np.ndarray
    static: np.ndarray  # (4,) constant part of the particular solution (q_s, 0) [m]
    shortest_period: float  # 2 pi / max |lambda| [s]
    lam_list: tuple  # eigenvalues as Python complex numbers (scalar evaluations)


class ScreenSystem:
    """Matrices and regions of eq. (9)-(10) for one parameter set, independent of w.

    Parameters
    ----------
    params : Params
        Screen and panels. The panels act only with ``panels.count > 0``; with k3 = 0, or with
        e = 0 (then Fk = k3 x2 is linear), the system has one region.

    Attributes
    ----------
    M, C, K : ndarray (2, 2)
        Mass [kg], damping [N s/m] and stiffness without panels [N/m] of eq. (9).
    k3, e : float
        Global panel stiffness [N/m] and slack [m].
    unbalance : float
        m0 r [kg m]; the exciter force is unbalance w^2 sin(w t) [N].
    trace_A : float
        trace(A_s) = -trace(M^-1 C) [1/s], the same in every region.
    """

    def __init__(self, params: Params):
        eq = equations(params)
        self.params = params
        self.equations = eq
        self.M, self.C, self.K = eq.M, eq.C, eq.K
        self.k3, self.e, self.unbalance = eq.k3, eq.e, eq.unbalance
        self.Minv = np.linalg.inv(self.M)
        self.trace_A = float(-np.trace(self.Minv @ self.C))
        self.linear = eq.linear
        # e = 0: Fk = k3 x2 everywhere, one region whose stiffness includes k3
        self.regions = {r: self._region(r, eq.stiffness(r), eq.region_force(r))
                        for r in ((0,) if self.linear else (-1, 0, 1))}

    def _region(self, s: int, K: np.ndarray, force: np.ndarray) -> _Region:
        A = self.state_matrix(K)
        key = A.tobytes()
        if key in _EIG_CACHE:
            lam, V, Vinv = _EIG_CACHE[key]
        else:
            lam, V = np.linalg.eig(A)
            cond = np.linalg.cond(V)
            if not np.isfinite(cond) or cond > 1e10:
                raise ParamError(
                    f"region {s:+d} of eq. (9) is (nearly) defective (eigenvector condition "
                    f"{cond:.1e}): critically damped modes are not supported"
                )
            Vinv = np.linalg.inv(V)
            if len(_EIG_CACHE) >= 64:
                _EIG_CACHE.pop(next(iter(_EIG_CACHE)))
            _EIG_CACHE[key] = (lam, V, Vinv)
        try:
            qs = np.linalg.solve(K, force)
        except np.linalg.LinAlgError:
            raise ParamError("screen.k1x = 0: the static offset of the panel force is undefined") from None
        static = np.concatenate([qs, np.zeros(2)])
        shortest = 2 * np.pi / float(np.max(np.abs(lam)))
        return _Region(s=s, K=K, lam=lam, V=V, Vinv=Vinv, static=static,
                       shortest_period=shortest, lam_list=tuple(complex(v) for v in lam))

    def state_matrix(self, K: np.ndarray) -> np.ndarray:
        """A = [[0, I], [-M^-1 K, -M^-1 C]] for the stiffness K [1/s, 1/s^2]."""
        A = np.zeros((4, 4))
        A[0:2, 2:4] = np.eye(2)
        A[2:4, 0:2] = -self.Minv @ K
        A[2:4, 2:4] = -self.Minv @ self.C
        return A

    def region_of(self, x2: float, v2: float = 0.0) -> int:
        """Region of the relative displacement x2 [m] (on a boundary: the one v2 moves into)."""
        if self.linear:
            return 0
        e = self.e
        if x2 > e or (x2 == e and v2 > 0):
            return 1
        if x2 < -e or (x2 == -e and v2 < 0):
            return -1
        return 0

    def panel_force(self, x2):
        """Eq. (10): Fk(x2) [N]."""
        return self.equations.panel_force(x2)


@dataclass(frozen=True, eq=False)
class _Segment:
    """A piece of trajectory in one region: y(t) from (P1) for t0 <= t <= t1."""

    s: int
    t0: float
    t1: float
    c: np.ndarray  # V^-1 (y(t0) - y_p(t0)), complex (4,)


class PeriodMap:
    """The period map y(0) -> y(T) of eq. (9)-(10) at one frequency, in closed form.

    Parameters
    ----------
    system : ScreenSystem
    omega : float
        Excitation frequency w [rad/s].
    """

    def __init__(self, system: ScreenSystem, omega: float):
        omega = float(omega)
        if not math.isfinite(omega) or omega <= 0:
            raise ParamError(f"omega = {omega!r}: must be a finite number > 0 [rad/s]")
        self.system = system
        self.omega = omega
        self.T = 2 * math.pi / omega
        F0 = system.unbalance * omega * omega
        self.Y = {}
        self.step = {}
        for s, reg in system.regions.items():
            Z = reg.K - omega * omega * system.M + 1j * omega * system.C
            # Z^-1 [F0, 0] by Cramer's rule (2 x 2)
            det = Z[0, 0] * Z[1, 1] - Z[0, 1] * Z[1, 0]
            X1, X2 = F0 * Z[1, 1] / det, -F0 * Z[1, 0] / det
            self.Y[s] = np.array([X1, X2, 1j * omega * X1, 1j * omega * X2])
            self.step[s] = min(self.T, reg.shortest_period) / _SAMPLES_PER_PERIOD

    # --- closed form (P1) ------------------------------------------------------------------
    def particular(self, s: int, t: float) -> np.ndarray:
        """y_p(t) of region s [m, m/s]."""
        return (self.Y[s] * cmath.exp(1j * self.omega * t)).imag + self.system.regions[s].static

    def _start(self, s: int, t0: float, y0: np.ndarray) -> np.ndarray:
        reg = self.system.regions[s]
        return reg.Vinv @ (y0 - self.particular(s, t0))

    def _state(self, seg: _Segment, t: float) -> np.ndarray:
        reg = self.system.regions[seg.s]
        E = np.exp(reg.lam * (t - seg.t0))
        return self.particular(seg.s, t) + (reg.V @ (E * seg.c)).real

    def _scalar(self, s: int, t0: float, c: np.ndarray, row: int):
        """Closed-form evaluator of (x, v, a) of DOF ``row`` (0: x1, 1: x2) at t0 + tau."""
        reg = self.system.regions[s]
        w = self.omega
        ph = cmath.exp(1j * w * t0)
        Yx, Yv = complex(self.Y[s][row]) * ph, complex(self.Y[s][row + 2]) * ph
        offset = float(reg.static[row])
        d = [complex(z) for z in reg.V[row] * c]
        f = [complex(z) for z in reg.V[row + 2] * c]
        lam = reg.lam_list
        iw = 1j * w

        def fun(tau: float):
            eh = cmath.exp(iw * tau)
            x = (Yx * eh).imag + offset
            v = (Yv * eh).imag
            a = (iw * Yv * eh).imag
            for lj, dj, fj in zip(lam, d, f):
                el = cmath.exp(lj * tau)
                x += (dj * el).real
                fe = fj * el
                v += fe.real
                a += (lj * fe).real
            return x, v, a

        return fun

    def _samples(self, s: int, t0: float, c: np.ndarray, tau: np.ndarray, row: int):
        """x and v of DOF ``row`` at t0 + tau (vectorised closed form)."""
        reg = self.system.regions[s]
        w = self.omega
        eh = np.exp(1j * w * (t0 + tau))
        E = np.exp(np.outer(tau, reg.lam))
        x = (self.Y[s][row] * eh).imag + reg.static[row] + (E @ (reg.V[row] * c)).real
        v = (self.Y[s][row + 2] * eh).imag + (E @ (reg.V[row + 2] * c)).real
        return x, v

    # --- switching ---------------------------------------------------------------------------
    def _exit(self, s: int, t0: float, c: np.ndarray, fresh: bool, t_end: float):
        """First time in (t0, t_end) at which the trajectory leaves region s, and the next region.

        Returns (t_exit, s_next), or (t_end, None) when it stays in s until t_end.
        Each exit function g (g > 0 outside the region) is sampled; an interval is a candidate
        when g changes sign over it or when g has a local maximum inside it (g' from + to -)
        that could reach zero. ``fresh``: t0 is a switching instant, where g(t0) = 0 and g < 0
        just after, so a first interval with g > 0 at its end holds a minimum first.
        """
        system = self.system
        if system.linear:
            return t_end, None
        e = system.e
        if s == 0:
            exits = ((1.0, -e, 1), (-1.0, -e, -1))  # g = sign * x2 + const, next region
        elif s == 1:
            exits = ((-1.0, e, 0),)
        else:
            exits = ((1.0, e, 0),)
        remaining = t_end - t0
        n_total = max(1, math.ceil(remaining / self.step[s]))
        h = remaining / n_total
        start = 0
        while start < n_total:
            stop = min(n_total, start + _CHUNK)
            k = np.arange(start, stop + 1, dtype=float)
            tau = k * h
            if stop == n_total:
                tau[-1] = remaining
            x2, v2 = self._samples(s, t0, c, tau, 1)
            # Quick rejection: no sample is within 2 h |v2| of a threshold, so no exit function
            # can reach zero in this chunk (the same bound as the candidate test below).
            margin = 2.0 * h * float(np.abs(v2).max())
            top, bottom = float(x2.max()) + margin, float(x2.min()) - margin
            if (s == 0 and -e < bottom and top < e) or (s == 1 and bottom > e) or (s == -1 and top < -e):
                start = stop
                continue
            best = None
            for sign, const, nxt in exits:
                g = sign * x2 + const
                gd = sign * v2
                if start == 0 and fresh:
                    g[0] = min(g[0], 0.0)
                found = self._first_event(s, t0, c, tau, g, gd, sign, const, h, fresh and start == 0)
                if found is not None and (best is None or found < best[0]):
                    best = (found, nxt)
            if best is not None:
                return t0 + best[0], best[1]
            start = stop
        return t_end, None

    def _first_event(self, s, t0, c, tau, g, gd, sign, const, h, fresh):
        pos = g[1:] > 0.0
        down = (gd[:-1] > 0.0) & (gd[1:] <= 0.0) & ~pos & (g[:-1] <= 0.0)
        # A local maximum inside the interval can rise above the end values by at most about
        # h |g'| at the ends; only those that could reach zero are refined.
        reach = np.maximum(g[:-1], g[1:]) + h * (np.abs(gd[:-1]) + np.abs(gd[1:])) > 0.0
        cand = np.nonzero(pos | (down & reach))[0]
        if len(cand) == 0:
            return None
        raw = self._scalar(s, t0, c, 1)

        def G(t):
            x, v, a = raw(t)
            return sign * x + const, sign * v, sign * a

        for j in cand:
            a_, b_ = float(tau[j]), float(tau[j + 1])
            if pos[j]:
                lo = a_
                if j == 0 and fresh and gd[0] <= 0.0:
                    # leaving the switching surface inwards: skip the minimum first
                    lo = _refine(lambda t: G(t)[1:], a_, b_, gd[0], gd[1]) if gd[1] > 0 else a_
                    if G(lo)[0] > 0.0:
                        lo = a_
                return _refine(lambda t: G(t)[:2], lo, b_, min(G(lo)[0], 0.0), g[j + 1])
            # hump: locate the maximum of g, then the first crossing before it
            tm = _refine(lambda t: (-G(t)[1], -G(t)[2]), a_, b_, -gd[j], -gd[j + 1])
            gm = G(tm)[0]
            if gm > 0.0:
                return _refine(lambda t: G(t)[:2], a_, tm, min(g[j], 0.0), gm)
        return None

    # --- the period map ----------------------------------------------------------------------
    def flow(self, y0, record: bool = False, t_start: float = 0.0, t_end: float | None = None):
        """Integrate from y(t_start) = y0 to t_end (default: one period from phase 0) in closed form.

        Parameters
        ----------
        y0 : array_like (4,)
            State (x1, x2, v1, v2) at t_start [m, m/s].
        record : bool
            Also return the segments.
        t_start, t_end : float
            Start and end time [s]; t_end defaults to T.

        Returns
        -------
        yT : ndarray (4,)
            y(t_end).
        Phi : ndarray (4, 4)
            d y(t_end) / d y0 (product of transition matrices): the monodromy for a period.
        segments : list of _Segment, only with ``record``.
        """
        system = self.system
        t_end = self.T if t_end is None else float(t_end)
        y = np.array(y0, dtype=float)
        if not np.all(np.isfinite(y)):
            raise SimulationError(f"non-finite state {y} at w = {self.omega:.6g} rad/s")
        t = float(t_start)
        s = system.region_of(y[1], y[3])
        Phi = np.eye(4)
        segments = []
        fresh = False
        for _ in range(_MAX_SEGMENTS):
            reg = system.regions[s]
            c = self._start(s, t, y)
            t1, nxt = self._exit(s, t, c, fresh, t_end)
            tau = t1 - t
            E = np.exp(reg.lam * tau)
            y = self.particular(s, t1) + (reg.V @ (E * c)).real
            Phi = ((reg.V * E) @ reg.Vinv).real @ Phi
            if record:
                segments.append(_Segment(s=s, t0=t, t1=t1, c=c))
            if nxt is None:
                break
            y[1] = system.e if (s == 1 or nxt == 1) else -system.e  # on the switching surface
            s, t, fresh = nxt, t1, True
        else:
            raise SimulationError(
                f"more than {_MAX_SEGMENTS} switches in one period at w = {self.omega:.6g} rad/s"
            )
        if record:
            return y, Phi, segments
        return y, Phi

    def shoot(self, y0, symmetric: bool = False):
        """The map whose fixed points are the periodic orbits, and its Jacobian.

        Parameters
        ----------
        y0 : array_like (4,)
        symmetric : bool
            False: the period map P(y0) = y(T), Jacobian the monodromy Phi. True: the half-period
            map H(y0) = -y(T/2), Jacobian -Phi_half, whose fixed points are the orbits with the
            odd symmetry y(t + T/2) = -y(t) of eq. (9)-(10).
        """
        if symmetric:
            yh, Ph = self.flow(y0, t_end=0.5 * self.T)
            return -yh, -Ph
        return self.flow(y0)

    def orbit(self, y0, iterations: int = 0, converged: bool = True, residual: float = math.nan):
        """The :class:`PeriodicOrbit` through the fixed point y0 (:func:`orbit_from_state`)."""
        return orbit_from_state(self, y0, iterations=iterations, converged=converged, residual=residual)

    def guess(self) -> np.ndarray:
        """A starting state: the harmonic response of the slack region (eq. 13) at phase 0."""
        return self.particular(0, 0.0)

    def scale(self, y0) -> np.ndarray:
        """Weights (1, 1, 1/w, 1/w) that make velocities comparable with displacements."""
        return np.array([1.0, 1.0, 1.0 / self.omega, 1.0 / self.omega])


def _refine(fun, a, b, fa, fb, tol_rel=4e-16):
    """Root of a function on [a, b] with f(a) <= 0 < f(b) or the reverse: safeguarded Newton.

    ``fun(t)`` returns (f, f'). A Newton step that leaves the bracket, or that is not at most half
    the step before it, is replaced by bisection (as in Numerical Recipes' ``rtsafe``); the
    bracket is kept up to date, so the root is never lost.
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    up = fa < 0.0  # f increases through the root
    tol = tol_rel * max(abs(a), abs(b)) + 1e-300
    x = a - fa * (b - a) / (fb - fa)
    last = b - a
    for _ in range(200):
        f, df = fun(x)
        if f == 0.0:
            return x
        if (f < 0.0) == up:
            a = x
        else:
            b = x
        xn = x - f / df if df != 0.0 else math.nan
        if not (a <= xn <= b) or abs(xn - x) > 0.5 * last:
            xn = 0.5 * (a + b)
        last = abs(xn - x)
        if last <= tol or b - a <= tol:
            return xn
        x = xn
    return x


ORBIT_COLUMNS = ("phase_rad", "time_s", "x1_mm", "x2_mm", "v1_mm_s", "v2_mm_s", "a1_g", "a2_g", "panel_force_N",
                 "region")
"""Columns of ``orbit.csv``: one period of an orbit, sampled at the exciter phase ``w t``;
``panel_force_N`` is Fk(x2) of eq. (10), ``region`` -1, 0 or +1 (x2 < -e, slack, x2 > e)."""


@dataclass(frozen=True, eq=False)
class PeriodicOrbit(Result):
    """One T-periodic response of eq. (9)-(10), T = 2 pi / w.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one period sampled 256
    times (:data:`ORBIT_COLUMNS`); ``write(out)`` makes ``orbit.csv`` and ``orbit.png``.

    Attributes
    ----------
    omega : float
        Excitation frequency w [rad/s].
    state0 : ndarray (4,)
        (x1, x2, v1, v2) at exciter phase 0 (w t = 0) [m, m/s].
    B1, B2 : float
        Exact half peak-to-peak of x1 and x2 [m].
    B1_h1, B2_h1 : float
        Amplitudes of the first harmonics, x = B_h1 sin(w t - beta) + ... [m].
    beta1, beta2 : float
        Phase lags of the first harmonics behind the exciter force, in (-pi, pi] [rad].
    harmonics : ndarray (2, 3)
        Amplitudes of the harmonics at w, 2w, 3w; row 0 x1, row 1 x2 [m].
    multipliers : ndarray (4,) complex
        Floquet multipliers, eigenvalues of the monodromy, sorted by decreasing modulus.
    monodromy : ndarray (4, 4)
        d y(T) / d y(0).
    stable : bool
        Newton converged and all |mu| < 1 - STABILITY_MARGIN.
    max_multiplier : float
        Largest |mu|.
    switch_times : tuple of float
        Instants in [0, T) at which the region changes [s].
    regions : tuple of int
        Region of each segment (-1: x2 < -e, 0: slack, +1: x2 > e), in time order.
    asymmetry : float
        |y(T/2) + y(0)| / |y(0)| in the weighted norm of :meth:`PeriodMap.scale`; zero for an
        orbit with the odd symmetry of eq. (9)-(10).
    half_monodromy : ndarray (4, 4)
        d y(T/2) / d y(0). For a symmetric orbit the monodromy is its square and the
        multipliers are the squares of its eigenvalues (see :func:`newton`).
    iterations : int
        Newton iterations.
    converged : bool
        Whether Newton met the tolerance.
    residual : float
        Relative weighted residual |P(y0) - y0| / |y0| at state0.
    params : Params
        The parameters of the orbit.
    """

    omega: float
    state0: np.ndarray
    B1: float
    B2: float
    B1_h1: float
    B2_h1: float
    beta1: float
    beta2: float
    harmonics: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    max_multiplier: float
    switch_times: tuple
    regions: tuple
    asymmetry: float
    half_monodromy: np.ndarray
    iterations: int
    converged: bool
    residual: float
    params: Params = field(repr=False)

    CSV_NAME = "orbit.csv"
    PNG_NAME = "orbit.png"
    SAMPLES = 256
    """Samples of the period in the table and the figure."""

    @property
    def period(self) -> float:
        """T = 2 pi / w [s]."""
        return 2 * math.pi / self.omega

    def table_columns(self) -> tuple[str, ...]:
        return ORBIT_COLUMNS

    def table_rows(self) -> list[dict]:
        """One period at :attr:`SAMPLES` instants, from the closed form (:func:`orbit_time_series`)."""
        ts = orbit_time_series(self, n=self.SAMPLES)
        cols = (self.omega * ts.t, ts.t, ts.x1 * 1e3, ts.x2 * 1e3, ts.v1 * 1e3, ts.v2 * 1e3, ts.a1 / G, ts.a2 / G,
                ts.panel_force)
        return [{**dict(zip(ORBIT_COLUMNS, (f"{v:.9g}" for v in row))), "region": int(r)}
                for *row, r in zip(*cols, ts.region)]

    def plot(self, ax=None):
        """x1, x2 and the panels' force over one period; returns the figure (``ax``: two Axes)."""
        from ..plotting import plot_orbit

        return plot_orbit(self, orbit_time_series(self, n=self.SAMPLES), axes=ax)

    def summary(self) -> str:
        """Amplitudes, stability, switches per period and, if so, that Newton did not converge."""
        kind = "stable" if self.stable else "unstable"
        note = "" if self.converged else f"; NOT converged (residual {self.residual:.2g})"
        return (f"w = {self.omega:g} rad/s: B1 = {self.B1 * 1e3:.4g} mm, B2 = {self.B2 * 1e3:.4g} mm, {kind} "
                f"(largest |mu| {self.max_multiplier:.4g}), {len(self.switch_times)} switches per period{note}\n")

    def __repr__(self) -> str:
        """One line: frequency, amplitudes, stability."""
        return (f"<PeriodicOrbit at w = {self.omega:g} rad/s: B1 {self.B1 * 1e3:.4g} mm, B2 {self.B2 * 1e3:.4g} mm, "
                f"{'stable' if self.stable else 'unstable'}, |mu|max {self.max_multiplier:.3g}"
                + ("" if self.converged else ", not converged") + ">")

    @property
    def B1_h2(self) -> float:
        return float(self.harmonics[0, 1])

    @property
    def B1_h3(self) -> float:
        return float(self.harmonics[0, 2])

    @property
    def B2_h2(self) -> float:
        return float(self.harmonics[1, 1])

    @property
    def B2_h3(self) -> float:
        return float(self.harmonics[1, 2])


def newton(pmap: PeriodMap, y0, tol: float = 1e-12, max_iter: int = 30, symmetric: bool = False):
    """Newton shooting on G(y0) = y0 at fixed w, G the period map (or the half-period map).

    Parameters
    ----------
    pmap : PeriodMap
    y0 : array_like (4,)
        Starting guess.
    tol : float
        Relative tolerance on the weighted Newton step.
    max_iter : int
    symmetric : bool
        Shoot on the half-period map (symmetric orbits only), see :meth:`PeriodMap.shoot`.

    Returns
    -------
    y0 : ndarray (4,)
    jacobian : ndarray (4, 4)
        Jacobian of G at the returned state.
    iterations : int
    converged : bool
    residual : float
        Relative weighted residual |G(y0) - y0| / |y0| at the returned state.

    Notes
    -----
    For a symmetric orbit y(T/2) = -y(0) and the variational equation along the second half is
    the same as along the first (the Jacobian of an odd vector field is even), so the monodromy
    is Phi_half^2 and DH = -Phi_half: a fixed point of H is regular where no eigenvalue of
    Phi_half equals -1, i.e. away from folds of symmetric orbits. An eigenvalue +1 of
    Phi_half is a multiplier +1 of the full map that H does not see: the symmetry-breaking
    pitchfork.
    """
    D = pmap.scale(None)
    ref = max(np.linalg.norm(D * pmap.guess()), 1e-300)
    y = np.array(y0, dtype=float)
    residual = math.inf
    I = np.eye(4)
    for it in range(1, max_iter + 1):
        yT, Phi = pmap.shoot(y, symmetric)
        r = yT - y
        size = max(np.linalg.norm(D * y), ref)
        residual = np.linalg.norm(D * r) / size
        if not math.isfinite(residual):
            return y, Phi, it, False, residual
        try:
            dy = np.linalg.solve(Phi - I, -r)
        except np.linalg.LinAlgError:
            return y, Phi, it, False, residual
        y = y + dy
        if np.linalg.norm(D * dy) <= tol * size:
            yT, Phi = pmap.shoot(y, symmetric)
            residual = np.linalg.norm(D * (yT - y)) / max(np.linalg.norm(D * y), ref)
            return y, Phi, it, residual <= 1e3 * tol, residual
    return y, Phi, max_iter, False, residual


def periodic_orbit(params: Params, omega: float, state0=None, tol: float = 1e-12,
                   max_iter: int = 30, symmetric: bool = False) -> PeriodicOrbit:
    """The exact T-periodic response at w by Newton shooting.

    Parameters
    ----------
    params : Params
    omega : float
        Excitation frequency [rad/s].
    state0 : array_like (4,), optional
        Starting guess at phase 0; default the linear response of the slack screen (eq. 13).
    tol : float
        Relative tolerance on the Newton step (weighted norm, see :meth:`PeriodMap.scale`).
    max_iter : int
    symmetric : bool
        Look for an orbit with the odd symmetry only (half-period shooting, see :func:`newton`).

    Returns
    -------
    PeriodicOrbit
        Check ``converged``: a failed Newton iteration is returned with ``converged=False``.

    Raises
    ------
    ParamError
        For a frequency that is not finite and positive, or a defective region.
    SimulationError
        When a trial state is not finite or a period has more than 10,000 switches.

    Notes
    -----
    Eq. (9)-(10) are linear in each region of the panel force, so the period map is evaluated in
    closed form (P1) of the module docstring, segment by segment between the switching instants,
    and its Jacobian is the product of the segments' transition matrices (identity saltation,
    because Fk is continuous). Newton's iteration (Phi - I) dy = y0 - P(y0) then converges
    quadratically; the amplitudes, harmonics and multipliers of the returned orbit are evaluated
    at its state.
    """
    pmap = PeriodMap(ScreenSystem(params), omega)
    y0 = pmap.guess() if state0 is None else np.asarray(state0, dtype=float)
    y, _, it, ok, res = newton(pmap, y0, tol, max_iter, symmetric)
    return orbit_from_state(pmap, y, iterations=it, converged=ok)


def _fourier(pmap: PeriodMap, seg: _Segment, ks) -> np.ndarray:
    """(1/T) int_{t0}^{t1} (x1, x2)(t) exp(-i k w t) dt on one segment, in closed form.

    Returns an array (2, len(ks)) complex. With x(t) = Im(Y e^{iwt}) + q + sum_j d_j e^{l_j (t-t0)},
    every term is an exponential, int_{t0}^{t1} e^{mu (t - t0)} dt = (e^{mu tau} - 1) / mu.
    """
    reg = pmap.system.regions[seg.s]
    w, T = pmap.omega, pmap.T
    t0, tau = seg.t0, seg.t1 - seg.t0
    nu = -1j * w * np.asarray(ks, dtype=float)  # (k,)

    def integral(mu):
        mu = np.asarray(mu, dtype=complex)
        z = mu * tau
        small = np.abs(z) < 1e-6
        safe = np.where(small, 1.0, mu)
        return np.where(small, tau * (1 + z / 2 + z * z / 6), np.expm1(z) / safe)

    base = np.exp(nu * t0)  # (k,)
    Y = pmap.Y[seg.s][:2]  # (2,)
    out = reg.static[:2, None] * (base * integral(nu))[None, :]
    up = integral(1j * w + nu) * base * np.exp(1j * w * t0)
    down = integral(-1j * w + nu) * base * np.exp(-1j * w * t0)
    out = out + (Y[:, None] * up[None, :] - np.conj(Y)[:, None] * down[None, :]) / 2j
    d = reg.V[:2] * seg.c[None, :]  # (2, 4)
    modes = integral(reg.lam[:, None] + nu[None, :]) * base[None, :]  # (4, k)
    return (out + d @ modes) / T


def _extremes(pmap: PeriodMap, segments, row: int):
    """Largest and smallest x_row over the period: zeros of v_row on (P1), and segment ends."""
    hi, lo = -math.inf, math.inf
    for seg in segments:
        dur = seg.t1 - seg.t0
        n = max(2, math.ceil(dur / pmap.step[seg.s]) + 1)
        tau = np.linspace(0.0, dur, n)
        x, v = pmap._samples(seg.s, seg.t0, seg.c, tau, row)
        hi, lo = max(hi, x.max()), min(lo, x.min())
        fun = pmap._scalar(seg.s, seg.t0, seg.c, row)
        for j in np.nonzero(np.signbit(v[:-1]) != np.signbit(v[1:]))[0]:
            tm = _refine(lambda t: fun(t)[1:], float(tau[j]), float(tau[j + 1]), v[j], v[j + 1])
            xm = fun(tm)[0]
            hi, lo = max(hi, xm), min(lo, xm)
    return hi, lo


def orbit_from_state(pmap: PeriodMap, y0, iterations: int = 0, converged: bool = True,
                     residual: float = math.nan) -> PeriodicOrbit:
    """Build the :class:`PeriodicOrbit` through y0 (amplitudes, harmonics, multipliers).

    Parameters
    ----------
    pmap : PeriodMap
    y0 : array_like (4,)
        A fixed point of the period map (as returned by Newton).
    iterations, converged, residual
        Newton's record, copied into the result.
    """
    return _orbit_and_segments(pmap, y0, iterations, converged, residual)[0]


def _orbit_and_segments(pmap: PeriodMap, y0, iterations: int = 0, converged: bool = True,
                        residual: float = math.nan):
    """:func:`orbit_from_state` and the segments of its period (for :func:`orbit_time_series`)."""
    y0 = np.asarray(y0, dtype=float)
    half_T = 0.5 * pmap.T
    y_half, Phi_half, first = pmap.flow(y0, record=True, t_end=half_T)
    yT, Phi_second, second = pmap.flow(y_half, record=True, t_start=half_T)
    Phi = Phi_second @ Phi_half
    segments = first + second
    D = pmap.scale(None)
    size = max(np.linalg.norm(D * y0), np.linalg.norm(D * pmap.guess()), 1e-300)
    if math.isnan(residual):
        residual = float(np.linalg.norm(D * (yT - y0)) / size)
    mu = np.linalg.eigvals(Phi)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    mmax = float(np.abs(mu).max())
    coef = sum(_fourier(pmap, seg, (1, 2, 3)) for seg in segments)
    harm = 2 * np.abs(coef)
    beta = [float(-cmath.phase(1j * coef[row, 0])) for row in (0, 1)]
    beta = [b + 2 * math.pi if b <= -math.pi else b for b in beta]
    (h1, l1), (h2, l2) = _extremes(pmap, segments, 0), _extremes(pmap, segments, 1)
    asym = float(np.linalg.norm(D * (y_half + y0)) / size)
    return PeriodicOrbit(
        omega=pmap.omega,
        state0=y0.copy(),
        B1=0.5 * (h1 - l1),
        B2=0.5 * (h2 - l2),
        B1_h1=float(harm[0, 0]),
        B2_h1=float(harm[1, 0]),
        beta1=beta[0],
        beta2=beta[1],
        harmonics=harm,
        multipliers=mu,
        monodromy=Phi,
        # An orbit Newton did not converge to is no orbit: it is never flagged stable.
        stable=bool(converged and mmax < 1.0 - STABILITY_MARGIN),
        max_multiplier=mmax,
        switch_times=tuple(seg.t0 for prev, seg in zip(segments, segments[1:]) if seg.s != prev.s),
        regions=tuple(seg.s for k, seg in enumerate(segments) if k == 0 or seg.s != segments[k - 1].s),
        half_monodromy=Phi_half,
        asymmetry=asym,
        iterations=int(iterations),
        converged=bool(converged),
        residual=float(residual),
        params=pmap.system.params,
    ), segments


@dataclass(frozen=True, eq=False)
class OrbitTimeSeries:
    """One period of a periodic orbit sampled on t = 0, T/n, ..., (n-1) T/n.

    Attributes
    ----------
    t : ndarray [s]
    x1, x2 : ndarray [m]
    v1, v2 : ndarray [m/s]
    a1, a2 : ndarray [m/s^2]
    panel_force : ndarray
        Fk(x2) of eq. (10) [N].
    region : ndarray of int
    """

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    a1: np.ndarray
    a2: np.ndarray
    panel_force: np.ndarray
    region: np.ndarray


def orbit_time_series(orbit: PeriodicOrbit, n: int = 256, pmap: PeriodMap | None = None,
                      segments=None) -> OrbitTimeSeries:
    """Sample one period of ``orbit`` from the closed form (P1).

    Parameters
    ----------
    orbit : PeriodicOrbit
    n : int
        Number of samples (the end point t = T, equal to t = 0, is left out).
    pmap, segments : optional
        The orbit's period map and the segments of its period, when the caller has them (they
        are computed otherwise).

    Returns
    -------
    OrbitTimeSeries

    Notes
    -----
    The states are the closed form (P1) of each segment; the accelerations follow from eq. (9),
    M q'' = [F0 sin(w t), 0] - C q' - K q - [0, Fk(x2)], with Fk from eq. (10).
    """
    if pmap is None:
        pmap = PeriodMap(ScreenSystem(orbit.params), orbit.omega)
    system = pmap.system
    if segments is None:
        _, _, segments = pmap.flow(orbit.state0, record=True)
    t = np.arange(n) * (pmap.T / n)
    Y = np.empty((n, 4))
    region = np.empty(n, dtype=int)
    idx = np.searchsorted([seg.t1 for seg in segments], t, side="right")
    idx = np.minimum(idx, len(segments) - 1)
    for i, seg in enumerate(segments):
        sel = idx == i
        if not np.any(sel):
            continue
        reg = system.regions[seg.s]
        tau = t[sel] - seg.t0
        E = np.exp(np.outer(tau, reg.lam))
        hom = ((E * seg.c) @ reg.V.T).real
        part = (np.outer(np.exp(1j * pmap.omega * t[sel]), pmap.Y[seg.s])).imag + reg.static
        Y[sel] = part + hom
        region[sel] = seg.s
    F0 = system.unbalance * orbit.omega**2
    fk = system.panel_force(Y[:, 1])
    rhs = -(Y[:, 2:] @ system.C.T) - (Y[:, :2] @ system.K.T)
    rhs[:, 0] += F0 * np.sin(orbit.omega * t)
    rhs[:, 1] -= fk
    acc = rhs @ system.Minv.T
    return OrbitTimeSeries(t=t, x1=Y[:, 0], x2=Y[:, 1], v1=Y[:, 2], v2=Y[:, 3], a1=acc[:, 0],
                           a2=acc[:, 1], panel_force=fk, region=region)
