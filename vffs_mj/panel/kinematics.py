"""Relative motion of a screen panel's ends and its tension regimes (eq. 5-8)."""

from __future__ import annotations

import numpy as np

__all__ = [
    "ALWAYS_STRETCHED",
    "STRETCHED_AND_SLACK",
    "ALWAYS_SLACK",
    "relative_motion",
    "tension_value",
    "regime",
]

ALWAYS_STRETCHED = "always_stretched"
"""Regime label: Delta L >= 2 A2, the panel pulls throughout the cycle (Section II.B)."""
STRETCHED_AND_SLACK = "stretched_and_slack"
"""Regime label: 0 < Delta L < 2 A2, the panel pulls during part of the cycle (Section II.B)."""
ALWAYS_SLACK = "always_slack"
"""Regime label: Delta L <= 0, the panel never pulls (Section II.B)."""


def relative_motion(a1, alpha1, a3, alpha3):
    """Amplitude and phase of the relative motion x2 = x1 - x3 of the panel's ends (eq. 5-7).

    Parameters
    ----------
    a1, a3 : float or array_like
        Displacement amplitudes of the main and the floating frame's beams [m].
    alpha1, alpha3 : float or array_like
        Their phases [rad], in x = A sin(w t - alpha).

    Returns
    -------
    a2 : ndarray
        Relative amplitude A2 [m] (eq. 6).
    alpha2 : ndarray
        Relative phase alpha2 [rad] in (-pi, pi] (eq. 7).

    Notes
    -----
    A1 sin(w t - a1) - A3 sin(w t - a3) = A2 sin(w t - a2) with
    A2 cos a2 = A1 cos a1 - A3 cos a3 and A2 sin a2 = A1 sin a1 - A3 sin a3 (eq. 6); eq. (7)
    is evaluated with atan2 so that the phase lands in the right quadrant.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> a2, alpha2 = vf.panel.relative_motion(0.002, 0.1, 0.008, 3.0)  # [m], [rad]
    """
    c = np.asarray(a1) * np.cos(alpha1) - np.asarray(a3) * np.cos(alpha3)
    s = np.asarray(a1) * np.sin(alpha1) - np.asarray(a3) * np.sin(alpha3)
    return np.hypot(c, s), np.arctan2(s, c)


def tension_value(a2, alpha2, slack):
    """Tension value Delta L = A2 (1 + sin alpha2) - e of a panel (eq. 8).

    Parameters
    ----------
    a2 : float or array_like
        Relative amplitude A2 [m].
    alpha2 : float or array_like
        Relative phase alpha2 [rad].
    slack : float or array_like
        Slack length e [m]; negative for a panel stretched at x2 = 0.

    Returns
    -------
    ndarray
        Delta L [m] (eq. 8).
    """
    return np.asarray(a2) * (1.0 + np.sin(alpha2)) - np.asarray(slack)


def regime(tension, a2):
    """Regime of a panel from its tension value (Section II.B).

    Parameters
    ----------
    tension : float or array_like
        Tension value Delta L [m] (eq. 8).
    a2 : float or array_like
        Relative amplitude A2 [m].

    Returns
    -------
    ndarray of str
        :data:`ALWAYS_STRETCHED` where Delta L >= 2 A2, :data:`ALWAYS_SLACK` where Delta L <= 0,
        :data:`STRETCHED_AND_SLACK` in between.

    Notes
    -----
    The comparisons are exact; pass values rounded to the resolution you mean (e.g. 1e-12 m)
    when the boundary cases matter, as in the paper's e = -6 mm, A2 = 6 mm (Delta L = 2 A2).

    Examples
    --------
    >>> import math
    >>> import vffs_mj as vf
    >>> dl = vf.panel.tension_value(0.006, math.pi / 2, -0.006)  # A2 = 6 mm, e = -6 mm
    >>> str(vf.panel.regime(dl, 0.006))
    'always_stretched'
    """
    dl = np.asarray(tension, dtype=float)
    a2 = np.asarray(a2, dtype=float)
    out = np.where(dl >= 2.0 * a2, ALWAYS_STRETCHED, STRETCHED_AND_SLACK)
    return np.where(dl <= 0.0, ALWAYS_SLACK, out)
