"""Figures of a planar sweep: the curves, the trajectories along the deck, the amplitudes along the deck
against frequency, the panels' peak forces. Each returns a matplotlib Figure (made with pyplot, as the
2-DOF figures are, so that notebooks and sphinx-gallery show it; nothing is saved or shown)."""

from __future__ import annotations

import numpy as np

from .model import FRAMES, PLACES

__all__ = ["plot_sweep", "plot_trajectories", "plot_deck", "plot_panel_forces"]

_STYLE = {"analytic": ("tab:gray", "-"), "periodic": ("k", "-"), "mujoco": ("tab:blue", "o"), "newmark": ("tab:orange", "x")}


def _figure(n: int, size=(9, 3.2)):
    from ..plotting import new_axes

    return new_axes(None, 1, n, figsize=size)


def plot_sweep(result, ax=None):
    """B1 and B2 [mm] against w for every method (the exact curve solid where stable, dashed where not)."""
    if ax is None:
        fig, axes = _figure(2)
    else:
        axes = np.atleast_1d(ax)
        fig = axes[0].figure
    for method, (color, mark) in _STYLE.items():
        for d in ("", "up", "down"):
            rows = [r for r in result.rows if r.method == method and r.direction == d]
            if not rows:
                continue
            w = np.array([r.omega for r in rows])
            for a, key in zip(axes, ("B1_raw", "B2_raw")):
                y = np.array([r.values[key] for r in rows]) * 1e3
                label = f"{method} {d}".strip()
                if method == "periodic":
                    st = np.array([r.stable for r in rows])
                    a.plot(w, np.where(st, y, np.nan), color=color, lw=1.4, label=label)
                    a.plot(w, np.where(~st, y, np.nan), color=color, lw=1.0, ls="--")
                elif mark in ("o", "x"):
                    a.plot(w, y, mark, ms=3, mfc="none", color=color, alpha=0.8, label=label)
                else:
                    order = np.argsort(w, kind="stable")
                    a.plot(w[order], y[order], ".", ms=2, color=color, label=label)
    for a, name in zip(axes, ("B1: main frame along the deck", "B2: relative, along the deck")):
        a.set_xlabel("w [rad/s]")
        a.set_ylabel("amplitude [mm]")
        a.set_title(name, fontsize=9)
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    return fig


def plot_trajectories(result, omega=None):
    """The trajectories (along, normal) at the feed end, centre and discharge end of both frames at one
    frequency: the ellipses a designer draws, with each one's angle to the deck."""
    from .model import planar_model

    row = result.operating_row(omega)
    fig, axes = _figure(3, size=(10, 3.6))
    model = planar_model(result.params)
    motion = row.motion
    for a, place in zip(axes, PLACES):
        for f, (frame, color) in enumerate(zip(FRAMES, ("tab:blue", "tab:orange"))):
            m = row.measures.places[(place, frame)]
            if motion is not None:
                d = motion.q @ model.place(place, f).T
                a.plot(d[:, 0] * 1e3, d[:, 1] * 1e3, color=color, lw=1.3,
                       label=f"{frame}: {np.degrees(m['angle']):.0f} deg, {m['a'] / 9.80665:.2f} g")
            else:
                th = np.linspace(0, 2 * np.pi, 200)
                c, s = np.cos(m["angle"]), np.sin(m["angle"])
                x = m["major"] * np.cos(th) * c - m["minor"] * np.sin(th) * s
                y = m["major"] * np.cos(th) * s + m["minor"] * np.sin(th) * c
                a.plot(x * 1e3, y * 1e3, color=color, label=f"{frame}: {np.degrees(m['angle']):.0f} deg")
        a.set_aspect("equal", adjustable="datalim")
        a.set_title(f"{place} end" if place != "centre" else "centre", fontsize=9)
        a.set_xlabel("along the deck [mm]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    axes[0].set_ylabel("normal to the deck [mm]")
    fig.suptitle(f"trajectories at w = {row.omega:.4g} rad/s ({row.method})", fontsize=10)
    return fig


def plot_deck(result):
    """The main and floating frames' amplitudes along and normal to the deck at the three places against w."""
    rows = [r for r in result.reference_rows() if r.index == 0 or r.method != "periodic"]
    rows.sort(key=lambda r: r.omega)
    w = np.array([r.omega for r in rows])
    fig, axes = _figure(2)
    for a, frame in zip(axes, FRAMES):
        for place, ls in zip(PLACES, (":", "-", "--")):
            for q, color in (("along", "tab:blue"), ("normal", "tab:red")):
                y = np.array([r.measures.places[(place, frame)][q] for r in rows]) * 1e3
                a.plot(w, y, ls=ls, color=color, lw=1.1, label=f"{place} {q}")
        a.set_title(f"{frame} frame", fontsize=9)
        a.set_xlabel("w [rad/s]")
        a.set_ylabel("amplitude [mm]")
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    return fig


def plot_panel_forces(result, omega=None):
    """Each panel's peak force [N] and stretched fraction at one frequency, as bars."""
    row = result.operating_row(omega)
    m = row.measures
    fig, axes = _figure(2, size=(8, 3))
    n = len(m.peak_force)
    idx = np.arange(1, n + 1)
    axes[0].bar(idx, m.peak_force, color="tab:orange")
    axes[0].set_ylabel("peak force [N]")
    axes[1].bar(idx, m.stretched_fraction, color="tab:green")
    axes[1].set_ylabel("stretched fraction of the period")
    for a in axes:
        a.set_xlabel("panel (feed -> discharge)")
        a.grid(alpha=0.3, axis="y")
    fig.suptitle(f"panels at w = {row.omega:.4g} rad/s ({row.method})" + ("" if n else ": no panels"), fontsize=10)
    return fig
