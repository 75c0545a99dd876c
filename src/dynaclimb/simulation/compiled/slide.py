"""Sliding stance on one corner, and the sliding impact: the large-mu limit of Painleve states.

With mu = inf the reference sticks a corner wherever that is consistent.  Where it is
not -- sticking would need the wall to pull while separating drives the corner into it
(a Painleve-type state) -- it takes the sliding solution of a very large friction
coefficient, ``contact.MU_LIMIT`` = 1e4 (Genot & Brogliato 1999).  This module is that
limit in compiled form, for one corner on one wall:

* **Sliding stance.**  The corner (a, b) keeps its wall coordinate px and slides along
  the wall (sigma = +1 up, -1 down) with the friction force lambda_t = -sigma mu lambda_n.
  Two degrees of freedom (theta and the corner height y_c) with phi(t) prescribed.  With
  r = (a sin theta + b cos theta, a cos theta - b sin theta) = (r_x, r_y) the corner offset
  from the hinge H and j = dr/dtheta = (r_y, -r_x), the unknowns (x_ddot, y_ddot,
  theta_ddot, F) solve

      F_x = M x_ddot + m_p l_p (cos psi psi_ddot - sin psi psi_dot^2)          (x of both masses)
      F_y = M y_ddot - m_p l_p (sin psi psi_ddot + cos psi psi_dot^2) + M g    (y of both masses)
      tau = j_x F_x + j_y F_y                                                (the massless body)
      x_ddot = -j_x theta_ddot + r_x theta_dot^2                             (corner x fixed)
      F_y = k F_x,  k = -sigma mu s_w                                        (sliding friction)

  with tau = m_p l_p (cos psi x_ddot - sin psi y_ddot + l_p psi_ddot - g sin psi) the motor
  torque (the phi row of eq. 1), psi = theta + phi, M = m_b + m_p, s_w the wall sign.
  Eliminating x_ddot and y_ddot leaves a 2 x 2 linear system in (theta_ddot, F_x).  The
  integrated state is (theta, theta_dot, motor work, y_c, v_t, friction work), v_t the
  corner's velocity along the wall (m/s); the friction power is lambda_t v_t (<= 0).

* **Sliding impact.**  A corner whose no-slip impact would need a pulling impulse gets
  the impulse Lambda = Lambda_n (s_w, -sigma mu) (world frame) that zeroes its normal
  velocity (e = 0), in the reduced velocities of :mod:`.impact`.  The same map with a
  near-zero normal velocity is the projection onto a sliding mode (hybrid._enter_mode).

Guards of a sliding stance: those of :mod:`.stance` (0..7 gaps, 8 lift-off, 9 fall,
10 top) and 11, the slip stop: sigma v_t + SLIP_MARGIN reaches zero (modes.SLIP_MARGIN).
"""

from __future__ import annotations

import math

from numba import njit

from dynaclimb.simulation.compiled.impact import corner_velocity, m3_inverse
from dynaclimb.simulation.compiled.kin import corner_ab, drive, stance_body_guards, wall_sign
from dynaclimb.simulation.compiled.layout import FSCALE, G, LP, MB, MP

__all__ = ["MU_LIMIT", "SLIP_MARGIN", "SLIP_TOL", "SLIP_STOP", "slide_eval", "slide_rhs",
           "slide_guards", "slip_impulse"]

MU_LIMIT = 1e4
"""contact.MU_LIMIT: the friction coefficient standing in for mu = inf in a Painleve state."""
SLIP_MARGIN = 1e-9
"""modes.SLIP_MARGIN (m/s): overshoot of a slip reversal before the slip-stop guard fires."""
SLIP_TOL = 1e-8
"""m/s: the reference's 'not sliding' speed (contact.solve_contacts slip_tol)."""
SLIP_STOP = 11


