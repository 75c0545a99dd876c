"""Geometry of an environment: signed distances to polyline walls, pegs and the body.

A :class:`Wall` is a polyline whose first and last segments extend without end; its
*signed distance* at a point is the distance to the nearest point of the polyline,
positive on the free side.  It is continuous everywhere (a guard function whose zero is
exactly the moment of touching) and smooth except where two features are equally near.
The nearest feature is a *segment* (its interior) or a *vertex*.  The sign at a vertex
follows the sum of its two segments' normals (the pseudo-normal): positive for a point
in the wedge outside a convex vertex, negative inside the solid at a concave one.

Lookup is O(log n): vertex heights never decrease (``Environment``), so a bisection on
them finds the segment at the point's height, and the search walks outward only while
a segment's height range is nearer than the best distance found.

Body coordinates (a, b): a point of the body sits at H + a e + b n with the body axis
e = (sin theta, cos theta) and normal n = (cos theta, -sin theta) (docs/conventions.md).
The body is the rectangle a in [-hinge_height, L - hinge_height], b in [-W/2, W/2]; its
edges, in the order of :data:`EDGES`, are bottom (a minimal), right (b = +W/2), top
(a maximal) and left (b = -W/2).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Wall", "Pegs", "SEGMENT", "VERTEX", "EDGES", "CORNER", "EDGE",
           "wall_from_vertices", "straight_merged", "STRAIGHT_TURN", "pegs_from",
           "body_distance"]

WINDOW = 3
"""Segments on each side of a point's height that :meth:`Wall.distances` tries."""

SEGMENT, VERTEX = 0, 1
"""Codes of a wall's nearest feature: a segment's interior, or a vertex."""

CORNER, EDGE = 0, 1
"""Codes of the body's nearest feature to a point: a corner, or an edge's interior."""

EDGES: tuple[str, ...] = ("bottom-edge", "right-edge", "top-edge", "left-edge")
"""Body edge names, in the order of their codes 0..3 (``kinematics.BODY_FEATURES[4:]``)."""


