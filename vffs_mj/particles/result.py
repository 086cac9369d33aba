"""The bed's result: a run of particles on a vibrating deck, with the throw theory beside it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParamError, SimulationError
from ..protocol import Result
from .rigid import RigidDeck, merged, run_rigid
from .throw import ONE_PERIOD_KV, march, throw

__all__ = ["BedResult", "BED_COLUMNS", "SUMMARY_COLUMNS", "bed", "DECKS", "ENGINES", "SETTLE_PERIODS", "run_periods"]

DECKS = ("rigid", "screen")
"""``vffs bed --deck``: a rigid deck with a prescribed harmonic motion, or the screen's own deck
(the planar screen's frames and flexible panels, two-way coupled: :mod:`vffs_mj.particles.screen`)."""

CHATTER = 0.02
"""Breaks in a contact shorter than this fraction of a period are chatter, not flights (a real
flight lasts 38 % of the period at Kv = 1.2 and longer above)."""

SETTLE_PERIODS = 10
"""Periods left out of the means: the particles' start from rest on the deck."""

ENGINES = ("mujoco", "yade")
"""``vffs bed --engine``: the project's bed in MuJoCo, or the same case in Yade (the reference)."""

BED_COLUMNS = ("time_s", "deck_along_mm", "deck_normal_mm", "mean_along_mm", "mean_height_mm", "in_contact",
               "deck_force_along_N", "deck_force_normal_N")
"""``bed.csv``: the deck's displacement, the particles' mean displacement along the deck from where
they started, their mean height above the deck's surface (their lowest points; 0 resting on it),
the fraction of particles touching something, and the particles' force on the deck."""

SUMMARY_COLUMNS = ("deck", "omega_rad_s", "amplitude_mm", "throw_angle_rad", "incline_rad", "particles",
                   "diameter_mm", "friction", "restitution", "contact_time_s", "duration_s", "throw_index",
                   "liftoff_phase_rad", "transport_velocity_m_s", "flight_fraction", "theory_transport_velocity_m_s",
                   "theory_flight_fraction", "mean_deck_force_normal_N", "bed_weight_normal_N", "engine",
                   "mean_height_mm", "deck_force_normal_h1_N", "theory_mean_height_mm")
"""``bed_summary.csv``, one row: the case, Kv and the lift-off phase of the throw theory, the bed's
mean transport velocity along the deck (positive towards the discharge) and fraction of time in
flight over whole periods after :data:`SETTLE_PERIODS`, the throw theory's for a plastic,
non-sliding landing (:func:`vffs_mj.particles.throw.throw`, or :func:`~vffs_mj.particles.throw.march` past
Kv = 3.297), the mean normal force on the deck against the bed's weight normal to it, and the
engine (``mujoco``, or ``yade`` for the reference of :mod:`vffs_mj.particles.yade`), the particles'
mean height above the deck's surface (their lowest points) and the amplitude of the deck's normal
reaction at the drive's frequency (its first harmonic: what the bed passes to the screen), and the
throw theory's mean height (NaN past Kv = 3.297)."""


@dataclass(frozen=True, eq=False)
class BedResult(Result):
    """Particles on a vibrating deck (:func:`bed`).

    A result of the protocol of :mod:`vffs_mj.protocol`: ``bed.csv`` (:data:`BED_COLUMNS`), the
    one-row ``bed_summary.csv`` (:data:`SUMMARY_COLUMNS`) and ``bed.png``.

    Parameters
    ----------
    deck : RigidDeck
        The case (:class:`~vffs_mj.particles.rigid.RigidDeck`).
    time : ndarray (n,)
        The samples' times [s].
    deck_xz : ndarray (n, 2)
        The deck's displacement along and normal to itself [m].
    xz : ndarray (n, particles, 2)
        Each particle's displacement along the deck from where it started, and its lowest point's
        height above the deck's rest surface [m].
    contact : ndarray (n, particles) of bool
        Whether each particle touches something (before chatter is merged, :attr:`touching`).
    deck_force : ndarray (n, 2)
        The particles' force on the deck, along and normal [N].
    theory : ThrowTheory
        The throw theory of the case (:func:`~vffs_mj.particles.throw.throw` or ``march``).
    window : (int, int)
        The samples the means are taken over: whole periods after :data:`SETTLE_PERIODS`.
    engine : str
        ``mujoco`` or ``yade``.
    """

    deck: RigidDeck
    time: np.ndarray
    deck_xz: np.ndarray
    xz: np.ndarray
    contact: np.ndarray
    deck_force: np.ndarray
    theory: object
    window: tuple = field(default=(0, 0))
    engine: str = "mujoco"

    CSV_NAME = "bed.csv"
    PNG_NAME = "bed.png"
    SUMMARY_NAME = "bed_summary.csv"

    @property
    def transport_velocity(self) -> float:
        """The particles' mean speed along the deck over the window [m/s]."""
        i, j = self.window
        return float(np.mean(self.xz[j, :, 0] - self.xz[i, :, 0]) / (self.time[j] - self.time[i]))

    @property
    def touching(self) -> np.ndarray:
        """(n, particles): each particle touching the deck or another, breaks shorter than
        :data:`CHATTER` of a period merged (:func:`~vffs_mj.particles.rigid.merged`)."""
        T = 2 * math.pi / self.deck.omega
        dt = float(self.time[1] - self.time[0]) if len(self.time) > 1 else T
        return merged(self.contact, max(1, int(CHATTER * T / dt)))

    @property
    def flight_fraction(self) -> float:
        """The fraction of the window's time the particles touch nothing [-]."""
        i, j = self.window
        return float(1.0 - np.mean(self.touching[i:j]))

    def force_harmonic(self, k: int = 1) -> float:
        """The amplitude of the deck's normal reaction at k w over the window [N]: twice the modulus of
        the mean of F exp(-i k w t) over the window's samples (evenly spaced)."""
        i, j = self.window
        t, f = self.time[i:j], self.deck_force[i:j, 1]
        return float(2.0 * abs(np.mean(f * np.exp(-1j * k * self.deck.omega * t))))

    def table_columns(self):
        """The columns of ``bed.csv`` (:data:`BED_COLUMNS`)."""
        return BED_COLUMNS

    def table_rows(self):
        """``bed.csv``: one row per sample."""
        along = 1e3 * np.mean(self.xz[:, :, 0], axis=1)
        height = 1e3 * (np.mean(self.xz[:, :, 1], axis=1) - self.deck_xz[:, 1])
        contact = np.mean(self.touching, axis=1)
        return [{"time_s": float(t), "deck_along_mm": 1e3 * float(d[0]), "deck_normal_mm": 1e3 * float(d[1]),
                 "mean_along_mm": float(a), "mean_height_mm": float(h), "in_contact": float(c),
                 "deck_force_along_N": float(f[0]), "deck_force_normal_N": float(f[1])}
                for t, d, a, h, c, f in zip(self.time, self.deck_xz, along, height, contact, self.deck_force)]

    def summary_row(self) -> dict:
        """The one row of ``bed_summary.csv`` (:data:`SUMMARY_COLUMNS`)."""
        d, th = self.deck, self.theory
        i, j = self.window
        from .throw import G

        return {"deck": "rigid", "omega_rad_s": d.omega, "amplitude_mm": 1e3 * d.amplitude,
                "throw_angle_rad": d.throw_angle, "incline_rad": d.incline, "particles": d.particles,
                "diameter_mm": 1e3 * d.diameter, "friction": d.friction, "restitution": d.restitution,
                "contact_time_s": d.contact_time, "duration_s": float(self.time[-1]),
                "throw_index": th.throw_index, "liftoff_phase_rad": th.liftoff_phase,
                "transport_velocity_m_s": self.transport_velocity, "flight_fraction": self.flight_fraction,
                "theory_transport_velocity_m_s": th.transport_velocity, "theory_flight_fraction": th.flight_fraction,
                "mean_deck_force_normal_N": -float(np.mean(self.deck_force[i:j, 1])),
                "bed_weight_normal_N": d.particles * d.mass * G * math.cos(d.incline), "engine": self.engine,
                "mean_height_mm": 1e3 * float(np.mean(self.xz[i:j, :, 1] - self.deck_xz[i:j, None, 1])),
                "deck_force_normal_h1_N": self.force_harmonic(1), "theory_mean_height_mm": 1e3 * th.mean_height}

    def other_files(self, out):
        """``bed_summary.csv`` beside ``bed.csv``."""
        from ..files import write_table

        return [write_table(out / self.SUMMARY_NAME, SUMMARY_COLUMNS, [self.summary_row()])]

    def summary(self) -> str:
        """The transport and the flight fraction against the throw theory's."""
        s = self.summary_row()
        return (f"{self.deck.particles} particle(s) on a rigid deck ({self.engine}) at {self.deck.omega:g} rad/s, Kv = "
                f"{s['throw_index']:.3f}: transport {s['transport_velocity_m_s']:.4f} m/s (throw theory "
                f"{s['theory_transport_velocity_m_s']:.4f} m/s), in flight {s['flight_fraction']:.3f} of the time "
                f"(theory {s['theory_flight_fraction']:.3f})\n")

    def __repr__(self) -> str:
        return (f"<BedResult {self.deck.particles} particle(s), rigid deck, {self.engine}, w = {self.deck.omega:g} rad/s, "
                f"{len(self.time)} samples over {self.time[-1]:.3g} s>")

    def plot(self, ax=None):
        """The particles' mean displacement along the deck with the theory's slope, and their height."""
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True, layout="constrained")
        else:
            fig = np.atleast_1d(ax)[0].figure
        a, b = np.atleast_1d(ax)[:2]
        rows = self.table_rows()
        t = self.time
        along = np.array([r["mean_along_mm"] for r in rows])
        height = np.array([r["mean_height_mm"] for r in rows])
        a.plot(t, along, lw=0.9, label="particles' mean displacement along the deck")
        i = self.window[0]
        a.plot(t, along[i] + 1e3 * self.theory.transport_velocity * (t - t[i]), "--", color="k", lw=0.9,
               label=f"throw theory: {self.theory.transport_velocity:.3f} m/s")
        a.set_ylabel("along the deck [mm]")
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
        b.plot(t, height, lw=0.7, color="C1", label="height above the deck's surface")
        b.set_ylabel("height [mm]")
        b.set_xlabel("time [s]")
        b.grid(alpha=0.3)
        b.legend(fontsize=8)
        a.set_title(f"rigid deck ({self.engine}), Kv = {self.theory.throw_index:.2f}, friction {self.deck.friction:g}, "
                    f"restitution {self.deck.restitution:g}", fontsize=10)
        return fig


