"""An independent reference for the time-marching tests: eq. (9)-(10) integrated by scipy.

Written from the paper's equations directly (not from the package's code): the state is
(x1, x2, v1, v2); eq. (9) is solved for the accelerations at every evaluation.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp


def eq9_rhs(params, omega):
    """Eq. (9)-(10) as y' = f(t, y), y = (x1, x2, v1, v2), the accelerations by Cramer's rule.

    Eq. (9) with M = m1 + m2 + m3 and m = m2 + m3/2:
        M x1'' - m x2'' = m0 r w^2 sin(w t) - c1x x1' - k1x x1
        m x1'' - m x2'' = c2x x2' + k2x x2 + F_k(x2)
    and eq. (10): F_k = k3 (x2 - e) for x2 > e, k3 (x2 + e) for x2 < -e, 0 in between. Plain
    floats: the fastest a Python right-hand side gets without compiling it. The analysis scripts
    (benchmark baseline, convergence reference) use this same function.
    """
    from ..params import loaded_screen

    s, p = loaded_screen(params), params.panels  # the [load] in m3 and c1x
    M, m = s.total_mass, s.floating_mass
    k3 = p.k3 if p.count else 0.0
    e = p.slack
    F0 = s.m0 * s.r * omega * omega
    c1, k1, c2, k2 = s.c1x, s.k1x, s.c2x, s.k2x
    det = m * m - M * m  # det [[M, -m], [m, -m]]
    sin = math.sin

    def rhs(t, y):
        x1, x2, v1, v2 = y
        if x2 > e:
            fk = k3 * (x2 - e)
        elif x2 < -e:
            fk = k3 * (x2 + e)
        else:
            fk = 0.0
        r1 = F0 * sin(omega * t) - c1 * v1 - k1 * x1
        r2 = c2 * v2 + k2 * x2 + fk
        return [v1, v2, (m * r2 - m * r1) / det, (M * r2 - m * r1) / det]

    return rhs


def scipy_steady(params, omega, y0=(0.0, 0.0, 0.0, 0.0), settle_s=8.0, measure_periods=4):
    """Integrate from ``y0`` at phase 0 for ``settle_s`` (rounded to whole periods), then return
    half the peak-to-peak of x1 and x2 over ``measure_periods`` more periods (finely sampled)."""
    T = 2 * np.pi / omega
    n_settle = int(np.ceil(settle_s / T))
    t_end = (n_settle + measure_periods) * T
    t_eval = np.linspace(n_settle * T, t_end, 4000 * measure_periods + 1)
    sol = solve_ivp(eq9_rhs(params, omega), (0.0, t_end), list(y0), method="DOP853", rtol=1e-10,
                    atol=1e-13, t_eval=t_eval, max_step=T / 50)
    assert sol.success, sol.message
    x1, x2 = sol.y[0], sol.y[1]
    return 0.5 * (x1.max() - x1.min()), 0.5 * (x2.max() - x2.min())
