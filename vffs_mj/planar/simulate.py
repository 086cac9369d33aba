"""The planar screen's MJCF model (``mjcf/planar/``) run at one frequency: ``vffs simulate`` with a
planar config (issue #23 item 5).

The run starts on the exact periodic orbit (the steady state, :func:`~vffs_mj.planar.exact.planar_orbit`)
or from rest, and records every step of MuJoCo's RK4 (:class:`~vffs_mj.planar.marching.MujocoStepper`,
96 or more steps a period) in the coordinates q = (x1, w1, theta1, x2, w2, theta2) of
:mod:`vffs_mj.planar.model`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError
from ..params import Params
from ..protocol import Result
from ..results import TIME_SERIES_COLUMNS

__all__ = ["PlanarTimeSeries", "planar_simulate", "PLANAR_TIME_SERIES_COLUMNS"]

PLANAR_TIME_SERIES_COLUMNS = ("main_normal_mm", "main_pitch_mrad", "floating_normal_mm", "floating_pitch_mrad")
"""The columns of a planar ``simulation.csv`` after :data:`~vffs_mj.results.TIME_SERIES_COLUMNS`
(the frames' centres of mass: normal displacements, pitch); one ``panelN_N`` column per panel follows."""


@dataclass(frozen=True, eq=False)
class PlanarTimeSeries(Result):
    """One MuJoCo run of the planar screen at a fixed frequency, sampled after every step.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``simulation.csv``
    (the 2-DOF file's columns, then :data:`PLANAR_TIME_SERIES_COLUMNS`, then one column a panel) and
    ``simulation.png``. Made by :func:`planar_simulate`.

    Parameters
    ----------
    time : ndarray (n,)
        Time since the start of the run [s].
    q, v : ndarray (n, 6)
        The coordinates (x1, w1, theta1, x2, w2, theta2) [m, m, rad, m, m, rad] and their rates.
    panel_forces : ndarray (n, P)
        Tension of each panel [N], k_p max(h_p . q - e_p, 0) of MuJoCo's coordinates (the linearized
        stretch; MuJoCo's own tendons see the finite rotations, 2.6 mrad at most on paper-planar).
    exciter_force : ndarray (n,)
        m0 r w^2 sin(w t) [N].
    omega : float
        Excitation frequency w [rad/s].
    params : Params
        The planar screen.
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    panel_forces: np.ndarray
    exciter_force: np.ndarray
    omega: float
    params: Params = field(repr=False)

    CSV_NAME = "simulation.csv"
    PNG_NAME = "simulation.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``simulation.csv``."""
        return (*TIME_SERIES_COLUMNS, *PLANAR_TIME_SERIES_COLUMNS,
                *(f"panel{k + 1}_N" for k in range(self.panel_forces.shape[1])))

    def table(self) -> np.ndarray:
        """The columns of ``simulation.csv`` as one array (rows: samples), in its units."""
        q, v = self.q, self.v
        total = self.panel_forces.sum(axis=1) if self.panel_forces.size else np.zeros(len(self.time))
        return np.column_stack([self.time, q[:, 0] * 1e3, q[:, 3] * 1e3, total, self.exciter_force, v[:, 0] * 1e3,
                                v[:, 3] * 1e3, q[:, 1] * 1e3, q[:, 2] * 1e3, q[:, 4] * 1e3, q[:, 5] * 1e3,
                                self.panel_forces])

    def table_rows(self) -> list[dict]:
        """The rows of ``simulation.csv`` as formatted text."""
        columns = self.table_columns()
        return [dict(zip(columns, (f"{x:.9g}" for x in row))) for row in self.table()]

    def summary(self) -> str:
        """The ranges of x2 and of the main frame's pitch over the second half of the run."""
        n = len(self.time) // 2
        x2, th = self.q[n:, 3] * 1e3, self.q[n:, 2] * 1e3
        return (f"w = {self.omega:g} rad/s, {len(self.time)} steps over {self.time[-1]:.4g} s: over the second half, "
                f"x2 in [{x2.min():.3f}, {x2.max():.3f}] mm, main frame pitch in [{th.min():.3f}, {th.max():.3f}] mrad\n")

    def plot(self, ax=None):
        """x1 and x2, the normal motions and the pitches, the panels' forces, against time.

        Parameters
        ----------
        ax : sequence of three matplotlib Axes, optional
            Where to draw (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes

        fig, ax = new_axes(ax, 3, 1, figsize=(9, 7.5), sharex=True)
        t = self.time
        ax[0].plot(t, self.q[:, 0] * 1e3, label="x1 (main frame, along the deck)")
        ax[0].plot(t, self.q[:, 3] * 1e3, label="x2 (relative, along the deck)")
        ax[0].set_ylabel("along [mm]")
        ax[1].plot(t, self.q[:, 1] * 1e3, label="w1 (main frame, normal)")
        ax[1].plot(t, self.q[:, 4] * 1e3, label="w2 (floating frame, normal)")
        twin = ax[1].twinx()
        twin.plot(t, self.q[:, 2] * 1e3, "k--", lw=0.8, label="main frame pitch")
        twin.plot(t, self.q[:, 5] * 1e3, "k:", lw=0.8, label="floating frame pitch")
        twin.set_ylabel("pitch [mrad]")
        ax[1].set_ylabel("normal [mm]")
        for k in range(self.panel_forces.shape[1]):
            ax[2].plot(t, self.panel_forces[:, k] / 1e3, lw=0.8, label=f"panel {k + 1}")
        ax[2].set_ylabel("panel force [kN]")
        ax[2].set_xlabel("time [s]")
        ax[0].legend(loc="upper right", fontsize=7)
        ax[1].legend(loc="upper left", fontsize=7)
        twin.legend(loc="upper right", fontsize=7)
        if self.panel_forces.shape[1] <= 10 and self.panel_forces.shape[1]:
            ax[2].legend(loc="upper right", fontsize=7, ncol=2)
        for a in ax:
            a.grid(alpha=0.3)
        fig.suptitle(f"the planar screen in MuJoCo at w = {self.omega:g} rad/s")
        return fig

    def __repr__(self) -> str:
        return (f"<PlanarTimeSeries: {len(self.time)} steps over {self.time[-1]:.4g} s at w = {self.omega:g} rad/s, "
                f"{self.panel_forces.shape[1]} panels>")


def planar_simulate(params: Params, omega: float, duration: float, from_rest: bool = False) -> PlanarTimeSeries:
    """Run the planar MJCF model at one frequency for a whole number of periods.

    Parameters
    ----------
    params : Params
        A planar screen (``params.planar`` set).
    omega : float
        Excitation frequency w [rad/s].
    duration : float
        Length of the run [s], rounded up to whole periods 2 pi / w.
    from_rest : bool, optional
        Start from rest (the MJCF's rest position, static sag included with gravity) instead of on
        the exact periodic orbit. Default False: the run starts in the steady state.

    Returns
    -------
    PlanarTimeSeries
        Every step of the run (the first sample one step after the start).

    Raises
    ------
    ParamError
        For a screen that is not planar, a frequency or duration that is not positive.
    """
    from .exact import planar_orbit
    from .marching import MujocoStepper
    from .model import planar_model

    if not params.is_planar:
        raise ParamError("planar_simulate needs a planar screen (a [planar] table, or preset 'paper-planar')")
    if not (math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: the excitation frequency must be positive [rad/s]")
    if not (math.isfinite(duration) and duration > 0):
        raise ParamError(f"duration = {duration!r}: must be positive [s]")
    model = planar_model(params)
    stepper = MujocoStepper(model)
    stepper.start(omega)
    periods = max(1, math.ceil(duration * omega / (2 * math.pi) - 1e-9))
    y = np.zeros(12) if from_rest else planar_orbit(params, omega).state0.copy()
    Q, V = [], []
    for _ in range(periods):
        y, (q, v) = stepper.period(y, True)
        Q.append(q)
        V.append(v)
    q, v = np.concatenate(Q), np.concatenate(V)
    T = 2 * math.pi / omega
    time = np.arange(1, len(q) + 1) * (T / stepper.n)
    forces = model.panel_forces(q @ model.rows.T) if model.n_panels else np.zeros((len(q), 0))
    exciter = params.screen.unbalance * omega**2 * np.sin(omega * time)
    return PlanarTimeSeries(time=time, q=q, v=v, panel_forces=forces, exciter_force=exciter, omega=float(omega),
                            params=params)
