"""The environment ahead of the robot as a fixed-size vector: walls and pegs, in gravity's frame.

Frame.  Gravity points along (sin delta, -cos delta), delta = ``gravity.direction``
(DESIGN.md section 4), so *up* is u = (-sin delta, cos delta) and *lateral* is
l = (cos delta, sin delta), u turned a quarter turn clockwise (at delta = 0, u = +y and
l = +x).  A point P is seen at lateral l . (P - H) and up u . (P - H) from the hinge
H = (x, y) of the pose q = (x, y, theta, phi).  The scan depends on the hinge's position
only (not on theta or phi), and it is unchanged when the whole world (walls, pegs and the
hinge) and gravity turn together by one angle about any point.

Walls.  At each scan height h (m, along u) the lateral line through H + h u meets each
wall; the scan holds the lateral offset (m) of the meeting point and the wall's slope
there, d lateral / d up (0 along u, > 0 for a wall that leans toward +l as it rises).

- The walls are polylines in world coordinates whose heights y never decrease, but under
  tilted gravity their *up* coordinate can go back near a ledge, and the line can meet a
  wall up to three times there.  The scan takes the meeting point nearest the hinge
  (least |lateral|): the one a look sideways from the hinge's up-line sees first.  At
  equal distance (the line through a vertex) the segment lower along the wall counts,
  but a segment lying on the line (a ledge at delta = 0, at exactly its height) counts
  over its neighbours: its point nearest the hinge, with its own slope.
- A line that never meets a wall reads left -reach, right +reach, slope 0.  It takes an
  end segment (which runs on without end) that does not rise in gravity's frame, u . t
  <= 0, a right angle or more from up: while both ends rise every line meets the wall.
  Offsets beyond +/- reach are clipped to +/- reach.
- The slope of a segment with tangent t is (l . t) / (u . t), clipped to +/- SLOPE_MAX so
  that a ledge (u . t = 0) stays finite: +/- SLOPE_MAX, signed by the way the ledge runs
  (bottom to top along the wall) along l.

Pegs.  A peg is *seen* when its centre is within ``reach`` of the hinge and no more than
``behind`` below it (up >= -behind; by default one body length, so the pegs beside the
body count).  The scan lists the first ``n_pegs`` seen pegs counted upward from
up = -behind, in that order (sorted by up; equal ups in the environment's order), each as
(lateral, up, r), r clipped to reach.  Fewer seen pegs are padded with the sentinel
(lateral, up, r) = (0, reach, 0): the edge of sight straight ahead, radius 0 (lateral 0
keeps the mirror law exact; r = 0 tells it from any peg).

Layout of :meth:`Sensor.scan` (H = len(heights), i < H, j < n_pegs; all in m but the
slopes):

=============  ======================================  ================  =========
index          value                                   low               high
=============  ======================================  ================  =========
4 i            left wall's lateral offset, heights[i]  -reach            reach
4 i + 1        right wall's lateral offset             -reach            reach
4 i + 2        left wall's slope (d lateral / d up)    -SLOPE_MAX        SLOPE_MAX
4 i + 3        right wall's slope                      -SLOPE_MAX        SLOPE_MAX
4 H + 3 j      peg j's lateral offset                  -reach            reach
4 H + 3 j + 1  peg j's up offset                       -min(behind,      reach
                                                       reach)
4 H + 3 j + 2  peg j's radius                          0                 reach
=============  ======================================  ================  =========

Cost.  Per height and wall: two bisections on running extremes of the vertices' up
coordinates (O(log n) in the wall's n segments) and a walk over the segments between the
first and the last meeting point (one, or the few of a ledge under tilted gravity).
Pegs: a bisection on their up coordinates (O(log m)) and a walk over the pegs passed on
the way up (those out of reach sideways).  All arrays are built once, in the
:class:`Sensor`.
"""

from __future__ import annotations

import bisect
import math
from typing import Any

import numpy as np

from dynaclimb.environment.courses import PAPER_SIM_D, PAPER_SIM_L
from dynaclimb.environment.spec import Environment
from dynaclimb.errors import ParameterError, real_number
from dynaclimb.model import geometry as geo
from dynaclimb.params import ClimberParams

__all__ = ["Sensor", "HEIGHTS", "SLOPE_MAX", "MAX_HEIGHTS", "MAX_PEGS_SEEN", "HINGE_RANGE"]

