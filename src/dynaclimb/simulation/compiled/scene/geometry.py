"""Compiled geometry of an environment: signed distances, guard values, contact pairs.

Ports of :mod:`dynaclimb.model.geometry` (a wall's signed distance by bisection on the
vertex heights, the outward walk and the cap; the body rectangle's distance) and of
:class:`dynaclimb.model.scene.Scene` (guard values, resolving a fired guard into a contact
pair, the pair's frame and kinematics, the feature-change margins), on the arrays of
:func:`.pack.pack_scene`.

Guard keys are int triples (kind, i, j): (WALL, corner, wall), (VERTEX, wall, vertex),
(PEG, peg, -1) (the pendulum's: :mod:`.pendulum`).  A contact pair is four ints (body,
side, kind, index) and a float, the normal angle of a corner on a wall vertex (nan: none,
the vertex's pseudo-normal).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel
from dynaclimb.simulation.compiled.kin import corner_ab
from dynaclimb.simulation.compiled.scene.pack import A0, A1, CAP, HALF_W, RESCAN, RMAX, SIZE

__all__ = ["wall_distance", "body_distance", "body_distance_sc", "guard_value", "resolve", "frame",
           "kinematics", "near_features", "segment_margin", "segment_margin_at", "segment_end_pair",
           "segment_end_pair_at", "edge_margin", "corner_margin", "booked_corner",
           "guard_of", "WALL", "VERTEX", "PEG", "SEG", "VTX", "PEG_KIND"]

WALL, VERTEX, PEG = 0, 1, 2
SEG, VTX, PEG_KIND = 0, 1, 2
_SEGMENT, _VERTEX = 0, 1
_CORNER, _EDGE = 0, 1


@kernel
def _bisect_right(a, n, x):
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if x < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@kernel
def _bisect_left(a, n, x):
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo


@kernel
def _x_at(E, w, y):
    V, T, LN, NV = E[0], E[1], E[3], E[6]
    nseg = NV[w] - 1
    j = min(max(_bisect_right(V[w, :, 1], NV[w], y) - 1, 0), nseg - 1)
    vx, vy = V[w, j, 0], V[w, j, 1]
    tx, ty = T[w, j, 0], T[w, j, 1]
    if ty == 0.0:
        e = vx + tx * LN[w, j]
        return max(vx, e) if w == 0 else min(vx, e)
    return vx + tx * (y - vy) / ty


@kernel
def wall_distance(E, w, px, py, cap):
    """(signed distance (m), 0 segment / 1 vertex, its index) of wall w at (px, py), capped
    (:meth:`dynaclimb.model.geometry.Wall.distance`)."""
    V, T, N, LN, PS, NV = E[0], E[1], E[2], E[3], E[4], E[6]
    last = NV[w] - 2
    i0 = min(max(_bisect_right(V[w, :, 1], NV[w], py) - 1, 0), last)
    best, kind, idx = math.inf, _SEGMENT, i0
    j = i0
    while j <= last and (j == i0 or V[w, j, 1] - py < min(best, cap)):
        best, kind, idx = _closer(V, T, LN, w, j, px, py, best, kind, idx, last)
        j += 1
    j = i0 - 1
    while j >= 0 and py - V[w, j + 1, 1] < min(best, cap):
        best, kind, idx = _closer(V, T, LN, w, j, px, py, best, kind, idx, last)
        j -= 1
    if best > cap:
        xa = _x_at(E, w, py)
        inward = px - xa if w == 0 else xa - px
        return (cap if inward >= 0.0 else -cap), kind, idx
    if kind == _SEGMENT:
        nx, ny = N[w, idx, 0], N[w, idx, 1]
    else:
        nx, ny = PS[w, idx, 0], PS[w, idx, 1]
    side = nx * (px - V[w, idx, 0]) + ny * (py - V[w, idx, 1])
    return (best if side >= 0.0 else -best), kind, idx


@kernel
def _closer(V, T, LN, w, j, px, py, best, kind, idx, last):
    vx, vy = V[w, j, 0], V[w, j, 1]
    tx, ty = T[w, j, 0], T[w, j, 1]
    dx, dy = px - vx, py - vy
    s = tx * dx + ty * dy
    if s <= 0.0 and j > 0:
        feat, fi, dist = _VERTEX, j, math.hypot(dx, dy)
    elif s >= LN[w, j] and j < last:
        feat, fi, dist = _VERTEX, j + 1, math.hypot(px - V[w, j + 1, 0], py - V[w, j + 1, 1])
    else:
        feat, fi, dist = _SEGMENT, j, abs(tx * dy - ty * dx)
    if dist < best or (dist == best and feat == _VERTEX):
        return dist, feat, fi
    return best, kind, idx


@kernel
def body_distance(px, py, x, y, th, a0, a1, half_w):
    """(signed distance, 0 corner / 1 edge, its index, a, b) of a point to the body
    rectangle (:func:`dynaclimb.model.geometry.body_distance`)."""
    return body_distance_sc(px, py, x, y, math.sin(th), math.cos(th), a0, a1, half_w)


@inlined_kernel
def body_distance_sc(px, py, x, y, s, c, a0, a1, half_w):
    """:func:`body_distance` with sin(theta), cos(theta) given: a guard loop computes them
    once per state, not once per feature."""
    dx, dy = px - x, py - y
    a = dx * s + dy * c
    b = dx * c - dy * s
    if a < a0:
        da = a0 - a
    elif a > a1:
        da = a - a1
    else:
        da = -min(a - a0, a1 - a)
    db = abs(b) - half_w
    if da > 0.0 and db > 0.0:
        corner = (0 if a < a0 else 2) + (0 if b < 0 else 1)
        return math.hypot(da, db), _CORNER, corner, a, b
    if da >= db:
        edge = 0 if a < 0.5 * (a0 + a1) else 2
        return da, _EDGE, edge, a, b
    edge = 1 if b >= 0 else 3
    return db, _EDGE, edge, a, b


@kernel
def corner_point(P, c, x, y, th):
    a, b = corner_ab(P, c)
    s, co = math.sin(th), math.cos(th)
    return x + a * s + b * co, y + a * co - b * s


@kernel
def guard_value(P, E, x, y, th, g0, g1, g2):
    """The guard (g0, g1, g2)'s signed distance (m) at the pose (x, y, theta)."""
    SP = E[13]
    if g0 == WALL:
        px, py = corner_point(P, g1, x, y, th)
        return wall_distance(E, g2, px, py, SP[CAP])[0]
    if g0 == VERTEX:
        V = E[0]
        return body_distance(V[g1, g2, 0], V[g1, g2, 1], x, y, th, SP[A0], SP[A1], SP[HALF_W])[0]
    PC = E[7]
    return body_distance(PC[g1, 0], PC[g1, 1], x, y, th, SP[A0], SP[A1], SP[HALF_W])[0] - PC[g1, 2]


