"""``vffs bed``: particles on a vibrating deck (:func:`vffs_mj.bed`)."""

from __future__ import annotations

import math

from ..errors import ParamError
from .options import add_out_option, add_params_options, params_from, positive, prepare_dir, report


def _number(text: str, option: str, low: float, high: float, unit: str, closed_high: bool = True) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    ok = math.isfinite(value) and low <= value and (value <= high if closed_high else value < high)
    if not ok:
        bracket = "]" if closed_high else ")"
        raise ParamError(f"{option} {text}: must be a number in [{low:g}, {high:g}{bracket} [{unit}]")
    return value


def _list(text: str, option: str, unit_scale: float, what: str) -> tuple:
    try:
        values = tuple(float(x) * unit_scale for x in text.split(","))
    except ValueError:
        raise ParamError(f"{option} {text}: must be comma-separated numbers ({what})") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise ParamError(f"{option} {text}: must be comma-separated finite numbers ({what})")
    return values


def _cmd_bed(args) -> int:
    from ..particles.result import bed

    omega = positive("--omega", "rad/s")(args.omega)
    from ..particles.result import bed_values

    params = params_from(args)  # its [bed] table gives what the options below leave out
    friction, restitution, contact_time, density = bed_values(
        params,
        friction=None if args.friction is None else _number(args.friction, "--friction", 0.0, 1000.0, ""),
        restitution=None if args.restitution is None else _number(args.restitution, "--restitution", 0.0, 1.0, "",
                                                                  closed_high=False),
        contact_time=None if args.contact_time is None else positive("--contact-time", "s")(args.contact_time),
        density=None if args.density is None else positive("--density", "kg/m^3")(args.density))
    duration = None if args.duration is None else positive("--duration", "s")(args.duration)
    if args.deck == "screen":
        return _screen(args, params, bed, omega, friction, restitution, contact_time, density, duration)
    amplitude = None if args.amplitude_mm is None else 1e-3 * positive("--amplitude-mm", "mm")(args.amplitude_mm)
    throw_angle = _number(args.throw_angle or str(math.pi / 4), "--throw-angle", 0.0, math.pi, "rad",
                          closed_high=False)
    incline = _number(args.incline or "0", "--incline", -math.pi / 2, math.pi / 2, "rad", closed_high=False)
    diameter = 1e-3 * positive("--diameter-mm", "mm")(args.diameter_mm or "10")
    try:
        particles = int(args.particles or "1")
    except ValueError:
        raise ParamError(f"--particles {args.particles}: must be a whole number in [1, 10000]") from None
    try:
        layers = int(args.layers or "1")
    except ValueError:
        raise ParamError(f"--layers {args.layers}: must be a whole number in [1, --particles]") from None
    periods = None
    if duration is None:
        try:
            periods = int(args.periods or "30")
        except ValueError:
            raise ParamError(f"--periods {args.periods}: must be a whole number") from None
    for option in ("feed_rate", "sizes_mm", "fractions", "rrd", "warmup", "timestep"):
        if getattr(args, option) is not None:
            raise ParamError(f"--{option.replace('_', '-')}: belongs to --deck screen (the bed on the screen), not to "
                             "the rigid deck")
    kw = dict(deck=args.deck, amplitude=amplitude, throw_angle=throw_angle, incline=incline, particles=particles,
              diameter=diameter, friction=friction, restitution=restitution, contact_time=contact_time,
              periods=periods, duration=duration, engine=args.engine, layers=layers, density=density)
    # every value checked before the folder is made
    from ..particles.result import run_periods
    from ..particles.rigid import RigidDeck

    run_periods(omega, periods, duration)
    if amplitude is None:
        raise ParamError("--deck rigid needs --amplitude-mm A: the deck's amplitude along the throw line [mm]")
    RigidDeck(amplitude=amplitude, omega=omega, throw_angle=throw_angle, incline=incline, particles=particles,
              diameter=diameter, friction=friction, restitution=restitution, contact_time=contact_time,
              layers=layers, density=density)
    out = prepare_dir(args.out)
    result = bed(None, omega, progress=not args.quiet, **kw)
    report(result, result.write(out), args.quiet)
    return 0


