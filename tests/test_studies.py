"""The studies: the slack table against the paper, and a smoke test of each on a reduced grid."""

import csv

import pytest

from vffs_mj.results import CSV_COLUMNS
from vffs_mj.studies import STUDIES, run_study

from data.paper import K3_N_PER_M, SLACK_PEAKS


def test_slack_table_matches_paper(paper):
    # Section IV.B.2: e [mm] -> (w at the B1 peak [rad/s], B1 peak [mm], B2 peak [mm]), printed to
    # 0.1 rad/s and 0.01 mm: the table agrees to half a unit of the last printed digit.
    study = run_study("slack", paper)
    assert len(study.table) == 4
    for row in study.table:
        w, b1, b2 = SLACK_PEAKS[round(row["slack_m"] * 1000)]
        assert row["k3_N_per_m"] == K3_N_PER_M
        assert abs(row["B1_peak_omega_rad_s"] - w) <= 0.05 + 1e-9
        assert abs(row["B1_peak_mm"] - b1) <= 0.005 + 1e-9
        assert abs(row["B2_peak_mm"] - b2) <= 0.005 + 1e-9


def test_stiffness_study_shifts_the_resonance_right(paper):
    # Section IV.B.1: stiffer panels move the second resonance up and raise its peaks.
    rows = run_study("stiffness", paper).table
    w = [r["B1_peak_omega_rad_s"] for r in rows]
    b2 = [r["B2_peak_mm"] for r in rows]
    assert [r["k3_pct_of_k2x"] for r in rows] == [0, 25, 50, 100, 200]
    assert w == sorted(w) and b2 == sorted(b2)


@pytest.mark.parametrize("name", STUDIES)
def test_study_smoke(tmp_path, paper, name):
    study = run_study(name, paper, quick=True)
    files = study.write(tmp_path)
    assert sorted(f.name for f in files) == sorted([f"{name}.csv", f"{name}_table.csv", f"{name}.png",
                                                    f"{name}_params.toml"])
    header = next(csv.reader(open(tmp_path / f"{name}.csv")))
    assert set(CSV_COLUMNS) <= set(header) and len(header) > len(CSV_COLUMNS)
    table = list(csv.DictReader(open(tmp_path / f"{name}_table.csv")))
    assert table
    if name in ("stiffness", "slack"):
        for c in ("B1_peak_mm", "B1_peak_omega_rad_s", "B2_peak_mm", "B2_peak_omega_rad_s", "k3_N_per_m", "slack_m"):
            assert c in table[0]
    if name == "nonlinearity":
        strong = [r for r in table if r["case"] == "strong" and r["method"] == "mujoco"][0]
        # The run-up leaves the upper branch well above the run-down's jump.
        assert float(strong["jump_up_sweep_rad_s"]) > float(strong["jump_down_sweep_rad_s"]) + 3
    assert (tmp_path / f"{name}.png").stat().st_size > 10000
    assert study.table_text().count("\n") >= len(study.table) + 1
