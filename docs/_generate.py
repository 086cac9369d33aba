"""Pages of the site generated from the code itself at build time (conf.py calls `write_all`).

- ``reference/api.rst``: every name of ``vffs_mj.__all__`` and ``vffs_mj.panel.__all__``, grouped
  by the subpackage that defines it, as autosummary tables (autosummary then writes one page a name
  from its docstring). A name that no group claims stops the build: the reference is complete.
- ``reference/cli.rst``: every command and option of ``vffs``, read off the argparse parsers
  (``vffs_mj.cli.build_parser``), never retyped.
"""

from __future__ import annotations

import os

import argparse
import inspect
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "reference"

GROUPS = [
    ("Parameters, errors and the equations", ("params", "errors", "physics"),
     "The screen's parameters (Table 2 of the paper as the preset ``paper``), the errors a user's "
     "mistake raises, and eq. (9)-(10) written once."),
    ("Screen models", ("screens", "screens.", "planar."),
     "The screen protocol every capability is written against, and its implementations: the "
     "paper's 2-DOF screen and the planar screen (frames that translate and pitch, panels along "
     "the deck, the exciter at an angle); their modes."),
    ("Curves over frequency", ("sweeps", "results", "analytic", "comparison", "studies"),
     "Every method over a frequency grid; the equivalent linearization of eq. (11)-(19)."),
    ("Exact periodic orbits", ("exact.",),
     "The exact periodic orbits of the piecewise-linear model, their stability, continuation in the "
     "frequency or a parameter, the operating point and the operating chart."),
    ("Time marching and the MuJoCo model", ("marching.", "mj."),
     "Newmark-beta and the MuJoCo screen (mjcf/screen) stepped through a sweep."),
    ("Start-up, shut-down and accelerometers", ("machine.",),
     "The exciter's rotor on its motor, the twin motors' self-synchronisation, and the pipeline from measured "
     "accelerations to curves."),
    ("The material on the deck", ("particles.",),
     "Particles on a vibrating deck: on a rigid deck beside the throw theory, and on the planar screen's own "
     "flexible panels, two-way coupled, fed, discharged and screened; Yade as the reference."),
    ("Design at the operating point", ("sizing.",),
     "Targets, maps and robustness (on dask)."),
    ("Calibration", ("calibration.",), "Parameters fitted to a measured curve."),
    ("Recordings", ("output.",), "rerun recordings of sweeps and runs."),
    ("The result protocol", ("protocol",),
     "What every result object offers: ``plot``, ``to_pandas``, ``to_csv``, ``write``."),
]


def _group_of(module: str) -> str:
    for title, prefixes, _ in GROUPS:
        if any(module == p or (p.endswith(".") and module.startswith(p)) for p in prefixes):
            return title
    raise RuntimeError(f"vffs_mj.{module} has public names but no group in docs/_generate.py GROUPS")


def _table(names, module="vffs_mj") -> list[str]:
    lines = [f".. currentmodule:: {module}", "", ".. autosummary::", "   :toctree: generated",
             "   :nosignatures:", ""]
    lines += [f"   {n}" for n in names]
    return lines + [""]


def api_page() -> str:
    import vffs_mj
    import vffs_mj.panel

    where = dict(vffs_mj._WHERE)
    where.update({alias: module for alias, (module, _) in vffs_mj._RENAMED.items()})
    grouped: dict[str, list[str]] = {title: [] for title, _, _ in GROUPS}
    for name in vffs_mj.__all__:
        if name in ("__version__", "panel"):
            continue
        grouped[_group_of(where[name])].append(name)
    lines = ["API reference", "=============", "",
             "Every public name of the package, as ``import vffs_mj as vf`` reaches it "
             "(``vf.periodic_curve``, ``vf.design_map``, ...). This page is written from "
             "``vffs_mj.__all__`` when the site is built, and each entry's page from its docstring.", ""]
    for title, _, blurb in GROUPS:
        lines += [title, "-" * len(title), "", blurb, ""] + _table(grouped[title])
    title = "One screen panel (``vf.panel``)"
    lines += [title, "-" * len(title), "",
              "Section II of the paper: the polyurethane material, the panel's kinematics, its MuJoCo "
              "model, force spectra and stiffness; its mid-span acceleration on an exact orbit as the columns "
              "design, map, robust and the chart can target (``PanelRecord``, ``panel_quantities``).", ""]
    lines += _table(vffs_mj.panel.__all__, "vffs_mj.panel")
    return "\n".join(lines)


def _option_rows(parser: argparse.ArgumentParser) -> list[tuple[str, str, str]]:
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        if action.option_strings:
            flags = ", ".join(action.option_strings)
            if action.nargs != 0:
                flags += " " + (action.metavar or action.dest.upper())
        else:
            flags = action.metavar or action.dest
        default = "" if action.default in (None, argparse.SUPPRESS, False) or action.nargs == 0 \
            else repr(action.default)
        rows.append((flags, (action.help or "").replace("%%", "%"), default))
    return rows


def _literal(text: str) -> str:
    return f"``{text}``" if text else ""


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("*", "\\*").replace("`", "\\`").replace("|", "\\|")


def cli_page() -> str:
    from vffs_mj.cli import build_parser

    os.environ["COLUMNS"] = "100"  # argparse wraps at the terminal width: the same page on every machine

    parser = build_parser()
    lines = ["Command-line reference", "======================", "",
             "Every command of ``vffs`` with every option, read off the command's own parsers when the "
             "site is built (``vffs COMMAND --help`` prints the same). A mistake in an option ends in one "
             "line ``vffs: error: ...`` and exit status 2.", "", ".. code-block:: text", ""]
    lines += ["   " + line for line in parser.format_help().splitlines()] + [""]
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    helps = {a.dest: a.help for a in sub._choices_actions}
    for name, command in sub.choices.items():
        title = f"vffs {name}"
        lines += [f".. _cli-{name}:", "", title, "-" * len(title), ""]
        if helps.get(name):
            lines += [_escape(helps[name][0].upper() + helps[name][1:]) + ".", ""]
        if command.description:
            lines += [_escape(inspect.cleandoc(command.description)), ""]
        lines += [".. code-block:: text", ""]
        lines += ["   " + line for line in command.format_usage().splitlines()] + [""]
        rows = _option_rows(command)
        if rows:
            lines += [".. list-table::", "   :header-rows: 1", "   :widths: 30 50 20", "",
                      "   * - option", "     - what it does", "     - default"]
            for flags, text, default in rows:
                lines += [f"   * - {_literal(flags)}", f"     - {_escape(text) or ' '}",
                          f"     - {_literal(default) or ' '}"]
            lines.append("")
    return "\n".join(lines)


def _write_if_changed(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def write_all() -> None:
    _write_if_changed(OUT / "api.rst", api_page())
    _write_if_changed(OUT / "cli.rst", cli_page())
