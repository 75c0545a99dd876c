"""Seeded courses: channels whose walls change along the climb, in kinds and tiers.

``course(kind, tier, seed, length=1.0)`` is an :class:`Environment` named like
``taper-moderate-s1``, the same for the same arguments (numpy's ``default_rng``, seeded by
the seed, the kind and the tier).  Every course starts with the plain channel of width d
(walls x = -d/2, +d/2) from y = -0.1 m (and below, without end) to y = 0.05 m, so the
default start (hinge at the origin, theta = 0) lies inside it; its features fill the
``length`` (m) of height above y = 0.05 m, and the walls run on straight above.

The magnitudes are those of the paper-sim robot's scale (d = 80 mm, W = 40 mm, L = 65 mm).
For another channel width (``d``), every length below scales by d / 80 mm; the angles stay.

=======  ===================================  ============  ============  ============
kind     feature                              easy          moderate      hard
=======  ===================================  ============  ============  ============
taper    half-angle of a ramp (each wall)     0.25-1 deg    0.75-3 deg    1.5-6 deg
taper    width kept within                    d +/- 5 %     d +/- 15 %    d +/- 30 %
steps    step of a ledge, in or out           1-2 mm        2.5-5 mm      5-10 mm
steps    width kept within                    d +/- 10 %    d +/- 20 %    d +/- 30 %
pegs     peg radius                           2 mm          3 mm          5 mm
pegs     pegs per metre of climb              5             10            20
pegs     reach into the channel, each wall    <= 6 mm       <= 12 mm      <= 18 mm
tilt     tilt of a stretch from vertical      0.5-2 deg     1.25-5 deg    2.5-10 deg
mixed    sections of taper, steps and tilt    easy          moderate      hard
mixed    pegs, per metre of climb             2.5           5             10
=======  ===================================  ============  ============  ============

- taper: a width profile d(y), symmetric about x = 0, of ramps 50-200 mm high, each
  widening or narrowing (at random, turned back at the bounds), with straight stretches of
  0-100 mm between them.
- steps: a horizontal ledge every 40-120 mm of height, on one wall at random, stepping
  inward or outward at random (turned back at the bounds).
- pegs: the plain channel with pegs near the walls (each clear of its wall by 1 mm and of
  the other pegs), reaching at most the tier's reach into the channel, so the channel's
  middle (d - 2 x 18 mm = 44 mm at its narrowest, more than W) stays open.
- tilt: stretches 100-300 mm high, each leaning its own way at the tier's tilt (the top
  toward +x for a positive tilt); the perpendicular width is d along every stretch (the
  walls are the centre line's offsets, mitred at the bends); the course ends with a
  vertical stretch.
- mixed: sections of 150-300 mm of the four kinds above in random order (the tier's
  magnitudes), and pegs at half the tier's density over the whole course.

Unknown kinds and tiers, and a length or seed out of range, are refused in one line.
"""

from __future__ import annotations

import math
import zlib
from typing import Any

import numpy as np

from dynaclimb.environment import generators
from dynaclimb.environment.spec import Environment
from dynaclimb.errors import ParameterError

__all__ = ["KINDS", "TIERS", "TIER_TABLE", "PAPER_SIM_D", "PAPER_SIM_W", "PAPER_SIM_L",
           "FLAT_BELOW", "MAX_LENGTH", "course", "course_name", "tier_rows"]

KINDS = ("taper", "steps", "pegs", "tilt", "mixed")
"""The kinds of course."""

TIERS = ("easy", "moderate", "hard")
"""The tiers of every kind, in rising difficulty."""

PAPER_SIM_D, PAPER_SIM_W, PAPER_SIM_L = 0.08, 0.04, 0.065
"""The paper-sim preset's channel width d, body width W and body length L (m): the scale
of the magnitudes (a test keeps them equal to the preset's)."""

BOTTOM = -0.1
"""Height (m) of every course's first vertices: the plain channel runs from here (and
without end below) up to :data:`FLAT_BELOW`."""

FLAT_BELOW = 0.05
"""Height (m) up to which every course is the plain channel of width d."""

MAX_LENGTH = 100.0
"""Longest course (m of height): far beyond any climb, and the walls stay well under
:data:`~dynaclimb.environment.spec.MAX_VERTICES`."""

