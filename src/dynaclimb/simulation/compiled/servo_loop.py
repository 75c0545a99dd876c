"""The compiled event loop of a servo drive: every mode integrated, the joint's direction a mode.

It follows :func:`dynaclimb.simulation.reference.simulate` with
:class:`~dynaclimb.model.servo_modes.ServoModes` event for event, between the parallel
planes: each mode, flight included, is integrated on the SERVO chart (:mod:`.servo`: the
reference's whole state by the DOP853 driver of :mod:`.integrate`, at the run's rtol and
atol, to the first guard zero); the resets are the reference's -- the impact problem with no
impulse on phi (``complementarity.solve_joint``) and the joint's direction set by the jump
of phi_dot, the force problem with the motor's torque (or a held joint's phi_ddot = 0), the
projection onto the new mode; a lift-off, slip onset or slip stop's force problem with the
preference, exclusion and wedge rules of :mod:`.loop`; at a JOINT guard the new direction
(:func:`.servo.joint_after`), counted as a reversal, hold or release -- and the run's ends.

A decision too close to call (``rules.decide``'s bands, the touch and zeno bands) stops the
loop with status UNSUPPORTED and a :class:`~.reasons.Reason`.  A servo run's state (phi,
phi_dot, the servo's integral, its energies, the current and the joint's direction) does
not fit the reference's start at a landing, so such a run is done on the reference whole
(:func:`dynaclimb.simulation.simulate`).

A run resumes another exactly (the leap stepper's leaps) from that run's end state, its
joint direction (``sign0``) and its carry (:mod:`dynaclimb.simulation.carry`'s layout, as
:func:`.loop.run`'s): the mode, release offsets, muted guards, wedge timer, fall level,
last impact wall and chatter window go on instead of the start's contacts being classified
anew (which would add the projections' round-off at every landing).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled import complementarity as cp
from dynaclimb.simulation.compiled.buffers import EVENT_COLS, SAMPLE_COLS
from dynaclimb.simulation.compiled.charts import JOINT, LIFT0, ONSET0, STOP0
from dynaclimb.simulation.compiled.integrate import GUARD_FIRED, SERVO_COLS, STEP_UNDERFLOW, run_mode
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.kin import com_y, drive
from dynaclimb.simulation.compiled.layout import CHATTER_N, EREST, FALL as FALL_D, FSCALE, MU, OMEGA, ZENO
# the resets' and the run loop's kernels that do not depend on the state's layout, and their constants
from dynaclimb.simulation.compiled.loop import (BAD_START, C_HAS, LAST_WALL, N_EVENTS, N_LEAPS, N_PAINLEVE,
                                                N_RING, OK, REASON_I, STATUS_I, _END, _FORCE_PROBE, _GO_ON,
                                                _KIND_IMPACT, _KIND_TOUCHDOWN, _NO, _R_STEP_UNDERFLOW,
                                                _SEPARATE, _YES, _add_closed, _bad_start, _closed_pairs,
                                                _contact_events, _contact_problem, _count_leap, _ends,
                                                _impact_pairs, _kept, _lifts_at_once, _log_event, _missed,
                                                _note_mode, _prev_states, _release_touched, _restore,
                                                _sample_capacity, _save, _segment_end, _segment_stop,
                                                _solve_again, _start_pairs, _start_wall, _stop, _struck,
                                                _unsolved)
from dynaclimb.simulation.compiled.loop import _impulse_loss as _loss_at
from dynaclimb.simulation.compiled.modeset import (MODE_SIZE, SERVO, add_contact, contacts_of, copy_mode,
                                                   mode_code, n_contacts, new_mode)
from dynaclimb.simulation.compiled.servo import (E_TAU, N_ELECTRICS, N_STATE, PHI, PHI_DOT, electrics,
                                                 joint_after, moving_acceleration)

__all__ = ["run_servo", "JOINT_COUNTS", "servo_sample_cols"]

# the run's scalars: time, impact losses, wedge start, fall level and the joint's direction
(T, LOSS, WEDGED, YTHR, SIGN) = range(5)
# the run's counters: loop.py's (N_LEAPS ... N_MODES), then the joint's events
REVERSALS, HOLDS, RELEASES = 8, 9, 10
JOINT_COUNTS = ("reversals", "holds", "releases")
"""stats["joint_events"]'s keys, in the order of the counts :func:`run_servo` returns."""


