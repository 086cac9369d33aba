"""Command-line studies of one screen panel: `vffs material` and `vffs panel spectrum|stiffness`."""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vffs_mj.params import ParamError
from vffs_mj.results import prepare_dir, write_data_atomic
from vffs_mj.steady import SimulationError

__all__ = [
    "register",
    "parse_list",
    "PeakRow",
    "spectrum_study",
    "stiffness_study",
    "cmd_material",
    "cmd_spectrum",
    "cmd_stiffness",
]

PEAKS_HEADER = "slack_mm,amplitude_mm,tension_mm,regime,psd_f1,psd_f2,psd_f3"
MIN_DURATION_S = 4096 / 2000.0  # one Welch window (spectral.NPERSEG / spectral.FS_HZ): 2.048 s


def parse_list(text: str, name: str, lo: float = -math.inf, hi: float = math.inf,
               open_lo: bool = False) -> list[float]:
    """Parse a comma list of finite numbers in [lo, hi] (or (lo, hi] with ``open_lo``).

    Raises
    ------
    ParamError
        On an empty item, a non-number, NaN/inf or a value out of range; one line.
    """
    values = []
    for item in str(text).split(","):
        item = item.strip()
        try:
            v = float(item)
        except ValueError:
            raise ParamError(f"{name}: {item!r} in {text!r} is not a number") from None
        bad_lo = v <= lo if open_lo else v < lo
        if not math.isfinite(v) or bad_lo or v > hi:
            left = "(" if open_lo else "["
            raise ParamError(f"{name}: {item!r} is outside {left}{lo:g}, {hi:g}]")
        values.append(v)
    return values


def _one(text, name, lo, hi, open_lo=False) -> float:
    vals = parse_list(text, name, lo, hi, open_lo)
    if len(vals) != 1:
        raise ParamError(f"{name}: {text!r} must be a single number")
    return vals[0]


@dataclass(frozen=True)
class PeakRow:
    """One row of panel_peaks.csv: a case and the PSD at its first three harmonics.

    Parameters
    ----------
    slack_mm, amplitude_mm, tension_mm : float
        Slack length e, relative amplitude A2 and tension value Delta L (eq. 8) [mm].
    regime : str
        Regime of Section II.B.
    psd : tuple of float
        PSD at f0, 2 f0, 3 f0 [N^2/Hz].
    """

    slack_mm: float
    amplitude_mm: float
    tension_mm: float
    regime: str
    psd: tuple

    def csv(self) -> str:
        p = ",".join(f"{v:.6g}" for v in self.psd)
        return f"{self.slack_mm:g},{self.amplitude_mm:g},{self.tension_mm:g},{self.regime},{p}"


def _tag(e_mm, a_mm) -> str:
    return f"e{e_mm:+g}mm_A{a_mm:g}mm"