_DEG = math.pi / 180

TIER_TABLE: dict[str, dict[str, dict[str, Any]]] = {
    "taper": {"easy": {"angle": 1 * _DEG, "band": 0.05},
              "moderate": {"angle": 3 * _DEG, "band": 0.15},
              "hard": {"angle": 6 * _DEG, "band": 0.30}},
    "steps": {"easy": {"step": 0.002, "band": 0.10},
              "moderate": {"step": 0.005, "band": 0.20},
              "hard": {"step": 0.010, "band": 0.30}},
    "pegs": {"easy": {"r": 0.002, "per_metre": 5, "reach": 0.006},
             "moderate": {"r": 0.003, "per_metre": 10, "reach": 0.012},
             "hard": {"r": 0.005, "per_metre": 20, "reach": 0.018}},
    "tilt": {"easy": {"tilt": 2 * _DEG}, "moderate": {"tilt": 5 * _DEG},
             "hard": {"tilt": 10 * _DEG}},
}
"""Kind -> tier -> the largest magnitudes at the paper-sim scale (rad, m, and fractions of
d for the width bands), as in the module docstring's table; a feature's magnitude is drawn
between a quarter of (half, for steps) and the whole of its largest."""

_FEATURES = {("taper", "angle"): "half-angle of a ramp (each wall)",
             ("taper", "band"): "width kept within",
             ("steps", "step"): "step of a ledge, in or out",
             ("steps", "band"): "width kept within",
             ("pegs", "r"): "peg radius", ("pegs", "per_metre"): "pegs per metre of climb",
             ("pegs", "reach"): "reach into the channel, each wall",
             ("tilt", "tilt"): "tilt of a stretch from vertical"}


def _cell(key: str, value: float) -> str:
    if key in ("angle", "tilt"):
        deg = value / _DEG
        return f"{0.25 * deg:g}-{deg:g} deg"
    if key == "band":
        return f"d +/- {100 * value:g} %"
    if key == "step":
        return f"{500 * value:g}-{1000 * value:g} mm"
    if key == "r":
        return f"{1000 * value:g} mm"
    if key == "reach":
        return f"<= {1000 * value:g} mm"
    return f"{value:g}"


def tier_rows() -> list[tuple[str, str, str, str, str]]:
    """(kind, feature, easy, moderate, hard): the table of the module docstring, made from
    :data:`TIER_TABLE` (what ``dynaclimb course --list`` prints)."""
    rows = []
    for kind, tiers in TIER_TABLE.items():
        for key in tiers["easy"]:
            rows.append((kind, _FEATURES[(kind, key)],
                         *(_cell(key, tiers[t][key]) for t in TIERS)))
    rows.append(("mixed", "sections of taper, steps and tilt", *TIERS))
    rows.append(("mixed", "pegs, per metre of climb",
                 *(f"{0.5 * TIER_TABLE['pegs'][t]['per_metre']:g}" for t in TIERS)))
    return rows


_PEG_GAP = 0.001
"""Clearance (m, paper-sim scale) between a course's peg and its wall or another peg."""


def _check(kind: Any, tier: Any, seed: Any, length: Any, d: Any) -> tuple[int, float, float]:
    if kind not in KINDS:
        raise ParameterError(f"course: kind = {kind!r} is not known; allowed: {', '.join(KINDS)}")
    if tier not in TIERS:
        raise ParameterError(f"course: tier = {tier!r} is not known; allowed: {', '.join(TIERS)}")
    seed = int(generators._num(seed, "course: seed", "", 0, 2**63 - 1, whole=True))
    length = generators._num(length, "course: length", "m", 0.0, MAX_LENGTH, lo_open=True)
    d = generators._num(d, "course: d", "m", 0.0, lo_open=True)
    return seed, length, d


def course_name(kind: str, tier: str, seed: int, length: float = 1.0,
                d: float = PAPER_SIM_D) -> str:
    """The name of a course: ``taper-moderate-s1``, with ``-2m`` for a length other than
    1 m and ``-d0.06`` for a channel width other than paper-sim's."""
    name = f"{kind}-{tier}-s{seed}"
    if length != 1.0:
        name += f"-{length:g}m"
    if d != PAPER_SIM_D:
        name += f"-d{d:g}"
    return name


