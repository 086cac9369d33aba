"""The paper's studies of a screen (Fig. 9, 11-14): curves, a table and a figure from one call each.

Each study varies its own parameters (the panels) on any screen model (:mod:`vffs_mj.screens`);
the analytic curves are the screen's own equivalent linearization
(:func:`vffs_mj.linearization.analytic_curve`: the paper's closed form on its screen, one
equivalent stiffness per dead zone on the planar one). The paper's numbers are compared only on
the paper's screen.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .comparison import analytic_solutions, compare
from .errors import ParamError, VffsWarning, warn
from .files import format_value, write_data_atomic, write_table
from .linearization import analytic_curve
from .params import Params, to_toml
from .protocol import Result
from .results import Curve, SweepResult, curves_table
from .screens import as_screen
from .sweeps import METHODS, sweep as run_sweep

__all__ = ["STUDIES", "StudyResult", "check_study", "run_study", "nonlinearity", "classical", "stiffness", "slack",
           "jump_frequency", "PAPER_SLACK_PEAKS"]

STUDIES = ("nonlinearity", "classical", "stiffness", "slack")
"""Names accepted by :func:`run_study` and ``vffs study NAME``."""

PAPER_SLACK_PEAKS = {
    # e [m]: (w at the B1 peak [rad/s], B1 peak [mm], B2 peak [mm]); Section IV.B.2 of the paper,
    # k3 = 484,000 N/m, read as docs/equations.md says.
    0.006: (115.7, 11.36, 38.45),
    0.012: (113.9, 11.22, 37.87),
    0.018: (112.0, 11.09, 37.29),
    0.024: (110.2, 10.96, 36.73),
}


@dataclass(frozen=True)
class StudyResult(Result):
    """Curves, table and figure of one study.

    A result of the protocol of :mod:`vffs_mj.protocol`: ``write(out)`` makes ``NAME.csv`` (the
    curves), ``NAME_table.csv``, ``NAME_params.toml`` and ``NAME.png``; ``to_pandas()`` is the
    curves' table. Made by :func:`run_study`; each parameter is kept as the attribute of the same
    name.

    Parameters
    ----------
    name : str
        ``nonlinearity``, ``classical``, ``stiffness`` or ``slack``.
    title : str
        Title of the figure ("Fig. N: ..." only when the screen is the paper's).
    parts : tuple of (dict, SweepResult)
        The curves of each case with the columns that tell the cases apart (the varied parameter).
    table : tuple of dict
        Rows of ``NAME_table.csv``.
    columns : tuple of str
        Column order of the table.
    notes : tuple of str
        Lines printed under the table.
    legend_key : str
        The column of ``parts`` that labels each case in the figure's legend.
    compares_with_paper : bool
        Whether the paper's published numbers apply (the rest of the screen is the paper's).
    params : Params or None
        The parameters the study started from (preset, file, overrides): every value it does
        not vary, written beside the table as ``NAME_params.toml``.
    varied : str
        What the study varies (one line).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> study = vf.run_study("slack", vf.Params.preset("paper"))
    >>> print(study.summary())  # doctest: +SKIP
    >>> study.write("out/slack")  # doctest: +SKIP
    """

    name: str
    title: str
    parts: tuple
    table: tuple
    columns: tuple
    notes: tuple = ()
    legend_key: str = ""
    compares_with_paper: bool = True
    params: Params | None = None
    varied: str = ""

    def legend(self, extra: dict) -> str:
        """Legend text of one case of ``parts``."""
        value = extra.get(self.legend_key, "")
        if self.legend_key == "k3_pct_of_k2x":
            return f"k3 = {value} % of k2x"
        if self.legend_key == "slack_m":
            return f"e = {value * 1e3:g} mm"
        return f"{self.legend_key} = {value}"

    def table_text(self) -> str:
        """The table (``NAME_table.csv``) as aligned text, with the notes below it."""
        out = io.StringIO()
        widths = [max(len(c), 10) for c in self.columns]
        out.write("  ".join(f"{c:>{w}}" for c, w in zip(self.columns, widths)) + "\n")
        for row in self.table:
            out.write("  ".join(f"{format_value(row.get(c, '')):>{w}}" for c, w in zip(self.columns, widths)) + "\n")
        for line in self.notes:
            out.write(line + "\n")
        return out.getvalue()

    def table_markdown(self) -> str:
        """The table (``NAME_table.csv``) as a Markdown table, without the notes."""
        lines = ["| " + " | ".join(self.columns) + " |", "|" + "---|" * len(self.columns)]
        for row in self.table:
            lines.append("| " + " | ".join(format_value(row.get(c, "")) for c in self.columns) + " |")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """The study's figure (in the paper's style); returns the matplotlib Figure."""
        from .plotting import plot_study

        return plot_study(self, axes=ax)

    @property
    def CSV_NAME(self) -> str:  # noqa: N802  (the protocol's file names, per study)
        """The curves' file, ``NAME.csv``."""
        return f"{self.name}.csv"

    @property
    def PNG_NAME(self) -> str:  # noqa: N802
        """The figure's file, ``NAME.png``."""
        return f"{self.name}.png"

    def table_columns(self) -> tuple[str, ...]:
        """The curves' table: the columns of ``sweep.csv`` plus the varied parameter."""
        return curves_table(self.parts)[0]

    def table_rows(self) -> list[dict]:
        """The curves' rows (``sweep.csv`` rows of every case with its varied parameter)."""
        return curves_table(self.parts)[1]

    def params_toml(self) -> str:
        """What the study varies and, as TOML that ``--config`` reads, every value it keeps."""
        head = [f"# vffs study {self.name}: varies {self.varied}",
                "# every other value is the one below (the paper's preset, then --config, then --set)",
                f"# compared with the paper's numbers: {'yes' if self.compares_with_paper else 'no (not the paper screen)'}"]
        return "\n".join(head) + "\n" + (to_toml(self.params) if self.params is not None else "")

    def other_files(self, out: Path) -> list[Path]:
        """``NAME_table.csv`` and ``NAME_params.toml``."""
        return [write_table(out / f"{self.name}_table.csv", self.columns, self.table),
                write_data_atomic(out / f"{self.name}_params.toml", self.params_toml())]

    def summary(self) -> str:
        """The study's table with its notes (:meth:`table_text`)."""
        return self.table_text()

    def __repr__(self) -> str:
        """One line: the study and its cases."""
        return f"<StudyResult {self.name}: {len(self.parts)} case(s), {len(self.table)} table row(s)>"


