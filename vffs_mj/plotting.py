"""Figures of the screen's results with matplotlib: amplitude curves, comparisons, time series, studies.

Every function draws into the axes it is given (or a new figure) and returns the figure; none
chooses the backend (``matplotlib.use``) or writes a file: that is the caller's business (the
command line saves with :func:`vffs_mj.files.save_figure`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_branches", "plot_bifurcations", "plot_curves", "plot_sweep", "plot_comparison", "plot_time_series",
           "plot_panel_forces", "plot_study", "plot_continuation",
           "plot_parameter_curve", "plot_orbit", "new_axes",
           "parameter_axis", "quantity_label", "plot_design_map", "cell_edges",
           "plot_operating_chart"]

OMEGA_LABEL = "excitation frequency $\\omega$ [rad/s]"
SYMLOG_PCT = 1e-3
"""The differences panel of the comparison is linear within +-SYMLOG_PCT % and logarithmic beyond."""
_SWEEP_STYLES = {
    ("mujoco", "up"): dict(marker="^", color="tab:blue"),
    ("mujoco", "down"): dict(marker="v", color="tab:orange"),
    ("newmark", "up"): dict(marker="+", color="tab:green"),
    ("newmark", "down"): dict(marker="x", color="tab:red"),
}


def new_axes(axes, nrows: int, ncols: int = 1, **kw):
    """(figure, flat array of axes): the given ``axes`` or a new figure with nrows x ncols axes."""
    if axes is not None:
        flat = np.atleast_1d(np.asarray(axes, dtype=object)).ravel()
        if len(flat) != nrows * ncols:
            raise ValueError(f"expected {nrows * ncols} axes, got {len(flat)}")
        return flat[0].figure, flat
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(nrows, ncols, constrained_layout=True, **kw)
    return fig, np.atleast_1d(ax).ravel()


def plot_branches(ax, curve, key: str, **style) -> None:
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


def _marker_style(c, n_max: int = 120) -> dict:
    """Open markers, thinned to about ``n_max`` per curve so that they never hide the lines."""
    style = dict(ls="none", ms=4, mfc="none", **_SWEEP_STYLES.get((c.method, c.direction), dict(marker="o")))
    style["markevery"] = max(1, len(c.omega) // n_max)
    return style


def _legend(ax, **kw) -> None:
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    if uniq:
        ax.legend(uniq.values(), uniq.keys(), fontsize=8, loc=kw.pop("loc", "best"), **kw)


def _params_line(params, varied: tuple[str, ...] = ()) -> str:
    """The screen in one line; a parameter in ``varied`` is named as varied, not given a value."""
    s, p = params.screen, params.panels

    def item(key, text):
        return f"{key.split('.')[1]} varied" if key in varied else text

    k = f"{item('screen.k1x', f'k1x = {s.k1x:.3g} N/m')}, {item('screen.k2x', f'k2x = {s.k2x:.3g} N/m')}"
    if not p.count:
        return f"no panels; {k}"
    e = "e varied" if "panels.slack" in varied else f"e = {p.slack * 1e3:g} mm"
    if p.model == "flexible":  # the chains: no k3 (their stiffness is the sheet's)
        return (f"{p.count} flexible panels ({p.links} links, loss factor {p.loss_factor:g}"
                + (f", mass x {p.mass_scale:g}" if p.mass_scale != 1.0 else "") + f"), {e}; {k}")
    k3 = "k3 varied" if {"panels.k3", "panels.stiffness"} & set(varied) else f"k3 = {p.k3:,.0f} N/m"
    return f"{p.count} panels, {k3}, {e}; {k}"


_DISPLAY_UNITS = {"m": ("mm", 1e3), "N/m": ("MN/m", 1e-6), "N s/m": ("kN s/m", 1e-3), "kg/s": ("t/h", 3.6),
                  "s": ("ms", 1e3)}
"""SI unit -> (unit on an axis, factor): slacks in mm, stiffnesses in MN/m, dampings in kN s/m."""

_PARAMETER_NAMES = {"panels.slack": "slack e", "panels.k3": "panel stiffness k3", "panels.stiffness":
                    "stiffness of one panel", "panels.count": "panels", "screen.k1x": "isolation springs k1x",
                    "screen.k2x": "shear springs k2x", "screen.c1x": "isolation damping c1x",
                    "screen.c2x": "shear damping c2x", "screen.m1": "main frame m1", "screen.m2": "floating frame m2",
                    "screen.m3": "panels' mass m3", "screen.m0": "eccentric mass m0", "screen.r": "eccentric radius r",
                    "bed.feed_rate": "feed rate", "bed.density": "particle density", "bed.friction": "friction",
                    "bed.restitution": "restitution", "bed.contact_time": "contact time"}

_QUANTITY_LABELS = {"B1_mm": "main-frame amplitude B1 [mm]", "B2_mm": "relative amplitude B2 [mm]",
                    "X3_mm": "floating-frame amplitude X3 [mm]", "a1_g": "main-frame acceleration a1 [g]",
                    "a3_g": "floating-frame acceleration a3 [g]", "a2_g": "relative acceleration a2 [g]",
                    "F_foundation_N": "force on the foundation [N]", "F_shear_N": "shear springs' force [N]",
                    "F_panel_N": "force of one panel [N]", "stretched_fraction": "fraction of the period stretched",
                    "n_stable": "stable responses", "n_orbits": "periodic orbits",
                    "mid_acc_rms_g": "panel mid-span acceleration, rms [g]",
                    "mid_acc_p95_g": "panel mid-span acceleration, 95 % of per-period peaks [g]",
                    "mid_acc_max_g": "panel mid-span acceleration, largest peak [g]",
                    "transport_velocity_m_s": "transport velocity [m/s]",
                    "w2_mm": "floating frame, normal to the deck w2 [mm]",
                    "screening_efficiency": "screening efficiency [-]"}


def parameter_axis(key: str) -> tuple[str, float]:
    """(axis label with its unit, factor from SI) of a dotted parameter key, e.g.
    ``panels.slack`` -> ("slack e [mm]", 1000)."""
    from .params import unit_of

    unit = unit_of(key)
    shown, factor = _DISPLAY_UNITS.get(unit, (unit, 1.0))
    name = _PARAMETER_NAMES.get(key, key)
    return (f"{name} [{shown}]" if shown else name), factor


_PLACE_WORDS = {"feed": "feed end", "centre": "centre", "discharge": "discharge end"}
_PLANAR_WORDS = {"along": "amplitude along the deck", "normal": "amplitude normal to the deck",
                 "major": "major half-axis", "minor": "minor half-axis", "angle": "throw angle to the deck",
                 "a": "peak acceleration"}


def quantity_label(column: str) -> str:
    """The axis label of a table column, e.g. ``a3_g`` -> "floating-frame acceleration a3 [g]",
    ``feed_main_a_g`` (a planar column) -> "feed end, main frame: peak acceleration [g]"."""
    if column in _QUANTITY_LABELS:
        return _QUANTITY_LABELS[column]
    parts = column.split("_")
    if len(parts) == 4 and parts[0] in _PLACE_WORDS and parts[1] in ("main", "floating") and parts[2] in _PLANAR_WORDS:
        return f"{_PLACE_WORDS[parts[0]]}, {parts[1]} frame: {_PLANAR_WORDS[parts[2]]} [{parts[3]}]"
    return column


_EVENT_MARKERS = {"fold": ("D", "tab:red"), "period_doubling": ("s", "tab:purple"),
                  "neimark_sacker": ("p", "tab:brown"), "symmetry_breaking": ("*", "tab:olive"),
                  "grazing": ("o", "tab:gray"), "fold_unresolved": ("x", "0.5")}


def plot_bifurcations(ax, result, key: str) -> None:
    """Mark the bifurcations of a SweepResult on the B1 or B2 axes (``key``)."""
    for method, b in result.bifurcations:
        marker, color = _EVENT_MARKERS.get(b.type, ("o", "k"))
        label = b.type.replace("_", " ") + (" (stability changes)" if b.type == "grazing" and b.stability_change
                                            else "")
        ax.plot([b.omega], [getattr(b, key) * 1e3], marker, ms=7, color=color, mfc="none", mew=1.5, zorder=4,
                label=label)


def plot_curves(ax, result, key: str, analytic_label: str | None = None) -> None:
    """Every curve of a SweepResult on one axes (``key`` is "B1" or "B2"): the analytic curve
    and the exact periodic orbits as lines (unstable branches dashed; the periodic grid rows,
    the same orbits, left out), the time-marching sweeps as markers (points that did not
    converge ringed red), and the bifurcations of the periodic orbits marked. The analytic curve's
    label says which linearization it is (``analytic_label`` overrides it): the paper's closed form
    on its screen, the general one on another."""
    if analytic_label is None:
        analytic_label = ("analytic (eq. 17-19)" if result.screen.closed_form
                          else "analytic (equivalent linearization)")
    for c in result.curves:
        y = getattr(c, key) * 1e3
        if c.method in ("analytic", "periodic") and c.direction == "" and np.unique(c.omega).size == 1:
            # one frequency: its solutions as points (a line through one frequency is not drawn)
            ax.plot(c.omega, y, "o", color="k" if c.method == "analytic" else "tab:cyan", mfc="none", zorder=3,
                    label=analytic_label if c.method == "analytic" else "exact periodic orbits")
        elif c.method == "analytic":
            plot_branches(ax, c, key, color="k", lw=1.4, zorder=3, label=analytic_label)
        elif c.method == "periodic":
            if c.direction == "":
                plot_branches(ax, c, key, color="tab:cyan", lw=2.2, zorder=2, alpha=0.8,
                              label="exact periodic orbits")
        else:
            flexible = c.method == "mujoco" and result.params.panels.model == "flexible"
            ax.plot(c.omega, y, label=c.label + (" (flexible panels)" if flexible else ""), **_marker_style(c))
            if c.converged is not None and not np.all(c.converged):
                bad = ~c.converged
                ax.plot(c.omega[bad], y[bad], "s", ms=7, mfc="none", color="red", label="not converged")
    plot_bifurcations(ax, result, key)


def plot_sweep(result, axes=None, title: str | None = None):
    """Fig. 11 style: (a) B1 and (b) B2 of every curve of a SweepResult against w.

    The analytic curve and the exact periodic orbits are lines (unstable branches dashed), the
    time-marching sweeps markers; bifurcations of the periodic orbits are marked.
    """
    fig, axes = new_axes(axes, 2, 1, figsize=(7.5, 7.5), sharex=True)
    for ax, key, name in ((axes[0], "B1", "$B_1$"), (axes[1], "B2", "$B_2$")):
        plot_curves(ax, result, key)
        ax.set_ylabel(f"{name} [mm]")
        ax.grid(True, alpha=0.3)
    e = result.params.panels.slack
    if result.params.panels.count and e > 0:
        axes[1].axhline(e * 1e3, color="tab:purple", ls=":", lw=1.2, label=f"slack e = {e * 1e3:g} mm")
    head = _params_line(result.params) if title is None else f"{title}\n{_params_line(result.params)}"
    axes[0].set_title(f"{head}\n(a) main frame", fontsize=10)
    axes[1].set_title("(b) relative displacement of the two frames", fontsize=10)
    axes[1].set_xlabel(OMEGA_LABEL)
    # One legend for both panels (they show the same curves), where it hides the least.
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    axes[0].legend(handles, labels, fontsize=8, loc="best")
    return fig


def plot_comparison(comparison, axes=None):
    """(a) B1 and (b) B2 of every method with the analytic curve, (c) the differences in %."""
    fig, axes = new_axes(axes, 3, 1, figsize=(7.5, 9.5), sharex=True, gridspec_kw=dict(height_ratios=[2, 2, 1.6]))
    result = comparison.result
    ana, per = result.curve("analytic"), result.curve("periodic")
    # The exact periodic orbits are the reference where they were computed.
    ref, suffix = ("periodic", "_periodic_diff_pct") if per is not None else ("analytic", "_diff_pct")
    colors = {"mujoco": "tab:blue", "newmark": "tab:green", "analytic": "k"}
    for ax, key, name in ((axes[0], "B1", "$B_1$"), (axes[1], "B2", "$B_2$")):
        if ana is not None:
            plot_branches(ax, ana, key, color="k", lw=1.2, zorder=3, label="analytic")
        if per is not None:
            plot_branches(ax, per, key, color="tab:cyan", lw=2.2, zorder=2, alpha=0.8, label="exact periodic orbits")
        for c in result.curves:
            if c.method in ("analytic", "periodic"):
                continue
            style = _marker_style(c, n_max=80)
            style["color"] = colors.get(c.method, "tab:gray")
            ax.plot(c.omega, getattr(c, key) * 1e3, alpha=0.5 if c.direction == "down" else 1.0, label=c.label,
                    **style)
        ax.set_ylabel(f"{name} [mm]")
        ax.grid(True, alpha=0.3)
        _legend(ax)
    ax = axes[2]
    for c in result.curves:
        if c.method == ref or c.method == "periodic":
            continue
        rows = [r for r in comparison.rows if r["method"] == c.method and r["direction"] == c.direction]
        w = np.array([r["omega_rad_s"] for r in rows])
        for key, ls in (("B1" + suffix, ":"), ("B2" + suffix, "-")):
            ax.plot(w, [r[key] for r in rows], ls, lw=1, color=colors.get(c.method, "tab:gray"),
                    alpha=0.5 if c.direction == "down" else 1.0, label=c.label if key[:2] == "B2" else None)
    multi = np.array([r["omega_rad_s"] for r in comparison.rows if r["multivalued"]])
    if len(multi):
        for a in axes:
            a.axvspan(multi.min(), multi.max(), color="tab:red", alpha=0.08, lw=0)
    ax.axhline(0, color="k", lw=0.6)
    # symmetric log: the engines' differences (1e-3 %) stay visible beside the analytic's (1 %)
    ax.set_yscale("symlog", linthresh=SYMLOG_PCT)
    ax.set_ylabel(f"difference from {'exact orbits' if ref == 'periodic' else 'analytic'} [%]\n"
                  f"(linear within +-{SYMLOG_PCT:g} %, log beyond)")
    ax.set_xlabel(OMEGA_LABEL)
    ax.grid(True, alpha=0.3)
    # one entry a curve (its colour) and one a quantity (its line style), beside the axes: 12 entries
    # in the axes covered the curves (#33 item 11)
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color="k", lw=1, ls=":"), Line2D([], [], color="k", lw=1, ls="-")]
    labels += ["B1 (dotted)", "B2 (solid)"]
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    against = "the exact periodic orbits" if ref == "periodic" else "the equivalent linearization"
    axes[0].set_title(f"the methods against {against} (shaded: multi-valued)\n" + _params_line(result.params),
                      fontsize=10)
    return fig


def _coordinate_text(screen, name: str) -> str:
    """A coordinate's name for a legend: ``main frame, normal`` for the planar screen's ``w1``
    (:attr:`~vffs_mj.screens.Screen.coordinate_labels`), the bare name where there is no label; ``w``
    stays the frequency's letter in the figures (#33 item 11)."""
    label = getattr(screen, "coordinate_labels", {}).get(name)
    if not label:
        return name
    frame, _, kind = label.partition("_")
    return f"{frame} frame, {kind}" if kind else label


