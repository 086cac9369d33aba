"""Every study of the paper into one folder, with an index that shows each figure beside its table.

Runs the screen studies (``vffs study nonlinearity|classical|stiffness|slack``: Fig. 9, 11-14) and
the panel studies (``vffs panel spectrum``/``stiffness``: Fig. 4-6), writes their CSV files and
figures into OUT, an ``index.html`` and ``index.md`` that put each figure next to its table, and
``accuracy.md``: how the analytic solution, the MuJoCo engine and Newmark-beta agree with each
other and with the paper on these cases (the site's accuracy page includes it: make docs-tables copies it to docs/generated/).

    python analysis/paper_figures.py --out figures          # the full set (a few minutes)
    python analysis/paper_figures.py --out /tmp/f --quick   # reduced grids (smoke test)
"""

from __future__ import annotations

import argparse
import html
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a script that writes files: the non-interactive back end

import numpy as np  # noqa: E402

from vffs_mj.comparison import compare  # noqa: E402
from vffs_mj.files import write_data_atomic  # noqa: E402
from vffs_mj.provenance import command_line, provenance  # noqa: E402
from vffs_mj.panel.studies import spectrum_study, stiffness_study  # noqa: E402
from vffs_mj.params import PRESETS  # noqa: E402
from vffs_mj.studies import STUDIES, run_study  # noqa: E402


def _relmax(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1)))


