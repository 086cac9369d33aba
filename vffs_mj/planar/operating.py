"""The planar screen at its operating point: what :func:`vffs_mj.design` asks of a screen model.

:class:`PlanarDesignModel` has the interface of :class:`vffs_mj.sizing.targets.ScreenDesignModel`
on the planar screen's exact orbits (:mod:`vffs_mj.planar.exact`): Newton shooting on the
12-state period map, the continuation in a parameter and in w, every orbit at a frequency, and
an orbit's quantities, which are the planar columns of ``sweep.csv``
(:func:`~vffs_mj.planar.measures.measure_columns`: the amplitudes, ellipses and accelerations
at the feed end, the centre and the discharge end of each frame, the pitch, the panels' force
range, the foundation forces) after B1_mm and B2_mm. So ``vffs design --preset paper-planar
--target feed_main_a_g=4.5 --vary planar.exciter_along=-0.3:0.3`` finds where the exciter must
sit for a peak acceleration of 4.5 g at the feed end.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParamError
from ..exact.periodic import newton
from ..params import Params
from .exact import PlanarPeriodMap, PlanarSystem, planar_continuation, planar_continue_parameter, planar_curve
from .measures import measure_columns, measure_motion, orbit_motion

__all__ = ["PlanarDesignModel", "design_columns"]


def design_columns(params: Params) -> tuple[str, ...]:
    """The quantities a planar design may target: B1_mm, B2_mm and the planar sweep.csv columns."""
    return ("B1_mm", "B2_mm", *measure_columns(len(params.planar.isolation_along)))


class PlanarDesignModel:
    """The planar screen as :func:`vffs_mj.design` uses it (the methods of
    :class:`~vffs_mj.sizing.targets.ScreenDesignModel`).

    Parameters
    ----------
    params : Params
        A planar screen; the varied parameter takes other values in the calls.

    Attributes
    ----------
    columns : tuple of str
        :func:`design_columns`.
    shown : tuple of str
        The summary's quantities: B1_mm, B2_mm, the feed end's peak acceleration and the
        largest panel force.
    """

    shown = ("B1_mm", "B2_mm", "feed_main_a_g", "panel_force_max_N")

    def __init__(self, params: Params):
        if not params.is_planar:
            raise ParamError("PlanarDesignModel needs a planar screen (a [planar] table, preset 'paper-planar')")
        self.columns = design_columns(params)
        self._systems: dict = {}

    def system(self, params: Params) -> PlanarSystem:
        """The :class:`PlanarSystem` of ``params`` (kept: its regions' modes are computed once)."""
        key = repr(params)
        if key not in self._systems:
            if len(self._systems) > 64:
                self._systems.clear()
            self._systems[key] = PlanarSystem(params)
        return self._systems[key]

    def quantities(self, params: Params, omega: float, state0) -> dict:
        """B1_mm, B2_mm and the planar measures of the orbit through ``state0`` (column units)."""
        system = self.system(params)
        orbit = self.orbit(params, omega, state0)
        q = {"B1_mm": orbit.B1 * 1e3, "B2_mm": orbit.B2 * 1e3}
        q.update(measure_motion(system.model, orbit_motion(system, orbit)).row())
        return q

    def orbit(self, params: Params, omega: float, state0):
        """The :class:`~vffs_mj.planar.exact.PlanarOrbit` through ``state0``."""
        return PlanarPeriodMap(self.system(params), omega).orbit(np.asarray(state0, dtype=float))

    def solve(self, params: Params, omega: float, guess) -> tuple[np.ndarray, bool]:
        """Newton shooting on the full period map from ``guess``: (state at phase 0, converged)."""
        y, _, _, ok, _ = newton(PlanarPeriodMap(self.system(params), omega), guess, symmetric=False)
        return y, ok

    def scale(self, params: Params, omega: float) -> np.ndarray:
        """The period map's weights: 1 on the coordinates, 1/w on the velocities."""
        return np.concatenate([np.ones(6), np.full(6, 1.0 / omega)])

    def orbits_at(self, params: Params, omega: float) -> list:
        """Every orbit of the continued frequency curve at ``omega``."""
        return list(planar_curve(params, [omega], system=self.system(params)).orbits[0])

    def continue_parameter(self, params: Params, key: str, lo: float, hi: float, omega: float, state0=None):
        """:func:`~vffs_mj.planar.exact.planar_continue_parameter` from ``state0``."""
        return planar_continue_parameter(params, key, lo, hi, omega, state0=state0)

    def continue_frequency(self, params: Params, omega_min: float, omega_max: float):
        """:func:`~vffs_mj.planar.exact.planar_continuation` over [``omega_min``, ``omega_max``]."""
        return planar_continuation(params, omega_min, omega_max, system=self.system(params))