def _legend_beside(ax, handles=None, labels=None, **kw):
    """A legend right of the axes, so that it covers no curve."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=kw.pop("fontsize", 7), **kw)


def plot_time_series(series, axes=None):
    """Displacements with the slack +-e, the panels' total force and the exciter force (a screen with more
    coordinates: a panel of them; a rotor drive: the rotors' speeds with the converter's frequency).
    The legends stand beside the axes."""
    screen = series.screen
    others = [(i, c, u) for i, (c, u) in enumerate(zip(screen.coordinates, screen.units))
              if i not in (screen.main, screen.relative)]
    rows = 3 + bool(others) + (series.rotor is not None)
    fig, axes = new_axes(axes, rows, 1, figsize=(9.5, 2.4 * rows), sharex=True)
    axes[0].plot(series.time, series.x1 * 1e3, label="$x_1$ (main frame,\nalong the deck)")
    axes[0].plot(series.time, series.x2 * 1e3, label="$x_2$ (relative,\nalong the deck)")
    e = series.params.panels.slack
    if screen.n_panels:
        axes[0].axhline(e * 1e3, color="tab:purple", ls=":", lw=1, label=f"$\\pm e$ = $\\pm${e * 1e3:g} mm")
        axes[0].axhline(-e * 1e3, color="tab:purple", ls=":", lw=1)
    axes[0].set_ylabel("displacement [mm]")
    _legend_beside(axes[0], fontsize=8)
    k = 1
    if others:
        ax = axes[k]
        disp = [(i, c) for i, c, u in others if u == "m"]
        rot = [(i, c) for i, c, u in others if u != "m"]
        for i, c in disp:
            ax.plot(series.time, series.q[:, i] * 1e3, lw=0.9, label=f"{_coordinate_text(screen, c)} [mm]")
        ax.set_ylabel("normal displacement [mm]" if disp else "")
        handles, labels = ax.get_legend_handles_labels()
        if rot:
            twin = ax.twinx()
            for n, (i, c) in enumerate(rot):
                twin.plot(series.time, series.q[:, i] * 1e3, lw=0.8, ls="--" if n == 0 else ":", color="k",
                          label=f"{_coordinate_text(screen, c)} [mrad]\n(right axis)")
            twin.set_ylabel("pitch [mrad]")
            h2, l2 = twin.get_legend_handles_labels()
            handles, labels = handles + h2, labels + l2
            # the legend beside the twin's axis label: its box starts right of that label
            twin.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.09, 1.0), borderaxespad=0.0,
                        fontsize=7)
        else:
            _legend_beside(ax, handles, labels)
        k += 1
    axes[k].plot(series.time, series.total_panel_force, color="tab:red")
    axes[k].set_ylabel("panel force, sum of tensions [N]")
    axes[k + 1].plot(series.time, series.exciter_force, color="tab:purple")
    axes[k + 1].set_ylabel("exciter force [N]")
    if series.rotor is not None:
        ax = axes[k + 2]
        ax.plot(series.time, series.rotor[:, 0], "k--", lw=0.8, label="converter\n(synchronous speed)")
        ax.plot(series.time, series.rotor[:, 1], lw=0.8, label="rotor 1")
        ax.plot(series.time, series.rotor[:, 2], lw=0.8, label="rotor 2")
        ax.set_ylabel("speed [rad/s]")
        _legend_beside(ax)
    axes[-1].set_xlabel("time [s]")
    drive = "" if series.drive == "force" else f", exciter {series.drive}"
    axes[0].set_title(f"{screen.title} in MuJoCo at $\\omega$ = {series.omega:g} rad/s{drive}\n{_params_line(series.params)}",
                      fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig


def plot_panel_forces(result, omega=None):
    """Each panel's peak force [N] and the fraction of the period it pulls, at the row
    :meth:`~vffs_mj.results.SweepResult.operating_row` picks, as bars."""
    curve, k = result.operating_row(omega)
    fig, axes = new_axes(None, 1, 2, figsize=(8, 3))
    panels = curve.panels[k]
    idx = np.arange(1, len(panels) + 1)
    axes[0].bar(idx, panels[:, 1], color="tab:orange")
    axes[0].set_ylabel("peak force [N]")
    axes[1].bar(idx, panels[:, 2], color="tab:green")
    axes[1].set_ylabel("fraction of the period pulling")
    for a in axes:
        a.set_xlabel("panel (feed -> discharge)")
        a.grid(alpha=0.3, axis="y")
    fig.suptitle(f"panels at w = {curve.omega[k]:.4g} rad/s ({curve.label})", fontsize=10)
    return fig


# ---------------------------------------------------------------------------------------------
# The paper's studies


def _plot_nonlinearity(study, axes):
    fig, flat = new_axes(axes, 2, 2, figsize=(11, 7.5), sharex=True)
    grid = flat.reshape(2, 2)
    for col, (extra, result) in enumerate(study.parts):
        for row, key in enumerate(("B1", "B2")):
            ax = grid[row, col]
            plot_curves(ax, result, key, analytic_label="analytic (EL)")
            ax.set_ylabel(f"${key[0]}_{key[1]}$ [mm]")
            ax.grid(True, alpha=0.3)
        grid[0, col].set_title(f"({'ab'[col]}) {extra['case']} nonlinearity: e = {extra['slack_m'] * 1e3:g} mm, "
                               f"k3 = {extra['k3_N_per_m']:.0e} N/m")
        grid[1, col].axhline(extra["slack_m"] * 1e3, color="tab:purple", ls=":", lw=1, label="slack e")
        grid[1, col].set_xlabel(OMEGA_LABEL)
    # One legend for the four panels (the fold is only in the strong case's).
    seen = {}
    for ax in flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    grid[0, 0].legend(seen.values(), seen.keys(), fontsize=8, loc="best")
    return fig


def _plot_classical(study, axes):
    fig, axes = new_axes(axes, 3, 1, figsize=(7.5, 9), sharex=True)
    (_, res_prop), (_, res_class) = study.parts
    for ax, key in zip(axes[:2], ("B1", "B2")):
        plot_branches(ax, res_class.curve("analytic"), key, color="tab:gray", lw=1.4, label="classical model (eq. 20)")
        plot_branches(ax, res_prop.curve("analytic"), key, color="k", lw=1.4, label="proposed model (EL)")
        c = res_prop.curve("mujoco", "up")
        if c is not None:
            ax.plot(c.omega, getattr(c, key) * 1e3, label="proposed, MuJoCo up-sweep", **_marker_style(c, 60))
        ax.set_ylabel(f"${key[0]}_{key[1]}$ [mm]")
        ax.grid(True, alpha=0.3)
    axes[1].axhline(res_prop.params.panels.slack * 1e3, color="tab:purple", ls=":", lw=1,
                    label=f"slack e = {res_prop.params.panels.slack * 1e3:g} mm")
    if study.compares_with_paper:
        axes[1].plot([80.8], [6.44], "r*", ms=10, label="paper: 6.44 mm at 80.8 rad/s")
    for ax in axes[:2]:
        _legend(ax)
    ca, pa = res_class.curve("analytic"), res_prop.curve("analytic")
    w = np.linspace(max(ca.omega.min(), pa.omega.min()), min(ca.omega.max(), pa.omega.max()), 500)
    bc = np.interp(w, ca.omega, ca.B2)
    bp = np.interp(w, pa.omega, pa.B2)
    axes[2].plot(w, 100 * (bc - bp) / bp, "k-")
    axes[2].set_ylabel("classical - proposed [%] of $B_2$")
    axes[2].set_xlabel(OMEGA_LABEL)
    axes[2].grid(True, alpha=0.3)
    axes[0].set_title(f"{study.title}\n{_params_line(res_prop.params)}", fontsize=10)
    return fig


def _plot_peaks(study, axes):
    fig, axes = new_axes(axes, 2, 1, figsize=(7.5, 7.5), sharex=True)
    for extra, result in study.parts:
        c = result.curve("analytic")
        for ax, key in zip(axes, ("B1", "B2")):
            plot_branches(ax, c, key, lw=1.3, label=study.legend(extra))
    slacks = {round(r.params.panels.slack, 9) for _, r in study.parts}
    if len(slacks) == 1:
        e = slacks.pop()
        axes[1].axhline(e * 1e3, color="tab:purple", ls=":", lw=1, label=f"slack e = {e * 1e3:g} mm")
    for ax, key in zip(axes, ("$B_1$", "$B_2$")):
        ax.set_ylabel(f"{key} [mm]")
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[0].set_title(f"{study.title}, equivalent linearization", fontsize=10)
    axes[1].set_xlabel(OMEGA_LABEL)
    return fig


_STUDY_PLOTS = {"nonlinearity": _plot_nonlinearity, "classical": _plot_classical, "stiffness": _plot_peaks,
                "slack": _plot_peaks}


def plot_study(study, axes=None):
    """The figure of one of the paper's studies (a :class:`~vffs_mj.studies.StudyResult`)."""
    return _STUDY_PLOTS[study.name](study, axes)


