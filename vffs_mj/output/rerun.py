"""rerun recordings of any screen: its MuJoCo bodies moving, its panels by tension, its signals, its curves.

The screen is drawn from its compiled MJCF (:mod:`vffs_mj.mj.model`): every body's geoms once, in
the body's frame, and each body's pose over ``sim_time`` from MuJoCo's kinematics at the logged
coordinates (qpos[joints] = :attr:`vffs_mj.screens.Screen.joint_map` q; a rotor drive's hinges at
the rotors' angles). The displacements are magnified by the screen's
:attr:`~vffs_mj.screens.Screen.draw_magnify` (the planar screen's millimetres on a deck of metres:
40; the paper's screen: 1) in the 3D view only; the signals are true values.

Entities
--------
``screen/<body>/<child body>/...``
    The MJCF's bodies in its tree (the paper's screen: ``screen/main_frame``,
    ``screen/main_frame/floating_frame``), their geometry static, their transforms on ``sim_time``.
``screen/panels/panelN``
    Each panel as a thin capsule between its anchors, coloured by tension (grey when slack).
``screen/exciter_force``
    An arrow for the exciter's force on the main frame, along its line.
``screen/points/<name>``
    The screen's measuring points (the planar screen's feed end, centre and discharge end of each
    frame, :meth:`vffs_mj.screens.Screen.measuring_points`): the point and its path over the last
    period.
``signals/x1_mm``, ``signals/x2_mm``, ``signals/<coordinate>``, ``signals/panel_force_N``, ``signals/panelN_force_N``, ``signals/exciter_force_N``
    Time series on ``sim_time`` (``signals/omega_rad_s`` too for sweeps; a run's rotor speeds and
    torque).
``curves/<B1|B2>/<series>``
    Amplitude-frequency curves on the ``omega_mrad_s`` timeline (frequency in mrad/s as an
    integer sequence): ``analytic/branchK`` one entity per branch of the analytic curve,
    ``mujoco_up``, ``newmark_down``, ... the sweeps as points.

Everything time-dependent is sent with ``rr.send_columns``.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..errors import ParamError
from ..files import write_atomic
from ..mj.model import ScreenModel, build
from ..results import Curve, SweepResult, Trace, coordinate_columns, coordinate_values
from ..screens import as_screen

__all__ = ["log_sweep", "log_simulation", "log_run", "log_orbit", "screen_geometry"]

SIM_TIME = "sim_time"
OMEGA_TIMELINE = "omega_mrad_s"
_SLACK_RGBA = np.array([150, 150, 150, 255], dtype=np.uint8)


def _rgba(model: mujoco.MjModel, geom: int) -> list[int]:
    mat = model.geom_matid[geom]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[geom]
    return [int(255 * c) for c in rgba]


def _paths(m: mujoco.MjModel) -> dict[int, str]:
    """Entity path of every body but the world, following the MJCF's tree."""
    out = {0: "screen"}
    for b in range(1, m.nbody):
        name = m.body(b).name or f"body{b}"
        out[b] = f"{out[int(m.body_parentid[b])]}/{name}"
    return out


def _xyzw(q: np.ndarray) -> np.ndarray:
    """MuJoCo's (w, x, y, z) quaternions as rerun's (x, y, z, w)."""
    q = np.asarray(q)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def _relative(d: mujoco.MjData, m: mujoco.MjModel, b: int):
    """(translation, quaternion wxyz) of body b in its parent's frame."""
    p = int(m.body_parentid[b])
    inv = np.empty(4)
    mujoco.mju_negQuat(inv, d.xquat[p])
    t = np.empty(3)
    mujoco.mju_rotVecQuat(t, d.xpos[b] - d.xpos[p], inv)
    q = np.empty(4)
    mujoco.mju_mulQuat(q, inv, d.xquat[b])
    return t, q