@kernel
def guard_values(P, E, x, y, th, G, out):
    """:func:`guard_value` of every row (g0, g1, g2) of G into ``out``: the event loop asks
    for all the near guards at once (who touches, who joins, a missed contact)."""
    SP, V, PC = E[13], E[0], E[7]
    s, c = math.sin(th), math.cos(th)
    for i in range(G.shape[0]):
        g0, g1, g2 = G[i, 0], G[i, 1], G[i, 2]
        # a vertex's or a peg's distance inline (guard_value's arithmetic): a call per row
        # that passes E would cost several times the distance
        if g0 == VERTEX:
            out[i] = body_distance_sc(V[g1, g2, 0], V[g1, g2, 1], x, y, s, c, SP[A0], SP[A1], SP[HALF_W])[0]
        elif g0 == PEG:
            d = body_distance_sc(PC[g1, 0], PC[g1, 1], x, y, s, c, SP[A0], SP[A1], SP[HALF_W])[0]
            out[i] = d - PC[g1, 2]
        else:
            out[i] = guard_value(P, E, x, y, th, g0, g1, g2)


@kernel
def guard_of(body, side, kind, idx):
    """The guard key that watches a pair."""
    if kind == PEG_KIND:
        return PEG, idx, -1
    if body >= 4:
        return VERTEX, side, idx
    return WALL, body, side


