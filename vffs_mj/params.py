"""Parameters of a vibrating flip-flow screen: frozen dataclasses in SI units, TOML in and out."""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from .errors import ParamError

__all__ = [
    "ParamError",
    "ScreenParams",
    "PanelParams",
    "ExciterParams",
    "PlanarParams",
    "LoadParams",
    "BedParams",
    "Params",
    "check_orbit_key",
    "loaded_screen",
    "PRESETS",
    "load",
    "from_mapping",
    "apply_overrides",
    "parse_override",
    "to_toml",
]


@dataclass(frozen=True)
class ScreenParams:
    """Lumped parameters of the screen body (Table 2 of the paper).

    Parameters
    ----------
    m1 : float
        Mass of the main screen frame [kg].
    m2 : float
        Mass of the floating screen frame [kg].
    m3 : float
        Mass of the shear springs and the screen panels [kg]; split half to each frame (eq. 9).
    m0 : float
        Mass of the eccentric blocks [kg]; only their centrifugal force acts (eq. 9).
    r : float
        Eccentricity of the eccentric blocks [m].
    k1x : float
        Stiffness of the vibration isolation springs along the screen surface [N/m].
    c1x : float
        Damping coefficient of the vibration isolation springs [N s/m].
    k2x : float
        Stiffness of the rubber shear springs [N/m].
    c2x : float
        Damping coefficient of the rubber shear springs [N s/m].
    """

    m1: float = 916.0
    m2: float = 310.0
    m3: float = 39.0
    m0: float = 48.78
    r: float = 0.08545
    k1x: float = 630000.0
    c1x: float = 9866.0
    k2x: float = 2.7e6
    c2x: float = 2605.0

    @property
    def total_mass(self) -> float:
        """Whole moving mass m1 + m2 + m3 [kg] (eq. 9)."""
        return self.m1 + self.m2 + self.m3

    @property
    def floating_mass(self) -> float:
        """Effective mass of the floating frame m2 + m3/2 [kg] (eq. 9)."""
        return self.m2 + self.m3 / 2.0

    @property
    def main_mass(self) -> float:
        """Mass carried by the main frame body m1 + m3/2 [kg] (eq. 9)."""
        return self.m1 + self.m3 / 2.0

    @property
    def unbalance(self) -> float:
        """Static moment of the eccentric blocks m0 r [kg m]; the force is m0 r w^2 sin(w t)."""
        return self.m0 * self.r


@dataclass(frozen=True)
class PanelParams:
    """The flip-flow screen panels as a dead-zone spring (eq. 10).

    Parameters
    ----------
    count : int
        Number of panels, even (adjacent panels are mounted in opposite directions); 0 gives the
        classical model without panels (eq. 20).
    stiffness : float
        Tensile stiffness of one panel [N/m] (121,000 N/m from Section II.C.3).
    slack : float
        Slack length e [m]: a panel pulls only once the relative displacement exceeds it; >= 0,
        or with ``model = "flexible"`` down to -0.328 (a pre-stretched panel, clamped over a span
        longer than its length by -e).
    loss_factor : float
        Loss factor eta of the panels' polyurethane at ``loss_reference_hz`` [-], in [0, 2): the
        Kelvin-Voigt damping of the flexible panel model (:mod:`vffs_mj.panel`), whose loss factor
        grows in proportion to the frequency. The dead-zone panels (eq. 10) do not use it. 0.1 is
        an assumption inside the range of solid polyurethane elastomers at room temperature
        (sources and sensitivity: ``docs/guide/panel.md``, "Damping").
    loss_reference_hz : float
        The frequency at which ``loss_factor`` holds [Hz]; 12 Hz, the panel tests' excitation of
        Section II.C.
    model : str
        How the MuJoCo model takes the panels: ``dead-zone`` (a tendon pulling beyond its slack,
        eq. 10, every method's model) or ``flexible`` (each panel the chain of links of
        :mod:`vffs_mj.panel`, clamped between its beams: :mod:`vffs_mj.screens.flexible`; the MuJoCo
        method only, the others refuse it).
    mass_scale : float
        Factor on the flexible panels' mass (> 0, at most 100): 1 is Table 1's sheet, a small value
        the limit in which the chain is the massless dead-zone spring. The dead-zone panels do not
        use it.
    links : int
        Links of each flexible panel's chain, 4 to 256 (24 as the single panel's default).
    """

    count: int = 8
    stiffness: float = 121000.0
    slack: float = 0.006
    loss_factor: float = 0.1
    loss_reference_hz: float = 12.0
    model: str = "dead-zone"
    mass_scale: float = 1.0
    links: int = 24

    @property
    def k3(self) -> float:
        """Global panel stiffness k3 = count/2 x stiffness [N/m]: half the panels pull at a time."""
        return self.count / 2 * self.stiffness


@dataclass(frozen=True)
class ExciterParams:
    """The exciter as a rotor driven by a motor of limited torque (``mjcf/exciter/``).

    Only the rotor-driven runs (:mod:`vffs_mj.machine.exciter`: ``vffs runup``, ``vffs rundown``) read
    these; the paper's model (eq. 9) prescribes the exciter's speed and needs none of them. The
    defaults and their sources are in ``mjcf/exciter/README.md``.

    Parameters
    ----------
    motor : str
        ``induction``: an induction motor on a frequency converter, torque kv (W - w) near the
        synchronous speed W set by the converter (a MuJoCo ``velocity`` actuator); ``dcmotor``:
        MuJoCo's ``dcmotor`` actuator with the same linear torque-speed line, voltage W.
    inertia : float
        Moment of inertia of the rotating parts about the shaft, without m0 r^2 (motor rotor and
        the eccentric blocks about their own centre of mass) [kg m^2].
    kv : float
        Slope of the torque-speed line near synchronous speed: rated torque / rated slip speed
        [N m s/rad].
    torque_limit : float
        Largest motor torque (the converter's current limit) [N m].
    bearing_damping : float
        Viscous loss torque of bearings and fan per unit speed [N m s/rad].
    ramp_time : float
        Time in which the converter ramps its frequency from 0 to the target [s]. The default,
        30 s, is a converter's factory acceleration time (ABB ACH550, parameter 2202); see
        ``mjcf/exciter/README.md`` for why it is the slow end of the usual settings.
    """

    motor: str = "induction"
    inertia: float = 0.22
    kv: float = 9.55
    torque_limit: float = 60.0
    bearing_damping: float = 0.006
    ramp_time: float = 30.0


