"""Compiled kinematics and inertia shared by the compiled engine's modes: the drive,
corners, CoM, the inertia matrix and energies.

Names as in docs/conventions.md: the hinge H = (x, y) carries m_b; the body's own mass m_body sits at
H + body_com e with inertia I_body; the bob B = H + l_p (sin psi, cos psi) carries m_p with
inertia I_p; psi = theta + phi is the pendulum's absolute angle; corner i of the body sits at
H + a_i e + b_i n with e = (sin theta, cos theta), n = (cos theta, -sin theta).  With
m = m_total, mc = m_body body_com, mpl = m_p l_p, I_ph = m_p l_p^2 + I_p (the bob about H)
and I_bh = m_body body_com^2 + I_body (the body about H), the inertia matrix of eq. (1) is

    M = [[m, 0, M02, M03], [0, m, M12, M13], [M02, M12, I_bh + I_ph, I_ph], [M03, M13, I_ph, I_ph]]
    M02 = mc cos theta + mpl cos psi,  M12 = -(mc sin theta + mpl sin psi),
    M03 = mpl cos psi,                 M13 = -mpl sin psi

(:func:`dynaclimb.model.kinematics.mass_matrix`), and the CoM sits at
H + (mc e + mpl (sin psi, cos psi)) / m.  All functions take the packed parameter vector
``P`` of :mod:`dynaclimb.simulation.compiled.layout`.
"""

from __future__ import annotations

import math

from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel
from dynaclimb.simulation.compiled.layout import (AMP, BB1, BB2, BB3, BD0, BD1, BD2, BT, BT0, HH, IBH, IPH,
                                                   MC, MPL, MT, OFFSET, OMEGA, PHASE, L, W, G)

__all__ = ["drive", "drive_jerk", "corner_ab", "wall_sign", "com_offset", "com_y", "energies",
           "inertia3", "inertia3_t", "bias4", "bias4_t"]


@inlined_kernel
def drive(P, t):
    """(phi, phi_dot, phi_ddot) of the drive segment in ``P`` (rad, rad/s, rad/s^2): the
    sine OFFSET + A sin(omega t + phase) and, over [BT0, BT0 + BT], the quintic blend that
    makes the join C2 (:mod:`dynaclimb.model.drive`)."""
    arg = P[OMEGA] * t + P[PHASE]
    s = math.sin(arg)
    c = math.cos(arg)
    A, w = P[AMP], P[OMEGA]
    phi, phid, phidd = P[OFFSET] + A * s, A * w * c, -A * w * w * s
    T = P[BT]
    if T > 0.0:
        tau = t - P[BT0]
        if tau >= 0.0 and tau < T:
            u = tau / T
            d0, d1, d2 = P[BD0], P[BD1] * T, P[BD2] * T * T
            u2 = u * u
            u3 = u2 * u
            phi += (d0 * (1.0 - 10.0 * u3 + 15.0 * u3 * u - 6.0 * u3 * u2)
                    + d1 * (u - 6.0 * u3 + 8.0 * u3 * u - 3.0 * u3 * u2)
                    + d2 * (0.5 * u2 - 1.5 * u3 + 1.5 * u3 * u - 0.5 * u3 * u2))
            phid += (d0 * (-30.0 * u2 + 60.0 * u3 - 30.0 * u2 * u2)
                     + d1 * (1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u2 * u2)
                     + d2 * (u - 4.5 * u2 + 6.0 * u3 - 2.5 * u2 * u2)) / T
            phidd += (d0 * (-60.0 * u + 180.0 * u2 - 120.0 * u3)
                      + d1 * (-36.0 * u + 96.0 * u2 - 60.0 * u3)
                      + d2 * (1.0 - 9.0 * u + 18.0 * u2 - 10.0 * u3)) / (T * T)
    return phi, phid, phidd


@kernel
def drive_jerk(P):
    """Bounds (A omega, A omega^2, A omega^3, each plus the blend's) of |phi_dot|,
    |phi_ddot|, |phi_dddot| over all time."""
    A, w = P[AMP], P[OMEGA]
    return A * w + P[BB1], A * w * w + P[BB2], A * w * w * w + P[BB3]


@kernel
def corner_ab(P, corner):
    """(a, b) of a corner (model.CORNERS order): it sits at H + a e + b n (m)."""
    a = -P[HH] if corner < 2 else P[L] - P[HH]
    b = -0.5 * P[W] if corner % 2 == 0 else 0.5 * P[W]
    return a, b


@kernel
def wall_sign(wall):
    """+1 for the left wall (x = -d/2), -1 for the right: the wall normal into the channel."""
    return 1.0 if wall == 0 else -1.0


@kernel
def com_offset(P, theta, psi):
    """(ox, oy): the CoM relative to the hinge, (mc e + mpl (sin psi, cos psi)) / m (m)."""
    m = P[MT]
    return ((P[MC] * math.sin(theta) + P[MPL] * math.sin(psi)) / m,
            (P[MC] * math.cos(theta) + P[MPL] * math.cos(psi)) / m)


@kernel
def com_y(P, y, theta, phi):
    """Height of the CoM (m) with the hinge at height y."""
    return y + (P[MC] * math.cos(theta) + P[MPL] * math.cos(theta + phi)) / P[MT]


@kernel
def inertia3_t(P, s, c, sp, cp):
    """(M02, M12, M22, M03, M13): the entries of M (module docstring) that depend on the
    pose, from s, c = sin, cos theta and sp, cp = sin, cos psi (the hot loops take each
    sine once); M00 = M11 = m, M01 = 0 and M23 = M33 = I_ph are constants."""
    mc, mpl = P[MC], P[MPL]
    return mc * c + mpl * cp, -(mc * s + mpl * sp), P[IBH] + P[IPH], mpl * cp, -mpl * sp


@kernel
def inertia3(P, theta, psi):
    """:func:`inertia3_t` at the angles theta and psi."""
    return inertia3_t(P, math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi))


@kernel
def bias4_t(P, s, c, sp, cp, thd, psid):
    """N(q, q_dot) of eq. (1): (N0, N1, N2, N3), Coriolis, centrifugal and gravity terms
    (:func:`dynaclimb.model.kinematics.bias_forces`), from the sines as :func:`inertia3_t`."""
    mc, mpl, g = P[MC], P[MPL], P[G]
    w2, p2 = thd * thd, psid * psid
    return (-mc * s * w2 - mpl * sp * p2, -mc * c * w2 - mpl * cp * p2 + P[MT] * g,
            -g * (mc * s + mpl * sp), -g * mpl * sp)


@kernel
def bias4(P, theta, psi, thd, psid):
    """:func:`bias4_t` at the angles theta and psi."""
    return bias4_t(P, math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi), thd, psid)


@kernel
def energies(P, x, y, theta, phi, xd, yd, thd, phid):
    """(kinetic, potential) energy of the robot (J), potential zero at y = 0 for the hinge."""
    psi = theta + phi
    m02, m12, m22, m03, m13 = inertia3(P, theta, psi)
    iph = P[IPH]
    T = 0.5 * (P[MT] * (xd * xd + yd * yd) + m22 * thd * thd + iph * phid * phid) \
        + (m02 * xd + m12 * yd) * thd + (m03 * xd + m13 * yd) * phid + iph * thd * phid
    V = P[G] * (P[MT] * y + P[MC] * math.cos(theta) + P[MPL] * math.cos(psi))
    return T, V
