"""One mode of the scene engine integrated to its first guard zero, as the reference does it.

scipy's ``solve_ivp(method="DOP853")`` step for step (the planes engine's stages, error norm
and dense output, :mod:`dynaclimb.simulation.compiled.rk`; the same initial step, step
control, rtol, atol and max_step) on the integrated state (x, y, theta, x_dot, y_dot,
theta_dot, motor_work, friction_work) in every mode, flight included.  Guards are tested
for a downward sign change at each step's end and their zero found by Brent's method on
the step's dense output (scipy's brentq, xtol = rtol = 4 eps); then every gap guard is
scanned on the reference's grid (period / rules.DIP_GRID) of the segment's dense output
for a dip below zero inside one step, refined by Brent's method to 1e-14 s
(reference._first_dip).

The pendulum's guards (``pendulum_collides``: gap guards of kind BOB_WALL and above, a
bob's SEGEND, RODEND) take phi from the drive at the time they are evaluated, as the
reference's do.

Guard rows ``GI`` (n, 4) int64 (type, a, b, c) and ``GF`` (n, 3) float64:

=========  ==========================  =====================================
type       ints                        floats
=========  ==========================  =====================================
GAP        guard key (kind, i, j)      release offset
LIFT       contact index               -
ONSET      contact index               -
STOP       contact index               sigma (+1 slip up, -1 slip down)
SEGEND     contact index               -
EDGEEND    contact index               -
RODEND     contact index               -
FLUSH      contact index, edge         -
FALL       -                           threshold height (m)
TOP        -                           channel top (m)
RESCAN     -                           reach, x0, y0 (m)
=========  ==========================  =====================================
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.model.scene import END_LEAD
from dynaclimb.simulation.compiled import rk
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel
from dynaclimb.simulation.compiled.kin import drive, drive_jerk
from dynaclimb.simulation.compiled.complementarity import mass_matrix
from dynaclimb.simulation.compiled.layout import (ATOL, BCOM, FSCALE, LP, MAX_STEP, MB, MBODY, MP, RTOL, G)
from dynaclimb.simulation.compiled.scene.dynamics import mode_dynamics, rhs
from dynaclimb.simulation.compiled.scene.geometry import (PEG, VERTEX, body_distance_sc, booked_corner,
                                                          corner_margin, edge_margin, frame, guard_value)
from dynaclimb.simulation.compiled.scene.pack import A0, A1, BOB_R, GCOS, GDIR, GSIN, HALF_W, PENDULUM, SIZE
from dynaclimb.simulation.compiled.scene.pairs import kinematics, segment_margin
from dynaclimb.simulation.compiled.scene.pendulum import BOB, BOB_WALL, rod_margin
from dynaclimb.simulation.compiled.scene.pendulum import value as pendulum_value

__all__ = ["run_segment", "samples", "height", "GAP", "LIFT", "ONSET", "STOP", "SEGEND", "EDGEEND",
           "FLUSH", "FALL", "TOP", "RESCAN", "RODEND", "FIRED", "STOPPED", "FAILED"]

GAP, LIFT, ONSET, STOP, SEGEND, EDGEEND, FLUSH, FALL, TOP, RESCAN, RODEND = range(11)
FIRED, STOPPED, FAILED = 1, 0, -1
_SLIP_MARGIN = rules.SLIP_MARGIN
_EPS = np.finfo(np.float64).eps


LATE_DEPTH = rules.GAP_MARGIN
"""A gap guard below -LATE_DEPTH (m) at a segment's end crossed zero unseen: a guard that
ends a segment (its own zero) or touches at rest is within round-off of zero, not below."""


@kernel
def height(P, SP, x, y, th, phi):
    """The CoM's height against gravity (m) (scene_modes.height)."""
    psi = th + phi
    mb, mbo, mp = P[MB], P[MBODY], P[MP]
    m = mb + mbo + mp
    cy = (mb * y + mbo * (y + P[BCOM] * math.cos(th)) + mp * (y + P[LP] * math.cos(psi))) / m
    if SP[GDIR] == 0.0:
        return cy
    cx = (mb * x + mbo * (x + P[BCOM] * math.sin(th)) + mp * (x + P[LP] * math.sin(psi))) / m
    return SP[GCOS] * cy - SP[GSIN] * cx


