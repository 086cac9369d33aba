"""What a designer reads off a periodic motion of the planar screen, at the feed end, the centre and
the discharge end of each frame, for each panel and at each isolation spring.

The measures are taken from one period sampled at :data:`SAMPLES` instants (the exact orbit's
closed form, or the last period of a time integration): amplitudes are half the peak-to-peak
(the extremes refined by a parabola through three samples), the trajectory's ellipse is that of
its first harmonic (the singular values of [a b] for d(t) = a cos(w t) + b sin(w t) + ..., its
major axis' angle to the deck in (-pi/2, pi/2]), the acceleration is the largest modulus of the
acceleration vector over the period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..peaks import refined_maxima
from ..physics import G as GRAVITY
from .model import FRAMES, PLACES, PlanarModel

__all__ = ["SAMPLES", "PLACE_QUANTITIES", "Motion", "OrbitMeasures", "measure_motion", "orbit_motion",
           "place_columns", "measure_columns", "axis_spread"]

SAMPLES = 720
"""Samples of the period the measures are taken from."""

PLACE_QUANTITIES = (("along", "mm"), ("normal", "mm"), ("major", "mm"), ("minor", "mm"), ("angle", "rad"),
                    ("a", "g"))
"""Per place and frame: amplitudes along and normal to the deck, the ellipse's half-axes and angle
to the deck, the peak acceleration."""


def place_columns() -> tuple[str, ...]:
    """``feed_main_along_mm``, ..., ``discharge_floating_a_g``: the sweep.csv columns of the places."""
    return tuple(f"{place}_{frame}_{q}_{unit}" for place in PLACES for frame in FRAMES for q, unit in PLACE_QUANTITIES)


def measure_columns(n_isolation: int) -> tuple[str, ...]:
    """Every planar column of sweep.csv, in order."""
    return (*place_columns(), "main_pitch_mrad", "floating_pitch_mrad", "panel_force_max_N", "panel_force_min_N",
            *(f"foundation{i + 1}_{d}_N" for i in range(n_isolation) for d in ("along", "normal")))


@dataclass(frozen=True, eq=False)
class Motion:
    """One period of the planar screen's motion: t (n,) [s], q, v, a (n, 6) in the coordinates of
    :mod:`vffs_mj.planar.model`."""

    omega: float
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


@dataclass(frozen=True, eq=False)
class OrbitMeasures:
    """The measures of one periodic motion (module docstring), SI units.

    Attributes
    ----------
    omega : float
    places : dict
        (place, frame) -> dict of along, normal, major, minor [m], angle [rad], a [m/s^2].
    pitch : ndarray (2,)
        Pitch amplitude of each frame [rad].
    stretch : ndarray (P,)
        Each panel's stretch amplitude, half the peak-to-peak of h_p . q [m].
    peak_force : ndarray (P,)
        Each panel's largest tension [N].
    stretched_fraction : ndarray (P,)
        The fraction of the period each panel pulls.
    foundation : ndarray (I, 2)
        The largest force along and normal to the deck at each isolation spring [N].
    """

    omega: float
    places: dict
    pitch: np.ndarray
    stretch: np.ndarray
    peak_force: np.ndarray
    stretched_fraction: np.ndarray
    foundation: np.ndarray

    def row(self) -> dict:
        """The planar columns of sweep.csv (:func:`measure_columns`), in their units."""
        scale = {"mm": 1e3, "rad": 1.0, "g": 1.0 / GRAVITY}
        out = {}
        for place in PLACES:
            for frame in FRAMES:
                d = self.places[(place, frame)]
                for q, unit in PLACE_QUANTITIES:
                    out[f"{place}_{frame}_{q}_{unit}"] = d[q] * scale[unit]
        out["main_pitch_mrad"], out["floating_pitch_mrad"] = (float(v) * 1e3 for v in self.pitch)
        out["panel_force_max_N"] = float(self.peak_force.max()) if len(self.peak_force) else 0.0
        out["panel_force_min_N"] = float(self.peak_force.min()) if len(self.peak_force) else 0.0
        for i, (fa, fn) in enumerate(self.foundation):
            out[f"foundation{i + 1}_along_N"], out[f"foundation{i + 1}_normal_N"] = float(fa), float(fn)
        return out


def _half_range(x: np.ndarray) -> np.ndarray:
    """Half the peak-to-peak of each column of a periodic sample, the extremes refined."""
    X = np.atleast_2d(np.asarray(x).T)
    return 0.5 * (refined_maxima(X, periodic=True) + refined_maxima(-X, periodic=True))


def _ellipse(omega: float, t: np.ndarray, d: np.ndarray):
    """Half-axes and the major axis' angle to the deck of the first harmonic of d (n, 2)."""
    phase = np.exp(-1j * omega * t)
    D = 2.0 * (d * phase[:, None]).mean(axis=0)  # d ~ Re(D e^{i w t})
    A = np.column_stack([D.real, -D.imag])
    U, sv, _ = np.linalg.svd(A)
    angle = math.atan2(U[1, 0], U[0, 0])
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return float(sv[0]), float(sv[1]), angle


