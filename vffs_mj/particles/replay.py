"""The bed in MuJoCo on a recorded deck motion, one-way: the bed of Yade's comparison, in MuJoCo.

:mod:`vffs_mj.particles.yade_screen` runs Yade on the panels' and beams' recorded motion; the
screen does not feel the bed there. This module runs MuJoCo the same way: each panel link is a box
and each beam a cylinder, every one a heavy body on three joints (along, normal, a hinge about the
cross axis) whose positions and velocities are set before every step to the recorded motion
(piecewise linear between the samples, as Yade's), the particles and their contact those of
:mod:`vffs_mj.particles.screen`. Against the two-way run it isolates the coupling (the light
panels yield to the bed's impacts); against Yade it isolates the contact law.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError
from .rigid import damping_ratio
from .screen import DISCHARGED, LOST, SPILLED, BEAM_RADIUS, ScreenBedRun

__all__ = ["replay_mujoco", "KINEMATIC_MASS"]

KINEMATIC_MASS = 1.0e6
"""A kinematic link's or beam's mass [kg]: its motion is set every step; the mass keeps the bed's
reaction within a step negligible."""


def _xml(run: ScreenBedRun, bed, params, dt: float) -> str:
    from ..screens.flexible import flexible_panel

    panel = flexible_panel(params)
    link = panel.length / panel.n_links
    g = run.deck_rotation.T @ np.array([0.0, 0.0, -9.80665])
    zeta = damping_ratio(float(bed.restitution))
    wn = 1.0 / bed.contact_time
    lines = [
        '<mujoco model="vffs_bed_replay">',
        f'  <option timestep="{dt:.9g}" gravity="{g[0]:.9g} 0 {g[2]:.9g}" cone="elliptic" impratio="10" '
        'integrator="Euler"/>',
        f'  <size memory="{64 + len(run.diameters) // 4}M"/>',
        "  <default>",
        f'    <geom friction="{bed.friction:.9g} 0 0" condim="3" solref="{-wn * wn:.9g} {-2 * zeta * wn:.9g}" '
        'solimp="0.99 0.999 0.0001 0.5 2" margin="0" contype="2" conaffinity="2"/>',
        "  </default>",
        "  <worldbody>",
    ]
    for j in range(run.links.shape[1]):
        lines += [f'    <body name="link{j}">',
                  f'      <joint name="link{j}_x" type="slide" axis="1 0 0"/>',
                  f'      <joint name="link{j}_z" type="slide" axis="0 0 1"/>',
                  f'      <joint name="link{j}_a" type="hinge" axis="0 1 0"/>',
                  f'      <geom type="box" size="{link / 2:.9g} {panel.width / 2:.9g} {panel.thickness / 2:.9g}" '
                  f'pos="{link / 2:.9g} 0 0" mass="{KINEMATIC_MASS:g}" contype="0"/>',
                  "    </body>"]
    for j in range(run.beams.shape[1]):
        lines += [f'    <body name="beam{j}">',
                  f'      <joint name="beam{j}_x" type="slide" axis="1 0 0"/>',
                  f'      <joint name="beam{j}_z" type="slide" axis="0 0 1"/>',
                  f'      <geom type="cylinder" size="{BEAM_RADIUS}" fromto="0 -0.4 0 0 0.4 0" mass="{KINEMATIC_MASS:g}" '
                  'contype="0"/>',
                  "    </body>"]
    for k, d in enumerate(run.diameters):
        lines += [f'    <body name="p{k}" pos="-8 0 {3 + 0.02 * k:.6g}">',
                  f'      <joint name="p{k}_x" type="slide" axis="1 0 0"/>',
                  f'      <joint name="p{k}_z" type="slide" axis="0 0 1"/>',
                  f'      <geom name="p{k}" type="sphere" size="{d / 2:.9g}" mass="{run.masses[k]:.9g}" contype="0" '
                  'conaffinity="0"/>',
                  "    </body>"]
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)


def replay_mujoco(run: ScreenBedRun, bed, params) -> ScreenBedRun:
    """March the particles of ``run`` in MuJoCo on its recorded panels and beams (module docstring).

    The particles enter where and when the run placed them; the record is :class:`ScreenBedRun`'s at
    the run's samples, the screen's own arrays copied from it.
    """
    import dataclasses

    import mujoco

    dt = run.dt
    m = mujoco.MjModel.from_xml_string(_xml(run, bed, params, dt))
    d = mujoco.MjData(m)
    L, B, pool = run.links.shape[1], run.beams.shape[1], len(run.diameters)
    jq = lambda name: m.jnt_qposadr[m.joint(name).id]  # noqa: E731
    jv = lambda name: m.jnt_dofadr[m.joint(name).id]  # noqa: E731
    lq = np.array([[jq(f"link{j}_{c}") for c in "xza"] for j in range(L)])
    lv = np.array([[jv(f"link{j}_{c}") for c in "xza"] for j in range(L)])
    bq = np.array([[jq(f"beam{j}_{c}") for c in "xz"] for j in range(B)])
    bv = np.array([[jv(f"beam{j}_{c}") for c in "xz"] for j in range(B)])
    px = np.array([jq(f"p{k}_x") for k in range(pool)])
    pz = np.array([jq(f"p{k}_z") for k in range(pool)])
    vx = np.array([jv(f"p{k}_x") for k in range(pool)])
    vz = np.array([jv(f"p{k}_z") for k in range(pool)])
    geoms = np.array([m.geom(f"p{k}").id for k in range(pool)])
    bodies = np.array([m.body(f"p{k}").id for k in range(pool)])
    # the particles' start: their bodies sit at (-8, 3 + 0.02 k); qpos is the offset from there
    home = np.column_stack([np.full(pool, -8.0), 3.0 + 0.02 * np.arange(pool)])
    angle = np.arctan2(-run.links[:, :, 3], run.links[:, :, 2])  # the hinge about +y turns x to (cos, -sin)
    poses = np.concatenate([run.links[:, :, :2], angle[:, :, None]], axis=2)  # (n, L, 3)
    ts = run.time
    stride = run.stride
    released = np.where(np.isnan(run.released), np.inf, np.maximum(run.released, 0.0))
    order = np.argsort(released, kind="stable")
    nxt = 0
    n = len(ts)
    xz = np.full((n, pool, 2), np.nan)
    vxz = np.full((n, pool, 2), np.nan)
    contact = np.zeros((n, pool), dtype=bool)
    force = np.zeros((n, 2))
    bed_mass = np.zeros(n)
    left = np.full(pool, np.nan)
    left_x = np.full(pool, np.nan)
    exit = np.zeros(pool, dtype=np.int8)
    active = np.zeros(pool, dtype=bool)
    g2p = np.full(m.ngeom, -1, dtype=int)
    g2p[geoms] = np.arange(pool)
    touched = np.zeros(pool, dtype=bool)
    length = params.planar.deck_length
    gravity = (run.deck_rotation.T @ np.array([0.0, 0.0, -9.80665]))[[0, 2]]
    # the deck's pose at time 0 is the first sample's less a step (the record starts after a step)
    total = n * stride
    for i in range(total):
        t = i * dt
        while nxt < pool and released[order[nxt]] <= t + 1e-12:
            k = order[nxt]
            d.qpos[px[k]], d.qpos[pz[k]] = run.release_xz[k] - home[k]
            d.qvel[vx[k]] = d.qvel[vz[k]] = 0.0
            m.geom_contype[geoms[k]] = m.geom_conaffinity[geoms[k]] = 2
            m.body_contype[bodies[k]] = m.body_conaffinity[bodies[k]] = 2
            active[k] = True
            nxt += 1
        # the deck between the samples before and after t + dt (linear), its velocity their slope
        s = (i + 1) / stride - 1.0  # the sample index of the step's end, fractional
        a = int(min(max(math.floor(s), 0), n - 2)) if n > 1 else 0
        w = min(max(s - a, 0.0), 1.0) if n > 1 else 0.0
        h = ts[1] - ts[0] if n > 1 else dt
        pose = (1 - w) * poses[a] + w * poses[min(a + 1, n - 1)]
        rate = (poses[min(a + 1, n - 1)] - poses[a]) / h
        beam = (1 - w) * run.beams[a] + w * run.beams[min(a + 1, n - 1)]
        beam_rate = (run.beams[min(a + 1, n - 1)] - run.beams[a]) / h
        # set the state at the step's start: one step back along the rate
        d.qpos[lq] = pose - rate * dt
        d.qvel[lv] = rate
        d.qpos[bq] = beam - beam_rate * dt
        d.qvel[bv] = beam_rate
        mujoco.mj_step(m, d)
        nc = d.ncon
        if nc:
            gg = d.contact.geom[:nc]
            p1, p2 = g2p[gg[:, 0]], g2p[gg[:, 1]]
            touched[p1[p1 >= 0]] = True
            touched[p2[p2 >= 0]] = True
        if (i + 1) % stride == 0:
            row = (i + 1) // stride - 1
            idx = np.flatnonzero(active)
            x = d.qpos[px[idx]] + home[idx, 0]
            z = d.qpos[pz[idx]] + home[idx, 1]
            gone = (x > length / 2 + 0.05) | (x < -length / 2 - 0.05) | (z < -0.25)
            for k, xk in zip(idx[gone], x[gone]):
                left[k], left_x[k] = t + dt, xk
                exit[k] = DISCHARGED if xk > length / 2 + 0.05 else SPILLED if xk < -length / 2 - 0.05 else LOST
                m.geom_contype[geoms[k]] = m.geom_conaffinity[geoms[k]] = 0
                m.body_contype[bodies[k]] = m.body_conaffinity[bodies[k]] = 0
                active[k] = False
            idx = np.flatnonzero(active)
            xz[row, idx, 0] = d.qpos[px[idx]] + home[idx, 0]
            xz[row, idx, 1] = d.qpos[pz[idx]] + home[idx, 1]
            vxz[row, idx, 0], vxz[row, idx, 1] = d.qvel[vx[idx]], d.qvel[vz[idx]]
            contact[row] = touched & active
            acc = np.column_stack([d.qacc[vx[idx]], d.qacc[vz[idx]]])
            force[row] = np.sum(run.masses[idx, None] * (gravity - acc), axis=0)
            bed_mass[row] = float(np.sum(run.masses[idx]))
            touched[:] = False
    if not np.all(np.isfinite(force)):
        raise SimulationError("the replayed bed diverged")
    return dataclasses.replace(run, xz=xz, vxz=vxz, contact=contact, on_panel=contact, force=force, bed_mass=bed_mass,
                               left=left, left_x=left_x, exit=exit, draws=0, interrupted=False)
