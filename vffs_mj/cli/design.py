"""The design commands at the operating point: ``vffs design``, ``vffs map``, ``vffs robust``."""

from __future__ import annotations

from ..errors import Interrupted
from .bed import add_bed_runs_options
from .options import (add_out_option, add_params_options, keep_interrupted, params_from, parse_frequency, parse_range,
                      parse_vary, parse_workers, prepare_dir, report)

__all__ = ["register"]


def _cmd_design(args) -> int:
    from ..panel.columns import PANEL_TARGETS
    from ..sizing.targets import design, design_model, parse_target

    params = params_from(args)
    omega = parse_frequency(args.omega)
    target, value = parse_target(args.target, (*design_model(params).columns, *PANEL_TARGETS))
    key, lo, hi = parse_range(args.vary, params, "design")
    out = prepare_dir(args.out)
    result = design(params, omega, target, value, key, lo, hi)
    written = result.write(out)
    report(result, written, args.quiet)
    return 0


MAP_CLUSTER_MIN_CELLS = 6400
"""``vffs map`` starts a local cluster (one process per core) by default from this many cells;
smaller maps run in this process. Measured with ``analysis/dask_break_even.py`` on 2 cores (the
paper's screen at 98.6 rad/s, rows of 25 cells), with the compiled period map, three runs on
2026-12-19 (a machine whose MuJoCo step takes 11.7 us): at 3200 cells the cluster took 1.05,
1.06 and 0.91 times the time in this process, at 6400 cells (the third run) 0.88 times (22.6 s
against 25.6 s); the whole 200 x 200 map of ``analysis/design_benchmark.py`` 0.71 times. On the
machine of 2026-12-17 the break-even was 1600 cells (before the period map was compiled, 200
cells). The generated table is on the benchmarks page (docs/benchmarks.md)."""

ROBUST_CLUSTER_MIN_SAMPLES = 256
"""``vffs robust`` starts a local cluster by default from this many samples. Measured as above:
at 256 samples the cluster took 0.98, 0.81 and 1.15 times the time in this process in the three
runs of 2026-12-19, at 512 samples 0.96, 0.99 and 0.94 times: 256 is the break-even within this
machine's noise (16 samples before the period map was compiled)."""


def _workers_for(args, size: int, smallest: int) -> int:
    """``--workers`` if given; else a cluster of one process per core (-1) for a job of at least
    ``smallest`` (cells or samples), this process (0) for a smaller one."""
    if args.workers is not None:
        return parse_workers(args.workers)
    return -1 if size >= smallest else 0


def _is_bed(args, texts) -> bool:
    """``--bed``, or a ``bed.*`` key among ``texts`` (KEY=...): the study of the bed on the screen."""
    return bool(args.bed) or any(str(t).partition("=")[0].strip().startswith("bed.") for t in texts)


def _cmd_bed_map(args, params, omega) -> int:
    """``vffs map --bed``: one bed run a cell (:func:`vffs_mj.sizing.bed_studies.bed_map`)."""
    from ..errors import ParamError
    from ..sizing.bed_studies import bed_map, bed_map_cases
    from ..sizing.maps import connect
    from .bed import bed_runs_from

    for option in ("target", "panel", "omega_margins"):
        if getattr(args, option):
            raise ParamError(f"--{option.replace('_', '-')}: belongs to the orbits' map, not to the bed's (--bed)")
    if len(args.vary) not in (1, 2):
        raise ParamError(f"--vary: the bed's map takes one or two, KEY=MIN:MAX:N each (got {len(args.vary)})")
    vary = []
    for text in args.vary:
        key, lo, hi, n = parse_vary(text, params, bed=True)
        if n is None:
            raise ParamError(f"--vary '{text}': a map needs N, e.g. {key}={lo:g}:{hi:g}:3")
        vary.append((key, lo, hi, n))
    runs = bed_runs_from(args, True)
    cells = 1
    for v in vary:
        cells *= v[3]
    workers = parse_workers(args.workers) if args.workers is not None else (-1 if cells >= 2 else 0)
    bed_map_cases(params, omega, vary, runs)  # every cell's bed checked before the folder is made
    out = prepare_dir(args.out)
    if args.scheduler:
        connect(args.scheduler).close()
    try:
        result = bed_map(params, omega, vary, runs, scheduler=args.scheduler, workers=workers,
                         progress=not args.quiet)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda m: f"{int(m.cells_finished.sum())} of "
                                f"{m.cells_finished.size} cells")
    report(result, result.write(out), args.quiet)
    return 0


