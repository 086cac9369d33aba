"""Issue #19 item 3: every result class follows one protocol (vffs_mj.protocol).

Each class in RESULT_CLASSES is built here from a small, real computation. Then the test
checks the protocol on it: the one-line repr, plot() writing nothing, to_pandas() with numeric
columns, to_csv() holding the same table, write() making its files and, without a plot,
removing a stale figure, and summary() as text.
"""

from __future__ import annotations

import csv
import html
import importlib

import numpy as np
import pytest

import vffs_mj as vf
from vffs_mj.protocol import RESULT_CLASSES, Result, ResultProtocol

pd = pytest.importorskip("pandas")

PAPER = vf.Params.preset("paper")
PLANAR = vf.Params.preset("paper-planar")

BED_RUNS = vf.BedRuns(duration=0.13, warmup=0.0, start="empty", empty=False)
"""Two periods of a bed starting empty: a few seconds a run."""

LABELS = {"method", "direction", "branch", "response", "steady", "accuracy", "regime", "unit", "key", "curve", "state"}
"""Text columns: labels, not quantities."""


def _sweep():
    return vf.sweep(PAPER, np.linspace(60, 120, 7))


def _comparison():
    return vf.compare(vf.sweep(PAPER, np.linspace(95, 105, 3), method="newmark"))


def _study():
    return vf.run_study("slack", PAPER, quick=True)


def _design():
    return vf.design(PAPER, 100.0, "B2_mm", 17.0, "panels.slack", 0.004, 0.008)


def _map():
    return vf.design_map(PAPER, 100.0, "panels.slack", [0.005, 0.007], "panels.k3", [4e5, 5e5], workers=0)


def _robust():
    from vffs_mj.sizing.robustness import parse_scatter

    return vf.robust(PAPER, 100.0, 3, [parse_scatter("panels.slack=5", PAPER)], seed=1, workers=0)


def _parameter_curve():
    return vf.parameter_curve(PAPER, "panels.slack", 0.004, 0.008, 100.0)


def _fit():
    # Two sweeps' worth of the exact curve of a stiffer screen; k2x fitted from the paper's.
    truth = PAPER.replace(**{"screen.k2x": 3.0e6})
    grid = np.linspace(70.0, 125.0, 12)
    c = vf.sweep(truth, grid, method="periodic").curve("periodic", "grid")
    data = vf.MeasuredCurve(omega=c.omega, direction=np.array(["up"] * len(c.omega)), B1=c.B1, B2=c.B2)
    return vf.fit(data, PAPER, ["screen.k2x"], starts=0)


def _run(ramp_time=1.0, hold=0.5):
    from vffs_mj.machine.exciter import RunSettings

    return vf.run_up(PAPER, 40.0, ramp_time=ramp_time, settings=RunSettings(max_hold=hold))


def _measurement(tmp_path_factory):
    run = _run(ramp_time=6.0, hold=3.0)  # measure() wants more than 8 s
    path = run.to_csv(tmp_path_factory.mktemp("record") / "runup.csv")
    return vf.measure(vf.read_accelerations(path), params=PAPER)


def _spectrum():
    from vffs_mj.panel.studies import spectrum_study

    return spectrum_study([0.006], [0.01], duration=2.048, transient=0.5)


def _stiffness():
    from vffs_mj.panel.studies import stiffness_study

    return stiffness_study(duration=2.048, transient=0.5)