def screen_geometry(rec: rr.RecordingStream, screen: ScreenModel) -> None:
    """Log every body's boxes and cylinders, static, in the body's frame at the model's rest pose."""
    m = screen.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    paths = _paths(m)
    inv = np.empty(4)
    for body, path in paths.items():
        boxes, cyls = [], []
        mujoco.mju_negQuat(inv, d.xquat[body])
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != body:
                continue
            pos = np.empty(3)
            mujoco.mju_rotVecQuat(pos, d.geom_xpos[g] - d.xpos[body], inv)
            gq, rel = np.empty(4), np.empty(4)
            mujoco.mju_mat2Quat(gq, d.geom_xmat[g])
            mujoco.mju_mulQuat(rel, inv, gq)
            item = (pos, m.geom_size[g], _xyzw(rel), _rgba(m, g))
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
                boxes.append(item)
            elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER:
                cyls.append(item)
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


def _z_onto(v: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) turning +z onto the directions v (n, 3)."""
    v = v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-300)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(np.broadcast_to(z, v.shape), v)
    c = v @ z
    q = np.concatenate([axis, (1.0 + c)[:, None]], axis=1)
    flip = c < -1 + 1e-12  # opposite: half a turn about x
    q[flip] = [1.0, 0.0, 0.0, 0.0]
    return (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(np.float32)


def _kinematics(compiled: ScreenModel, q: np.ndarray, rotor_angles=None, magnify: float = 1.0):
    """Per sample: every body's pose in its parent (translations (n, B, 3), quaternions wxyz (n, B, 4)), the
    panels' anchors (n, P, 2, 3) and the exciter site (n, 3), from MuJoCo's kinematics."""
    m = compiled.model
    d = mujoco.MjData(m)
    n = len(q)
    qpos = compiled.qpos_of(np.asarray(q) * magnify)
    if rotor_angles is not None and len(compiled.rotors):
        addr = [m.jnt_qposadr[j] for j in compiled.rotors]
        qpos[:, addr] = np.asarray(rotor_angles).reshape(n, -1)[:, :len(addr)]
    B = m.nbody
    trans, quats = np.empty((n, B, 3)), np.empty((n, B, 4))
    sites = [[m.wrap_objid[m.tendon_adr[t] + k] for k in (0, 1)] for t in compiled.panels]
    anchors = np.empty((n, len(sites), 2, 3))
    exciter = m.site("exciter").id if "exciter" in [m.site(i).name for i in range(m.nsite)] else -1
    ex = np.zeros((n, 3))
    for i in range(n):
        d.qpos[:] = qpos[i]
        mujoco.mj_kinematics(m, d)
        for b in range(1, B):
            trans[i, b], quats[i, b] = _relative(d, m, b)
        for k, (a, bb) in enumerate(sites):
            anchors[i, k, 0], anchors[i, k, 1] = d.site_xpos[a], d.site_xpos[bb]
        if exciter >= 0:
            ex[i] = d.site_xpos[exciter]
    return trans, quats, anchors, ex


def _exciter_axis(compiled: ScreenModel) -> np.ndarray:
    """The exciter's line in the world at rest: the screen's :attr:`~vffs_mj.screens.Screen.exciter_line`
    (along and normal to the deck) in the axes of the main frame body at rest (its x along the deck)."""
    m = compiled.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    R = d.xmat[m.body("main_frame").id].reshape(3, 3)
    along, normal = compiled.screen.exciter_line
    return R @ np.array([along, 0.0, normal])


def _log_motion(rec, compiled: ScreenModel, time, q, exciter_force, extra=None, sweep_index=None,
                rotor_angles=None, per_period: int | None = None) -> None:
    """Bodies' transforms, panel capsules, exciter arrow, measuring points and signals over ``sim_time``.

    ``sweep_index`` (integers, one a sample) also places every sample on the ``omega_mrad_s``
    timeline, so that scrubbing the frequency plays the motion of each point of a sweep.
    """
    screen = compiled.screen
    idx = [rr.TimeColumn(SIM_TIME, duration=np.asarray(time, dtype=float))]
    if sweep_index is not None:
        idx.append(rr.TimeColumn(OMEGA_TIMELINE, sequence=sweep_index))
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = len(time)
    m = compiled.model
    magnify = screen.draw_magnify
    trans, quats, anchors, ex = _kinematics(compiled, q, rotor_angles, magnify)
    for b, path in _paths(m).items():
        if b == 0 or (np.ptp(trans[:, b], axis=0).max() == 0 and np.ptp(quats[:, b], axis=0).max() == 0):
            if b:
                rec.log(path, rr.Transform3D(translation=trans[0, b], quaternion=rr.Quaternion(xyzw=_xyzw(quats[0, b]))),
                        static=True)
            continue
        rec.send_columns(path, indexes=idx, columns=rr.Transform3D.columns(
            translation=trans[:, b], quaternion=_xyzw(quats[:, b]).astype(np.float32)))
    total = np.zeros(n)
    if len(compiled.panels):
        force = compiled.panel_forces_at(q)
        total = force.sum(axis=1)
        colors = _tension_colors(force, float(force.max()))
        for j, t in enumerate(compiled.panels):
            name = m.tendon(t).name
            start, end = anchors[:, j, 0], anchors[:, j, 1]
            rec.send_columns(f"screen/panels/{name}", indexes=idx, columns=rr.Capsules3D.columns(
                translations=start, lengths=np.linalg.norm(end - start, axis=1).astype(np.float32),
                radii=np.full(n, 0.012, dtype=np.float32), quaternions=_z_onto(end - start), colors=colors[:, j]))
    if np.any(ex):
        peak = max(float(np.abs(exciter_force).max()), 1e-9)
        vectors = np.outer(0.6 * exciter_force / peak, _exciter_axis(compiled))
        rec.send_columns("screen/exciter_force", indexes=idx, columns=rr.Arrows3D.columns(
            vectors=vectors, origins=ex, colors=np.tile([200, 40, 200, 255], (n, 1)).astype(np.uint8),
            radii=np.full(n, 0.02, dtype=np.float32)).partition(np.ones(n, dtype=int)))
    _log_points(rec, compiled, q, idx, magnify, per_period or n)
    i, j = screen.main, screen.relative
    signals = {"x1_mm": q[:, i] * 1e3, "x2_mm": q[:, j] * 1e3, "panel_force_N": total, "exciter_force_N": exciter_force}
    for name, values in zip(coordinate_columns(screen), coordinate_values(screen, q).T):
        signals[name] = values
    if len(compiled.panels):
        for k in range(force.shape[1]):
            signals[f"panel{k + 1}_force_N"] = force[:, k]
    signals.update(extra or {})
    for name, values in signals.items():
        rec.send_columns(f"signals/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=values))


def _log_points(rec, compiled: ScreenModel, q, idx, magnify: float, per_period: int) -> None:
    """The measuring points (:meth:`vffs_mj.screens.Screen.measuring_points`): each point over time and its
    path over the last ``per_period`` samples, in the deck's plane of the main frame body at rest."""
    points = compiled.screen.measuring_points()
    if not points:
        return
    m = compiled.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    body = m.body("main_frame").id
    R, origin = d.xmat[body].reshape(3, 3), d.xpos[body].copy()
    for name, along, normal, G in points:
        disp = (q @ G.T) * magnify  # (n, 2): along, normal
        world = origin + np.outer(along + disp[:, 0], R[:, 0]) + np.outer(normal + disp[:, 1], R[:, 2])
        last = world[-per_period:]
        rec.log(f"screen/points/{name}/path", rr.LineStrips3D([np.vstack([last, last[:1]])], radii=0.002,
                                                              colors=[[40, 90, 160, 255]]), static=True)
        rec.send_columns(f"screen/points/{name}", indexes=idx, columns=rr.Points3D.columns(
            positions=world, radii=np.full(len(world), 0.01, dtype=np.float32)).partition(np.ones(len(world), dtype=int)))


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
            if c.method in ("analytic", "periodic") and c.direction == "":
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
                path = f"curves/{key}/{c.method}_{c.direction}" if c.direction else f"curves/{key}/{c.method}"
                order = np.argsort(c.omega, kind="stable") if not c.direction else np.arange(len(c.omega))
                seq = np.round(c.omega[order] * 1e3).astype(np.int64)
                rec.log(path, rr.SeriesPoints(colors=colors.get((c.method, c.direction), [100, 100, 100]),
                                              names=f"{c.label} {key}",
                                              markers="up" if c.direction == "up" else "down",
                                              marker_sizes=3.0), static=True)
                rec.send_columns(path, indexes=[rr.TimeColumn(OMEGA_TIMELINE, sequence=seq)],
                                 columns=rr.Scalars.columns(scalars=y[order]))