def _cmd_map(args) -> int:
    import numpy as np

    from ..panel.columns import PANEL_TARGETS
    from ..sizing.targets import design_model, parse_target
    from ..sizing.maps import connect, design_map
    from ..errors import ParamError
    from .bed import bed_runs_from

    params = params_from(args)
    omega = parse_frequency(args.omega)
    if _is_bed(args, args.vary):
        return _cmd_bed_map(args, params, omega)
    bed_runs_from(args, False)
    if len(args.vary) != 2:
        raise ParamError(f"--vary: give exactly two, KEY=MIN:MAX:N each (got {len(args.vary)})")
    grids = []
    for text in args.vary:
        key, lo, hi, n = parse_vary(text, params)
        if n is None:
            raise ParamError(f"--vary '{text}': a map needs N, e.g. {key}={lo:g}:{hi:g}:20")
        grids.append((key, np.linspace(lo, hi, n)))
    target = parse_target(args.target, (*design_model(params).columns, *PANEL_TARGETS)) if args.target else None
    workers = _workers_for(args, len(grids[0][1]) * len(grids[1][1]), MAP_CLUSTER_MIN_CELLS)
    out = prepare_dir(args.out)
    if args.scheduler:
        connect(args.scheduler).close()  # fail at once, before any work, if it cannot be reached
    (k1, v1), (k2, v2) = grids
    try:
        result = design_map(params, omega, k1, v1, k2, v2, target=target, scheduler=args.scheduler,
                            workers=workers, progress=not args.quiet, omega_margins=args.omega_margins,
                            panel=args.panel)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda m: f"{int(m.rows_finished.sum())} of {len(m.values2)} rows "
                                "(map.nc says partial = 1)")
    written = result.write(out)
    report(result, written, args.quiet)
    return 0


def _cmd_chart(args) -> int:
    from ..errors import ParamError
    from ..exact.chart import operating_chart

    params = params_from(args)
    key, lo, hi = parse_range(args.vary, params, "chart")
    if lo > hi:
        lo, hi = hi, lo
    parts = args.omega.split(":")
    if len(parts) != 2:
        raise ParamError(f"--omega '{args.omega}': expected MIN:MAX, e.g. 60:150 [rad/s]")
    w_lo, w_hi = (parse_frequency(x) for x in parts)
    if not w_lo < w_hi:
        raise ParamError(f"--omega '{args.omega}': MIN must be below MAX")
    operating = parse_frequency(args.operating, "--operating") if args.operating else None
    target = None
    if args.target:
        from ..panel.columns import PANEL_TARGETS
        from ..screens import as_screen
        from ..sizing.forms import parse_target

        target = parse_target(args.target, (*as_screen(params).columns, *PANEL_TARGETS))
    out = prepare_dir(args.out)
    chart = operating_chart(params, key, lo, hi, (w_lo, w_hi), operating=operating, target=target)
    written = chart.write(out)
    report(chart, written, args.quiet)
    return 0


def _integer(text, name, lo, hi):
    from ..errors import ParamError

    try:
        n = int(text)
    except ValueError:
        raise ParamError(f"{name} '{text}': must be an integer") from None
    if not lo <= n <= hi:
        raise ParamError(f"{name} = {n}: must lie in [{lo}, {hi}]")
    return n


def _cmd_robust(args) -> int:
    from ..sizing.maps import connect
    from ..sizing.robustness import parse_scatter, robust
    from .bed import bed_runs_from

    params = params_from(args)
    omega = parse_frequency(args.omega)
    samples = _integer(args.samples, "--samples", 1, 1_000_000)
    seed = _integer(args.seed, "--seed", 0, 2**63 - 1)
    bed = _is_bed(args, args.scatter)
    runs = bed_runs_from(args, bed)
    scatters = [parse_scatter(t, params, bed=bed) for t in args.scatter]
    if bed:
        return _cmd_bed_robust(args, params, omega, samples, seed, scatters, runs)
    workers = _workers_for(args, samples, ROBUST_CLUSTER_MIN_SAMPLES)
    out = prepare_dir(args.out)
    if args.scheduler:
        connect(args.scheduler).close()
    try:
        result = robust(params, omega, samples, scatters, seed=seed, scheduler=args.scheduler, workers=workers,
                        progress=not args.quiet, panel=args.panel)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda r: f"{len(r.rows)} of {r.requested} samples")
    written = result.write(out)
    report(result, written, args.quiet)
    return 0


