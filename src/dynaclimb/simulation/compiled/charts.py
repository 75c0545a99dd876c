"""The vector fields and guards of the integrated charts: STICK, SLIDE, GENERIC and SERVO.

Each chart has its own integrated state ``yv`` and chart data ``cf`` (:mod:`.modeset`):

==========  ==============================================  ==========================
chart       yv                                              cf
==========  ==============================================  ==========================
STICK       theta, theta_dot, motor work                    (px, py) of the pinned corner
SLIDE       theta, theta_dot, motor work, y_c, v_t,         (px,) the wall's x
            friction work
GENERIC     x, y, theta, x_dot, y_dot, theta_dot,           unused
            motor work, friction work
SERVO       the reference's servo state (:mod:`.servo`):    (sign,) the joint's
            GENERIC's, then phi, phi_dot, e_int, four       direction (+1, -1, 0 held)
            energies and the current (works cumulative)
==========  ==============================================  ==========================

STICK and SLIDE have their closed reduced equations (:mod:`.stance`, :mod:`.slide`); the
GENERIC chart integrates the full state with the reference's mode dynamics
(:func:`.complementarity.mode_dynamics`, the (5 + 2k) system of the mode), so any contact
set has a compiled vector field; SERVO is a servo drive's (:mod:`.servo`: the reference's
Joint in every contact problem).  Guards (indices shared by every chart, each paired with
its reset in :mod:`dynaclimb.model.rules`):

==============  ==============================================================
index           guard
==============  ==============================================================
0 .. 7          GAP of pair k = 2 corner + wall (1 for closed pairs)
8 + i           LIFTOFF of contact i: its normal force / force scale
12 + i          SLIP_ONSET of a sticking contact i (finite mu): (mu F_n - |F_t|) / scale
16 + i          SLIP_STOP of a slipping contact i: sigma v_t + SLIP_MARGIN
20, 21          FALL (CoM height above start - fall_distance), TOP (below channel.height)
22              JOINT (SERVO only): JOINT_STOP of a moving joint, JOINT_SLIP of a held one
                (:func:`.servo.joint_guard`)
==============  ==============================================================
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.simulation.compiled.complementarity import mode_dynamics
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel, nrt_free_kernel
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive
from dynaclimb.simulation.compiled.layout import ASCALE, D, FSCALE, HEIGHT, MU, RATE_SCALE
from dynaclimb.simulation.compiled.modeset import (GENERIC, SERVO, SLIDE, STICK, contacts_of, n_contacts,
                                                   pair_of, state_of)
from dynaclimb.simulation.compiled.servo import (PHI, PHI_DOT, fast_dynamics, joint_guard, servo_evaluate,
                                                 servo_rhs)
from dynaclimb.simulation.compiled.slide import slide_eval
from dynaclimb.simulation.compiled.stance import stance_eval

__all__ = ["N_GUARDS", "GAP0", "LIFT0", "ONSET0", "STOP0", "FALL", "TOP", "JOINT", "evaluate", "rhs",
           "guards", "stick_guards", "servo_fast_guards", "stick_row", "gap", "guard_one", "state_size",
           "full_state"]

N_GUARDS = 23
GAP0, LIFT0, ONSET0, STOP0, FALL, TOP, JOINT = 0, 8, 12, 16, 20, 21, 22
_SLIP_MARGIN = rules.SLIP_MARGIN
_STICK = int(rules.ContactState.STICK)
_SLIP_UP = int(rules.ContactState.SLIP_UP)


@kernel
def state_size(chart):
    """Length of the chart's integrated state."""
    if chart == STICK:
        return 3
    if chart == SLIDE:
        return 6
    if chart == SERVO:
        return 16
    return 8


@kernel
def full_state(chart):
    """Whether the chart integrates the full state (x, y, theta and their rates first)."""
    return chart == GENERIC or chart == SERVO