def _signal_views(screen, axis=None) -> list:
    views = [rrb.TimeSeriesView(origin="signals", contents=["$origin/x1_mm", "$origin/x2_mm"],
                                name="displacements x1, x2 [mm]", axis_x=axis),
             rrb.TimeSeriesView(origin="signals", contents=["$origin/panel_force_N", "$origin/exciter_force_N"],
                                name="panel and exciter forces [N]", axis_x=axis)]
    extra = coordinate_columns(screen)
    if extra:
        views.append(rrb.TimeSeriesView(origin="signals", contents=[f"$origin/{c}" for c in extra],
                                        name="the other coordinates [mm, mrad]", axis_x=axis))
    return views


def _blueprint(screen, with_curves: bool, omega_range=None, extra_views=()) -> rrb.Blueprint:
    axis = None
    if with_curves and omega_range is not None:
        # Show the whole sweep, not a window around the time cursor.
        lo, hi = (int(round(w * 1e3)) for w in omega_range)
        axis = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seq=lo),
                                                     end=rrb.TimeRangeBoundary.absolute(seq=hi)))
    magnify = "" if screen.draw_magnify == 1 else f", motion x{screen.draw_magnify:g}"
    views = [rrb.Spatial3DView(origin="screen", name=f"{screen.title} (MuJoCo model{magnify})"),
             *_signal_views(screen, axis), *extra_views]
    left = rrb.Vertical(*views, row_shares=[3] + [2] * (len(views) - 1))
    if with_curves:
        right = rrb.Vertical(
            rrb.TimeSeriesView(origin="curves/B1", name="B1 [mm] against omega_mrad_s", axis_x=axis),
            rrb.TimeSeriesView(origin="curves/B2", name="B2 [mm] against omega_mrad_s", axis_x=axis),
        )
        layout = rrb.Horizontal(left, right, column_shares=[3, 2])
    else:
        layout = left
    panel = rrb.TimePanel(timeline=OMEGA_TIMELINE if with_curves and omega_range is not None else SIM_TIME,
                          play_state="playing", loop_mode="all")
    return rrb.Blueprint(layout, panel, collapse_panels=False)


