"""Sliding stance on one corner (the SLIDE chart): finite friction, and the large-mu limit.

The corner (a, b) keeps its wall coordinate px and slides along the wall (sigma = +1 up,
-1 down) with the friction force lambda_t = -sigma mu lambda_n: Coulomb friction with the
run's mu, or, with mu = inf, the sliding solution of a very large coefficient,
``rules.MU_LIMIT`` = 1e4, that the reference takes where sticking would need the wall to
pull while separating drives the corner into it (a Painleve-type state; Genot & Brogliato
1999).  Two degrees of freedom (theta and the corner height y_c) with phi(t) prescribed.
With r = (a sin theta + b cos theta, a cos theta - b sin theta) = (r_x, r_y) the corner
offset from the hinge H, the hinge moves as v = (-r_y theta_dot, v_t + r_x theta_dot,
theta_dot), and the x, y and theta rows of eq. (1) with the corner force F = (F_x, k F_x),
k = -sigma mu s_w, are three linear equations in (theta_ddot, y_c_ddot, F_x) for any mass
distribution (the inertia M and bias N of :mod:`.kin`).  The chart integrates (theta,
theta_dot, motor work, y_c, v_t, friction work), v_t the corner's velocity along the wall
(m/s); the friction power is lambda_t v_t (<= 0).
"""

from __future__ import annotations

import math

from dynaclimb.model import rules
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.kin import bias4_t, corner_ab, drive, inertia3_t, wall_sign
from dynaclimb.simulation.compiled.layout import IPH, MT, MU

__all__ = ["slide_eval"]

MU_LIMIT = rules.MU_LIMIT


@kernel
def _solve3(a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2):
    """The 3 x 3 system A z = b by Cramer's rule (inf / nan when it is singular).  Its
    columns are scaled to O(1) by the caller, so the cofactors lose nothing."""
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    z0 = (b0 * c00 + a01 * (b2 * a12 - b1 * a22) + a02 * (b1 * a21 - b2 * a11)) / det
    z1 = (a00 * (b1 * a22 - b2 * a12) + b0 * c01 + a02 * (a10 * b2 - a20 * b1)) / det
    z2 = (a00 * (a11 * b2 - a21 * b1) + a01 * (a20 * b1 - a10 * b2) + b0 * c02) / det
    return z0, z1, z2


@kernel
def slide_eval(P, corner, wall, sigma, px, t, th, thd, vt):
    """The sliding stance at (t, theta, theta_dot, v_t), the corner at x = px.

    Returns (x_rel, y_rel, x_dot, y_dot, theta_ddot, vt_dot, tau, lambda_n, lambda_t, phi,
    phi_dot, F_x, F_y, x_ddot, y_ddot): the hinge relative to the corner (x = px + x_rel,
    y = y_c - y_rel), the hinge velocity, the accelerations (rad/s^2, m/s^2), the motor
    torque (N m), the wall force in the wall frame and the world (N), and the hinge's
    acceleration.  Inf or NaN where the mode is singular (its determinant is zero).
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
    mu = P[MU] if math.isfinite(P[MU]) else MU_LIMIT
    k = -sigma * mu * wall_sign(wall)      # F_y = k F_x
    w2 = thd * thd
    # v_dot = (r_x w2 - r_y thdd, ycdd + r_y w2 + r_x thdd, thdd); the x, y and theta rows
    # of eq. (1) with the corner force (F_x, k F_x) form a 3 x 3 system in (thdd, ycdd, u).
    # Its last unknown is the larger force component, u = F_y when |k| >= 1: solving for
    # F_x ~ 1 / mu directly would mix O(mu) coefficients into O(1) ones
    big = abs(k) >= 1.0
    cf0 = -1.0 / k if big else -1.0
    cf1 = -1.0 if big else -k
    cf2 = -(ry / k - rx) if big else -(ry - rx * k)
    thdd, ycdd, u = _solve3(m02 - m * ry, 0.0, cf0,
                            m * rx + m12, m, cf1,
                            -m02 * ry + m12 * rx + m22, m12, cf2,
                            -(m * rx * w2 + m03 * phidd + n0),
                            -(m * ry * w2 + m13 * phidd + n1),
                            -((m02 * rx + m12 * ry) * w2 + iph * phidd + n2))
    fx = u / k if big else u
    fy = u if big else k * u
    xdd = rx * w2 - ry * thdd
    ydd = ycdd + ry * w2 + rx * thdd
    tau = m03 * xdd + m13 * ydd + iph * (thdd + phidd) + n3
    yd = vt + rx * thd
    return (-rx, ry, -ry * thd, yd, thdd, ycdd, tau, wall_sign(wall) * fx, fy, phi, phid, fx, fy,
            xdd, ydd)
