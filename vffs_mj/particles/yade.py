"""The same rigid-deck case in Yade, a maintained DEM code, as the bed's reference.

Yade (Debian's ``yade``) belongs to Debian's Python, not to the project's virtual environment, so
it runs as its own process on a script written here (:func:`yade_script`): ``yade -n -x
script.py``. The case is :class:`~vffs_mj.particles.rigid.RigidDeck`'s, in the same deck axes
(gravity tilted, the deck a fixed box moved by Yade's ``HarmonicMotionEngine`` along the throw
line), with Yade's own contact law: Hertz-Mindlin (``Law2_ScGeom_MindlinPhys_Mindlin``), Young's
modulus ``young`` and Poisson's ratio 0.3, Coulomb's friction angle atan(mu), the restitution as
its normal and tangential ``en``/``es`` (a plastic landing as en = 1e-3: Yade's damping needs
en > 0). Each sphere has its rotations and its cross-deck translation blocked
(``blockedDOFs = 'yXYZ'``), as the MuJoCo bed's. The time step is 0.2 of Yade's P-wave step.
The script records the particles and the deck every ``record`` steps, and the deck's force
summed over every step, into a CSV the parent reads back.
"""

from __future__ import annotations

import io
import math
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..errors import SimulationError
from .rigid import RigidDeck
from .throw import G

__all__ = ["YADE_YOUNG", "yade_available", "yade_script", "run_script", "run_yade"]

YADE_YOUNG = 1.0e9
"""Young's modulus of the Yade contact [Pa]: at 1 GPa a 10 mm, 2700 kg/m^3 sphere landing at
0.3 m/s is in contact about 1e-4 s, MuJoCo's default contact time."""


def yade_available() -> str | None:
    """The path of the ``yade`` executable, or None."""
    return shutil.which("yade")


def yade_script(deck: RigidDeck, periods: int, out: str, young: float = YADE_YOUNG, record: int = 20,
                every_step: bool = True) -> str:
    """The Yade script of the case (module docstring); it writes ``out`` (CSV). Without
    ``every_step`` the deck's force is the one at the recorded steps, not summed over all of them
    (no Python call between: the cost of Yade itself)."""
    a, w, b = deck.amplitude, deck.omega, deck.throw_angle
    r = 0.5 * deck.diameter
    en = max(deck.restitution, 1e-3)
    start = [tuple(float(v) for v in p) for p in deck.start()]
    return f'''# written by vffs_mj.particles.yade: the rigid-deck bed in Yade
import math
from yade import *
w, ax, az = {w!r}, {a * math.cos(b)!r}, {a * math.sin(b)!r}
r, n = {r!r}, {deck.particles}
mat = O.materials.append(FrictMat(young={young!r}, poisson=0.3, frictionAngle=math.atan({deck.friction!r}),
                                  density={deck.density!r}))
deck = O.bodies.append(box(center=(99.0, 0, -0.02), extents=(100.0, 0.2, 0.02), fixed=True, material=mat))
ids, start = [], {start!r}
for x0, z0 in start:
    i = O.bodies.append(sphere((x0, 0, z0), r, material=mat))
    O.bodies[i].state.blockedDOFs = "yXYZ"
    ids.append(i)
rows, total = [], [0.0, 0.0, 0]
def accumulate():
    f = O.forces.f(deck)
    total[0] += f[0]
    total[1] += f[2]
    total[2] += 1
    if {not every_step!r} or O.iter % {record} == 0:
        touching = set()
        for inter in O.interactions:
            if inter.isReal:
                touching.add(inter.id1)
                touching.add(inter.id2)
        d = O.bodies[deck].state.pos
        line = [O.time, d[0], d[2] + 0.02, total[0] / total[2], total[1] / total[2]]
        for i, (x0, z0) in zip(ids, start):
            p = O.bodies[i].state.pos
            line += [p[0] - x0, p[2] - r, 1.0 if i in touching else 0.0]
        rows.append(line)
        total[0] = total[1] = 0.0
        total[2] = 0
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_MindlinPhys(en={en!r}, es={en!r})],
                    [Law2_ScGeom_MindlinPhys_Mindlin()]),
    NewtonIntegrator(gravity=({G * math.sin(deck.incline)!r}, 0, {-G * math.cos(deck.incline)!r}), damping=0.0),
    HarmonicMotionEngine(A=(ax, 0, az), f=(w / (2 * math.pi),) * 3, fi=(-math.pi / 2,) * 3, ids=[deck]),
    PyRunner(command="accumulate()", iterPeriod={1 if every_step else record}),
]
O.dt = 0.2 * PWaveTimeStep()
O.run(int(math.ceil({periods} * 2 * math.pi / w / O.dt)), True)
with open({out!r}, "w") as fh:
    for line in rows:
        fh.write(",".join(repr(float(v)) for v in line) + "\\n")
'''


def run_script(script_of, timeout: float) -> str:
    """Run a Yade script as its own process (``yade -n -x``, one thread) and return what it wrote.

    ``script_of(out)`` gives the script's text, which writes its results to the file ``out``.

    Raises
    ------
    SimulationError
        Where ``yade`` is missing, fails, writes nothing or runs past ``timeout`` seconds.
    """
    exe = yade_available()
    if exe is None:
        raise SimulationError("yade is not installed (Debian: apt-get install -y yade)")
    with tempfile.TemporaryDirectory(prefix="vffs-yade-") as tmp:
        out = str(Path(tmp) / "out.csv")
        script = Path(tmp) / "script.py"
        script.write_text(script_of(out))
        env = dict(os.environ, OMP_NUM_THREADS="1")
        try:
            proc = subprocess.run([exe, "-n", "-x", str(script)], cwd=tmp, capture_output=True, text=True,
                                  timeout=timeout, env=env)
        except subprocess.TimeoutExpired:
            raise SimulationError(f"yade ran past {timeout:g} s") from None
        if proc.returncode != 0 or not Path(out).exists():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
            raise SimulationError(f"yade failed (exit {proc.returncode}): {tail[0]}")
        return Path(out).read_text()


def run_yade(deck: RigidDeck, periods: int, young: float = YADE_YOUNG, timeout: float = 1800.0, record: int = 20,
             every_step: bool = True):
    """Run the case in Yade; the same arrays as :func:`~vffs_mj.particles.rigid.run_rigid`.

    Returns
    -------
    t, deck_xz, xz, contact, deck_force
        As :func:`~vffs_mj.particles.rigid.run_rigid`; ``xz`` is each particle's displacement
        from where it started, ``deck_force`` the particles' force on the deck, each averaged over
        the ``record`` steps before its sample.

    Raises
    ------
    SimulationError
        Where ``yade`` is missing, fails or runs past ``timeout`` seconds.
    """
    text = run_script(lambda out: yade_script(deck, periods, out, young, record, every_step), timeout)
    data = np.loadtxt(io.StringIO(text), delimiter=",", ndmin=2)
    t = data[:, 0]
    deck_xz = data[:, 1:3]
    force = data[:, 3:5]  # Yade's force on the deck body: the particles' force on it
    per = data[:, 5:].reshape(len(t), deck.particles, 3)
    xz = per[:, :, :2]
    contact = per[:, :, 2] > 0.5
    return t, deck_xz, xz, contact, force