def servo_sample_cols() -> int:
    """Columns of a servo run's sample rows (buffers' then integrate.SERVO_COLS)."""
    return SAMPLE_COLS + SERVO_COLS


@kernel
def _qv(S):
    """(q, q_dot) (4 each) of the servo state, phi and phi_dot its own."""
    q = np.empty(4)
    qd = np.empty(4)
    q[0], q[1], q[2], q[3] = S[0], S[1], S[2], S[PHI]
    qd[0], qd[1], qd[2], qd[3] = S[3], S[4], S[5], S[PHI_DOT]
    return q, qd


@kernel
def _pairs(pairs, n):
    return pairs[:n] // 2, pairs[:n] % 2


@kernel
def _torque(P, t, S, sign):
    """The hinge torque of the force problems at (t, S): the motor's, nan for a held joint."""
    if sign == 0.0:
        return math.nan
    E = np.empty(N_ELECTRICS)
    electrics(P, t, S, sign, E)
    return E[E_TAU]


@kernel
def _solve_force(P, S, t, sign, pairs, n, prev, forbid, out_states, z, I):
    """The force problem of ``pairs[:n]`` at the run's state (ServoModes.solve_force: a held
    joint's phi_ddot 0, a moving one's torque the motor's); counts large-mu resolutions."""
    q, qd = _qv(S)
    pc, pw = _pairs(pairs, n)
    out, painleve = cp.solve_joint(P, S[2], S[PHI], qd, 0.0, _torque(P, t, S, sign), pc, pw, prev[:n],
                                   forbid[:n], _NO, P[MU], P[EREST], out_states, z)
    if painleve:
        I[N_PAINLEVE] += 1
    return out


@kernel
def _solve_impulse(P, S, pairs, n, prev, out_states, z, I):
    """The impact problem of ``pairs[:n]``: no impulse on phi (ServoModes.solve_impulse)."""
    q, qd = _qv(S)
    pc, pw = _pairs(pairs, n)
    forbid = np.full(n, -1, dtype=np.int64)
    out, painleve = cp.solve_joint(P, S[2], S[PHI], qd, 0.0, 0.0, pc, pw, prev[:n], forbid, _YES, P[MU],
                                   P[EREST], out_states, z)
    if painleve:
        I[N_PAINLEVE] += 1
    return out


@kernel
def _impulse_loss(P, S, pairs, n, states, z):
    """The energy an impulse z takes at the mean of the velocities before (S) and after."""
    mid = np.empty(4)
    for j in range(3):
        mid[j] = S[3 + j] + 0.5 * z[j]
    mid[3] = S[PHI_DOT] + 0.5 * z[3]
    return _loss_at(P, S[2], mid, pairs, n, states, z)


@kernel
def _jump(S, z):
    """The velocities after the jump z[:4]."""
    S[3] += z[0]
    S[4] += z[1]
    S[5] += z[2]
    S[PHI_DOT] += z[3]


@kernel
def _enter(P, S, sign, md):
    """Project the velocities onto the mode with the joint (reference._enter_mode): (I_tau,
    energy loss)."""
    n = n_contacts(md)
    if n == 0:
        return 0.0, 0.0
    pc, pw, st = contacts_of(md)
    q, qd = _qv(S)
    z = np.empty(5 + 2 * n)
    cp.project_joint(P, S[2], S[PHI], qd, pc, pw, st, P[MU], sign == 0.0, z)
    pairs = 2 * pc + pw
    loss = _impulse_loss(P, S, pairs, n, st, z)
    _jump(S, z)
    return z[4], loss


