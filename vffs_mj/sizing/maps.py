"""Design maps: the operating quantities over a grid of two parameters at a fixed frequency.

Each row of the map (one value of the second parameter) is one task: the exact orbit at W is
continued in the first parameter over its whole range from every orbit at its lower bound
(:func:`vffs_mj.sizing.targets._parameter_curves`), and each cell's orbits are the intersections of these
curves with the cell's value (Newton shooting from the state interpolated along the curve). A
cell reports how many orbits and how many stable orbits coexist there (two stable or more: a
jump between them is possible), the quantities of the stable orbit with the largest B2 (the
worst case of the coexisting responses; of the least unstable orbit where none is stable), and
the distance in the first parameter to the nearest fold of the row's curve.

Rows run in this process by default. With ``workers=N`` they run on a local dask cluster of N
processes, and with ``scheduler=`` on a running scheduler. A cluster pays from a few seconds of
work on (``analysis/dask_break_even.py``): its start-up and the workers' first imports cost
about as much as a small map. Each row is computed by the same deterministic function, so the
results are the same value for value whichever runs them.
"""

from __future__ import annotations

import logging
import math
import os
import shutil
import signal
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .targets import _parameter_curves, design_model
from ..checks import frequency, grid
from ..errors import Interrupted, ParamError, SimulationError
from ..interrupts import children_ignore_sigint, sigint_sets
from ..files import write_atomic
from ..protocol import Result
from ..screens import as_screen
from .forms import as_target, as_vary
from ..panel.columns import PANEL_COLUMNS, PANEL_TARGETS, PanelRecord, panel_quantities
from ..exact.operating import OPERATING_COLUMNS, _orbit_and_segments, orbit_quantities, pick_orbit
from ..params import Params
from ..exact.periodic import PeriodMap, newton, system_of

__all__ = ["MAP_VARIABLES", "DesignMap", "design_map", "map_row", "map_variables", "connect"]

MAP_VARIABLES = ("n_orbits", "n_stable", "stable", "B1_mm", "B2_mm", *OPERATING_COLUMNS, "fold_margin",
                 "fold_margin_omega_rad_s")
"""Variables of the map (columns of ``map.csv`` after the two parameters). ``fold_margin`` is in
the SI unit of the first parameter; ``fold_margin_omega_rad_s`` the distance in w from the
operating frequency to the nearest fold of the frequency curve of the cell's screen, read off the
row's fold curves (:func:`vffs_mj.exact.chart.operating_chart` over 0.5 W to 1.5 W): computed with
``omega_margins`` only (empty otherwise, and where no fold lies in that window)."""


def _omega_margins(p_row: Params, key1: str, values1: np.ndarray, omega: float) -> np.ndarray:
    """For each value of ``key1``: the distance from ``omega`` to the nearest fold in w [rad/s],
    interpolated on the fold curves of the row (NaN where none lies within 0.5-1.5 omega)."""
    from ..exact.chart import operating_chart

    out = np.full(len(values1), np.nan)
    lo, hi = float(np.min(values1)), float(np.max(values1))
    if lo == hi:
        return out
    chart = operating_chart(p_row, key1, lo, hi, (0.5 * omega, 1.5 * omega))
    for label, pts in chart.curves:
        if not label.startswith("fold"):
            continue
        x = np.array([q.value for q in pts])
        w = np.array([q.omega for q in pts])
        for i, v in enumerate(values1):
            for k in np.nonzero((x[:-1] - v) * (x[1:] - v) <= 0)[0]:
                d = x[k + 1] - x[k]
                wf = w[k] if d == 0 else w[k] + (v - x[k]) / d * (w[k + 1] - w[k])
                out[i] = np.nanmin([out[i], abs(wf - omega)])
    return out

_SAMPLES = 512  # samples of a period for the operating quantities (peaks refined: ~1e-5 relative)