@kernel
def _into_cone(ux, uy, n0x, n0y, n1x, n1y, mx, my):
    d_um = ux * mx + uy * my
    if d_um >= min(n0x * mx + n0y * my, n1x * mx + n1y * my) and (
            (n0x * uy - n0y * ux) * (n0x * my - n0y * mx) >= 0.0
            and (n1x * uy - n1y * ux) * (n1x * my - n1y * mx) >= 0.0):
        return ux, uy
    if ux * n0x + uy * n0y >= ux * n1x + uy * n1y:
        return n0x, n0y
    return n1x, n1y


@kernel
def _corner_vertex(P, E, th, qd0, qd1, qd2, has_qd, corner, w, i):
    N, PS = E[2], E[4]
    nx, ny = PS[w, i, 0], PS[w, i, 1]
    if has_qd:
        a, b = corner_ab(P, corner)
        s, c = math.sin(th), math.cos(th)
        vx = qd0 + (a * c - b * s) * qd2
        vy = qd1 + (-a * s - b * c) * qd2
        speed = math.hypot(vx, vy)
        if speed > 0.0:
            nx, ny = _into_cone(-vx / speed, -vy / speed, N[w, i - 1, 0], N[w, i - 1, 1],
                                N[w, i, 0], N[w, i, 1], PS[w, i, 0], PS[w, i, 1])
    return corner, w, VTX, i, math.atan2(ny, nx)


@kernel
def resolve(P, E, x, y, th, qd0, qd1, qd2, has_qd, g0, g1, g2):
    """The pair (body, side, kind, index, angle) a fired guard touches
    (:meth:`dynaclimb.model.scene.Scene.resolve`)."""
    SP, CV = E[13], E[5]
    if g0 == WALL:
        c, w = g1, g2
        px, py = corner_point(P, c, x, y, th)
        _, kind, idx = wall_distance(E, w, px, py, math.inf)
        if kind == _VERTEX and CV[w, idx] == 0:
            return c, w, SEG, idx - 1, math.nan
        if kind == _VERTEX:
            return _corner_vertex(P, E, th, qd0, qd1, qd2, has_qd, c, w, idx)
        return c, w, SEG, idx, math.nan
    if g0 == VERTEX:
        w, i = g1, g2
        V = E[0]
        _, feat, fi, _, _ = body_distance(V[w, i, 0], V[w, i, 1], x, y, th, SP[A0], SP[A1], SP[HALF_W])
        if feat == _CORNER:
            return _corner_vertex(P, E, th, qd0, qd1, qd2, has_qd, fi, w, i)
        return 4 + fi, w, VTX, i, math.nan
    j = g1
    PC = E[7]
    _, feat, fi, _, b = body_distance(PC[j, 0], PC[j, 1], x, y, th, SP[A0], SP[A1], SP[HALF_W])
    if feat == _CORNER:
        body = fi
        side = 0 if corner_ab(P, fi)[1] < 0 else 1
    else:
        body = 4 + fi
        side = 0 if b < 0 else 1
    return body, side, PEG_KIND, j, math.nan


@kernel
def _tangent(nx, ny, side):
    """The pair's tangent (:func:`dynaclimb.model.scene._tangent`)."""
    if side == 0:
        return -ny, nx
    return ny, -nx


@kernel
def _centre(E, side, kind, idx):
    if kind == PEG_KIND:
        PC = E[7]
        return PC[idx, 0], PC[idx, 1], PC[idx, 2]
    V = E[0]
    return V[side, idx, 0], V[side, idx, 1], 0.0


