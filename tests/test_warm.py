"""Engine sweeps started from the exact orbits (``steady="newton"``, vffs_mj.marching.warm), issue #21
items 3 and 4: the same jumps and points as the transient sweep, and accuracy flags that are right."""

import numpy as np
import pytest

from vffs_mj.exact.continuation import continue_frequency, solutions_at
from vffs_mj.marching.newmark import newmark_sweep
from vffs_mj.marching.steady import SteadyState, measure
from vffs_mj.marching.warm import EXACT_TOL, WINDOW, followed_orbits
from vffs_mj.mj.engine import mujoco_sweep
from vffs_mj.params import PRESETS

PAPER = PRESETS["paper"]
STRONG = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})  # Fig. 9: two folds, a jump each way
GRID = np.linspace(100.0, 130.0, 61)


@pytest.fixture(scope="module")
def strong_sweeps():
    return {mode: mujoco_sweep(STRONG, GRID, ("up", "down"), steady=mode) for mode in ("newton", "transient")}


def _jump(c):
    k = int(np.argmax(np.abs(np.diff(c.B2))))
    return c.omega[k], c.omega[k + 1]


def _closer_to_exact(sol, w, new, old):
    """Whether amplitudes ``new`` are nearer than ``old`` to the stable exact orbit of their branch."""
    j = int(np.argmin(np.abs(sol.omega - w)))
    o = min((o for o in sol.orbits[j] if o.stable), key=lambda o: abs(o.B2 - new[1]))
    ref = np.array([o.B1, o.B2])
    return np.max(np.abs(np.asarray(new) - ref) / ref) < np.max(np.abs(np.asarray(old) - ref) / ref)


def test_newton_sweep_has_the_transient_sweeps_jumps_and_points(strong_sweeps):
    sol = solutions_at(STRONG, GRID)
    for new, old in zip(strong_sweeps["newton"], strong_sweeps["transient"]):
        assert new.direction == old.direction
        assert _jump(new) == _jump(old)
        ok = new.converged & old.converged
        assert ok.sum() >= len(GRID) - 2
        rel = np.maximum(np.abs(new.B1 - old.B1) / old.B1, np.abs(new.B2 - old.B2) / old.B2)
        same = ok & (new.accuracy != "refined")
        # Measured: 7.8e-5 at most on 301 points over 1-150 rad/s and here (the transient points
        # carry their steady-state tolerance of 1e-4); the issue asks for 1e-4.
        assert rel[same].max() < 1e-4
        # a refined point is the engine's orbit at 2N or 4N steps: nearer the exact orbit than the
        # transient point at N (measured here 2.8e-4 .. 1.1e-3 from it)
        for i in np.nonzero(ok & (new.accuracy == "refined"))[0]:
            assert _closer_to_exact(sol, new.omega[i], (new.B1[i], new.B2[i]), (old.B1[i], old.B2[i]))


def test_points_next_to_an_exact_fold_are_stepped_in_order(strong_sweeps):
    folds = [b.omega for b in continue_frequency(STRONG, GRID[0], GRID[-1]).bifurcations if b.type == "fold"]
    assert len(folds) == 2
    for c in strong_sweeps["newton"]:
        assert set(c.steady) <= {"newton", "shooting", "transient"}
        near = np.min(np.abs(c.omega[:, None] - np.array(folds)[None, :]), axis=1) < WINDOW
        assert near.any() and not np.any(c.steady[near] == "newton")
        assert np.mean(c.steady == "newton") > 0.9
    for c in strong_sweeps["transient"]:
        assert set(c.steady) == {"transient"}


