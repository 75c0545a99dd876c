"""One leap at a time on the compiled engine, the drive set anew before each leap.

A controller that decides at each landing (the paper's Poincare section: a corner has just
struck the wall it will stand on) needs the run cut there: :class:`LeapStepper` runs the
compiled loop from one landing to the next, and between two calls the drive may take a new
segment (:func:`dynaclimb.model.drive.join`: new amplitude, frequency and offset, joined C2 at
the landing).  Between the parallel planes each call costs one call of the compiled planes
loop and no :class:`Trajectory`, so that a control loop or a Gymnasium environment can take
thousands of leaps per second; in an environment (polyline walls, pegs, tilted gravity)
each leap is one run of the compiled scene engine.

A leap the compiled loop does not model (a sign test too close to call) is run by the
reference engine from the same landing with the same drive segment
(``Leap.handed_over``), as :func:`dynaclimb.simulation.simulate` hands such leaps over.

A servo drive (``drive.kind = "servo"``, between the parallel planes) is stepped on the
compiled servo engine, one call of :func:`.servo_loop.run_servo` per leap
(:mod:`.servo_leap`), with the drive segment in force as the servo's reference phi_ref(t).
Its landing holds more than q and q_dot: the servo's whole 16-entry state (:mod:`.servo`:
the integral e_int, the current, the energies), the joint's direction and the run's carry
(:mod:`dynaclimb.simulation.carry`: the mode after the landing's impact, its release
offsets, the fall level, the last impact wall, the chatter window) carry from one leap to
the next, so that a leap starts exactly where the previous one ended, after the landing's
impact; nothing is reset at a landing, and open-loop steps are one uninterrupted run, bit
for bit.  A servo leap the compiled engine does not decide runs on the reference from that
same full state (``reference.simulate(..., servo_start=...)``, exact for any servo, an
integral gain and an inductance included) rather than from q and q_dot alone, which would
restart the integral and the current at 0; the episode then goes on from the reference's
landing.  ``Leap.electric``, ``current_peak``, ``tracking_peak``, ``joint`` and ``servo``
say what the servo did.

A leap ends at the first impact on the wall opposite the one the robot started the leap
on, right after its reset (the start of the next stance).  ``dy`` is the centre of mass's
rise between the two landings along "up" (against gravity, m); ``motor_work`` the drive's
work over the leap (J, the integral of tau phi_dot).  A fall is measured from the episode's
start, as a whole run's is: a leap ends "fell" once the CoM is ``tolerances.fall_distance``
below its height at the reset's start.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from dynaclimb.model import rules
from dynaclimb.model.drive import DriveSegment, from_drive, join
from dynaclimb.model.scene import uses_scene
from dynaclimb.model.scene_modes import height
from dynaclimb.params import ClimberParams, ParameterError, Start
from dynaclimb.simulation.compiled import loop as _engine
from dynaclimb.simulation.compiled.loop import corner_gaps as gaps
from dynaclimb.simulation.compiled.api import start_vector
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive
from dynaclimb.simulation.compiled.layout import FALL, applicable, pack, set_drive
from dynaclimb.simulation.compiled.servo import ELECTRIC, PHI, PHI_DOT

__all__ = ["LeapStepper", "Leap", "DrivenRun", "state_start"]

WALL_CODES = {"left": 0, "right": 1}
"""The event log's wall names as the Leap's codes."""


@dataclass(frozen=True)
class Leap:
    """The state at a landing and what the leap before it did."""

    t: float
    """s: the landing's time."""
    q: np.ndarray
    """(x, y, theta, phi) after the landing's impact (m, m, rad, rad)."""
    qd: np.ndarray
    """Their rates after the impact."""
    status: str
    """"completed" when the leap landed; otherwise how the run ended (Status values)."""
    dy: float
    """m: the CoM's rise since the previous landing (nan for the first)."""
    y_com: float
    """m: the CoM's height at this landing."""
    wall: int
    """The wall landed on (0 left, 1 right; -1 when the leap did not land)."""
    motor_work: float = math.nan
    """J: the drive's work over the leap."""
    handed_over: bool = False
    """The leap was run by the reference engine (a state the compiled loop does not model)."""
    electric: float = math.nan
    """J: a servo drive's electrical energy drawn over the leap (its hinge work is
    ``motor_work``); nan for the prescribed drive."""
    current_peak: float = math.nan
    """A: a servo drive's largest |motor current| over the leap's samples (every
    tolerances.sample_dt and at each event); nan for the prescribed drive or unsampled."""
    tracking_peak: float = math.nan
    """rad: a servo drive's largest |phi_ref - phi| over the leap's samples; nan likewise."""
    joint: float = math.nan
    """A servo drive's joint direction after the landing (+1, -1, 0 held); nan for the
    prescribed drive."""
    servo: np.ndarray | None = None
    """A servo drive's 16-entry state after the landing's impact (:mod:`.servo`'s order: x,
    y, theta (m, rad), their rates, motor and friction work (J), phi (rad), phi_dot (rad/s),
    e_int (rad s), electric, copper, gear, joint_friction (J), current (A)); works and
    energies cumulative from the episode's start.  None for the prescribed drive."""


