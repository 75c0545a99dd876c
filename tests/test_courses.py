"""Seeded courses: deterministic, starting in the plain channel, within their tier's table.

* the same (kind, tier, seed, length) is the same course, another seed another one;
* every course is the plain channel of width d from y = -0.1 m to 0.05 m, so the default
  start lies inside it, and the body fits everywhere (its narrowest width is more than W);
* each kind keeps to its tier's magnitudes (module docstring table, which is the code's);
* an unknown kind or tier is one line listing the allowed values.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dynaclimb import params as P
from dynaclimb.environment import courses as C
from dynaclimb.environment.generators import _wall_distance
from dynaclimb.environment.spec import _x_at
from dynaclimb.params import ParameterError

SIM = P.preset("paper-sim")


def test_the_scale_is_the_paper_sim_robots():
    assert (C.PAPER_SIM_D, C.PAPER_SIM_W, C.PAPER_SIM_L) == (SIM.channel.d, SIM.robot.W, SIM.robot.L)


def test_the_docstring_table_is_the_codes():
    rows = {tuple(re.split(r" {2,}", line.strip())) for line in C.__doc__.splitlines()}
    for row in C.tier_rows():
        assert row in rows, row


def test_a_course_is_its_arguments():
    a = C.course("mixed", "moderate", 5)
    assert a == C.course("mixed", "moderate", 5) and a.name == "mixed-moderate-s5"
    assert C.course("mixed", "moderate", 6) != a
    assert C.course("mixed", "hard", 5) != a
    assert C.course("mixed", "moderate", 5, length=2.0).name == "mixed-moderate-s5-2m"
    assert C.course("steps", "easy", 1, d=0.06).name == "steps-easy-s1-d0.06"
    assert C.course_name("taper", "moderate", 1) == "taper-moderate-s1"


def _heights(env, top):
    return np.unique(np.r_[np.linspace(-0.3, top + 0.3, 400),
                           [y for _, y in env.left_wall + env.right_wall]])


@given(st.sampled_from(C.KINDS), st.sampled_from(C.TIERS), st.integers(0, 10_000),
       st.sampled_from([0.3, 1.0, 2.5]), st.sampled_from([0.08, 0.06]))
@settings(max_examples=120, deadline=None)
def test_every_course_starts_plain_and_holds_the_body(kind, tier, seed, length, d):
    env = C.course(kind, tier, seed, length, d=d)
    s = d / C.PAPER_SIM_D
    for y in np.linspace(-1.0, C.FLAT_BELOW, 30):
        assert _x_at(env.left_wall, y, leftmost=False) == -0.5 * d
        assert _x_at(env.right_wall, y, leftmost=True) == 0.5 * d
    assert env.left_wall[0] == (-0.5 * d, C.BOTTOM) and env.right_wall[0] == (0.5 * d, C.BOTTOM)
    assert not any(C.FLAT_BELOW > y - r for _, y, r in env.pegs)
    widths = [env.width_at(y) for y in _heights(env, C.FLAT_BELOW + length)]
    W = C.PAPER_SIM_W * s
    assert min(widths) > W
    P.preset("paper-sim").replace(environment=env, d=d, W=W)  # a valid design
    # the default start: hinge at the origin, theta = 0, inside the free space
    assert env.width_at(0.0) == d


@pytest.mark.parametrize("tier", C.TIERS)
def test_each_kind_keeps_to_its_tiers_magnitudes(tier):
    d = C.PAPER_SIM_D
    for seed in range(15):
        taper = C.course("taper", tier, seed)
        t = C.TIER_TABLE["taper"][tier]
        for wall in (taper.left_wall, taper.right_wall):
            for (x0, y0), (x1, y1) in zip(wall, wall[1:]):
                assert abs(x1 - x0) <= math.tan(t["angle"]) * (y1 - y0) + 1e-15
        ws = [taper.width_at(y) for y in _heights(taper, 1.05)]
        assert d * (1 - t["band"]) - 1e-12 <= min(ws) and max(ws) <= d * (1 + t["band"]) + 1e-12

        steps = C.course("steps", tier, seed)
        t = C.TIER_TABLE["steps"][tier]
        ledges = [abs(x1 - x0) for wall in (steps.left_wall, steps.right_wall)
                  for (x0, y0), (x1, y1) in zip(wall, wall[1:]) if y0 == y1]
        assert ledges and all(0.5 * t["step"] - 1e-15 <= s <= t["step"] + 1e-15 for s in ledges)
        ws = [steps.width_at(y) for y in _heights(steps, 1.05)]
        assert d * (1 - t["band"]) - 1e-12 <= min(ws) and max(ws) <= d * (1 + t["band"]) + 1e-12

        pegs = C.course("pegs", tier, seed)
        t = C.TIER_TABLE["pegs"][tier]
        assert len(pegs.pegs) == t["per_metre"]
        for x, _, r in pegs.pegs:
            assert r == t["r"]
            reach = min(x - r + 0.5 * d, 0.5 * d - x - r)  # the peg's edge from its wall...
            assert reach >= C._PEG_GAP - 1e-15  # ...clear of it
            assert min(x + r + 0.5 * d, 0.5 * d - x + r) <= t["reach"] + 1e-15  # reach in

        tilt = C.course("tilt", tier, seed)
        t = C.TIER_TABLE["tilt"][tier]
        for wall, other in ((tilt.left_wall, tilt.right_wall), (tilt.right_wall, tilt.left_wall)):
            for (x0, y0), (x1, y1) in zip(wall, wall[1:]):
                assert abs(math.atan2(x1 - x0, y1 - y0)) <= t["tilt"] + 1e-12
                # perpendicular width d along each stretch: its middle is d from the other wall
                mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
                assert _wall_distance(np.asarray(other), mx, my) == pytest.approx(d, abs=1e-9)


@pytest.mark.parametrize("args, needle", [
    (("loop", "easy", 1), "course: kind = 'loop' is not known; allowed: taper, steps, pegs, tilt, mixed"),
    (("taper", "brutal", 1), "course: tier = 'brutal' is not known; allowed: easy, moderate, hard"),
    (("taper", "easy", -1), "course: seed = -1 is out of range"),
    (("taper", "easy", 1.5), "course: seed = 1.5 is out of range"),
    (("taper", "easy", 1, 0.0), "course: length = 0 is out of range"),
    (("taper", "easy", 1, 1e3), "course: length = 1000 is out of range"),
])
def test_bad_course_arguments_are_one_line(args, needle):
    with pytest.raises(ParameterError) as info:
        C.course(*args)
    text = str(info.value)
    assert "\n" not in text and needle in text