def test_accuracy_flags_hold_against_the_exact_orbits(strong_sweeps):
    """An independent check of the flags: each point's distance from the exact orbit of its branch
    (the stable exact orbit nearest in B2 at its frequency, by the continuation's solutions_at)."""
    sol = solutions_at(STRONG, GRID)
    checked = 0
    for c in strong_sweeps["newton"]:
        assert set(c.accuracy) <= {"", "fine", "refined", "coarse"}
        for i, w in enumerate(c.omega):
            if not c.converged[i] or c.accuracy[i] == "":
                continue
            j = int(np.argmin(np.abs(sol.omega - w)))
            o = min((o for o in sol.orbits[j] if o.stable), key=lambda o: abs(o.B2 - c.B2[i]))
            d = max(abs(c.B1[i] - o.B1) / o.B1, abs(c.B2[i] - o.B2) / o.B2)
            if c.accuracy[i] in ("fine", "refined"):
                assert d <= EXACT_TOL  # the point is within 0.05 % of the exact orbit, as flagged
            else:
                assert d > EXACT_TOL
            # the reported error is that distance (the same exact orbit, to Newton's tolerance)
            assert c.accuracy_error[i] == pytest.approx(d, rel=1e-6, abs=1e-9)
            checked += 1
    assert checked >= len(GRID)
    # the upper branch of the strong case at 48 steps a period is 0.1-0.3 % off: flagged
    up = next(c for c in strong_sweeps["newton"] if c.direction == "up")
    assert np.any(up.accuracy == "coarse")


def test_the_followed_branch_jumps_at_the_exact_folds():
    curve = continue_frequency(STRONG, GRID[0], GRID[-1])
    upper, lower = sorted(b.omega for b in curve.bifurcations if b.type == "fold")[::-1]
    for grid, fold in ((GRID, upper), (GRID[::-1], lower)):
        starts = followed_orbits(STRONG, grid, window=0.0)
        B2 = np.array([np.nan if s is None else s.B2 for s in starts])
        k = int(np.nanargmax(np.abs(np.diff(B2))))
        lo, hi = sorted((grid[k], grid[k + 1]))
        assert lo <= fold <= hi  # the sweep leaves its branch where the exact curve folds back


def test_one_period_of_an_orbit_is_measured_as_a_marched_record():
    # x = sin(w t + pi/2 - pi/n): the maximum half a step before the seam, between the last sample
    # of the period and the first of the next
    n, w = 48, 100.0
    k = np.arange(1, 3 * n + 1)
    x = np.vstack([np.cos(2 * np.pi * k / n - np.pi / n)] * 2)
    st = SteadyState()
    marched = measure(x, n, w, 3, True, st)
    one = measure(x[:, -n:], n, w, 1, True, st, orbit=True)
    assert one.amplitude == pytest.approx(marched.amplitude, rel=1e-15)
    assert marched.amplitude[0] == pytest.approx(1.0, rel=1e-5)  # the parabola refines the peak
    unrefined = measure(x[:, -n:], n, w, 1, True, st)  # one period alone: the seam's peak is missed
    assert unrefined.amplitude[0] < 1.0 - 1e-3


def test_newmark_newton_sweep_agrees_with_its_transient_sweep():
    grid = np.linspace(105.0, 125.0, 21)
    new = newmark_sweep(STRONG, grid, steady="newton")
    old = newmark_sweep(STRONG, grid)
    sol = solutions_at(STRONG, grid)
    for a, b in zip(new, old):
        assert _jump(a) == _jump(b)
        ok = a.converged & b.converged
        rel = np.maximum(np.abs(a.B1 - b.B1) / b.B1, np.abs(a.B2 - b.B2) / b.B2)
        same = ok & (a.accuracy != "refined")
        assert rel[same].max() < 1e-4  # measured 2.2e-5 on 60-150 rad/s
        for i in np.nonzero(ok & (a.accuracy == "refined"))[0]:
            assert _closer_to_exact(sol, a.omega[i], (a.B1[i], a.B2[i]), (b.B1[i], b.B2[i]))
        assert "newton" in set(a.steady)


def test_transient_points_are_labelled_by_their_distance_from_the_exact_orbits(strong_sweeps):
    """The transient sweep's labels (distance from the nearest stable exact orbit at each frequency)
    against the newton sweep's (distance from the exact orbit Newton started from): two routes to the
    same orbits, so the distances differ by no more than the two sweeps' amplitudes (1e-4, above)."""
    for old, new in zip(strong_sweeps["transient"], strong_sweeps["newton"]):
        assert set(old.accuracy[old.converged]) <= {"fine", "coarse"}  # no refinement: the values stay
        both = old.converged & new.converged & (new.accuracy != "refined") & (new.accuracy != "")
        # measured 1.9e-5 at most
        assert np.nanmax(np.abs(old.accuracy_error[both] - new.accuracy_error[both])) < 1e-4
        assert np.array_equal(old.accuracy[both] == "fine", old.accuracy_error[both] <= EXACT_TOL)