def _differs_from_paper(base: Params, ignore: tuple[str, ...]) -> list[str]:
    """The values of ``base`` other than ``ignore`` (``screen.*``, ``panels.k3``, ``panels.slack``,
    ``panels.count``) that are not the paper's (Table 2, Section IV.A.3), as ``key = value``."""
    from dataclasses import fields

    paper = Params.preset("paper")
    out = []
    for f in fields(paper.screen):
        key = f"screen.{f.name}"
        a, b = getattr(base.screen, f.name), getattr(paper.screen, f.name)
        if key not in ignore and not np.isclose(a, b, rtol=1e-9, atol=0):
            out.append(f"{key} = {a:g}")
    for key, a, b in (("panels.k3", base.panels.k3 if base.panels.count else 0.0, paper.panels.k3),
                      ("panels.slack", base.panels.slack, paper.panels.slack)):
        if key not in ignore and not np.isclose(a, b, rtol=1e-9, atol=0):
            out.append(f"{key} = {a:g}")
    if base.kind != paper.kind:
        out.append(f"the {as_screen(base).title}")
    return out


def _paper_note(differs: list[str]) -> tuple[str, ...]:
    if not differs:
        return ()
    return (f"Not the paper's screen ({', '.join(differs)}): no comparison with the paper's numbers, "
            "and no 'Fig.' in the title.",)


def _kept_note(base: Params, varied: str, name: str, shown: str = "") -> str:
    shown = f"{shown}, " if shown else ""
    return (f"Varied: {varied}. Kept from the parameters given (preset, file, overrides): every other value "
            f"({shown}m1 = {base.screen.m1:g} kg, ...; all in {name}_params.toml).")


def _grid(lo: float, hi: float, step: float, quick: bool) -> np.ndarray:
    step = step * (4 if quick else 1)
    return np.linspace(lo, hi, int(round((hi - lo) / step)) + 1)


