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
from dynaclimb.model.drive import kink_after
from dynaclimb.model.modes import ModeSystem, mode_label
from dynaclimb.model.scene import uses_scene
from dynaclimb.model.scene_modes import SceneModes
from dynaclimb.model.servo_modes import ServoModes
from dynaclimb.params import ClimberParams, ParameterError
from dynaclimb.simulation import carry as cy
from dynaclimb.simulation.error_coords import ErrorCoordinates
from dynaclimb.trajectory import Event, Status, Trajectory

__all__ = ["simulate", "initial_state"]

SERVO_SAMPLES = ("e_int", "electric", "copper", "gear", "joint_friction", "current_state",
                 "phi_ref", "voltage", "terminal_voltage", "current", "tau_ff")
"""The arrays of ``Trajectory.servo`` (a servo drive's samples): the servo's integrated
entries (:mod:`dynaclimb.model.servo_modes`; energies cumulative, J), the reference phi_ref
(rad), the servo's command and the driver's terminal voltage (V), the motor's current (A),
and the feed-forward torque (N m)."""

_PENDULUM = model.BODY_FEATURES.index("bob")
"""Body codes from here on are the pendulum's (bob, rod)."""



def initial_state(params: ClimberParams) -> tuple[float, np.ndarray, np.ndarray]:
    """(t0, q, q_dot) of the start (:func:`dynaclimb.model.rules.start_state`)."""
    return rules.start_state(params)


@dataclass
class _Recorder:
    """Collects the dense samples of all segments."""

    enabled: bool

    def __post_init__(self) -> None:
        self.rows: list[tuple] = []

        self.servo_rows: list[tuple] = []

    def add(self, t, q, qd, mode_index, forces, tau, T, V, w_motor, w_fric, loss) -> None:
        if self.enabled:
            self.rows.append((t, q, qd, mode_index, forces, tau, T, V, w_motor, w_fric, loss))

    def add_servo(self, s: np.ndarray, electrics: dict) -> None:
        """A servo drive's sample: its integrated entries and its electrics."""
        if self.enabled:
            self.servo_rows.append((*s[10:16], *(electrics[k] for k in SERVO_SAMPLES[6:])))


