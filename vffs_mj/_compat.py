"""The former flat module paths (``vffs_mj.continuation``, ``vffs_mj.design``, ...), kept for one release.

Each is a thin alias module registered in ``sys.modules`` when the package loads, so that importing
one finds it there and never sets a package attribute: ``vffs_mj.design`` stays the function of
the same name, and ``import vffs_mj.design`` still gives the old module's names. Every name taken
through an alias warns once per use with a ``DeprecationWarning`` naming the new path.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings

__all__ = ["ALIASES", "SUBPACKAGES", "install", "alias"]

ALIASES = {
    "frequency_sweep": "sweeps",
    "periodic": "exact.periodic",
    "operating": "exact.operating",
    "continuation": "exact.continuation",
    "steady": "marching.steady",
    "newmark": "marching.newmark",
    "shooting": "marching.shooting",
    "reference": "marching.reference",
    "model": "mj.model",
    "mujoco_engine": "mj.engine",
    "mujoco_periodic": "mj.periodic",
    "exciter": "machine.exciter",
    "measure": "machine.measurement",
    "design": "sizing.targets",
    "design_map": "sizing.maps",
    "robust": "sizing.robustness",
    "parameter_curve": "sizing.parameter_curves",
    "fit": "calibration.fitting",
    "recording": "output.rerun",
}
"""Former module name (under vffs_mj) -> its module now."""

SUBPACKAGES = ("exact", "marching", "mj", "machine", "sizing", "calibration", "output")

_PACKAGE = __name__.rpartition(".")[0]


class _Alias(types.ModuleType):
    """A former module path: forwards every attribute to the module now, with a warning."""

    def __init__(self, old: str, new: str):
        super().__init__(f"{_PACKAGE}.{old}", f"Deprecated alias of {_PACKAGE}.{new}.")
        self.__dict__["_target"] = f"{_PACKAGE}.{new}"

    def __getattr__(self, name: str):
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        target = self.__dict__["_target"]
        warnings.warn(f"{self.__name__} is deprecated: use {target} (or the top-level vffs_mj.{name} where "
                      "it is one)", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(target), name)

    def __dir__(self):
        return dir(importlib.import_module(self.__dict__["_target"]))


_MODULES: dict[str, _Alias] = {}


def alias(old: str) -> _Alias:
    """The alias module of the former path ``vffs_mj.<old>``."""
    if old not in _MODULES:
        _MODULES[old] = _Alias(old, ALIASES[old])
    return _MODULES[old]


def install() -> None:
    """Register every alias in ``sys.modules`` (called once, when the package loads)."""
    for old in ALIASES:
        sys.modules.setdefault(f"{_PACKAGE}.{old}", alias(old))