def _sweep_task(params: Params, grid, method: str, direction: str):
    """One method's sweep of a study, as an independent task: (SweepResult, its warnings' text).

    The warnings are returned rather than issued, so that a study says them once in the calling
    process, wherever the task ran (a dask worker's warnings would be lost)."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run_sweep(params, grid, method=method, direction=direction)
    return result, [str(w.message) for w in caught if issubclass(w.category, VffsWarning)]


def _sweeps(jobs, scheduler=None, workers=None, progress: bool = False) -> list[SweepResult]:
    """The sweeps ``jobs`` = [(params, grid, methods, direction)], each method of each job one task
    (:func:`vffs_mj.sizing.maps.run_rows`: in this process by default, on a local cluster of
    ``workers`` processes or on ``scheduler``); one SweepResult per job, its curves in the order of
    ``sweep(method="all")``. The results are the same value for value wherever the tasks run."""
    from .progress import Progress
    from .sizing.maps import run_rows

    tasks = [(params, np.asarray(grid, dtype=float), m, direction) for params, grid, methods, direction in jobs
             for m in methods]
    bar = Progress(len(tasks), "study sweeps", enabled=progress)
    try:
        outs = run_rows(_sweep_task, tasks, scheduler=scheduler, workers=workers, progress=bar)
    finally:
        bar.close()
    said = []
    for _, messages in outs:
        said.extend(m for m in messages if m not in said)
    for message in said:
        warn(message)
    results, k = [], 0
    for params, _, methods, _ in jobs:
        part = [outs[k + i][0] for i in range(len(methods))]
        k += len(methods)
        curves = tuple(c for r in part for c in r.curves)
        bifurcations = tuple(b for r in part for b in r.bifurcations)
        results.append(SweepResult(params=params, curves=curves, bifurcations=bifurcations))
    return results


def curve_folds(curve: Curve) -> np.ndarray:
    """The frequencies where a curve ordered along itself (the analytic one) turns back in w, increasing."""
    w = np.asarray(curve.omega, dtype=float)
    dw = np.diff(w)
    sign = np.sign(dw)
    nz = np.nonzero(sign)[0]
    turns = [int(nz[k + 1]) for k in range(len(nz) - 1) if sign[nz[k]] != sign[nz[k + 1]]]
    return np.sort(w[turns])


def _analytic(params, lo: float, hi: float) -> Curve:
    """The screen's analytic curve over [lo, hi] [rad/s] (every branch, ordered along the curve)."""
    return analytic_curve(as_screen(params), np.array([lo, hi]))


def jump_frequency(curve) -> float:
    """Where a sweep jumps: midpoint of the consecutive pair with the largest relative B2 change
    above 15 % (NaN if there is none) [rad/s]."""
    b = curve.B2
    rel = np.abs(np.diff(b)) / np.maximum(np.minimum(b[:-1], b[1:]), 1e-12)
    k = int(np.argmax(rel)) if len(rel) else 0
    if not len(rel) or rel[k] < 0.15:
        return float("nan")
    return float(0.5 * (curve.omega[k] + curve.omega[k + 1]))


# ---------------------------------------------------------------------------------------------


