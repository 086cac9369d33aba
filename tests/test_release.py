"""Ready to cite and to release (issue #24 item 7): one version, the license, the citation, and the
sdist and wheel of `make dist` installed into fresh environments and run from another folder."""

import re
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import pytest

import vffs_mj

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_version_lives_in_one_place():
    project = PYPROJECT["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "vffs_mj.__version__"}
    out = subprocess.run([sys.executable, "-m", "vffs_mj.cli", "--version"], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.stdout.strip() == f"vffs-mj {vffs_mj.__version__}", out


def test_license_and_citation_agree_with_pyproject():
    assert PYPROJECT["project"]["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert re.search(rf'^version: "{re.escape(vffs_mj.__version__)}"$', cff, re.M), \
        "CITATION.cff's version differs from vffs_mj.__version__"
    assert re.search(r"^license: MIT$", cff, re.M)
    # the paper it implements, as a reference
    assert "Nonlinear Model of Vibrating Flip-Flow Screens That Considers the Effects of Screen Panels" in cff


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """`make dist`'s two commands, on a copy of the checkout (no build/ left in it)."""
    import shutil

    src = tmp_path_factory.mktemp("src") / "vffs-mj"
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "dist", "*.egg-info", "results", "figures", ".pytest_cache", "__pycache__",
        "_build", "auto_examples", "reference"))
    out = tmp_path_factory.mktemp("dist")
    make = (ROOT / "Makefile").read_text()
    assert "pip wheel --quiet --no-deps --no-build-isolation -w dist ." in make and "build_sdist('dist')" in make
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                    str(out), "."], cwd=src, check=True, capture_output=True, timeout=300)
    subprocess.run([sys.executable, "-c", f"from setuptools import build_meta as b; b.build_sdist({str(out)!r})"],
                   cwd=src, check=True, capture_output=True, timeout=300)
    (wheel,) = out.glob("vffs_mj-*.whl")
    (sdist,) = out.glob("vffs_mj-*.tar.gz")
    return {"wheel": wheel, "sdist": sdist}


def _fresh_env(where: Path) -> Path:
    """A new virtual environment whose dependencies come from the locked one (a .pth line), so the
    test needs no download; the package itself is only what gets installed into it."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where)], check=True, timeout=120)
    site = where / Path(sysconfig.get_path("purelib")).relative_to(sysconfig.get_paths()["data"])
    site.mkdir(parents=True, exist_ok=True)
    (site / "_locked_dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n")
    return site


@pytest.mark.parametrize("kind", ["wheel", "sdist"])
def test_dist_installs_into_a_fresh_environment_and_runs_from_another_folder(dist, kind, tmp_path):
    env = tmp_path / "env"
    site = _fresh_env(env)
    proc = subprocess.run([sys.executable, "-m", "pip", "--python", str(env / "bin" / "python"), "install",
                           "-q", "--no-deps", "--no-index", "--no-build-isolation", str(dist[kind])],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    where = subprocess.run([str(env / "bin" / "python"), "-c", "import vffs_mj, vffs_mj.planar; print(vffs_mj.__file__)"],
                           cwd=work, capture_output=True, text=True, timeout=120)
    assert where.stdout.strip().startswith(str(site)), where
    version = subprocess.run([str(env / "bin" / "vffs"), "--version"], cwd=work, capture_output=True, text=True)
    assert version.stdout.strip() == f"vffs-mj {vffs_mj.__version__}"
    # The analytic method: the MuJoCo method from the wheel is test_architecture's, and a fresh
    # install compiles the numba kernels first (30 s measured here).
    run = subprocess.run([str(env / "bin" / "vffs"), "sweep", "--method", "analytic", "--omega", "90:100:2", "--quiet"],
                         cwd=work, capture_output=True, text=True, timeout=300, env={"MPLBACKEND": "Agg", "PATH": ""})
    assert run.returncode == 0, run.stderr[-2000:]
    rows = (work / "results" / "sweep.csv").read_text().splitlines()
    assert len(rows) > 2 and all(r.startswith("analytic,") for r in rows[1:])
    planar = subprocess.run([str(env / "bin" / "vffs"), "modes", "--preset", "paper-planar", "--out", "m", "--quiet"],
                            cwd=work, capture_output=True, text=True, timeout=300, env={"MPLBACKEND": "Agg", "PATH": ""})
    assert planar.returncode == 0, planar.stderr[-2000:]
    assert (work / "m" / "modes.csv").exists()