MOTORS = ("induction", "dcmotor")
"""Motor models of :class:`ExciterParams` (``exciter.motor``)."""

EXCITER_DRIVES = ("force", "rotor", "twin-motors")
PANEL_MODELS = ("dead-zone", "flexible")
"""How the MuJoCo model takes the panels (``panels.model``): a dead-zone tendon or a chain of links."""
"""How a planar screen's MJCF drives its exciter (``planar.exciter_drive``)."""


@dataclass(frozen=True)
class LoadParams:
    """The material on the deck as an equivalent added mass and damping (``[load]``).

    What a particle bed on the screen gives (``vffs bed``, ``load_mass_kg`` and
    ``load_damping_N_s_m`` of ``bed_summary.csv``), for every screen model and solver to take.

    Parameters
    ----------
    mass : float
        The load's equivalent mass [kg], carried half by each frame as eq. (9) splits m3 (the
        panels lie between the frames' beams): the frames' masses become m1 + (m3 + mass)/2 and
        m2 + (m3 + mass)/2. The frames' pitch inertias are not changed.
    damping : float
        The load's equivalent damping [N s/m]: a dashpot from the main frame to the ground (not
        through the foundation), along the line of the paper's screen (x1) and normal to the deck on
        the planar screen (w1). The foundation force does not include it.
    """

    mass: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class BedParams:
    """The particle bed on the deck: its feed and the particles' contact (``[bed]``).

    Read by the bed on the screen and the rigid deck (:func:`vffs_mj.bed`, ``vffs bed``) and varied
    by the bed's map and Monte Carlo (``vffs map --bed``, ``vffs robust --bed``); the periodic
    orbits and every other solver do not read it (the ``[load]`` table is what they take of a bed).

    Parameters
    ----------
    feed_rate : float
        The feed over the panel's width [kg/s]; 5 t/h by default (docs/guide/bed.md).
    density : float
        The particles' density [kg/m^3] (2,700: a quartz or limestone ore).
    friction : float
        Coulomb's coefficient of the contacts (0.5: the middle of the 0.4-0.6 the issue names for a
        mineral on polyurethane).
    restitution : float
        The contacts' coefficient of restitution, in [0, 1) (0.3).
    contact_time : float
        The normal contact's duration [s]: its spring-damper's natural period over pi (1e-4 s).
    """

    feed_rate: float = 5.0 / 3.6
    density: float = 2700.0
    friction: float = 0.5
    restitution: float = 0.3
    contact_time: float = 1e-4


@dataclass(frozen=True)
class PlanarParams:
    """The screen in its vertical plane: geometry and the stiffnesses normal to the deck (``[planar]``).

    A config with a ``[planar]`` table is a planar screen (:mod:`vffs_mj.planar`): both frames
    translate along and normal to the deck and pitch about the cross axis. The masses, the
    along-deck stiffnesses and dampings, the exciter's m0 r and the panels come from ``[screen]``
    and ``[panels]`` as for the paper's model. Positions are in the deck's axes, metres from the
    main frame's centre of mass: ``along`` towards the discharge end, ``normal`` away from the deck.
    Angles are in radians. The values of the ``paper-planar`` preset and their sources are in
    ``mjcf/planar/README.md``.

    Parameters
    ----------
    deck_length : float
        Length of the deck [m]; the feed end is at along = -deck_length/2, the discharge end at +.
    deck_angle : float
        Inclination of the deck to the horizontal [rad] (the paper's screen: 15 deg = 0.2618 rad).
    gravity : bool
        Gravity on (its components along and normal to the inclined deck act on both frames) or off.
    exciter_angle : float
        Angle of the exciter's line of force to the deck, towards the normal [rad].
    exciter_along, exciter_normal : float
        Point of application of the exciter's force on the main frame [m].
    exciter_drive : str
        ``force``: the exciter is the force m0 r w^2 sin(w t) along its line at a prescribed
        speed (eq. 9's). In the MJCF (``vffs simulate``, ``vffs export-mjcf``) it may instead be
        a pair of counter-rotating eccentric rotors, each with m0/2 at r, whose resultant force
        lies along the exciter's line while they turn in phase (``mjcf/planar/README.md``):
        ``rotor``, geared together and turned by the induction motor of the ``[exciter]`` table
        (the exciter gearbox of a linear-motion screen); ``twin-motors``, each on its own motor
        of half that kv and torque limit and not geared, so that they keep in phase only as far
        as the frame's motion synchronises them. The analyses at a prescribed speed (sweeps,
        orbits, design) run the force, which a geared pair gives at a constant speed.
    main_inertia, floating_inertia : float
        Moments of inertia of the main frame (with m3/2) and of the floating frame (with m3/2)
        about the cross axis through their centres of mass [kg m^2].
    floating_along, floating_normal : float
        Centre of mass of the floating frame [m].
    isolation_along : tuple of float
        Along-deck positions of the isolation springs (one spring group each; k1x, c1x, k1n and
        c1n are shared equally) [m].
    isolation_normal : float
        Normal position of the isolation springs' upper ends [m].
    k1n, c1n : float
        Stiffness [N/m] and damping [N s/m] of all the isolation springs together, normal to the deck.
    shear_along : tuple of float
        Along-deck positions of the shear springs between the frames (k2x, c2x, k2n, c2n shared) [m].
    shear_normal : float
        Normal position of the shear springs [m].
    k2n, c2n : float
        Stiffness [N/m] and damping [N s/m] of all the shear springs together, normal to the deck.
    beams : tuple of float
        Along-deck positions of the count + 1 cross beams, increasing; even ones on the main
        frame, odd ones on the floating frame, panel i spanning beams i-1 and i. Empty: evenly
        over the deck.
    beam_normal_main, beam_normal_floating : float
        Normal position of the panels' anchors on the main and on the floating frame's beams [m].
    panel_slack, panel_stiffness : tuple of float
        Each panel's own slack e [m] and stiffness [N/m] (eq. 10 per panel); empty: every panel
        has ``panels.slack`` and ``panels.stiffness``.
    rotor1_along, rotor1_normal, rotor2_along, rotor2_normal : float or None
        Where the two rotors' shafts sit on the main frame [m] (:meth:`rotor_positions`); None
        (the default, absent from a TOML file): at the exciter's point. Read by the rotor drives
        (``exciter_drive = rotor | twin-motors``, the MJCF) and by ``vffs sync``; the force drive
        applies m0 r w^2 at the exciter's point (a warning says so when the rotors are set apart).
    """

    deck_length: float = 2.7
    deck_angle: float = 0.2617993877991494
    gravity: bool = False
    exciter_angle: float = 0.7853981633974483
    exciter_along: float = 0.0
    exciter_normal: float = 0.45
    exciter_drive: str = "force"
    main_inertia: float = 666.0
    floating_inertia: float = 200.0
    floating_along: float = 0.0
    floating_normal: float = 0.0
    isolation_along: tuple = (-1.2, 1.2)
    isolation_normal: float = -0.33
    k1n: float = 630000.0
    c1n: float = 9866.0
    shear_along: tuple = (-1.0, 1.0)
    shear_normal: float = 0.1
    k2n: float = 1.08e7
    c2n: float = 10420.0
    beams: tuple = ()
    beam_normal_main: float = 0.03
    beam_normal_floating: float = 0.03
    panel_slack: tuple = ()
    panel_stiffness: tuple = ()
    rotor1_along: float | None = None
    rotor1_normal: float | None = None
    rotor2_along: float | None = None
    rotor2_normal: float | None = None

    def rotor_positions(self) -> tuple:
        """((along, normal), (along, normal)) of the two rotors' shafts [m], each coordinate not set
        at the exciter's."""
        return tuple((self.exciter_along if a is None else a, self.exciter_normal if n is None else n)
                     for a, n in ((self.rotor1_along, self.rotor1_normal), (self.rotor2_along, self.rotor2_normal)))

    @property
    def rotors_apart(self) -> bool:
        """Whether either rotor is set away from the exciter's point."""
        point = (self.exciter_along, self.exciter_normal)
        return any(tuple(r) != point for r in self.rotor_positions())


