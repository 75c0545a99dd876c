"""The contact modes of a servo drive: phi a degree of freedom, driven by a DC gear-motor.

Under ``drive.kind = "servo"`` the drive's sine is the servo's reference phi_ref(t), and phi
follows it only as well as the motor (:mod:`dynaclimb.model.actuator`) and the servo's gains
allow.  The integrated state of a mode extends that of :mod:`dynaclimb.model.modes`:

    s = (x, y, theta, x_dot, y_dot, theta_dot, motor_work, friction_work,
         phi, phi_dot, e_int, electric, copper, gear, joint_friction, current)

* phi, phi_dot (rad, rad/s): the hinge, now integrated;
* e_int (rad s): the integral of the servo's error e = phi_ref - phi (its I term);
* electric, copper, gear, joint_friction (J): the electrical energy drawn, and the copper,
  gearbox and joint-friction losses, integrated beside the motion so that the energy law
  (electric = mechanical work + losses + the inductance's stored energy) is checked to the
  integrator's tolerance (``tests/test_servo_drive.py``);
* current (A): the motor's, integrated only with an inductance ``motor.L_m`` > 0 (else it
  follows the voltage at once and this entry stays 0).

``motor_work`` is the hinge torque's work on the mechanism, whose kinetic energy includes the
rotor's (:func:`dynaclimb.model.servo_dynamics.rotor_inertia`).

Each mode also has the joint's direction ``joint_sign`` (+1, -1, or 0: held by its Coulomb
friction or by the gearbox's loss).  The gearbox's efficiency and the Coulomb torque switch
with the direction, so within a mode the torque law uses the mode's direction and stays
smooth, and the mode ends where phi_dot reaches 0 (guard ``joint_stop``).  There the joint
reverses if moving the other way is consistent (its phi_ddot has that sign), and is held
otherwise; a held joint (phi_ddot = 0, the holding torque solved for) moves again when one
direction becomes consistent (guard ``joint_slip``).  This is the joint's complementarity
problem, solved like the corners' by trying its states.

The servo's feed-forward is the torque that would give phi the reference's phi_ddot in
free flight at the current state (the mechanism's inverse dynamics, walls left out), made
into the voltage that gives it at the hinge's rate
(:func:`dynaclimb.model.actuator.feed_forward_voltage`).  It leaves the walls out on
purpose: a feed-forward that took the contact state's torque would jump where a sticking
corner lifts off with a tangential force left (unbounded friction), and a lift-off would
then have no consistent contact state.  In stance the PD terms make up the difference.  An
impact has no impulsive torque (:class:`~dynaclimb.model.contact.Joint` at the impulse
level).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import actuator as act
from dynaclimb.model import contact as ct
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.model import servo_dynamics as sd
from dynaclimb.model.modes import Guard, ModeSystem

__all__ = ["ServoMixin", "ServoModes", "SERVO_STATE", "N_STATE", "PHI",
           "PHI_DOT", "E_INT", "ELECTRIC", "COPPER", "GEAR", "JOINT_FRICTION", "CURRENT"]

PHI, PHI_DOT, E_INT, ELECTRIC, COPPER, GEAR, JOINT_FRICTION, CURRENT = range(8, 16)
"""Indices of the servo's entries in the integrated state (module docstring)."""
N_STATE = 16
SERVO_STATE = ("phi", "phi_dot", "e_int", "electric", "copper", "gear", "joint_friction",
               "current")
"""The names of s[8:16]."""


