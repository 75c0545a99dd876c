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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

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
    v = real_number(value)
    if v is None or not math.isfinite(v):
        raise _error(f"{where} = {value!r} is not a finite number; allowed: a finite number in metres")
    return v


def _points(raw: Any, where: str, width: int, cap: int) -> tuple[tuple[float, ...], ...]:
    """``raw`` as a tuple of ``width``-tuples of finite floats, or a one-line error."""
    shape = "[x, y]" if width == 2 else "[x, y, r]"
    if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__"):
        raise _error(f"{where} = {raw!r} is not a list; allowed: a list of {shape} (m)")
    if len(raw) > cap:
        raise _error(f"{where} has {len(raw)} entries; allowed: at most {cap:,}")
    out = []
    for i, item in enumerate(raw):
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != width:
            raise _error(f"{where}[{i}] = {item!r} is not {shape}; allowed: a list of {shape} (m)")
        out.append(tuple(_number(v, f"{where}[{i}][{j}]") for j, v in enumerate(item)))
    return tuple(out)


def _check_wall(wall: tuple[tuple[float, float], ...], where: str) -> None:
    if len(wall) < 2:
        raise _error(f"{where} has {len(wall)} vertices; allowed: at least 2 [x, y] vertices, "
                     "bottom to top")
    for i in range(len(wall) - 1):
        (x0, y0), (x1, y1) = wall[i], wall[i + 1]
        if y1 < y0:
            raise _error(f"{where}[{i + 1}] = [{x1:g}, {y1:g}] is below the vertex before it "
                         f"(y = {y0:g} m); allowed: vertex heights that never decrease, bottom "
                         "to top")
        if x1 == x0 and y1 == y0:
            raise _error(f"{where}[{i + 1}] repeats the vertex before it ([{x1:g}, {y1:g}]); "
                         "allowed: distinct consecutive vertices")
    for i in (0, len(wall) - 2):
        if wall[i + 1][1] <= wall[i][1]:
            raise _error(f"{where}: its {'first' if i == 0 else 'last'} segment is horizontal; "
                         "allowed: first and last segments that rise (they extend without end)")


def _x_at(wall: tuple[tuple[float, float], ...], y: float, leftmost: bool) -> float:
    """The wall's x at height y (its extremal x there on a horizontal ledge)."""
    if y <= wall[0][1]:
        (x0, y0), (x1, y1) = wall[0], wall[1]
    elif y >= wall[-1][1]:
        (x0, y0), (x1, y1) = wall[-2], wall[-1]
    else:
        xs = [x for (x, yy) in wall if yy == y]
        for (xa, ya), (xb, yb) in zip(wall, wall[1:]):
            if ya < y < yb:
                xs.append(xa + (xb - xa) * (y - ya) / (yb - ya))
        return min(xs) if leftmost else max(xs)
    return x0 + (x1 - x0) * (y - y0) / (y1 - y0)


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
        for side in ("left_wall", "right_wall"):
            wall = _points(getattr(self, side), f"environment.{side}", 2, MAX_VERTICES)
            _check_wall(wall, f"environment.{side}")
            object.__setattr__(self, side, wall)
        pegs = _points(self.pegs, "environment.pegs", 3, MAX_PEGS)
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
        self._check_free_space()

    def _check_free_space(self) -> None:
        """The left wall must lie left of the right wall at every height."""
        heights = sorted({y for _, y in self.left_wall} | {y for _, y in self.right_wall})
        for y in heights:
            xl = _x_at(self.left_wall, y, leftmost=False)
            xr = _x_at(self.right_wall, y, leftmost=True)
            if not xl < xr:
                raise _error(f"environment: at y = {y:g} m the left wall (x = {xl:g} m) is not "
                             f"left of the right wall (x = {xr:g} m); allowed: walls with free "
                             "space between them at every height")

    def width_at(self, y: float) -> float:
        """Horizontal free width between the walls at height y (m): the narrowest at a ledge."""
        return (_x_at(self.right_wall, y, leftmost=True)
                - _x_at(self.left_wall, y, leftmost=False))

    @classmethod
    def parallel(cls, d: float, name: str = "parallel") -> Environment:
        """The planes x = -d/2 and x = +d/2 written as two-vertex polylines."""
        h = 0.5 * d
        return cls(left_wall=((-h, 0.0), (-h, 1.0)), right_wall=((h, 0.0), (h, 1.0)), name=name)

    def to_dict(self) -> dict[str, Any]:
        """TOML-ready table of this environment."""
        out: dict[str, Any] = {"name": self.name,
                               "left_wall": [list(v) for v in self.left_wall],
                               "right_wall": [list(v) for v in self.right_wall]}
        if self.pegs:
            out["pegs"] = [list(p) for p in self.pegs]
        out["pendulum_collides"] = self.pendulum_collides
        out["bob_radius"] = self.bob_radius
        return out