def bed_values(params, **given) -> tuple:
    """The values of ``given`` (names of :class:`~vffs_mj.params.BedParams`), each one that is None
    taken from ``params.bed`` (the defaults where ``params`` is not a Params), in the order given."""
    from ..params import BedParams, Params

    table = params.bed if isinstance(params, Params) else BedParams()
    return tuple(getattr(table, name) if value is None else value for name, value in given.items())


def run_periods(omega: float, periods=None, duration=None) -> int:
    """The whole periods of a run: ``periods``, or ``duration`` [s] rounded up, or 30.

    Raises
    ------
    ParamError
        For fewer than :data:`SETTLE_PERIODS` + 2.
    """
    T = 2 * math.pi / omega
    if periods is None:
        periods = 30 if duration is None else int(math.ceil(duration / T - 1e-9))
    if isinstance(periods, bool) or not isinstance(periods, int) or periods < SETTLE_PERIODS + 2:
        raise ParamError(f"periods = {periods!r}: the run needs at least {SETTLE_PERIODS + 2} periods "
                         f"({(SETTLE_PERIODS + 2) * T:.3g} s at {omega:g} rad/s): {SETTLE_PERIODS} to settle, "
                         "2 to average", "periods")
    return periods


def bed(params=None, omega: float = 100.0, *, deck: str = "rigid", amplitude: float | None = None,
        throw_angle: float = math.pi / 4, incline: float = 0.0, particles: int = 1, diameter: float = 0.01,
        density: float | None = None, friction: float | None = None, restitution: float | None = None,
        contact_time: float | None = None,
        periods: int | None = None, duration: float | None = None, progress: bool = False,
        engine: str = "mujoco", layers: int = 1, feed_rate: float | None = None, sizes=None, fractions=None,
        start: str = "full", seed: int = 1, warmup: float | None = None, timestep: float | None = None,
        empty: bool = True):
    """Particles on a vibrating deck: a rigid deck of a prescribed motion, or the screen's own deck.

    Parameters
    ----------
    params : Params
        The screen (``deck="screen"``: a planar screen, e.g. ``Params.preset("paper-planar")``; its
        panels are taken flexible); not read by the rigid deck.
    omega : float
        w [rad/s].
    deck : {"rigid", "screen"}
        :data:`DECKS`.
    amplitude : float
        The rigid deck's amplitude along the throw line [m] (required for ``deck="rigid"``).
    throw_angle, incline : float
        The rigid deck's throw line's angle to the deck and the deck's to the horizontal (falling
        towards the discharge end) [rad].
    particles, diameter, layers
        The rigid deck's particles (:class:`~vffs_mj.particles.rigid.RigidDeck`).
    density, friction, restitution, contact_time : float, optional
        The particles' and the contact's, on either deck; by default those of ``params.bed``
        (:class:`~vffs_mj.params.BedParams`: friction 0.5 and restitution 0.3, the middle of the
        ranges the issue names for a mineral on polyurethane, docs/guide/bed.md).
    periods, duration : optional
        How long: whole periods, or seconds (rounded up to whole periods); default 30 periods on the
        rigid deck, 2 s on the screen.
    progress : bool
        A progress bar on stderr (MuJoCo).
    engine : {"mujoco", "yade"}
        :data:`ENGINES`: the project's MuJoCo bed, or the same case in Yade (the rigid deck only;
        :mod:`vffs_mj.particles.yade`; Hertz-Mindlin contacts, ``contact_time`` not read).
    feed_rate : float, optional
        The screen's feed over the panel's width [kg/s]; by default ``params.bed.feed_rate``
        (:data:`~vffs_mj.particles.screen.DEFAULT_FEED_T_H` t/h).
    sizes, fractions : sequence of float, optional
        The screen's size classes [m] and their mass fractions (default 2.5 and 8 mm, 20 / 80 %).
    start : {"full", "empty"}
        The screen's deck covered at the start, or empty (:mod:`vffs_mj.particles.screen`).
    seed : int
        The screen's random stream (sizes, feed places, passage draws).
    warmup : float, optional
        The empty screen's march before the bed [s]; default the frames' settling time
        (:func:`~vffs_mj.mj.flexible.settling_time`, 1.6 s on ``paper-planar``).
    timestep : float, optional
        The screen's time step [s], at most :func:`~vffs_mj.particles.screen.bed_timestep` (default).
    empty : bool
        Also march the empty screen over the same time, for the frames without the bed.

    Raises
    ------
    ParamError
        For a missing or bad amplitude, a value out of range, an unknown engine, a run shorter than
        :data:`SETTLE_PERIODS` + 2 periods (rigid), a screen that is not planar, a particle larger
        than the gap between the beams, a negative feed rate, a time step too large for the contact.
    SimulationError
        Where Yade is missing or fails (``engine="yade"``), or the run diverges.
    Interrupted
        On Ctrl-C during the screen's run, with the result of the part that ran (None if less than
        a period was measured).

    Returns
    -------
    BedResult or ScreenBedResult
    """
    from ..progress import Progress

    if engine not in ENGINES:
        raise ParamError(f"engine = {engine!r}: allowed: {', '.join(ENGINES)}", "engine")
    density, friction, restitution, contact_time, feed_rate = bed_values(
        params, density=density, friction=friction, restitution=restitution, contact_time=contact_time,
        feed_rate=feed_rate)
    if deck not in DECKS:
        raise ParamError(f"deck = {deck!r}: allowed: {', '.join(DECKS)}", "deck")
    if deck == "screen":
        return _screen_bed(params, omega, engine=engine, feed_rate=feed_rate, sizes=sizes, fractions=fractions,
                           density=density, friction=friction, restitution=restitution, contact_time=contact_time,
                           start=start, seed=seed, duration=duration, periods=periods, warmup=warmup,
                           timestep=timestep, empty=empty, progress=progress)
    if amplitude is None:
        raise ParamError("amplitude = None: the rigid deck needs its amplitude along the throw line, a number > 0 "
                         "[m]", "amplitude")
    d = RigidDeck(amplitude=amplitude, omega=omega, throw_angle=throw_angle, incline=incline, particles=particles,
                  diameter=diameter, density=density, friction=friction, restitution=restitution,
                  contact_time=contact_time, layers=layers)
    T = 2 * math.pi / omega
    periods = run_periods(omega, periods, duration)
    bar = Progress(100, "bed", enabled=progress)
    tick = _percent(bar)
    try:
        if engine == "yade":
            from .yade import run_yade

            t, deck_xz, xz, contact, force = run_yade(d, periods)
        else:
            t, deck_xz, xz, contact, force = run_rigid(d, periods, progress=tick)
    finally:
        bar.close()
    kv = d.amplitude * omega ** 2 * math.sin(throw_angle) / (9.80665 * math.cos(incline))
    theory = throw(amplitude, omega, throw_angle, incline) if kv < ONE_PERIOD_KV else march(
        amplitude, omega, throw_angle, incline)
    i = int(np.searchsorted(t, SETTLE_PERIODS * T))
    whole = int((t[-1] - t[i]) / T + 1e-9)
    j = min(len(t) - 1, int(np.searchsorted(t, t[i] + whole * T - 0.5 * (t[1] - t[0]))))
    if whole < 1 or j <= i:
        raise SimulationError("the bed's run is too short to average over a whole period")
    return BedResult(deck=d, time=t, deck_xz=deck_xz, xz=xz, contact=contact, deck_force=force, theory=theory,
                     window=(i, j), engine=engine)