@kernel
def _guard(P, E, PI, PA, states, mu, GI, GF, j, t, s, z, have_z):
    """Guard j's value at (t, s); z holds the mode's solution when have_z (else it is
    solved here for the force guards)."""
    typ = GI[j, 0]
    if typ == GAP:
        if GI[j, 1] >= BOB_WALL:
            psi = s[2] + drive(P, t)[0]
            return pendulum_value(P, E, s[0], s[1], psi, GI[j, 1], GI[j, 2], GI[j, 3]) + GF[j, 0]
        return guard_value(P, E, s[0], s[1], s[2], GI[j, 1], GI[j, 2], GI[j, 3]) + GF[j, 0]
    if typ == LIFT or typ == ONSET or typ == STOP:
        phi, phid, phidd = drive(P, t)
        q = np.empty(4)
        qd = np.empty(4)
        q[0], q[1], q[2], q[3] = s[0], s[1], s[2], phi
        qd[0], qd[1], qd[2], qd[3] = s[3], s[4], s[5], phid
        i = GI[j, 1]
        if typ == STOP:
            J = np.empty((2, 4))
            vel = np.empty(2)
            bias = np.empty(2)
            kinematics(P, E, s[0], s[1], s[2], phi, qd, PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3], PA[i], J,
                       vel, bias)
            return GF[j, 0] * vel[1] + _SLIP_MARGIN
        if not have_z:
            mode_dynamics(P, E, q, qd, phidd, PI, PA, states, mu, z)
        ln, lt = z[5 + 2 * i], z[6 + 2 * i]
        if typ == LIFT:
            return ln / P[FSCALE]
        return (mu * ln - abs(lt)) / P[FSCALE]
    if typ == SEGEND:
        i = GI[j, 1]
        phi = drive(P, t)[0] if PI[i, 0] == BOB else 0.0  # a corner's margin needs no phi
        return segment_margin(P, E, s[0], s[1], s[2], phi, PI[i, 0], PI[i, 1], PI[i, 3]) - END_LEAD
    if typ == RODEND:
        i = GI[j, 1]
        return rod_margin(P, E, s[0], s[1], s[2] + drive(P, t)[0], PI[i, 1], PI[i, 2], PI[i, 3])
    if typ == EDGEEND:
        i = GI[j, 1]
        return edge_margin(P, E, s[0], s[1], s[2], PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3], PA[i])
    if typ == FLUSH:
        i = GI[j, 1]
        return corner_margin(P, E, s[0], s[1], s[2], PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3], GI[j, 2])
    if typ == FALL:
        phi = drive(P, t)[0]
        return height(P, E[13], s[0], s[1], s[2], phi) - GF[j, 0]
    if typ == TOP:
        phi = drive(P, t)[0]
        return GF[j, 0] - height(P, E[13], s[0], s[1], s[2], phi)
    return GF[j, 0] - math.hypot(s[0] - GF[j, 1], s[1] - GF[j, 2])


@kernel
def _fixed_points(E, GI):
    """(ng, 3): each vertex or peg gap guard's fixed point and radius (x, y, r; m; r = 0 for
    a vertex), nan for the other guards: the body's distance to it needs no other array."""
    GP = np.full((GI.shape[0], 3), math.nan)
    V, PC = E[0], E[7]
    for j in range(GI.shape[0]):
        if GI[j, 0] != GAP:
            continue
        if GI[j, 1] == VERTEX:
            GP[j, 0], GP[j, 1], GP[j, 2] = V[GI[j, 2], GI[j, 3], 0], V[GI[j, 2], GI[j, 3], 1], 0.0
        elif GI[j, 1] == PEG:
            GP[j, 0], GP[j, 1], GP[j, 2] = PC[GI[j, 2], 0], PC[GI[j, 2], 1], PC[GI[j, 2], 2]
    return GP