@kernel
def _joint_moves(X, S):
    """After a velocity jump the joint moves the way phi_dot now points (reference)."""
    if S[PHI_DOT] != 0.0:
        X[SIGN] = math.copysign(1.0, S[PHI_DOT])


@kernel
def _event(EV, n_ev, want, X, S, I, kind, k, qb, qdb, ix, iy, i_tau, i_loss, md):
    """Append one event row (the state after is the run's) and count it."""
    if want:
        qa, qda = _qv(S)
        return _log_event(EV, n_ev, want, X[T], I, kind, k, qb, qdb, qa, qda, ix, iy, i_tau, i_loss, md)
    I[N_EVENTS] += 1
    return EV, n_ev


@kernel
def _impact(P, S, X, I, md, k_hit, pairs, n):
    """The impact problem of an impact's ``pairs[:n]`` and its velocity jump; returns (ok,
    struck impulse x, y, I_tau, loss) and leaves the states to keep in ``pairs``' order in
    the returned array (-1: the impulse opened the pair)."""
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    out = _solve_impulse(P, S, pairs, n, _prev_states(md, pairs, n), states, z, I)
    if _unsolved(I, out):
        return False, 0.0, 0.0, 0.0, 0.0, states
    i_loss = _impulse_loss(P, S, pairs, n, states, z)
    ix, iy = _struck(k_hit, pairs, n, states, z)
    S[6] += z[4] * S[PHI_DOT]
    X[LOSS] += i_loss
    _jump(S, z)
    _joint_moves(X, S)
    return True, ix, iy, z[4], i_loss, states


@kernel
def _on_gap(P, S, X, I, md, k_hit, off, EV, n_ev, want):
    """The reset of a gap guard (reference._on_gap with the servo's joint): the impact
    problem of every touching corner, who stays closed, the force problem, the projection
    onto the new mode, the event.  Returns (EV, n_ev)."""
    gaps = np.empty(8)
    pairs, n, vn = _impact_pairs(P, md, k_hit, S[0], S[1], S[2], S[3], S[4], S[5], I, gaps)
    if I[STATUS_I] != OK:
        return EV, n_ev
    zeno = P[ZENO]
    qb, qdb = _qv(S)
    ok, ix, iy, i_tau, i_loss, states = _impact(P, S, X, I, md, k_hit, pairs, n)
    if not ok:
        return EV, n_ev
    new = _after_impact(P, S, X, I, pairs, n, states, off, gaps)
    if I[STATUS_I] != OK:
        return EV, n_ev
    rest_tau, rest_loss = _enter(P, S, X[SIGN], new)
    _joint_moves(X, S)
    S[6] += rest_tau * S[PHI_DOT]
    X[LOSS] += rest_loss
    true_impact = vn < -zeno
    copy_mode(new, md)
    EV, n_ev = _event(EV, n_ev, want, X, S, I, _KIND_IMPACT if true_impact else _KIND_TOUCHDOWN, k_hit, qb,
                      qdb, ix, iy, i_tau + rest_tau, i_loss + rest_loss, md)
    if true_impact:
        _count_leap(I, k_hit)
    return EV, n_ev


@kernel
def _after_impact(P, S, X, I, pairs, n, states, off, gaps):
    """Who stays closed after an impact's jump (corners that rebound faster than
    zeno_velocity separate) and the force problem of those kept: the new mode."""
    new = new_mode()
    keep, kprev, nk, released = _kept(P, S[0], S[1], S[2], S[3], S[4], S[5], pairs, n, states, off, gaps, I)
    if nk < 0:
        return new
    kst = np.empty(nk, dtype=np.int64)
    if nk > 0:
        zf = np.empty(5 + 2 * nk)
        out = _solve_force(P, S, X[T], X[SIGN], keep, nk, kprev, np.full(nk, -1, dtype=np.int64), kst, zf, I)
        if _unsolved(I, out):
            return new
    _add_closed(new, keep, nk, kst)
    _release_touched(new, pairs, n, released, off, gaps)
    return new