class _Walls:
    """The two walls of a course as they are drawn, bottom to top, and the height reached."""

    def __init__(self, d: float) -> None:
        h = 0.5 * d
        self.left: list[tuple[float, float]] = [(-h, BOTTOM), (-h, FLAT_BELOW)]
        self.right: list[tuple[float, float]] = [(h, BOTTOM), (h, FLAT_BELOW)]
        self.y = FLAT_BELOW

    @property
    def xl(self) -> float:
        return self.left[-1][0]

    @property
    def xr(self) -> float:
        return self.right[-1][0]

    @staticmethod
    def _add(wall: list[tuple[float, float]], x: float, y: float) -> None:
        if wall[-1] != (x, y):
            wall.append((x, y))

    def to(self, y: float, xl: float | None = None, xr: float | None = None) -> None:
        """Both walls straight up (or along ramps) to height y, at xl and xr there."""
        self._add(self.left, self.xl if xl is None else xl, y)
        self._add(self.right, self.xr if xr is None else xr, y)
        self.y = y

    def ledge(self, side: str, x: float) -> None:
        """A horizontal ledge on ``side`` at the height reached, to x."""
        self.to(self.y)
        wall = self.left if side == "left" else self.right
        self._add(wall, x, self.y)


def _taper(w: _Walls, rng: np.random.Generator, top: float, d: float, s: float,
           tier: str) -> None:
    """Ramps of the width profile, symmetric about the centre of the walls, up to ``top``."""
    angle_max, band = TIER_TABLE["taper"][tier]["angle"], TIER_TABLE["taper"][tier]["band"]
    lo, hi = d * (1 - band), d * (1 + band)
    centre = 0.5 * (w.xl + w.xr)
    while w.y < top:
        width = w.xr - w.xl
        span = rng.uniform(0.05, 0.2) * s
        slope = 2 * math.tan(rng.uniform(0.25, 1.0) * angle_max)  # width per height
        sign = 1.0 if rng.random() < 0.5 else -1.0
        target = min(max(width + sign * slope * span, lo), hi)
        if target == width:  # at a bound, heading out: turn back
            target = min(max(width - sign * slope * span, lo), hi)
        y = w.y + abs(target - width) / slope
        if y > top:  # the course ends inside the ramp
            target = width + (target - width) * (top - w.y) / (y - w.y)
            y = top
        w.to(y, centre - 0.5 * target, centre + 0.5 * target)
        flat = rng.uniform(0.0, 0.1) * s
        if w.y < top and flat > 0:
            w.to(min(top, w.y + flat))


def _steps(w: _Walls, rng: np.random.Generator, top: float, d: float, s: float,
           tier: str) -> None:
    """A ledge every 40-120 mm (scaled) on one wall, in or out, up to ``top``."""
    step_max, band = TIER_TABLE["steps"][tier]["step"] * s, TIER_TABLE["steps"][tier]["band"]
    lo, hi = d * (1 - band), d * (1 + band)
    while True:
        y = w.y + rng.uniform(0.04, 0.12) * s
        side = "left" if rng.random() < 0.5 else "right"
        inward = rng.random() < 0.5
        step = rng.uniform(0.5, 1.0) * step_max
        if y >= top:
            break
        width = w.xr - w.xl
        if (inward and width - step < lo) or (not inward and width + step > hi):
            inward = not inward
        into = 1.0 if side == "left" else -1.0
        if not inward:
            into = -into
        w.to(y)
        w.ledge(side, (w.xl if side == "left" else w.xr) + into * step)
    w.to(top)


def _offset_walls(centre: list[tuple[float, float]], h: float) -> tuple[list, list]:
    """The walls at perpendicular distance h either side of the centre polyline, mitred
    at its bends (each wall stretch is its centre stretch's offset)."""
    c = np.asarray(centre, dtype=float)
    u = np.diff(c, axis=0)
    u /= np.hypot(u[:, 0], u[:, 1])[:, None]
    n = np.column_stack([u[:, 1], -u[:, 0]])  # each stretch's normal toward +x
    miters = [n[0]]
    for k in range(1, len(n)):
        m = n[k - 1] + n[k]
        miters.append(m / (1.0 + n[k - 1] @ n[k]))
    miters.append(n[-1])
    m = np.asarray(miters)
    left, right = c - h * m, c + h * m
    return [tuple(p) for p in left.tolist()], [tuple(p) for p in right.tolist()]