class ServoMixin:
    """What a servo drive changes in a mode system (planes or environment)."""

    def _init_servo(self) -> None:
        self.motor, self.servo = self.p.motor, self.p.servo
        self.rotor = sd.rotor_inertia(self.motor)
        self.joint_sign = 0.0
        self.joint_events = {"reversals": 0, "holds": 0, "releases": 0}
        # the drive's peak rate scales the joint_stop guard, as force_scale does the others
        self.phi_rate_scale = max(self.drive.A * self.drive.omega, 1e-6)

    # -- the state ---------------------------------------------------------------------
    def pack(self, run) -> np.ndarray:
        """The integrated state of ``run`` (q, q_dot, works, and the servo's entries)."""
        return np.array([*run.q[:3], *run.qd[:3], run.w_motor, run.w_fric, run.q[3], run.qd[3],
                         *run.servo_x])

    def unpack(self, run, s: np.ndarray) -> None:
        run.servo_x = np.array(s[E_INT:N_STATE], dtype=float)

    def start_extra(self) -> np.ndarray:
        """The servo's entries after phi, phi_dot at the start: all 0."""
        return np.zeros(N_STATE - E_INT)

    def full_state(self, t: float, s: np.ndarray):
        """(q, q_dot, phi_ref_ddot): phi from the state, the reference's acceleration."""
        return (np.array([s[0], s[1], s[2], s[PHI]]), np.array([s[3], s[4], s[5], s[PHI_DOT]]),
                self.drive.phi(t)[2])

    def phi_of(self, t: float, s: np.ndarray) -> float:
        return float(s[PHI])

    # -- the motor and servo -----------------------------------------------------------
    def feed_forward_torque(self, t: float, s: np.ndarray) -> float:
        """N m: the hinge torque that gives phi the reference's phi_ddot in free flight at
        (t, s) (module docstring)."""
        q, qd, phi_ddot = self.full_state(t, s)
        return float(ct.mode_dynamics(q, qd, self.robot, self.g, phi_ddot, (), self.mu,
                                      joint=ct.Joint(self.rotor, None))[1])

    def electrics(self, t: float, s: np.ndarray, sign: float) -> dict:
        """The servo's voltage, the motor's current and torques, and the power split (W),
        at state s, the joint moving in ``sign``."""
        m, sv = self.motor, self.servo
        phi_r, phid_r, _ = self.drive.phi(t)
        phid = float(s[PHI_DOT])
        tau_ff = self.feed_forward_torque(t, s) if sv.feed_forward else 0.0
        v_ff = act.feed_forward_voltage(m, tau_ff, phid, sign) if sv.feed_forward else 0.0
        v = act.servo_voltage(sv, m, phi_r - s[PHI], phid_r - phid, float(s[E_INT]), v_ff)
        back_emf = m.k_t * m.N * phid
        di = 0.0
        if m.L_m > 0.0:
            i = float(s[CURRENT])
            di = (v - m.R * i - back_emf) / m.L_m
            limited = abs(i) >= m.i_max and di * i > 0.0
            if limited:  # the driver holds the current at its limit
                di = 0.0
            v_t = m.R * i + back_emf + m.L_m * di
        else:
            i = act.current(m, v, phid)
            v_t = m.R * i + back_emf
        tau_g = act.gear_torque(m, m.k_t * i, phid, sign)
        tau_f = act.friction_torque(m, phid, sign)
        return dict(voltage=v, terminal_voltage=v_t, current=i, di=di, tau=tau_g + tau_f, tau_ff=tau_ff,
                    electric=v_t * i, copper=i * i * m.R, gear=m.k_t * i * m.N * phid - tau_g * phid,
                    friction=-tau_f * phid, phi_ref=phi_r)

    def joint(self, t: float, s: np.ndarray, sign: float, out: dict | None = None) -> ct.Joint:
        """The hinge for the contact problems at (t, s), moving in ``sign`` (0: held);
        ``out`` receives the :meth:`electrics` it computed."""
        e = self.electrics(t, s, sign)
        if out is not None:
            out.update(e)
        return ct.Joint(self.rotor, None if sign == 0.0 else e["tau"])

    def dynamics(self, t: float, s: np.ndarray, contacts):
        """(q, q_dot, q_ddot, tau, wall-frame forces) in the mode ``contacts``, the joint in
        the mode's direction."""
        return self._dynamics(t, s, contacts, self.joint_sign)[:5]

    def dynamics_with_electrics(self, t: float, s: np.ndarray, contacts):
        """:meth:`dynamics` and the :meth:`electrics` beside them, the joint in the mode's
        direction: (q, q_dot, q_ddot, tau, wall-frame forces, electrics) (a sample's)."""
        return self._dynamics(t, s, contacts, self.joint_sign)

    def _dynamics(self, t, s, contacts, sign):
        q, qd, phi_ddot = self.full_state(t, s)
        out: dict = {}
        joint = self.joint(t, s, sign, out)
        qdd, tau, lam = self.mode_forces(q, qd, 0.0 if sign == 0.0 else phi_ddot, contacts,
                                         joint=joint)
        return q, qd, qdd, tau, lam, out

    def vector_field(self, contacts):
        sign = self.joint_sign
        cache: dict = {}

        def dyn_full(t, s):
            key = (t, s.tobytes())
            if cache.get("key") != key:
                cache["key"] = key
                cache["val"] = self._dynamics(t, s, contacts, sign)
            return cache["val"]

        def dyn(t, s):
            return dyn_full(t, s)[:5]

        def rhs(t, s):
            with np.errstate(all="ignore"):
                q, qd, qdd, tau, lam, e = dyn_full(t, s)
                friction_power = 0.0
                for c, l in zip(contacts, lam):
                    if c.state != ct.STICK:
                        friction_power += l[1] * self.tangential_velocity(q, qd, c)
                return np.array([s[3], s[4], s[5], qdd[0], qdd[1], qdd[2], tau * qd[3],
                                 friction_power, s[PHI_DOT], qdd[3], e["phi_ref"] - s[PHI],
                                 e["electric"], e["copper"], e["gear"], e["friction"], e["di"]])

        return dyn, rhs

    def guards(self, contacts, dyn, release_gaps, muted, y_com0) -> list[Guard]:
        out = super().guards(contacts, dyn, release_gaps, muted, y_com0)
        sign, scale = self.joint_sign, self.phi_rate_scale
        if sign != 0.0:
            def g_stop(t, s):
                return sign * s[PHI_DOT] / scale

            def g_stop_vec(t, S):
                return sign * S[PHI_DOT] / scale

            out.append(Guard(("joint_stop",), g_stop, g_stop_vec))
        else:
            def g_slip(t, s):
                return self.held_margin(t, s, contacts)

            out.append(Guard(("joint_slip",), g_slip))
        return out

    def moving_acceleration(self, t, s, contacts, sign: float) -> float:
        """phi_ddot if the joint moved in direction ``sign`` from (t, s)."""
        return float(self._dynamics(t, s, contacts, sign)[2][3])

    def held_margin(self, t, s, contacts) -> float:
        """> 0 while neither direction of motion is consistent (the joint stays held): the
        smaller of -phi_ddot(+1) and phi_ddot(-1), over the acceleration scale."""
        up = self.moving_acceleration(t, s, contacts, 1.0)
        down = self.moving_acceleration(t, s, contacts, -1.0)
        return min(-up, down) / self.accel_scale

    def joint_after(self, t, s, contacts, old: float) -> float:
        """The joint's direction at a state with phi_dot = 0: the reversal of ``old`` if it is
        consistent, else ``old`` again if that is, else held (0)."""
        for sign in ((-old, old) if old != 0.0 else (1.0, -1.0)):
            if sign * self.moving_acceleration(t, s, contacts, sign) > 0.0:
                return sign
        return 0.0

    def sign_of_rate(self, phi_dot: float) -> float:
        """The direction of a joint moving at phi_dot (a velocity jump sets it)."""
        return 0.0 if phi_dot == 0.0 else math.copysign(1.0, phi_dot)

    # -- the contact problems with the servo's joint -----------------------------------
    def _joint_now(self, q, qd, phi_ddot):
        """The joint of a boundary solve (a reset's contact problem) at q, q_dot and the
        run's time and servo entries, which the run sets (``t_now``, ``servo_x_now``)."""
        return self.joint(self.t_now, self._s_now(q, qd), self.joint_sign)

    def _s_now(self, q, qd) -> np.ndarray:
        s = np.zeros(N_STATE)
        s[0:3], s[3:6], s[PHI], s[PHI_DOT] = q[:3], qd[:3], q[3], qd[3]
        s[E_INT:] = self.servo_x_now
        return s

    def energy_kinetic(self, q, qd) -> float:
        """The mechanism's kinetic energy with the rotor's (J)."""
        return 0.5 * float(qd @ (self._mass(q) @ qd))


