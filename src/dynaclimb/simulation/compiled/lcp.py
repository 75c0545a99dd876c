"""The reference's contact problem for one or two corners on one wall, compiled.

A port of :func:`dynaclimb.model.contact.solve_contacts` / ``_solve_combo`` restricted to the compiled
engine's model (mu = inf, e = 0): each contact sticks or separates, and the
(5 + 2k) linear system of one combination is assembled exactly as the reference does

    [ M    -e_phi  -J_1^T  -J_2^T ] [q_ddot]   [-N      ]
    [ e_phi^T 0      0       0    ] [tau   ] = [phi_ddot]
    [ rows of each contact         ] [lam_1 ]   [targets ]
                                     [lam_2 ]

(a sticking contact: J_i q_ddot = -J_i_dot q_dot; a separating one: lam_i = 0; at the
impulse level N = 0, the targets are the velocity jumps and the phi row is 0), and solved
with ``numpy.linalg.lstsq`` (rcond 1e-10) for two contacts -- least squares and least norm,
as the reference -- or a direct solve for one.  It is used where the closed forms of
:mod:`.twopoint` do not apply: the force problem right after an impact that left one corner
separating slower than zeno_velocity (so the body still moves and the two-contact system is
slightly inconsistent).  :func:`decide` enumerates the combinations in the reference's
order of preference and applies its sign tests with the compiled engine's tolerance bands.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dynaclimb.simulation.compiled.kin import bias4, corner_ab, inertia3, wall_sign
from dynaclimb.simulation.compiled.layout import ASCALE, FSCALE, IFSCALE, IPH, IVSCALE, MT

__all__ = ["solve_combo", "decide"]


@njit(cache=True)
def _decide(value, tol):
    """1 when value >= -tol holds robustly, 0 when it fails robustly, -1 within the band
    [-1.5 tol, -0.5 tol] where the reference's own test could go either way.  The one
    sign test of the compiled engine's contact decisions (the engine imports it)."""
    if value >= -0.5 * tol:
        return 1
    if value < -1.5 * tol:
        return 0
    return -1


@njit(cache=True)
def _kin(P, corner, wall, th, v):
    """(Jw (2, 4), Jw v (2,), bias (2,)) of one pair in the wall frame."""
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    sw = wall_sign(wall)
    J = np.zeros((2, 4))
    J[0, 0] = sw
    J[0, 2] = sw * (a * c - b * s)
    J[1, 1] = 1.0
    J[1, 2] = -a * s - b * c
    w2 = v[2] * v[2]
    bias = np.empty(2)
    bias[0] = sw * (-(a * s + b * c) * w2)
    bias[1] = -(a * c - b * s) * w2
    vel = np.empty(2)
    vel[0] = J[0, 0] * v[0] + J[0, 2] * v[2]
    vel[1] = v[1] + J[1, 2] * v[2]
    return J, vel, bias


@njit(cache=True)
def solve_combo(P, corners, wall, th, phi, v, phidd, stick, impulse):
    """(z, residual, motions (k, 2)) of one combination (``stick[i]`` True: sticks).

    z = (q_ddot or Delta q_dot (4), tau or I_tau, lam (k, 2) flattened); ``motions`` are the
    contacts' post-impact velocities or accelerations (wall frame)."""
    k = corners.shape[0]
    n = 5 + 2 * k
    psi = th + phi
    m = P[MT]
    m02, m12, m22, m03, m13 = inertia3(P, th, psi)
    iph = P[IPH]
    M = np.zeros((4, 4))
    M[0, 0] = M[1, 1] = m
    M[0, 2] = M[2, 0] = m02
    M[0, 3] = M[3, 0] = m03
    M[1, 2] = M[2, 1] = m12
    M[1, 3] = M[3, 1] = m13
    M[2, 2] = m22
    M[2, 3] = M[3, 2] = M[3, 3] = iph
    Nv = np.zeros(4)
    if not impulse:
        n0, n1, n2, n3 = bias4(P, th, psi, v[2], v[2] + v[3])
        Nv[0], Nv[1], Nv[2], Nv[3] = n0, n1, n2, n3
    A = np.zeros((n, n))
    b = np.zeros(n)
    A[:4, :4] = M
    A[3, 4] = -1.0
    for i in range(4):
        b[i] = -Nv[i]
    A[4, 3] = 1.0
    b[4] = 0.0 if impulse else phidd
    Js = np.empty((k, 2, 4))
    vels = np.empty((k, 2))
    biases = np.empty((k, 2))
    for i in range(k):
        J, vel, bias = _kin(P, corners[i], wall, th, v)
        Js[i] = J
        vels[i] = vel
        biases[i] = bias
        col = 5 + 2 * i
        for r in range(2):
            for j in range(4):
                A[j, col + r] = -J[r, j]
        if stick[i]:
            for r in range(2):
                for j in range(4):
                    A[col + r, j] = J[r, j]
            if impulse:
                b[col] = -vel[0]        # e = 0: the normal velocity becomes 0
                b[col + 1] = -vel[1]
            else:
                b[col] = -bias[0]
                b[col + 1] = -bias[1]
        else:
            A[col, col] = 1.0
            A[col + 1, col + 1] = 1.0
    if k >= 2:
        z = np.linalg.lstsq(A, b, 1e-10)[0]
    else:
        z = np.linalg.solve(A, b)
    res = 0.0
    Az = A @ z
    for i in range(n):
        res = max(res, abs(Az[i] - b[i]))
    mot = np.empty((k, 2))
    for i in range(k):
        for r in range(2):
            acc = 0.0
            for j in range(4):
                acc += Js[i, r, j] * z[j]
            mot[i, r] = acc + (vels[i, r] if impulse else biases[i, r])
    return z, res, mot


@njit(cache=True)
def decide(P, ca, cb, wall, th, phi, v, phidd, impulse):
    """The reference's choice for the pairs [ca, cb] (all previous states stick):
    0 both stick, 1 only ca, 2 only cb, 3 neither; -1 when a sign test is within the
    tolerance band; -2 when none is consistent (the reference's large-mu Painleve case).
    Returns (choice, z of the choice)."""
    scale = P[IFSCALE] if impulse else P[FSCALE]
    ftol = 1e-9 * scale
    atol = 1e-9 * (P[IVSCALE] if impulse else P[ASCALE])
    corners = np.empty(2, dtype=np.int64)
    corners[0], corners[1] = ca, cb
    stick = np.empty(2, dtype=np.bool_)
    for combo in range(4):
        stick[0] = combo == 0 or combo == 1
        stick[1] = combo == 0 or combo == 2
        z, res, mot = solve_combo(P, corners, wall, th, phi, v, phidd, stick, impulse)
        ok = True
        for i in range(z.shape[0]):
            if not math.isfinite(z[i]):
                ok = False
        if not ok or res > 1e-9 * max(1.0, scale):
            continue
        d = 1
        for i in range(2):
            if stick[i]:
                di = _decide(z[5 + 2 * i], ftol)
            else:
                di = _decide(mot[i, 0], atol)
            if di == 0:
                d = 0
                break
            if di == -1:
                d = -1
        if d == 1:
            return combo, z
        if d == -1:
            return -1, z
    return -2, np.zeros(9)