@inlined_kernel
def _point_gap(GP, GF, SP, j, s, sn, cs):
    """A vertex or peg gap guard's value at the state s, sin and cos of theta given: the
    body's distance to the fixed point GP[j] (the same arithmetic as guard_value).

    Inlined and array-light: a call that passes the environment's arrays (a compiled call
    reference-counts each one; E alone holds 14) costs several times the distance itself.  So
    the guard loops test ``GP[j, 0] == GP[j, 0]`` (a point) themselves and call
    :func:`_guard` only for the others (a corner's wall, at most eight)."""
    d = body_distance_sc(GP[j, 0], GP[j, 1], s[0], s[1], sn, cs, SP[A0], SP[A1], SP[HALF_W])[0]
    return (d - GP[j, 2]) + GF[j, 0]


@inlined_kernel
def _point_speed(P, SP, xd, yd, thd):
    """A bound (m/s) on the speed of every point that can touch, at the hinge's velocity
    (xd, yd) and theta_dot: the body's points |v_H| + |theta_dot| size, and where the
    pendulum collides (SP[PENDULUM]) the rod's and the bob's rim, within l_p + bob_radius
    of the hinge, |v_H| + (|theta_dot| + |A omega|) (l_p + bob_radius) (|phi_dot| <= |A
    omega| plus the blend's, kin.drive_jerk)."""
    v_h = math.hypot(xd, yd)
    v = v_h + abs(thd) * SP[SIZE]
    if SP[PENDULUM] != 0.0:
        v = max(v, v_h + (abs(thd) + drive_jerk(P)[0]) * (P[LP] + SP[BOB_R]))
    return v


@kernel
def _step_travel(P, E, K, h):
    """A bound (m) on how far any point that can touch moves over a step of size h: twice
    h times the largest :func:`_point_speed` over the step's stages (which span it; the
    factor 2 covers the speed between them)."""
    SP = E[13]
    vmax = 0.0
    for s in range(rk.N_STAGES + 1):
        vmax = max(vmax, _point_speed(P, SP, K[s, 0], K[s, 1], K[s, 2]))
    return 2.0 * abs(h) * vmax


@kernel
def _step_guards(P, E, PI, PA, states, mu, GI, GF, GP, t, s, z, travel, g_old, g_new):
    """Every guard's value at the step's end (t, s) into g_new, except a gap guard whose
    value g_old at the step's start exceeds ``travel``: a gap guard is 1-Lipschitz in the
    points that can touch (the body's; the rod's and the bob's where the pendulum
    collides), so it stays above g_old - travel > 0 over the step and cannot change
    sign; that bound stands in for its value (only its sign is tested).  Far features (most
    vertices of a long wall, most pegs) then cost nothing per step."""
    phi, phid, phidd = drive(P, t)
    q = np.empty(4)
    qd = np.empty(4)
    q[0], q[1], q[2], q[3] = s[0], s[1], s[2], phi
    qd[0], qd[1], qd[2], qd[3] = s[3], s[4], s[5], phid
    if PI.shape[0] > 0:
        mode_dynamics(P, E, q, qd, phidd, PI, PA, states, mu, z)
    sn, cs = math.sin(s[2]), math.cos(s[2])
    SP = E[13]
    for j in range(GI.shape[0]):
        if GI[j, 0] != GAP:
            g_new[j] = _guard(P, E, PI, PA, states, mu, GI, GF, j, t, s, z, True)
        elif g_old[j] > travel:
            g_new[j] = g_old[j] - travel
        elif GP[j, 0] == GP[j, 0]:
            g_new[j] = _point_gap(GP, GF, SP, j, s, sn, cs)
        else:
            g_new[j] = _guard(P, E, PI, PA, states, mu, GI, GF, j, t, s, z, True)


