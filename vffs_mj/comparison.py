"""The methods against each other: per point, the nearest stable analytic and exact periodic solution."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParamError
from .linearization import analytic_curve
from .protocol import Result
from .results import Curve, SweepResult
from .screens import as_screen

__all__ = ["Comparison", "compare", "COMPARE_COLUMNS", "analytic_solutions"]

COMPARE_COLUMNS = (
    "method",
    "direction",
    "omega_rad_s",
    "B1_mm",
    "B2_mm",
    "B1_analytic_mm",
    "B2_analytic_mm",
    "B1_diff_pct",
    "B2_diff_pct",
    "B2_h1_diff_pct",
    "analytic_solutions",
    "multivalued",
    "converged",
    "B1_periodic_mm",
    "B2_periodic_mm",
    "B1_periodic_diff_pct",
    "B2_periodic_diff_pct",
    "B2_h1_periodic_diff_pct",
    "periodic_solutions",
)
"""Columns of ``compare.csv``, one row per point of a method: ``B*_diff_pct = 100 (method -
analytic) / analytic`` with the stable analytic (equivalent-linearization) solution at the same
frequency that is nearest in B2 (the branch the point is on); ``B*_periodic_diff_pct`` the same
against the nearest stable exact periodic orbit (``B2_h1_periodic_diff_pct``: first harmonic
against first harmonic). ``analytic_solutions`` and ``periodic_solutions`` count the solutions
at that frequency (3 where multi-valued). Rows of ``method=analytic`` (each stable analytic
solution at each grid frequency) carry only the periodic columns."""


@dataclass(frozen=True)
class Comparison(Result):
    """Per point of every method: the nearest stable analytic and periodic solutions, differences.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``compare.csv``
    (:data:`COMPARE_COLUMNS`) and ``compare.png``. Made by :func:`compare`; each parameter is
    kept as the attribute of the same name.

    Parameters
    ----------
    result : SweepResult
        The sweep whose methods are compared.
    rows : tuple of dict
        One mapping per point, keyed by :data:`COMPARE_COLUMNS`: amplitudes in mm, differences
        in %, NaN where a reference is missing.
    """

    result: SweepResult
    rows: tuple[dict, ...]

    CSV_NAME = "compare.csv"
    PNG_NAME = "compare.png"

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``compare.csv`` (:data:`COMPARE_COLUMNS`)."""
        return COMPARE_COLUMNS

    def table_rows(self) -> list[dict]:
        """The rows of ``compare.csv``."""
        return list(self.rows)

    def __repr__(self) -> str:
        """One line: the rows and the methods compared."""
        methods = sorted({r["method"] for r in self.rows})
        return f"<Comparison: {len(self.rows)} rows of {', '.join(methods) or 'no method'}>"

    def summary(self) -> str:
        """The largest differences of each method (:meth:`summary_lines`)."""
        return "".join(line + "\n" for line in self.summary_lines())

    def largest(self, method: str | None = None, multivalued: bool | None = False, key: str = "B2_diff_pct"):
        """The row with the largest ``|difference|`` among single- (or multi-) valued points."""
        rows = [r for r in self.rows if (multivalued is None or r["multivalued"] == multivalued)
                and (method is None or r["method"] == method)]
        rows = [r for r in rows if np.isfinite(r[key])]
        if not rows:
            return None
        return max(rows, key=lambda r: abs(r[key]))

    def summary_lines(self) -> list[str]:
        """The largest differences of each method, as lines for the terminal."""
        lines = []
        for method in sorted({r["method"] for r in self.rows}):
            if method != "analytic":
                for multi, where in ((False, "single-valued"), (True, "multi-valued")):
                    parts = []
                    for key in ("B1_diff_pct", "B2_diff_pct"):
                        r = self.largest(method, multi, key)
                        if r is not None:
                            parts.append(f"{key[:2]} {r[key]:+.2f} % at {r['omega_rad_s']:.1f} rad/s ({r['direction']})")
                    if parts:
                        lines.append(f"{method} vs analytic, largest difference where {where}: " + "; ".join(parts))
                    elif multi and any(np.isfinite(r["B2_diff_pct"]) for r in self.rows if r["method"] == method):
                        lines.append(f"{method} vs analytic: the analytic curve is single-valued over the whole grid")
            parts = []
            for key in ("B1_periodic_diff_pct", "B2_periodic_diff_pct"):
                r = self.largest(method, None, key)
                if r is not None:
                    where = f" ({r['direction']})" if r["direction"] else ""
                    parts.append(f"{key[:2]} {r[key]:+.2f} % at {r['omega_rad_s']:.1f} rad/s{where}")
            if parts:
                lines.append(f"{method} vs exact periodic orbits, largest difference: " + "; ".join(parts))
        return lines

    def plot(self, ax=None):
        """(a) B1, (b) B2 of every method with the reference curve, (c) differences in %; returns the figure."""
        from .plotting import plot_comparison

        return plot_comparison(self, axes=ax)