SCREEN_DURATION = 2.0
"""The screen's bed runs this long by default [s]."""


def screen_bed_settle(periods: int) -> int:
    """Periods of a screen's bed left out of the means: :data:`SETTLE_PERIODS`, or half a shorter run."""
    return min(SETTLE_PERIODS, periods // 2)


def screen_case(params, omega, *, feed_rate=None, sizes=None, fractions=None, density=None, friction=None,
                restitution=None, contact_time=None, start="full", seed=1, duration=None, periods=None,
                timestep=None):
    """Check a screen bed's case without building it: its :class:`~vffs_mj.particles.screen.ScreenBed`
    and its duration [s] (the arguments of :func:`bed`, ``deck="screen"``).

    Raises
    ------
    ParamError
        For a screen that is not planar, a value out of range, a particle larger than the gap between
        the beams, a run of fewer than two periods, a time step too large for the contact.
    """
    from ..params import Params
    from .screen import ScreenBed, _check_fits, check_timestep

    if not isinstance(params, Params) or params.planar is None:
        raise ParamError(f"params = {params!r}: deck = 'screen' needs a planar screen's Params, e.g. "
                         "Params.preset('paper-planar')" if not isinstance(params, Params) else
                         "deck = 'screen' needs the planar screen (a [planar] table, e.g. "
                         "Params.preset('paper-planar')): the bed rides its deck and panels in the screen's plane",
                         "params")
    if not (isinstance(omega, (int, float)) and math.isfinite(omega) and 0.0 < omega <= 2000.0):
        raise ParamError(f"omega = {omega!r}: must be in (0, 2000] rad/s", "omega")
    density, friction, restitution, contact_time, feed_rate = bed_values(
        params, density=density, friction=friction, restitution=restitution, contact_time=contact_time,
        feed_rate=feed_rate)
    kw = {} if sizes is None else {"sizes": tuple(float(x) for x in sizes)}
    if fractions is not None:
        kw["fractions"] = tuple(float(x) for x in fractions)
    elif sizes is not None and len(kw["sizes"]) == 1:
        kw["fractions"] = (1.0,)
    bed = ScreenBed(feed_rate=feed_rate, density=density,
                    friction=friction, restitution=restitution, contact_time=contact_time, start=start, seed=seed,
                    **kw)
    T = 2 * math.pi / omega
    if periods is not None:
        duration = periods * T
    duration = SCREEN_DURATION if duration is None else duration
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and 2 * T <= duration <= 600.0):
        raise ParamError(f"duration = {duration!r}: must be in [{2 * T:.3g}, 600] s (at least two periods at "
                         f"{omega:g} rad/s)", "duration")
    _check_fits(bed, params)
    check_timestep(params, bed, timestep)
    return bed, duration


