"""File output: atomic writes and CSV tables (nothing here knows about plots or the command line)."""

from __future__ import annotations

import csv
import os
from importlib import resources
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

__all__ = ["MJCF_DIR", "write_atomic", "write_data_atomic", "write_table", "read_csv_rows", "format_value",
           "save_figure"]

MJCF_DIR = Path(str(resources.files("vffs_mj") / "mjcf"))
"""Folder of the MJCF models. In a checkout ``vffs_mj/mjcf`` is a link to the repository's
top-level ``mjcf/`` (the source); a wheel carries a copy as package data."""


def write_atomic(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp_path)`` and move the result onto ``path`` only if it succeeded.

    The temporary file sits next to ``path`` (``.NAME.part``) so that the final rename is atomic;
    it is removed whatever happens, so a failure never leaves a half-written file behind.

    Raises
    ------
    OSError
        With ``filename`` the final ``path`` (never the temporary name).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        # Name the user's file, not the temporary one.
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    finally:
        try:
            if tmp.exists():
                tmp.unlink()
        except OSError:
            pass
    return path


def write_data_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write text (UTF-8) or bytes to ``path`` atomically (see :func:`write_atomic`)."""

    def write(tmp: Path):
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            tmp.write_text(data, encoding="utf-8")

    return write_atomic(path, write)


def read_csv_rows(path: str | Path, what: str = "") -> list[list[str]]:
    """Every row of a CSV file (the header first), as lists of strings.

    Raises
    ------
    ParamError
        One line, ``{what}'{path}' does not exist`` or ``... cannot be read: reason``.
    """
    from .errors import ParamError

    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            return list(csv.reader(fh))
    except FileNotFoundError:
        raise ParamError(f"{what}'{path}' does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or type(exc).__name__
        raise ParamError(f"{what}'{path}' cannot be read: {reason}") from None


def format_value(v) -> str:
    """A table cell: booleans as true/false, floats to 6 significant digits, NaN as empty."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v)).lower()
    if isinstance(v, (float, np.floating)):
        return "" if not np.isfinite(v) else f"{v:.6g}"
    return str(v)


def write_table(path: str | Path, columns: Sequence[str], rows: Iterable[Mapping]) -> Path:
    """Write ``rows`` (mappings; missing keys empty) as CSV with ``columns``, atomically.

    Values that are already strings are written as they are; others go through
    :func:`format_value`.
    """
    columns = list(columns)

    def write(tmp: Path):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(columns)
            for row in rows:
                w.writerow([v if isinstance(v, str) else format_value(v)
                            for v in (row.get(c, "") for c in columns)])

    return write_atomic(path, write)


def save_figure(fig, path: str | Path, dpi: int = 130) -> Path:
    """Save a matplotlib figure as PNG atomically (the figure stays open: the caller owns it)."""
    return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"))


def write_plot(result, path: str | Path, dpi: int = 130) -> Path:
    """Draw ``result.plot()``, save it as PNG atomically and close the figure (a result's ``write``)."""
    import matplotlib.pyplot as plt

    fig = result.plot()
    try:
        return save_figure(fig, path, dpi=dpi)
    finally:
        plt.close(fig)
