"""Operating quantities of a periodic orbit against eq. (13) (linear case) and a DOP853 integration."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vffs_mj.exact.operating import G, OPERATING_COLUMNS, operating_point
from vffs_mj.params import PRESETS
from vffs_mj.exact.periodic import periodic_orbit
from vffs_mj.marching.reference import eq9_rhs

PAPER = PRESETS["paper"]


@pytest.mark.parametrize("omega", [40.0, 100.0, 140.0])
def test_linear_case_against_eq13(omega):
    # count = 0: eq. (13) is the exact response, x = Im(X exp(i w t)) with the complex amplitudes
    # X = (K - w^2 M + i w C)^-1 [m0 r w^2, 0]; every peak is |complex amplitude|.
    params = PAPER.replace(**{"panels.count": 0})
    s = params.screen
    Mt, m = s.m1 + s.m2 + s.m3, s.m2 + s.m3 / 2
    Z = np.array([[s.k1x - omega**2 * Mt + 1j * omega * s.c1x, omega**2 * m],
                  [omega**2 * m, s.k2x - omega**2 * m + 1j * omega * s.c2x]])
    X1, X2 = np.linalg.solve(Z, [s.m0 * s.r * omega**2, 0.0])
    op = operating_point(periodic_orbit(params, omega))
    w2 = omega**2
    expected = {"X3": abs(X1 - X2), "a1": w2 * abs(X1), "a3": w2 * abs(X1 - X2), "a2": w2 * abs(X2),
                "F_foundation": abs(s.k1x + 1j * omega * s.c1x) * abs(X1),
                "F_shear": abs(s.k2x + 1j * omega * s.c2x) * abs(X2)}
    for name, value in expected.items():
        assert getattr(op, name) == pytest.approx(value, rel=1e-9), name
    assert op.stretched_fraction == 0.0  # no panels: nothing is stretched
    assert math.isnan(op.F_panel)


def test_paper_screen_against_dop853():
    params = PAPER
    omega = 100.0
    orbit = periodic_orbit(params, omega)
    op = operating_point(orbit)
    T = 2 * math.pi / omega
    t = np.linspace(0.0, T, 40001)
    sol = solve_ivp(eq9_rhs(params, omega), (0.0, T), list(orbit.state0), method="DOP853", rtol=1e-12,
                    atol=1e-14, t_eval=t, max_step=T / 400)
    x1, x2, v1, v2 = sol.y
    acc = np.array([eq9_rhs(params, omega)(ti, yi)[2:] for ti, yi in zip(t, sol.y.T)])
    a1, a2 = acc[:, 0], acc[:, 1]
    s, p = params.screen, params.panels
    e, k3 = p.slack, p.k3
    fk = k3 * (np.maximum(x2 - e, 0) + np.minimum(x2 + e, 0))
    x3 = x1 - x2
    ref = {"X3": 0.5 * (x3.max() - x3.min()), "a1": np.abs(a1).max(), "a3": np.abs(a1 - a2).max(),
           "a2": np.abs(a2).max(), "F_foundation": np.abs(s.k1x * x1 + s.c1x * v1).max(),
           "F_shear": np.abs(s.k2x * x2 + s.c2x * v2).max(), "F_panel": np.abs(fk).max() / (p.count / 2),
           "stretched_fraction": np.mean(np.abs(x2[:-1]) > e)}
    # sampled peaks at 40,000 points: relative error about 1e-8; the fraction to 1/40,000
    for name, value in ref.items():
        tol = 1e-4 if name == "stretched_fraction" else 1e-6
        assert getattr(op, name) == pytest.approx(value, rel=tol), name
    assert op.row()["a1_g"] == pytest.approx(op.a1 / G)
    assert list(op.row()) == ["B1_mm", "B2_mm", *OPERATING_COLUMNS]


def test_linear_stretched_fraction_with_e_and_k3_zero_slack():
    # e = 0 with panels: Fk = k3 x2 is linear and the panels are always stretched
    params = PAPER.replace(**{"panels.slack": 0.0})
    op = operating_point(periodic_orbit(params, 100.0))
    assert op.stretched_fraction == 1.0
    # F_panel: the peak of k3 |x2| shared by count/2 panels
    orbit = periodic_orbit(params, 100.0)
    assert op.F_panel == pytest.approx(params.panels.k3 * orbit.B2 / (params.panels.count / 2), rel=1e-6)


def test_sweep_rows_carry_the_columns_for_periodic_only():
    from vffs_mj import sweep

    r = sweep(PAPER, [90.0, 100.0], method="periodic")
    grid = [row for row in r.rows() if row["direction"] == "grid"]
    assert len(grid) == 2
    op = operating_point(periodic_orbit(PAPER, 100.0))
    assert float(grid[1]["a3_g"]) == pytest.approx(op.a3 / G, rel=1e-5)
    a = sweep(PAPER, [90.0, 100.0], method="analytic")
    assert all(row.get("a3_g", "") == "" for row in a.rows())


def test_operating_point_of_a_branch_from_the_parameters():
    # Issue #24 item 1: vf.operating_point(params, omega, branch=...). Fig. 9's strong case has three
    # orbits at 115 rad/s (the exact curve's folds are at 111.32 and 121.25 rad/s, docs/periodic.md):
    # each branch is the orbit of that rank in B2 that periodic_orbit finds from its state, and
    # "worst" is the stable one of largest B2, as vffs design reports.
    import vffs_mj as vf

    strong = PAPER.replace(**{"panels.slack": 0.03, "panels.k3": 5e6})
    orbits = vf.solutions_at(strong, [115.0]).orbits[0]
    assert len(orbits) == 3 and [o.stable for o in orbits] == [True, False, True]
    for branch, k in (("lower", 0), ("middle", 1), ("upper", 2), (1, 1), ("worst", 2)):
        ref = periodic_orbit(strong, 115.0, state0=orbits[k].state0)
        got = vf.operating_point(strong, 115.0, branch=branch)
        assert got.row()["a3_g"] == pytest.approx(operating_point(ref).row()["a3_g"], rel=1e-9), branch
    with pytest.raises(vf.ParamError, match="has 1 orbit"):
        vf.operating_point(strong, 100.0, branch="middle")
    with pytest.raises(vf.ParamError, match="branch 'top'"):
        vf.operating_point(strong, 115.0, branch="top")
    with pytest.raises(vf.ParamError, match="omega"):
        vf.operating_point(periodic_orbit(PAPER, 100.0), 100.0)
