"""``vffs fit``: screen parameters fitted to a measured amplitude-frequency curve."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from ..errors import Interrupted, ParamError
from ..calibration.fitting import fit, parse_bounds
from ..calibration.measured import read_measured
from ..calibration.model import FIT_KEYS, PLANAR_FIT_KEYS, check_keys
from .options import add_out_option, add_params_options, keep_interrupted, params_from, prepare_dir, report

__all__ = ["register"]


def _bounds(items, keys, params):
    """The library's bounds, its messages in the command line's words (``--bounds 'KEY=MIN:MAX'``)."""
    try:
        return parse_bounds(items, keys, params)
    except ParamError as exc:
        msg = str(exc)
        for text in items:
            key = str(text).partition("=")[0].strip()
            msg = re.sub(r"bounds\['" + re.escape(key) + r"'\]( = \([^)]*\))?", f"--bounds '{text}'", msg)
        msg = (msg.replace("outside its bounds", "outside --bounds").replace("start it inside", "set it with --set")
               .replace("needs bounds for", "needs --bounds for"))
        raise ParamError(msg) from None


def _cmd_fit(args) -> int:
    params = params_from(args)
    keys = check_keys(args.fit.split(","), params)
    bounds = _bounds(args.bounds, keys, params)
    if args.starts is not None and not 0 <= args.starts <= 100:
        raise ParamError(f"--starts = {args.starts}: must lie in [0, 100]")
    data = read_measured(args.measured, method=args.method)
    out = prepare_dir(args.out)
    if not args.quiet:
        taken = f"the rows of method '{data.method}'" if data.method else "every row"
        print(f"{args.measured}: {len(data)} points ({taken}); fitting {', '.join(keys)}", file=sys.stderr)
    try:
        result = fit(data, params, keys, bounds=bounds, measure=args.measure, starts=args.starts)
    except Interrupted as exc:
        return keep_interrupted(exc.partial, out, lambda r: f"the best parameters of {r.evaluations} model curves, "
                                "not converged (fit_params.csv: converged = false)")
    written = result.write(out)
    for line in result.warnings:
        print(f"vffs: warning: {line}", file=sys.stderr)
    report(result, written, args.quiet)
    return 0


def register(sub) -> None:
    """Add ``fit`` to the ``vffs`` sub-commands."""
    p = sub.add_parser(
        "fit",
        help="fit screen parameters to a measured curve: DIR/fit.toml, fit_params.csv, fit.csv, fit.png",
        description="Fit the named parameters to measured amplitudes (columns omega_rad_s,B1_mm,B2_mm; "
        "direction and method optional, as vffs measure and vffs sweep write them) by nonlinear least "
        "squares on the exact periodic model. Each point is fitted to the branch a stepped sweep in its "
        "direction reaches. Writes DIR/fit.toml (reads back with --config), DIR/fit_params.csv (values, "
        "standard errors, 95 % intervals, correlations), DIR/fit.csv (measured, fitted, residuals) and "
        "DIR/fit.png.",
    )
    p.add_argument("measured", metavar="MEASURED.csv", help="measured points (a sweep.csv of vffs measure or vffs sweep)")
    p.add_argument("--fit", required=True, metavar="KEY[,KEY...]",
                   help=f"parameters to fit, from: {', '.join(FIT_KEYS)}; a planar screen (--preset paper-planar, "
                   f"a [planar] table) also {', '.join(PLANAR_FIT_KEYS)}")
    p.add_argument("--bounds", action="append", default=[], metavar="KEY=MIN:MAX",
                   help="bounds of a fitted parameter in SI units (repeatable; default a factor of 10 around the start)")
    p.add_argument("--measure", default="pp", choices=["pp", "h1"],
                   help="amplitude measure of the data: pp half peak-to-peak (default), h1 first harmonic")
    p.add_argument("--method", default=None, metavar="NAME",
                   help="in a file with several methods, the rows to take (default: measured, else mujoco, "
                   "else newmark, else the first)")
    p.add_argument("--starts", type=int, default=None, metavar="N",
                   help="further starts spread in the bounds (default: 4 only if the first fit's residual is "
                   "well above the noise of the data)")
    add_params_options(p)
    add_out_option(p, "fit", type=Path)
    p.add_argument("--quiet", action="store_true", help="print nothing but errors and warnings")
    p.set_defaults(func=_cmd_fit)
