"""The forms in which a target, a varied parameter and a scatter are given, shared by the Python
API and the command line.

``target``: ``"B2_mm=15"`` or ``("B2_mm", 15)``, a column of :data:`TARGET_COLUMNS` in its unit.
``vary``: ``"panels.slack=0:0.03"`` (``:N`` for a grid) or ``("panels.slack", 0, 0.03)``
(``, N``), SI units. ``scatter``: ``{"screen.k2x": "10%", "panels.slack": 0.001}``, the strings
``"screen.k2x=10%"``, or :class:`Scatter` objects. Anything else is a :class:`ParamError` that
names the argument (the command line puts its flag in place of the name).

This module imports errors, params and results only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParamError, warn
from ..params import Params, check_orbit_key
from ..results import OPERATING_COLUMNS

__all__ = ["TARGET_COLUMNS", "Scatter", "parse_target", "parse_vary", "parse_scatter", "check_target", "check_vary",
           "check_scatter", "as_target", "as_vary", "as_scatters"]

TARGET_COLUMNS = ("B1_mm", "B2_mm", *OPERATING_COLUMNS)
"""Quantities a target may be set on (CSV column names, with their units)."""


def parse_target(text: str, columns=TARGET_COLUMNS) -> tuple[str, float]:
    """``COLUMN=VALUE`` -> (column, value in the column's unit); ParamError naming what is wrong.
    ``columns`` are those allowed (the screen's, :attr:`vffs_mj.screens.Screen.columns`)."""
    col, sep, val = str(text).partition("=")
    if not sep or not col.strip():
        raise ParamError(f"target '{text}': expected COLUMN=VALUE, e.g. B2_mm=15", "target")
    return check_target(col.strip(), val, text, columns)


def check_target(col: str, value, shown, columns=TARGET_COLUMNS) -> tuple[str, float]:
    """(column, float value) after checking both; ``shown`` is the target as the caller gave it,
    ``columns`` those allowed."""
    if col not in columns:
        import difflib

        close = difflib.get_close_matches(col, list(columns), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ParamError(f"target '{shown}': unknown column '{col}'{hint}; allowed: {', '.join(columns)}", "target")
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParamError(f"target '{shown}': VALUE must be a number (in the unit of {col})", "target") from None
    if not math.isfinite(value):
        raise ParamError(f"target '{shown}': VALUE must be finite", "target")
    if col == "stretched_fraction" and not 0.0 <= value <= 1.0:
        raise ParamError(f"target '{shown}': a fraction of the period lies in [0, 1]", "target")
    if col.endswith(("_mm", "_g", "_N", "_mrad")) and value <= 0:
        raise ParamError(f"target '{shown}': {col} is an amplitude, a peak or a force: VALUE must be > 0", "target")
    if col.endswith("_angle_rad") and not -math.pi / 2 <= value <= math.pi / 2:
        raise ParamError(f"target '{shown}': an axis' angle lies in [-pi/2, pi/2] rad", "target")
    return col, value


def parse_vary(text: str, params: Params, name: str = "vary", bed: bool = False) -> tuple[str, float, float, int | None]:
    """``KEY=MIN:MAX`` or ``KEY=MIN:MAX:N`` -> (key, min, max, n or None), values in SI units.

    The key must be one that ``--set`` accepts and both ends values it allows (checked by
    applying them to ``params``); a ``bed.*`` key only with ``bed`` (the bed's own studies).
    """
    key, sep, rng = text.partition("=")
    key = key.strip()
    parts = rng.split(":")
    if not sep or not key or len(parts) not in (2, 3):
        raise ParamError(f"{name} '{text}': expected KEY=MIN:MAX (or KEY=MIN:MAX:N), e.g. panels.slack=0:0.03", name)
    return check_vary(key, parts[0], parts[1], parts[2] if len(parts) == 3 else None, params, text, name, bed)


def check_vary(key: str, lo, hi, n, params: Params, shown, name: str = "vary",
               bed: bool = False) -> tuple[str, float, float, int | None]:
    """(key, min, max, n or None) after checking them; ``shown`` is the range as the caller gave it; a
    ``bed.*`` key only with ``bed`` (:func:`vffs_mj.params.check_orbit_key`)."""
    if not bed:
        try:
            check_orbit_key(key)
        except ParamError as exc:
            raise ParamError(f"{name} '{shown}': {exc}", name) from None
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ParamError(f"{name} '{shown}': MIN and MAX must be numbers (SI units)", name) from None
    if n is not None:
        try:
            n_int = int(n)
        except (TypeError, ValueError):
            n_int = None
        if n_int is None or n_int != float(n):
            raise ParamError(f"{name} '{shown}': N must be an integer >= 2", name) from None
        n = n_int
        if not 2 <= n <= 10000:
            raise ParamError(f"{name} '{shown}': N = {n} must lie in [2, 10000]", name)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo == hi:
        raise ParamError(f"{name} '{shown}': need two different finite values MIN and MAX", name)
    for value in (lo, hi):
        try:
            params.replace(**{key: value})
        except ParamError as exc:
            raise ParamError(f"{name} '{shown}': {exc}", name) from None
    return key, lo, hi, n


@dataclass(frozen=True)
class Scatter:
    """The spread of one parameter.

    Attributes
    ----------
    key : str
    spread : float
        Standard deviation (normal) or half-width (uniform): a fraction of the nominal value
        when ``relative``, else in the key's SI unit.
    relative : bool
    uniform : bool
    """

    key: str
    spread: float
    relative: bool
    uniform: bool

    def draw(self, nominal: float, rng: np.random.Generator, n: int) -> np.ndarray:
        width = self.spread * abs(nominal) if self.relative else self.spread
        if self.uniform:
            return nominal + rng.uniform(-width, width, n)
        return nominal + width * rng.standard_normal(n)


SMALL_SCATTER = 1e-4
"""An absolute spread below this fraction of the nominal value is warned about (a % left out:
``screen.k2x=10`` is 10 N/m on 2.7e6 N/m)."""


def parse_scatter(text: str, params: Params, bed: bool = False) -> Scatter:
    """``KEY=SPREAD``: ``screen.k2x=10%`` (relative), ``panels.slack=0.001`` (absolute, SI),
    ``uniform:`` before the spread for a uniform distribution of that half-width."""
    key, sep, val = str(text).partition("=")
    if not sep or not key.strip() or not val.strip():
        raise ParamError(f"scatter '{text}': expected KEY=SPREAD, e.g. screen.k2x=10% or panels.slack=0.001", "scatter")
    return check_scatter(key.strip(), val.strip(), params, text, bed)


def check_scatter(key: str, spread, params: Params, shown, bed: bool = False) -> Scatter:
    """The :class:`Scatter` of ``key``: ``spread`` a number (absolute, SI) or the text forms of
    :func:`parse_scatter` (``10%``, ``uniform:0.002``); ``shown`` is the scatter as given; a
    ``bed.*`` key only with ``bed``."""
    if not bed:
        try:
            check_orbit_key(key)
        except ParamError as exc:
            raise ParamError(f"scatter '{shown}': {exc}", "scatter") from None
    uniform = relative = False
    if isinstance(spread, str):
        uniform = spread.startswith("uniform:")
        if uniform:
            spread = spread[len("uniform:"):]
        relative = spread.endswith("%")
        if relative:
            spread = spread[:-1]
    try:
        value = float(spread)
    except (TypeError, ValueError):
        raise ParamError(f"scatter '{shown}': SPREAD must be a number, a percentage or uniform:SPREAD", "scatter") from None
    if not math.isfinite(value) or value < 0:
        raise ParamError(f"scatter '{shown}': SPREAD must be finite and >= 0", "scatter")
    try:
        nominal = nominal_value(params, key)
        params.replace(**{key: nominal})
    except ParamError as exc:
        raise ParamError(f"scatter '{shown}': {exc}", "scatter") from None
    if not relative and 0 < value < SMALL_SCATTER * abs(nominal):
        warn(f"scatter '{shown}': a spread of {value:g} in the unit of {key} (SI) is {value / abs(nominal):.2g} of "
             f"its nominal {nominal:g}: did you mean {value:g}% (a relative spread)?")
    return Scatter(key=key, spread=value / 100 if relative else value, relative=relative, uniform=uniform)


def nominal_value(params: Params, key: str) -> float:
    section, _, name = key.partition(".")
    try:
        value = getattr(getattr(params, section), name)
    except AttributeError:
        params.replace(**{key: 1.0})  # raises the library's own message (did you mean ...)
        raise ParamError(f"unknown key '{key}'") from None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise ParamError(f"{key}: not a number that can scatter")
    return float(value)



def as_target(target, value=None, columns=TARGET_COLUMNS) -> tuple[str, float]:
    """(column, value) of a target given as ``"B2_mm=15"``, ``("B2_mm", 15)`` or ``"B2_mm"`` with
    ``value``; ``columns`` are those allowed."""
    if isinstance(target, str) and "=" in target:
        if value is not None:
            raise ParamError(f"target '{target}' and value = {value!r}: give the value once", "target")
        return parse_target(target, columns)
    if isinstance(target, str) and value is not None:
        return check_target(target, value, f"{target}={value}", columns)  # shown in messages, never parsed
    if isinstance(target, (tuple, list)) and len(target) == 2 and isinstance(target[0], str) and value is None:
        return check_target(target[0], target[1], f"{target[0]}={target[1]}", columns)
    raise ParamError(f"target = {target!r}: expected 'COLUMN=VALUE' or (COLUMN, VALUE), e.g. 'B2_mm=15'; "
                     f"columns: {', '.join(columns)}", "target")


def as_vary(vary, params: Params, need_n: bool = False, bed: bool = False) -> tuple[str, float, float, int | None]:
    """(key, min, max, n or None) of a varied parameter given as ``"KEY=MIN:MAX[:N]"`` or
    ``(KEY, MIN, MAX[, N])``, SI units; with ``need_n`` a missing N is an error; a ``bed.*`` key
    only with ``bed``."""
    if isinstance(vary, str):
        key, lo, hi, n = parse_vary(vary, params, bed=bed)
    elif isinstance(vary, (tuple, list)) and len(vary) in (3, 4) and isinstance(vary[0], str):
        shown = f"{vary[0]}=" + ":".join(str(v) for v in vary[1:])  # in messages only: the values stay numbers
        key, lo, hi, n = check_vary(vary[0], vary[1], vary[2], vary[3] if len(vary) == 4 else None, params, shown,
                                    bed=bed)
    else:
        raise ParamError(f"vary = {vary!r}: expected 'KEY=MIN:MAX' or (KEY, MIN, MAX), e.g. "
                         "'panels.slack=0:0.03' (SI units)", "vary")
    if need_n and n is None:
        raise ParamError(f"vary = {vary!r}: a map needs the number of values N, e.g. {key}={lo:g}:{hi:g}:20", "vary")
    return key, lo, hi, n


def as_scatters(scatter, params: Params, bed: bool = False) -> list[Scatter]:
    """The :class:`Scatter` list of ``{KEY: SPREAD}``, ``["KEY=SPREAD", ...]`` or Scatter objects (a
    ``bed.*`` key only with ``bed``)."""
    if isinstance(scatter, (Scatter, str)):
        scatter = [scatter]
    if isinstance(scatter, dict):
        return [check_scatter(k, v, params, f"{k}={v}", bed) for k, v in scatter.items()]
    try:
        items = list(scatter)
    except TypeError:
        items = None
    if items is None or not all(isinstance(s, (Scatter, str)) for s in items):
        raise ParamError(f"scatter = {scatter!r}: expected {{KEY: SPREAD}}, e.g. {{'screen.k2x': '10%'}}, "
                         "or a list of 'KEY=SPREAD'", "scatter")
    if not bed:
        for s in items:
            if isinstance(s, Scatter):
                check_orbit_key(s.key)
    return [s if isinstance(s, Scatter) else parse_scatter(s, params, bed) for s in items]
