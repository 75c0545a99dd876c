"""The climber as a Gymnasium environment: one step is one leap, one action one drive setting.

``gymnasium.make("dynaclimb/Climb-v0")`` is paper-sim's robot between the parallel planes;
``dynaclimb/ClimbTaper-v0``, ``ClimbSteps``, ``ClimbPegs``, ``ClimbTilt`` and ``ClimbMixed``
draw a seeded course of that kind (:func:`dynaclimb.environment.courses.course`, tier
``moderate`` unless ``tier=`` is given) at every ``reset``.

* **Step.** The robot has just landed on a wall.  The action sets the drive's next segment
  (:func:`dynaclimb.model.drive.join`: joined C2 at the landing), and the engine runs to
  the next landing (:class:`dynaclimb.simulation.compiled.stepper.LeapStepper`: the compiled
  planes loop between the planes, the compiled scene engine on a course).
* **Action** (Box, float64): (A, omega, offset) in rad, rad/s, rad, within
  :data:`ACTION_LOW` and :data:`ACTION_HIGH`.  An action outside the box is clipped into it.
* **Observation** (Box, float64): the landing's state, then the sensor's scan of the walls
  and pegs ahead (:class:`dynaclimb.control.sensing.Sensor`, its layout).  The state part,
  :data:`STATE_NAMES`: the wall landed on (-1 left, +1 right), theta, the hinge's x_dot and
  y_dot, theta_dot, the sine and cosine of the drive's angle omega t + phase, phi and
  phi_dot (rad, m/s, rad/s), each clipped into :data:`STATE_LOW`, :data:`STATE_HIGH`.
* **Reward**: the CoM's rise over the leap (m, along "up"), less ``energy_weight`` times the
  drive's positive work over it expressed as a height, max(W, 0) / (m g_eff) (m).  At the
  default weight of 0.1, a joule costs a tenth of the height it could lift the robot.
* **Termination**: the leap did not land (a fall, a jam, the robot leaving the channel, or
  any other end: ``info["status"]``); or, on a course, the CoM passed the course's top
  (``info["success"]``).  **Truncation** at ``max_leaps`` leaps.
* **Reset** is seeded: it draws the course (a seed from ``np_random``) and the start's
  perturbation (hinge x within +/- 0.5 mm and theta within +/- 0.02 rad, times
  ``start_noise``), then runs the paper's drive to the first landing.
  ``reset(options={"course_seed": s})`` on a course variant takes the course
  ``course(kind, tier, s, course_length)`` instead (s a whole number >= 0), the suite's
  course of that seed; with ``start_noise=0`` the start is the suite's too.
* **Render**: ``render_mode="rgb_array"`` returns the robot at its landing in its channel as
  an image (H, W, 3); ``"human"`` shows the same in a matplotlib window.

The design's motor torque limit: with ``torque_limit`` (N m) a leap whose drive asks more
than that peak torque is ended (``info["status"] = "torque_limit"``), found from the leap's
dense samples (which cost a recorded run of the leap).

A servo drive (``params`` with ``drive.kind = "servo"``, between the parallel planes: ``kind``
None) takes the action as the servo's reference: the segment becomes phi_ref(t), and the
servo's whole state carries from landing to landing (the stepper's module docstring).  The
observation is the landing's state as above, phi and phi_dot the joint's own; the reward's
work is the hinge's.  ``info`` adds ``electric`` (J, the electrical energy drawn over the
leap), ``current_peak`` (A) and ``tracking_peak`` (rad, the largest |phi_ref - phi|) over the
leap, and at the landing ``tracking_error`` (rad, phi_ref - phi), ``e_int`` (rad s, the
servo's integral) and ``current_state`` (A, the inductance's current; 0 without one).
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from dynaclimb.control.actions import ACTION_HIGH, ACTION_LOW
from dynaclimb.control.checks import check_number
from dynaclimb.control.sensing import Sensor
from dynaclimb.environment.courses import FLAT_BELOW, KINDS, TIERS, course
from dynaclimb.errors import ParameterError
from dynaclimb.params import ClimberParams, preset
from dynaclimb.simulation.compiled.stepper import LeapStepper

_E_INT, _CURRENT = 10, 15
"""The servo state's e_int and current (dynaclimb.simulation.compiled.servo's E_INT, CURRENT)."""

__all__ = ["ClimbEnv", "ACTION_LOW", "ACTION_HIGH", "STATE_NAMES", "STATE_LOW", "STATE_HIGH",
           "ENERGY_WEIGHT"]


STATE_NAMES = ("wall", "theta", "x_dot", "y_dot", "theta_dot", "sin_angle", "cos_angle", "phi", "phi_dot")
STATE_LOW = np.array([-1.0, -math.pi, -10.0, -10.0, -300.0, -1.0, -1.0, -math.pi, -300.0])
STATE_HIGH = -STATE_LOW
_LOW, _HIGH = STATE_LOW.tolist(), STATE_HIGH.tolist()

ENERGY_WEIGHT = 0.1
"""Default weight of the drive's work in the reward (a joule as a tenth of the height it lifts)."""

