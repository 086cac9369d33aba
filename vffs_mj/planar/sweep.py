"""Frequency sweeps of the planar screen by every method, as one result with its files and plots.

``sweep.csv`` has the columns of the 2-DOF model's (:data:`vffs_mj.results.CSV_COLUMNS`; x1 and x2
are the main frame's and the relative along-deck displacements at the centres of mass, the
columns that do not apply left empty) followed by the planar ones
(:func:`vffs_mj.planar.measures.measure_columns`: per place, frame and direction, the pitch, the
panels' force range and the foundation forces); ``panels.csv`` has one row per panel and
frequency. Methods: ``periodic`` (the exact orbits, continued, with stability and events),
``analytic`` (the equivalent linearization, one stiffness per dead zone), ``mujoco`` and
``newmark`` (stepped-sine sweeps up and down).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import Interrupted, ParamError, warn
from ..files import write_table
from ..params import Params
from ..protocol import Result
from ..results import BIFURCATION_COLUMNS, CSV_COLUMNS, bifurcation_row
from .measures import Motion, OrbitMeasures, measure_columns, measure_motion, orbit_motion
from .model import PLACES

__all__ = ["PLANAR_METHODS", "PANEL_COLUMNS", "PlanarSweepResult", "planar_sweep"]

PLANAR_METHODS = ("analytic", "periodic", "mujoco", "newmark")
PANEL_COLUMNS = ("method", "direction", "omega_rad_s", "branch", "panel", "stretch_amplitude_mm", "peak_force_N",
                 "stretched_fraction")
"""Columns of ``panels.csv``: one row per panel, frequency and solution."""


@dataclass(frozen=True, eq=False)
class PlanarRow:
    """One solution on a sweep: its 2-DOF columns, its measures and the panels'."""

    method: str
    direction: str
    omega: float
    values: dict
    measures: OrbitMeasures
    stable: bool | None = None
    index: int = 0  # the solution's rank at its frequency (0: smallest B2)
    motion: Motion | None = field(default=None, repr=False)  # one period of it


