"""The comparison picks the nearest stable analytic solution."""

import numpy as np
import pytest

from vffs_mj.analytic import solve_at_frequency
from vffs_mj.comparison import compare
from vffs_mj.results import Curve, SweepResult


def test_the_unstable_middle_branch_is_never_the_reference(paper):
    # Fig. 9(b) case at 114 rad/s: three solutions; a point sitting exactly on the middle one
    # is compared with the nearer of the two stable ones.
    params = paper.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    w = np.array([114.0])
    sol = solve_at_frequency(w, params).B2[0]
    assert np.sum(np.isfinite(sol)) == 3
    low, mid, high = sol
    fake = Curve(method="mujoco", direction="up", omega=w, B1=np.array([0.01]), B2=np.array([mid]),
                 beta1=np.array([np.nan]), beta2=np.array([np.nan]), converged=np.array([True]))
    row = compare(SweepResult(params=params, curves=(fake,))).rows[0]
    nearest_stable = low if abs(mid - low) < abs(high - mid) else high
    assert row["B2_analytic_mm"] == pytest.approx(nearest_stable * 1e3, rel=1e-12)
    assert row["analytic_solutions"] == 3 and row["multivalued"]