@dataclass(frozen=True, eq=False, slots=False)
class Wall:
    """One polyline wall, bottom to top, with its free side toward ``side``'s interior.

    Attributes (SI units): ``V`` (n, 2) vertices; ``T`` (n-1, 2) unit tangents (bottom
    to top); ``N`` (n-1, 2) unit normals into the free space; ``length`` (n-1,);
    ``convex`` (n,) a vertex that pokes into the free space (never the two ends);
    ``pseudo`` (n, 2) the unit sum of a vertex's two segment normals.
    """

    side: int
    V: np.ndarray
    T: np.ndarray
    N: np.ndarray
    length: np.ndarray
    convex: np.ndarray
    pseudo: np.ndarray
    ys: list = field(repr=False)
    convex_index: np.ndarray = field(repr=False)
    """Indices of the convex vertices, in height order."""
    convex_ys: list = field(repr=False)

    def __post_init__(self) -> None:
        for name, arr in (("Vl", self.V), ("Tl", self.T), ("Nl", self.N), ("Ll", self.length),
                          ("pseudo_l", self.pseudo)):
            object.__setattr__(self, name, arr.tolist())

    def distance(self, px: float, py: float, cap: float = math.inf) -> tuple[float, int, int]:
        """(signed distance (m), SEGMENT or VERTEX, its index) of the nearest feature.

        With ``cap``, a point farther than cap gets +/- cap (continuous, with the same
        zero set) and the nearest feature found within cap of its height; the outward walk
        then stops after the segments within cap of the point's height, so a finely cut
        wall costs about what a plane costs.
        """
        # Python lists: indexing numpy arrays one float at a time costs ~10x more
        V, T, Ln, ys = self.Vl, self.Tl, self.Ll, self.ys
        last = len(Ln) - 1
        i0 = min(max(bisect.bisect_right(ys, py) - 1, 0), last)
        best, kind, idx = math.inf, SEGMENT, i0
        j = i0
        while j <= last and (j == i0 or ys[j] - py < min(best, cap)):
            best, kind, idx = self._closer(j, px, py, best, kind, idx, V, T, Ln, last)
            j += 1
        j = i0 - 1
        while j >= 0 and py - ys[j + 1] < min(best, cap):
            best, kind, idx = self._closer(j, px, py, best, kind, idx, V, T, Ln, last)
            j -= 1
        if best > cap:
            # a wall whose heights never decrease has no overhang: the side of a far
            # point is the side of the wall's x at its height
            inward = px - self._x_at(py) if self.side == 0 else self._x_at(py) - px
            return (cap if inward >= 0.0 else -cap), kind, idx
        n = self.Nl[idx] if kind == SEGMENT else self.pseudo_l[idx]
        side = n[0] * (px - V[idx][0]) + n[1] * (py - V[idx][1])
        return (best if side >= 0.0 else -best), kind, idx

    @staticmethod
    def _closer(j, px, py, best, kind, idx, V, T, Ln, last):
        vx, vy = V[j]
        tx, ty = T[j]
        dx, dy = px - vx, py - vy
        s = tx * dx + ty * dy
        if s <= 0.0 and j > 0:
            feat, fi, dist = VERTEX, j, math.hypot(dx, dy)
        elif s >= Ln[j] and j < last:
            feat, fi, dist = VERTEX, j + 1, math.hypot(px - V[j + 1][0], py - V[j + 1][1])
        else:
            # the first and last segments extend without end
            feat, fi, dist = SEGMENT, j, abs(tx * dy - ty * dx)
        # ties go to the vertex: both segments meeting there give the same distance
        if dist < best or (dist == best and feat == VERTEX):
            return dist, feat, fi
        return best, kind, idx

    def distances(self, px: np.ndarray, py: np.ndarray, cap: float = math.inf) -> np.ndarray:
        """:meth:`distance` at many points at once (values only), exact where a point's
        nearest feature is within WINDOW segments of its height's segment (always for a
        point nearer the wall than those segments' height span): a dip scan needs only the
        sign changes near zero."""
        V, T, N, Ln = self.V, self.T, self.N, self.length
        last = len(Ln) - 1
        i0 = np.clip(np.searchsorted(self.V[:, 1], py, side="right") - 1, 0, last)
        best = np.full(px.shape, np.inf)
        sign = np.ones(px.shape)
        for o in range(-WINDOW, WINDOW + 1):
            j = np.clip(i0 + o, 0, last)
            dx, dy = px - V[j, 0], py - V[j, 1]
            s = T[j, 0] * dx + T[j, 1] * dy
            lo = (s <= 0.0) & (j > 0)
            hi = (s >= Ln[j]) & (j < last)
            vi = np.where(lo, j, j + 1)
            ex, ey = px - V[vi, 0], py - V[vi, 1]
            vert = lo | hi
            dist = np.where(vert, np.hypot(ex, ey), np.abs(T[j, 0] * dy - T[j, 1] * dx))
            nx = np.where(vert, self.pseudo[vi, 0], N[j, 0])
            ny = np.where(vert, self.pseudo[vi, 1], N[j, 1])
            side = np.where(vert, nx * ex + ny * ey, nx * dx + ny * dy)
            better = dist < best
            best = np.where(better, dist, best)
            sign = np.where(better, np.where(side >= 0.0, 1.0, -1.0), sign)
        return sign * np.minimum(best, cap)

    def convex_near(self, y_lo: float, y_hi: float) -> np.ndarray:
        """Indices of the convex vertices with heights in [y_lo, y_hi]."""
        lo = bisect.bisect_left(self.convex_ys, y_lo)
        hi = bisect.bisect_right(self.convex_ys, y_hi)
        return self.convex_index[lo:hi]

    def x_extent(self, y_lo: float, y_hi: float) -> tuple[float, float]:
        """(min x, max x) of the wall over heights [y_lo, y_hi] (m), ends extended."""
        pts = [self._x_at(y_lo), self._x_at(y_hi)]
        lo = bisect.bisect_left(self.ys, y_lo)
        hi = bisect.bisect_right(self.ys, y_hi)
        xs = pts + list(self.V[lo:hi, 0])
        return min(xs), max(xs)

    def _x_at(self, y: float) -> float:
        j = min(max(bisect.bisect_right(self.ys, y) - 1, 0), len(self.Ll) - 1)
        (vx, vy), (tx, ty) = self.Vl[j], self.Tl[j]
        if ty == 0.0:
            # on a ledge's height: the ledge end on the free side
            return max(vx, vx + tx * self.Ll[j]) if self.side == 0 else min(vx, vx + tx * self.Ll[j])
        return vx + tx * (y - vy) / ty


STRAIGHT_TURN = 1e-12
"""rad: a vertex where the wall turns by less than this (running straight on) is dropped,
its two segments made one (:func:`straight_merged`)."""


def straight_merged(V: np.ndarray) -> np.ndarray:
    """The vertices (n, 2) less every interior one where the wall runs straight on (a turn
    below STRAIGHT_TURN): such a vertex is no feature, and kept it would make a corner
    sliding over it strike the segment beyond (a concave vertex of zero angle)."""
    keep = [0]
    for i in range(1, len(V) - 1):
        a, b = V[i] - V[keep[-1]], V[i + 1] - V[i]
        na, nb = math.hypot(*a), math.hypot(*b)
        turn = (a[0] * b[1] - a[1] * b[0]) / (na * nb)
        if abs(turn) >= STRAIGHT_TURN or a @ b <= 0.0:
            keep.append(i)
    keep.append(len(V) - 1)
    return V[keep]


