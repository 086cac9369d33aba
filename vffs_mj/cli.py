"""The ``vffs`` command line: sweeps, single runs, studies, model export, recordings."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .params import ParamError, Params, load, to_toml
from .results import prepare_dir, prepare_file
from .steady import SimulationError

__all__ = ["main", "main_entry", "build_parser", "parse_omega"]


OMEGA_LIMITS = (1e-3, 1e5)
"""Frequencies ``--omega`` accepts [rad/s]; a screen runs at 50-150 rad/s."""


def parse_omega(text: str) -> np.ndarray:
    """``"MIN:MAX:N"`` -> N frequencies from MIN to MAX inclusive [rad/s]."""
    parts = text.split(":")
    if len(parts) != 3:
        raise ParamError(f"--omega '{text}': expected MIN:MAX:N, e.g. 1:150:300 (rad/s)")
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise ParamError(f"--omega '{text}': MIN and MAX must be numbers [rad/s]") from None
    try:
        n = int(parts[2])
    except ValueError:
        raise ParamError(f"--omega '{text}': N must be an integer >= 2") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0 or hi <= lo:
        raise ParamError(f"--omega '{text}': need 0 < MIN < MAX, both finite [rad/s]")
    if lo < OMEGA_LIMITS[0] or hi > OMEGA_LIMITS[1]:
        raise ParamError(f"--omega '{text}': frequencies must lie in [{OMEGA_LIMITS[0]:g}, {OMEGA_LIMITS[1]:g}] rad/s")
    if n < 2:
        raise ParamError(f"--omega '{text}': N = {n} must be >= 2")
    if n > 100000:
        raise ParamError(f"--omega '{text}': N = {n} must be <= 100000")
    return np.linspace(lo, hi, n)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit status 2), like every other error of vffs."""

    def error(self, message):  # noqa: D102 (argparse's hook)
        self.exit(2, f"vffs: error: {message} (see '{self.prog} --help')\n")


def _positive(name: str, unit: str):
    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise ParamError(f"{name} '{text}': must be a number [{unit}]") from None
        if not math.isfinite(value) or value <= 0:
            raise ParamError(f"{name} = {text}: must be a finite number > 0 [{unit}]")
        return value

    return convert


def _add_params_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE", help="TOML file with [screen] and [panels] (SI units)")
    p.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        dest="overrides",
        help="override one parameter, e.g. --set panels.slack=0.012 (repeatable; TOML value)",
    )


def _params(args) -> Params:
    return load(args.config, args.overrides)


def _cmd_config(args) -> int:
    sys.stdout.write(to_toml(_params(args)))
    return 0


def _cmd_export(args) -> int:
    from .model import export_xml

    params = _params(args)
    prepare_file(args.output, "-o")
    path = export_xml(params, args.output, scene=not args.mechanism_only)
    if not args.quiet:
        print(f"wrote {path}")
    return 0


def _cmd_sweep(args) -> int:
    from . import sweep as sweep_mod

    params = _params(args)
    omega = parse_omega(args.omega)
    if args.method != "analytic":
        sweep_mod.check_time_marching_frequency(float(omega.min()))
    if args.rrd:
        prepare_file(args.rrd, "--rrd")
    prepare_dir(args.out)
    result = sweep_mod.run(
        params,
        omega,
        method=args.method,
        direction=args.direction,
        progress=not args.quiet,
    )
    comparison = sweep_mod.comparison_of(result)
    written = sweep_mod.write_outputs(result, Path(args.out), rrd=args.rrd, comparison=comparison)
    if not args.quiet:
        print(result.peak_table(), end="")
        for extra in sweep_mod.summary_lines(result, comparison):
            print(extra)
        for path in written:
            print(f"wrote {path}")
    return 0


def _cmd_study(args) -> int:
    from .studies import check_study, run_study

    params = _params(args)
    check_study(args.name, params)
    prepare_dir(args.out)
    study = run_study(args.name, params, quick=args.quick, progress=not args.quiet)
    written = study.write(args.out)
    if not args.quiet:
        print(f"{study.name}: {study.title}")
        print(study.table_text(), end="")
        for path in written:
            print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``vffs`` and all its commands."""
    parser = _Parser(
        prog="vffs",
        description="Dynamics of vibrating flip-flow screens: analytic solution (equivalent "
        "linearization), MuJoCo model, time marching, and screen-panel studies.",
    )
    parser.add_argument("--version", action="version", version=f"vffs-mj {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "sweep",
        help="amplitude-frequency curves B1(w), B2(w) into DIR/sweep.csv and DIR/sweep.png",
        description="Amplitude-frequency curves of the screen. The analytic curve is the "
        "equivalent linearization (eq. 17-19) with every branch; the engine methods run "
        "stepped-sine sweeps to steady state.",
    )
    _add_params_options(p)
    p.add_argument("--method", default="analytic", choices=["analytic", "mujoco", "newmark", "all"],
                   help="analytic curve, time marching with MuJoCo or Newmark-beta, or all (default: analytic)")
    p.add_argument("--direction", default="both", choices=["up", "down", "both"],
                   help="sweep direction of the time-marching methods (default: both)")
    p.add_argument("--omega", default="1:150:300", metavar="MIN:MAX:N",
                   help="N frequencies from MIN to MAX inclusive [rad/s] (default: 1:150:300)")
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    p.add_argument("--rrd", metavar="FILE", help="also write a rerun recording of the sweep")
    p.add_argument("--quiet", action="store_true", help="no table, no progress bar")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("config", help="print the resolved parameters as TOML",
                       description="Print the resolved parameters as TOML that --config reads back.")
    _add_params_options(p)
    p.set_defaults(func=_cmd_config)

    p = sub.add_parser("export-mjcf", help="write a standalone MJCF with the parameters applied",
                       description="Write a standalone MJCF of the screen with the parameters applied; "
                       "it opens in MuJoCo's viewer (python -m mujoco.viewer --mjcf FILE.xml).")
    _add_params_options(p)
    p.add_argument("-o", "--output", required=True, metavar="FILE.xml", help="file to write")
    p.add_argument("--mechanism-only", action="store_true", help="without floor, light and camera")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_export)

    from .studies import STUDIES

    p = sub.add_parser(
        "study",
        help="one of the paper's studies: DIR/NAME.csv, DIR/NAME_table.csv, DIR/NAME.png",
        description="Reproduce one of the paper's studies: nonlinearity (Fig. 9), classical "
        "(Fig. 11-12), stiffness (Fig. 13), slack (Fig. 14). Writes the curves (the columns of "
        "sweep.csv plus the varied parameter), the table and a figure, and prints the table.",
    )
    p.add_argument("name", metavar="NAME", help=f"one of: {', '.join(STUDIES)}")
    _add_params_options(p)
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    p.add_argument("--quick", action="store_true", help="a coarser frequency grid (for smoke tests)")
    p.add_argument("--quiet", action="store_true", help="no table, no progress bar")
    p.set_defaults(func=_cmd_study)

    from . import panel_cli, sim_cli

    sim_cli.register(sub)
    panel_cli.register(sub)
    return parser


def main(argv=None) -> int:
    """Run ``vffs``; returns the exit status (2 for a user's mistake)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ParamError as exc:
        print(f"vffs: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"vffs: simulation failed: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        where = f" '{exc.filename}'" if exc.filename else ""
        print(f"vffs: error: cannot write or read{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vffs: interrupted", file=sys.stderr)
        return 130


def main_entry() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":
    main_entry()