@kernel
def evaluate(P, chart, md, cf, t, yv, lam, vt):
    """The full state and dynamics of the chart at (t, yv).

    Returns (x, y, theta, x_dot, y_dot, theta_dot, phi, phi_dot, tau, d0, d1, d2) with
    (d0, d1, d2) the accelerations the chart integrates: (theta_ddot, v_t_dot, 0) for STICK
    and SLIDE, (x_ddot, y_ddot, theta_ddot) for GENERIC.  Fills ``lam`` (4, 2) with each
    contact's wall-frame force (N) and ``vt`` (4,) with its velocity along the wall (m/s).
    """
    if chart == STICK:
        return _stick_state(P, md, cf, t, yv, lam, vt)
    if chart == SLIDE:
        k = pair_of(md, 0)
        sigma = 1.0 if state_of(md, 0) == _SLIP_UP else -1.0
        r = slide_eval(P, k // 2, k % 2, sigma, cf[0], t, yv[0], yv[1], yv[4])
        lam[0, 0], lam[0, 1] = r[7], r[8]
        vt[0] = yv[4]
        return cf[0] + r[0], yv[3] - r[1], yv[0], r[2], r[3], yv[1], r[9], r[10], r[6], r[4], r[5], 0.0
    if chart == SERVO:
        return servo_evaluate(P, md, cf[0], t, yv, lam, vt)
    n = n_contacts(md)
    phi, phid, phidd = drive(P, t)
    pc, pw, st = contacts_of(md)
    qd = np.empty(4)
    qd[0], qd[1], qd[2], qd[3] = yv[3], yv[4], yv[5], phid
    z = np.empty(5 + 2 * n)
    mode_dynamics(P, yv[2], phi, qd, phidd, pc, pw, st, P[MU], z)
    s, c = math.sin(yv[2]), math.cos(yv[2])
    for i in range(n):
        lam[i, 0], lam[i, 1] = z[5 + 2 * i], z[6 + 2 * i]
        a, b = corner_ab(P, pc[i])
        vt[i] = yv[4] + (-a * s - b * c) * yv[5]
    return yv[0], yv[1], yv[2], yv[3], yv[4], yv[5], phi, phid, z[4], z[0], z[1], z[2]


@inlined_kernel
def _stick_state(P, md, cf, t, yv, lam, vt):
    """:func:`evaluate` of the STICK chart."""
    k = pair_of(md, 0)
    r = stance_eval(P, k // 2, k % 2, cf[0], cf[1], t, yv[0], yv[1])
    lam[0, 0], lam[0, 1] = r[6], r[7]
    vt[0] = 0.0
    return r[0], r[1], yv[0], r[2], r[3], yv[1], r[8], r[9], r[5], r[4], 0.0, 0.0


@inlined_kernel
def stick_row(P, k, px, py, t, yv, out, row):
    """d/dt of the STICK state, pinned at pair k's corner at (px, py), into ``out[row]``: the
    integrator's stages (:mod:`.integrate`) inline it into kernels that call nothing else,
    whose array arguments numba then passes without reference counting."""
    r = stance_eval(P, k // 2, k % 2, px, py, t, yv[0], yv[1])
    out[row, 0], out[row, 1], out[row, 2] = yv[1], r[4], r[5] * r[9]


@kernel
def rhs(P, chart, md, cf, t, yv, out, lam, vt):
    """d/dt of the chart's state into ``out``: a SERVO chart's in the integrator's
    coordinates (yv and ``out`` with the tracking errors for phi and phi_dot,
    servo.to_errors), every other chart's in its own."""
    if chart == STICK:
        # the hot path: the stance's own reduced equation, nothing else
        k = pair_of(md, 0)
        r = stance_eval(P, k // 2, k % 2, cf[0], cf[1], t, yv[0], yv[1])
        out[0], out[1], out[2] = yv[1], r[4], r[5] * r[9]
        return
    if chart == SERVO:
        servo_rhs(P, md, cf[0], t, yv, out, lam, vt)
        return
    r = evaluate(P, chart, md, cf, t, yv, lam, vt)
    power = r[8] * r[7]
    if chart == STICK:
        out[0], out[1], out[2] = yv[1], r[9], power
        return
    friction = 0.0
    for i in range(n_contacts(md)):
        if state_of(md, i) != _STICK:
            friction += lam[i, 1] * vt[i]
    if chart == SLIDE:
        out[0], out[1], out[2] = yv[1], r[9], power
        out[3], out[4], out[5] = yv[4], r[10], friction
        return
    out[0], out[1], out[2] = yv[3], yv[4], yv[5]
    out[3], out[4], out[5] = r[9], r[10], r[11]
    out[6], out[7] = power, friction


@kernel
def gap(P, chart, md, cf, yv, k, off):
    """The gap guard of pair k alone, from the chart's positions (no dynamics): the dense
    output's scans for dips and its root finding evaluate only this."""
    a0, b0 = corner_ab(P, k // 2)
    full = full_state(chart)
    s, c = math.sin(yv[2] if full else yv[0]), math.cos(yv[2] if full else yv[0])
    if full:
        x = yv[0]
    else:
        ac, bc = corner_ab(P, pair_of(md, 0) // 2)
        x = cf[0] - (ac * s + bc * c)
    xc = x + a0 * s + b0 * c
    sw = 1.0 if k % 2 == 0 else -1.0
    return sw * xc + 0.5 * P[D] + off[k]


@kernel
def guards(P, chart, md, cf, t, yv, off, muted, y_thr, out, ders, lam, vt):
    """Every guard value (module docstring) into ``out`` (N_GUARDS,), the gap guards' rates
    into ``ders[0:8]``.  ``off`` (8,) offsets the gap of a just-released pair by its release
    margin; ``muted`` (4,) switches a contact's lift-off guard off (a self-locking wedge)."""
    x, y, th, xd, yd, thd, phi, phid, tau, d0, d1, d2 = evaluate(P, chart, md, cf, t, yv, lam, vt)
    _guard_values(P, md, x, y, th, xd, thd, phi, off, muted, y_thr, out, ders, lam, vt)
    if chart == SERVO:
        out[JOINT] = joint_guard(P, md, cf[0], t, yv)


@kernel
def stick_guards(P, md, cf, t, yv, off, muted, y_thr, out, ders, lam, vt):
    """:func:`guards` of the STICK chart, calling nothing that is not inlined: numba then
    passes its arrays without reference counting (once per integrator step)."""
    x, y, th, xd, yd, thd, phi, phid, tau, d0, d1, d2 = _stick_state(P, md, cf, t, yv, lam, vt)
    _guard_values(P, md, x, y, th, xd, thd, phi, off, muted, y_thr, out, ders, lam, vt)


@nrt_free_kernel
def servo_fast_guards(P, md, cf, t, yv, off, muted, y_thr, out, ders, lam, vt, contact, corner, wall):
    """:func:`guards` of a SERVO mode on the fast path (flight or one sticking corner,
    servo.fast_mode): like :func:`stick_guards` it calls nothing that is not inlined, so
    numba passes its arrays without reference counts (once per integrator step)."""
    sign = cf[0]
    r = fast_dynamics(P, contact, corner, wall, sign, t, yv, False)
    if contact:
        a, b = corner_ab(P, corner)
        lam[0, 0], lam[0, 1] = r[5], r[6]
        vt[0] = yv[4] + (-a * math.sin(yv[2]) - b * math.cos(yv[2])) * yv[5]
    _guard_values(P, md, yv[0], yv[1], yv[2], yv[3], yv[5], yv[PHI], off, muted, y_thr, out, ders, lam, vt)
    if sign != 0.0:
        out[JOINT] = sign * yv[PHI_DOT] / P[RATE_SCALE]  # servo.joint_guard's joint_stop
    else:
        up = fast_dynamics(P, contact, corner, wall, 1.0, t, yv, False)[3]
        down = fast_dynamics(P, contact, corner, wall, -1.0, t, yv, False)[3]
        out[JOINT] = min(-up, down) / P[ASCALE]  # servo.joint_guard's joint_slip


@inlined_kernel
def _guard_values(P, md, x, y, th, xd, thd, phi, off, muted, y_thr, out, ders, lam, vt):
    """The guards of :func:`guards` from the chart's state and forces."""
    n = n_contacts(md)
    s, c = math.sin(th), math.cos(th)
    half = 0.5 * P[D]
    for k in range(8):
        out[k] = 1.0
        ders[k] = 0.0
    for corner in range(4):
        a, b = corner_ab(P, corner)
        xc = x + a * s + b * c
        xcd = xd + (a * c - b * s) * thd
        for w in range(2):
            k = 2 * corner + w
            closed = False
            for i in range(n):
                if pair_of(md, i) == k:
                    closed = True
            if not closed:
                sw = 1.0 if w == 0 else -1.0
                out[k] = sw * xc + half + off[k]
                ders[k] = sw * xcd
    fs = P[FSCALE]
    mu = P[MU]
    for i in range(4):
        out[LIFT0 + i] = 1.0
        out[ONSET0 + i] = 1.0
        out[STOP0 + i] = 1.0
        if i >= n:
            continue
        if not muted[i]:
            out[LIFT0 + i] = lam[i, 0] / fs
        st = state_of(md, i)
        if st == _STICK:
            if math.isfinite(mu):
                out[ONSET0 + i] = (mu * lam[i, 0] - abs(lam[i, 1])) / fs
        else:
            sigma = 1.0 if st == _SLIP_UP else -1.0
            out[STOP0 + i] = sigma * vt[i] + _SLIP_MARGIN
    ycom = com_y(P, y, th, phi)
    out[FALL] = ycom - y_thr
    out[TOP] = P[HEIGHT] - ycom if P[HEIGHT] < math.inf else 1.0
    out[JOINT] = 1.0


@kernel
def guard_one(P, chart, md, cf, t, yv, k, off, muted, y_thr, lam, vt):
    """Guard k alone (what :func:`guards` puts in ``out[k]``): the root finder's function."""
    if k < 8:
        return gap(P, chart, md, cf, yv, k, off)
    if k == JOINT:
        return joint_guard(P, md, cf[0], t, yv) if chart == SERVO else 1.0
    x, y, th, xd, yd, thd, phi, phid, tau, d0, d1, d2 = evaluate(P, chart, md, cf, t, yv, lam, vt)
    if k >= FALL:
        ycom = com_y(P, y, th, phi)
        if k == FALL:
            return ycom - y_thr
        return P[HEIGHT] - ycom if P[HEIGHT] < math.inf else 1.0
    i = (k - LIFT0) % 4
    if i >= n_contacts(md):
        return 1.0
    if k < ONSET0:
        return 1.0 if muted[i] else lam[i, 0] / P[FSCALE]
    st = state_of(md, i)
    if k < STOP0:
        if st != _STICK or not math.isfinite(P[MU]):
            return 1.0
        return (P[MU] * lam[i, 0] - abs(lam[i, 1])) / P[FSCALE]
    if st == _STICK:
        return 1.0
    return (1.0 if st == _SLIP_UP else -1.0) * vt[i] + _SLIP_MARGIN