def plot_continuation(curve, axes=None):
    """B1 and B2 of a continued curve (:class:`~vffs_mj.exact.continuation.ContinuationResult`)
    against the continued value (a parameter in its unit of :func:`parameter_axis`); unstable
    parts dashed, events marked."""
    from types import SimpleNamespace

    fig, axes = new_axes(axes, 2, 1, figsize=(7.5, 6.5), sharex=True)
    c = curve
    if c.parameter == "omega":
        label, factor, varied = OMEGA_LABEL, 1.0, ()
    else:
        (label, factor), varied = parameter_axis(c.parameter), (c.parameter,)
    shown = SimpleNamespace(omega=np.asarray(c.value) * factor, B1=c.B1, B2=c.B2, stable=c.stable)
    for ax, key, name in ((axes[0], "B1", "$B_1$"), (axes[1], "B2", "$B_2$")):
        plot_branches(ax, shown, key, color="tab:cyan", lw=2.0, label="exact periodic orbits")
        for b in c.bifurcations:
            marker, color = _EVENT_MARKERS.get(b.type, ("o", "k"))
            ax.plot([b.value * factor], [getattr(b, key) * 1e3], marker, ms=7, color=color, mfc="none", mew=1.5,
                    label=b.type.replace("_", " "))
        ax.set_ylabel(f"{name} [mm]")
        ax.grid(True, alpha=0.3)
        _legend(ax)
    axes[1].set_xlabel(label)
    params = "" if c.params is None else "\n" + _params_line(c.params, varied)
    if c.parameter == "omega":
        axes[0].set_title(f"exact periodic orbits continued in $\\omega${params}", fontsize=10)
    else:
        at = f" at $\\omega$ = {c.omega[0]:g} rad/s" if len(c.omega) else ""
        axes[0].set_title(f"continuation in {label.split(' [')[0]}{at}{params}", fontsize=10)
    return fig


