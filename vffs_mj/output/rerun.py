"""rerun recordings: the screen in 3D, its signals on the simulation clock, the amplitude curves.

Entities
--------
``screen/main_frame``, ``screen/main_frame/floating_frame``
    The frames' geometry (static, from the compiled MJCF) and their translations over ``sim_time``.
``screen/panels/panelN``
    Each panel as a thin capsule between its anchors, coloured by tension (grey when slack).
``screen/exciter_force``
    An arrow for the exciter force on the main frame.
``signals/x1_mm``, ``signals/x2_mm``, ``signals/panel_force_N``, ``signals/exciter_force_N``
    Time series on ``sim_time`` (``signals/omega_rad_s`` too for sweeps).
``curves/<B1|B2>/<series>``
    Amplitude-frequency curves on the ``omega_mrad_s`` timeline (frequency in mrad/s as an
    integer sequence): ``analytic/branchK`` one entity per branch of the analytic curve,
    ``mujoco_up``, ``newmark_down``, ... the sweeps as points.

Everything time-dependent is sent with ``rr.send_columns``.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..files import write_atomic
from ..mj.model import ScreenModel, build, exciter_force
from ..results import Curve, SweepResult, Trace

__all__ = ["log_sweep", "log_simulation", "log_run", "screen_geometry"]

SIM_TIME = "sim_time"
OMEGA_TIMELINE = "omega_mrad_s"
_SLACK_RGBA = np.array([150, 150, 150, 255], dtype=np.uint8)


def _rgba(model: mujoco.MjModel, geom: int) -> list[int]:
    mat = model.geom_matid[geom]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[geom]
    return [int(255 * c) for c in rgba]


def screen_geometry(rec: rr.RecordingStream, screen: ScreenModel) -> None:
    """Log the geoms of the frames and the rack as static boxes and cylinders (body frames)."""
    m = screen.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    paths = {0: "screen/rack", m.body("main_frame").id: "screen/main_frame",
             m.body("floating_frame").id: "screen/main_frame/floating_frame"}
    for body, path in paths.items():
        boxes, cyls = [], []
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != body:
                continue
            # Geometry in the body frame at qpos0 (the body frames coincide with the world at rest
            # up to their fixed offsets, which the body translation logged below includes).
            pos = d.geom_xpos[g] - d.xpos[body]
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, d.geom_xmat[g])
            xyzw = [quat[1], quat[2], quat[3], quat[0]]
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
                boxes.append((pos, m.geom_size[g], xyzw, _rgba(m, g)))
            elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER:
                cyls.append((pos, m.geom_size[g], xyzw, _rgba(m, g)))
        if boxes:
            rec.log(f"{path}/boxes", rr.Boxes3D(
                centers=[b[0] for b in boxes], half_sizes=[b[1] for b in boxes],
                quaternions=[rr.Quaternion(xyzw=b[2]) for b in boxes], colors=[b[3] for b in boxes],
                fill_mode="solid"), static=True)
        if cyls:
            rec.log(f"{path}/cylinders", rr.Cylinders3D(
                centers=[c[0] for c in cyls], radii=[c[1][0] for c in cyls],
                lengths=[2 * c[1][1] for c in cyls],
                quaternions=[rr.Quaternion(xyzw=c[2]) for c in cyls], colors=[c[3] for c in cyls],
                fill_mode="solid"), static=True)


def _tension_colors(force: np.ndarray, scale: float) -> np.ndarray:
    frac = np.clip(force / max(scale, 1e-9), 0.0, 1.0)[..., None]
    hot = np.array([255, 210, 40, 255]) * (1 - frac) + np.array([220, 30, 20, 255]) * frac
    return np.where(force[..., None] > 0, hot, _SLACK_RGBA).astype(np.uint8)


def _log_motion(rec, screen: ScreenModel, time, x1, x2, exciter_force, extra=None, sweep_index=None) -> None:
    """Frames' translations, panel lines, exciter arrow and signals over ``sim_time``.

    ``sweep_index`` (integers, one a sample) also places every sample on the ``omega_mrad_s``
    timeline, so that scrubbing the frequency plays the motion of each point of a sweep.
    """
    idx = [rr.TimeColumn(SIM_TIME, duration=time)]
    if sweep_index is not None:
        idx.append(rr.TimeColumn(OMEGA_TIMELINE, sequence=sweep_index))
    n = len(time)
    m = screen.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    rest_main = d.xpos[m.body("main_frame").id]
    rec.send_columns("screen/main_frame", indexes=idx, columns=rr.Transform3D.columns(
        translation=rest_main + np.c_[x1, np.zeros(n), np.zeros(n)]))
    rec.send_columns("screen/main_frame/floating_frame", indexes=idx, columns=rr.Transform3D.columns(
        translation=np.c_[-x2, np.zeros(n), np.zeros(n)]))
    total = np.zeros(n)
    if screen.panels:
        ends = screen.panel_endpoints(x1, x2)
        length = np.linalg.norm(ends[:, :, 1] - ends[:, :, 0], axis=-1)
        force = screen.panel_forces_at(x1, x2)
        total = force.sum(axis=1)
        colors = _tension_colors(force, float(force.max()))
        # A panel is a thin capsule from one anchor to the other (both on a line along x), so
        # that every column is a plain numpy array; +z of the capsule is turned onto +x.
        along_x = np.tile(np.array([0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)], dtype=np.float32), (n, 1))
        for j, t in enumerate(screen.panels):
            name = m.tendon(t).name
            start = np.minimum(ends[:, j, 0], ends[:, j, 1]) + np.array([0.0, 0.0, 0.02])
            rec.send_columns(f"screen/panels/{name}", indexes=idx, columns=rr.Capsules3D.columns(
                translations=start, lengths=length[:, j].astype(np.float32),
                radii=np.full(n, 0.012, dtype=np.float32), quaternions=along_x,
                colors=colors[:, j]))
    exc_site = d.site_xpos[m.site("exciter").id]
    peak = max(float(np.abs(exciter_force).max()), 1e-9)
    vectors = np.c_[0.6 * exciter_force / peak, np.zeros(n), np.zeros(n)]
    origins = exc_site + np.c_[x1, np.zeros(n), np.zeros(n)]
    rec.send_columns("screen/exciter_force", indexes=idx, columns=rr.Arrows3D.columns(
        vectors=vectors, origins=origins, colors=np.tile([200, 40, 200, 255], (n, 1)).astype(np.uint8),
        radii=np.full(n, 0.02, dtype=np.float32)).partition(np.ones(n, dtype=int)))
    signals = {"x1_mm": x1 * 1e3, "x2_mm": x2 * 1e3, "panel_force_N": total, "exciter_force_N": exciter_force}
    signals.update(extra or {})
    for name, values in signals.items():
        rec.send_columns(f"signals/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=values))


def _branches(c: Curve):
    """Split the analytic curve into runs of the ``stable`` flag (the ``branch`` column of
    sweep.csv), one entity each: (index, slice, stable). Neighbouring runs share their boundary
    point so that the lines join; a curve that is stable throughout is one branch."""
    n = len(c.omega)
    stable = np.ones(n, dtype=bool) if c.stable is None else np.asarray(c.stable, dtype=bool)
    if n == 0:
        return
    cuts = np.nonzero(stable[1:] != stable[:-1])[0] + 1
    bounds = [0, *cuts.tolist(), n]
    for k in range(len(bounds) - 1):
        lo, hi = bounds[k], bounds[k + 1]
        yield k, slice(max(lo - 1, 0) if not stable[lo] else lo, min(hi + 1, n) if not stable[lo] else hi), bool(stable[lo])


def _log_curves(rec, result: SweepResult) -> None:
    colors = {("mujoco", "up"): [31, 119, 180], ("mujoco", "down"): [255, 127, 14],
              ("newmark", "up"): [44, 160, 44], ("newmark", "down"): [214, 39, 40]}
    for c in result.curves:
        if c.direction == "grid":  # the periodic orbits at the grid: the same as the continued curve
            continue
        for key in ("B1", "B2"):
            y = getattr(c, key) * 1e3
            if c.method in ("analytic", "periodic"):
                for k, sl, stable in _branches(c):
                    order = np.argsort(c.omega[sl], kind="stable")
                    w, v = c.omega[sl][order], y[sl][order]
                    seq = np.round(w * 1e3).astype(np.int64)
                    seq, first = np.unique(seq, return_index=True)
                    path = f"curves/{key}/{c.method}/branch{k}" + ("" if stable else "_unstable")
                    shade = ([235, 235, 235] if stable else [140, 140, 140]) if c.method == "analytic" else (
                        [70, 200, 210] if stable else [40, 110, 120])
                    rec.log(path, rr.SeriesLines(colors=shade,
                                                 names=f"{c.method} {key}" + ("" if stable else " (unstable)"),
                                                 widths=2.0), static=True)
                    rec.send_columns(path, indexes=[rr.TimeColumn(OMEGA_TIMELINE, sequence=seq)],
                                     columns=rr.Scalars.columns(scalars=v[first]))
            else:
                path = f"curves/{key}/{c.method}_{c.direction}"
                rec.log(path, rr.SeriesPoints(colors=colors.get((c.method, c.direction), [100, 100, 100]),
                                              names=f"{c.label} {key}",
                                              markers="up" if c.direction == "up" else "down",
                                              marker_sizes=3.0), static=True)
                rec.send_columns(path, indexes=[rr.TimeColumn(OMEGA_TIMELINE, sequence=np.round(c.omega * 1e3).astype(np.int64))],
                                 columns=rr.Scalars.columns(scalars=y))


def _blueprint(with_curves: bool, omega_range=None) -> rrb.Blueprint:
    axis = None
    if with_curves and omega_range is not None:
        # Show the whole sweep, not a window around the time cursor.
        lo, hi = (int(round(w * 1e3)) for w in omega_range)
        axis = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seq=lo),
                                                     end=rrb.TimeRangeBoundary.absolute(seq=hi)))
    left = rrb.Vertical(
        rrb.Spatial3DView(origin="screen", name="screen (MuJoCo model)"),
        rrb.TimeSeriesView(origin="signals", contents=["$origin/x1_mm", "$origin/x2_mm"],
                           name="displacements x1, x2 [mm]", axis_x=axis),
        rrb.TimeSeriesView(origin="signals", contents=["$origin/panel_force_N", "$origin/exciter_force_N"],
                           name="panel and exciter forces [N]", axis_x=axis),
        row_shares=[3, 2, 2],
    )
    if with_curves:
        right = rrb.Vertical(
            rrb.TimeSeriesView(origin="curves/B1", name="B1 [mm] against omega_mrad_s", axis_x=axis),
            rrb.TimeSeriesView(origin="curves/B2", name="B2 [mm] against omega_mrad_s", axis_x=axis),
        )
        layout = rrb.Horizontal(left, right, column_shares=[3, 2])
    else:
        layout = left
    panel = rrb.TimePanel(timeline=OMEGA_TIMELINE if with_curves else SIM_TIME, play_state="playing",
                          loop_mode="all")
    return rrb.Blueprint(layout, panel, collapse_panels=False)


def _save(path: str | Path, fill) -> Path:
    def write(tmp):
        rec = rr.RecordingStream("vffs_mj")
        rec.save(str(tmp), default_blueprint=fill.blueprint)
        fill(rec)
        rec.disconnect()

    return write_atomic(path, write)


def log_sweep(result: SweepResult, path: str | Path) -> Path:
    """Write a recording of a sweep: amplitude curves, and the motion of an engine sweep.

    The motion is that of the MuJoCo up-sweep (else the first time-marching curve): the measured
    periods of each point, on ``sim_time`` and spread over ``omega_mrad_s`` between the point's
    frequency and the next one, the timeline the recording opens on.

    Parameters
    ----------
    result : SweepResult
        The sweep; its time-marching curves carry the motion (``Curve.trace``).
    path : str or Path
        The ``.rrd`` file to write, atomically.

    Returns
    -------
    Path
        The path written.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> result = vf.sweep(vf.Params.preset("paper"), method="mujoco")  # doctest: +SKIP
    >>> vf.log_sweep(result, "sweep.rrd")  # doctest: +SKIP
    """
    screen = build(result.params)
    marching = [c for c in result.curves if c.trace is not None]
    motion = next((c for c in marching if (c.method, c.direction) == ("mujoco", "up")), None)
    motion = motion or next(iter(marching), None)

    def fill(rec):
        screen_geometry(rec, screen)
        _log_curves(rec, result)
        if motion is not None:
            tr = _thin(motion.trace, per_period=24)
            force = exciter_force(result.params, tr.omega, _phase(tr) / tr.omega)
            _log_motion(rec, screen, tr.time, tr.x1, tr.x2, force, extra={"omega_rad_s": tr.omega},
                        sweep_index=_sweep_index(tr, motion.omega))

    grid = np.concatenate([c.omega for c in result.curves])
    fill.blueprint = _blueprint(with_curves=True, omega_range=(grid.min(), grid.max()))
    return _save(path, fill)


def _sweep_index(tr: Trace, grid: np.ndarray) -> np.ndarray:
    """Sequence numbers [mrad/s] that spread each point's samples towards the next frequency."""
    out = np.empty(len(tr.time), dtype=np.int64)
    bounds = np.nonzero(np.diff(tr.omega) != 0)[0] + 1
    order = list(grid)
    for s, e in zip([0, *bounds], [*bounds, len(tr.time)]):
        w = tr.omega[s]
        i = order.index(w)
        step = (order[i + 1] - w) if i + 1 < len(order) else (w - order[i - 1] if i else 1.0)
        frac = np.arange(e - s) / (e - s)
        out[s:e] = np.round(1e3 * (w + frac * step)).astype(np.int64)
    return out