@dataclass(frozen=True)
class Params:
    """All parameters of one screen: the screen body, its panels and its exciter's motor.

    Frozen, in SI units; each parameter is kept as the attribute of the same name. Every way of
    making one (the constructor, :meth:`Params.preset`, :func:`load`, :meth:`Params.replace`)
    checks every value with the rules of a TOML file: a :class:`~vffs_mj.errors.ParamError` names
    the value and what is allowed.

    Parameters
    ----------
    screen : ScreenParams
        Masses, springs, dampers and the exciter's m0 r (Table 2 of the paper by default).
    panels : PanelParams
        The screen panels as a dead-zone spring (eq. 10).
    exciter : ExciterParams
        The rotor and motor of the rotor-driven runs (:func:`vffs_mj.run_up`); the paper's model
        (eq. 9) does not read it.
    planar : PlanarParams or None
        None: the paper's model along one line (eq. 9); a :class:`PlanarParams`: the screen in its
        vertical plane (:mod:`vffs_mj.planar`).
    load : LoadParams
        The material on the deck as an equivalent added mass and damping (``[load]``; none by
        default).
    bed : BedParams
        The particle bed's feed and contact (``[bed]``), read by :func:`vffs_mj.bed` only.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> p.panels.k3  # 8 panels of 121,000 N/m, four pulling at a time [N/m]
    484000.0
    >>> wide = p.replace(**{"panels.slack": 0.012})
    """

    screen: ScreenParams = ScreenParams()
    panels: PanelParams = PanelParams()
    exciter: ExciterParams = ExciterParams()
    planar: PlanarParams | None = None
    """None: the paper's model along one line (eq. 9); a :class:`PlanarParams`: the planar screen."""
    load: LoadParams = LoadParams()
    """The material on the deck as an added mass and damping (none by default)."""
    bed: BedParams = BedParams()
    """The particle bed's feed and contact (read by the bed only)."""

    def __post_init__(self):
        validate(self)

    @property
    def is_planar(self) -> bool:
        """Whether this is a planar screen (a ``[planar]`` table, :mod:`vffs_mj.planar`)."""
        return self.planar is not None

    @property
    def kind(self) -> str:
        """The screen model these parameters describe, a key of :data:`vffs_mj.screens.SCREENS`:
        ``planar`` with a ``[planar]`` table, else ``2dof`` (the paper's eq. 9)."""
        return "planar" if self.planar is not None else "2dof"

    @classmethod
    def preset(cls, name: str = "paper") -> "Params":
        """A named parameter set of :data:`PRESETS`, e.g. ``Params.preset("paper")`` (Table 2).

        Parameters
        ----------
        name : str
            A key of :data:`PRESETS`: ``paper`` or ``paper-planar``.

        Returns
        -------
        Params
            The preset (the same frozen object each call).

        Raises
        ------
        ParamError
            For a name that is not a preset.
        """
        if not isinstance(name, str) or name not in PRESETS:
            hint = _suggest(name, PRESETS) if isinstance(name, str) else ""
            raise ParamError(f"unknown preset {name!r}{hint}; allowed: {', '.join(PRESETS)}")
        return PRESETS[name]

    @classmethod
    def from_toml(cls, path: str | Path) -> "Params":
        """Parameters from a TOML file on top of the paper's preset (see :func:`load`).

        Parameters
        ----------
        path : str or Path
            TOML file with ``[screen]``, ``[panels]``, ``[exciter]`` and ``[planar]`` tables.

        Returns
        -------
        Params
            The file's values on top of the ``paper`` preset.
        """
        return load(path)

    def to_toml(self) -> str:
        """The parameters as TOML that :func:`load` reads back."""
        return to_toml(self)

    def allowed_range(self, key: str) -> tuple[float, float] | None:
        """The range a bounded parameter may take [SI]: a planar angle within +-pi/2, a planar position
        within +-deck_length/2; None for a parameter bounded on one side only (a stiffness, a mass).

        Raises
        ------
        ParamError
            For a key that is not a parameter of these parameters.
        """
        table, _, name = key.partition(".")
        if table == "planar" and self.planar is not None and name in _PLANAR_RULES:
            kind = _PLANAR_RULES[name][0]
            if kind == "angle":
                return (-_ANGLE, _ANGLE)
            if kind in ("position", "rotor"):
                half = self.planar.deck_length / 2
                return (-half, half)
            return None
        rules = _TABLES.get(table)
        if rules is None or name not in rules and key != "panels.k3" or (table == "planar" and self.planar is None):
            raise ParamError(f"'{key}': not a parameter of this screen")
        if key in _UPPER:
            return (rules[name][1], _UPPER[key][0])
        return None

    def replace(self, **changes: Any) -> "Params":
        """Return a copy with dotted keys changed, e.g. ``replace(**{"panels.slack": 0.012})``.

        ``panels.k3`` sets the per-panel stiffness to 2 k3 / count.

        Parameters
        ----------
        **changes
            Dotted keys (``TABLE.KEY``) and their values in SI units, checked as in a TOML file
            (:func:`apply_overrides`).

        Returns
        -------
        Params
            The copy; ``self`` is unchanged.

        Raises
        ------
        ParamError
            For an unknown key or a value that is not allowed.
        """
        return apply_overrides(self, [(key, value) for key, value in changes.items()])