@dataclass(frozen=True, eq=False)
class PlanarSweepResult(Result):
    """The planar screen's sweep: rows of every method, the exact curve's events.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``sweep.csv`` (the
    2-DOF file's columns, then the planar measures), ``panels.csv``, ``bifurcations.csv``,
    ``sweep.png``, ``trajectories.png``, ``deck.png`` and ``panel_forces.png``. Made by
    :func:`planar_sweep`.

    Parameters
    ----------
    params : Params
        The planar screen.
    rows : tuple of PlanarRow
        One row per solution: method, direction, frequency, the 2-DOF columns and the measures of
        :mod:`vffs_mj.planar.measures`.
    bifurcations : tuple of (str, Bifurcation)
        The events of the exact curve (and their method).
    """

    params: Params = field(repr=False)
    rows: tuple
    bifurcations: tuple = ()

    CSV_NAME = "sweep.csv"
    PNG_NAME = "sweep.png"

    @property
    def n_isolation(self) -> int:
        """The number of isolation springs (their foundation-force columns)."""
        return len(self.params.planar.isolation_along)

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``sweep.csv``: ``CSV_COLUMNS``, then the planar measures."""
        return (*CSV_COLUMNS, *measure_columns(self.n_isolation))

    def table_rows(self) -> list[dict]:
        """The rows of ``sweep.csv``, one per solution."""
        out = []
        for r in self.rows:
            row = {"method": r.method, "direction": r.direction, "omega_rad_s": f"{r.omega:.9g}",
                   "freq_hz": f"{r.omega / (2 * math.pi):.9g}", **r.values}
            m = r.measures
            if len(m.peak_force):
                row["F_panel_N"] = float(m.peak_force.max())
                row["stretched_fraction"] = float(m.stretched_fraction.max())
            row.update({k: f"{v:.9g}" for k, v in m.row().items()})
            out.append(row)
        return out

    def panel_rows(self) -> list[dict]:
        """Rows of ``panels.csv`` (:data:`PANEL_COLUMNS`)."""
        out = []
        for r in self.rows:
            m = r.measures
            for p in range(len(m.peak_force)):
                out.append({"method": r.method, "direction": r.direction, "omega_rad_s": f"{r.omega:.9g}",
                            "branch": r.index, "panel": p + 1, "stretch_amplitude_mm": f"{m.stretch[p] * 1e3:.9g}",
                            "peak_force_N": f"{m.peak_force[p]:.9g}",
                            "stretched_fraction": f"{m.stretched_fraction[p]:.6g}"})
        return out

    def other_files(self, out: Path) -> list[Path]:
        """``panels.csv`` and, with exact rows, ``bifurcations.csv`` in ``out``."""
        out = Path(out)
        files = [write_table(out / "panels.csv", PANEL_COLUMNS, self.panel_rows())]
        if any(m == "periodic" for m, _ in self.bifurcations) or self.method_rows("periodic"):
            files.append(write_table(out / "bifurcations.csv", BIFURCATION_COLUMNS,
                                     [bifurcation_row(m, b) for m, b in self.bifurcations]))
        return files

    def write(self, out, plot: bool = True) -> list[Path]:
        """Write the tables and, with ``plot``, the four figures into ``out``; returns the paths.

        Without ``plot``, figures left from an earlier run are removed.
        """
        written = super().write(out, plot=plot)
        out = Path(out)
        from ..files import save_figure
        from .plotting import plot_deck, plot_panel_forces, plot_trajectories

        extra = (("trajectories.png", plot_trajectories), ("deck.png", plot_deck),
                 ("panel_forces.png", plot_panel_forces))
        for name, fn in extra:
            if plot:
                import matplotlib.pyplot as plt

                fig = fn(self)
                try:
                    written.append(save_figure(fig, out / name))
                finally:
                    plt.close(fig)
            else:
                (out / name).unlink(missing_ok=True)
        return written

    def method_rows(self, method: str, direction: str | None = None) -> list:
        """The rows of one method (and direction: ``up``, ``down``, ``grid``, ``""``)."""
        return [r for r in self.rows if r.method == method and (direction is None or r.direction == direction)]

    def reference_rows(self) -> list:
        """The exact grid rows where there are, else the first method's."""
        rows = self.method_rows("periodic", "grid")
        return rows or list(self.rows)

    def operating_row(self, omega: float | None = None):
        """The row the trajectory plots show: the stable exact orbit (or the first row) nearest to ``omega``
        (default: the grid frequency nearest 0.85 x the highest natural frequency below the grid's top)."""
        rows = self.reference_rows()
        if omega is None:
            ws = np.array([r.omega for r in rows])
            omega = float(ws.min() + 0.75 * (ws.max() - ws.min()))
        stable = [r for r in rows if r.stable is not False] or rows
        return min(stable, key=lambda r: (abs(r.omega - omega), r.index))

    def plot(self, ax=None):
        """B1 and B2 against w for every method, the exact curve dashed where unstable.

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_sweep

        return plot_sweep(self, ax=ax)

    def plot_trajectories(self, omega: float | None = None):
        """The trajectories of both frames at the feed end, the centre and the discharge end
        (``trajectories.png``), at the row nearest ``omega`` [rad/s] (default: :meth:`operating_row`'s).

        Parameters
        ----------
        omega : float, optional
            The frequency [rad/s] whose orbit is drawn.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_trajectories

        return plot_trajectories(self, omega)

    def plot_deck(self):
        """The amplitudes along and normal to the deck at the three places against w (``deck.png``).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_deck

        return plot_deck(self)

    def plot_panel_forces(self, omega: float | None = None):
        """Each panel's peak force as bars at the row nearest ``omega`` (``panel_forces.png``).

        Parameters
        ----------
        omega : float, optional
            The frequency [rad/s] (default: :meth:`operating_row`'s).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_panel_forces

        return plot_panel_forces(self, omega)

    def summary(self) -> str:
        """Per method: its rows, the largest B1 and where; the exact curve's events."""
        lines = []
        for method in PLANAR_METHODS:
            rows = self.method_rows(method)
            if not rows:
                continue
            top = max(rows, key=lambda r: r.values.get("B1_raw", 0.0))
            lines.append(f"{method}: {len(rows)} rows; largest B1 {top.values['B1_raw'] * 1e3:.4g} mm at "
                         f"w = {top.omega:.4g} rad/s (B2 {top.values['B2_raw'] * 1e3:.4g} mm)")
        r = self.operating_row()
        m = r.measures
        lines.append(f"at w = {r.omega:.4g} rad/s ({r.method}): pitch main {m.pitch[0] * 1e3:.3g} mrad, floating "
                     f"{m.pitch[1] * 1e3:.3g} mrad; main frame along/normal [mm]: " + ", ".join(
                         f"{p} {m.places[(p, 'main')]['along'] * 1e3:.3g}/{m.places[(p, 'main')]['normal'] * 1e3:.3g}"
                         for p in PLACES))
        for kind in ("fold", "grazing", "period_doubling", "neimark_sacker", "symmetry_breaking"):
            events = [b for _, b in self.bifurcations if b.type == kind]
            if events:
                lines.append(f"{kind}: " + ", ".join(f"{b.omega:.4f}" for b in events) + " rad/s")
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        methods = sorted({r.method for r in self.rows})
        return f"<PlanarSweepResult: {len(self.rows)} rows of {', '.join(methods)}; {len(self.bifurcations)} events>"


def _harmonic(omega, t, x):
    """Amplitude and phase lag (behind sin w t) of the first harmonic of the samples x (n,)."""
    c = (x * np.exp(-1j * omega * t)).mean()
    B = 2 * abs(c)
    beta = -np.angle(1j * c)
    return B, float(beta + 2 * math.pi if beta <= -math.pi else beta)


def _values(motion: Motion, B1=None, B2=None, **extra) -> dict:
    q, t, w = motion.q, motion.t, motion.omega
    half = lambda x: 0.5 * (x.max() - x.min())  # noqa: E731
    B1 = half(q[:, 0]) if B1 is None else B1
    B2 = half(q[:, 3]) if B2 is None else B2
    h1, b1 = _harmonic(w, t, q[:, 0])
    h2, b2 = _harmonic(w, t, q[:, 3])
    return {"B1_mm": f"{B1 * 1e3:.9g}", "B2_mm": f"{B2 * 1e3:.9g}", "beta1_rad": f"{b1:.9g}", "beta2_rad": f"{b2:.9g}",
            "B1_h1_mm": f"{h1 * 1e3:.9g}", "B2_h1_mm": f"{h2 * 1e3:.9g}", "B1_raw": B1, "B2_raw": B2,
            "a1_g": "", **extra}


def _periodic_rows(system, omega, progress) -> tuple[list, tuple]:
    from .exact import PlanarPeriodMap, planar_curve

    curve = planar_curve(system.params, omega, system=system)
    c = curve.continuation
    lo, hi = float(np.min(omega)), float(np.max(omega))
    rows = []
    for w, y0 in zip(c.omega, c.state0):
        if not lo <= w <= hi:
            continue
        o = PlanarPeriodMap(system, float(w)).orbit(y0)
        rows.append(_orbit_row(system, o, "", 0))
    for w, orbits in zip(curve.omega, curve.orbits):
        for k, o in enumerate(orbits):
            rows.append(_orbit_row(system, o, "grid", k))
        if progress:
            progress()
    events = tuple(("periodic", b) for b in c.bifurcations if lo <= b.omega <= hi)
    return rows, events


def _orbit_row(system, o, direction, index) -> PlanarRow:
    motion = orbit_motion(system, o)
    vals = _values(motion, B1=o.B1, B2=o.B2, branch="stable" if o.stable else "unstable",
                   stable=str(o.stable).lower(), max_multiplier=f"{o.max_multiplier:.9g}")
    vals.update({"B1_h1_mm": f"{o.B1_h1 * 1e3:.9g}", "B2_h1_mm": f"{o.B2_h1 * 1e3:.9g}",
                 "beta1_rad": f"{o.beta1:.9g}", "beta2_rad": f"{o.beta2:.9g}"})
    return PlanarRow(method="periodic", direction=direction, omega=o.omega, values=vals,
                     measures=measure_motion(system.model, motion), stable=o.stable, index=index, motion=motion)


def _analytic_rows(model, omega, progress) -> list:
    from .linearization import el_curve, linear_response

    rows = []
    for w, sols in zip(omega, el_curve(model, omega)):
        for k, S in enumerate(sols):
            X = linear_response(model, float(w), S if len(S) else None)
            t = np.arange(720) * (2 * math.pi / w / 720)
            E = np.exp(1j * w * t)
            q = (np.outer(E, X)).imag
            v = (np.outer(1j * w * E, X)).imag
            a = -w * w * q
            motion = Motion(omega=float(w), t=t, q=q, v=v, a=a)
            vals = _values(motion, B1=abs(X[0]), B2=abs(X[3]))
            rows.append(PlanarRow(method="analytic", direction="", omega=float(w), values=vals,
                                  measures=measure_motion(model, motion), index=k, motion=motion))
        if progress:
            progress()
    return rows


def _marching_rows(model, omega, method, directions, progress) -> list:
    from .marching import MujocoStepper, NewmarkStepper, stepped_sweep

    stepper = (MujocoStepper if method == "mujoco" else NewmarkStepper)(model)
    rows = []
    for d in directions:
        points: list = []
        try:
            stepped_sweep(stepper, omega, d, progress=progress, out=points)
        except KeyboardInterrupt:
            rows.extend(_point_row(model, method, d, p) for p in points)
            raise Interrupted(rows) from None
        rows.extend(_point_row(model, method, d, p) for p in points)
    return rows


def _point_row(model, method, direction, p) -> PlanarRow:
    vals = _values(p.motion, converged=str(p.converged).lower(), periods=p.periods, steady="transient",
                   response="period-1" if p.converged else "")
    return PlanarRow(method=method, direction=direction, omega=p.omega, values=vals,
                     measures=measure_motion(model, p.motion), motion=p.motion)


def planar_sweep(params: Params, omega, method: str = "periodic", direction: str = "both",
                 progress: bool = False) -> PlanarSweepResult:
    """The planar screen's amplitude-frequency curves and designer's measures on the grid ``omega`` [rad/s].

    Parameters
    ----------
    params : Params
        A planar screen (``Params.preset("paper-planar")``).
    omega : array_like
        Frequencies [rad/s].
    method : {"periodic", "analytic", "mujoco", "newmark", "all"}
    direction : {"up", "down", "both"}
        Of the time-marching methods.
    progress : bool
        A progress bar on stderr.

    Returns
    -------
    PlanarSweepResult

    Raises
    ------
    ParamError
        For a method the planar model does not have.
    Interrupted
        On Ctrl-C, with the rows that finished.
    """
    from ..progress import Progress
    from .exact import PlanarSystem

    omega = np.sort(np.atleast_1d(np.asarray(omega, dtype=float)))
    methods = PLANAR_METHODS if method == "all" else (method,)
    for m in methods:
        if m not in PLANAR_METHODS:
            raise ParamError(f"method '{m}': the planar screen has {', '.join(PLANAR_METHODS)}, all")
    directions = ("up", "down") if direction == "both" else (direction,)
    if params.planar.exciter_drive != "force":
        warn(f"planar.exciter_drive = {params.planar.exciter_drive!r}: a sweep prescribes the exciter's speed, so it "
             "runs the force drive (the rotors at a constant speed); planar_simulate runs the rotors on their motors")
    system = PlanarSystem(params)
    rows: list = []
    events: tuple = ()
    total = sum(len(omega) * (len(directions) if m in ("mujoco", "newmark") else 1) for m in methods)
    bar = Progress(total, "planar sweep") if progress else None
    tick = bar.advance if bar else None
    try:
        for m in methods:
            if m == "periodic":
                r, events = _periodic_rows(system, omega, tick)
                rows += r
            elif m == "analytic":
                rows += _analytic_rows(system.model, omega, tick)
            else:
                rows += _marching_rows(system.model, omega, m, directions, tick)
    except Interrupted as exc:
        rows += list(exc.partial or [])
        raise Interrupted(PlanarSweepResult(params=params, rows=tuple(rows), bifurcations=events)) from None
    except KeyboardInterrupt:
        raise Interrupted(PlanarSweepResult(params=params, rows=tuple(rows), bifurcations=events)
                          if rows else None) from None
    finally:
        if bar:
            bar.close()
    bad = [r for r in rows if r.values.get("converged") == "false"]
    if bad:
        warn(f"planar {bad[0].method}: {len(bad)} point(s) not converged at the cap, e.g. w = {bad[0].omega:.2f} rad/s "
             "(converged=false in sweep.csv)")
    return PlanarSweepResult(params=params, rows=tuple(rows), bifurcations=events)