def axis_spread(angles) -> float:
    """The spread of trajectory axes' angles [rad]: the narrowest arc that holds them all, axes
    being lines (an angle and that angle + pi are the same axis): pi less the widest gap between
    neighbouring axes, in [0, pi (1 - 1/n)] for n angles.

    Angles of -89 and +89 degrees are two axes 2 degrees apart, not 178: the largest minus the
    smallest would wrap at +-90 degrees.
    """
    a = np.sort(np.mod(np.asarray(angles, dtype=float), math.pi))
    if a.size < 2:
        return 0.0
    gaps = np.diff(np.concatenate([a, [a[0] + math.pi]]))
    return float(math.pi - gaps.max())


def accelerations(model: PlanarModel, omega: float, t, q, v) -> np.ndarray:
    """q'' from the equations of motion, M q'' = f w^2 sin(w t) + weight - C v - K q - sum_p h_p F_p."""
    rhs = (np.outer(np.sin(omega * np.asarray(t)), model.forcing) * omega**2 + model.weight - v @ model.C.T
           - q @ model.K.T - model.generalised_panel_force(q))
    return np.linalg.solve(model.M, rhs.T).T


def measure_motion(model: PlanarModel, motion: Motion) -> OrbitMeasures:
    """The :class:`OrbitMeasures` of one period of motion of ``model``."""
    w, t, q, v, a = motion.omega, motion.t, motion.q, motion.v, motion.a
    places = {}
    for place in PLACES:
        for f, frame in enumerate(FRAMES):
            G = model.place(place, f)
            d, acc = q @ G.T, a @ G.T
            along, normal = _half_range(d)
            major, minor, angle = _ellipse(w, t, d)
            places[(place, frame)] = dict(along=float(along), normal=float(normal), major=major, minor=minor,
                                          angle=angle, a=float(np.sqrt((acc**2).sum(axis=1)).max()))
    pitch = _half_range(q[:, [2, 5]])
    stretch = q @ model.rows.T
    force = model.panel_forces(stretch)
    n_p = model.n_panels
    foundation = np.zeros((len(model.isolation), 2))
    for i, G in enumerate(model.isolation):
        F = (q @ G.T) * model.isolation_stiffness + (v @ G.T) * model.isolation_damping
        foundation[i] = np.abs(F).max(axis=0)
    return OrbitMeasures(omega=w, places=places, pitch=np.asarray(pitch, dtype=float).reshape(2),
                         stretch=_half_range(stretch) if n_p else np.zeros(0),
                         peak_force=force.max(axis=0) if n_p else np.zeros(0),
                         stretched_fraction=(stretch > model.slack).mean(axis=0) if n_p else np.zeros(0),
                         foundation=foundation)


def orbit_motion(system, orbit, n: int = SAMPLES) -> Motion:
    """One period of an exact :class:`~vffs_mj.planar.exact.PlanarOrbit`, from its closed form."""
    from ..exact import kernel
    from .exact import PlanarPeriodMap

    pmap = PlanarPeriodMap(system, orbit.omega)
    _, _, segs = pmap.core.run(orbit.state0, 0.0, pmap.T, True)
    r, t0, t1, c = segs
    t = np.arange(n) * (pmap.T / n)
    core = system.core
    Y, _ = kernel.api.sample_states(r, t0, t1, c, pmap.omega, core.lam, core.V, core.static, pmap.core.Y, t)
    m = core.m
    q, v = Y[:, :m], Y[:, m:]
    return Motion(omega=orbit.omega, t=t, q=q, v=v, a=accelerations(system.model, orbit.omega, t, q, v))