MAX_VALUE = 1e12
"""Largest magnitude any parameter may take (kg, m, N/m, N s/m): beyond it the arithmetic of the
solutions overflows long before the physics means anything."""
MAX_PANELS = 1000
"""Most panels a screen may have (each is a tendon and a beam in the MuJoCo model)."""

# What each key accepts: (kind, lower bound, bound is strict, unit).
_SCREEN_RULES = {
    "m1": ("float", 0.0, True, "kg"),
    "m2": ("float", 0.0, True, "kg"),
    "m3": ("float", 0.0, True, "kg"),
    "m0": ("float", 0.0, True, "kg"),
    "r": ("float", 0.0, True, "m"),
    "k1x": ("float", 0.0, False, "N/m"),
    "c1x": ("float", 0.0, False, "N s/m"),
    "k2x": ("float", 0.0, False, "N/m"),
    "c2x": ("float", 0.0, False, "N s/m"),
}
FLEXIBLE_SLACK_MIN = 0.328
"""The most pre-stretch a flexible panel takes [m] (panels.slack >= -0.328): the sheet's own length L0
(Table 1). The beams' pitch limits it further (:func:`vffs_mj.screens.flexible.replace_panels`)."""

_PANEL_RULES = {
    "count": ("int", 0, False, "panels"),
    "stiffness": ("float", 0.0, False, "N/m"),
    "k3": ("float", 0.0, False, "N/m"),
    "slack": ("float", 0.0, False, "m"),
    "loss_factor": ("float", 0.0, False, "-"),
    "loss_reference_hz": ("float", 0.0, True, "Hz"),
    "model": ("choice", PANEL_MODELS, False, ""),
    "mass_scale": ("float", 0.0, True, "-"),
    "links": ("int", 4, False, "links"),
}
_UPPER = {"panels.loss_factor": (2.0, "a loss factor of 2 or more is beyond any solid elastomer"),
          "panels.mass_scale": (100.000001, "a chain a hundred times heavier than the sheet is no panel"),
          "panels.links": (257, "more than 256 links a panel resolve nothing the 64 of the convergence study miss"),
          "bed.feed_rate": (100.000001, "more than 360 t/h over one panel's width is no feed a screen takes"),
          "bed.density": (30000.000001, "no mineral is denser than 30,000 kg/m^3"),
          "bed.friction": (1000.000001, "a coefficient of 1000 already holds a particle as firmly as any"),
          "bed.restitution": (1.0, "a restitution of 1 or more makes energy at every impact"),
          "bed.contact_time": (0.010000001, "a contact of more than 10 ms is softer than any mineral on rubber")}
"""Keys with an upper bound below :data:`MAX_VALUE`: the bound (excluded) and why."""
_EXCITER_RULES = {
    "motor": ("choice", MOTORS, False, ""),
    "inertia": ("float", 0.0, True, "kg m^2"),
    "kv": ("float", 0.0, True, "N m s/rad"),
    "torque_limit": ("float", 0.0, True, "N m"),
    "bearing_damping": ("float", 0.0, False, "N m s/rad"),
    "ramp_time": ("float", 0.0, True, "s"),
}
_ANGLE = math.pi / 2
"""Largest magnitude of a planar angle [rad]: beyond it the value is almost surely in degrees."""
_PLANAR_RULES = {
    "deck_length": ("float", 0.0, True, "m"),
    "deck_angle": ("angle", 0.0, False, "rad"),
    "gravity": ("bool", None, False, ""),
    "exciter_angle": ("angle", -_ANGLE, False, "rad"),
    "exciter_along": ("position", None, False, "m"),
    "exciter_normal": ("position", None, False, "m"),
    "exciter_drive": ("choice", EXCITER_DRIVES, False, ""),
    "main_inertia": ("float", 0.0, True, "kg m^2"),
    "floating_inertia": ("float", 0.0, True, "kg m^2"),
    "floating_along": ("position", None, False, "m"),
    "floating_normal": ("position", None, False, "m"),
    "isolation_along": ("positions", None, False, "m"),
    "isolation_normal": ("position", None, False, "m"),
    "k1n": ("float", 0.0, False, "N/m"),
    "c1n": ("float", 0.0, False, "N s/m"),
    "shear_along": ("positions", None, False, "m"),
    "shear_normal": ("position", None, False, "m"),
    "k2n": ("float", 0.0, False, "N/m"),
    "c2n": ("float", 0.0, False, "N s/m"),
    "beams": ("positions", None, False, "m"),
    "beam_normal_main": ("position", None, False, "m"),
    "beam_normal_floating": ("position", None, False, "m"),
    "panel_slack": ("list", 0.0, False, "m"),
    "panel_stiffness": ("list", 0.0, False, "N/m"),
    "rotor1_along": ("rotor", None, False, "m"),
    "rotor1_normal": ("rotor", None, False, "m"),
    "rotor2_along": ("rotor", None, False, "m"),
    "rotor2_normal": ("rotor", None, False, "m"),
}
_LOAD_RULES = {
    "mass": ("float", 0.0, False, "kg"),
    "damping": ("float", 0.0, False, "N s/m"),
}
_BED_RULES = {
    "feed_rate": ("float", 0.0, False, "kg/s"),
    "density": ("float", 0.0, True, "kg/m^3"),
    "friction": ("float", 0.0, False, "-"),
    "restitution": ("float", 0.0, False, "-"),
    "contact_time": ("float", 0.0, True, "s"),
}
_TABLES = {"screen": _SCREEN_RULES, "panels": _PANEL_RULES, "exciter": _EXCITER_RULES, "planar": _PLANAR_RULES,
           "load": _LOAD_RULES, "bed": _BED_RULES}


