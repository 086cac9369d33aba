"""Amplitude-frequency results: curves of several methods, written as CSV, plotted, summarised."""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .params import Params

__all__ = ["Trace", "Curve", "SweepResult", "CSV_COLUMNS", "write_atomic", "write_data_atomic",
           "write_curves_csv", "prepare_dir", "prepare_file", "format_value"]

CSV_COLUMNS = (
    "method",
    "direction",
    "omega_rad_s",
    "freq_hz",
    "B1_mm",
    "B2_mm",
    "beta1_rad",
    "beta2_rad",
    "B1_h1_mm",
    "B2_h1_mm",
    "branch",
    "converged",
    "periods",
)
"""Columns of ``sweep.csv``. ``B1_mm``/``B2_mm`` are amplitudes: for time marching, half the
peak-to-peak of the last periods; ``B*_h1_mm`` and ``beta*_rad`` are the first harmonic (phase lag
behind the exciter force). ``branch`` (analytic only) is ``stable`` or ``unstable``; ``converged``
and ``periods`` (time marching only) say whether the steady-state test passed and after how many
excitation periods."""


def write_atomic(path: str | Path, write) -> Path:
    """Call ``write(tmp_path)`` and move the result onto ``path`` only if it succeeded."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def prepare_dir(path: str | Path, option: str = "--out") -> Path:
    """Create the output folder ``path`` if needed and check that it can be written.

    Called before a long computation, so that a bad ``--out`` fails at once with one line.

    Raises
    ------
    ParamError
        If ``path`` is a file, cannot be created, or is not writable.
    """
    from .params import ParamError

    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParamError(f"{option} '{path}': is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParamError(f"{option} '{path}': cannot create the folder: {exc.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ParamError(f"{option} '{path}': the folder is not writable")
    return path


def prepare_file(path: str | Path, option: str) -> Path:
    """Check that the file ``path`` can be written (its folder is created if needed)."""
    from .params import ParamError

    path = Path(path)
    if path.is_dir():
        raise ParamError(f"{option} '{path}': is a folder, not a file")
    prepare_dir(path.parent, option=f"{option} folder")
    return path


def write_data_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write text or bytes to ``path`` atomically (see :func:`write_atomic`)."""

    def write(tmp):
        if isinstance(data, bytes):
            Path(tmp).write_bytes(data)
        else:
            Path(tmp).write_text(data, encoding="utf-8")

    return write_atomic(path, write)


@dataclass(frozen=True)
class Trace:
    """Motion kept from a time-marching sweep: the last periods of every point, back to back.

    Attributes
    ----------
    time : ndarray
        Simulated time since the start of the sweep [s] (with gaps where transients were dropped).
    omega : ndarray
        Excitation frequency of each sample [rad/s].
    x1, x2 : ndarray
        Main-frame and relative displacement [m].
    """

    time: np.ndarray
    omega: np.ndarray
    x1: np.ndarray
    x2: np.ndarray


@dataclass(frozen=True)
class Curve:
    """One amplitude-frequency curve: one method, one sweep direction.

    Attributes
    ----------
    method : str
        ``analytic``, ``mujoco`` or ``newmark``.
    direction : str
        ``up``, ``down``, or ``""`` for the analytic curve (ordered along the curve instead).
    omega : ndarray
        Excitation frequency [rad/s].
    B1, B2 : ndarray
        Amplitudes of x1 and x2 [m].
    beta1, beta2 : ndarray
        Phase lags of the first harmonics behind the exciter force [rad].
    B1_h1, B2_h1 : ndarray or None
        First-harmonic amplitudes [m] (time marching only).
    stable : ndarray of bool or None
        Analytic curve: whether the point is on a stable branch.
    converged : ndarray of bool or None
        Time marching: whether the steady-state test passed before the cap.
    periods : ndarray of int or None
        Time marching: excitation periods run at the point.
    trace : Trace or None
        Time marching: the motion over the measured periods of every point (for recordings).
    """

    method: str
    direction: str
    omega: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray
    B1_h1: np.ndarray | None = None
    B2_h1: np.ndarray | None = None
    stable: np.ndarray | None = None
    converged: np.ndarray | None = None
    periods: np.ndarray | None = None
    trace: Trace | None = field(default=None, repr=False, compare=False)

    @property
    def label(self) -> str:
        return self.method if not self.direction else f"{self.method} {self.direction}"

    def peaks(self) -> dict[str, float]:
        """Largest B1 and B2 and their frequencies [m, rad/s]."""
        i, j = int(np.nanargmax(self.B1)), int(np.nanargmax(self.B2))
        return {
            "B1_peak": float(self.B1[i]),
            "B1_peak_omega": float(self.omega[i]),
            "B2_peak": float(self.B2[j]),
            "B2_peak_omega": float(self.omega[j]),
        }

    def rows(self):
        n = len(self.omega)

        def opt(arr, i, fmt):
            return "" if arr is None or not np.isfinite(arr[i]) else fmt(arr[i])

        for i in range(n):
            yield {
                "method": self.method,
                "direction": self.direction,
                "omega_rad_s": f"{self.omega[i]:.6f}",
                "freq_hz": f"{self.omega[i] / (2 * np.pi):.6f}",
                "B1_mm": f"{self.B1[i] * 1e3:.6g}",
                "B2_mm": f"{self.B2[i] * 1e3:.6g}",
                "beta1_rad": opt(self.beta1, i, lambda v: f"{v:.6f}"),
                "beta2_rad": opt(self.beta2, i, lambda v: f"{v:.6f}"),
                "B1_h1_mm": opt(self.B1_h1, i, lambda v: f"{v * 1e3:.6g}"),
                "B2_h1_mm": opt(self.B2_h1, i, lambda v: f"{v * 1e3:.6g}"),
                "branch": "" if self.stable is None else ("stable" if self.stable[i] else "unstable"),
                "converged": "" if self.converged is None else str(bool(self.converged[i])).lower(),
                "periods": "" if self.periods is None else str(int(self.periods[i])),
            }


