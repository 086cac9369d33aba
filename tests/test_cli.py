"""The vffs command line: outputs, round trips, and one-line errors with exit status 2."""

import csv
import subprocess
import sys

import pytest

from vffs_mj.cli import main
from vffs_mj.params import ParamError, load


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "vffs_mj.cli", *args], capture_output=True, text=True)


def test_help_on_every_command():
    out = run_cli("--help")
    assert out.returncode == 0
    commands = ["sweep", "config", "export-mjcf", "simulate", "view", "study", "material", "panel"]
    for c in commands:
        assert c in out.stdout
        r = run_cli(c, "--help")
        assert r.returncode == 0 and "usage" in r.stdout


def test_analytic_sweep_writes_csv_and_png(tmp_path, capsys):
    assert main(["sweep", "--omega", "60:130:40", "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    assert {"method", "direction", "omega_rad_s", "B1_mm", "B2_mm"} <= set(rows[0])
    assert all(r["method"] == "analytic" and r["direction"] == "" for r in rows)
    w = [float(r["omega_rad_s"]) for r in rows]
    assert min(w) >= 60 and max(w) <= 130
    assert (tmp_path / "sweep.png").stat().st_size > 10000
    printed = capsys.readouterr().out
    # Section IV.B.2: B1 peaks at 115.7 rad/s (the table prints two decimals: 115.69).
    assert "B1 peak" in printed and ("115.6" in printed or "115.7" in printed)


def test_sweep_other_screen_from_config(tmp_path):
    cfg = tmp_path / "other.toml"
    cfg.write_text("[screen]\nm1 = 1500.0\nk2x = 4.0e6\n[panels]\ncount = 6\nk3 = 3.0e5\nslack = 0.004\n")
    r = run_cli("sweep", "--config", str(cfg), "--out", str(tmp_path / "o"), "--omega", "5:200:50")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "sweep.csv").exists()


def test_config_round_trip(tmp_path, capsys):
    assert main(["config", "--set", "panels.slack=0.012", "--set", "screen.m1=900"]) == 0
    f = tmp_path / "c.toml"
    f.write_text(capsys.readouterr().out)
    p = load(f)
    assert p.panels.slack == 0.012 and p.screen.m1 == 900.0


def test_export_mjcf(tmp_path):
    out = tmp_path / "s.xml"
    assert main(["export-mjcf", "--set", "panels.count=4", "-o", str(out), "--quiet"]) == 0
    import mujoco

    assert mujoco.MjModel.from_xml_path(str(out)).ntendon == 4


def test_malformed_toml_exit_2(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[screen]\nm1 = = 3\n")
    r = run_cli("config", "--config", str(f))
    assert r.returncode == 2 and "not valid TOML" in r.stderr and "Traceback" not in r.stderr


def test_engine_sweep_rows_and_compare(tmp_path):
    out = tmp_path / "o"
    r = run_cli("sweep", "--method", "all", "--omega", "60:110:6", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""  # no progress bar when stderr is not a terminal
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    engine = [x for x in rows if x["method"] == "mujoco"]
    assert {x["direction"] for x in engine} == {"up", "down"}
    assert len(engine) == 12 and all(x["converged"] == "true" for x in engine)
    assert {x["method"] for x in rows} == {"analytic", "periodic", "mujoco", "newmark"}
    comp = list(csv.DictReader(open(out / "compare.csv")))
    assert {"B1_analytic_mm", "B2_analytic_mm", "B1_diff_pct", "B2_diff_pct"} <= set(comp[0])
    assert {"B1_periodic_mm", "B2_periodic_mm", "B1_periodic_diff_pct", "B2_periodic_diff_pct"} <= set(comp[0])
    assert {r["method"] for r in comp} == {"analytic", "mujoco", "newmark"}
    # The engine against the exact orbits: within 0.25 % on this single-valued grid (measured
    # 0.045 %; 5x for the steady-state test, which leaves more behind on other grids).
    assert max(abs(float(r["B2_periodic_diff_pct"])) for r in comp if r["method"] == "mujoco") < 0.25
    assert (out / "bifurcations.csv").read_text().startswith("type,omega_rad_s,B1_mm,B2_mm")
    assert (out / "compare.png").exists()


def test_simulate_writes_time_series(tmp_path):
    out = tmp_path / "s"
    r = run_cli("simulate", "--omega", "100", "--duration", "0.2", "--from-rest", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "simulation.csv")))
    assert list(rows[0])[:4] == ["time_s", "x1_mm", "x2_mm", "panel_force_N"]
    assert "exciter_force_N" in rows[0] and "panel8_N" in rows[0]
    assert float(rows[-1]["time_s"]) == pytest.approx(0.2, abs=2e-3)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["sweep", "--set", "panels.count=7"], "panels.count"),
        (["sweep", "--set", "screen.m1=-3"], "screen.m1"),
        (["sweep", "--set", "screen.m1=nan"], "screen.m1"),
        (["sweep", "--set", "screen.k1=3"], "did you mean"),
        (["sweep", "--set", "panels.slack=abc"], "panels.slack"),
        (["sweep", "--omega", "10:5:3"], "--omega"),
        (["sweep", "--omega", "1:150"], "--omega"),
        (["sweep", "--omega", "1:150:x"], "--omega"),
        (["sweep", "--config", "/nonexistent.toml"], "does not exist"),
        (["config", "--set", "nonsense"], "KEY=VALUE"),
        (["simulate", "--omega", "-1", "--duration", "1"], "--omega"),
        (["simulate", "--omega", "100", "--duration", "nan"], "--duration"),
        (["simulate", "--omega", "0.2", "--duration", "1"], "omega = 0.2"),
        (["simulate", "--omega", "100", "--duration", "0.01"], "one period"),
        (["view", "/nonexistent.rrd"], "does not exist"),
        (["sweep", "--method", "mujoco", "--omega", "0.1:10:5"], "omega = 0.1"),
        (["sweep", "--method", "foo"], "--method"),
        (["sweep", "--set", "panels.count=100000000"], "panels.count"),
        (["sweep", "--set", "screen.m1=1e300"], "screen.m1"),
        (["sweep", "--omega", "1e-300:1e-299:3"], "--omega"),
        (["sweep", "--out", "/proc/vffs_no"], "--out"),
        (["sweep", "--rrd", "/proc/vffs_no/x.rrd"], "--rrd"),
        (["study", "slak"], "did you mean 'slack'"),
        (["study", "slack", "--set", "panels.count=0"], "panels.count"),
        (["material", "--shore", "150"], "150"),
        (["panel", "spectrum", "--slack-mm", "1,x"], "--slack-mm"),
        (["panel", "spectrum", "--freq-hz", "1e-9"], "--freq-hz"),
        (["panel", "spectrum", "--set", "panels.loss_factor=2"], "panels.loss_factor = 2"),
        (["panel", "stiffness", "--set", "panels.loss_reference_hz=0"], "panels.loss_reference_hz"),
        (["sweep", "--set", "panels.loss_factor=-0.5"], "panels.loss_factor = -0.5: must be in [0, 2)"),
        (["panel", "operating", "--omega", "98.6", "--bandwidth-hz", "5000"], "--bandwidth-hz"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path, args, needle):
    out = tmp_path / "o"
    takes_out = args[0] in ("simulate", "sweep", "study", "panel") and "--out" not in args
    r = run_cli(*args, *(["--out", str(out)] if takes_out else []))
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()  # nothing is created for a rejected command


