"""A particle bed on the planar screen's own deck: the flexible panels and the beams, two-way coupled.

The bed is one more part of the planar screen's MJCF with flexible panels
(:mod:`vffs_mj.screens.flexible`), stepped by MuJoCo with the frames, the chains and the exciter
(the force drive, m0 r w^2 sin(w t)). Nothing of the screen is prescribed: the frames and the
panels carry the bed's weight and its impacts, and the bed moves with the panels' motion.

The slice. The screen is modelled in its vertical plane, so the bed is a slice along the deck.
Each particle is a sphere of diameter d on two slide joints in the deck's axes (x along the deck
towards the discharge, z normal to it; no rotation, as on the rigid deck of
:mod:`vffs_mj.particles.rigid`), and it stands for a row of ``b / d`` like spheres across the
panel's width b: its mass is that row's. MuJoCo's contact is an acceleration law (a spring-damper
per unit mass, ``solref``), so a particle's motion does not depend on that scaling, while the
force it puts on a panel is the whole row's. The bed's load on the frames is then that of a bed
of the feed rate over the panel's full width.

Contacts. The particles touch each other, the panels' links (the chains' boxes, 4 mm thick) and the
beams (the cylinders at the panels' clamps, which close the gap between two panels), with the
rigid deck's contact: Coulomb friction (elliptic cone), a normal spring-damper of time constant
``contact_time`` and the damping ratio of the restitution asked
(:func:`~vffs_mj.particles.rigid.damping_ratio`). MuJoCo's convex contact bounces a single
sliding particle more than a DEM code does; in a bed of many particles the two agree within a few
per cent (docs/guide/bed.md).

Weight. Gravity acts on the particles. Where the screen itself has no weight (``planar.gravity =
false``, as ``paper-planar``), its bodies carry MuJoCo's gravity compensation (``gravcomp = 1``):
the screen's motion is then the weightless screen's, plus what the bed puts on it.

Feed, discharge and screening. A pool of particles is built at the start. A particle not in play
is parked: no contacts and gravity compensation 1, far from the screen. The feed releases one
particle after another at the feed rate (by mass), dropped from ``FEED_DROP`` above the deck
over the first ``FEED_LENGTH`` of the deck. A particle past the discharge end or below the deck
is discharged, and parked. A particle smaller than the panel's slots passes through the panel
with the probability of :func:`passage_probability` at each contact with a panel link that
begins (one draw per contact, seeded), and is parked as passed. The run may start with the deck
covered (``start = "full"``: a bed of the mass the feed rate gives at :data:`START_SPEED`,
spread evenly over the deck) or empty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError, SimulationError
from .rigid import damping_ratio
from .throw import G

__all__ = ["ScreenBed", "passage_probability", "build_screen_bed", "run_screen_bed", "bed_timestep", "check_timestep", "bed_force", "CONTACT_STEPS", "ScreenBedModel",
           "ScreenBedRun", "DISCHARGED", "PASSED", "SPILLED", "LOST", "START_SPEED", "FEED_DROP", "FEED_LENGTH", "STARTS", "DEFAULT_FEED_T_H"]

START_SPEED = 0.3
"""The transport speed [m/s] that sizes the bed of ``start = "full"``: the feed rate times the
deck's length over it. A nominal value for a flip-flow screen's fine material (0.2-0.5 m/s);
the run's own transport speed is in its summary, and the bed's mass on the deck over the run
shows whether the start was near the bed the feed sustains."""

DEFAULT_FEED_T_H = 5.0
"""The default feed rate [t/h] over the panel's width (0.8 m): about 2.3 t/h per square metre of
the ``paper-planar`` deck (0.8 m x 2.7 m)."""

FEED_DROP = 0.06
"""The height above the deck's plane from which the feed drops its particles [m]."""

FEED_LENGTH = 0.15
"""The length of deck from its feed end over which the feed drops its particles [m]."""

DISCHARGED, PASSED, SPILLED, LOST = 1, 2, 3, 4
"""How a particle left the screen (:attr:`ScreenBedRun.exit`): over the discharge end, through a
panel (a passage draw), back over the feed end, or below the deck elsewhere (through a gap: none
in the runs measured)."""

STARTS = ("full", "empty")
"""``start``: the deck covered with a bed (:data:`START_SPEED`) or empty at the start."""

_PARK = (-8.0, 3.0)
"""Where parked particles wait, in the deck's axes [m]: far from every geom."""

_ARENA_BASE = 64 * 2 ** 20
_ARENA_PER_PARTICLE = 256 * 2 ** 10
"""MuJoCo's arena for a bed [bytes]: the base and the share of each particle of the pool (a
particle has at most a few contacts, each of a few constraint rows)."""

