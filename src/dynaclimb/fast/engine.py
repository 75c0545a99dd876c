"""The compiled event loop of the fast path: flight -> impact -> stance -> lift-off -> ...

It follows :func:`dynaclimb.hybrid.simulate` event for event -- the same guards, the same
'impact' / 'touchdown' (approach faster / slower than zeno_velocity) semantics, the same
leap count (a true impact on the wall opposite the previous impact), the same ends
(requested leaps, t_end, fell, left_channel, chattering, max_events) -- for the states it
models exactly: free flight, one sticking corner, two sticking corners on one wall (the
two-point stance, :mod:`.twopoint`), single-corner impacts from flight, the impact of a
second corner on the stance corner's wall (its complementarity cases enumerated in the
general path's order, :func:`_impulse2`, then the force problem, :func:`_force2` or
:func:`.lcp.decide`), and lift-offs.  Wherever the general path would meet something else
(a wedge between the walls, a Painleve-type state, three contacts), or would decide a
contact state on a sign within its tolerance band (where round-off could tip the choice),
the loop stops with status UNSUPPORTED and a reason code; the caller re-runs the general
path from the start.

Output modes (flags of :func:`run`): the event log (``want_events``), the dense samples
(``want_samples``), and always the O(1) running leap summary ``S`` (per-leap dy, leap time,
theta_trans and flight rise, as :func:`dynaclimb.metrics.leap_table` defines them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .buffers import EVENT_COLS, SAMPLE_COLS, push_event, push_sample
from .flight import ballistic_root, flight_eval, flight_init, next_gap_event
from .impact import free_normal_accel, impact_map
from .kin import com_y, corner_ab, drive, energies, wall_sign
from .layout import (ASCALE, CHATTER_N, CHATTER_WIN, D, FALL, FSCALE, G, HEIGHT, IFSCALE, IVSCALE,
                     PENETRATION, REL_TOL, SAMPLE_DT, ZENO)
from .stance import FALL_G, LIFTOFF, TOP_G, run_stance, stance_eval
from .lcp import _decide
from .lcp import decide as lcp_decide
from .twopoint import (LIFT_FIRST, LIFT_SECOND, pinned_normal_accel, run_twopoint, tp_code,
                       tp_forces, tp_impulse, tp_weights)

__all__ = ["run", "STATUS", "REASONS", "SUMMARY_SIZE"]

OK, FELL, LEFT_CHANNEL, CHATTERING, MAX_EVENTS, UNSUPPORTED, BAD_START = 0, 1, 2, 3, 4, 5, 6
STATUS = ("completed", "fell", "left_channel", "chattering", "max_events", "unsupported", "bad_start")

REASONS = (
    "",
    "more than one corner touches a wall at the start",
    "the start contact has no consistent no-slip state (Painleve-type)",
    "another corner is within touch distance of a wall at an impact (a flat or wedged landing)",
    "a corner reached a wall at (nearly) zero speed (touchdown)",
    "sticking at the impact needs the wall to pull (Painleve-type impact)",
    "a contact sign test is within the general path's tolerance band (ambiguous state)",
    "after the impact neither sticking nor separating is consistent (Painleve-type)",
    "at lift-off separating is inconsistent (the corner would slip: Painleve-type)",
    "a second corner reached the other wall during stance (wedged contact)",
    "a gap guard grazes a wall (the root finder did not converge)",
    "a flight gap guard starts inside a wall",
    "the stance integrator's step size underflowed",
    "a corner reached a wall at nearly zeno_velocity (impact or touchdown: ambiguous)",
    "a two-corner contact leaves a corner separating slower than zeno_velocity",
    "at a two-point lift-off the remaining corner cannot hold the body alone",
    "a two-point lift-off guard grazes zero or starts at it",
    "a two-corner impact or contact has no consistent no-slip state (Painleve-type)",
)

SUMMARY_SIZE = 25
"""S[0]: leaps tabulated; then for dy, leap_time, theta_trans, flight_rise (in that order)
six numbers each: count, mean, M2 (sum of squared deviations), min, max, last."""

_TOUCH = 2e-9   # m: another corner this close to a wall at an impact -> unsupported (the general
                # path's TOUCH_GAP is 1e-9; the two paths' positions agree to ~1e-11 m)


@njit(cache=True)
def _keep(vn_after, zeno):
    """1 when a corner's post-impact normal velocity is robustly <= zeno_velocity (it stays
    closed), 0 when robustly above (it separates), -1 within 1e-3 zeno_velocity of it."""
    band = 1e-3 * zeno + 1e-12
    if vn_after < zeno - band:
        return 1
    if vn_after > zeno + band:
        return 0
    return -1


@njit(cache=True)
def _both(d1, d2):
    """Combine two _decide results: 0 when either fails, -1 when either is ambiguous, else 1."""
    if d1 == 0 or d2 == 0:
        return 0
    if d1 == -1 or d2 == -1:
        return -1
    return 1


@njit(cache=True)
def _corner_pos(P, corner, x, y, th):
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    return x + a * s + b * c, y + a * c - b * s


@njit(cache=True)
def _corner_vn(P, corner, wall, th, xd, thd):
    a, b = corner_ab(P, corner)
    return wall_sign(wall) * (xd + (a * math.cos(th) - b * math.sin(th)) * thd)


@njit(cache=True)
def _impulse2(P, ca, cb, w, th, phi, xd, yd, thd, ftol_i, atol_i):
    """The general path's impact problem on the pairs [ca, cb] (same wall, mu = inf, e = 0):
    the first consistent combination in its order of preference -- 0 both stick, 1 only ca,
    2 only cb, 3 neither -- or -1 when a sign test is within the tolerance band, -2 none."""
    r = tp_impulse(P, ca, cb, w, th, phi, xd, yd, thd)
    d = _both(_decide(r[3], ftol_i), _decide(r[5], ftol_i))
    if d != 0:
        return 0 if d == 1 else -1
    sw = wall_sign(w)
    ra = impact_map(P, ca, w, th, phi, xd, yd, thd)
    d = _both(_decide(sw * ra[3], ftol_i),
              _decide(_corner_vn(P, cb, w, th, xd + ra[0], thd + ra[2]), atol_i))
    if d != 0:
        return 1 if d == 1 else -1
    rb = impact_map(P, cb, w, th, phi, xd, yd, thd)
    d = _both(_decide(sw * rb[3], ftol_i),
              _decide(_corner_vn(P, ca, w, th, xd + rb[0], thd + rb[2]), atol_i))
    if d != 0:
        return 2 if d == 1 else -1
    d = _both(_decide(r[9], atol_i), _decide(r[10], atol_i))
    if d != 0:
        return 3 if d == 1 else -1
    return -2


@njit(cache=True)
def _force2(P, ca, cb, w, x, y, th, t, ftol, atol):
    """The general path's force problem on [ca, cb] with the body at rest: 0 two-point,
    1 stance on ca alone, 2 on cb alone, 3 flight, -1 ambiguous, -2 none consistent."""
    Wt = np.empty((4, 3))
    tp_weights(P, ca, cb, w, th, Wt)
    f = tp_forces(P, ca, cb, w, th, t, Wt)
    d = _both(_decide(f[0], ftol), _decide(f[2], ftol))
    if d != 0:
        return 0 if d == 1 else -1
    for k in range(2):
        cp = ca if k == 0 else cb
        co = cb if k == 0 else ca
        px, py = _corner_pos(P, cp, x, y, th)
        r = stance_eval(P, cp, w, px, py, t, th, 0.0)
        d = _both(_decide(r[6], ftol), _decide(pinned_normal_accel(P, cp, co, w, th, 0.0, r[4]), atol))
        if d != 0:
            return k + 1 if d == 1 else -1
    phi, phid, phidd = drive(P, t)
    d = _both(_decide(free_normal_accel(P, ca, w, th, phi, 0.0, phid, phidd), atol),
              _decide(free_normal_accel(P, cb, w, th, phi, 0.0, phid, phidd), atol))
    if d != 0:
        return 3 if d == 1 else -1
    return -2


@njit(cache=True)
def _accumulate(S, base, v):
    if v != v:
        return
    n = S[base] + 1.0
    d = v - S[base + 1]
    S[base] = n
    S[base + 1] += d / n
    S[base + 2] += d * (v - S[base + 1])
    if n == 1.0 or v < S[base + 3]:
        S[base + 3] = v
    if n == 1.0 or v > S[base + 4]:
        S[base + 4] = v
    S[base + 5] = v


@njit(cache=True)
def _gaps(P, x, th, out):
    s, c = math.sin(th), math.cos(th)
    half = 0.5 * P[D]
    for j in range(4):
        a, b = corner_ab(P, j)
        xc = x + a * s + b * c
        out[2 * j] = xc + half
        out[2 * j + 1] = half - xc


@njit(cache=True)
def _flight_samples(P, F, t0, t1, wm, loss, SM, n):
    dt = P[SAMPLE_DT]
    zero = np.zeros(8)
    k0 = math.floor(t0 / dt) + 1
    k1 = math.ceil(t1 / dt)
    ts = t0
    k = k0 - 1
    while True:
        x, y, th, xd, yd, thd, phi, phid, _ = flight_eval(P, F, ts)
        T, V = energies(P, x, y, th, phi, xd, yd, thd, phid)
        SM, n = push_sample(SM, n, ts, x, y, th, phi, xd, yd, thd, phid, -1.0, zero, 0.0, T, V, wm, loss)
        if ts == t1 and k >= k1:
            break
        k += 1
        ts = k * dt if k < k1 else t1
    return SM, n


@njit(cache=True)
def run(P, start, leaps, t_end, want_events, want_samples, transient, max_events,
        stop_at_left_landing=False):
    """Simulate from ``start`` = (x, y, theta, x_dot, y_dot, theta_dot, t0).

    ``leaps`` < 0 means no leap limit; ``max_events`` caps the event count (the general
    path's tolerances.max_events; inf for streaming).  ``stop_at_left_landing`` ends the
    run right after the first impact on the left wall that sticks (the return map's
    landing; the events up to it are the general path's).  Returns
    (status, reason, aux, t, q, qd, leaps, events, nfev, EV, n_events_kept, SM, n_samples,
    modes (first-appearance order of the segment mode codes, padded with -9), S).
    """
    EV = np.empty((16 if want_events else 1, EVENT_COLS))
    SM = np.empty((256 if want_samples else 1, SAMPLE_COLS))
    n_ev = 0
    n_sm = 0
    S = np.zeros(SUMMARY_SIZE)
    aux = np.zeros(4)
    modes = np.full(41, -9)
    n_modes = 0
    q = np.empty(4)
    qd = np.empty(4)
    qb = np.empty(4)
    qdb = np.empty(4)
    vv = np.empty(4)
    F = np.empty(7)
    off = np.zeros(8)
    closed = np.zeros(8, dtype=np.bool_)
    no_closed = np.zeros(8, dtype=np.bool_)
    gaps = np.empty(8)
    n_window = int(P[CHATTER_N])
    ring = np.empty(n_window)
    n_ring = 0
    ftol = REL_TOL * P[FSCALE]
    atol = REL_TOL * P[ASCALE]
    ftol_i = REL_TOL * P[IFSCALE]
    atol_i = REL_TOL * P[IVSCALE]
    g = P[G]

    x, y, th, xd, yd, thd, t = start[0], start[1], start[2], start[3], start[4], start[5], start[6]
    phi, phid, phidd = drive(P, t)
    ycom0 = com_y(P, y, th, phi)
    y_thr = ycom0 - P[FALL]
    status, reason = OK, 0
    n_leaps = 0
    n_events = 0
    nfev = 0
    last_wall = -1
    w_motor = 0.0
    loss = 0.0
    stance = False
    sc, sw_ = -1, -1
    tp = False           # two-point: corners tc1, tc2 pinned on wall tw, the body fixed
    tc1, tc2, tw = -1, -1, -1
    true_impact = False
    after = -1
    ix = iy = i_tau = i_loss = 0.0
    px = py = 0.0
    # leap-table state
    lt_last_wall = -1
    lt_have_prev = False
    lt_prev_t = 0.0
    lt_prev_y = 0.0
    lift_ok = False
    lift_th = 0.0
    lift_y = 0.0
    n_rows = 0

    _gaps(P, x, th, gaps)
    worst = 0
    for k in range(8):
        if gaps[k] < gaps[worst]:
            worst = k
    if gaps[worst] < -P[PENETRATION]:
        aux[0], aux[1], aux[2] = worst // 2, worst % 2, gaps[worst]
        return (BAD_START, 0, aux, t, q, qd, 0, 0, 0, EV, 0, SM, 0, modes, S)
    n_touch = 0
    k0 = -1
    for k in range(8):
        if abs(gaps[k]) <= P[PENETRATION]:
            n_touch += 1
            k0 = k
    if n_touch > 1:
        status, reason = UNSUPPORTED, 1
    elif n_touch == 1:
        c0, w0 = k0 // 2, k0 % 2
        r = impact_map(P, c0, w0, th, phi, xd, yd, thd)
        dec = _decide(wall_sign(w0) * r[3], ftol_i)
        if dec == 1:
            xd += r[0]
            yd += r[1]
            thd += r[2]
            a, b = corner_ab(P, c0)
            s, c = math.sin(th), math.cos(th)
            px0, py0 = x + a * s + b * c, y + a * c - b * s
            ln = stance_eval(P, c0, w0, px0, py0, t, th, thd)[6]
            dec2 = _decide(ln, ftol)
            if dec2 == 1:
                stance, sc, sw_, px, py = True, c0, w0, px0, py0
                last_wall = w0
            elif dec2 == 0:
                dec3 = _decide(free_normal_accel(P, c0, w0, th, phi, thd, phid, phidd), atol)
                if dec3 != 1:
                    status, reason = UNSUPPORTED, (2 if dec3 == 0 else 6)
            else:
                status, reason = UNSUPPORTED, 6
        elif dec == 0:
            dec3 = _decide(r[7], atol_i)
            if dec3 != 1:
                status, reason = UNSUPPORTED, (2 if dec3 == 0 else 6)
        else:
            status, reason = UNSUPPORTED, 6
    for k in range(8):
        if abs(gaps[k]) <= 1e-9:
            off[k] = max(0.0, -gaps[k]) + 1e-12

    while status == OK and t < t_end:
        if tp:
            code = tp_code(tc1, tc2, tw)
        elif stance:
            code = 2 * sc + sw_
        else:
            code = -1
        seen = False
        for i in range(n_modes):
            if modes[i] == code:
                seen = True
        if not seen:
            modes[n_modes] = code
            n_modes += 1
        t_seg = t
        ev = -1          # guard index that ended the segment, -1: t_end
        if tp:
            tcode, t_ev, kg, wseg, SM, n_sm = run_twopoint(
                P, tc1, tc2, tw, x, y, th, t, t_end, y_thr, want_samples, SM, n_sm, w_motor, loss,
                float(code))
            if tcode < 0:
                status, reason = UNSUPPORTED, (16 if tcode == -1 else 6)
                break
            w_motor += wseg
            ev = kg if tcode == 1 else -1
            phi, phid, phidd = drive(P, t_ev)
            xd = yd = thd = 0.0
        elif not stance:
            flight_init(P, t, x, y, th, xd, yd, thd, F)
            tf = t + ballistic_root(F[2], F[4], g, y_thr, False)
            tt = t + ballistic_root(F[2], F[4], g, P[HEIGHT], True) if P[HEIGHT] < math.inf else math.inf
            t_lim = min(t_end, tf, tt)
            fcode, t_ev, kg = next_gap_event(P, F, t, t_lim, off, no_closed)
            if fcode == -1:
                status, reason = UNSUPPORTED, (10 if t_ev > t else 11)
                break
            if fcode == 1:
                ev = kg
            else:
                t_ev = t_lim
                if t_lim == tf and tf < t_end:
                    ev = FALL_G
                elif t_lim == tt and tt < t_end:
                    ev = TOP_G
            if want_samples:
                SM, n_sm = _flight_samples(P, F, t_seg, t_ev, w_motor, loss, SM, n_sm)
            x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, t_ev)
        else:
            for k in range(8):
                closed[k] = k == 2 * sc + sw_
            scode, t_ev, kg, th, thd, wseg, nf, SM, n_sm = run_stance(
                P, sc, sw_, px, py, t, th, thd, t_end, off, closed, y_thr, want_samples, SM, n_sm,
                w_motor, loss, float(code))
            nfev += nf
            if scode == -1:
                status, reason = UNSUPPORTED, 12
                break
            w_motor += wseg
            ev = kg if scode == 1 else -1
            r = stance_eval(P, sc, sw_, px, py, t_ev, th, thd)
            x, y, xd, yd, phi, phid = r[0], r[1], r[2], r[3], r[8], r[9]
            phidd = drive(P, t_ev)[2]
        t = t_ev
        for k in range(8):
            off[k] = 0.0
        # a missed event: a corner outside the channel
        _gaps(P, x, th, gaps)
        for k in range(8):
            is_closed = ((stance and k == 2 * sc + sw_)
                         or (tp and (k == 2 * tc1 + tw or k == 2 * tc2 + tw)))
            if not is_closed and gaps[k] < -P[PENETRATION]:
                status, reason = LEFT_CHANNEL, 1
                aux[0], aux[1], aux[2] = k // 2, k % 2, gaps[k]
        if status != OK:
            break
        if ev == -1:
            break
        if ev == FALL_G:
            status = FELL
            break
        if ev == TOP_G:
            status, reason = LEFT_CHANNEL, 2
            break
        q[0], q[1], q[2], q[3] = x, y, th, phi
        qd[0], qd[1], qd[2], qd[3] = xd, yd, thd, phid
        if ev < 8:
            c, w = ev // 2, ev % 2
            for i in range(4):
                qb[i] = q[i]
                qdb[i] = qd[i]
            sw = wall_sign(w)
            if stance:
                # a second corner reaches a wall while the body turns about the stance corner
                if w != sw_:
                    status, reason = UNSUPPORTED, 9
                    break
                ka = 2 * sc + sw_
                for k in range(8):
                    if k != ev and k != ka and gaps[k] <= _TOUCH:
                        status, reason = UNSUPPORTED, 3
                if status != OK:
                    break
                ca = sc
                vn = _corner_vn(P, c, w, th, xd, thd)
                if abs(vn + P[ZENO]) <= 1e-3 * P[ZENO]:
                    status, reason = UNSUPPORTED, 13
                    break
                true_impact = vn < -P[ZENO]
                combo = _impulse2(P, ca, c, w, th, phi, xd, yd, thd, ftol_i, atol_i)
                if combo < 0:
                    status, reason = UNSUPPORTED, (6 if combo == -1 else 17)
                    break
                ix = iy = i_tau = i_loss = 0.0
                if combo == 0:
                    ri = tp_impulse(P, ca, c, w, th, phi, xd, yd, thd)
                    xd, yd, thd = 0.0, 0.0, 0.0
                    ix, iy, i_tau, i_loss = sw * ri[5], ri[6], ri[7], ri[8]
                elif combo == 1 or combo == 2:
                    cs = ca if combo == 1 else c
                    r = impact_map(P, cs, w, th, phi, xd, yd, thd)
                    xd += r[0]
                    yd += r[1]
                    thd += r[2]
                    if combo == 2:
                        ix, iy = r[3], r[4]
                    i_tau, i_loss = r[5], r[6]
                w_motor += i_tau * phid
                loss += i_loss
                # corners that rebound faster than zeno_velocity separate, the rest stay closed
                keep_a = _keep(_corner_vn(P, ca, w, th, xd, thd), P[ZENO])
                keep_b = _keep(_corner_vn(P, c, w, th, xd, thd), P[ZENO])
                if keep_a == -1 or keep_b == -1:
                    status, reason = UNSUPPORTED, 6
                    break
                if keep_a == 1 and keep_b == 1:
                    if combo == 0:
                        fc = _force2(P, ca, c, w, x, y, th, t, ftol, atol)
                    else:
                        # the body still moves (a corner separating slower than zeno_velocity):
                        # the general path's slightly inconsistent two-contact force problem
                        a_, b_ = corner_ab(P, ca)
                        vt_a = yd + (-a_ * math.sin(th) - b_ * math.cos(th)) * thd
                        a_, b_ = corner_ab(P, c)
                        vt_b = yd + (-a_ * math.sin(th) - b_ * math.cos(th)) * thd
                        if max(abs(vt_a), abs(vt_b)) > 5e-9:
                            status, reason = UNSUPPORTED, 14
                            break
                        vv[0], vv[1], vv[2], vv[3] = xd, yd, thd, phid
                        fc = lcp_decide(P, ca, c, w, th, phi, vv, phidd, False)[0]
                    if fc < 0:
                        status, reason = UNSUPPORTED, (6 if fc == -1 else 17)
                        break
                    # enter the mode: the impulse that makes the velocities consistent with it
                    rest_tau = rest_loss = 0.0
                    if fc == 0:
                        ri = tp_impulse(P, ca, c, w, th, phi, xd, yd, thd)
                        xd, yd, thd = 0.0, 0.0, 0.0
                        rest_tau, rest_loss = ri[7], ri[8]
                        tp, stance = True, False
                        tc1, tc2, tw = ca, c, w
                        after = tp_code(ca, c, w)
                    elif fc == 1 or fc == 2:
                        cs = ca if fc == 1 else c
                        co = c if fc == 1 else ca
                        r = impact_map(P, cs, w, th, phi, xd, yd, thd)
                        xd += r[0]
                        yd += r[1]
                        thd += r[2]
                        rest_tau, rest_loss = r[5], r[6]
                        stance, sc, sw_ = True, cs, w
                        px, py = _corner_pos(P, cs, x, y, th)
                        after = 2 * cs + w
                        # the corner that touched but stays open gets a release margin
                        off[2 * co + w] = max(0.0, -gaps[2 * co + w]) + 1e-12
                    else:
                        stance = False
                        after = -1
                        off[ev] = max(0.0, -gaps[ev]) + 1e-12
                        off[ka] = max(0.0, -gaps[ka]) + 1e-12
                    i_tau += rest_tau
                    i_loss += rest_loss
                    w_motor += rest_tau * phid
                    loss += rest_loss
                elif keep_b == 1:
                    # only the struck corner stays: the body turns about it, the old corner leaves
                    off[ka] = max(0.0, -gaps[ka]) + 1e-12
                    px0, py0 = _corner_pos(P, c, x, y, th)
                    ln = stance_eval(P, c, w, px0, py0, t, th, thd)[6]
                    dec2 = _decide(ln, ftol)
                    if dec2 == 1:
                        stance, sc, sw_, px, py = True, c, w, px0, py0
                        after = 2 * c + w
                    elif dec2 == 0:
                        dec3 = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
                        if dec3 != 1:
                            status, reason = UNSUPPORTED, (7 if dec3 == 0 else 6)
                            break
                        stance = False
                        after = -1
                        off[ev] = max(0.0, -gaps[ev]) + 1e-12
                    else:
                        status, reason = UNSUPPORTED, 6
                        break
                else:
                    status, reason = UNSUPPORTED, 14
                    break
            else:
                for k in range(8):
                    if k != ev and gaps[k] <= _TOUCH:
                        status, reason = UNSUPPORTED, 3
                if status != OK:
                    break
                r = impact_map(P, c, w, th, phi, xd, yd, thd)
                if r[7] >= -2.0 * P[ZENO]:
                    status, reason = UNSUPPORTED, 4
                    break
                true_impact = True
                dec = _decide(sw * r[3], ftol_i)
                if dec != 1:
                    status, reason = UNSUPPORTED, (5 if dec == 0 else 6)
                    break
                xd += r[0]
                yd += r[1]
                thd += r[2]
                ix, iy, i_tau, i_loss = r[3], r[4], r[5], r[6]
                w_motor += i_tau * phid
                loss += i_loss
                px0, py0 = _corner_pos(P, c, x, y, th)
                ln = stance_eval(P, c, w, px0, py0, t, th, thd)[6]
                dec2 = _decide(ln, ftol)
                if dec2 == 1:
                    stance, sc, sw_, px, py = True, c, w, px0, py0
                    after = 2 * c + w
                elif dec2 == 0:
                    dec3 = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
                    if dec3 != 1:
                        status, reason = UNSUPPORTED, (7 if dec3 == 0 else 6)
                        break
                    stance = False
                    after = -1
                    # as the general path: the corner left open at once gets a release margin
                    off[ev] = max(0.0, -gaps[ev]) + 1e-12
                else:
                    status, reason = UNSUPPORTED, 6
                    break
            qd[0], qd[1], qd[2] = xd, yd, thd
            if want_events:
                EV, n_ev = push_event(EV, n_ev, t, 0.0 if true_impact else 1.0, c, w, qb, qdb, q, qd,
                                      ix, iy, i_tau, i_loss, after)
            n_events += 1
            if true_impact:
                if last_wall >= 0 and w != last_wall:
                    n_leaps += 1
                last_wall = w
                if stop_at_left_landing and w == 0 and 0 <= after < 8:
                    break
            ring[n_ring % n_window] = t
            n_ring += 1
            if true_impact:
                # the leap table (metrics.leap_table): leaps start and end at impacts
                ycom = com_y(P, y, th, phi)
                if lt_last_wall < 0 or w != lt_last_wall:
                    if lt_have_prev:
                        n_rows += 1
                        S[0] = n_rows
                        if n_rows > transient:
                            _accumulate(S, 1, ycom - lt_prev_y)
                            _accumulate(S, 7, t - lt_prev_t)
                            _accumulate(S, 13, lift_th if lift_ok else math.nan)
                            _accumulate(S, 19, (ycom - lift_y) if lift_ok else math.nan)
                    lt_have_prev = True
                    lt_prev_t = t
                    lt_prev_y = ycom
                    lift_ok = False
                lt_last_wall = w
            if after == -1:
                lift_ok = True
                lift_th = (1.0 if w == 1 else -1.0) * th
                lift_y = com_y(P, y, th, phi)
        elif ev == LIFTOFF:
            c, w = sc, sw_
            dec = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
            if dec != 1:
                status, reason = UNSUPPORTED, (8 if dec == 0 else 6)
                break
            if want_events:
                EV, n_ev = push_event(EV, n_ev, t, 2.0, c, w, q, qd, q, qd, 0.0, 0.0, 0.0, 0.0, -1.0)
            n_events += 1
            ring[n_ring % n_window] = t
            n_ring += 1
            k = 2 * c + w
            off[k] = max(0.0, -gaps[k]) + 1e-12
            stance = False
            lift_ok = True
            lift_th = (1.0 if w == 1 else -1.0) * th
            lift_y = com_y(P, y, th, phi)
        elif ev == LIFT_FIRST or ev == LIFT_SECOND:
            # one corner of the two-point contact lifts off: stance on the other one
            c = tc1 if ev == LIFT_FIRST else tc2
            co = tc2 if ev == LIFT_FIRST else tc1
            w = tw
            pxo, pyo = _corner_pos(P, co, x, y, th)
            r = stance_eval(P, co, w, pxo, pyo, t, th, 0.0)
            d = _both(_decide(r[6], ftol), _decide(pinned_normal_accel(P, co, c, w, th, 0.0, r[4]), atol))
            if d != 1:
                status, reason = UNSUPPORTED, (15 if d == 0 else 6)
                break
            if want_events:
                EV, n_ev = push_event(EV, n_ev, t, 2.0, c, w, q, qd, q, qd, 0.0, 0.0, 0.0, 0.0,
                                      float(2 * co + w))
            n_events += 1
            ring[n_ring % n_window] = t
            n_ring += 1
            k = 2 * c + w
            off[k] = max(0.0, -gaps[k]) + 1e-12
            tp = False
            stance, sc, sw_, px, py = True, co, w, pxo, pyo
        # chattering: many events in a vanishing time
        if n_ring >= n_window:
            span = ring[(n_ring - 1) % n_window] - ring[(n_ring - n_window) % n_window]
            if span < P[CHATTER_WIN]:
                status = CHATTERING
                aux[0] = span
                break
        if n_events >= max_events:
            status = MAX_EVENTS
            break
        if leaps >= 0 and n_leaps >= leaps:
            break
    q[0], q[1], q[2], q[3] = x, y, th, phi
    qd[0], qd[1], qd[2], qd[3] = xd, yd, thd, phid
    aux[3] = n_window
    return (status, reason, aux, t, q, qd, n_leaps, n_events, nfev, EV, n_ev, SM, n_sm, modes, S)