def _percent(bar):
    """A ``progress(done, total)`` callback that advances ``bar`` (of 100) to the percentage done."""
    seen = [0]

    def tick(done, total):
        k = int(100 * done / total)
        while seen[0] < k:
            bar.advance()
            seen[0] += 1

    return tick


def _screen_bed(params, omega, *, engine, feed_rate, sizes, fractions, density, friction, restitution, contact_time,
                start, seed, duration, periods, warmup, timestep, empty, progress):
    """``bed(deck="screen")``: build, check, run and wrap (:mod:`vffs_mj.particles.screen`)."""
    import threading

    from ..errors import Interrupted
    from ..interrupts import sigint_sets
    from ..mj.flexible import settling_time
    from ..mj.warning_capture import mujoco_warnings_captured
    from ..progress import Progress
    from .screen import build_screen_bed, run_screen_bed
    from .screen_result import ScreenBedResult

    if engine != "mujoco":
        raise ParamError(f"engine = {engine!r} with deck = 'screen': the bed on the screen is the project's own "
                         "(mujoco); Yade runs the rigid deck of a prescribed motion (analysis/bed_screen_yade.py "
                         "prescribes the screen's)", "engine")
    bed, duration = screen_case(params, omega, feed_rate=feed_rate, sizes=sizes, fractions=fractions,
                                density=density, friction=friction, restitution=restitution,
                                contact_time=contact_time, start=start, seed=seed, duration=duration,
                                periods=periods, timestep=timestep)
    sb = build_screen_bed(params, bed, omega, duration)
    if warmup is None:
        warmup = settling_time(sb.flexible.screen, 2e-3)
    if not (isinstance(warmup, (int, float)) and math.isfinite(warmup) and 0.0 <= warmup <= 600.0):
        raise ParamError(f"warmup = {warmup!r}: must be in [0, 600] s", "warmup")
    bar = Progress(100, "bed on the screen", enabled=progress)
    tick = _percent(bar)
    stop = threading.Event()
    try:
        with mujoco_warnings_captured(), sigint_sets(stop):
            run, quiet = run_screen_bed(sb, omega, duration, warmup=warmup, progress=tick, stop=stop,
                                        timestep=timestep, empty=empty)
    finally:
        bar.close()
    steps = run.steps_per_period
    whole = len(run.frames) // steps
    settle = screen_bed_settle(whole)
    result = None
    if whole - settle >= 1:
        result = ScreenBedResult(params=sb.flexible.screen.params, bed=bed, run=run, empty=quiet, warmup=float(warmup),
                                 settle=settle)
    if run.interrupted or stop.is_set():
        raise Interrupted(result)
    return result
