"""Compiled kinematics shared by the compiled engine's modes: the drive, corners, CoM and energies.

Names as in DESIGN.md: the hinge H = (x, y) carries m_b, the bob B = H + l_p (sin psi, cos psi)
carries m_p, psi = theta + phi is the pendulum's absolute angle, and corner i of the massless
body sits at H + a_i e + b_i n with e = (sin theta, cos theta), n = (cos theta, -sin theta).
All functions take the packed parameter vector ``P`` of :mod:`dynaclimb.simulation.compiled.layout`.
"""

from __future__ import annotations

import math

from numba import njit

from dynaclimb.simulation.compiled.layout import AMP, D, HEIGHT, HH, LP, MB, MP, OMEGA, PHASE, L, W, G

__all__ = ["drive", "drive_jerk", "corner_ab", "wall_sign", "beta", "com_y", "energies",
           "stance_body_guards"]


@njit(cache=True)
def drive(P, t):
    """(phi, phi_dot, phi_ddot) of phi(t) = A sin(omega t + phase) (rad, rad/s, rad/s^2)."""
    arg = P[OMEGA] * t + P[PHASE]
    s = math.sin(arg)
    c = math.cos(arg)
    A, w = P[AMP], P[OMEGA]
    return A * s, A * w * c, -A * w * w * s


@njit(cache=True)
def drive_jerk(P):
    """Bounds (A omega, A omega^2, A omega^3) of |phi_dot|, |phi_ddot|, |phi_dddot|."""
    A, w = P[AMP], P[OMEGA]
    return A * w, A * w * w, A * w * w * w


@njit(cache=True)
def corner_ab(P, corner):
    """(a, b) of a corner (model.CORNERS order): it sits at H + a e + b n (m)."""
    a = -P[HH] if corner < 2 else P[L] - P[HH]
    b = -0.5 * P[W] if corner % 2 == 0 else 0.5 * P[W]
    return a, b


@njit(cache=True)
def wall_sign(wall):
    """+1 for the left wall (x = -d/2), -1 for the right: the wall normal into the channel."""
    return 1.0 if wall == 0 else -1.0


@njit(cache=True)
def beta(P):
    """m_p l_p / (m_b + m_p): the CoM sits at H + beta (sin psi, cos psi) (m)."""
    return P[MP] * P[LP] / (P[MB] + P[MP])


@njit(cache=True)
def com_y(P, y, theta, phi):
    """Height of the CoM (m) with the hinge at height y."""
    return y + beta(P) * math.cos(theta + phi)


@njit(cache=True)
def energies(P, x, y, theta, phi, xd, yd, thd, phid):
    """(kinetic, potential) energy of the two point masses (J), potential zero at y = 0."""
    psi = theta + phi
    psid = thd + phid
    sp, cp = math.sin(psi), math.cos(psi)
    bxd = xd + P[LP] * psid * cp
    byd = yd - P[LP] * psid * sp
    T = 0.5 * P[MB] * (xd * xd + yd * yd) + 0.5 * P[MP] * (bxd * bxd + byd * byd)
    V = P[G] * (P[MB] * y + P[MP] * (y + P[LP] * cp))
    return T, V


@njit(cache=True)
def stance_body_guards(P, x, y, xd, th, thd, phi, off, closed, y_thr, out, ders):
    """The guards of a stance that depend on the body's pose alone: out[0..7] the gaps of
    the open (corner, wall) pairs (offset by their release margins ``off``; 1 for the
    ``closed`` ones), their rates into ``ders``, out[9] the fall and out[10] the channel
    top (CoM height above y_thr, below the top; 1 without a top)."""
    s, c = math.sin(th), math.cos(th)
    half = 0.5 * P[D]
    for j in range(4):
        a, b = corner_ab(P, j)
        xc = x + a * s + b * c
        xcd = xd + (a * c - b * s) * thd
        for w in range(2):
            k = 2 * j + w
            if closed[k]:
                out[k] = 1.0
                ders[k] = 0.0
            else:
                sw = wall_sign(w)
                out[k] = sw * xc + half + off[k]
                ders[k] = sw * xcd
    ycom = y + beta(P) * math.cos(th + phi)
    out[9] = ycom - y_thr
    out[10] = P[HEIGHT] - ycom if P[HEIGHT] < math.inf else 1.0
