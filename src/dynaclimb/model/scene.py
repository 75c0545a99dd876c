"""Contact pairs of the body with an environment: their gaps, frames and kinematics.

A *guard* watches one way a contact can begin; its value is a signed distance, so its
zero is the moment of touching (:mod:`dynaclimb.model.geometry`):

===================  ====================================  ==========================
guard key            value                                 touches
===================  ====================================  ==========================
(WALL, c, w)         corner c to wall w                    a segment or a convex vertex
(VERTEX, w, i)       convex vertex i of wall w to the body an edge (or a corner)
(PEG, j)             peg j's centre to the body, minus r   an edge or a corner
===================  ====================================  ==========================

When a guard fires, :meth:`Scene.resolve` names the *contact pair* that touches, the key
(body, side, kind, index) of :class:`dynaclimb.model.contact.ContactPoint`: ``body`` a
corner 0-3 or 4 + edge, ``side`` 0/1 the wall (for a peg: the side of the body it
touches, b < 0 left), ``kind`` SEG, VTX or PEG (:data:`contact.FEATURE_KINDS`) and its
index.  Each pair has a contact frame: the normal n is the direction of the force on the
body, the tangent t is n turned a quarter turn, anticlockwise on the left side and
clockwise on the right (along a wall segment: the segment's direction, bottom to top):

=================  =======================================================
pair               normal n
=================  =======================================================
corner, segment    the segment's normal (into the free space)
corner, vertex     the direction the corner came from, kept within the
                   vertex's normal cone (a point meeting a point has no
                   normal of its own), fixed for the contact's life; for a
                   corner at rest the pseudo-normal, the unit sum of the two
                   segments' normals
corner, peg        radial, from the peg's centre to the corner
edge, vertex/peg   the body edge's inward normal
=================  =======================================================

The kinematics (J, J q_dot, J_dot q_dot) of a pair have the rows (normal, tangential):
J = (n, t) . dQ/dq at the body point Q that touches.  The normal row's J_dot q_dot is the
gap's exact second derivative along q_dot, so a closed gap stays closed in a stance
(curvature terms for a corner on a peg, the turning normal of an edge on a vertex or a
peg: an edge rolls on a peg without slipping); the tangential row's is t . (dQ/dq)_dot
q_dot, the material point's acceleration.  A corner on a vertex can stick or separate,
never slide (a point on a point has no direction to slide in).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.environment.spec import Environment
from dynaclimb.model import geometry as geo
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams

__all__ = ["Scene", "WALL", "VERTEX", "PEG", "SEG", "VTX", "PEG_KIND", "scene_of", "uses_scene",
           "require_planes"]

WALL, VERTEX, PEG = 0, 1, 2
"""Guard kinds: a corner against a wall, a convex wall vertex against the body, a peg."""

SEG, VTX, PEG_KIND = 0, 1, 2
"""Feature kinds of a contact pair (indices into :data:`contact.FEATURE_KINDS`)."""

CAP_FACTOR = 0.5
"""Wall distances are capped at this fraction of the body's width (geometry.Wall.distance):
a guard needs only its zero, and the cap keeps the lookup short on a finely cut wall."""

RESCAN_FACTOR = 1.0
"""The features near the body are listed again when the hinge has moved this many body
lengths from where they were listed (a pure bookkeeping event)."""


def uses_scene(params: ClimberParams) -> bool:
    """True when ``params`` needs the environment path (:class:`Scene`): an environment,
    or gravity not along -y."""
    return params.environment is not None or params.gravity.direction != 0.0


def require_planes(params: ClimberParams, what: str) -> None:
    """Refuse, in one line, an analysis defined only between the parallel planes (the
    closed form, the return map on the right wall, ...) for a run in an environment."""
    if not uses_scene(params):
        return
    from dynaclimb.params import ParameterError

    has = (f"environment {params.environment.name!r}" if params.environment is not None
           else f"gravity.direction = {params.gravity.direction:g}")
    raise ParameterError(f"{what} is defined between the parallel planes x = +/-d/2 under gravity "
                         f"along -y, and this run has {has}; allowed: no [environment] and "
                         "gravity.direction = 0 (simulate, figures and report take any environment)")


def scene_of(params: ClimberParams) -> Scene:
    """The :class:`Scene` of ``params``: its environment, or the planes x = +/- d/2."""
    env = params.environment
    if env is None:
        env = Environment.parallel(params.channel.d)
    return Scene(env, params)


def _tangent(nx: float, ny: float, side: int) -> tuple[float, float]:
    """The pair's tangent: its normal turned a quarter turn, anticlockwise on the left side
    and clockwise on the right, so that along a wall segment it is the segment's direction
    (bottom to top, "up" between the planes) and it turns continuously with the normal (a
    choice by the sign of t_y would flip at a level normal, on a ledge)."""
    return (-ny, nx) if side == 0 else (ny, -nx)


class Scene:
    """The walls and pegs of one run with the robot's body, as contact pairs."""

    def __init__(self, env: Environment, params: ClimberParams):
        self.env = env
        self.robot = r = params.robot
        self.walls = (geo.wall_from_vertices(env.left_wall, 0),
                      geo.wall_from_vertices(env.right_wall, 1))
        self.pegs = geo.pegs_from(env.pegs)
        self.a0, self.a1, self.half_w = -r.hinge_height, r.L - r.hinge_height, 0.5 * r.W
        self.offsets = model.corner_offsets(r).tolist()
        self.cap = CAP_FACTOR * r.W
        self.size = math.hypot(max(abs(self.a0), abs(self.a1)), self.half_w)
        """Radius about the hinge that holds the whole body (m)."""
        self.rescan = RESCAN_FACTOR * r.L
        self.has_local_features = bool(len(env.pegs) or any(len(w.convex_index) for w in self.walls))
        """Pegs or convex vertices: features listed by nearness, so the list needs rescans."""

    # -- the guards ------------------------------------------------------------------------
    def near_features(self, q: np.ndarray) -> list[tuple]:
        """Guard keys of every feature the body can reach before it moves ``rescan``."""
        reach = self.size + self.rescan + self.cap
        keys: list[tuple] = [(WALL, c, w) for c in range(4) for w in range(2)]
        for w, wall in enumerate(self.walls):
            keys += [(VERTEX, w, int(i)) for i in wall.convex_near(q[1] - reach, q[1] + reach)]
        keys += [(PEG, int(j)) for j in self.pegs.near(q[0], q[1], reach)]
        return keys

    def guard_value(self, x: float, y: float, th: float, key: tuple) -> float:
        """The guard's signed distance (m) at the pose (x, y, theta)."""
        if key[0] == WALL:
            a, b = self.offsets[key[1]]
            s, c = math.sin(th), math.cos(th)
            return self.walls[key[2]].distance(x + a * s + b * c, y + a * c - b * s, self.cap)[0]
        if key[0] == VERTEX:
            vx, vy = self.walls[key[1]].Vl[key[2]]
            return geo.body_distance(vx, vy, x, y, th, self.a0, self.a1, self.half_w)[0]
        cx, cy = self.pegs.C[key[1]]
        return geo.body_distance(cx, cy, x, y, th, self.a0, self.a1, self.half_w)[0] \
            - self.pegs.r[key[1]]

    def guard_values(self, X: np.ndarray, Y: np.ndarray, TH: np.ndarray, key: tuple) -> np.ndarray:
        """:meth:`guard_value` at many poses at once (for the dip scan between steps)."""
        if key[0] == WALL:
            a, b = self.offsets[key[1]]
            s, c = np.sin(TH), np.cos(TH)
            return self.walls[key[2]].distances(X + a * s + b * c, Y + a * c - b * s, self.cap)
        if key[0] == VERTEX:
            vx, vy = self.walls[key[1]].Vl[key[2]]
            return geo.body_distances(vx, vy, X, Y, TH, self.a0, self.a1, self.half_w)
        cx, cy = self.pegs.C[key[1]]
        return geo.body_distances(cx, cy, X, Y, TH, self.a0, self.a1, self.half_w) - self.pegs.r[key[1]]

    def resolve(self, q: np.ndarray, key: tuple, qd: np.ndarray | None = None) -> tuple:
        """The contact pair (body, side, kind, index) that a fired guard ``key`` touches.

        A corner meeting a convex wall vertex has no normal of its own: the pair takes the
        direction the corner comes from (-v, its velocity reversed) kept inside the
        vertex's normal cone (between its two segments' normals), or the pseudo-normal
        for a corner at rest, as a fifth entry (its angle, rad)."""
        x, y, th = q[0], q[1], q[2]
        if key[0] == WALL:
            c, w = key[1], key[2]
            a, b = self.offsets[c]
            s, co = math.sin(th), math.cos(th)
            wall = self.walls[w]
            _, kind, idx = wall.distance(x + a * s + b * co, y + a * co - b * s)
            if kind == geo.VERTEX and not wall.convex[idx]:
                # a corner reaching a concave vertex touches both its segments; the one
                # below it takes the contact, and the other joins when its gap is closed
                return (c, w, SEG, idx - 1)
            if kind == geo.VERTEX:
                return self._corner_vertex(q, qd, c, w, idx)
            return (c, w, SEG, idx)
        if key[0] == VERTEX:
            w, i = key[1], key[2]
            vx, vy = self.walls[w].Vl[i]
            _, feat, fi, _, _ = geo.body_distance(vx, vy, x, y, th, self.a0, self.a1, self.half_w)
            if feat == geo.CORNER:
                return self._corner_vertex(q, qd, fi, w, i)
            return (4 + fi, w, VTX, i)
        j = key[1]
        cx, cy = self.pegs.C[j]
        _, feat, fi, _, b = geo.body_distance(cx, cy, x, y, th, self.a0, self.a1, self.half_w)
        body = fi if feat == geo.CORNER else 4 + fi
        side = (0 if self.offsets[fi][1] < 0 else 1) if feat == geo.CORNER else (0 if b < 0 else 1)
        return (body, side, PEG_KIND, j)

    def _corner_vertex(self, q, qd, corner: int, w: int, i: int) -> tuple:
        """The pair of a corner on convex vertex i of wall w, its normal's angle fixed."""
        wall = self.walls[w]
        n0, n1 = wall.N[i - 1], wall.N[i]
        n = wall.pseudo[i]
        if qd is not None:
            a, b = self.offsets[corner]
            s, c = math.sin(q[2]), math.cos(q[2])
            v = np.array([qd[0] + (a * c - b * s) * qd[2], qd[1] + (-a * s - b * c) * qd[2]])
            speed = math.hypot(v[0], v[1])
            if speed > 0.0:
                n = _into_cone(-v / speed, n0, n1, wall.pseudo[i])
        return (corner, w, VTX, i, math.atan2(n[1], n[0]))

    @staticmethod
    def guard_of(pair: tuple) -> tuple:
        """The guard key that watches a contact pair reopen and close again."""
        body, side, kind, idx = pair[:4]
        if kind == PEG_KIND:
            return (PEG, idx)
        if body >= 4:
            return (VERTEX, side, idx)
        return (WALL, body, side)

    def pair_gap(self, q: np.ndarray, pair: tuple) -> float:
        """The gap (m) of a pair: the value of the guard that watches it."""
        return self.guard_value(q[0], q[1], q[2], self.guard_of(pair))

    # -- the contact frame and kinematics ----------------------------------------------------
    def _centre(self, pair: tuple) -> tuple[float, float, float]:
        """(x, y, r) of the environment point or disc of a pair."""
        _, side, kind, idx = pair[:4]
        if kind == PEG_KIND:
            cx, cy = self.pegs.C[idx]
            return float(cx), float(cy), float(self.pegs.r[idx])
        vx, vy = self.walls[side].Vl[idx]
        return vx, vy, 0.0

    def frame(self, q: np.ndarray, pair: tuple) -> tuple[float, float, float, float, float, float]:
        """(a, b, nx, ny, tx, ty): the touching body point's body coordinates and the
        contact frame (normal: the force on the body; tangent: :func:`_tangent`)."""
        body, side, kind, idx = pair[:4]
        th = q[2]
        s, c = math.sin(th), math.cos(th)
        if body < 4:
            a, b = self.offsets[body]
            if kind == SEG:
                nx, ny = self.walls[side].Nl[idx]
                tx, ty = self.walls[side].Tl[idx]
                return a, b, nx, ny, tx, ty
            if kind == VTX:
                nx, ny = _vertex_normal(self.walls[side], idx, pair)
            else:
                cx, cy, _ = self._centre(pair)
                px, py = q[0] + a * s + b * c, q[1] + a * c - b * s
                rho = math.hypot(px - cx, py - cy)
                nx, ny = (px - cx) / rho, (py - cy) / rho
            return (a, b, nx, ny) + _tangent(nx, ny, side)
        cx, cy, _ = self._centre(pair)
        dx, dy = cx - q[0], cy - q[1]
        ua, ub = dx * s + dy * c, dx * c - dy * s  # the centre in body coordinates
        edge = body - 4
        # the touching point is the centre's foot on the edge line; n points into the body
        if edge == 0:
            a, b, nx, ny = self.a0, ub, s, c
        elif edge == 2:
            a, b, nx, ny = self.a1, ub, -s, -c
        elif edge == 1:
            a, b, nx, ny = ua, self.half_w, -c, s
        else:
            a, b, nx, ny = ua, -self.half_w, c, -s
        return (a, b, nx, ny) + _tangent(nx, ny, side)

    def kinematics(self, q: np.ndarray, qd: np.ndarray, pair: tuple
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J, J q_dot, J_dot q_dot) of a pair in its (normal, tangential) frame."""
        a, b, nx, ny, tx, ty = self.frame(q, pair)
        s, c = math.sin(q[2]), math.cos(q[2])
        jx, jy = a * c - b * s, -a * s - b * c  # d Q / d theta
        w = qd[2]
        bqx, bqy = -(a * s + b * c) * w * w, -(a * c - b * s) * w * w
        J = np.array([[nx, ny, nx * jx + ny * jy, 0.0], [tx, ty, tx * jx + ty * jy, 0.0]])
        v = J @ qd
        bias_t = tx * bqx + ty * bqy
        body, _, kind, _ = pair[:4]
        if body < 4:
            bias_n = nx * bqx + ny * bqy
            if kind == PEG_KIND:
                cx, cy, _ = self._centre(pair)
                px, py = q[0] + a * s + b * c, q[1] + a * c - b * s
                rho = math.hypot(px - cx, py - cy)
                vx, vy = qd[0] + jx * w, qd[1] + jy * w
                bias_n += (vx * vx + vy * vy - v[0] * v[0]) / rho
        else:
            # the gap n_w . (C - H) - const with the edge's outward normal n_w = -n
            cx, cy, _ = self._centre(pair)
            mx, my = -nx, -ny
            dmx, dmy = _edge_normal_rate(body - 4, s, c)
            bias_n = -w * w * (mx * (cx - q[0]) + my * (cy - q[1])) \
                - 2.0 * w * (dmx * qd[0] + dmy * qd[1])
        return J, v, np.array([bias_n, bias_t])

    # -- a contact that moves from an edge to a corner, or from a corner to an edge ----------
    def edge_margin(self, q: np.ndarray, pair: tuple) -> float:
        """For an edge pair: how far (m) the touching point is from the nearer end of the
        edge (0 when it reaches a corner: the contact moves onto that corner)."""
        a, b = self.frame(q, pair)[:2]
        if pair[0] - 4 in (0, 2):
            return min(b + self.half_w, self.half_w - b)
        return min(a - self.a0, self.a1 - a)

    def edge_end_pair(self, q: np.ndarray, pair: tuple) -> tuple:
        """The corner pair an edge pair becomes at the edge's end (the nearer corner)."""
        return (self.booked_corner(pair, q, self),) + pair[1:]

    def segment_margin(self, q: np.ndarray, pair: tuple) -> float:
        """For a corner on a segment: how far (m) it is from the segment's nearer finite
        end (inf on a wall's two infinite ends): 0 when a sliding corner reaches a vertex."""
        body, side, _, j = pair[:4]
        wall = self.walls[side]
        a, b = self.offsets[body]
        s_, c = math.sin(q[2]), math.cos(q[2])
        px, py = q[0] + a * s_ + b * c, q[1] + a * c - b * s_
        (vx, vy), (tx, ty) = wall.Vl[j], wall.Tl[j]
        along = tx * (px - vx) + ty * (py - vy)
        lo = along if j > 0 else math.inf
        hi = wall.Ll[j] - along if j < len(wall.Ll) - 1 else math.inf
        return min(lo, hi)

    def segment_end_pair(self, q: np.ndarray, pair: tuple) -> tuple[tuple, bool]:
        """(the pair a corner sliding off a segment's end becomes, whether it strikes it):
        past a convex vertex the corner sits on the vertex; into a concave one it strikes
        the next segment (an impact, the old contact staying closed)."""
        body, side, _, j = pair[:4]
        wall = self.walls[side]
        a, b = self.offsets[body]
        s_, c = math.sin(q[2]), math.cos(q[2])
        px, py = q[0] + a * s_ + b * c, q[1] + a * c - b * s_
        (vx, vy), (tx, ty) = wall.Vl[j], wall.Tl[j]
        at_top = tx * (px - vx) + ty * (py - vy) > 0.5 * wall.Ll[j]
        v = j + 1 if at_top else j
        if wall.convex[v]:
            return (body, side, VTX, v), False
        return (body, side, SEG, j + 1 if at_top else j - 1), True

    def corner_edges(self, corner: int) -> tuple[int, int]:
        """The two edges (codes 0-3) that meet at a corner."""
        return (0 if corner < 2 else 2), (1 if corner % 2 else 3)

    def corner_margin(self, q: np.ndarray, pair: tuple, edge: int) -> float:
        """For a corner on a peg: how far (m) the peg centre's foot on the line of an
        adjacent edge lies beyond the corner (0 when the edge turns flush onto the peg)."""
        cx, cy, _ = self._centre(pair)
        s, c = math.sin(q[2]), math.cos(q[2])
        dx, dy = cx - q[0], cy - q[1]
        ua, ub = dx * s + dy * c, dx * c - dy * s
        a, b = self.offsets[pair[0]]
        if edge in (0, 2):
            return ub - b if b > 0 else b - ub
        return ua - a if a > self.a0 else a - ua

    def world_force(self, q: np.ndarray, pair: tuple, lam: np.ndarray) -> np.ndarray:
        """A pair's (normal, tangential) force or impulse in world (x, y)."""
        _, _, nx, ny, tx, ty = self.frame(q, pair)
        return np.array([lam[0] * nx + lam[1] * tx, lam[0] * ny + lam[1] * ty])

    @staticmethod
    def booked_corner(pair: tuple, q: np.ndarray, scene: Scene) -> int:
        """The corner whose column holds a pair's force in a trajectory's (4, 2) forces:
        the corner itself, or for an edge the edge's corner nearer the touching point."""
        body = pair[0]
        if body < 4:
            return body
        a, b = scene.frame(q, pair)[:2]
        edge = body - 4
        if edge in (0, 2):
            return (0 if edge == 0 else 2) + (0 if b < 0 else 1)
        mid = 0.5 * (scene.a0 + scene.a1)
        return (0 if a < mid else 2) + (1 if edge == 1 else 0)