def _thin(tr: Trace, per_period: int) -> Trace:
    """Keep about ``per_period`` samples of every excitation period (enough to see the motion)."""
    keep = []
    bounds = np.nonzero(np.diff(tr.omega) != 0)[0] + 1
    for s, e in zip([0, *bounds], [*bounds, len(tr.time)]):
        dt = tr.time[s + 1] - tr.time[s] if e - s > 1 else 1.0
        step = max(1, int(round(2 * np.pi / tr.omega[s] / dt / per_period)))
        keep.append(np.arange(e - 1, s - 1, -step)[::-1])
    k = np.concatenate(keep)
    return Trace(time=tr.time[k], omega=tr.omega[k], x1=tr.x1[k], x2=tr.x2[k])


def _phase(tr) -> np.ndarray:
    """Exciter phase of each trace sample: whole periods end where each point's samples end."""
    out = np.empty_like(tr.time)
    bounds = np.nonzero(np.diff(tr.omega) != 0)[0] + 1
    for s, e in zip([0, *bounds], [*bounds, len(tr.time)]):
        w = tr.omega[s]
        out[s:e] = w * (tr.time[s:e] - tr.time[e - 1])
    return out


def log_simulation(series, path: str | Path) -> Path:
    """Write a recording of one run at a fixed frequency (a :class:`~vffs_mj.results.TimeSeries`).

    Parameters
    ----------
    series : TimeSeries
        The run, e.g. from :func:`vffs_mj.simulate`: the screen's geometry, its motion and the
        exciter force on ``sim_time``.
    path : str or Path
        The ``.rrd`` file to write, atomically.

    Returns
    -------
    Path
        The path written.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> series = vf.simulate(vf.Params.preset("paper"), omega=100.0, duration=1.0)
    >>> vf.log_simulation(series, "simulation.rrd")  # doctest: +SKIP
    """

    def fill(rec):
        screen_geometry(rec, series.screen)
        _log_motion(rec, series.screen, series.time, series.x1, series.x2, series.exciter_force)

    fill.blueprint = _blueprint(with_curves=False)
    return _save(path, fill)


