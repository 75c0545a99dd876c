"""An environment packed into flat arrays for the compiled scene engine.

:func:`pack_scene` gives the tuple ``E`` that every kernel of this package takes:

=====  ==============  ==============================================================
index  shape           meaning
=====  ==============  ==============================================================
0  V   (2, nv, 2)      the walls' vertices, bottom to top (wall 0 left, 1 right; padded)
1  T   (2, nv-1, 2)    unit tangents of the segments (bottom to top)
2  N   (2, nv-1, 2)    unit normals into the free space
3  LN  (2, nv-1)       segment lengths (m)
4  PS  (2, nv, 2)      pseudo-normals of the vertices (the ends: their segment's normal)
5  CV  (2, nv) int     1 for a convex vertex (pokes into the free space; never an end)
6  NV  (2,) int        each wall's vertex count
7  PC  (np, 3)         pegs (x, y, r) in the environment's order
8  PO  (np,) int       peg indices sorted by centre height
9  PY  (np,)           the sorted pegs' centre heights
10 CI  (2, nc) int     each wall's convex vertex indices, in height order
11 CY  (2, nc)         their heights
12 NC  (2,) int        each wall's convex vertex count
13 SP  (NSP,)          scalars, indices below
=====  ==============  ==============================================================

The scalars ``SP``: the body's extent (A0, A1 along its axis from the hinge, HALF_W), the
wall distances' CAP, the body's SIZE about the hinge, the RESCAN distance, the largest peg
radius RMAX, gravity's direction (GSIN, GCOS, GDIR), LOCAL (1 with pegs or convex
vertices: the near features need rescans), and the pendulum's: PENDULUM (1 when
``environment.pendulum_collides``: the bob and the rod have guards and pairs,
:mod:`.pendulum`) and BOB_R, the bob's disc radius (m; 0 a point).

The walls' arrays are those of :func:`dynaclimb.model.geometry.wall_from_vertices` (straight
vertices merged), packed side by side.  Gravity is g_eff (sin delta, -cos delta) with delta
= ``gravity.direction`` (:func:`bias_forces`).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.environment.spec import Environment
from dynaclimb.model.geometry import wall_from_vertices
from dynaclimb.model.scene import CAP_FACTOR, RESCAN_FACTOR
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.layout import G, MC, MPL, MT

__all__ = ["pack_scene", "bias_forces", "A0", "A1", "HALF_W", "CAP", "SIZE", "RESCAN", "RMAX",
           "GSIN", "GCOS", "GDIR", "LOCAL", "PENDULUM", "BOB_R", "NSP"]

A0, A1, HALF_W, CAP, SIZE, RESCAN, RMAX, GSIN, GCOS, GDIR, LOCAL, PENDULUM, BOB_R = range(13)
NSP = 13


def _wall(vertices, side: int):
    w = wall_from_vertices(vertices, side)
    return w.V, w.T, w.N, w.length, w.pseudo, w.convex.astype(np.int64)


def pack_scene(params) -> tuple:
    """The tuple E of ``params``' environment (or the planes x = +/- d/2) and gravity."""
    env = params.environment
    if env is None:
        env = Environment.parallel(params.channel.d)
    walls = [_wall(env.left_wall, 0), _wall(env.right_wall, 1)]
    nv = max(len(w[0]) for w in walls)
    V = np.zeros((2, nv, 2))
    T = np.zeros((2, nv - 1, 2))
    N = np.zeros((2, nv - 1, 2))
    LN = np.zeros((2, nv - 1))
    PS = np.zeros((2, nv, 2))
    CV = np.zeros((2, nv), dtype=np.int64)
    NV = np.zeros(2, dtype=np.int64)
    cidx = [np.flatnonzero(w[5]) for w in walls]
    nc = max(1, max(len(c) for c in cidx))
    CI = np.zeros((2, nc), dtype=np.int64)
    CY = np.zeros((2, nc))
    NC = np.zeros(2, dtype=np.int64)
    for k, (v, t, n, ln, ps, cv) in enumerate(walls):
        m = len(v)
        V[k, :m], T[k, :m - 1], N[k, :m - 1], LN[k, :m - 1], PS[k, :m], CV[k, :m] = v, t, n, ln, ps, cv
        NV[k] = m
        NC[k] = len(cidx[k])
        CI[k, :NC[k]] = cidx[k]
        CY[k, :NC[k]] = v[cidx[k], 1]
    pegs = np.asarray(env.pegs, dtype=float).reshape(-1, 3)
    PO = np.argsort(pegs[:, 1], kind="stable").astype(np.int64)
    PY = pegs[PO, 1].copy()
    r = params.robot
    delta = float(params.gravity.direction)
    SP = np.zeros(NSP)
    SP[A0], SP[A1], SP[HALF_W] = -r.hinge_height, r.L - r.hinge_height, 0.5 * r.W
    SP[CAP] = CAP_FACTOR * r.W
    SP[SIZE] = math.hypot(max(abs(SP[A0]), abs(SP[A1])), SP[HALF_W])
    SP[RESCAN] = RESCAN_FACTOR * r.L
    SP[RMAX] = float(pegs[:, 2].max()) if len(pegs) else 0.0
    SP[GSIN], SP[GCOS], SP[GDIR] = math.sin(delta), math.cos(delta), delta
    SP[LOCAL] = 1.0 if (len(pegs) or NC.sum()) else 0.0
    SP[PENDULUM] = 1.0 if env.pendulum_collides else 0.0
    SP[BOB_R] = float(env.bob_radius)
    return (V, T, N, LN, PS, CV, NV, pegs.copy(), PO, PY, CI, CY, NC, SP)


@kernel
def bias_forces(P, SP, th, psi, thd, psid):
    """N(q, q_dot) of eq. (1) with gravity g_eff (sin delta, -cos delta)
    (:func:`dynaclimb.model.kinematics.bias_forces` with g_dir)."""
    mc, mpl, m, g = P[MC], P[MPL], P[MT], P[G]
    w2, p2 = thd * thd, psid * psid
    if SP[GDIR] != 0.0:
        sd, cd, d = SP[GSIN], SP[GCOS], SP[GDIR]
        return (-mc * math.sin(th) * w2 - mpl * math.sin(psi) * p2 - m * g * sd,
                -mc * math.cos(th) * w2 - mpl * math.cos(psi) * p2 + m * g * cd,
                -g * (mc * math.sin(th + d) + mpl * math.sin(psi + d)),
                -g * mpl * math.sin(psi + d))
    return (-mc * math.sin(th) * w2 - mpl * math.sin(psi) * p2,
            -mc * math.cos(th) * w2 - mpl * math.cos(psi) * p2 + m * g,
            -g * (mc * math.sin(th) + mpl * math.sin(psi)),
            -g * mpl * math.sin(psi))