def map_variables(params, panel: bool = False) -> tuple[str, ...]:
    """The map's variables for ``params``: the orbit counts, then the screen's columns
    (:attr:`vffs_mj.screens.Screen.columns`), then the fold margins; :data:`MAP_VARIABLES` for the
    paper's screen. With ``panel``, the panel columns follow
    (:data:`~vffs_mj.panel.columns.PANEL_COLUMNS`)."""
    return ("n_orbits", "n_stable", "stable", *as_screen(params).columns, "fold_margin", "fold_margin_omega_rad_s",
            *(PANEL_COLUMNS if panel else ()))


def map_row(params, key1: str, values1, key2: str, value2: float, omega: float,
            omega_margins: bool = False, panel: PanelRecord | None = None) -> dict:
    """One row of the map: every variable of :func:`map_variables` at each value of ``key1``
    (with ``panel``, the panel columns of each cell's picked orbit, simulated on that record).

    Returns a dict of 1-D float arrays (``stable`` as 0/1, NaN where no orbit was found).
    """
    values1 = np.asarray(values1, dtype=float)
    p_row = params.replace(**{key2: float(value2)})
    n = len(values1)
    out = {v: np.full(n, np.nan) for v in map_variables(params, panel is not None)}
    out["n_orbits"][:] = 0
    out["n_stable"][:] = 0
    lo, hi = float(values1.min()), float(values1.max())  # continued upwards: a reversed grid gives the same cells
    if omega_margins:
        out["fold_margin_omega_rad_s"] = _omega_margins(p_row, key1, values1, float(omega))
    try:
        curves = _parameter_curves(p_row, key1, lo, hi, float(omega))
    except SimulationError:
        return out
    base = system_of(p_row)
    for i, v in enumerate(values1):
        p = p_row.replace(**{key1: float(v)})
        # a slack changes no region's modes: the row's system shared (ScreenSystem.with_slack)
        pm = PeriodMap(base.with_slack(p) if key1 == "panels.slack" and v > 0 else p, float(omega))
        symmetric = pm.system.symmetric
        scale = pm.weights
        orbits, segments, margins = [], [], []
        for c in curves:
            x = c.value
            ks = np.nonzero((x[:-1] - v) * (x[1:] - v) <= 0)[0]
            for k in ks:
                d = x[k + 1] - x[k]
                f = 0.5 if d == 0 else (v - x[k]) / d
                guess = c.state0[k] + f * (c.state0[k + 1] - c.state0[k])
                y, _, _, ok, _ = newton(pm, guess, symmetric=symmetric)
                if not ok:
                    continue
                if any(np.linalg.norm(scale * (y - o.state0)) <= 1e-7 * np.linalg.norm(scale * y) for o in orbits):
                    continue
                orbit, segs = _orbit_and_segments(pm, y)
                orbits.append(orbit)
                segments.append(segs)
            margins.extend(abs(b.value - v) for b in c.events("fold"))
        if not orbits:
            continue
        stable = [o for o in orbits if o.stable]
        pick = pick_orbit(orbits)
        quantities = orbit_quantities(p, float(omega), pick.state0, n=_SAMPLES, pmap=pm,
                                      segments=segments[orbits.index(pick)], orbit=pick)
        out["n_orbits"][i] = len(orbits)
        out["n_stable"][i] = len(stable)
        out["stable"][i] = float(pick.stable)
        if panel is not None:
            quantities.update(panel_quantities(p, float(omega), pick.state0, panel))
        for col, value in quantities.items():
            out[col][i] = value
        out["fold_margin"][i] = min(margins) if margins else math.nan
    return out


