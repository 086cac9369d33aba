"""The Python API as a notebook uses it: names, result objects, no files and no backend switch."""

import os
import subprocess
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import vffs_mj as vf

ROOT = Path(__file__).resolve().parent.parent


def test_issue_one_liner_writes_nothing_and_keeps_the_backend(tmp_path, monkeypatch):
    # The issue's own line, in an empty folder, with a backend the library must leave alone.
    monkeypatch.chdir(tmp_path)
    before = matplotlib.get_backend()
    r = vf.sweep(vf.Params.preset("paper"), method="analytic")
    fig = r.plot()
    assert matplotlib.get_backend() == before
    assert list(tmp_path.iterdir()) == []
    assert len(fig.axes) == 2
    path = r.to_csv(tmp_path / "s.csv")
    assert path.read_text().splitlines()[0].startswith("method,direction,omega_rad_s")
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_plot_draws_into_given_axes():
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1)
    r = vf.sweep(vf.Params.preset("paper"), np.linspace(60, 120, 20))
    assert r.plot(ax=axes) is fig
    assert axes[1].get_lines()  # drawn into the caller's axes
    plt.close(fig)


def test_library_never_calls_matplotlib_use():
    # Only the command line (vffs_mj/cli) chooses a backend, and it only through MPLBACKEND.
    for path in (ROOT / "vffs_mj").rglob("*.py"):
        assert "matplotlib.use(" not in path.read_text(), path


def test_public_names():
    for name in ("Params", "load", "build", "sweep", "simulate", "analytic_curve", "compare", "run_study",
                 "SweepResult", "TimeSeries", "ParamError", "SimulationError", "PRESETS"):
        assert hasattr(vf, name), name
    assert callable(vf.sweep) and callable(vf.compare)  # functions, not modules of that name
    assert vf.Params.preset("paper") == vf.PRESETS["paper"]
    with pytest.raises(vf.ParamError, match="did you mean 'paper'"):
        vf.Params.preset("papr")


def test_to_pandas_is_optional():
    r = vf.sweep(vf.Params.preset("paper"), np.linspace(60, 120, 5))
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            r.to_pandas()
    else:
        df = r.to_pandas()
        assert list(df.columns)[:3] == ["method", "direction", "omega_rad_s"] and len(df) == len(r.rows())


def test_example_script_runs(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "api_tour.py"), str(tmp_path / "out")],
                          capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    for name in ("sweep.csv", "compare.csv", "simulation.csv", "sweep.png", "simulation.png", "sweep.rrd"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    assert "multi-valued between" in proc.stdout


LABELS = {"method", "direction", "branch", "response", "steady", "accuracy"}
"""Text columns of the exported tables: labels, not quantities."""


def test_every_exported_table_has_numeric_columns():
    # Issue #20 item 1: to_pandas() gave strings ('9.97663' as the largest B2, the string max).
    pd = pytest.importorskip("pandas")
    p = vf.Params.preset("paper")
    sweep = vf.sweep(p, np.linspace(40, 130, 31), method="periodic")
    both = vf.sweep(p, np.linspace(90, 110, 5), method="newmark")
    tables = {"sweep periodic": sweep.to_pandas(), "sweep newmark": both.to_pandas(),
              "comparison": vf.compare(both).to_pandas(),
              "simulation": vf.simulate(p, omega=100.0, duration=0.2).to_pandas()}
    for name, df in tables.items():
        assert len(df) > 0, name  # an empty table would pass the dtype check for nothing
        for col in df.columns:
            if col in LABELS:
                continue
            assert pd.api.types.is_numeric_dtype(df[col]) or pd.api.types.is_bool_dtype(df[col]), (name, col, df[col].dtype)
    df = tables["sweep periodic"]
    largest = df.loc[df.method == "periodic", "B2_mm"].max()
    assert isinstance(largest, float) and largest == pytest.approx(max(c.B2.max() for c in sweep.curves
                                                                        if c.method == "periodic") * 1e3, rel=1e-5)
    assert df.stable.dtype == bool
    assert tables["sweep newmark"].periods.dtype.kind == "i"  # whole periods, an integer column


def test_reprs_are_one_line_summaries():
    # Issue #20 item 14: the repr of a Curve dumped 8 KB of arrays.
    p = vf.Params.preset("paper")
    r = vf.sweep(p, np.linspace(60, 120, 5))
    for obj in (r, r.curves[0], vf.simulate(p, omega=100.0, duration=0.1)):
        text = repr(obj)
        assert "\n" not in text and len(text) < 200, text
    assert repr(r.curves[0]).startswith("<Curve analytic: ") and "rad/s" in repr(r.curves[0])


def test_a_designers_day_runs_from_the_top_level_names_alone(tmp_path):
    # Issue #20, done when: the notebook workflow (sweep, the exact curve with folds, a design, a
    # small map, a Monte Carlo, a run-up, a calibration on its own data, pandas and xarray) runs
    # end to end from `import vffs_mj as vf`, with no deep imports.
    script = ROOT / "examples" / "designers_day.py"
    import ast

    imports = [ast.unparse(node) for node in ast.walk(ast.parse(script.read_text()))
               if isinstance(node, (ast.Import, ast.ImportFrom)) and "vffs_mj" in ast.unparse(node)]
    assert imports == ["import vffs_mj as vf"], imports
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "day")], capture_output=True, text=True,
                          env=env, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "folds at [121.25, 111.32] rad/s" in proc.stdout  # the strong case's S (docs/periodic.md)
    assert "fit: k2x = 3e+06 N/m" in proc.stdout
    for name in ("SweepResult/sweep.csv", "ContinuationResult/continuation.csv", "DesignResult/design.csv",
                 "DesignMap/map.nc", "RobustResult/robust.csv", "RunResult/runup.csv", "FitResult/fit.toml"):
        assert (tmp_path / "day" / name).stat().st_size > 0, name


def test_sweep_takes_a_list_of_methods():
    # A helper's note (issue #24 review): method="all" or one name only. A list runs those named,
    # in its order, each once; the curves are those of separate calls.
    import numpy as np

    p = vf.Params.preset("paper")
    grid = np.linspace(60.0, 130.0, 15)
    both = vf.sweep(p, grid, method=["periodic", "analytic", "periodic"])
    assert [c.method for c in both.curves] == ["periodic", "periodic", "analytic"]
    alone = vf.sweep(p, grid, method="analytic").curves[0]
    assert np.array_equal(both.curves[2].B2, alone.B2)
    for bad, words in ((["analytic", 3], "method '3'"), ([], "give at least one"), ("al", "method 'al'"),
                       (["all"], "method 'all'"), (7, "method = 7")):
        with pytest.raises(vf.ParamError, match=words):
            vf.sweep(p, grid, method=bad)