def _save(path: str | Path, fill) -> Path:
    """Record with ``fill(rec)`` into ``path`` atomically; rerun's own failure to open or write the file
    (a missing or read-only folder) is an ``OSError`` naming ``path``, and no file is left."""
    import errno

    def write(tmp):
        rec = rr.RecordingStream("vffs_mj")
        try:
            rec.save(str(tmp), default_blueprint=fill.blueprint)
        except RuntimeError as exc:  # rerun's message names the temporary file: say only why
            rec.disconnect()
            reason = str(exc).split(", path:")[0].split(":", 1)[-1].strip() or "cannot be created"
            raise OSError(errno.EIO, f"the recording cannot be written ({reason})", str(path)) from None
        fill(rec)
        rec.disconnect()
        if not tmp.exists() or tmp.stat().st_size == 0:
            raise OSError(errno.EIO, "the recording was not written (is the disk full?)", str(path))

    return write_atomic(path, write)


def _orbit_samples(params, omega: float, periods: int):
    """(times, q, exciter force) of ``periods`` periods of the exact orbit at ``omega`` (720 samples a period)."""
    from ..exact.continuation import solutions_at
    from ..exact.operating import pick_orbit
    from ..exact.periodic import orbit_motion

    orbits = solutions_at(params, [float(omega)]).orbits[0]
    if not orbits:
        raise ParamError(f"omega = {omega:g} rad/s: no periodic orbit found to record")
    motion = orbit_motion(pick_orbit(orbits), 720)
    T = 2 * math.pi / omega
    times = np.concatenate([k * T + motion.t for k in range(periods)])
    q = np.tile(motion.q, (periods, 1))
    return times, q, as_screen(params).exciter_force(omega, times), len(motion.t)


