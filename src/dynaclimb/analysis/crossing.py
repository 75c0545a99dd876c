"""How far the pendulum passes through the walls and pegs: the paper's assumption as a number.

The paper lets the pendulum swing through the walls (it is out of the plane), and so does
the model unless ``environment.pendulum_collides`` is true.  :func:`pendulum_crossing`
measures, from a run's samples, how much that assumption is used:

=====================  ====  =========================================================
field                  unit  meaning
=====================  ====  =========================================================
environment            --    the environment's name ("parallel planes": x = +/- d/2)
bob_radius             m     the bob's disc radius (``environment.bob_radius``; 0: a point)
duration               s     time spanned by the samples (the last sample's minus the first's)
sample_dt              s     the sample spacing (``tolerances.sample_dt``): the resolution
samples                --    number of samples read
bob_wall_depth         m     largest depth of the bob's disc beyond a wall (0: never beyond)
bob_wall_clearance     m     smallest distance of the disc to a wall (negative: beyond;
                             at most l_p: a clearance farther than l_p counts as l_p)
bob_peg_depth          m     largest depth of the bob's disc into a peg
rod_wall_depth         m     largest depth of the rod's deepest point beyond a wall
rod_peg_depth          m     largest depth of the rod into a peg
bob_time_beyond        s     total time the bob's disc is beyond a wall (by more than
                             ``tolerances.penetration``, as the times and crossings below)
rod_time_beyond        s     total time some point of the rod is beyond a wall
bob_fraction           1     bob_time_beyond / duration
rod_fraction           1     rod_time_beyond / duration
bob_crossings          --    separate crossings of the bob (runs of samples beyond a wall)
rod_crossings          --    separate crossings of the rod
=====================  ====  =========================================================

The bob is the point H + l_p (sin psi, cos psi), psi = theta + phi, or the disc of
``bob_radius`` about it; the rod is the segment from the hinge H to the bob.  A depth is
the signed distance to the wall (:meth:`dynaclimb.model.geometry.Wall.distance`, positive
in free space) below zero, minus the bob's radius for the bob; into a peg, the peg's radius
(plus the bob's) minus the distance from its centre.  The rod's depth is that of its
deepest point: the rod is beyond a wall when an end is, or when it cuts the wall's segments
(each is looked for, so no crossing is missed); its depth is looked for at its ends, the
middle of each stretch between two cuts and the feet of the cut segments' convex vertices:
exact for a straight wall (the deepest point is an end) and for a vertex poking through
the rod symmetrically, a lower bound otherwise.

Resolved to the sample spacing ``tolerances.sample_dt``: the times integrate over the
intervals between samples, each interval counted for the part of it where the depth,
interpolated linearly between its two samples, exceeds ``tolerances.penetration`` (the
depth a contact's numerical drift stays within: a colliding pendulum that rests on a wall
crosses nothing); a crossing that begins and
ends between two samples is not seen.  The depths are the samples' largest.

Cost: O(samples log(segments)) -- a few bisections per wall per sample, the distances
capped at l_p (straight walls, the planes among them, are handled as whole arrays), plus
the segments within the rod's range of heights.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["PendulumCrossing", "pendulum_crossing", "PLANES"]

PLANES = "parallel planes"
"""The environment's name reported for a run without one: the planes x = -d/2, +d/2."""


@dataclass(frozen=True)
class PendulumCrossing:
    """How far and how long the pendulum is beyond the walls and pegs (SI units; the
    module docstring defines each field)."""

    environment: str
    bob_radius: float
    duration: float
    sample_dt: float
    samples: int
    bob_wall_depth: float
    bob_wall_clearance: float
    bob_peg_depth: float
    rod_wall_depth: float
    rod_peg_depth: float
    bob_time_beyond: float
    rod_time_beyond: float
    bob_fraction: float
    rod_fraction: float
    bob_crossings: int
    rod_crossings: int

    @property
    def crosses(self) -> bool:
        """True when the bob or the rod was ever beyond a wall or inside a peg."""
        return max(self.bob_wall_depth, self.rod_wall_depth, self.bob_peg_depth,
                   self.rod_peg_depth) > 0.0

    def to_dict(self) -> dict:
        """Plain dict of the fields (JSON-ready: floats, ints and a string)."""
        return asdict(self)


