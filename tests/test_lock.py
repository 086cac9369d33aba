"""The locked dependency set (requirements-lock.txt) agrees with pyproject and is what is installed.

`make demo` and `make test` install the lock, then the package with --no-deps; `make lock`
re-resolves it. These tests fail when someone edits pyproject's dependencies without `make lock`
(a requirement missing from the lock, a pin outside its range, a pin left over), and when the
environment the suite runs in is not the locked one (skipped under `make test-latest`).
"""

import os
import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parent.parent
LOCK = ROOT / "requirements-lock.txt"
LOCKED_EXTRAS = ("test", "docs")
"""The optional extras that `make lock` resolves (LOCK_EXTRAS in the Makefile)."""


def lock_entries() -> dict[str, dict]:
    """name -> {"version": str, "via": set of names} from uv's annotated requirements format."""
    entries, current = {}, None
    for line in LOCK.read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)", line)
        if m:
            current = canonicalize_name(m.group(1))
            entries[current] = {"version": m.group(2), "via": set()}
            continue
        m = re.match(r"^\s+#\s+(?:via\s+)?([A-Za-z0-9][A-Za-z0-9._-]*)( \(pyproject\.toml\))?\s*$", line)
        if m and current is not None and m.group(1) != "via":
            entries[current]["via"].add("pyproject" if m.group(2) else canonicalize_name(m.group(1)))
    return entries


def direct_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in LOCKED_EXTRAS:
        reqs += [Requirement(r) for r in project["optional-dependencies"][extra]]
    return reqs


def test_the_lock_parses_into_pinned_entries():
    entries = lock_entries()
    assert len(entries) > 20  # the whole tree, not only the direct requirements
    assert all(e["via"] for e in entries.values()), [n for n, e in entries.items() if not e["via"]]


def test_every_requirement_of_pyproject_is_locked_within_its_range():
    entries = lock_entries()
    for req in direct_requirements():
        name = canonicalize_name(req.name)
        assert name in entries, f"{req} is in pyproject but not in the lock: run `make lock`"
        version = entries[name]["version"]
        assert req.specifier.contains(version, prereleases=True), \
            f"the lock pins {name}=={version}, outside pyproject's '{req}': run `make lock`"


def test_the_lock_holds_nothing_that_pyproject_no_longer_asks_for():
    direct = {canonicalize_name(r.name) for r in direct_requirements()}
    entries = lock_entries()
    marked = {n for n, e in entries.items() if "pyproject" in e["via"]}
    assert marked == direct, f"lock and pyproject differ: {sorted(marked ^ direct)}: run `make lock`"
    # every other entry is needed by something that is itself locked
    for name, e in entries.items():
        assert e["via"] & (set(entries) | {"pyproject"}), f"{name} is locked for nothing"


def test_the_majors_that_may_change_results_are_capped():
    caps = {"mujoco", "numpy", "dask", "rerun-sdk"}
    for req in direct_requirements():
        if canonicalize_name(req.name) in caps:
            assert any(s.operator in ("<", "<=", "~=", "==") for s in req.specifier), f"{req} has no upper bound"


@pytest.mark.skipif(os.environ.get("VFFS_UNLOCKED") == "1", reason="make test-latest: newest allowed versions")
def test_the_environment_is_the_locked_one():
    wrong = []
    for name, e in lock_entries().items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            wrong.append(f"{name} not installed (locked {e['version']})")
            continue
        if installed != e["version"]:
            wrong.append(f"{name} {installed} (locked {e['version']})")
    assert not wrong, "not the locked environment (make test installs it): " + "; ".join(wrong)