@dataclass(frozen=True)
class DesignMap(Result):
    """The map over (``key2``, ``key1``): arrays of shape (len(values2), len(values1)).

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is one row per cell;
    ``write(out)`` makes ``map.csv``, ``map.nc`` (:meth:`to_xarray` as NetCDF) and ``map.png``.
    Made by :func:`design_map`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    params : Params
        The screen the map starts from (the two keys take the grids' values).
    omega : float
        Operating frequency [rad/s].
    key1, key2 : str
        The parameters (first: the continued one, the map's x axis).
    values1, values2 : ndarray
        Their grids [SI].
    data : dict of str -> ndarray
        Each of :data:`MAP_VARIABLES` (a planar screen: :func:`map_variables`), shape
        (len(values2), len(values1)); NaN in rows an interrupt left uncomputed.
    target : tuple (column, value) or None
        The target drawn as a contour (a column of
        :data:`~vffs_mj.sizing.targets.TARGET_COLUMNS` and its value in the column's unit).
    finished : ndarray of bool or None
        Which rows were computed, for a map cut short by Ctrl-C; None for a complete map.
    panel : PanelRecord or None
        The record of the panel columns, when the map has them (a panel target, or asked).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> m = vf.design_map(p, 115.0, vary=["panels.slack=0.02:0.04:10", "panels.k3=3e6:6e6:4"],
    ...                   target="B2_mm=30")
    >>> ds = m.to_xarray()  # doctest: +SKIP
    """

    params: Params
    omega: float
    key1: str
    key2: str
    values1: np.ndarray
    values2: np.ndarray
    data: dict
    target: tuple | None = None
    finished: np.ndarray | None = None
    panel: PanelRecord | None = None

    CSV_NAME = "map.csv"
    PNG_NAME = "map.png"

    @property
    def variables(self) -> tuple[str, ...]:
        """The map's variables: :func:`map_variables` of its screen."""
        return map_variables(self.params, self.panel is not None)

    @property
    def partial(self) -> bool:
        """Whether an interrupt left rows uncomputed (NaN in ``data``; see ``finished``)."""
        return self.finished is not None and not bool(np.all(self.finished))

    @property
    def rows_finished(self) -> np.ndarray:
        """Which rows (values of ``key2``) were computed."""
        return np.ones(len(self.values2), bool) if self.finished is None else np.asarray(self.finished, bool)

    @property
    def multi_valued(self) -> np.ndarray:
        """Cells with two or more coexisting stable orbits (a jump is possible)."""
        return self.data["n_stable"] >= 2

    def to_xarray(self):
        """An ``xarray.Dataset`` with the two parameters as coordinates."""
        import xarray as xr

        dims = (self.key2, self.key1)
        ds = xr.Dataset({v: (dims, self.data[v]) for v in self.variables},
                        coords={self.key1: self.values1, self.key2: self.values2})
        ds.attrs.update(omega_rad_s=self.omega, picked="stable orbit of largest B2 (else least unstable)")
        if self.target is not None:
            ds.attrs.update(target=self.target[0], target_value=float(self.target[1]))
        if self.partial:
            ds.attrs.update(partial=1, rows_finished=int(np.sum(self.rows_finished)), rows=len(self.values2))
        return ds

    def to_netcdf(self, path: str | Path) -> Path:
        """``map.nc`` (NetCDF 3 through scipy: no extra C library)."""
        ds = self.to_xarray()
        return write_atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="scipy"))

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``map.csv``: ``key2``, ``key1``, then :attr:`variables`."""
        return (self.key2, self.key1, *self.variables)

    def rows(self) -> list[dict]:
        """``map.csv``: one row per cell (of the finished rows only, in an interrupted map)."""
        rows = []
        for j, v2 in enumerate(self.values2):
            if not self.rows_finished[j]:
                continue  # an interrupted map: the rows that finished
            for i, v1 in enumerate(self.values1):
                row = {self.key2: f"{v2:.9g}", self.key1: f"{v1:.9g}"}
                for v in self.variables:
                    x = self.data[v][j, i]
                    if v in ("n_orbits", "n_stable"):
                        row[v] = str(int(x))
                    elif v == "stable":
                        row[v] = "" if not np.isfinite(x) else str(bool(x)).lower()
                    else:
                        row[v] = float(x)
                rows.append(row)
        return rows

    def plot(self, ax=None):
        """Heatmaps of the target quantity (B2_mm without a target), the number of stable orbits
        and the fold margin; the target's contour and the multi-valued cells (hatched).
        Returns the matplotlib Figure (``ax``: three Axes, optional)."""
        from ..plotting import plot_design_map

        return plot_design_map(self, axes=ax)

    def summary_text(self) -> str:
        """Cells, how many are multi-valued or have no stable response, the target's range."""
        n = self.data["n_stable"]
        lines = [f"{self.key1} x {self.key2}: {n.size} cells at w = {self.omega:g} rad/s; "
                 f"{int(np.sum(n >= 2))} with two or more stable responses, {int(np.sum(n == 0))} with none"]
        if self.target is not None:
            col, val = self.target
            z = self.data[col]
            lines.append(f"{col}: {np.nanmin(z):.6g} to {np.nanmax(z):.6g} over the map (target {val:g})")
        return "\n".join(lines) + "\n"

    def other_files(self, out: Path) -> list[Path]:
        """``map.nc`` (:meth:`to_netcdf`)."""
        return [self.to_netcdf(out / "map.nc")]

    def summary(self) -> str:
        """Cells, how many are multi-valued or have no stable response, the target's range."""
        return self.summary_text()

    def __repr__(self) -> str:
        """One line: the two parameters, the cells, the frequency."""
        partial = ", partial" if self.partial else ""
        return (f"<DesignMap {self.key1} x {self.key2}: {len(self.values1)} x {len(self.values2)} cells at "
                f"w = {self.omega:g} rad/s{partial}>")