def log_orbit(params, omega: float, path: str | Path, periods: int = 2) -> Path:
    """Write a recording of a screen's exact periodic motion at one frequency.

    Parameters
    ----------
    params : Params or Screen
        The screen (any model of :mod:`vffs_mj.screens`).
    omega : float
        The exciter's angular frequency [rad/s].
    path : str or Path
        The ``.rrd`` file to write, atomically.
    periods : int
        How many periods of the orbit to record on ``sim_time``.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    ParamError
        For a frequency that is not a finite number > 0, or ``periods`` below 1.

    Notes
    -----
    The orbit is the stable one of largest B2 (:func:`vffs_mj.exact.operating.pick_orbit`), the one
    ``vffs design`` reports; its motion is the exact piecewise-linear solution, not a time march.
    """
    if isinstance(omega, bool) or not isinstance(omega, (int, float)) or not (math.isfinite(omega) and omega > 0):
        raise ParamError(f"omega = {omega!r}: must be a finite number > 0 [rad/s]", "omega")
    if int(periods) < 1:
        raise ParamError(f"periods = {periods!r}: must be at least 1", "periods")
    screen = as_screen(params)
    compiled = build(screen, drive="force")
    times, q, force, per = _orbit_samples(screen, float(omega), int(periods))

    def fill(rec):
        screen_geometry(rec, compiled)
        _log_motion(rec, compiled, times, q, force, per_period=per)

    fill.blueprint = _blueprint(screen, with_curves=False)
    return _save(path, fill)


def log_sweep(result: SweepResult, path: str | Path) -> Path:
    """Write a recording of a sweep: amplitude curves, and the motion of an engine sweep.

    The motion is that of the MuJoCo up-sweep (else the first time-marching curve): the measured
    periods of each point, on ``sim_time`` and spread over ``omega_mrad_s`` between the point's
    frequency and the next one, the timeline the recording opens on. A sweep without time marching
    records two periods of the exact orbit at three quarters of its range (on ``sim_time``).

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
    screen = as_screen(result.params)
    compiled = build(screen, drive="force")
    marching = [c for c in result.curves if c.trace is not None]
    motion = next((c for c in marching if (c.method, c.direction) == ("mujoco", "up")), None)
    motion = motion or next(iter(marching), None)
    grid = np.concatenate([c.omega for c in result.curves])
    orbit = None
    if motion is None and result.curve("periodic") is not None:
        w_show = float(grid.min() + 0.75 * (grid.max() - grid.min()))
        orbit = _orbit_samples(screen, w_show, 2)

    def fill(rec):
        screen_geometry(rec, compiled)
        _log_curves(rec, result)
        if motion is not None:
            tr = _thin(motion.trace, per_period=24)
            force = screen.exciter_force(tr.omega, _phase(tr) / tr.omega)
            _log_motion(rec, compiled, tr.time, tr.q, force, extra={"omega_rad_s": tr.omega},
                        sweep_index=_sweep_index(tr, motion.omega), per_period=24)
        elif orbit is not None:
            times, q, force, per = orbit
            _log_motion(rec, compiled, times, q, force, per_period=per)

    fill.blueprint = _blueprint(screen, with_curves=True,
                                omega_range=(grid.min(), grid.max()) if motion is not None else None)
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
    return Trace(time=tr.time[k], omega=tr.omega[k], q=tr.q[k], main=tr.main, relative=tr.relative)


def _phase(tr) -> np.ndarray:
    """Exciter phase of each trace sample: whole periods end where each point's samples end."""
    out = np.empty_like(tr.time)
    bounds = np.nonzero(np.diff(tr.omega) != 0)[0] + 1
    for s, e in zip([0, *bounds], [*bounds, len(tr.time)]):
        w = tr.omega[s]
        out[s:e] = w * (tr.time[s:e] - tr.time[e - 1])
    return out


def _stride(n: int, max_frames: int) -> np.ndarray:
    return np.arange(0, n, max(1, int(math.ceil(n / max(int(max_frames), 1)))))