BED_STUDIES = "(vf.bed_map, vf.bed_robust)"
"""Where a ``bed.*`` key can be varied, as the library's messages name it (the command line
names its commands instead: :func:`vffs_mj.cli.options.cli_message`)."""


def check_orbit_key(key: str, what: str = "the periodic orbits") -> str:
    """``key`` if the screen's equations read it; a :class:`ParamError` for a ``bed.*`` key, which
    only the particle bed reads (varying it there would give the same answer everywhere)."""
    if isinstance(key, str) and key.partition(".")[0] == "bed":
        raise ParamError(f"{key}: a parameter of the particle bed, which {what} do not read (every value would "
                         "give the same answer); vary it in the bed's own map or Monte Carlo "
                         f"{BED_STUDIES}", key)
    return key


def loaded_screen(params: Params, damping: bool = True) -> ScreenParams:
    """``params.screen`` with the ``[load]`` in it, as the equations of motion take it: m3 + load.mass
    (half on each frame, eq. 9's split) and, with ``damping``, c1x + load.damping (the main frame's
    dashpot to the ground along the paper's line; the planar screen adds it normal to the deck
    instead). The foundation force keeps ``params.screen.c1x``."""
    s, load = params.screen, params.load
    if load.mass == 0.0 and (load.damping == 0.0 or not damping):
        return s
    return dataclasses.replace(s, m3=s.m3 + load.mass, c1x=s.c1x + (load.damping if damping else 0.0))


def unit_of(key: str) -> str:
    """The SI unit of a dotted parameter key (``panels.slack`` -> ``m``); "" for an unknown key."""
    table, _, name = key.partition(".")
    rule = _TABLES.get(table, {}).get(name)
    return rule[3] if rule else ""


def check_value(key: str, value: Any) -> float | int | str:
    """``value`` checked with the rule of the dotted key ``key`` (as in a TOML file or ``--set``).

    Raises
    ------
    ParamError
        One line naming the key, the value and what is allowed; or for an unknown key.
    """
    table, _, name = key.partition(".")
    rule = _TABLES.get(table, {}).get(name)
    if rule is None:
        raise ParamError(f"'{key}': not a parameter")
    return _check_value(key, value, rule)


