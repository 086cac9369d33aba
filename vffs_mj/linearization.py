"""The equivalent linearization of any screen: one equivalent stiffness per dead zone, the curve
followed by pseudo-arclength continuation (the ``analytic`` method of a sweep).

The paper's eq. (16)-(17) replace the dead-zone force by the linear spring k_e x that minimises
int (F_k(x) - k_e x)^2 x^2 dx over the amplitude [-S, S], k_e = int F_k x^3 dx / int x^4 dx. For a
dead zone that pulls with k+ beyond +e and k- beyond -e this is

    k_e(S) = (k+ + k-)/2 (1 - 5/4 e/S + 1/4 (e/S)^5)  for S > e, 0 otherwise,

the paper's k3 (1 - 5/4 q + 1/4 q^5) when k+ = k- = k3. With every zone z at its stretch amplitude
S_z the screen is linear,

    X = (K + sum_z k_e,z(S_z) h_z h_z^T - w^2 M + i w C)^-1 f w^2,

and the amplitudes must reproduce themselves: G(S, w) = |h_z . X| - S_z = 0, Z equations in the
Z + 1 unknowns (S, w). Their zeros form a curve through the slack screen's response at low
frequency; it is followed by pseudo-arclength continuation in scaled unknowns (the same scheme
as the exact orbits', :mod:`vffs_mj.exact.continuation`, on this algebraic system), through its
folds, and each grid frequency's points are located on it. k_e is continuously differentiable
in S (its value and slope vanish at S = e), so the curve is smooth.

A point where w falls along the curve lies between two folds, on the middle branch that no run
settles on: it is labelled unstable, as the paper's closed form labels it
(:func:`vffs_mj.analytic.amplitude_curve`); the equivalent linearization itself has no other
stability criterion. The paper's screen has this curve in closed form (eq. 19, a quartic in w^2);
this general one agrees with it (``tests/test_screens.py``). :func:`analytic_curve` picks the
closed form for a screen that has it
(:attr:`vffs_mj.screens.Screen.closed_form`) and this general curve for the others.

Each point's quantities (the screen's columns after B1_mm and B2_mm: accelerations, forces, the
planar screen's measuring points) are read from its harmonic motion q = q0 + Im(X e^(i w t)),
q0 the static offset, as those of an exact orbit are read from the orbit
(:func:`harmonic_tables`, :meth:`~vffs_mj.screens.base.Screen.harmonic_motion`). The paper's screen keeps its closed form, whose rows carry B1, B2 and
the phases only: 6,600 points of the default grid read at 1.6 ms each would take 11 s where the
curve takes 0.4 s. The linearization leaves out the static sag under gravity in the panels'
stretch (0.31 mm of the 6 mm slack on ``paper-planar`` with gravity on): the exact orbits keep it.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import SimulationError
from .results import Curve

__all__ = ["zone_stiffness", "el_response", "el_curve", "analytic_curve", "general_curve", "harmonic_tables"]

HARMONIC_SAMPLES = 720
"""Samples a period of the harmonic motion the analytic rows' quantities are read from."""


def zone_stiffness(S, above, below, e) -> np.ndarray:
    """k_e of each dead zone at its amplitude S [N/m] (module docstring)."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = e / S
        k = 0.5 * (above + below) * (1.0 - 1.25 * q + 0.25 * q ** 5)
    return np.where(S > e, k, 0.0)


def el_response(screen, omega: float, S=None) -> np.ndarray:
    """The complex amplitudes X (m,) at w with the zones' equivalent stiffnesses at amplitudes S."""
    z = screen.zones
    K = screen.slack_stiffness()
    if S is not None and z.count:
        for h, k in zip(z.rows, zone_stiffness(S, z.above, z.below, z.slack)):
            K = K + k * np.outer(h, h)
    Z = K - omega ** 2 * screen.M + 1j * omega * screen.C
    return np.linalg.solve(Z, screen.forcing * omega ** 2)