class DrivenRun:
    """A run of ``params``' robot on the compiled engine whose drive takes a new segment
    between calls: what :class:`LeapStepper` and
    :class:`~dynaclimb.simulation.compiled.sampled.SampleStepper` share.

    It holds the packed parameters ``P`` with the segment in force (``segment``), the
    state vector (x, y, theta, x_dot, y_dot, theta_dot, t; m, rad, their rates and s) and
    its time ``t`` (s), and reruns a stretch of the run on the reference engine.
    """

    def __init__(self, params: ClimberParams) -> None:
        self.scene = uses_scene(params)
        self.servo = params.servo_driven
        if self.servo and self.scene:
            raise ParameterError(rules.message_servo_planes_only())
        if not self.scene and not self.servo:
            ok, why = applicable(params)
            if not ok:
                raise ParameterError(why)
        self.params = params
        self._P0 = pack(params)
        self._max_events = float(params.tolerances.max_events)
        self._gaps = np.empty(8)
        self._g_dir = params.gravity.direction
        self._restart(None)

    def _restart(self, start: Start | None) -> None:
        """Back to the start (``params.start``, or ``start``) and the paper's drive."""
        self.P = self._P0.copy()
        self.segment: DriveSegment = from_drive(self.params.drive)
        self._episode = self.params if start is None else dataclasses.replace(self.params, start=start)
        self._state = start_vector(self._episode)
        self.t = float(self._state[6])
        if self.servo:
            from dynaclimb.simulation.compiled.servo_api import start_state

            # the servo's state: the start's, its entries 0; the joint's direction nan,
            # the way phi_dot points (a run's start); an empty carry (the start's contacts
            # are classified)
            self._servo, self._sign = start_state(self._episode)[1], math.nan
            self._carry = np.zeros(_engine.carry_size(self.P))

    def _join(self, A: float, omega: float, offset: float, blend: float | None) -> bool:
        """Join the drive at the current time to amplitude A (rad), frequency omega (rad/s)
        and offset (rad), with a blend ``blend`` s long (:func:`join`); False when the
        setting is the running one (no join)."""
        new = join(self.segment, self.t, A=A, omega=omega, offset=offset, blend=blend)
        if new is self.segment:
            return False
        self.segment = new
        set_drive(self.P, new)
        return True

    def _height(self, q) -> float:
        """m: the CoM's height against gravity in pose q (x, y, theta, phi)."""
        if self.scene:
            return height(np.asarray(q), self.params.robot, self._g_dir)
        return com_y(self.P, q[1], q[2], q[3])

    def _params_from(self, state: np.ndarray, margin: float | None = None) -> ClimberParams:
        """The parameters of a run from ``state``, its fall level ``margin`` (m) below it
        (None: the episode's fall distance)."""
        p = dataclasses.replace(self.params, start=state_start(state))
        if margin is None:
            return p
        return dataclasses.replace(p, tolerances=dataclasses.replace(p.tolerances, fall_distance=margin))

    def _reference(self, p: ClimberParams, t_end: float, *, leaps: int | None, record: bool,
                   carry: np.ndarray | None = None):
        """The run of ``p`` on the reference engine to ``t_end`` (s) with the segment in
        force (a hand-over, or a check such as a leap's peak torque)."""
        from dynaclimb.simulation import reference  # the hand-over and the checks only

        return reference.simulate(p, leaps=leaps, t_end=t_end, record=record, drive=self.segment,
                                  carry=carry)


