"""The model a fit evaluates: the fitted keys, and the exact periodic amplitudes at measured points.

A point of a stepped sweep takes the orbit on the branch that the sweep reaches (see the
docstring of :mod:`vffs_mj.calibration.fitting`). Every screen model is fitted the same way on its
own exact orbits (:mod:`vffs_mj.exact.periodic`); the planar screen's ``planar.*`` stiffnesses,
dampings, inertias and exciter line may be fitted too (:func:`fit_keys`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParamError, SimulationError
from ..params import Params, unit_of
# the period map's measures (extremes, harmonics) are the compiled kernel's one copy of those integrals
from ..exact.periodic import STABILITY_MARGIN, PeriodMap, newton, periodic_orbit, system_of
from .measured import MeasuredCurve

__all__ = ["FIT_KEYS", "PLANAR_FIT_KEYS", "MEASURES", "fit_keys", "check_keys", "model_amplitudes"]

FIT_KEYS = {
    "screen.k1x": "N/m",
    "screen.c1x": "N s/m",
    "screen.k2x": "N/m",
    "screen.c2x": "N s/m",
    "panels.k3": "N/m",
    "panels.stiffness": "N/m",
    "panels.slack": "m",
}
"""The parameters :func:`fit` can fit on every screen, with their SI units."""

PLANAR_FIT_KEYS = ("planar.k1n", "planar.c1n", "planar.k2n", "planar.c2n", "planar.main_inertia",
                   "planar.floating_inertia", "planar.exciter_angle", "planar.exciter_normal")
"""The planar screen's own parameters a fit can take (a ``[planar]`` table): the springs' and
dampers' normal constants, the frames' inertias and the exciter's line."""


def fit_keys(params=None) -> dict:
    """The keys a fit of ``params``' screen can take, with their SI units: :data:`FIT_KEYS`, and for a
    screen with a ``[planar]`` table :data:`PLANAR_FIT_KEYS` too."""
    keys = dict(FIT_KEYS)
    if params is not None and getattr(params, "planar", None) is not None:
        keys.update({k: unit_of(k) for k in PLANAR_FIT_KEYS})
    return keys

MEASURES = ("pp", "h1")
"""Amplitude measures: ``pp`` half peak-to-peak (``B1``, ``B2``), ``h1`` first harmonic."""


def _get(params: Params, key: str) -> float:
    table, _, name = key.partition(".")
    if key == "panels.k3":
        return params.panels.k3
    return float(getattr(getattr(params, table), name))