class _System:
    """G(u) = (|h_z . X| - S_z) / s in the scaled unknowns u = (S / s, w / L)."""

    def __init__(self, screen, s: float, L: float):
        self.screen, self.s, self.L = screen, s, L
        z = screen.zones
        self.rows = z.rows

    def G(self, u) -> np.ndarray:
        S, w = np.abs(u[:-1]) * self.s, u[-1] * self.L
        X = el_response(self.screen, w, S)
        return (np.abs(self.rows @ X) - S) / self.s

    def jacobian(self, u) -> tuple[np.ndarray, np.ndarray]:
        G0 = self.G(u)
        J = np.empty((len(G0), len(u)))
        for j in range(len(u)):
            h = 1e-7 * max(abs(u[j]), 1.0)
            up = u.copy()
            up[j] += h
            J[:, j] = (self.G(up) - G0) / h
        return G0, J

    def tangent(self, J, previous) -> np.ndarray:
        A = np.vstack([J, previous])
        b = np.zeros(len(previous))
        b[-1] = 1.0
        t = np.linalg.solve(A, b)
        t /= np.linalg.norm(t)
        return t if t @ previous >= 0 else -t

    def correct(self, u_pred, t, fixed: int | None = None):
        """Newton on G = 0 with t . (u - u_pred) = 0 (or with component ``fixed`` held); (u, J) or None."""
        u = u_pred.copy()
        for _ in range(20):
            G0, J = self.jacobian(u)
            if fixed is None:
                A = np.vstack([J, t])
                rhs = -np.concatenate([G0, [t @ (u - u_pred)]])
                du = np.linalg.lstsq(A, rhs, rcond=None)[0]
            else:
                free = [k for k in range(len(u)) if k != fixed]
                du = np.zeros(len(u))
                du[free] = np.linalg.lstsq(J[:, free], -G0, rcond=None)[0]
            u = u + du
            if np.linalg.norm(du) <= 1e-12 * max(1.0, np.linalg.norm(u)):
                return u, self.jacobian(u)[1]
        return None


def el_curve(screen, omega_min: float, omega_max: float, targets=(), max_points: int = 20000):
    """The equivalent-linearization curve of ``screen`` over [omega_min, omega_max], continued from
    ``omega_min`` through every fold, with the points at each frequency of ``targets`` located on it.

    Returns
    -------
    omega : ndarray
        [rad/s], along the curve.
    S : ndarray (n, Z)
        The zones' stretch amplitudes [m].
    X : ndarray (n, m) complex
        The coordinates' complex amplitudes (x = Im(X e^(i w t))).
    stable : ndarray of bool
        False where w falls along the curve (the middle branch between two folds).

    Raises
    ------
    SimulationError
        When the continuation cannot go on (its corrector fails at the smallest step).
    """
    z = screen.zones
    targets = np.sort(np.asarray(list(targets), dtype=float))
    if not z.count:  # linear: one point per frequency
        w = np.unique(np.concatenate([np.linspace(omega_min, omega_max, 400), targets]))
        X = screen.linear_response(w)
        return w, np.zeros((len(w), 0)), X, np.ones(len(w), dtype=bool)
    slack_amp = np.abs(screen.linear_response(np.linspace(omega_min, omega_max, 200)) @ z.rows.T)
    s = max(float(np.max(z.slack)), float(slack_amp.max()), 1e-9)
    L = (omega_max - omega_min) / 15.0
    sys_ = _System(screen, s, L)
    # the start: at omega_min, the fixed point S = |h . X(S)| by iteration from the slack response
    S = np.abs(z.rows @ el_response(screen, omega_min))
    for _ in range(200):
        S_new = np.abs(z.rows @ el_response(screen, omega_min, S))
        if np.allclose(S_new, S, rtol=1e-13, atol=1e-16):
            break
        S = S_new
    u = np.concatenate([S / s, [omega_min / L]])
    got = sys_.correct(u, None, fixed=len(u) - 1)
    if got is None:
        raise SimulationError(f"the equivalent linearization has no solution found at w = {omega_min:g} rad/s")
    u, J = got
    e = np.zeros(len(u))
    e[-1] = 1.0
    t = sys_.tangent(J, e)
    pts = [u]
    ds, ds_min, ds_max = 0.05, 1e-9, 0.2
    while u[-1] * L < omega_max and len(pts) < max_points:
        got = sys_.correct(u + ds * t, t)
        ok = got is not None
        if ok:
            u_new, J_new = got
            t_new = sys_.tangent(J_new, t)
            ok = math.acos(min(1.0, abs(float(t_new @ t)))) <= 0.2 and np.linalg.norm(u_new - u - ds * t) <= 0.25 * ds
        if not ok:
            if ds <= ds_min:
                raise SimulationError(f"the equivalent linearization's curve stops at w = {u[-1] * L:.6g} rad/s "
                                      "(the corrector fails at the smallest step)")
            ds = max(0.5 * ds, ds_min)
            continue
        u, t = u_new, t_new
        pts.append(u)
        ds = min(1.5 * ds, ds_max)
    U = np.array(pts)
    # the points at each target frequency: every crossing of the curve, corrected at that w (a point
    # of the curve at w itself, as the start at omega_min, is one already)
    extra = []
    for w in targets:
        x = U[:, -1] * L
        for k in np.nonzero((x[:-1] - w) * (x[1:] - w) < 0)[0]:
            d = x[k + 1] - x[k]
            f = 0.5 if d == 0 else (w - x[k]) / d
            guess = U[k] + f * (U[k + 1] - U[k])
            guess[-1] = w / L
            got = sys_.correct(guess, None, fixed=len(guess) - 1)
            if got is not None:
                extra.append((k + f, got[0]))
    order = np.argsort(np.concatenate([np.arange(len(U), dtype=float), [p for p, _ in extra]]), kind="stable")
    U = np.vstack([U, *[uu[None] for _, uu in extra]])[order] if extra else U
    omega = U[:, -1] * L
    S = np.abs(U[:, :-1]) * s
    X = np.array([el_response(screen, w, Sk) for w, Sk in zip(omega, S)])
    dw = np.diff(omega)
    falling = dw < 0
    stable = np.ones(len(omega), dtype=bool)
    if len(dw):
        stable[1:-1] = ~(falling[:-1] & falling[1:])
    inside = (omega >= omega_min - 1e-12) & (omega <= omega_max + 1e-12)
    return omega[inside], S[inside], X[inside], stable[inside]


