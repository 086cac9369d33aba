"""The compiled period map of a piecewise-linear system with dead-zone springs.

The exact periodic orbits (:mod:`vffs_mj.exact.periodic`) integrate a linear system in closed form
on each region of the panels' force and locate the switches between regions on that closed form.
This module is that work, written once for n states and P dead zones, as a few functions that
numba compiles (``numba.njit``; without numba the same functions run as plain Python, slowly).

The system, in first-order form y' = A_r y + b_r(t), has one linear region r per combination of
the panels' states s_p in {-1, 0, +1} (stretched beyond -e_p, slack, stretched beyond +e_p). Panel
p's stretch is a linear function of the state, h_p . y, its rate hv_p . y; panel p leaves its
region where h_p . y - s e_p changes sign. A region's data, for y(t) = y_p(t) + V exp(Lambda tau)
c (eq. P1 of :mod:`~vffs_mj.exact.periodic`), are its eigenvalues ``lam[r]`` (n,), eigenvectors
``V[r]``, their inverse ``Vinv[r]`` (n, n), the constant part of the particular solution
``static[r]`` (n,) and the sampling step ``step[r]`` [s]. Regions are numbered
r = sum_p (s_p + 1) 3^p, so the 2-DOF screen's s = -1, 0, +1 are r = 0, 1, 2. A region is
computed by the caller when first met: the kernel returns the code of a region whose ``ready`` flag
is off, and is called again once it is there.

``flow`` is the period map and its monodromy (the product of the regions' transition matrices:
the panels' force is continuous, so the saltation matrices are the identity), and records the
segments; ``orbit_measures`` gives, from the segments, the extremes of every coordinate and the
Fourier coefficients of the displacements. Both follow, step for step, the algorithm described in
:mod:`vffs_mj.exact.periodic` (samples at no more than 1/12 of the shortest period, candidate
intervals, safeguarded Newton on the closed form).
"""

from __future__ import annotations

import cmath
import math

import numpy as np

try:  # pragma: no cover - which branch runs depends on the environment
    import numba

    def jit(fn):
        return numba.njit(cache=True, nogil=True)(fn)

    COMPILED = True
except ImportError:  # pragma: no cover
    def jit(fn):
        return fn

    COMPILED = False

__all__ = ["COMPILED", "OK", "TOO_MANY_SWITCHES", "NEEDS_REGION", "NOT_FINITE", "MAX_SEGMENTS",
           "SAMPLES_PER_PERIOD", "flow", "shoot", "shoot_pair", "orbit_data", "sample_states", "orbit_measures", "map_data", "particular_amplitudes", "solve", "det", "jacobian",
           "lu_solve", "bordered", "corrector_step",
           "arclength_residual", "BAD_OMEGA", "api"]

SAMPLES_PER_PERIOD = 12
MAX_SEGMENTS = 10000

OK = 0
TOO_MANY_SWITCHES = 1
NEEDS_REGION = 2
NOT_FINITE = 3
BAD_OMEGA = 4


@jit
def particular_amplitudes(K, M, C, force, omega):
    """Y_r = (X, i w X), X = (K_r - w^2 M + i w C)^-1 force, for each region's stiffness K (R, m, m).

    Two coordinates by Cramer's rule, more by LU (``np.linalg.solve``).
    """
    R, m = K.shape[0], K.shape[1]
    Y = np.empty((R, 2 * m), dtype=np.complex128)
    w2 = omega * omega
    for r in range(R):
        Z = K[r] - w2 * M + 1j * omega * C
        if m == 2:
            det = Z[0, 0] * Z[1, 1] - Z[0, 1] * Z[1, 0]
            X0 = (force[0] * Z[1, 1] - force[1] * Z[0, 1]) / det
            X1 = (force[1] * Z[0, 0] - force[0] * Z[1, 0]) / det
            Y[r, 0], Y[r, 1] = X0, X1
            Y[r, 2], Y[r, 3] = 1j * omega * X0, 1j * omega * X1
        else:
            X = np.linalg.solve(Z, force.astype(np.complex128))
            for i in range(m):
                Y[r, i] = X[i]
                Y[r, m + i] = 1j * omega * X[i]
    return Y


