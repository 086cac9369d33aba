"""The panel studies of Section II (Fig. 4-6): force spectra over slack and amplitude, and the stiffness."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import SimulationError
from ..files import write_table
from ..protocol import Result
from ..progress import Progress
from .model import Drive, Panel, PanelRun, fit_stiffness, simulate_panel
from .spectral import HarmonicStats

__all__ = ["PEAK_COLUMNS", "PeakRow", "SpectrumStudy", "StiffnessStudy", "spectrum_study", "stiffness_study",
           "peak_table", "PAPER_OMEGA"]

PAPER_OMEGA = 2 * math.pi * 12.0
"""The paper's excitation of the panel, 12 Hz [rad/s] (Section II.C)."""

PEAK_COLUMNS = ("slack_mm", "amplitude_mm", "tension_mm", "regime", "psd_f1", "psd_f2", "psd_f3",
                "psd_f1_mean", "psd_f1_std", "psd_f2_mean", "psd_f2_std", "psd_f3_mean", "psd_f3_std", "segments")
"""Columns of ``panel_peaks.csv``: ``psd_f1..3`` the force's Welch PSD at f0, 2 f0, 3 f0 in N^2/Hz (the
paper's estimate); ``psd_fK_mean`` and ``psd_fK_std`` the mean and standard deviation of that peak
over the record's ``segments`` Welch segments. In the mixed and slack regimes the panel is chaotic
and a spectrum is a statistic: the spread says how far one record's value can be trusted."""


@dataclass(frozen=True)
class PeakRow:
    """One case of a spectrum study and the force's PSD at its first three harmonics.

    Attributes
    ----------
    slack, amplitude, tension : float
        Slack length e, relative amplitude A2 and tension value Delta L (eq. 8) [m].
    regime : str
        Regime of Section II.B.
    psd : tuple of float
        Welch PSD at f0, 2 f0, 3 f0 [N^2/Hz].
    stats : HarmonicStats, optional
        The same peaks over the record's Welch segments (mean, spread).
    """

    slack: float
    amplitude: float
    tension: float
    regime: str
    psd: tuple
    stats: HarmonicStats | None = None

    @property
    def slack_mm(self) -> float:
        return round(self.slack * 1e3, 9)

    @property
    def amplitude_mm(self) -> float:
        return round(self.amplitude * 1e3, 9)

    @property
    def tension_mm(self) -> float:
        return round(self.tension * 1e3, 9)

    def row(self) -> dict:
        """The row of ``panel_peaks.csv`` (:data:`PEAK_COLUMNS`), formatted."""
        row = {"slack_mm": f"{self.slack_mm:g}", "amplitude_mm": f"{self.amplitude_mm:g}",
               "tension_mm": f"{self.tension_mm:g}", "regime": self.regime,
               **{f"psd_f{k + 1}": f"{v:.6g}" for k, v in enumerate(self.psd)}}
        if self.stats is not None:
            for k in range(3):
                row[f"psd_f{k + 1}_mean"] = f"{self.stats.mean[k]:.6g}"
                row[f"psd_f{k + 1}_std"] = f"{self.stats.std[k]:.6g}"
            row["segments"] = str(self.stats.segments)
        return row


def _tag(run: PanelRun) -> str:
    return f"e{run.drive.slack * 1e3:+g}mm_A{run.drive.amplitude * 1e3:g}mm"


def _checked(run: PanelRun) -> PanelRun:
    if run.warnings:
        d = run.drive
        raise SimulationError(f"MuJoCo warned {', '.join(run.warnings)} for the panel at e = {d.slack * 1e3:g} mm, "
                              f"A2 = {d.amplitude * 1e3:g} mm")
    return run


@dataclass(frozen=True)
class SpectrumStudy(Result):
    """Fig. 4/5: the panel force and its Welch PSD for every (slack, amplitude) pair.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is ``panel_peaks.csv``, one row
    per case (:data:`PEAK_COLUMNS`); ``write(out)`` adds each case's ``force_TAG.csv`` and
    ``psd_TAG.csv`` and the figure ``panel_spectrum.png``.
    """

    rows: tuple[PeakRow, ...]
    runs: tuple[PanelRun, ...]

    CSV_NAME = "panel_peaks.csv"
    PNG_NAME = "panel_spectrum.png"
    PNG_DPI = 120

    def table_columns(self) -> tuple[str, ...]:
        return PEAK_COLUMNS

    def table_rows(self) -> list[dict]:
        return [r.row() for r in self.rows]

    def summary(self) -> str:
        """The harmonics' peaks of every case (:func:`peak_table`)."""
        return peak_table(self.rows) + "\n"

    def __repr__(self) -> str:
        return f"<SpectrumStudy: {len(self.rows)} case(s) (slack x amplitude)>"

    def plot(self, ax=None):
        """(a) the force over four periods, (b) its PSD (log scale); returns the figure."""
        from .plotting import plot_spectra

        return plot_spectra(self.runs, axes=ax)

    def other_files(self, out: Path) -> list[Path]:
        """``force_TAG.csv`` and ``psd_TAG.csv`` of each case."""
        written = []
        for run in self.runs:
            tag = _tag(run)
            written.append(run.to_csv(out / f"force_{tag}.csv"))
            sp = run.spectrum()
            written.append(write_table(out / f"psd_{tag}.csv", ("freq_hz", "psd_N2_per_hz"),
                                       ({"freq_hz": f"{f:.6f}", "psd_N2_per_hz": f"{p:.6g}"}
                                        for f, p in zip(sp.freq_hz, sp.psd))))
        return written