def plot_parameter_curve(pc, axes=None):
    """B1 and B2 of a parameter continuation (a :class:`~vffs_mj.sizing.parameter_curves.ParameterCurve`)."""
    return plot_continuation(pc.curve, axes=axes)


def plot_orbit(orbit, ts, axes=None):
    """One period of a periodic orbit (:class:`~vffs_mj.exact.periodic.PeriodicOrbit`) sampled in
    ``ts`` (its :class:`~vffs_mj.exact.periodic.OrbitTimeSeries`): x1 and x2 with the slack +-e,
    and the panels' force Fk(x2) of eq. (10), against the exciter phase."""
    fig, axes = new_axes(axes, 2, 1, figsize=(7.5, 6), sharex=True)
    phase = orbit.omega * ts.t
    axes[0].plot(phase, ts.x1 * 1e3, label="$x_1$ (main frame)")
    axes[0].plot(phase, ts.x2 * 1e3, label="$x_2$ (relative)")
    e = orbit.params.panels.slack
    if orbit.params.panels.count:
        for sign in (1, -1):
            axes[0].axhline(sign * e * 1e3, color="tab:purple", ls=":", lw=1,
                            label=f"$\\pm e$ = $\\pm${e * 1e3:g} mm" if sign > 0 else None)
    axes[0].set_ylabel("displacement [mm]")
    _legend(axes[0])
    axes[1].plot(phase, ts.panel_force, color="tab:red")
    axes[1].set_ylabel("panel force $F_k(x_2)$ [N]")
    axes[1].set_xlabel("exciter phase $\\omega t$ [rad]")
    kind = "stable" if orbit.stable else "unstable"
    axes[0].set_title(f"periodic orbit at $\\omega$ = {orbit.omega:g} rad/s ({kind}, largest |$\\mu$| = "
                      f"{orbit.max_multiplier:.3g})\n{_params_line(orbit.params)}", fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig


def cell_edges(centres) -> np.ndarray:
    """Edges of the cells around a grid of centres (midpoints, the ends half a spacing out)."""
    c = np.asarray(centres, dtype=float)
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5]) if c[0] == 0 else c[0] * np.array([0.5, 1.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def plot_design_map(m, axes=None):
    """Heatmaps of a :class:`~vffs_mj.sizing.maps.DesignMap`: the target quantity (B2 without a
    target), the number of stable responses (discrete colours) and the fold margin; the cells
    with two or more stable responses hatched whole, the target's contour in red."""
    from matplotlib.colors import BoundaryNorm
    import matplotlib.pyplot as plt

    fig, axes = new_axes(axes, 1, 3, figsize=(15, 4.6))
    (xlabel, fx), (ylabel, fy) = parameter_axis(m.key1), parameter_axis(m.key2)
    x, y = np.asarray(m.values1) * fx, np.asarray(m.values2) * fy
    xe, ye = cell_edges(x), cell_edges(y)
    col = m.target[0] if m.target else "B2_mm"
    multi = m.multi_valued
    top = int(max(2, np.nanmax(m.data["n_stable"]) if np.any(np.isfinite(m.data["n_stable"])) else 2))
    margin_unit = xlabel[xlabel.rfind("[") + 1:-1] if "[" in xlabel else ""
    panels = ((col, quantity_label(col), {}, 1.0),
              ("n_stable", "stable responses", dict(cmap=plt.get_cmap("viridis", top + 1),
                                                    norm=BoundaryNorm(np.arange(-0.5, top + 1.5), top + 1)), 1.0),
              ("fold_margin", f"distance to the nearest fold in {xlabel.split(' [')[0]} [{margin_unit}]", {}, fx))
    for a, (var, label, style, scale) in zip(axes, panels):
        if not np.any(np.isfinite(m.data[var])):  # nothing to colour (no fold in range): say so
            a.set_xlim(xe[0], xe[-1])
            a.set_ylim(ye[0], ye[-1])
            a.text(0.5, 0.5, "no fold in range:\nsingle-valued" if var == "fold_margin" else "no value",
                   transform=a.transAxes, ha="center", va="center", fontsize=11, color="0.3")
            a.set_xlabel(xlabel)
            a.set_ylabel(ylabel)
            a.set_title(label.split(" [")[0], fontsize=10)
            continue
        mesh = a.pcolormesh(xe, ye, m.data[var] * scale, shading="flat", **({"cmap": "viridis"} | style))
        bar = fig.colorbar(mesh, ax=a, label=label)
        if var == "n_stable":
            bar.set_ticks(range(top + 1))
        if np.any(multi):
            hatched = a.pcolor(xe, ye, np.ma.masked_where(~multi, np.ones(multi.shape)), shading="flat")
            hatched.set_facecolor("none")
            hatched.set_hatch("//")
            hatched.set_edgecolor("white")
            hatched.set_linewidth(0.0)
        if m.target is not None:
            z = m.data[col]
            if len(x) > 1 and len(y) > 1 and np.nanmin(z) < m.target[1] < np.nanmax(z):
                a.contour(x, y, z, levels=[m.target[1]], colors="r", linewidths=1.5)
        a.set_xlabel(xlabel)
        a.set_ylabel(ylabel)
        a.set_title(label.split(" [")[0], fontsize=10)
    partial = f"partial ({int(np.sum(m.rows_finished))} of {len(m.values2)} rows); " if m.partial else ""
    fig.suptitle(f"{partial}w = {m.omega:g} rad/s; hatched: two or more stable responses (a jump is possible)"
                 + (f"; red: {col} = {m.target[1]:g}" if m.target else "")
                 + "\n" + _params_line(m.params, (m.key1, m.key2)), fontsize=10)
    return fig


def plot_bed_study(study, shown, axes=None):
    """A bed map's or Monte Carlo's ``shown`` quantities (:data:`~vffs_mj.sizing.bed_studies.SHOWN`): against the
    first parameter (a map: one line per row, the empty screen's w2 dashed; a Monte Carlo: one point a
    sample against its first scattered parameter), or heatmaps for a map of two parameters with more
    than one row."""
    fig, axes = new_axes(axes, 1, len(shown), figsize=(14, 4.2))
    if hasattr(study, "values1"):
        (xlabel, fx) = parameter_axis(study.key1)
        x = np.asarray(study.values1) * fx
        heat = study.key2 is not None and len(study.values2) > 1
        if heat:
            (ylabel, fy) = parameter_axis(study.key2)
            xe, ye = cell_edges(x), cell_edges(np.asarray(study.values2) * fy)
        for a, c in zip(axes, shown):
            z = study.data[c]
            if heat:
                mesh = a.pcolormesh(xe, ye, z, shading="flat", cmap="viridis")
                fig.colorbar(mesh, ax=a, label=quantity_label(c))
                a.set_ylabel(ylabel)
            else:
                a.plot(x, z[0], "o-", label="with the bed")
                if c == "w2_mm" and np.isfinite(study.data["w2_empty_mm"]).any():
                    a.plot(x, study.data["w2_empty_mm"][0], "s--", color="0.4", label="empty screen")
                    _legend(a, fontsize=8)
                a.set_ylabel(quantity_label(c))
                a.grid(True, alpha=0.3)
            a.set_xlabel(xlabel)
        partial = f"partial ({int(study.cells_finished.sum())} of {study.cells_finished.size} cells); " \
            if study.partial else ""
        what = f"{partial}the bed on the screen, one run of {study.runs.duration:g} s a cell"
        varied = study.keys
    else:
        key = study.scatters[0].key
        (xlabel, fx) = parameter_axis(key)
        x = np.asarray(study.values)[:, 0] * fx
        for a, c in zip(axes, shown):
            a.plot(x, study.column(c), "o", ms=4)
            a.set_xlabel(xlabel)
            a.set_ylabel(quantity_label(c))
            a.grid(True, alpha=0.3)
        others = ", ".join(s.key for s in study.scatters[1:])
        what = (f"the bed on the screen, {len(study.rows)} samples of {study.runs.duration:g} s"
                + (f" (also scattered: {others})" if others else ""))
        varied = tuple(s.key for s in study.scatters)
    ran = study.params.replace(**{"panels.model": "flexible"})  # the bed takes the panels flexible
    fig.suptitle(f"{what}; w = {study.omega:g} rad/s\n{_params_line(ran, varied)}", fontsize=10)
    return fig


_CHART_STYLES = {"fold_lower": dict(color="tab:blue", lw=1.8, label="fold (lower)"),
                 "fold_upper": dict(color="tab:red", lw=1.8, label="fold (upper)"),
                 "grazing": dict(color="tab:gray", lw=1.2, ls="--", label="grazing: the panels start to pull"),
                 "target": dict(color="tab:green", lw=1.6, ls="-.", marker=".", ms=3)}


def plot_operating_chart(chart, ax=None):
    """An :class:`~vffs_mj.exact.chart.OperatingChart`: the (w, parameter) plane with the fold
    curves, the bistable band between them shaded, the grazing curve, the cusps and an
    operating frequency."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 5.5), layout="constrained")
    else:
        fig = ax.figure
    label, factor = parameter_axis(chart.key)
    grazing = [k for name, k, _ in chart.pieces() if name == "grazing"]
    for name, k, pts in chart.pieces():
        w = [p.omega for p in pts]
        v = [p.value * factor for p in pts]
        style = dict(_CHART_STYLES.get(name, {}))
        if name == "target" and chart.target is not None:
            style["label"] = f"target: {chart.target[0]} = {chart.target[1]:g} (stable responses)"
        if name == "grazing" and len(grazing) == 2:  # below and above the resonance: told apart
            style["label"] += " (below the resonance)" if k == 1 else " (above the resonance)"
            style["ls"] = "--" if k == 1 else ":"
        ax.plot(w, v, **style)  # a label given twice is shown once (_legend)
    if not any(name.startswith("fold") for name, _ in chart.curves):
        ax.plot([], [], " ", label="no fold: single-valued in the chart's ranges")
    # the bistable band: where two stable orbits coexist at each of the band's parameter values
    # (chart.bands, from the frequency continuations), wherever the folds that bound it lie
    if any(intervals for _, intervals in chart.bands):
        values = np.array([v for v, _ in chart.bands])
        wg = np.linspace(*chart.omega_range, 600)
        mask = np.array([[any(a <= w <= b for a, b in intervals) for w in wg] for _, intervals in chart.bands])
        ax.contourf(wg, values * factor, mask.astype(float), levels=[0.5, 1.5], colors=["tab:orange"], alpha=0.25)
        ax.fill_between([], [], color="tab:orange", alpha=0.25, lw=0,
                        label="bistable: two stable responses, a jump is possible")
    elif chart.bands:
        ax.plot([], [], " ", label="no bistable band: single-valued in the chart's ranges")
    for c in chart.cusps:
        ax.plot([c.omega], [c.value * factor], "k*", ms=10, label="cusp")
    if chart.operating is not None:
        W = chart.operating
        ax.axvline(W, color="k", lw=1, ls=":", label=f"operating w = {W:g} rad/s")
        # the margins: where the operating frequency crosses a fold or the grazing curve
        short = label.split(" [")[0].split()[-1]
        unit = label[label.rfind("[") + 1:-1] if "[" in label else ""
        shown = set()
        for name, pts in chart.curves:
            w = np.array([p.omega for p in pts])
            v = np.array([p.value for p in pts]) * factor
            for k in np.nonzero((w[:-1] - W) * (w[1:] - W) < 0)[0]:
                vc = v[k] + (W - w[k]) / (w[k + 1] - w[k]) * (v[k + 1] - v[k])
                text = f"{short} = {vc:.3g} {unit}"
                ax.plot([W], [vc], "kx", ms=7)
                if text not in shown:  # a fold and the grazing curve can cross W at one value
                    shown.add(text)
                    ax.annotate(text, (W, vc), textcoords="offset points", xytext=(5, 4), fontsize=7)
    ax.set_xlim(*chart.omega_range)
    ax.set_ylim(chart.bounds[0] * factor, chart.bounds[1] * factor)
    ax.set_xlabel(OMEGA_LABEL)
    ax.set_ylabel(label)
    ax.set_title(f"operating chart\n{_params_line(chart.params, (chart.key,))}", fontsize=10)
    ax.grid(True, alpha=0.3)
    _legend(ax, loc="best")
    return fig