HEIGHTS = (0.0, 0.02, 0.04, 0.06, 0.08, 0.12, 0.16, 0.24)
"""Default scan heights (m above the hinge, along up): every 20 mm (half the paper-sim
body's width) up to 80 mm, a little past the body's length (65 mm), where the body meets
the walls, then coarser up to 0.24 m, nearly four body lengths ahead."""

SLOPE_MAX = 10.0
"""Bound of a wall's slope d lateral / d up (--): a segment within atan(1/10) = 5.7 deg
of level in gravity's frame, a ledge among them, reads +/- SLOPE_MAX."""

MAX_HEIGHTS = 64
"""Most scan heights: a bound on the vector's size that no sensible scan comes near."""

MAX_PEGS_SEEN = 32
"""Most pegs one scan lists (``n_pegs``)."""

HINGE_RANGE = 1e9
"""Farthest a scanned hinge may be from the origin, in each of up and lateral (m): any
climb lies far within it, and beyond it the arithmetic could overflow."""

_FIELDS = ("left", "right", "left_slope", "right_slope")
_PEG_FIELDS = ("lateral", "up", "r")


def _error(message: str) -> ParameterError:
    return ParameterError(message)


def _number(value: Any, name: str, allowed: str) -> float:
    """``value`` as a finite float, or a one-line error naming ``name`` with ``allowed``."""
    v = real_number(value)
    if v is None:
        shown = repr(value) if len(repr(value)) <= 40 else f"{repr(value)[:37]}..."
        raise _error(f"{name} = {shown} is not a number; allowed: {allowed}")
    if not math.isfinite(v):
        raise _error(f"{name} = {v} is not finite; allowed: {allowed}")
    return v


def _heights(raw: Any) -> tuple[float, ...]:
    """The scan heights, checked: 1..MAX_HEIGHTS finite numbers >= 0 m that increase."""
    allowed = f"1 to {MAX_HEIGHTS} finite numbers >= 0 m that increase"
    if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__") or not hasattr(raw, "__iter__"):
        raise _error(f"sensor.heights = {raw!r} is not a list; allowed: {allowed}")
    if not 1 <= len(raw) <= MAX_HEIGHTS:
        raise _error(f"sensor.heights has {len(raw)} entries; allowed: {allowed}")
    out: list[float] = []
    for i, value in enumerate(raw):
        h = _number(value, f"sensor.heights[{i}]", allowed)
        if h < 0.0:
            raise _error(f"sensor.heights[{i}] = {h:g} is below the hinge; allowed: {allowed}")
        if out and not h > out[-1]:
            raise _error(f"sensor.heights[{i}] = {h:g} is not above sensor.heights[{i - 1}] = "
                         f"{out[-1]:g}; allowed: {allowed} (sort them, drop repeats)")
        out.append(h)
    return tuple(out)


def _count(value: Any) -> int:
    allowed = f"a whole number >= 0 and <= {MAX_PEGS_SEEN}"
    v = _number(value, "sensor.n_pegs", allowed)
    if v != math.floor(v):
        raise _error(f"sensor.n_pegs = {v:g} is not a whole number; allowed: {allowed} (it is a count)")
    if not 0 <= v <= MAX_PEGS_SEEN:
        raise _error(f"sensor.n_pegs = {v:g} is out of range; allowed: {allowed}")
    return int(v)


def _positive(value: Any, name: str, open_: bool) -> float:
    allowed = f"a finite number {'>' if open_ else '>='} 0 m"
    v = _number(value, name, allowed)
    if v < 0.0 or (open_ and v == 0.0):
        raise _error(f"{name} = {v:g} is out of range; allowed: {allowed}")
    return v


