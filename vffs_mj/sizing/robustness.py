"""Robustness at the operating point: Monte Carlo over the scatter of the parameters.

Every sample is a screen whose parameters are drawn around the nominal ones (normal or uniform,
relative or absolute spread, from one seeded generator in the calling process, so the samples do
not depend on where they run); at the operating frequency W every periodic orbit on the
frequency curve is found (:func:`vffs_mj.exact.continuation.solutions_at`), the stable ones counted
(two or more: the screen can jump between responses) and the quantities of the stable orbit of
largest B2 kept (the worst case of the coexisting responses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import frequency, integer
from ..exact.continuation import solutions_at
from ..errors import Interrupted, ParamError, SimulationError, warn
from ..protocol import Result
from ..exact.operating import OPERATING_COLUMNS, orbit_quantities, pick_orbit
from ..params import Params
from ..screens import as_screen
from ..panel.columns import PANEL_COLUMNS, PanelRecord, panel_quantities
from .forms import Scatter, as_scatters, nominal_value, parse_scatter  # noqa: F401  (parse_scatter, Scatter: their former home)

__all__ = ["Scatter", "parse_scatter", "RobustResult", "robust", "sample_batch", "ROBUST_COLUMNS",
           "robust_columns"]

ROBUST_COLUMNS = ("n_orbits", "n_stable", "stable", "B1_mm", "B2_mm", *OPERATING_COLUMNS)
"""Columns of ``robust.csv`` of the paper's screen after ``sample`` and the scattered parameters
(SI); a screen with more columns has them after these (:func:`robust_columns`)."""


def robust_columns(params, panel: bool = False) -> tuple[str, ...]:
    """The columns of ``robust.csv`` after the sample and its parameters: the orbit counts, then the
    screen's columns (:attr:`vffs_mj.screens.Screen.columns`), then with ``panel`` the panel columns
    (:data:`~vffs_mj.panel.columns.PANEL_COLUMNS`)."""
    return ("n_orbits", "n_stable", "stable", *as_screen(params).columns, *(PANEL_COLUMNS if panel else ()))


def sample_batch(params: Params, keys, values, omega: float, panel: PanelRecord | None = None) -> list[dict]:
    """The rows of :func:`robust_columns` for a batch of samples (``values``: (n, len(keys))); with
    ``panel``, the panel columns of each sample's picked orbit simulated on that record."""
    rows = []
    columns = robust_columns(params, panel is not None)
    for vals in values:
        row = {c: math.nan for c in columns}
        row.update(n_orbits=0, n_stable=0)
        try:
            p = params.replace(**{k: float(v) for k, v in zip(keys, vals)})
            sol = solutions_at(p, [omega])
        except (ParamError, SimulationError):
            rows.append(row)  # a sample the parameters reject, or no curve: left empty
            continue
        orbits = sol.orbits[0]
        stable = [o for o in orbits if o.stable]
        row.update(n_orbits=len(orbits), n_stable=len(stable))
        if orbits:
            pick = pick_orbit(orbits)
            row.update(stable=float(pick.stable), **orbit_quantities(p, omega, pick.state0, n=512))
            if panel is not None:
                try:
                    row.update(panel_quantities(p, omega, pick.state0, panel))
                except SimulationError:
                    pass  # MuJoCo warned on this sample's panel: its panel columns stay empty
        rows.append(row)
    return rows


class HeldSamples:
    """The samples a Monte Carlo holds, for results with ``rows``, ``index`` and ``requested``: all of
    them, or those an interrupt left finished."""

    @property
    def samples(self) -> np.ndarray:
        """The number of each held sample in the seeded draw (all of them unless interrupted)."""
        return np.arange(len(self.rows)) if self.index is None else np.asarray(self.index)

    @property
    def partial(self) -> bool:
        """Whether an interrupt left samples uncomputed (only the finished ones are held)."""
        return self.requested is not None and len(self.rows) < self.requested