BEAM_RADIUS = 0.03
"""The beams' radius in the planar screen's MJCF (:mod:`vffs_mj.planar.mjcf`) [m]."""

_BED_BITS = 2
"""The contact bit of the bed: particles collide with each other, the panels' links and the beams."""


def passage_probability(diameter: float, slot_width: float, slot_length: float, pitch_across: float,
                        pitch_along: float) -> float:
    """The probability that a sphere passes the panel at one contact: Gaudin's for a rectangular slot.

    Gaudin's model of screening (A. M. Gaudin, *Principles of Mineral Dressing*, McGraw-Hill, 1939)
    takes a sphere arriving at a random place on the screen: it passes where its centre falls at
    least a radius inside an aperture. For a square aperture of side a and wire w this is
    ((a - d) / (a + w))^2. For the panel's slots (width a, length l, pitches p_a across and p_l
    along) the same reading gives (a - d)(l - d) / (p_a p_l), the open area's share of the slots
    shrunk by d on each side; 0 for d >= a.
    """
    d = float(diameter)
    if d >= slot_width:
        return 0.0
    return (slot_width - d) * (slot_length - d) / (pitch_across * pitch_along)


@dataclass(frozen=True)
class ScreenBed:
    """The material fed onto the screen and its contact.

    Parameters
    ----------
    feed_rate : float
        The mass fed per second over the panel's width [kg/s] (``vffs bed --feed-rate`` in t/h).
    sizes : tuple of float
        The spheres' diameters [m]: a size distribution by classes.
    fractions : tuple of float
        Each class's mass fraction [-], summing to 1.
    density : float
        The particles' density [kg/m^3].
    friction, restitution, contact_time
        The contact's, as :class:`~vffs_mj.particles.rigid.RigidDeck`.
    start : {"full", "empty"}
        :data:`STARTS`.
    seed : int
        The random stream of the sizes, the feed's places and the passage draws.
    """

    feed_rate: float = DEFAULT_FEED_T_H / 3.6
    sizes: tuple = (0.0025, 0.008)
    fractions: tuple = (0.2, 0.8)
    density: float = 2700.0
    friction: float = 0.5
    restitution: float = 0.3
    contact_time: float = 1e-4
    start: str = "full"
    seed: int = 1

    def __post_init__(self):
        f = self.feed_rate
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not (math.isfinite(f) and 0.0 <= f <= 100.0):
            raise ParamError(f"feed_rate = {f!r}: must be a number in [0, 100] kg/s (0-360 t/h)", "feed_rate")
        sizes, fr = tuple(self.sizes), tuple(self.fractions)
        if not sizes or len(sizes) != len(fr):
            raise ParamError(f"sizes = {self.sizes!r}, fractions = {self.fractions!r}: need as many mass fractions "
                             "as sizes, at least one", "sizes")
        for d in sizes:
            if isinstance(d, bool) or not isinstance(d, (int, float)) or not (0.0005 <= d <= 1.0):
                raise ParamError(f"sizes: {d!r} m: each diameter must be in [0.5, 1000] mm", "sizes")
        for w in fr:
            if isinstance(w, bool) or not isinstance(w, (int, float)) or not (0.0 <= w <= 1.0):
                raise ParamError(f"fractions: {w!r}: each mass fraction must be in [0, 1]", "fractions")
        if abs(sum(fr) - 1.0) > 1e-6:
            raise ParamError(f"fractions = {fr!r}: the mass fractions must sum to 1 (they sum to {sum(fr):.6g})",
                             "fractions")
        if not (isinstance(self.density, (int, float)) and 0.0 < self.density <= 30000.0):
            raise ParamError(f"density = {self.density!r}: must be in (0, 30000] kg/m^3", "density")
        if not (isinstance(self.friction, (int, float)) and 0.0 <= self.friction <= 1000.0):
            raise ParamError(f"friction = {self.friction!r}: must be in [0, 1000] (Coulomb's coefficient)", "friction")
        if not (isinstance(self.restitution, (int, float)) and 0.0 <= self.restitution < 1.0):
            raise ParamError(f"restitution = {self.restitution!r}: must be in [0, 1)", "restitution")
        if not (isinstance(self.contact_time, (int, float)) and 0.0 < self.contact_time <= 0.01):
            raise ParamError(f"contact_time = {self.contact_time!r}: must be in (0, 0.01] s", "contact_time")
        if self.start not in STARTS:
            raise ParamError(f"start = {self.start!r}: allowed: {', '.join(STARTS)}", "start")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ParamError(f"seed = {self.seed!r}: must be an integer", "seed")

    def row_mass(self, diameter: float, width: float) -> float:
        """The mass of one particle of the slice: a row of width / d spheres of diameter d [kg]."""
        return self.density * math.pi * diameter ** 3 / 6.0 * (width / diameter)


