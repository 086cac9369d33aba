"""Smoke test of analysis/paper_figures.py on reduced grids."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_paper_figures_quick(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "analysis" / "paper_figures.py"), "--out", str(tmp_path),
                        "--quick", "--no-panel"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    for name in ("nonlinearity", "classical", "stiffness", "slack"):
        assert (tmp_path / f"{name}.png").exists() and (tmp_path / f"{name}_table.csv").exists()
    index = (tmp_path / "index.html").read_text()
    assert index.count("<img") == 4 and "<table>" in index
    assert "analytic vs paper" in (tmp_path / "accuracy.md").read_text()