def spectrum_study(slacks, amplitudes, omega: float = PAPER_OMEGA, duration: float = 10.24,
                   transient: float = 2.0, panel: Panel | None = None, progress: bool = False) -> SpectrumStudy:
    """Simulate the panel for every (slack, amplitude) pair (Fig. 4: slacks; Fig. 5: amplitudes).

    Parameters
    ----------
    slacks, amplitudes : sequence of float
        Slack lengths e and relative amplitudes A2 [m].
    omega : float
        Excitation frequency [rad/s] (the paper: 12 Hz).
    duration, transient : float
        Steady-state record kept and time discarded first [s].
    panel : Panel, optional
        The panel (Table 1 by default).
    progress : bool
        Progress bar on stderr.
    """
    pm = panel or Panel()
    rows, runs = [], []
    bar = Progress(total=len(slacks) * len(amplitudes), label="panel spectra", enabled=progress)
    for e in slacks:
        for a in amplitudes:
            d = Drive(slack=float(e), amplitude=float(a), omega=float(omega))
            run = _checked(simulate_panel(pm, d, duration=duration, transient=transient))
            st = run.harmonic_stats()
            rows.append(PeakRow(d.slack, d.amplitude, d.tension, d.regime, tuple(st.welch), st))
            runs.append(run)
            bar.advance()
    bar.close()
    return SpectrumStudy(rows=tuple(rows), runs=tuple(runs))


@dataclass(frozen=True)
class StiffnessStudy(Result):
    """Fig. 6: the always-stretched panel; its stiffness is the least-squares slope of force on displacement.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is ``panel_stiffness.csv``
    (``displacement_mm,force_N``); ``write(out)`` adds ``panel_stiffness.png``.
    """

    stiffness: float
    run: PanelRun

    CSV_NAME = "panel_stiffness.csv"
    PNG_NAME = "panel_stiffness.png"
    PNG_DPI = 120

    def table_columns(self) -> tuple[str, ...]:
        return ("displacement_mm", "force_N")

    def table_rows(self) -> list[dict]:
        return [{"displacement_mm": f"{x * 1e3:.6f}", "force_N": f"{f:.6f}"} for x, f in zip(self.run.x2, self.run.force)]

    def summary(self) -> str:
        return f"stiffness: {self.stiffness:.0f} N/m\n"

    def __repr__(self) -> str:
        return f"<StiffnessStudy: {self.stiffness:.0f} N/m from {len(self.run.x2)} samples>"

    def plot(self, ax=None):
        """Force against displacement with the fitted line; returns the figure."""
        from .plotting import plot_stiffness

        return plot_stiffness(self.run, self.stiffness, ax=ax)


def stiffness_study(omega: float = PAPER_OMEGA, duration: float = 10.24, transient: float = 2.0,
                    panel: Panel | None = None) -> StiffnessStudy:
    """Fig. 6: e = -6 mm, A2 = 6 mm (always stretched); the least-squares stiffness [N/m]."""
    d = Drive(slack=-6e-3, amplitude=6e-3, omega=float(omega))
    run = _checked(simulate_panel(panel or Panel(), d, duration=duration, transient=transient))
    return StiffnessStudy(stiffness=fit_stiffness(run), run=run)


def peak_table(rows) -> str:
    """The rows as a fixed-width text table (mm, N^2/Hz)."""
    lines = [f"{'slack_mm':>9} {'amplitude_mm':>12} {'tension_mm':>10} {'regime':<20}"
             f" {'psd_f1':>11} {'psd_f2':>11} {'psd_f3':>11}   (Welch PSD in N^2/Hz"
             + ("; +- the std over the segments)" if any(r.stats is not None for r in rows) else ")")]
    for r in rows:
        cells = "".join(f" {v:>11.4g}" for v in r.psd)
        spread = ""
        if r.stats is not None:
            spread = f"   +- {' / '.join(f'{v:.2g}' for v in r.stats.std)} ({r.stats.segments} segments)"
        lines.append(f"{r.slack_mm:>9g} {r.amplitude_mm:>12g} {r.tension_mm:>10g} {r.regime:<20}{cells}{spread}")
    return "\n".join(lines)

