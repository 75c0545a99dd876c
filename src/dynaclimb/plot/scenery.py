"""The run's surroundings on an axes: its two walls, the solid beyond them and its pegs.

One function, :func:`draw_scenery`, draws the environment of a
:class:`~dynaclimb.params.ClimberParams` for a height range, so that every picture of a run
(:mod:`dynaclimb.plot.climb`, the paper's figures, the animation) shows the same walls:

* ``params.environment is None``: the planes x = -d/2, +d/2 of ``[channel]``, drawn by
  :func:`dynaclimb.plot.robot.walls` (the artists every figure has always had);
* an :class:`~dynaclimb.environment.Environment`: each wall polyline as a thick black line
  (the two together one :class:`~matplotlib.collections.LineCollection`, gid ``walls``),
  its first and last segments extended along their own lines to cover [y_lo, y_hi], the
  solid beyond it (left of the left wall, right of the right wall) filled light grey and
  hatched as the planes are (gid ``wall_solid``), and every peg that reaches into the
  range as a grey disc (one :class:`~matplotlib.patches.Circle` each, gid ``pegs``).

:func:`wall_extent` is the x-extent of the walls over a height range, for axis limits.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon

from dynaclimb.plot.robot import walls

__all__ = ["draw_scenery", "wall_extent", "wall_polyline", "environment_line"]

_SOLID_FACE = "0.92"
_SOLID_EDGE = "0.55"
_PEG_FACE = "0.6"


def wall_polyline(wall: Sequence[tuple[float, float]], y_lo: float, y_hi: float) -> np.ndarray:
    """The part of a wall with y in [y_lo, y_hi], as an (n, 2) array, bottom to top (m).

    The first and last segments extend without end, so the result always runs from
    y = y_lo to y = y_hi: the vertices inside the range, with the points where the
    (extended) wall crosses y_lo and y_hi at either end.  A horizontal ledge exactly at
    y_lo or y_hi is kept whole.
    """
    if not y_hi >= y_lo:
        raise ValueError(f"the height range {y_lo!r} .. {y_hi!r} is empty")
    pts = [tuple(map(float, v)) for v in wall]
    (x0, y0), (x1, y1) = pts[0], pts[1]
    if y_lo < y0:  # extend the first segment down to y_lo
        pts.insert(0, (x0 + (x1 - x0) * (y_lo - y0) / (y1 - y0), y_lo))
    (xa, ya), (xb, yb) = pts[-2], pts[-1]
    if y_hi > yb:  # and the last one up to y_hi
        pts.append((xb + (xb - xa) * (y_hi - yb) / (yb - ya), y_hi))
    out: list[tuple[float, float]] = []
    for (xa, ya), (xb, yb) in zip(pts, pts[1:]):
        if yb < y_lo or ya > y_hi:
            continue
        if yb == ya:
            piece = [(xa, ya), (xb, yb)]
        else:
            s0 = max(0.0, (y_lo - ya) / (yb - ya))
            s1 = min(1.0, (y_hi - ya) / (yb - ya))
            piece = [(xa + (xb - xa) * s, ya + (yb - ya) * s) if 0.0 < s < 1.0
                     else ((xa, ya) if s == 0.0 else (xb, yb)) for s in (s0, s1)]
        for point in piece:
            if not out or out[-1] != point:
                out.append(point)
    return np.array(out, dtype=float).reshape(-1, 2)


def _pegs_in(env, y_lo: float, y_hi: float) -> list[tuple[float, float, float]]:
    return [p for p in env.pegs if p[1] + p[2] >= y_lo and p[1] - p[2] <= y_hi]


def wall_extent(params, y_lo: float, y_hi: float, *, pegs: bool = True) -> tuple[float, float]:
    """(x_min, x_max) of the walls over heights [y_lo, y_hi] (m): the leftmost point of the
    left wall and the rightmost of the right wall there (and of the pegs that reach into
    the range, with ``pegs``).  Without an environment: (-d/2, d/2)."""
    env = params.environment
    if env is None:
        h = 0.5 * params.channel.d
        return -h, h
    lo = float(wall_polyline(env.left_wall, y_lo, y_hi)[:, 0].min())
    hi = float(wall_polyline(env.right_wall, y_lo, y_hi)[:, 0].max())
    if pegs:
        for x, _, r in _pegs_in(env, y_lo, y_hi):
            lo, hi = min(lo, x - r), max(hi, x + r)
    return lo, hi


def draw_scenery(ax, params, y_lo: float, y_hi: float, *, width: float,
                 label: str | None = None) -> None:
    """Draw ``params``' walls (and pegs) on ``ax`` over heights [y_lo, y_hi].

    ``width`` is how far the solid beyond each wall is filled (m): past x = -d/2 and
    +d/2 for the planes, past the wall's extreme x over the range for a polyline wall.
    ``label`` names the wall lines in a legend.
    """
    env = params.environment
    if env is None:
        walls(ax, params.channel.d, y_lo, y_hi, width=width, label=label)
        return
    lines = []
    for wall, side in ((env.left_wall, -1.0), (env.right_wall, 1.0)):
        line = wall_polyline(wall, y_lo, y_hi)
        lines.append(line)
        far = float(line[:, 0].min() - width) if side < 0 else float(line[:, 0].max() + width)
        solid = np.vstack([line, [[far, line[-1, 1]], [far, line[0, 1]]]])
        ax.add_patch(Polygon(solid, closed=True, facecolor=_SOLID_FACE, edgecolor=_SOLID_EDGE,
                             hatch="////", linewidth=0.0, zorder=0, gid="wall_solid"))
    ax.add_collection(LineCollection(lines, colors="black", linewidths=1.6, gid="walls",
                                     zorder=3, label=label, capstyle="butt", joinstyle="miter"))
    for x, y, r in _pegs_in(env, y_lo, y_hi):
        ax.add_patch(Circle((x, y), radius=r, facecolor=_PEG_FACE, edgecolor="black",
                            linewidth=0.8, zorder=3, gid="pegs"))


def environment_line(params) -> str:
    """One line naming the run's walls: the environment's name, its wall segments and pegs."""
    env = params.environment
    if env is None:
        d = params.channel.d
        return f"Walls: the planes x = -d/2, +d/2 of [channel] (d = {d * 1e3:.4g} mm), no pegs"
    nl, nr, n = len(env.left_wall) - 1, len(env.right_wall) - 1, len(env.pegs)
    return (f"Environment {env.name}: left wall {nl} segment{'s' if nl != 1 else ''}, right wall "
            f"{nr} segment{'s' if nr != 1 else ''}, {n} peg{'s' if n != 1 else ''}")
