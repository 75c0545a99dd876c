"""Two corners of one side pinned on the same wall: the body is fixed, only the pendulum moves.

With mu = inf both corners stick, so the massless body has no degree of freedom left:
x, y and theta stay at their values on entry (theta = 0 for two corners of one side) and
the bob B = H + l_p (sin psi, cos psi), psi = theta + phi(t), follows the drive.  The wall
forces of the two corners (wall frame: normal n, tangential t) balance the bob's inertia
and the weight in the (x, y, theta) rows of eq. (1),

    A lam = b(t),   lam = (n_1, t_1, n_2, t_2),
    A = [[s, 0, s, 0], [0, 1, 0, 1], [s jx_1, jy_1, s jx_2, jy_2]]     (3 x 4, constant)
    b = (m_p l_p (cos psi phi'' - sin psi phi'^2),
         -m_p l_p (sin psi phi'' + cos psi phi'^2) + M g_eff,
         m_p l_p^2 phi'' - g_eff m_p l_p sin psi)

(s the wall sign, (jx_i, jy_i) = (a cos theta - b sin theta, -a sin theta - b cos theta) the
theta column of corner i).  Three equations in four unknowns: the normal forces are fixed
by force and moment balance, but only the sum of the tangential forces is (a squeeze along
the line of the two corners is free).  The reference solves this rank-deficient system
by least squares (numpy.linalg.lstsq), i.e. the least-norm solution; the same one in closed
form is lam = A^T (A A^T)^-1 b.  At theta = 0 it splits the tangential force equally.

The motor torque is the phi row, tau = m_p l_p (l_p phi'' - g_eff sin psi), and the motor
work is the bob's energy change, W = [m_p l_p^2 phi'^2 / 2 + m_p g_eff l_p cos psi].

Each normal force is a fixed linear functional of b(t), n_i = w_i . b(t), an explicit
function of time: its downward zero (lift-off) is found by safe marching (a bound on
|n_i''| excludes a zero within the first root of n + n' h - K h^2 / 2) and a safeguarded
Newton iteration to ~1e-16 s, as the flight's gap guards are.  The gaps of the other pairs
are constant; the CoM height (fall and channel-top guards) is y + beta cos psi(t).

The same least-norm split gives the impact of a stance corner's neighbour that stops the
body completely (both corners sticking): b = -M3 v, Lambda = A^T (A A^T)^-1 b.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dynaclimb.simulation.compiled.buffers import push_sample
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive, drive_jerk, energies, inertia3, wall_sign
from dynaclimb.simulation.compiled.layout import FSCALE, G, HEIGHT, IPH, MC, MPL, MT, OMEGA, SAMPLE_DT
from dynaclimb.simulation.compiled.roots import MAX_NEWTON, newton_step

__all__ = ["tp_weights", "tp_forces", "tp_impulse", "pinned_normal_accel", "run_twopoint",
           "LIFT_FIRST", "LIFT_SECOND", "tp_code"]

LIFT_FIRST = 11
LIFT_SECOND = 12
_FALL = 9
_TOP = 10
_MAX_MARCH = 20000


@njit(cache=True)
def tp_code(c1, c2, w):
    """Mode code of the two-point mode (c1, c2 in the reference's contact order)."""
    return 8 + 2 * (4 * c1 + c2) + w


@njit(cache=True)
def _jcol(P, corner, th):
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    return a * c - b * s, -a * s - b * c


@njit(cache=True)
def tp_weights(P, c1, c2, w, th, out):
    """Fill out (4, 3) with the rows of A^T (A A^T)^-1: lam = out @ b (least norm)."""
    s = wall_sign(w)
    jx1, jy1 = _jcol(P, c1, th)
    jx2, jy2 = _jcol(P, c2, th)
    # G = A A^T (symmetric 3 x 3), inverse by cofactors
    g00, g01, g02 = 2.0, 0.0, jx1 + jx2
    g11, g12 = 2.0, jy1 + jy2
    g22 = jx1 * jx1 + jy1 * jy1 + jx2 * jx2 + jy2 * jy2
    c00 = g11 * g22 - g12 * g12
    c01 = -(g01 * g22 - g12 * g02)
    c02 = g01 * g12 - g11 * g02
    c11 = g00 * g22 - g02 * g02
    c12 = -(g00 * g12 - g01 * g02)
    c22 = g00 * g11 - g01 * g01
    det = g00 * c00 + g01 * c01 + g02 * c02
    i00, i01, i02 = c00 / det, c01 / det, c02 / det
    i11, i12, i22 = c11 / det, c12 / det, c22 / det
    # A^T rows: n_i -> (s, 0, s jx_i), t_i -> (0, 1, jy_i)
    for r in range(2):
        jx = jx1 if r == 0 else jx2
        jy = jy1 if r == 0 else jy2
        out[2 * r, 0] = s * (i00 + jx * i02)
        out[2 * r, 1] = s * (i01 + jx * i12)
        out[2 * r, 2] = s * (i02 + jx * i22)
        out[2 * r + 1, 0] = i01 + jy * i02
        out[2 * r + 1, 1] = i11 + jy * i12
        out[2 * r + 1, 2] = i12 + jy * i22


@njit(cache=True)
def _terms(P, th, t):
    """(b0, b1, b2, b0', b1', b2', phi, phi_dot, phi_ddot, psi) at t with the body fixed:
    b = M[:3, phi] phi_ddot + N[:3] at theta_dot = 0 (the forces the walls must supply)."""
    phi, phid, phidd = drive(P, t)
    phiddd = -P[OMEGA] * P[OMEGA] * phid          # a sinusoid: phi_dddot = -omega^2 phi_dot
    psi = th + phi
    sp, cp = math.sin(psi), math.cos(psi)
    g = P[G]
    mpl = P[MPL]
    iph = P[IPH]
    m = P[MT]
    s2 = -sp * phid * phid + cp * phidd                         # d2/dt2 sin psi
    c2 = -cp * phid * phid - sp * phidd                         # d2/dt2 cos psi
    s3 = -cp * phid ** 3 - 3.0 * sp * phid * phidd + cp * phiddd
    c3 = sp * phid ** 3 - 3.0 * cp * phid * phidd - sp * phiddd
    b0 = mpl * s2
    b1 = mpl * c2 + m * g
    b2 = iph * phidd - g * (P[MC] * math.sin(th) + mpl * sp)
    d0 = mpl * s3
    d1 = mpl * c3
    d2 = iph * phiddd - g * mpl * cp * phid
    return b0, b1, b2, d0, d1, d2, phi, phid, phidd, psi


@njit(cache=True)
def tp_forces(P, c1, c2, w, th, t, Wt):
    """(n_1, t_1, n_2, t_2, tau, phi, phi_dot, psi) at t; Wt from :func:`tp_weights`."""
    b0, b1, b2, _d0, _d1, _d2, phi, phid, phidd, psi = _terms(P, th, t)
    n1 = Wt[0, 0] * b0 + Wt[0, 1] * b1 + Wt[0, 2] * b2
    t1 = Wt[1, 0] * b0 + Wt[1, 1] * b1 + Wt[1, 2] * b2
    n2 = Wt[2, 0] * b0 + Wt[2, 1] * b1 + Wt[2, 2] * b2
    t2 = Wt[3, 0] * b0 + Wt[3, 1] * b1 + Wt[3, 2] * b2
    tau = P[IPH] * phidd - P[G] * P[MPL] * math.sin(psi)
    return n1, t1, n2, t2, tau, phi, phid, psi


@njit(cache=True)
def tp_impulse(P, c1, c2, w, th, phi, xd, yd, thd):
    """Both corners stick at an impact: the body stops.  Returns
    (dx_dot, dy_dot, dtheta_dot, Lambda_n1, Lambda_t1, Lambda_n2, Lambda_t2, I_tau, loss, v_n1, v_n2)
    with the least-norm split of the impulses (wall frame), the motor impulse and the
    energy lost; v_n are the corners' pre-impact normal velocities (< 0 approaching)."""
    Wt = np.empty((4, 3))
    tp_weights(P, c1, c2, w, th, Wt)
    psi = th + phi
    m = P[MT]
    p_, q_, r_, m03, m13 = inertia3(P, th, psi)
    # b = M3 dv with dv = -v
    b0 = -(m * xd + p_ * thd)
    b1 = -(m * yd + q_ * thd)
    b2 = -(p_ * xd + q_ * yd + r_ * thd)
    lam = np.empty(4)
    for r in range(4):
        lam[r] = Wt[r, 0] * b0 + Wt[r, 1] * b1 + Wt[r, 2] * b2
    i_tau = -(m03 * xd + m13 * yd + P[IPH] * thd)
    s = wall_sign(w)
    jx1, jy1 = _jcol(P, c1, th)
    jx2, jy2 = _jcol(P, c2, th)
    vn1, vt1 = s * (xd + jx1 * thd), yd + jy1 * thd
    vn2, vt2 = s * (xd + jx2 * thd), yd + jy2 * thd
    loss = -0.5 * (lam[0] * vn1 + lam[1] * vt1 + lam[2] * vn2 + lam[3] * vt2)
    return -xd, -yd, -thd, lam[0], lam[1], lam[2], lam[3], i_tau, loss, vn1, vn2


@njit(cache=True)
def pinned_normal_accel(P, c_pin, c_other, w, th, thd, thdd):
    """Normal acceleration (m/s^2, > 0 away from wall w) of corner c_other while the body
    turns about the pinned corner c_pin with (theta_dot, theta_ddot)."""
    ap, bp = corner_ab(P, c_pin)
    ao, bo = corner_ab(P, c_other)
    s, c = math.sin(th), math.cos(th)
    jxp = ap * c - bp * s
    jxo = ao * c - bo * s
    acc = (jxo - jxp) * thdd - ((ao - ap) * s + (bo - bp) * c) * thd * thd
    return wall_sign(w) * acc


@njit(cache=True)
def _guards(P, th, y, y_thr, t, Wt, vals, ders):
    """Values and rates of the guards: 0, 1 lift-off of the two corners (n_i / FSCALE),
    2 fall, 3 channel top (1 and 0 when there is no top)."""
    b0, b1, b2, d0, d1, d2, phi, phid, phidd, psi = _terms(P, th, t)
    fs = P[FSCALE]
    vals[0] = (Wt[0, 0] * b0 + Wt[0, 1] * b1 + Wt[0, 2] * b2) / fs
    ders[0] = (Wt[0, 0] * d0 + Wt[0, 1] * d1 + Wt[0, 2] * d2) / fs
    vals[1] = (Wt[2, 0] * b0 + Wt[2, 1] * b1 + Wt[2, 2] * b2) / fs
    ders[1] = (Wt[2, 0] * d0 + Wt[2, 1] * d1 + Wt[2, 2] * d2) / fs
    ycom = com_y(P, y, th, phi)
    ycd = -P[MPL] / P[MT] * math.sin(psi) * phid
    vals[2] = ycom - y_thr
    ders[2] = ycd
    if P[HEIGHT] < math.inf:
        vals[3] = P[HEIGHT] - ycom
        ders[3] = -ycd
    else:
        vals[3] = 1.0
        ders[3] = 0.0


@njit(cache=True)
def _bounds(P, Wt):
    """Bounds of |g''| of the four guards over all time."""
    a, b, c = drive_jerk(P)
    d = c * P[OMEGA]                              # A omega^4
    B2 = a * a + b
    B4 = a ** 4 + 6.0 * a * a * b + 3.0 * b * b + 4.0 * a * c + d
    mpl, g = P[MPL], P[G]
    e0 = mpl * B4
    e1 = mpl * B4
    e2 = P[IPH] * d + g * mpl * B2
    fs = P[FSCALE]
    K = np.empty(4)
    K[0] = (abs(Wt[0, 0]) * e0 + abs(Wt[0, 1]) * e1 + abs(Wt[0, 2]) * e2) / fs
    K[1] = (abs(Wt[2, 0]) * e0 + abs(Wt[2, 1]) * e1 + abs(Wt[2, 2]) * e2) / fs
    K[2] = P[MPL] / P[MT] * B2
    K[3] = K[2]
    for i in range(4):
        K[i] = K[i] * (1.0 + 1e-12) + 1e-300
    return K


@njit(cache=True)
def _one(P, th, y, y_thr, t, Wt, k, vals, ders):
    _guards(P, th, y, y_thr, t, Wt, vals, ders)
    return vals[k], ders[k]


@njit(cache=True)
def _refine(P, th, y, y_thr, Wt, k, lo, hi, vals, ders):
    """Root of guard k in [lo, hi] (> 0 at lo, <= 0 at hi): safeguarded Newton."""
    x = hi
    for _ in range(MAX_NEWTON):
        f, fd = _one(P, th, y, y_thr, x, Wt, k, vals, ders)
        done, x, lo, hi = newton_step(x, f, fd, lo, hi)
        if done:
            break
    return x


@njit(cache=True)
def _record(P, c1, c2, w, x, y, th, t, Wt, wm, loss, mode, SM, n):
    n1, t1, n2, t2, tau, phi, phid, psi = tp_forces(P, c1, c2, w, th, t, Wt)
    s = wall_sign(w)
    fx = np.zeros(8)
    fx[2 * c1] += s * n1
    fx[2 * c1 + 1] += t1
    fx[2 * c2] += s * n2
    fx[2 * c2 + 1] += t2
    T, V = energies(P, x, y, th, phi, 0.0, 0.0, 0.0, phid)
    return push_sample(SM, n, t, x, y, th, phi, 0.0, 0.0, 0.0, phid, mode, fx, tau, T, V, wm, loss)


@njit(cache=True)
def bob_energy(P, th, t):
    """I_ph phi'^2 / 2 + m_p g l_p cos psi: the bob's energy with the body fixed; the motor
    work in two-point is its change (J)."""
    phi, phid, _ = drive(P, t)
    return 0.5 * P[IPH] * phid * phid + P[G] * P[MPL] * math.cos(th + phi)


@njit(cache=True)
def run_twopoint(P, c1, c2, w, x, y, th, t0, t_stop, y_thr, record, SM, n_sm, wm0, loss, mode):
    """The two-point stance from t0 to its first guard zero or t_stop.

    Returns (code, t, guard, work, SM, n_sm): code 1 when ``guard`` (LIFT_FIRST,
    LIFT_SECOND, 9 fall, 10 top) fired at t, 0 at t_stop, -1 when a guard starts at or
    below zero or grazes zero (the caller falls back), -2 when a lift-off guard starts
    within the reference's tolerance band.  ``work`` is the motor work (J).
    """
    Wt = np.empty((4, 3))
    tp_weights(P, c1, c2, w, th, Wt)
    K = _bounds(P, Wt)
    vals = np.empty(4)
    ders = np.empty(4)
    e0 = bob_energy(P, th, t0)
    dt = P[SAMPLE_DT]
    t = t0
    code, k_ev = 0, -1
    _guards(P, th, y, y_thr, t0, Wt, vals, ders)
    for k in range(4):
        if vals[k] <= 0.0:
            return -1, t0, -1, 0.0, SM, n_sm
    for k in range(2):
        if vals[k] <= 1.5e-9:
            return -2, t0, -1, 0.0, SM, n_sm
    t_ev = t_stop
    steps = np.empty(4)
    converged = False
    for _ in range(_MAX_MARCH):
        if t >= t_stop:
            converged = True
            break
        _guards(P, th, y, y_thr, t, Wt, vals, ders)
        k_min = 0
        for k in range(4):
            f, fd = vals[k], ders[k]
            if f <= 0.0:
                # the march approaches zeros from above: only round-off lands here
                t_ev, k_ev, code = t, k, 1
                break
            steps[k] = 2.0 * f / (math.sqrt(fd * fd + 2.0 * K[k] * f) - fd)
            if steps[k] < steps[k_min]:
                k_min = k
        if code == 1:
            converged = True
            break
        h_second = math.inf
        for k in range(4):
            if k != k_min and steps[k] < h_second:
                h_second = steps[k]
        f, fd = vals[k_min], ders[k_min]
        if fd < 0.0 and f < 1e-4:
            tp = t + min(2.0 * f / -fd + 1e-15, h_second, t_stop - t)
            fp, _ = _one(P, th, y, y_thr, tp, Wt, k_min, vals, ders)
            if fp <= 0.0:
                t_ev = _refine(P, th, y, y_thr, Wt, k_min, t, tp, vals, ders)
                k_ev, code = k_min, 1
                converged = True
                break
        h = min(steps[k_min], t_stop - t)
        t = min(t + h, t_stop) if h > 0.0 else t_stop
    if not converged:
        return -1, t, -1, 0.0, SM, n_sm
    if code == 1:
        # a grazing zero (the normal force touches zero and recovers) is not a lift-off the
        # reference's step-end sign test would see reliably: fall back
        _guards(P, th, y, y_thr, t_ev, Wt, vals, ders)
        if k_ev < 2 and abs(ders[k_ev]) < 1e-6 * P[OMEGA]:
            return -1, t_ev, -1, 0.0, SM, n_sm
    else:
        t_ev = t_stop
    if record:
        SM, n_sm = _record(P, c1, c2, w, x, y, th, t0, Wt, wm0, loss, mode, SM, n_sm)
        k0 = math.floor(t0 / dt) + 1
        k1 = math.ceil(t_ev / dt)
        for kk in range(k0, k1):
            ts = kk * dt
            SM, n_sm = _record(P, c1, c2, w, x, y, th, ts, Wt, wm0 + bob_energy(P, th, ts) - e0,
                               loss, mode, SM, n_sm)
        SM, n_sm = _record(P, c1, c2, w, x, y, th, t_ev, Wt, wm0 + bob_energy(P, th, t_ev) - e0,
                           loss, mode, SM, n_sm)
    guard = -1
    if code == 1:
        guard = (LIFT_FIRST, LIFT_SECOND, _FALL, _TOP)[k_ev]
    return code, t_ev, guard, bob_energy(P, th, t_ev) - e0, SM, n_sm
