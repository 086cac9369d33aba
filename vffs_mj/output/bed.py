"""A rerun recording of a particle bed on the screen (:class:`~vffs_mj.particles.screen_result.ScreenBedResult`).

Entities, on the ``sim_time`` timeline (the run's time from the bed's start):

``bed/particles``
    The particles in play as points in the screen's vertical plane (world axes, metres), their
    radii true and their colours by size (blue the smallest class, orange the largest).
``bed/panels/panelN``
    Each flexible panel as the line through its links' origins.
``signals/bed_mass_kg``, ``signals/transport_velocity_m_s``, ``signals/w1_mm``, ``signals/w2_mm``, ``signals/deck_force_normal_N``, ``signals/passed_kg``
    The columns of ``bed.csv`` of those names.

The deck's normal displacements are true (not magnified): a flip-flow panel's stroke is tens of
millimetres and the bed's flight higher still.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..errors import ParamError
from .rerun import SIM_TIME, _save

__all__ = ["log_bed"]

_SIGNALS = ("bed_mass_kg", "transport_velocity_m_s", "w1_mm", "w2_mm", "deck_force_normal_N", "passed_kg")


def _colors(diameters: np.ndarray) -> np.ndarray:
    lo, hi = float(diameters.min()), float(diameters.max())
    s = np.zeros_like(diameters) if hi == lo else (diameters - lo) / (hi - lo)
    rgb = np.column_stack([0.15 + 0.8 * s, 0.45 + 0.15 * s, 0.9 - 0.75 * s])
    return np.column_stack([(255 * rgb).astype(np.uint8), np.full(len(s), 255, dtype=np.uint8)])


def log_bed(result, path: str | Path, max_frames: int = 4000) -> Path:
    """Write a recording of the bed on the screen (module docstring) to ``path``, atomically.

    Parameters
    ----------
    result : ScreenBedResult
        From :func:`vffs_mj.bed` with ``deck="screen"``.
    path : str or Path
        The ``.rrd`` file.
    max_frames : int
        Most samples drawn: a longer run is drawn at every k-th sample.

    Returns
    -------
    Path
    """
    if int(max_frames) < 2:
        raise ParamError(f"max_frames = {max_frames!r}: must be at least 2", "max_frames")
    run = result.run
    n = len(run.time)
    k = np.unique(np.linspace(0, n - 1, min(n, int(max_frames))).astype(int))
    R, o = run.deck_rotation, run.deck_origin
    colors = _colors(run.diameters)
    per_panel = run.links.shape[1] // len(run.panel_x)
    rows = result.table_rows()

    def world(xz):
        pts = np.column_stack([xz[:, 0], np.zeros(len(xz)), xz[:, 1]])
        return pts @ R.T + o

    def fill(rec):
        for i in k:
            rec.set_time(SIM_TIME, duration=float(run.time[i]))
            on = np.isfinite(run.xz[i, :, 0])
            rec.log("bed/particles", rr.Points3D(world(run.xz[i, on]), radii=0.5 * run.diameters[on],
                                                 colors=colors[on]))
            for p in range(len(run.panel_x)):
                pts = run.links[i, p * per_panel:(p + 1) * per_panel]
                rec.log(f"bed/panels/panel{p + 1}", rr.LineStrips3D([world(pts)], radii=0.002,
                                                                    colors=[[240, 140, 25, 255]]))
        idx = [rr.TimeColumn(SIM_TIME, duration=run.time)]
        for name in _SIGNALS:
            values = np.array([r[name] for r in rows], dtype=float)
            rec.send_columns(f"signals/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=values))

    fill.blueprint = rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(origin="bed", name="the bed on the screen's panels"),
        rrb.Vertical(*[rrb.TimeSeriesView(origin=f"signals/{name}", name=name) for name in _SIGNALS])),
        collapse_panels=False)
    return _save(path, fill)
