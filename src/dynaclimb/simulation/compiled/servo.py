"""A servo drive's motor, servo and joint, compiled: the SERVO chart's vector field and guard.

A port of :class:`dynaclimb.model.servo_modes.ServoMixin` and :mod:`dynaclimb.model.actuator`
for the compiled engine.  The chart integrates the reference's whole state (its order,
``servo_modes.N_STATE`` entries, so that DOP853 takes the reference's steps):

    yv = (x, y, theta, x_dot, y_dot, theta_dot, motor_work, friction_work,
          phi, phi_dot, e_int, electric, copper, gear, joint_friction, current)

with the works and energies cumulative over the run.  Within a mode the joint's direction
``sign`` (+1, -1, 0 held) is fixed (the chart data ``cf[0]``), so the torque law is smooth;
the JOINT guard ends the mode where phi_dot reaches 0 (``joint_stop``), or, for a held
joint, where one direction of motion becomes consistent (``joint_slip``, the
:func:`held_margin`).  :func:`joint_after` is the reference's rule for the new direction.

The motor law (:func:`electrics`): the servo's voltage kp e + kd e_dot + ki e_int + the
feed-forward voltage, clipped to +/- v_max; the current (clipped to i_max, or integrated
with an inductance); the gearbox (eta driving, 1 / eta back-driven, by ``sign``); viscous
and Coulomb joint friction; the power split.  The feed-forward torque is the free-flight
inverse dynamics at the reference's phi_ddot (walls left out, as the reference explains).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.simulation.compiled.complementarity import mode_dynamics_joint
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel
from dynaclimb.simulation.compiled.kin import (bias4, bias4_t, corner_ab, drive, inertia3, inertia3_t,
                                               wall_sign)
from dynaclimb.simulation.compiled.layout import (ASCALE, IPH, M_B, M_ETA, M_IMAX, M_JM, M_KT, M_LM, M_N,
                                                  M_R, M_TAUC, M_VMAX, MT, MU, RATE_SCALE, S_FF, S_KD,
                                                  S_KI, S_KP)
from dynaclimb.simulation.compiled.modeset import contacts_of, n_contacts, state_of

__all__ = ["N_STATE", "PHI", "PHI_DOT", "E_INT", "ELECTRIC", "CURRENT", "N_ELECTRICS", "E_VOLTAGE",
           "E_TERMINAL", "E_CURRENT", "E_DI", "E_TAU", "E_TAU_FF", "E_PHI_REF", "electrics",
           "servo_forces", "servo_evaluate", "servo_rhs", "joint_guard", "joint_after",
           "moving_acceleration", "rotor_energy", "flight_torque", "to_errors", "from_errors",
           "reference_shift"]

N_STATE = 16
PHI, PHI_DOT, E_INT, ELECTRIC, COPPER, GEAR, JOINT_FRICTION, CURRENT = range(8, 16)
"""Indices of the servo's entries in the chart's state (servo_modes' own)."""

N_ELECTRICS = 11
(E_VOLTAGE, E_TERMINAL, E_CURRENT, E_DI, E_TAU, E_TAU_FF, E_ELECTRIC, E_COPPER, E_GEAR, E_FRICTION,
 E_PHI_REF) = range(N_ELECTRICS)
"""The entries :func:`electrics` fills: the servo's command and the driver's terminal voltage
(V), the current (A) and its rate (A/s), the hinge torque and the feed-forward torque (N m),
the electrical power and its copper, gearbox and joint-friction parts (W), phi_ref (rad)."""

_STICK = int(rules.ContactState.STICK)


@kernel
def rotor_energy(P, thd, phid):
    """J: the rotor's kinetic energy, J_m (theta_dot + N phi_dot)^2 / 2."""
    w = thd + P[M_N] * phid
    return 0.5 * P[M_JM] * w * w


@kernel
def flight_torque(P, th, phi, thd, phid, phidd):
    """N m: the hinge torque that gives phi the acceleration phidd in free flight at the
    state (the mechanism's inverse dynamics with the rotor: servo_modes.feed_forward_torque).
    The (x, y, theta) rows are solved for their accelerations, the phi row gives the torque."""
    m02, m12, m22, m03, m13 = inertia3(P, th, th + phi)
    j, n = P[M_JM], P[M_N]
    m22 += j
    m23 = P[IPH] + n * j
    m33 = P[IPH] + n * n * j
    n0, n1, n2, n3 = bias4(P, th, th + phi, thd, thd + phid)
    m = P[MT]
    r0 = -n0 - m03 * phidd
    r1 = -n1 - m13 * phidd
    r2 = -n2 - m23 * phidd
    # eliminate x_ddot and y_ddot (rows 0 and 1 are m x_ddot + M02 theta_ddot = r0, ...)
    thdd = (r2 - (m02 * r0 + m12 * r1) / m) / (m22 - (m02 * m02 + m12 * m12) / m)
    xdd = (r0 - m02 * thdd) / m
    ydd = (r1 - m12 * thdd) / m
    return m03 * xdd + m13 * ydd + m23 * thdd + m33 * phidd + n3


@inlined_kernel
def _drives(torque, sign):
    """actuator._drives at the joint's direction: the torque puts power into the hinge."""
    return sign == 0.0 or torque == 0.0 or (torque > 0.0) == (sign > 0.0)


@inlined_kernel
def _gear(P, tau_m, sign):
    """N m: the rotor torque through the gearbox (actuator.gear_torque)."""
    if _drives(tau_m, sign):
        return P[M_ETA] * P[M_N] * tau_m
    return P[M_N] * tau_m / P[M_ETA]


@inlined_kernel
def _ff_voltage(P, tau_ff, phid, sign):
    """V: the voltage that gives the hinge torque tau_ff (actuator.feed_forward_voltage)."""
    tau_g = tau_ff + (P[M_B] * phid + P[M_TAUC] * sign)
    # a DOP853 step's twelve stages are one chain of dependent operations, and a division
    # on it costs its latency (some 14 cycles, a multiplication 4): the constants' quotients
    # are formed apart from the state, off the chain (the trial step 7 % faster)
    if _drives(tau_g, sign):
        tau_m = tau_g * (1.0 / (P[M_ETA] * P[M_N]))
    else:
        tau_m = tau_g * (P[M_ETA] / P[M_N])
    return tau_m * (P[M_R] / P[M_KT]) + P[M_KT] * P[M_N] * phid


@kernel
def electrics(P, t, yv, sign, E):
    """The servo's voltage, the motor's current and torques and the power split at the state
    yv, the joint moving in ``sign``, into E (servo_modes.electrics; indices E_*)."""
    phi_r, phid_r, phidd_r = drive(P, t)
    phid = yv[PHI_DOT]
    tau_ff = 0.0
    if P[S_FF] != 0.0:
        tau_ff = flight_torque(P, yv[2], yv[PHI], yv[5], phid, phidd_r)
    v, v_t, i, di, tau_g, _ = _motor(P, phi_r, phid_r, yv[PHI], phid, yv[E_INT], yv[CURRENT], sign, tau_ff)
    R, kt, n = P[M_R], P[M_KT], P[M_N]
    tau_f = -(P[M_B] * phid + P[M_TAUC] * sign)
    E[E_VOLTAGE], E[E_TERMINAL], E[E_CURRENT], E[E_DI] = v, v_t, i, di
    E[E_TAU], E[E_TAU_FF], E[E_PHI_REF] = tau_g + tau_f, tau_ff, phi_r
    E[E_ELECTRIC], E[E_COPPER] = v_t * i, i * i * R
    E[E_GEAR] = kt * i * n * phid - tau_g * phid
    E[E_FRICTION] = -tau_f * phid


# -- the fast path: flight and one sticking corner, in scalars ----------------------------
# The contact problem of flight or of one sticking corner, with the hinge's torque known or
# its phi_ddot 0, reduces to a 2 x 2 system in (theta_ddot, phi_ddot) (the corner pinned,
# :mod:`.stance`'s reduction; the walls left out in flight): the same equations as the
# reference's (5 + 2k) system, solved without an array, as a right-hand side evaluated some
# 3,500 times a leap must be.

@inlined_kernel
def _pose(P, th, phi, thd, phid):
    """The mass matrix with the rotor and the bias forces at the state: (s, c, m02, m12, m22,
    m03, m13, m23, m33, n0, n1, n2, n3), s and c the sine and cosine of theta."""
    s, c = math.sin(th), math.cos(th)
    sp, cp = math.sin(th + phi), math.cos(th + phi)
    m02, m12, m22, m03, m13 = inertia3_t(P, s, c, sp, cp)
    n0, n1, n2, n3 = bias4_t(P, s, c, sp, cp, thd, thd + phid)
    j, n = P[M_JM], P[M_N]
    return (s, c, m02, m12, m22 + j, m03, m13, P[IPH] + n * j, P[IPH] + n * n * j, n0, n1, n2, n3)


@inlined_kernel
def _flight_reduced(m, m02, m12, m22, m03, m13, m23, m33, n0, n1, n2, n3):
    """Flight's equations with x_ddot and y_ddot eliminated (m x_ddot = -n0 - m02 theta_ddot
    - m03 phi_ddot, likewise y): i11 theta_ddot + i12 phi_ddot + h1 = 0 and i12 theta_ddot
    + i22 phi_ddot + h2 = tau.  Returns (i11, i12, i22, h1, h2, 1 / m)."""
    inv_m = 1.0 / m
    i11 = m22 - (m02 * m02 + m12 * m12) * inv_m
    i12 = m23 - (m02 * m03 + m12 * m13) * inv_m
    i22 = m33 - (m03 * m03 + m13 * m13) * inv_m
    h1 = n2 - (m02 * n0 + m12 * n1) * inv_m
    h2 = n3 - (m03 * n0 + m13 * n1) * inv_m
    return i11, i12, i22, h1, h2, inv_m


@inlined_kernel
def _motor(P, phi_r, phid_r, phi, phid, e_int, i_state, sign, tau_ff):
    """:func:`electrics` given the reference (phi_r, phid_r), the joint's (phi, phid), the
    servo's integral e_int, the current state i_state and the feed-forward torque: (v, v_t,
    i, di, the gear torque at the hinge, phi_ref)."""
    ff = P[S_FF]
    v_ff = _ff_voltage(P, tau_ff, phid, sign) if ff != 0.0 else 0.0
    v = P[S_KP] * (phi_r - phi) + P[S_KD] * (phid_r - phid) + P[S_KI] * e_int + ff * v_ff
    v = min(max(v, -P[M_VMAX]), P[M_VMAX])
    R, kt, n, L = P[M_R], P[M_KT], P[M_N], P[M_LM]
    back_emf = kt * n * phid
    di = 0.0
    if L > 0.0:
        i = i_state
        di = (v - R * i - back_emf) / L
        if abs(i) >= P[M_IMAX] and di * i > 0.0:
            di = 0.0  # the driver holds the current at its limit
        v_t = R * i + back_emf + L * di
    else:
        i = min(max((v - back_emf) * (1.0 / R), -P[M_IMAX]), P[M_IMAX])  # 1 / R: _ff_voltage
        v_t = R * i + back_emf
    tau_g = _gear(P, kt * i, sign)
    return v, v_t, i, di, tau_g, phi_r


@inlined_kernel
def fast_dynamics(P, contact, corner, wall, sign, t, yv, errors):
    """The dynamics of flight (``contact`` False) or of one sticking (corner, wall), the joint
    in ``sign``: (x_ddot, y_ddot, theta_ddot, phi_ddot, tau, lambda_n, lambda_t, v, v_t, i,
    di, tau_ff, phi_ref, tau_g, phi_dot, phi_ref_dot, phi_ref_ddot), as :func:`servo_forces`
    and :func:`electrics` give them: tau the hinge torque (the motor's, or a held joint's
    holding torque), tau_g the motor's through the gearbox.  With ``errors`` yv holds the
    tracking errors e = phi - phi_ref and e_dot in place of phi and phi_dot (the
    integrator's coordinates, :func:`to_errors`)."""
    phi_r, phid_r, phidd_r = drive(P, t)
    th, phi, thd, phid = yv[2], yv[PHI], yv[5], yv[PHI_DOT]
    if errors:
        phi += phi_r
        phid += phid_r
    s, c, m02, m12, m22, m03, m13, m23, m33, n0, n1, n2, n3 = _pose(P, th, phi, thd, phid)
    m = P[MT]
    f11, f12, f22, g1, g2, inv_m = _flight_reduced(m, m02, m12, m22, m03, m13, m23, m33, n0, n1, n2, n3)
    tau_ff = 0.0
    if P[S_FF] != 0.0:
        # the free flight's inverse dynamics at the reference's phi_ddot (flight_torque)
        tau_ff = f12 * (-(g1 + f12 * phidd_r) / f11) + f22 * phidd_r + g2
    v, v_t, i, di, tau_g, phi_r = _motor(P, phi_r, phid_r, phi, phid, yv[E_INT], yv[CURRENT], sign, tau_ff)
    tau = tau_g - (P[M_B] * phid + P[M_TAUC] * sign)
    w2 = thd * thd
    rx = ry = 0.0
    i11, i12, i22, h1, h2 = f11, f12, f22, g1, g2
    if contact:
        a, b = corner_ab(P, corner)
        rx, ry = a * s + b * c, a * c - b * s
        # j = (-r_y, r_x, 1, 0) spans the body's motion about the pinned corner
        i11 = m * (rx * rx + ry * ry) - 2.0 * ry * m02 + 2.0 * rx * m12 + m22
        i12 = -ry * m03 + rx * m13 + m23
        i22 = m33
        h1 = w2 * (m02 * rx + m12 * ry) - ry * n0 + rx * n1 + n2
        h2 = w2 * (m03 * rx + m13 * ry) + n3
    if sign == 0.0:
        phidd = 0.0  # held: the holding torque is what the phi row needs
        thdd = -h1 / i11
        tau = i12 * thdd + h2
    else:
        inv_det = 1.0 / (i11 * i22 - i12 * i12)
        thdd = (-h1 * i22 + i12 * (h2 - tau)) * inv_det
        phidd = (i11 * (tau - h2) + i12 * h1) * inv_det
    if contact:
        xdd, ydd = rx * w2 - ry * thdd, ry * w2 + rx * thdd
        fx = m * xdd + m02 * thdd + m03 * phidd + n0
        fy = m * ydd + m12 * thdd + m13 * phidd + n1
        lam_n, lam_t = wall_sign(wall) * fx, fy
    else:
        xdd = -(n0 + m02 * thdd + m03 * phidd) * inv_m
        ydd = -(n1 + m12 * thdd + m13 * phidd) * inv_m
        lam_n = lam_t = 0.0
    return (xdd, ydd, thdd, phidd, tau, lam_n, lam_t, v, v_t, i, di, tau_ff, phi_r, tau_g, phid, phid_r,
            phidd_r)


@inlined_kernel
def fast_derivative(P, contact, corner, wall, sign, t, yv):
    """d/dt of the SERVO state in the integrator's coordinates (:func:`to_errors`: e and
    e_dot for phi and phi_dot) in flight or on one sticking corner (:func:`fast_dynamics`),
    as a tuple of its 16 entries (servo_modes.vector_field's rhs, shifted as
    :class:`dynaclimb.simulation.error_coords.ErrorCoordinates` shifts it)."""
    moving = sign != 0.0  # a held joint is integrated in phi (reference_shift)
    r = fast_dynamics(P, contact, corner, wall, sign, t, yv, moving)
    xdd, ydd, thdd, phidd, tau, v_t, i, di, phi_r, tau_g, phid, phid_r, phidd_r = (r[0], r[1], r[2], r[3],
                                                                               r[4], r[8], r[9], r[10],
                                                                               r[12], r[13], r[14],
                                                                               r[15], r[16])
    R, kt, n = P[M_R], P[M_KT], P[M_N]
    k = 1.0 if moving else 0.0  # the shift by phi_ref: 1.0 * x and 0.0 * x leave it exact
    return (yv[3], yv[4], yv[5], xdd, ydd, thdd, tau * phid, 0.0, phid - k * phid_r, phidd - k * phidd_r,
            phi_r - (yv[PHI] + k * phi_r),
            v_t * i, i * i * R, kt * i * n * phid - tau_g * phid,
            (P[M_B] * phid + P[M_TAUC] * sign) * phid, di)


@inlined_kernel
def fast_row(P, contact, corner, wall, sign, t, yv, out, row):
    """:func:`fast_derivative` (the integrator's coordinates) into ``out[row]``: the integrator's
    stages inline it (integrate._servo_trial, compiled without reference counts)."""
    d = fast_derivative(P, contact, corner, wall, sign, t, yv)
    for j in range(N_STATE):
        out[row, j] = d[j]


@inlined_kernel
def fast_mode(md):
    """(fast, contact, corner, wall): whether the mode is flight or one sticking corner (the
    fast path), and that corner's pair."""
    n = n_contacts(md)
    if n == 0:
        return True, False, 0, 0
    if n == 1 and state_of(md, 0) == _STICK:
        return True, True, md[1] // 2, md[1] % 2
    return False, False, 0, 0


@kernel
def servo_forces(P, md, sign, t, yv, z, E):
    """The mode's dynamics at yv, the joint in ``sign``: q_ddot (4), the hinge torque (the
    motor's, or a held joint's holding torque) and the wall-frame forces into z (5 + 2k);
    the electrics into E (servo_modes._dynamics)."""
    electrics(P, t, yv, sign, E)
    pc, pw, st = contacts_of(md)
    qd = np.empty(4)
    qd[0], qd[1], qd[2], qd[3] = yv[3], yv[4], yv[5], yv[PHI_DOT]
    torque = math.nan if sign == 0.0 else E[E_TAU]
    mode_dynamics_joint(P, yv[2], yv[PHI], qd, 0.0, torque, pc, pw, st, P[MU], z)


@kernel
def servo_evaluate(P, md, sign, t, yv, lam, vt):
    """charts.evaluate of the SERVO chart: (x, y, theta, x_dot, y_dot, theta_dot, phi, phi_dot,
    tau, x_ddot, y_ddot, theta_ddot), the forces into ``lam`` and the sliding speeds into
    ``vt``."""
    fast, contact, corner, wall = fast_mode(md)
    if fast:
        r = fast_dynamics(P, contact, corner, wall, sign, t, yv, False)
        if contact:
            a, b = corner_ab(P, corner)
            lam[0, 0], lam[0, 1] = r[5], r[6]
            vt[0] = yv[4] + (-a * math.sin(yv[2]) - b * math.cos(yv[2])) * yv[5]
        return yv[0], yv[1], yv[2], yv[3], yv[4], yv[5], yv[PHI], yv[PHI_DOT], r[4], r[0], r[1], r[2]
    z = np.empty(5 + 2 * n_contacts(md))
    E = np.empty(N_ELECTRICS)
    servo_forces(P, md, sign, t, yv, z, E)
    s, c = math.sin(yv[2]), math.cos(yv[2])
    for i in range(n_contacts(md)):
        lam[i, 0], lam[i, 1] = z[5 + 2 * i], z[6 + 2 * i]
        a, b = corner_ab(P, md[1 + 2 * i] // 2)
        vt[i] = yv[4] + (-a * s - b * c) * yv[5]
    return yv[0], yv[1], yv[2], yv[3], yv[4], yv[5], yv[PHI], yv[PHI_DOT], z[4], z[0], z[1], z[2]


@inlined_kernel
def reference_shift(P, sign, t):
    """(phi_ref, phi_ref_dot, phi_ref_ddot) at t by which the integrator's coordinates shift
    phi, phi_dot and their rates (:func:`to_errors`): the drive's while the joint moves
    (``sign`` +1 or -1), zeros for a held joint (``sign`` 0), which is integrated in phi:
    its phi' = phi_dot = 0 exactly, where e would carry phi_ref's motion and phi would drift
    by its round-off."""
    if sign == 0.0:
        return 0.0, 0.0, 0.0
    return drive(P, t)


@inlined_kernel
def to_errors(P, sign, t, yv):
    """The SERVO state yv in place into the integrator's coordinates: phi and phi_dot as the
    tracking errors e = phi - phi_ref(t) and e_dot = phi_dot - phi_ref_dot(t) (rad, rad/s;
    why: :mod:`dynaclimb.simulation.error_coords`), a held joint's kept
    (:func:`reference_shift`)."""
    phi_r, phid_r, _ = reference_shift(P, sign, t)
    yv[PHI] -= phi_r
    yv[PHI_DOT] -= phid_r


@inlined_kernel
def from_errors(P, sign, t, yv):
    """:func:`to_errors` undone, in place."""
    phi_r, phid_r, _ = reference_shift(P, sign, t)
    yv[PHI] += phi_r
    yv[PHI_DOT] += phid_r


@kernel
def servo_rhs(P, md, sign, t, zv, out, lam, vt):
    """d/dt of the SERVO chart's state in the integrator's coordinates (zv and ``out``:
    :func:`to_errors`) into ``out`` (servo_modes.vector_field's rhs)."""
    fast, contact, corner, wall = fast_mode(md)
    if fast:
        d = fast_derivative(P, contact, corner, wall, sign, t, zv)
        for j in range(N_STATE):
            out[j] = d[j]
        return
    phi_r, phid_r, phidd_r = reference_shift(P, sign, t)
    yv = zv.copy()
    yv[PHI] += phi_r  # from_errors, with the reference's rates kept for out[8:10]
    yv[PHI_DOT] += phid_r
    z = np.empty(5 + 2 * n_contacts(md))
    E = np.empty(N_ELECTRICS)
    servo_forces(P, md, sign, t, yv, z, E)
    s, c = math.sin(yv[2]), math.cos(yv[2])
    for i in range(n_contacts(md)):
        lam[i, 0], lam[i, 1] = z[5 + 2 * i], z[6 + 2 * i]
        a, b = corner_ab(P, md[1 + 2 * i] // 2)
        vt[i] = yv[4] + (-a * s - b * c) * yv[5]
    friction = 0.0
    for i in range(n_contacts(md)):
        if state_of(md, i) != _STICK:
            friction += lam[i, 1] * vt[i]
    out[0], out[1], out[2] = yv[3], yv[4], yv[5]
    out[3], out[4], out[5] = z[0], z[1], z[2]
    out[6], out[7] = z[4] * yv[PHI_DOT], friction
    out[8], out[9], out[10] = yv[PHI_DOT] - phid_r, z[3] - phidd_r, E[E_PHI_REF] - yv[PHI]
    out[11], out[12], out[13], out[14], out[15] = E[E_ELECTRIC], E[E_COPPER], E[E_GEAR], E[E_FRICTION], \
        E[E_DI]


@kernel
def moving_acceleration(P, md, t, yv, sign):
    """phi_ddot if the joint moved in direction ``sign`` from (t, yv)."""
    fast, contact, corner, wall = fast_mode(md)
    if fast:
        return fast_dynamics(P, contact, corner, wall, sign, t, yv, False)[3]
    z = np.empty(5 + 2 * n_contacts(md))
    E = np.empty(N_ELECTRICS)
    servo_forces(P, md, sign, t, yv, z, E)
    return z[3]


@kernel
def joint_guard(P, md, sign, t, yv):
    """The JOINT guard: a moving joint's sign phi_dot / RATE_SCALE (joint_stop), a held one's
    margin min(-phi_ddot(+1), phi_ddot(-1)) / ASCALE, > 0 while neither direction of motion
    is consistent (joint_slip)."""
    if sign != 0.0:
        return sign * yv[PHI_DOT] / P[RATE_SCALE]
    up = moving_acceleration(P, md, t, yv, 1.0)
    down = moving_acceleration(P, md, t, yv, -1.0)
    return min(-up, down) / P[ASCALE]


@kernel
def joint_after(P, md, t, yv, old):
    """The joint's direction at a state with phi_dot = 0: the reversal of ``old`` if it is
    consistent, else ``old`` again if that is, else held (0) (ServoMixin.joint_after)."""
    first, second = (-old, old) if old != 0.0 else (1.0, -1.0)
    if first * moving_acceleration(P, md, t, yv, first) > 0.0:
        return first
    if second * moving_acceleration(P, md, t, yv, second) > 0.0:
        return second
    return 0.0
