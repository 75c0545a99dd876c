"""Compiled contacts of the pendulum (``environment.pendulum_collides``): the bob, a point or
a disc of ``bob_radius``, and the rod against walls, convex wall vertices and pegs.

Ports of the pendulum's part of :class:`dynaclimb.model.scene.Scene` -- its guards
(``_pendulum_value``, the rod's signed distance to the solid's triangle at a convex
vertex), the pair a fired guard touches (``_resolve_pendulum``), the pair's frame and
kinematics with J's phi column (``_pendulum_frame``, ``_pendulum_kinematics``), the rod's
end margin and the pair a contact at the rod's end becomes (``rod_margin``,
``rod_end_pair``) and the features within the pendulum's reach (``_pendulum_features``)
-- on the arrays of :func:`.pack.pack_scene`, the same arithmetic in the same order.

Guard keys are int triples (kind, i, j): (BOB_WALL, wall, -1), (BOB_PEG, peg, -1),
(ROD_VERTEX, wall, vertex), (ROD_PEG, peg, -1).  Pairs are those of
:mod:`.geometry` with body BOB or ROD; their float is the normal's angle for a point bob
on a vertex (nan: the vertex's pseudo-normal) and the side of the rod the solid lies on
(+/-1) for the rod on a vertex.  Every kernel takes psi = theta + phi, the pendulum's
absolute angle, where it needs the pendulum's pose.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model.scene import BOB, BOB_PEG, BOB_WALL, ROD, ROD_END_MARGIN, ROD_PEG, ROD_VERTEX
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.layout import LP
from dynaclimb.simulation.compiled.scene.geometry import (PEG_KIND, SEG, VTX, _centre, _into_cone, _tangent,
                                                          feature_ranges, wall_distance)
from dynaclimb.simulation.compiled.scene.pack import BOB_R, CAP, RESCAN

__all__ = ["BOB_WALL", "BOB_PEG", "ROD_VERTEX", "ROD_PEG", "BOB", "ROD", "bob_centre", "value",
           "resolve", "frame", "kinematics", "rod_margin", "rod_end_pair", "near_features"]

_SEGMENT, _VERTEX = 0, 1
"""wall_distance's nearest-feature codes."""
NO_PAIR = -1
"""The body code :func:`rod_end_pair` returns where the contact leaves the rod (None)."""


@kernel
def bob_centre(P, x, y, psi):
    """The bob's centre (m) with the hinge at (x, y) and the pendulum at psi."""
    return x + P[LP] * math.sin(psi), y + P[LP] * math.cos(psi)


@kernel
def _point_segment(px, py, x0, y0, x1, y1):
    """Distance (m) from a point to the segment (x0, y0)-(x1, y1) (scene._point_segment)."""
    dx, dy = x1 - x0, y1 - y0
    ll = dx * dx + dy * dy
    s = 0.0 if ll == 0.0 else min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / ll))
    return math.hypot(px - x0 - s * dx, py - y0 - s * dy)


@kernel
def _triangle(E, w, i):
    """(vertices p0 = the vertex, p1, p2 as six floats, radius about the vertex) of the
    solid's piece at convex vertex i of wall w: the points up to half of each of its two
    segments (at most the cap) away along them (scene._triangle)."""
    V, T, LN = E[0], E[1], E[3]
    cap = E[13][CAP]
    vx, vy = V[w, i, 0], V[w, i, 1]
    h0, h1 = min(0.5 * LN[w, i - 1], cap), min(0.5 * LN[w, i], cap)
    return (vx, vy, vx - T[w, i - 1, 0] * h0, vy - T[w, i - 1, 1] * h0,
            vx + T[w, i, 0] * h1, vy + T[w, i, 1] * h1, max(h0, h1))


@kernel
def _axis_overlap(ax, ay, x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y, overlap):
    """``overlap`` lowered to the segment's and the triangle's overlap along the axis
    (ax, ay), normalised (a zero axis: unchanged)."""
    norm = math.hypot(ax, ay)
    if norm == 0.0:
        return overlap
    ax, ay = ax / norm, ay / norm
    r0, r1 = ax * x0 + ay * y0, ax * x1 + ay * y1
    s0, s1, s2 = ax * t0x + ay * t0y, ax * t1x + ay * t1y, ax * t2x + ay * t2y
    return min(overlap, min(max(r0, r1) - min(s0, s1, s2), max(s0, s1, s2) - min(r0, r1)))


