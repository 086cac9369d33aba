"""The package's shape: no import cycle, the command line on top, the models inside the wheel."""

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "vffs_mj"


def _load_import_graph():
    """analysis/import_graph.py's reader: the one copy of the package's import graph."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("import_graph", ROOT / "analysis" / "import_graph.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def import_graph() -> dict[str, set[str]]:
    """module -> package modules it imports anywhere (functions included, TYPE_CHECKING blocks not;
    a package's __init__ depends on the modules it imports, so a cycle through it counts)."""
    return _load_import_graph().import_graph()


def test_no_import_cycle():
    edges = import_graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in edges[m]:
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(d):] + [d]))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in edges:
        if m not in state:
            visit(m)


def test_the_library_never_imports_the_command_line():
    for module, deps in import_graph().items():
        if not module.startswith("vffs_mj.cli"):
            assert not any(d.startswith("vffs_mj.cli") for d in deps), module


def test_no_undefined_names_or_unused_imports():
    # Pyflakes' checks through ruff: syntax errors (E9), undefined names (F82: an unimported
    # math.inf crashed a Newmark sweep on a never-pulling screen), unused imports (F401).
    r = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise",
                        "--select", "E9,F63,F7,F82,F401", "vffs_mj", "tests", "analysis", "examples"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


CAPABILITIES = ("sweep", "compare", "simulate", "run_up", "run_down", "run_study", "periodic_curve", "solutions_at",
                "continue_parameter", "operating_point", "design", "design_map", "robust", "fit", "measure",
                "parameter_curve", "build", "load")
RESULTS = ("ContinuationResult", "PeriodicOrbit", "DesignResult", "DesignMap", "RobustResult", "FitResult",
           "RunResult", "Measurement", "StudyResult", "SweepResult", "Comparison", "TimeSeries")


def test_every_capability_and_result_is_one_name_away():
    import vffs_mj

    for name in CAPABILITIES:
        assert name in vffs_mj.__all__ and callable(getattr(vffs_mj, name)), name
    for name in RESULTS:
        assert name in vffs_mj.__all__ and isinstance(getattr(vffs_mj, name), type), name
    for name in vffs_mj.__all__:
        getattr(vffs_mj, name)  # every listed name resolves
    assert vffs_mj.periodic_curve is vffs_mj.continue_frequency


def test_no_module_shadows_a_public_function():
    import vffs_mj

    for name in CAPABILITIES:
        assert not (PACKAGE / f"{name}.py").exists() and not (PACKAGE / name).is_dir(), name
    for sub in PACKAGE.iterdir():  # no subpackage shares a name with a top-level function
        if (sub / "__init__.py").exists():
            assert sub.name not in vffs_mj.__all__ or sub.name == "panel", sub.name


def test_import_is_light_and_public_names_load_on_use():
    # PEP 562: import vffs_mj (and a CLI argument error) must not pay for mujoco, dask or matplotlib
    code = ("import sys, vffs_mj; heavy = [m for m in ('mujoco', 'dask', 'distributed', 'matplotlib', 'xarray', "
            "'scipy') if m in sys.modules]; assert not heavy, heavy; vffs_mj.Params.preset('paper'); "
            "assert 'mujoco' not in sys.modules; vffs_mj.simulate; assert 'mujoco' in sys.modules")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr


def test_former_module_paths_warn_but_work_and_never_shadow_the_functions():
    code = """
import warnings, vffs_mj
warnings.simplefilter("error", DeprecationWarning)
import vffs_mj.design                       # an alias: found in sys.modules, no package attribute set
assert callable(vffs_mj.design) and vffs_mj.design.__name__ == "design", vffs_mj.design
try:
    from vffs_mj.design import design
except DeprecationWarning as w:
    assert "vffs_mj.sizing.targets" in str(w), w
else:
    raise AssertionError("no DeprecationWarning")
warnings.simplefilter("ignore", DeprecationWarning)
from vffs_mj.design import design as old
from vffs_mj.continuation import continue_frequency
from vffs_mj.mujoco_engine import Stepper
from vffs_mj.sizing.targets import design as new
assert old is new is vffs_mj.design
from vffs_mj import fit, measure, robust, design_map
assert all(callable(f) and not isinstance(f, type(vffs_mj)) for f in (fit, measure, robust, design_map))
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr


def test_no_private_argparse_attributes():
    for path in (PACKAGE / "cli").glob("*.py"):
        assert "_negative_number_matcher" not in path.read_text(), path


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    # Built from a copy of the checkout, so that no build/ folder is left in (or reused from) it.
    src = tmp_path_factory.mktemp("src") / "vffs-mj"
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "*.egg-info", "results", "figures", ".pytest_cache", "__pycache__"))
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                           "-w", str(out), str(src)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (path,) = out.glob("vffs_mj-*.whl")
    return path


def test_wheel_carries_every_mjcf_file(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    sources = [p.relative_to(ROOT).as_posix() for p in (ROOT / "mjcf").rglob("*") if p.is_file()]
    assert sources
    for rel in sources:
        assert f"vffs_mj/{rel}" in names, rel


def test_installed_wheel_runs_the_mujoco_method_from_another_folder(wheel, tmp_path):
    # The wheel unpacked on its own (no checkout on the path), run from an unrelated folder.
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site), MPLBACKEND="Agg")
    code = ("import sys, vffs_mj, vffs_mj.cli; assert vffs_mj.__file__.startswith(sys.argv[1]), vffs_mj.__file__; "
            "sys.exit(vffs_mj.cli.main(['sweep', '--method', 'mujoco', '--omega', '90:100:2', '--quiet']))")
    proc = subprocess.run([sys.executable, "-c", code, str(site)], cwd=work, env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (work / "results" / "sweep.csv").read_text().count("mujoco") == 4


@pytest.mark.parametrize("argv", [["--help"], ["sweep", "--omega", "-1:150:10"], ["runup", "--to", "-5"],
                                  ["map", "--omega", "100", "--vary", "x"], ["panel", "spectrum", "--slack-mm", "1,x"],
                                  ["fit", "missing.csv", "--fit", "screen.k2x"]])
def test_help_and_argument_errors_load_no_heavy_module(argv):
    # Issue #20 item 13: every argument error cost 2.4-3.6 s of imports. The command line checks
    # its arguments first: mujoco, dask, matplotlib, xarray and scipy.signal come with the work.
    code = ("import sys, vffs_mj.cli\n"
            "try:\n    rc = vffs_mj.cli.main(sys.argv[1:])\nexcept SystemExit as e:\n    rc = e.code\n"
            "heavy = [m for m in ('mujoco', 'dask', 'distributed', 'matplotlib', 'xarray', 'scipy.signal') "
            "if m in sys.modules]\nassert not heavy, heavy\nsys.exit(rc)")
    proc = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode in (0, 2), proc.stderr
    assert "AssertionError" not in proc.stderr, proc.stderr


def _message_literals(call):
    """The text of the string literals (f-string parts included) among a call's arguments."""
    import ast

    for node in ast.walk(call):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.value


def test_library_messages_name_parameters_not_flags():
    # Issue #19 item 4: 26 library messages named command-line flags (--omega, --set, --scatter)
    # that a notebook user never typed. The library names its arguments; cli.options.cli_message
    # puts the flag in.
    import ast
    import re

    flag = re.compile(r"(^|[\s(])--[a-z]")
    found = []
    for path in PACKAGE.rglob("*.py"):
        if "cli" in path.relative_to(PACKAGE).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                name = getattr(node.func, "id", getattr(node.func, "attr", ""))
                if name in ("ParamError", "SimulationError", "warn", "append") and any(
                        flag.search(text) for text in _message_literals(node)):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not found, found


def test_the_clis_methods_are_the_sweeps():
    # The CLI lists its choices without importing the library (its --help is fast); the sweep's
    # runners are the one list of methods it must agree with.
    from vffs_mj.sweeps import EXTRA_METHODS, METHODS, RUNNERS

    assert set(RUNNERS) == set(METHODS) | set(EXTRA_METHODS)
    src = (ROOT / "vffs_mj" / "cli" / "screen.py").read_text()
    choices = re.search(r'"--method".*?choices=\[([^\]]*)\]', src, re.S).group(1)
    assert [c.strip().strip('"') for c in choices.split(",")] == [*METHODS, "all", *EXTRA_METHODS]
