"""Extremes of sampled signals, refined by parabolas: the one copy for every amplitude and peak."""

from __future__ import annotations

import numpy as np

__all__ = ["refined_max", "refined_maxima"]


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
    return float(refined_maxima(np.asarray(y, dtype=float)[None, :], periodic)[0])


_DENSE = 4096
"""Arrays of at most this many samples are refined at every sample (the candidates' search costs
more than it saves on them)."""


def refined_maxima(rows, periodic: bool = False) -> np.ndarray:
    """:func:`refined_max` of every row of a 2-D array at once: the largest refined value of each.

    Only the samples that can refine above the row's largest sample are refined: a parabola
    through a local maximum b and its neighbours a, c peaks at most (b - min(a, c)) / 4 above b,
    so the candidates are the samples within a quarter of the row's largest step of its largest
    sample (every local maximum that could win is among them).
    """
    Z = np.asarray(rows, dtype=float)
    best = Z.max(axis=1)
    r, n = Z.shape
    if n < 3:
        return best
    if Z.size <= _DENSE:  # a few short rows: every sample at once costs less than finding candidates
        if periodic:  # the neighbours before and after, wrapping round
            a, b, c = np.concatenate((Z[:, -1:], Z[:, :-1]), axis=1), Z, np.concatenate((Z[:, 1:], Z[:, :1]), axis=1)
        else:
            a, b, c = Z[:, :-2], Z[:, 1:-1], Z[:, 2:]
        curv = a - 2 * b + c
        top = (b >= a) & (b >= c) & (curv < 0)
        refined = np.where(top, b - (c - a) ** 2 / (8 * np.where(top, curv, -1.0)), -np.inf)
        return np.maximum(best, refined.max(axis=1))
    step = np.abs(np.diff(Z, axis=1))
    reach = step.max(axis=1)
    if periodic:
        reach = np.maximum(reach, np.abs(Z[:, 0] - Z[:, -1]))
    ri, ci = np.nonzero(Z >= (best - 0.25 * reach)[:, None])
    if not periodic:  # the ends have one neighbour: not refined
        inner = (ci > 0) & (ci < n - 1)
        ri, ci = ri[inner], ci[inner]
    a, b, c = Z[ri, (ci - 1) % n], Z[ri, ci], Z[ri, (ci + 1) % n]
    curv = a - 2 * b + c
    top = (b >= a) & (b >= c) & (curv < 0)
    if not np.any(top):
        return best
    ri, a, b, c, curv = ri[top], a[top], b[top], c[top], curv[top]
    out = best.copy()
    np.maximum.at(out, ri, b - (c - a) ** 2 / (8 * curv))
    return out