@kernel
def _segment_triangle(x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y):
    """Signed distance (m) between the segment (x0, y0)-(x1, y1) and a triangle: their
    distance when apart, minus the depth of their overlap by separating axes (the
    segment's normal, the triangle's edge normals) when not (scene._segment_triangle)."""
    ov = math.inf
    ov = _axis_overlap(-(y1 - y0), x1 - x0, x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y, ov)
    ov = _axis_overlap(t0y - t2y, t2x - t0x, x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y, ov)
    ov = _axis_overlap(t1y - t0y, t0x - t1x, x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y, ov)
    ov = _axis_overlap(t2y - t1y, t1x - t2x, x0, y0, x1, y1, t0x, t0y, t1x, t1y, t2x, t2y, ov)
    if ov >= 0.0:
        return -ov
    apart = min(_point_segment(t0x, t0y, x0, y0, x1, y1), _point_segment(t1x, t1y, x0, y0, x1, y1),
                _point_segment(t2x, t2y, x0, y0, x1, y1))
    # the triangle's edges (p2, p0), (p0, p1), (p1, p2) against the segment's two ends
    apart = min(apart, _point_segment(x0, y0, t2x, t2y, t0x, t0y), _point_segment(x1, y1, t2x, t2y, t0x, t0y))
    apart = min(apart, _point_segment(x0, y0, t0x, t0y, t1x, t1y), _point_segment(x1, y1, t0x, t0y, t1x, t1y))
    return min(apart, _point_segment(x0, y0, t1x, t1y, t2x, t2y), _point_segment(x1, y1, t1x, t1y, t2x, t2y))


@kernel
def value(P, E, x, y, psi, g0, g1, g2):
    """A pendulum guard's signed distance (m) with the hinge at (x, y) and the pendulum at
    the absolute angle psi (scene._pendulum_value)."""
    SP = E[13]
    cap, r_b = SP[CAP], SP[BOB_R]
    bx, by = bob_centre(P, x, y, psi)
    if g0 == BOB_WALL:
        return wall_distance(E, g1, bx, by, cap + r_b)[0] - r_b
    if g0 == ROD_VERTEX:
        t0x, t0y, t1x, t1y, t2x, t2y, radius = _triangle(E, g1, g2)
        # every point of the triangle is within radius of its vertex: a rod farther than
        # cap + radius from the vertex is clear by more than cap
        if _point_segment(t0x, t0y, x, y, bx, by) - radius >= cap:
            return cap
        return min(_segment_triangle(x, y, bx, by, t0x, t0y, t1x, t1y, t2x, t2y), cap)
    PC = E[7]
    cx, cy, r = PC[g1, 0], PC[g1, 1], PC[g1, 2]
    if g0 == BOB_PEG:
        return math.hypot(bx - cx, by - cy) - r - r_b
    return _point_segment(cx, cy, x, y, bx, by) - r


@kernel
def _bob_wall_pair(P, E, x, y, psi, vhx, vhy, rate, has_qd, w):
    """The pair of the bob on wall w: a segment, or a convex vertex (for a point bob with
    the normal it came from kept in the vertex's cone, as a corner's); (vhx, vhy) the
    hinge's velocity, rate psi's (scene._bob_wall_pair)."""
    N, PS, CV = E[2], E[4], E[5]
    bx, by = bob_centre(P, x, y, psi)
    _, kind, idx = wall_distance(E, w, bx, by, math.inf)
    if kind == _VERTEX and CV[w, idx] == 0:
        return BOB, w, SEG, idx - 1, math.nan
    if kind == _SEGMENT:
        return BOB, w, SEG, idx, math.nan
    if E[13][BOB_R] > 0.0:
        return BOB, w, VTX, idx, math.nan  # a disc on a point: radial
    nx, ny = PS[w, idx, 0], PS[w, idx, 1]
    if has_qd:
        vx = vhx + P[LP] * rate * math.cos(psi)
        vy = vhy - P[LP] * rate * math.sin(psi)
        speed = math.hypot(vx, vy)
        if speed > 0.0:
            nx, ny = _into_cone(-vx / speed, -vy / speed, N[w, idx - 1, 0], N[w, idx - 1, 1],
                                N[w, idx, 0], N[w, idx, 1], PS[w, idx, 0], PS[w, idx, 1])
    return BOB, w, VTX, idx, math.atan2(ny, nx)


@kernel
def _bob_peg_pair(P, E, x, y, psi, j):
    """The pair of the bob on peg j; its side is the one the peg pushes from."""
    bx, _ = bob_centre(P, x, y, psi)
    return BOB, (0 if bx - E[7][j, 0] >= 0.0 else 1), PEG_KIND, j, math.nan