_START_X, _START_THETA = 0.5e-3, 0.02
"""Half-ranges (m, rad) of the start's perturbation at start_noise = 1."""

_DRAWS = 20
"""Draws reset makes for a start that lands, before it gives up with one line."""


def _check_number(name: str, v, lo: float, hi: float | None = None, *, whole: bool = False) -> None:
    check_number("ClimbEnv", name, v, lo, hi, whole=whole)


class ClimbEnv(gym.Env):
    """The climb, one leap per step (module docstring).

    ``kind``: None (the parallel planes) or a course kind (:data:`KINDS`), ``tier`` its tier
    (:data:`TIERS`), ``course_length`` its length (m); ``params``: the robot, drive, contact
    and tolerances (default paper-sim's); ``max_leaps``: the truncation budget;
    ``energy_weight``, ``start_noise``, ``torque_limit`` (N m or None) and ``render_mode``.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, kind: str | None = None, tier: str = "moderate", params: ClimberParams | None = None,
                 max_leaps: int = 400, energy_weight: float = ENERGY_WEIGHT, start_noise: float = 1.0,
                 torque_limit: float | None = None, course_length: float = 1.0,
                 render_mode: str | None = None) -> None:
        if kind is not None and kind not in KINDS:
            raise ParameterError(f"ClimbEnv kind = {kind!r}: allowed None or one of {', '.join(KINDS)}; "
                                 "give one")
        if tier not in TIERS:
            raise ParameterError(f"ClimbEnv tier = {tier!r}: allowed one of {', '.join(TIERS)}; give one")
        _check_number("max_leaps", max_leaps, 1, 100_000, whole=True)
        _check_number("energy_weight", energy_weight, 0.0)
        _check_number("start_noise", start_noise, 0.0, 10.0)
        _check_number("course_length", course_length, 0.05, 10.0)
        if torque_limit is not None:
            _check_number("torque_limit", torque_limit, 1e-12)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(f"ClimbEnv render_mode = {render_mode!r}: allowed None, rgb_array or "
                                 "human; give one")
        base = preset("paper-sim") if params is None else params
        if not isinstance(base, ClimberParams):
            raise ParameterError("ClimbEnv params: allowed a ClimberParams (dynaclimb.preset(...)) or None")
        if base.servo_driven and kind is not None:
            raise ParameterError(f"ClimbEnv kind = {kind!r} with drive.kind = 'servo': allowed kind None "
                                 "(a servo drive runs between the parallel planes only); use "
                                 "dynaclimb/Climb-v0 or a prescribed drive")
        self.base, self.kind, self.tier, self.course_length = base, kind, tier, float(course_length)
        self.max_leaps, self.energy_weight = int(max_leaps), float(energy_weight)
        self.start_noise, self.torque_limit = float(start_noise), torque_limit
        self.render_mode = render_mode
        self.top = FLAT_BELOW + self.course_length if kind is not None else math.inf
        """m: the height of the course's top (success), inf between the planes."""
        self._weight_per_joule = 1.0 / (base.robot.m_total * base.gravity.g_eff)
        first = base if kind is None else dataclasses.replace(base, environment=course(kind, tier, 0))
        self.sensor = Sensor(first)
        self.action_space = spaces.Box(ACTION_LOW.copy(), ACTION_HIGH.copy(), dtype=np.float64)
        low = np.concatenate([STATE_LOW, self.sensor.low])
        high = np.concatenate([STATE_HIGH, self.sensor.high])
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self._n_obs = len(low)
        self._stepper = LeapStepper(first) if kind is None else None
        self._params = first
        self._leap = None
        self._n = 0
        self._window = None

    # -- the Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        fixed = self._course_seed(options)
        for i in range(_DRAWS):
            if self.kind is not None and (fixed is None or i == 0):  # a given course is built once
                cs = int(self.np_random.integers(0, 2**31 - 1)) if fixed is None else fixed
                env = course(self.kind, self.tier, cs, self.course_length)
                self._params = dataclasses.replace(self.base, environment=env)
                self.sensor = Sensor(self._params)
                self._stepper = LeapStepper(self._params)
            u = self.np_random.uniform(-1.0, 1.0, 2) * self.start_noise
            s = self._params.start
            start = dataclasses.replace(s, x=s.x + u[0] * _START_X, theta=s.theta + u[1] * _START_THETA)
            try:
                leap = self._stepper.reset(start)
            except ParameterError:
                continue  # the drawn start put a corner beyond a wall: draw again
            if leap.status == "completed":
                break
        else:
            raise ParameterError(f"ClimbEnv reset: no start of {_DRAWS} draws landed on a wall; allowed: a "
                                 "robot and drive whose start lands (paper-sim's does); lower start_noise")
        self._leap, self._n = leap, 0
        return self._observation(leap), self._info(leap, success=False)

    def step(self, action):
        if self._leap is None:
            raise ParameterError("ClimbEnv step before reset: allowed after reset(); call reset first")
        try:
            a = np.asarray(action, dtype=float).reshape(3)
        except (TypeError, ValueError):
            raise ParameterError(f"ClimbEnv action = {action!r:.60}: allowed three numbers (A rad, omega "
                                 "rad/s, offset rad); give them") from None
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"ClimbEnv action = {a.tolist()}: allowed finite numbers; give them")
        a = np.clip(a, ACTION_LOW, ACTION_HIGH)
        leap = self._stepper.step(float(a[0]), float(a[1]), float(a[2]))
        status = leap.status
        if status == "completed" and self.torque_limit is not None and self._over_torque():
            status = "torque_limit"
        landed = status == "completed"
        self._n += 1
        work = leap.motor_work if math.isfinite(leap.motor_work) else 0.0
        reward = (leap.dy if landed else 0.0) - self.energy_weight * max(work, 0.0) * self._weight_per_joule
        success = landed and leap.y_com >= self.top
        terminated = (not landed) or success
        truncated = not terminated and self._n >= self.max_leaps
        self._leap = leap
        return (self._observation(leap), float(reward), bool(terminated), bool(truncated),
                self._info(leap, success, status))

    def render(self):
        if self.render_mode is None or self._leap is None:
            return None
        from dynaclimb.plot.landing import LandingWindow, landing_frame

        frame = landing_frame(self._params, self._leap.q,
                              f"leap {self._n}, CoM at {self._leap.y_com:.3f} m")
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = LandingWindow(self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self):
        if self._window is not None:
            self._window.close()
            self._window = None

    # -- pieces ------------------------------------------------------------------------------
    def _course_seed(self, options: dict | None) -> int | None:
        """``options["course_seed"]``, checked: the seed of the course to draw, or None."""
        if not options or "course_seed" not in options:
            return None
        v = options["course_seed"]
        if self.kind is None:
            raise ParameterError(f"ClimbEnv reset course_seed = {v!r}: allowed on a course variant only "
                                 "(dynaclimb/ClimbTaper-v0 ... ClimbMixed-v0); leave it out here")
        _check_number("reset course_seed", v, 0, 2**63 - 1, whole=True)
        return int(v)

    def _observation(self, leap) -> np.ndarray:
        seg = self._stepper.segment
        angle = seg.omega * leap.t + seg.phase
        q, qd = leap.q, leap.qd
        state = (1.0 if leap.wall == 1 else -1.0, q[2], qd[0], qd[1], qd[2], math.sin(angle),
                 math.cos(angle), q[3], qd[3])
        obs = np.empty(self._n_obs)
        for i, (v, lo, hi) in enumerate(zip(state, _LOW, _HIGH)):
            obs[i] = lo if v < lo else (hi if v > hi else v)  # a NaN would fail the scan's check
        self.sensor.scan(q, out=obs[len(state):])
        return obs

    def _info(self, leap, success: bool, status: str | None = None) -> dict:
        info = {"status": status or leap.status, "dy": leap.dy, "motor_work": leap.motor_work,
                "t": leap.t, "y_com": leap.y_com, "leaps": self._n, "success": bool(success),
                "handed_over": leap.handed_over}
        if leap.servo is not None:  # a servo drive's leap (module docstring)
            info.update(electric=leap.electric, current_peak=leap.current_peak,
                        tracking_peak=leap.tracking_peak,
                        tracking_error=float(self._stepper.segment.phi(leap.t)[0] - leap.q[3]),
                        e_int=float(leap.servo[_E_INT]), current_state=float(leap.servo[_CURRENT]))
        return info

    def _over_torque(self) -> bool:
        """The leap just taken, run again recorded on the reference (LeapStepper.replay):
        its peak |tau| against the limit."""
        tau = self._stepper.replay().tau
        return bool(len(tau) and np.max(np.abs(tau)) > self.torque_limit)
