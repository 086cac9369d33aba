"""Natural frequencies and mode shapes of any screen with its panels slack and stretched (``vffs modes``).

The undamped natural frequencies and mode shapes solve K_s phi = w^2 M phi (scipy's symmetric
generalised eigensolver), K_s the stiffness with the panels slack or stretched
(:meth:`vffs_mj.screens.Screen.slack_stiffness`, :meth:`~vffs_mj.screens.Screen.stretched_stiffness`:
the paper's screen one side's panels, k3 of eq. 10; the planar screen every dead zone on its
stiffer side, the same on the paper's deck). A mode's damping ratio is its modal one,
phi^T C phi / (2 w phi^T M phi) (exact for proportional damping, the usual estimate otherwise: the
screens' damping is light). Each shape is scaled so that its largest component is +1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..params import Params
from ..protocol import Result
from .base import Screen

__all__ = ["MODE_COLUMNS", "Modes", "modes", "natural_frequencies"]

MODE_COLUMNS = ("mode", "omega_rad_s", "freq_hz", "damping_ratio", "state")
"""The first columns of ``modes.csv``; the mode shape's components follow."""


@dataclass(frozen=True, eq=False)
class Modes(Result):
    """The natural frequencies and mode shapes of a screen, slack and stretched.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one row per mode
    (:data:`MODE_COLUMNS`, then the shape's components); ``write(out)`` makes ``modes.csv`` and
    ``modes.png``. Made by :func:`modes`; each parameter is kept as the attribute of the same
    name.

    Parameters
    ----------
    state : tuple of str
        ``slack`` or ``stretched`` per mode.
    omega : ndarray
        Undamped natural frequencies [rad/s], lowest first within each state.
    damping_ratio : ndarray
        Modal damping ratio of each mode, phi^T C phi / (2 w phi^T M phi) [-].
    shapes : ndarray (modes, coordinates)
        Mode shapes, each scaled so that its largest component is +1.
    coordinates : tuple of str
        The shapes' components: x1, x2 (2-DOF) or x1, w1, theta1, x2, w2, theta2 (planar).
    params : Params
        The screen the modes belong to.
    """

    state: tuple
    omega: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    coordinates: tuple
    params: Params = field(repr=False)

    CSV_NAME = "modes.csv"
    PNG_NAME = "modes.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``modes.csv``: :data:`MODE_COLUMNS`, then the coordinates."""
        return (*MODE_COLUMNS, *self.coordinates)

    def table_rows(self) -> list[dict]:
        """The rows of ``modes.csv``: one per mode, numbered from 1 within each state."""
        rows = []
        for i, (st, w, z, phi) in enumerate(zip(self.state, self.omega, self.damping_ratio, self.shapes)):
            k = sum(1 for s in self.state[:i] if s == st) + 1
            rows.append({"mode": k, "omega_rad_s": f"{w:.9g}", "freq_hz": f"{w / (2 * np.pi):.9g}",
                         "damping_ratio": f"{z:.6g}", "state": st,
                         **{c: f"{v:.6g}" for c, v in zip(self.coordinates, phi)}})
        return rows

    def plot(self, ax=None):
        """The mode shapes as bars, one panel per mode (slack state); returns the figure."""
        from ..plotting import new_axes

        slack = [i for i, s in enumerate(self.state) if s == "slack"]
        fig, axes = new_axes(ax, 1, len(slack), figsize=(2.2 * len(slack), 2.6), sharey=True)
        for a, i in zip(axes, slack):
            a.bar(range(len(self.coordinates)), self.shapes[i], color="tab:blue")
            a.set_xticks(range(len(self.coordinates)), self.coordinates, rotation=60, fontsize=7)
            a.set_title(f"{self.omega[i]:.1f} rad/s", fontsize=8)
        axes[0].set_ylabel("mode shape (slack panels)")
        return fig

    def summary(self) -> str:
        """A text table of each mode's state, number, frequency [rad/s and Hz] and damping ratio."""
        lines = [f"{'state':<10} {'mode':>4} {'omega [rad/s]':>14} {'f [Hz]':>8} {'zeta':>8}"]
        for row in self.table_rows():
            lines.append(f"{row['state']:<10} {row['mode']:>4} {float(row['omega_rad_s']):>14.4f} "
                         f"{float(row['freq_hz']):>8.3f} {float(row['damping_ratio']):>8.4f}")
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        n = sum(1 for s in self.state if s == "slack")
        return (f"<Modes: {n} modes of {', '.join(self.coordinates)}; slack "
                + ", ".join(f"{w:.4g}" for w in self.omega[:n]) + " rad/s>")


def _solve(K, M, C):
    w2, V = scipy.linalg.eigh(K, M)
    omega = np.sqrt(np.maximum(w2, 0.0))
    zeta = np.array([(v @ C @ v) / (2 * w * (v @ M @ v)) if w > 0 else np.nan for v, w in zip(V.T, omega)])
    shapes = []
    for v in V.T:
        big = v[np.argmax(np.abs(v))]
        shapes.append(v / big)
    return omega, zeta, np.array(shapes)


def modes(params) -> Modes:
    """The natural frequencies, damping ratios and mode shapes of a screen, slack and stretched.

    Parameters
    ----------
    params : Params or Screen
        The paper's screen (2 coordinates), a planar one (6), any screen model.

    Returns
    -------
    Modes
        The modes with the panels slack, then with them stretched.

    Notes
    -----
    K_s phi = w^2 M phi with the screen's matrices: slack, K (with a slack e = 0 the panels always
    pull, and the slack state has them too); stretched, every dead zone on its stiffer side (the
    paper's screen: one side's panels pulling, K + k3 [0 0; 0 1], eq. 10).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> m = vf.modes(vf.Params.preset("paper"))
    >>> print(m.summary())  # doctest: +SKIP
    """
    screen = params if isinstance(params, Screen) else _screen(params)
    pairs = (("slack", screen.slack_stiffness()), ("stretched", screen.stretched_stiffness()))
    states, omegas, zetas, shapes = [], [], [], []
    for name, K in pairs:
        w, z, s = _solve(K, screen.M, screen.C)
        states += [name] * len(w)
        omegas.append(w)
        zetas.append(z)
        shapes.append(s)
    return Modes(state=tuple(states), omega=np.concatenate(omegas), damping_ratio=np.concatenate(zetas),
                 shapes=np.concatenate(shapes), coordinates=tuple(screen.coordinates), params=screen.params)


def natural_frequencies(params) -> tuple[float, ...]:
    """A screen's undamped natural frequencies with its panels slack [rad/s], lowest first.

    Parameters
    ----------
    params : Params or Screen
        The screen; its panels are left out (the slack regime; with e = 0 they always pull).

    Returns
    -------
    tuple of float
        Every natural frequency of the screen [rad/s]: the paper's two (w_1, w_2), the roots of
        det(K - w^2 M) = 0 with K = diag(k1x, k2x); the planar screen's six.

    See Also
    --------
    modes : The mode shapes and damping ratios, slack and stretched.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> w1, w2 = vf.natural_frequencies(vf.Params.preset("paper"))
    """
    screen = params if isinstance(params, Screen) else _screen(params)
    return tuple(float(w) for w in screen.natural_frequencies())


def _screen(params) -> Screen:
    from . import screen_model

    return screen_model(params)