def accuracy_report(studies: dict, panel: dict | None) -> str:
    """Markdown: agreement of the methods with each other and with the paper, with numbers."""
    lines = ["| quantity | value | reference |", "|---|---|---|"]
    slack = studies.get("slack")
    if slack is not None:
        worst = max(max(abs(r["diff_B1_peak_pct"]), abs(r["diff_B2_peak_pct"]), abs(r["diff_B1_peak_omega_pct"]))
                    for r in slack.table)
        lines.append(f"| analytic vs paper: peaks of B1, B2 and w of the B1 peak, e = 6-24 mm | largest difference "
                     f"{worst:.3f} % | Section IV.B.2 |")
    classical = studies.get("classical")
    if classical is not None:
        at = next(r for r in classical.table if abs(r["omega_rad_s"] - 80.8) < 1e-9)
        lines.append(f"| analytic B2 at 80.8 rad/s, e = 6 mm | {at['B2_proposed_mm']:.3f} mm | 6.44 mm, Section IV.A.3 |")
        comp = compare(classical.parts[0][1])
        rows = [r for r in comp.rows if r["method"] == "mujoco"]
        for m in ("analytic", "mujoco", "newmark"):
            pts = [r for r in comp.rows if r["method"] == m and np.isfinite(r["B2_periodic_diff_pct"])]
            if pts:
                b1 = max(abs(r["B1_periodic_diff_pct"]) for r in pts)
                b2 = max(abs(r["B2_periodic_diff_pct"]) for r in pts)
                what = "equivalent linearization" if m == "analytic" else m
                lines.append(f"| {what} vs exact periodic orbits, paper's screen, 1-98.6 rad/s, B1 / B2 | "
                             f"{b1:.3f} % / {b2:.3f} % (largest) | exact orbits of eq. (9)-(10) |")
        for key in ("B1_diff_pct", "B2_diff_pct"):
            worst = max(rows, key=lambda r: abs(r[key]))
            lines.append(f"| MuJoCo vs analytic, paper's screen, {key[:2]}, 1-98.6 rad/s (single-valued) | "
                         f"{worst[key]:+.2f} % at {worst['omega_rad_s']:.1f} rad/s | equivalent linearization |")
    nonlin = studies.get("nonlinearity")
    if nonlin is not None:
        for extra, res in nonlin.parts:
            for d in ("up", "down"):
                mj, nm = res.curve("mujoco", d), res.curve("newmark", d)
                lines.append(f"| MuJoCo vs Newmark-beta, {extra['case']} case, {d}-sweep, B1 / B2 | "
                             f"{100 * _relmax(mj.B1, nm.B1):.3f} % / {100 * _relmax(mj.B2, nm.B2):.3f} % (largest) | "
                             "two independent time integrations |")
        for r in nonlin.table:
            if r["method"] not in ("mujoco", "newmark"):
                continue
            lines.append(f"| {r['method']} vs analytic, {r['case']} case, where the analytic curve is single-valued "
                         f"and both sweeps agree, B1 / B2 | {r['max_B1_diff_pct']:.2f} % / {r['max_B2_diff_pct']:.2f} % "
                         "(largest) | Fig. 9 |")
            lines.append(f"| {r['method']} vs nearest analytic solution, {r['case']} case, every sweep point, B2 | "
                         f"{r['max_B2_diff_all_pct']:.1f} % at {r['max_B2_diff_all_omega_rad_s']:.1f} rad/s | "
                         "every point is on a stable branch; beyond an analytic fold the EL has no such branch |")
        for r in nonlin.table:
            if r["method"] == "periodic" or not np.isfinite(r.get("max_B2_periodic_diff_pct", np.nan)):
                continue
            what = "equivalent linearization" if r["method"] == "analytic" else r["method"]
            lines.append(f"| {what} vs exact periodic orbits, {r['case']} case, every point, B1 / B2 (half "
                         f"peak-to-peak) / B2 (first harmonic) | {r['max_B1_periodic_diff_pct']:.3f} % / "
                         f"{r['max_B2_periodic_diff_pct']:.3f} % / {r['max_B2_h1_periodic_diff_pct']:.3f} % (largest) | "
                         "exact orbits of eq. (9)-(10) |")
        strong_rows = {r["method"]: r for r in nonlin.table if r["case"] == "strong"}
        ex = strong_rows.get("periodic")
        if ex is not None and np.isfinite(ex["multivalued_from_rad_s"]):
            an = strong_rows["analytic"]
            lines.append(f"| strong case, exact folds / equivalent linearization's folds | {ex['multivalued_from_rad_s']:.3f} "
                         f"and {ex['multivalued_to_rad_s']:.3f} rad/s / {an['multivalued_from_rad_s']:.3f} and "
                         f"{an['multivalued_to_rad_s']:.3f} rad/s ({an['jump_down_minus_fold_rad_s']:+.2f}, "
                         f"{an['jump_up_minus_fold_rad_s']:+.2f} rad/s) | continuation of the exact orbits |")
            for m in ("mujoco", "newmark"):
                r = strong_rows[m]
                lines.append(f"| strong case, {m} jumps (midpoints of the 0.5 rad/s grid) minus the exact folds, "
                             f"up / down | {r['jump_up_minus_fold_rad_s']:+.3f} / {r['jump_down_minus_fold_rad_s']:+.3f} "
                             "rad/s | a stepped sweep jumps at a fold |")
        strong = {r["method"]: r for r in nonlin.table if r["case"] == "strong"}
        a, m = strong["analytic"], strong["mujoco"]
        lines.append(f"| strong case, multi-valued range: analytic / MuJoCo sweeps | {a['multivalued_from_rad_s']:.1f}-"
                     f"{a['multivalued_to_rad_s']:.1f} rad/s / jumps at {m['jump_down_sweep_rad_s']:.2f} (down) and "
                     f"{m['jump_up_sweep_rad_s']:.2f} (up) rad/s | Fig. 9(b): EL misses the top of the bent peak |")
    if panel:
        k = panel["stiffness"]
        lines.append(f"| panel stiffness, MuJoCo chain model | {k:,.0f} N/m ({100 * (k / 121000 - 1):+.1f} %) | "
                     "121,000 N/m, Section II.C.3 |")
        rows = {round(r.slack_mm): r for r in panel.get("fig4", [])}
        if -6 in rows:
            p = rows[-6].psd[0]
            lines.append(f"| panel PSD at 12 Hz, e = -6 mm, A2 = 6 mm | {p:.3g} N^2/Hz ({100 * (p / 3.65e5 - 1):+.0f} %) | "
                         "3.65e5 N^2/Hz, Section II.C.1 |")
    return "\n".join(lines) + "\n"


def _panel_studies(out: Path, quick: bool) -> dict:
    duration = 4.096 if quick else 10.24
    mm = 1e-3
    fig4 = spectrum_study([e * mm for e in ([-6, 0, 6] if quick else [-6, -3, 0, 3, 6])], [6 * mm],
                          duration=duration, transient=2.0)
    fig4.write(out / "panel_fig4")
    fig5 = spectrum_study([6 * mm], [a * mm for a in ([4, 12] if quick else [4, 6, 8, 10, 12])],
                          duration=duration, transient=2.0)
    fig5.write(out / "panel_fig5")
    fig6 = stiffness_study(duration=duration, transient=2.0)
    fig6.write(out / "panel_fig6")
    return {"fig4": fig4.rows, "fig5": fig5.rows, "stiffness": fig6.stiffness}