class LeapStepper(DrivenRun):
    """Leaps of ``params``' robot on the compiled engine, one per :meth:`step`: the planes
    loop between the parallel planes, the scene engine in an environment.

    ``reset`` starts from ``params.start`` with ``params.drive`` and runs to the end of the
    first leap; ``step(A, omega, offset)`` joins the drive to that setting at the current
    landing and runs one more leap.  ``segment`` is the drive segment in force.

    A servo drive's leaps run on the compiled servo engine from the carried servo state
    (module docstring); ``servo_peaks`` (default True) records each servo leap's samples
    for ``Leap.current_peak`` and ``tracking_peak``; False skips the samples (a faster
    leap) and leaves them nan.
    """

    def __init__(self, params: ClimberParams, *, servo_peaks: bool = True) -> None:
        super().__init__(params)
        self.servo_peaks = bool(servo_peaks)
        self.y_com = math.nan
        self.wall = -1
        self.leaps = 0
        self.handovers = 0
        self._horizon = 6.0 * math.pi / params.drive.omega
        self._last_wall = -1
        self._fresh = True
        self._y_fall = None
        self._leap_from = None

    def reset(self, start: Start | None = None) -> Leap:
        """Back to the start (``params.start``, or ``start``) and the paper's drive, then to
        the end of the first leap."""
        self._restart(start)
        self.y_com, self.wall, self.leaps, self.handovers = math.nan, -1, 0, 0
        self._y_fall = None
        self._fresh = True  # the first leap starts from params.start itself (theta_dot unset allowed)
        leap = self._leap()
        self._fresh = False
        return leap

    def step(self, A: float, omega: float, offset: float = 0.0, blend: float | None = None) -> Leap:
        """Join the drive to amplitude A (rad), frequency omega (rad/s) and offset (rad) at
        the current landing, and run one leap."""
        if self._join(A, omega, offset, blend):
            self._horizon = 6.0 * math.pi / omega
        return self._leap()

    def fork(self) -> LeapStepper:
        """An independent stepper at the same landing with the same segment in force: a
        controller's look-ahead (its steps leave this one where it is)."""
        other = copy.copy(self)
        other.P, other._state, other._gaps = self.P.copy(), self._state.copy(), np.empty(8)
        if self.servo:
            other._servo, other._carry = self._servo.copy(), self._carry.copy()
        return other

    def kick(self, theta_dot: float) -> None:
        """Add ``theta_dot`` (rad/s) to the body's rate at the current landing, the struck
        corner kept at rest (the hinge's velocity follows, as on the section), so that the
        next leap starts from the kicked landing with no start-up impulse to undo it.  Between
        the parallel planes only.  A servo drive keeps phi_dot, the servo's entries and the
        joint's direction (the kick is the body's)."""
        if self.scene:
            raise ParameterError("kick: allowed between the parallel planes only (no [environment]); "
                                 "kick the robot of a run without an environment")
        st = self._state
        gaps(self.P, st[0], st[2], self._gaps)
        a, b = corner_ab(self.P, int(np.argmin(np.abs(self._gaps))) // 2)
        s, c = math.sin(st[2]), math.cos(st[2])
        thd = st[5] + theta_dot
        st[3], st[4], st[5] = -(a * c - b * s) * thd, (a * s + b * c) * thd, thd
        if self.servo:
            self._servo[3:6] = st[3:6]
            self._carry[:] = 0.0  # new velocities: the next leap classifies its contacts anew

    def _fall_margin(self) -> float:
        """m: how far the CoM may drop from the current state before the run counts a fall,
        so that a fall is measured from the episode's start, as a whole run's is."""
        if self._y_fall is not None and math.isfinite(self.y_com):
            # the state is the last landing, whose CoM height is known (phi is continuous at
            # a join, so the new segment does not move it)
            return self.y_com - self._y_fall
        s = self._state
        if self.servo:
            phi = self._servo[PHI]
        else:
            phi = self.segment.phi(s[6])[0] if self.scene else drive(self.P, s[6])[0]
        y = self._height((s[0], s[1], s[2], phi))
        if self._y_fall is None:
            self._y_fall = y - self.params.tolerances.fall_distance
        return y - self._y_fall

    def _leap(self) -> Leap:
        handed = False
        margin = self._fall_margin()
        if margin <= 0.0:  # already below the fall level: no leap to run
            return self._fell_at_once()
        self._leap_from = (self._state.copy(), margin, self._fresh, self.t + self._horizon)
        if self.servo:
            self._leap_from += (self._servo.copy(), self._sign)
            return self._servo_leap(margin)
        if self.scene:
            t, q, qd, status, n_leaps, work = self._scene_leap(margin)
        else:
            self.P[FALL] = margin
            out = _engine.run(self.P, self._state, 1, self.t + self._horizon, False, False, 0,
                              self._max_events, False)
            code, _reason, aux, t, q, qd, n_leaps = out[:7]
            status, work = _engine.STATUS[code], float(aux[5])
        if status == "unsupported":
            t, q, qd, status, n_leaps, work = self._reference_leap()
            handed = True
            self.handovers += 1
        return self._landing(t, q, qd, status, n_leaps, work, handed)

    def _landing(self, t, q, qd, status: str, n_leaps: int, work: float, handed: bool, **servo) -> Leap:
        """The leap's end as the new state and its Leap (``servo``: a servo leap's fields)."""
        if status == "bad_start":
            raise ParameterError(f"start: a corner begins beyond a wall at t={self.t:.6g} s; allowed: "
                                 "the whole body between the walls; move start.x or start.theta")
        landed = status == "completed" and n_leaps >= 1
        y = self._height(q)
        dy = y - self.y_com
        self.t, self.y_com = float(t), y
        self._state = np.array([q[0], q[1], q[2], qd[0], qd[1], qd[2], t])
        wall = self._wall_of(q) if landed else -1
        self.wall = wall
        self.leaps += int(landed)
        return Leap(t=float(t), q=np.asarray(q, dtype=float), qd=np.asarray(qd, dtype=float),
                    status=status if (landed or status != "completed") else "no_landing",
                    dy=float(dy), y_com=y, wall=wall, motor_work=float(work), handed_over=handed, **servo)

    def _fell_at_once(self) -> Leap:
        """The Leap of a state already below the fall level: no leap to run."""
        st = self._state
        if self.servo:
            s = self._servo
            return Leap(t=self.t, q=np.array([st[0], st[1], st[2], s[PHI]]),
                        qd=np.array([st[3], st[4], st[5], s[PHI_DOT]]), status="fell", dy=0.0,
                        y_com=self.y_com, wall=-1, motor_work=0.0, electric=0.0, joint=self._sign,
                        servo=s.copy())
        phi, phid, _ = self.segment.phi(st[6])
        return Leap(t=self.t, q=np.array([st[0], st[1], st[2], phi]),
                    qd=np.array([st[3], st[4], st[5], phid]), status="fell", dy=0.0,
                    y_com=self.y_com, wall=-1, motor_work=0.0)

    def _servo_leap(self, margin: float) -> Leap:
        """One servo leap from the carried state (module docstring): the compiled servo
        engine, or, where it does not decide, the reference from the same full state."""
        from dynaclimb.simulation.compiled import servo_leap

        before = self._servo
        self.P[FALL] = margin
        end = servo_leap.compiled_leap(self.P, before, self._sign, self._carry, self.t,
                                       self.t + self._horizon, self._max_events, self.servo_peaks)
        handed = end.status == "unsupported"
        if handed:
            end = self._servo_reference_leap()[0]
            self.handovers += 1
            # the reference's landing carries no compiled mode: the next leap classifies it
            self._carry[:] = 0.0
        s = end.state
        if end.status != "bad_start":
            self._servo, self._sign = s, end.sign
        return self._landing(end.t, s[[0, 1, 2, PHI]], s[[3, 4, 5, PHI_DOT]], end.status, end.n_leaps,
                             s[6] - before[6], handed, electric=float(s[ELECTRIC] - before[ELECTRIC]),
                             current_peak=end.current_peak, tracking_peak=end.tracking_peak,
                             joint=end.sign, servo=s.copy())

    def _wall_of(self, q) -> int:
        """The wall of the last impact (the one that struck): on the planes, the wall of the
        corner nearest one."""
        if self.scene:
            return self._last_wall
        gaps(self.P, q[0], q[2], self._gaps)
        return int(np.argmin(np.abs(self._gaps))) % 2

    def _scene_leap(self, margin: float):
        from dynaclimb.simulation.compiled.scene import loop as scene_loop

        p = self._episode if self._fresh else self._params_from(self._state, margin)
        try:
            r = scene_loop.run(p, 1, self.t + self._horizon, False, self.segment)
        except scene_loop.Unsupported:
            return 0.0, None, None, "unsupported", 0, 0.0
        self._last_wall = _last_impact_wall(r.events)
        return r.t, r.q, r.qd, r.status.value, r.n_leaps, r.w_motor

    def replay(self):
        """The leap last run, again on the reference engine from the same landing with the
        same drive segment, recorded (a :class:`~dynaclimb.trajectory.Trajectory` with dense
        samples: the hand-over's path, and a check such as the leap's peak torque).  A servo
        drive's leap starts from the same full servo state (its entries go on from there)."""
        if self.servo:
            return self._servo_reference_leap()[1]
        state, margin, fresh, t_end = self._leap_from
        p = self._episode if fresh else self._params_from(state, margin)
        return self._reference(p, t_end, leaps=1, record=True)

    def _servo_reference_leap(self):
        """The servo leap last started, on the reference from its full state: (ServoLeapEnd,
        Trajectory)."""
        from dynaclimb.simulation.compiled import servo_leap

        state, margin, fresh, t_end, servo, sign = self._leap_from
        p = self._episode if fresh else self._params_from(state, margin)
        return servo_leap.reference_leap(p, self.segment, None if fresh else servo, sign, t_end)

    def _reference_leap(self):
        tr = self.replay()
        end = tr.events[-1]
        self._last_wall = _last_impact_wall(tr.events)
        work = float(tr.motor_work[-1] - tr.motor_work[0]) if len(tr.motor_work) else math.nan
        return end.t, np.array(end.q_after), np.array(end.qd_after), tr.status.value, tr.stats["leaps"], work


def state_start(state) -> Start:
    """The :class:`~dynaclimb.params.Start` of a state vector (x, y, theta, x_dot, y_dot,
    theta_dot, t); theta wrapped into [-pi, pi] (a body that turned over on the way: the
    same pose)."""
    s = state
    return Start(x=float(s[0]), y=float(s[1]), theta=math.remainder(float(s[2]), 2 * math.pi),
                 x_dot=float(s[3]), y_dot=float(s[4]), theta_dot=float(s[5]), t0=float(s[6]))


def _last_impact_wall(events) -> int:
    """The wall code of the last impact of a run's events (-1: none)."""
    impacts = [e for e in events if e.kind == "impact" and e.corner is not None]
    return WALL_CODES.get(impacts[-1].wall, -1) if impacts else -1
