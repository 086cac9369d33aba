"""The bed on the screen in Yade, the deck's motion prescribed from the MuJoCo run: the reference of item 2.

A run of :mod:`vffs_mj.particles.screen` records, at every sample, each panel link's pose and
each beam's axis. :func:`yade_screen_script` writes a Yade script in which the links are boxes
(the chains' links: length L0 / n, the panel's thickness) and the beams spheres of the beams'
radius on the deck's plane (a sphere and a sphere centred in one plane touch as a disc and a
cylinder do), all kinematic: at every sample their velocities are set to reach the recorded pose
at the next one (piecewise linear in time). The particles are the MuJoCo run's, placed where and
when it placed them (the start's bed, then the feed), on Yade's Hertz-Mindlin contact
(:mod:`vffs_mj.particles.yade`: Young's modulus for about 1e-4 s of contact, Poisson 0.3,
friction angle atan(mu), ``en = es`` the restitution), their rotations and the cross-deck
translation blocked. As in the MuJoCo bed each sphere stands for a row of b / d spheres across
the panel's width b: its density and its Young's modulus are both b / d times the material's,
which leaves the motion of a sphere on a rigid surface unchanged (Hertz: contact acceleration
scales as E / m) and makes its force the row's. The screen does not feel the bed here (one-way):
what the comparison measures is the contact law on the same motion.

The script records at every sample the particles' positions and velocities, whether each touches
anything, and the force on the kinematic bodies averaged over the steps since the last sample. A
particle past the deck's ends or below it is erased, as in the MuJoCo bed; no particle passes
the panels (the comparison's case has no fines).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParamError, SimulationError
from .screen import DISCHARGED, LOST, SPILLED, ScreenBedRun
from .yade import YADE_YOUNG, run_script

__all__ = ["yade_screen_script", "run_yade_screen"]


def yade_screen_script(run: ScreenBedRun, bed, params, out: str, young: float = YADE_YOUNG,
                       accumulate_every: int = 5) -> str:
    """The Yade script of ``run``'s case (module docstring); it writes ``out`` (an ``.npz``-free text)."""
    from ..screens.flexible import flexible_panel

    panel = flexible_panel(params)
    width = panel.width
    link = panel.length / panel.n_links
    length = params.planar.deck_length
    g = [float(v) for v in run.deck_rotation.T @ np.array([0.0, 0.0, -9.80665])]
    if len(set(np.round(run.diameters, 9))) > 1:
        raise ParamError("the Yade comparison takes one size class (sizes=(d,), fractions=(1.0,)): rows of different "
                         "sizes scale their materials differently", "sizes")
    d = float(run.diameters[0])
    scale = width / d
    played = ~np.isnan(run.released)  # -inf: the start's bed, placed at 0
    released = np.where(played, np.maximum(np.nan_to_num(run.released, nan=np.inf), 0.0), np.inf)
    order = np.argsort(released, kind="stable")
    feed = [(float(released[k]), float(run.release_xz[k, 0]), float(run.release_xz[k, 1]), int(k))
            for k in order if played[k]]
    times = [float(t) for t in run.time]
    links = run.links.tolist()
    beams = run.beams.tolist()
    en = max(float(bed.restitution), 1e-3)
    return f'''# written by vffs_mj.particles.yade_screen: the bed on the screen's prescribed deck in Yade
import math
from yade import *
L, l, t, rb, r = {length!r}, {link!r}, {panel.thickness!r}, 0.03, {d / 2!r}
times, links, beams, feed = {times!r}, {links!r}, {beams!r}, {feed!r}
grain = O.materials.append(FrictMat(young={young * scale!r}, poisson=0.3, frictionAngle=math.atan({bed.friction!r}),
                                    density={bed.density * scale!r}))
wall = O.materials.append(FrictMat(young={young * scale * 1e3!r}, poisson=0.3, frictionAngle=math.atan({bed.friction!r}),
                                   density=1000.0))
def pose(k, j):
    x, z, dx, dz = links[k][j]
    return Vector3(x + 0.5 * l * dx, 0, z + 0.5 * l * dz), math.atan2(-dz, dx)
kin = []
for j in range(len(links[0])):
    c, a = pose(0, j)
    b = box(center=c, extents=(0.5 * l, 0.05, 0.5 * t), fixed=True, material=wall,
            orientation=Quaternion(Vector3(0, 1, 0), a))
    kin.append(("link", j, O.bodies.append(b)))
for j in range(len(beams[0])):
    x, z = beams[0][j]
    kin.append(("beam", j, O.bodies.append(sphere((x, 0, z), rb, fixed=True, material=wall))))
angle = {{i: pose(0, j)[1] for kind, j, i in kin if kind == "link"}}
ids = {{}}
nxt = [0]
force = [0.0, 0.0, 0]
rows, exits = [], []
def release(now):
    while nxt[0] < len(feed) and feed[nxt[0]][0] <= now + 1e-12:
        tk, x0, z0, k = feed[nxt[0]]
        i = O.bodies.append(sphere((x0, 0, z0), r, material=grain))
        O.bodies[i].state.blockedDOFs = "yXYZ"
        ids[k] = i
        nxt[0] += 1
def steer(k):
    dt = times[k + 1] - times[k] if k + 1 < len(times) else times[k] - times[k - 1]
    target = min(k + 1, len(times) - 1)
    for kind, j, i in kin:
        b = O.bodies[i]
        if kind == "link":
            c, a = pose(target, j)
            b.state.vel = (c - b.state.pos) / dt
            b.state.angVel = Vector3(0, (a - angle[i]) / dt, 0)
            angle[i] = a
        else:
            x, z = beams[target][j]
            b.state.vel = (Vector3(x, 0, z) - b.state.pos) / dt
def accumulate():
    fx = fz = 0.0
    for kind, j, i in kin:
        f = O.forces.f(i)
        fx += f[0]
        fz += f[2]
    force[0] += fx
    force[1] += fz
    force[2] += 1
sample = [0]
def record():
    k = sample[0]
    if k >= len(times) or O.time < times[k] - 1e-12:
        return
    touching = set()
    for inter in O.interactions:
        if inter.isReal:
            touching.add(inter.id1)
            touching.add(inter.id2)
    line = [O.time, force[0] / max(force[2], 1), force[1] / max(force[2], 1)]
    force[0] = force[1] = 0.0
    force[2] = 0
    gone = []
    for k_, i in ids.items():
        p, v = O.bodies[i].state.pos, O.bodies[i].state.vel
        if p[0] > L / 2 + 0.05 or p[0] < -L / 2 - 0.05 or p[2] < -0.25:
            gone.append(k_)
            exits.append((k_, O.time, p[0], 1 if p[0] > L / 2 + 0.05 else 3 if p[0] < -L / 2 - 0.05 else 4))
            continue
        line += [k_, p[0], p[2], v[0], v[2], 1.0 if i in touching else 0.0]
    for k_ in gone:
        O.bodies.erase(ids.pop(k_))
    rows.append(line)
    sample[0] += 1
    release(O.time)
    steer(k)
release(0.0)
steer(0)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_MindlinPhys(en={en!r}, es={en!r})],
                    [Law2_ScGeom_MindlinPhys_Mindlin()]),
    NewtonIntegrator(gravity=({g[0]!r}, 0, {g[2]!r}), damping=0.0),
    PyRunner(command="accumulate()", iterPeriod={int(accumulate_every)}),
    PyRunner(command="record()", iterPeriod=1),
]
O.dt = 0.2 * r * math.sqrt({bed.density * scale!r} / {young * scale!r})  # the grains' P-wave step (the walls' is not)
O.run(int(math.ceil(times[-1] / O.dt)) + 2, True)
with open({out!r}, "w") as fh:
    for line in rows:
        fh.write(",".join(repr(float(v)) for v in line) + "\\n")
    fh.write("exits\\n")
    for e in exits:
        fh.write(",".join(repr(float(v)) for v in e) + "\\n")
'''