class ServoModes(ServoMixin, ModeSystem):
    """The planes' modes with a servo drive."""

    def __init__(self, params):
        super().__init__(params)
        self._init_servo()
        self.t_now, self.servo_x_now = params.start.t0, np.zeros(N_STATE - E_INT)

    def _mass(self, q):
        return model.mass_matrix(q, self.robot) + self.rotor

    def mode_forces(self, q, qd, phi_ddot, contacts, joint=None):
        if joint is None:  # a reset's probe: the run's joint, a held one at phi_ddot = 0
            phi_ddot = 0.0 if self.joint_sign == 0.0 else phi_ddot
            joint = self._joint_now(q, qd, phi_ddot)
        return ct.mode_dynamics(q, qd, self.robot, self.g, phi_ddot, contacts, self.mu,
                                joint=joint)

    def project(self, q, qd, contacts):
        return ct.project_velocities(q, qd, self.robot, contacts, self.mu,
                                     joint=ct.Joint(self.rotor, None if self.joint_sign == 0.0 else 0.0))

    def solve_force(self, q, qd, phi_ddot, pairs, previous, forbid=None):
        phi_ddot = 0.0 if self.joint_sign == 0.0 else phi_ddot
        sol = ct.solve_contacts(q, qd, self.robot, self.g, phi_ddot, pairs, mu=self.mu,
                                level="force", previous=previous, forbid=forbid,
                                slip_tol=rules.SLIP_TOL, force_scale=self.force_scale,
                                accel_scale=self.accel_scale,
                                joint=self._joint_now(q, qd, phi_ddot))
        self._note(sol)
        return sol

    def solve_impulse(self, q, qd, pairs, previous, e: float | None = None):
        e = self.e if e is None else e
        sol = ct.solve_contacts(q, qd, self.robot, self.g, 0.0, pairs, mu=self.mu, e=e,
                                level="impulse", previous=previous, slip_tol=rules.SLIP_TOL,
                                force_scale=self.impulse_scale, accel_scale=self.velocity_scale,
                                joint=ct.Joint(self.rotor, 0.0))
        self._note(sol)
        return sol

