"""rerun recording of the planar screen: the frames pitching, the panels coloured by tension, the
trajectories at the feed end, the centre and the discharge end (issue #23 item 5).

The motion is one exact periodic orbit (:func:`~vffs_mj.planar.exact.planar_orbit`, :func:`log_planar`)
or a MuJoCo run (:func:`log_planar_series`, ``vffs simulate --rrd``), drawn with the
linearized kinematics of :mod:`vffs_mj.planar.model` and magnified (``magnify``, default 40: the
motion is millimetres on a deck of metres), in the screen's vertical plane x-z as the MJCF of
``mjcf/planar/`` places it (the deck inclined by ``deck_angle`` about y, the discharge end low).

Entities
--------
``screen/main_frame``, ``screen/floating_frame``
    Each frame's beam line (its beams as points) and its centre of mass, on ``sim_time``.
``screen/panels``
    The panels as segments between their anchors, grey when slack, blue to red with the tension.
``screen/trajectories/<place>_<frame>``
    The closed path of each designer's point over the (last) period (static) and the point itself.
``signals/<frame>_pitch_mrad``, ``signals/panelN_force_N``
    Time series on ``sim_time`` (a rotor-driven run adds its speeds, phase difference and torque).
``curves/<B1|B2|pitch>/<method>``
    With a sweep: its amplitude curves on the ``omega_mrad_s`` timeline.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ParamError
from ..files import write_atomic
from ..params import Params
from .model import FRAMES, PLACES, beams, planar_model

__all__ = ["log_planar", "log_planar_series"]

SIM_TIME = "sim_time"
OMEGA_TIMELINE = "omega_mrad_s"
_SLACK = (150, 150, 150, 255)
_FRAME_RGBA = {0: (40, 90, 160, 255), 1: (220, 140, 30, 255)}


def _tension_rgba(force: np.ndarray, peak: float) -> list[tuple[int, int, int, int]]:
    """Grey for a slack panel, then blue (little tension) to red (the largest tension of the orbit)."""
    out = []
    for f in force:
        if f <= 0.0:
            out.append(_SLACK)
            continue
        s = min(f / peak, 1.0) if peak > 0 else 1.0
        out.append((int(40 + 215 * s), int(80 * (1 - s)), int(220 * (1 - s) + 30 * s), 255))
    return out


def log_planar(params: Params, omega: float, path: str | Path, *, magnify: float = 40.0, periods: int = 2,
               sweep=None) -> Path:
    """Write a rerun recording of the planar screen's exact periodic motion at one frequency.

    Parameters
    ----------
    params : Params
        A planar screen (``params.planar`` set, e.g. ``Params.preset("paper-planar")``).
    omega : float
        Excitation frequency w [rad/s].
    path : str or Path
        The ``.rrd`` file to write, atomically (nothing is left behind on a failure).
    magnify : float, optional
        Factor on the displacements in the 3D view (the signals are true values). Default 40.
    periods : int, optional
        Periods of the motion recorded on ``sim_time``. Default 2.
    sweep : PlanarSweepResult, optional
        A sweep whose amplitude curves (B1, B2 and the main frame's pitch against w) are added on
        the ``omega_mrad_s`` timeline.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParamError
        For a screen that is not planar, a frequency that is not positive, or ``magnify`` or
        ``periods`` below 1.
    """
    from .exact import PlanarSystem, planar_orbit
    from .measures import orbit_motion

    if not params.is_planar:
        raise ParamError("log_planar needs a planar screen (a [planar] table, or preset 'paper-planar')")
    if not (math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: the excitation frequency must be positive [rad/s]")
    if not magnify >= 1 or int(periods) < 1:
        raise ParamError(f"magnify = {magnify!r}, periods = {periods!r}: both must be at least 1")
    motion = orbit_motion(PlanarSystem(params), planar_orbit(params, omega))
    T = 2 * math.pi / omega
    times = np.concatenate([j * T + motion.t for j in range(int(periods))])
    q = np.tile(motion.q, (int(periods), 1))
    return _record(params, times, q, len(motion.t), path, magnify, f"the screen at w = {omega:g} rad/s", sweep=sweep)


def log_planar_series(series, path: str | Path, *, magnify: float = 40.0, max_frames: int = 20000) -> Path:
    """Write a rerun recording of a MuJoCo run of the planar screen (:func:`~vffs_mj.planar.simulate.planar_simulate`).

    The entities of :func:`log_planar` (the frames, the panels coloured by tension, the three
    places' paths, drawn over the run's last period), on ``sim_time`` from the run's own samples;
    a rotor drive adds its signals (``signals/converter_rad_s``, ``rotor1_speed_rad_s``,
    ``rotor2_speed_rad_s``, ``rotor_phase_difference_rad``, ``motor_torque_N_m``).

    Parameters
    ----------
    series : PlanarTimeSeries
        The run.
    path : str or Path
        The ``.rrd`` file to write, atomically.
    magnify : float, optional
        Factor on the displacements in the 3D view. Default 40.
    max_frames : int, optional
        Most frames of the 3D view: a longer run is drawn at every k-th step (its signals keep
        every step). Default 20000.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParamError
        For ``magnify`` below 1 or ``max_frames`` below 2.
    """
    if not magnify >= 1 or int(max_frames) < 2:
        raise ParamError(f"magnify = {magnify!r}, max_frames = {max_frames!r}: magnify at least 1, max_frames at least 2")
    dt = float(series.time[1] - series.time[0]) if len(series.time) > 1 else 1.0
    per_period = max(1, min(len(series.time), round(2 * math.pi / series.omega / dt)))
    signals = {}
    if series.rotor is not None:
        from .simulate import ROTOR_COLUMNS

        signals = {name: series.rotor[:, k] for k, name in enumerate(ROTOR_COLUMNS)}
    drive = "" if series.rotor is None else f", the exciter {series.params.planar.exciter_drive}"
    return _record(series.params, series.time, series.q, per_period, path, magnify,
                   f"MuJoCo at w = {series.omega:g} rad/s{drive}", signals=signals,
                   stride=max(1, math.ceil(len(series.time) / int(max_frames))))


def _record(params: Params, times, q, per_period: int, path, magnify: float, title: str, sweep=None, signals=None,
            stride: int = 1) -> Path:
    """The recording of the motion q (n, 6) at ``times``, with the places' paths over its last
    ``per_period`` samples (a period), ``signals`` added on ``sim_time``, the 3D view at every
    ``stride``-th sample."""
    import rerun as rr
    import rerun.blueprint as rrb

    model = planar_model(params)
    p = params.planar
    a = p.deck_angle
    along_dir = np.array([math.cos(a), 0.0, -math.sin(a)])
    normal_dir = np.array([math.sin(a), 0.0, math.cos(a)])

    def world(along, normal):
        return np.multiply.outer(along, along_dir) + np.multiply.outer(normal, normal_dir)

    beam_s = beams(params)
    normals = (p.beam_normal_main, p.beam_normal_floating)

    def frame_points(frame, s, n):
        """World positions (time, points, 3) of the points (s, n) of ``frame`` over the motion."""
        G = np.stack([model.point(frame, si, ni) for si, ni in zip(s, n)])  # (P, 2, 6)
        d = np.einsum("pij,tj->tpi", G, q) * magnify
        return world(np.asarray(s) + d[..., 0], np.asarray(n) + d[..., 1])

    lines = {f: frame_points(f, beam_s, np.full(len(beam_s), normals[f])) for f in (0, 1)}
    centres = {f: frame_points(f, [model.centres[f, 0]], [model.centres[f, 1]])[:, 0] for f in (0, 1)}
    places = {(name, f): frame_points(f, [PLACES[name] * p.deck_length], [normals[f]])[:, 0]
              for name in PLACES for f in (0, 1)}
    ends = [np.stack([frame_points(int(model.anchor_frames[k, e]), [model.anchors[k, e, 0]],
                                   [model.anchors[k, e, 1]])[:, 0] for e in (0, 1)], axis=1)
            for k in range(model.n_panels)]
    forces = model.panel_forces(q @ model.rows.T) if model.n_panels else np.zeros((len(q), 0))
    peak = float(forces.max()) if forces.size else 0.0
    frames = range(0, len(times), int(stride))

    def fill(rec):
        rec.log("screen", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for (name, f), path_ in places.items():
            last = path_[-per_period:]
            rec.log(f"screen/trajectories/{name}_{FRAMES[f]}/path",
                    rr.LineStrips3D([np.vstack([last, last[:1]])], colors=[_FRAME_RGBA[f]], radii=0.002),
                    static=True)
        for i in frames:
            rec.set_time(SIM_TIME, duration=float(times[i]))
            for f in (0, 1):
                rec.log(f"screen/{FRAMES[f]}_frame/beams",
                        rr.LineStrips3D([lines[f][i]], colors=[_FRAME_RGBA[f]], radii=0.006))
                rec.log(f"screen/{FRAMES[f]}_frame/beam_points", rr.Points3D(lines[f][i], radii=0.012,
                                                                                colors=[_FRAME_RGBA[f]]))
                rec.log(f"screen/{FRAMES[f]}_frame/centre_of_mass", rr.Points3D([centres[f][i]], radii=0.025,
                                                                                   colors=[_FRAME_RGBA[f]]))
            for (name, f), path_ in places.items():
                rec.log(f"screen/trajectories/{name}_{FRAMES[f]}/point",
                        rr.Points3D([path_[i]], radii=0.01, colors=[_FRAME_RGBA[f]]))
            if ends:
                rec.log("screen/panels", rr.LineStrips3D([e[i] for e in ends],
                                                         colors=_tension_rgba(forces[i], peak), radii=0.004))
        index = [rr.TimeColumn(SIM_TIME, duration=np.asarray(times, dtype=float))]
        for f in (0, 1):
            rec.send_columns(f"signals/{FRAMES[f]}_pitch_mrad", indexes=index,
                             columns=rr.Scalars.columns(scalars=q[:, 3 * f + 2] * 1e3))
        for k in range(model.n_panels):
            rec.send_columns(f"signals/panel{k + 1}_force_N", indexes=index,
                             columns=rr.Scalars.columns(scalars=forces[:, k]))
        for name, values in (signals or {}).items():
            rec.send_columns(f"signals/{name}", indexes=index, columns=rr.Scalars.columns(scalars=values))
        if sweep is not None:
            for method in sorted({r.method for r in sweep.rows}):
                for direction in sorted({r.direction for r in sweep.rows if r.method == method}):
                    rows = sorted(sweep.method_rows(method, direction), key=lambda r: r.omega)
                    if not rows:
                        continue
                    label = method if not direction else f"{method}_{direction}"
                    seq = np.array([int(round(r.omega * 1e3)) for r in rows])
                    keep = np.concatenate([[True], np.diff(seq) > 0])
                    for name, values in (("B1", [r.values["B1_mm"] for r in rows]),
                                         ("B2", [r.values["B2_mm"] for r in rows]),
                                         ("pitch", [r.measures.pitch[0] * 1e3 for r in rows])):
                        rec.send_columns(f"curves/{name}/{label}", indexes=[rr.TimeColumn(OMEGA_TIMELINE,
                                                                                          sequence=seq[keep])],
                                         columns=rr.Scalars.columns(scalars=np.asarray(values, float)[keep]))

    views = [rrb.Spatial3DView(origin="screen", name=f"{title} (motion x{magnify:g})"),
             rrb.TimeSeriesView(origin="signals", contents=["$origin/main_pitch_mrad", "$origin/floating_pitch_mrad"],
                                name="pitch [mrad]"),
             rrb.TimeSeriesView(origin="signals", contents=["$origin/panel*"], name="panel forces [N]")]
    shares = [3, 2, 2]
    if signals:
        views.append(rrb.TimeSeriesView(origin="signals", contents=["$origin/converter_rad_s", "$origin/rotor*_speed_rad_s"],
                                        name="converter and rotor speeds [rad/s]"))
        shares.append(2)
    layout = rrb.Vertical(*views, row_shares=shares)
    if sweep is not None:
        layout = rrb.Horizontal(layout, rrb.Vertical(
            rrb.TimeSeriesView(origin="curves/B1", name="B1 [mm] against omega_mrad_s"),
            rrb.TimeSeriesView(origin="curves/B2", name="B2 [mm] against omega_mrad_s"),
            rrb.TimeSeriesView(origin="curves/pitch", name="main frame pitch [mrad] against omega_mrad_s")),
            column_shares=[3, 2])
    blueprint = rrb.Blueprint(layout, rrb.TimePanel(timeline=SIM_TIME, play_state="playing", loop_mode="all"),
                              collapse_panels=False)

    def write(tmp):
        rec = rr.RecordingStream("vffs_mj_planar")
        rec.save(str(tmp), default_blueprint=blueprint)
        fill(rec)
        rec.disconnect()

    return write_atomic(path, write)
