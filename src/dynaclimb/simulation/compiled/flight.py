"""Flight in closed form, and its events found without missing any.

In flight the only external force is gravity, so for any mass distribution the CoM
follows a parabola under g_eff, and the momentum conjugate to theta -- the angular
momentum about the CoM in theta's (clockwise) sense,

    L = K22(phi) theta_dot + K23(phi) phi_dot,
    K22 = KA - KB cos phi,   K23 = KG - (KB / 2) cos phi      (kg m^2, layout.pack)

-- is conserved (paper eq. 7; theta is cyclic in the CoM frame, and the servo's torque acts
on phi alone).  With phi(t) prescribed, theta_dot = (L - K23 phi_dot) / K22 is a known
function of time, and theta is its quadrature:

    theta(t) = theta0 + L [I(t) - I(t0)] - [G(phi(t)) - G(phi(t0))]
    I(t) = integral dt / K22(phi(t)) = h_0 t + S(u) / omega,   u = omega t + phase,
    S(u) = sum_k h_k sin(2 k u) / (2 k)    (the Fourier series of 1 / K22, layout._fourier;
           a drive offset adds - sum_j b_j cos((2 j + 1) u) / (2 j + 1))
    G(phi) = integral K23 / K22 dphi = phi / 2 + (KG - KA / 2) 2 / sqrt(KA^2 - KB^2)
             atan2(sqrt(KA + KB) sin(phi / 2), sqrt(KA - KB) cos(phi / 2)).

KB = 2 m_body body_com m_p l_p / m is zero without body mass off the hinge: then
I = t / KA and G = KG phi / KA, and for the paper's two point masses KG = KA, so
psi = theta + phi turns at the constant rate L / KA.  The hinge is H = C - o(theta, psi),
o = (m_body body_com e + m_p l_p (sin psi, cos psi)) / m, and the gap of corner i to wall
w, g = s_w x_i(t) + d/2 (s_w = +1 left, -1 right), is an explicit function of time.  A
flight is stored as F = (t0, Cx, Cy, Vx, Vy, theta0, L, S(u0), G(phi0)).

Events (:func:`next_gap_event`): the first zero of the eight gap guards is found by *safe
marching*: on a flight |g''| <= K (a bound from L, A omega, A omega^2 and the inertias,
:func:`_rate_bounds`), so from a point where g > 0 no zero can occur within the first
positive root h of g + g' h - K h^2 / 2 (and, for a guard moving away from its wall,
none within the first root of the cubic bound g + g'' h^2 / 2 - J h^3 / 6 either); the
march takes the smallest such step over all guards and converges to the first zero from
below, which no sampling can miss.  Near it a bracket is closed and a safeguarded Newton
iteration locates the root to ~1e-16 s.  A guard that starts at a wall (a corner just
released at rest) is convex there; it is excluded over the interval g''(0) / J on which a
third-derivative bound J proves it cannot come back.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.kin import (com_offset, corner_ab, drive, drive_jerk, energies, inertia3,
                                                wall_sign)
from dynaclimb.simulation.compiled.layout import (FOURIER, FOURIER_S, IPH, KA, KB, KG, MC, MPL, MT, NF, NFS,
                                                   OMEGA, PHASE, D, G)
from dynaclimb.simulation.compiled.roots import MAX_NEWTON, newton_step

__all__ = ["flight_init", "flight_eval", "flight_accel", "flight_energy", "flight_tau", "next_gap_event",
           "ballistic_root", "FLIGHT_SIZE"]

_MAX_MARCH = 20000
FLIGHT_SIZE = 9
"""Length of a flight record F (module docstring)."""


@kernel
def _k(P, phi):
    """(K22, K23, dK22/dphi, dK23/dphi) at phi (kg m^2, kg m^2 per rad); constants, with no
    sine to take, when no body mass lies off the hinge (KB = 0)."""
    kb = P[KB]
    if kb == 0.0:
        return P[KA], P[KG], 0.0, 0.0
    c, s = math.cos(phi), math.sin(phi)
    return P[KA] - kb * c, P[KG] - 0.5 * kb * c, kb * s, 0.5 * kb * s


@kernel
def _series(P, t):
    """S(u) = sum_{k >= 1} h_k sin(2 k u) / (2 k) - sum_j b_j cos((2 j + 1) u) / (2 j + 1)
    at u = omega t + phase (the sine terms an offset brings, layout._fourier)."""
    n = int(P[NF])
    acc = 0.0
    u = P[OMEGA] * t + P[PHASE]
    if n > 1:
        u2 = 2.0 * u
        s1, c1 = math.sin(u2), math.cos(u2)
        s_prev, s_k = 0.0, s1     # sin(2 (k - 1) u), sin(2 k u), by the Chebyshev recurrence
        for k in range(1, n):
            acc += P[FOURIER + k] * s_k / (2.0 * k)
            s_prev, s_k = s_k, 2.0 * c1 * s_k - s_prev
    m = int(P[NFS])
    if m > 0:
        cu, c2 = math.cos(u), math.cos(2.0 * u)
        c_prev, c_k = math.cos(-u), cu  # cos((2 j - 1) u), cos((2 j + 1) u): step 2u
        for j in range(m):
            acc -= P[FOURIER_S + j] * c_k / (2.0 * j + 1.0)
            c_prev, c_k = c_k, 2.0 * c2 * c_k - c_prev
    return acc


@kernel
def _g_phi(P, phi):
    """G(phi), the integral of K23 / K22 over phi (rad)."""
    ka, kb, kg = P[KA], P[KB], P[KG]
    if kb == 0.0:
        return kg * phi / ka
    h = 0.5 * phi
    return h + (kg - 0.5 * ka) * 2.0 / math.sqrt(ka * ka - kb * kb) * \
        math.atan2(math.sqrt(ka + kb) * math.sin(h), math.sqrt(ka - kb) * math.cos(h))


@kernel
def flight_init(P, t, x, y, theta, xd, yd, thd, F):
    """Fill F with the flight through the state (x, y, theta, x_dot, y_dot, theta_dot) at t."""
    phi, phid, _ = drive(P, t)
    psi = theta + phi
    psid = thd + phid
    ox, oy = com_offset(P, theta, psi)
    m = P[MT]
    mc, mpl = P[MC], P[MPL]
    k22, k23, _, _ = _k(P, phi)
    F[0] = t
    F[1] = x + ox
    F[2] = y + oy
    F[3] = xd + (mc * thd * math.cos(theta) + mpl * psid * math.cos(psi)) / m
    F[4] = yd - (mc * thd * math.sin(theta) + mpl * psid * math.sin(psi)) / m
    F[5] = theta
    F[6] = k22 * thd + k23 * phid
    F[7] = _series(P, t)
    F[8] = _g_phi(P, phi)


@kernel
def _state(P, F, t):
    """The flight's state at t with the sines the hot loops reuse: (x, y, theta, x_dot,
    y_dot, theta_dot, phi, phi_dot, phi_ddot, sin theta, cos theta, sin psi, cos psi,
    theta_ddot, x_ddot of the hinge)."""
    tau = t - F[0]
    g = P[G]
    phi, phid, phidd = drive(P, t)
    L = F[6]
    th = F[5] + L * (P[FOURIER] * tau + (_series(P, t) - F[7]) / P[OMEGA]) - (_g_phi(P, phi) - F[8])
    k22, k23, k22p, k23p = _k(P, phi)
    thd = (L - k23 * phid) / k22
    # dL/dt = 0: theta_ddot = -(K22' phi_dot theta_dot + K23' phi_dot^2 + K23 phi_ddot) / K22
    thdd = -(k22p * phid * thd + k23p * phid * phid + k23 * phidd) / k22
    psi = th + phi
    psid, psidd = thd + phid, thdd + phidd
    s, c = math.sin(th), math.cos(th)
    sp, cp = math.sin(psi), math.cos(psi)
    m = P[MT]
    mc, mpl = P[MC], P[MPL]
    x = F[1] + F[3] * tau - (mc * s + mpl * sp) / m
    y = F[2] + F[4] * tau - 0.5 * g * tau * tau - (mc * c + mpl * cp) / m
    xd = F[3] - (mc * thd * c + mpl * psid * cp) / m
    yd = F[4] - g * tau + (mc * thd * s + mpl * psid * sp) / m
    # the CoM does not accelerate in x: the hinge's x acceleration is minus the offset's
    xdd = -(mc * (c * thdd - s * thd * thd) + mpl * (cp * psidd - sp * psid * psid)) / m
    return x, y, th, xd, yd, thd, phi, phid, phidd, s, c, sp, cp, thdd, xdd


@kernel
def flight_eval(P, F, t):
    """(x, y, theta, x_dot, y_dot, theta_dot, phi, phi_dot, phi_ddot) at time t of flight F."""
    r = _state(P, F, t)
    return r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]


@kernel
def flight_accel(P, th, thd, phi, phid, phidd):
    """(theta_ddot, x_ddot of the hinge) in flight at the given state (see :func:`_state`)."""
    k22, k23, k22p, k23p = _k(P, phi)
    thdd = -(k22p * phid * thd + k23p * phid * phid + k23 * phidd) / k22
    psi = th + phi
    psid, psidd = thd + phid, thdd + phidd
    mc, mpl = P[MC], P[MPL]
    oxdd = (mc * (math.cos(th) * thdd - math.sin(th) * thd * thd)
            + mpl * (math.cos(psi) * psidd - math.sin(psi) * psid * psid)) / P[MT]
    return thdd, -oxdd


@kernel
def _rate_bounds(P, L):
    """Bounds over a flight of momentum L of |theta_dot|, |theta_ddot|, |theta_dddot|,
    |psi_dot|, |psi_ddot| and |psi_dddot| (rad/s, rad/s^2, rad/s^3), from the extreme
    values of K22, K23 and their phi-derivatives."""
    o1, o2, o3 = drive_jerk(P)
    ka, kb, kg = P[KA], abs(P[KB]), P[KG]
    if kb == 0.0:
        # theta_dot = L / KA - (KG / KA) phi_dot and psi_dot = L / KA + (1 - KG / KA) phi_dot
        r = kg / ka
        q = abs(1.0 - r)
        return (abs(L) / ka + abs(r) * o1, abs(r) * o2, abs(r) * o3,
                abs(L) / ka + q * o1, q * o2, q * o3)
    kmin = ka - kb
    k23 = abs(kg) + 0.5 * kb
    w1 = (abs(L) + k23 * o1) / kmin
    w2 = (kb * o1 * w1 + 0.5 * kb * o1 * o1 + k23 * o2) / kmin
    w3 = (kb * o1 * o1 * w1 + kb * o2 * w1 + 2.0 * kb * o1 * w2 + 0.5 * kb * o1 ** 3
          + 1.5 * kb * o1 * o2 + k23 * o3) / kmin
    p1 = (abs(L) + (abs(ka - kg) + 0.5 * kb) * o1) / kmin
    return w1, w2, w3, p1, w2 + o2, w3 + o3


@kernel
def _bounds(P, F, corner):
    """(K, J): bounds of |g''| and |g'''| of this corner's gaps over the whole flight F."""
    a, b = corner_ab(P, corner)
    m = P[MT]
    a_ = a - P[MC] / m
    rho = math.sqrt(a_ * a_ + b * b)
    rho_p = P[MPL] / m
    w1, w2, w3, p1, p2, p3 = _rate_bounds(P, F[6])
    K = rho * math.sqrt(w1 ** 4 + w2 * w2) + rho_p * math.sqrt(p1 ** 4 + p2 * p2)
    J = rho * (w1 ** 3 + 3.0 * w1 * w2 + w3) + rho_p * (p1 ** 3 + 3.0 * p1 * p2 + p3)
    return K * (1.0 + 1e-12) + 1e-300, J * (1.0 + 1e-12) + 1e-300


@kernel
def _all_gaps(P, F, t, off, vals, ders, curv):
    """Gap guard values (offsets included), rates and second derivatives of all eight pairs."""
    x, y, th, xd, yd, thd, phi, phid, phidd, s, c, sp, cp, thdd, hxdd = _state(P, F, t)
    half = 0.5 * P[D]
    for corner in range(4):
        a, b = corner_ab(P, corner)
        xc = x + a * s + b * c
        xcd = xd + (a * c - b * s) * thd
        xcdd = hxdd - (a * s + b * c) * thd * thd + (a * c - b * s) * thdd
        vals[2 * corner] = xc + half + off[2 * corner]
        ders[2 * corner] = xcd
        curv[2 * corner] = xcdd
        vals[2 * corner + 1] = half - xc + off[2 * corner + 1]
        ders[2 * corner + 1] = -xcd
        curv[2 * corner + 1] = -xcdd


@kernel
def _one_gap(P, F, t, k, off):
    x, y, th, xd, yd, thd, phi, phid, phidd, s, c, sp, cp, thdd, hxdd = _state(P, F, t)
    corner, wall = k // 2, k % 2
    a, b = corner_ab(P, corner)
    sw = wall_sign(wall)
    xc = x + a * s + b * c
    xcd = xd + (a * c - b * s) * thd
    return sw * xc + 0.5 * P[D] + off[k], sw * xcd


@kernel
def _refine(P, F, k, off, lo, hi):
    """Root of gap guard k in [lo, hi] (value > 0 at lo, <= 0 at hi): safeguarded Newton."""
    x = hi
    for _ in range(MAX_NEWTON):
        f, fd = _one_gap(P, F, x, k, off)
        done, x, lo, hi = newton_step(x, f, fd, lo, hi)
        if done:
            break
    return x


@kernel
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
        fdd = curv[k]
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
                if fd >= 0.0 and curv[k] >= 0.0:
                    # cubic bound g >= f + g'' s^2 / 2 - J s^3 / 6 (g', g'' >= 0): positive
                    # for s < 3 g'' / J and for s < (6 f / J)^(1/3).  A guard that moves away
                    # but already curves back (g'' < 0, a corner bouncing off with e > 0)
                    # has no such bound: the quadratic one alone is safe there
                    hc = max((6.0 * f / Js[k]) ** (1.0 / 3.0), 3.0 * curv[k] / Js[k])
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


@kernel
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


@kernel
def flight_energy(P, F, t):
    """Kinetic plus potential energy (J) at time t of flight F: gravity is the only external
    force, so the motor's work over the flight is this energy's change."""
    x, y, th, xd, yd, thd, phi, phid, _ = flight_eval(P, F, t)
    T, V = energies(P, x, y, th, phi, xd, yd, thd, phid)
    return T + V


@kernel
def flight_tau(P, th, thd, phi, phid, phidd):
    """The motor torque in flight (N m), the phi row of eq. (1): M[phi, :3] v_dot
    + I_ph phi_ddot + N3 (zero for the paper's massless body, whose robot flies as a free
    dumbbell)."""
    thdd, hxdd = flight_accel(P, th, thd, phi, phid, phidd)
    psi = th + phi
    psid, psidd = thd + phid, thdd + phidd
    mc, mpl = P[MC], P[MPL]
    oydd = (-mc * (math.sin(th) * thdd + math.cos(th) * thd * thd)
            - mpl * (math.sin(psi) * psidd + math.cos(psi) * psid * psid)) / P[MT]
    hydd = -P[G] - oydd
    _, _, _, m03, m13 = inertia3(P, th, psi)
    return m03 * hxdd + m13 * hydd + P[IPH] * psidd - P[G] * mpl * math.sin(psi)
