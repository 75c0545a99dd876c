"""Stance on one pinned corner: a one-degree-of-freedom ODE in theta (the STICK chart).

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
motor torque is the phi row, tau = M[phi, :3] v_dot + I_ph phi_ddot + N3.  The chart's
integration and guards are :mod:`.charts` and :mod:`.integrate`.
"""

from __future__ import annotations

import math

from dynaclimb.simulation.compiled.jit import inlined_kernel
from dynaclimb.simulation.compiled.kin import bias4_t, corner_ab, drive, inertia3_t, wall_sign
from dynaclimb.simulation.compiled.layout import IPH, MT

__all__ = ["stance_eval"]


@inlined_kernel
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
    sp, cp = math.sin(psi), math.cos(psi)
    rx = a * s + b * c
    ry = a * c - b * s
    m, iph = P[MT], P[IPH]
    m02, m12, m22, m03, m13 = inertia3_t(P, s, c, sp, cp)
    n0, n1, n2, n3 = bias4_t(P, s, c, sp, cp, thd, thd + phid)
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