def _screen(args, params, bed, omega, friction, restitution, contact_time, density, duration) -> int:
    """``vffs bed --deck screen``: the bed on the planar screen (:mod:`vffs_mj.particles.screen`)."""
    from ..errors import Interrupted
    from .options import keep_interrupted, prepare_file

    if args.engine != "mujoco":
        raise ParamError(f"--engine {args.engine}: the bed on the screen is the project's own (mujoco); --engine yade "
                         "runs --deck rigid (analysis/bed_screen_yade.py prescribes the screen's motion to Yade)")
    for option in ("amplitude_mm", "throw_angle", "incline", "particles", "layers", "diameter_mm"):
        if getattr(args, option) is not None:
            raise ParamError(f"--{option.replace('_', '-')}: belongs to --deck rigid (the screen's deck moves as the "
                             "screen does; its particles are --sizes-mm, --fractions and --feed-rate)")
    feed = None if args.feed_rate is None else _number(args.feed_rate, "--feed-rate", 0.0, 360.0, "t/h") / 3.6
    sizes, fractions, warmup, timestep, seed = _run_options(args, "seed")
    periods = None
    if duration is None and args.periods is not None:
        try:
            periods = int(args.periods)
        except ValueError:
            raise ParamError(f"--periods {args.periods}: must be a whole number") from None
    kw = dict(deck="screen", feed_rate=feed, sizes=sizes, fractions=fractions, friction=friction,
              restitution=restitution, contact_time=contact_time, density=density, start=args.start, seed=seed,
              duration=duration, periods=periods, warmup=warmup, timestep=timestep, empty=not args.no_empty)
    # the bed's values, the fit of its sizes and the time step, checked before any folder is made
    _check_screen(params, omega, kw)
    if args.rrd:
        prepare_file(args.rrd, "--rrd")
    out = prepare_dir(args.out)
    try:
        result = bed(params, omega, progress=not args.quiet, **kw)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda r: f"the bed's run up to t = {r.run.time[-1]:.2f} s"
                                f"{', no recording' if args.rrd else ''}")
    written = result.write(out)
    if args.rrd:
        from ..output.bed import log_bed

        written.append(log_bed(result, args.rrd))
    report(result, written, args.quiet)
    return 0


def _check_screen(params, omega, kw) -> None:
    """Every value of a screen's bed refused in one line before the folder is made
    (:func:`vffs_mj.particles.result.screen_case`)."""
    from ..particles.result import screen_case

    if params.planar is None:
        raise ParamError("--deck screen needs the planar screen (--preset paper-planar or a [planar] table): the bed "
                         "rides its deck and panels in the screen's plane")
    screen_case(params, omega, **{k: kw[k] for k in ("feed_rate", "sizes", "fractions", "density", "friction",
                                                    "restitution", "contact_time", "start", "seed", "duration",
                                                    "periods", "timestep")})


def _run_options(args, seed_option: str) -> tuple:
    """(sizes [m], fractions, warmup [s], timestep [s], seed) of a screen bed's options, each None
    where not given (the seed 1); the seed from ``--seed`` or ``--bed-seed`` (``seed_option``)."""
    sizes = None if args.sizes_mm is None else _list(args.sizes_mm, "--sizes-mm", 1e-3, "diameters in mm")
    fractions = None if args.fractions is None else _list(args.fractions, "--fractions", 1.0, "mass fractions")
    if sizes is not None and fractions is None and len(sizes) > 1:
        raise ParamError(f"--sizes-mm {args.sizes_mm}: several sizes need --fractions, their mass fractions")
    if fractions is not None and sizes is None:
        raise ParamError(f"--fractions {args.fractions}: needs --sizes-mm, the sizes they are the fractions of")
    warmup = None if args.warmup is None else _number(args.warmup, "--warmup", 0.0, 600.0, "s")
    timestep = None if args.timestep is None else positive("--timestep", "s")(args.timestep)
    text = getattr(args, seed_option)
    try:
        seed = int(text or "1")
    except ValueError:
        raise ParamError(f"--{seed_option.replace('_', '-')} {text}: must be a whole number") from None
    return sizes, fractions, warmup, timestep, seed


