"""The design commands: ``vffs design`` (and ``vffs map``) at the operating point."""

from __future__ import annotations

from .options import add_params_options, params_from, parse_frequency, parse_vary, prepare_dir

__all__ = ["register"]


def _cmd_design(args) -> int:
    from ..design import design, parse_target

    params = params_from(args)
    omega = parse_frequency(args.omega)
    target, value = parse_target(args.target)
    key, lo, hi, _ = parse_vary(args.vary, params)
    out = prepare_dir(args.out)
    result = design(params, omega, target, value, key, lo, hi)
    written = result.write(out)
    if not args.quiet:
        print(result.summary_text(), end="")
        for path in written:
            print(f"wrote {path}")
    return 0


def register(sub) -> None:
    """Add ``design`` to the ``vffs`` sub-commands."""
    p = sub.add_parser(
        "design",
        help="every value of one parameter that meets a target at the operating frequency",
        description="At the operating frequency --omega, continue the exact periodic orbit in the "
        "parameter of --vary and find every value at which the --target quantity is met, with its "
        "stability, the folds in w along its branch (where the response would jump), the distance to "
        "the nearest fold in the parameter, the sensitivity and the forces. Writes DIR/design.csv, "
        "DIR/design_curve.csv and DIR/design.png.",
    )
    add_params_options(p)
    p.add_argument("--omega", required=True, metavar="W", help="operating frequency [rad/s]")
    p.add_argument("--target", required=True, metavar="COLUMN=VALUE",
                   help="e.g. B2_mm=15 or a3_g=12 (B1_mm, B2_mm, X3_mm, a1_g, a3_g, a2_g, F_foundation_N, "
                        "F_shear_N, F_panel_N, stretched_fraction)")
    p.add_argument("--vary", required=True, metavar="KEY=MIN:MAX",
                   help="the parameter and its bounds, e.g. panels.slack=0:0.03 (SI units)")
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    p.add_argument("--quiet", action="store_true", help="no table")
    p.set_defaults(func=_cmd_design)