@kernel
def _dense(TO, TE, YO, HS, FD, nst, t, last_only, out):
    """The segment's dense output at t (scipy's OdeSolution: the step whose end is the
    first at or after t; ``last_only``: the last step's interpolant)."""
    if last_only:
        i = nst - 1
    else:
        # searchsorted(ts, t, side="left") - 1 over ts = (TO[0], ..., TO[nst-1], TE)
        lo, hi = 0, nst + 1
        while lo < hi:
            mid = (lo + hi) // 2
            v = TO[mid] if mid < nst else TE
            if v < t:
                lo = mid + 1
            else:
                hi = mid
        i = min(max(lo - 1, 0), nst - 1)
    rk.dense_eval(FD[i], YO[i], (t - TO[i]) / HS[i], out)


@kernel
def _g_dense(P, E, PI, PA, states, mu, GI, GF, j, t, TO, TE, YO, HS, FD, nst, last_only, yw, z):
    _dense(TO, TE, YO, HS, FD, nst, t, last_only, yw)
    return _guard(P, E, PI, PA, states, mu, GI, GF, j, t, yw, z, False)


@kernel
def _brentq(P, E, PI, PA, states, mu, GI, GF, j, TO, TE, YO, HS, FD, nst, last_only, yw, z, xa, xb,
            xtol, rtol):
    """scipy's brentq (its C code, 100 iterations) on guard j along the dense output."""
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _g_dense(P, E, PI, PA, states, mu, GI, GF, j, xpre, TO, TE, YO, HS, FD, nst, last_only, yw, z)
    fcur = _g_dense(P, E, PI, PA, states, mu, GI, GF, j, xcur, TO, TE, YO, HS, FD, nst, last_only, yw, z)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if (fpre < 0.0) == (fcur < 0.0):
        return math.nan
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = _g_dense(P, E, PI, PA, states, mu, GI, GF, j, xcur, TO, TE, YO, HS, FD, nst, last_only, yw, z)
    return xcur


@kernel
def _first_step(P, E, PI, PA, states, mu, t, y, f, t_stop, z):
    """scipy's select_initial_step (order 7, with max_step)."""
    rtol, atol = P[RTOL], P[ATOL]
    interval = t_stop - t
    y1 = np.empty(y.shape[0])
    f1 = np.empty(y.shape[0])
    h0, d1 = rk.first_trial(y, f, rtol, atol, interval, y1)
    rhs(P, E, t + h0, y1, PI, PA, states, mu, f1, z)
    return rk.first_size(y, f, f1, h0, d1, rtol, atol, interval, P[MAX_STEP], y1)


@kernel
def _stages(P, E, PI, PA, states, mu, t, h, y, K, yw, first, last, z):
    for s in range(first, last):
        rk.stage_input(y, K, s, h, yw)
        rhs(P, E, t + rk.C[s] * h, yw, PI, PA, states, mu, K[s], z)


