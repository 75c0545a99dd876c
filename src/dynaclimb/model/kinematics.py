"""The climber's rigid-body model, eq. (1) of the paper: M(q) q_ddot + N(q, q_dot) = B tau + J^T F.

Coordinates q = (x, y, theta, phi):

========  =====  ==============================================================
symbol    unit   meaning
========  =====  ==============================================================
x, y      m      the hinge H (motor axis); walls at x = -d/2 and x = +d/2
theta     rad    body angle from vertical; > 0 tilts the body's top toward +x
phi       rad    pendulum angle relative to the body (same sense as theta)
========  =====  ==============================================================

Body axis e = (sin theta, cos theta), body normal n = (cos theta, -sin theta).
Masses: m_b at H; the body's own m_body at H + body_com e (inertia I_body); the bob m_p
at H + l_p (sin psi, cos psi) with psi = theta + phi its absolute angle (inertia I_p).
Corners: H + a e + b n with a in {-hinge_height, L - hinge_height}, b in {-W/2, +W/2}.

Two facts of this model shape the rest of the code:

* The rotational rows of N carry gravity only: theta and phi enter the kinetic energy
  through absolute angles, so their Coriolis terms cancel exactly.
* With the paper's massless body (m_body = I_body = I_p = 0) the theta and phi rows of M
  are equal, so M is singular.  The prescribed drive removes phi as a degree of freedom,
  and the reduced (x, y, theta) inertia is positive definite whenever m_b > 0, so the
  constrained systems in :mod:`dynaclimb.model.contact` stay regular.

Everything here is a pure function of (q, q_dot, robot, g_eff) returning numpy arrays.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.params import Robot

__all__ = [
    "CORNERS",
    "WALLS",
    "BODY_FEATURES",
    "corner_offsets",
    "mass_matrix",
    "bias_forces",
    "corner_positions",
    "corner_jacobian",
    "corner_bias_acceleration",
    "com",
    "com_rows",
    "com_velocity",
    "kinetic_energy",
    "potential_energy",
    "angular_momentum_com",
    "wall_sign",
]

CORNERS: tuple[str, ...] = ("bottom-left", "bottom-right", "top-left", "top-right")
"""Corner names; 'left'/'right' are the -n/+n sides, i.e. left/right when theta = 0."""

BODY_FEATURES: tuple[str, ...] = CORNERS + ("bottom-edge", "right-edge", "top-edge", "left-edge",
                                             "bob", "rod")
"""The body's corners, then its edges (codes 4-7, :data:`dynaclimb.model.geometry.EDGES`), then
the pendulum's bob and rod (codes 8, 9): what an event names as touching.  Edges touch only the
vertices and pegs of an environment; the bob and the rod touch only where the environment's
``pendulum_collides`` is true."""

WALLS: tuple[str, ...] = ("left", "right")
"""Wall names: left at x = -d/2, right at x = +d/2."""


def wall_sign(wall: int) -> float:
    """+1 for the left wall, -1 for the right: the wall's normal (into the channel) is (sign, 0)."""
    return 1.0 if wall == 0 else -1.0


def corner_offsets(robot: Robot) -> np.ndarray:
    """(4, 2) array of (a, b): corner i sits at H + a e + b n (m)."""
    a_bottom = -robot.hinge_height
    a_top = robot.L - robot.hinge_height
    half = 0.5 * robot.W
    return np.array([[a_bottom, -half], [a_bottom, half], [a_top, -half], [a_top, half]])


def mass_matrix(q: np.ndarray, robot: Robot) -> np.ndarray:
    """The symmetric inertia matrix M(q), 4 x 4, in SI units."""
    theta, psi = q[2], q[2] + q[3]
    m = robot.m_total
    c = robot.body_com
    mc, mpl = robot.m_body * c, robot.m_p * robot.l_p
    ip = robot.m_p * robot.l_p**2 + robot.I_p
    M = np.empty((4, 4))
    M[0, 0] = M[1, 1] = m
    M[0, 1] = M[1, 0] = 0.0
    M[0, 2] = M[2, 0] = mc * math.cos(theta) + mpl * math.cos(psi)
    M[0, 3] = M[3, 0] = mpl * math.cos(psi)
    M[1, 2] = M[2, 1] = -mc * math.sin(theta) - mpl * math.sin(psi)
    M[1, 3] = M[3, 1] = -mpl * math.sin(psi)
    M[2, 2] = robot.m_body * c * c + robot.I_body + ip
    M[2, 3] = M[3, 2] = ip
    M[3, 3] = ip
    return M


def bias_forces(q: np.ndarray, qd: np.ndarray, robot: Robot, g_eff: float,
                g_dir: float = 0.0) -> np.ndarray:
    """N(q, q_dot): Coriolis, centrifugal and gravity terms of eq. (1), 4-vector.

    ``g_dir`` is gravity's direction (rad, ``gravity.direction``): gravity is
    g_eff (sin g_dir, -cos g_dir), and its terms are those of the potential
    g_eff m (cos g_dir y_com - sin g_dir x_com)."""
    theta, psi = q[2], q[2] + q[3]
    theta_dot, psi_dot = qd[2], qd[2] + qd[3]
    mc, mpl = robot.m_body * robot.body_com, robot.m_p * robot.l_p
    m = robot.m_total
    if g_dir != 0.0:
        sd, cd = math.sin(g_dir), math.cos(g_dir)
        return np.array([
            -mc * math.sin(theta) * theta_dot**2 - mpl * math.sin(psi) * psi_dot**2 - m * g_eff * sd,
            -mc * math.cos(theta) * theta_dot**2 - mpl * math.cos(psi) * psi_dot**2 + m * g_eff * cd,
            -g_eff * (mc * math.sin(theta + g_dir) + mpl * math.sin(psi + g_dir)),
            -g_eff * mpl * math.sin(psi + g_dir),
        ])
    return np.array([
        -mc * math.sin(theta) * theta_dot**2 - mpl * math.sin(psi) * psi_dot**2,
        -mc * math.cos(theta) * theta_dot**2 - mpl * math.cos(psi) * psi_dot**2 + m * g_eff,
        -g_eff * (mc * math.sin(theta) + mpl * math.sin(psi)),
        -g_eff * mpl * math.sin(psi),
    ])


