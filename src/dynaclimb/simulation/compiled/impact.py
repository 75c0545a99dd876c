"""The impact map of one corner (e = 0, no slip) and the free corner's acceleration.

At an impact the corner's velocity becomes zero and phi_dot is unchanged (the servo
delivers an impulsive torque).  In the reduced velocities v = (x_dot, y_dot, theta_dot)
the jump solves eq. (2) of the paper with the (x, y, theta) block of the inertia matrix
(:mod:`.kin`)

    M3 = [[m, 0, M02], [0, m, M12], [M02, M12, M22]]

and the corner Jacobian J = [[1, 0, a cos theta - b sin theta], [0, 1, -a sin theta - b cos theta]]:
Lambda = -(J M3^-1 J^T)^-1 J v (world-frame wall impulse, N s), Delta v = M3^-1 J^T Lambda,
I_tau = M[phi, :3] . Delta v = M03 dx_dot + M13 dy_dot + I_ph dtheta_dot (N m s), and the energy lost, -Lambda . J (v + v+) / 2 =
(J v)^T (J M3^-1 J^T)^-1 (J v) / 2 >= 0 (J).
"""

from __future__ import annotations

import math

from numba import njit

from dynaclimb.simulation.compiled.kin import bias4, corner_ab, inertia3, wall_sign
from dynaclimb.simulation.compiled.layout import IPH, MPL, MT

__all__ = ["impact_map", "free_normal_accel", "m3_inverse", "corner_velocity"]


@njit(cache=True)
def corner_velocity(P, corner, theta, xd, yd, thd):
    """(J_x, J_y, v_x, v_y): the theta column of the corner's Jacobian (the other columns
    are the identity) and its world velocity (m/s)."""
    a, b = corner_ab(P, corner)
    s, c = math.sin(theta), math.cos(theta)
    jx = a * c - b * s
    jy = -a * s - b * c
    return jx, jy, xd + jx * thd, yd + jy * thd


@njit(cache=True)
def m3_inverse(P, theta, phi):
    """The inverse of M3 (above) by cofactors: (i00, i01, i02, i11, i12, i22), and
    (m_p l_p, I_ph, sin psi, cos psi), from which the motor's row M03 = mpl cos psi,
    M13 = -mpl sin psi, M23 = I_ph is built."""
    psi = theta + phi
    sp, cp = math.sin(psi), math.cos(psi)
    m = P[MT]
    p_, q_, r_, _, _ = inertia3(P, theta, psi)
    # symmetric M3 = [[m, 0, p], [0, m, q], [p, q, r]]
    det = m * (m * r_ - q_ * q_) - p_ * p_ * m
    return ((m * r_ - q_ * q_) / det, (p_ * q_) / det, (-p_ * m) / det, (m * r_ - p_ * p_) / det,
            (-m * q_) / det, (m * m) / det, P[MPL], P[IPH], sp, cp)


@njit(cache=True)
def impact_map(P, corner, wall, theta, phi, xd, yd, thd):
    """(dx_dot, dy_dot, dtheta_dot, Lambda_x, Lambda_y, I_tau, energy_loss, v_n) of sticking
    the corner; v_n is its pre-impact normal velocity (m/s, < 0 approaching the wall)."""
    i00, i01, i02, i11, i12, i22, mpl, ip, sp, cp = m3_inverse(P, theta, phi)
    jx, jy, vcx, vcy = corner_velocity(P, corner, theta, xd, yd, thd)
    # X = M3^-1 J^T (3 x 2)
    x00 = i00 + jx * i02
    x10 = i01 + jx * i12
    x20 = i02 + jx * i22
    x01 = i01 + jy * i02
    x11 = i11 + jy * i12
    x21 = i12 + jy * i22
    g00 = x00 + jx * x20
    g01 = x01 + jx * x21
    g10 = x10 + jy * x20
    g11 = x11 + jy * x21
    gdet = g00 * g11 - g01 * g10
    lx = -(g11 * vcx - g01 * vcy) / gdet
    ly = -(-g10 * vcx + g00 * vcy) / gdet
    dxd = x00 * lx + x01 * ly
    dyd = x10 * lx + x11 * ly
    dthd = x20 * lx + x21 * ly
    i_tau = mpl * cp * dxd - mpl * sp * dyd + ip * dthd
    loss = -0.5 * (lx * vcx + ly * vcy)
    return dxd, dyd, dthd, lx, ly, i_tau, loss, wall_sign(wall) * vcx


@njit(cache=True)
def free_accel(P, theta, phi, thd, phid, phidd):
    """(x_ddot, y_ddot, theta_ddot) of free flight: M3 v_dot = -(M[:3, phi] phi_ddot + N[:3])
    (m/s^2, rad/s^2); the 'separate' alternative of the contact problem."""
    psi = theta + phi
    i00, i01, i02, i11, i12, i22, mpl, iph, sp, cp = m3_inverse(P, theta, phi)
    n0, n1, n2, _ = bias4(P, theta, psi, thd, thd + phid)
    r0 = -(mpl * cp * phidd + n0)
    r1 = -(-mpl * sp * phidd + n1)
    r2 = -(iph * phidd + n2)
    return (i00 * r0 + i01 * r1 + i02 * r2, i01 * r0 + i11 * r1 + i12 * r2,
            i02 * r0 + i12 * r1 + i22 * r2)


@njit(cache=True)
def free_normal_accel(P, corner, wall, theta, phi, thd, phid, phidd):
    """Normal acceleration (m/s^2, > 0 away from the wall) of the corner in free flight:
    the 'separate' alternative of the contact problem."""
    a, b = corner_ab(P, corner)
    s, c = math.sin(theta), math.cos(theta)
    xdd, _, thdd = free_accel(P, theta, phi, thd, phid, phidd)
    acc = xdd - (a * s + b * c) * thd * thd + (a * c - b * s) * thdd
    return wall_sign(wall) * acc
