"""What a designer reads off the planar screen's motion at its measuring points: the feed end, the
centre and the discharge end of each frame, the frames' pitch, the panels' force range and the
force at each isolation spring.

The measuring points lie on the deck, at the beams' anchor height (``planar.beam_normal_main``
and ``planar.beam_normal_floating``: 0.03 m above the centres of mass on ``paper-planar``), at
the fractions -1/2, 0 and +1/2 of the deck length along it (:data:`~vffs_mj.planar.model.PLACES`),
not at the frames' centres of mass. The measures are taken from one period of samples (the exact
orbit's closed form, or the last period of a time integration): amplitudes are half the
peak-to-peak (the extremes refined by a parabola through three samples); the trajectory's ellipse
is that of its first harmonic (the singular values of [a b] for d(t) = a cos(w t) + b sin(w t) +
..., its major axis' angle to the deck in (-pi/2, pi/2]), not of the whole, non-elliptic path;
the acceleration is the largest modulus of the acceleration vector over the period.
``panel_force_min_N`` is the smallest of the panels' peak forces (the least loaded panel's),
``panel_force_max_N`` the largest.
"""

from __future__ import annotations

import math

import numpy as np

from ..peaks import refined_maxima
from ..physics import G as GRAVITY
from .model import FRAMES, PLACES, PlanarModel

__all__ = ["PLACE_QUANTITIES", "place_columns", "measure_columns", "place_measures", "place_motion", "ellipse",
           "ellipse_axes", "first_harmonic", "axis_spread"]

PLACE_QUANTITIES = (("along", "mm"), ("normal", "mm"), ("major", "mm"), ("minor", "mm"), ("angle", "rad"),
                    ("a", "g"))
"""Per place and frame: amplitudes along and normal to the deck, the first harmonic's ellipse's
half-axes and angle to the deck, the peak acceleration."""


def place_columns() -> tuple[str, ...]:
    """``feed_main_along_mm``, ..., ``discharge_floating_a_g``: the sweep.csv columns of the places."""
    return tuple(f"{place}_{frame}_{q}_{unit}" for place in PLACES for frame in FRAMES for q, unit in PLACE_QUANTITIES)


def measure_columns(n_isolation: int) -> tuple[str, ...]:
    """Every planar column of sweep.csv, in order (after the columns every screen has)."""
    return (*place_columns(), "main_pitch_mrad", "floating_pitch_mrad", "panel_force_max_N", "panel_force_min_N",
            *(f"foundation{i + 1}_{d}_N" for i in range(n_isolation) for d in ("along", "normal")))


def _half_range(x: np.ndarray) -> np.ndarray:
    """Half the peak-to-peak of each column of a periodic sample, the extremes refined."""
    X = np.atleast_2d(np.asarray(x).T)
    return 0.5 * (refined_maxima(X, periodic=True) + refined_maxima(-X, periodic=True))


def first_harmonic(omega: float, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The complex first harmonic D of each column of one period of samples x (n, k): x ~ Re(D e^(i w t))."""
    phase = np.exp(-1j * omega * np.asarray(t))
    return 2.0 * (np.asarray(x) * phase[:, None]).mean(axis=0)


def ellipse(omega: float, t: np.ndarray, d: np.ndarray):
    """Half-axes and the major axis' angle to the deck of the first harmonic of d (n, 2) [m, m, rad]."""
    return ellipse_axes(first_harmonic(omega, t, d))


def ellipse_axes(D: np.ndarray):
    """Half-axes and the major axis' angle to the deck of the ellipse Re(D e^(i theta)), D (2,) complex."""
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


def place_motion(model: PlanarModel, place: str, frame: int, q) -> np.ndarray:
    """The displacement (along, normal) of a measuring point over states q (n, 6): (n, 2) [m]."""
    return np.asarray(q) @ model.place(place, frame).T


def place_measures(model: PlanarModel, omega: float, t, q, v, a, peak_force) -> dict:
    """The planar columns (:func:`measure_columns`) of one period of motion, in their units.

    Parameters
    ----------
    model : PlanarModel
    omega : float
        [rad/s].
    t : ndarray (n,)
        Sample times over one period [s].
    q, v, a : ndarray (n, 6)
        Coordinates, rates, accelerations.
    peak_force : ndarray (P,)
        Each panel's peak tension [N].
    """
    scale = {"mm": 1e3, "rad": 1.0, "g": 1.0 / GRAVITY}
    # every sampled signal whose peak a column reads, refined in one pass (refined_maxima)
    signals, shapes = [], []
    places = [(place, f, frame, model.place(place, f)) for place in PLACES for f, frame in enumerate(FRAMES)]
    for _, _, _, G in places:
        d, acc = q @ G.T, a @ G.T
        signals += [d[:, 0], -d[:, 0], d[:, 1], -d[:, 1], np.sqrt((acc ** 2).sum(axis=1))]
    pitch = q[:, [2, 5]]
    signals += [pitch[:, 0], -pitch[:, 0], pitch[:, 1], -pitch[:, 1]]
    for G in model.isolation:
        F = (q @ G.T) * model.isolation_stiffness + (v @ G.T) * model.isolation_damping
        signals += [np.abs(F[:, 0]), np.abs(F[:, 1])]
    peaks = refined_maxima(np.array(signals), periodic=True)
    Q1 = first_harmonic(omega, t, q)  # a point's first harmonic is G Q1: one transform for every place
    out: dict[str, float] = {}
    for k, (place, f, frame, G) in enumerate(places):
        up_a, down_a, up_n, down_n, acc = peaks[5 * k:5 * k + 5]
        major, minor, angle = ellipse_axes(G @ Q1)
        values = dict(along=0.5 * (up_a + down_a), normal=0.5 * (up_n + down_n), major=major, minor=minor,
                      angle=angle, a=acc)
        for name, unit in PLACE_QUANTITIES:
            out[f"{place}_{frame}_{name}_{unit}"] = float(values[name]) * scale[unit]
    j = 5 * len(places)
    out["main_pitch_mrad"] = 0.5 * float(peaks[j] + peaks[j + 1]) * 1e3
    out["floating_pitch_mrad"] = 0.5 * float(peaks[j + 2] + peaks[j + 3]) * 1e3
    out["panel_force_max_N"] = float(np.max(peak_force)) if len(peak_force) else 0.0
    out["panel_force_min_N"] = float(np.min(peak_force)) if len(peak_force) else 0.0
    for i in range(len(model.isolation)):
        fa, fn = peaks[j + 4 + 2 * i:j + 6 + 2 * i]
        out[f"foundation{i + 1}_along_N"], out[f"foundation{i + 1}_normal_N"] = float(fa), float(fn)
    return out