def corner_positions(q: np.ndarray, robot: Robot) -> np.ndarray:
    """(4, 2) positions of the body's corners, in the order of :data:`CORNERS` (m)."""
    s, c = math.sin(q[2]), math.cos(q[2])
    ab = corner_offsets(robot)
    a, b = ab[:, 0], ab[:, 1]
    return np.stack([q[0] + a * s + b * c, q[1] + a * c - b * s], axis=1)


def corner_jacobian(q: np.ndarray, robot: Robot, corner: int) -> np.ndarray:
    """J = dP/dq (2 x 4) of one corner; phi does not move the corners."""
    s, c = math.sin(q[2]), math.cos(q[2])
    a, b = corner_offsets(robot)[corner]
    return np.array([[1.0, 0.0, a * c - b * s, 0.0], [0.0, 1.0, -a * s - b * c, 0.0]])


def corner_bias_acceleration(q: np.ndarray, qd: np.ndarray, robot: Robot, corner: int) -> np.ndarray:
    """J_dot q_dot of one corner: its acceleration is J q_ddot + this (m/s^2)."""
    s, c = math.sin(q[2]), math.cos(q[2])
    a, b = corner_offsets(robot)[corner]
    w2 = qd[2] ** 2
    return np.array([-(a * s + b * c) * w2, -(a * c - b * s) * w2])


def _mass_points(q: np.ndarray, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Positions (3, 2) and masses (3,) of m_b, m_body and m_p."""
    theta, psi = q[2], q[2] + q[3]
    h = np.array([q[0], q[1]])
    body = h + robot.body_com * np.array([math.sin(theta), math.cos(theta)])
    bob = h + robot.l_p * np.array([math.sin(psi), math.cos(psi)])
    return np.stack([h, body, bob]), np.array([robot.m_b, robot.m_body, robot.m_p])


def _mass_velocities(q: np.ndarray, qd: np.ndarray, robot: Robot) -> np.ndarray:
    theta, psi = q[2], q[2] + q[3]
    theta_dot, psi_dot = qd[2], qd[2] + qd[3]
    hd = np.array([qd[0], qd[1]])
    body = hd + robot.body_com * theta_dot * np.array([math.cos(theta), -math.sin(theta)])
    bob = hd + robot.l_p * psi_dot * np.array([math.cos(psi), -math.sin(psi)])
    return np.stack([hd, body, bob])


def com(q: np.ndarray, robot: Robot) -> np.ndarray:
    """Centre of mass of the whole robot (m)."""
    pos, mass = _mass_points(q, robot)
    return mass @ pos / mass.sum()


def com_rows(q: np.ndarray, robot: Robot) -> np.ndarray:
    """(n, 2) centres of mass of the rows of an (n, 4) q (m), each equal to ``com(row)``
    bit for bit: the same libm sin/cos and the same mass-weighted product, row by row."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    theta, psi = q[:, 2], q[:, 2] + q[:, 3]
    # math.sin/cos, not np.sin/cos: numpy's vector kernels may round differently from libm
    trig = [np.fromiter(map(f, a), dtype=float, count=len(a)) for a in (theta, psi)
            for f in (math.sin, math.cos)]
    h = q[:, :2]
    body = h + robot.body_com * np.stack(trig[0:2], axis=1)
    bob = h + robot.l_p * np.stack(trig[2:4], axis=1)
    mass = np.array([robot.m_b, robot.m_body, robot.m_p])
    return mass @ np.stack([h, body, bob], axis=1) / mass.sum()


def com_velocity(q: np.ndarray, qd: np.ndarray, robot: Robot) -> np.ndarray:
    """Velocity of the centre of mass (m/s)."""
    _, mass = _mass_points(q, robot)
    return mass @ _mass_velocities(q, qd, robot) / mass.sum()


def kinetic_energy(q: np.ndarray, qd: np.ndarray, robot: Robot) -> float:
    """T = q_dot^T M q_dot / 2 (J)."""
    return 0.5 * float(qd @ mass_matrix(q, robot) @ qd)


def potential_energy(q: np.ndarray, robot: Robot, g_eff: float, g_dir: float = 0.0) -> float:
    """Gravitational potential energy, zero at the origin (J); gravity along
    (sin g_dir, -cos g_dir) (:func:`bias_forces`)."""
    pos, mass = _mass_points(q, robot)
    if g_dir != 0.0:
        return g_eff * float(mass @ (math.cos(g_dir) * pos[:, 1] - math.sin(g_dir) * pos[:, 0]))
    return g_eff * float(mass @ pos[:, 1])


def angular_momentum_com(q: np.ndarray, qd: np.ndarray, robot: Robot) -> float:
    """Angular momentum about the CoM, z component, positive counter-clockwise (kg m^2/s).

    Conserved in flight (paper eq. 7): the motor torque is internal.  Note theta grows
    clockwise (toward +x), so the spin terms enter with a minus sign.
    """
    pos, mass = _mass_points(q, robot)
    vel = _mass_velocities(q, qd, robot)
    r = pos - mass @ pos / mass.sum()
    v = vel - mass @ vel / mass.sum()
    orbital = float(mass @ (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]))
    spin = robot.I_body * qd[2] + robot.I_p * (qd[2] + qd[3])
    return orbital - spin