@kernel
def _rod_vertex_pair(P, E, x, y, psi, vhx, vhy, rate, has_qd, w, i):
    """The pair a fired rod guard on vertex i of wall w touches: the rod, with the side of
    it the solid lies on, where the vertex's foot is inside the rod and the vertex nearer
    its line than the bob's surface is to the wall; else the bob on the wall (the rod's
    end: the bob touches)."""
    t0x, t0y, t1x, t1y, t2x, t2y, _ = _triangle(E, w, i)
    gx, gy = (t0x + t1x + t2x) / 3.0, (t0y + t1y + t2y) / 3.0
    ux, uy, mx, my = math.sin(psi), math.cos(psi), math.cos(psi), -math.sin(psi)
    s = ux * (t0x - x) + uy * (t0y - y)
    bx, by = bob_centre(P, x, y, psi)
    reach = abs(wall_distance(E, w, bx, by, math.inf)[0]) - E[13][BOB_R]
    if 0.0 < s < P[LP] and abs(mx * (t0x - x) + my * (t0y - y)) <= reach:
        c = 1.0 if mx * (gx - x) + my * (gy - y) > 0.0 else -1.0
        return ROD, w, VTX, i, c
    return _bob_wall_pair(P, E, x, y, psi, vhx, vhy, rate, has_qd, w)


@kernel
def resolve(P, E, x, y, psi, vhx, vhy, rate, has_qd, g0, g1, g2):
    """The pair (body, side, kind, index, float) a fired pendulum guard touches, with the
    hinge's velocity (vhx, vhy) and psi's rate where ``has_qd`` (scene._resolve_pendulum)."""
    if g0 == BOB_WALL:
        return _bob_wall_pair(P, E, x, y, psi, vhx, vhy, rate, has_qd, g1)
    if g0 == BOB_PEG:
        return _bob_peg_pair(P, E, x, y, psi, g1)
    if g0 == ROD_VERTEX:
        return _rod_vertex_pair(P, E, x, y, psi, vhx, vhy, rate, has_qd, g1, g2)
    PC = E[7]
    cx, cy = PC[g1, 0], PC[g1, 1]
    ux, uy, mx, my = math.sin(psi), math.cos(psi), math.cos(psi), -math.sin(psi)
    if ux * (cx - x) + uy * (cy - y) >= P[LP]:
        return _bob_peg_pair(P, E, x, y, psi, g1)
    c = 1.0 if mx * (cx - x) + my * (cy - y) > 0.0 else -1.0
    return ROD, (0 if -c * mx >= 0.0 else 1), PEG_KIND, g1, math.nan


@kernel
def frame(P, E, x, y, psi, body, side, kind, idx, ang):
    """(nx, ny, tx, ty, px, py, rho, c) of a pendulum pair: the normal (the force on the
    pendulum) and tangent, the material point that touches, the radius of a radial gap (0
    where the normal is fixed) and the rod's side of the solid (scene._pendulum_frame)."""
    sp, cp = math.sin(psi), math.cos(psi)
    if body == BOB:
        bx, by = x + P[LP] * sp, y + P[LP] * cp
        r_b = E[13][BOB_R]
        if kind == SEG:
            N, T = E[2], E[1]
            nx, ny = N[side, idx, 0], N[side, idx, 1]
            return nx, ny, T[side, idx, 0], T[side, idx, 1], bx - r_b * nx, by - r_b * ny, 0.0, 0.0
        if kind == VTX and r_b == 0.0:
            if math.isnan(ang):
                nx, ny = E[4][side, idx, 0], E[4][side, idx, 1]
            else:
                nx, ny = math.cos(ang), math.sin(ang)
            tx, ty = _tangent(nx, ny, side)
            return nx, ny, tx, ty, bx, by, 0.0, 0.0
        cx, cy, _ = _centre(E, side, kind, idx)
        rho = math.hypot(bx - cx, by - cy)
        nx, ny = (bx - cx) / rho, (by - cy) / rho
        tx, ty = _tangent(nx, ny, side)
        return nx, ny, tx, ty, bx - r_b * nx, by - r_b * ny, rho, 0.0
    cx, cy, _ = _centre(E, side, kind, idx)
    dx, dy = cx - x, cy - y
    if kind == VTX:
        c = ang
    else:
        c = 1.0 if cp * dx - sp * dy > 0.0 else -1.0
    nx, ny = -c * cp, c * sp  # -c m, m = (cos psi, -sin psi): away from the feature
    tx, ty = _tangent(nx, ny, side)
    s = sp * dx + cp * dy  # the feature's foot on the rod
    return nx, ny, tx, ty, x + s * sp, y + s * cp, 0.0, c


