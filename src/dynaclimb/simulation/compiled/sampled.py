"""Sampled-data control on the compiled engine: the run cut at a fixed sample period.

A sampled-data controller reads the robot's state every ``dt`` seconds and sets the drive
anew there, wherever the robot is (in flight, in a stance, wedged).  :class:`SampleStepper`
runs the compiled planes loop from one sample time t_k = t_0 + k dt to the next, and
between two calls the drive takes a new segment joined C2 at t_k
(:func:`dynaclimb.model.drive.join`: phi, phi_dot and phi_ddot continuous), in one of two
families:

* :meth:`SampleStepper.step` ``(A, omega, offset)``: a sine, as at a landing
  (:class:`~dynaclimb.simulation.compiled.stepper.LeapStepper`);
* :meth:`SampleStepper.hold` ``(phi_ref, tau)``: phi moves to phi_ref (rad) and stops
  there, along the quintic blend from the current (phi, phi_dot, phi_ddot), tau seconds
  long (``join(segment, t_k, A=0, omega=segment.omega, offset=phi_ref, blend=tau)``).
  A phi_ref sequence set every sample is a position reference followed with a lag of
  about tau / 2; tau defaults to TRACKING_SAMPLES sample periods.

The cut is exact: each call goes on from the previous one's end with its *carry*
(:mod:`dynaclimb.simulation.carry`: the contact mode, release offsets, wedge timer, fall
level, chatter window), so a run cut into samples whose drive never changes is the
uninterrupted run, event for event (``tests/test_sampled_control.py``).  A sample the
compiled loop does not model (a sign test too close to call) is run by the reference
engine from the same state with the same carry and segment (``Sample.handed_over``).

Between the parallel planes only (no ``[environment]``): the scene engine keeps no carry.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from dynaclimb.eventlog import WIDTH as EVENT_WIDTH, EventLog
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.model.drive import MAX_ABS_PHI, DriveSegment
from dynaclimb.params import ClimberParams, ParameterError, Start
from dynaclimb.simulation import carry as cy
from dynaclimb.simulation.compiled import loop as _engine
from dynaclimb.simulation.compiled.api import _event_log, mode_label
from dynaclimb.simulation.compiled.kin import drive
from dynaclimb.simulation.compiled.modeset import mode_code
from dynaclimb.simulation.compiled.stepper import DrivenRun

__all__ = ["SampleStepper", "Sample", "TRACKING_SAMPLES", "DT_MIN", "check_dt"]

TRACKING_SAMPLES = 8.0
"""hold's default tracking time tau, in sample periods.  Each hold ends its blend at rest
on phi_ref, and the next sample cuts it short and starts another: a phi_ref sequence
followed this way has a ripple in phi_ddot (the motor torque follows it) that grows fast
as tau shrinks, and a lag that grows with tau.  Following the paper's swing (0.5 rad at
70 rad/s, peak phi_ddot 2450 rad/s^2) at 1 kHz with phi_ref taken tau / 2 ahead, the rms
error of phi_ddot is 6973, 536, 135 and 227 rad/s^2 for tau = 2, 4, 8 and 16 sample
periods, and the largest error of phi 0.017, 0.022, 0.036 and 0.065 rad; at 0.5 and 2 ms
eight periods come within 1.4 times of the least phi_ddot error of the multiples 1 to 16
(``examples/sampled_feedback.py --tau-table [--rate R]``).  The climb feels the ripple:
at 1 kHz the robot climbs as it does open loop (to 7 %) from tau = 8 periods (8 ms) on
and in other gaits below; at 2 kHz that takes 12 periods (6 ms), at 500 Hz 6 (12 ms)
(``--tau-table``'s last column).  A controller that must not change the gait by its
sampling alone passes a longer tau."""

DT_MIN = 1e-5
"""s: the shortest sample period (100 kHz); each sample is one call of the compiled loop."""

_NO_EVENTS = EventLog(np.empty((0, EVENT_WIDTH)), [])


def _is_real(v) -> bool:
    """A real number (not a bool): what a time or an angle may be."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def check_dt(params: ClimberParams, dt) -> float:
    """``dt`` (s) as a float, or a one-line :class:`ParameterError`: between DT_MIN and
    one period of ``params``' drive (a slower controller decides per leap: LeapStepper)."""
    period = 2.0 * math.pi / params.drive.omega
    if not (_is_real(dt) and DT_MIN <= dt <= period):
        raise ParameterError(f"sample period dt = {dt!r} s: allowed {DT_MIN:g} <= dt <= {period:.4g} s "
                             "(one drive period); give a sample period in that range, or decide "
                             "per leap with LeapStepper")
    return float(dt)


@dataclass(frozen=True)
class Sample:
    """The state at one sample time and what the interval before it did."""

    t: float
    """s: the sample's time."""
    q: np.ndarray
    """(x, y, theta, phi) (m, m, rad, rad)."""
    qd: np.ndarray
    """Their rates (m/s, m/s, rad/s, rad/s)."""
    phi_ddot: float
    """rad/s^2: the drive's acceleration at t."""
    mode: str
    """The contact mode the run goes on in ("flight", "stance[top-right@right:stick]", ...)."""
    contacts: tuple
    """(corner, wall, state) of each closed contact, by name ("top-right", "right", "stick")."""
    events: EventLog
    """The events of the interval (t - dt, t]: impacts, lift-offs, stick/slip changes."""
    status: str
    """"completed" when the interval ran to t; otherwise how the run ended (Status values)."""
    y_com: float
    """m: the CoM's height at t."""
    landings: int = 0
    """Leaps that ended in the interval (impacts on the wall opposite the last impact's)."""
    motor_work: float = 0.0
    """J: the drive's work over the interval (the integral of tau phi_dot, impulses included)."""
    friction_work: float = 0.0
    """J: the work of the wall friction over the interval (<= 0)."""
    drive_start: tuple = (math.nan, math.nan, math.nan)
    """(phi, phi_dot, phi_ddot) at the interval's start under the segment that ran it."""
    handed_over: bool = False
    """The interval was run by the reference engine (a state the compiled loop does not model)."""
    segment: DriveSegment | None = None
    """The drive segment that ran the interval (and goes on unless the next action joins another)."""


class SampleStepper(DrivenRun):
    """``params``' robot on the compiled planes engine, ``dt`` seconds per call.

    ``reset`` starts from ``params.start`` with ``params.drive`` (its contacts classified
    as a run's start's are); ``step(A, omega, offset)`` or ``hold(phi_ref, tau)`` joins the
    drive at the current sample time and runs to the next.  ``segment`` is the drive
    segment in force, ``carry`` the run's carry.
    """

    def __init__(self, params: ClimberParams, dt: float) -> None:
        if params.servo_driven:
            raise ParameterError("SampleStepper: drive.kind = 'servo': allowed drive.kind = 'prescribed' "
                                 "(its samples hold the prescribed drive's state); step a servo drive "
                                 "leap by leap with LeapStepper")
        super().__init__(params)
        if self.scene:
            raise ParameterError("SampleStepper: allowed between the parallel planes only (no "
                                 "[environment], gravity.direction = 0); decide per leap with "
                                 "LeapStepper on a course")
        self.dt = check_dt(params, dt)
        self.carry = cy.new(params)
        self.k = 0
        self.handovers = 0
        self.events = 0
        self.status = "completed"
        self._t0 = self.t

    def reset(self, start: Start | None = None) -> Sample:
        """Back to the start (``params.start``, or ``start``) and the paper's drive; the
        start's contacts are classified (an interval of length 0)."""
        self._restart(start)
        self.carry[:] = 0.0
        self.k, self.handovers, self.events, self.status = 0, 0, 0, "completed"
        self._t0 = self.t
        return self._advance(self.t, fresh=True)

    def step(self, A: float, omega: float, offset: float = 0.0, blend: float | None = None) -> Sample:
        """Join the drive to amplitude A (rad), frequency omega (rad/s) and offset (rad) at
        the current sample time (a ``blend`` s long, None: join's default), and run to the
        next sample."""
        self._join(A, omega, offset, blend)
        return self._next()

    def hold(self, phi_ref: float, tau: float | None = None) -> Sample:
        """Move phi to ``phi_ref`` (rad) along a C2 quintic ``tau`` s long (default
        TRACKING_SAMPLES sample periods; at least one), held there after it, and run to the
        next sample."""
        tau = TRACKING_SAMPLES * self.dt if tau is None else tau
        if not (_is_real(phi_ref) and abs(phi_ref) < MAX_ABS_PHI):
            raise ParameterError(f"phi_ref = {phi_ref!r} rad: allowed a finite number with |phi_ref| < pi "
                                 "(the pendulum never swings over the hinge); give one")
        if not (_is_real(tau) and self.dt <= tau < math.inf):
            raise ParameterError(f"tracking time tau = {tau!r} s: allowed dt = {self.dt:g} s <= tau < inf "
                                 "(a shorter move ends within a sample, a start-stop every sample); "
                                 "give a longer tau, or None for the default")
        self._join(0.0, self.segment.omega, float(phi_ref), float(tau))
        return self._next()

    def _next(self) -> Sample:
        """Run to the next sample time (t_0 + k dt, not a running sum: no drift)."""
        if self.status != "completed":
            raise ParameterError(f"SampleStepper: the run ended ({self.status}) at t={self.t:.6g} s; "
                                 "allowed: steps of a run that goes on; reset() first")
        self.k += 1
        return self._advance(self._t0 + self.k * self.dt)

    def _advance(self, t_end: float, fresh: bool = False) -> Sample:
        """Run from the current state to ``t_end`` (s) with the carry; a run the compiled
        loop does not model goes to the reference from the same state and carry."""
        start = drive(self.P, self.t)
        before = self.carry.copy()
        left = self._max_events - self.events
        out = _engine.run(self.P, self._state, -1, t_end, True, False, 0, left, False, self.carry)
        code, _reason, aux, t, q, qd, n_leaps, _n, _nfev, EV, n_ev = out[:11]
        status, handed = _engine.STATUS[code], False
        if status == "bad_start":
            raise ParameterError(f"start: a corner begins beyond a wall at t={self.t:.6g} s; allowed: "
                                 "the whole body between the walls; move start.x or start.theta")
        if status == "unsupported":
            self.carry[:] = before
            t, q, qd, status, n_leaps, events, work = self._reference_interval(t_end, fresh)
            handed = True
            self.handovers += 1
        else:
            events = _event_log(EV, n_ev, t, q, qd, status)[:-1] if n_ev else _NO_EVENTS
            work = (float(aux[5]), float(aux[6]))
        self.events += len(events)
        self.t, self.status = float(t), status
        self._state = np.array([q[0], q[1], q[2], qd[0], qd[1], qd[2], t])
        mode, contacts = self._mode()
        return Sample(t=self.t, q=np.asarray(q, dtype=float), qd=np.asarray(qd, dtype=float),
                      phi_ddot=float(drive(self.P, self.t)[2]), mode=mode, contacts=contacts,
                      events=events, status=status, y_com=self._height(q), landings=int(n_leaps),
                      motor_work=work[0], friction_work=work[1], drive_start=tuple(start),
                      handed_over=handed, segment=self.segment)

    def _reference_interval(self, t_end: float, fresh: bool):
        """The interval on the reference engine, from the same state, carry and segment:
        (t, q, qd, status, leaps, events, (motor work, friction work))."""
        p = self._episode if fresh else self._params_from(self._state)
        tr = self._reference(p, t_end, leaps=None, record=True, carry=self.carry)
        end = tr.events[-1]
        work = (0.0, 0.0)
        if len(tr.motor_work):
            work = (float(tr.motor_work[-1] - tr.motor_work[0]),
                    float(tr.friction_work[-1] - tr.friction_work[0]))
        return (end.t, np.array(end.q_after), np.array(end.qd_after), tr.status.value, tr.stats["leaps"],
                EventLog.of(tr.events[:-1]), work)

    def _mode(self) -> tuple[str, tuple]:
        """The carry's contact mode: its label and its (corner, wall, state) names."""
        md = self.carry[cy.MODE:cy.MODE + cy.MODE_SLOTS].astype(np.int64)
        names = tuple((model.CORNERS[md[1 + 2 * i] // 2], model.WALLS[md[1 + 2 * i] % 2],
                       rules.ContactState(md[2 + 2 * i]).label) for i in range(md[0]))
        return mode_label(mode_code(md)), names