def _suggest(name: str, options) -> str:
    close = difflib.get_close_matches(name, list(options), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _check_value(key: str, value: Any, rule) -> float | int | str:
    kind, lower, strict, unit = rule
    if kind == "rotor":  # a position, or None: at the exciter's point
        if value is None:
            return None
        kind = "position"
    if kind == "choice":
        if value not in lower:
            raise ParamError(f"{key} = {value!r}: allowed: {', '.join(lower)}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise ParamError(f"{key} = {value!r}: must be true or false")
        return value
    if kind in ("positions", "list"):
        if not isinstance(value, (list, tuple)):
            raise ParamError(f"{key} = {value!r}: must be a list of numbers [{unit}], e.g. [-1.2, 1.2]")
        inner = ("float", lower, False, unit) if kind == "list" else ("position", None, False, unit)
        return tuple(_check_value(f"{key}[{i}]", v, inner) for i, v in enumerate(value))
    if kind in ("angle", "position"):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParamError(f"{key} = {value!r}: must be a finite number [{unit}]")
        value = float(value)
        if kind == "angle":
            low = -_ANGLE if lower is None else lower
            if not (low <= value <= _ANGLE):
                hint = (f"; {value:g} looks like degrees: {math.radians(value):.6g} rad"
                        if abs(value) > _ANGLE and abs(math.radians(value)) <= _ANGLE else "")
                raise ParamError(f"{key} = {value!r}: must be in [{low:.6g}, {_ANGLE:.6g}] rad{hint}")
        elif abs(value) > 100.0:
            raise ParamError(f"{key} = {value!r}: must be within 100 m of the main frame's centre of mass [m]")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f"{key} = {value!r}: must be an integer")
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError(f"{key} = {value!r}: must be a number [{unit}]")
        value = float(value)
        if not math.isfinite(value):
            raise ParamError(f"{key} = {value!r}: must be a finite number [{unit}]")
    if key in _UPPER and not lower <= value < _UPPER[key][0]:
        bound, why = _UPPER[key]
        opening = "(" if strict else "["
        raise ParamError(f"{key} = {value!r}: must be in {opening}{lower:g}, {bound:g}) [{unit}]"
                         + (f": {why}" if value >= bound else ""))
    if (strict and value <= lower) or (not strict and value < lower):
        relation = ">" if strict else ">="
        raise ParamError(f"{key} = {value!r}: must be {relation} {lower:g} [{unit}]")
    upper = MAX_PANELS if kind == "int" else MAX_VALUE
    if value > upper:
        raise ParamError(f"{key} = {value!r}: must be <= {upper:g} [{unit}]")
    return value


def from_mapping(data: Mapping[str, Any], base: Params | None = None) -> Params:
    """Build parameters from a nested mapping laid out like the TOML file.

    Keys that are absent keep the value of ``base`` (the ``paper`` preset by default).

    Raises
    ------
    ParamError
        For an unknown table or key, a wrong type, NaN or infinity, a value out of range, an odd
        panel count, or both ``panels.stiffness`` and ``panels.k3``.
    """
    base = PRESETS["paper"] if base is None else base
    if not isinstance(data, Mapping):
        raise ParamError("the configuration must be a table with [screen] and [panels]")
    for table, entries in data.items():
        if table not in _TABLES:
            raise ParamError(f"unknown table [{table}]{_suggest(table, _TABLES)}; allowed: {', '.join(_TABLES)}")
        if not isinstance(entries, Mapping):
            raise ParamError(f"'{table}' must be a table ([{table}]), not {entries!r}")
        for key in entries:
            if key not in _TABLES[table]:
                allowed = ", ".join(_TABLES[table])
                raise ParamError(
                    f"unknown key '{table}.{key}'{_suggest(key, _TABLES[table])}; allowed: {allowed}"
                )

    screen_in = dict(data.get("screen", {}))
    panels_in = dict(data.get("panels", {}))
    screen_kw = {
        name: _check_value(f"screen.{name}", value, _SCREEN_RULES[name])
        for name, value in screen_in.items()
    }
    screen = dataclasses.replace(base.screen, **screen_kw)
    if screen.c1x == 0.0 and screen.c2x == 0.0:
        raise ParamError("screen.c1x = 0 and screen.c2x = 0: an undamped screen has no steady state at its "
                         "resonances (no method converges there); give one of them a damping > 0 [N s/m]")

    if "model" in panels_in:
        panels_in["model"] = _check_value("panels.model", panels_in["model"], _PANEL_RULES["model"])
    model = panels_in.get("model", base.panels.model)
    rules = _panel_rules(model)
    panel_kw = {
        name: _check_value(f"panels.{name}", value, rules[name])
        for name, value in panels_in.items()
    }
    _check_slack(panel_kw.get("slack", base.panels.slack), model)
    if "stiffness" in panel_kw and "k3" in panel_kw:
        raise ParamError("panels.stiffness and panels.k3 are both given: give one of them, not both")
    count = panel_kw.get("count", base.panels.count)
    if count % 2:
        raise ParamError(
            f"panels.count = {count}: must be even (adjacent panels pull in opposite directions)"
        )
    if "k3" in panel_kw:
        k3 = panel_kw.pop("k3")
        if count == 0:
            if k3 != 0.0:
                raise ParamError(f"panels.k3 = {k3!r}: must be 0 when panels.count = 0")
            panel_kw["stiffness"] = base.panels.stiffness
        else:
            panel_kw["stiffness"] = 2.0 * k3 / count
    panels = dataclasses.replace(base.panels, **panel_kw)
    exciter = _table(base.exciter, data, "exciter")
    planar = base.planar
    if "planar" in data:
        planar = dataclasses.replace(planar or PlanarParams(), **{
            name: _check_value(f"planar.{name}", value, _PLANAR_RULES[name])
            for name, value in dict(data["planar"]).items()
        })
    if planar is not None:
        check_planar(planar, panels)
    return _checked(screen, panels, exciter, planar, _table(base.load, data, "load"), _table(base.bed, data, "bed"))


def _table(current, data, table: str):
    """``current`` (a table's dataclass) with the values ``data[table]`` gives, each checked by its rule."""
    rules = _TABLES[table]
    return dataclasses.replace(current, **{name: _check_value(f"{table}.{name}", value, rules[name])
                                           for name, value in dict(data.get(table, {})).items()})


def _panel_rules(model: str) -> dict:
    """The panels' rules for panels of ``model``: a chain can be clamped pre-stretched (e < 0, down to
    -:data:`FLEXIBLE_SLACK_MIN`); eq. (10)'s dead zone cannot (:func:`_check_slack` says so)."""
    lowest = -FLEXIBLE_SLACK_MIN if model == "flexible" else -math.inf
    return dict(_PANEL_RULES, slack=("float", lowest, False, "m"))


def _check_slack(slack: float, model: str) -> None:
    if slack < 0 and model != "flexible":
        raise ParamError(f"panels.slack = {slack!r}: must be >= 0 [m] with panels.model = dead-zone (a "
                         "pre-stretched panel, e < 0, is the flexible panels': panels.model = flexible)")


def _checked(screen, panels, exciter, planar, load=None, bed=None) -> Params:
    """A Params of tables whose values :func:`from_mapping` has checked (its changes) or that came from
    a checked Params (the rest): made without checking them all again (a design map makes
    thousands)."""
    params = object.__new__(Params)
    for name, value in (("screen", screen), ("panels", panels), ("exciter", exciter), ("planar", planar),
                        ("load", LoadParams() if load is None else load),
                        ("bed", BedParams() if bed is None else bed)):
        object.__setattr__(params, name, value)
    return params


def validate(params: Params) -> None:
    """Check every value of ``params`` with the rules of a TOML file (:func:`from_mapping`): the tables'
    types, each value's type and range, an even panel count, some damping, the planar geometry.

    Raises
    ------
    ParamError
        One line naming the first value that is not allowed and what is.
    """
    for table, cls in (("screen", ScreenParams), ("panels", PanelParams), ("exciter", ExciterParams),
                       ("load", LoadParams), ("bed", BedParams)):
        if not isinstance(getattr(params, table), cls):
            raise ParamError(f"{table} = {getattr(params, table)!r}: must be a {cls.__name__}")
    if params.planar is not None and not isinstance(params.planar, PlanarParams):
        raise ParamError(f"planar = {params.planar!r}: must be a PlanarParams or None")
    _check_value("panels.model", params.panels.model, _PANEL_RULES["model"])
    for table, rules in _TABLES.items():
        obj = getattr(params, table)
        if obj is None:
            continue
        if table == "panels":
            rules = _panel_rules(obj.model)
        for f in dataclasses.fields(obj):
            if f.name in rules:
                _check_value(f"{table}.{f.name}", getattr(obj, f.name), rules[f.name])
    _check_slack(params.panels.slack, params.panels.model)
    if params.panels.count % 2:
        raise ParamError(f"panels.count = {params.panels.count}: must be even (adjacent panels pull in opposite "
                         "directions)")
    if params.screen.c1x == 0.0 and params.screen.c2x == 0.0:
        raise ParamError("screen.c1x = 0 and screen.c2x = 0: an undamped screen has no steady state at its "
                         "resonances (no method converges there); give one of them a damping > 0 [N s/m]")
    if params.planar is not None:
        check_planar(params.planar, params.panels)


def check_planar(planar: PlanarParams, panels: PanelParams) -> None:
    """Raise :class:`ParamError` for a planar geometry that does not fit its screen (one line each)."""
    half = planar.deck_length / 2
    for key in ("exciter_along", "floating_along"):
        value = getattr(planar, key)
        if abs(value) > half:
            raise ParamError(f"planar.{key} = {value!r}: outside the frame; must be within +-deck_length/2 = "
                             f"+-{half:g} m")
    for key in ("exciter_normal", "floating_normal", "isolation_normal", "shear_normal", "beam_normal_main",
                "beam_normal_floating", "rotor1_along", "rotor1_normal", "rotor2_along", "rotor2_normal"):
        value = getattr(planar, key)
        if value is not None and abs(value) > half:
            raise ParamError(f"planar.{key} = {value!r}: outside the frame; must be within +-deck_length/2 = "
                             f"+-{half:g} m of the main frame's centre of mass")
    for key in ("isolation_along", "shear_along"):
        values = getattr(planar, key)
        if not values:
            raise ParamError(f"planar.{key} = []: give at least one position [m]")
        for i, v in enumerate(values):
            if abs(v) > half:
                raise ParamError(f"planar.{key}[{i}] = {v!r}: outside the deck; must be within +-{half:g} m")
    n = panels.count
    if planar.beams:
        if len(planar.beams) != n + 1:
            raise ParamError(f"planar.beams has {len(planar.beams)} positions: must have panels.count + 1 = {n + 1}")
        for i, v in enumerate(planar.beams):
            if abs(v) > half:
                raise ParamError(f"planar.beams[{i}] = {v!r}: outside the deck; must be within +-{half:g} m")
        if any(b <= a for a, b in zip(planar.beams, planar.beams[1:])):
            raise ParamError(f"planar.beams = {list(planar.beams)}: must increase along the deck")
    for key in ("panel_slack", "panel_stiffness"):
        values = getattr(planar, key)
        if values and len(values) != n:
            raise ParamError(f"planar.{key} has {len(values)} values: must be empty or have panels.count = {n}")


PRESETS: Mapping[str, Params] = {
    "paper": Params(),
    "paper-planar": Params(planar=PlanarParams()),
}
"""Named parameter sets.

``paper``
    Table 2 of the paper with 8 panels of 121,000 N/m each and slack e = 6 mm (Section IV.A.3),
    so k3 = 4 x 121,000 = 484,000 N/m.
``paper-planar``
    The same screen in its vertical plane (:class:`PlanarParams`): Table 2 on the paper's
    geometry (2700 mm deck inclined at 15 deg, the beams, springs and exciter where
    ``mjcf/screen/`` has them), the exciter at 45 deg to the deck 0.45 m above the main frame's
    centre of mass. Every assumed value and its source: ``mjcf/planar/README.md``.
"""


def load(path: str | Path | None = None, overrides=(), preset: str = "paper") -> Params:
    """Resolve parameters: a preset, then a TOML file, then ``KEY=VALUE`` overrides.

    Parameters
    ----------
    path : str or Path, optional
        TOML file with ``[screen]`` and ``[panels]`` tables (SI units).
    overrides : sequence of str
        ``"panels.slack=0.012"`` style overrides; the value is read as TOML.
    preset : str
        Name of the starting point in :data:`PRESETS`.

    Returns
    -------
    Params
        The preset, with the file's values and then the overrides on top.

    Raises
    ------
    ParamError
        For an unknown preset, a file that is missing, unreadable or not valid TOML, and for any
        value :func:`from_mapping` rejects (the message starts with the file's path).

    Warns
    -----
    VffsWarning
        For a valid value that is likely a unit slip (:func:`plausibility_warnings`).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.load(overrides=["panels.slack=0.012", "panels.k3=5e5"])
    >>> p.panels.stiffness  # 2 k3 / count [N/m]
    125000.0
    """
    if preset not in PRESETS:
        raise ParamError(f"unknown preset '{preset}'{_suggest(preset, PRESETS)}; allowed: {', '.join(PRESETS)}")
    params = PRESETS[preset]
    if path is not None:
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is accepted
        except FileNotFoundError:
            raise ParamError(f"config file '{path}' does not exist") from None
        except (OSError, UnicodeDecodeError) as exc:
            reason = getattr(exc, "strerror", None) or type(exc).__name__
            raise ParamError(f"config file '{path}' cannot be read: {reason}") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParamError(f"config file '{path}' is not valid TOML: {exc}") from None
        try:
            params = from_mapping(data, base=params)
        except ParamError as exc:
            raise ParamError(f"{path}: {exc}") from None
    params = apply_overrides(params, [parse_override(text) for text in overrides])
    from .errors import warn

    for line in plausibility_warnings(params):
        warn(line)
    return params


def plausibility_warnings(params: Params) -> list[str]:
    """Values that are valid but almost surely a unit slip, each as one line with the likely intent.

    :func:`load` runs it, so every command checks. It flags masses below a kilogram (Table 2:
    39-916 kg; a value typed in tonnes) and a slack of :data:`SLACK_SLIP` or more (the paper's
    6 mm; a value typed in millimetres as metres). It also flags spring and panel stiffnesses
    below :data:`STIFFNESS_SLIP` (Table 2 and Section II.C.3: 0.12-2.7 MN/m; a value in N/mm
    typed as N/m). The slack against the amplitudes is checked with the grid
    (:func:`~vffs_mj.sweeps.sweep`).
    """
    out = []
    for name in ("m1", "m2", "m3", "m0"):
        value = getattr(params.screen, name)
        if 0 < value < 1.0:
            out.append(f"screen.{name} = {value:g} kg is below a kilogram (the paper's screen: 39-916 kg); "
                       f"did you mean {value * 1000:g} (the value in kg, not tonnes)?")
    e = params.panels.slack
    if params.panels.count and e >= SLACK_SLIP:
        out.append(f"panels.slack = {e:g} m is {e * 1e3:g} mm (the paper's: 6 mm); did you mean {e / 1000:g} "
                   f"(the value in metres, not millimetres)?")
    springs = [(f"screen.{name}", getattr(params.screen, name)) for name in ("k1x", "k2x")]
    if params.panels.count:
        springs.append(("panels.stiffness", params.panels.stiffness))
    for key, value in springs:
        if 0 < value < STIFFNESS_SLIP:
            out.append(f"{key} = {value:g} N/m is below {STIFFNESS_SLIP:g} N/m (the paper's springs and "
                       f"panels: 0.12-2.7 MN/m); did you mean {value * 1000:g} (the value in N/m, not N/mm)?")
    return out


SLACK_SLIP = 0.2
"""A slack of this many metres or more is flagged as a likely slip: the paper's panels have 6 mm,
its studies 0-30 mm."""

STIFFNESS_SLIP = 1000.0
"""A spring or panel stiffness below this [N/m] is flagged: Table 2's springs have 0.63-2.7 MN/m,
the paper's panel 121,000 N/m (Section II.C.3)."""


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``"panels.slack=0.012"`` into the dotted key and its TOML value."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or not raw.strip():
        raise ParamError(f"override '{text}': expected KEY=VALUE, e.g. panels.slack=0.012")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"value = {raw}")["value"]
    except tomllib.TOMLDecodeError:
        if not _BARE_WORD.fullmatch(raw):
            raise ParamError(f"override '{text}': '{raw}' is not a TOML value (a number, for instance)") from None
        value = raw  # a bare word is a string: exciter.motor=dcmotor needs no TOML quotes
    return key, value


