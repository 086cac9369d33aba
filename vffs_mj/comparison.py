"""Time marching against the analytic solution: per point, the nearest analytic branch and the difference."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .analytic import solve_at_frequency
from .files import write_table
from .results import SweepResult, to_pandas

__all__ = ["Comparison", "compare", "COMPARE_COLUMNS"]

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
)
"""Columns of ``compare.csv``: ``B*_diff_pct = 100 (time marching - analytic) / analytic`` with the
stable analytic solution at the same frequency that is nearest in B2 (the branch the sweep is on);
``analytic_solutions`` counts the analytic solutions at that frequency (3 where multi-valued)."""


@dataclass(frozen=True)
class Comparison:
    """Per time-marching point: the nearest analytic solution and the differences."""

    result: SweepResult
    rows: tuple[dict, ...]

    def to_csv(self, path: str | Path) -> Path:
        """Write ``compare.csv`` (:data:`COMPARE_COLUMNS`)."""
        return write_table(path, COMPARE_COLUMNS, self.rows)

    def largest(self, method: str | None = None, multivalued: bool = False, key: str = "B2_diff_pct"):
        """The row with the largest |difference| among single- (or multi-) valued points."""
        rows = [r for r in self.rows if r["multivalued"] == multivalued and (method is None or r["method"] == method)]
        rows = [r for r in rows if np.isfinite(r[key])]
        if not rows:
            return None
        return max(rows, key=lambda r: abs(r[key]))

    def summary_lines(self) -> list[str]:
        lines = []
        for method in sorted({r["method"] for r in self.rows}):
            for multi, where in ((False, "single-valued"), (True, "multi-valued")):
                parts = []
                for key in ("B1_diff_pct", "B2_diff_pct"):
                    r = self.largest(method, multi, key)
                    if r is not None:
                        parts.append(f"{key[:2]} {r[key]:+.2f} % at {r['omega_rad_s']:.1f} rad/s ({r['direction']})")
                if parts:
                    lines.append(f"{method} vs analytic, largest difference where {where}: " + "; ".join(parts))
                elif multi:
                    lines.append(f"{method} vs analytic: the analytic curve is single-valued over the whole grid")
        return lines

    def plot(self, ax=None):
        """(a) B1, (b) B2 of every method with the analytic curve, (c) differences in %; returns the figure."""
        from .plotting import plot_comparison

        return plot_comparison(self, axes=ax)

    def to_pandas(self):
        """The rows of ``compare.csv`` as a pandas DataFrame (needs pandas)."""
        return to_pandas(COMPARE_COLUMNS, self.rows)


def compare(result: SweepResult) -> Comparison:
    """Compare every time-marching curve of ``result`` with the analytic solution at its frequencies."""
    rows = []
    params = result.params
    for c in result.curves:
        if c.method == "analytic":
            continue
        sol = solve_at_frequency(c.omega, params)
        nsol = np.sum(np.isfinite(sol.B2), axis=1)
        dist = np.abs(sol.B2 - c.B2[:, None])
        # Solutions come sorted by B2; where there are three (or five), the ones in between
        # (odd positions) lie on the unstable middle branch, which no sweep can follow.
        middle = (np.arange(sol.B2.shape[1])[None, :] % 2 == 1) & (nsol[:, None] >= 3)
        dist[middle] = np.inf
        j = np.nanargmin(np.where(np.isfinite(dist), dist, np.inf), axis=1)
        i = np.arange(len(c.omega))
        B1a, B2a = sol.B1[i, j], sol.B2[i, j]
        for k in i:
            rows.append(
                {
                    "method": c.method,
                    "direction": c.direction,
                    "omega_rad_s": float(c.omega[k]),
                    "B1_mm": float(c.B1[k] * 1e3),
                    "B2_mm": float(c.B2[k] * 1e3),
                    "B1_analytic_mm": float(B1a[k] * 1e3),
                    "B2_analytic_mm": float(B2a[k] * 1e3),
                    "B1_diff_pct": float(100 * (c.B1[k] - B1a[k]) / B1a[k]),
                    "B2_diff_pct": float(100 * (c.B2[k] - B2a[k]) / B2a[k]),
                    "B2_h1_diff_pct": float(100 * (c.B2_h1[k] - B2a[k]) / B2a[k]) if c.B2_h1 is not None else np.nan,
                    "analytic_solutions": int(nsol[k]),
                    "multivalued": bool(nsol[k] > 1),
                    "converged": bool(c.converged[k]) if c.converged is not None else True,
                }
            )
    return Comparison(result=result, rows=tuple(rows))