@jit
def map_data(Kr, M, C, forcing, omega, shortest):
    """A period map's data at w: the particular amplitudes of every region and its sampling step.

    The excitation is forcing w^2 sin(w t) [N]; the step is 1/12 of the shorter of the excitation's
    period and the region's shortest modal period ``shortest`` [s].
    """
    Y = particular_amplitudes(Kr, M, C, forcing * omega * omega, omega)
    T = 2 * math.pi / omega
    step = np.empty(shortest.shape[0])
    for r in range(shortest.shape[0]):
        step[r] = min(T, shortest[r]) / SAMPLES_PER_PERIOD
    return Y, step


@jit
def _point(lam, d, f, Yx, Yv, offset, w, tau):
    """(x, v, a) of one scalar output at t0 + tau: the closed form (P1) and its two derivatives."""
    iw = 1j * w
    eh = cmath.exp(iw * tau)
    x = (Yx * eh).imag + offset
    v = (Yv * eh).imag
    a = (iw * Yv * eh).imag
    for j in range(lam.shape[0]):
        el = cmath.exp(lam[j] * tau)
        x += (d[j] * el).real
        fe = f[j] * el
        v += fe.real
        a += (lam[j] * fe).real
    return x, v, a


@jit
def _eval(mode, sign, const, lam, d, f, Yx, Yv, offset, w, tau):
    """The function whose root is sought, and its derivative: mode 0 (g, g'), 1 (g', g''), 2 (-g', -g'')
    for g = sign * x + const."""
    x, v, a = _point(lam, d, f, Yx, Yv, offset, w, tau)
    if mode == 0:
        return sign * x + const, sign * v
    if mode == 1:
        return sign * v, sign * a
    return -(sign * v), -(sign * a)


