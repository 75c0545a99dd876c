"""One leap of a servo drive from a carried state: the leap stepper's servo step.

A servo drive's state at a landing is more than the landing's q and q_dot: the servo's
16-entry state of :mod:`.servo` (x, y, theta, their rates, the motor and friction work, phi,
phi_dot, e_int, the electrical energy and its copper, gearbox and joint-friction parts, the
current) and the joint's direction (+1, -1, 0 held).  :func:`compiled_leap` runs one leap
from it with one call of :func:`.servo_loop.run_servo` (leaps = 1), which starts exactly
where the previous leap ended: the integral, the current and the energies go on, nothing is
reset at a landing, and the run's carry (:mod:`dynaclimb.simulation.carry`: the mode after
the landing's impact, its release offsets, the fall level, the last impact wall, the
chatter window) goes on too, so that open-loop leaps are the uninterrupted run's.

A leap the compiled engine does not decide (status "unsupported": a sign test too close to
call) is run by :func:`reference_leap` on the scipy reference from the same full state
(``reference.simulate(..., servo_start=...)``), so the hand-over is exact for any servo
(an integral gain, an inductance) and the episode goes on from the reference's landing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dynaclimb.simulation.compiled import loop as _loop
from dynaclimb.simulation.compiled.buffers import SAMPLE_COLS
from dynaclimb.simulation.compiled.servo import E_INT, N_STATE, PHI, PHI_DOT
from dynaclimb.simulation.compiled.servo_api import SERVO_SAMPLES
from dynaclimb.simulation.compiled.servo_loop import run_servo, servo_sample_cols

__all__ = ["ServoLeapEnd", "compiled_leap", "reference_leap", "UNSUPPORTED"]

UNSUPPORTED = _loop.UNSUPPORTED
"""run_servo's status code of a state it does not decide."""

_PHI_REF = SAMPLE_COLS + SERVO_SAMPLES.index("phi_ref")
_CURRENT = SAMPLE_COLS + SERVO_SAMPLES.index("current")
_PHI_SAMPLE = 4
"""Sample columns: phi_ref and the current (the servo's), phi (q's last)."""


@dataclass(frozen=True)
class ServoLeapEnd:
    """How one servo leap ended."""

    status: str
    """Status values ("completed" when it ran to its landing, "unsupported", "bad_start", ...)."""
    t: float
    """s: the end's time."""
    state: np.ndarray
    """The 16-entry servo state at the end (:mod:`.servo`'s order; works and energies
    cumulative over the episode, J)."""
    sign: float
    """The joint's direction at the end (+1, -1, 0 held)."""
    n_leaps: int
    """Leaps the run counted (1 at a landing)."""
    current_peak: float = math.nan
    """A: the largest |motor current| over the leap's samples (nan: not sampled)."""
    tracking_peak: float = math.nan
    """rad: the largest |phi_ref - phi| over the leap's samples (nan: not sampled)."""
    aux: np.ndarray | None = None
    """run_servo's aux (a bad start's worst corner, wall and gap)."""


def compiled_leap(P: np.ndarray, state: np.ndarray, sign: float, carry: np.ndarray, t: float,
                  t_end: float, max_events: float, peaks: bool) -> ServoLeapEnd:
    """One leap of the compiled servo engine from ``state`` (16 entries), the joint's
    direction ``sign`` (nan: the way phi_dot points, a run's start) and the run's ``carry``
    (:func:`.loop.carry_size` floats, all 0 for a fresh start; written with the leap's end)
    at ``t`` (s), to its landing or ``t_end`` (s); ``P`` holds the segment in force and the
    fall level.  ``peaks``: record the leap's samples (every tolerances.sample_dt and at
    each event) for the peak current and tracking error."""
    out = run_servo(P, state, float(t), 1, float(t_end), False, bool(peaks), float(max_events),
                    servo_sample_cols(), float(sign), carry)
    code, _reason, aux, t_end_, s, sign_end, n_leaps = out[:7]
    SM, n_sm = out[11], out[12]
    current_peak = tracking_peak = math.nan
    if peaks and n_sm:
        rows = SM[:n_sm]
        current_peak = float(np.max(np.abs(rows[:, _CURRENT])))
        tracking_peak = float(np.max(np.abs(rows[:, _PHI_REF] - rows[:, _PHI_SAMPLE])))
    return ServoLeapEnd(_loop.STATUS[code], float(t_end_), s.copy(), float(sign_end), int(n_leaps),
                        current_peak, tracking_peak, aux)


def reference_leap(params, segment, state: np.ndarray | None, sign: float, t_end: float):
    """One leap on the reference engine, recorded, from ``params.start`` (x, y, theta and
    their rates at the leap's start) and the servo's entries of ``state`` with the joint's
    ``sign`` (``state`` None: the episode's own start, phi on its reference), under the drive
    segment ``segment``, to its landing or ``t_end`` (s).  Returns (ServoLeapEnd, the
    Trajectory); the end's works and energies go on from ``state``'s."""
    from dynaclimb.simulation import reference  # the hand-over and the checks only

    servo_start = None if state is None else (state[PHI:].copy(), float(sign))
    tr = reference.simulate(params, leaps=1, t_end=t_end, record=True, drive=segment,
                            servo_start=servo_start)
    return _end_of(tr, state), tr


def _end_of(tr, state: np.ndarray | None) -> ServoLeapEnd:
    """The ServoLeapEnd of a recorded reference leap that started from ``state``."""
    end = tr.events[-1]
    s = np.zeros(N_STATE)
    s[0:3], s[3:6] = end.q_after[:3], end.qd_after[:3]
    s[PHI], s[PHI_DOT] = end.q_after[3], end.qd_after[3]
    s[E_INT:] = [tr.stats["servo_end"][k] for k in SERVO_SAMPLES[:6]]
    if state is not None:
        s[6], s[7] = state[6], state[7]
    current_peak = tracking_peak = math.nan
    if len(tr.t):
        s[6] += float(tr.motor_work[-1] - tr.motor_work[0])
        s[7] += float(tr.friction_work[-1] - tr.friction_work[0])
        current_peak = float(np.max(np.abs(tr.servo["current"])))
        tracking_peak = float(np.max(np.abs(tr.servo["phi_ref"] - tr.q[:, 3])))
    return ServoLeapEnd(tr.status.value, float(end.t), s, float(tr.stats["joint_sign"]),
                        int(tr.stats["leaps"]), current_peak, tracking_peak)
