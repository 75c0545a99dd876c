"""The ``[environment]`` section: two polyline walls and a set of round pegs.

=================  ======  =====================================================
name               unit    meaning
=================  ======  =====================================================
left_wall          m       (x, y) vertices of the left wall, bottom to top
right_wall         m       (x, y) vertices of the right wall, bottom to top
pegs               m       (x, y, r) discs: centre and radius
pendulum_collides  --      the bob and rod collide with walls and pegs (default:
                           they pass through, as in the paper)
bob_radius         m       radius of the bob's disc when it collides
name               --      the environment's name, reported with every result
=================  ======  =====================================================

Each wall's first and last segments extend without end, so two vertices make an
infinite straight wall.  The free space lies between the walls: to the right of the
left wall and to the left of the right wall.  Vertex heights never decrease from one
vertex to the next (a horizontal segment is a step's ledge), and the first and last
segments rise, so every height meets each wall once.  Without an environment the
walls are the planes x = -d/2 and x = +d/2 of ``[channel]``.

In a parameter file the table may also give ``generator = {kind = "...", ...}``, which
:mod:`dynaclimb.environment.expand` turns into the walls when the file is read; keys not
given keep their values (over no environment: the planes of ``[channel]``).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dynaclimb.errors import ParameterError, real_number

__all__ = ["Environment", "MAX_VERTICES", "MAX_PEGS"]

MAX_VERTICES = 100_000
"""Most vertices of one wall: a course of 100,000 segments is far beyond any climb, and
the cap keeps a mistyped generator from filling the memory."""

MAX_PEGS = 100_000
"""Most pegs of one environment (same reason as :data:`MAX_VERTICES`)."""


def _error(message: str) -> Exception:
    return ParameterError(message)


def _number(value: Any, where: str) -> float:
    try:
        v = real_number(value)
    except OverflowError:  # an integer beyond any float
        v = None
    if v is None or not math.isfinite(v):
        raise _error(f"{where} = {value!r} is not a finite number; allowed: a finite number in metres")
    return v


def _fast_points(raw: Any, width: int) -> tuple[tuple[tuple[float, ...], ...], np.ndarray] | None:
    """:func:`_points` of a well-formed ``raw`` (a float array of ``width`` columns, or a
    list of ``width``-lists of finite Python numbers) without a call per value; None for
    anything else, which :func:`_points` then checks value by value for its message."""
    if isinstance(raw, np.ndarray):
        if raw.dtype.kind not in "fiu" or raw.ndim != 2 or raw.shape[1] != width:
            return None
        arr = raw.astype(float)
    else:
        if not all(type(item) in (tuple, list) and len(item) == width for item in raw):
            return None
        if not all(type(v) is float or type(v) is int for item in raw for v in item):
            return None
        try:
            arr = np.array(raw, dtype=float).reshape(len(raw), width)
        except (OverflowError, ValueError):
            return None
    if not np.isfinite(arr).all():
        return None
    return tuple(map(tuple, arr.tolist())), arr


def _points(raw: Any, where: str, width: int,
            cap: int) -> tuple[tuple[tuple[float, ...], ...], np.ndarray]:
    """``raw`` as a tuple of ``width``-tuples of finite floats, and as an array of
    ``width`` columns, or a one-line error."""
    shape = "[x, y]" if width == 2 else "[x, y, r]"
    if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__"):
        raise _error(f"{where} = {raw!r} is not a list; allowed: a list of {shape} (m)")
    if len(raw) > cap:
        raise _error(f"{where} has {len(raw)} entries; allowed: at most {cap:,}")
    fast = _fast_points(raw, width)
    if fast is not None:
        return fast
    out = []
    for i, item in enumerate(raw):
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != width:
            raise _error(f"{where}[{i}] = {item!r} is not {shape}; allowed: a list of {shape} (m)")
        out.append(tuple(_number(v, f"{where}[{i}][{j}]") for j, v in enumerate(item)))
    return tuple(out), np.array(out, dtype=float).reshape(len(out), width)


def _check_wall(wall: tuple[tuple[float, float], ...], pts: np.ndarray, where: str) -> None:
    """Heights that never decrease, distinct consecutive vertices, rising ends (``pts``:
    ``wall`` as an array)."""
    if len(wall) < 2:
        raise _error(f"{where} has {len(wall)} vertices; allowed: at least 2 [x, y] vertices, "
                     "bottom to top")
    dx, dy = np.diff(pts[:, 0]), np.diff(pts[:, 1])
    wrong = np.flatnonzero((dy < 0) | ((dx == 0) & (dy == 0)))  # the first fault is named
    if len(wrong):
        i = int(wrong[0])
        (_, y0), (x1, y1) = wall[i], wall[i + 1]
        if y1 < y0:
            raise _error(f"{where}[{i + 1}] = [{x1:g}, {y1:g}] is below the vertex before it "
                         f"(y = {y0:g} m); allowed: vertex heights that never decrease, bottom "
                         "to top")
        raise _error(f"{where}[{i + 1}] repeats the vertex before it ([{x1:g}, {y1:g}]); "
                     "allowed: distinct consecutive vertices")
    back = np.flatnonzero((dy[:-1] == 0) & (dy[1:] == 0) & (dx[:-1] * dx[1:] < 0))
    if len(back):  # two level segments in a row that run opposite ways
        i = int(back[0]) + 1
        x1, y1 = wall[i]
        raise _error(f"{where}[{i}] = [{x1:g}, {y1:g}]: the ledge doubles back on itself "
                     "(a solid of zero thickness); allowed: a ledge that runs one way")
    for i in (0, len(wall) - 2):
        if wall[i + 1][1] <= wall[i][1]:
            raise _error(f"{where}: its {'first' if i == 0 else 'last'} segment is horizontal; "
                         "allowed: first and last segments that rise (they extend without end)")


def _x_at(wall: tuple[tuple[float, float], ...], y: float, leftmost: bool,
          ys: list[float] | None = None) -> float:
    """The wall's x at height y (its extremal x there on a horizontal ledge).

    ``ys``: the wall's vertex heights, when the caller has them (a bisection finds the
    vertices at y and the segment across it: O(log n), plus the vertices of a ledge)."""
    if y <= wall[0][1]:
        (x0, y0), (x1, y1) = wall[0], wall[1]
    elif y >= wall[-1][1]:
        (x0, y0), (x1, y1) = wall[-2], wall[-1]
    else:
        ys = [yy for _, yy in wall] if ys is None else ys
        lo = bisect.bisect_left(ys, y)
        hi = bisect.bisect_right(ys, y, lo)
        if hi > lo:  # vertices at y: a ledge, or a corner of the wall
            xs = [wall[k][0] for k in range(lo, hi)]
            return min(xs) if leftmost else max(xs)
        (x0, y0), (x1, y1) = wall[lo - 1], wall[lo]  # ys[lo - 1] < y < ys[lo]
    return x0 + (x1 - x0) * (y - y0) / (y1 - y0)


def _xs_at(pts: np.ndarray, heights: np.ndarray, leftmost: bool) -> np.ndarray:
    """:func:`_x_at` of the wall ``pts`` (its vertices as an array) at every one of the
    sorted distinct ``heights`` at once: O(n log n) for n vertices and heights, with the
    same arithmetic as :func:`_x_at`."""
    xs, ys = pts[:, 0], pts[:, 1]
    n = len(ys)
    lo = np.searchsorted(ys, heights, side="left")
    hi = np.searchsorted(ys, heights, side="right")
    # the segment each height lies on: the first below the first vertex, the last above the
    # last one, else the one that ends at the first vertex at or above the height
    end = np.clip(lo, 1, n - 1)
    end[heights >= ys[-1]] = n - 1
    x0, y0, x1, y1 = xs[end - 1], ys[end - 1], xs[end], ys[end]
    with np.errstate(invalid="ignore", divide="ignore"):  # a ledge's segment is never used
        out = x0 + (x1 - x0) * (heights - y0) / (y1 - y0)
    at = (hi > lo) & (heights > ys[0]) & (heights < ys[-1])
    if at.any():  # heights with vertices on them: the extremal x of those vertices
        firsts = np.flatnonzero(np.r_[True, ys[1:] != ys[:-1]])  # each run of equal heights
        reduce = np.minimum.reduceat if leftmost else np.maximum.reduceat
        run_x = reduce(xs, firsts)
        run = np.searchsorted(ys[firsts], heights[at])
        out[at] = run_x[run]
    return out


@dataclass(frozen=True, slots=True)
class Environment:
    """Walls and pegs of a channel (see the module docstring for each field's meaning)."""

    left_wall: tuple[tuple[float, float], ...] = ((-0.04, 0.0), (-0.04, 1.0))
    right_wall: tuple[tuple[float, float], ...] = ((0.04, 0.0), (0.04, 1.0))
    pegs: tuple[tuple[float, float, float], ...] = ()
    pendulum_collides: bool = False
    bob_radius: float = 0.0
    name: str = "custom"

    def __post_init__(self) -> None:
        arrays = []
        for side in ("left_wall", "right_wall"):
            wall, pts = _points(getattr(self, side), f"environment.{side}", 2, MAX_VERTICES)
            _check_wall(wall, pts, f"environment.{side}")
            object.__setattr__(self, side, wall)
            arrays.append(pts)
        pegs, _ = _points(self.pegs, "environment.pegs", 3, MAX_PEGS)
        for i, (_, _, r) in enumerate(pegs):
            if not r > 0:
                raise _error(f"environment.pegs[{i}] has radius {r:g}; allowed: r > 0 m")
        object.__setattr__(self, "pegs", pegs)
        if not isinstance(self.pendulum_collides, bool):
            raise _error(f"environment.pendulum_collides = {self.pendulum_collides!r} is not a "
                         "boolean; allowed: true or false")
        r = _number(self.bob_radius, "environment.bob_radius")
        if r < 0:
            raise _error(f"environment.bob_radius = {r:g} is out of range; allowed: >= 0 m")
        object.__setattr__(self, "bob_radius", r)
        if not isinstance(self.name, str):
            raise _error(f"environment.name = {self.name!r} is not a string; allowed: any text")
        self._check_free_space(*arrays)

    def _check_free_space(self, left: np.ndarray, right: np.ndarray) -> None:
        """The left wall must lie left of the right wall at every height (checked at every
        vertex height of either wall, in O(n log n); ``left``, ``right``: the walls as
        arrays)."""
        heights = np.unique(np.concatenate([left[:, 1], right[:, 1]]))
        xl = _xs_at(left, heights, leftmost=False)
        xr = _xs_at(right, heights, leftmost=True)
        bad = np.flatnonzero(~(xl < xr))
        if len(bad):
            k = bad[0]
            y, left, right = float(heights[k]), float(xl[k]), float(xr[k])
            raise _error(f"environment: at y = {y:g} m the left wall (x = {left:g} m) is not "
                         f"left of the right wall (x = {right:g} m); allowed: walls with free "
                         "space between them at every height")

    def width_at(self, y: float) -> float:
        """Horizontal free width between the walls at height y (m): the narrowest at a ledge."""
        return (_x_at(self.right_wall, y, leftmost=True)
                - _x_at(self.left_wall, y, leftmost=False))

    def max_width(self) -> float:
        """Widest horizontal free width (m) at the vertex heights of either wall (beyond the
        last vertices the walls run on straight; this looks at the drawn part)."""
        left, right = np.asarray(self.left_wall, dtype=float), np.asarray(self.right_wall, dtype=float)
        heights = np.unique(np.concatenate([left[:, 1], right[:, 1]]))
        widths = _xs_at(right, heights, leftmost=True) - _xs_at(left, heights, leftmost=False)
        return float(widths.max())

    @classmethod
    def parallel(cls, d: float, name: str = "parallel") -> Environment:
        """The planes x = -d/2 and x = +d/2 written as two-vertex polylines."""
        h = 0.5 * d
        return cls(left_wall=((-h, 0.0), (-h, 1.0)), right_wall=((h, 0.0), (h, 1.0)), name=name)

    def to_dict(self) -> dict[str, Any]:
        """TOML-ready table of this environment: every field (``pegs`` too when there are
        none, so that reading it over another environment gives this one)."""
        return {"name": self.name,
                "left_wall": [list(v) for v in self.left_wall],
                "right_wall": [list(v) for v in self.right_wall],
                "pegs": [list(p) for p in self.pegs],
                "pendulum_collides": self.pendulum_collides,
                "bob_radius": self.bob_radius}
