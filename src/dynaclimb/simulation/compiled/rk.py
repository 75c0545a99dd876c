"""A compiled Dormand-Prince 8(5,3) integrator (scipy's DOP853) for small ODE systems.

The pieces follow ``scipy.integrate._ivp.rk.DOP853`` step for step -- the same tableau
(:mod:`._dop853_tableau`), the same error norm (the 5th- and 3rd-order estimates combined),
step-size control (safety 0.9, factors 0.2..10, exponent -1/8), initial step selection and
7th-order dense output -- so the compiled engine integrates to the accuracy the reference
asks of scipy (tolerances.rtol, tolerances.atol).  The right-hand side is the caller's:
these functions form stage inputs and combine stages, the caller evaluates its field in
between (numba inlines it; no function objects cross the compiled boundary).  The step's own
kernels (stage inputs, solution, error norm) are inlined into the caller's, so that a
caller that calls nothing else passes its arrays without reference counting.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled._dop853_tableau import A, B, C, D, E3, E5, N_STAGES
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel

__all__ = ["C", "N_STAGES", "stage_input", "solution", "error_norm", "dense_prepare",
           "dense_eval", "rms_scaled", "first_trial", "first_size", "bound_step", "next_step",
           "SAFETY", "MIN_FACTOR", "MAX_FACTOR", "ERROR_EXPONENT"]

def _nonzero_columns(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(count, columns): each row's nonzero columns in order, for sums that skip the
    tableau's zeros (a zero coefficient adds +-0 to a finite sum: the same number, bit for
    bit, and a quarter of DOP853's stage terms are zeros)."""
    rows = np.atleast_2d(rows)
    count = np.array([np.count_nonzero(r) for r in rows], dtype=np.int64)
    cols = np.zeros((rows.shape[0], rows.shape[1]), dtype=np.int64)
    for k, r in enumerate(rows):
        nz = np.flatnonzero(r)
        cols[k, :nz.size] = nz
    return count, cols


A_COUNT, A_COLS = _nonzero_columns(A)
B_COUNT, B_COLS = _nonzero_columns(B[:N_STAGES])
E_COUNT, E_COLS = _nonzero_columns((E5 != 0.0) | (E3 != 0.0))
"""The nonzero columns of A's rows, of B, and of E5 or E3 (the error estimates')."""

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0


# The sums over stages run with the stage outermost and the state's entries innermost: each
# entry's sum takes its terms in the same order as an entry-by-entry loop would (the same
# numbers, bit for bit), but the entries' additions are independent of each other, so they
# overlap instead of waiting each on the one before (the stage sums were a quarter of a
# servo run's time).

@inlined_kernel
def stage_input(y, K, s, h, out):
    """out = y + h sum_{j < s} A[s, j] K[j]: the state at which stage s is evaluated."""
    n = y.shape[0]
    for i in range(n):
        out[i] = 0.0
    for k in range(A_COUNT[s]):
        j = A_COLS[s, k]
        a = A[s, j]
        for i in range(n):
            out[i] += a * K[j, i]
    for i in range(n):
        out[i] = y[i] + h * out[i]


@inlined_kernel
def solution(y, K, h, out):
    """out = y + h sum_j B[j] K[j]: the 8th-order solution at t + h."""
    n = y.shape[0]
    for i in range(n):
        out[i] = 0.0
    for k in range(B_COUNT[0]):
        j = B_COLS[0, k]
        b = B[j]
        for i in range(n):
            out[i] += b * K[j, i]
    for i in range(n):
        out[i] = y[i] + h * out[i]


@inlined_kernel
def error_norm(K, h, y, y_new, rtol, atol):
    """scipy's DOP853 error norm of the step (K holds 13 stages, the last f(t + h, y_new)).

    The 5th- and 3rd-order estimates are formed first, in K's rows 13 and 14 (free until the
    dense output's three stages fill them, after the step is accepted), and then scaled and
    summed: those loops run over the state with no dependence from one entry to the next,
    which the compiler vectorizes; every sum is taken in the order of one entry at a time."""
    n = y.shape[0]
    w5 = K[N_STAGES + 1]
    w3 = K[N_STAGES + 2]
    for i in range(n):
        w5[i] = 0.0
        w3[i] = 0.0
    for k in range(E_COUNT[0]):
        j = E_COLS[0, k]
        c5 = E5[j]
        c3 = E3[j]
        for i in range(n):
            w5[i] += c5 * K[j, i]
            w3[i] += c3 * K[j, i]
    for i in range(n):
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        w5[i] = w5[i] / sc
        w3[i] = w3[i] / sc
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        e5 += w5[i] ** 2
        e3 += w3[i] ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@kernel
def rms_scaled(v, y, rtol, atol):
    """RMS of v / (atol + |y| rtol) (scipy's ``norm(v / scale)``)."""
    n = y.shape[0]
    acc = 0.0
    for i in range(n):
        acc += (v[i] / (atol + abs(y[i]) * rtol)) ** 2
    return math.sqrt(acc / n)


@kernel
def dense_prepare(K, h, y_old, y_new, Fd):
    """Fill the 7 x n dense-output coefficients Fd from all 16 stages in K."""
    n = y_old.shape[0]
    for i in range(n):
        dy = y_new[i] - y_old[i]
        f_old = K[0, i]
        f_new = K[N_STAGES, i]
        Fd[0, i] = dy
        Fd[1, i] = h * f_old - dy
        Fd[2, i] = 2.0 * dy - h * (f_new + f_old)
    for r in range(4):
        row = Fd[3 + r]
        for i in range(n):
            row[i] = 0.0
        for j in range(16):
            d = D[r, j]
            for i in range(n):
                row[i] += d * K[j, i]
        for i in range(n):
            row[i] = h * row[i]


@kernel
def dense_eval(Fd, y_old, x, out):
    """The dense output at fraction x = (t - t_old) / h of the step (scipy's evaluation)."""
    n = y_old.shape[0]
    for i in range(n):
        acc = 0.0
        for r in range(7):
            acc += Fd[6 - r, i]
            if r % 2 == 0:
                acc *= x
            else:
                acc *= 1.0 - x
        out[i] = acc + y_old[i]


@inlined_kernel
def first_trial(y, f, rtol, atol, interval, out):
    """scipy's select_initial_step, first half: (h0, d1), and out = y + h0 f, where the
    caller evaluates its field for :func:`first_size`."""
    d0 = rms_scaled(y, y, rtol, atol)
    d1 = rms_scaled(f, y, rtol, atol)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(y.shape[0]):
        out[i] = y[i] + h0 * f[i]
    return h0, d1


@inlined_kernel
def first_size(y, f, f1, h0, d1, rtol, atol, interval, max_step, work):
    """scipy's select_initial_step, second half (order 7), f1 the field at y + h0 f: the
    first step (s); ``work`` is scratch of y's size."""
    for i in range(y.shape[0]):
        work[i] = f1[i] - f[i]
    d2 = rms_scaled(work, y, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, interval, max_step)


@inlined_kernel
def bound_step(h_abs, t, max_step):
    """(step, min_step) before a step from t: the step within scipy's bounds, max_step and
    ten ulps of t."""
    min_step = 10.0 * abs(np.nextafter(t, math.inf) - t)
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    return h_abs, min_step


@inlined_kernel
def next_step(err, h_abs, rejected):
    """(accepted, next step) after a trial step of size h_abs with error norm err: scipy's
    step-size control (no growth right after a rejection)."""
    if err < 1.0:
        factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** ERROR_EXPONENT)
        if rejected:
            factor = min(1.0, factor)
        return True, h_abs * factor
    return False, h_abs * max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT)
