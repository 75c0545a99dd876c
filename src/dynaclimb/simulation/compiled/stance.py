"""Stance on one pinned corner: a one-degree-of-freedom ODE in theta, integrated with DOP853.

The corner (a, b) sits at the fixed wall point P, so the hinge is H = P - r(theta) with
r = a e + b n = (a sin theta + b cos theta, a cos theta - b sin theta) = (r_x, r_y).  The
reduced velocities are v = (x_dot, y_dot, theta_dot) = j theta_dot with j = (-r_y, r_x, 1),
and v_dot = j theta_ddot + (r_x, r_y, 0) theta_dot^2.  With phi(t) prescribed, the
(x, y, theta) rows of eq. (1) projected on j (the wall force does no work along j) give,
for any mass distribution (inertia M of :mod:`.kin`, bias N),

    I_c theta_ddot = -j . (M3 (r_x, r_y, 0) theta_dot^2 + M[:3, phi] phi_ddot + N[:3])
    I_c = j . M3 j = m |r|^2 - 2 r_y M02 + 2 r_x M12 + M22   (the inertia about the corner).

The wall's force on the corner is what the x and y rows leave over,
F = (M3 v_dot + M[:3, phi] phi_ddot + N[:3])[0:2] (N); its normal component lambda_n = s_w F_x
(s_w = +1 left wall, -1 right) must stay >= 0, and lift-off is its downward zero.  The
motor torque is the phi row, tau = M[phi, :3] v_dot + I_ph phi_ddot + N3; the motor work
tau phi_dot is integrated with the motion.

Guards of a stance, indexed as in the flight: 0..7 the gaps of the other (corner, wall)
pairs (k = 2 corner + wall), 8 lift-off, 9 fall, 10 channel top, and 11 the slip stop of
a sliding stance (:mod:`.slide`).

:func:`run_stance` integrates both kinds of one-corner stance with the same compiled
DOP853 loop: sticking (sigma = 0; state theta, theta_dot, motor work) and sliding at the
large-mu limit (sigma = +1 up, -1 down; state theta, theta_dot, motor work, corner
height y_c, its velocity v_t, friction work).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dynaclimb.simulation.compiled import rk
from dynaclimb.simulation.compiled.buffers import push_sample
from dynaclimb.simulation.compiled.kin import (bias4, corner_ab, drive, energies, inertia3,
                                                stance_body_guards, wall_sign)
from dynaclimb.simulation.compiled.layout import ATOL, FSCALE, IPH, MAX_STEP, MT, RTOL, SAMPLE_DT
from dynaclimb.simulation.compiled.slide import SLIP_STOP, slide_eval, slide_guards, slide_rhs

__all__ = ["stance_eval", "stance_rhs", "stance_guards", "run_stance", "LIFTOFF", "FALL_G", "TOP_G",
           "SLIP_STOP"]

LIFTOFF = 8
FALL_G = 9
TOP_G = 10
N_GUARDS = 12


@njit(cache=True)
def stance_eval(P, corner, wall, px, py, t, th, thd):
    """Everything of the stance state (theta, theta_dot) at t, pinned at (px, py).

    Returns (x, y, x_dot, y_dot, theta_ddot, tau, lambda_n, lambda_t, phi, phi_dot, F_x, F_y):
    the hinge, its velocity, the body's angular acceleration (rad/s^2), the motor torque
    (N m), the wall force in the wall frame (normal, tangential) and in the world (N).
    """
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    phi, phid, phidd = drive(P, t)
    psi = th + phi
    rx = a * s + b * c
    ry = a * c - b * s
    m, iph = P[MT], P[IPH]
    m02, m12, m22, m03, m13 = inertia3(P, th, psi)
    n0, n1, n2, n3 = bias4(P, th, psi, thd, thd + phid)
    w2 = thd * thd
    # v = j theta_dot with j = (-r_y, r_x, 1); v_dot = j theta_ddot + (r_x, r_y, 0) theta_dot^2.
    # The (x, y, theta) rows of eq. (1) projected on j (the wall force does no work on j)
    # give I_c theta_ddot = -j . (M3 (r_x, r_y, 0) theta_dot^2 + M[:3, phi] phi_ddot + N)
    ic = m * (rx * rx + ry * ry) - 2.0 * ry * m02 + 2.0 * rx * m12 + m22
    f0 = m * rx * w2 + m03 * phidd + n0
    f1 = m * ry * w2 + m13 * phidd + n1
    f2 = (m02 * rx + m12 * ry) * w2 + iph * phidd + n2
    thdd = -(-ry * f0 + rx * f1 + f2) / ic
    x = px - rx
    y = py - ry
    xd = -ry * thd
    yd = rx * thd
    xdd = rx * w2 - ry * thdd
    ydd = ry * w2 + rx * thdd
    fx = m * xdd + m02 * thdd + m03 * phidd + n0
    fy = m * ydd + m12 * thdd + m13 * phidd + n1
    tau = m03 * xdd + m13 * ydd + iph * (thdd + phidd) + n3
    return x, y, xd, yd, thdd, tau, wall_sign(wall) * fx, fy, phi, phid, fx, fy


@njit(cache=True)
def stance_rhs(P, corner, wall, px, py, t, yv, out):
    """d/dt of (theta, theta_dot, motor work in this stance)."""
    r = stance_eval(P, corner, wall, px, py, t, yv[0], yv[1])
    out[0] = yv[1]
    out[1] = r[4]
    out[2] = r[5] * r[9]


@njit(cache=True)
def stance_guards(P, corner, wall, px, py, t, th, thd, off, closed, y_thr, out, ders):
    """All guard values at (t, theta, theta_dot) into ``out`` (12,), gap rates into ``ders``."""
    r = stance_eval(P, corner, wall, px, py, t, th, thd)
    stance_body_guards(P, r[0], r[1], r[2], th, thd, r[8], off, closed, y_thr, out, ders)
    out[LIFTOFF] = r[6] / P[FSCALE]
    out[SLIP_STOP] = 1.0


@njit(cache=True)
def _rhs(P, corner, wall, sigma, px, py, t, yv, out):
    if sigma == 0.0:
        stance_rhs(P, corner, wall, px, py, t, yv, out)
    else:
        slide_rhs(P, corner, wall, sigma, px, t, yv, out)


@njit(cache=True)
def _guards(P, corner, wall, sigma, px, py, t, yv, off, closed, y_thr, out, ders):
    if sigma == 0.0:
        stance_guards(P, corner, wall, px, py, t, yv[0], yv[1], off, closed, y_thr, out, ders)
    else:
        slide_guards(P, corner, wall, sigma, px, t, yv, off, closed, y_thr, out, ders)


@njit(cache=True)
def _guard_at(P, corner, wall, sigma, px, py, t, Fd, y_old, t_old, h, yw, k, off, closed, y_thr,
              gv, gd):
    rk.dense_eval(Fd, y_old, (t - t_old) / h, yw)
    _guards(P, corner, wall, sigma, px, py, t, yw, off, closed, y_thr, gv, gd)
    return gv[k]


@njit(cache=True)
def _root(P, corner, wall, sigma, px, py, Fd, y_old, t_old, h, yw, k, off, closed, y_thr, gv, gd,
          lo, hi):
    """Zero of guard k on the step's dense output in [lo, hi] (>= 0 at lo, <= 0 at hi):
    the Illinois variant of regula falsi, to ~4 eps in t."""
    flo = _guard_at(P, corner, wall, sigma, px, py, lo, Fd, y_old, t_old, h, yw, k, off, closed,
                    y_thr, gv, gd)
    fhi = _guard_at(P, corner, wall, sigma, px, py, hi, Fd, y_old, t_old, h, yw, k, off, closed,
                    y_thr, gv, gd)
    if fhi == 0.0:
        return hi
    side = 0
    for _ in range(200):
        if hi - lo <= 4.4e-16 * max(abs(lo), abs(hi)) + 1e-300:
            break
        tm = (lo * fhi - hi * flo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        if not (lo < tm < hi):
            tm = 0.5 * (lo + hi)
        fm = _guard_at(P, corner, wall, sigma, px, py, tm, Fd, y_old, t_old, h, yw, k, off, closed, y_thr,
                       gv, gd)
        if fm == 0.0:
            return tm
        if fm > 0.0:
            lo, flo = tm, fm
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = tm, fm
            if side == 1:
                flo *= 0.5
            side = 1
    return hi


@njit(cache=True)
def _record(P, corner, wall, sigma, px, py, t, yv, wm0, loss, mode, SM, n):
    """One dense sample; its friction work is this segment's (the engine adds the run's)."""
    fx = np.zeros(8)
    if sigma == 0.0:
        r = stance_eval(P, corner, wall, px, py, t, yv[0], yv[1])
        x, y, xd, yd, tau, phi, phid = r[0], r[1], r[2], r[3], r[5], r[8], r[9]
        fx[2 * corner] = r[10]
        fx[2 * corner + 1] = r[11]
    else:
        r = slide_eval(P, corner, wall, sigma, px, t, yv[0], yv[1], yv[4])
        x, y, xd, yd, tau, phi, phid = px + r[0], yv[3] - r[1], r[2], r[3], r[6], r[9], r[10]
        fx[2 * corner] = r[11]
        fx[2 * corner + 1] = r[12]
    T, V = energies(P, x, y, yv[0], phi, xd, yd, yv[1], phid)
    SM, n = push_sample(SM, n, t, x, y, yv[0], phi, xd, yd, yv[1], phid, mode, fx, tau,
                        T, V, wm0 + yv[2], loss)
    if sigma != 0.0:
        SM[n - 1, 22] = yv[5]
    return SM, n


@njit(cache=True)
def _tail(yv, py):
    """(y_c, v_t, friction work) of a stance state: the pinned corner's, or the sliding one's."""
    if yv.shape[0] == 3:
        return (py, 0.0, 0.0)
    return (yv[3], yv[4], yv[5])


@njit(cache=True)
def run_stance(P, corner, wall, sigma, px, py, vt0, t0, th0, thd0, t_stop, off, closed, y_thr,
               record, SM, n_sm, wm0, loss, mode):
    """Integrate the stance from (t0, theta, theta_dot) to its first guard zero or t_stop.

    The corner sticks at (px, py) (sigma = 0) or slides from there (sigma = +1 up, -1 down)
    with initial velocity vt0 along the wall.  Returns (code, t, guard, theta, theta_dot,
    work, nfev, SM, n_sm, y_c, v_t, friction_work): code 1 when guard ``guard`` fired at t,
    0 when t_stop was reached, -1 when the step size underflowed.  ``work`` and
    ``friction_work`` are the motor's and friction's work in this stance (J); (y_c, v_t)
    the corner's height and velocity at the end (py and 0 when sticking).  With ``record``
    the dense samples (segment start, every tolerances.sample_dt, the end) are appended to
    SM (motor work offset by wm0, impact losses so far ``loss``, mode code ``mode``).
    """
    rtol, atol = P[RTOL], P[ATOL]
    max_step = P[MAX_STEP]
    dt = P[SAMPLE_DT]
    if sigma == 0.0:
        y = np.array([th0, thd0, 0.0])
    else:
        y = np.array([th0, thd0, 0.0, py, vt0, 0.0])
    n = y.shape[0]
    K = np.zeros((16, n))
    y_new = np.empty(n)
    yw = np.empty(n)
    f = np.empty(n)
    Fd = np.empty((7, n))
    g_old = np.empty(N_GUARDS)
    g_new = np.empty(N_GUARDS)
    d_old = np.empty(N_GUARDS)
    d_new = np.empty(N_GUARDS)
    gv = np.empty(N_GUARDS)
    gd = np.empty(N_GUARDS)
    t = t0
    nfev = 0
    if record:
        SM, n_sm = _record(P, corner, wall, sigma, px, py, t0, y, wm0, loss, mode, SM, n_sm)
    next_k = math.floor(t0 / dt) + 1
    _rhs(P, corner, wall, sigma, px, py, t, y, f)
    nfev += 1
    _guards(P, corner, wall, sigma, px, py, t, y, off, closed, y_thr, g_old, d_old)
    # scipy's select_initial_step (order 7)
    interval = t_stop - t0
    if interval <= 0.0:
        return 0, t0, -1, th0, thd0, 0.0, nfev, SM, n_sm, py, vt0, 0.0
    d0 = rk.rms_scaled(y, y, rtol, atol)
    d1 = rk.rms_scaled(f, y, rtol, atol)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        yw[i] = y[i] + h0 * f[i]
    _rhs(P, corner, wall, sigma, px, py, t + h0, yw, y_new)
    nfev += 1
    for i in range(n):
        yw[i] = y_new[i] - f[i]
    d2 = rk.rms_scaled(yw, y, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100.0 * h0, h1, interval, max_step)
    while True:
        min_step = 10.0 * abs(np.nextafter(t, math.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if h_abs < min_step:
                return (-1, t, -1, y[0], y[1], y[2], nfev, SM, n_sm) + _tail(y, py)
            t_new = t + h_abs
            if t_new > t_stop:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            for j in range(n):
                K[0, j] = f[j]
            for s in range(1, rk.N_STAGES):
                rk.stage_input(y, K, s, h, yw)
                _rhs(P, corner, wall, sigma, px, py, t + rk.C[s] * h, yw, K[s])
            rk.solution(y, K, h, y_new)
            _rhs(P, corner, wall, sigma, px, py, t + h, y_new, K[rk.N_STAGES])
            nfev += rk.N_STAGES
            err = rk.error_norm(K, h, y, y_new, rtol, atol)
            if err < 1.0:
                factor = rk.MAX_FACTOR if err == 0.0 else min(rk.MAX_FACTOR,
                                                             rk.SAFETY * err ** rk.ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(rk.MIN_FACTOR, rk.SAFETY * err ** rk.ERROR_EXPONENT)
            rejected = True
        # dense output of the accepted step: three extra stages
        for s in range(rk.N_STAGES + 1, 16):
            rk.stage_input(y, K, s, h, yw)
            _rhs(P, corner, wall, sigma, px, py, t + rk.C[s] * h, yw, K[s])
        nfev += 3
        rk.dense_prepare(K, h, y, y_new, Fd)
        _guards(P, corner, wall, sigma, px, py, t_new, y_new, off, closed, y_thr, g_new, d_new)
        t_ev = math.inf
        k_ev = -1
        for k in range(N_GUARDS):
            if k < 8 and closed[k]:
                continue
            if g_old[k] >= 0.0 and g_new[k] <= 0.0:
                tr = _root(P, corner, wall, sigma, px, py, Fd, y, t, h, yw, k, off, closed, y_thr, gv, gd,
                           t, t_new)
                if tr < t_ev:
                    t_ev, k_ev = tr, k
            elif k < 8 and g_old[k] > 0.0 and g_new[k] > 0.0:
                # a gap that dips below zero and recovers inside the step
                a, b = corner_ab(P, k // 2)
                ca, cb = corner_ab(P, corner)
                rho = math.sqrt((a - ca) ** 2 + (b - cb) ** 2)
                w2 = max(y[1] ** 2, y_new[1] ** 2)
                acc = max(abs(K[0, 1]), abs(K[rk.N_STAGES, 1]))
                bound = 2.0 * rho * (w2 + acc) + 1e-3
                if min(g_old[k], g_new[k]) - bound * h * h / 8.0 <= 0.0:
                    n_scan = 32
                    prev_t = t
                    for i in range(1, n_scan):
                        ts = t + h * i / n_scan
                        gs = _guard_at(P, corner, wall, sigma, px, py, ts, Fd, y, t, h, yw, k, off, closed,
                                       y_thr, gv, gd)
                        if gs < 0.0:
                            tr = _root(P, corner, wall, sigma, px, py, Fd, y, t, h, yw, k, off, closed,
                                       y_thr, gv, gd, prev_t, ts)
                            if tr < t_ev:
                                t_ev, k_ev = tr, k
                            break
                        prev_t = ts
        t_end_seg = t_ev if k_ev >= 0 else t_new
        if record:
            last = k_ev >= 0 or t_new >= t_stop
            k_cap = math.ceil(t_end_seg / dt)
            while True:
                ts = next_k * dt
                if last:
                    if next_k >= k_cap:
                        break
                elif ts > t_new:
                    break
                rk.dense_eval(Fd, y, (ts - t) / h, yw)
                SM, n_sm = _record(P, corner, wall, sigma, px, py, ts, yw, wm0, loss, mode, SM, n_sm)
                next_k += 1
        if k_ev >= 0:
            rk.dense_eval(Fd, y, (t_ev - t) / h, yw)
            if record:
                SM, n_sm = _record(P, corner, wall, sigma, px, py, t_ev, yw, wm0, loss, mode, SM, n_sm)
            return (1, t_ev, k_ev, yw[0], yw[1], yw[2], nfev, SM, n_sm) + _tail(yw, py)
        if t_new >= t_stop:
            if record:
                SM, n_sm = _record(P, corner, wall, sigma, px, py, t_new, y_new, wm0, loss, mode, SM, n_sm)
            return (0, t_new, -1, y_new[0], y_new[1], y_new[2], nfev, SM, n_sm) + _tail(y_new, py)
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[rk.N_STAGES, i]
        for k in range(N_GUARDS):
            g_old[k] = g_new[k]
            d_old[k] = d_new[k]
