"""The compiled event loop of the compiled engine: flight -> impact -> stance -> lift-off -> ...

It follows :func:`dynaclimb.simulation.reference.simulate` event for event -- the same guards, the same
'impact' / 'touchdown' (approach faster / slower than zeno_velocity) semantics, the same
leap count (a true impact on the wall opposite the previous impact), the same ends
(requested leaps, t_end, fell, left_channel, chattering, max_events) -- for the states it
models exactly: free flight, one sticking corner, two sticking corners on one wall (the
two-point stance, :mod:`.twopoint`), single-corner impacts from flight, the impact of a
second corner on the stance corner's wall (its complementarity cases enumerated in the
reference's order, :func:`_impulse2`, then the force problem, :func:`_force2` or
:func:`.lcp.decide`), and lift-offs.  Wherever the reference would meet something else
(a wedge between the walls, a Painleve-type state, three contacts), or would decide a
contact state on a sign within its tolerance band (where round-off could tip the choice),
the loop stops with status UNSUPPORTED and a reason code; the caller re-runs the general
path from the start.

Output modes (flags of :func:`run`): the event log (``want_events``), the dense samples
(``want_samples``), and always the O(1) running leap summary ``S`` (per-leap dy, leap time,
theta_trans and flight rise, as :func:`dynaclimb.analysis.metrics.leap_table` defines them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dynaclimb.simulation.compiled.buffers import EVENT_COLS, SAMPLE_COLS, push_event, push_sample
from dynaclimb.simulation.compiled.flight import (FLIGHT_SIZE, ballistic_root, flight_energy, flight_eval, flight_init,
                                                  flight_tau, next_gap_event)
from dynaclimb.simulation.compiled.impact import free_normal_accel, impact_map
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive, energies, wall_sign
from dynaclimb.simulation.compiled.layout import (ASCALE, CHATTER_N, CHATTER_WIN, D, FALL, FSCALE, G,
                                                   HEIGHT, IBODY, IFSCALE, IVSCALE, MBODY,
                     PENETRATION, REL_TOL, SAMPLE_DT, ZENO)
from dynaclimb.simulation.compiled.slide import SLIP_TOL, slide_eval, slip_impulse
from dynaclimb.simulation.compiled.stance import FALL_G, LIFTOFF, SLIP_STOP, TOP_G, run_stance, stance_eval
from dynaclimb.simulation.compiled.lcp import _decide
from dynaclimb.simulation.compiled.lcp import decide as lcp_decide
from dynaclimb.simulation.compiled.twopoint import (LIFT_FIRST, LIFT_SECOND, pinned_normal_accel,
                                                     run_twopoint, tp_code,
                       tp_forces, tp_impulse, tp_weights)

__all__ = ["run", "STATUS", "REASONS", "SUMMARY_SIZE", "slide_code"]

OK, FELL, LEFT_CHANNEL, CHATTERING, MAX_EVENTS, UNSUPPORTED, BAD_START = 0, 1, 2, 3, 4, 5, 6
STATUS = ("completed", "fell", "left_channel", "chattering", "max_events", "unsupported", "bad_start")

REASONS = (
    "",
    "more than one corner touches a wall at the start",
    "the start contact has no consistent no-slip state (Painleve-type)",
    "another corner is within touch distance of a wall at an impact (a flat or wedged landing)",
    "a corner reached a wall at (nearly) zero speed (touchdown)",
    "sticking at the impact needs the wall to pull (Painleve-type impact)",
    "a contact sign test is within the reference's tolerance band (ambiguous state)",
    "after the impact neither sticking nor separating is consistent (Painleve-type)",
    "at lift-off separating is inconsistent and no slide is (Painleve-type)",
    "a second corner reached the other wall during stance (wedged contact)",
    "a gap guard grazes a wall (the root finder did not converge)",
    "a flight gap guard starts inside a wall",
    "the stance integrator's step size underflowed",
    "a corner reached a wall at nearly zeno_velocity (impact or touchdown: ambiguous)",
    "a two-corner contact leaves a corner separating slower than zeno_velocity",
    "at a two-point lift-off the remaining corner cannot hold the body alone",
    "a two-point lift-off guard grazes zero or starts at it",
    "a two-corner impact or contact has no consistent no-slip state (Painleve-type)",
    "a sliding corner's slip stops and neither sticking nor separating is consistent",
    "at a sliding corner's lift-off separating is inconsistent",
    "a corner slides at nearly the reference's 'not sliding' speed (ambiguous)",
    "no sliding state is consistent at the large-mu limit (Painleve-type)",
)

SUMMARY_SIZE = 25
"""S[0]: leaps tabulated; then for dy, leap_time, theta_trans, flight_rise (in that order)
six numbers each: count, mean, M2 (sum of squared deviations), min, max, last."""

_SLIP_STOP_EV = 13  # the slip-stop guard in the loop (stance's 11 is the two-point's LIFT_FIRST)
# m: at an impact another corner this close to a wall (<= LO) takes part in the impact, as
# in the reference (modes.TOUCH_GAP = 1e-9); between LO and HI the two paths' positions
# (which agree to ~1e-11 m) could decide differently, and the compiled engine stops
_TOUCH_LO, _TOUCH_HI = 0.9e-9, 1.1e-9


@njit(cache=True)
def slide_code(corner, wall, sigma):
    """Mode code of a corner sliding on a wall: 40 + 4 corner + 2 wall + (1 when sliding down)."""
    return 40 + 4 * corner + 2 * wall + (1 if sigma < 0 else 0)


@njit(cache=True)
def _slip_speed(vt):
    """1 when the corner robustly slides (|v_t| above the reference's slip_tol), 0 when
    robustly not, -1 within 1e-3 slip_tol of it."""
    band = 1e-3 * SLIP_TOL
    if abs(vt) > SLIP_TOL + band:
        return 1
    if abs(vt) < SLIP_TOL - band:
        return 0
    return -1


@njit(cache=True)
def _slide_choice(P, c, w, px, t, th, thd, phi, xd, yd, tol_f, tol_a, impact):
    """The reference's large-mu choice for corner c of wall w, up before down as it
    enumerates: (1, sigma) for the first consistent slide, (0, 0) when neither direction is
    consistent, (-1, 0) when a sign test is within its band.

    ``impact``: the corner strikes the wall and its no-slip impulse would pull; a sliding
    impulse is consistent when its normal part is >= 0 and the corner leaves sliding its
    way (tolerances of the impulse level).  Otherwise the corner is at rest on the wall and
    neither sticking nor separating is consistent; a slide is when its normal force is >= 0
    and the corner accelerates its way (force level)."""
    for k in range(2):
        sig = 1.0 if k == 0 else -1.0
        if impact:
            r = slip_impulse(P, c, w, sig, th, phi, xd, yd, thd)
            d = _both(_decide(r[3], tol_f), _decide(sig * r[7], tol_a))
        else:
            r = slide_eval(P, c, w, sig, px, t, th, thd, 0.0)
            d = _both(_decide(r[7], tol_f), _decide(sig * r[5], tol_a))
        if d == -1:
            return -1, 0.0
        if d == 1:
            return 1, sig
    return 0, 0.0


@njit(cache=True)
def _alone(P, c, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, ftol, atol):
    """The reference's force problem for corner c, at rest on wall w after an impact
    with no other corner closed: stick if that is consistent, else separate, else (a
    Painleve state) the large-mu slide and the projection onto it.

    Returns (code, sigma, px, py, dx_dot, dy_dot, dtheta_dot, I_tau, loss, v_t): code 0 a
    stance on c (sigma 0 sticking, +1 / -1 sliding, with the projection's velocity jump,
    impulsive torque and loss), 1 flight, > 1 the reason the compiled engine stops."""
    px, py = _corner_pos(P, c, x, y, th)
    dec = _decide(stance_eval(P, c, w, px, py, t, th, thd)[6], ftol)
    if dec == 1:
        return 0, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if dec == 0:
        dec = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
        if dec == 1:
            return 1, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if dec == 0:
            st, sig = _slide_choice(P, c, w, px, t, th, thd, phi, xd, yd, ftol, atol, False)
            if st == 1:
                r = slip_impulse(P, c, w, sig, th, phi, xd, yd, thd)
                return 0, sig, px, py, r[0], r[1], r[2], r[5], r[6], r[7]
            return (6 if st == -1 else 21), 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return 6, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def _sliding_on(P, c, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, vt, ftol, atol):
    """After a sliding impact of corner c (tangential velocity vt): the reference's force
    problem, in which a sliding corner slides on while its normal force is >= 0 and
    separates otherwise.  Returns what :func:`_alone` returns."""
    px, py = _corner_pos(P, c, x, y, th)
    ss = _slip_speed(vt)
    if ss == -1:
        return 20, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if ss == 0:
        # at rest after all: stick or separate as usual; a new slide would be chosen in
        # another order (the previous state is a slip), which the compiled engine leaves out
        one = _alone(P, c, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, ftol, atol)
        if one[0] == 0 and one[1] != 0.0:
            return 20, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        return one
    sig = 1.0 if vt > 0.0 else -1.0
    dec = _decide(slide_eval(P, c, w, sig, px, t, th, thd, vt)[7], ftol)
    if dec == 1:
        r = slip_impulse(P, c, w, sig, th, phi, xd, yd, thd)
        return 0, sig, px, py, r[0], r[1], r[2], r[5], r[6], r[7]
    if dec == 0:
        dec = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
        if dec == 1:
            return 1, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        return (6 if dec == -1 else 21), 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return 6, 0.0, px, py, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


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
def _impulse2(P, ca, cb, w, th, phi, xd, yd, thd, ftol_i, atol_i, ca_slides):
    """The reference's impact problem on the pairs [ca, cb] (same wall, mu = inf, e = 0):
    the first consistent combination in its order of preference -- 0 both stick, 1 only ca,
    2 only cb, 3 neither -- or -1 when a sign test is within the tolerance band, -2 none.
    When ca was sliding, sticking it is a change of state too, so the reference (which
    prefers the fewest changes) tries "only cb" before "only ca"."""
    r = tp_impulse(P, ca, cb, w, th, phi, xd, yd, thd)
    d = _both(_decide(r[3], ftol_i), _decide(r[5], ftol_i))
    if d != 0:
        return 0 if d == 1 else -1
    sw = wall_sign(w)
    for k in range(2):
        only_a = (k == 0) != ca_slides
        cs = ca if only_a else cb
        co = cb if only_a else ca
        rs = impact_map(P, cs, w, th, phi, xd, yd, thd)
        d = _both(_decide(sw * rs[3], ftol_i),
                  _decide(_corner_vn(P, co, w, th, xd + rs[0], thd + rs[2]), atol_i))
        if d != 0:
            return (1 if only_a else 2) if d == 1 else -1
    d = _both(_decide(r[9], atol_i), _decide(r[10], atol_i))
    if d != 0:
        return 3 if d == 1 else -1
    return -2


@njit(cache=True)
def _force2(P, ca, cb, w, x, y, th, t, ftol, atol):
    """The reference's force problem on [ca, cb] with the body at rest: 0 two-point,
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
    # a massless body carries no torque in flight: the motor does no work there, exactly
    massless = P[MBODY] == 0.0 and P[IBODY] == 0.0
    e0 = flight_energy(P, F, t0)
    while True:
        x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, ts)
        T, V = energies(P, x, y, th, phi, xd, yd, thd, phid)
        tau = 0.0 if massless else flight_tau(P, th, thd, phi, phid, phidd)
        work = 0.0 if massless else T + V - e0
        SM, n = push_sample(SM, n, ts, x, y, th, phi, xd, yd, thd, phid, -1.0, zero, tau, T, V,
                            wm + work, loss)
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
    landing; the events up to it are the reference's).  Returns
    (status, reason, aux, t, q, qd, leaps, events, nfev, EV, n_events_kept, SM, n_samples,
    modes (first-appearance order of the segment mode codes, padded with -9), S).
    """
    EV = np.empty((16 if want_events else 1, EVENT_COLS))
    SM = np.empty((256 if want_samples else 1, SAMPLE_COLS))
    n_ev = 0
    n_sm = 0
    S = np.zeros(SUMMARY_SIZE)
    aux = np.zeros(5)
    modes = np.full(64, -9)
    n_modes = 0
    q = np.empty(4)
    qd = np.empty(4)
    qb = np.empty(4)
    qdb = np.empty(4)
    vv = np.empty(4)
    F = np.empty(FLIGHT_SIZE)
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
    massless = P[MBODY] == 0.0 and P[IBODY] == 0.0   # no motor torque in flight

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
    w_fric = 0.0
    loss = 0.0
    n_painleve = 0
    stance = False
    sc, sw_ = -1, -1
    ssig = 0.0           # the stance corner sticks (0) or slides up (+1) / down (-1)
    vt = 0.0             # its velocity along the wall (m/s); (px, py) its position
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
            code = 2 * sc + sw_ if ssig == 0.0 else slide_code(sc, sw_, ssig)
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
        n_sm0 = n_sm
        fseg = 0.0       # friction work of the segment (a sliding stance)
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
            if not massless:
                w_motor += flight_energy(P, F, t_ev) - flight_energy(P, F, t)
            x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, t_ev)
        else:
            for k in range(8):
                closed[k] = k == 2 * sc + sw_
            scode, t_ev, kg, th, thd, wseg, nf, SM, n_sm, py, vt, fseg = run_stance(
                P, sc, sw_, ssig, px, py, vt, t, th, thd, t_end, off, closed, y_thr, want_samples,
                SM, n_sm, w_motor, loss, float(code))
            nfev += nf
            if scode == -1:
                status, reason = UNSUPPORTED, 12
                break
            w_motor += wseg
            ev = kg if scode == 1 else -1
            if ev == SLIP_STOP:
                ev = _SLIP_STOP_EV
            if ssig == 0.0:
                r = stance_eval(P, sc, sw_, px, py, t_ev, th, thd)
                x, y, xd, yd, phi, phid = r[0], r[1], r[2], r[3], r[8], r[9]
            else:
                r = slide_eval(P, sc, sw_, ssig, px, t_ev, th, thd, vt)
                x, y, xd, yd, phi, phid = px + r[0], py - r[1], r[2], r[3], r[9], r[10]
            phidd = drive(P, t_ev)[2]
        if want_samples:
            # segments record their own friction work; the run's so far is added here
            for i in range(n_sm0, n_sm):
                SM[i, 22] += w_fric
        w_fric += fseg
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
            alone = False       # the impact left corner ac alone on its wall: decided below
            ac = c
            new_slip = False
            one = (0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for i in range(4):
                qb[i] = q[i]
                qdb[i] = qd[i]
            sw = wall_sign(w)
            # the reference's impact problem takes the struck corner and every corner
            # touching a wall (modes.TOUCH_GAP); the compiled engine, at most one other, on wall w
            other = sc if stance else -1
            if stance and w != sw_:
                status, reason = UNSUPPORTED, 9
                break
            for k in range(8):
                if k == ev or (stance and k == 2 * sc + sw_) or gaps[k] > _TOUCH_HI:
                    continue
                if gaps[k] > _TOUCH_LO or other >= 0 or k % 2 != w:
                    # within the band of the reference's threshold, a third corner, or
                    # one on the other wall
                    status, reason = UNSUPPORTED, 3
                    break
                other = k // 2
            if status != OK:
                break
            if other >= 0:
                # two corners on wall w, in the reference's order: the stance corner first
                # (its contacts come first), else the struck corner and then the touching one
                ca, cb = (other, c) if stance else (c, other)
                ca_slides = stance and ssig != 0.0
                ssig = 0.0
                ka, kb = 2 * ca + w, 2 * cb + w
                vn = _corner_vn(P, c, w, th, xd, thd)
                if abs(vn + P[ZENO]) <= 1e-3 * P[ZENO]:
                    status, reason = UNSUPPORTED, 13
                    break
                true_impact = vn < -P[ZENO]
                combo = _impulse2(P, ca, cb, w, th, phi, xd, yd, thd, ftol_i, atol_i, ca_slides)
                if combo < 0:
                    status, reason = UNSUPPORTED, (6 if combo == -1 else 17)
                    break
                ix = iy = i_tau = i_loss = 0.0
                if combo == 0:
                    ri = tp_impulse(P, ca, cb, w, th, phi, xd, yd, thd)
                    xd, yd, thd = 0.0, 0.0, 0.0
                    if c == ca:
                        ix, iy = sw * ri[3], ri[4]
                    else:
                        ix, iy = sw * ri[5], ri[6]
                    i_tau, i_loss = ri[7], ri[8]
                elif combo == 1 or combo == 2:
                    cs = ca if combo == 1 else cb
                    r = impact_map(P, cs, w, th, phi, xd, yd, thd)
                    xd += r[0]
                    yd += r[1]
                    thd += r[2]
                    if cs == c:
                        ix, iy = r[3], r[4]
                    i_tau, i_loss = r[5], r[6]
                w_motor += i_tau * phid
                loss += i_loss
                # corners that rebound faster than zeno_velocity separate, the rest stay closed
                keep_a = _keep(_corner_vn(P, ca, w, th, xd, thd), P[ZENO])
                keep_b = _keep(_corner_vn(P, cb, w, th, xd, thd), P[ZENO])
                if keep_a == -1 or keep_b == -1:
                    status, reason = UNSUPPORTED, 6
                    break
                if keep_a == 1 and keep_b == 1:
                    if combo == 0:
                        fc = _force2(P, ca, cb, w, x, y, th, t, ftol, atol)
                    else:
                        # the body still moves (a corner separating slower than zeno_velocity):
                        # the reference's slightly inconsistent two-contact force problem
                        a_, b_ = corner_ab(P, ca)
                        vt_a = yd + (-a_ * math.sin(th) - b_ * math.cos(th)) * thd
                        a_, b_ = corner_ab(P, cb)
                        vt_b = yd + (-a_ * math.sin(th) - b_ * math.cos(th)) * thd
                        if max(abs(vt_a), abs(vt_b)) > 5e-9:
                            status, reason = UNSUPPORTED, 14
                            break
                        vv[0], vv[1], vv[2], vv[3] = xd, yd, thd, phid
                        fc = lcp_decide(P, ca, cb, w, th, phi, vv, phidd, False)[0]
                    if fc < 0:
                        status, reason = UNSUPPORTED, (6 if fc == -1 else 17)
                        break
                    # enter the mode: the impulse that makes the velocities consistent with it
                    rest_tau = rest_loss = 0.0
                    if fc == 0:
                        ri = tp_impulse(P, ca, cb, w, th, phi, xd, yd, thd)
                        xd, yd, thd = 0.0, 0.0, 0.0
                        rest_tau, rest_loss = ri[7], ri[8]
                        tp, stance = True, False
                        tc1, tc2, tw = ca, cb, w
                        after = tp_code(ca, cb, w)
                    elif fc == 1 or fc == 2:
                        cs = ca if fc == 1 else cb
                        co = cb if fc == 1 else ca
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
                        off[kb] = max(0.0, -gaps[kb]) + 1e-12
                        off[ka] = max(0.0, -gaps[ka]) + 1e-12
                    i_tau += rest_tau
                    i_loss += rest_loss
                    w_motor += rest_tau * phid
                    loss += rest_loss
                elif keep_a + keep_b == 1:
                    # one corner stays, the other leaves: a stance on the kept one if it stuck
                    # in the impact (it is at rest); a kept corner that moves may slip, which
                    # the compiled engine leaves to the reference
                    ac = ca if keep_a == 1 else cb
                    if not (combo == 0 or combo == (1 if ac == ca else 2)):
                        status, reason = UNSUPPORTED, 14
                        break
                    ko = kb if ac == ca else ka
                    off[ko] = max(0.0, -gaps[ko]) + 1e-12
                    one = _alone(P, ac, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, ftol, atol)
                    alone = True
                    new_slip = True
                else:
                    status, reason = UNSUPPORTED, 14
                    break
            else:
                r = impact_map(P, c, w, th, phi, xd, yd, thd)
                if r[7] >= -2.0 * P[ZENO]:
                    status, reason = UNSUPPORTED, 4
                    break
                true_impact = True
                dec = _decide(sw * r[3], ftol_i)
                if dec == -1:
                    status, reason = UNSUPPORTED, 6
                    break
                if dec == 1:
                    xd += r[0]
                    yd += r[1]
                    thd += r[2]
                    ix, iy, i_tau, i_loss = r[3], r[4], r[5], r[6]
                    w_motor += i_tau * phid
                    loss += i_loss
                    one = _alone(P, c, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, ftol, atol)
                else:
                    # sticking needs a pulling impulse: the large-mu sliding impact
                    st, sig = _slide_choice(P, c, w, 0.0, t, th, thd, phi, xd, yd, ftol_i, atol_i,
                                            True)
                    if st != 1:
                        status, reason = UNSUPPORTED, (6 if st == -1 else 21)
                        break
                    r = slip_impulse(P, c, w, sig, th, phi, xd, yd, thd)
                    xd += r[0]
                    yd += r[1]
                    thd += r[2]
                    ix, iy, i_tau, i_loss = sw * r[3], r[4], r[5], r[6]
                    w_motor += i_tau * phid
                    loss += i_loss
                    n_painleve += 1
                    one = _sliding_on(P, c, w, x, y, th, t, xd, yd, thd, phi, phid, phidd, r[7],
                                      ftol, atol)
                alone, ac = True, c
                new_slip = dec == 1
            if alone:
                # one corner left on its wall: a stance on it (sticking or sliding) or flight
                ssig = 0.0
                if one[0] > 1:
                    status, reason = UNSUPPORTED, one[0]
                    break
                stance = one[0] == 0
                if stance:
                    sc, sw_, ssig, px, py = ac, w, one[1], one[2], one[3]
                    after = 2 * ac + w
                    if ssig != 0.0:
                        # the projection onto the sliding mode (hybrid._enter_mode)
                        xd += one[4]
                        yd += one[5]
                        thd += one[6]
                        vt = one[9]
                        i_tau += one[7]
                        i_loss += one[8]
                        w_motor += one[7] * phid
                        loss += one[8]
                        if new_slip:
                            n_painleve += 1  # the force problem needed the large-mu limit
                        after = slide_code(ac, w, ssig)
                else:
                    after = -1
                    # as the reference: the corner left open at once gets a release margin
                    off[2 * ac + w] = max(0.0, -gaps[2 * ac + w]) + 1e-12
            qd[0], qd[1], qd[2] = xd, yd, thd
            if want_events:
                EV, n_ev = push_event(EV, n_ev, t, 0.0 if true_impact else 1.0, c, w, qb, qdb, q, qd,
                                      ix, iy, i_tau, i_loss, after, n_painleve)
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
        elif ev == LIFTOFF or ev == _SLIP_STOP_EV:
            # the stance corner's normal force reaches zero (lift-off), or its slip reverses
            # to 1e-9 m/s, below the reference's "not sliding" speed (slip stop).  The
            # reference's answer: separate, stick again, or (a Painleve state) slide
            c, w = sc, sw_
            nxt, sig = 0, 0.0       # 0 separate, 1 stick, 2 slide with direction sig
            if ev == _SLIP_STOP_EV:
                # it prefers sticking, else separating
                if _slip_speed(vt) != 0:
                    status, reason = UNSUPPORTED, 20
                    break
                dec = _decide(stance_eval(P, c, w, px, py, t, th, thd)[6], ftol)
                if dec == 1:
                    nxt = 1
                elif dec == -1 or _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd),
                                          atol) != 1:
                    status, reason = UNSUPPORTED, (18 if dec == 0 else 6)
                    break
            else:
                if ssig != 0.0 and _slip_speed(vt) != 1:
                    # a sliding corner nearly at rest: the reference's options change there
                    status, reason = UNSUPPORTED, 20
                    break
                dec = _decide(free_normal_accel(P, c, w, th, phi, thd, phid, phidd), atol)
                if dec == -1 or (dec == 0 and ssig != 0.0):
                    status, reason = UNSUPPORTED, (6 if dec == -1 else 19)
                    break
                if dec == 0:
                    # a sticking corner that cannot separate: as the reference (stick
                    # forbidden, then its large-mu limit), it starts to slide, up first
                    st, sig = _slide_choice(P, c, w, px, t, th, thd, phi, xd, yd, ftol, atol, False)
                    if st != 1:
                        status, reason = UNSUPPORTED, (6 if st == -1 else 8)
                        break
                    nxt = 2
            if nxt == 0:
                ssig = 0.0
                if want_events:
                    EV, n_ev = push_event(EV, n_ev, t, 2.0, c, w, q, qd, q, qd, 0.0, 0.0, 0.0, 0.0,
                                          -1.0, n_painleve)
                k = 2 * c + w
                off[k] = max(0.0, -gaps[k]) + 1e-12
                stance = False
                lift_ok = True
                lift_th = (1.0 if w == 1 else -1.0) * th
                lift_y = com_y(P, y, th, phi)
            else:
                # the projection onto the new mode (hybrid._enter_mode): the corner stopped,
                # or its normal velocity zeroed for the slide (both ~0 here)
                if nxt == 1:
                    r = impact_map(P, c, w, th, phi, xd, yd, thd)
                else:
                    r = slip_impulse(P, c, w, sig, th, phi, xd, yd, thd)
                    n_painleve += 1
                xd += r[0]
                yd += r[1]
                thd += r[2]
                w_motor += r[5] * phid
                loss += r[6]
                ssig = sig
                vt = r[7] if nxt == 2 else 0.0
                qd[0], qd[1], qd[2] = xd, yd, thd
                if want_events:
                    EV, n_ev = push_event(EV, n_ev, t, 4.0 if nxt == 1 else 3.0, c, w, q, qd, q, qd,
                                          0.0, 0.0, 0.0, 0.0,
                                          float(2 * c + w if nxt == 1 else slide_code(c, w, sig)),
                                          n_painleve)
            n_events += 1
            ring[n_ring % n_window] = t
            n_ring += 1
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
                                      float(2 * co + w), n_painleve)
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
    aux[4] = n_painleve
    return (status, reason, aux, t, q, qd, n_leaps, n_events, nfev, EV, n_ev, SM, n_sm, modes, S)