def _check_fits(bed: ScreenBed, params) -> None:
    """Refuse a particle too large for the beams' gap."""
    from ..planar.model import beams

    b = beams(params)
    gap = float(np.min(np.diff(b))) - 2 * BEAM_RADIUS
    for d in bed.sizes:
        if d >= gap:
            raise ParamError(f"sizes: a particle of {1e3 * d:g} mm is larger than the gap between the beams "
                             f"({1e3 * gap:.4g} mm clear): it would bridge two beams, not ride a panel", "sizes")


@dataclass(frozen=True, eq=False)
class ScreenBedModel:
    """The compiled screen with its pool of particles and their addresses (:func:`build_screen_bed`)."""

    model: object
    flexible: object  # FlexibleModel of vffs_mj.mj.flexible: the screen's addresses
    bed: ScreenBed
    diameters: np.ndarray  # (pool,)
    masses: np.ndarray  # (pool,)
    qx: np.ndarray  # qpos address of each particle's x joint
    qz: np.ndarray
    vx: np.ndarray  # dof address of each particle's x joint
    vz: np.ndarray
    geoms: np.ndarray  # each particle's geom
    bodies: np.ndarray
    link_geoms: np.ndarray  # the panels' link geoms
    link_bodies: np.ndarray  # the chains' link bodies, chain after chain, feed end first
    link_panel: np.ndarray  # each link body's panel, 0 first
    beam_geoms: np.ndarray  # the beams' geoms, beam 0 (the feed end) first
    deck_rotation: np.ndarray  # world from the deck's axes
    deck_origin: np.ndarray
    gravity: np.ndarray  # in the deck's axes


def _pool(bed: ScreenBed, mass: float, width: float, rng) -> np.ndarray:
    """Diameters drawn class by class (by number: the mass fraction over the row's mass) until ``mass``
    [kg] of rows is reached."""
    sizes = np.asarray(bed.sizes, dtype=float)
    rows = np.array([bed.row_mass(d, width) for d in sizes])
    p = np.asarray(bed.fractions, dtype=float) / rows
    p = p / p.sum()
    mean = float(np.dot(p, rows))
    n = max(1, int(math.ceil(mass / mean * 1.05)) + 8)
    return sizes[rng.choice(len(sizes), size=n, p=p)]