def run_yade_screen(run: ScreenBedRun, bed, params, young: float = YADE_YOUNG, timeout: float = 7200.0) -> ScreenBedRun:
    """Run ``run``'s case in Yade (module docstring); the same record as the MuJoCo run, the screen's
    own arrays (frames, mid-spans, surface, links) copied from it.

    Raises
    ------
    SimulationError
        Where ``yade`` is missing, fails or runs past ``timeout`` seconds.
    """
    import dataclasses

    text = run_script(lambda out: yade_screen_script(run, bed, params, out, young), timeout).split("exits\n")
    pool = len(run.diameters)
    n = len(run.time)
    xz = np.full((n, pool, 2), np.nan)
    vxz = np.full((n, pool, 2), np.nan)
    contact = np.zeros((n, pool), dtype=bool)
    force = np.zeros((n, 2))
    bed_mass = np.zeros(n)
    lines = [ln for ln in text[0].splitlines() if ln.strip()]
    if len(lines) != n:
        raise SimulationError(f"yade recorded {len(lines)} samples, not {n}")
    for row, ln in enumerate(lines):
        v = np.array([float(x) for x in ln.split(",")])
        force[row] = v[1], v[2]  # Yade's force on the deck's bodies: the bed's force on them (bed_force's sign)
        per = v[3:].reshape(-1, 6)
        k = per[:, 0].astype(int)
        xz[row, k] = per[:, 1:3]
        vxz[row, k] = per[:, 3:5]
        contact[row, k] = per[:, 5] > 0.5
        bed_mass[row] = float(np.sum(run.masses[k]))
    left = np.full(pool, np.nan)
    left_x = np.full(pool, np.nan)
    exit = np.zeros(pool, dtype=np.int8)
    for ln in text[1].splitlines() if len(text) > 1 else []:
        if ln.strip():
            k, t, x, code = (float(x) for x in ln.split(","))
            left[int(k)], left_x[int(k)], exit[int(k)] = t, x, int(code)
    assert set(np.unique(exit)) <= {0, DISCHARGED, SPILLED, LOST}
    return dataclasses.replace(run, xz=xz, vxz=vxz, contact=contact, on_panel=contact, force=force, bed_mass=bed_mass,
                               left=left, left_x=left_x, exit=exit, draws=0, interrupted=False)
