"""Flight in closed form, and its events found without missing any.

With the paper's massless body the motor torque is zero in flight and the robot is a free
dumbbell: the CoM follows a parabola under g_eff, and the rod's absolute angle
psi = theta + phi turns at a constant rate (the angular momentum about the CoM,
-m_b m_p / (m_b + m_p) l_p^2 psi_dot, is conserved; paper eq. 7).  So, with tau = t - t0,

    C(t)     = C0 + V0 tau - (0, g_eff tau^2 / 2)
    psi(t)   = psi0 + psi_dot tau,          theta(t) = psi(t) - phi(t)
    H(t)     = C(t) - beta (sin psi, cos psi),   beta = m_p l_p / (m_b + m_p)

and the gap of corner i to wall w, g = s_w x_i(t) + d/2 (s_w = +1 left, -1 right), is an
explicit function of time.  A flight is stored as F = (t0, Cx, Cy, Vx, Vy, psi0, psi_dot).

Events (:func:`next_gap_event`): the first zero of the eight gap guards is found by *safe
marching*: on a flight |g''| <= K (a bound from psi_dot, A omega and A omega^2), so from a
point where g > 0 no zero can occur within the first positive root h of
g + g' h - K h^2 / 2 (and, for a guard moving away from its wall, none within the
first root of the cubic bound g + g'' h^2 / 2 - J h^3 / 6 either); the march takes the
smallest such step over all guards and converges
to the first zero from below, which no sampling can miss.  Near it a bracket is closed and
a safeguarded Newton iteration locates the root to ~1e-16 s.  A guard that starts at a
wall (a corner just released at rest) is convex there; it is excluded over the interval
g''(0) / J on which a third-derivative bound J proves it cannot come back.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dynaclimb.simulation.compiled.kin import beta, corner_ab, drive, drive_jerk, wall_sign
from dynaclimb.simulation.compiled.layout import D, G
from dynaclimb.simulation.compiled.roots import MAX_NEWTON, newton_step

__all__ = ["flight_init", "flight_eval", "gap_terms", "next_gap_event", "ballistic_root"]

_MAX_MARCH = 20000


@njit(cache=True)
def flight_init(P, t, x, y, theta, xd, yd, thd, F):
    """Fill F with the flight through the state (x, y, theta, x_dot, y_dot, theta_dot) at t."""
    phi, phid, _ = drive(P, t)
    psi = theta + phi
    wpsi = thd + phid
    bt = beta(P)
    sp, cp = math.sin(psi), math.cos(psi)
    F[0] = t
    F[1] = x + bt * sp
    F[2] = y + bt * cp
    F[3] = xd + bt * wpsi * cp
    F[4] = yd - bt * wpsi * sp
    F[5] = psi
    F[6] = wpsi


@njit(cache=True)
def flight_eval(P, F, t):
    """(x, y, theta, x_dot, y_dot, theta_dot, phi, phi_dot, phi_ddot) at time t of flight F."""
    tau = t - F[0]
    g = P[G]
    psi = F[5] + F[6] * tau
    wpsi = F[6]
    bt = beta(P)
    sp, cp = math.sin(psi), math.cos(psi)
    x = F[1] + F[3] * tau - bt * sp
    y = F[2] + F[4] * tau - 0.5 * g * tau * tau - bt * cp
    xd = F[3] - bt * wpsi * cp
    yd = F[4] - g * tau + bt * wpsi * sp
    phi, phid, phidd = drive(P, t)
    return x, y, psi - phi, xd, yd, wpsi - phid, phi, phid, phidd


@njit(cache=True)
def gap_terms(P, F, t, corner, wall, x, theta, xd, thd, phidd):
    """(g, g', g'') of one corner-wall gap at t (m, m/s, m/s^2); offsets not included."""
    a, b = corner_ab(P, corner)
    s, c = math.sin(theta), math.cos(theta)
    sw = wall_sign(wall)
    wpsi = F[6]
    psi = F[5] + wpsi * (t - F[0])
    xc = x + a * s + b * c
    xcd = xd + (a * c - b * s) * thd
    xcdd = beta(P) * wpsi * wpsi * math.sin(psi) - (a * s + b * c) * thd * thd - (a * c - b * s) * phidd
    return sw * xc + 0.5 * P[D], sw * xcd, sw * xcdd


@njit(cache=True)
def _bounds(P, F, corner):
    """(K, J): bounds of |g''| and |g'''| of this corner's gaps over the whole flight F."""
    a, b = corner_ab(P, corner)
    rho = math.sqrt(a * a + b * b)
    phid_m, phidd_m, phiddd_m = drive_jerk(P)
    w = abs(F[6])
    thd_m = w + phid_m
    bt = beta(P)
    K = bt * w * w + rho * math.sqrt(thd_m**4 + phidd_m * phidd_m)
    J = bt * w * w * w + rho * (thd_m**3 + 3.0 * thd_m * phidd_m + phiddd_m)
    return K * (1.0 + 1e-12) + 1e-300, J * (1.0 + 1e-12) + 1e-300


@njit(cache=True)
def _all_gaps(P, F, t, off, vals, ders, curv):
    """Gap guard values (offsets included), rates and second derivatives of all eight pairs."""
    x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, t)
    s, c = math.sin(th), math.cos(th)
    half = 0.5 * P[D]
    hxdd = beta(P) * F[6] * F[6] * math.sin(th + phi)
    for corner in range(4):
        a, b = corner_ab(P, corner)
        xc = x + a * s + b * c
        xcd = xd + (a * c - b * s) * thd
        xcdd = hxdd - (a * s + b * c) * thd * thd - (a * c - b * s) * phidd
        vals[2 * corner] = xc + half + off[2 * corner]
        ders[2 * corner] = xcd
        curv[2 * corner] = xcdd
        vals[2 * corner + 1] = half - xc + off[2 * corner + 1]
        ders[2 * corner + 1] = -xcd
        curv[2 * corner + 1] = -xcdd


