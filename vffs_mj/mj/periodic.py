"""Periodic orbits of the MuJoCo screen model: its period map, continuation, and shooting points.

:class:`~vffs_mj.mj.engine.MujocoPeriodMap` (defined next to the stepper it runs on) is
one period of ``mujoco.rollout`` from a state (x1, x2, v1, v2) at exciter phase 0 (a :class:`vffs_mj.marching.shooting.DifferenceMap`: the monodromy is a difference
quotient, the perturbed states batched in one rollout call across threads). The continuation
of :mod:`vffs_mj.exact.continuation` runs on it (:func:`mujoco_continuation`), and the stepped sweeps
use it to shoot each point (:func:`shooting_point`).
"""

from __future__ import annotations

from .engine import MujocoPeriodMap, MujocoSettings, Stepper, shooting_point
from .model import build
from ..marching.shooting import DEFAULT_EPS

__all__ = ["DEFAULT_EPS", "MujocoPeriodMap", "mujoco_map_family", "mujoco_continuation", "refine_stability",
           "shooting_point", "PAIR_WIDTH", "SAME_ORBIT", "REFINE_FACTOR"]


def mujoco_map_family(params, settings: MujocoSettings | None = None, eps: float = DEFAULT_EPS,
                      central: bool = True, nthread: int = 2):
    """A function w -> MujocoPeriodMap on one model (the family the continuation follows)."""
    stepper = Stepper(build(params, drive="force"), settings or MujocoSettings())

    def make(omega):
        return MujocoPeriodMap(stepper, omega, eps=eps, central=central, nthread=nthread)

    return make


def mujoco_continuation(params, omega_min: float, omega_max: float,
                        settings: MujocoSettings | None = None, continuation=None, eps: float = DEFAULT_EPS,
                        refine: bool = True):
    """The MuJoCo model's periodic orbits continued in w over [omega_min, omega_max].

    The continuation of :func:`vffs_mj.exact.continuation.continue_frequency` (its predictor-corrector
    and event detection) on :class:`MujocoPeriodMap`, with corner steps on (the fixed-step
    integration of the panels' kink makes the curve piecewise smooth), a step floor of 1e-5
    and a corrector tolerance of 1e-7 (the difference Jacobian is good to ~1e-5). When the curve stops
    early, the curve traced so far is returned (``complete=False``, ``message`` says where). With
    ``refine`` (the default) the step's own fold pairs are flagged and their orbits' stability
    taken at a finer step (:func:`refine_stability`).

    Returns
    -------
    ContinuationResult
    """
    from ..exact.continuation import ContinuationSettings, continue_frequency
    from ..errors import SimulationError

    st = continuation or ContinuationSettings(ds_min=1e-5, max_angle=0.5, tol=1e-7, rel_residual=1e-9,
                                              corner_steps=True)
    make = mujoco_map_family(params, settings, eps=eps)
    try:
        curve = continue_frequency(params, omega_min, omega_max, settings=st, period_map=make)
    except SimulationError as exc:
        if getattr(exc, "partial", None) is None:
            raise
        curve = exc.partial
    return refine_stability(curve, make) if refine else curve


PAIR_WIDTH = 0.02
"""Two consecutive folds of the MuJoCo curve are a pair it may not resolve only when they lie
closer than this in w, relative (and closer than :data:`SAME_ORBIT` in B2). The step's pairs
measured on the strong case are at most 6.1e-4 of w apart (48 steps a period); its true folds
9.95 rad/s."""

SAME_ORBIT = 1e-2
"""Two orbits whose B2 differ by less than this, relative, are not told apart by the MuJoCo model
at its default step: twice its largest B2 error against the exact orbits with panel contact
(4.2e-3, docs/guide/mujoco-periodic.md). The step's fold pairs on the strong case differ by 0.04 %
and 0.65 % in B2, its true folds by 27 %; the stable and the unstable orbit at 120.56 rad/s by 3.3 %."""

REFINE_FACTOR = 4
"""The refined orbits' steps a period, in multiples of the curve's (48 -> 192)."""