@kernel
def frame(P, E, x, y, th, body, side, kind, idx, ang):
    """(a, b, nx, ny, tx, ty) of a pair (:meth:`dynaclimb.model.scene.Scene.frame`)."""
    s, c = math.sin(th), math.cos(th)
    SP = E[13]
    if body < 4:
        a, b = corner_ab(P, body)
        if kind == SEG:
            N, T = E[2], E[1]
            return a, b, N[side, idx, 0], N[side, idx, 1], T[side, idx, 0], T[side, idx, 1]
        if kind == VTX:
            if math.isnan(ang):
                PS = E[4]
                nx, ny = PS[side, idx, 0], PS[side, idx, 1]
            else:
                nx, ny = math.cos(ang), math.sin(ang)
        else:
            cx, cy, _ = _centre(E, side, kind, idx)
            px, py = x + a * s + b * c, y + a * c - b * s
            rho = math.hypot(px - cx, py - cy)
            nx, ny = (px - cx) / rho, (py - cy) / rho
        tx, ty = _tangent(nx, ny, side)
        return a, b, nx, ny, tx, ty
    cx, cy, _ = _centre(E, side, kind, idx)
    dx, dy = cx - x, cy - y
    ua, ub = dx * s + dy * c, dx * c - dy * s
    edge = body - 4
    if edge == 0:
        a, b, nx, ny = SP[A0], ub, s, c
    elif edge == 2:
        a, b, nx, ny = SP[A1], ub, -s, -c
    elif edge == 1:
        a, b, nx, ny = ua, SP[HALF_W], -c, s
    else:
        a, b, nx, ny = ua, -SP[HALF_W], c, -s
    tx, ty = _tangent(nx, ny, side)
    return a, b, nx, ny, tx, ty


@kernel
def _edge_normal_rate(edge, s, c):
    if edge == 0:
        return -c, s
    if edge == 2:
        return c, -s
    if edge == 1:
        return -s, -c
    return s, c


@kernel
def kinematics(P, E, x, y, th, qd, body, side, kind, idx, ang, J, vel, bias):
    """J (2, 4), J q_dot (2,) and J_dot q_dot (2,) of a pair in its (normal, tangential)
    frame (:meth:`dynaclimb.model.scene.Scene.kinematics`)."""
    a, b, nx, ny, tx, ty = frame(P, E, x, y, th, body, side, kind, idx, ang)
    s, c = math.sin(th), math.cos(th)
    jx, jy = a * c - b * s, -a * s - b * c
    w = qd[2]
    bqx, bqy = -(a * s + b * c) * w * w, -(a * c - b * s) * w * w
    J[0, 0], J[0, 1], J[0, 2], J[0, 3] = nx, ny, nx * jx + ny * jy, 0.0
    J[1, 0], J[1, 1], J[1, 2], J[1, 3] = tx, ty, tx * jx + ty * jy, 0.0
    for r in range(2):
        vel[r] = J[r, 0] * qd[0] + J[r, 1] * qd[1] + J[r, 2] * qd[2] + J[r, 3] * qd[3]
    bias[1] = tx * bqx + ty * bqy
    if body < 4:
        bn = nx * bqx + ny * bqy
        if kind == PEG_KIND:
            cx, cy, _ = _centre(E, side, kind, idx)
            px, py = x + a * s + b * c, y + a * c - b * s
            rho = math.hypot(px - cx, py - cy)
            vx, vy = qd[0] + jx * w, qd[1] + jy * w
            bn += (vx * vx + vy * vy - vel[0] * vel[0]) / rho
        bias[0] = bn
    else:
        cx, cy, _ = _centre(E, side, kind, idx)
        mx, my = -nx, -ny
        dmx, dmy = _edge_normal_rate(body - 4, s, c)
        bias[0] = -w * w * (mx * (cx - x) + my * (cy - y)) - 2.0 * w * (dmx * qd[0] + dmy * qd[1])


@kernel
def edge_margin(P, E, x, y, th, body, side, kind, idx, ang):
    """An edge pair's distance (m) from its touching point to the edge's nearer end."""
    SP = E[13]
    a, b = frame(P, E, x, y, th, body, side, kind, idx, ang)[:2]
    if body - 4 == 0 or body - 4 == 2:
        return min(b + SP[HALF_W], SP[HALF_W] - b)
    return min(a - SP[A0], SP[A1] - a)


@kernel
def segment_margin(P, E, x, y, th, body, side, idx):
    """A corner on segment idx: its distance (m) from the segment's nearer finite end."""
    px, py = corner_point(P, body, x, y, th)
    return segment_margin_at(E, side, idx, px, py)


@kernel
def segment_margin_at(E, side, idx, px, py):
    """The point (px, py) on segment idx of wall ``side`` (a corner, the bob's centre): its
    distance (m) from the segment's nearer finite end (inf on a wall's two infinite ends)."""
    V, T, LN, NV = E[0], E[1], E[3], E[6]
    along = T[side, idx, 0] * (px - V[side, idx, 0]) + T[side, idx, 1] * (py - V[side, idx, 1])
    lo = along if idx > 0 else math.inf
    hi = LN[side, idx] - along if idx < NV[side] - 2 else math.inf
    return min(lo, hi)