@kernel
def _mode_forces(P, md, sign, t, S, phidd):
    """(q_ddot (4), wall-frame forces (n, 2)) of the mode at (t, S) as the reference's
    ServoModes.mode_forces has them: the motor's torque in ``sign``, or, for a held joint,
    phi_ddot = 0 (``phidd``, the reference's, is the moving joint's feed-forward's)."""
    n = n_contacts(md)
    pc, pw, st = contacts_of(md)
    q, qd = _qv(S)
    z = np.empty(5 + 2 * n)
    held = sign == 0.0
    cp.mode_dynamics_joint(P, S[2], S[PHI], qd, 0.0 if held else phidd, _torque(P, t, S, sign), pc,
                           pw, st, P[MU], z)
    lam = np.empty((n, 2))
    for i in range(n):
        lam[i, 0], lam[i, 1] = z[5 + 2 * i], z[6 + 2 * i]
    return z[:4].copy(), lam


@kernel
def _falling(P, S, X, pairs, n, states, prefer):
    """Mark preferred open every kept contact whose force starts at zero and falls
    (rules.lifts_at_once); True when one did.  As the reference's _release_falling, the
    force one probe later comes from the state moved along its own motion, its joint torque
    taken at the reset's time and servo entries."""
    h = _FORCE_PROBE * 2.0 * math.pi / P[OMEGA]
    t = X[T]
    md = new_mode()
    for i in range(n):
        if states[i] != _SEPARATE:
            add_contact(md, pairs[i], states[i])
    qdd, now = _mode_forces(P, md, X[SIGN], t, S, drive(P, t)[2])
    later_s = S.copy()
    for j in range(3):
        later_s[j] += h * S[3 + j]
        later_s[3 + j] += h * qdd[j]
    later_s[PHI] += h * S[PHI_DOT]
    later_s[PHI_DOT] += h * qdd[3]
    _, later = _mode_forces(P, md, X[SIGN], t, later_s, drive(P, t + h)[2])
    falling = False
    j = 0
    for i in range(n):
        if states[i] != _SEPARATE:
            if _lifts_at_once(now[j, 0], later[j, 0], P[FSCALE]):
                prefer[i] = _SEPARATE
                falling = True
            j += 1
    return falling


@kernel
def _contact_states(P, S, X, I, md, guard, muted):
    """The force problem of a lift-off, slip-onset or slip-stop reset (loop._on_contact's
    rules: prefer the state the guard crosses into, forbid the one left where the mode would
    not change, mute a wedge's lift-off, release falling forces).  Returns (outcome, pairs,
    prev, states)."""
    n = n_contacts(md)
    i_ev = (guard - LIFT0) % 4
    slip_down = False
    if ONSET0 <= guard < STOP0:
        slip_down = _mode_forces(P, md, X[SIGN], X[T], S, 0.0)[1][i_ev, 1] > 0.0
    pairs, prev, prefer = _contact_problem(md, guard, i_ev, slip_down)
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    forbid = np.full(n, -1, dtype=np.int64)
    out = _solve_force(P, S, X[T], X[SIGN], pairs, n, prefer, forbid, states, z, I)
    if _solve_again(out, states, prev, n, md, guard, i_ev, muted, forbid):
        out = _solve_force(P, S, X[T], X[SIGN], pairs, n, prefer, forbid, states, z, I)
    # the reference's _release_falling: the exclusion kept in every solve
    for _ in range(n):
        if out != cp.OK or not _falling(P, S, X, pairs, n, states, prefer):
            break
        out = _solve_force(P, S, X[T], X[SIGN], pairs, n, prefer, forbid, states, z, I)
    return out, pairs, prev, states