def _save_fig(fig, path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    write_data_atomic(path, buf.getvalue())


def spectrum_study(slacks_mm, amplitudes_mm, freq_hz=12.0, duration_s=10.24, transient_s=2.0,
                   out=None, quiet=True, panel_model=None):
    """Simulate every (slack, amplitude) pair; optionally write CSVs and plots into ``out``.

    Returns
    -------
    rows : list of PeakRow
    runs : list of panel.PanelRun
    """
    from vffs_mj import panel

    pm = panel_model or panel.Panel()
    rows, runs = [], []
    for e_mm in slacks_mm:
        for a_mm in amplitudes_mm:
            d = panel.Drive(slack=e_mm * 1e-3, amplitude=a_mm * 1e-3, omega=2 * math.pi * freq_hz)
            run = panel.simulate(pm, d, duration=duration_s, transient=transient_s)
            if run.warnings:
                raise SimulationError(f"MuJoCo warnings for e={e_mm} mm, A2={a_mm} mm: {run.warnings}")
            h = run.harmonics()
            rows.append(PeakRow(e_mm, a_mm, round(d.tension * 1e3, 9), d.regime, tuple(h)))
            runs.append(run)
            if not quiet:
                print(f"  e = {e_mm:g} mm, A2 = {a_mm:g} mm: PSD(f0) = {h[0]:.4g} N^2/Hz", flush=True)
    if out is not None:
        out = Path(out)
        for run in runs:
            tag = _tag(run.drive.slack * 1e3, run.drive.amplitude * 1e3)
            run.to_csv(out / f"force_{tag}.csv")
            sp = run.spectrum()
            write_data_atomic(out / f"psd_{tag}.csv", "freq_hz,psd_N2_per_hz\n" + "".join(
                f"{f:.6f},{p:.6g}\n" for f, p in zip(sp.freq_hz, sp.psd)))
        write_data_atomic(out / "panel_peaks.csv",
                           PEAKS_HEADER + "\n" + "".join(r.csv() + "\n" for r in rows))
        _plot_spectra(runs, out / "panel_spectrum.png")
    return rows, runs


def _plot_spectra(runs, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for run in runs:
        label = f"e = {run.drive.slack * 1e3:g} mm, A2 = {run.drive.amplitude * 1e3:g} mm"
        n = int(round(4 / run.drive.freq_hz * run.fs_hz))  # four periods of the steady state
        ax1.plot(run.time[-n:] - run.time[-n], run.force[-n:], lw=1.0, label=label)
        sp = run.spectrum()
        m = sp.freq_hz <= 50.0
        ax2.plot(sp.freq_hz[m], sp.psd[m], lw=1.0, label=label)
    ax1.set(xlabel="time [s]", ylabel="force at the fixed end [N]", title="(a) force, steady state")
    ax2.set(xlabel="frequency [Hz]", ylabel="PSD [N$^2$/Hz]", title="(b) power spectral density")
    ax1.grid(alpha=0.3)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    _save_fig(fig, path)
    plt.close(fig)


def stiffness_study(freq_hz=12.0, duration_s=10.24, transient_s=2.0, out=None, panel_model=None):
    """Fig. 6: the always-stretched case e = -6 mm, A2 = 6 mm; the least-squares stiffness [N/m].

    Returns
    -------
    stiffness : float
        Slope of force against displacement [N/m], from the simulation.
    run : panel.PanelRun
    """
    from vffs_mj import panel

    pm = panel_model or panel.Panel()
    d = panel.Drive(slack=-6e-3, amplitude=6e-3, omega=2 * math.pi * freq_hz)
    run = panel.simulate(pm, d, duration=duration_s, transient=transient_s)
    if run.warnings:
        raise SimulationError(f"MuJoCo warnings: {run.warnings}")
    k = panel.fit_stiffness(run)
    if out is not None:
        out = Path(out)
        write_data_atomic(out / "panel_stiffness.csv", "displacement_mm,force_N\n" + "".join(
            f"{x * 1e3:.6f},{f:.6f}\n" for x, f in zip(run.x2, run.force)))
        _plot_stiffness(run, k, out / "panel_stiffness.png")
    return k, run


def _plot_stiffness(run, k, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.plot(run.x2 * 1e3, run.force, ".", ms=1.5, alpha=0.4, label="simulation, 2000 Hz samples")
    x = np.linspace(run.x2.min(), run.x2.max(), 2)
    f0 = np.mean(run.force) - k * np.mean(run.x2)
    ax.plot(x * 1e3, k * x + f0, "k-", lw=1.2, label=f"least squares: {k:,.0f} N/m")
    ax.set(xlabel="displacement of the moving end x2 [mm]", ylabel="force at the fixed end [N]",
           title="e = -6 mm, A2 = 6 mm, 12 Hz")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    _save_fig(fig, path)
    plt.close(fig)


def _table(rows) -> str:
    lines = [f"{'slack_mm':>9} {'amplitude_mm':>12} {'tension_mm':>10} {'regime':<20}"
             f" {'psd_f1':>11} {'psd_f2':>11} {'psd_f3':>11}"]
    for r in rows:
        lines.append(f"{r.slack_mm:>9g} {r.amplitude_mm:>12g} {r.tension_mm:>10g} {r.regime:<20}"
                     + "".join(f" {v:>11.4g}" for v in r.psd))
    return "\n".join(lines)


def _common_sim_args(args):
    # At least four periods in the shortest record (2.048 s) for the force plot: f >= 2 Hz.
    freq = _one(args.freq_hz, "--freq-hz", 2.0, 100.0)
    dur = _one(args.duration_s, "--duration-s", MIN_DURATION_S, 3600.0)
    tr = _one(args.transient_s, "--transient-s", 0.5, 600.0)
    return freq, dur, tr


def cmd_material(args) -> int:
    """`vffs material --shore H`: print E, G, C10, C01 (eq. 1-4)."""
    from vffs_mj import material

    h = _one(args.shore, "--shore", 30.0, 100.0)
    print(material.from_shore(h).describe())
    return 0


def cmd_spectrum(args) -> int:
    """`vffs panel spectrum`: Fig. 4/5 study, CSVs, plot and panel_peaks.csv."""
    slacks = parse_list(args.slack_mm, "--slack-mm", -100.0, 100.0)
    amps = parse_list(args.amplitude_mm, "--amplitude-mm", 0.0, 50.0, open_lo=True)
    freq, dur, tr = _common_sim_args(args)
    prepare_dir(args.out)
    rows, _ = spectrum_study(slacks, amps, freq, dur, tr, out=args.out, quiet=args.quiet)
    print(_table(rows))
    if not args.quiet:
        print(f"wrote {Path(args.out) / 'panel_peaks.csv'} and panel_spectrum.png")
    return 0


def cmd_stiffness(args) -> int:
    """`vffs panel stiffness`: Fig. 6 study; prints `stiffness: <value> N/m`."""
    freq, dur, tr = _common_sim_args(args)
    prepare_dir(args.out)
    k, _ = stiffness_study(freq, dur, tr, out=args.out)
    print(f"stiffness: {k:.0f} N/m")
    return 0


def _add_sim_options(p) -> None:
    p.add_argument("--freq-hz", default="12", help="excitation frequency [Hz] (default 12)")
    p.add_argument("--duration-s", default="10.24",
                   help="steady-state record kept [s], at least 2.048 (one 4096-sample Welch "
                        "window at 2000 Hz); default 10.24 (9 windows)")
    p.add_argument("--transient-s", default="2.0",
                   help="simulated time discarded first [s], at least 0.5 (the amplitude ramp)")
    p.add_argument("--out", required=True, help="output folder (created if missing)")


def register(subparsers) -> None:
    """Add the `material` and `panel` commands to an argparse subparsers object."""
    p = subparsers.add_parser(
        "material", help="polyurethane constants from Shore A hardness (eq. 1-4)",
        description="Young's modulus (eq. 3), shear modulus and Mooney-Rivlin C10, C01 (eq. 2, 4) "
                    "of a polyurethane of given Shore A hardness (30-100).")
    p.add_argument("--shore", required=True, help="Shore A hardness, 30-100 (Table 1: 89)")
    p.set_defaults(func=cmd_material)

    p = subparsers.add_parser(
        "panel", help="MuJoCo model of one screen panel: force spectra and stiffness (Fig. 4-6)",
        description="Simulate one polyurethane screen panel (mjcf/panel) between a fixed and a "
                    "moving beam and analyse the force at the fixed end.")
    sub = p.add_subparsers(dest="panel_command", required=True)
    s = sub.add_parser(
        "spectrum", help="force time series and Welch PSD for slack/amplitude cases (Fig. 4, 5)",
        description="Run every combination of --slack-mm and --amplitude-mm; write force and PSD "
                    "CSVs, panel_spectrum.png and panel_peaks.csv into --out; print the table.")
    # let "--slack-mm -6,-3,0" read the list as a value, not as an option (argparse only does so
    # for plain negative numbers); "--slack-mm=-6,-3,0" works in any case
    s._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")
    s.add_argument("--slack-mm", default="-6,-3,0,3,6",
                   help="slack lengths e [mm], comma list (negative: pre-stretched)")
    s.add_argument("--amplitude-mm", default="6", help="relative amplitudes A2 [mm], comma list")
    _add_sim_options(s)
    s.add_argument("--quiet", action="store_true", help="print only the table")
    s.set_defaults(func=cmd_spectrum)
    s = sub.add_parser(
        "stiffness", help="force against displacement, e = -6 mm, A2 = 6 mm (Fig. 6)",
        description="Identify the panel's tensile stiffness as the least-squares slope of the "
                    "fixed-end force against the moving end's displacement; prints "
                    "'stiffness: <value> N/m' (usable as --set panels.stiffness=<value>).")
    _add_sim_options(s)
    s.set_defaults(func=cmd_stiffness)
