"""The checks of a Python call's arguments, written once: the command line's rules and messages.

Every public function that takes a frequency, a duration, a count or a grid checks it here, so
that a wrong value is one :class:`~vffs_mj.errors.ParamError` naming the value and what is
allowed, in Python as on the command line (where it is exit 2), never a raw ``TypeError`` or a
silently odd result. The parameters themselves are checked where a :class:`~vffs_mj.params.Params`
is made (:func:`vffs_mj.params.validate`).

This module imports the errors only.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ParamError

__all__ = ["MAX_OMEGA", "number", "frequency", "frequencies", "positive", "integer", "grid"]

MAX_OMEGA = 1.0e4
"""Highest excitation frequency a call takes [rad/s] (1.6 kHz: a hundred times a screen's)."""


def number(value, name: str, unit: str) -> float:
    """A finite real number (not a bool) in ``unit``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParamError(f"{name} = {value!r}: must be a number [{unit}]", name)
    value = float(value)
    if not math.isfinite(value):
        raise ParamError(f"{name} = {value!r}: must be a finite number [{unit}]", name)
    return value


def frequency(value, name: str = "omega", high: float = MAX_OMEGA) -> float:
    """A frequency [rad/s]: a finite number in (0, ``high``]."""
    value = number(value, name, "rad/s")
    if not 0.0 < value <= high:
        raise ParamError(f"{name} = {value:g}: must be > 0 and <= {high:g} [rad/s]", name)
    return value


def frequencies(values, name: str = "omega", high: float = MAX_OMEGA) -> np.ndarray:
    """A grid of frequencies [rad/s]: a non-empty 1-D sequence of :func:`frequency` values."""
    grid_ = grid(values, name, "rad/s")
    bad = grid_[(grid_ <= 0) | (grid_ > high)]
    if bad.size:
        raise ParamError(f"{name}: {bad[0]:g} is not a frequency > 0 and <= {high:g} [rad/s]", name)
    return grid_


def grid(values, name: str, unit: str = "SI") -> np.ndarray:
    """A non-empty 1-D array of finite numbers (a parameter's or a frequency's grid)."""
    if isinstance(values, (str, bytes)):
        raise ParamError(f"{name} = {values!r}: must be numbers [{unit}]", name)
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParamError(f"{name} = {values!r}: must be numbers [{unit}]", name) from None
    arr = np.atleast_1d(arr)
    if arr.ndim != 1 or arr.size == 0:
        raise ParamError(f"{name}: give at least one value (a 1-D sequence of numbers [{unit}])", name)
    if not np.all(np.isfinite(arr)):
        raise ParamError(f"{name}: {float(arr[~np.isfinite(arr)][0]):g} is not a finite number [{unit}]", name)
    return arr


def positive(value, name: str, unit: str, high: float | None = None) -> float:
    """A finite number > 0 (and <= ``high``) in ``unit``."""
    value = number(value, name, unit)
    if value <= 0 or (high is not None and value > high):
        allowed = f"> 0 and <= {high:g}" if high is not None else "> 0"
        raise ParamError(f"{name} = {value:g}: must be {allowed} [{unit}]", name)
    return value


def integer(value, name: str, low: int, high: int | None = None) -> int:
    """An integer in [low, high] (a float that is not a whole number is refused, not rounded)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            value = int(value)
        else:
            raise ParamError(f"{name} = {value!r}: must be an integer", name)
    value = int(value)
    if value < low or (high is not None and value > high):
        allowed = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise ParamError(f"{name} = {value}: must be {allowed}", name)
    return value