def nonlinearity(base: Params, quick: bool = False, progress: bool = False, scheduler: str | None = None,
                 workers: int | None = None) -> StudyResult:
    """Fig. 9: weak (e = 30 mm, k3 = 5e5 N/m) and strong (k3 = 5e6 N/m) nonlinearity.

    Varies the panels (e and k3, the paper's two cases); every other value comes from ``base``
    (the frames' masses, springs, dampers, the exciter). The title says "Fig. 9" only when those
    are the paper's. The analytic curve (every branch) and the exact periodic orbits against the
    MuJoCo and Newmark up and down sweeps. The table gives, per case and method, the largest
    difference to the nearest stable analytic solution where the analytic curve is single-valued,
    the multi-valued range and the jump frequency of each sweep direction, and every method's
    largest difference from the exact orbits and distance of its jumps (folds) from the exact folds.
    """
    cases = {"weak": 5e5, "strong": 5e6}
    grid = _grid(80.0, 140.0, 0.5, quick)
    case_params = {case: base.replace(**{"panels.slack": 0.03, "panels.k3": k3}) for case, k3 in cases.items()}
    results = _sweeps([(params, grid, METHODS, "both") for params in case_params.values()], scheduler, workers,
                      progress)
    parts, rows = [], []
    for (case, k3), result in zip(cases.items(), results):
        params = case_params[case]
        parts.append(({"case": case, "slack_m": 0.03, "k3_N_per_m": k3}, result))
        folds_el = curve_folds(_analytic(params, 1.0, 400.0))
        multi = (float(folds_el.min()), float(folds_el.max())) if len(folds_el) >= 2 else None
        # The exact periodic orbits are the reference: their folds are where a stepped sweep
        # must jump (a run-up at the upper fold, a run-down at the lower one).
        folds = sorted(b.omega for m, b in result.bifurcations if m == "periodic" and b.type == "fold")
        fold_lo, fold_hi = (folds[0], folds[-1]) if len(folds) >= 2 else (np.nan, np.nan)
        comparison = compare(result)

        def vs_exact(method):
            pts = [r for r in comparison.rows if r["method"] == method]
            return {f"max_{k}_periodic_diff_pct": max((abs(r[f"{k}_periodic_diff_pct"]) for r in pts
                                                       if np.isfinite(r[f"{k}_periodic_diff_pct"])), default=np.nan)
                    for k in ("B1", "B2", "B2_h1")}

        rows.append({
            "case": case, "slack_m": 0.03, "k3_N_per_m": k3, "method": "periodic",
            "multivalued_from_rad_s": fold_lo, "multivalued_to_rad_s": fold_hi,
            "jump_up_sweep_rad_s": fold_hi, "jump_down_sweep_rad_s": fold_lo,
        })
        rows.append({
            "case": case, "slack_m": 0.03, "k3_N_per_m": k3, "method": "analytic",
            "multivalued_from_rad_s": multi[0] if multi else np.nan,
            "multivalued_to_rad_s": multi[1] if multi else np.nan,
            # A run-up leaves the upper branch at the right fold, a run-down the lower one at the left.
            "jump_up_sweep_rad_s": multi[1] if multi else np.nan,
            "jump_down_sweep_rad_s": multi[0] if multi else np.nan,
            "jump_up_minus_fold_rad_s": (multi[1] - fold_hi) if multi else np.nan,
            "jump_down_minus_fold_rad_s": (multi[0] - fold_lo) if multi else np.nan,
            **vs_exact("analytic"),
        })
        for method in ("mujoco", "newmark"):
            single = [r for r in comparison.rows if r["method"] == method and not r["multivalued"]]
            inside = [r for r in comparison.rows if r["method"] == method and r["multivalued"]]
            up, down = result.curve(method, "up"), result.curve(method, "down")
            # Outside the time marching's own multi-valued band, up and down agree; there the
            # nearest analytic solution is the branch that the sweep is on.
            agree = {w for w, a, b in zip(np.sort(up.omega), up.B2[np.argsort(up.omega)],
                                          down.B2[np.argsort(down.omega)]) if abs(a / b - 1) < 0.01}
            single = [r for r in single if r["omega_rad_s"] in agree]
            worst = max(single, key=lambda r: abs(r["B2_diff_pct"]))
            # Every point of both sweeps (all on stable branches) against the nearest analytic
            # solution: beyond the analytic fold this is the other branch, the EL's real miss.
            every = [r for r in comparison.rows if r["method"] == method]
            worst_all = max(every, key=lambda r: abs(r["B2_diff_pct"]))
            rows.append({
                "case": case, "slack_m": 0.03, "k3_N_per_m": k3, "method": method,
                "max_B1_diff_pct": max(abs(r["B1_diff_pct"]) for r in single),
                "max_B2_diff_pct": abs(worst["B2_diff_pct"]),
                "max_B2_diff_omega_rad_s": worst["omega_rad_s"],
                "max_B2_diff_multivalued_pct": max((abs(r["B2_diff_pct"]) for r in inside), default=np.nan),
                "max_B2_diff_all_pct": abs(worst_all["B2_diff_pct"]),
                "max_B2_diff_all_omega_rad_s": worst_all["omega_rad_s"],
                "multivalued_from_rad_s": _both_band(up, down)[0],
                "multivalued_to_rad_s": _both_band(up, down)[1],
                "jump_up_sweep_rad_s": jump_frequency(up),
                "jump_down_sweep_rad_s": jump_frequency(down),
                "jump_up_minus_fold_rad_s": jump_frequency(up) - fold_hi,
                "jump_down_minus_fold_rad_s": jump_frequency(down) - fold_lo,
                **vs_exact(method),
            })
    columns = ("case", "slack_m", "k3_N_per_m", "method", "max_B1_diff_pct", "max_B2_diff_pct",
               "max_B2_diff_omega_rad_s", "max_B2_diff_multivalued_pct", "max_B2_diff_all_pct",
               "max_B2_diff_all_omega_rad_s", "multivalued_from_rad_s",
               "multivalued_to_rad_s", "jump_up_sweep_rad_s", "jump_down_sweep_rad_s",
               "jump_up_minus_fold_rad_s", "jump_down_minus_fold_rad_s", "max_B1_periodic_diff_pct",
               "max_B2_periodic_diff_pct", "max_B2_h1_periodic_diff_pct")

    notes = ("max_B*_diff_pct: time marching minus the nearest analytic solution, over the points where the "
             "analytic curve is single-valued and both sweep directions agree; ..._multivalued_pct: inside the "
             "analytic multi-valued range; ..._all_pct: every point of both sweeps, including those on an upper "
             "branch that time marching holds beyond the analytic fold. Against the exact periodic orbits (the "
             "reference): max_*_periodic_diff_pct over every point, B2_h1 comparing first harmonics; "
             "jump_*_minus_fold_rad_s: a method's jump (the EL's fold) minus the exact fold; the periodic rows "
             "give the exact folds.",)
    differs = _differs_from_paper(base, ("panels.k3", "panels.slack"))
    varied = "panels.slack = 30 mm with panels.k3 = 5e5 (weak) and 5e6 N/m (strong)"
    notes = notes + (_kept_note(base, varied, "nonlinearity"),) + _paper_note(differs)
    title = ("Fig. 9: " if not differs else "") + "analytic vs time marching"
    return StudyResult("nonlinearity", title, tuple(parts), tuple(rows), columns, notes,
                       compares_with_paper=not differs, params=base, varied=varied)