BED_RUN_OPTIONS = ("duration", "warmup", "sizes_mm", "fractions", "start", "bed_seed", "timestep", "no_empty")
"""The options of :func:`add_bed_runs_options` (argparse's names)."""


def add_bed_runs_options(p) -> None:
    """The options of each bed run of a study (``vffs map --bed``, ``vffs robust --bed``):
    :class:`vffs_mj.sizing.bed_studies.BedRuns`."""
    g = p.add_argument_group("each bed run (--bed)")
    g.add_argument("--duration", metavar="S", help="each run's length after the warm-up [s] (default 2)")
    g.add_argument("--warmup", metavar="S",
                   help="the empty screen's march before each bed [s] (default: the frames' settling time, 1.6 s)")
    g.add_argument("--sizes-mm", metavar="D1,D2,..", help="the size classes' diameters [mm] (default 2.5,8)")
    g.add_argument("--fractions", metavar="F1,F2,..", help="their mass fractions, summing to 1 (default 0.2,0.8)")
    g.add_argument("--start", choices=("full", "empty"), help="the deck covered at the start (full, the default) or "
                   "empty")
    g.add_argument("--bed-seed", metavar="N", help="every run's random stream of sizes, feed and passage (default 1)")
    g.add_argument("--timestep", metavar="S", help="the time step [s] (default: each run's largest stable one)")
    g.add_argument("--no-empty", action="store_true", help="no empty screen beside each run (no *_empty_* columns)")


def bed_runs_from(args, bed: bool):
    """The :class:`~vffs_mj.sizing.bed_studies.BedRuns` of the options of :func:`add_bed_runs_options`
    (None without ``bed``, where each of them is refused in one line)."""
    from ..sizing.bed_studies import BedRuns

    if not bed:
        for option in BED_RUN_OPTIONS:
            if getattr(args, option) not in (None, False):
                raise ParamError(f"--{option.replace('_', '-')}: belongs to --bed (the bed on the screen, a bed.* key)")
        return None
    duration = 2.0 if args.duration is None else _number(args.duration, "--duration", 1e-3, 600.0, "s")
    sizes, fractions, warmup, timestep, seed = _run_options(args, "bed_seed")
    return BedRuns(duration=duration, warmup=warmup, sizes=sizes, fractions=fractions, start=args.start or "full",
                   seed=seed, timestep=timestep, empty=not args.no_empty)


