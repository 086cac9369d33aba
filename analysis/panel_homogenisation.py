"""The slotted sheet's homogenised stiffness and its sensitivity to the assumed slot pitch.

Usage: python analysis/panel_homogenisation.py [--out DIR] [--markdown FILE] [--quick]

The plane-stress finite-element cell of ``vffs_mj/panel/homogenise.py`` (scikit-fem): its mesh
convergence for the default slots (3 x 20 mm in a pitch of 8 x 26 mm), the efficiency E* / E against
the pitch across and along the span and Poisson's ratio, beside the net-section estimate it
replaced, and what each gives the panel: the nominal stiffness eta E b t / L0 [N/m]. Writes
DIR/panel_homogenisation.csv; --markdown also a page (``docs/generated/panel_homogenisation.md``).
--quick meshes the default cell coarsely and one other pitch (a smoke test).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from vffs_mj import panel
from vffs_mj.files import write_data_atomic, write_table
from vffs_mj.panel.homogenise import cell_stiffness, slot_efficiency
from vffs_mj.provenance import command_line, provenance

CASES = [("default", {}), ("pitch across 7 mm", {"slot_pitch_across": 0.007}),
         ("pitch across 9 mm", {"slot_pitch_across": 0.009}), ("pitch along 24 mm", {"slot_pitch_along": 0.024}),
         ("pitch along 28 mm", {"slot_pitch_along": 0.028})]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/panel_homogenisation", help="output folder")
    ap.add_argument("--markdown", metavar="FILE", help="also write the tables as a Markdown page")
    ap.add_argument("--quick", action="store_true", help="two coarse meshes and two cases (a smoke test)")
    args = ap.parse_args(argv)
    base = panel.Panel()
    slots = (base.slot_width, base.slot_length, base.slot_pitch_across, base.slot_pitch_along)
    print("mesh convergence, default slots")
    mesh_rows = []
    for per_mm in (2, 4) if args.quick else (2, 4, 8, 16):
        t0 = time.perf_counter()
        c = cell_stiffness(*slots, per_mm=per_mm)
        mesh_rows.append({"lines_per_mm": per_mm, "elements": c.elements, "efficiency": c.uniaxial,
                          "wall_s": time.perf_counter() - t0})
        print(f"  {per_mm:>2} per mm, {c.elements:>5} elements: E*/E = {c.uniaxial:.6f} ({mesh_rows[-1]['wall_s']:.1f} s)")
    rows = []
    for label, changes in CASES[:2] if args.quick else CASES:
        pm = dataclasses.replace(base, **changes)
        eff, change = slot_efficiency(pm.slot_width, pm.slot_length, pm.slot_pitch_across, pm.slot_pitch_along)
        rows.append({"case": label, "pitch_across_mm": pm.slot_pitch_across * 1e3, "pitch_along_mm": pm.slot_pitch_along * 1e3,
                     "open_area": pm.open_area, "efficiency_fe": eff, "mesh_change": change,
                     "efficiency_net_section": pm.net_section_efficiency,
                     "stiffness_fe_N_per_m": eff * pm.youngs_modulus * pm.width * pm.thickness / pm.length,
                     "stiffness_net_section_N_per_m": pm.net_section_efficiency * pm.youngs_modulus * pm.width
                     * pm.thickness / pm.length})
    for nu in () if args.quick else (0.40, 0.49):
        eff, change = slot_efficiency(*slots, poisson=nu)
        rows.append({"case": f"Poisson {nu:g}", "pitch_across_mm": 8.0, "pitch_along_mm": 26.0, "open_area": base.open_area,
                     "efficiency_fe": eff, "mesh_change": change, "efficiency_net_section": base.net_section_efficiency,
                     "stiffness_fe_N_per_m": eff * base.youngs_modulus * base.width * base.thickness / base.length,
                     "stiffness_net_section_N_per_m": base.net_section_efficiency * base.youngs_modulus * base.width
                     * base.thickness / base.length})
    print(f"\n{'case':<20} {'open area':>9} {'E*/E (FE)':>10} {'net-section':>11} {'k FE [N/m]':>11} {'k net [N/m]':>11}")
    for r in rows:
        print(f"{r['case']:<20} {r['open_area']:>9.3f} {r['efficiency_fe']:>10.4f} {r['efficiency_net_section']:>11.4f}"
              f" {r['stiffness_fe_N_per_m']:>11.0f} {r['stiffness_net_section_N_per_m']:>11.0f}")
    out = Path(args.out)
    write_table(out / "panel_homogenisation.csv", tuple(rows[0]), rows)
    if args.markdown:
        lines = [provenance(command_line()), "", "### The slotted sheet's homogenised stiffness", "",
                 "Plane stress, a quarter of one slot's cell with symmetry on its edges, biquadratic quadrilaterals "
                 "(scikit-fem); E* / E along the span under uniaxial mean stress. The slots 3 x 20 mm (Table 1), "
                 "rectangular; the pitch is an assumption (default 8 mm across, 26 mm along). k: the nominal "
                 "stiffness eta E b t / L0 of the straight strip.", "",
                 "| lines per mm | elements | E* / E | wall [s] |", "|---:|---:|---:|---:|"]
        lines += [f"| {r['lines_per_mm']} | {r['elements']} | {r['efficiency']:.6f} | {r['wall_s']:.1f} |" for r in mesh_rows]
        lines += ["", "| case | open area | E* / E (FE) | net-section | k FE [N/m] | k net-section [N/m] |",
                  "|---|---:|---:|---:|---:|---:|"]
        lines += [f"| {r['case']} | {r['open_area']:.3f} | {r['efficiency_fe']:.4f} | {r['efficiency_net_section']:.4f} | "
                  f"{r['stiffness_fe_N_per_m']:.0f} | {r['stiffness_net_section_N_per_m']:.0f} |" for r in rows]
        print(f"wrote {write_data_atomic(Path(args.markdown), chr(10).join(lines) + chr(10))}")
    print(f"wrote {out / 'panel_homogenisation.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