def log_run(result, path: str | Path, max_samples: int = 20000) -> Path:
    """Write a recording of a run-up or run-down (a :class:`~vffs_mj.machine.run.RunResult`).

    Besides the screen of :func:`log_simulation`, ``screen/main_frame/rotor`` is the rotor: its
    eccentric block (static, in the rotor's frame) turned by the logged rotation about the shaft;
    ``screen/exciter_force`` is the x component of the rotor's inertia force on the frame,
    m0 r (w^2 sin(phi) - w' cos(phi)); ``signals/rotor_speed_rad_s``, ``converter_rad_s`` and
    ``motor_torque_Nm`` join the displacements on ``sim_time``.
    """
    rotor = result.rotor
    screen = rotor.screen
    m = rotor.model
    step = max(1, int(np.ceil(len(result.time) / max_samples)))
    k = np.arange(0, len(result.time), step)
    time, phi, w = result.time[k], result.rotor_angle[k], result.rotor_speed[k]
    alpha = np.gradient(result.rotor_speed, result.time)[k]
    s = result.params.screen
    force = s.m0 * s.r * (w * w * np.sin(phi) - alpha * np.cos(phi))

    def fill(rec):
        screen_geometry(rec, screen)
        _log_motion(rec, screen, time, result.x1[k], result.x2[k], force, extra={
            "rotor_speed_rad_s": w, "converter_rad_s": result.converter[k],
            "motor_torque_Nm": result.motor_torque[k]})
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        body = m.body("exciter_rotor").id
        offset = d.xpos[body] - d.xpos[m.body("main_frame").id]
        rec.log("screen/main_frame/rotor/block", rr.Boxes3D(
            centers=[[0.0, -s.r, 0.0]], half_sizes=[[0.07, 0.05, 0.06]], colors=[[215, 50, 30, 255]],
            fill_mode="solid"), static=True)
        rec.log("screen/main_frame/rotor/shaft", rr.Cylinders3D(
            centers=[[0.0, 0.0, 0.0]], radii=[0.04], lengths=[0.18], colors=[[140, 140, 148, 255]],
            fill_mode="solid"), static=True)
        quat = np.c_[np.zeros((len(phi), 2)), np.sin(phi / 2), np.cos(phi / 2)]  # about z, xyzw
        rec.send_columns("screen/main_frame/rotor", indexes=[rr.TimeColumn(SIM_TIME, duration=time)],
                         columns=rr.Transform3D.columns(translation=np.tile(offset, (len(time), 1)),
                                                        quaternion=quat))

    fill.blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="screen", name="screen with its rotor (MuJoCo model)"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="signals", contents=["$origin/rotor_speed_rad_s", "$origin/converter_rad_s"],
                                   name="rotor speed and converter frequency [rad/s]"),
                rrb.TimeSeriesView(origin="signals", contents=["$origin/motor_torque_Nm"], name="motor torque [N m]"),
                rrb.TimeSeriesView(origin="signals", contents=["$origin/x1_mm", "$origin/x2_mm"],
                                   name="displacements x1, x2 [mm]"),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=SIM_TIME, play_state="playing", loop_mode="all"),
        collapse_panels=False,
    )
    return _save(path, fill)