def build_screen_bed(params, bed: ScreenBed, omega: float, duration: float) -> ScreenBedModel:
    """The planar screen of ``params`` with flexible panels and a pool of particles for ``duration``
    [s] of feeding at ``omega`` [rad/s] (module docstring)."""
    import mujoco

    from ..mj.flexible import FlexibleModel, _base_spec
    from ..screens import screen_model
    from ..screens.flexible import flexible_panel, replace_panels

    if params.planar is None:
        raise ParamError("deck = 'screen' needs the planar screen (a [planar] table, e.g. Params.preset('paper-planar')): the "
                         "bed rides its deck and panels in the screen's plane", "params")
    if params.panels.model != "flexible":
        params = params.replace(**{"panels.model": "flexible"})
    screen = screen_model(params)
    spec = _base_spec(screen)
    panels = replace_panels(spec, params)
    panel = flexible_panel(params)
    _check_fits(bed, params)
    width = panel.width
    length = params.planar.deck_length
    rng = np.random.default_rng(bed.seed)
    start_mass = bed.feed_rate * length / START_SPEED if bed.start == "full" else 0.0
    fed_mass = bed.feed_rate * duration
    diameters = _pool(bed, start_mass + fed_mass, width, rng) if start_mass + fed_mass > 0 else np.array([bed.sizes[0]])
    masses = np.array([bed.row_mass(d, width) for d in diameters])

    # the contacts: the bed's bit on the particles, the panels' links and the beams
    spec.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.option.gravity = [0.0, 0.0, -G]
    zeta = damping_ratio(float(bed.restitution))
    wn = 1.0 / bed.contact_time
    solref = [-wn * wn, -2.0 * zeta * wn]
    solimp = [0.99, 0.999, 0.0001, 0.5, 2.0]

    def contact_geom(g):
        g.conaffinity = _BED_BITS
        g.friction = [bed.friction, 0.0, 0.0]
        g.condim = 3
        g.solref = solref
        g.solimp = solimp
        g.margin = 0.0

    for g in spec.geoms:
        if g.name.startswith("beam") or (g.name.startswith("panel") and "_link" in g.name):
            contact_geom(g)
    if not params.planar.gravity:
        for b in spec.bodies:
            if b.name != "world":
                b.gravcomp = 1.0
    deck = spec.body("deck")
    for k, (d, m) in enumerate(zip(diameters, masses)):
        body = deck.add_body(name=f"bed{k}", pos=[0.0, 0.0, 0.0])
        body.gravcomp = 1.0  # parked until the feed releases it
        body.add_joint(name=f"bed{k}_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        body.add_joint(name=f"bed{k}_z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
        g = body.add_geom(name=f"bed{k}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[d / 2, 0, 0])
        g.mass = float(m)
        contact_geom(g)
        g.contype = 0  # parked: no contacts
        g.conaffinity = 0
        g.group = 1
        g.rgba = _size_rgba(d, bed.sizes)
    # MuJoCo's arena for the contacts' constraints: its default is sized for the screen alone
    spec.memory = int(_ARENA_BASE + _ARENA_PER_PARTICLE * len(diameters))
    model = spec.compile()
    joints = [model.joint(j).id for j in screen.joints]
    first = np.array([model.jnt_dofadr[model.joint(c.stretch[0]).id] for c in panels.chains], dtype=int)
    mid = np.array([model.body(c.mid).id for c in panels.chains], dtype=int)
    fm = FlexibleModel(model=model, screen=screen, panels=panels,
                       qpos=np.array([model.jnt_qposadr[j] for j in joints], dtype=int),
                       dof=np.array([model.jnt_dofadr[j] for j in joints], dtype=int), first=first, mid=mid)
    n = len(diameters)
    jx = [model.joint(f"bed{k}_x").id for k in range(n)]
    jz = [model.joint(f"bed{k}_z").id for k in range(n)]
    link_geoms = np.array([g for g in range(model.ngeom) if model.geom(g).name.startswith("panel")
                           and "_link" in model.geom(g).name], dtype=int)
    link_bodies = np.array([model.body(f"panel{c.index}_link{i}").id for c in panels.chains
                            for i in range(1, int(panel.n_links) + 1)], dtype=int)
    link_panel = np.repeat(np.arange(len(panels.chains)), int(panel.n_links))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    deck_id = model.body("deck").id
    R = data.xmat[deck_id].reshape(3, 3).copy()
    return ScreenBedModel(
        model=model, flexible=fm, bed=bed, diameters=diameters, masses=masses,
        qx=model.jnt_qposadr[jx].astype(int), qz=model.jnt_qposadr[jz].astype(int),
        vx=model.jnt_dofadr[jx].astype(int), vz=model.jnt_dofadr[jz].astype(int),
        geoms=np.array([model.geom(f"bed{k}").id for k in range(n)], dtype=int),
        bodies=np.array([model.body(f"bed{k}").id for k in range(n)], dtype=int),
        link_geoms=link_geoms, link_bodies=link_bodies, link_panel=link_panel,
        beam_geoms=np.array([model.geom(f"beam{i}").id for i in range(len(panels.chains) + 1)], dtype=int),
        deck_rotation=R, deck_origin=data.xpos[deck_id].copy(), gravity=R.T @ np.array([0.0, 0.0, -G]))


def _size_rgba(d: float, sizes) -> list:
    """A colour from blue (the smallest class) to orange (the largest)."""
    lo, hi = min(sizes), max(sizes)
    s = 0.0 if hi == lo else (d - lo) / (hi - lo)
    return [0.15 + 0.8 * s, 0.45 + 0.15 * s, 0.9 - 0.75 * s, 1.0]


@dataclass(frozen=True, eq=False)
class ScreenBedRun:
    """What :func:`run_screen_bed` recorded.

    Every array in the deck's axes (x along the deck from its centre towards the discharge, z normal
    to it from the deck's plane), SI units. ``n`` samples, ``stride`` steps apart; the frames and
    the panels' mid-spans at every step (``steps``).
    """

    omega: float
    dt: float
    stride: int
    steps_per_period: int
    time: np.ndarray  # (n,)
    xz: np.ndarray  # (n, pool, 2); NaN where a particle is not in play
    vxz: np.ndarray  # (n, pool, 2)
    contact: np.ndarray  # (n, pool) bool: touched anything since the last sample
    on_panel: np.ndarray  # (n, pool) bool: touched a panel link since the last sample
    force: np.ndarray  # (n, 2): the bed's force on the screen, along and normal [N]
    bed_mass: np.ndarray  # (n,): the mass of the particles in play [kg]
    surface: np.ndarray  # (n, P): each panel's mid-span node's normal position [m]
    links: np.ndarray  # (n, links, 4): each chain link's origin (along, normal) [m] and its axis's
    #                    direction (along, normal), chain after chain, the feed end first
    beams: np.ndarray  # (n, beams, 2): the beams' axes (along, normal) [m]
    frames: np.ndarray  # (steps, 6): u1, w1, theta1, u2, w2, theta2 at every step
    mid: np.ndarray  # (steps, P, 3): the mid-span nodes (world) at every step
    released: np.ndarray  # (pool,): the time each particle came into play (-inf: at the start), NaN never
    release_xz: np.ndarray  # (pool, 2): where it came into play [m]
    left: np.ndarray  # (pool,): the time each particle left, NaN still in play or never
    exit: np.ndarray  # (pool,) int: how it left (EXITS: 0 in play or never fed, 1 discharged, 2 passed a panel,
    #                    3 back over the feed end, 4 below the deck elsewhere)
    left_x: np.ndarray  # (pool,): where along the deck it left [m]
    diameters: np.ndarray
    masses: np.ndarray
    panel_x: np.ndarray  # (P,): each panel's mid-span along the deck at rest [m]
    deck_rotation: np.ndarray = None  # world from the deck's axes
    deck_origin: np.ndarray = None
    draws: int = 0  # passage draws made
    interrupted: bool = field(default=False)


def _start_bed(sb: ScreenBedModel, data, start_mass: float, length: float) -> int:
    """Place the start's particles over the deck: columns a largest diameter (and 5 %) apart along
    the deck, filled in turn, each stacked on the panels' rest surface; return how many were placed."""
    import mujoco

    model = sb.model
    mujoco.mj_kinematics(model, data)
    pts = (data.xpos[sb.link_bodies] - sb.deck_origin) @ sb.deck_rotation  # the links' origins, deck axes
    thick = float(model.geom_size[sb.link_geoms[0], 2]) * 2.0
    pitch = 1.05 * float(np.max(sb.diameters))
    xs = np.arange(-length / 2 + pitch, length / 2 - pitch / 2, pitch)
    tops = np.array([float(np.max(pts[np.abs(pts[:, 0] - x) < 0.03, 2], initial=0.03)) + thick / 2 for x in xs])
    k, mass = 0, 0.0
    while mass < start_mass and k < len(sb.diameters):
        c = k % len(xs)
        d = sb.diameters[k]
        z = tops[c] + d / 2 + 0.0005
        data.qpos[sb.qx[k]], data.qpos[sb.qz[k]] = xs[c], z
        tops[c] = z + d / 2
        mass += sb.masses[k]
        k += 1
    return k


def bed_timestep(sb: ScreenBedModel, timestep: float | None = None) -> float:
    """:func:`check_timestep` of a built bed."""
    return check_timestep(sb.flexible.screen.params, sb.bed, timestep)


def check_timestep(params, bed: ScreenBed, timestep: float | None = None) -> float:
    """The largest stable step of the screen ``params`` with ``bed`` [s]; ``timestep`` if given, refused
    above it.

    Three limits: the chains' (:func:`~vffs_mj.screens.flexible.chain_step`); :data:`CONTACT_STEPS`
    steps per contact time; and the contact's damping, which MuJoCo's semi-implicit Euler
    integrates explicitly: its rate 2 zeta / contact_time times the step must stay below 1 (the
    velocity's update v (1 - 2 zeta w_n dt) turns unstable at 2). A plastic contact (zeta = 5)
    needs a tenth of the contact time; a restitution of 0.3 (zeta = 0.36) the second limit.
    """
    from ..screens.flexible import chain_step

    ct = bed.contact_time
    zeta = damping_ratio(float(bed.restitution))
    chains = chain_step(params)
    limit = min(chains, ct / CONTACT_STEPS, ct / (2.0 * zeta))
    if timestep is None:
        return limit
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and 0.0 < timestep <= limit * (1 + 1e-9)):
        raise ParamError(f"timestep = {timestep!r} s: too large for the bed; stable steps are at most {limit:.3g} s "
                         f"(the panels' chains {chains:.3g} s, the contact time {ct:g} s over "
                         f"{CONTACT_STEPS:g} steps, its damping ratio {zeta:.3g}: contact_time / (2 zeta) = "
                         f"{ct / (2 * zeta):.3g} s)", "timestep")
    return float(timestep)


CONTACT_STEPS = 2.0
"""Steps per contact time constant at least: MuJoCo's own floor for a contact's ``solref``
(docs/guide/bed.md measures what finer steps change)."""


def run_screen_bed(sb: ScreenBedModel, omega: float, duration: float, warmup: float = 0.0,
                   samples_per_period: int = 32, progress=None, stop=None, timestep: float | None = None,
                   empty: bool = True):
    """March the screen and its bed for ``duration`` [s] at ``omega`` [rad/s] (module docstring).

    The frames start at rest, the chains in their rest shape. The empty screen is marched first
    for ``warmup`` [s] (rounded up to whole periods), then the start's bed is placed and the feed
    begins; the run's time counts from there. With ``empty`` the empty screen is also marched on
    from the same state for as long, the screen without its load. ``stop`` (a threading.Event)
    ends the run at the next sample, keeping what was recorded. ``timestep`` [s]: at most
    :func:`bed_timestep` (default that).

    Returns
    -------
    (ScreenBedRun, ScreenBedRun or None)
        The run with the bed, and the empty screen's (its particle arrays empty).
    """
    import copy

    import mujoco

    from ..mj.flexible import flexible_steps

    model, fm = sb.model, sb.flexible
    n_period = flexible_steps(omega, bed_timestep(sb, timestep))
    n_period = samples_per_period * int(math.ceil(n_period / samples_per_period))
    dt = 2 * math.pi / omega / n_period
    model.opt.timestep = dt
    data = mujoco.MjData(model)
    data.qpos[:] = fm.rest_qpos()
    data.qpos[sb.qx], data.qpos[sb.qz] = _PARK
    for k in range(len(sb.diameters)):
        _park(model, data, sb, k)
    mujoco.mj_forward(model, data)
    warm = int(math.ceil(warmup * omega / (2 * math.pi) - 1e-9)) if warmup > 0 else 0
    periods = max(1, int(math.ceil(duration * omega / (2 * math.pi) - 1e-9)))
    runs = 2 if empty else 1
    total = (warm + periods * runs) * n_period
    done = [0]

    def tick(k=1):
        done[0] += k
        if progress is not None:
            progress(done[0], total)

    _march_empty(sb, data, omega, n_period, warm * n_period, tick, stop)
    quiet = copy.copy(data) if empty else None
    loaded = _march(sb, data, omega, n_period, periods, samples_per_period, tick, stop, feed=True)
    unloaded = None
    if empty and not loaded.interrupted:
        unloaded = _march(sb, quiet, omega, n_period, periods, samples_per_period, tick, stop, feed=False)
    return loaded, unloaded


def _march_empty(sb, data, omega, n_period, steps, tick, stop) -> None:
    """Step the screen without its bed (the warm-up), a period at a time."""
    import mujoco

    from ..mj.model import exciter_control

    ctrl = exciter_control(omega, n_period)
    for i in range(steps):
        data.ctrl[0] = ctrl[i % n_period]
        mujoco.mj_step(sb.model, data)
        if (i + 1) % n_period == 0:
            tick(n_period)
            if stop is not None and stop.is_set():
                return
    if not np.all(np.isfinite(data.qpos)):
        raise SimulationError(f"the screen diverged at w = {omega:.3f} rad/s in its warm-up")


def _march(sb: ScreenBedModel, data, omega: float, n_period: int, periods: int, samples_per_period: int, tick,
           stop, feed: bool) -> ScreenBedRun:
    """Step the screen ``periods`` periods from ``data``'s state, with the start's bed and the feed
    (``feed``) or without (the empty screen), recording :class:`ScreenBedRun`."""
    import mujoco

    from ..mj.model import exciter_control

    model, fm, bed = sb.model, sb.flexible, sb.bed
    length = fm.screen.params.planar.deck_length
    panel_geom = fm.panels.panel
    stride = n_period // samples_per_period
    dt = 2 * math.pi / omega / n_period
    total = periods * n_period
    rows = total // stride
    pool = len(sb.diameters) if feed else 0
    rng = np.random.default_rng(bed.seed + 1)
    active = np.zeros(pool, dtype=bool)
    start_mass = bed.feed_rate * length / START_SPEED if (bed.start == "full" and feed) else 0.0
    placed = _start_bed(sb, data, start_mass, length) if start_mass > 0 else 0
    released = np.full(pool, np.nan)
    released[:placed] = -np.inf
    release_xz = np.full((pool, 2), np.nan)
    for k in range(placed):
        _activate(model, sb, k)
        data.qvel[sb.vx[k]] = data.qvel[sb.vz[k]] = 0.0
        release_xz[k] = data.qpos[sb.qx[k]], data.qpos[sb.qz[k]]
    active[:placed] = True
    nxt = placed
    mujoco.mj_forward(model, data)

    P = len(fm.mid)
    time = np.empty(rows)
    xz = np.full((rows, pool, 2), np.nan)
    vxz = np.full((rows, pool, 2), np.nan)
    contact = np.zeros((rows, pool), dtype=bool)
    on_panel = np.zeros((rows, pool), dtype=bool)
    force = np.zeros((rows, 2))
    bed_mass = np.zeros(rows)
    surface = np.zeros((rows, P))
    links = np.zeros((rows, len(sb.link_bodies), 4))
    beams = np.zeros((rows, len(sb.beam_geoms), 2))
    frames = np.empty((total, 6))
    mid = np.empty((total, P, 3))
    left = np.full(pool, np.nan)
    left_x = np.full(pool, np.nan)
    exit = np.zeros(pool, dtype=np.int8)
    diameters, masses = sb.diameters[:pool], sb.masses[:pool]
    fines = diameters < panel_geom.slot_width
    p_pass = np.array([passage_probability(d, panel_geom.slot_width, panel_geom.slot_length,
                                           panel_geom.slot_pitch_across, panel_geom.slot_pitch_along)
                       for d in diameters])
    geom_to_particle = np.full(model.ngeom, -1, dtype=int)
    geom_to_particle[sb.geoms[:pool]] = np.arange(pool)
    is_link = np.zeros(model.ngeom, dtype=bool)
    is_link[sb.link_geoms] = True
    was_on_panel = np.zeros(pool, dtype=bool)
    touched = np.zeros(pool, dtype=bool)
    touched_panel = np.zeros(pool, dtype=bool)
    ctrl = exciter_control(omega, n_period)
    if feed and bed.feed_rate > 0 and placed < pool:
        feed_times = np.concatenate([[0.0], np.cumsum(masses[placed:-1]) / bed.feed_rate])
    else:
        feed_times = np.full(pool - placed, np.inf)
    feed_times = np.concatenate([np.full(placed, -np.inf), feed_times])
    qa, mids = fm.qpos, fm.mid
    R, origin = sb.deck_rotation, sb.deck_origin
    qx, qz, vx, vz = sb.qx[:pool], sb.qz[:pool], sb.vx[:pool], sb.vz[:pool]
    draws = 0
    row = 0
    step = mujoco.mj_step
    interrupted = False
    for i in range(total):
        t = i * dt
        # the feed: the next particle, dropped where nothing is in its way
        while nxt < pool and feed_times[nxt] <= t:
            x0 = -length / 2 + 0.02 + FEED_LENGTH * rng.random()
            d0 = diameters[nxt]
            cx, cz = data.qpos[qx[active]], data.qpos[qz[active]]
            if np.any((cx - x0) ** 2 + (cz - FEED_DROP) ** 2 < (d0 + 0.01) ** 2):
                break  # the chute is blocked this step
            data.qpos[qx[nxt]], data.qpos[qz[nxt]] = x0, FEED_DROP
            release_xz[nxt] = x0, FEED_DROP
            data.qvel[vx[nxt]] = data.qvel[vz[nxt]] = 0.0
            _activate(model, sb, nxt)
            active[nxt] = True
            released[nxt] = t
            nxt += 1
        data.ctrl[0] = ctrl[i % n_period]
        step(model, data)
        frames[i] = data.qpos[qa]
        mid[i] = data.xpos[mids]
        if pool:
            nc = data.ncon
            now = np.zeros(pool, dtype=bool)
            if nc:
                gg = data.contact.geom[:nc]
                p1, p2 = geom_to_particle[gg[:, 0]], geom_to_particle[gg[:, 1]]
                touched[p1[p1 >= 0]] = True
                touched[p2[p2 >= 0]] = True
                now[p1[(p1 >= 0) & is_link[gg[:, 1]]]] = True
                now[p2[(p2 >= 0) & is_link[gg[:, 0]]]] = True
            touched_panel |= now
            begun = np.flatnonzero(now & ~was_on_panel & fines)
            was_on_panel = now
            if len(begun):
                draws += len(begun)
                for k in begun[rng.random(len(begun)) < p_pass[begun]]:
                    left[k], left_x[k], exit[k] = t + dt, data.qpos[qx[k]], PASSED
                    _park(model, data, sb, k)
                    active[k] = False
        if (i + 1) % stride == 0:
            time[row] = (i + 1) * dt
            surface[row] = ((data.xpos[mids] - origin) @ R)[:, 2]
            links[row, :, :2] = ((data.xpos[sb.link_bodies] - origin) @ R)[:, [0, 2]]
            links[row, :, 2:] = (R.T @ data.xmat[sb.link_bodies].reshape(-1, 3, 3)[:, :, 0].T).T[:, [0, 2]]
            beams[row] = ((data.geom_xpos[sb.beam_geoms] - origin) @ R)[:, [0, 2]]
            if pool:
                # discharge: past the discharge end, back over the feed end, or below the deck
                idx = np.flatnonzero(active)
                x, z = data.qpos[qx[idx]], data.qpos[qz[idx]]
                gone = (x > length / 2 + 0.05) | (x < -length / 2 - 0.05) | (z < -0.25)
                for k, xk in zip(idx[gone], x[gone]):
                    left[k], left_x[k] = t + dt, xk
                    exit[k] = DISCHARGED if xk > length / 2 + 0.05 else SPILLED if xk < -length / 2 - 0.05 else LOST
                    _park(model, data, sb, k)
                    active[k] = False
                xz[row, active, 0], xz[row, active, 1] = data.qpos[qx[active]], data.qpos[qz[active]]
                vxz[row, active, 0], vxz[row, active, 1] = data.qvel[vx[active]], data.qvel[vz[active]]
                contact[row] = touched & active
                on_panel[row] = touched_panel & active
                force[row] = bed_force(sb, data, active)
                bed_mass[row] = float(np.sum(masses[active]))
                touched[:] = False
                touched_panel[:] = False
            row += 1
            if data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
                raise SimulationError(f"the screen with its bed turned unstable at t = {t:.4f} s, w = {omega:.3f} "
                                      f"rad/s (time step {dt:.3g} s): take a smaller timestep or a softer contact "
                                      "(a longer contact_time)")
            tick(stride)
            if stop is not None and stop.is_set():
                interrupted = True
                break
    stepped = row * stride
    behind = bed.feed_rate * row * stride * dt - float(np.sum(masses[released >= 0])) if feed else 0.0
    if feed and behind > 2.0 * float(masses.max(initial=0.0)):
        from ..errors import warn

        warn(f"the feed fell {behind:.3g} kg behind feed_rate = {bed.feed_rate:g} kg/s ("
             + ("the pool of particles ran out" if nxt >= pool else "its chute was blocked") + "): the bed's feed "
             "is short of the rate asked")
    if row == 0 or not (np.all(np.isfinite(frames[:stepped])) and np.all(np.isfinite(force[:row]))):
        raise SimulationError(f"the screen with its bed diverged at w = {omega:.3f} rad/s (time step {dt:.3g} s)")
    # the particles still in play are parked, so that the model is left as it was built
    for k in np.flatnonzero(active):
        _park(model, data, sb, k)
    panel_x = ((mid[0] - origin) @ R)[:, 0]
    return ScreenBedRun(omega=float(omega), dt=dt, stride=stride, steps_per_period=n_period, time=time[:row],
                        xz=xz[:row], vxz=vxz[:row], contact=contact[:row], on_panel=on_panel[:row],
                        force=force[:row], bed_mass=bed_mass[:row], surface=surface[:row], links=links[:row], beams=beams[:row], frames=frames[:stepped],
                        mid=mid[:stepped], released=released, release_xz=release_xz, left=left, exit=exit, left_x=left_x,
                        diameters=diameters, masses=masses, panel_x=panel_x, draws=draws, deck_rotation=R, deck_origin=origin,
                        interrupted=interrupted)


def bed_force(sb: ScreenBedModel, data, active: np.ndarray) -> np.ndarray:
    """The bed's force on the screen (along the deck, normal to it) [N] at ``data``'s state.

    By Newton's law on each particle in play, sum m (g - a): the particles' contacts with each
    other cancel in the sum, and a particle in flight adds nothing (a = g)."""
    pool = len(active)
    acc = np.column_stack([data.qacc[sb.vx[:pool][active]], data.qacc[sb.vz[:pool][active]]])
    return np.sum(sb.masses[:pool][active, None] * (sb.gravity[[0, 2]] - acc), axis=0)


def _activate(model, sb: ScreenBedModel, k: int) -> None:
    g, b = sb.geoms[k], sb.bodies[k]
    # the body's bits too: MuJoCo's broad phase skips a body by them (the union of its geoms', set at compile)
    model.geom_contype[g] = model.body_contype[b] = _BED_BITS
    model.geom_conaffinity[g] = model.body_conaffinity[b] = _BED_BITS
    model.body_gravcomp[b] = 0.0


def _park(model, data, sb: ScreenBedModel, k: int) -> None:
    g, b = sb.geoms[k], sb.bodies[k]
    model.geom_contype[g] = model.body_contype[b] = 0
    model.geom_conaffinity[g] = model.body_conaffinity[b] = 0
    model.body_gravcomp[b] = 1.0
    data.qpos[sb.qx[k]], data.qpos[sb.qz[k]] = _PARK
    data.qvel[sb.vx[k]] = data.qvel[sb.vz[k]] = 0.0
