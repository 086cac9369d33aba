"""The bed's map and Monte Carlo: bed runs on the screen over a grid of parameters or their scatter.

The exact orbits' map and Monte Carlo (:mod:`vffs_mj.sizing.maps`, :mod:`vffs_mj.sizing.robustness`)
solve the empty screen, or the screen with its ``[load]``; they cannot say how the feed rate or the
particles' friction move the transport, the bed's depth or the screening. These do: every cell of
the grid and every sample of the scatter is one bed on the screen (:func:`vffs_mj.bed`,
``deck="screen"``), with the varied values set in the parameters' ``[bed]`` table
(:class:`~vffs_mj.params.BedParams`: ``bed.feed_rate``, ``bed.density``, ``bed.friction``,
``bed.restitution``, ``bed.contact_time``) or in any other table (``panels.slack``: the screen
the bed rides). Each run is one task of :func:`vffs_mj.sizing.maps.run_rows`: in this process, on a
local Dask cluster or on a scheduler, the same values wherever it runs (every run is seeded, the
same seed for every cell and sample: the differences between them are the parameters', not the
feed's draws).

A bed run costs minutes, not the milliseconds of an orbit: a 2 s run on ``paper-planar`` at 100
rad/s takes 1-2 minutes on one core (docs/guide/bed.md), so a map is a few cells (``--duration``
and ``--warmup`` shorten each) and a Monte Carlo a few tens of samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..checks import frequency, grid, integer
from ..errors import Interrupted, ParamError, SimulationError, warn
from ..files import write_atomic
from ..params import Params
from ..particles.screen_result import SCREEN_SUMMARY_COLUMNS
from ..protocol import Result
from .forms import as_scatters, as_vary
from .robustness import HeldSamples

__all__ = ["BED_STUDY_COLUMNS", "BedRuns", "BedMap", "BedRobust", "bed_map", "bed_map_cases", "bed_robust",
           "bed_robust_cases", "bed_cell"]

BED_STUDY_COLUMNS = SCREEN_SUMMARY_COLUMNS[SCREEN_SUMMARY_COLUMNS.index("bed_mass_kg"):]
"""The quantities of each cell or sample: the columns of ``bed_summary.csv`` from ``bed_mass_kg``
on (:data:`~vffs_mj.particles.screen_result.SCREEN_SUMMARY_COLUMNS`; the case's columns before it are
the study's parameters and :class:`BedRuns`)."""

SHOWN = ("transport_velocity_m_s", "w2_mm", "screening_efficiency")
"""The quantities the study's picture shows."""


@dataclass(frozen=True)
class BedRuns:
    """How each bed of a study runs: :func:`vffs_mj.bed`'s arguments that are not parameters.

    Each field is the argument of the same name (``deck="screen"``); the defaults are ``vffs bed``'s.

    Parameters
    ----------
    duration : float
        Each run's length [s] after the warm-up.
    warmup : float or None
        The empty screen's march before the bed [s]; None: the frames' settling time.
    sizes, fractions : tuple of float or None
        The size classes [m] and their mass fractions (None: 2.5 and 8 mm, 20 / 80 %).
    start : {"full", "empty"}
        The deck covered at the start, or empty.
    seed : int
        The random stream of every run (sizes, feed places, passage draws).
    timestep : float or None
        The time step [s]; None: the largest stable one of each run's contact.
    empty : bool
        Also march the empty screen beside each run (the ``*_empty_*`` columns).
    """

    duration: float = 2.0
    warmup: float | None = None
    sizes: tuple | None = None
    fractions: tuple | None = None
    start: str = "full"
    seed: int = 1
    timestep: float | None = None
    empty: bool = True

    def kwargs(self) -> dict:
        """The keyword arguments of :func:`vffs_mj.bed` for one run."""
        return dict(deck="screen", duration=self.duration, warmup=self.warmup, sizes=self.sizes,
                    fractions=self.fractions, start=self.start, seed=self.seed, timestep=self.timestep,
                    empty=self.empty)


def _check_case(params: Params, omega: float, runs: BedRuns) -> None:
    """Every check of one run before any work (:func:`vffs_mj.particles.result.screen_case`)."""
    from ..particles.result import screen_case

    if not isinstance(runs, BedRuns):
        raise ParamError(f"runs = {runs!r}: must be a BedRuns", "runs")
    if runs.warmup is not None and not (isinstance(runs.warmup, (int, float)) and math.isfinite(runs.warmup)
                                        and 0.0 <= runs.warmup <= 600.0):
        raise ParamError(f"warmup = {runs.warmup!r}: must be in [0, 600] s", "warmup")
    screen_case(params, omega, sizes=runs.sizes, fractions=runs.fractions, start=runs.start, seed=runs.seed,
                duration=runs.duration, timestep=runs.timestep)


def bed_cell(params: Params, omega: float, runs: BedRuns) -> dict:
    """One bed run's :data:`BED_STUDY_COLUMNS` (NaN everywhere when the run diverged: a
    :class:`SimulationError`); a Ctrl-C in this process ends it as a ``KeyboardInterrupt`` for
    :func:`~vffs_mj.sizing.maps.run_rows` to keep the finished runs."""
    from ..particles.result import bed

    try:
        row = bed(params, omega, **runs.kwargs()).summary_row()
    except SimulationError:
        return {c: math.nan for c in BED_STUDY_COLUMNS}
    except Interrupted:
        raise KeyboardInterrupt from None
    return {c: float(row[c]) for c in BED_STUDY_COLUMNS}


def _run_beds(cases, label: str, scheduler, workers, progress) -> tuple[list, bool]:
    """Every case's :func:`bed_cell` on :func:`~vffs_mj.sizing.maps.run_rows` with a progress bar:
    (the rows, None where an interrupt left a run undone; whether one did). Warns for diverged runs."""
    from ..progress import Progress
    from .maps import run_rows

    bar = Progress(len(cases), label, enabled=progress)
    interrupted = False
    try:
        outs = run_rows(bed_cell, cases, scheduler=scheduler, workers=workers, progress=bar)
    except Interrupted as exc:
        outs, interrupted = exc.partial, True
    finally:
        bar.close()
    diverged = sum(1 for r in outs if r is not None and all(math.isnan(r[c]) for c in BED_STUDY_COLUMNS))
    if diverged:
        warn(f"{diverged} of {len(cases)} bed runs diverged (MuJoCo's BADQACC): their rows are NaN; a smaller time "
             "step (timestep) may carry them")
    return outs, interrupted


@dataclass(frozen=True)
class BedMap(Result):
    """The bed's quantities over a grid of one or two parameters at one frequency.

    A result of the protocol of :mod:`vffs_mj.protocol`: one row per cell; ``write(out)`` makes
    ``map.csv`` (``key2``, ``key1``, then :data:`BED_STUDY_COLUMNS`), ``map.nc`` and ``map.png``, the
    names of the orbits' map (:class:`~vffs_mj.sizing.maps.DesignMap`). Made by :func:`bed_map`.

    Parameters
    ----------
    params : Params
        The screen and bed the grid starts from.
    omega : float
        w [rad/s].
    key1, key2 : str
        The parameters (``key2`` None for a map along one parameter).
    values1, values2 : ndarray
        Their grids [SI] (``values2`` of length 1, NaN, without ``key2``).
    data : dict of str -> ndarray
        Each of :data:`BED_STUDY_COLUMNS`, shape (len(values2), len(values1)); NaN in cells an
        interrupt left uncomputed or whose run diverged.
    runs : BedRuns
        How each cell ran.
    finished : ndarray of bool or None
        Which cells were computed, for a map cut short by Ctrl-C; None for a complete map.
    """

    params: Params
    omega: float
    key1: str
    key2: str | None
    values1: np.ndarray
    values2: np.ndarray
    data: dict
    runs: BedRuns = field(default_factory=BedRuns)
    finished: np.ndarray | None = None

    CSV_NAME = "map.csv"
    PNG_NAME = "map.png"

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied parameters, the rows' first."""
        return (self.key1,) if self.key2 is None else (self.key2, self.key1)

    @property
    def partial(self) -> bool:
        """Whether an interrupt left cells uncomputed."""
        return self.finished is not None and not bool(np.all(self.finished))

    @property
    def cells_finished(self) -> np.ndarray:
        """Which cells (shape of the grid) were computed."""
        shape = (len(self.values2), len(self.values1))
        return np.ones(shape, bool) if self.finished is None else np.asarray(self.finished, bool).reshape(shape)

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``map.csv``: the parameters, then :data:`BED_STUDY_COLUMNS`."""
        return (*self.keys, *BED_STUDY_COLUMNS)

    def rows(self) -> list[dict]:
        """``map.csv``: one row per finished cell."""
        rows = []
        done = self.cells_finished
        for j, v2 in enumerate(self.values2):
            for i, v1 in enumerate(self.values1):
                if not done[j, i]:
                    continue
                row = {self.key1: f"{v1:.9g}"}
                if self.key2 is not None:
                    row[self.key2] = f"{v2:.9g}"
                row.update({c: float(self.data[c][j, i]) for c in BED_STUDY_COLUMNS})
                rows.append(row)
        return rows

    def to_xarray(self):
        """An ``xarray.Dataset`` with the parameters as coordinates."""
        import xarray as xr

        if self.key2 is None:
            ds = xr.Dataset({c: ((self.key1,), self.data[c][0]) for c in BED_STUDY_COLUMNS},
                            coords={self.key1: self.values1})
        else:
            ds = xr.Dataset({c: ((self.key2, self.key1), self.data[c]) for c in BED_STUDY_COLUMNS},
                            coords={self.key1: self.values1, self.key2: self.values2})
        ds.attrs.update(omega_rad_s=self.omega, study="bed on the screen", duration_s=float(self.runs.duration),
                        seed=int(self.runs.seed))
        if self.partial:
            ds.attrs.update(partial=1, cells_finished=int(self.cells_finished.sum()))
        return ds

    def other_files(self, out: Path) -> list[Path]:
        """``map.nc`` (NetCDF 3 through scipy)."""
        ds = self.to_xarray()
        return [write_atomic(out / "map.nc", lambda tmp: ds.to_netcdf(tmp, engine="scipy"))]

    def plot(self, ax=None):
        """:data:`SHOWN` over the grid: lines along ``key1`` (w2 with the empty screen's dashed), one
        per row; heatmaps for two parameters with more than one row. Returns the Figure."""
        from ..plotting import plot_bed_study

        return plot_bed_study(self, SHOWN, axes=ax)

    def summary_text(self) -> str:
        """The cells and the range of :data:`SHOWN` over them."""
        n = int(self.cells_finished.sum())
        grid_text = (f"{self.key1}" if self.key2 is None else f"{self.key1} x {self.key2}")
        lines = [f"the bed on the screen over {grid_text}: {n} cells at w = {self.omega:g} rad/s, "
                 f"{self.runs.duration:g} s each"]
        for c in SHOWN:
            z = self.data[c][self.cells_finished]
            if np.isfinite(z).any():
                lines.append(f"{c}: {np.nanmin(z):.4g} to {np.nanmax(z):.4g}")
        return "\n".join(lines) + "\n"

    def summary(self) -> str:
        """As :meth:`summary_text`."""
        return self.summary_text()

    def __repr__(self) -> str:
        partial = ", partial" if self.partial else ""
        return f"<BedMap {' x '.join(self.keys)}: {self.data[BED_STUDY_COLUMNS[0]].size} cells at w = {self.omega:g} rad/s{partial}>"


def bed_map_cases(params: Params, omega: float, vary, runs: BedRuns):
    """The grid of :func:`bed_map` and every cell's run, checked: ((key1, values1, key2, values2),
    cells as (row, column), the arguments of :func:`bed_cell` of each)."""
    omega = frequency(omega)
    if isinstance(vary, str) or not isinstance(vary, (list, tuple)) or len(vary) not in (1, 2):
        raise ParamError(f"vary = {vary!r}: give one or two, e.g. ['bed.feed_rate=0.5:5:4', "
                         "'bed.friction=0.3:0.7:3']", "vary")
    grids = []
    for v in vary:
        key, lo, hi, n = as_vary(v, params, need_n=True, bed=True)
        grids.append((key, grid(np.linspace(lo, hi, n), "vary", f"SI unit of {key}")))
    if len(grids) == 2 and grids[0][0] == grids[1][0]:
        raise ParamError(f"vary: the two parameters must differ (both are '{grids[0][0]}')", "vary")
    (key1, values1), (key2, values2) = grids if len(grids) == 2 else (grids[0], (None, np.array([math.nan])))
    cells = [(j, i) for j in range(len(values2)) for i in range(len(values1))]
    cases = []
    for j, i in cells:
        changes = {key1: float(values1[i])}
        if key2 is not None:
            changes[key2] = float(values2[j])
        p = params.replace(**changes)
        _check_case(p, omega, runs)
        cases.append((p, float(omega), runs))
    return (key1, values1, key2, values2), cells, cases


def bed_map(params: Params, omega: float, vary, runs: BedRuns | None = None, scheduler: str | None = None,
            workers: int | None = None, progress: bool = False) -> BedMap:
    """The bed on the screen over a grid of one or two parameters at ``omega``: one run a cell.

    ``vf.bed_map(vf.Params.preset("paper-planar"), 100.0, ["bed.feed_rate=0.5:5:4"],
    vf.BedRuns(duration=1.0))``.

    Parameters
    ----------
    params : Params
        A planar screen (``Params.preset("paper-planar")``); its ``[bed]`` table the bed's values.
    omega : float
        w [rad/s].
    vary : one or two of str or (str, float, float, int)
        ``"KEY=MIN:MAX:N"`` or ``(KEY, MIN, MAX, N)`` each, any key :meth:`Params.replace` takes,
        ``bed.*`` included; the first is the map's x axis.
    runs : BedRuns, optional
        How each cell runs (:class:`BedRuns`: 2 s after the frames' settling time by default).
    scheduler, workers
        Where the cells run (:func:`vffs_mj.sizing.maps.run_rows`): a scheduler's address, or a local
        cluster of ``workers`` processes (-1: one per core), or this process (None or 0).
    progress : bool
        A progress bar on stderr (one step a cell).

    Returns
    -------
    BedMap

    Raises
    ------
    ParamError
        For a grid it cannot accept, the same key twice, a screen that is not planar, or a cell
        whose bed :func:`vffs_mj.bed` would refuse (all checked before any run).
    Interrupted
        On Ctrl-C; ``partial`` is the map of the finished cells (``finished``), or None.

    Warns
    -----
    VffsWarning
        For cells whose run diverged (their row is NaN).
    """
    omega = frequency(omega)
    runs = BedRuns() if runs is None else runs
    (key1, values1, key2, values2), cells, cases = bed_map_cases(params, omega, vary, runs)
    outs, interrupted = _run_beds(cases, "bed map", scheduler, workers, progress)
    shape = (len(values2), len(values1))
    data = {c: np.full(shape, np.nan) for c in BED_STUDY_COLUMNS}
    finished = np.zeros(shape, bool)
    for (j, i), row in zip(cells, outs):
        if row is not None:
            finished[j, i] = True
            for c in BED_STUDY_COLUMNS:
                data[c][j, i] = row[c]
    result = BedMap(params=params, omega=float(omega), key1=key1, key2=key2, values1=values1, values2=values2,
                    data=data, runs=runs, finished=finished if interrupted else None)
    if interrupted:
        raise Interrupted(result if finished.any() else None)
    return result


@dataclass(frozen=True)
class BedRobust(HeldSamples, Result):
    """The bed on the screen over a seeded scatter of parameters: one run a sample.

    A result of the protocol of :mod:`vffs_mj.protocol`: one row per sample (``sample``, the drawn
    parameters, then :data:`BED_STUDY_COLUMNS`); ``write(out)`` makes ``robust.csv`` and
    ``robust.png``, the names of the orbits' Monte Carlo. Made by :func:`bed_robust`.

    Parameters
    ----------
    params : Params
        The nominal screen and bed.
    omega : float
        w [rad/s].
    scatters : tuple of Scatter
        The spread of each scattered parameter.
    values : ndarray (n, len(scatters))
        The drawn parameters of the held samples [SI].
    rows : tuple of dict
        :data:`BED_STUDY_COLUMNS` of each held sample.
    seed : int
        The draw's seed (each run's own stream is ``runs.seed``).
    runs : BedRuns
        How each sample ran.
    index : ndarray of int or None
        The held samples' numbers in the draw, for a run cut short by Ctrl-C; None otherwise.
    requested : int or None
        The samples asked for, for a run cut short; None otherwise.
    """

    params: Params
    omega: float
    scatters: tuple
    values: np.ndarray
    rows: tuple
    seed: int
    runs: BedRuns = field(default_factory=BedRuns)
    index: np.ndarray | None = None
    requested: int | None = None

    CSV_NAME = "robust.csv"
    PNG_NAME = "robust.png"

    def column(self, name: str) -> np.ndarray:
        """One of :data:`BED_STUDY_COLUMNS` over the samples."""
        if name not in BED_STUDY_COLUMNS:
            raise ParamError(f"column '{name}': allowed: {', '.join(BED_STUDY_COLUMNS)}", "name")
        return np.array([r[name] for r in self.rows], float)

    def table_columns(self) -> tuple[str, ...]:
        """``sample``, the scattered parameters, then :data:`BED_STUDY_COLUMNS`."""
        return ("sample", *(s.key for s in self.scatters), *BED_STUDY_COLUMNS)

    def table_rows(self) -> list[dict]:
        """``robust.csv``: one row per held sample."""
        out = []
        for k, (vals, row) in enumerate(zip(self.values, self.rows)):
            r = {"sample": int(self.samples[k])}
            r.update({s.key: float(v) for s, v in zip(self.scatters, vals)})
            r.update(row)
            out.append(r)
        return out

    def summary_text(self) -> str:
        """The samples and the mean and standard deviation of :data:`SHOWN`."""
        lines = [f"the bed on the screen over the scatter of {', '.join(s.key for s in self.scatters)}: "
                 f"{len(self.rows)} samples at w = {self.omega:g} rad/s, {self.runs.duration:g} s each"]
        for c in SHOWN:
            z = self.column(c)
            z = z[np.isfinite(z)]
            if z.size:
                lines.append(f"{c}: mean {z.mean():.4g}, std {z.std(ddof=1) if z.size > 1 else 0.0:.3g} "
                             f"({z.min():.4g} to {z.max():.4g})")
        return "\n".join(lines) + "\n"

    def summary(self) -> str:
        """As :meth:`summary_text`."""
        return self.summary_text()

    def plot(self, ax=None):
        """Each of :data:`SHOWN` against the first scattered parameter, one point a sample. Returns the
        Figure."""
        from ..plotting import plot_bed_study

        return plot_bed_study(self, SHOWN, axes=ax)

    def __repr__(self) -> str:
        partial = ", partial" if self.partial else ""
        return f"<BedRobust {len(self.rows)} samples at w = {self.omega:g} rad/s{partial}>"


def bed_robust_cases(params: Params, omega: float, samples: int, scatter, runs: BedRuns, seed: int):
    """The draw of :func:`bed_robust` and every sample's run, checked: (scatters, values, redrawn
    draws, the arguments of :func:`bed_cell` of each sample)."""
    from .robustness import draw_samples

    omega = frequency(omega)
    scatters = tuple(as_scatters(scatter, params, bed=True)) if scatter is not None else ()
    if not scatters:
        raise ParamError("scatter: give at least one, e.g. {'bed.friction': '10%'}", "scatter")
    keys = [s.key for s in scatters]
    if len(set(keys)) != len(keys):
        raise ParamError(f"scatter: a parameter is given twice ({', '.join(keys)})", "scatter")
    values, refused = draw_samples(params, scatters, integer(samples, "samples", 1), integer(seed, "seed", 0))
    cases = []
    for vals in values:
        p = params.replace(**{k: float(v) for k, v in zip(keys, vals)})
        _check_case(p, omega, runs)
        cases.append((p, float(omega), runs))
    return scatters, values, refused, cases


def bed_robust(params: Params, omega: float, samples: int, scatter, runs: BedRuns | None = None, seed: int = 0,
               scheduler: str | None = None, workers: int | None = None, progress: bool = False) -> BedRobust:
    """Monte Carlo of the bed on the screen over the parameters' scatter: ``samples`` runs, seeded.

    ``vf.bed_robust(vf.Params.preset("paper-planar"), 100.0, 8, {"bed.friction": "10%",
    "bed.restitution": "uniform:0.1"}, vf.BedRuns(duration=1.0))``: the spreads as
    :func:`vffs_mj.robust` takes them, any key ``bed.*`` included. The draw is
    :func:`vffs_mj.sizing.robustness.draw_samples` (truncated to the allowed values, a warning when
    it redraws); each sample's bed runs with ``runs.seed``.

    Parameters
    ----------
    params : Params
        The nominal planar screen and bed.
    omega : float
        w [rad/s].
    samples : int
        Runs, >= 1.
    scatter : dict or sequence
        ``{KEY: SPREAD}`` or ``["KEY=SPREAD", ...]``.
    runs : BedRuns, optional
        How each sample runs.
    seed : int
        The draw's seed.
    scheduler, workers, progress
        As :func:`bed_map`.

    Returns
    -------
    BedRobust

    Raises
    ------
    ParamError
        For no scatter, a key given twice, a spread it cannot accept, a screen that is not planar,
        or a drawn bed that :func:`vffs_mj.bed` would refuse (checked before any run).
    Interrupted
        On Ctrl-C; ``partial`` holds the finished samples, or None.
    """
    omega = frequency(omega)
    samples = integer(samples, "samples", 1)
    seed = integer(seed, "seed", 0)
    runs = BedRuns() if runs is None else runs
    scatters, values, refused, cases = bed_robust_cases(params, omega, samples, scatter, runs, seed)
    if refused:
        warn(f"{refused} draw(s) fell outside the parameters' allowed values and were drawn again: the "
             f"distribution of {', '.join(s.key for s in scatters)} is truncated to them")
    outs, interrupted = _run_beds(cases, "bed robust", scheduler, workers, progress)
    held = np.array([k for k, r in enumerate(outs) if r is not None], int)
    rows = tuple(outs[k] for k in held)
    if not interrupted:
        return BedRobust(params=params, omega=float(omega), scatters=scatters, values=values, rows=rows, seed=seed,
                         runs=runs)
    result = BedRobust(params=params, omega=float(omega), scatters=scatters, values=values[held], rows=rows,
                       seed=seed, runs=runs, index=held, requested=samples)
    raise Interrupted(result if rows else None)