def _tilt(w: _Walls, rng: np.random.Generator, top: float, d: float, s: float,
          tier: str) -> None:
    """Stretches 100-300 mm (scaled) high, each tilted its own way, between short vertical
    stretches at the section's start and end (``top``); the perpendicular width is the
    width at the section's start."""
    tilt_max = TIER_TABLE["tilt"][tier]["tilt"]
    h = 0.5 * (w.xr - w.xl)
    x, y = 0.5 * (w.xl + w.xr), w.y
    vertical = min(0.05 * s, 0.25 * (top - y))  # the vertical stretches at both ends
    y += vertical
    centre = [(x, w.y), (x, y)]
    end = top - vertical
    while y < end:
        rise = rng.uniform(0.1, 0.3) * s
        if end - (y + rise) < 0.1 * s:  # no sliver of a stretch before the end
            rise = end - y
        sign = 1.0 if rng.random() < 0.5 else -1.0
        alpha = sign * rng.uniform(0.25, 1.0) * tilt_max
        x, y = x + rise * math.tan(alpha), y + rise
        centre.append((x, y))
    centre.append((x, top))
    left, right = _offset_walls(centre, h)
    # the first offsets are the walls' last vertices (up to rounding): the walls go on from there
    w.left.extend(left[1:])
    w.right.extend(right[1:])
    w.y = top


def _pegs(env: Environment, rng: np.random.Generator, bottom: float, top: float, s: float,
          tier: str, density: float = 1.0) -> Environment:
    """``env`` with the tier's pegs near its walls between heights bottom and top."""
    t = TIER_TABLE["pegs"][tier]
    r, reach, gap = t["r"] * s, t["reach"] * s, _PEG_GAP * s
    n = int(round(t["per_metre"] * density * (top - bottom) / s))
    if n == 0:
        return env
    seed = int(rng.integers(0, 2**63 - 1))
    # a centre at most reach - r from its wall: the peg reaches at most reach into the channel
    return generators.random_pegs(env, seed, n, r, (bottom + r, top - r), min_gap=gap,
                                  band=reach - r, name=env.name)


_SECTIONS = {"taper": _taper, "steps": _steps, "tilt": _tilt}


def course(kind: str, tier: str, seed: int, length: float = 1.0, *,
           d: float = PAPER_SIM_D) -> Environment:
    """The course of ``kind`` (:data:`KINDS`) and ``tier`` (:data:`TIERS`) drawn with
    ``seed`` (a whole number >= 0), its features over ``length`` (m, at most
    :data:`MAX_LENGTH`) of height above y = 0.05 m, for a channel of width ``d`` (m;
    default paper-sim's 0.08 m, magnitudes scaled by d / 0.08 m).  See the module
    docstring for what each kind and tier holds."""
    seed, length, d = _check(kind, tier, seed, length, d)
    s = d / PAPER_SIM_D
    rng = np.random.default_rng([seed, zlib.crc32(kind.encode()), zlib.crc32(tier.encode())])
    top = FLAT_BELOW + length
    w = _Walls(d)
    if kind in _SECTIONS:
        _SECTIONS[kind](w, rng, top, d, s, tier)
    elif kind == "mixed":
        names = list(_SECTIONS)
        while w.y < top:
            section = names[int(rng.integers(len(names)))]
            end = min(top, w.y + rng.uniform(0.15, 0.3) * s)
            if top - end < 0.05 * s:  # no sliver of a section at the end
                end = top
            _SECTIONS[section](w, rng, end, d, s, tier)
    w.to(top + generators.MARGIN)
    name = course_name(kind, tier, seed, length, d)
    env = Environment(left_wall=tuple(w.left), right_wall=tuple(w.right), name=name)
    if kind == "pegs":
        env = _pegs(env, rng, FLAT_BELOW, top, s, tier)
    elif kind == "mixed":
        env = _pegs(env, rng, FLAT_BELOW, top, s, tier, density=0.5)
    return env
