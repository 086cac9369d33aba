"""The equivalent linearization of the planar screen: one equivalent stiffness per dead zone, solved
as a nonlinear algebraic system (the ``analytic`` method of a planar sweep).

The paper's eq. (16)-(17) replace the dead-zone force by the linear spring k_e x that minimises
int (F_k(x) - k_e x)^2 x^2 dx over the amplitude [-S, S], k_e = int F_k x^3 dx / int x^4 dx. For a
dead zone that pulls with k+ beyond +e and k- beyond -e this is

    k_e(S) = (k+ + k-)/2 (1 - 5/4 e/S + 1/4 (e/S)^5)  for S > e, 0 otherwise,

the paper's k3 (1 - 5/4 q + 1/4 q^5) when k+ = k- = k3 (one panel alone pulls on one side: half of
it). With every zone z at its stretch amplitude S_z, the screen is linear,

    X = (K + sum_z k_e,z(S_z) h_z h_z^T - w^2 M + i w C)^-1 f w^2,

and the amplitudes must reproduce themselves: S_z = |h_z . X|. That is Z equations in the Z
unknowns S_z, solved by scipy's hybrid Powell method from several starts (the previous
frequency's solutions, going up and going down, and the slack and the stretched linear
responses), so that the multi-valued part of the curve (both folds' branches) is found. The
branches' stability is not assessed (no stability criterion of the equivalent linearization is
used here; the exact method gives it).
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from .model import PlanarModel

__all__ = ["zone_stiffness", "linear_response", "el_solutions", "el_curve"]


def zone_stiffness(S, above, below, e) -> np.ndarray:
    """k_e of each dead zone at its amplitude S [N/m] (module docstring)."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = e / S
        k = 0.5 * (above + below) * (1.0 - 1.25 * q + 0.25 * q**5)
    return np.where(S > e, k, 0.0)


def linear_response(model: PlanarModel, omega: float, S=None) -> np.ndarray:
    """The complex amplitudes X (6,) at w with the zones' equivalent stiffnesses at amplitudes S."""
    z = model.zones
    K = model.K.copy()
    if S is not None and len(z.slack):
        for h, k in zip(z.rows, zone_stiffness(S, z.above, z.below, z.slack)):
            K += k * np.outer(h, h)
    Z = K - omega**2 * model.M + 1j * omega * model.C
    return np.linalg.solve(Z, model.forcing * omega**2)


def el_solutions(model: PlanarModel, omega: float, starts=()) -> list[np.ndarray]:
    """Every solution S (Z,) of the equivalent linearization at w found from ``starts`` and the linear
    responses (slack, stretched); sorted by the largest amplitude."""
    z = model.zones
    if not len(z.slack):
        return [np.zeros(0)]
    rows = z.rows

    def residual(S):
        X = linear_response(model, omega, np.abs(S))
        return (np.abs(rows @ X) - np.abs(S)) / scale

    slack = np.abs(rows @ linear_response(model, omega))
    stretched_K = model.stretched_stiffness()
    Zs = stretched_K - omega**2 * model.M + 1j * omega * model.C
    stretched = np.abs(rows @ np.linalg.solve(Zs, model.forcing * omega**2))
    scale = max(float(np.max(z.slack)), float(slack.max()), float(stretched.max()), 1e-12)
    found: list[np.ndarray] = []
    guesses = [np.asarray(s, dtype=float) for s in starts] + [slack, stretched, z.slack + stretched]
    for guess in guesses:
        sol = scipy.optimize.root(residual, guess, method="hybr", options={"xtol": 1e-13})
        S = np.abs(sol.x)
        if not sol.success or np.max(np.abs(residual(S))) > 1e-10:
            continue
        if not any(np.allclose(S, other, rtol=1e-7, atol=1e-12) for other in found):
            found.append(S)
    found.sort(key=lambda S: float(S.max()))
    return found


def el_curve(model: PlanarModel, omegas) -> list[list[np.ndarray]]:
    """The solutions at every frequency: swept up and down, each point started from its neighbour's."""
    omegas = np.asarray(omegas, dtype=float)
    out: list[list[np.ndarray]] = [[] for _ in omegas]
    for order in (np.argsort(omegas), np.argsort(omegas)[::-1]):
        previous: list[np.ndarray] = []
        for i in order:
            sols = el_solutions(model, float(omegas[i]), previous)
            for S in sols:
                if not any(np.allclose(S, other, rtol=1e-7, atol=1e-12) for other in out[i]):
                    out[i].append(S)
            previous = sols
    for row in out:
        row.sort(key=lambda S: float(S.max()) if len(S) else 0.0)
    return out