_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")
"""A value that is a word (``dcmotor``) rather than TOML is taken as a string."""


def apply_overrides(params: Params, overrides) -> Params:
    """Apply ``(dotted_key, value)`` pairs on top of ``params``.

    The pairs are merged into one table first (a key given twice: the later value wins) and then
    read like a TOML file, so the result does not depend on their order: ``panels.k3`` with
    ``panels.count`` gives the per-panel stiffness 2 k3 / count for the new count, and
    ``panels.stiffness`` with ``panels.k3`` is rejected as in a file.
    """
    data: dict[str, dict[str, Any]] = {}
    for key, value in overrides:
        table, dot, name = key.partition(".")
        if not dot or not name or "." in name:
            raise ParamError(f"override key '{key}': expected TABLE.KEY, e.g. panels.slack")
        data.setdefault(table, {})[name] = value
    return from_mapping(data, base=params) if data else params


def to_toml(params: Params) -> str:
    """The parameters as TOML in the layout that :func:`load` reads back.

    Parameters
    ----------
    params : Params
        The parameters to write; the ``[planar]`` table only for a planar screen.

    Returns
    -------
    str
        ``[screen]``, ``[panels]``, ``[exciter]`` (and ``[planar]``) tables in SI units, every key
        given, with a newline at the end.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> text = vf.to_toml(vf.Params.preset("paper"))
    >>> text.splitlines()[0]
    '[screen]  # SI units (Table 2 of the paper)'
    """

    def fmt(value) -> str:
        if isinstance(value, str):
            return f'"{value}"'
        return str(value) if isinstance(value, int) else repr(float(value))

    paper = params == PRESETS["paper"]
    lines = ["[screen]  # SI units" + (" (Table 2 of the paper)" if paper else "")]
    for f in fields(ScreenParams):
        lines.append(f"{f.name} = {fmt(getattr(params.screen, f.name))}")
    lines.append("")
    lines.append(f"[panels]  # global stiffness k3 = count/2 x stiffness = {params.panels.k3:g} N/m")
    for f in fields(PanelParams):
        lines.append(f"{f.name} = {fmt(getattr(params.panels, f.name))}")
    lines.append("")
    lines.append("[exciter]  # the motor of the rotor-driven runs (vffs runup, vffs rundown)")
    for f in fields(ExciterParams):
        lines.append(f"{f.name} = {fmt(getattr(params.exciter, f.name))}")
    if params.load != LoadParams():
        lines.append("")
        lines.append("[load]  # the material on the deck as an added mass [kg] and damping [N s/m] (vffs bed)")
        for f in fields(LoadParams):
            lines.append(f"{f.name} = {fmt(getattr(params.load, f.name))}")
    if params.bed != BedParams():
        lines.append("")
        lines.append("[bed]  # the particle bed's feed [kg/s] and contact (vffs bed)")
        for f in fields(BedParams):
            lines.append(f"{f.name} = {fmt(getattr(params.bed, f.name))}")
    if params.planar is not None:
        lines.append("")
        lines.append("[planar]  # the screen in its plane: positions [m] from the main frame's centre of mass, angles [rad]")
        for f in fields(PlanarParams):
            value = getattr(params.planar, f.name)
            if value is None:
                lines.append(f"# {f.name}: at the exciter's point")
                continue
            if isinstance(value, bool):
                text = "true" if value else "false"
            elif isinstance(value, tuple):
                text = "[" + ", ".join(repr(float(v)) for v in value) + "]"
            else:
                text = fmt(value)
            lines.append(f"{f.name} = {text}")
    return "\n".join(lines) + "\n"