def register(sub) -> None:
    """Add ``bed`` to the ``vffs`` sub-commands."""
    p = sub.add_parser(
        "bed",
        help="particles on a vibrating deck against the throw theory: DIR/bed.csv, DIR/bed_summary.csv, DIR/bed.png",
        description="Particles (spheres in the deck's plane, not rotating) on a deck vibrating harmonically along "
        "a line at the throw angle, in MuJoCo, with Coulomb friction and a restitution at the contact: their mean "
        "transport velocity along the deck (positive towards the discharge), the fraction of time in flight and "
        "the force on the deck, beside the throw theory's for a plastic, non-sliding landing (the throw index Kv, "
        "the lift-off phase asin(1/Kv)), with --deck rigid. With --deck screen (the default) the bed rides the planar "
        "screen's own deck (--preset paper-planar): its flexible panels and beams, two-way coupled, fed at the feed "
        "end at --feed-rate, discharged at the other, its fines passing the panels' slots (Gaudin's probability per "
        "contact); the frames with and without the bed, the load as an added mass and damping. Writes "
        "DIR/bed.csv, DIR/bed_summary.csv, DIR/bed.png (and DIR/bed_along.csv on the screen).",
    )
    add_params_options(p)
    p.add_argument("--deck", choices=("rigid", "screen"), default="screen",
                   help="screen (the default): the planar screen's own deck and flexible panels; rigid: a deck of the "
                        "prescribed motion below")
    p.add_argument("--engine", choices=("mujoco", "yade"), default="mujoco",
                   help="mujoco (default): the project's bed; yade: the same case in the Yade DEM code (Debian's "
                        "yade, run as its own process; Hertz-Mindlin contacts), the reference")
    p.add_argument("--omega", required=True, metavar="W", help="the deck's frequency [rad/s]")
    p.add_argument("--amplitude-mm", metavar="A", help="the rigid deck's amplitude along the throw line [mm]")
    p.add_argument("--throw-angle", metavar="RAD",
                   help="the throw line's angle to the deck [rad] (default pi/4)")
    p.add_argument("--incline", metavar="RAD",
                   help="the deck's angle to the horizontal, falling towards the discharge end [rad] (default 0)")
    p.add_argument("--particles", metavar="N", help="how many particles on the rigid deck (default 1)")
    p.add_argument("--layers", metavar="L",
                   help="the particles start in L hexagonally packed layers (default 1: a row along the deck)")
    p.add_argument("--diameter-mm", metavar="D", help="each sphere's diameter on the rigid deck [mm] (default 10)")
    p.add_argument("--friction", metavar="MU",
                   help="Coulomb's coefficient at the contacts (default bed.friction, 0.5; 100: no sliding)")
    p.add_argument("--restitution", metavar="E",
                   help="the normal coefficient of restitution in [0, 1) (default bed.restitution, 0.3; 0: a plastic "
                        "landing)")
    p.add_argument("--contact-time", metavar="S",
                   help="the contact spring's time constant [s] (default bed.contact_time, 1e-4; rigid deck: the time step is a tenth of it; "
                        "screen: the largest stable step)")
    p.add_argument("--density", metavar="RHO",
                   help="the particles' density [kg/m^3] (default bed.density, 2700)")
    p.add_argument("--periods", metavar="N", help="how many periods (rigid: default 30; 10 settle)")
    p.add_argument("--duration", metavar="S",
                   help="how long [s], rounded up to whole periods (instead of --periods; screen: default 2)")
    g = p.add_argument_group("the bed on the screen (--deck screen)")
    g.add_argument("--feed-rate", metavar="T_H",
                   help="the feed over the panel's width [t/h] (default bed.feed_rate, 5 t/h: about 2.3 t/h per "
                        "square metre of paper-planar's deck)")
    g.add_argument("--sizes-mm", metavar="D1,D2,..", help="the size classes' diameters [mm] (default 2.5,8)")
    g.add_argument("--fractions", metavar="F1,F2,..", help="their mass fractions, summing to 1 (default 0.2,0.8)")
    g.add_argument("--start", choices=("full", "empty"), default="full",
                   help="full (default): the deck starts covered with the bed the feed rate gives at 0.3 m/s; empty")
    g.add_argument("--warmup", metavar="S",
                   help="the empty screen's march before the bed [s] (default: the frames' settling time, 1.6 s)")
    g.add_argument("--timestep", metavar="S", help="the time step [s] (default: the largest stable one)")
    g.add_argument("--seed", default="1", metavar="N", help="the random stream of sizes, feed and passage (default 1)")
    g.add_argument("--no-empty", action="store_true", help="do not march the empty screen beside it (faster; no "
                   "*_empty_* columns)")
    g.add_argument("--rrd", metavar="FILE", help="also write a rerun recording: the particles by size, the panels")
    add_out_option(p, "bed")
    p.add_argument("--quiet", action="store_true", help="no summary, no progress bar")
    p.set_defaults(func=_cmd_bed)