def _cmd_bed_robust(args, params, omega, samples, seed, scatters, runs) -> int:
    """``vffs robust --bed``: one bed run a sample (:func:`vffs_mj.sizing.bed_studies.bed_robust`)."""
    from ..errors import ParamError
    from ..sizing.bed_studies import bed_robust, bed_robust_cases
    from ..sizing.maps import connect

    if args.panel:
        raise ParamError("--panel: belongs to the orbits' Monte Carlo, not to the bed's (--bed: the bed's own "
                         "mid_acc_rms_g columns are in robust.csv)")
    workers = parse_workers(args.workers) if args.workers is not None else (-1 if samples >= 2 else 0)
    bed_robust_cases(params, omega, samples, scatters, runs, seed)  # every sample checked before the folder is made
    out = prepare_dir(args.out)
    if args.scheduler:
        connect(args.scheduler).close()
    try:
        result = bed_robust(params, omega, samples, scatters, runs, seed=seed, scheduler=args.scheduler,
                            workers=workers, progress=not args.quiet)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda r: f"{len(r.rows)} of {r.requested} samples")
    report(result, result.write(out), args.quiet)
    return 0


def register(sub) -> None:
    """Add ``design``, ``map`` and ``robust`` to the ``vffs`` sub-commands."""
    p = sub.add_parser(
        "design",
        help="every value of one parameter that meets a target at the operating frequency",
        description="At the operating frequency --omega, continue the exact periodic orbit in the "
        "parameter of --vary and find every value at which the --target quantity is met, with its "
        "stability, the folds in w along its branch (where the response would jump), the distance to "
        "the nearest fold in the parameter, the sensitivity and the forces. A planar screen (--preset "
        "paper-planar, a [planar] table) runs on its 12-state orbits, with the quantities at the feed end, centre and "
        "discharge end. A panel target (mid_acc_rms_g, mid_acc_p95_g: the panels' mid-span acceleration, each "
        "panel driven by its stretch on the orbit and simulated on a fixed record, 2.56 s after 1 s, 900 Hz "
        "channel) is evaluated only where the search needs it, a few minutes a design, and met within its "
        "statistic's 95 % interval (the *_ci_g columns). Writes DIR/design.csv, DIR/design_curve.csv and "
        "DIR/design.png.",
    )
    add_params_options(p)
    p.add_argument("--omega", required=True, metavar="W", help="operating frequency [rad/s]")
    p.add_argument("--target", required=True, metavar="COLUMN=VALUE",
                   help="e.g. B2_mm=15 or a3_g=12 (B1_mm, B2_mm, X3_mm, a1_g, a3_g, a2_g, F_foundation_N, "
                        "F_shear_N, F_panel_N, stretched_fraction); a planar screen: B1_mm, B2_mm or a column of its "
                        "sweep.csv, e.g. feed_main_a_g=4.5, centre_main_angle_rad=0.8, panel_force_max_N=900; on "
                        "either, the panels' mid-span acceleration: mid_acc_rms_g=30 or mid_acc_p95_g=80")
    p.add_argument("--vary", required=True, metavar="KEY=MIN:MAX",
                   help="the parameter and its bounds, e.g. panels.slack=0:0.03 (SI units)")
    add_out_option(p, "design")
    p.add_argument("--quiet", action="store_true", help="no table")
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser(
        "map",
        help="operating quantities over a grid of two parameters: DIR/map.nc, DIR/map.csv, DIR/map.png",
        description="At the operating frequency --omega, the exact orbits over a grid of two parameters: "
        "the orbit is continued in the first along each row (one dask task a row), each cell gets the "
        "number of coexisting (stable) orbits, the quantities of the stable one of largest B2 and the "
        "distance to the nearest fold in the first parameter. Rows run on --scheduler, else on a local "
        "cluster (--workers N) or in this process (--workers 0; the default below "
        f"{MAP_CLUSTER_MIN_CELLS} cells, where a cluster's start costs more than it gains). A planar screen "
        "(--preset paper-planar) maps the quantities of vffs design at the feed end, centre and discharge end.",
    )
    add_params_options(p)
    p.add_argument("--omega", required=True, metavar="W", help="operating frequency [rad/s]")
    p.add_argument("--vary", required=True, action="append", default=[], metavar="KEY=MIN:MAX:N",
                   help="give twice: the first is the map's x axis (continued), the second its rows (SI units)")
    p.add_argument("--target", metavar="COLUMN=VALUE",
                   help="draw this contour, e.g. B2_mm=15, or mid_acc_rms_g=30 (adds the panel columns, as --panel)")
    p.add_argument("--panel", action="store_true",
                   help="also the panels' mid-span acceleration of each cell (mid_acc_rms_g, mid_acc_p95_g, their "
                        "95 %% half-widths *_ci_g, mid_acc_max_g, mid_acc_panel), simulated: 5-6 s a cell and "
                        "distinct panel")
    p.add_argument("--omega-margins", action="store_true",
                   help="also fold_margin_omega_rad_s: the distance in w to the nearest fold, read off each row's "
                        "fold curves (vffs chart over 0.5-1.5 W; a few seconds a row)")
    p.add_argument("--bed", action="store_true",
                   help="the bed on the screen in each cell (vffs bed, one run a cell, a minute or two each; implied "
                        "by a bed.* key, e.g. --vary bed.feed_rate=0.5:5:4): map.csv has bed_summary.csv's "
                        "quantities; one --vary or two")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a dask scheduler, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--workers", metavar="N", help=f"processes of the local cluster; 0: in this process (default: one "
                   f"per core from {MAP_CLUSTER_MIN_CELLS} cells, where a cluster starts to pay, else 0; with --bed, "
                   "from 2 cells)")
    add_bed_runs_options(p)
    add_out_option(p, "map")
    p.add_argument("--quiet", action="store_true", help="no table, no progress bar")
    p.set_defaults(func=_cmd_map)

    p = sub.add_parser(
        "chart",
        help="the operating chart: fold and grazing curves in (w, a parameter): DIR/chart.csv, cusps.csv, chart.png",
        description="The curves in the plane of the excitation frequency w and one parameter (--vary, any --set "
        "key, SI units) where the exact periodic response folds (between the two fold curves it has two stable "
        "branches and can jump) and where its relative motion grazes the slack (the panels start to pull). The "
        "fold curves are continued from the folds of frequency curves at the range's start, middle and end, "
        "through the cusp where they meet and the bistable band closes. With --target COLUMN=VALUE (any column "
        "of the screen's sweep.csv quantities, e.g. a1_g=4.5, or a planar screen's feed_main_normal_mm=4) it also "
        "draws where a stable response meets that value. Writes DIR/chart.csv (curve, the key, omega_rad_s, "
        "B1_mm, B2_mm; curve is fold_lower, fold_upper, grazing or target), DIR/cusps.csv and DIR/chart.png.",
    )
    add_params_options(p)
    p.add_argument("--vary", required=True, metavar="KEY=MIN:MAX", help="the parameter and its range (SI units)")
    p.add_argument("--omega", default="1:150", metavar="MIN:MAX", help="the frequencies [rad/s] (default: 1:150)")
    p.add_argument("--operating", metavar="W", help="an operating frequency to mark [rad/s]")
    p.add_argument("--target", metavar="COLUMN=VALUE",
                   help="also the curve where a stable response has this value, e.g. a1_g=4.5 (found at 41 "
                   "values of the parameter), or the panels' mid_acc_rms_g=30 / mid_acc_p95_g=80 (simulated: 9 "
                   "values, 10-20 minutes)")
    add_out_option(p, "chart")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=_cmd_chart)

    p = sub.add_parser(
        "robust",
        help="Monte Carlo over the scatter of parameters at the operating point: DIR/robust.csv, DIR/robust.png",
        description="Draw --samples screens with the parameters of --scatter spread around their values "
        "(KEY=10%: normal, relative standard deviation; KEY=0.001: absolute, SI; uniform:SPREAD for a "
        "uniform distribution of that half-width), seeded; at --omega find every periodic orbit of each, "
        "and report the distributions of the quantities and the probability of two or more stable "
        "responses (jump-prone). Batches run on --scheduler, else a local cluster (--workers N) or in this "
        f"process (--workers 0; the default below {ROBUST_CLUSTER_MIN_SAMPLES} samples).",
    )
    add_params_options(p)
    p.add_argument("--omega", required=True, metavar="W", help="operating frequency [rad/s]")
    p.add_argument("--samples", required=True, metavar="N", help="number of samples")
    p.add_argument("--scatter", required=True, action="append", default=[], metavar="KEY=SPREAD",
                   help="e.g. screen.k2x=10%% or panels.slack=0.001 or panels.slack=uniform:0.002 (repeatable)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the generator (default: 0)")
    p.add_argument("--panel", action="store_true",
                   help="also the panels' mid-span acceleration of each sample (mid_acc_rms_g, mid_acc_p95_g, "
                        "their 95 %% half-widths, mid_acc_max_g, mid_acc_panel), simulated: 5-6 s a sample")
    p.add_argument("--bed", action="store_true",
                   help="the bed on the screen in each sample (vffs bed, one run a sample; implied by a bed.* key, "
                        "e.g. --scatter bed.friction=10%%): robust.csv has bed_summary.csv's quantities")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a dask scheduler, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--workers", metavar="N", help=f"processes of the local cluster; 0: in this process (default: one "
                   f"per core from {ROBUST_CLUSTER_MIN_SAMPLES} samples, where a cluster starts to pay, else 0; with "
                   "--bed, from 2 samples)")
    add_bed_runs_options(p)
    add_out_option(p, "robust")
    p.add_argument("--quiet", action="store_true", help="no table, no progress bar")
    p.set_defaults(func=_cmd_robust)