def _vertex_normal(wall, i: int, pair: tuple) -> tuple[float, float]:
    """The normal of a corner-vertex pair: its stored angle, or the vertex's pseudo-normal."""
    if len(pair) > 4:
        return math.cos(pair[4]), math.sin(pair[4])
    return wall.pseudo_l[i]


def _into_cone(u: np.ndarray, n0: np.ndarray, n1: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """The unit vector u if it lies in the cone between unit vectors n0 and n1 (the side
    of ``mid``), else the nearer of n0 and n1."""
    if np.dot(u, mid) >= min(np.dot(n0, mid), np.dot(n1, mid)) and (
            (n0[0] * u[1] - n0[1] * u[0]) * (n0[0] * mid[1] - n0[1] * mid[0]) >= 0.0
            and (n1[0] * u[1] - n1[1] * u[0]) * (n1[0] * mid[1] - n1[1] * mid[0]) >= 0.0):
        return u
    return n0 if np.dot(u, n0) >= np.dot(u, n1) else n1


def _edge_normal_rate(edge: int, s: float, c: float) -> tuple[float, float]:
    """d n_w / d theta of a body edge's outward normal n_w (bottom -e, right +n, top +e,
    left -n, with e = (sin, cos), n = (cos, -sin): e' = n and n' = -e)."""
    if edge == 0:
        return -c, s
    if edge == 2:
        return c, -s
    if edge == 1:
        return -s, -c
    return s, c