def _both_band(up, down) -> tuple[float, float]:
    """Frequencies where the up and down sweeps differ by more than 5 % in B2 (their band)."""
    o_up, o_dn = np.argsort(up.omega), np.argsort(down.omega)
    w = up.omega[o_up]
    differ = np.abs(up.B2[o_up] / down.B2[o_dn] - 1) > 0.05
    if not differ.any():
        return (np.nan, np.nan)
    return float(w[differ].min()), float(w[differ].max())


def classical(base: Params, quick: bool = False, progress: bool = False, scheduler: str | None = None,
              workers: int | None = None) -> StudyResult:
    """Fig. 11-12: the classical model (no panels, eq. 20) against the proposed one, 0-98.6 rad/s.

    Varies only the panel count (``base`` against ``panels.count = 0``); the paper's 6.44 mm at
    80.8 rad/s is quoted only when ``base`` is the paper's screen."""
    grid = _grid(1.0, 98.6, 0.4, quick)
    proposed = base
    classic = base.replace(**{"panels.count": 0})
    res_prop, res_class = _sweeps([(proposed, grid, METHODS, "up"), (classic, grid, ("analytic",), "up")],
                                  scheduler, workers, progress)
    parts = (({"model": "proposed", "k3_N_per_m": proposed.panels.k3}, res_prop),
             ({"model": "classical", "k3_N_per_m": 0.0}, res_class))
    table_w = np.unique(np.concatenate([np.arange(10.0, 96.0, 5.0), [80.8, 98.6]]))
    p1, p2, _ = analytic_solutions(proposed, table_w)
    c1, c2, _ = analytic_solutions(classic, table_w)
    rows = []
    for k, w in enumerate(table_w):
        b2p, b2c = p2[k, 0], c2[k, 0]
        rows.append({"omega_rad_s": w, "B1_proposed_mm": p1[k, 0] * 1e3, "B1_classical_mm": c1[k, 0] * 1e3,
                     "B2_proposed_mm": b2p * 1e3, "B2_classical_mm": b2c * 1e3,
                     "B2_classical_excess_pct": 100 * (b2c - b2p) / b2p})
    at808 = next(r for r in rows if abs(r["omega_rad_s"] - 80.8) < 1e-9)
    at986 = next(r for r in rows if abs(r["omega_rad_s"] - 98.6) < 1e-9)
    differs = _differs_from_paper(base, ())
    paper_ref = " (paper, Section IV.A.3: 6.44 mm)" if not differs else ""
    notes = (
        f"Proposed model at 80.8 rad/s: B2 = {at808['B2_proposed_mm']:.3f} mm{paper_ref}.",
        f"Classical model at 98.6 rad/s: B2 = {at986['B2_classical_mm']:.2f} mm, "
        f"{at986['B2_classical_excess_pct']:.1f} % above the proposed model's {at986['B2_proposed_mm']:.2f} mm "
        "(the paper measures the classical model's error there as 40.69 % against its experiment).",
    )
    columns = ("omega_rad_s", "B1_proposed_mm", "B1_classical_mm", "B2_proposed_mm", "B2_classical_mm",
               "B2_classical_excess_pct")

    varied = "panels.count = 0 (classical) against the given panels (proposed)"
    notes = notes + (_kept_note(base, varied, "classical", f"k3 = {base.panels.k3:g} N/m, "
                                                           f"e = {base.panels.slack * 1e3:g} mm"),) + _paper_note(differs)
    title = ("Fig. 11-12: " if not differs else "") + "classical vs proposed"
    return StudyResult("classical", title, parts, tuple(rows), columns, notes,
                       compares_with_paper=not differs, params=base, varied=varied)