def check_keys(keys, params=None) -> list[str]:
    """The keys to fit, checked against :func:`fit_keys` of ``params`` (one line for a key that is not one)."""
    allowed = fit_keys(params)
    keys = [k.strip() for k in keys]
    if not keys or any(not k for k in keys):
        raise ParamError(f"keys '{','.join(keys)}': name at least one parameter; allowed: {', '.join(allowed)}", "keys")
    for k in keys:
        if k not in allowed:
            import difflib

            close = difflib.get_close_matches(k, list(allowed), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ParamError(f"keys: '{k}' cannot be fitted{hint}; allowed: {', '.join(allowed)}", "keys")
    if len(set(keys)) != len(keys):
        raise ParamError(f"keys '{','.join(keys)}': a key is named twice", "keys")
    if "panels.k3" in keys and "panels.stiffness" in keys:
        raise ParamError("keys: panels.k3 and panels.stiffness are the same parameter; fit one of them", "keys")
    return keys


def _amp(orbit, measure: str) -> tuple[float, float]:
    return (orbit.B1, orbit.B2) if measure == "pp" else (orbit.B1_h1, orbit.B2_h1)


def _jump_target(params: Params, w: float, left_B2: float):
    """The stable orbit at w other than the branch the sweep just left (nearest B2 ``left_B2``)."""
    from ..exact.continuation import solutions_at

    orbits = [o for o in solutions_at(params, [w]).orbits[0] if o.stable]
    if not orbits:
        raise SimulationError(f"no stable periodic orbit at w = {w:.4f} rad/s for {_short(params)}")
    if len(orbits) == 1:
        return orbits[0]
    # Two stable branches: the one the sweep left is the one nearest its last amplitude.
    return max(orbits, key=lambda o: abs(o.B2 - left_B2))


def _short(params: Params) -> str:
    s, p = params.screen, params.panels
    return f"k2x = {s.k2x:.4g}, k3 = {p.k3:.4g}, e = {p.slack:.4g}"


def model_amplitudes(params: Params, data: MeasuredCurve, measure: str = "pp", warm=None):
    """The model's amplitudes at the measured points, each on the branch its sweep direction reaches.

    Parameters
    ----------
    params : Params
    data : MeasuredCurve
    measure : {"pp", "h1"}
    warm : ndarray (n, 2m), optional
        Newton starts per point (e.g. the orbits of nearby parameters); a start whose orbit is
        not converged and stable is replaced by the sweep's own start.

    Returns
    -------
    B1, B2 : ndarray
        Amplitudes [m] in the order of ``data``.
    states : ndarray (n, 2m)
        The orbits' states at phase 0.
    jump : ndarray of bool
        Points where Newton from the previous orbit failed or found an unstable orbit, so that
        the point took the other stable orbit of :func:`solutions_at`. (Where Newton lands on
        the other stable branch by itself, because the one it left has ended at a fold, the jump
        is not flagged.)
    """
    n = len(data)
    B1, B2 = np.empty(n), np.empty(n)
    system = system_of(params)
    states = np.empty((n, 2 * system.core.m))
    jump = np.zeros(n, dtype=bool)
    for d in ("up", "down"):
        idx = np.flatnonzero(data.direction == d)
        idx = idx[np.argsort(data.omega[idx], kind="stable")]
        if d == "down":
            idx = idx[::-1]
        prev = None  # (state, B2) of the previous point of this sweep
        for i in idx:
            w = float(data.omega[i])
            point = None
            if warm is not None:
                point = _symmetric_point(system, w, warm[i], measure)
            if point is None:
                point = _symmetric_point(system, w, None if prev is None else prev[0], measure)
            if point is None:
                # Newton failed or found an unstable orbit: the sweep jumps.
                fallback = periodic_orbit(params, w, state0=None if prev is None else prev[0],
                                          symmetric=system.symmetric)
                orbit = _jump_target(params, w, prev[1] if prev is not None else fallback.B2)
                point = (*_amp(orbit, measure), orbit.state0, orbit.B2)
                jump[i] = prev is not None
            B1[i], B2[i], states[i] = point[0], point[1], point[2]
            prev = (point[2], point[3])
    return B1, B2, states, jump


_FIRST = np.array([1.0])


def _symmetric_point(system, w: float, y0, measure: str):
    """(B1, B2, state0, B2 half peak-to-peak) of the stable orbit Newton finds from y0, or None.

    On a symmetric screen the same orbit as :func:`vffs_mj.exact.periodic.periodic_orbit` with
    ``symmetric=True``, at a third of its cost: an orbit with y(t + T/2) = -y(t) has its extremes
    and its first harmonic on half a period (the odd harmonics' integrals over the two halves are
    equal), and its multipliers are the squares of the eigenvalues of the half-period monodromy
    (:func:`newton`). A screen without the symmetry (gravity) shoots on the full period.
    """
    pmap = PeriodMap(system, w)
    screen = system.screen
    i, j = screen.main, screen.relative
    y, G, _, ok, _ = newton(pmap, pmap.guess() if y0 is None else y0, symmetric=system.symmetric)
    if not ok:
        return None
    if system.symmetric:
        if np.max(np.abs(np.linalg.eigvals(-G)) ** 2) >= 1.0 - STABILITY_MARGIN:
            return None
        _, _, segments = pmap.core.run(y, 0.0, 0.5 * pmap.T, True)
        hi, lo, coef = pmap.core.measures(segments, ks=_FIRST)
        pp = (max(hi[i], -lo[i]), max(hi[j], -lo[j]))
        coef = 2.0 * np.asarray(coef)
    else:
        if np.max(np.abs(np.linalg.eigvals(G))) >= 1.0 - STABILITY_MARGIN:
            return None
        _, _, segments = pmap.core.run(y, 0.0, pmap.T, True)
        hi, lo, coef = pmap.core.measures(segments, ks=_FIRST)
        pp = (0.5 * (hi[i] - lo[i]), 0.5 * (hi[j] - lo[j]))
        coef = np.asarray(coef)
    if measure == "pp":
        return pp[0], pp[1], y, pp[1]
    return 2.0 * abs(coef[i, 0]), 2.0 * abs(coef[j, 0]), y, pp[1]