def pendulum_crossing(traj) -> PendulumCrossing:
    """The pendulum's crossing of the walls and pegs over a run's samples.

    ``traj`` is a :class:`~dynaclimb.trajectory.Trajectory`, or anything with its sample
    times ``t`` (n,), coordinates ``q`` (n, 4) and ``params``.  Raises ValueError when it
    holds no samples (a run with ``record=False``).
    """
    from dynaclimb.model.scene import scene_of

    t = np.asarray(traj.t, dtype=float)
    q = np.asarray(traj.q, dtype=float).reshape(-1, 4)
    if len(t) == 0:
        raise ValueError("the trajectory has no samples (record=False): the pendulum's "
                         "crossing is measured on samples; simulate with record=True")
    p = traj.params
    env = p.environment
    r_b = float(env.bob_radius) if env is not None else 0.0
    scene = scene_of(p)
    l_p = p.robot.l_p
    psi = q[:, 2] + q[:, 3]
    hx, hy = q[:, 0], q[:, 1]
    bx, by = hx + l_p * np.sin(psi), hy + l_p * np.cos(psi)

    bob_sd = np.full(len(t), math.inf)   # the disc's smallest signed distance to a wall
    rod_sd = np.full(len(t), math.inf)   # the rod's deepest point's signed distance
    cap = l_p + r_b  # a clearance farther than this is counted as l_p
    for wall in scene.walls:
        b, r = _wall_distances(wall, hx, hy, bx, by, cap)
        bob_sd = np.minimum(bob_sd, b - r_b)
        rod_sd = np.minimum(rod_sd, r)
    bob_peg, rod_peg = _peg_depths(scene.pegs, hx, hy, bx, by, l_p, r_b)

    duration = float(t[-1] - t[0])
    # a contact's drift (a colliding pendulum resting on a wall) is no crossing
    tol = float(p.tolerances.penetration)
    bob_time, bob_runs = _time_beyond(t, -bob_sd - tol)
    rod_time, rod_runs = _time_beyond(t, -rod_sd - tol)
    frac = (lambda x: x / duration) if duration > 0 else (lambda x: math.nan)
    return PendulumCrossing(
        environment=env.name if env is not None else PLANES, bob_radius=r_b, duration=duration,
        sample_dt=float(p.tolerances.sample_dt), samples=int(len(t)),
        bob_wall_depth=max(0.0, -float(bob_sd.min())), bob_wall_clearance=float(bob_sd.min()),
        bob_peg_depth=bob_peg, rod_wall_depth=max(0.0, -float(rod_sd.min())),
        rod_peg_depth=rod_peg, bob_time_beyond=bob_time, rod_time_beyond=rod_time,
        bob_fraction=frac(bob_time), rod_fraction=frac(rod_time), bob_crossings=bob_runs,
        rod_crossings=rod_runs)


def _wall_distances(wall, hx, hy, bx, by, cap: float) -> tuple[np.ndarray, np.ndarray]:
    """(signed distance of the bob's centre, of the rod's deepest point) to one wall (m),
    distances farther than ``cap`` on the free side counted as ``cap``."""
    if len(wall.Ll) == 1:
        # a straight wall: a plane; along the rod the distance is linear, its ends are extreme
        (vx, vy), (nx, ny) = wall.Vl[0], wall.Nl[0]
        sd_b = nx * (bx - vx) + ny * (by - vy)
        sd_h = nx * (hx - vx) + ny * (hy - vy)
        return np.minimum(sd_b, cap), np.minimum(np.minimum(sd_b, sd_h), cap)
    n = len(hx)
    sd_b, sd_r = np.empty(n), np.empty(n)

    def dist(px: float, py: float) -> float:
        v = wall.distance(px, py, cap)[0]
        return v if v > -cap else wall.distance(px, py)[0]  # deep beyond: the true depth

    for i, (x0, y0, x1, y1) in enumerate(zip(hx.tolist(), hy.tolist(), bx.tolist(), by.tolist())):
        b = dist(x1, y1)
        best = min(b, dist(x0, y0))
        dx, dy = x1 - x0, y1 - y0
        cuts = _cuts(wall, x0, y0, dx, dy)
        if cuts:
            # between two cuts the rod is on one side of the wall: the middle of each stretch,
            # and the feet of the convex vertices of the segments it cuts, are the candidates
            # for its deepest point (exact for a vertex poking through it symmetrically)
            params = [0.0, *sorted(c for c, _ in cuts), 1.0]
            cand = [0.5 * (u + w) for u, w in zip(params, params[1:])]
            ll = dx * dx + dy * dy
            for _, j in cuts:
                for k in (j, j + 1):
                    if wall.convex[k]:
                        vx, vy = wall.Vl[k]
                        cand.append(((vx - x0) * dx + (vy - y0) * dy) / ll)
            for u in cand:
                if 0.0 < u < 1.0:
                    best = min(best, dist(x0 + u * dx, y0 + u * dy))
        sd_b[i], sd_r[i] = b, best
    return sd_b, sd_r


