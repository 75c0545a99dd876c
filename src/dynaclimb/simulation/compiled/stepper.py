"""One leap at a time on the compiled planes engine, the drive set anew before each leap.

A controller that decides at each landing (the paper's Poincare section: a corner has just
struck the wall it will stand on) needs the run cut there: :class:`LeapStepper` runs the
compiled loop from one landing to the next, and between two calls the drive may take a new
segment (:func:`dynaclimb.model.drive.join`: new amplitude, frequency and offset, joined C2 at
the landing).  Each call costs one call of the compiled loop and no :class:`Trajectory`, so
that a control loop or a Gymnasium environment can take thousands of leaps per second.

A leap the compiled loop does not model (a sign test too close to call) is run by the
reference engine from the same landing with the same drive segment
(``Leap.handed_over``), as :func:`dynaclimb.simulation.simulate` hands such leaps over.

A leap ends at the first impact on the wall opposite the one the robot started the leap
on, right after its reset (the start of the next stance).  ``dy`` is the centre of mass's
rise between the two landings (m).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from dynaclimb.model.drive import DriveSegment, from_drive, join
from dynaclimb.params import ClimberParams, ParameterError, Start
from dynaclimb.simulation.compiled import loop as _engine
from dynaclimb.simulation.compiled.loop import corner_gaps as gaps
from dynaclimb.simulation.compiled.api import start_vector
from dynaclimb.simulation.compiled.kin import com_y
from dynaclimb.simulation.compiled.layout import applicable, pack, set_drive

__all__ = ["LeapStepper", "Leap"]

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
    handed_over: bool = False
    """The leap was run by the reference engine (a state the compiled loop does not model)."""


class LeapStepper:
    """Leaps of ``params``' robot on the compiled planes engine, one per :meth:`step`.

    ``reset`` starts from ``params.start`` with ``params.drive`` and runs to the end of the
    first leap; ``step(A, omega, offset)`` joins the drive to that setting at the current
    landing and runs one more leap.  ``segment`` is the drive segment in force.
    """

    def __init__(self, params: ClimberParams) -> None:
        ok, why = applicable(params)
        if not ok:
            raise ParameterError(why)
        self.params = params
        self._P0 = pack(params)
        self.P = self._P0.copy()
        self.segment: DriveSegment = from_drive(params.drive)
        self._state = start_vector(params)
        self.t = float(self._state[6])
        self.y_com = math.nan
        self.wall = -1
        self.leaps = 0
        self.handovers = 0
        self._max_events = float(params.tolerances.max_events)
        self._horizon = 6.0 * math.pi / params.drive.omega
        self._gaps = np.empty(8)

    def reset(self, start: Start | None = None) -> Leap:
        """Back to the start (``params.start``, or ``start``) and the paper's drive, then to
        the end of the first leap."""
        self.P = self._P0.copy()
        self.segment = from_drive(self.params.drive)
        p = self.params if start is None else dataclasses.replace(self.params, start=start)
        self._state = start_vector(p)
        self.t = float(self._state[6])
        self.y_com, self.wall, self.leaps, self.handovers = math.nan, -1, 0, 0
        return self._leap()

    def step(self, A: float, omega: float, offset: float = 0.0, blend: float | None = None) -> Leap:
        """Join the drive to amplitude A (rad), frequency omega (rad/s) and offset (rad) at
        the current landing, and run one leap."""
        new = join(self.segment, self.t, A=A, omega=omega, offset=offset, blend=blend)
        if new is not self.segment:
            self.segment = new
            set_drive(self.P, new)
            self._horizon = 6.0 * math.pi / new.omega
        return self._leap()

    def _leap(self) -> Leap:
        out = _engine.run(self.P, self._state, 1, self.t + self._horizon, False, False, 0,
                          self._max_events, False)
        code, _reason, _aux, t, q, qd, n_leaps = out[:7]
        status = _engine.STATUS[code]
        handed = False
        if status == "unsupported":
            t, q, qd, status, n_leaps = self._reference_leap()
            handed = True
            self.handovers += 1
        if status == "bad_start":
            raise ParameterError(f"start: a corner begins beyond a wall at t={self.t:.6g} s; allowed: "
                                 "the whole body between the walls; move start.x or start.theta")
        landed = status == "completed" and n_leaps >= 1
        y = com_y(self.P, q[1], q[2], q[3])
        dy = y - self.y_com
        self.t, self.y_com = float(t), y
        self._state = np.array([q[0], q[1], q[2], qd[0], qd[1], qd[2], t])
        wall = self._wall_of(q) if landed else -1
        self.wall = wall
        self.leaps += int(landed)
        return Leap(t=float(t), q=np.asarray(q, dtype=float), qd=np.asarray(qd, dtype=float),
                    status=status if (landed or status != "completed") else "no_landing",
                    dy=float(dy), y_com=y, wall=wall, handed_over=handed)

    def _wall_of(self, q) -> int:
        """The wall of the corner nearest a wall after the landing (the one that struck)."""
        gaps(self.P, q[0], q[2], self._gaps)
        return int(np.argmin(np.abs(self._gaps))) % 2

    def _reference_leap(self):
        from dynaclimb.simulation import reference  # the hand-over path only

        s = self._state
        start = Start(x=float(s[0]), y=float(s[1]), theta=float(s[2]), x_dot=float(s[3]),
                      y_dot=float(s[4]), theta_dot=float(s[5]), t0=float(s[6]))
        tr = reference.simulate(dataclasses.replace(self.params, start=start), leaps=1,
                                t_end=self.t + self._horizon, record=False, drive=self.segment)
        end = tr.events[-1]
        return end.t, np.array(end.q_after), np.array(end.qd_after), tr.status.value, tr.stats["leaps"]