class _Line:
    """One wall as the scan reads it, in gravity's frame (Python lists: one float at a time
    they index ~10x faster than numpy arrays).

    ``s``, ``lat``: each vertex's up and lateral coordinate (m, from the origin); ``rise``,
    ``fall``: the running maximum of ``s`` from the bottom and its running minimum from the
    top (both never decrease, so a bisection finds the first and last vertex at or past a
    level); ``slope``: each segment's clipped slope (--); ``u0``, ``k0`` and ``u1``, ``k1``:
    the first and last segments' up per unit length (--) and unclipped slope, for their
    parts beyond the end vertices."""

    __slots__ = ("s", "lat", "rise", "fall", "slope", "u0", "k0", "u1", "k1", "last", "ends_rise", "far")

    def __init__(self, wall: geo.Wall, sin: float, cos: float, far: float) -> None:
        X, Y = wall.V[:, 0], wall.V[:, 1]
        s = cos * Y - sin * X  # the same expression as the hinge's, for exact agreement
        lat = cos * X + sin * Y
        ut = cos * wall.T[:, 1] - sin * wall.T[:, 0]
        lt = cos * wall.T[:, 0] + sin * wall.T[:, 1]
        with np.errstate(all="ignore"):  # a level segment's inf is replaced, a huge one clipped
            ratio = lt / ut
        ratio = np.where(ut == 0.0, np.copysign(SLOPE_MAX, lt), ratio)
        self.s, self.lat = s.tolist(), lat.tolist()
        self.rise = np.maximum.accumulate(s).tolist()
        self.fall = np.minimum.accumulate(s[::-1])[::-1].tolist()
        self.slope = np.clip(ratio, -SLOPE_MAX, SLOPE_MAX).tolist()
        self.u0, self.u1 = float(ut[0]), float(ut[-1])
        self.k0 = float(lt[0] / ut[0]) if ut[0] != 0.0 else 0.0
        self.k1 = float(lt[-1] / ut[-1]) if ut[-1] != 0.0 else 0.0
        self.last = len(s) - 2
        self.ends_rise = bool(ut[0] > 0.0 and ut[-1] > 0.0)
        """Both end segments rise in gravity's frame: run on without end, they meet every
        level below the lowest vertex and above the highest once."""
        self.far = far
        """The offset read when the line never meets the wall (m): -reach left, +reach right."""

    def meet(self, uh: float, lh: float, heights: tuple[float, ...], reach: float,
             vals: list[float], col: int) -> None:
        """Write into ``vals[4 i + col]`` and ``vals[4 i + 2 + col]`` the lateral offset from
        the hinge (m) and the slope (--) where the lateral line at up coordinate uh +
        heights[i] (m) meets the wall, nearest the hinge of lateral coordinate ``lh`` (m)."""
        # locals, once per scan: attribute loads per height would cost a third of the scan
        s, lat, rise, fall, slopes = self.s, self.lat, self.rise, self.fall, self.slope
        n, plain = self.last + 2, self.ends_rise
        bisect_left, bisect_right = bisect.bisect_left, bisect.bisect_right
        at = col
        for h in heights:
            c = uh + h
            # j0: the first vertex at or above c, j1: the last one at or below it (every
            # vertex before j0 is below c, every one after j1 above it)
            j0, j1 = bisect_left(rise, c), bisect_right(fall, c) - 1
            if plain and j1 < 0:  # every vertex above c: the first segment, run on below
                x, slope = lat[0] + (c - s[0]) * self.k0 - lh, slopes[0]
            elif plain and j0 == n:  # every vertex below c: the last segment, run on above
                x, slope = lat[-1] + (c - s[-1]) * self.k1 - lh, slopes[-1]
            elif plain and j1 == j0 - 1 >= 0:  # s[j1] < c < s[j0]: only segment j1 meets c
                a = s[j1]
                x = lat[j1] + (c - a) / (s[j0] - a) * (lat[j0] - lat[j1]) - lh
                slope = slopes[j1]
            else:  # a vertex at c, or the up coordinate going back: several candidates
                x, slope = self._nearest(c, lh, max(j0 - 1, 0), min(j1, n - 2))
            vals[at] = -reach if x < -reach else (reach if x > reach else x)
            vals[at + 2] = slope
            at += 4

    def _nearest(self, c: float, lh: float, k: int, end: int) -> tuple[float, float]:
        """(lateral offset from the hinge (m), slope (--)) of the meeting point of the
        lateral line at up coordinate c (m) with the wall nearest the hinge of lateral
        coordinate ``lh`` (m), or (far, 0) when the line never meets the wall; segments k to
        end are the finite ones that may meet it."""
        s, lat, slopes = self.s, self.lat, self.slope
        best, off, slope = math.inf, self.far, 0.0
        if self.u0 != 0.0 and (c - s[0]) / self.u0 < 0.0:  # on the first segment, run on below
            off = lat[0] + (c - s[0]) * self.k0 - lh
            best, slope = abs(off), slopes[0]
        while k <= end:
            a, b = s[k], s[k + 1]
            if a != b:
                if (a <= c <= b) or (b <= c <= a):
                    x = lat[k] + (c - a) / (b - a) * (lat[k + 1] - lat[k]) - lh
                    if abs(x) < best:
                        best, off, slope = abs(x), x, slopes[k]
            elif a == c:  # the segment lies on the line: its point nearest the hinge
                lo, hi = lat[k] - lh, lat[k + 1] - lh
                x = min(max(0.0, min(lo, hi)), max(lo, hi))
                if abs(x) <= best:  # over the segment below, which ends at the same point
                    best, off, slope = abs(x), x, slopes[k]
            k += 1
        if self.u1 != 0.0 and (c - s[-1]) / self.u1 > 0.0:  # on the last segment, run on above
            x = lat[-1] + (c - s[-1]) * self.k1 - lh
            if abs(x) < best:
                off, slope = x, slopes[-1]
        return off, slope


