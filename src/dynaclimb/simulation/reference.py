"""The event-driven hybrid simulator: flight, impact, stance, lift-off, two-point contact.

:mod:`dynaclimb.model.modes` gives each contact mode its vector field and guards; this module
integrates a mode until a guard's zero (scipy DOP853, events located by root finding on
its dense output), applies the reset -- the impact map at an impact, a new solve of the
contact complementarity problem at a lift-off or stick/slip change -- and goes on in the
next mode, recording samples and the event log.

Outcomes are statuses, not exceptions: see :class:`dynaclimb.trajectory.Status`.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from dynaclimb.model import contact as ct
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.model.modes import TOUCH_GAP, ModeSystem, mode_label
from dynaclimb.params import ClimberParams, ParameterError
from dynaclimb.trajectory import Event, Status, Trajectory

__all__ = ["simulate", "initial_state"]



def initial_state(params: ClimberParams) -> tuple[float, np.ndarray, np.ndarray]:
    """(t0, q, q_dot) of the start (:func:`dynaclimb.model.rules.start_state`)."""
    return rules.start_state(params)


@dataclass
class _Recorder:
    """Collects the dense samples of all segments."""

    enabled: bool

    def __post_init__(self) -> None:
        self.rows: list[tuple] = []

    def add(self, t, q, qd, mode_index, forces, tau, T, V, w_motor, w_fric, loss) -> None:
        if self.enabled:
            self.rows.append((t, q, qd, mode_index, forces, tau, T, V, w_motor, w_fric, loss))


def simulate(params: ClimberParams, *, leaps: int | None = 40, t_end: float | None = None,
             record: bool = True) -> Trajectory:
    """Simulate the climber from ``params.start`` with scipy's DOP853 (the reference engine).

    Parameters
    ----------
    params : ClimberParams
        Validated parameters (robot, channel, gravity, drive, contact, start, tolerances).
    leaps : int or None
        Stop after this many leaps (impacts on the wall opposite the previous impact).
    t_end : float or None
        Stop at this time (s).  Default: (leaps + 10) forcing periods, or 20 periods.
    record : bool
        Keep dense samples (every ``tolerances.sample_dt`` and at every event).  Without
        them the trajectory holds the event log and the status only.
    Returns
    -------
    Trajectory
        Its ``status`` says how the run ended; it never raises for a physical outcome.
        A start with a corner outside the channel raises :class:`ParameterError`.
    """
    sim = ModeSystem(params)
    tol = sim.tol
    t, q, qd = initial_state(params)
    gaps0 = ct.gap(q, sim.robot, sim.d)
    if np.any(gaps0 < -tol.penetration):
        c, w = np.unravel_index(np.argmin(gaps0), gaps0.shape)
        raise ParameterError(
            f"start: corner {model.CORNERS[c]} is {-gaps0[c, w]:.3g} m beyond the {model.WALLS[w]} "
            f"wall; allowed: every corner inside the channel |x| <= d/2 = {sim.d / 2:g} m")
    if t_end is None:
        t_end = rules.default_t_end(params, leaps)
    wall_clock = _time.perf_counter()

    rec = _Recorder(record)
    modes: list[str] = []
    events: list[Event] = []
    w_motor = w_fric = loss = 0.0
    y_com0 = model.com(q, sim.robot)[1]
    n_leaps = 0
    last_impact_wall: int | None = None
    event_times: list[float] = []
    painleve_marks: list[int] = []  # large-mu resolutions so far, after each event
    nfev = 0
    status, message = Status.COMPLETED, ""

    # initial contacts: corners touching a wall at the start
    pairs0 = [(int(c), int(w)) for c, w in zip(*np.nonzero(np.abs(gaps0) <= tol.penetration))]
    contacts: tuple[ct.ContactPoint, ...] = ()
    if pairs0:
        imp = sim.solve_impulse(q, qd, pairs0, {})
        if not imp.ok:
            status, message = Status.INCONSISTENT, imp.message
        else:
            qd = qd + imp.qdd_or_dqd
            phi_ddot = sim.drive.phi(t)[2]
            sol = sim.solve_force(q, qd, phi_ddot, [(c.corner, c.wall) for c in imp.contacts], {})
            if not sol.ok:
                status, message = Status.INCONSISTENT, sol.message
            else:
                contacts = sol.contacts
                # the run's energy bookkeeping starts after this start-up projection
                qd = _enter_mode(sim, q, qd, contacts)[0]
                if contacts and len({c.wall for c in contacts}) == 1:
                    # starting on one wall: reaching the other one is a leap (return maps)
                    last_impact_wall = contacts[0].wall
    release_gaps: dict[tuple[int, int], float] = {
        (int(c), int(w)): float(gaps0[c, w]) for c, w in zip(*np.nonzero(np.abs(gaps0) <= 1e-9))}
    wedged_since: float | None = None
    muted: set[tuple[int, int]] = set()  # lift-off guards switched off in the current mode

    def mode_index(label: str) -> int:
        if label not in modes:
            modes.append(label)
        return modes.index(label)

    while status is Status.COMPLETED and t < t_end:
        label = mode_label(contacts)
        mi = mode_index(label)
        closed = {(c.corner, c.wall) for c in contacts}
        walls = {c.wall for c in contacts}
        if len(walls) == 2:
            wedged_since = t if wedged_since is None else wedged_since
        else:
            wedged_since = None
        t_stop = t_end
        jam_deadline = None
        if wedged_since is not None:
            jam_deadline = wedged_since + tol.jam_time * sim.period
            t_stop = min(t_stop, jam_deadline)

        dyn, rhs = sim.vector_field(contacts)
        guards = sim.guards(contacts, dyn, release_gaps, muted, y_com0)
        kinds = [g.kind for g in guards]
        events_fns = [g.for_solve_ivp() for g in guards]

        s0 = np.array([q[0], q[1], q[2], qd[0], qd[1], qd[2], w_motor, w_fric])
        t_seg = t
        try:
            with warnings.catch_warnings():
                # a trial stage in a singular sliding state gives NaN, which makes DOP853
                # reject and shrink the step (scipy warns about the NaN as it does so)
                warnings.filterwarnings("ignore", category=RuntimeWarning, module="scipy.integrate")
                sol = solve_ivp(rhs, (t, t_stop), s0, method="DOP853", rtol=tol.rtol, atol=tol.atol,
                                events=events_fns, dense_output=True,
                                max_step=sim.period * tol.max_step)
        except Exception as exc:  # a failed linear solve or a NaN from a degenerate mode
            status, message = Status.SOLVER_ERROR, f"integrator failed in {label} at t={t:.6g} s: {exc}"
            break
        nfev += sol.nfev
        if sol.status == -1:
            status, message = Status.SOLVER_ERROR, f"integrator failed in {label}: {sol.message}"
            break
        fired = [(te[0], j) for j, te in enumerate(sol.t_events) if len(te)]
        if fired:
            t_ev, j = min(fired)
            s_ev = sol.y_events[j][0]
        else:
            t_ev, j, s_ev = sol.t[-1], None, sol.y[:, -1]
        dip = _first_dip(sol, guards, t, t_ev, sim.period / _DIP_GRID)
        if dip is not None:
            t_ev, j = dip
            s_ev = sol.sol(t_ev)

        if rec.enabled:
            k0 = math.floor(t_seg / tol.sample_dt) + 1
            k1 = math.ceil(t_ev / tol.sample_dt)
            grid = [t_seg] + [k * tol.sample_dt for k in range(k0, k1)] + [t_ev]
            for tt in grid:
                ss = sol.sol(tt) if tt != t_ev else s_ev
                q_, qd_, qdd, tau, lam = sim.dynamics(tt, ss, contacts)
                rec.add(tt, q_, qd_, mi, sim.forces_world(contacts, lam), tau,
                        model.kinetic_energy(q_, qd_, sim.robot),
                        model.potential_energy(q_, sim.robot, sim.g), ss[6], ss[7], loss)

        t = float(t_ev)
        q, qd, phi_ddot = sim.full_state(t, s_ev)
        w_motor, w_fric = float(s_ev[6]), float(s_ev[7])
        release_gaps = {}

        # a missed event: a corner outside the channel
        gaps = ct.gap(q, sim.robot, sim.d)
        for c in range(4):
            for w in range(2):
                if (c, w) not in closed and gaps[c, w] < -tol.penetration:
                    status = Status.LEFT_CHANNEL
                    message = rules.message_missed_contact(model.CORNERS[c], model.WALLS[w], -gaps[c, w], t)
        if status is not Status.COMPLETED:
            break

        if j is None:
            if jam_deadline is not None and t >= jam_deadline - 1e-12:
                status = Status.JAMMED
                message = rules.message_jammed(label, wedged_since, tol.jam_time)
            break

        kind = kinds[j]
        q_before, qd_before = q.copy(), qd.copy()
        if kind[0] == "fall":
            status = Status.FELL
            message = rules.message_fell(tol.fall_distance, t)
            break
        if kind[0] == "top":
            status = Status.LEFT_CHANNEL
            message = rules.message_left_top(params.channel.height, t)
            break

        previous = {(c.corner, c.wall): c.state for c in contacts}
        if kind[0] == "gap":
            _, c, w = kind
            # every corner already touching takes part: a flat landing closes two gaps at once
            closed_k = np.array([2 * cp.corner + cp.wall for cp in contacts] + [-1] * (4 - len(contacts)))
            joined = np.empty(9, dtype=np.int64)
            n_join = rules.joining_pairs(ct.gap(q, sim.robot, sim.d).ravel(), closed_k, 2 * c + w,
                                         TOUCH_GAP, TOUCH_GAP, joined)
            pairs = [(int(k) // 2, int(k) % 2) for k in joined[:n_join]]
            vn = ct.contact_kinematics(q, qd, sim.robot, c, w)[1][0]
            imp = sim.solve_impulse(q, qd, pairs, previous)
            if not imp.ok:
                status, message = Status.INCONSISTENT, f"impact at t={t:.6g} s: {imp.message}"
                break
            qd_after = qd + imp.qdd_or_dqd
            qd_mid = 0.5 * (qd + qd_after)
            impact_loss = 0.0
            total_impulse = np.zeros(2)
            for cp, lam in zip(imp.contacts, imp.wall_forces):
                vm = ct.contact_kinematics(q, qd_mid, sim.robot, cp.corner, cp.wall)[1]
                impact_loss -= float(lam @ vm)
                if (cp.corner, cp.wall) == (c, w):
                    total_impulse = ct.world_force(w, lam)
            tau_impulse = imp.tau
            w_motor += imp.tau * qd[3]
            loss += impact_loss
            # corners that rebound faster than zeno_velocity separate; the rest stay closed
            # (every touching corner, not only those the impulse problem closed: one that
            # needed no impulse may still need a force, as a body lying flat on a wall does)
            keep = []
            for cc, ww in pairs:
                vn_after = ct.contact_kinematics(q, qd_after, sim.robot, cc, ww)[1][0]
                if vn_after <= tol.zeno_velocity:
                    keep.append((cc, ww))
                else:
                    release_gaps[(cc, ww)] = float(ct.gap(q, sim.robot, sim.d)[cc, ww])
            states = {(cp.corner, cp.wall): cp.state for cp in imp.contacts}
            qd = qd_after
            sol_f = sim.solve_force(q, qd, phi_ddot, keep, states)
            if not sol_f.ok:
                status, message = Status.INCONSISTENT, f"after impact at t={t:.6g} s: {sol_f.message}"
                break
            new_contacts = sol_f.contacts
            # a corner that touched at rest but that the force problem leaves open must
            # not fire its gap guard again at this same instant (an endless touchdown)
            kept_now = {(cp.corner, cp.wall) for cp in new_contacts}
            gaps_after = ct.gap(q, sim.robot, sim.d)
            for pair in pairs:
                if pair not in kept_now and pair not in release_gaps:
                    release_gaps[pair] = float(gaps_after[pair])
            qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
            tau_impulse += rest_tau
            impact_loss += rest_loss
            w_motor += rest_tau * qd[3]
            loss += rest_loss
            true_impact = vn < -tol.zeno_velocity
            events.append(Event(t, "impact" if true_impact else "touchdown", model.CORNERS[c],
                                model.WALLS[w], tuple(q_before), tuple(qd_before), tuple(q),
                                tuple(qd), tuple(total_impulse), float(tau_impulse), impact_loss,
                                mode_label(new_contacts)))
            if true_impact:
                if last_impact_wall is not None and w != last_impact_wall:
                    n_leaps += 1
                last_impact_wall = w
            event_times.append(t)  # touchdowns too: a storm of them is chattering
        else:
            pairs = [(cp.corner, cp.wall) for cp in contacts]
            # at a guard's zero both neighbouring states are consistent to round-off: prefer
            # the one the guard is crossing into, or the mode would be re-entered forever
            cp_ev = contacts[kind[1]]
            pair_ev = (cp_ev.corner, cp_ev.wall)
            prefer = dict(previous)
            if kind[0] == "liftoff":
                prefer[pair_ev] = ct.SEPARATE
            elif kind[0] == "slip_onset":
                lam_t = sim.dynamics(t, s_ev, contacts)[4][kind[1], 1]
                prefer[pair_ev] = ct.SLIP_DOWN if lam_t > 0 else ct.SLIP_UP
            else:
                prefer[pair_ev] = ct.STICK
            sol_f = sim.solve_force(q, qd, phi_ddot, pairs, prefer)
            wedged = len({cp.wall for cp in contacts}) == 2
            if sol_f.ok and sol_f.contacts == contacts:
                if wedged and kind[0] == "liftoff":
                    # a wedge's wall forces are indeterminate: a squeeze along the line of
                    # its two corners keeps every normal force positive, so a least-norm
                    # force reaching zero is no lift-off while separating is inconsistent;
                    # the wedge holds (self-locking) and this guard is muted in the mode
                    muted.add(pair_ev)
                else:
                    # the guard's zero left the mode unchanged: the state being left must go
                    sol_f = sim.solve_force(q, qd, phi_ddot, pairs, prefer,
                                            forbid={pair_ev: cp_ev.state})
            if not sol_f.ok:
                status, message = Status.INCONSISTENT, f"at t={t:.6g} s in {label}: {sol_f.message}"
                break
            new_contacts = sol_f.contacts
            qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
            w_motor += rest_tau * qd[3]
            loss += rest_loss
            kept = {(cp.corner, cp.wall) for cp in new_contacts}
            for cp in contacts:
                pair = (cp.corner, cp.wall)
                if pair not in kept:
                    release_gaps[pair] = float(ct.gap(q, sim.robot, sim.d)[cp.corner, cp.wall])
                    events.append(Event(t, "liftoff", model.CORNERS[cp.corner], model.WALLS[cp.wall],
                                        tuple(q), tuple(qd), tuple(q), tuple(qd),
                                        mode_after=mode_label(new_contacts)))
            for cp in new_contacts:
                if previous.get((cp.corner, cp.wall)) not in (None, cp.state):
                    events.append(Event(t, "stick" if cp.state == ct.STICK else "slip",
                                        model.CORNERS[cp.corner], model.WALLS[cp.wall],
                                        tuple(q), tuple(qd), tuple(q), tuple(qd),
                                        mode_after=mode_label(new_contacts)))
            event_times.append(t)
        if new_contacts != contacts:
            muted = set()
        contacts = new_contacts
        painleve_marks.extend([sim.painleve] * (len(events) - len(painleve_marks)))

        # chattering: many events in a vanishing time
        n_window = int(tol.chatter_impacts)
        if len(event_times) >= n_window and event_times[-1] - event_times[-n_window] < tol.chatter_window:
            status = Status.CHATTERING
            message = rules.message_chattering(n_window, event_times[-1] - event_times[-n_window], t,
                                               mode_label(contacts))
            break
        if len(events) >= tol.max_events:
            status, message = Status.MAX_EVENTS, rules.message_max_events(len(events), t)
            break
        if leaps is not None and n_leaps >= leaps:
            break

    if status is Status.COMPLETED and not message:
        message = rules.message_completed(n_leaps, t - params.start.t0, leaps)
    events.append(Event(t, "end", None, None, tuple(q), tuple(qd), tuple(q), tuple(qd),
                        mode_after=status.value))
    painleve_marks.extend([sim.painleve] * (len(events) - len(painleve_marks)))
    stats = {"nfev": int(nfev), "leaps": n_leaps, "events": len(events),
             "painleve_fallbacks": sim.painleve, "painleve_after_event": painleve_marks,
             "wall_time": _time.perf_counter() - wall_clock}
    return _build(params, rec, modes, events, status, message, stats)


def _enter_mode(sim, q, qd, contacts):
    """Project q_dot onto the mode's velocity constraints: (q_dot, I_tau, energy loss).

    A rebound slower than ``zeno_velocity`` (which ends a Zeno series of bounces) or
    round-off leaves a closed corner with a tiny velocity that the mode's acceleration
    constraint would keep forever, so the corner would drift off the wall.
    """
    if not contacts:
        return qd, 0.0, 0.0
    dqd, tau, lam = ct.project_velocities(q, qd, sim.robot, contacts, sim.mu)
    mid = qd + 0.5 * dqd
    loss = -sum(float(l @ ct.contact_kinematics(q, mid, sim.robot, c.corner, c.wall)[1])
                for c, l in zip(contacts, lam))
    return qd + dqd, tau, loss


_DIP_GRID = 4000
"""Grid points per forcing period on which the gap guards are scanned between steps."""


def _first_dip(sol, guards, t0: float, t1: float, spacing: float):
    """(t, guard index) of the first zero of a gap guard that the step-wise event
    detection missed: a corner that enters a wall and leaves it again inside one
    integrator step.  None when there is none before ``t1``.

    scipy only compares a guard's signs at the ends of each step.  The gap guards are
    cheap, so they are evaluated on a grid of the dense output (``spacing`` s); a dip
    shallower than about a * spacing^2 / 8 (1e-8 m for paper-sim) can still go unseen.
    """
    scanned = [(i, g) for i, g in enumerate(guards) if g.vectorized is not None]
    if not scanned or t1 <= t0:
        return None
    n = max(2, int(math.ceil((t1 - t0) / spacing)) + 1)
    ts = np.linspace(t0, t1, n)
    S = sol.sol(ts)
    best = None
    for i, g in scanned:
        vals = g.vectorized(ts, S)
        neg = np.flatnonzero(vals[1:] < 0.0)
        if neg.size == 0:
            continue
        k = int(neg[0]) + 1
        if vals[k - 1] < 0.0:  # started below zero: not a crossing this guard can see
            continue
        lo, hi = ts[k - 1], ts[k]
        if hi >= t1:
            continue  # the located event already ends the segment there
        root = brentq(lambda tt, fn=g.fn: fn(tt, sol.sol(tt)), lo, hi, xtol=1e-14,
                      rtol=4 * np.finfo(float).eps)
        if best is None or root < best[0]:
            best = (root, i)
    return best


def _build(params, rec, modes, events, status, message, stats) -> Trajectory:
    if rec.rows:
        cols = list(zip(*rec.rows))
        arr = [np.asarray(c, dtype=float) for c in cols]
        t, q, qd, mode, forces, tau, T, V, wm, wf, loss = arr
        mode = mode.astype(int)
    else:
        t = np.zeros(0)
        q = qd = np.zeros((0, 4))
        mode = np.zeros(0, dtype=int)
        forces = np.zeros((0, 4, 2))
        tau = T = V = wm = wf = loss = np.zeros(0)
    return Trajectory(params=params, t=t, q=q, qd=qd, mode=mode, modes=modes, forces=forces,
                      tau=tau, kinetic=T, potential=V, motor_work=wm, friction_work=wf,
                      impact_loss=loss, events=events, status=status, message=message, stats=stats)
