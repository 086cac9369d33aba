"""Options shared by the ``vffs`` commands: the parser, parameter options, numbers, output paths."""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import uuid
from pathlib import Path

import numpy as np

from ..errors import ParamError
from ..files import save_figure
from ..sizing.forms import parse_vary as _parse_vary
from ..params import Params, load

__all__ = ["Parser", "NEGATIVE_VALUE_OPTIONS", "add_params_options", "params_from", "positive", "parse_omega", "parse_list", "one_number",
           "prepare_dir", "prepare_file", "parse_range", "parse_workers", "report", "default_out", "add_out_option", "save_png", "cli_message", "CLI_FLAGS", "parse_frequency", "parse_vary", "join_negative_values", "OMEGA_LIMITS", "MAX_GRID",
           "keep_interrupted"]

OMEGA_LIMITS = (1e-3, 1e5)
"""Frequencies ``--omega`` accepts [rad/s]; a screen runs at 50-150 rad/s."""
MAX_GRID = 100000
"""Most frequencies ``--omega`` accepts."""


NEGATIVE_VALUE_OPTIONS = {"--slack-mm", "--amplitude-mm", "--omega", "--rotor1", "--rotor2", "--senses",
                          "--torque-pulse"}
"""Options whose value may start with a minus sign (lists and ranges; see join_negative_values)."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit status 2), like every other error of vffs, and
    option values that may start with a minus sign (:data:`NEGATIVE_VALUE_OPTIONS`)."""

    def error(self, message):  # noqa: D102 (argparse's hook)
        self.exit(2, f"vffs: error: {message} (see '{self.prog} --help')\n")

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 (argparse's entry point)
        args = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(join_negative_values(args, NEGATIVE_VALUE_OPTIONS), namespace)


_NEGATIVE = re.compile(r"^-\.?\d")


def join_negative_values(argv: list[str], options: set[str]) -> list[str]:
    """Let ``--opt -6,-3,0`` mean ``--opt=-6,-3,0`` for the options that take such values.

    argparse reads an argument that starts with '-' as an option unless it is a plain negative
    number; lists and ranges (``-6,-3,0``, ``-1:150:10``) would otherwise be refused with
    "expected one argument".
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in options and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def add_params_options(p: argparse.ArgumentParser) -> None:
    """``--preset NAME``, ``--config FILE`` and repeatable ``--set KEY=VALUE``."""
    from ..params import PRESETS

    p.add_argument("--preset", default="paper", metavar="NAME",
                   help=f"the parameter set the config and --set start from: {', '.join(PRESETS)} (default: paper, "
                        "Table 2; paper-planar: the same screen in its plane, its frames pitching)")
    p.add_argument("--config", metavar="FILE", help="TOML file with [screen] and [panels] (SI units); a [planar] "
                                                    "table makes it a planar screen")
    p.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        dest="overrides",
        help="override one parameter, e.g. --set panels.slack=0.012 (repeatable; a TOML value or a bare word such as dcmotor; SI units)",
    )


def params_from(args) -> Params:
    """The parameters of ``--preset``, ``--config`` and ``--set`` (any screen: every command runs every
    screen model)."""
    return load(args.config, args.overrides, preset=getattr(args, "preset", "paper"))


def positive(name: str, unit: str):
    """An argparse-free converter: text -> finite float > 0, else ParamError naming ``name``."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise ParamError(f"{name} '{text}': must be a number [{unit}]") from None
        if not math.isfinite(value) or value <= 0:
            raise ParamError(f"{name} = {text}: must be a finite number > 0 [{unit}]")
        return value

    return convert


def parse_omega(text: str) -> np.ndarray:
    """``"MIN:MAX:N"`` -> N frequencies from MIN to MAX inclusive [rad/s]; ``"W"`` (or ``"W:W:1"``)
    -> the one frequency W."""
    parts = text.split(":")
    if len(parts) == 1:
        try:
            single = float(text)
        except ValueError:
            raise ParamError(f"--omega '{text}': expected MIN:MAX:N, e.g. 1:150:300, or one frequency W (rad/s)") from None
        if not math.isfinite(single) or single <= 0:
            raise ParamError(f"--omega '{text}': the frequency must be a finite number > 0 [rad/s]")
        parts = [text, text, "1"]
    if len(parts) != 3:
        raise ParamError(f"--omega '{text}': expected MIN:MAX:N, e.g. 1:150:300, or one frequency W (rad/s)")
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise ParamError(f"--omega '{text}': MIN and MAX must be numbers [rad/s]") from None
    try:
        n = int(parts[2])
    except ValueError:
        raise ParamError(f"--omega '{text}': N must be an integer >= 2") from None
    if n == 1 and lo == hi and math.isfinite(lo) and lo > 0:
        if not OMEGA_LIMITS[0] <= lo <= OMEGA_LIMITS[1]:
            raise ParamError(f"--omega '{text}': frequencies must lie in [{OMEGA_LIMITS[0]:g}, {OMEGA_LIMITS[1]:g}] rad/s")
        return np.array([lo])
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0 or hi <= lo:
        raise ParamError(f"--omega '{text}': need 0 < MIN < MAX, both finite [rad/s] (or one frequency W)")
    if lo < OMEGA_LIMITS[0] or hi > OMEGA_LIMITS[1]:
        raise ParamError(f"--omega '{text}': frequencies must lie in [{OMEGA_LIMITS[0]:g}, {OMEGA_LIMITS[1]:g}] rad/s")
    if n < 2:
        raise ParamError(f"--omega '{text}': N = {n} must be >= 2 (N = 1 only with MIN = MAX, or give one frequency W)")
    if n > MAX_GRID:
        raise ParamError(f"--omega '{text}': N = {n} must be <= {MAX_GRID}")
    return np.linspace(lo, hi, n)


def parse_frequency(text: str, name: str = "--omega") -> float:
    """One frequency [rad/s] within :data:`OMEGA_LIMITS`."""
    w = positive(name, "rad/s")(text)
    if not OMEGA_LIMITS[0] <= w <= OMEGA_LIMITS[1]:
        raise ParamError(f"{name} = {text}: must lie in [{OMEGA_LIMITS[0]:g}, {OMEGA_LIMITS[1]:g}] rad/s")
    return w


def parse_vary(text: str, params: Params, name: str = "--vary", bed: bool = False) -> tuple[str, float, float, int | None]:
    """``KEY=MIN:MAX`` or ``KEY=MIN:MAX:N`` -> (key, min, max, n or None), SI units; the library's
    :func:`vffs_mj.sizing.forms.parse_vary` with the flag ``name`` in its messages (``bed``: a
    ``bed.*`` key allowed)."""
    try:
        return _parse_vary(text, params, bed=bed)
    except ParamError as exc:
        raise ParamError(name + str(exc)[len("vary"):]) from None


def parse_range(text: str, params: Params, command: str, name: str = "--vary") -> tuple[str, float, float]:
    """``KEY=MIN:MAX`` -> (key, min, max) for a command that traces a curve with its own steps
    (``vffs design``, ``vffs continue``): an ``:N`` is refused, not ignored."""
    key, lo, hi, n = parse_vary(text, params, name)
    if n is not None:
        raise ParamError(f"{name} '{text}': vffs {command} takes no N (the continuation chooses its own steps); "
                         f"give {key}={lo:g}:{hi:g}")
    return key, lo, hi


def parse_workers(text: str) -> int:
    """``--workers N``: processes of a local dask cluster, 0 for this process."""
    try:
        n = int(text)
    except ValueError:
        raise ParamError(f"--workers '{text}': must be an integer >= 0") from None
    if not 0 <= n <= 256:
        raise ParamError(f"--workers = {n}: must lie in [0, 256] (0: in this process)")
    return n


def parse_list(text: str, name: str, lo: float = -math.inf, hi: float = math.inf,
               open_lo: bool = False) -> list[float]:
    """Parse a comma list of finite numbers in [lo, hi] (or (lo, hi] with ``open_lo``).

    Raises
    ------
    ParamError
        On an empty item, a non-number, NaN/inf or a value out of range; one line.
    """
    values = []
    for item in str(text).split(","):
        item = item.strip()
        try:
            v = float(item)
        except ValueError:
            where = f" in '{text}'" if item != str(text).strip() else ""
            raise ParamError(f"{name}: '{item}'{where} is not a number") from None
        bad_lo = v <= lo if open_lo else v < lo
        if not math.isfinite(v) or bad_lo or v > hi:
            left = "(" if open_lo else "["
            raise ParamError(f"{name}: {item!r} is outside {left}{lo:g}, {hi:g}]")
        values.append(v)
    return values


def one_number(text: str, name: str, lo: float, hi: float, open_lo: bool = False) -> float:
    """One finite number in [lo, hi] (see :func:`parse_list`)."""
    vals = parse_list(text, name, lo, hi, open_lo)
    if len(vals) != 1:
        raise ParamError(f"{name}: {text!r} must be a single number")
    return vals[0]


def _write_probe(folder: Path, option: str) -> None:
    """Create and remove a file in ``folder``: the only test of writability that cannot lie."""
    probe = folder / f".vffs-write-test-{uuid.uuid4().hex[:8]}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        # a folder that exists but takes no file (/proc, a read-only mount): say that, not its errno
        reason = "it takes no new file" if folder.is_dir() else (exc.strerror or str(exc))
        raise ParamError(f"{option} '{folder}': the folder is not writable ({reason})") from None


def default_out(command: str) -> str:
    """The default output folder of a command: ``results`` for ``vffs sweep``, ``results/COMMAND``
    for every other, so that no command overwrites another's files (``vffs measure`` writes a
    ``sweep.csv`` too)."""
    return "results" if command == "sweep" else f"results/{command}"


def add_out_option(p, command: str, **kw) -> None:
    """``--out DIR`` with the command's own default folder (:func:`default_out`)."""
    default = default_out(command)
    p.add_argument("--out", default=default, metavar="DIR",
                   help=f"output folder, created if missing (default: {default})", **kw)


def prepare_dir(path: str | Path, option: str = "--out") -> Path:
    """Create the output folder ``path`` if needed and check that a file can be written in it.

    Called before a long computation, so that a bad ``--out`` fails at once with one line that
    names the user's path.

    Raises
    ------
    ParamError
        If ``path`` is a file, cannot be created, or is not writable.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParamError(f"{option} '{path}': is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParamError(f"{option} '{path}': cannot create the folder: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ParamError(f"{option} '{path}': the folder is not writable")
    _write_probe(path, option)
    return path


def prepare_file(path: str | Path, option: str) -> Path:
    """Check that the file ``path`` can be written (its folder is created if needed)."""
    path = Path(path)
    if path.is_dir():
        raise ParamError(f"{option} '{path}': is a folder, not a file")
    prepare_dir(path.parent, option=f"{option} folder")
    return path


CLI_FLAGS = {"target": "--target", "scatter": "--scatter", "scatters": "--scatter", "samples": "--samples",
             "scheduler": "--scheduler", "keys": "--fit", "bounds": "--bounds", "measure": "--measure",
             "key1, key2": "--vary", "vary": "--vary", "branch": "--branch", "omega_margins": "--omega-margins"}
"""The library's argument names (``ParamError.parameter``) and the flags that give them."""


def cli_message(exc: Exception) -> str:
    """The message of ``exc`` in the command line's words: a leading argument name becomes its flag."""
    from ..params import BED_STUDIES

    text = str(exc).replace(BED_STUDIES, "(vffs map --bed, vffs robust --bed)")
    name = getattr(exc, "parameter", None)
    flag = CLI_FLAGS.get(name)
    if flag and text.startswith(name):
        return flag + text[len(name):]
    return text


def stopped() -> str:
    """How the run was stopped, for its one line: ``interrupted`` (Ctrl-C) or ``terminated (SIGTERM)``."""
    from ..interrupts import TERMINATED

    return "terminated (SIGTERM)" if TERMINATED.is_set() else "interrupted"


def save_png(fig, path: str | Path, dpi: int = 130) -> Path:
    """Save a figure atomically and close it (the command line owns its figures)."""
    import matplotlib.pyplot as plt

    try:
        return save_figure(fig, path, dpi=dpi)
    finally:
        plt.close(fig)


def report(result, written, quiet: bool) -> None:
    """Print ``result.summary()`` and a ``wrote PATH`` line per file (nothing with ``--quiet``)."""
    if not quiet:
        print(result.summary(), end="")
        for path in written:
            print(f"wrote {path}")


def keep_interrupted(partial, out: Path, kept) -> int:
    """Ctrl-C: write a partial result's data files (no plot), say so in one line; exit status 130.

    ``kept(partial)`` gives the line's account of what finished, e.g. "7 of 20 rows". The
    plot is left out so that the command ends within a moment of the interrupt (drawing it
    means importing matplotlib, seconds on a loaded machine); a complete run draws it.
    """
    if partial is None:
        print(f"vffs: {stopped()}: nothing had finished, nothing written", file=sys.stderr)
        return 130
    written = partial.write(out, plot=False)
    names = ", ".join(p.name for p in written)
    print(f"vffs: {stopped()}: kept {kept(partial)} in {out}/ ({names}; no plot: a complete run draws it)",
          file=sys.stderr)
    return 130