BUILDERS = {
    "SweepResult": lambda f: _sweep(),
    "TimeSeries": lambda f: vf.simulate(PAPER, omega=100.0, duration=0.2),
    "Comparison": lambda f: _comparison(),
    "StudyResult": lambda f: _study(),
    "PeriodicOrbit": lambda f: vf.periodic_orbit(PAPER, 100.0),
    "OperatingPoint": lambda f: vf.operating_point(PAPER, 100.0),
    "ContinuationResult": lambda f: vf.periodic_curve(PAPER, 60.0, 130.0),
    "SolutionsAt": lambda f: vf.solutions_at(PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6}),
                                             [100.0, 115.0, 125.0]),
    "OperatingChart": lambda f: vf.operating_chart(PAPER.replace(**{"panels.k3": 5e6}), "panels.slack", 0.025, 0.035,
                                                   (100.0, 130.0)),
    "DesignResult": lambda f: _design(),
    "DesignMap": lambda f: _map(),
    "RobustResult": lambda f: _robust(),
    "ParameterCurve": lambda f: _parameter_curve(),
    "FitResult": lambda f: _fit(),
    "RunResult": lambda f: _run(),
    "Measurement": _measurement,
    "SpectrumStudy": lambda f: _spectrum(),
    "StiffnessStudy": lambda f: _stiffness(),
    "PanelOperating": lambda f: vf.panel.operating(PAPER, 98.6, duration=2.048, transient=0.5),
    "Modes": lambda f: vf.modes(PLANAR),
    "SyncResult": lambda f: vf.synchronisation(PLANAR, [60.0, 100.0]),
    "BedResult": lambda f: vf.bed(omega=100.0, amplitude=0.002, periods=12, contact_time=3e-4),
    "ScreenBedResult": lambda f: vf.bed(PLANAR, 100.0, deck="screen", duration=0.13, warmup=0.0, empty=False,
                                        feed_rate=0.3),
    "BedMap": lambda f: vf.bed_map(PLANAR, 100.0, ["bed.feed_rate=0.3:0.6:2"], BED_RUNS),
    "BedRobust": lambda f: vf.bed_robust(PLANAR, 100.0, 2, {"bed.friction": "10%"}, BED_RUNS),
}


def _class(path: str):
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


def test_the_list_names_every_result_class():
    names = {p.rpartition(".")[2] for p in RESULT_CLASSES}
    exported = {n for n in vf.__all__ if n.endswith("Result") and n != "Result"}
    assert exported <= names, exported - names
    assert set(BUILDERS) == names  # a new result class needs a builder here
    for path in RESULT_CLASSES:
        cls = _class(path)
        assert issubclass(cls, Result), path
        if not path.startswith("vffs_mj.panel."):
            assert getattr(vf, cls.__name__) is cls, f"vf.{cls.__name__}"


@pytest.mark.parametrize("path", RESULT_CLASSES, ids=lambda p: p.rpartition(".")[2])
def test_protocol(path, tmp_path, tmp_path_factory, monkeypatch):
    import matplotlib.figure
    import matplotlib.pyplot as plt

    cls = _class(path)
    obj = BUILDERS[cls.__name__](tmp_path_factory)
    assert type(obj) is cls
    assert isinstance(obj, ResultProtocol)

    text = repr(obj)
    assert "\n" not in text and len(text) < 200 and text.startswith(f"<{cls.__name__}"), text

    summary = obj.summary()
    assert isinstance(summary, str) and summary.strip() and summary.endswith("\n"), summary

    monkeypatch.chdir(tmp_path)
    fig = obj.plot()
    assert isinstance(fig, matplotlib.figure.Figure) and fig.axes
    plt.close(fig)
    assert list(tmp_path.iterdir()) == []  # plot() writes nothing

    df = obj.to_pandas()
    assert len(df) > 0
    for col in df.columns:
        if col in LABELS or df[col].isna().all():
            continue
        assert pd.api.types.is_numeric_dtype(df[col]) or pd.api.types.is_bool_dtype(df[col]), (col, df[col].dtype)

    # The notebook view (issue #24 item 1): the repr, then the table's header and its first and last rows.
    from html.parser import HTMLParser

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.header, self.rows, self._in = [], 0, None

        def handle_starttag(self, tag, attrs):
            self._in = tag
            self.rows += tag == "tr"

        def handle_data(self, data):
            if self._in == "th":
                self.header.append(data)

    page = obj._repr_html_()
    parsed = Cells()
    parsed.feed(page)
    assert parsed.header == list(df.columns)
    assert parsed.rows - 1 == min(len(df), obj.HTML_ROWS + 1 if len(df) > obj.HTML_ROWS else len(df))
    assert html.escape(text) in page

    path_csv = obj.to_csv(tmp_path / "table.csv")
    with open(path_csv, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(df.columns) and len(rows) - 1 == len(df)

    out = tmp_path / "out"
    written = obj.write(out)
    names = {p.name for p in written}
    assert obj.CSV_NAME in names and obj.PNG_NAME in names, names
    assert all(p.is_file() and p.stat().st_size > 0 and p.parent == out for p in written)
    assert (out / obj.CSV_NAME).read_bytes() == path_csv.read_bytes()

    again = obj.write(out, plot=False)
    figures = {n for n in names if n.endswith(".png")}  # PNG_NAME, and the planar sweep's other plots
    assert not any((out / n).exists() for n in figures)  # a stale figure would not match the new files
    assert {p.name for p in again} == names - figures