def _pct(a, b) -> float:
    return float(100 * (a - b) / b) if np.isfinite(a) and np.isfinite(b) and b != 0 else np.nan


def _periodic_table(grid: Curve | None) -> dict:
    """w -> (stable B1, B2, B2_h1 arrays, number of orbits) of the periodic grid rows."""
    table: dict = {}
    if grid is None:
        return table
    for w in np.unique(grid.omega):
        at = grid.omega == w
        st = at & grid.stable
        table[float(w)] = (grid.B1[st], grid.B2[st], grid.B2_h1[st], int(np.sum(at)))
    return table


def analytic_solutions(params, omegas):
    """Every equivalent-linearization solution at each frequency of ``omegas``, from the screen's analytic
    curve (:func:`vffs_mj.linearization.analytic_curve`, which holds every grid frequency's
    solutions): arrays (n, k) of B1, B2 [m] sorted by B2 and NaN-padded, and their ``stable`` flags
    (False on the middle branch and in the padding)."""
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    uniq = np.unique(omegas)
    curve = analytic_curve(as_screen(params), uniq)
    found = []
    for w in omegas:
        at = np.nonzero(np.isclose(curve.omega, w, rtol=1e-12, atol=0.0))[0]
        at = at[np.argsort(curve.B2[at], kind="stable")]
        keep = [a for k, a in enumerate(at) if k == 0 or not np.isclose(curve.B2[a], curve.B2[at[k - 1]], rtol=1e-9)]
        found.append(keep)
    width = max(1, max(len(f) for f in found))
    B1, B2 = np.full((len(omegas), width), np.nan), np.full((len(omegas), width), np.nan)
    stable = np.zeros((len(omegas), width), dtype=bool)
    for i, rows in enumerate(found):
        B1[i, :len(rows)], B2[i, :len(rows)] = curve.B1[rows], curve.B2[rows]
        stable[i, :len(rows)] = True if curve.stable is None else np.asarray(curve.stable)[rows]
        if len(rows) >= 3 and curve.stable is None:  # no flags: the odd ones between lie on the middle branch
            stable[i, 1:len(rows):2] = False
    return B1, B2, stable


def _nearest(table: dict, w: float, B2: float):
    entry = table.get(float(w))
    if entry is None or not len(entry[1]):
        return np.nan, np.nan, np.nan, (entry[3] if entry else 0)
    b1, b2, h1, count = entry
    j = int(np.argmin(np.abs(b2 - B2)))
    return b1[j], b2[j], h1[j], count