class Sensor:
    """The walls and pegs ahead of the robot, scanned from its hinge (module docstring).

    ``world``: a :class:`~dynaclimb.params.ClimberParams` (its environment, or the planes
    x = +/- channel.d/2 without one, its gravity.direction, and ``behind`` defaulting to
    its robot.L), or an :class:`~dynaclimb.environment.Environment`, or None for the
    planes x = +/- d/2.  ``d`` (m, default 0.08): the planes' distance, used only when
    there is no environment (as :func:`dynaclimb.model.scene.scene_of`).  ``direction``
    (rad, in [-pi, pi], default 0): gravity's direction delta.  Neither may be given with
    parameters, which hold their own.  ``heights`` (m, :data:`HEIGHTS`), ``n_pegs``
    (default 4), ``reach`` (m, default 0.3) and ``behind`` (m, default 0.065, paper-sim's
    L): see the module docstring.

    Attributes: ``environment`` (the walls' and pegs' source), ``walls`` (the left and
    right :class:`~dynaclimb.model.geometry.Wall`), ``pegs``
    (:class:`~dynaclimb.model.geometry.Pegs`), the settings above, ``size`` (the
    scan's length), ``low`` and ``high`` (read-only bounds of each entry, a Gymnasium
    Box's), ``names`` (each entry's name, e.g. ``left@0.04`` or ``peg1_up``).
    """

    def __init__(self, world: ClimberParams | Environment | None = None, *, d: float | None = None,
                 direction: float | None = None, heights: Any = HEIGHTS, n_pegs: Any = 4,
                 reach: Any = 0.3, behind: Any = None) -> None:
        env, d, direction, behind = self._world(world, d, direction, behind)
        self.environment, self.d, self.direction = env, d, direction
        self.heights = _heights(heights)
        self.n_pegs = _count(n_pegs)
        self.reach = _positive(reach, "sensor.reach", open_=True)
        self.behind = _positive(behind, "sensor.behind", open_=False)
        self.walls = (geo.wall_from_vertices(env.left_wall, 0), geo.wall_from_vertices(env.right_wall, 1))
        self.pegs = geo.pegs_from(env.pegs)
        self._sin, self._cos = math.sin(direction), math.cos(direction)
        self._lines = (_Line(self.walls[0], self._sin, self._cos, -self.reach),
                       _Line(self.walls[1], self._sin, self._cos, self.reach))
        self._peg_lists()
        self.size = 4 * len(self.heights) + 3 * self.n_pegs
        self._bounds()

    @staticmethod
    def _world(world: Any, d: Any, direction: Any, behind: Any) -> tuple[Environment, float, float, Any]:
        """(environment, d, direction, behind) of the constructor's arguments, checked."""
        if isinstance(world, ClimberParams):
            for name, value in (("d", d), ("direction", direction)):
                if value is not None:
                    source = "channel.d" if name == "d" else "gravity.direction"
                    raise _error(f"sensor.{name} = {value!r} is given with parameters; allowed: "
                                 f"sensor.{name} only with an Environment or None (the parameters' "
                                 f"{source} is used)")
            env = world.environment
            if env is None:
                env = Environment.parallel(world.channel.d)
            return env, world.channel.d, world.gravity.direction, \
                world.robot.L if behind is None else behind
        if world is not None and not isinstance(world, Environment):
            raise _error(f"sensor.world = {world!r:.40} is not parameters or an environment; "
                         "allowed: a ClimberParams, an Environment or None (the planes x = +/- d/2)")
        d = _positive(PAPER_SIM_D if d is None else d, "sensor.d", open_=True)
        delta = _number(0.0 if direction is None else direction, "sensor.direction",
                        ">= -3.14159 and <= 3.14159 rad")
        if not -math.pi <= delta <= math.pi:
            raise _error(f"sensor.direction = {delta:g} is out of range; allowed: >= -3.14159 and "
                         "<= 3.14159 rad")
        env = world if world is not None else Environment.parallel(d)
        return env, d, delta, PAPER_SIM_L if behind is None else behind

    def _peg_lists(self) -> None:
        """The pegs' up and lateral coordinates (m, from the origin) and clipped radii, in
        up order, as lists."""
        C, r = self.pegs.C, self.pegs.r
        up = self._cos * C[:, 1] - self._sin * C[:, 0]
        order = np.argsort(up, kind="stable")
        self._pu = up[order].tolist()
        self._pl = (self._cos * C[:, 0] + self._sin * C[:, 1])[order].tolist()
        self._pr = np.minimum(r[order], self.reach).tolist()

    def _bounds(self) -> None:
        reach, nh = self.reach, len(self.heights)
        wall_low = [-reach, -reach, -SLOPE_MAX, -SLOPE_MAX]
        peg_low = [-reach, -min(self.behind, reach), 0.0]
        low = np.array(wall_low * nh + peg_low * self.n_pegs)
        high = np.array([reach, reach, SLOPE_MAX, SLOPE_MAX] * nh + [reach, reach, reach] * self.n_pegs)
        low.flags.writeable = high.flags.writeable = False
        self.low, self.high = low, high
        self.names = tuple([f"{f}@{h:g}" for h in self.heights for f in _FIELDS]
                           + [f"peg{j}_{f}" for j in range(self.n_pegs) for f in _PEG_FIELDS])
        self._pad = [0.0, reach, 0.0]
        self._template = [0.0] * (4 * len(self.heights))

    def scan(self, q: Any, out: np.ndarray | None = None) -> np.ndarray:
        """The scan (module docstring's layout, :attr:`size` floats) from the hinge (q[0],
        q[1]) (m) of the pose q; written into ``out`` (a float array of that size) when
        given, else into a new array."""
        try:
            x, y = float(q[0]), float(q[1])
        except (TypeError, ValueError, IndexError, KeyError):
            raise _error(f"q = {q!r:.60} is not a pose; allowed: (x, y, theta, phi) with the "
                         f"hinge's x, y finite and within {HINGE_RANGE:g} m of the origin") from None
        sin, cos = self._sin, self._cos
        uh, lh = cos * y - sin * x, cos * x + sin * y
        if not (abs(uh) <= HINGE_RANGE and abs(lh) <= HINGE_RANGE):  # NaN fails too
            raise _error(f"q = ({x!r}, {y!r}, ...): the hinge is not a finite point within "
                         f"{HINGE_RANGE:g} m of the origin; allowed: x, y (m) finite and within "
                         f"{HINGE_RANGE:g} m of the origin")
        reach = self.reach
        vals = self._template.copy()
        left, right = self._lines
        left.meet(uh, lh, self.heights, reach, vals, 0)
        right.meet(uh, lh, self.heights, reach, vals, 1)
        n = self.n_pegs
        if n:
            pu, pl, pr = self._pu, self._pl, self._pr
            floor, r2, m = -self.behind, reach * reach, len(pu)
            i, found = bisect.bisect_left(pu, uh + floor), 0
            while i < m and found < n:
                du = pu[i] - uh
                if du > reach:
                    break
                dl = pl[i] - lh
                if du >= floor and dl * dl + du * du <= r2:
                    # a seen peg lies within reach: the clips only catch a rounding's ulp
                    vals += (min(max(dl, -reach), reach), max(du, -reach), pr[i])
                    found += 1
                i += 1
            vals += self._pad * (n - found)
        if out is None:
            return np.array(vals)
        out[:] = vals
        return out
