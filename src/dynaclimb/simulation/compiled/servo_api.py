"""The Python entry of the compiled servo engine: one run of :mod:`.servo_loop` as a Trajectory.

The Trajectory is the reference's for a servo drive
(:func:`dynaclimb.simulation.reference.simulate`): the same arrays (the kinetic energy with
the rotor's), events, status and message, ``traj.servo`` with the reference's
``SERVO_SAMPLES``, and ``stats["joint_events"]``, ``stats["servo_end"]`` and
``stats["joint_sign"]`` (the joint's direction at the end: +1, -1, 0 held).
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from dynaclimb.model import rules
from dynaclimb.model.scene import uses_scene
from dynaclimb.params import ClimberParams, ParameterError
from dynaclimb.simulation.compiled import api
from dynaclimb.simulation.compiled import loop as _loop
from dynaclimb.simulation.compiled.buffers import SAMPLE_COLS
from dynaclimb.simulation.compiled.layout import pack
from dynaclimb.simulation.compiled.servo import N_STATE, PHI, PHI_DOT
from dynaclimb.simulation.compiled.servo_loop import JOINT_COUNTS, run_servo, servo_sample_cols
from dynaclimb.trajectory import Trajectory

__all__ = ["simulate", "start_state", "SERVO_SAMPLES"]

SERVO_SAMPLES = ("e_int", "electric", "copper", "gear", "joint_friction", "current_state",
                 "phi_ref", "voltage", "terminal_voltage", "current", "tau_ff")
"""The reference's names of ``Trajectory.servo`` (reference.SERVO_SAMPLES, without importing
scipy), in the order of the sample rows' servo columns (integrate.SERVO_COLS)."""


def start_state(params: ClimberParams) -> tuple[float, np.ndarray]:
    """(t0, the servo state at the start): the reference's start (rules.start_state, phi on
    its reference), the servo's entries 0."""
    t0, q, qd = rules.start_state(params)
    s = np.zeros(N_STATE)
    s[0:3], s[3:6], s[PHI], s[PHI_DOT] = q[:3], qd[:3], q[3], qd[3]
    return t0, s


def simulate(params: ClimberParams, *, leaps: int | None = 40, t_end: float | None = None,
             record: bool = True) -> Trajectory:
    """One run of a servo drive on the compiled engine (the arguments and result of
    :func:`dynaclimb.simulation.simulate`, ``stats["engine"] == "compiled"``).

    A servo drive in an environment or under tilted gravity raises :class:`ParameterError`
    (the reference's words); a state the engine does not decide raises
    :class:`~.api.FastPathUnsupported` (without a partial run: a servo run cannot be handed
    over at a landing)."""
    if not params.servo_driven:
        raise ParameterError("compiled servo engine: drive.kind = 'prescribed'; allowed: "
                             "drive.kind = 'servo' (the planes engine runs the prescribed drive)")
    if uses_scene(params):
        raise ParameterError(rules.message_servo_planes_only())
    wall_clock = _time.perf_counter()
    P = pack(params)
    if t_end is None:
        t_end = api.default_t_end(params, leaps)
    t0, s0 = start_state(params)
    out = run_servo(P, s0, float(t0), -1 if leaps is None else int(leaps), float(t_end), True, bool(record),
                    float(params.tolerances.max_events), servo_sample_cols(), math.nan,
                    np.zeros(_loop.carry_size(P)))
    (code, reason, aux, t, s, sign, n_leaps, _n_events, nfev, EV, n_ev, SM, n_sm, modes_c, counts) = out
    status = _loop.STATUS[code]
    if status == "bad_start":
        raise api._bad_start(params, aux)
    if status == "unsupported":
        raise api.FastPathUnsupported(f"compiled engine unsupported at t={t:.6g} s: {api._reason(reason)}",
                                      t=float(t))
    q = s[[0, 1, 2, PHI]].copy()
    qd = s[[3, 4, 5, PHI_DOT]].copy()
    traj = api._trajectory(params, status, reason, aux, t, q, qd, n_leaps, leaps, nfev, EV, n_ev, SM, n_sm,
                           modes_c, record, wall_clock)
    traj.stats["joint_events"] = {k: int(c) for k, c in zip(JOINT_COUNTS, counts)}
    traj.stats["servo_end"] = dict(zip(SERVO_SAMPLES[:6], map(float, s[PHI + 2:N_STATE])))
    traj.stats["joint_sign"] = float(sign)
    traj.stats["wall_time"] = _time.perf_counter() - wall_clock
    if record:
        cols = SM[:n_sm, SAMPLE_COLS:]
        traj.servo = {k: cols[:, i].copy() for i, k in enumerate(SERVO_SAMPLES)}
    return traj
