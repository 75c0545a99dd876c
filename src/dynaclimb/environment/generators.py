"""Environments built from a few numbers: pure functions that return an :class:`Environment`.

Each function checks its arguments and refuses a bad one with a one-line
:class:`~dynaclimb.params.ParameterError` that names the function and the argument.  The
``name`` argument of every function names the result (default: the function and its main
arguments).

=============================================  ==============================================
function                                       the walls (units: m and rad)
=============================================  ==============================================
``parallel(d)``                                the planes x = -d/2, +d/2: d (m) the width
``profile(points, centre=0.0)``                symmetric about x = centre (m), width d(y)
                                               piecewise linear through ``points``, a list
                                               of [y, d] (m, m) at rising y; the width is
                                               the first d below the first point and the
                                               last d above the last
``taper(d0, angle, y0=0.0, length=1.0)``       width d0 (m) below y0 (m); above it each wall
                                               leans outward by ``angle`` (rad from the
                                               vertical; negative narrows) for ``length``
                                               (m) of height, then rises straight up
``steps(d, rise, step, n, y0=0.05,             width d (m) below y0 (m); at y0 and every
side="both")``                                 ``rise`` (m) above it, n steps in all, the
                                               wall(s) step inward by ``step`` (m; negative:
                                               outward) along a horizontal ledge; ``side``:
                                               "both", "left" or "right"
``tilted(d, alpha)``                           x = -/+ (d/2)/cos(alpha) + y tan(alpha):
                                               perpendicular width d (m), the top leaning
                                               toward +x by alpha (rad)
``random_pegs(env, seed, n, r, y_range,        ``env`` with n pegs of radius r (m) added,
x_margin=0.0, min_gap=0.0, band=inf)``         centres at heights within ``y_range`` = [lo,
                                               hi] (m) and at least ``x_margin`` (m)
                                               horizontally inside each wall, and at most
                                               ``band`` (m) from one of them; each peg is
                                               clear of the walls and of every other peg
                                               by ``min_gap`` (m); ``seed`` (a whole number)
                                               makes the draw (numpy's default_rng)
``mirror(env)``                                ``env`` mirrored in x = 0 (x -> -x: the walls
                                               swap sides, the pegs mirror)
``rotate(env, angle)``                         ``env`` turned about the origin by ``angle``
                                               (rad, counter-clockwise: a vertical wall's
                                               top moves toward -x)
=============================================  ==============================================

Walls whose features end somewhere (a taper, steps, a profile) get a vertex
:data:`MARGIN` below the first feature and one above the last, so their first and last
segments are straight stretches of the channel (they extend without end).

``tilted(d, alpha)`` is ``rotate(parallel(d), -alpha)`` up to rounding: turning the whole
world by an angle turns gravity with it, so ``rotate(env, a)`` under ``gravity.direction``
= delta + a is the same problem as ``env`` under delta, with the start turned by a (its
``theta`` less a: theta > 0 turns the body clockwise, ``docs/environments.md``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dynaclimb.environment.spec import MAX_PEGS, MAX_VERTICES, Environment, _x_at
from dynaclimb.errors import ParameterError, real_number

__all__ = ["MARGIN", "parallel", "profile", "taper", "steps", "tilted", "random_pegs",
           "mirror", "rotate", "SIDES"]

MARGIN = 0.1
"""Height (m) of the straight stretch a generator draws below the first feature of its
walls and above the last (the walls run on straight beyond their end vertices anyway)."""

SIDES = ("both", "left", "right")
"""The walls ``steps`` may step: both, or one of them."""

_TRIES_PER_PEG = 1000
"""Draws ``random_pegs`` makes per peg asked before it gives up."""


def _num(value: Any, where: str, unit: str, lo: float | None = None, hi: float | None = None,
         lo_open: bool = False, hi_open: bool = False, whole: bool = False,
         nonzero: bool = False) -> float:
    """``value`` as a finite float in range, or a one-line ParameterError naming ``where``."""
    try:
        v = real_number(value)
    except OverflowError:
        v = None
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    allowed = " and ".join(parts) or "any finite number"
    if nonzero:
        allowed = "a number other than 0" if not parts else f"{allowed}, not 0"
    if whole:
        allowed = f"a whole number {allowed}"
    allowed += f" {unit}" if unit else ""
    if v is None or not math.isfinite(v):
        raise ParameterError(f"{where} = {value!r} is not a finite number; allowed: {allowed}")
    bad = ((lo is not None and (v < lo or (lo_open and v == lo)))
           or (hi is not None and (v > hi or (hi_open and v == hi)))
           or (whole and v != math.floor(v)) or (nonzero and v == 0))
    if bad:
        raise ParameterError(f"{where} = {v:g} is out of range; allowed: {allowed}")
    return v


def _name(name: Any, default: str, fn: str) -> str:
    if name is None:
        return default
    if not isinstance(name, str):
        raise ParameterError(f"{fn}: name = {name!r} is not a string; allowed: any text")
    return name


def _env(env: Any, fn: str) -> Environment:
    if not isinstance(env, Environment):
        raise ParameterError(f"{fn}: env = {env!r} is not an Environment; allowed: a "
                             "dynaclimb.environment.Environment")
    return env


def parallel(d: float, name: str | None = None) -> Environment:
    """The planes x = -d/2 and x = +d/2 (``d``: width, m), as two-vertex walls."""
    d = _num(d, "parallel: d", "m", 0.0, lo_open=True)
    return Environment.parallel(d, name=_name(name, f"parallel(d={d:g})", "parallel"))


def profile(points: Any, centre: float = 0.0, name: str | None = None) -> Environment:
    """Walls symmetric about x = ``centre`` (m) with the width profile d(y) piecewise linear
    through ``points``, a list of [y, d] (m, m) at rising heights (at least two); below the
    first point the width is its d, above the last point the last d."""
    fn = "profile"
    if isinstance(points, (str, bytes)) or not hasattr(points, "__len__") or len(points) < 2:
        raise ParameterError(f"{fn}: points = {points!r} is not a list of at least two [y, d]; "
                             "allowed: [[y, d], ...] (m) at rising y, d > 0")
    if len(points) > MAX_VERTICES - 2:
        raise ParameterError(f"{fn}: points has {len(points)} entries; allowed: at most "
                             f"{MAX_VERTICES - 2:,}")
    c = _num(centre, f"{fn}: centre", "m")
    pts = []
    for i, item in enumerate(points):
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != 2:
            raise ParameterError(f"{fn}: points[{i}] = {item!r} is not [y, d]; allowed: [[y, d], "
                                 "...] (m) at rising y, d > 0")
        y = _num(item[0], f"{fn}: points[{i}][0] (y)", "m")
        d = _num(item[1], f"{fn}: points[{i}][1] (d)", "m", 0.0, lo_open=True)
        if pts and not y > pts[-1][0]:
            raise ParameterError(f"{fn}: points[{i}] has y = {y:g} m, not above the point before "
                                 f"it (y = {pts[-1][0]:g} m); allowed: rising y")
        pts.append((y, d))
    pts = [(pts[0][0] - MARGIN, pts[0][1]), *pts, (pts[-1][0] + MARGIN, pts[-1][1])]
    left = tuple((c - 0.5 * d, y) for y, d in pts)
    right = tuple((c + 0.5 * d, y) for y, d in pts)
    default = f"profile({len(points)} points)"
    return Environment(left_wall=left, right_wall=right, name=_name(name, default, fn))


def taper(d0: float, angle: float, y0: float = 0.0, length: float = 1.0,
          name: str | None = None) -> Environment:
    """Width ``d0`` (m) below ``y0`` (m); above it each wall leans outward by ``angle`` (rad
    from the vertical; negative narrows the channel) for ``length`` (m) of height; above
    that both walls rise straight up."""
    fn = "taper"
    d0 = _num(d0, f"{fn}: d0", "m", 0.0, lo_open=True)
    angle = _num(angle, f"{fn}: angle", "rad", -math.pi / 2, math.pi / 2, True, True)
    y0 = _num(y0, f"{fn}: y0", "m")
    length = _num(length, f"{fn}: length", "m", 0.0, lo_open=True)
    h1 = 0.5 * d0 + length * math.tan(angle)
    if not h1 > 0:
        least = math.atan(-0.5 * d0 / length)
        raise ParameterError(f"{fn}: angle = {angle:g} rad closes the channel within length = "
                             f"{length:g} m (its width would reach {2 * h1:g} m); allowed: "
                             f"angle > {least:g} rad for d0 = {d0:g} m")
    y1 = y0 + length
    heights = (y0 - MARGIN, y0, y1, y1 + MARGIN)
    half = (0.5 * d0, 0.5 * d0, h1, h1)
    left = tuple((-h, y) for h, y in zip(half, heights))
    right = tuple((h, y) for h, y in zip(half, heights))
    return Environment(left_wall=left, right_wall=right,
                       name=_name(name, f"taper(d0={d0:g}, angle={angle:g})", fn))


def steps(d: float, rise: float, step: float, n: int, y0: float = 0.05, side: str = "both",
          name: str | None = None) -> Environment:
    """Width ``d`` (m) below ``y0`` (m); at ``y0`` and every ``rise`` (m) above it, ``n``
    steps in all, the wall(s) of ``side`` ("both", "left", "right") step inward by ``step``
    (m; negative: outward) along a horizontal ledge, and rise straight between the ledges."""
    fn = "steps"
    d = _num(d, f"{fn}: d", "m", 0.0, lo_open=True)
    rise = _num(rise, f"{fn}: rise", "m", 0.0, lo_open=True)
    step = _num(step, f"{fn}: step", "m", nonzero=True)
    n = int(_num(n, f"{fn}: n", "", 1, MAX_VERTICES // 2 - 2, whole=True))
    y0 = _num(y0, f"{fn}: y0", "m")
    if side not in SIDES:
        raise ParameterError(f"{fn}: side = {side!r} is not known; allowed: {', '.join(SIDES)}")
    walls = 2 if side == "both" else 1
    top = d - walls * n * step
    if not top > 0:
        most = d / (walls * n)
        raise ParameterError(f"{fn}: {n} steps of step = {step:g} m close the channel (its "
                             f"width would reach {top:g} m); allowed: step < {most:g} m for "
                             f"d = {d:g} m and n = {n}")
    ledges = [y0 + k * rise for k in range(n)]
    y_top = ledges[-1] + MARGIN

    def wall(x: float, inward: float, stepped: bool) -> tuple[tuple[float, float], ...]:
        if not stepped:
            return ((x, y0 - MARGIN), (x, y_top))
        out = [(x, y0 - MARGIN)]
        for y in ledges:
            out.append((x, y))
            x += inward * step
            out.append((x, y))
        out.append((x, y_top))
        return tuple(out)

    left = wall(-0.5 * d, 1.0, side in ("both", "left"))
    right = wall(0.5 * d, -1.0, side in ("both", "right"))
    default = f"steps(d={d:g}, rise={rise:g}, step={step:g}, n={n}, side={side})"
    return Environment(left_wall=left, right_wall=right, name=_name(name, default, fn))


def tilted(d: float, alpha: float, name: str | None = None) -> Environment:
    """The walls x = -/+ (d/2)/cos(alpha) + y tan(alpha): a straight channel of perpendicular
    width ``d`` (m) whose top leans toward +x by ``alpha`` (rad from the vertical)."""
    fn = "tilted"
    d = _num(d, f"{fn}: d", "m", 0.0, lo_open=True)
    alpha = _num(alpha, f"{fn}: alpha", "rad", -math.pi / 2, math.pi / 2, True, True)
    h, t = 0.5 * d / math.cos(alpha), math.tan(alpha)
    left = tuple((-h + y * t, y) for y in (0.0, 1.0))
    right = tuple((h + y * t, y) for y in (0.0, 1.0))
    return Environment(left_wall=left, right_wall=right,
                       name=_name(name, f"tilted(d={d:g}, alpha={alpha:g})", fn))


def _wall_distance(pts: np.ndarray, x: float, y: float) -> float:
    """Distance (m) from (x, y) to the wall ``pts`` (its vertices), whose first and last
    segments extend without end."""
    a, b = pts[:-1], pts[1:]
    ab = b - a
    ap = np.array([x, y]) - a
    t = np.einsum("ij,ij->i", ap, ab) / np.einsum("ij,ij->i", ab, ab)
    lo = np.zeros(len(ab))
    hi = np.ones(len(ab))
    lo[0], hi[-1] = -np.inf, np.inf
    t = np.clip(t, lo, hi)
    closest = a + t[:, None] * ab
    return float(np.min(np.hypot(closest[:, 0] - x, closest[:, 1] - y)))


def random_pegs(env: Environment, seed: int, n: int, r: float, y_range: Any,
                x_margin: float = 0.0, min_gap: float = 0.0, band: float = math.inf,
                name: str | None = None) -> Environment:
    """``env`` with ``n`` pegs of radius ``r`` (m) added at random (its own pegs kept).

    Each draw takes a height uniformly in ``y_range`` = [lo, hi] (m), then x uniformly
    where the centre is at least ``x_margin`` (m) horizontally inside each wall and at most
    ``band`` (m) horizontally from one of them (default: anywhere between the walls); it is
    kept when the peg is clear of both walls and of every other peg by ``min_gap`` (m).
    ``seed`` (a whole number >= 0) seeds ``numpy.random.default_rng``: the same arguments
    give the same pegs.  Fewer than n pegs placed after 1,000 draws per peg is refused in
    one line.
    """
    fn = "random_pegs"
    env = _env(env, fn)
    seed = int(_num(seed, f"{fn}: seed", "", 0, whole=True))
    n = int(_num(n, f"{fn}: n", "", 0, MAX_PEGS - len(env.pegs), whole=True))
    r = _num(r, f"{fn}: r", "m", 0.0, lo_open=True)
    if isinstance(y_range, (str, bytes)) or not hasattr(y_range, "__len__") or len(y_range) != 2:
        raise ParameterError(f"{fn}: y_range = {y_range!r} is not [lo, hi]; allowed: two "
                             "heights lo < hi (m)")
    lo = _num(y_range[0], f"{fn}: y_range[0]", "m")
    hi = _num(y_range[1], f"{fn}: y_range[1]", "m", lo, lo_open=True)
    x_margin = _num(x_margin, f"{fn}: x_margin", "m", 0.0)
    min_gap = _num(min_gap, f"{fn}: min_gap", "m", 0.0)
    band = real_number(band)
    if band is None or math.isnan(band) or not band > 0:
        raise ParameterError(f"{fn}: band = {band!r} is out of range; allowed: > 0 m (inf: "
                             "anywhere between the walls)")
    rng = np.random.default_rng(seed)
    left, right = np.asarray(env.left_wall), np.asarray(env.right_wall)
    left_ys, right_ys = [y for _, y in env.left_wall], [y for _, y in env.right_wall]
    pegs = list(env.pegs)
    placed, tries = 0, 0
    while placed < n and tries < _TRIES_PER_PEG * n:
        tries += 1
        u_y, u_x = rng.random(2)
        y = lo + (hi - lo) * u_y
        xl = _x_at(env.left_wall, y, leftmost=False, ys=left_ys) + x_margin
        xr = _x_at(env.right_wall, y, leftmost=True, ys=right_ys) - x_margin
        spans = [(xl, min(xr, xl - x_margin + band)), (max(xl, xr + x_margin - band), xr)]
        if spans[0][1] >= spans[1][0]:  # the two bands meet: one span
            spans = [(xl, xr)]
        spans = [(a, b) for a, b in spans if b > a]
        total = sum(b - a for a, b in spans)
        if not total > 0:
            continue
        s = u_x * total
        for a, b in spans:
            if s <= b - a:
                x = a + s
                break
            s -= b - a
        else:
            x = spans[-1][1]
        clear = r + min_gap
        if _wall_distance(left, x, y) < clear or _wall_distance(right, x, y) < clear:
            continue
        if any(math.hypot(x - px, y - py) < r + pr + min_gap for px, py, pr in pegs):
            continue
        pegs.append((x, y, r))
        placed += 1
    if placed < n:
        raise ParameterError(f"{fn}: placed {placed} of n = {n} pegs in {tries:,} draws; "
                             "allowed: pegs that fit: fewer or smaller pegs, a smaller min_gap "
                             "or x_margin, a wider band or a longer y_range")
    default = f"{env.name} + {n} pegs (seed {seed})"
    return Environment(left_wall=env.left_wall, right_wall=env.right_wall, pegs=tuple(pegs),
                       pendulum_collides=env.pendulum_collides, bob_radius=env.bob_radius,
                       name=_name(name, default, fn))


_MIRRORED = ", mirrored"


def mirror(env: Environment, name: str | None = None) -> Environment:
    """``env`` mirrored in the line x = 0: x -> -x, so the left wall becomes the mirrored
    right wall and the other way round, and each peg mirrors.  Mirroring twice gives
    ``env`` back (its name too, when it is the default)."""
    fn = "mirror"
    env = _env(env, fn)
    left = tuple((-x, y) for x, y in env.right_wall)
    right = tuple((-x, y) for x, y in env.left_wall)
    pegs = tuple((-x, y, r) for x, y, r in env.pegs)
    default = (env.name[:-len(_MIRRORED)] if env.name.endswith(_MIRRORED)
               else env.name + _MIRRORED)
    return Environment(left_wall=left, right_wall=right, pegs=pegs,
                       pendulum_collides=env.pendulum_collides, bob_radius=env.bob_radius,
                       name=_name(name, default, fn))


def _turn(wall: tuple[tuple[float, float], ...], c: float, s: float) -> list[list[float]]:
    """The vertices of ``wall`` turned by the angle of cosine c and sine s; a height that
    rounding puts a hair below the one before (a ledge turned back) is set equal to it."""
    out = [[x * c - y * s, x * s + y * c] for x, y in wall]
    scale = max(1.0, max(abs(v) for p in out for v in p))
    for k in range(1, len(out)):
        if out[k - 1][1] - 1e-13 * scale <= out[k][1] < out[k - 1][1]:
            out[k][1] = out[k - 1][1]
    return out


def _rising_angles(wall: tuple[tuple[float, float], ...]) -> tuple[float, float]:
    """(lo, hi): the turns (rad) that keep every segment of ``wall`` rising or level and
    its first and last segments rising (lo and hi themselves excluded where an end segment
    sets them)."""
    phis = [math.atan2(y1 - y0, x1 - x0) for (x0, y0), (x1, y1) in zip(wall, wall[1:])]
    return max(-p for p in phis), min(math.pi - p for p in phis)


def rotate(env: Environment, angle: float, name: str | None = None) -> Environment:
    """``env`` turned about the origin by ``angle`` (rad, counter-clockwise): every vertex
    and peg centre (x, y) goes to (x cos a - y sin a, x sin a + y cos a).  An angle that
    turns a wall segment downward (a wall must rise, or run level along a ledge) is
    refused in one line with the angles this environment allows."""
    fn = "rotate"
    env = _env(env, fn)
    a = _num(angle, f"{fn}: angle", "rad", -math.pi, math.pi)
    c, s = math.cos(a), math.sin(a)
    walls = {}
    for side in ("left_wall", "right_wall"):
        wall = getattr(env, side)
        turned = _turn(wall, c, s)
        ys = [y for _, y in turned]
        falls = any(y1 < y0 for y0, y1 in zip(ys, ys[1:]))
        if falls or not (ys[1] > ys[0] and ys[-1] > ys[-2]):
            lo, hi = (-math.pi, math.pi)
            for w in (env.left_wall, env.right_wall):
                wl, wh = _rising_angles(w)
                lo, hi = max(lo, wl), min(hi, wh)
            where = side.replace("_", " ")
            lo, hi = lo + 0.0, hi + 0.0  # no "-0"
            span = f"only {lo:g} rad" if lo == hi else f"between {lo:g} and {hi:g} rad"
            raise ParameterError(f"{fn}: angle = {a:g} rad turns the {where} downward; "
                                 f"allowed: {span} for environment {env.name!r} (every wall "
                                 "segment must keep rising)")
        walls[side] = tuple(map(tuple, turned))
    pegs = tuple((x * c - y * s, x * s + y * c, r) for x, y, r in env.pegs)
    return Environment(left_wall=walls["left_wall"], right_wall=walls["right_wall"], pegs=pegs,
                       pendulum_collides=env.pendulum_collides, bob_radius=env.bob_radius,
                       name=_name(name, f"{env.name}, rotated {a:g} rad", fn))