def wall_from_vertices(vertices, side: int) -> Wall:
    """The :class:`Wall` of validated vertices, straight vertices merged
    (:func:`straight_merged`); ``side`` 0 (left: free space to its right, +x) or 1 (right:
    free space to its left)."""
    V = straight_merged(np.asarray(vertices, dtype=float).reshape(-1, 2))
    D = np.diff(V, axis=0)
    Ln = np.hypot(D[:, 0], D[:, 1])
    T = D / Ln[:, None]
    # the left wall's free side is the tangent turned clockwise, the right wall's anticlockwise
    N = np.stack([T[:, 1], -T[:, 0]], axis=1) if side == 0 else np.stack([-T[:, 1], T[:, 0]], axis=1)
    n = len(V)
    convex = np.zeros(n, dtype=bool)
    pseudo = np.zeros((n, 2))
    pseudo[0], pseudo[-1] = N[0], N[-1]
    if n > 2:
        cross = T[:-1, 0] * T[1:, 1] - T[:-1, 1] * T[1:, 0]
        convex[1:-1] = cross > 0 if side == 0 else cross < 0
        s = N[:-1] + N[1:]
        norm = np.hypot(s[:, 0], s[:, 1])
        # a reversal (two antiparallel segments) has no pseudo-normal; its tangent's
        # reverse points out of the spike
        spike = norm < 1e-12
        s[spike] = -T[:-1][spike]
        norm[spike] = 1.0
        pseudo[1:-1] = s / norm[:, None]
    cidx = np.flatnonzero(convex)
    return Wall(side=side, V=V, T=T, N=N, length=Ln, convex=convex, pseudo=pseudo,
                ys=V[:, 1].tolist(), convex_index=cidx, convex_ys=V[cidx, 1].tolist())


@dataclass(frozen=True, eq=False)
class Pegs:
    """Discs (x, y, r), sorted by height for O(log n) lookup; ``order`` maps back to the
    environment's peg indices."""

    C: np.ndarray
    r: np.ndarray
    order: np.ndarray
    ys: list = field(repr=False)
    r_max: float = 0.0

    def near(self, px: float, py: float, reach: float) -> np.ndarray:
        """Environment indices of pegs whose centre height is within reach + r of py."""
        if not self.ys:
            return self.order[:0]
        lo = bisect.bisect_left(self.ys, py - reach - self.r_max)
        hi = bisect.bisect_right(self.ys, py + reach + self.r_max)
        return self.order[lo:hi]


def pegs_from(pegs) -> Pegs:
    """The :class:`Pegs` of an environment's (x, y, r) list."""
    P = np.asarray(pegs, dtype=float).reshape(-1, 3)
    order = np.argsort(P[:, 1], kind="stable")
    # stored in environment order, looked up through the height order
    return Pegs(C=P[:, :2].copy(), r=P[:, 2].copy(), order=order, ys=P[order, 1].tolist(),
                r_max=float(P[:, 2].max()) if len(P) else 0.0)


def body_distances(px, py, x, y, theta, a0: float, a1: float, half_w: float) -> np.ndarray:
    """:func:`body_distance` (values only) of points or poses given as arrays."""
    s, c = np.sin(theta), np.cos(theta)
    dx, dy = px - x, py - y
    a = dx * s + dy * c
    b = dx * c - dy * s
    mid, half_l = 0.5 * (a0 + a1), 0.5 * (a1 - a0)
    da = np.abs(a - mid) - half_l
    db = np.abs(b) - half_w
    outside = np.hypot(np.maximum(da, 0.0), np.maximum(db, 0.0))
    return np.where((da > 0.0) | (db > 0.0), outside, np.maximum(da, db))


def body_distance(px: float, py: float, x: float, y: float, theta: float, a0: float, a1: float,
                  half_w: float) -> tuple[float, int, int, float, float]:
    """Signed distance (m) from the point (px, py) to the body rectangle (negative inside),
    with the nearest body feature: (sd, CORNER or EDGE, its index, a, b), where (a, b) are
    the point's body coordinates.  Corner indices follow ``kinematics.CORNERS``, edge
    indices :data:`EDGES`."""
    s, c = math.sin(theta), math.cos(theta)
    dx, dy = px - x, py - y
    a = dx * s + dy * c
    b = dx * c - dy * s
    da = a0 - a if a < a0 else (a - a1 if a > a1 else -min(a - a0, a1 - a))
    db = abs(b) - half_w
    if da > 0.0 and db > 0.0:
        corner = (0 if a < a0 else 2) + (0 if b < 0 else 1)
        return math.hypot(da, db), CORNER, corner, a, b
    if da >= db:
        edge = 0 if a < 0.5 * (a0 + a1) else 2
        return da, EDGE, edge, a, b
    edge = 1 if b >= 0 else 3
    return db, EDGE, edge, a, b