def simulate(params: ClimberParams, *, leaps: int | None = 40, t_end: float | None = None,
             record: bool = True, drive=None, carry: np.ndarray | None = None,
             servo_start: tuple | None = None) -> Trajectory:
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
    drive : dynaclimb.model.drive.DriveSegment or None
        A drive segment in place of ``params.drive`` (a controller's, with its offset and
        blend); the start's phi is the segment's at ``start.t0``.
    carry : numpy.ndarray or None
        A run's carry (:mod:`dynaclimb.simulation.carry`; between the parallel planes
        only): when it holds the state of a run that stopped at ``params.start``, the run
        goes on in that run's mode, release offsets, muted guards, wedge timer, last impact
        wall, fall level and chatter window instead of classifying the start's contacts;
        at its end it writes its own state there (a stop at t_end and a resume is then the
        uninterrupted run).
    servo_start : (numpy.ndarray, float) or None
        A servo drive's state to start from, (s, sign): s the 8 servo entries s[8:16] of
        :mod:`dynaclimb.model.servo_modes` (phi rad, phi_dot rad/s, e_int rad s, electric,
        copper, gear and joint_friction J, current A) in place of phi on its reference and
        zero servo entries, and sign the joint's direction (+1, -1, 0 held); x, y, theta and
        their rates are ``params.start``'s.  How a run that stopped at a landing (the leap
        stepper's) goes on; ``stats["joint_sign"]`` is the direction at the end.
    Returns
    -------
    Trajectory
        Its ``status`` says how the run ended; it never raises for a physical outcome.
        A start with a corner outside the channel raises :class:`ParameterError`.
    """
    sim = mode_system(params)
    t, q, qd = initial_state(params)
    if drive is not None:
        sim.drive = drive
        q[3] = drive.phi(t)[0]
    if params.servo_driven and carry is not None:
        raise ParameterError("carry: not with drive.kind = 'servo' (its servo state is not "
                             "carried); run without a carry")
    resumed = _servo_resumed(params, servo_start, q, qd)
    refusal = sim.start_refusal(q)
    if refusal:
        raise ParameterError(refusal)
    if t_end is None:
        t_end = rules.default_t_end(params, leaps)
    wall_clock = _time.perf_counter()
    run = _Run(sim, t, q, qd, _Recorder(record), sim.com_height(q))
    if params.servo_driven:
        run.servo_x = sim.start_extra()
        sim.joint_sign = sim.sign_of_rate(qd[3])
        if resumed is not None:
            run.servo_x, sim.joint_sign = resumed
        _sync(run)
    sim.rescan_at(q)
    if carry is not None and uses_scene(params):
        raise ParameterError("carry: allowed between the parallel planes only (no [environment], "
                             "gravity.direction = 0); run without a carry")
    if carry is not None and carry[cy.HAS] == 1.0:
        _restore(run, carry)
    else:
        _start_contacts(run)
    while run.status is Status.COMPLETED and run.t < t_end:
        kind = _segment(run, t_end)
        if kind is None:
            break
        if kind[0] in ("rescan", "drive_kink"):
            continue  # the near features were listed again, or the drive's blend ended
        if kind[0] == "feature_change":
            _on_feature_change(run, kind)
            if run.status is Status.COMPLETED and rules.still_changes(run):
                run.fail(Status.INCONSISTENT, rules.message_still(run.still_n, run.t,
                                                                 mode_label(run.contacts)))
                break
            continue
        reset = RESETS[_GUARD_KINDS[kind[0]]]
        reset(run, kind)
        if run.status is not Status.COMPLETED or _ends_after_event(run, leaps):
            break
    if run.status is Status.COMPLETED and not run.message:
        run.message = rules.message_completed(run.n_leaps, run.t - params.start.t0, leaps)
    q, qd = run.q, run.qd
    run.events.append(Event(run.t, "end", None, None, tuple(q), tuple(qd), tuple(q), tuple(qd),
                            mode_after=run.status.value))
    run.mark_painleve()
    if carry is not None:
        _save(run, carry)
    stats = {"nfev": int(run.nfev), "leaps": run.n_leaps, "events": len(run.events),
             "painleve_fallbacks": sim.painleve, "painleve_after_event": run.painleve_marks,
             "wall_time": _time.perf_counter() - wall_clock}
    if params.servo_driven:
        stats["joint_events"] = dict(sim.joint_events)
        stats["servo_end"] = dict(zip(SERVO_SAMPLES[:6], map(float, run.servo_x)))
        stats["joint_sign"] = float(sim.joint_sign)
    traj = _build(params, run.rec, run.modes, run.events, run.status, run.message, stats)
    if params.servo_driven and run.rec.enabled:
        cols = np.asarray(run.rec.servo_rows, dtype=float).reshape(-1, len(SERVO_SAMPLES))
        traj.servo = {k: cols[:, i].copy() for i, k in enumerate(SERVO_SAMPLES)}
    return traj


def _servo_resumed(params: ClimberParams, servo_start, q: np.ndarray, qd: np.ndarray):
    """``simulate``'s ``servo_start`` checked and set: phi and phi_dot into q and qd, and
    (the servo entries s[10:16], the joint's direction) returned; None without one."""
    if servo_start is None:
        return None
    if not params.servo_driven:
        raise ParameterError("servo_start: allowed with drive.kind = 'servo' only; leave it out "
                             "for the prescribed drive")
    s, sign = servo_start
    s = np.asarray(s, dtype=float)
    if s.shape != (8,) or not np.all(np.isfinite(s)) or sign not in (-1.0, 0.0, 1.0):
        raise ParameterError(f"servo_start: allowed (s, sign), s 8 finite numbers (phi ... current) "
                             f"and sign +1, -1 or 0; got s of shape {s.shape} and sign {sign!r}")
    q[3], qd[3] = s[0], s[1]
    return s[2:].copy(), float(sign)


@dataclass
class _Run:
    """The reference run's state between events (SI units; works and losses in J)."""

    sim: ModeSystem
    t: float
    q: np.ndarray
    qd: np.ndarray
    rec: "_Recorder"
    y_com0: float
    contacts: tuple = ()
    w_motor: float = 0.0
    w_fric: float = 0.0
    loss: float = 0.0
    n_leaps: int = 0
    last_impact_wall: int | None = None
    nfev: int = 0
    status: Status = Status.COMPLETED
    message: str = ""
    wedged_since: float | None = None
    events_before: int = 0          # events of the carried runs before this one (chatter count)
    s_ev: np.ndarray | None = None  # the integrated state at the last guard's zero
    label: str = "flight"           # the mode the last segment ran in
    servo_x: np.ndarray | None = None  # a servo drive's entries s[10:16] (servo_modes)

    def __post_init__(self) -> None:
        self.modes: list[str] = []
        self.events: list[Event] = []
        self.event_times: list[float] = []   # guard zeros: a storm of them is chattering
        self.still_t, self.still_n = 0.0, 0  # feature changes in a row at one instant
        self.painleve_marks: list[int] = []  # large-mu resolutions so far, after each event
        self.release_gaps: dict[tuple[int, int], float] = {}
        self.muted: set[tuple[int, int]] = set()  # lift-off guards off in the current mode

    def fail(self, status: Status, message: str) -> None:
        self.status, self.message = status, message

    def mode_index(self, label: str) -> int:
        if label not in self.modes:
            self.modes.append(label)
        return self.modes.index(label)

    def mark_painleve(self) -> None:
        self.painleve_marks.extend([self.sim.painleve] * (len(self.events) - len(self.painleve_marks)))


def mode_system(params: ClimberParams) -> ModeSystem:
    """The modes of a run: between the planes, or in an environment (or under gravity
    not along -y), :class:`~dynaclimb.model.scene_modes.SceneModes`; with a servo drive
    :class:`~dynaclimb.model.servo_modes.ServoModes` (between the planes only)."""
    if params.servo_driven:
        if uses_scene(params):
            raise ParameterError(rules.message_servo_planes_only())
        return ServoModes(params)
    if uses_scene(params):
        return SceneModes(params)
    return ModeSystem(params)


def _sync(run: _Run) -> None:
    """A servo drive's boundary solves read the run's time and servo entries."""
    if run.servo_x is not None:
        run.sim.t_now, run.sim.servo_x_now = run.t, run.servo_x


def _start_contacts(run: _Run) -> None:
    """The start's contacts: corners within tolerances.penetration of a wall take the impact
    problem, then the force problem, and the velocities are projected onto the mode."""
    sim, q = run.sim, run.q
    pairs0 = list(sim.touching_pairs(q, sim.tol.penetration, resolve=True))
    if pairs0:
        imp = sim.solve_impulse(q, run.qd, pairs0, {})
        if not imp.ok:
            run.fail(Status.INCONSISTENT, imp.message)
        else:
            run.qd = run.qd + imp.qdd_or_dqd
            phi_ddot = sim.drive.phi(run.t)[2]
            sol = sim.solve_force(q, run.qd, phi_ddot, [c.key for c in imp.contacts], {})
            if not sol.ok:
                run.fail(Status.INCONSISTENT, sol.message)
            else:
                run.contacts = sol.contacts
                # the run's energy bookkeeping starts after this start-up projection
                run.qd = _enter_mode(sim, q, run.qd, run.contacts)[0]
                if run.contacts and len({c.wall for c in run.contacts}) == 1:
                    # starting on one wall: reaching the other one is a leap (return maps)
                    run.last_impact_wall = run.contacts[0].wall
    run.release_gaps = sim.touching_pairs(q, 1e-9)


def _restore(run: _Run, carry: np.ndarray) -> None:
    """The carried run's state (:mod:`dynaclimb.simulation.carry`) into ``run``."""
    n = int(carry[cy.MODE])
    pairs = [(int(carry[cy.MODE + 1 + 2 * i]), int(carry[cy.MODE + 2 + 2 * i])) for i in range(n)]
    run.contacts = tuple(ct.ContactPoint(k // 2, k % 2, rules.ContactState(state).label)
                         for k, state in pairs)
    # an offset o is the reference's release gap GAP_MARGIN - o (offset max(0, -gap) + GAP_MARGIN)
    run.release_gaps = {(k // 2, k % 2): rules.GAP_MARGIN - float(o)
                        for k, o in enumerate(carry[cy.RELEASE:cy.RELEASE + 8]) if o > 0.0}
    run.muted = {run.contacts[i].key for i in range(n) if carry[cy.MUTED + i] != 0.0}
    wedged, wall = float(carry[cy.WEDGED]), int(carry[cy.LAST_WALL])
    run.wedged_since = None if math.isnan(wedged) else wedged
    run.last_impact_wall = None if wall < 0 else wall
    run.y_com0 = float(carry[cy.FALL_LEVEL]) + run.sim.tol.fall_distance
    n_window, n_all = carry.shape[0] - cy.RING, int(carry[cy.N_RING])
    first = max(0, n_all - n_window)
    run.event_times = [float(carry[cy.RING + i % n_window]) for i in range(first, n_all)]
    run.events_before = first


def _save(run: _Run, carry: np.ndarray) -> None:
    """``run``'s state at its end into ``carry``, for a run that goes on from there."""
    carry[:] = 0.0
    carry[cy.HAS] = 1.0
    carry[cy.MODE] = len(run.contacts)
    for i, cp in enumerate(run.contacts):
        carry[cy.MODE + 1 + 2 * i] = 2 * cp.corner + cp.wall
        carry[cy.MODE + 2 + 2 * i] = _STATE_CODES[cp.state]
        carry[cy.MUTED + i] = 1.0 if cp.key in run.muted else 0.0
    for (c, w), gap in run.release_gaps.items():
        carry[cy.RELEASE + 2 * c + w] = max(0.0, -gap) + rules.GAP_MARGIN
    carry[cy.WEDGED] = math.nan if run.wedged_since is None else run.wedged_since
    carry[cy.LAST_WALL] = -1 if run.last_impact_wall is None else run.last_impact_wall
    carry[cy.FALL_LEVEL] = run.y_com0 - run.sim.tol.fall_distance
    n_window = carry.shape[0] - cy.RING
    n_all = run.events_before + len(run.event_times)
    carry[cy.N_RING] = n_all
    for i in range(max(0, n_all - n_window), n_all):
        carry[cy.RING + i % n_window] = run.event_times[i - run.events_before]


_STATE_CODES = {s.label: int(s) for s in rules.ContactState}
"""A contact state's label ("stick", "slip+", ...) -> its code (rules.ContactState)."""


def _segment(run: _Run, t_end: float):
    """Integrate the current mode to its first guard zero (or t_end, or a wedge's jam
    deadline) and record it.  Returns the guard's kind, or None when the run ends here."""
    sim, tol, contacts = run.sim, run.sim.tol, run.contacts
    label = mode_label(contacts)
    run.label = label
    mi = run.mode_index(label)
    closed = sim.watched_guards(contacts)
    if len({c.wall for c in contacts}) == 2:
        run.wedged_since = run.t if run.wedged_since is None else run.wedged_since
    else:
        run.wedged_since = None
    t_stop, jam_deadline = t_end, None
    if run.wedged_since is not None:
        jam_deadline = run.wedged_since + tol.jam_time * sim.period
        t_stop = min(t_stop, jam_deadline)
    t_kink = kink_after(sim.drive, run.t)
    t_stop = min(t_stop, t_kink)
    dyn, rhs = sim.vector_field(contacts)
    guards = sim.guards(contacts, dyn, run.release_gaps, run.muted, run.y_com0)
    s0 = sim.pack(run)
    t_seg = run.t
    events = [g.for_solve_ivp() for g in guards]
    coords = ErrorCoordinates(sim.drive, sim.joint_sign != 0) if run.servo_x is not None else None
    z0 = s0
    if coords is not None:  # the servo's phi and phi_dot integrated as tracking errors
        rhs, events, z0 = coords.rhs(rhs), [coords.event(e) for e in events], coords.to_error(run.t, s0)
    try:
        with warnings.catch_warnings():
            # a trial stage in a singular sliding state gives NaN, which makes DOP853
            # reject and shrink the step (scipy warns about the NaN as it does so)
            warnings.filterwarnings("ignore", category=RuntimeWarning, module="scipy.integrate")
            sol = solve_ivp(rhs, (run.t, t_stop), z0, method="DOP853", rtol=tol.rtol, atol=tol.atol,
                            events=events, dense_output=True, max_step=sim.period * tol.max_step)
    except Exception as exc:  # a failed linear solve or a NaN from a degenerate mode
        run.fail(Status.SOLVER_ERROR, f"integrator failed in {label} at t={run.t:.6g} s: {exc}")
        return None
    run.nfev += sol.nfev
    if coords is not None and sol.status != -1:
        sol = coords.solution(sol, rhs)
    if sol.status == -1:
        run.fail(Status.SOLVER_ERROR, f"integrator failed in {label}: {sol.message}")
        return None
    fired = [(te[0], j) for j, te in enumerate(sol.t_events) if len(te)]
    if fired:
        t_ev, j = min(fired)
        s_ev = sol.y_events[j][0]
    else:
        t_ev, j, s_ev = sol.t[-1], None, sol.y[:, -1]
    dip = _first_dip(sol, guards, run.t, t_ev, sim.period / _DIP_GRID)
    if dip is not None:
        t_ev, j = dip
        s_ev = sol.sol(t_ev)
    if sim.late_zeros:
        late = _late_zero(sol, guards, run.t, s0, t_ev, s_ev, j)
        if late is not None:
            t_ev, j = late
            s_ev = sol.sol(t_ev)
    _record_segment(run, sol, t_seg, t_ev, s_ev, mi)
    run.t = float(t_ev)
    run.q, run.qd, _ = sim.full_state(run.t, s_ev)
    run.w_motor, run.w_fric = float(s_ev[6]), float(s_ev[7])
    sim.unpack(run, s_ev)
    _sync(run)
    run.s_ev = s_ev
    if j is None and run.t >= t_kink:
        # the drive's blend ended: the same mode goes on, its release offsets kept
        _check_missed_contact(run, closed)
        return ("drive_kink",) if run.status is Status.COMPLETED else None
    if j is not None:
        # a guard fired: the release offsets are spent (a stop at t_end keeps them, for a
        # carried run to go on with)
        run.release_gaps = {}
    if j is not None and guards[j].kind[0] == "rescan":
        sim.rescan_at(run.q)
    _check_missed_contact(run, closed)
    if run.status is not Status.COMPLETED:
        return None
    if j is None:
        if jam_deadline is not None and run.t >= jam_deadline - 1e-12:
            run.fail(Status.JAMMED, rules.message_jammed(label, run.wedged_since, tol.jam_time))
        return None
    return guards[j].kind


def _record_segment(run: _Run, sol, t_seg: float, t_ev: float, s_ev: np.ndarray, mi: int) -> None:
    """The segment's dense samples: its start, every sample_dt, its end."""
    if not run.rec.enabled:
        return
    sim, dt = run.sim, run.sim.tol.sample_dt
    k0 = math.floor(t_seg / dt) + 1
    k1 = math.ceil(t_ev / dt)
    for tt in [t_seg] + [k * dt for k in range(k0, k1)] + [t_ev]:
        ss = s_ev if tt == t_ev else (sol.step_to(tt) if run.servo_x is not None else sol.sol(tt))
        if run.servo_x is not None:
            q_, qd_, qdd, tau, lam, electrics = sim.dynamics_with_electrics(tt, ss, run.contacts)
            run.rec.add_servo(ss, electrics)
        else:
            q_, qd_, qdd, tau, lam = sim.dynamics(tt, ss, run.contacts)
        run.rec.add(tt, q_, qd_, mi, sim.forces_world(run.contacts, lam, q_), tau,
                    sim.energy_kinetic(q_, qd_),
                    sim.potential(q_), ss[6], ss[7], run.loss)


def _check_missed_contact(run: _Run, closed: set) -> None:
    """A corner outside the channel that is not in contact: a missed contact event."""
    message = run.sim.missed_message(run.q, closed, run.t)
    if message:
        run.fail(Status.LEFT_CHANNEL, message)


def _on_fall(run: _Run, kind) -> None:
    """The FALL guard's reset: the run ends, fallen."""
    run.fail(Status.FELL, rules.message_fell(run.sim.tol.fall_distance, run.t))


def _on_top(run: _Run, kind) -> None:
    """The TOP guard's reset: the run ends above the channel."""
    run.fail(Status.LEFT_CHANNEL, rules.message_left_top(run.sim.p.channel.height, run.t))


def _on_gap(run: _Run, kind, struck: tuple | None = None, leaving: tuple | None = None) -> None:
    """The GAP guard's reset: the impact problem of every corner that touches, who stays
    closed, the force problem and the projection onto the new mode, and the event.
    ``struck`` names the struck pair where no guard does (a corner sliding into a notch),
    and ``leaving`` the pair of the segment it slid off, which the force problem then
    prefers open."""
    sim, tol, q, qd = run.sim, run.sim.tol, run.q, run.qd
    if struck is None:
        struck = sim.struck_pair(q, tuple(kind[1:]), qd)
    w = struck[1]
    q_before, qd_before = q.copy(), qd.copy()
    contacts = run.contacts
    previous = {cp.key: cp.state for cp in contacts}
    # every corner already touching takes part: a flat landing closes two gaps at once
    pairs = sim.joining(q, contacts, struck)
    vn = sim.kin(q, qd, struck)[1][0]
    imp = sim.solve_impulse(q, qd, pairs, previous)
    if not imp.ok:
        return run.fail(Status.INCONSISTENT, f"impact at t={run.t:.6g} s: {imp.message}")
    qd_after = qd + imp.qdd_or_dqd
    _joint_moves(run, qd_after)
    qd_mid = 0.5 * (qd + qd_after)
    impact_loss = 0.0
    total_impulse = np.zeros(2)
    for cp, lam in zip(imp.contacts, imp.wall_forces):
        impact_loss -= float(lam @ sim.kin(q, qd_mid, cp.key)[1])
        if cp.key == struck:
            total_impulse = sim.world_force_of(q, struck, lam)
    tau_impulse = imp.tau
    run.w_motor += imp.tau * qd[3]
    run.loss += impact_loss
    # corners that rebound faster than zeno_velocity separate; the rest stay closed
    # (every touching corner, not only those the impulse problem closed: one that
    # needed no impulse may still need a force, as a body lying flat on a wall does)
    keep = []
    for pair in pairs:
        if sim.kin(q, qd_after, pair)[1][0] <= tol.zeno_velocity:
            keep.append(pair)
        else:
            run.release_gaps[sim.guard_key(pair)] = sim.pair_gap(q, pair)
    states = {cp.key: cp.state for cp in imp.contacts}
    if leaving is not None:
        # a corner that slid off a segment's end into a concave vertex leaves that segment
        # when it can (the two segments nearly in line); in a true notch it stays on both
        states[leaving] = ct.SEPARATE
    qd = qd_after
    sol_f = sim.solve_force(q, qd, sim.drive.phi(run.t)[2], keep, states)
    if not sol_f.ok:
        return run.fail(Status.INCONSISTENT, f"after impact at t={run.t:.6g} s: {sol_f.message}")
    new_contacts = sol_f.contacts
    # a corner that touched at rest but that the force problem leaves open must
    # not fire its gap guard again at this same instant (an endless touchdown)
    kept_now = {cp.key for cp in new_contacts}
    for pair in pairs:
        if pair not in kept_now and sim.guard_key(pair) not in run.release_gaps:
            run.release_gaps[sim.guard_key(pair)] = sim.pair_gap(q, pair)
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
    _joint_moves(run, qd)
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    true_impact = vn < -tol.zeno_velocity
    run.events.append(Event(run.t, "impact" if true_impact else "touchdown", *sim.names(struck),
                            tuple(q_before), tuple(qd_before), tuple(q), tuple(qd),
                            tuple(total_impulse), float(tau_impulse + rest_tau), impact_loss + rest_loss,
                            mode_label(new_contacts)))
    if true_impact and struck[0] < _PENDULUM:
        # a leap is the body's, wall to wall: the pendulum's impacts are none
        if run.last_impact_wall is not None and w != run.last_impact_wall:
            run.n_leaps += 1
        run.last_impact_wall = w
    run.event_times.append(run.t)  # touchdowns too: a storm of them is chattering
    _enter(run, new_contacts, qd)


def _on_contact(run: _Run, kind) -> None:
    """The reset of a LIFTOFF, SLIP_ONSET or SLIP_STOP guard: the force problem, preferring
    the state the guard crosses into, the events of the contacts that change."""
    sim, q, qd, contacts = run.sim, run.q, run.qd, run.contacts
    phi_ddot = sim.drive.phi(run.t)[2]
    previous = {cp.key: cp.state for cp in contacts}
    pairs = [cp.key for cp in contacts]
    # at a guard's zero both neighbouring states are consistent to round-off: prefer
    # the one the guard is crossing into, or the mode would be re-entered forever
    cp_ev = contacts[kind[1]]
    pair_ev = cp_ev.key
    prefer = dict(previous)
    guard = _GUARD_KINDS[kind[0]]
    if guard is rules.GuardKind.LIFTOFF:
        prefer[pair_ev] = ct.SEPARATE
    elif guard is rules.GuardKind.SLIP_ONSET:
        lam_t = sim.dynamics(run.t, run.s_ev, contacts)[4][kind[1], 1]
        prefer[pair_ev] = ct.SLIP_DOWN if lam_t > 0 else ct.SLIP_UP
    else:
        prefer[pair_ev] = ct.STICK
    sol_f = sim.solve_force(q, qd, phi_ddot, pairs, prefer)
    forbid = None
    if sol_f.ok and sol_f.contacts == contacts:
        if len({cp.wall for cp in contacts}) == 2 and guard is rules.GuardKind.LIFTOFF:
            # a wedge's wall forces are indeterminate: a squeeze along the line of
            # its two corners keeps every normal force positive, so a least-norm
            # force reaching zero is no lift-off while separating is inconsistent;
            # the wedge holds (self-locking) and this guard is muted in the mode
            run.muted.add(pair_ev)
        else:
            # the guard's zero left the mode unchanged: the state being left must go
            forbid = {pair_ev: cp_ev.state}
            sol_f = sim.solve_force(q, qd, phi_ddot, pairs, prefer, forbid=forbid)
    sol_f = _release_falling(run, pairs, prefer, sol_f, forbid)
    if not sol_f.ok:
        return run.fail(Status.INCONSISTENT, f"at t={run.t:.6g} s in {run.label}: {sol_f.message}")
    new_contacts = sol_f.contacts
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    kept = {cp.key for cp in new_contacts}
    after = mode_label(new_contacts)
    for cp in contacts:
        if cp.key not in kept:
            run.release_gaps[sim.guard_key(cp.key)] = sim.pair_gap(q, cp.key)
            run.events.append(Event(run.t, "liftoff", *sim.names(cp.key),
                                    tuple(q), tuple(qd), tuple(q), tuple(qd), mode_after=after))
    for cp in new_contacts:
        if previous.get(cp.key) not in (None, cp.state):
            run.events.append(Event(run.t, "stick" if cp.state == ct.STICK else "slip",
                                    *sim.names(cp.key),
                                    tuple(q), tuple(qd), tuple(q), tuple(qd), mode_after=after))
    run.event_times.append(run.t)
    _enter(run, new_contacts, qd)


def _on_feature_change(run: _Run, kind) -> None:
    """The feature a contact touches changes, and the contact goes on: a body edge's
    touching point reaches its corner, a corner on a peg turns its edge flush, a sliding
    corner passes its segment's convex end onto the vertex.  The force problem with the
    new pair in the old one's state, and the projection onto the new mode; no event (the
    velocities do not jump; the mode's label records the change).  Two changes end
    otherwise: a corner sliding into a concave end strikes the next segment (an impact),
    and an edge sliding off a wall vertex leaves it (a lift-off)."""
    sim, q, qd, contacts = run.sim, run.q, run.qd, run.contacts
    i = kind[1]
    old = contacts[i]
    new_key, struck = sim.changed_pair(q, old, kind[2])
    if struck:
        return _on_gap(run, None, struck=new_key, leaving=old.key)
    pairs = [cp.key for cp in contacts]
    previous = {cp.key: cp.state for cp in contacts}
    if new_key is None:
        del pairs[i]
        run.release_gaps[sim.guard_key(old.key)] = sim.pair_gap(q, old.key)
    else:
        pairs[i] = new_key
        previous.setdefault(new_key, old.state)
    sol_f = sim.solve_force(q, qd, sim.drive.phi(run.t)[2], pairs, previous)
    if not sol_f.ok:
        return run.fail(Status.INCONSISTENT, f"at t={run.t:.6g} s in {run.label}: {sol_f.message}")
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, sol_f.contacts)
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    kept = {c.key for c in sol_f.contacts}
    for cp in contacts:
        if cp is not old and cp.key not in kept:
            run.release_gaps[sim.guard_key(cp.key)] = sim.pair_gap(q, cp.key)
    if new_key is None:
        run.events.append(Event(run.t, "liftoff", *sim.names(old.key), tuple(q), tuple(qd), tuple(q),
                                tuple(qd), mode_after=mode_label(sol_f.contacts)))
        run.event_times.append(run.t)
    _enter(run, sol_f.contacts, qd)


def _release_falling(run: _Run, pairs: list, prefer: dict, sol_f, forbid: dict | None = None):
    """The contact problem again with every kept contact whose force starts at zero and
    falls (:func:`rules.lifts_at_once`) preferred open, until none is left.

    ``forbid`` is the reset's exclusion (the state a guard's zero left unchanged), kept in
    every solve: a falling force does not undo the reason for it.  Dropped, it let the solve
    return the very mode the guard was leaving, whose normal force then starts at or below
    zero and falls, where no guard sees it cross -- a wall pulling on the robot (-2.16 N for
    78 ms in tests/test_contact_cases.py's case)."""
    sim, q, qd = run.sim, run.q, run.qd
    h = rules.FORCE_PROBE * sim.period
    phi_ddot = sim.drive.phi(run.t)[2]
    phi_ddot_later = sim.drive.phi(run.t + h)[2]
    for _ in pairs:
        if not sol_f.ok:
            return sol_f
        contacts = sol_f.contacts
        qdd, _, lam = sim.mode_forces(q, qd, phi_ddot, contacts)
        _, _, lam_later = sim.mode_forces(q + h * qd, qd + h * qdd, phi_ddot_later, contacts)
        falling = [cp.key for i, cp in enumerate(contacts)
                   if rules.lifts_at_once(lam[i, 0], lam_later[i, 0], sim.force_scale)]
        if not falling:
            return sol_f
        prefer = {**prefer, **{pair: ct.SEPARATE for pair in falling}}
        sol_f = sim.solve_force(q, qd, phi_ddot, pairs, prefer, forbid=forbid)
    return sol_f


def _enter(run: _Run, new_contacts: tuple, qd: np.ndarray) -> None:
    """The run goes on in ``new_contacts`` with the velocities ``qd``."""
    if new_contacts != run.contacts:
        run.muted = set()
    run.contacts = new_contacts
    run.qd = qd
    run.mark_painleve()


def _ends_after_event(run: _Run, leaps: int | None) -> bool:
    """The ends checked after every event: chattering, the event cap, the leaps asked for."""
    tol = run.sim.tol
    n_window = int(tol.chatter_impacts)
    times = run.event_times
    if len(times) >= n_window and times[-1] - times[-n_window] < tol.chatter_window:
        run.fail(Status.CHATTERING, rules.message_chattering(n_window, times[-1] - times[-n_window],
                                                             run.t, mode_label(run.contacts)))
        return True
    if len(run.events) >= tol.max_events:
        run.fail(Status.MAX_EVENTS, rules.message_max_events(len(run.events), run.t))
        return True
    return leaps is not None and run.n_leaps >= leaps


def _joint_moves(run: _Run, qd: np.ndarray) -> None:
    """After a velocity jump of a servo drive (an impact, a projection) the joint moves the
    way phi_dot now points (a held joint stays held while phi_dot stays 0)."""
    if run.servo_x is not None and qd[3] != 0.0:
        run.sim.joint_sign = run.sim.sign_of_rate(qd[3])


def _on_joint(run: _Run, kind) -> None:
    """The reset of a servo drive's JOINT_STOP (phi_dot reached 0) or JOINT_SLIP (a held
    joint can move) guard: the joint's new direction (:meth:`ServoMixin.joint_after`).  No
    velocity jumps, so no event; ``stats["joint_events"]`` counts them."""
    sim = run.sim
    old = sim.joint_sign
    s = run.s_ev.copy()
    if kind[0] == "joint_stop":
        s[9] = 0.0  # the guard's zero, to round-off
        run.qd = run.qd.copy()
        run.qd[3] = 0.0
    new = sim.joint_after(run.t, s, run.contacts, 0.0 if kind[0] == "joint_slip" else old)
    if kind[0] == "joint_slip" and new == 0.0:
        # the margin's zero left both directions inconsistent to round-off: move the way
        # the held torque pushes
        new = 1.0 if sim.moving_acceleration(run.t, s, run.contacts, 1.0) >= \
            -sim.moving_acceleration(run.t, s, run.contacts, -1.0) else -1.0
    if new == 0.0:
        sim.joint_events["holds"] += 1
    elif old == 0.0:
        sim.joint_events["releases"] += 1
    else:
        sim.joint_events["reversals"] += 1
    sim.joint_sign = new


_GUARD_KINDS = {"gap": rules.GuardKind.GAP, "liftoff": rules.GuardKind.LIFTOFF,
                "slip_onset": rules.GuardKind.SLIP_ONSET, "slip_stop": rules.GuardKind.SLIP_STOP,
                "fall": rules.GuardKind.FALL, "top": rules.GuardKind.TOP, "rescan": None,
                "joint_stop": rules.GuardKind.JOINT_STOP, "joint_slip": rules.GuardKind.JOINT_SLIP}
"""The guard kinds of :mod:`dynaclimb.model.modes` by the names of :class:`rules.GuardKind`."""

RESETS = {rules.GuardKind.GAP: _on_gap, rules.GuardKind.LIFTOFF: _on_contact,
          rules.GuardKind.SLIP_ONSET: _on_contact, rules.GuardKind.SLIP_STOP: _on_contact,
          rules.GuardKind.FALL: _on_fall, rules.GuardKind.TOP: _on_top,
          rules.GuardKind.JOINT_STOP: _on_joint, rules.GuardKind.JOINT_SLIP: _on_joint}
"""Each guard paired with its reset (:data:`dynaclimb.model.rules.RESET_OF` names them)."""


def _enter_mode(sim, q, qd, contacts):
    """Project q_dot onto the mode's velocity constraints: (q_dot, I_tau, energy loss).

    A rebound slower than ``zeno_velocity`` (which ends a Zeno series of bounces) or
    round-off leaves a closed corner with a tiny velocity that the mode's acceleration
    constraint would keep forever, so the corner would drift off the wall.
    """
    if not contacts:
        return qd, 0.0, 0.0
    dqd, tau, lam = sim.project(q, qd, contacts)
    mid = qd + 0.5 * dqd
    loss = -sum(float(l @ sim.kin(q, mid, c.key)[1]) for c, l in zip(contacts, lam))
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


def _late_zero(sol, guards, t0: float, s0: np.ndarray, t1: float, s1: np.ndarray, fired):
    """(t, guard index) of the earliest zero of a gap guard that is below zero where the
    segment ends (t1) but was not where it began: a dip inside one step that fell between
    the scan's grid points.  None when there is none.  An environment's guards only
    (``sim.late_zeros``): between the planes a guard below zero there is a missed contact."""
    best = None
    for i, g in enumerate(guards):
        if g.kind[0] != "gap" or i == fired or g.fn(t1, s1) >= -rules.GAP_MARGIN or g.fn(t0, s0) < 0.0:
            continue
        root = brentq(lambda tt, fn=g.fn: fn(tt, sol.sol(tt)), t0, t1, xtol=1e-14,
                      rtol=4 * np.finfo(float).eps)
        if root < t1 and (best is None or root < best[0]):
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