@dataclass(frozen=True)
class RobustResult(HeldSamples, Result):
    """The Monte Carlo samples at the operating point.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one row per sample (the
    drawn parameters, then :data:`ROBUST_COLUMNS`); ``write(out)`` makes ``robust.csv`` and
    ``robust.png``. Made by :func:`robust`; each parameter is kept as the attribute of the same
    name.

    Parameters
    ----------
    params : Params
        The nominal screen the samples scatter around.
    omega : float
        Operating frequency [rad/s].
    scatters : tuple of Scatter
        The spread of each scattered parameter.
    values : ndarray (n, len(scatters))
        The drawn parameters [SI].
    rows : tuple of dict
        :data:`ROBUST_COLUMNS` of each sample.
    seed : int
        Seed of the generator the samples were drawn from.
    index : ndarray of int or None
        The numbers of the held samples in the seeded draw, for a run cut short by Ctrl-C; None
        when every sample finished.
    requested : int or None
        The number of samples asked for, for a run cut short by Ctrl-C; None otherwise.
    panel : PanelRecord or None
        The record of the panel columns, when the samples have them.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> r = vf.robust(p, 100.0, 200, scatter={"screen.k2x": "10%", "panels.slack": 0.001})
    >>> r.p_multi_valued  # fraction of samples with two or more stable responses  # doctest: +SKIP
    """

    params: Params
    omega: float
    scatters: tuple
    values: np.ndarray
    rows: tuple
    seed: int
    index: np.ndarray | None = None
    requested: int | None = None
    panel: PanelRecord | None = None

    CSV_NAME = "robust.csv"
    PNG_NAME = "robust.png"

    @property
    def columns(self) -> tuple[str, ...]:
        """The quantities of each sample (:func:`robust_columns`)."""
        return robust_columns(self.params, self.panel is not None)

    def column(self, name: str) -> np.ndarray:
        """One of :attr:`columns` over the samples, as floats (NaN where empty)."""
        return np.array([r[name] for r in self.rows], dtype=float)

    @property
    def p_multi_valued(self) -> float:
        """Fraction of the samples with two or more stable responses (jump-prone)."""
        return float(np.mean(self.column("n_stable") >= 2))

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``robust.csv``: ``sample``, the scattered keys, :attr:`columns`."""
        return ("sample", *(s.key for s in self.scatters), *self.columns)

    def table_rows(self) -> list[dict]:
        """One row per sample: its number in the seeded draw, its parameters [SI], its quantities."""
        keys = [s.key for s in self.scatters]
        rows = []
        for i, vals, r in zip(self.samples, self.values, self.rows):
            row = {"sample": str(i), **{k: f"{v:.9g}" for k, v in zip(keys, vals)}, **r}
            row["n_orbits"], row["n_stable"] = str(int(r["n_orbits"])), str(int(r["n_stable"]))
            row["stable"] = "" if not np.isfinite(r["stable"]) else str(bool(r["stable"])).lower()
            rows.append(row)
        return rows

    def summary(self) -> str:
        """P(jump-prone) and the mean, spread and 5-95 % range of each quantity."""
        return self.summary_text()

    def __repr__(self) -> str:
        """One line: samples, frequency, P(jump-prone)."""
        partial = f" of {self.requested} (partial)" if self.partial else ""
        p = f"{self.p_multi_valued:.3f}" if len(self.rows) else "-"
        return (f"<RobustResult: {len(self.rows)} samples{partial} at w = {self.omega:g} rad/s, "
                f"seed {self.seed}, P(jump-prone) {p}>")

    def summary_text(self) -> str:
        """P(jump-prone) and the mean, spread and 5-95 % range of each quantity."""
        n = len(self.rows)
        lines = [f"{n} samples at w = {self.omega:g} rad/s (seed {self.seed}): "
                 f"P(two or more stable responses) = {self.p_multi_valued:.3f}, "
                 f"{int(np.sum(self.column('n_orbits') == 0))} without an orbit",
                 f"{'quantity':<28} {'mean':>10} {'std':>10} {'p5':>10} {'p95':>10}"]
        for c in self.columns[3:]:
            x = self.column(c)
            x = x[np.isfinite(x)]
            if len(x):
                lines.append(f"{c:<28} {x.mean():10.4g} {x.std():10.4g} {np.percentile(x, 5):10.4g} "
                             f"{np.percentile(x, 95):10.4g}")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """Histograms of B2_mm, a3_g, F_panel_N and F_foundation_N; returns the Figure."""
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator

        from ..plotting import quantity_label

        names = ("B2_mm", "a3_g", "F_panel_N", "F_foundation_N")
        if ax is None:
            fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), layout="constrained")
            axes = axes.ravel()
        else:
            axes = list(ax)
            fig = axes[0].figure
        multi = self.column("n_stable") >= 2
        for a, c in zip(axes, names):
            x = self.column(c)
            ok = np.isfinite(x)
            if np.any(ok):
                bins = _bins(x[ok], n=min(20, max(5, int(2 * math.sqrt(int(np.sum(ok)))))))  # ~2 sqrt(n) bins
                a.hist([x[ok & ~multi], x[ok & multi]], bins=bins, stacked=True, color=["C0", "C3"],
                       label=["single stable response", "two or more (jump-prone)"])
            a.set_xlabel(quantity_label(c))
            a.set_ylabel("samples")
            a.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts are whole samples
        axes[0].legend(fontsize=8)
        partial = f"partial ({len(self.rows)} of {self.requested} samples); " if self.partial else ""
        fig.suptitle(f"{partial}{len(self.rows)} samples at w = {self.omega:g} rad/s; "
                     f"P(jump-prone) = {self.p_multi_valued:.3f}")
        return fig


def _bins(x: np.ndarray, n: int = 20) -> np.ndarray:
    """Common histogram edges for both groups; a spread below round-off (every sample the same
    screen response, e.g. panels that never pull) gets one bin around the value, not an error."""
    lo, hi = float(np.min(x)), float(np.max(x))
    if hi - lo <= 1e-9 * max(abs(lo), abs(hi), 1e-300):
        half = 0.5 * max(abs(lo) * 1e-3, 1e-12)
        return np.array([lo - half, hi + half])
    return np.histogram_bin_edges(x, bins=n)


MAX_REDRAWS = 100
"""Rounds of redrawing the samples whose parameters fall outside their allowed values."""


def draw_samples(params: Params, scatters, samples: int, seed: int) -> tuple[np.ndarray, int]:
    """The seeded draw of ``samples`` screens, each inside the parameters' allowed values.

    A sample with a value the parameters refuse (a negative stiffness from a wide normal scatter,
    a slack below zero) is drawn again, all its scattered parameters together, from the same
    generator, up to :data:`MAX_REDRAWS` rounds: the distribution is truncated to the allowed
    values. Returns the values (samples, len(scatters)) and how many draws were refused.

    Raises
    ------
    ParamError
        When samples still fall outside after every round: the spread reaches far past the allowed
        values, and the Monte Carlo would describe a different distribution than the one asked for.
    """
    rng = np.random.default_rng(seed)
    nominal = [nominal_value(params, s.key) for s in scatters]
    keys = [s.key for s in scatters]

    def draw(n):
        return np.column_stack([s.draw(v, rng, n) for s, v in zip(scatters, nominal)])

    def allowed(row) -> bool:
        try:
            params.replace(**{k: float(v) for k, v in zip(keys, row)})
            return True
        except ParamError:
            return False

    values = draw(samples)
    refused = 0
    bad = np.array([not allowed(r) for r in values])
    for _ in range(MAX_REDRAWS):
        if not bad.any():
            break
        refused += int(bad.sum())
        values[bad] = draw(int(bad.sum()))
        bad[bad] = [not allowed(r) for r in values[bad]]
    if bad.any():
        raise ParamError(f"scatter {', '.join(f'{s.key}' for s in scatters)}: {int(bad.sum())} of {samples} samples "
                         f"still fall outside the allowed values after {MAX_REDRAWS} redraws; give a smaller spread")
    return values, refused


def robust(params: Params, omega: float, samples: int, scatters=None, seed: int = 0, scheduler: str | None = None,
           workers: int | None = None, batch: int = 8, progress: bool = False, *, scatter=None,
           panel: bool = False, panel_record: PanelRecord | None = None) -> RobustResult:
    """Monte Carlo over the parameters' scatter at ``omega`` [rad/s]: ``samples`` screens, seeded.

    ``vf.robust(params, 100.0, 200, scatter={"screen.k2x": "10%", "panels.slack": 0.001})``: each
    spread as ``--scatter`` takes it (a percentage of the nominal value, an absolute value in SI
    units, ``uniform:`` before it for a uniform distribution). ``scatters`` (positional) takes the
    same forms, or :class:`Scatter` objects.

    The samples are drawn here (``numpy.random.default_rng(seed)``, one parameter after the
    other) and run in batches of ``batch`` on dask (see :func:`vffs_mj.sizing.maps.run_rows`:
    ``scheduler``, or a local cluster of ``workers`` processes, or this process by default), so the
    result does not depend on where it runs.

    Parameters
    ----------
    params : Params
        The nominal screen.
    omega : float
        Operating frequency [rad/s].
    samples : int
        Number of screens drawn, >= 1.
    scatters : dict or sequence, optional
        The spreads, positionally: ``{KEY: SPREAD}``, ``["KEY=SPREAD", ...]`` or :class:`Scatter`
        objects.
    seed : int
        Seed of ``numpy.random.default_rng``.
    scheduler : str, optional
        Address of a running dask scheduler.
    workers : int, optional
        Without a scheduler: processes of a local dask cluster (-1: one per core); None or 0:
        this process.
    batch : int
        Samples per task.
    progress : bool
        A progress bar on stderr (one step a batch).
    scatter : dict or sequence, keyword only
        The same as ``scatters``, by name; give one of the two.
    panel : bool, keyword only
        Also the panel columns of each sample (:data:`~vffs_mj.panel.columns.PANEL_COLUMNS`: the
        panels' mid-span acceleration, simulated; 5-6 s a sample and distinct panel).
    panel_record : PanelRecord, optional, keyword only
        Their record (:class:`~vffs_mj.panel.columns.PanelRecord` by default).

    Returns
    -------
    RobustResult
        One row per sample: the drawn parameters and the quantities of the stable orbit of
        largest B2 at ``omega`` (empty for a sample without an orbit).

    Raises
    ------
    ParamError
        For ``samples < 1``, no scatter, a parameter given twice, or a spread it cannot accept.
    Interrupted
        On Ctrl-C; ``partial`` is the result of the batches that finished, or None.

    Warns
    -----
    VffsWarning
        When draws fell outside the parameters' allowed values and were drawn again (the
        distribution is truncated).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> r = vf.robust(p, 100.0, 200, scatter={"screen.k2x": "10%", "panels.slack": 0.001}, workers=2)
    >>> print(r.summary())  # doctest: +SKIP
    """
    from .maps import run_rows
    from ..progress import Progress

    omega = frequency(omega)
    samples = integer(samples, "samples", 1)
    batch = integer(batch, "batch", 1)
    seed = integer(seed, "seed", 0)
    if scatter is not None and scatters is not None:
        raise ParamError("scatter and scatters: give the scatter once", "scatter")
    given = scatter if scatter is not None else scatters
    scatters = tuple(as_scatters(given, params)) if given is not None else ()
    if not scatters:
        raise ParamError("scatters: give at least one, e.g. screen.k2x=10%", "scatters")
    keys = [s.key for s in scatters]
    if len(set(keys)) != len(keys):
        raise ParamError(f"scatters: a parameter is given twice ({', '.join(keys)})", "scatters")
    if panel and not as_screen(params).n_panels:
        raise ParamError("panel columns: panels.count = 0, the screen has no panel to measure", "panel")
    panel_record = (panel_record or PanelRecord()) if panel else None
    values, refused = draw_samples(params, scatters, samples, seed)
    if refused:
        warn(f"{refused} draw(s) fell outside the parameters' allowed values and were drawn again: the "
             f"distribution of {', '.join(keys)} is truncated to them (a spread that large reaches beyond them)")
    chunks = [values[i:i + batch] for i in range(0, samples, batch)]
    bar = Progress(len(chunks), "robust", enabled=progress)
    interrupted = False
    try:
        parts = run_rows(sample_batch, [(params, keys, c, float(omega), panel_record) for c in chunks],
                         scheduler=scheduler, workers=workers, progress=bar)
    except Interrupted as exc:
        parts, interrupted = exc.partial, True
    finally:
        bar.close()
    if not interrupted:
        rows = tuple(r for part in parts for r in part)
        return RobustResult(params=params, omega=float(omega), scatters=scatters, values=values, rows=rows,
                            seed=seed, panel=panel_record)
    index = np.concatenate([np.arange(i * batch, i * batch + len(c)) for i, (c, part) in
                            enumerate(zip(chunks, parts)) if part is not None] or [np.zeros(0, int)])
    rows = tuple(r for part in parts if part is not None for r in part)
    result = RobustResult(params=params, omega=float(omega), scatters=scatters, values=values[index], rows=rows,
                          seed=seed, index=index, requested=samples, panel=panel_record)
    raise Interrupted(result if rows else None)