@kernel
def kinematics(P, E, x, y, psi, qd, body, side, kind, idx, ang, J, vel, bias):
    """J (2, 4), J q_dot and J_dot q_dot of a pendulum pair: the touching point moves with
    the hinge and psi = theta + phi, so J's theta and phi columns are equal (the servo holds
    phi and supplies the impulsive torque) (scene._pendulum_kinematics)."""
    nx, ny, tx, ty, px, py, rho, c = frame(P, E, x, y, psi, body, side, kind, idx, ang)
    w = qd[2] + qd[3]
    ux, uy, mx, my = math.sin(psi), math.cos(psi), math.cos(psi), -math.sin(psi)
    rx, ry = px - x, py - y
    jx, jy = ry, -rx  # d P / d psi
    jn, jt = nx * jx + ny * jy, tx * jx + ty * jy
    J[0, 0], J[0, 1], J[0, 2], J[0, 3] = nx, ny, jn, jn
    J[1, 0], J[1, 1], J[1, 2], J[1, 3] = tx, ty, jt, jt
    for r in range(2):
        vel[r] = J[r, 0] * qd[0] + J[r, 1] * qd[1] + J[r, 2] * qd[2] + J[r, 3] * qd[3]
    # the material point's acceleration beyond J q_ddot: it turns about the hinge
    bias[1] = -w * w * (tx * rx + ty * ry)
    if body == BOB:
        # the gap follows the bob's centre B = H + l_p u, whose bias is -psi_dot^2 l_p u
        bn = -w * w * P[LP] * (nx * ux + ny * uy)
        if rho > 0.0:  # a radial gap |B - C|: the normal turns with B
            vbx, vby = qd[0] + P[LP] * w * mx, qd[1] + P[LP] * w * my
            bn += (vbx * vbx + vby * vby - vel[0] * vel[0]) / rho
        bias[0] = bn
    else:
        # the gap c m . (C - H) - r, with m turning as -psi_dot u
        cx, cy, _ = _centre(E, side, kind, idx)
        bias[0] = -c * w * w * (mx * (cx - x) + my * (cy - y)) + 2.0 * c * w * (ux * qd[0] + uy * qd[1])


@kernel
def rod_margin(P, E, x, y, psi, side, kind, idx):
    """A rod pair: how far (m) the feature's foot is from the rod's nearer end (a point
    bob takes the contact on ROD_END_MARGIN from its centre) (Scene.rod_margin)."""
    cx, cy, _ = _centre(E, side, kind, idx)
    s = math.sin(psi) * (cx - x) + math.cos(psi) * (cy - y)
    end = P[LP] - (ROD_END_MARGIN if E[13][BOB_R] == 0.0 else 0.0)
    return min(s, end - s)


@kernel
def rod_end_pair(P, E, x, y, psi, side, kind, idx, ang):
    """The pair a rod pair becomes at the rod's end: at the bob's, the bob on the same
    feature (a point bob on a vertex keeps the rod's normal, clipped into the vertex's
    cone); at the hinge's, body NO_PAIR (the feature leaves the rod) (Scene.rod_end_pair)."""
    cx, cy, _ = _centre(E, side, kind, idx)
    if math.sin(psi) * (cx - x) + math.cos(psi) * (cy - y) < 0.5 * P[LP]:
        return NO_PAIR, side, kind, idx, math.nan
    if kind == PEG_KIND:
        return _bob_peg_pair(P, E, x, y, psi, idx)
    if E[13][BOB_R] > 0.0:
        return BOB, side, VTX, idx, math.nan
    N, PS = E[2], E[4]
    nx, ny = frame(P, E, x, y, psi, ROD, side, kind, idx, ang)[:2]
    nx, ny = _into_cone(nx, ny, N[side, idx - 1, 0], N[side, idx - 1, 1], N[side, idx, 0], N[side, idx, 1],
                        PS[side, idx, 0], PS[side, idx, 1])
    return BOB, side, VTX, idx, math.atan2(ny, nx)


@kernel
def near_features(P, E, x, y):
    """Guard keys (n, 3) of the features the pendulum can reach before the hinge moves a
    rescan distance: both walls for the bob, the convex vertices for the rod, the pegs for
    both (Scene._pendulum_features' order)."""
    SP, CI, PO = E[13], E[10], E[8]
    los, his, plo, phi = feature_ranges(E, y, P[LP] + SP[BOB_R] + SP[RESCAN] + SP[CAP])
    n = 2 + (his[0] - los[0]) + (his[1] - los[1])
    n_peg = max(0, phi - plo)
    out = np.empty((n + 2 * n_peg, 3), dtype=np.int64)
    for w in range(2):
        out[w, 0], out[w, 1], out[w, 2] = BOB_WALL, w, -1
    k = 2
    for w in range(2):
        for i in range(los[w], his[w]):
            out[k, 0], out[k, 1], out[k, 2] = ROD_VERTEX, w, CI[w, i]
            k += 1
    for i in range(plo, phi):
        out[k, 0], out[k, 1], out[k, 2] = BOB_PEG, PO[i], -1
        out[k + n_peg, 0], out[k + n_peg, 1], out[k + n_peg, 2] = ROD_PEG, PO[i], -1
        k += 1
    return out