def _peak_rows(cases, second_from: float = 50.0, top: float = 200.0):
    parts, rows = [], []
    for extra, params in cases:
        c = _analytic(params, 0.05, top)
        second = c.omega >= second_from
        sub = Curve(method="analytic", direction="", omega=c.omega[second], B1=c.B1[second], B2=c.B2[second],
                    beta1=c.beta1[second], beta2=c.beta2[second], stable=c.stable[second])
        pk = sub.peaks()
        rows.append({**extra, "B1_peak_mm": pk["B1_peak"] * 1e3, "B1_peak_omega_rad_s": pk["B1_peak_omega"],
                     "B2_peak_mm": pk["B2_peak"] * 1e3, "B2_peak_omega_rad_s": pk["B2_peak_omega"],
                     "multivalued": len(curve_folds(sub)) >= 2})
        parts.append((extra, SweepResult(params=params, curves=(c,))))
    return parts, rows


def stiffness(base: Params, quick: bool = False, progress: bool = False) -> StudyResult:
    """Fig. 13: k3 = 0, 25, 50, 100, 200 % of k2x; second-resonance peaks.

    Varies only k3. Every other value, the slack e included, is ``base``'s: the preset's
    e = 6 mm (the paper's Fig. 13) unless ``--config`` or ``--set panels.slack=...`` gave another.
    The title says "Fig. 13" only when the rest is the paper's screen.
    """
    k2x = base.screen.k2x
    e = base.panels.slack
    cases = []
    for pct in (0, 25, 50, 100, 200):
        k3 = pct / 100 * k2x
        extra = {"k3_pct_of_k2x": pct, "k3_N_per_m": k3, "slack_m": e}
        cases.append((extra, base.replace(**{"panels.k3": k3})))
    parts, rows = _peak_rows(cases)
    columns = ("k3_pct_of_k2x", "k3_N_per_m", "slack_m", "B1_peak_mm", "B1_peak_omega_rad_s", "B2_peak_mm",
               "B2_peak_omega_rad_s", "multivalued")
    differs = _differs_from_paper(base, ("panels.k3",))
    varied = "panels.k3 = 0, 25, 50, 100, 200 % of screen.k2x"
    notes = ("Peaks of the second resonance (w > 50 rad/s) on the analytic curve, all branches.",
             _kept_note(base, varied, "stiffness", f"e = {e * 1e3:g} mm")) + _paper_note(differs)
    title = ("Fig. 13: " if not differs else "") + "panel stiffness"
    return StudyResult("stiffness", title, tuple(parts), tuple(rows), columns, notes,
                       legend_key="k3_pct_of_k2x", compares_with_paper=not differs, params=base, varied=varied)