def connect(address: str, timeout: float = 3.0):
    """A ``distributed.Client`` of the scheduler at ``address``; ParamError when unreachable."""
    from distributed import Client

    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError) as exc:
        raise ParamError(f"scheduler '{address}': cannot connect within {timeout:g} s "
                         f"({type(exc).__name__})", "scheduler") from None
    except ValueError as exc:
        raise ParamError(f"scheduler '{address}': not a scheduler address ({exc})", "scheduler") from None


def run_rows(func, args_list, scheduler: str | None = None, workers: int | None = None, progress=None):
    """Run ``func(*args)`` for each entry of ``args_list`` on dask; results in the input order.

    ``scheduler``: the address of a running scheduler; otherwise ``workers`` processes of a local
    cluster (``workers=-1``: one per core), or this process alone with ``workers`` None or 0.

    Raises
    ------
    Interrupted
        On Ctrl-C: the pending tasks are cancelled, the local cluster is closed quietly, and
        ``partial`` is the list of results with None where a task had not finished.
    """
    results = [None] * len(args_list)
    if scheduler is None and not workers:
        try:
            for i, args in enumerate(args_list):
                results[i] = func(*args)
                if progress is not None:
                    progress.advance()
        except KeyboardInterrupt:
            raise Interrupted(results) from None
        return results
    import threading

    import dask
    from distributed import LocalCluster, as_completed

    cluster = client = scratch = None
    futures = []
    interrupted = False
    try:
        if scheduler is not None:
            client = connect(scheduler)
        else:
            from distributed import Client

            n = workers if workers > 0 else (os.cpu_count() or 1)
            # The worker processes never take Ctrl-C (a terminal sends it to the whole process group):
            # this process cancels and closes them, and they print nothing; a Ctrl-C during their
            # start is kept and acts when it is over (children_ignore_sigint).
            # On 127.0.0.1 only; the scheduler's HTTP server on a free port (with the dashboard off it
            # still binds 8787 and warns when another cluster holds it).
            # Its own scratch folder: clusters side by side (or a worker killed with its folder left
            # behind) then never purge each other's (dask's default is one shared /tmp folder).
            scratch = tempfile.mkdtemp(prefix="vffs-dask-")
            started = _start_forkserver()
            caught = threading.Event()
            try:
                # A Ctrl-C during the start (1-15 s under load) is kept and acts once it is over: the
                # workers fork from the forkserver, which was started ignoring SIGINT, so they ignore
                # it; this process only notes it meanwhile (#33 item 7).
                with (sigint_sets(caught) if started else children_ignore_sigint()), \
                        dask.config.set({"distributed.worker.multiprocessing-method":
                                         "forkserver" if started else "spawn"}):
                    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
                                           local_directory=scratch)
            finally:
                if cluster is not None:
                    client = Client(cluster)
            if caught.is_set():
                raise KeyboardInterrupt
        futures = [client.submit(func, *args, pure=False) for args in args_list]
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            results[index[fut.key]] = fut.result()
            if progress is not None:
                progress.advance()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if interrupted:
            _quiet_dask()
            if client is not None:
                client.cancel(futures)
            if cluster is not None:  # our own workers: stopped at once, not after their running task
                for nanny in cluster.workers.values():
                    _kill(getattr(nanny, "pid", None))
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
    if interrupted:
        raise Interrupted(results)
    return results


