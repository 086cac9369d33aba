"""Extremes of sampled signals, refined by parabolas: the one copy for every amplitude and peak."""

from __future__ import annotations

import numpy as np

__all__ = ["refined_max"]


def refined_max(y, periodic: bool = False) -> float:
    """Largest value of the samples ``y``, refined by a parabola through each local maximum.

    Parameters
    ----------
    y : array_like
        Samples, equally spaced.
    periodic : bool
        The samples cover one period (the end point left out): the first and last samples are
        neighbours, so a maximum at either end is refined too.

    Returns
    -------
    float
        The largest refined value (never below the largest sample).

    Notes
    -----
    Sampled extremes fall short of the true ones by up to 1 - cos(pi/N) of the amplitude
    (1.2e-3 at 64 samples a period); the parabola through a maximum and its two neighbours takes
    that to O(N^-4). Every local maximum is refined and the largest refined value taken: with two
    nearly equal humps a period (the panels' harmonics), refining only the largest sample would
    jump between them as the samples shift by round-off (6e-4 of B1 on the upper branch of
    Fig. 9's strong case).
    """
    z = np.asarray(y, dtype=float)
    best = float(np.max(z))
    if len(z) < 3:
        return best
    if periodic:
        a, b, c = np.roll(z, 1), z, np.roll(z, -1)
    else:
        a, b, c = z[:-2], z[1:-1], z[2:]
    curv = a - 2 * b + c
    top = (b >= a) & (b >= c) & (curv < 0)
    if np.any(top):
        a, b, c, curv = a[top], b[top], c[top], curv[top]
        best = max(best, float(np.max(b - (c - a) ** 2 / (8 * curv))))
    return best