@kernel
def run_segment(P, E, t0, s0, t_stop, PI, PA, states, mu, GI, GF, spacing):
    """Integrate the mode from (t0, s0) to its first guard zero or t_stop.

    Returns (outcome, t, guard index or -1, state there, nfev, and the steps' dense output
    (starts, end, start states, sizes, coefficients) for the samples)."""
    rtol, atol = P[RTOL], P[ATOL]
    max_step = P[MAX_STEP]
    n = 8
    ng = GI.shape[0]
    nz = 5 + 2 * PI.shape[0]
    z = np.zeros(nz)
    y = s0.copy()
    K = np.zeros((16, n))
    y_new = np.empty(n)
    yw = np.empty(n)
    f = np.empty(n)
    cap = 64
    TO = np.empty(cap)
    YO = np.empty((cap, n))
    HS = np.empty(cap)
    FD = np.empty((cap, 7, n))
    nst = 0
    g_old = np.empty(ng)
    g_new = np.empty(ng)
    GP = _fixed_points(E, GI)
    t = t0
    rhs(P, E, t, y, PI, PA, states, mu, f, z)
    nfev = 1
    g_old[:] = -math.inf  # below any travel: every guard evaluated at the start
    _step_guards(P, E, PI, PA, states, mu, GI, GF, GP, t, y, z, 0.0, g_old, g_old)
    h_abs = _first_step(P, E, PI, PA, states, mu, t, y, f, t_stop, z)
    nfev += 1
    outcome = STOPPED
    t_ev = t_stop
    j_ev = -1
    s_ev = y.copy()
    while True:
        h_abs, min_step = rk.bound_step(h_abs, t, max_step)
        rejected = False
        while True:
            if h_abs < min_step:
                return FAILED, t, -1, y, nfev, TO[:nst], t, YO[:nst], HS[:nst], FD[:nst]
            t_new = t + h_abs
            if t_new > t_stop:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                K[0, i] = f[i]
            _stages(P, E, PI, PA, states, mu, t, h, y, K, yw, 1, rk.N_STAGES, z)
            rk.solution(y, K, h, y_new)
            rhs(P, E, t + h, y_new, PI, PA, states, mu, K[rk.N_STAGES], z)
            nfev += rk.N_STAGES
            err = rk.error_norm(K, h, y, y_new, rtol, atol)
            accepted, h_abs = rk.next_step(err, h_abs, rejected)
            if accepted:
                break
            rejected = True
        _stages(P, E, PI, PA, states, mu, t, h, y, K, yw, rk.N_STAGES + 1, 16, z)
        nfev += 3
        if nst == cap:
            cap *= 2
            TO2 = np.empty(cap)
            YO2 = np.empty((cap, n))
            HS2 = np.empty(cap)
            FD2 = np.empty((cap, 7, n))
            TO2[:nst], YO2[:nst], HS2[:nst], FD2[:nst] = TO[:nst], YO[:nst], HS[:nst], FD[:nst]
            TO, YO, HS, FD = TO2, YO2, HS2, FD2
        TO[nst] = t
        HS[nst] = h
        YO[nst] = y
        rk.dense_prepare(K, h, y, y_new, FD[nst])
        nst += 1
        _step_guards(P, E, PI, PA, states, mu, GI, GF, GP, t_new, y_new, z,
                     _step_travel(P, E, K, h), g_old, g_new)
        best = math.inf
        for j in range(ng):
            if g_old[j] >= 0.0 and g_new[j] <= 0.0:
                root = _brentq(P, E, PI, PA, states, mu, GI, GF, j, TO, t_new, YO, HS, FD, nst, True, yw, z,
                               t, t_new, 4.0 * _EPS, 4.0 * _EPS)
                if root < best:
                    best, j_ev = root, j
        if j_ev >= 0:
            outcome = FIRED
            t_ev = best
            _dense(TO, t_new, YO, HS, FD, nst, t_ev, True, s_ev)
            break
        if t_new >= t_stop:
            t_ev = t_new
            s_ev[:] = y_new
            break
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[rk.N_STAGES, i]
        for j in range(ng):
            g_old[j] = g_new[j]
    TE = t_ev
    if t_ev > t0:
        dip_t, dip_j = _dip_scan(P, E, PI, PA, states, mu, GI, GF, GP, z, TO, TE, YO, HS, FD, nst, t0,
                                 spacing, yw)
        if dip_j >= 0:
            outcome = FIRED
            t_ev, j_ev = dip_t, dip_j
            _dense(TO, TE, YO, HS, FD, nst, t_ev, False, s_ev)
        late_t, late_j = _late_zero(P, E, PI, PA, states, mu, GI, GF, GP, z, TO, TE, YO, HS, FD, nst, t0, s0,
                                    t_ev, s_ev, j_ev, yw)
        if late_j >= 0 and late_t < t_ev:
            outcome = FIRED
            t_ev, j_ev = late_t, late_j
            _dense(TO, TE, YO, HS, FD, nst, t_ev, False, s_ev)
    return outcome, t_ev, j_ev, s_ev, nfev, TO[:nst], TE, YO[:nst], HS[:nst], FD[:nst]


