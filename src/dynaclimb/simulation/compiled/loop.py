"""The compiled event loop: a mode is integrated to its first guard, its reset applied, and on.

It follows :func:`dynaclimb.simulation.reference.simulate` event for event, for any mass
distribution, friction and restitution: the start's contacts, the guards of each mode
(:mod:`.charts`), the reset of each guard (:mod:`dynaclimb.model.rules`) -- the impact
problem at a gap's zero, with every corner that touches (``rules.joining_pairs``), the
zeno_velocity rule of who stays closed, the force problem and the projection onto the new
mode; the force problem with the preference and exclusion rules at a lift-off, slip onset
or slip stop, and the muting of a self-locking wedge's lift-off -- and the run's ends
(requested leaps, t_end, fell, left_channel, jammed, chattering, max_events).  Each contact
problem is the reference's enumeration, compiled (:mod:`.complementarity`).

Each mode runs on its chart (:mod:`.modeset`): flight in closed form (:mod:`.flight`),
one sticking or slipping corner and any other contact set by the DOP853 driver
(:mod:`.integrate`), two sticking corners by safe marching (:mod:`.fixed`).  Where a
decision is too close to call, the loop stops with status UNSUPPORTED and a
:class:`~.reasons.Reason`, and the reference runs that leap.

Output: the event log (``want_events``), the dense samples (``want_samples``), and always
the O(1) running leap summary ``S`` (per-leap dy, leap time, theta_trans and flight rise,
as :func:`dynaclimb.analysis.metrics.leap_table` defines them).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.simulation import carry as cy
from dynaclimb.simulation.compiled import complementarity as cp
from dynaclimb.simulation.compiled.buffers import EVENT_COLS, SAMPLE_COLS, push_event, push_sample
from dynaclimb.simulation.compiled.charts import FALL, LIFT0, ONSET0, STOP0, TOP, evaluate
from dynaclimb.simulation.compiled.fixed import run_fixed
from dynaclimb.simulation.compiled.flight import (FLIGHT_SIZE, ballistic_root, flight_energy, flight_eval,
                                                  flight_init, flight_tau, next_gap_event)
from dynaclimb.simulation.compiled.integrate import GUARD_FIRED, STEP_UNDERFLOW, run_mode
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive, energies, wall_sign
from dynaclimb.simulation.compiled.layout import (BT, BT0, CHATTER_N, CHATTER_WIN, D, EREST, FALL as FALL_D,
                                                  G, FSCALE, HEIGHT, IBODY, INTEGRATE, JAMT, MBODY, MU,
                                                  OMEGA, PENETRATION, SAMPLE_DT, ZENO)
from dynaclimb.simulation.compiled.modeset import (FIXED, FLIGHT, GENERIC, MODE_SIZE, SLIDE, STICK,
                                                   add_contact, chart_of, contacts_of, copy_mode, find_pair,
                                                   mode_code, new_mode, n_contacts, pair_of, same_mode,
                                                   state_of, walls_touched)
from dynaclimb.simulation.compiled.reasons import Reason

__all__ = ["run", "STATUS", "SUMMARY_SIZE", "corner_gaps", "carry_size"]

OK, FELL, LEFT_CHANNEL, CHATTERING, MAX_EVENTS, UNSUPPORTED, BAD_START, JAMMED = range(8)
STATUS = ("completed", "fell", "left_channel", "chattering", "max_events", "unsupported", "bad_start",
          "jammed")

SUMMARY_SIZE = 25
"""S[0]: leaps tabulated; then for dy, leap_time, theta_trans, flight_rise (in that order)
six numbers each: count, mean, M2 (sum of squared deviations), min, max, last."""

_STICK = int(rules.ContactState.STICK)
_SLIP_UP = int(rules.ContactState.SLIP_UP)
_SLIP_DOWN = int(rules.ContactState.SLIP_DOWN)
_SEPARATE = int(rules.ContactState.SEPARATE)
_GAP_MARGIN = rules.GAP_MARGIN
_TOUCH_LO, _TOUCH_HI = rules.TOUCH_BAND
_ZENO_BAND = rules.ZENO_BAND
_joining = kernel(rules.joining_pairs)
_lifts_at_once = kernel(rules.lifts_at_once)
_FORCE_PROBE = rules.FORCE_PROBE
_R_AMBIGUOUS = np.int64(Reason.AMBIGUOUS)
_R_FORCE_GRAZES = np.int64(Reason.FORCE_GRAZES)
_R_FORCE_TOO_CLOSE = np.int64(Reason.FORCE_TOO_CLOSE)
_R_GAP_GRAZES = np.int64(Reason.GAP_GRAZES)
_R_GAP_STARTS_INSIDE = np.int64(Reason.GAP_STARTS_INSIDE)
_R_INCONSISTENT = np.int64(Reason.INCONSISTENT)
_R_KEEP_BAND = np.int64(Reason.KEEP_BAND)
_R_STEP_UNDERFLOW = np.int64(Reason.STEP_UNDERFLOW)
_R_TOO_MANY_CONTACTS = np.int64(Reason.TOO_MANY_CONTACTS)
_R_TOUCH_BAND = np.int64(Reason.TOUCH_BAND)
_R_ZENO_BAND = np.int64(Reason.ZENO_BAND)
_KIND_IMPACT, _KIND_TOUCHDOWN, _KIND_LIFTOFF, _KIND_SLIP, _KIND_STICK = 0.0, 1.0, 2.0, 3.0, 4.0

# numba compiles a callee once per argument type, and a literal (True, 0, ...) is a type of
# its own: the constants the loop passes are plain-typed so that each callee compiles once
_YES, _NO = np.bool_(True), np.bool_(False)
_DY, _LEAP_TIME, _THETA_TRANS, _FLIGHT_RISE = np.int64(1), np.int64(7), np.int64(13), np.int64(19)

# the run's scalar state, in one float array X and one int array I
(T, XW, YW, TH, XD, YD, THD, WM, WF, LOSS, PX, PY, WEDGED, YTHR) = range(14)
(N_LEAPS, N_EVENTS, LAST_WALL, N_PAINLEVE, N_RING, STATUS_I, REASON_I, N_MODES) = range(8)


@kernel
def _gaps(P, x, th, out):
    """The eight gaps (m) of corner j to the left (2 j) and right (2 j + 1) plane."""
    s, c = math.sin(th), math.cos(th)
    half = 0.5 * P[D]
    for j in range(4):
        a, b = corner_ab(P, j)
        xc = x + a * s + b * c
        out[2 * j] = xc + half
        out[2 * j + 1] = half - xc


corner_gaps = _gaps


@kernel
def _corner(P, k, x, y, th, xd, yd, thd):
    """(x, y, v_n, v_t) of pair k's corner: position, normal velocity into the channel, +y velocity."""
    a, b = corner_ab(P, k // 2)
    s, c = math.sin(th), math.cos(th)
    vx = xd + (a * c - b * s) * thd
    vy = yd + (-a * s - b * c) * thd
    return x + a * s + b * c, y + a * c - b * s, wall_sign(k % 2) * vx, vy


@kernel
def _release(off, k, gap):
    """A pair just released gets its release margin (reference: release_gaps)."""
    off[k] = max(0.0, -gap) + _GAP_MARGIN


@kernel
def _qvec(X, phi, phid):
    q = np.empty(4)
    qd = np.empty(4)
    q[0], q[1], q[2], q[3] = X[XW], X[YW], X[TH], phi
    qd[0], qd[1], qd[2], qd[3] = X[XD], X[YD], X[THD], phid
    return q, qd


@kernel
def _solve(P, X, phi, phid, phidd, pairs, n, prev, forbid, impulse, out_states, z, I):
    """The contact problem of ``pairs[:n]`` at the run's state; counts large-mu resolutions."""
    q, qd = _qvec(X, phi, phid)
    pc = pairs[:n] // 2
    pw = pairs[:n] % 2
    out, painleve = cp.solve(P, X[TH], phi, qd, phidd, pc, pw, prev[:n], forbid[:n], impulse, P[MU],
                             P[EREST], out_states, z)
    if painleve:
        I[N_PAINLEVE] += 1
    return out


@kernel
def _enter(P, X, phi, phid, md):
    """Project the velocities onto the mode (reference._enter_mode): (I_tau, energy loss)."""
    n = n_contacts(md)
    if n == 0:
        return 0.0, 0.0
    pc, pw, st = contacts_of(md)
    q, qd = _qvec(X, phi, phid)
    z = np.empty(5 + 2 * n)
    cp.project(P, X[TH], phi, qd, pc, pw, st, P[MU], z)
    mid = qd.copy()
    for j in range(3):
        mid[j] += 0.5 * z[j]
    loss = _impulse_loss(P, X[TH], mid, 2 * pc + pw, n, st, z)
    X[XD] += z[0]
    X[YD] += z[1]
    X[THD] += z[2]
    return z[4], loss


@inlined_kernel
def _log_event(EV, n_ev, want, t, I, kind, k, qb, qdb, qa, qda, ix, iy, i_tau, i_loss, md):
    """Append one event row of pair k at t (``want``: the run keeps its events) and count it;
    the servo loop's events too."""
    if want:
        EV, n_ev = push_event(EV, n_ev, t, kind, k // 2, k % 2, qb, qdb, qa, qda, ix, iy, i_tau, i_loss,
                              float(mode_code(md)), float(I[N_PAINLEVE]))
    I[N_EVENTS] += 1
    return EV, n_ev


@kernel
def _event(EV, n_ev, want, X, I, kind, k, qb, qdb, phi, phid, ix, iy, i_tau, i_loss, md):
    """Append one event row (the state after is the run's) and count it."""
    if want:
        qa, qda = _qvec(X, phi, phid)
        return _log_event(EV, n_ev, want, X[T], I, kind, k, qb, qdb, qa, qda, ix, iy, i_tau, i_loss, md)
    I[N_EVENTS] += 1
    return EV, n_ev


@kernel
def _stop(I, reason):
    I[STATUS_I] = UNSUPPORTED
    I[REASON_I] = reason


@inlined_kernel
def _unsolved(I, out):
    """True, the run stopped, where a contact problem's outcome ``out`` gives no solution to
    go on with (ambiguous or inconsistent)."""
    if out == cp.OK:
        return False
    _stop(I, _R_AMBIGUOUS if out == cp.AMBIGUOUS else _R_INCONSISTENT)
    return True


# From here to _on_gap: steps of the resets that the servo loop (servo_loop.py) takes too.
# They take the state as scalars (x, theta, ...), not as this loop's X, because the servo
# loop's state is its S.  They and the start's (_start_pairs ...) are inlined: as calls,
# with their array arguments' reference counts, they made a leap 1-3 % slower.


@inlined_kernel
def _impact_pairs(P, md, k_hit, x, y, th, xd, yd, thd, I, gaps):
    """Who takes part in pair k_hit's impact (rules.joining_pairs: every corner that touches),
    the gaps into ``gaps``: (pairs, n, the struck corner's normal velocity).  Where the touch
    or the zeno band leaves the impact too close to call, or more than four corners touch,
    the run stops (STATUS_I)."""
    _gaps(P, x, th, gaps)
    closed = np.full(4, -1, dtype=np.int64)
    for i in range(n_contacts(md)):
        closed[i] = pair_of(md, i)
    pairs = np.empty(9, dtype=np.int64)
    n = _joining(gaps, closed, k_hit, _TOUCH_LO, _TOUCH_HI, pairs)
    if n < 0 or n > 4:
        _stop(I, _R_TOUCH_BAND if n < 0 else _R_TOO_MANY_CONTACTS)
        return pairs, n, 0.0
    vn = _corner(P, k_hit, x, y, th, xd, yd, thd)[2]
    zeno = P[ZENO]
    if abs(vn + zeno) <= _ZENO_BAND * zeno:
        _stop(I, _R_ZENO_BAND)
    return pairs, n, vn


@inlined_kernel
def _prev_states(md, pairs, n):
    """The states of pairs[:n] in ``md`` (-1: not in contact), an impact problem's previous."""
    prev = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        j = find_pair(md, pairs[i])
        if j >= 0:
            prev[i] = state_of(md, j)
    return prev


@inlined_kernel
def _impulse_loss(P, th, mid, pairs, n, states, z):
    """The energy the impulses z of the closed pairs[:n] take, at the mean ``mid`` of the
    velocities before and after the jump."""
    J = np.empty((2, 4))
    vel = np.empty(2)
    bias = np.empty(2)
    loss = 0.0
    for i in range(n):
        if states[i] != _SEPARATE:
            cp.pair_kinematics(P, pairs[i] // 2, pairs[i] % 2, th, mid, J, vel, bias)
            loss -= z[5 + 2 * i] * vel[0] + z[6 + 2 * i] * vel[1]
    return loss


@inlined_kernel
def _struck(k_hit, pairs, n, states, z):
    """The struck pair's impulse (world-frame x, y) in an impact's solution z."""
    ix = iy = 0.0
    for i in range(n):
        if states[i] != _SEPARATE and pairs[i] == k_hit:
            ix, iy = wall_sign(k_hit % 2) * z[5 + 2 * i], z[6 + 2 * i]
    return ix, iy


@inlined_kernel
def _kept(P, x, y, th, xd, yd, thd, pairs, n, states, off, gaps, I):
    """Who stays closed after an impact's jump, to the state (x .. thd) after it: a corner
    that rebounds faster than zeno_velocity separates (its release margin set), the rest are
    kept with the impact's states (-1 where it opened them).  Returns (keep, kprev, nk,
    released); nk -1 where a rebound is within the keep band (the run stops)."""
    zeno = P[ZENO]
    keep = np.empty(n, dtype=np.int64)
    kprev = np.empty(n, dtype=np.int64)
    nk = np.int64(0)
    released = np.zeros(8, dtype=np.bool_)
    for i in range(n):
        vn_after = _corner(P, pairs[i], x, y, th, xd, yd, thd)[2]
        if abs(vn_after - zeno) <= _ZENO_BAND * zeno + 1e-12:
            _stop(I, _R_KEEP_BAND)
            return keep, kprev, np.int64(-1), released
        if vn_after <= zeno:
            keep[nk] = pairs[i]
            kprev[nk] = states[i] if states[i] != _SEPARATE else -1
            nk += 1
        else:
            released[pairs[i]] = True
            _release(off, pairs[i], gaps[pairs[i]])
    return keep, kprev, nk, released


@inlined_kernel
def _add_closed(md, pairs, n, states):
    """Add to ``md`` each of pairs[:n] that the solution ``states`` leaves closed."""
    for i in range(n):
        if states[i] != _SEPARATE:
            add_contact(md, pairs[i], states[i])


@inlined_kernel
def _release_touched(new, pairs, n, released, off, gaps):
    """A corner that touched at rest but stays open must not fire its gap guard again now."""
    for i in range(n):
        if find_pair(new, pairs[i]) < 0 and not released[pairs[i]]:
            _release(off, pairs[i], gaps[pairs[i]])


@inlined_kernel
def _count_leap(I, k_hit):
    """A true impact on the wall opposite the last one's completes a leap."""
    w = k_hit % 2
    if I[LAST_WALL] >= 0 and w != I[LAST_WALL]:
        I[N_LEAPS] += 1
    I[LAST_WALL] = w


@inlined_kernel
def _contact_events(P, EV, n_ev, want, t, x, th, I, pairs, n, states, prev, q, qd, off, muted, md, new):
    """A contact reset's events at (q, qd), the state after the projection onto ``new``: a
    lift-off for each pair opened (its release margin set), then a stick or slip for each
    that changed state; then ``new`` becomes the mode (its guards unmuted if it changed)."""
    gaps = np.empty(8)
    _gaps(P, x, th, gaps)
    for i in range(n):
        if states[i] == _SEPARATE:
            _release(off, pairs[i], gaps[pairs[i]])
            EV, n_ev = _log_event(EV, n_ev, want, t, I, _KIND_LIFTOFF, pairs[i], q, qd, q, qd, 0.0, 0.0, 0.0,
                                  0.0, new)
    for i in range(n):
        if states[i] != _SEPARATE and states[i] != prev[i]:
            kind = _KIND_STICK if states[i] == _STICK else _KIND_SLIP
            EV, n_ev = _log_event(EV, n_ev, want, t, I, kind, pairs[i], q, qd, q, qd, 0.0, 0.0, 0.0, 0.0, new)
    if not same_mode(new, md):
        muted[:] = False
    copy_mode(new, md)
    return EV, n_ev


@kernel
def _on_gap(P, X, I, md, k_hit, off, EV, n_ev, want):
    """The reset of a gap guard: the impact problem of every touching corner, who stays
    closed, the force problem, the projection onto the new mode, the event (reference:
    hybrid's "gap" branch).  Updates the run's state and ``md``; returns (EV, n_ev, true impact)."""
    phi, phid, phidd = drive(P, X[T])
    gaps = np.empty(8)
    pairs, n, vn = _impact_pairs(P, md, k_hit, X[XW], X[YW], X[TH], X[XD], X[YD], X[THD], I, gaps)
    if I[STATUS_I] != OK:
        return EV, n_ev, False
    prev = _prev_states(md, pairs, n)
    zeno = P[ZENO]
    qb, qdb = _qvec(X, phi, phid)
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    out = _solve(P, X, phi, phid, 0.0, pairs, n, prev, np.full(n, -1, dtype=np.int64), _YES, states, z, I)
    if _unsolved(I, out):
        return EV, n_ev, False
    # the impulse's energy loss at the mean of the velocities before and after
    mid = qdb.copy()
    for j in range(3):
        mid[j] += 0.5 * z[j]
    i_loss = _impulse_loss(P, X[TH], mid, pairs, n, states, z)
    ix, iy = _struck(k_hit, pairs, n, states, z)
    i_tau = z[4]
    X[WM] += i_tau * phid
    X[LOSS] += i_loss
    X[XD] += z[0]
    X[YD] += z[1]
    X[THD] += z[2]
    keep, kprev, nk, released = _kept(P, X[XW], X[YW], X[TH], X[XD], X[YD], X[THD], pairs, n, states, off,
                                      gaps, I)
    if nk < 0:
        return EV, n_ev, False
    new = new_mode()
    kst = np.empty(nk, dtype=np.int64)
    if nk > 0:
        zf = np.empty(5 + 2 * nk)
        out = _solve(P, X, phi, phid, phidd, keep, nk, kprev, np.full(nk, -1, dtype=np.int64), _NO, kst,
                     zf, I)
        if _unsolved(I, out):
            return EV, n_ev, False
    _add_closed(new, keep, nk, kst)
    _release_touched(new, pairs, n, released, off, gaps)
    rest_tau, rest_loss = _enter(P, X, phi, phid, new)
    X[WM] += rest_tau * phid
    X[LOSS] += rest_loss
    true_impact = vn < -zeno
    copy_mode(new, md)
    EV, n_ev = _event(EV, n_ev, want, X, I, _KIND_IMPACT if true_impact else _KIND_TOUCHDOWN, k_hit, qb,
                      qdb, phi, phid, ix, iy, i_tau + rest_tau, i_loss + rest_loss, md)
    if true_impact:
        _count_leap(I, k_hit)
    return EV, n_ev, true_impact


@kernel
def _mode_forces(P, X, md, phi, phid, phidd, lam):
    """The wall-frame forces of the mode at the run's state (the reference's sim.dynamics)."""
    n = n_contacts(md)
    pc, pw, st = contacts_of(md)
    q, qd = _qvec(X, phi, phid)
    z = np.empty(5 + 2 * n)
    cp.mode_dynamics(P, X[TH], phi, qd, phidd, pc, pw, st, P[MU], z)
    for i in range(n):
        lam[i, 0], lam[i, 1] = z[5 + 2 * i], z[6 + 2 * i]


@kernel
def _release_falling(P, X, phi, phid, pairs, n, prefer, forbid, states, z, I, out):
    """The contact problem again with every kept contact whose force starts at zero and
    falls (rules.lifts_at_once) preferred open, until none is left (reference:
    _release_falling).  ``states`` holds the solution; returns the solve's outcome."""
    h = _FORCE_PROBE * 2.0 * math.pi / P[OMEGA]
    t = X[T]
    phidd = drive(P, t)[2]
    phidd_later = drive(P, t + h)[2]
    pc = np.empty(n, dtype=np.int64)
    pw = np.empty(n, dtype=np.int64)
    for _ in range(n):
        if out != cp.OK:
            return out
        k = 0
        for i in range(n):
            if states[i] != _SEPARATE:
                pc[k], pw[k] = pairs[i] // 2, pairs[i] % 2
                k += 1
        st = states[states != _SEPARATE]
        q, qd = _qvec(X, phi, phid)
        now = np.empty(5 + 2 * k)
        later = np.empty(5 + 2 * k)
        cp.mode_dynamics(P, q[2], q[3], qd, phidd, pc[:k], pw[:k], st, P[MU], now)
        qd_later = qd.copy()
        for j in range(4):
            qd_later[j] += h * now[j]
        cp.mode_dynamics(P, q[2] + h * qd[2], q[3] + h * qd[3], qd_later, phidd_later, pc[:k], pw[:k], st,
                         P[MU], later)
        falling = False
        j = 0
        for i in range(n):
            if states[i] != _SEPARATE:
                if _lifts_at_once(now[5 + 2 * j], later[5 + 2 * j], P[FSCALE]):
                    prefer[i] = _SEPARATE
                    falling = True
                j += 1
        if not falling:
            return out
        out = _solve(P, X, phi, phid, phidd, pairs, n, prefer, forbid, _NO, states, z, I)
    return out


@inlined_kernel
def _contact_problem(md, guard, i_ev, slip_down):
    """The force problem of a contact reset, the mode's pairs: (pairs, their states before,
    the states preferred -- for pair i_ev the one its guard crosses into: open at a lift-off,
    slipping at a slip onset (down where ``slip_down``: the caller's tangential force, whose
    state it has), sticking at a slip stop)."""
    n = n_contacts(md)
    pairs = np.empty(n, dtype=np.int64)
    prev = np.empty(n, dtype=np.int64)
    for i in range(n):
        pairs[i], prev[i] = pair_of(md, i), state_of(md, i)
    prefer = prev.copy()
    if guard < ONSET0:
        prefer[i_ev] = _SEPARATE
    elif guard < STOP0:
        prefer[i_ev] = _SLIP_DOWN if slip_down else _SLIP_UP
    else:
        prefer[i_ev] = _STICK
    return pairs, prev, prefer


@inlined_kernel
def _solve_again(out, states, prev, n, md, guard, i_ev, muted, forbid):
    """Where the force problem's solution leaves the mode as it was: True, the state being
    left forbidden, for the problem to be solved again -- except a wedge's lift-off, whose
    guard is muted instead: a wedge's wall forces are indeterminate, a squeeze along the line
    of its two corners keeps every normal force positive, so a least-norm force reaching
    zero is no lift-off while separating is inconsistent; the wedge holds (self-locking)."""
    if out != cp.OK:
        return False
    for i in range(n):
        if states[i] != prev[i]:
            return False
    if walls_touched(md) == 3 and guard < ONSET0:
        muted[i_ev] = True
        return False
    forbid[i_ev] = prev[i_ev]
    return True


@kernel
def _on_contact(P, X, I, md, guard, muted, off, EV, n_ev, want):
    """The reset of a lift-off, slip-onset or slip-stop guard: the force problem, preferring
    the state the guard crosses into and, where that leaves the mode as it was, forbidding
    the state being left -- except a wedge's lift-off, whose guard is muted instead
    (reference: hybrid's contact branch).  Updates the run's state and ``md``."""
    phi, phid, phidd = drive(P, X[T])
    n = n_contacts(md)
    i_ev = (guard - LIFT0) % 4
    slip_down = False
    if ONSET0 <= guard < STOP0:
        lam = np.zeros((4, 2))
        _mode_forces(P, X, md, phi, phid, phidd, lam)
        slip_down = lam[i_ev, 1] > 0.0
    pairs, prev, prefer = _contact_problem(md, guard, i_ev, slip_down)
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    forbid = np.full(n, -1, dtype=np.int64)
    out = _solve(P, X, phi, phid, phidd, pairs, n, prefer, forbid, _NO, states, z, I)
    if _solve_again(out, states, prev, n, md, guard, i_ev, muted, forbid):
        out = _solve(P, X, phi, phid, phidd, pairs, n, prefer, forbid, _NO, states, z, I)
    out = _release_falling(P, X, phi, phid, pairs, n, prefer, forbid, states, z, I, out)
    if _unsolved(I, out):
        return EV, n_ev
    new = new_mode()
    _add_closed(new, pairs, n, states)
    rest_tau, rest_loss = _enter(P, X, phi, phid, new)
    X[WM] += rest_tau * phid
    X[LOSS] += rest_loss
    q, qd = _qvec(X, phi, phid)
    return _contact_events(P, EV, n_ev, want, X[T], X[XW], X[TH], I, pairs, n, states, prev, q, qd, off,
                           muted, md, new)


@kernel
def _flight_samples(P, F, t0, t1, wm, wf, loss, SM, n):
    """Dense samples of a flight from t0 to t1 (every tolerances.sample_dt, and both ends)."""
    dt = P[SAMPLE_DT]
    zero = np.zeros(8)
    k1 = math.ceil(t1 / dt)
    # a massless body carries no torque in flight: the motor does no work there, exactly
    massless = P[MBODY] == 0.0 and P[IBODY] == 0.0
    e0 = flight_energy(P, F, t0)
    ts = t0
    k = math.floor(t0 / dt)
    while True:
        x, y, th, xd, yd, thd, phi, phid, phidd = flight_eval(P, F, ts)
        T_, V = energies(P, x, y, th, phi, xd, yd, thd, phid)
        tau = 0.0 if massless else flight_tau(P, th, thd, phi, phid, phidd)
        work = 0.0 if massless else T_ + V - e0
        SM, n = push_sample(SM, n, ts, x, y, th, phi, xd, yd, thd, phid, -1.0, zero, tau, T_, V,
                            wm + work, loss)
        SM[n - 1, 22] = wf
        if ts == t1 and k >= k1:
            break
        k += 1
        ts = k * dt if k < k1 else t1
    return SM, n


@kernel
def _fly(P, X, I, t_stop, off, record, SM, n_sm):
    """The flight to its first gap zero, the fall or top level, or t_stop: (guard, nfev, SM, n_sm)."""
    t = X[T]
    F = np.empty(FLIGHT_SIZE)
    flight_init(P, t, X[XW], X[YW], X[TH], X[XD], X[YD], X[THD], F)
    g = P[G]
    tf = t + ballistic_root(F[2], F[4], g, X[YTHR], False)
    tt = t + ballistic_root(F[2], F[4], g, P[HEIGHT], True) if P[HEIGHT] < math.inf else math.inf
    t_lim = min(t_stop, tf, tt)
    fcode, t_ev, kg = next_gap_event(P, F, t, t_lim, off, np.zeros(8, dtype=np.bool_))
    if fcode == -1:
        _stop(I, _R_GAP_GRAZES if t_ev > t else _R_GAP_STARTS_INSIDE)
        return -1, 0, SM, n_sm
    guard = kg
    if fcode != 1:
        t_ev = t_lim
        guard = FALL if (t_lim == tf and tf < t_stop) else (TOP if (t_lim == tt and tt < t_stop) else -1)
    if record:
        SM, n_sm = _flight_samples(P, F, t, t_ev, X[WM], X[WF], X[LOSS], SM, n_sm)
    if not (P[MBODY] == 0.0 and P[IBODY] == 0.0):
        X[WM] += flight_energy(P, F, t_ev) - flight_energy(P, F, t)
    x, y, th, xd, yd, thd, _, _, _ = flight_eval(P, F, t_ev)
    X[T], X[XW], X[YW], X[TH], X[XD], X[YD], X[THD] = t_ev, x, y, th, xd, yd, thd
    return guard, 0, SM, n_sm


@kernel
def _integrated(P, X, I, md, t_stop, off, muted, record, SM, n_sm, code, chart):
    """A mode on an integrated chart (STICK, SLIDE or GENERIC) by the DOP853 driver:
    (guard, nfev, SM, n_sm)."""
    cf = np.zeros(2)
    if chart == STICK or chart == SLIDE:
        cx, cy, _, cvt = _corner(P, pair_of(md, 0), X[XW], X[YW], X[TH], X[XD], X[YD], X[THD])
    if chart == STICK:
        cf[0], cf[1] = cx, cy
        y0 = np.array([X[TH], X[THD], 0.0])
    elif chart == SLIDE:
        cf[0] = cx
        y0 = np.array([X[TH], X[THD], 0.0, cy, cvt, 0.0])
    else:
        y0 = np.array([X[XW], X[YW], X[TH], X[XD], X[YD], X[THD], 0.0, 0.0])
    outcome, t_ev, guard, y, nf, SM, n_sm = run_mode(P, chart, md, cf, y0, X[T], t_stop, off, muted,
                                                     X[YTHR], record, SM, n_sm, X[WM], X[WF], X[LOSS],
                                                     float(code))
    if outcome == STEP_UNDERFLOW:
        _stop(I, _R_STEP_UNDERFLOW)
        return -1, nf, SM, n_sm
    lam = np.zeros((4, 2))
    vt = np.zeros(4)
    r = evaluate(P, chart, md, cf, t_ev, y, lam, vt)
    X[T], X[XW], X[YW], X[TH], X[XD], X[YD], X[THD] = t_ev, r[0], r[1], r[2], r[3], r[4], r[5]
    if chart == GENERIC:
        X[WM] += y[6]
        X[WF] += y[7]
    else:
        X[WM] += y[2]
        if chart == SLIDE:
            X[WF] += y[5]
    return guard if outcome == GUARD_FIRED else -1, nf, SM, n_sm


@kernel
def _fixed(P, X, I, md, t_stop, muted, record, SM, n_sm, code):
    """A FIXED mode (two sticking corners) by safe marching: (guard, nfev, SM, n_sm)."""
    outcome, t_ev, guard, work, SM, n_sm = run_fixed(P, md, X[XW], X[YW], X[TH], X[T], t_stop, X[YTHR],
                                                     muted, record, SM, n_sm, X[WM], X[WF], X[LOSS],
                                                     float(code))
    if outcome < 0:
        _stop(I, _R_FORCE_GRAZES if outcome == -1 else _R_FORCE_TOO_CLOSE)
        return -1, 0, SM, n_sm
    X[T] = t_ev
    X[XD] = X[YD] = X[THD] = 0.0
    X[WM] += work
    return guard if outcome == 1 else -1, 0, SM, n_sm


@kernel
def _segment(P, X, I, md, t_stop, off, muted, record, SM, n_sm):
    """Integrate the mode on its chart to its first guard zero or t_stop (guard -1)."""
    chart = chart_of(md)
    code = mode_code(md)
    if chart == FLIGHT or chart == FIXED:
        if P[INTEGRATE] != 0.0 or (P[BT] > 0.0 and X[T] < P[BT0] + P[BT]):
            # the closed forms need phi to be a sine: while a blend lasts it is not
            return _integrated(P, X, I, md, t_stop, off, muted, record, SM, n_sm, code, GENERIC)
        if chart == FLIGHT:
            return _fly(P, X, I, t_stop, off, record, SM, n_sm)
        return _fixed(P, X, I, md, t_stop, muted, record, SM, n_sm, code)
    return _integrated(P, X, I, md, t_stop, off, muted, record, SM, n_sm, code, chart)


@inlined_kernel
def _start_pairs(P, x, th, off, I):
    """The pairs of the start's contact problem: the corners within tolerances.penetration of
    a wall (one within 1e-9 also gets its release margin).  Returns (pairs, n); n is 0 where
    none touch, and where more than four do (the run stops)."""
    gaps = np.empty(8)
    _gaps(P, x, th, gaps)
    pairs = np.empty(8, dtype=np.int64)
    n = np.int64(0)
    for k in range(8):
        if abs(gaps[k]) <= P[PENETRATION]:
            pairs[n] = k
            n += 1
        if abs(gaps[k]) <= 1e-9:
            _release(off, k, gaps[k])
    if n > 4:
        _stop(I, _R_TOO_MANY_CONTACTS)
        return pairs, np.int64(0)
    return pairs, n


@inlined_kernel
def _closed_pairs(pairs, n, states):
    """The pairs of pairs[:n] that the solution ``states`` leaves closed, in their order, for
    the start's force problem: (closed, nc, room for their states and for the solution z)."""
    closed = np.empty(n, dtype=np.int64)
    nc = 0
    for i in range(n):
        if states[i] != _SEPARATE:
            closed[nc] = pairs[i]
            nc += 1
    return closed[:nc], nc, np.empty(nc, dtype=np.int64), np.empty(5 + 2 * nc)


@inlined_kernel
def _start_wall(I, md):
    """Starting on one wall: reaching the other one is a leap (return maps)."""
    mask = walls_touched(md)
    if mask == 1 or mask == 2:
        I[LAST_WALL] = 0 if mask == 1 else 1


@kernel
def _start_contacts(P, X, I, md, off):
    """The start's contacts (reference: corners within tolerances.penetration of a wall):
    the impact problem, the force problem and the projection onto the mode."""
    phi, phid, phidd = drive(P, X[T])
    pairs, n = _start_pairs(P, X[XW], X[TH], off, I)
    if n == 0:
        return
    none = np.full(n, -1, dtype=np.int64)
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    out = _solve(P, X, phi, phid, 0.0, pairs, n, none, none, _YES, states, z, I)
    if _unsolved(I, out):
        return
    X[XD] += z[0]
    X[YD] += z[1]
    X[THD] += z[2]
    closed, nc, st2, z2 = _closed_pairs(pairs, n, states)
    if nc == 0:
        return
    out = _solve(P, X, phi, phid, phidd, closed, nc, none, none, _NO, st2, z2, I)
    if _unsolved(I, out):
        return
    _add_closed(md, closed, nc, st2)
    # the run's energy bookkeeping starts after this start-up projection
    _enter(P, X, phi, phid, md)
    _start_wall(I, md)


@kernel
def _accumulate(S, base, v):
    """Welford's running count, mean and M2, with min, max and last, of the values v."""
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


# the leap table's running state (metrics.leap_table, in one pass)
(LT_WALL, LT_HAVE, LT_T, LT_Y, LT_LIFT, LT_LTH, LT_LY, LT_ROWS) = range(8)


@kernel
def _leap_summary(P, X, S, LT, transient, true_impact, w_hit, lift_wall):
    """Leaps start and end at impacts on alternate walls; theta_trans and the flight rise
    come from the last moment before each that the robot took off (``lift_wall`` >= 0)."""
    phi = drive(P, X[T])[0]
    ycom = com_y(P, X[YW], X[TH], phi)
    if true_impact:
        if LT[LT_WALL] < 0 or w_hit != LT[LT_WALL]:
            if LT[LT_HAVE] > 0:
                LT[LT_ROWS] += 1
                S[0] = LT[LT_ROWS]
                if LT[LT_ROWS] > transient:
                    lifted = LT[LT_LIFT] > 0
                    _accumulate(S, _DY, ycom - LT[LT_Y])
                    _accumulate(S, _LEAP_TIME, X[T] - LT[LT_T])
                    _accumulate(S, _THETA_TRANS, LT[LT_LTH] if lifted else math.nan)
                    _accumulate(S, _FLIGHT_RISE, (ycom - LT[LT_LY]) if lifted else math.nan)
            LT[LT_HAVE] = 1.0
            LT[LT_T] = X[T]
            LT[LT_Y] = ycom
            LT[LT_LIFT] = 0.0
        LT[LT_WALL] = w_hit
    if lift_wall >= 0:
        LT[LT_LIFT] = 1.0
        LT[LT_LTH] = (1.0 if lift_wall == 1 else -1.0) * X[TH]
        LT[LT_LY] = ycom


@kernel
def _bad_start(P, x, th, aux):
    """True when a corner starts beyond a wall at (x, theta) (aux: the worst corner, wall, gap)."""
    gaps = np.empty(8)
    _gaps(P, x, th, gaps)
    worst = np.int64(0)
    for k in range(8):
        if gaps[k] < gaps[worst]:
            worst = k
    if gaps[worst] < -P[PENETRATION]:
        aux[0], aux[1], aux[2] = worst // 2, worst % 2, gaps[worst]
        return True
    return False


@kernel
def _missed(P, x, th, md, aux):
    """A corner outside the channel at (x, theta) that is not in contact: a missed event (aux
    as above)."""
    gaps = np.empty(8)
    _gaps(P, x, th, gaps)
    for k in range(8):
        if find_pair(md, k) < 0 and gaps[k] < -P[PENETRATION]:
            aux[0], aux[1], aux[2] = k // 2, k % 2, gaps[k]
            return True
    return False


@kernel
def _lift_wall(md_before, md, guard):
    """The wall the robot took off from at this event (-1: it did not go into flight)."""
    if n_contacts(md) > 0:
        return -1
    if guard < 8:
        return guard % 2
    last = -1
    for i in range(n_contacts(md_before)):
        last = pair_of(md_before, i) % 2
    return last


# the carry's layout, the reference's too (dynaclimb.simulation.carry)
C_HAS, C_MD, C_OFF, C_MUTED, C_WEDGED = cy.HAS, cy.MODE, cy.RELEASE, cy.MUTED, cy.WEDGED
C_LAST_WALL, C_YTHR, C_N_RING, C_RING = cy.LAST_WALL, cy.FALL_LEVEL, cy.N_RING, cy.RING
assert cy.MODE_SLOTS == MODE_SIZE


def carry_size(P) -> int:
    """Floats of a run's carry for the packed parameters ``P``."""
    return cy.size(int(P[CHATTER_N]))


@kernel
def _restore(carry, X, I, md, off, muted, ring, WEDGED=WEDGED, YTHR=YTHR):
    """The carried run's state into this run's (``run``'s ``carry``); WEDGED and YTHR are the
    wedge timer's and the fall level's places in the run's X (the servo loop's differ)."""
    for i in range(MODE_SIZE):
        md[i] = np.int64(carry[C_MD + i])
    off[:] = carry[C_OFF:C_OFF + 8]
    for i in range(4):
        muted[i] = carry[C_MUTED + i] != 0.0
    X[WEDGED], X[YTHR] = carry[C_WEDGED], carry[C_YTHR]
    I[LAST_WALL], I[N_RING] = np.int64(carry[C_LAST_WALL]), np.int64(carry[C_N_RING])
    ring[:] = carry[C_RING:C_RING + ring.shape[0]]


@kernel
def _save(carry, X, I, md, off, muted, ring, WEDGED=WEDGED, YTHR=YTHR):
    """This run's state at its end into ``carry``, for a run that goes on from there
    (WEDGED, YTHR: :func:`_restore`'s)."""
    carry[C_HAS] = 1.0
    for i in range(MODE_SIZE):
        carry[C_MD + i] = float(md[i])
    carry[C_OFF:C_OFF + 8] = off
    for i in range(4):
        carry[C_MUTED + i] = 1.0 if muted[i] else 0.0
    carry[C_WEDGED], carry[C_YTHR] = X[WEDGED], X[YTHR]
    carry[C_LAST_WALL], carry[C_N_RING] = float(I[LAST_WALL]), float(I[N_RING])
    carry[C_RING:C_RING + ring.shape[0]] = ring


@kernel
def _sample_capacity(P, t0, t_end):
    """Rows for the dense samples of a run to t_end: one per tolerances.sample_dt and a
    margin for the segment ends.  Growing the buffer by doubling instead copied every row
    about twice and touched twice its final memory (page faults), a quarter of a recorded
    run's time; rows never written cost nothing (np.empty maps untouched pages)."""
    span = t_end - t0
    if not (span < 1e9):
        return 256
    periods = span * P[OMEGA] / (2.0 * math.pi)
    rows = span / P[SAMPLE_DT] + 16.0 * periods + 256.0
    return int(min(rows, 4194304.0))


# The run loop's steps shared with the servo loop (servo_loop.run_servo), inlined: they run
# once a segment, and a call that LLVM does not inline would add the reference counts of
# its array arguments there (jit.inlined_kernel).  WEDGED is the wedge timer's place in the
# caller's X (the servo loop's differs); the time is X[T] in both.

# what the run loop does after a segment (_segment_end)
_GO_ON, _END, _RESET = np.int64(0), np.int64(1), np.int64(2)


@inlined_kernel
def _note_mode(modes, I, md):
    """Keep the mode's code in first-appearance order."""
    code = mode_code(md)
    for i in range(I[N_MODES]):
        if modes[i] == code:
            return
    if I[N_MODES] < modes.shape[0]:
        modes[I[N_MODES]] = code
        I[N_MODES] += 1


@inlined_kernel
def _segment_stop(P, X, md, t_end, WEDGED):
    """Where the next segment must stop: (t_stop, jam, t_brk, at_break).  A wedge (both walls
    touched) jams at its start (X[WEDGED]) + jam_time; a drive blend's end (a controller's
    join) is a kink in phi_dddot, so the integration stops there and goes on after it, so
    that no step spans it (the reference's drive_kink)."""
    t_stop, jam = t_end, math.inf
    if walls_touched(md) == 3:
        if X[WEDGED] != X[WEDGED]:
            X[WEDGED] = X[T]
        jam = X[WEDGED] + P[JAMT]
        t_stop = min(t_stop, jam)
    else:
        X[WEDGED] = math.nan
    t_brk = P[BT0] + P[BT]
    at_break = P[BT] > 0.0 and X[T] < t_brk < t_stop
    if at_break:
        t_stop = t_brk
    return t_stop, jam, t_brk, at_break


@inlined_kernel
def _segment_end(I, aux, guard, t, t_brk, at_break, missed, jam, wedged, off):
    """What follows a segment that ended at t with ``guard`` (-1: none fired): _GO_ON in the
    same mode (a blend's end reached), _END of the run (its status set: a missed event
    (``missed``, the caller's _missed, whose state it has), a jam, a fall, the top, or t_end),
    or _RESET at the guard, whose firing spends the release offsets of the last reset (a stop
    at t_end keeps them, for a carried run to go on with)."""
    if I[STATUS_I] != OK:
        return _END
    if missed:
        I[STATUS_I], I[REASON_I] = LEFT_CHANNEL, 1
        return _END
    if guard == -1 and at_break and t >= t_brk:
        return _GO_ON
    if guard == -1:
        if jam < math.inf and t >= jam - 1e-12:
            I[STATUS_I] = JAMMED
            aux[0] = wedged
        return _END
    if guard == FALL:
        I[STATUS_I] = FELL
        return _END
    if guard == TOP:
        I[STATUS_I], I[REASON_I] = LEFT_CHANNEL, 2
        return _END
    off[:] = 0.0
    return _RESET


@inlined_kernel
def _ends(P, I, aux, ring, n_window, max_events, leaps):
    """The ends checked after every reset (reference._ends_after_event): chattering (aux[0]
    the span of the window's events), the event cap, the leaps asked for.  True when the run
    ends."""
    if I[N_RING] >= n_window:
        span = ring[(I[N_RING] - 1) % n_window] - ring[(I[N_RING] - n_window) % n_window]
        if span < P[CHATTER_WIN]:
            I[STATUS_I] = CHATTERING
            aux[0] = span
            return True
    if I[N_EVENTS] >= max_events:
        I[STATUS_I] = MAX_EVENTS
        return True
    return leaps >= 0 and I[N_LEAPS] >= leaps


@kernel
def run(P, start, leaps, t_end, want_events, want_samples, transient, max_events,
        stop_at_left_landing=False, carry=None):
    """Simulate from ``start`` = (x, y, theta, x_dot, y_dot, theta_dot, t0).

    ``leaps`` < 0 means no leap limit; ``max_events`` caps the event count (the reference's
    tolerances.max_events; inf for streaming).  ``stop_at_left_landing`` ends the run right
    after the first impact on the left wall that sticks (the return map's landing).  Returns
    (status, reason, aux, t, q, qd, leaps, events, nfev, EV, n_events_kept, SM, n_samples,
    modes (first-appearance order of the mode codes, padded with -9), S); aux[5] and aux[6]
    hold the run's motor and friction work (J) from its start-up projection on.

    ``carry`` (optional, :func:`carry_size` floats) makes runs resumable: when it holds a
    run's state (``carry[0] == 1``, written by the run that stopped at ``start``), the run
    goes on in that run's mode, release offsets, muted guards, wedge timer, last impact
    wall, fall level and chatter window instead of classifying the start's contacts anew;
    at its end the run writes its own state there.  So a run stopped at t_end and resumed
    from its end state with its carry is the uninterrupted run.
    """
    EV = np.empty((16 if want_events else 1, EVENT_COLS))
    SM = np.empty((_sample_capacity(P, start[6], t_end) if want_samples else 1, SAMPLE_COLS))
    n_ev = np.int64(0)
    n_sm = np.int64(0)
    S = np.zeros(SUMMARY_SIZE)
    LT = np.zeros(8)
    LT[LT_WALL] = -1.0
    aux = np.zeros(7)
    modes = np.full(64, -9, dtype=np.int64)
    X = np.zeros(14)
    I = np.zeros(8, dtype=np.int64)
    I[LAST_WALL] = -1
    X[XW], X[YW], X[TH], X[XD], X[YD], X[THD], X[T] = start[0], start[1], start[2], start[3], start[4], \
        start[5], start[6]
    X[WEDGED] = math.nan
    X[YTHR] = com_y(P, X[YW], X[TH], drive(P, X[T])[0]) - P[FALL_D]
    if _bad_start(P, X[XW], X[TH], aux):
        q, qd = _qvec(X, 0.0, 0.0)
        return (BAD_START, 0, aux, X[T], q, qd, 0, 0, 0, EV, 0, SM, 0, modes, S)
    md = new_mode()
    md_before = new_mode()
    off = np.zeros(8)
    muted = np.zeros(4, dtype=np.bool_)
    n_window = int(P[CHATTER_N])
    ring = np.empty(n_window)
    if carry is not None and carry[C_HAS] == 1.0:
        _restore(carry, X, I, md, off, muted, ring)
    else:
        _start_contacts(P, X, I, md, off)
    nfev = np.int64(0)
    while I[STATUS_I] == OK and X[T] < t_end:
        _note_mode(modes, I, md)
        t_stop, jam, t_brk, at_break = _segment_stop(P, X, md, t_end, WEDGED)
        guard, nf, SM, n_sm = _segment(P, X, I, md, t_stop, off, muted, want_samples, SM, n_sm)
        nfev += nf
        missed = I[STATUS_I] == OK and _missed(P, X[XW], X[TH], md, aux)
        then = _segment_end(I, aux, guard, X[T], t_brk, at_break, missed, jam, X[WEDGED], off)
        if then == _GO_ON:
            continue  # the same mode on, its release offsets kept
        if then == _END:
            break
        copy_mode(md, md_before)
        true_impact = False
        if guard < 8:
            EV, n_ev, true_impact = _on_gap(P, X, I, md, guard, off, EV, n_ev, want_events)
        else:
            EV, n_ev = _on_contact(P, X, I, md, guard, muted, off, EV, n_ev, want_events)
        if I[STATUS_I] != OK:
            break
        ring[I[N_RING] % n_window] = X[T]
        I[N_RING] += 1
        _leap_summary(P, X, S, LT, transient, true_impact, guard % 2, _lift_wall(md_before, md, guard))
        if (stop_at_left_landing and true_impact and guard % 2 == 0 and n_contacts(md) == 1
                and state_of(md, 0) == _STICK):
            break
        if _ends(P, I, aux, ring, n_window, max_events, leaps):
            break
    phi, phid, _ = drive(P, X[T])
    q, qd = _qvec(X, phi, phid)
    aux[3] = n_window
    aux[4] = I[N_PAINLEVE]
    aux[5], aux[6] = X[WM], X[WF]  # the run's motor and friction work (J)
    if carry is not None:
        _save(carry, X, I, md, off, muted, ring)
    return (I[STATUS_I], I[REASON_I], aux, X[T], q, qd, I[N_LEAPS], I[N_EVENTS], nfev, EV, n_ev, SM, n_sm,
            modes, S)