def _start_forkserver() -> bool:
    """Start multiprocessing's forkserver (with dask's preload) while SIGINT and SIGTERM are ignored, so
    that the worker processes forked from it ignore them too; False where there is no forkserver
    (not POSIX)."""
    import multiprocessing

    import dask

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    from multiprocessing import forkserver

    with children_ignore_sigint(), dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        from distributed.utils import get_mp_context

        get_mp_context()  # sets the forkserver's preload (distributed and its packages)
        forkserver.ensure_running()
    return True


def _kill(pid) -> None:
    if pid:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def _quiet_dask() -> None:
    """No log lines from dask while an interrupted run closes its cluster (the command says it in one)."""
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def design_map(params: Params, omega: float, key1: str | None = None, values1=None, key2: str | None = None,
               values2=None, target=None, scheduler: str | None = None, workers: int | None = None,
               progress: bool = False, *, vary=None, omega_margins: bool = False, panel: bool = False,
               panel_record: PanelRecord | None = None) -> DesignMap:
    """The map of the operating quantities over ``values2`` x ``values1`` at ``omega``.

    ``vf.design_map(params, 115.0, vary=["panels.slack=0.02:0.04:10", "panels.k3=3e6:6e6:4"],
    target="B2_mm=30")``, or positionally with the keys and their grids.

    Parameters
    ----------
    params : Params
        The screen; every value but the two varied ones stays fixed.
    omega : float
        Operating frequency [rad/s].
    key1, values1 : str, array_like
        The first parameter (continued along each row; the map's x axis) and its grid [SI].
    key2, values2 : str, array_like
        The second parameter (one task per value) and its grid [SI].
    vary : two of str or (str, float, float, int), keyword only
        Instead of the keys and grids: ``"KEY=MIN:MAX:N"`` or ``(KEY, MIN, MAX, N)`` each, the
        first the continued one.
    target : str or (str, float), optional
        ``"COLUMN=VALUE"`` or ``(COLUMN, VALUE)``: a column of
        :data:`~vffs_mj.sizing.targets.TARGET_COLUMNS` and its value, drawn as a contour; or a
        panel target (``mid_acc_rms_g``, ``mid_acc_p95_g``), which adds the panel columns.
    scheduler : str, optional
        Address of a dask scheduler (``tcp://host:port``) to run the rows on.
    workers : int, optional
        Without a scheduler: processes of a local dask cluster (-1: one per core). By default
        (None or 0) the rows run in this process: a notebook needs no cluster and no
        ``if __name__ == "__main__":`` guard.
    progress : bool
        A progress bar on stderr (one step a row).
    omega_margins : bool, keyword only
        Also ``fold_margin_omega_rad_s``: the fold curves of each row in (w, key1), a few seconds a row.
    panel : bool, keyword only
        Also the panel columns (:data:`~vffs_mj.panel.columns.PANEL_COLUMNS`: the panels' mid-span
        acceleration on each cell's picked orbit, simulated; 5-6 s a cell and distinct panel).
    panel_record : PanelRecord, optional, keyword only
        Their record (:class:`~vffs_mj.panel.columns.PanelRecord` by default).

    Returns
    -------
    DesignMap
        Every :data:`MAP_VARIABLES` array over the grid (a planar screen: :func:`map_variables`,
        its quantities those of ``vffs design``).

    Raises
    ------
    ParamError
        For two keys that are the same, a form of ``vary`` or ``target`` it cannot accept, or a
        grid value :meth:`Params.replace` rejects.
    Interrupted
        On Ctrl-C; ``partial`` is the map of the rows that finished (``finished`` says which), or
        None.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> m = vf.design_map(p, 115.0, vary=["panels.slack=0.02:0.04:10", "panels.k3=3e6:6e6:4"],
    ...                   target="B2_mm=30", workers=2)
    >>> fig = m.plot()
    """
    from ..progress import Progress

    if vary is not None:
        if any(v is not None for v in (key1, values1, key2, values2)):
            raise ParamError("vary and key1, values1, key2, values2: give the two parameters once", "vary")
        if isinstance(vary, str) or len(vary) != 2:
            raise ParamError(f"vary = {vary!r}: give two, e.g. ['panels.slack=0.02:0.04:10', "
                             "'panels.k3=3e6:6e6:4']", "vary")
        grids = []
        for v in vary:
            key, lo, hi, n = as_vary(v, params, need_n=True)
            grids.append((key, np.linspace(lo, hi, n)))
        (key1, values1), (key2, values2) = grids
    elif any(v is None for v in (key1, values1, key2, values2)):
        raise ParamError("vary: give the two parameters, e.g. vary=['panels.slack=0.02:0.04:10', "
                         "'panels.k3=3e6:6e6:4'], or key1, values1, key2, values2", "vary")
    if key1 == key2:
        raise ParamError(f"key1, key2: the two parameters must differ (both are '{key1}')", "key1, key2")
    if target is not None:
        target = as_target(target, columns=(*design_model(params).columns, *PANEL_TARGETS))
    if panel or (target is not None and target[0] in PANEL_TARGETS):
        if not as_screen(params).n_panels:
            raise ParamError("panel columns: panels.count = 0, the screen has no panel to measure", "panel")
        panel_record = panel_record or PanelRecord()
    else:
        panel_record = None
    omega = frequency(omega)
    values1 = grid(values1, "values1", f"SI unit of {key1}")
    values2 = grid(values2, "values2", f"SI unit of {key2}")
    for key, vals in ((key1, values1), (key2, values2)):
        for v in (vals.min(), vals.max()):
            params.replace(**{key: float(v)})
    bar = Progress(len(values2), "map", enabled=progress)
    interrupted = False
    try:
        rows = run_rows(map_row, [(params, key1, values1, key2, float(v2), float(omega), omega_margins,
                                   panel_record) for v2 in values2],
                        scheduler=scheduler, workers=workers, progress=bar)
    except Interrupted as exc:
        rows, interrupted = exc.partial, True
    finally:
        bar.close()
    finished = np.array([r is not None for r in rows])
    empty = np.full(len(values1), np.nan)
    data = {v: np.vstack([empty if r is None else r[v] for r in rows])
            for v in map_variables(params, panel_record is not None)}
    result = DesignMap(params=params, omega=float(omega), key1=key1, key2=key2, values1=values1,
                       values2=values2, data=data, target=target, finished=finished if interrupted else None,
                       panel=panel_record)
    if interrupted:
        raise Interrupted(result if finished.any() else None)
    return result
