"""Shared fixtures: the paper's parameters."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from vffs_mj.params import PRESETS  # noqa: E402


@pytest.fixture
def paper():
    """Table 2 of the paper, 8 panels of 121,000 N/m, e = 6 mm (Section IV.A.3)."""
    return PRESETS["paper"]