@kernel
def _on_contact(P, S, X, I, md, guard, muted, off, EV, n_ev, want):
    """The reset of a lift-off, slip-onset or slip-stop guard (reference._on_contact with the
    servo's joint).  Updates the run's state and ``md``; returns (EV, n_ev)."""
    n = n_contacts(md)
    out, pairs, prev, states = _contact_states(P, S, X, I, md, guard, muted)
    if _unsolved(I, out):
        return EV, n_ev
    new = new_mode()
    _add_closed(new, pairs, n, states)
    rest_tau, rest_loss = _enter(P, S, X[SIGN], new)
    S[6] += rest_tau * S[PHI_DOT]
    X[LOSS] += rest_loss
    q, qd = _qv(S)
    return _contact_events(P, EV, n_ev, want, X[T], S[0], S[2], I, pairs, n, states, prev, q, qd, off, muted,
                           md, new)


@kernel
def _on_joint(P, S, X, I, md, stop):
    """The reset of the JOINT guard (reference._on_joint): at a joint_stop (``stop``) phi_dot
    is 0 and the joint reverses, keeps its direction or is held; at a joint_slip a held
    joint moves the consistent way (where round-off leaves neither, the way the held torque
    pushes).  No velocity jumps, so no event; the counts say what happened."""
    old = X[SIGN]
    t = X[T]
    if stop:
        S[PHI_DOT] = 0.0  # the guard's zero, to round-off
    new = joint_after(P, md, t, S, old if stop else 0.0)
    if not stop and new == 0.0:
        up = moving_acceleration(P, md, t, S, 1.0)
        down = moving_acceleration(P, md, t, S, -1.0)
        new = 1.0 if up >= -down else -1.0
    if new == 0.0:
        I[HOLDS] += 1
    elif old == 0.0:
        I[RELEASES] += 1
    else:
        I[REVERSALS] += 1
    X[SIGN] = new


@kernel
def _start_contacts(P, S, X, I, md, off):
    """The start's contacts (reference._start_contacts with the servo's joint): corners within
    tolerances.penetration of a wall take the impact problem, then the force problem, and
    the velocities are projected onto the mode; the joint keeps the start's direction."""
    pairs, n = _start_pairs(P, S[0], S[2], off, I)
    if n == 0:
        return
    none = np.full(n, -1, dtype=np.int64)
    states = np.empty(n, dtype=np.int64)
    z = np.empty(5 + 2 * n)
    out = _solve_impulse(P, S, pairs, n, none, states, z, I)
    if _unsolved(I, out):
        return
    _jump(S, z)
    closed, nc, st2, z2 = _closed_pairs(pairs, n, states)
    if nc == 0:
        return
    out = _solve_force(P, S, X[T], X[SIGN], closed, nc, none, none, st2, z2, I)
    if _unsolved(I, out):
        return
    _add_closed(md, closed, nc, st2)
    # the run's energy bookkeeping starts after this start-up projection
    _enter(P, S, X[SIGN], md)
    _start_wall(I, md)


@kernel
def _segment(P, S, X, I, md, t_stop, off, muted, record, SM, n_sm):
    """The mode on the SERVO chart to its first guard zero or t_stop: (guard or -1, nfev,
    SM, n_sm); S and the time become those at its end."""
    cf = np.zeros(2)
    cf[0] = X[SIGN]
    outcome, t_ev, guard, y, nf, SM, n_sm = run_mode(P, SERVO, md, cf, S.copy(), X[T], t_stop, off, muted,
                                                     X[YTHR], record, SM, n_sm, 0.0, 0.0, X[LOSS],
                                                     float(mode_code(md)))
    if outcome == STEP_UNDERFLOW:
        _stop(I, _R_STEP_UNDERFLOW)
        return -1, nf, SM, n_sm
    X[T] = t_ev
    S[:] = y
    return guard if outcome == GUARD_FIRED else -1, nf, SM, n_sm