def slack(base: Params, quick: bool = False, progress: bool = False) -> StudyResult:
    """Fig. 14: e = 6, 12, 18, 24 mm; peaks against Section IV.B.2.

    Varies only e. Every other value, k3 included, is ``base``'s: the preset's k3 = 484,000 N/m
    (the paper's Fig. 14) unless ``--config`` or ``--set`` gave another. The paper's peaks are
    compared (``compares_with_paper``, the ``paper_*`` and ``diff_*`` columns, "Fig. 14" in the
    title) only when the rest is the paper's screen.
    """
    k3 = base.panels.k3
    cases = []
    for e_mm in (6, 12, 18, 24):
        extra = {"slack_m": e_mm / 1000, "k3_N_per_m": k3}
        cases.append((extra, base.replace(**{"panels.slack": e_mm / 1000})))
    parts, rows = _peak_rows(cases)
    differs = _differs_from_paper(base, ("panels.slack",))
    columns = ("slack_m", "k3_N_per_m", "B1_peak_mm", "B1_peak_omega_rad_s", "B2_peak_mm", "B2_peak_omega_rad_s")
    varied = "panels.slack = 6, 12, 18, 24 mm"
    notes = (_kept_note(base, varied, "slack", f"k3 = {k3:g} N/m"),) + _paper_note(differs)
    if not differs:
        for row in rows:
            w_p, b1_p, b2_p = PAPER_SLACK_PEAKS[round(row["slack_m"], 6)]
            row.update({
                "paper_B1_peak_omega_rad_s": w_p, "paper_B1_peak_mm": b1_p, "paper_B2_peak_mm": b2_p,
                "diff_B1_peak_omega_pct": 100 * (row["B1_peak_omega_rad_s"] / w_p - 1),
                "diff_B1_peak_pct": 100 * (row["B1_peak_mm"] / b1_p - 1),
                "diff_B2_peak_pct": 100 * (row["B2_peak_mm"] / b2_p - 1),
            })
        columns += ("paper_B1_peak_mm", "paper_B1_peak_omega_rad_s", "paper_B2_peak_mm", "diff_B1_peak_pct",
                    "diff_B1_peak_omega_pct", "diff_B2_peak_pct")
        notes = ("Paper: Section IV.B.2 (docs/equations.md: the listed frequencies are where B1 peaks).",) + notes
    title = ("Fig. 14: " if not differs else "") + "slack length"
    return StudyResult("slack", title, tuple(parts), tuple(rows), columns, notes, legend_key="slack_m",
                       compares_with_paper=not differs, params=base, varied=varied)


_FUNCS = {"nonlinearity": nonlinearity, "classical": classical, "stiffness": stiffness, "slack": slack}


def check_study(name: str, base: Params) -> None:
    """Raise :class:`ParamError` unless ``name`` is a study that can run on ``base``."""
    if name not in _FUNCS:
        import difflib

        close = difflib.get_close_matches(name, STUDIES, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ParamError(f"unknown study '{name}'{hint}; allowed: {', '.join(STUDIES)}")
    if base.panels.count == 0:
        raise ParamError(f"study '{name}' varies the panels: needs panels.count > 0 (got 0); "
                         "the classical model without panels is part of the studies already")


PARALLEL_STUDIES = ("nonlinearity", "classical")
"""The studies whose sweeps run as independent tasks (time marching: tens of seconds each), so
that ``scheduler`` or ``workers`` spread them; the others are analytic curves, over in a moment."""


def run_study(name: str, base: Params, quick: bool = False, progress: bool = False, scheduler: str | None = None,
              workers: int | None = None) -> StudyResult:
    """Run the study ``name`` (one of :data:`STUDIES`) on top of the parameters ``base``.

    The sweeps of :data:`PARALLEL_STUDIES` run in this process by default, on a local dask cluster
    of ``workers`` processes, or on the scheduler at ``scheduler``; the result is the same value for
    value wherever they run.

    Parameters
    ----------
    name : str
        One of :data:`STUDIES`: ``nonlinearity`` (Fig. 9), ``classical`` (Fig. 11-12),
        ``stiffness`` (Fig. 13) or ``slack`` (Fig. 14).
    base : Params
        The screen the study varies; every value it does not vary is kept. The paper's numbers
        are compared only when the rest is the paper's screen.
    quick : bool
        A coarser frequency grid (4 times the step) for the studies that sweep
        (``nonlinearity``, ``classical``); the others ignore it.
    progress : bool
        Show a progress bar of the sweeps on stderr (``nonlinearity``, ``classical``).
    scheduler : str, optional
        Address of a running dask scheduler for the sweeps of :data:`PARALLEL_STUDIES`.
    workers : int, optional
        Processes of a local dask cluster for those sweeps (-1: one per core); None or 0: this
        process.

    Returns
    -------
    StudyResult
        The curves, the table and its notes, the figure on ``plot()``.

    Raises
    ------
    ParamError
        For an unknown study, or ``base`` without panels (every study varies them).
    Interrupted
        On Ctrl-C during the sweeps.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> study = vf.run_study("slack", vf.Params.preset("paper"))
    >>> fig = study.plot()
    """
    check_study(name, base)
    if name in PARALLEL_STUDIES:
        return _FUNCS[name](base, quick=quick, progress=progress, scheduler=scheduler, workers=workers)
    return _FUNCS[name](base, quick=quick, progress=progress)