@njit(cache=True)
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
    jx, jy = ry, -rx
    mb, mp, lp, g = P[MB], P[MP], P[LP], P[G]
    m = mb + mp
    mpl = mp * lp
    psid = thd + phid
    k = -sigma * MU_LIMIT * wall_sign(wall)
    w2 = thd * thd
    p2 = psid * psid
    # x_ddot = x0 + x1 thdd; the x equation f1 thdd - F_x = -f0 and the theta equation
    # (y_ddot eliminated) a21 thdd + a22 F_x = b2 form a 2 x 2 system.  F_x ~ 1 / mu is
    # solved for directly: eliminating it first would cancel O(1) terms times mu.
    x0, x1 = rx * w2, -jx
    f1 = mpl * cp - m * jx
    f0 = m * x0 + mpl * cp * phidd - mpl * sp * p2
    e0 = mpl * sp * phidd + mpl * cp * p2 - m * g
    ms = mpl * sp / m
    a21 = mpl * cp * x1 - mpl * sp * ms + mpl * lp
    a22 = -(jx + k * (jy + ms))
    b2 = -mpl * cp * x0 + ms * e0 - mpl * lp * phidd + g * mpl * sp
    det = f1 * a22 + a21
    thdd = (b2 - f0 * a22) / det
    fx = (f1 * b2 + a21 * f0) / det
    fy = k * fx
    xdd = x0 + x1 * thdd
    ydd = (fy + mpl * sp * thdd + e0) / m
    tau = jx * fx + jy * fy
    yd = vt - jy * thd
    vtd = ydd + jy * thdd - ry * w2
    return (-rx, ry, -jx * thd, yd, thdd, vtd, tau, wall_sign(wall) * fx, fy, phi, phid, fx, fy,
            xdd, ydd)


@njit(cache=True)
def slide_rhs(P, corner, wall, sigma, px, t, yv, out):
    """d/dt of (theta, theta_dot, motor work, y_c, v_t, friction work)."""
    r = slide_eval(P, corner, wall, sigma, px, t, yv[0], yv[1], yv[4])
    out[0] = yv[1]
    out[1] = r[4]
    out[2] = r[6] * r[10]
    out[3] = yv[4]
    out[4] = r[5]
    out[5] = r[8] * yv[4]


@njit(cache=True)
def slide_guards(P, corner, wall, sigma, px, t, yv, off, closed, y_thr, out, ders):
    """All guard values of the sliding stance at (t, state) into ``out`` (12,), gap rates into ``ders``."""
    th, thd = yv[0], yv[1]
    r = slide_eval(P, corner, wall, sigma, px, t, th, thd, yv[4])
    stance_body_guards(P, px + r[0], yv[3] - r[1], r[2], th, thd, r[9], off, closed, y_thr, out, ders)
    out[8] = r[7] / P[FSCALE]
    out[SLIP_STOP] = sigma * yv[4] + SLIP_MARGIN


@njit(cache=True)
def slip_impulse(P, corner, wall, sigma, theta, phi, xd, yd, thd):
    """The sliding impact (or the projection onto a sliding mode) of one corner.

    Returns (dx_dot, dy_dot, dtheta_dot, Lambda_n, Lambda_t, I_tau, energy_loss, v_t after):
    the velocity jump, the wall-frame impulse (N s), the servo's impulsive torque (N m s),
    the energy dissipated -Lambda . v_mid (J) and the corner's tangential velocity after.
    """
    i00, i01, i02, i11, i12, i22, mpl, ip, sp, cp = m3_inverse(P, theta, phi)
    jx, jy, vcx, vcy = corner_velocity(P, corner, theta, xd, yd, thd)
    sw = wall_sign(wall)
    fx, fy = sw, -sigma * MU_LIMIT
    # u = M3^-1 J^T f: the velocity change per unit normal impulse
    gx = fx
    gy = fy
    gt = jx * fx + jy * fy
    ux = i00 * gx + i01 * gy + i02 * gt
    uy = i01 * gx + i11 * gy + i12 * gt
    ut = i02 * gx + i12 * gy + i22 * gt
    dvcx = ux + jx * ut
    dvcy = uy + jy * ut
    ln = -vcx / dvcx
    dxd, dyd, dthd = ln * ux, ln * uy, ln * ut
    vcy_after = vcy + ln * dvcy
    i_tau = mpl * cp * dxd - mpl * sp * dyd + ip * dthd
    vx_mid = vcx + 0.5 * ln * dvcx
    vy_mid = vcy + 0.5 * ln * dvcy
    loss = -ln * (fx * vx_mid + fy * vy_mid)
    return dxd, dyd, dthd, ln, ln * fy, i_tau, loss, vcy_after