@kernel
def run_servo(P, S0, t0, leaps, t_end, want_events, want_samples, max_events, n_cols, sign0, carry):
    """Simulate a servo drive from the state S0 (:mod:`.servo`'s 16 entries) at t0.

    ``leaps`` < 0 means no leap limit; ``max_events`` caps the events (tolerances.max_events);
    ``n_cols`` is the sample rows' width (:func:`servo_sample_cols`); ``sign0`` is the joint's
    direction at the start (+1, -1, 0 held; nan: the way phi_dot points, a run's start), so
    that a run resumed where another ended (the leap stepper) goes on in its direction even
    where phi_dot is 0; ``carry`` (:func:`.loop.carry_size` floats) is the resumed run's
    carry (``carry[0] == 1``; 0: a fresh start, whose contacts are classified), and the
    run writes its own there at its end (module docstring).  Returns (status,
    reason, aux, t, S, sign, leaps, events, nfev, EV, n_events_kept, SM, n_samples, modes,
    joint counts (REVERSALS, HOLDS, RELEASES)); aux as loop.run's (aux[0] the chatter span
    or the wedge's start, aux[3] the chatter window, aux[4] the large-mu resolutions)."""
    EV = np.empty((16 if want_events else 1, EVENT_COLS))
    SM = np.empty((_sample_capacity(P, t0, t_end) if want_samples else 1, n_cols))
    n_ev = np.int64(0)
    n_sm = np.int64(0)
    aux = np.zeros(7)
    modes = np.full(64, -9, dtype=np.int64)
    S = S0.copy()
    X = np.zeros(5)
    I = np.zeros(11, dtype=np.int64)
    I[LAST_WALL] = -1
    X[T], X[WEDGED] = t0, math.nan
    if sign0 == sign0:
        X[SIGN] = sign0
    else:
        X[SIGN] = 0.0 if S[PHI_DOT] == 0.0 else math.copysign(1.0, S[PHI_DOT])
    X[YTHR] = com_y(P, S[1], S[2], S[PHI]) - P[FALL_D]
    md = new_mode()
    off = np.zeros(8)
    muted = np.zeros(4, dtype=np.bool_)
    n_window = int(P[CHATTER_N])
    ring = np.empty(n_window)
    nfev = np.int64(0)
    if _bad_start(P, S[0], S[2], aux):
        return (BAD_START, 0, aux, X[T], S, X[SIGN], 0, 0, nfev, EV, 0, SM, 0, modes, I[REVERSALS:].copy())
    if carry[C_HAS] == 1.0:
        _restore(carry, X, I, md, off, muted, ring, WEDGED, YTHR)
    else:
        _start_contacts(P, S, X, I, md, off)
    while I[STATUS_I] == OK and X[T] < t_end:
        _note_mode(modes, I, md)
        t_stop, jam, t_brk, at_break = _segment_stop(P, X, md, t_end, WEDGED)
        guard, nf, SM, n_sm = _segment(P, S, X, I, md, t_stop, off, muted, want_samples, SM, n_sm)
        nfev += nf
        missed = I[STATUS_I] == OK and _missed(P, S[0], S[2], md, aux)
        then = _segment_end(I, aux, guard, X[T], t_brk, at_break, missed, jam, X[WEDGED], off)
        if then == _GO_ON:
            continue  # the same mode on, its release offsets kept
        if then == _END:
            break
        if guard == JOINT:
            _on_joint(P, S, X, I, md, X[SIGN] != 0.0)
        else:
            if guard < 8:
                EV, n_ev = _on_gap(P, S, X, I, md, guard, off, EV, n_ev, want_events)
            else:
                EV, n_ev = _on_contact(P, S, X, I, md, guard, muted, off, EV, n_ev, want_events)
            if I[STATUS_I] != OK:
                break
            ring[I[N_RING] % n_window] = X[T]
            I[N_RING] += 1
        if _ends(P, I, aux, ring, n_window, max_events, leaps):
            break
    aux[3] = n_window
    aux[4] = I[N_PAINLEVE]
    _save(carry, X, I, md, off, muted, ring, WEDGED, YTHR)
    return (I[STATUS_I], I[REASON_I], aux, X[T], S, X[SIGN], I[N_LEAPS], I[N_EVENTS], nfev, EV, n_ev, SM,
            n_sm, modes, I[REVERSALS:].copy())


_ = (MODE_SIZE, N_STATE)