@kernel
def _dip_scan(P, E, PI, PA, states, mu, GI, GF, GP, z, TO, TE, YO, HS, FD, nst, t0, spacing, yw):
    """(time, guard) of the first gap guard that dips below zero inside a step, on the
    reference's grid (spacing s) of the segment's dense output from t0 to TE, refined by
    Brent's method to 1e-14 s (reference._first_dip); (inf, -1): none."""
    n = YO.shape[1]
    nn = max(2, int(math.ceil((TE - t0) / spacing)) + 1)
    step = (TE - t0) / (nn - 1)
    S = np.empty((nn, n))
    ts = np.empty(nn)
    SN = np.empty(nn)
    CS = np.empty(nn)
    for k in range(nn):
        ts[k] = k * step + t0
    ts[nn - 1] = TE
    for k in range(nn):
        _dense(TO, TE, YO, HS, FD, nst, ts[k], False, S[k])
        SN[k], CS[k] = math.sin(S[k, 2]), math.cos(S[k, 2])
    SP = E[13]
    # a gap guard is 1-Lipschitz in the touching point's position, and no point that can
    # touch moves faster than _point_speed: after a value v > 0 the grid points within
    # v / (speed step) cannot be below zero and are not evaluated
    vmax = 0.0
    for k in range(nn):
        vmax = max(vmax, _point_speed(P, SP, S[k, 3], S[k, 4], S[k, 5]))
    reach = 1.0 / (2.0 * vmax * step + 1e-300)
    dip_t, dip_j = math.inf, -1
    for j in range(GI.shape[0]):
        if GI[j, 0] != GAP:
            continue
        point = GP[j, 0] == GP[j, 0]
        # the first grid point below zero: jumps while the guard is far, and after a jump
        # that lands below zero, back to the point after the last one evaluated, step by step
        k, k_prev, prev, back = 0, 0, 0.0, False
        while True:
            if point:
                v = _point_gap(GP, GF, SP, j, S[k], SN[k], CS[k])
            else:
                v = _guard(P, E, PI, PA, states, mu, GI, GF, j, ts[k], S[k], z, True)
            if k == 0:
                prev = v
                k = 1 if v < 0.0 else min(nn - 1, 1 + int(min(v * reach, float(nn))))
                continue
            if v < 0.0:
                if not back and k > k_prev + 1:
                    back, k = True, k_prev + 1
                    continue
                if prev >= 0.0 and ts[k] < TE:
                    root = _brentq(P, E, PI, PA, states, mu, GI, GF, j, TO, TE, YO, HS, FD, nst, False, yw,
                                   z, ts[k - 1], ts[k], 1e-14, 4.0 * _EPS)
                    if root < dip_t:
                        dip_t, dip_j = root, j
                break
            prev, k_prev = v, k
            if back:
                k += 1
                continue
            if k == nn - 1:
                break
            k = min(nn - 1, k + max(1, int(min(v * reach, float(nn)))))
    return dip_t, dip_j