def _peaks_table_md(rows) -> str:
    head = "| slack_mm | amplitude_mm | tension_mm | regime | psd_f1 | psd_f2 | psd_f3 |\n|---|---|---|---|---|---|---|\n"
    return head + "".join(f"| {r.slack_mm:g} | {r.amplitude_mm:g} | {r.tension_mm:g} | {r.regime} | "
                          + " | ".join(f"{v:.3g}" for v in r.psd) + " |\n" for r in rows)


def _md_to_html_table(md: str) -> str:
    rows = [r.strip().strip("|").split("|") for r in md.strip().splitlines()]
    head, body = rows[0], rows[2:]
    out = ["<table><tr>" + "".join(f"<th>{html.escape(c.strip())}</th>" for c in head) + "</tr>"]
    for r in body:
        out.append("<tr>" + "".join(f"<td>{html.escape(c.strip())}</td>" for c in r) + "</tr>")
    return "\n".join(out) + "</table>"


def write_index(out: Path, entries) -> None:
    """``index.md`` and ``index.html``: each (title, image, markdown table, notes) side by side."""
    md = ["# vffs-mj: the paper's studies", ""]
    page = ["<!doctype html><html><head><meta charset='utf-8'><title>vffs-mj studies</title><style>",
            "body{font-family:sans-serif;margin:1.5em} .row{display:flex;gap:1.5em;align-items:flex-start;"
            "margin-bottom:2.5em} img{max-width:46vw;border:1px solid #ccc} table{border-collapse:collapse;"
            "font-size:12px} td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}</style></head><body>",
            "<h1>vffs-mj: the paper's studies</h1>"]
    for title, image, table_md, notes in entries:
        md += [f"## {title}", "", *([f"![{title}]({image})", ""] if image else []), table_md, *notes, ""]
        img = f"<img src='{image}'>" if image else ""
        page.append(f"<h2>{html.escape(title)}</h2><div class='row'>{img}<div>"
                    f"{_md_to_html_table(table_md)}" + "".join(f"<p>{html.escape(n)}</p>" for n in notes)
                    + "</div></div>")
    page.append("</body></html>")
    write_data_atomic(out / "index.md", "\n".join(md) + "\n")
    write_data_atomic(out / "index.html", "\n".join(page) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="figures", help="output folder (default: figures)")
    parser.add_argument("--quick", action="store_true", help="reduced grids and records (smoke test)")
    parser.add_argument("--no-panel", action="store_true", help="skip the panel studies (Fig. 4-6)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    made_by = provenance(command_line())
    base = PRESETS["paper"]
    studies, entries = {}, []
    for name in STUDIES:
        t0 = time.perf_counter()
        study = run_study(name, base, quick=args.quick, progress=False)
        study.write(out)
        studies[name] = study
        print(f"== {name} ({time.perf_counter() - t0:.1f} s): {study.title}")
        print(study.table_text())
        entries.append((study.title, f"{name}.png", study.table_markdown(), list(study.notes)))
    panel = None
    if not args.no_panel:
        t0 = time.perf_counter()
        panel = _panel_studies(out, args.quick)
        print(f"== panel studies ({time.perf_counter() - t0:.1f} s): stiffness {panel['stiffness']:,.0f} N/m")
        entries.append(("Fig. 4: panel force spectra against the slack length (A2 = 6 mm, 12 Hz)",
                        "panel_fig4/panel_spectrum.png", _peaks_table_md(panel["fig4"]), []))
        entries.append(("Fig. 5: panel force spectra against the amplitude (e = 6 mm, 12 Hz)",
                        "panel_fig5/panel_spectrum.png", _peaks_table_md(panel["fig5"]), []))
        entries.append(("Fig. 6: panel force against displacement (e = -6 mm, A2 = 6 mm)",
                        "panel_fig6/panel_stiffness.png",
                        f"| identified stiffness [N/m] | paper [N/m] |\n|---|---|\n| {panel['stiffness']:.0f} | 121000 |\n",
                        []))
    report = made_by + "\n\n" + accuracy_report(studies, panel)
    write_data_atomic(out / "accuracy.md", report)
    entries.insert(0, ("Accuracy: the methods against each other and the paper", "", report, []))
    write_index(out, entries)
    print("== accuracy")
    print(report)
    print(f"wrote {out / 'index.html'}, {out / 'index.md'}, {out / 'accuracy.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