@kernel
def segment_end_pair(P, E, x, y, th, body, side, idx):
    """(pair kind, index, struck) a corner sliding off segment idx's end becomes
    (:meth:`dynaclimb.model.scene.Scene.segment_end_pair`)."""
    px, py = corner_point(P, body, x, y, th)
    return segment_end_pair_at(E, side, idx, px, py)


@kernel
def segment_end_pair_at(E, side, idx, px, py):
    """(pair kind, index, struck) of the point (px, py) sliding off segment idx's end."""
    V, T, LN, CV = E[0], E[1], E[3], E[5]
    along = T[side, idx, 0] * (px - V[side, idx, 0]) + T[side, idx, 1] * (py - V[side, idx, 1])
    at_top = along > 0.5 * LN[side, idx]
    v = idx + 1 if at_top else idx
    if CV[side, v] != 0:
        return VTX, v, False
    return SEG, (idx + 1 if at_top else idx - 1), True


@kernel
def corner_margin(P, E, x, y, th, body, side, kind, idx, edge):
    """A corner on a peg: how far the centre's foot on an adjacent edge's line lies beyond
    the corner (:meth:`dynaclimb.model.scene.Scene.corner_margin`)."""
    SP = E[13]
    cx, cy, _ = _centre(E, side, kind, idx)
    s, c = math.sin(th), math.cos(th)
    dx, dy = cx - x, cy - y
    ua, ub = dx * s + dy * c, dx * c - dy * s
    a, b = corner_ab(P, body)
    if edge == 0 or edge == 2:
        return ub - b if b > 0 else b - ub
    return ua - a if a > SP[A0] else a - ua


@kernel
def booked_corner(P, E, x, y, th, body, side, kind, idx, ang):
    """The corner whose column holds a pair's force (:meth:`Scene.booked_corner`)."""
    if body < 4:
        return body
    SP = E[13]
    a, b = frame(P, E, x, y, th, body, side, kind, idx, ang)[:2]
    edge = body - 4
    if edge == 0 or edge == 2:
        return (0 if edge == 0 else 2) + (0 if b < 0 else 1)
    mid = 0.5 * (SP[A0] + SP[A1])
    return (0 if a < mid else 2) + (1 if edge == 1 else 0)


@kernel
def feature_ranges(E, y, reach):
    """(los, his, plo, phi): each wall's convex vertices los[w]..his[w]-1 (in height order)
    within ``reach`` (m) of height y, and the pegs plo..phi-1 (in height order) whose discs
    may be."""
    CY, NC, PY, SP = E[11], E[12], E[9], E[13]
    los = np.zeros(2, dtype=np.int64)
    his = np.zeros(2, dtype=np.int64)
    for w in range(2):
        los[w] = _bisect_left(CY[w], NC[w], y - reach)
        his[w] = _bisect_right(CY[w], NC[w], y + reach)
    npeg = PY.shape[0]
    plo = _bisect_left(PY, npeg, y - reach - SP[RMAX])
    phi = _bisect_right(PY, npeg, y + reach + SP[RMAX])
    return los, his, plo, phi


@kernel
def near_features(E, x, y):
    """Guard keys (n, 3) of every feature the body can reach before it moves a rescan
    distance (:meth:`dynaclimb.model.scene.Scene.near_features`)."""
    SP, CI, PO = E[13], E[10], E[8]
    los, his, plo, phi = feature_ranges(E, y, SP[SIZE] + SP[RESCAN] + SP[CAP])
    out = np.empty((8 + (his[0] - los[0]) + (his[1] - los[1]) + max(0, phi - plo), 3), dtype=np.int64)
    k = 0
    for c in range(4):
        for w in range(2):
            out[k, 0], out[k, 1], out[k, 2] = WALL, c, w
            k += 1
    for w in range(2):
        for i in range(los[w], his[w]):
            out[k, 0], out[k, 1], out[k, 2] = VERTEX, w, CI[w, i]
            k += 1
    for i in range(plo, phi):
        out[k, 0], out[k, 1], out[k, 2] = PEG, PO[i], -1
        k += 1
    return out