@dataclass(frozen=True)
class SweepResult:
    """The curves of one screen, from one or several methods."""

    params: Params
    curves: tuple[Curve, ...] = field(default_factory=tuple)

    def curve(self, method: str, direction: str = "") -> Curve | None:
        for c in self.curves:
            if c.method == method and c.direction == direction:
                return c
        return None

    def to_csv(self, path: str | Path, extra: dict[str, str] | None = None) -> Path:
        """Write every curve's rows to ``path`` (columns :data:`CSV_COLUMNS` plus ``extra``)."""
        return write_curves_csv(path, [(dict(extra or {}), self)])

    def peak_table(self) -> str:
        """A short text table of the peaks of B1 and B2 of every curve."""
        out = io.StringIO()
        out.write(f"{'curve':<16} {'B1 peak [mm]':>12} {'at [rad/s]':>10} {'B2 peak [mm]':>12} {'at [rad/s]':>10}\n")
        for c in self.curves:
            p = c.peaks()
            out.write(
                f"{c.label:<16} {p['B1_peak'] * 1e3:12.3f} {p['B1_peak_omega']:10.2f}"
                f" {p['B2_peak'] * 1e3:12.3f} {p['B2_peak_omega']:10.2f}\n"
            )
        return out.getvalue()

    def plot(self, path: str | Path, title: str | None = None) -> Path:
        """Fig. 11 style: (a) B1 and (b) B2 against w, the slack length marked on (b)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, figsize=(7.5, 7.5), sharex=True, constrained_layout=True)
        styles = {
            ("mujoco", "up"): dict(marker="^", ls="none", ms=4, color="tab:blue", mfc="none"),
            ("mujoco", "down"): dict(marker="v", ls="none", ms=4, color="tab:orange", mfc="none"),
            ("newmark", "up"): dict(marker="+", ls="none", ms=5, color="tab:green"),
            ("newmark", "down"): dict(marker="x", ls="none", ms=4, color="tab:red"),
        }
        for ax, key, name in ((axes[0], "B1", "$B_1$"), (axes[1], "B2", "$B_2$")):
            for c in self.curves:
                y = getattr(c, key) * 1e3
                if c.method == "analytic":
                    plot_branches(ax, c, key, color="k", lw=1.4, label="analytic (eq. 17-19)")
                else:
                    style = styles.get((c.method, c.direction), dict(marker="o", ls="none", ms=3))
                    ax.plot(c.omega, y, label=c.label, **style)
                    if c.converged is not None and not np.all(c.converged):
                        bad = ~c.converged
                        ax.plot(c.omega[bad], y[bad], "s", ms=7, mfc="none", color="red",
                                label=f"{c.label}: not converged")
            ax.set_ylabel(f"{name} [mm]")
            ax.grid(True, alpha=0.3)
        e = self.params.panels.slack
        if self.params.panels.count and e > 0:
            axes[1].axhline(e * 1e3, color="tab:purple", ls=":", lw=1.2, label=f"slack e = {e * 1e3:g} mm")
        axes[0].set_title("(a) main frame" if title is None else f"{title}\n(a) main frame")
        axes[1].set_title("(b) relative displacement of the two frames")
        axes[1].set_xlabel("excitation frequency $\\omega$ [rad/s]")
        for ax in axes:
            handles, labels = ax.get_legend_handles_labels()
            uniq = dict(zip(labels, handles))
            ax.legend(uniq.values(), uniq.keys(), fontsize=8, loc="upper left")

        def write(tmp):
            fig.savefig(tmp, dpi=130, format="png")

        try:
            return write_atomic(path, write)
        finally:
            plt.close(fig)


def write_curves_csv(path: str | Path, parts) -> Path:
    """Write several results into one CSV: ``parts`` is a list of (extra columns, SweepResult).

    Every part must have the same extra column names (e.g. the varied parameter of a study).
    """
    parts = list(parts)
    extra_names = list(parts[0][0]) if parts else []

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=list(CSV_COLUMNS) + extra_names)
            w.writeheader()
            for extra, result in parts:
                for c in result.curves:
                    for row in c.rows():
                        w.writerow({**row, **extra})

    return write_atomic(path, write)


def format_value(v) -> str:
    """A table cell: booleans as true/false, floats to 6 significant digits, NaN as empty."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v)).lower()
    if isinstance(v, (float, np.floating)):
        return "" if not np.isfinite(v) else f"{v:.6g}"
    return str(v)


def plot_branches(ax, curve: Curve, key: str, **style) -> None:
    """Plot ``curve.B1`` or ``B2`` [mm] of an analytic curve: stable branches solid, the unstable
    one dashed (joined to its neighbours so the curve has no gaps)."""
    y = getattr(curve, key) * 1e3
    stable = curve.stable if curve.stable is not None else np.ones(len(y), bool)
    line = ax.plot(curve.omega, np.where(stable, y, np.nan), **style)[0]
    if not stable.all():
        near = stable.copy()
        near[1:] &= stable[:-1]
        near[:-1] &= stable[1:]
        dashed = {**style, "ls": "--", "color": line.get_color(), "lw": style.get("lw", 1.2) * 0.8,
                  "label": f"{style['label']}, unstable branch" if style.get("label") else None}
        ax.plot(curve.omega, np.where(~near, y, np.nan), **dashed)