def refine_stability(curve, make, factor: int = REFINE_FACTOR, width: float = PAIR_WIDTH,
                     same: float = SAME_ORBIT):
    """The MuJoCo curve with the fold pairs its time step does not resolve flagged, and the
    stability of their orbits taken at a finer step.

    Why: RK4 at a fixed step integrates the panels' kink (x2 = +-e) with stages on either side of
    it, so the period map is only piecewise smooth in the state and the frequency. Near a fold,
    where the curve is vertical, such a corner can turn the curve back and forth: small Z-shaped
    fold pairs that the exact curve does not have, each flipping the stability of the segment
    between its two folds. They are the step's: on the strong case, 100-130 rad/s, the two pairs
    lie at 121.234/121.245 and 120.522/120.595 rad/s with 48 steps a period, at 121.247/121.254 and
    121.071/121.100 with 96, at 121.251/121.255 and 121.207/121.212 with 192, shrinking onto the
    upper fold (121.2549 exact) as the step falls (``analysis/mujoco_periodic.py --folds``).

    What: two consecutive folds closer than ``width`` in w and ``same`` in B2 (relative) are two
    orbits the model does not tell apart: pairs of them, the closest in B2 first, become
    ``fold_unresolved`` events (their ``detail`` says why), and the curve keeps the folds it
    resolves. Each orbit between such a pair's outer sides (the nearest orbits a pair's width
    from its folds: the MuJoCo stability changes a point or two from where w turns) is solved
    again by Newton from its state at ``factor`` times the steps a period; where that finds an
    orbit within ``same`` in B2, its multipliers give the orbit's ``stable``, ``max_multiplier``
    and ``multipliers``, elsewhere it takes the outer sides' stability (NaN multipliers) when they
    agree. Near a true fold the finer step may land on either of its two close orbits: the
    stability there, within the model's resolution of the fold, is not claimed.

    Returns
    -------
    ContinuationResult
        ``curve`` with these changes (the amplitudes and states are the curve's own).
    """
    import dataclasses

    import numpy as np

    from ..exact.periodic import STABILITY_MARGIN, newton

    stable = np.array(curve.stable, bool)
    maxm = np.array(curve.max_multiplier, float)
    mults = np.array(curve.multipliers)
    events = list(curve.bifurcations)
    w = np.asarray(curve.omega, float)

    def finer(k):
        """(stable, multipliers) of orbit k at the finer step, or None where it has none."""
        coarse = make(float(w[k]))
        fine = type(coarse)(coarse.stepper, float(w[k]), eps=coarse.eps, central=coarse.central,
                            nthread=coarse.nthread, n=factor * coarse.n)
        y, J, _, ok, residual = newton(fine, np.asarray(curve.state0[k], float), tol=1e-9, max_iter=12)
        if not (ok or residual <= 1e-9):  # the continuation's own residual bound (rel_residual)
            return None
        x2 = fine.trajectories(y[None, :], fine.n)[0, :, fine.pair[1]]
        if abs(0.5 * (x2.max() - x2.min()) - curve.B2[k]) > same * curve.B2[k]:
            return None  # another orbit: this one has no counterpart at the finer step
        mu = np.linalg.eigvals(J)
        mu = mu[np.argsort(-np.abs(mu))]
        return bool(np.abs(mu[0]) < 1.0 - STABILITY_MARGIN), mu

    while True:
        folds = [i for i, b in enumerate(events) if b.type == "fold"]
        pairs = sorted((abs(events[i].B2 - events[j].B2) / max(events[i].B2, events[j].B2), i, j)
                       for i, j in zip(folds[:-1], folds[1:])
                       if abs(events[i].omega - events[j].omega) < width * events[i].omega)
        pairs = [p for p in pairs if p[0] < same]
        if not pairs:
            break
        dB, i, j = pairs[0]
        gap = abs(events[i].omega - events[j].omega)
        for m in (i, j):
            events[m] = dataclasses.replace(
                events[m], type="fold_unresolved", stability_change=False,
                detail=f"one of two folds {gap:.3g} rad/s and {100 * dB:.2g} % in B2 apart, which the "
                       f"{make(events[m].omega).n}-step integration does not tell apart (its orbits' error is about "
                       f"half of {100 * same:g} %): its step's, not the screen's")
        first, last = events[i].index + 1, events[j].index
        before = next((k for k in range(first - 1, -1, -1) if abs(w[k] - events[i].omega) >= gap), None)
        after = next((k for k in range(last + 1, len(w)) if abs(w[k] - events[j].omega) >= gap), None)
        if before is None or after is None:
            continue
        outside = stable[before] if stable[before] == stable[after] else None
        for k in range(before + 1, after):
            got = finer(k)
            if got is not None:
                stable[k], maxm[k], mults[k] = got[0], float(np.abs(got[1][0])), got[1][:mults.shape[1]]
            elif outside is not None:
                stable[k], maxm[k], mults[k] = outside, np.nan, np.nan
    return dataclasses.replace(curve, stable=stable, max_multiplier=maxm, multipliers=mults,
                               bifurcations=tuple(events))
