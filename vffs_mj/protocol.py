"""The result protocol: what every result object of vffs-mj does, whatever computed it.

A result holds its arrays in SI units and presents itself in the same six ways:

``plot(ax=None)``
    Draws into the caller's axes, or a new figure, and returns the figure. It writes nothing.
``to_pandas()``
    Its main table as a pandas DataFrame, each column in its own dtype (floats with NaN for an
    empty cell, integers, booleans; text only for labels). Needs pandas, which vffs-mj does not
    install itself.
``to_csv(path)``
    The same table as CSV, written atomically, in the units of the column names (``B2_mm``).
``write(out, plot=True)``
    Every file the command line writes for the result, into the folder ``out``. It returns the
    paths. The command line only calls ``write``. Without ``plot`` no figure is drawn, and a
    figure left in ``out`` from an earlier run is removed, because it would not match the files
    written now.
``summary()``
    The text the command line prints for the result.
``repr()``
    One line saying what the result holds (method, points, range), never its arrays.

:class:`Result` provides ``to_pandas``, ``to_csv`` and ``write`` from ``table_columns()``,
``table_rows()`` and the file names in ``CSV_NAME`` and ``PNG_NAME``. A class with more files
adds them in ``other_files(out)``. Each result class defines its own ``plot``, ``summary`` and
``__repr__``. :data:`RESULT_CLASSES` lists every result class by its import path, and the test
suite checks all of them against the protocol.

This module imports only :mod:`vffs_mj.files`.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .files import write_plot, write_table

__all__ = ["Result", "ResultProtocol", "RESULT_CLASSES", "to_pandas", "array_to_pandas", "typed_column"]

RESULT_CLASSES = (
    "vffs_mj.results.SweepResult",
    "vffs_mj.results.TimeSeries",
    "vffs_mj.comparison.Comparison",
    "vffs_mj.studies.StudyResult",
    "vffs_mj.exact.periodic.PeriodicOrbit",
    "vffs_mj.exact.continuation.ContinuationResult",
    "vffs_mj.exact.continuation.SolutionsAt",
    "vffs_mj.exact.operating.OperatingPoint",
    "vffs_mj.exact.chart.OperatingChart",
    "vffs_mj.sizing.targets.DesignResult",
    "vffs_mj.sizing.maps.DesignMap",
    "vffs_mj.sizing.robustness.RobustResult",
    "vffs_mj.sizing.parameter_curves.ParameterCurve",
    "vffs_mj.calibration.result.FitResult",
    "vffs_mj.machine.run.RunResult",
    "vffs_mj.machine.measurement.Measurement",
    "vffs_mj.machine.synchronisation.SyncResult",
    "vffs_mj.particles.result.BedResult",
    "vffs_mj.particles.screen_result.ScreenBedResult",
    "vffs_mj.sizing.bed_studies.BedMap",
    "vffs_mj.sizing.bed_studies.BedRobust",
    "vffs_mj.panel.studies.SpectrumStudy",
    "vffs_mj.panel.studies.StiffnessStudy",
    "vffs_mj.panel.studies.PanelOperating",
    "vffs_mj.screens.modes.Modes",
)
"""Every result class, as ``module.Class``. The protocol test walks this list and checks that it
names every class the package exports whose name ends in ``Result``."""


@runtime_checkable
class ResultProtocol(Protocol):
    """The methods of the result protocol (see the module's docstring).

    A ``typing.Protocol`` checkable at run time: ``isinstance(result, ResultProtocol)`` says
    whether an object has the five methods (not what they do). Every class of
    :data:`RESULT_CLASSES` has them.
    """

    def plot(self, ax=None):
        """Draw into ``ax`` (the caller's axes) or a new figure and return the figure; write nothing."""
        ...

    def to_pandas(self):
        """The main table as a pandas DataFrame, each column in its own dtype (needs pandas)."""
        ...

    def to_csv(self, path: str | Path) -> Path:
        """Write the main table to ``path`` as CSV, atomically, and return the path."""
        ...

    def write(self, out: str | Path, plot: bool = True) -> list[Path]:
        """Write every file the command line writes for the result into ``out``; return the paths."""
        ...

    def summary(self) -> str:
        """The text the command line prints for the result."""
        ...


class Result:
    """Base of the result classes: ``to_pandas``, ``to_csv`` and ``write`` from the table.

    A subclass gives ``CSV_NAME`` and ``PNG_NAME`` (the files ``write`` makes). It also gives
    ``table_columns()`` and ``table_rows()``. By default these are ``self.columns`` and
    ``self.rows()``. Cells may be Python values or text that is already formatted.
    """

    CSV_NAME: ClassVar[str] = ""
    PNG_NAME: ClassVar[str] = ""
    PNG_DPI: ClassVar[int] = 130

    def table_columns(self) -> tuple[str, ...]:
        """The columns of the main table (of ``to_csv`` and ``to_pandas``)."""
        return tuple(self.columns)

    def table_rows(self) -> list[dict]:
        """The rows of the main table, as mappings from column to cell."""
        return list(self.rows())

    def to_pandas(self):
        """The main table as a pandas DataFrame with numeric columns (needs pandas)."""
        return to_pandas(self.table_columns(), self.table_rows())

    def to_csv(self, path: str | Path) -> Path:
        """Write the main table to ``path`` as CSV, atomically; returns the path."""
        return write_table(path, self.table_columns(), self.table_rows())

    HTML_ROWS: ClassVar[int] = 10

    def _repr_html_(self) -> str:
        """A notebook's view: the one-line ``repr``, then the main table (its first and last
        ``HTML_ROWS // 2`` rows when longer), as pandas and xarray show theirs."""
        import html

        columns = self.table_columns()
        rows = list(self.table_rows())
        half = self.HTML_ROWS // 2
        shown = rows if len(rows) <= self.HTML_ROWS else [*rows[:half], None, *rows[-half:]]

        def cell(value) -> str:
            if value is None or (isinstance(value, float) and value != value):
                return ""
            return html.escape(f"{value:.6g}" if isinstance(value, float) else str(value))

        head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
        body = []
        for row in shown:
            if row is None:
                body.append(f"<tr><td colspan='{len(columns)}'>... {len(rows) - 2 * half} more rows ...</td></tr>")
            else:
                body.append("<tr>" + "".join(f"<td>{cell(row.get(c))}</td>" for c in columns) + "</tr>")
        return (f"<div><p><code>{html.escape(repr(self))}</code> ({len(rows)} rows; <code>.to_pandas()</code> has "
                f"them all)</p><div style='overflow-x:auto'><table><thead><tr>{head}</tr></thead><tbody>"
                + "".join(body) + "</tbody></table></div></div>")

    def other_files(self, out: Path) -> list[Path]:
        """Files that ``write`` adds besides the main table and the figure (none by default)."""
        return []

    def write(self, out: str | Path, plot: bool = True) -> list[Path]:
        """Write ``CSV_NAME``, the other files and, with ``plot``, ``PNG_NAME`` into ``out``.

        Returns the paths written. Without ``plot``, a figure left from an earlier run is removed.
        """
        out = Path(out)
        written = [self.to_csv(out / self.CSV_NAME), *self.other_files(out)]
        png = out / self.PNG_NAME
        if plot:
            written.append(write_plot(self, png, dpi=self.PNG_DPI))
        else:
            png.unlink(missing_ok=True)
        return written

    def summary(self) -> str:
        """The text the command line prints for this result."""
        raise NotImplementedError(f"{type(self).__name__}.summary")


def typed_column(values):
    """One column of table cells, as text written to CSV or as Python values, in its own dtype.

    The dtype is bool for ``true``/``false``, int64 for whole numbers, float (NaN for an empty
    cell) for other numbers, and object (text) otherwise.
    """

    def empty(v):
        return v is None or v == "" or (isinstance(v, float) and v != v)

    full = [v for v in values if not empty(v)]
    if not full:
        return np.full(len(values), np.nan)
    if all(isinstance(v, (bool, np.bool_)) or v in ("true", "false") for v in full):
        if len(full) == len(values):
            return np.array([v is True or v == "true" or (isinstance(v, np.bool_) and bool(v)) for v in values])
        return np.array([np.nan if empty(v) else float(v is True or v == "true") for v in values])
    try:
        nums = [np.nan if empty(v) else float(v) for v in values]
    except (TypeError, ValueError):
        return np.array(["" if empty(v) else str(v) for v in values], dtype=object)
    if len(full) == len(values) and all(isinstance(v, (int, np.integer)) or (isinstance(v, str) and v.lstrip("-").isdigit())
                                        for v in full):
        return np.array([int(v) for v in values], dtype=np.int64)
    return np.array(nums, dtype=float)


def to_pandas(columns, rows):
    """A pandas DataFrame of ``rows`` (mappings) with ``columns``, each column in its own dtype.

    Raises
    ------
    ImportError
        With a one-line hint when pandas is not installed.
    """
    pd = _pandas()
    rows = list(rows)
    return pd.DataFrame({c: typed_column([r.get(c) for r in rows]) for c in columns}, columns=list(columns))


def _pandas():
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("to_pandas() needs pandas, which vffs-mj does not install: pip install pandas") from None
    return pd


def array_to_pandas(columns, table: np.ndarray):
    """A pandas DataFrame of a float array (rows: samples) with ``columns`` (a time series)."""
    return _pandas().DataFrame(np.asarray(table, dtype=float), columns=list(columns))