def _cuts(wall, x0: float, y0: float, dx: float, dy: float) -> list[tuple[float, int]]:
    """(parameter along the rod in [0, 1], segment index) where the rod from (x0, y0) along
    (dx, dy) cuts the wall's segments (the end segments extended without end): only the
    segments whose heights meet the rod's are looked at (bisection on vertex heights)."""
    ys, V, T, Ln = wall.ys, wall.Vl, wall.Tl, wall.Ll
    last = len(Ln) - 1
    y_lo, y_hi = min(y0, y0 + dy), max(y0, y0 + dy)
    j0 = min(max(bisect.bisect_left(ys, y_lo) - 1, 0), last)
    j1 = min(max(bisect.bisect_right(ys, y_hi) - 1, 0), last)
    out = []
    for j in range(j0, j1 + 1):
        (vx, vy), (tx, ty) = V[j], T[j]
        den = dx * ty - dy * tx
        if den == 0.0:
            continue  # parallel: touching along a line is no crossing
        ex, ey = vx - x0, vy - y0
        s = (ex * ty - ey * tx) / den      # along the rod
        u = (ex * dy - ey * dx) / den      # along the segment, from its first vertex
        if 0.0 <= s <= 1.0 and (j == 0 or u >= 0.0) and (j == last or u <= Ln[j]):
            out.append((s, j))
    return out


def _peg_depths(pegs, hx, hy, bx, by, l_p: float, r_b: float) -> tuple[float, float]:
    """(largest depth of the bob's disc into a peg, of the rod into a peg) (m, >= 0)."""
    if not pegs.ys:
        return 0.0, 0.0
    C, R = pegs.C.tolist(), pegs.r.tolist()
    bob, rod = 0.0, 0.0
    half = 0.5 * l_p
    for x0, y0, x1, y1 in zip(hx.tolist(), hy.tolist(), bx.tolist(), by.tolist()):
        for j in pegs.near(0.5 * (x0 + x1), 0.5 * (y0 + y1), half + r_b).tolist():
            (cx, cy), r = C[j], R[j]
            bob = max(bob, r + r_b - math.hypot(cx - x1, cy - y1))
            rod = max(rod, r - _point_segment(cx, cy, x0, y0, x1, y1))
    return bob, rod


def _point_segment(px, py, x0, y0, x1, y1) -> float:
    """Distance (m) from the point to the segment (x0, y0)-(x1, y1)."""
    dx, dy = x1 - x0, y1 - y0
    ll = dx * dx + dy * dy
    s = 0.0 if ll == 0.0 else min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / ll))
    return math.hypot(px - x0 - s * dx, py - y0 - s * dy)


def _time_beyond(t: np.ndarray, depth: np.ndarray) -> tuple[float, int]:
    """(time with depth > 0 (s), runs of samples with depth > 0): each interval between two
    samples counts for the part where the depth, linear between them, is positive."""
    inside = depth > 0.0
    runs = int(np.count_nonzero(inside[1:] & ~inside[:-1]) + (1 if inside[0] else 0))
    if len(t) < 2 or not inside.any():
        return 0.0, runs
    dt = np.diff(t)
    a, b = depth[:-1], depth[1:]
    ia, ib = inside[:-1], inside[1:]
    both = ia & ib
    total = float(np.sum(dt[both]))
    mixed = ia != ib
    if mixed.any():
        pos = np.where(ia, a, b)[mixed]
        neg = np.where(ia, b, a)[mixed]
        total += float(np.sum(dt[mixed] * pos / (pos - neg)))
    return total, runs