@kernel
def _late_zero(P, E, PI, PA, states, mu, GI, GF, GP, z, TO, TE, YO, HS, FD, nst, t0, s0, t_ev, s_ev, j_ev,
               yw):
    """(time, guard) of a gap guard below zero where the segment ends (t_ev, s_ev), though
    not where it began: it crossed zero unseen (a dip inside a step and between the scan's
    grid points), and its zero is located on the dense output (reference._late_zero)."""
    SP = E[13]
    late_t, late_j = math.inf, -1
    sn_ev, cs_ev = math.sin(s_ev[2]), math.cos(s_ev[2])
    sn0, cs0 = math.sin(s0[2]), math.cos(s0[2])
    for j in range(GI.shape[0]):
        if GI[j, 0] != GAP or j == j_ev:
            continue
        point = GP[j, 0] == GP[j, 0]
        if point:
            v_end = _point_gap(GP, GF, SP, j, s_ev, sn_ev, cs_ev)
        else:
            v_end = _guard(P, E, PI, PA, states, mu, GI, GF, j, t_ev, s_ev, z, True)
        if v_end >= -LATE_DEPTH:
            continue
        if point:
            v_start = _point_gap(GP, GF, SP, j, s0, sn0, cs0)
        else:
            v_start = _guard(P, E, PI, PA, states, mu, GI, GF, j, t0, s0, z, True)
        if v_start < 0.0:
            continue
        root = _brentq(P, E, PI, PA, states, mu, GI, GF, j, TO, TE, YO, HS, FD, nst, False, yw, z, t0, t_ev,
                       1e-14, 4.0 * _EPS)
        if root < late_t:
            late_t, late_j = root, j
    return late_t, late_j


@kernel
def samples(P, E, TO, TE, YO, HS, FD, times, t_ev, s_ev, PI, PA, states, mu, wf_unused, loss, out):
    """Dense samples at ``times`` (the last one t_ev takes s_ev): rows t, q (4), q_dot (4),
    0, forces (4 corners x (x, y)), tau, kinetic, potential, motor_work, friction_work,
    impact_loss (the reference's _record_segment)."""
    nst = TO.shape[0]
    k = PI.shape[0]
    z = np.zeros(5 + 2 * k)
    s = np.empty(8)
    q = np.empty(4)
    qd = np.empty(4)
    M = np.empty((4, 4))
    SP = E[13]
    for r in range(times.shape[0]):
        tt = times[r]
        if tt == t_ev:
            s[:] = s_ev
        else:
            _dense(TO, TE, YO, HS, FD, nst, tt, False, s)
        phi, phid, phidd = drive(P, tt)
        q[0], q[1], q[2], q[3] = s[0], s[1], s[2], phi
        qd[0], qd[1], qd[2], qd[3] = s[3], s[4], s[5], phid
        mode_dynamics(P, E, q, qd, phidd, PI, PA, states, mu, z)
        row = out[r]
        row[:] = 0.0
        row[0] = tt
        row[1:5] = q
        row[5:9] = qd
        for i in range(k):
            if PI[i, 0] >= BOB:
                continue  # the pendulum's force is no corner's (its events keep its impulses)
            _, _, nx, ny, tx, ty = frame(P, E, q[0], q[1], q[2], PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3],
                                         PA[i])
            c = booked_corner(P, E, q[0], q[1], q[2], PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3], PA[i])
            ln, lt = z[5 + 2 * i], z[6 + 2 * i]
            row[10 + 2 * c] += ln * nx + lt * tx
            row[11 + 2 * c] += ln * ny + lt * ty
        row[18] = z[4]
        mass_matrix(P, q[2], phi, M)
        T = 0.0
        for a in range(4):
            acc = 0.0
            for b in range(4):
                acc += M[a, b] * qd[b]
            T += qd[a] * acc
        row[19] = 0.5 * T
        row[20] = _potential(P, SP, q)
        row[21] = s[6]
        row[22] = s[7]
        row[23] = loss


@kernel
def _potential(P, SP, q):
    """Gravitational potential energy (J), zero at the origin, gravity g_eff (sin d, -cos d)."""
    th, psi = q[2], q[2] + q[3]
    mb, mbo, mp = P[MB], P[MBODY], P[MP]
    bx, by = q[0] + P[BCOM] * math.sin(th), q[1] + P[BCOM] * math.cos(th)
    px, py = q[0] + P[LP] * math.sin(psi), q[1] + P[LP] * math.cos(psi)
    if SP[GDIR] != 0.0:
        c, s = SP[GCOS], SP[GSIN]
        return P[G] * (mb * (c * q[1] - s * q[0]) + mbo * (c * by - s * bx) + mp * (c * py - s * px))
    return P[G] * (mb * q[1] + mbo * by + mp * py)