def test_export_onto_a_folder_leaves_nothing(tmp_path):
    target = tmp_path / "adir"
    target.mkdir()
    r = run_cli("export-mjcf", "-o", str(target))
    assert r.returncode == 2 and "is a folder" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"]


def test_overrides_do_not_depend_on_order():
    a = load(overrides=["panels.k3=300000", "panels.count=6"])
    b = load(overrides=["panels.count=6", "panels.k3=300000"])
    assert a == b and a.panels.k3 == pytest.approx(3e5)
    for order in (["panels.k3=484000", "panels.count=0"], ["panels.count=0", "panels.k3=484000"]):
        with pytest.raises(ParamError, match="panels.k3"):
            load(overrides=order)


def test_help_texts_have_no_doubled_percent_and_config_names_its_source(capsys):
    # Issue #20 item 14: a literal "95 %%" and "KEY=10%%" in --help; vffs config called any screen
    # "Table 2 of the paper".
    from vffs_mj.cli import build_parser, main as cli_main

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        assert "%%" not in p.format_help(), name
    assert cli_main(["config", "--set", "panels.slack=0.01"]) == 0
    assert "Table 2" not in capsys.readouterr().out.splitlines()[0]
    assert cli_main(["config"]) == 0
    assert "Table 2 of the paper" in capsys.readouterr().out.splitlines()[0]


def _sub_parsers(parser, prefix=()):
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield prefix + (name,), sub
                yield from _sub_parsers(sub, prefix + (name,))


def test_every_command_writes_into_its_own_default_folder():
    # Issue #20 item 8: vffs measure wrote results/sweep.csv over the sweep's, vffs fit used out/.
    from vffs_mj.cli import build_parser

    defaults = {}
    for names, sub in _sub_parsers(build_parser()):
        for action in sub._actions:
            if "--out" in action.option_strings:
                defaults[" ".join(names)] = str(action.default)
    assert defaults["sweep"] == "results"
    assert defaults["measure"] == "results/measure" and defaults["fit"] == "results/fit"
    assert len(set(defaults.values())) == len(defaults), defaults  # no two commands share a folder
    assert set(defaults) >= {"sweep", "study", "simulate", "continue", "design", "map", "robust", "runup",
                             "rundown", "measure", "fit", "panel spectrum", "panel stiffness"}, defaults
