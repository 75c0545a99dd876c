"""The checks :func:`dynaclimb.simulation.simulate` makes before any engine runs.

Each bad argument raises :class:`~dynaclimb.params.ParameterError` with one line, the same
for every engine: the arguments themselves (:func:`check_arguments`), a start the run has
already finished or cannot resolve (:func:`check_start`), and the cost of the run
(:func:`dynaclimb.simulation.budget.check`).

A start with a corner beyond a wall (deeper than ``tolerances.penetration``) is refused too,
with the message both engines give when they meet it.

What ``channel.height`` means: the run ends (status ``left_channel``) when the CoM rises
through it, so a start must have its CoM below it.

How far from the origin a start may lie: double precision resolves a coordinate ``u`` only
to ``eps |u|`` (eps = 2.2e-16).  The finest length the engines decide is the width of the
band around the touch distance, ``rules.TOUCH_BAND`` (0.2 nm: who joins an impact), so a
start height must satisfy ``eps |y| <= 0.2 nm``, ``|y| <= 9.0e5 m``.  A time ``t`` is
resolved to ``eps |t|``, during which the robot moves ``v eps |t|`` at the gait's speed
scale v (``rules.scales``, l_p A omega: 2 m/s for paper-sim), so every time of the run
must satisfy ``v eps |t| <= 0.2 nm``: ``|t| <= 4.4e5 s`` for paper-sim.  Beyond these the
guards are decided by round-off: a wrong gait, or a contact missed.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from dynaclimb.model import contact
from dynaclimb.model.scene import uses_scene
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.params import ClimberParams, ParameterError, real_number

__all__ = ["check_arguments", "check_leaps", "check_t_end", "check_start", "RESOLVED_LENGTH",
           "largest_height", "latest_time"]

RESOLVED_LENGTH = rules.TOUCH_BAND[1] - rules.TOUCH_BAND[0]
"""m: the finest length the engines decide (the touch band's width); a start coordinate, and
the distance moved in one time round-off, must stay above its round-off (eps |value|)."""

_EPS = sys.float_info.epsilon


def check_arguments(params: ClimberParams, leaps, t_end) -> tuple[int | None, float | None]:
    """(leaps, t_end) as the engines take them, or a one-line ParameterError."""
    if not isinstance(params, ClimberParams):
        raise ParameterError(f"params = {_short(params)} is not a ClimberParams; allowed: a "
                             "dynaclimb.ClimberParams, e.g. dynaclimb.preset('paper-sim')")
    return check_leaps(leaps), check_t_end(t_end, params)


def check_leaps(leaps) -> int | None:
    """``leaps`` as an int (a whole number >= 1), or None; else a one-line ParameterError."""
    if leaps is None:
        return None
    value = real_number(leaps)
    if value is None or not math.isfinite(value) or value != math.floor(value) or value < 1:
        raise ParameterError(f"leaps = {_short(leaps)} is not a whole number of leaps; allowed: a "
                             "whole number >= 1, or None (stop at t_end only); pass e.g. leaps=40")
    return int(value)


def check_t_end(t_end, params: ClimberParams) -> float | None:
    """``t_end`` as a float after ``start.t0``, or None; else a one-line ParameterError."""
    if t_end is None:
        return None
    value = real_number(t_end)
    t0 = params.start.t0
    if value is None or not math.isfinite(value) or value <= t0:
        raise ParameterError(f"t_end = {_short(t_end)} is not a finite time after start.t0 = {t0:g} s; "
                             f"allowed: a number > {t0:g} (s), or None (the default: (leaps + 10) "
                             "forcing periods after the start)")
    return value


def largest_height() -> float:
    """Largest |start.y| double precision resolves to RESOLVED_LENGTH (m)."""
    return RESOLVED_LENGTH / _EPS


def latest_time(params: ClimberParams) -> float:
    """Largest |t| at which a time round-off moves the robot less than RESOLVED_LENGTH (s)."""
    v_scale = rules.scales(params.robot, params.drive, params.gravity.g_eff)[3]
    return RESOLVED_LENGTH / (v_scale * _EPS)


def check_start(params: ClimberParams, t_stop: float) -> None:
    """A start below channel.height, and a start and end time ``t_stop`` (s) double precision
    resolves (module docstring); else a one-line ParameterError."""
    s, height = params.start, params.channel.height
    if abs(s.y) > largest_height():
        raise ParameterError(f"start.y = {s.y:g} m is too far from the origin for double precision to "
                             f"resolve the contacts; allowed: |start.y| <= {largest_height():.3g} m; "
                             "measure heights from a nearer origin")
    latest = latest_time(params)
    if abs(s.t0) > latest:
        raise ParameterError(f"start.t0 = {s.t0:g} s is too late for double precision to resolve the "
                             f"contacts; allowed: |start.t0| <= {latest:.3g} s; start near t0 = 0 "
                             "(shift drive.phase by omega t0 for the same drive)")
    if abs(t_stop) > latest:
        raise ParameterError(f"the run would reach t = {t_stop:.3g} s, too late for double precision "
                             f"to resolve the contacts; allowed: times <= {latest:.3g} s; ask fewer "
                             "leaps or an earlier t_end")
    _, q, _ = rules.start_state(params)
    if uses_scene(params):
        from dynaclimb.model.scene_modes import SceneModes, height as com_height

        refusal = SceneModes(params).start_refusal(q)
        if refusal:
            raise ParameterError(refusal)
        y_com = com_height(q, params.robot, params.gravity.direction)
    else:
        gaps = contact.gap(q, params.robot, params.channel.d)
        if np.any(gaps < -params.tolerances.penetration):
            c, w = np.unravel_index(np.argmin(gaps), gaps.shape)
            raise ParameterError(rules.message_bad_start(model.CORNERS[c], model.WALLS[w], -gaps[c, w],
                                                         params.channel.d))
        y_com = float(model.com(q, params.robot)[1])
    if math.isfinite(height):
        if y_com >= height:
            raise ParameterError(f"start.y = {s.y:g} m puts the CoM at {y_com:.4g} m, at or above "
                                 f"channel.height = {height:g} m (where a run ends); allowed: a start "
                                 "with the CoM below channel.height; lower start.y or raise "
                                 "channel.height")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
