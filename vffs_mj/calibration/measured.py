"""Measured amplitude-frequency curves: the points a fit is made to, and reading them from CSV.

This module imports errors, files and params only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParamError, warn
from ..files import read_csv_rows

__all__ = ["MeasuredCurve", "read_measured", "as_measured", "measured_from_rows"]

_REQUIRED = ("omega_rad_s", "B1_mm", "B2_mm")


@dataclass(frozen=True)
class MeasuredCurve:
    """Measured amplitude-frequency points.

    Made by :func:`read_measured` (or directly, from arrays in SI units); each parameter is kept
    as the attribute of the same name, and the constructor checks them.

    Parameters
    ----------
    omega : ndarray
        Excitation frequency [rad/s].
    direction : ndarray of str
        ``up`` or ``down``: the sweep each point comes from (``up`` where the file says none).
    B1, B2 : ndarray
        Amplitudes of x1 and x2 [m].
    method : str
        The ``method`` of the rows taken from a file with several, or ``""``.
    source : str
        The file read, or ``""``.

    Raises
    ------
    ParamError
        For fewer than two points, arrays of different lengths, a frequency or amplitude that is
        not a finite number > 0, or a direction other than ``up`` and ``down``.

    Examples
    --------
    >>> import numpy as np
    >>> import vffs_mj as vf
    >>> w = np.array([90.0, 100.0, 110.0])
    >>> data = vf.MeasuredCurve(omega=w, direction=np.array(["up"] * 3, dtype=object),
    ...                         B1=np.array([2e-3, 2.2e-3, 3e-3]), B2=np.array([1.2e-2, 1.7e-2, 2.5e-2]))
    """

    omega: np.ndarray
    direction: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    method: str = ""
    source: str = ""

    def __post_init__(self):
        n = len(self.omega)
        if n < 2:
            raise ParamError(f"{self._where()}{n} measured point(s): a fit needs at least 2")
        for name in ("direction", "B1", "B2"):
            if len(getattr(self, name)) != n:
                raise ParamError(f"{self._where()}{name} has {len(getattr(self, name))} values, omega {n}")
        for name, arr in (("omega_rad_s", self.omega), ("B1", self.B1), ("B2", self.B2)):
            bad = ~(np.isfinite(arr) & (arr > 0))
            if bad.any():
                i = int(np.argmax(bad))
                raise ParamError(f"{self._where()}{name} = {float(arr[i])!r} [SI] at point {i + 1}: must be a finite number > 0")
        bad = ~np.isin(self.direction, ("up", "down"))
        if bad.any():
            raise ParamError(f"{self._where()}direction '{self.direction[np.argmax(bad)]}': allowed: up, down")

    def _where(self) -> str:
        return f"{self.source}: " if self.source else ""

    def __len__(self) -> int:
        return len(self.omega)


def read_measured(path: str | Path, method: str | None = None) -> MeasuredCurve:
    """Read measured points from a CSV with ``omega_rad_s,B1_mm,B2_mm`` (``direction``, ``method`` optional).

    Parameters
    ----------
    path : str or Path
        A file of ``vffs measure`` or ``vffs sweep`` (``sweep.csv``), or any CSV with these columns.
    method : str, optional
        Take the rows of this ``method``. By default: ``measured`` if the file has such rows, else
        the only method, else the first time-marching method (``mujoco``, ``newmark``), else the
        first method of the file.

    Returns
    -------
    MeasuredCurve
        The points of that method, amplitudes converted from mm to m; for the exact periodic
        method, its stable ``grid`` rows where one orbit is stable.

    Raises
    ------
    ParamError
        For a missing or unreadable file, a missing column, a value that is not a number, an
        amplitude or frequency that is not > 0, an unknown direction or fewer than two points.

    Warns
    -----
    VffsWarning
        For the exact periodic method's rows: frequencies where two orbits are stable are left
        out (a steady measurement cannot say which was measured).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> data = vf.read_measured("sweep.csv", method="mujoco")  # doctest: +SKIP
    """
    path = Path(path)
    table = read_csv_rows(path, "measured file ")
    # As csv.DictReader reads: blank lines skipped, missing fields None.
    header = table[0] if table else []
    rows = [{h: (r[i] if i < len(r) else None) for i, h in enumerate(header)} for r in table[1:] if r]
    return measured_from_rows(rows, method, path)


def as_measured(data, method: str | None = None) -> MeasuredCurve:
    """The measured points of ``data``: a :class:`MeasuredCurve`, the path of a CSV
    (:func:`read_measured`), or a :class:`~vffs_mj.results.SweepResult` (its rows, as its
    ``sweep.csv`` would be read)."""
    if isinstance(data, MeasuredCurve):
        return data
    if isinstance(data, (str, Path)):
        return read_measured(data, method)
    if hasattr(data, "curves") and hasattr(data, "rows"):
        return measured_from_rows([{k: v if isinstance(v, str) else str(v) for k, v in r.items()} for r in data.rows()],
                                  method, "the sweep")
    raise ParamError(f"data = {type(data).__name__}: expected a MeasuredCurve, a CSV path or a SweepResult", "data")


def measured_from_rows(rows: list[dict], method: str | None, path) -> MeasuredCurve:
    """The measured points of table rows (text cells, the columns of ``sweep.csv``); ``path``
    names where they come from in messages (see :func:`read_measured`)."""
    columns = set(rows[0]) if rows else set()
    missing = [c for c in _REQUIRED if c not in columns]
    if missing:
        if not rows:
            raise ParamError(f"{path}: no data rows (expected columns {','.join(_REQUIRED)})")
        raise ParamError(f"{path}: missing column(s) {', '.join(missing)}; needs {','.join(_REQUIRED)} "
                         "(direction, method optional)")
    methods = list(dict.fromkeys((r.get("method") or "").strip() for r in rows)) if "method" in columns else [""]
    if method is None:
        for choice in ("measured", "mujoco", "newmark"):
            if choice in methods:
                method = choice
                break
        else:
            method = methods[0]
    elif method not in methods:
        raise ParamError(f"{path}: no rows of method '{method}'; the file has: {', '.join(m or '(none)' for m in methods)}")
    if "method" in columns:
        rows = [r for r in rows if (r.get("method") or "").strip() == method]
    rows = _steady_rows(rows, path)

    def number(r, i, col):
        text = (r.get(col) or "").strip()
        try:
            return float(text)
        except ValueError:
            raise ParamError(f"{path}: {col} '{text}' in data row {i + 1} is not a number") from None

    values = {}
    for col in _REQUIRED:
        values[col] = np.array([number(r, i, col) for i, r in enumerate(rows)])
        bad = ~(np.isfinite(values[col]) & (values[col] > 0))
        if bad.any():
            i = int(np.argmax(bad))
            raise ParamError(f"{path}: {col} = {rows[i][col].strip()} in data row {i + 1}: must be a finite number > 0")
    omega, B1, B2 = values["omega_rad_s"], values["B1_mm"] * 1e-3, values["B2_mm"] * 1e-3
    direction = np.array([(r.get("direction") or "").strip() or "up" for r in rows], dtype=object)
    return MeasuredCurve(omega=omega, direction=direction, B1=B1, B2=B2, method=method, source=str(path))


def _steady_rows(rows, path):
    """The exact periodic method's rows as a steady measurement: its ``direction=grid`` rows (every
    orbit at each grid frequency; the continued curve's rows, direction empty, left out), the
    stable ones, at the frequencies where one orbit is stable. Where two are, a steady measurement
    cannot say which was measured: those frequencies are left out, with a warning. Other files
    pass unchanged."""
    if not any((r.get("direction") or "").strip() == "grid" for r in rows):
        return rows
    grid = [r for r in rows if (r.get("direction") or "").strip() == "grid"
            and (r.get("stable") or "true").strip().lower() == "true"]
    by_omega: dict[str, list] = {}
    for r in grid:
        by_omega.setdefault((r.get("omega_rad_s") or "").strip(), []).append(r)
    single = [dict(group[0], direction="up") for group in by_omega.values() if len(group) == 1]
    dropped = sum(1 for group in by_omega.values() if len(group) > 1)
    if dropped:
        warn(f"{path}: {dropped} frequency(ies) of the periodic rows have two stable orbits; a steady "
             "measurement cannot say which was measured, so they are left out")
    return single
