"""Compiled mode dynamics and contact problems of the environment's pairs.

The vector field of a mode, the force and impulse problems and the projection onto a mode
are those of :mod:`dynaclimb.model.contact` with the pairs' kinematics from
:func:`.pairs.kinematics` (the body's and the pendulum's) and gravity in any direction
(:func:`.pack.bias_forces`).  The linear systems, the consistency tests and the
enumeration are the planes engine's (:mod:`dynaclimb.simulation.compiled.complementarity`:
``_assemble``, ``_linsolve``, ``_enumerate``), told which pairs stick or separate only (a
point on a wall vertex, :func:`_no_slip`).

Pairs: ``PI`` (k, 4) int64 rows (body, side, kind, index), ``PA`` (k,) their floats (a
normal's angle; the rod's side of a vertex, :mod:`.pendulum`).  A pendulum pair's J has a
phi column, so its force enters phi's equation too: the system's phi row holds phi_ddot
to the drive's (at an impact, phi_dot's jump to 0) and the motor's torque (impulse) is
what that takes, as in the reference."""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.simulation.compiled import complementarity as cpl
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.kin import drive
from dynaclimb.simulation.compiled.layout import ASCALE, FSCALE, IFSCALE, IVSCALE
from dynaclimb.simulation.compiled.scene.pack import bias_forces
from dynaclimb.simulation.compiled.scene.pairs import kinematics, no_slip

__all__ = ["setup", "mode_dynamics", "rhs", "solve", "project", "OK", "NONE", "AMBIGUOUS"]

OK, NONE, AMBIGUOUS = cpl.OK, cpl.NONE, cpl.AMBIGUOUS
STICK = cpl.STICK
_REL_TOL = rules.REL_TOL
_MU_LIMIT = rules.MU_LIMIT


@kernel
def setup(P, E, q, qd, PI, PA, impulse, e):
    """M, N, each pair's (J, J q_dot, J_dot q_dot) and the targets of its rows."""
    k = PI.shape[0]
    M = np.empty((4, 4))
    cpl.mass_matrix(P, q[2], q[3], M)
    N = np.zeros(4)
    if not impulse:
        n0, n1, n2, n3 = bias_forces(P, E[13], q[2], q[2] + q[3], qd[2], qd[2] + qd[3])
        N[0], N[1], N[2], N[3] = n0, n1, n2, n3
    J = np.empty((k, 2, 4))
    vel = np.empty((k, 2))
    bias = np.empty((k, 2))
    targets = np.empty((k, 2))
    for i in range(k):
        kinematics(P, E, q[0], q[1], q[2], q[3], qd, PI[i, 0], PI[i, 1], PI[i, 2], PI[i, 3], PA[i],
                   J[i], vel[i], bias[i])
        if impulse:
            vn_target = -e * vel[i, 0] if vel[i, 0] < 0.0 else 0.0
            targets[i, 0] = vn_target - vel[i, 0]
            targets[i, 1] = -vel[i, 1]
        else:
            targets[i, 0] = -bias[i, 0]
            targets[i, 1] = -bias[i, 1]
    return M, N, J, vel, bias, targets


@kernel
def mode_dynamics(P, E, q, qd, phidd, PI, PA, states, mu, z):
    """q_ddot, tau and the pairs' (normal, tangential) forces of a fixed mode into z;
    returns the pairs' velocities (k, 2)."""
    M, N, J, vel, bias, targets = setup(P, E, q, qd, PI, PA, np.bool_(False), 0.0)
    k = PI.shape[0]
    n = 5 + 2 * k
    A = np.empty((n, n))
    b = np.empty(n)
    cpl._assemble(M, N, J, states, targets, mu, phidd, A, b)
    z[:n] = cpl._linsolve(A, b, k)[0]
    return vel


@kernel
def rhs(P, E, t, s, PI, PA, states, mu, ds, z):
    """The integrated state's derivative (x, y, theta, their rates, motor and friction
    power) in the mode; z gets the mode's (q_ddot, tau, forces)."""
    phi, phid, phidd = drive(P, t)
    q = np.empty(4)
    qd = np.empty(4)
    q[0], q[1], q[2], q[3] = s[0], s[1], s[2], phi
    qd[0], qd[1], qd[2], qd[3] = s[3], s[4], s[5], phid
    vel = mode_dynamics(P, E, q, qd, phidd, PI, PA, states, mu, z)
    power = 0.0
    for i in range(PI.shape[0]):
        if states[i] != STICK:
            power += z[6 + 2 * i] * vel[i, 1]
    ds[0], ds[1], ds[2] = s[3], s[4], s[5]
    ds[3], ds[4], ds[5] = z[0], z[1], z[2]
    ds[6] = z[4] * phid
    ds[7] = power


@kernel
def _no_slip(PI, SP):
    """(k,) flags of the pairs that stick or separate only: a point (a body corner, a point
    bob) on a wall vertex has no direction to slide in (:func:`.pairs.no_slip`; an edge on
    a vertex slides along the edge, a disc bob rolls or slides round it)."""
    k = PI.shape[0]
    out = np.zeros(k, dtype=np.bool_)
    for i in range(k):
        out[i] = no_slip(SP, PI[i, 0], PI[i, 2])
    return out


@kernel
def solve(P, E, q, qd, phidd, PI, PA, prev, forbid, impulse, mu, e, out_states, z_out):
    """The contact problem of the pairs at (q, q_dot) (:func:`dynaclimb.model.contact.solve_contacts`):
    (OK / NONE / AMBIGUOUS, large-mu limit used)."""
    M, N, J, vel, bias, targets = setup(P, E, q, qd, PI, PA, impulse, e)
    fs = P[IFSCALE] if impulse else P[FSCALE]
    acs = P[IVSCALE] if impulse else P[ASCALE]
    ftol, atol = _REL_TOL * fs, _REL_TOL * acs
    phi_rhs = 0.0 if impulse else phidd
    stick_only = _no_slip(PI, E[13])
    out = cpl._enumerate(M, N, J, vel, bias, targets, prev, forbid, stick_only, impulse, mu, e, phi_rhs,
                         ftol, atol, fs, out_states, z_out)
    if out == NONE and math.isinf(mu):
        out = cpl._enumerate(M, N, J, vel, bias, targets, prev, forbid, stick_only, impulse, _MU_LIMIT, e,
                             phi_rhs, ftol, atol, fs, out_states, z_out)
        return out, out == OK
    return out, False


@kernel
def project(P, E, q, qd, PI, PA, states, mu, z_out):
    """The impulse that puts q_dot on a mode's velocity constraints
    (:func:`dynaclimb.model.contact.project_velocities`)."""
    M, N, J, vel, bias, targets = setup(P, E, q, qd, PI, PA, np.bool_(True), 0.0)
    k = PI.shape[0]
    for i in range(k):
        targets[i, 0] = -vel[i, 0]
        targets[i, 1] = -vel[i, 1]
    n = 5 + 2 * k
    A = np.empty((n, n))
    b = np.empty(n)
    cpl._assemble(M, np.zeros(4), J, states, targets, mu, 0.0, A, b)
    z_out[:n] = cpl._linsolve(A, b, k)[0]