@jit
def _refine(mode, sign, const, lam, d, f, Yx, Yv, offset, w, a, b, fa, fb):
    """Root on [a, b] with f(a) <= 0 < f(b) or the reverse: safeguarded Newton (``rtsafe``).

    A Newton step that leaves the bracket, or that is not at most half the step before it, is
    replaced by bisection; the bracket is kept up to date, so the root is never lost.
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    up = fa < 0.0
    tol = 4e-16 * max(abs(a), abs(b)) + 1e-300
    x = a - fa * (b - a) / (fb - fa)
    last = b - a
    for _ in range(200):
        fx, dfx = _eval(mode, sign, const, lam, d, f, Yx, Yv, offset, w, x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == up:
            a = x
        else:
            b = x
        xn = x - fx / dfx if dfx != 0.0 else math.nan
        if not (a <= xn <= b) or abs(xn - x) > 0.5 * last:
            xn = 0.5 * (a + b)
        last = abs(xn - x)
        if last <= tol or b - a <= tol:
            return xn
        x = xn
    return x


@jit
def _interval_event(a_, b_, g0, g1, gd0, gd1, sign, const, h, fresh, lam, d, f, Yx, Yv, offset, w):
    """The zero of g = sign * x + const in the sampled interval [a_, b_], or -1 when there is none.

    The interval is a candidate when g > 0 at its end, or when g has a local maximum inside it
    (g' from + to -) that could reach zero: it can rise above the end values by at most about
    h |g'| at the ends. ``fresh``: a_ is a switching instant, where g = 0 and g < 0 just after,
    so an interval with g > 0 at its end holds a minimum first.
    """
    pos = g1 > 0.0
    if pos:
        lo = a_
        if fresh and gd0 <= 0.0:
            # leaving the switching surface inwards: skip the minimum first
            if gd1 > 0:
                lo = _refine(1, sign, const, lam, d, f, Yx, Yv, offset, w, a_, b_, gd0, gd1)
            if _eval(0, sign, const, lam, d, f, Yx, Yv, offset, w, lo)[0] > 0.0:
                lo = a_
        glo = _eval(0, sign, const, lam, d, f, Yx, Yv, offset, w, lo)[0]
        return _refine(0, sign, const, lam, d, f, Yx, Yv, offset, w, lo, b_, min(glo, 0.0), g1)
    down = (gd0 > 0.0) and (gd1 <= 0.0) and (g0 <= 0.0)
    if not (down and max(g0, g1) + h * (abs(gd0) + abs(gd1)) > 0.0):
        return -1.0
    # hump: locate the maximum of g, then the first crossing before it
    tm = _refine(2, sign, const, lam, d, f, Yx, Yv, offset, w, a_, b_, -gd0, -gd1)
    gm = _eval(0, sign, const, lam, d, f, Yx, Yv, offset, w, tm)[0]
    if gm > 0.0:
        return _refine(0, sign, const, lam, d, f, Yx, Yv, offset, w, a_, tm, min(g0, 0.0), gm)
    return -1.0


@jit
def _panel_state(code, p):
    return (code // 3 ** p) % 3 - 1


@jit
def _exit(r, t0, c, fresh_panel, t_end, lam, V, static, Y, step, Hx, Hv, slack, w, work):
    """First time in (t0, t_end] at which the trajectory leaves region r: (t_exit, panel, new state),
    or (t_end, -1, 0) when it stays in r until t_end.

    Every panel's stretch and rate are sampled at tau_k = k h (h no longer than the region's
    step), interval after interval; the first interval in which an exit function has a zero
    (:func:`_interval_event`) ends the search, the earliest zero over the panels' exits is the exit.
    """
    P = slack.shape[0]
    n = lam.shape[1]
    if P == 0:
        return t_end, -1, 0
    remaining = t_end - t0
    n_total = max(1, int(math.ceil(remaining / step[r])))
    h = remaining / n_total
    lam_r = lam[r]
    # per panel: the stretch's and the rate's coefficients on the modes and the forcing
    dx, dv, Yx, Yv, off, xs, vs, el = work
    for p in range(P):
        Yx[p], Yv[p], off[p] = 0.0, 0.0, 0.0
        for j in range(n):
            dx[p, j], dv[p, j] = 0.0, 0.0
        for i in range(n):
            if Hx[p, i] != 0.0:
                Yx[p] += Hx[p, i] * Y[r, i]
                off[p] += Hx[p, i] * static[r, i]
                for j in range(n):
                    dx[p, j] += Hx[p, i] * V[r, i, j]
            if Hv[p, i] != 0.0:
                Yv[p] += Hv[p, i] * Y[r, i]
                for j in range(n):
                    dv[p, j] += Hv[p, i] * V[r, i, j]
        for j in range(n):
            dx[p, j] *= c[j]
            dv[p, j] *= c[j]
    ph = cmath.exp(1j * w * t0)
    tau_prev = 0.0
    for k in range(n_total + 1):
        tau = k * h if k < n_total else remaining
        eh = cmath.exp(1j * w * (t0 + tau))
        for j in range(n):
            el[j] = cmath.exp(tau * lam_r[j])
        best, best_p, best_s = math.inf, -1, 0
        for p in range(P):
            x = (Yx[p] * eh).imag + off[p]
            v = (Yv[p] * eh).imag
            for j in range(n):
                x += (el[j] * dx[p, j]).real
                v += (el[j] * dv[p, j]).real
            if k > 0:
                s = _panel_state(r, p)
                e = slack[p]
                fresh = k == 1 and fresh_panel == p
                for k_exit in range(2 if s == 0 else 1):
                    if s == 0:
                        sign, const, nxt = (1.0, -e, 1) if k_exit == 0 else (-1.0, -e, -1)
                    elif s == 1:
                        sign, const, nxt = -1.0, e, 0
                    else:
                        sign, const, nxt = 1.0, e, 0
                    g0 = sign * xs[p] + const
                    if fresh:
                        g0 = min(g0, 0.0)
                    found = _interval_event(tau_prev, tau, g0, sign * x + const, sign * vs[p], sign * v, sign,
                                            const, h, fresh, lam_r, dx[p], dv[p], Yx[p] * ph, Yv[p] * ph,
                                            off[p], w)
                    if found >= 0.0 and found < best:
                        best, best_p, best_s = found, p, nxt
            xs[p], vs[p] = x, v
        if best_p >= 0:
            return t0 + best, best_p, best_s
        tau_prev = tau
    return t_end, -1, 0


@jit
def _region_of(y, Hx, Hv, slack):
    """Region code of the state y (on a boundary: the one the rate moves into)."""
    code = 0
    for p in range(slack.shape[0]):
        x = 0.0
        v = 0.0
        for i in range(y.shape[0]):
            x += Hx[p, i] * y[i]
            v += Hv[p, i] * y[i]
        e = slack[p]
        if x > e or (x == e and v > 0):
            s = 1
        elif x < -e or (x == -e and v < 0):
            s = -1
        else:
            s = 0
        code += (s + 1) * 3 ** p
    return code


@jit
def _particular(Y, static, r, w, t):
    ph = cmath.exp(1j * w * t)
    n = static.shape[1]
    out = np.empty(n)
    for i in range(n):
        out[i] = (Y[r, i] * ph).imag + static[r, i]
    return out


@jit
def shoot(y0, t_start, t_end, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv, slack, axis):
    """:func:`flow` without the segments: (status, code, y, Phi)."""
    st, code, y, Phi, _, _, _, _, _ = flow(y0, t_start, t_end, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv,
                                           slack, axis, False)
    return st, code, y, Phi


@jit
def shoot_pair(y0, half, w, h, lam, V, Vinv, static, Y, step, ready, Hx, Hv, slack, axis, Kr, M, C, forcing,
               shortest):
    """The period map (``half``: the half-period map's flow) at w and at w + h from the same state, for
    the frequency derivative of the continuation: (status, code, y, Phi, y_h).

    The map at w + h has its own particular solution and step (:func:`map_data`) and period.
    """
    T = 2 * math.pi / w
    st, code, y, Phi, _, _, _, _, _ = flow(y0, 0.0, 0.5 * T if half else T, w, lam, V, Vinv, static, Y, step,
                                           ready, Hx, Hv, slack, axis, False)
    if st != OK:
        return st, code, y, Phi, y
    w2 = w + h
    T2 = 2 * math.pi / w2
    Y2, step2 = map_data(Kr, M, C, forcing, w2, shortest)
    st, code, y2, _, _, _, _, _, _ = flow(y0, 0.0, 0.5 * T2 if half else T2, w2, lam, V, Vinv, static, Y2, step2,
                                          ready, Hx, Hv, slack, axis, False)
    return st, code, y, Phi, y2


@jit
def flow(y0, t_start, t_end, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv, slack, axis, record):
    """Integrate from y(t_start) = y0 to t_end in closed form, segment by segment.

    Parameters
    ----------
    y0 : (n,) float
    t_start, t_end, w : float
        Times [s] and the excitation frequency [rad/s].
    lam, V, Vinv, static, step, ready :
        The regions' data (see the module docstring), indexed by region code; ``ready[r]`` says
        whether region r is filled in.
    Y : (R, n) complex
        The particular solution's amplitudes at w (:func:`particular_amplitudes`).
    Hx, Hv : (P, n) float
        Each panel's stretch and its rate as rows on the state.
    slack : (P,) float
        Each panel's slack e_p [m].
    axis : (P,) int
        The state's index that is the panel's stretch when Hx[p] is a unit row, else -1 (a switch
        sets that coordinate exactly onto the threshold; otherwise the state is moved along Hx[p]).
    record : bool
        Keep the segments.

    Returns
    -------
    status : int
        OK, TOO_MANY_SWITCHES, NOT_FINITE or NEEDS_REGION (then ``code`` is the missing region).
    code : int
    y : (n,) float
        y(t_end).
    Phi : (n, n) float
        d y(t_end) / d y0.
    seg_r, seg_t0, seg_t1, seg_c : the segments (region, start, end, modal coefficients), only the
        first ``count`` entries meaningful (all empty without ``record``).
    count : int
    """
    n = y0.shape[0]
    cap = 16 if record else 0  # doubled when full
    seg_r = np.empty(cap, dtype=np.int64)
    seg_t0 = np.empty(cap)
    seg_t1 = np.empty(cap)
    seg_c = np.empty((cap, n), dtype=np.complex128)
    y = y0.copy()
    Phi = np.eye(n)
    for i in range(n):
        if not math.isfinite(y[i]):
            return NOT_FINITE, 0, y, Phi, seg_r, seg_t0, seg_t1, seg_c, 0
    P = slack.shape[0]
    work = (np.empty((P, n), dtype=np.complex128), np.empty((P, n), dtype=np.complex128),
            np.empty(P, dtype=np.complex128), np.empty(P, dtype=np.complex128), np.empty(P), np.empty(P),
            np.empty(P), np.empty(n, dtype=np.complex128))
    t = t_start
    r = _region_of(y, Hx, Hv, slack)
    fresh_panel = -1
    count = 0
    tmp = np.empty((n, n))
    for _ in range(MAX_SEGMENTS):
        if not ready[r]:
            return NEEDS_REGION, r, y, Phi, seg_r, seg_t0, seg_t1, seg_c, count
        # c = V^-1 (y(t) - y_p(t))
        yp = _particular(Y, static, r, w, t)
        c = np.zeros(n, dtype=np.complex128)
        for i in range(n):
            for j in range(n):
                c[i] += Vinv[r, i, j] * (y[j] - yp[j])
        t1, panel, new_state = _exit(r, t, c, fresh_panel, t_end, lam, V, static, Y, step, Hx, Hv, slack, w, work)
        tau = t1 - t
        E = np.empty(n, dtype=np.complex128)
        for j in range(n):
            E[j] = cmath.exp(lam[r, j] * tau)
        y = _particular(Y, static, r, w, t1)
        for i in range(n):
            acc = 0j
            for j in range(n):
                acc += V[r, i, j] * (E[j] * c[j])
            y[i] += acc.real
        # Phi <- Re(V diag(E) V^-1) Phi
        for i in range(n):
            for k in range(n):
                acc = 0j
                for j in range(n):
                    acc += V[r, i, j] * E[j] * Vinv[r, j, k]
                tmp[i, k] = acc.real
        Phi = _matmul(tmp, Phi)
        if record:
            if count == cap:
                cap *= 2
                seg_r, seg_t0, seg_t1, seg_c = _grown(seg_r, seg_t0, seg_t1, seg_c, cap)
            seg_r[count] = r
            seg_t0[count] = t
            seg_t1[count] = t1
            seg_c[count] = c
        count += 1
        if panel < 0:
            return OK, 0, y, Phi, seg_r, seg_t0, seg_t1, seg_c, count
        old_state = _panel_state(r, panel)
        e = slack[panel]
        target = e if (old_state == 1 or new_state == 1) else -e
        if axis[panel] >= 0:
            y[axis[panel]] = target  # on the switching surface
        else:
            hy, hh = 0.0, 0.0
            for i in range(n):
                hy += Hx[panel, i] * y[i]
                hh += Hx[panel, i] * Hx[panel, i]
            for i in range(n):
                y[i] += (target - hy) * Hx[panel, i] / hh
        r = r + (new_state - old_state) * 3 ** panel
        t = t1
        fresh_panel = panel
    return TOO_MANY_SWITCHES, 0, y, Phi, seg_r, seg_t0, seg_t1, seg_c, count


@jit
def _grown(seg_r, seg_t0, seg_t1, seg_c, cap):
    count = seg_r.shape[0]
    r = np.empty(cap, dtype=np.int64)
    t0 = np.empty(cap)
    t1 = np.empty(cap)
    c = np.empty((cap, seg_c.shape[1]), dtype=np.complex128)
    r[:count] = seg_r
    t0[:count] = seg_t0
    t1[:count] = seg_t1
    c[:count] = seg_c
    return r, t0, t1, c


@jit
def _matmul(A, B):
    n, m, q = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((n, q))
    for i in range(n):
        for k in range(m):
            a = A[i, k]
            for j in range(q):
                out[i, j] += a * B[k, j]
    return out


@jit
def orbit_data(y0, half, T, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv, slack, axis, ks):
    """Both halves of a period from y0 (t = 0 to ``half`` and ``half`` to T), their segments
    joined, and :func:`orbit_measures` of the whole period.

    Returns (status, code, y_half, Phi_half, yT, Phi_second, seg_r, seg_t0, seg_t1, seg_c, count,
    hi, lo, coef); a status other than OK leaves the rest meaningless (see :func:`flow`).
    """
    st, code, yh, Ph, r1, a1, b1, c1, n1 = flow(y0, 0.0, half, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv,
                                                slack, axis, True)
    m = lam.shape[1] // 2
    hi = np.empty(m)
    lo = np.empty(m)
    coef = np.empty((m, ks.shape[0]), dtype=np.complex128)
    if st != OK:
        return st, code, yh, Ph, yh, Ph, r1, a1, b1, c1, n1, hi, lo, coef
    st, code, yT, P2, r2, a2, b2, c2, n2 = flow(yh, half, T, w, lam, V, Vinv, static, Y, step, ready, Hx, Hv,
                                               slack, axis, True)
    count = n1 + n2
    seg_r = np.empty(count, dtype=np.int64)
    seg_t0 = np.empty(count)
    seg_t1 = np.empty(count)
    seg_c = np.empty((count, y0.shape[0]), dtype=np.complex128)
    seg_r[:n1], seg_t0[:n1], seg_t1[:n1], seg_c[:n1] = r1[:n1], a1[:n1], b1[:n1], c1[:n1]
    seg_r[n1:], seg_t0[n1:], seg_t1[n1:], seg_c[n1:] = r2[:n2], a2[:n2], b2[:n2], c2[:n2]
    if st != OK:
        return st, code, yh, Ph, yT, P2, seg_r, seg_t0, seg_t1, seg_c, count, hi, lo, coef
    hi, lo, coef = orbit_measures(seg_r, seg_t0, seg_t1, seg_c, count, w, T, lam, V, static, Y, step, ks)
    return st, code, yh, Ph, yT, P2, seg_r, seg_t0, seg_t1, seg_c, count, hi, lo, coef


@jit
def sample_states(seg_r, seg_t0, seg_t1, seg_c, w, lam, V, static, Y, t):
    """The states at the instants ``t`` (sorted, within the segments) from the closed form (P1) of
    the segment holding each (the first whose end lies beyond it; the last one at the end), and
    the region code there."""
    n = lam.shape[1]
    out = np.empty((t.shape[0], n))
    codes = np.empty(t.shape[0], dtype=np.int64)
    ec = np.empty(n, dtype=np.complex128)
    q = 0
    last = seg_r.shape[0] - 1
    for i in range(t.shape[0]):
        while q < last and seg_t1[q] <= t[i]:
            q += 1
        r = seg_r[q]
        tau = t[i] - seg_t0[q]
        eh = cmath.exp(1j * w * t[i])
        for j in range(n):
            ec[j] = cmath.exp(tau * lam[r, j]) * seg_c[q, j]
        for a in range(n):
            acc = 0j
            for j in range(n):
                acc += ec[j] * V[r, a, j]
            out[i, a] = acc.real + ((eh * Y[r, a]).imag + static[r, a])
        codes[i] = r
    return out, codes


@jit
def _integral(mu, tau):
    """int_0^tau exp(mu s) ds."""
    z = mu * tau
    if abs(z) < 1e-6:
        return tau * (1 + z / 2 + z * z / 6)
    return _expm1(z) / mu


@jit
def _expm1(z):
    """exp(z) - 1 without cancellation for small |z| (as numpy's expm1 of a complex number)."""
    x, y = z.real, z.imag
    s2 = math.sin(0.5 * y)
    return complex(math.expm1(x) * math.cos(y) - 2.0 * s2 * s2, math.exp(x) * math.sin(y))


@jit
def orbit_measures(seg_r, seg_t0, seg_t1, seg_c, count, w, T, lam, V, static, Y, step, ks):
    """Extremes of every coordinate of the first half of the state (the displacements) over the
    segments, and their Fourier coefficients at the harmonics ``ks`` (closed form).

    Returns
    -------
    hi, lo : (m,) float
        Largest and smallest value of each displacement, at the zeros of its rate located on (P1)
        and at the segments' ends and samples.
    coef : (m, len(ks)) complex
        (1/T) int_0^T x(t) exp(-i k w t) dt.
    """
    n = lam.shape[1]
    m = n // 2
    hi = np.full(m, -math.inf)
    lo = np.full(m, math.inf)
    nk = ks.shape[0]
    coef = np.zeros((m, nk), dtype=np.complex128)
    d = np.empty(n, dtype=np.complex128)
    f = np.empty(n, dtype=np.complex128)
    for q in range(count):
        r = seg_r[q]
        t0 = seg_t0[q]
        dur = seg_t1[q] - t0
        c = seg_c[q]
        lam_r = lam[r]
        npts = max(2, int(math.ceil(dur / step[r])) + 1)
        ph = cmath.exp(1j * w * t0)
        for row in range(m):
            for j in range(n):
                d[j] = V[r, row, j] * c[j]
                f[j] = V[r, row + m, j] * c[j]
            Yx, Yv = Y[r, row] * ph, Y[r, row + m] * ph
            off = static[r, row]
            # extremes: samples, then the zeros of the rate between them
            v_prev, tau_prev = 0.0, 0.0
            h = dur / (npts - 1)
            for k in range(npts):
                tau = k * h if k < npts - 1 else dur
                eh = cmath.exp(1j * w * (t0 + tau))
                xs = (Y[r, row] * eh).imag + off
                vs = (Y[r, row + m] * eh).imag
                for j in range(n):
                    el = cmath.exp(tau * lam_r[j])
                    xs += (el * d[j]).real
                    vs += (el * f[j]).real
                hi[row] = max(hi[row], xs)
                lo[row] = min(lo[row], xs)
                if k > 0 and (math.copysign(1.0, v_prev) < 0) != (math.copysign(1.0, vs) < 0):
                    tm = _refine(1, 1.0, 0.0, lam_r, d, f, Yx, Yv, off, w, tau_prev, tau, v_prev, vs)
                    xm = _point(lam_r, d, f, Yx, Yv, off, w, tm)[0]
                    hi[row] = max(hi[row], xm)
                    lo[row] = min(lo[row], xm)
                v_prev, tau_prev = vs, tau
            # Fourier coefficients: every term of x(t) on the segment is an exponential
            Yr = Y[r, row]
            for kk in range(nk):
                nu = -1j * w * ks[kk]
                base = cmath.exp(nu * t0)
                acc = off * (base * _integral(nu, dur))
                up = _integral(1j * w + nu, dur) * base * cmath.exp(1j * w * t0)
                down = _integral(-1j * w + nu, dur) * base * cmath.exp(-1j * w * t0)
                acc += (Yr * up - Yr.conjugate() * down) / 2j
                for j in range(n):
                    acc += d[j] * (_integral(lam_r[j] + nu, dur) * base)
                coef[row, kk] += acc / T
    return hi, lo, coef


# --- small dense linear algebra (the continuation's 4 x 4 and 5 x 5 systems) --------------------
@jit
def lu_solve(A, b):
    """x with A x = b by Gaussian elimination with partial pivoting (as LAPACK's gesv), and
    whether A was regular (a zero pivot: False). Also returns det(A)."""
    n = A.shape[0]
    M = A.copy()
    x = b.copy()
    det = 1.0
    for k in range(n):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if big == 0.0:
            return x, False, 0.0
        if p != k:
            det = -det
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            x[k], x[p] = x[p], x[k]
        det *= M[k, k]
        for i in range(k + 1, n):
            f = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= f * M[k, j]
            x[i] -= f * x[k]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= M[i, j] * x[j]
        x[i] = s / M[i, i]
    return x, True, det


@jit
def corrector_step(J, t, G):
    """The Newton update dz of the arclength corrector, [[J], [t]] dz = -G, and whether it is finite."""
    x, ok, _ = lu_solve(bordered(J, t), -G)
    if ok:
        for i in range(x.shape[0]):
            if not math.isfinite(x[i]):
                return x, False
    return x, ok


@jit
def bordered(J, t):
    """The square matrix [[J], [t]] of the arclength corrector (J is (n - 1) x n)."""
    n = J.shape[1]
    A = np.empty((n, n))
    A[: n - 1] = J
    A[n - 1] = t
    return A


@jit
def jacobian(yT, Phi, yT2, y, S, h, L):
    """The arclength corrector's F = (P(y) - y) / S and its Jacobian [(Phi - I) S_j / S_i, dP/dlam L / S]
    in scaled unknowns, dP/dlam by the forward difference (P(y; lam + h) - P(y; lam)) / h."""
    n = y.shape[0]
    F = np.empty(n)
    J = np.empty((n, n + 1))
    for i in range(n):
        F[i] = (yT[i] - y[i]) / S[i]
        for j in range(n):
            J[i, j] = (Phi[i, j] - (1.0 if i == j else 0.0)) * S[j] / S[i]
        J[i, n] = (yT2[i] - yT[i]) / h * L / S[i]
    return F, J


@jit
def arclength_residual(z, t, z_pred, S, L, half, lam, V, Vinv, static, ready, Hx, Hv, slack, axis, Kr, M, C,
                       forcing, shortest):
    """The arclength corrector's residual G = [(P(y) - y) / S, t . (z - z_pred)] and its Jacobian J
    (:func:`jacobian`) at the scaled unknowns z = (y / S, w / L) of a frequency continuation, in one
    call: the period map at w (its data from :func:`map_data`) and at w + h, h = 1e-7 max(w, L).

    Returns (status, G, J); status OK, NOT_FINITE, TOO_MANY_SWITCHES, NEEDS_REGION, or BAD_OMEGA
    for a frequency that is not finite and positive.
    """
    n = S.shape[0]
    G = np.empty(n + 1)
    J = np.empty((n, n + 1))
    y = z[:n] * S
    w = z[n] * L
    if not (math.isfinite(w) and w > 0):
        return BAD_OMEGA, G, J
    Y, step = map_data(Kr, M, C, forcing, w, shortest)
    h = 1e-7 * max(abs(w), L)
    st, _, yT, Phi, yT2 = shoot_pair(y, half, w, h, lam, V, Vinv, static, Y, step, ready, Hx, Hv, slack, axis, Kr,
                                     M, C, forcing, shortest)
    if st != OK:
        return st, G, J
    if half:
        yT, Phi, yT2 = -yT, -Phi, -yT2
    F, J = jacobian(yT, Phi, yT2, y, S, h, L)
    G[:n] = F
    acc = 0.0
    for i in range(n + 1):
        acc += t[i] * (z[i] - z_pred[i])
    G[n] = acc
    return st, G, J


def solve(A, b) -> np.ndarray:
    """np.linalg.solve for a small square system, compiled; raises LinAlgError when A is singular."""
    x, ok, _ = api.lu_solve(np.ascontiguousarray(A, dtype=float), np.ascontiguousarray(b, dtype=float))
    if not ok:
        raise np.linalg.LinAlgError("singular matrix")
    return x


def det(A) -> float:
    """det(A) of a small square matrix by LU with partial pivoting, compiled."""
    A = np.ascontiguousarray(A, dtype=float)
    return float(api.lu_solve(A, np.zeros(A.shape[0]))[2])


# --- the entry points for calls from Python -----------------------------------------------------
def _guarded(dispatcher):
    """``dispatcher`` for a call from Python, with Ctrl-C kept a KeyboardInterrupt.

    A compiled function that returns arrays calls back into Python to box them (numba unpickles
    their type); a SIGINT arriving just then surfaces as ``SystemError: ... returned a result
    with an exception set`` chained to the KeyboardInterrupt. The interrupt is raised again as
    itself, so that an interrupted run keeps what finished (vffs_mj.interrupts).
    """

    def call(*args):
        try:
            return dispatcher(*args)
        except SystemError as exc:
            cause = exc.__cause__ or exc.__context__
            while cause is not None and not isinstance(cause, KeyboardInterrupt):
                cause = cause.__cause__ or cause.__context__
            if cause is not None:
                raise KeyboardInterrupt from None
            raise

    call.__name__ = call.__qualname__ = getattr(dispatcher, "__name__", "call")
    call.__doc__ = dispatcher.__doc__
    return call


class _Api:
    """The compiled functions as called from Python (:func:`_guarded`): ``kernel.api.flow(...)``."""

    def __init__(self, names):
        for name in names:
            setattr(self, name, _guarded(globals()[name]))


api = _Api(("flow", "shoot", "shoot_pair", "orbit_data", "orbit_measures", "sample_states", "map_data",
            "particular_amplitudes", "lu_solve", "corrector_step", "jacobian", "bordered", "arclength_residual"))
"""Every compiled entry point that Python code calls, guarded (see :func:`_guarded`)."""