def compare(result: SweepResult) -> Comparison:
    """Compare every point of every method with the analytic solution and the exact periodic orbits.

    The reference at a point is the stable solution at the same frequency nearest in B2: where
    the curve is multi-valued, the branch the point is on (the unstable middle branch is never
    the reference).

    Parameters
    ----------
    result : SweepResult
        A sweep with at least one method. The analytic reference is computed from
        ``result.params`` whether or not the analytic method ran; the periodic columns need the
        ``periodic`` method's ``grid`` curve and are NaN without it.

    Returns
    -------
    Comparison
        One row per point of every method other than ``analytic`` and ``periodic`` (the time
        marching, ``mujoco-periodic``) and, with periodic orbits, one per stable analytic solution
        at each grid frequency (:data:`COMPARE_COLUMNS`).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> result = vf.sweep(vf.Params.preset("paper"), method="all")  # doctest: +SKIP
    >>> print(vf.compare(result).summary())  # doctest: +SKIP
    """
    if not isinstance(result, SweepResult) or not result.curves:
        raise ParamError(f"compare: {'the sweep holds no curve' if isinstance(result, SweepResult) else repr(result)}; "
                         "give a vf.sweep result with one method or more", "result")
    params = result.params
    periodic = _periodic_table(result.curve("periodic", "grid"))
    screen = as_screen(params)
    rows = []
    for c in result.curves:
        if c.method == "periodic":
            continue
        if c.method == "analytic":
            if not periodic:
                continue
            # The analytic solutions at the periodic grid's frequencies, each against the orbits.
            w_grid = np.array(sorted(periodic))
            A1, A2, st = analytic_solutions(screen, w_grid)
            nsol = np.sum(np.isfinite(A2), axis=1)
            for i, w in enumerate(w_grid):
                for j in range(nsol[i]):
                    if not st[i, j]:  # the unstable middle branch
                        continue
                    b1, b2 = A1[i, j], A2[i, j]
                    p1, p2, ph1, pn = _nearest(periodic, w, b2)
                    rows.append({"method": "analytic", "direction": "", "omega_rad_s": float(w),
                                 "B1_mm": b1 * 1e3, "B2_mm": b2 * 1e3, "B1_analytic_mm": b1 * 1e3,
                                 "B2_analytic_mm": b2 * 1e3, "B1_diff_pct": np.nan, "B2_diff_pct": np.nan,
                                 "B2_h1_diff_pct": np.nan, "analytic_solutions": int(nsol[i]),
                                 "multivalued": bool(nsol[i] > 1), "converged": True,
                                 "B1_periodic_mm": p1 * 1e3, "B2_periodic_mm": p2 * 1e3,
                                 "B1_periodic_diff_pct": _pct(b1, p1), "B2_periodic_diff_pct": _pct(b2, p2),
                                 "B2_h1_periodic_diff_pct": _pct(b2, ph1), "periodic_solutions": pn})
            continue
        # The analytic reference comes from the parameters, whether or not the analytic method ran.
        n = len(c.omega)
        A1, A2, st = analytic_solutions(screen, c.omega)
        nsol = np.sum(np.isfinite(A2), axis=1)
        dist = np.abs(A2 - c.B2[:, None])
        # The unstable middle branch, which no sweep can follow, is never the reference.
        dist[~st] = np.inf
        j = np.argmin(np.where(np.isfinite(dist), dist, np.inf), axis=1)
        B1a, B2a = A1[np.arange(n), j], A2[np.arange(n), j]
        for k in range(n):
            p1, p2, ph1, pn = _nearest(periodic, c.omega[k], c.B2[k])
            h1 = c.B2_h1[k] if c.B2_h1 is not None else np.nan
            rows.append({
                "method": c.method,
                "direction": c.direction,
                "omega_rad_s": float(c.omega[k]),
                "B1_mm": float(c.B1[k] * 1e3),
                "B2_mm": float(c.B2[k] * 1e3),
                "B1_analytic_mm": float(B1a[k] * 1e3),
                "B2_analytic_mm": float(B2a[k] * 1e3),
                "B1_diff_pct": _pct(c.B1[k], B1a[k]),
                "B2_diff_pct": _pct(c.B2[k], B2a[k]),
                "B2_h1_diff_pct": _pct(h1, B2a[k]),
                "analytic_solutions": int(nsol[k]),
                "multivalued": bool(nsol[k] > 1),
                "converged": bool(c.converged[k]) if c.converged is not None else True,
                "B1_periodic_mm": p1 * 1e3,
                "B2_periodic_mm": p2 * 1e3,
                "B1_periodic_diff_pct": _pct(c.B1[k], p1),
                "B2_periodic_diff_pct": _pct(c.B2[k], p2),
                "B2_h1_periodic_diff_pct": _pct(h1, ph1),
                "periodic_solutions": pn if periodic else "",
            })
    return Comparison(result=result, rows=tuple(rows))