def log_simulation(series, path: str | Path, max_frames: int = 20000) -> Path:
    """Write a recording of one run at a fixed frequency (a :class:`~vffs_mj.results.TimeSeries`).

    Parameters
    ----------
    series : TimeSeries
        The run, e.g. from :func:`vffs_mj.simulate`: the screen's geometry, its motion and the
        exciter force on ``sim_time``; a rotor drive's speeds, phase difference and torque.
    path : str or Path
        The ``.rrd`` file to write, atomically.
    max_frames : int
        Most samples recorded: a longer run is recorded at every k-th step.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    ParamError
        For ``max_frames`` below 2.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> series = vf.simulate(vf.Params.preset("paper"), omega=100.0, duration=1.0)
    >>> vf.log_simulation(series, "simulation.rrd")  # doctest: +SKIP
    """
    if int(max_frames) < 2:
        raise ParamError(f"max_frames = {max_frames!r}: must be at least 2", "max_frames")
    screen = series.screen
    compiled = build(screen, drive="force")
    k = _stride(len(series.time), max_frames)
    dt = float(series.time[1] - series.time[0]) if len(series.time) > 1 else 1.0
    per = max(1, min(len(k), round(2 * math.pi / series.omega / dt / max(1, k[1] - k[0] if len(k) > 1 else 1))))
    extra = {}
    if series.rotor is not None:
        from ..results import ROTOR_COLUMNS

        extra = {name: series.rotor[k, i] for i, name in enumerate(ROTOR_COLUMNS)}

    def fill(rec):
        screen_geometry(rec, compiled)
        _log_motion(rec, compiled, series.time[k], series.q[k], series.exciter_force[k], extra=extra, per_period=per)

    fill.blueprint = _blueprint(screen, with_curves=False)
    return _save(path, fill)


def log_run(result, path: str | Path, max_samples: int = 20000) -> Path:
    """Write a recording of a run-up or run-down (a :class:`~vffs_mj.machine.run.RunResult`).

    Besides the screen of :func:`log_simulation` (the measuring points' paths over the last
    revolution), the rotor bodies of the screen's rotor drive turn
    with the run's rotor angles (the paper's screen: ``screen/main_frame/exciter_rotor``);
    ``screen/exciter_force`` is the rotors' inertia force along the exciter's line,
    m0 r (w^2 sin(phi) - w' cos(phi)); ``signals/rotor_speed_rad_s``, ``converter_rad_s`` and
    ``motor_torque_Nm`` join the displacements on ``sim_time``.

    Parameters
    ----------
    result : RunResult
        The run, from :func:`vffs_mj.run_up` or :func:`vffs_mj.run_down`.
    path : str or Path
        The ``.rrd`` file to write, atomically.
    max_samples : int
        Most samples recorded: a longer run is recorded at every k-th step.

    Returns
    -------
    Path
        The path written.
    """
    rotor = result.rotor
    compiled = rotor.screen
    screen = compiled.screen
    k = _stride(len(result.time), max_samples)
    time = result.time[k]
    speeds = result.rotor_speeds if result.rotor_speeds is not None else result.rotor_speed[:, None]
    angles = result.rotor_angles if result.rotor_angles is not None else result.rotor_angle[:, None]
    alpha = np.gradient(speeds, result.time, axis=0)
    force = screen.rotor_force(angles[k], speeds[k], alpha[k])
    q = result.q if result.q is not None else np.column_stack([result.x1, result.x2])
    # the measuring points' paths: the last revolution of the rotor
    dt = float(time[1] - time[0]) if len(time) > 1 else 1.0
    w_end = abs(float(speeds[-1, 0]))
    per = max(2, min(len(k), round(2 * math.pi / w_end / dt))) if w_end > 0 else len(k)

    def fill(rec):
        screen_geometry(rec, compiled)
        _log_motion(rec, compiled, time, q[k], force, rotor_angles=angles[k], per_period=per, extra={
            "rotor_speed_rad_s": result.rotor_speed[k], "converter_rad_s": result.converter[k],
            "motor_torque_Nm": result.motor_torque[k]})

    fill.blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="screen", name=f"{screen.title} with its rotor (MuJoCo model)"),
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
