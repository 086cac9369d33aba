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

__all__ = ["DEFAULT_EPS", "MujocoPeriodMap", "mujoco_map_family", "mujoco_continuation", "shooting_point"]


def mujoco_map_family(params, settings: MujocoSettings | None = None, eps: float = DEFAULT_EPS,
                      central: bool = True, nthread: int = 2):
    """A function w -> MujocoPeriodMap on one model (the family the continuation follows)."""
    stepper = Stepper(build(params, drive="force"), settings or MujocoSettings())

    def make(omega):
        return MujocoPeriodMap(stepper, omega, eps=eps, central=central, nthread=nthread)

    return make


def mujoco_continuation(params, omega_min: float, omega_max: float,
                        settings: MujocoSettings | None = None, continuation=None, eps: float = DEFAULT_EPS):
    """The MuJoCo model's periodic orbits continued in w over [omega_min, omega_max].

    The continuation of :func:`vffs_mj.exact.continuation.continue_frequency` (its predictor-corrector
    and event detection) on :class:`MujocoPeriodMap`, with corner steps on (the fixed-step
    integration of the panels' kink makes the curve piecewise smooth), a step floor of 1e-5
    and a corrector tolerance of 1e-7 (the difference Jacobian is good to ~1e-5). When the curve stops
    early, the curve traced so far is returned (``complete=False``, ``message`` says where).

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
        return continue_frequency(params, omega_min, omega_max, settings=st, period_map=make)
    except SimulationError as exc:
        if getattr(exc, "partial", None) is None:
            raise
        return exc.partial