@njit(cache=True)
def _one_gap(P, F, t, k, off):
    x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, t)
    corner, wall = k // 2, k % 2
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    sw = wall_sign(wall)
    xc = x + a * s + b * c
    xcd = xd + (a * c - b * s) * thd
    return sw * xc + 0.5 * P[D] + off[k], sw * xcd


@njit(cache=True)
def _refine(P, F, k, off, lo, hi):
    """Root of gap guard k in [lo, hi] (value > 0 at lo, <= 0 at hi): safeguarded Newton."""
    x = hi
    for _ in range(MAX_NEWTON):
        f, fd = _one_gap(P, F, x, k, off)
        done, x, lo, hi = newton_step(x, f, fd, lo, hi)
        if done:
            break
    return x


@njit(cache=True)
def next_gap_event(P, F, t0, t_lim, off, closed):
    """First downward zero of a gap guard in (t0, t_lim] on flight F.

    ``off`` (8,) holds each guard's offset (m, a just-released corner's margin) and
    ``closed`` (8,) marks pairs without a guard.  Returns (code, t, k): code 1 with the
    pair index k = 2 corner + wall and the time t of its zero; 0 when no gap closes before
    t_lim; -1 when the guards cannot be resolved exactly here (a grazing contact, or a
    guard starting inside a wall) -- the caller falls back to the reference.
    """
    vals = np.empty(8)
    ders = np.empty(8)
    curv = np.empty(8)
    Ks = np.empty(8)
    Js = np.empty(8)
    free = np.empty(8)
    _all_gaps(P, F, t0, off, vals, ders, curv)
    x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, t0)
    for k in range(8):
        corner = k // 2
        K, J = _bounds(P, F, corner)
        Ks[k] = K
        Js[k] = J
        free[k] = t0
        if closed[k]:
            free[k] = math.inf
            continue
        f, fd = vals[k], ders[k]
        fdd = gap_terms(P, F, t0, corner, k % 2, x, th, xd, thd, phidd)[2]
        if fdd > 0.0 and (f <= 0.0 or fd >= 0.0 or fd * fd < 4.0 * f * fdd / 3.0):
            # convex on [0, fdd / J]: a zero there can only be an upward one
            free[k] = t0 + fdd / J
        elif f <= 0.0:
            return -1, t0, k
    t = t0
    steps = np.empty(8)
    for _ in range(_MAX_MARCH):
        if t >= t_lim:
            return 0, t_lim, -1
        _all_gaps(P, F, t, off, vals, ders, curv)
        k_min = -1
        for k in range(8):
            if free[k] == math.inf:
                steps[k] = math.inf
            elif t < free[k]:
                steps[k] = free[k] - t
            else:
                f, fd = vals[k], ders[k]
                if f <= 0.0:
                    return -1, t, k
                steps[k] = 2.0 * f / (math.sqrt(fd * fd + 2.0 * Ks[k] * f) - fd)
                if fd >= 0.0:
                    # cubic bound g >= f + g'' s^2 / 2 - J s^3 / 6 (g' >= 0): positive for
                    # s < 3 g'' / J and for s < (6 f / J)^(1/3)
                    hc = (6.0 * f / Js[k]) ** (1.0 / 3.0)
                    if curv[k] > 0.0:
                        hc = max(hc, 3.0 * curv[k] / Js[k])
                    steps[k] = max(steps[k], hc)
            if k_min < 0 or steps[k] < steps[k_min]:
                k_min = k
        h_second = math.inf
        for k in range(8):
            if k != k_min and steps[k] < h_second:
                h_second = steps[k]
        h_min = min(steps[k_min], t_lim - t)
        if t >= free[k_min]:
            f, fd = vals[k_min], ders[k_min]
            if fd < 0.0 and f < 1e-4:
                # probe past the Newton estimate, no further than any other guard is safe
                tp = t + min(2.0 * f / -fd + 1e-15, h_second, t_lim - t)
                fp, _ = _one_gap(P, F, tp, k_min, off)
                if fp <= 0.0:
                    return 1, _refine(P, F, k_min, off, t, tp), k_min
        t = min(t + h_min, t_lim) if h_min > 0.0 else t_lim
    return -1, t, -1


@njit(cache=True)
def ballistic_root(y0, v0, g, level, rising):
    """First tau > 0 where y0 + v0 tau - g tau^2 / 2 crosses ``level`` downward in the
    guard's sense: falling through it (rising=False, guard y - level) or rising through it
    (rising=True, guard level - y).  inf when it does not; none when the guard starts <= 0."""
    f0 = (y0 - level) if not rising else (level - y0)
    if f0 <= 0.0:
        return math.inf
    c = y0 - level
    if g == 0.0:
        if (not rising and v0 < 0.0) or (rising and v0 > 0.0):
            return -c / v0
        return math.inf
    disc = v0 * v0 + 2.0 * g * c
    if disc < 0.0:
        return math.inf
    sq = math.sqrt(disc)
    if not rising:
        # larger root of -g/2 tau^2 + v0 tau + c = 0 (c > 0)
        return (v0 + sq) / g
    # rising through the top (c < 0): the smaller positive root, if the CoM rises
    if v0 <= 0.0:
        return math.inf
    # roots (v0 -+ sq) / g; stable form of the smaller one
    return -2.0 * c / (v0 + sq)
