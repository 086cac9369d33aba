"""Figures of the panel studies: force and PSD (Fig. 4-5), force against displacement (Fig. 6)."""

from __future__ import annotations

import numpy as np

from ..plotting import new_axes
from .spectral import segment_psds

__all__ = ["plot_spectra", "plot_stiffness"]


def plot_spectra(runs, axes=None):
    """(a) the force over four steady periods, (b) its Welch PSD on a log scale (harmonics visible),
    with a band from the 16th to the 84th percentile of the segments' periodograms (the spread of one
    realisation, one standard deviation each side for a normal spread; a log scale needs
    percentiles, mean - std is often below zero): the panel is chaotic in the mixed and slack regimes."""
    fig, (ax1, ax2) = new_axes(axes, 1, 2, figsize=(11, 4.2))
    for run in runs:
        label = f"e = {run.drive.slack * 1e3:g} mm, A2 = {run.drive.amplitude * 1e3:g} mm"
        n = int(round(4 / run.drive.freq_hz * run.fs_hz))  # four periods of the steady state
        ax1.plot(run.time[-n:] - run.time[-n], run.force[-n:], lw=1.0, label=label)
        seg = segment_psds(run.force, run.fs_hz)
        m = (seg.freq_hz <= 50.0) & (seg.freq_hz > 0)
        mean = seg.psd.mean(axis=0)[m]
        (line,) = ax2.semilogy(seg.freq_hz[m], np.maximum(mean, 1e-6), lw=1.0, label=label)
        if seg.psd.shape[0] > 1:
            lo, hi = np.percentile(seg.psd[:, m], [16, 84], axis=0)
            ax2.fill_between(seg.freq_hz[m], np.maximum(lo, 1e-6), hi, color=line.get_color(), alpha=0.15, lw=0)
    ax1.set(xlabel="time [s]", ylabel="force at the fixed end [N]", title="(a) force, steady state")
    n = min(segment_psds(r.force, r.fs_hz).psd.shape[0] for r in runs) if runs else 0
    ax2.set(xlabel="frequency [Hz]", ylabel="PSD [N$^2$/Hz]",
            title=f"(b) Welch PSD; band: 16-84 % of the {n} segments")
    ax2.set_ylim(bottom=1e-1)
    ax1.grid(alpha=0.3)
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8)
    return fig


def plot_stiffness(run, k: float, ax=None):
    """Force against the moving end's displacement with the least-squares line of slope ``k``."""
    fig, (ax,) = new_axes(None if ax is None else [ax], 1, 1, figsize=(5.5, 4.2))
    ax.plot(run.x2 * 1e3, run.force, ".", ms=1.5, alpha=0.4, label="simulation, 2000 Hz samples")
    x = np.linspace(run.x2.min(), run.x2.max(), 2)
    f0 = np.mean(run.force) - k * np.mean(run.x2)
    ax.plot(x * 1e3, k * x + f0, "k-", lw=1.2, label=f"least squares: {k:,.0f} N/m")
    d = run.drive
    ax.set(xlabel="displacement of the moving end x2 [mm]", ylabel="force at the fixed end [N]",
           title=f"e = {d.slack * 1e3:g} mm, A2 = {d.amplitude * 1e3:g} mm, {d.freq_hz:g} Hz")
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def plot_operating(result, axes=None):
    """The panel at an operating point: (a) the prescribed x2 and the clamp force over four periods,
    (b) the mid-span acceleration in g, (c) the force's Welch PSD."""
    fig, (ax1, ax2, ax3) = new_axes(axes, 1, 3, figsize=(15, 4.2))
    run = result.run
    n = int(round(4 / run.drive.freq_hz * run.fs_hz))
    t = run.time[-n:] - run.time[-n]
    ax1.plot(t, run.x2[-n:] * 1e3, color="tab:gray", lw=1.0, label="$x_2$ of the screen's orbit [mm]")
    ax1.axhline(run.drive.slack * 1e3, color="tab:purple", ls=":", lw=1, label=f"slack e = {run.drive.slack * 1e3:g} mm")
    ax1b = ax1.twinx()
    ax1b.plot(t, run.force[-n:], color="tab:red", lw=1.0)
    ax1b.set_ylabel("force at the fixed clamp [N]", color="tab:red")
    ax1.set(xlabel="time [s]", ylabel="prescribed $x_2$ [mm]", title="(a) motion and clamp force, four periods")
    ax1.legend(fontsize=8, loc="upper left")
    ax2.plot(t, result.mid_acc_g[-n:], color="tab:blue", lw=0.8)
    ax2.axhline(result.peak_mid_acc_g, color="tab:blue", ls=":", lw=1,
                label=f"peak over the record {result.peak_mid_acc_g:.1f} g")
    bw = result.run.bandwidth_hz
    channel = f", {bw:g} Hz channel" if bw is not None else ""
    ax2.set(xlabel="time [s]", ylabel="mid-span acceleration [g]", title=f"(b) the panel's mid-span node{channel}")
    ax2.legend(fontsize=8)
    seg = segment_psds(run.force, run.fs_hz)
    m = (seg.freq_hz <= 100.0) & (seg.freq_hz > 0)
    ax3.semilogy(seg.freq_hz[m], np.maximum(seg.psd.mean(axis=0)[m], 1e-6), color="tab:red", lw=1.0)
    ax3.set(xlabel="frequency [Hz]", ylabel="PSD [N$^2$/Hz]", title="(c) clamp force, Welch PSD")
    for ax in (ax1, ax2, ax3):
        ax.grid(alpha=0.3)
    fig.suptitle(f"the panel at the screen's operating point w = {result.omega:g} rad/s", fontsize=10)
    return fig