def analytic_curve(screen, omega) -> Curve:
    """The ``analytic`` method's curve of any screen over the grid ``omega`` [rad/s]: the paper's closed
    form where the screen has it (:attr:`vffs_mj.screens.Screen.closed_form`, eq. 17-19,
    :func:`vffs_mj.analytic.analytic_curve`), else :func:`general_curve`."""
    if screen.closed_form:
        from .analytic import analytic_curve as closed

        return closed(screen.params, omega)
    return general_curve(screen, omega)


def general_curve(screen, omega) -> Curve:
    """The equivalent-linearization curve over [min(omega), max(omega)], every branch, as a
    :class:`~vffs_mj.results.Curve` of method ``analytic`` ordered along the curve (every grid
    frequency's solutions among its points), with ``stable`` False on the middle branch."""
    omega = np.asarray(omega, dtype=float)
    lo, hi = float(omega.min()), float(omega.max())
    if lo == hi:
        lo, hi = 0.5 * lo, hi
    w, _, X, stable = el_curve(screen, lo, hi, targets=omega)
    i, j = screen.main, screen.relative

    def lag(x):  # x = Im(X e^(i w t)) = |X| sin(w t - beta): beta = -arg X, in (-pi, pi]
        b = -np.angle(x)
        return np.where(b <= -np.pi, b + 2 * np.pi, b)

    keep = (w >= float(omega.min())) & (w <= float(omega.max()))
    w, X, stable = w[keep], X[keep], stable[keep]
    quantities, panels = harmonic_tables(screen, w, X)
    return Curve(method="analytic", direction="", omega=w, B1=np.abs(X[:, i]), B2=np.abs(X[:, j]),
                 beta1=lag(X[:, i]), beta2=lag(X[:, j]), stable=stable, quantities=quantities,
                 quantity_columns=screen.columns[2:], panels=panels)


def harmonic_tables(screen, omegas, X, n: int = HARMONIC_SAMPLES):
    """The screen's quantities (its columns after B1_mm and B2_mm) and panel measures of the
    harmonic motions X (k, m) at ``omegas``: the equivalent linearization's rows of a sweep
    (the panels' forces from the one-sided law on the harmonic stretch)."""
    cols = screen.columns[2:]
    Q = np.empty((len(omegas), len(cols)))
    panels = np.empty((len(omegas), screen.n_panels, 3))
    motions = [screen.harmonic_motion(w, x, n) for w, x in zip(omegas, X)]
    for k, (q, pm) in enumerate(screen.measures_of(motions)):
        Q[k] = [q[c] for c in cols]
        panels[k] = np.column_stack([pm.stretch, pm.peak_force, pm.stretched_fraction]).reshape(screen.n_panels, 3)
    return Q, panels
