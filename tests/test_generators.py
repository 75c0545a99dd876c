"""Laws of the environment generators (hypothesis properties).

* a tilted channel has perpendicular width d everywhere, and is the parallel channel turned;
* mirroring twice is the identity; rotating by a then by -a gives the vertices back to 1e-12;
* a profile's width at any height is the profile's;
* random pegs are the same for the same seed, and clear of the walls and of each other;
* a taper and steps have the widths they promise;
* bad arguments are refused in one line naming the function and the argument.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from dynaclimb.environment import Environment, generators as G
from dynaclimb.environment.generators import _wall_distance
from dynaclimb.params import ParameterError

D = st.floats(0.01, 0.5)
ANGLE = st.floats(-1.4, 1.4)


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and "allowed" in text, text
    return text


def _line_distance(p, a, b) -> float:
    """Distance from point p to the infinite line through a and b."""
    (px, py), (ax, ay), (bx, by) = p, a, b
    return abs((bx - ax) * (ay - py) - (ax - px) * (by - ay)) / math.hypot(bx - ax, by - ay)


@given(D, ANGLE, st.floats(-10, 10))
def test_a_tilted_channel_has_perpendicular_width_d_everywhere(d, alpha, y):
    env = G.tilted(d, alpha)
    (a, b), (c, e) = env.left_wall, env.right_wall
    # the formula of DESIGN.md section 4
    h, t = 0.5 * d / math.cos(alpha), math.tan(alpha)
    assert a == (-h, 0.0) and b == (-h + t, 1.0) and c == (h, 0.0) and e == (h + t, 1.0)
    # a point of the left wall at height y is d from the right wall, and the walls are parallel
    p = (-h + y * t, y)
    assert _line_distance(p, c, e) == pytest.approx(d, rel=1e-9)
    assert _line_distance(a, c, e) == pytest.approx(_line_distance(b, c, e), rel=1e-9)
    # top toward +x for alpha > 0
    if abs(alpha) > 1e-9:
        assert (b[0] - a[0] > 0) == (alpha > 0)
    # the same walls as the parallel channel turned by -alpha
    turned = G.rotate(G.parallel(d), -alpha)
    for tw, w in ((turned.left_wall, env.left_wall), (turned.right_wall, env.right_wall)):
        for q in tw:
            assert _line_distance(q, *w) == pytest.approx(0.0, abs=1e-12)


@st.composite
def _environments(draw):
    """Environments of every generator, with and without pegs."""
    kind = draw(st.sampled_from(["parallel", "taper", "steps", "tilted", "profile"]))
    d = draw(st.floats(0.05, 0.2))
    if kind == "parallel":
        env = G.parallel(d)
    elif kind == "taper":
        angle, y0, length = draw(st.floats(-0.02, 0.2)), draw(st.floats(-1, 1)), draw(st.floats(0.1, 2))
        assume(0.5 * d + length * math.tan(angle) > 0.005)  # a taper that keeps a channel open
        env = G.taper(d, angle, y0, length)
    elif kind == "steps":
        n = draw(st.integers(1, 5))
        step = draw(st.floats(-0.02, 0.004).filter(lambda s: abs(s) > 1e-4))
        env = G.steps(d, draw(st.floats(0.01, 0.3)), step, n, side=draw(st.sampled_from(G.SIDES)))
    elif kind == "tilted":
        env = G.tilted(d, draw(st.floats(-0.5, 0.5)))
    else:
        ys = sorted(draw(st.lists(st.floats(-1, 2), min_size=2, max_size=8, unique=True)))
        assume(min(b - a for a, b in zip(ys, ys[1:])) > 1e-3)
        ws = draw(st.lists(st.floats(0.05, 0.2), min_size=len(ys), max_size=len(ys)))
        env = G.profile(list(zip(ys, ws)), centre=draw(st.floats(-0.1, 0.1)))
    if draw(st.booleans()):
        env = G.random_pegs(env, draw(st.integers(0, 2**32)), draw(st.integers(0, 3)), 0.002,
                            (0.0, 0.5), min_gap=0.0005)
    return env


@given(_environments())
@settings(max_examples=150, deadline=None)
def test_mirroring_twice_is_the_identity(env):
    once = G.mirror(env)
    assert once.left_wall == tuple((-x, y) for x, y in env.right_wall)
    assert once.pegs == tuple((-x, y, r) for x, y, r in env.pegs)
    assert G.mirror(once) == env
    for y in (-0.5, 0.0, 0.3, 1.0):
        assert once.width_at(y) == pytest.approx(env.width_at(y), abs=1e-15)


@given(_environments(), st.floats(-0.3, 0.3))
@settings(max_examples=150, deadline=None)
def test_rotating_by_a_then_minus_a_gives_the_vertices_back(env, a):
    try:
        turned = G.rotate(env, a)
    except ParameterError as exc:  # a ledge turned downward: refused, with the angles allowed
        assert "rotate: angle" in _one_line(exc)
        return
    back = G.rotate(turned, -a)
    for w0, w1 in ((env.left_wall, back.left_wall), (env.right_wall, back.right_wall)):
        assert len(w0) == len(w1)
        assert np.max(np.abs(np.asarray(w0) - np.asarray(w1))) <= 1e-12
    if env.pegs:
        assert np.max(np.abs(np.asarray(env.pegs) - np.asarray(back.pegs))) <= 1e-12
    # a turn is a rigid motion: the distance between the walls' first vertices is kept
    p, q = env.left_wall[0], env.right_wall[0]
    tp, tq = turned.left_wall[0], turned.right_wall[0]
    assert math.dist(tp, tq) == pytest.approx(math.dist(p, q), rel=1e-12)


def test_a_turn_that_makes_a_wall_fall_is_refused_in_one_line():
    env = G.steps(0.08, 0.1, 0.005, 2)  # ledges: the left one runs toward +x, the right toward -x
    with pytest.raises(ParameterError) as info:
        G.rotate(env, 0.1)
    text = _one_line(info.value)
    assert "rotate: angle = 0.1 rad turns the" in text and "allowed: only 0 rad" in text
    assert G.rotate(env, 0.0).left_wall == env.left_wall
    with pytest.raises(ParameterError, match="between -1.5708 and 1.5708 rad"):
        G.rotate(G.parallel(0.08), 1.6)


@given(st.lists(st.tuples(st.floats(-1, 2), st.floats(0.02, 0.3)), min_size=2, max_size=10,
                unique_by=lambda p: p[0]),
       st.floats(-0.1, 0.1), st.floats(-2, 3))
@settings(max_examples=200, deadline=None)
def test_a_profiles_width_is_the_profile(points, centre, y):
    points = sorted(points)
    assume(min(b[0] - a[0] for a, b in zip(points, points[1:])) > 1e-6)
    env = G.profile(points, centre=centre)
    ys, ds = zip(*points)
    assert env.width_at(y) == pytest.approx(float(np.interp(y, ys, ds)), abs=1e-12)
    for py, pd in points:
        assert env.width_at(py) == pytest.approx(pd, abs=1e-12)
    mid = 0.5 * (env.left_wall[0][0] + env.right_wall[0][0])
    assert mid == pytest.approx(centre, abs=1e-12)


@given(st.integers(0, 2**40), st.integers(1, 12), st.floats(0.001, 0.006), st.floats(0, 0.004),
       st.floats(0, 0.01), st.sampled_from([math.inf, 0.01, 0.02]))
@settings(max_examples=60, deadline=None)
def test_random_pegs_are_the_same_for_a_seed_and_clear_of_walls_and_each_other(
        seed, n, r, gap, margin, band):
    base = G.random_pegs(G.taper(0.1, 0.03, y0=0.1, length=0.5), 99, 1, 0.004, (0.2, 0.3))
    try:
        env = G.random_pegs(base, seed, n, r, (0.0, 1.0), x_margin=margin, min_gap=gap, band=band)
    except ParameterError as exc:
        assert "random_pegs: placed" in _one_line(exc)
        return
    again = G.random_pegs(base, seed, n, r, (0.0, 1.0), x_margin=margin, min_gap=gap, band=band)
    assert again == env
    assert env.pegs[:1] == base.pegs and len(env.pegs) == n + 1
    walls = [np.asarray(env.left_wall), np.asarray(env.right_wall)]
    for i, (x, y, pr) in enumerate(env.pegs[1:], start=1):
        assert 0.0 <= y <= 1.0 and pr == r
        for w in walls:
            assert _wall_distance(w, x, y) >= r + gap - 1e-12
        for qx, qy, qr in env.pegs[:i]:
            assert math.hypot(x - qx, y - qy) >= r + qr + gap - 1e-12
        xl = G._x_at(env.left_wall, y, leftmost=False)
        xr = G._x_at(env.right_wall, y, leftmost=True)
        assert xl + margin - 1e-12 <= x <= xr - margin + 1e-12
        assert min(x - xl, xr - x) <= band + 1e-12
    other = G.random_pegs(base, seed + 1, n, r, (0.0, 1.0), x_margin=margin, min_gap=gap,
                          band=band)
    assert other.pegs != env.pegs


def test_pegs_that_cannot_fit_are_refused_in_one_line():
    with pytest.raises(ParameterError) as info:
        G.random_pegs(G.parallel(0.08), 1, 50, 0.03, (0.0, 0.1), min_gap=0.001)
    assert "random_pegs: placed" in _one_line(info.value)


@given(st.floats(0.02, 0.2), st.floats(-0.05, 0.3), st.floats(-1, 1), st.floats(0.05, 2))
def test_a_taper_has_the_widths_it_promises(d0, angle, y0, length):
    top = d0 + 2 * length * math.tan(angle)
    assume(top > 1e-3)
    env = G.taper(d0, angle, y0, length)
    assert env.width_at(y0 - 5) == pytest.approx(d0, abs=1e-12)
    assert env.width_at(y0) == pytest.approx(d0, abs=1e-12)
    assert env.width_at(y0 + 0.5 * length) == pytest.approx(0.5 * (d0 + top), abs=1e-12)
    assert env.width_at(y0 + length + 7) == pytest.approx(top, abs=1e-12)


@given(st.floats(0.05, 0.2), st.floats(0.01, 0.2), st.floats(-0.01, 0.01), st.integers(1, 6),
       st.sampled_from(G.SIDES))
def test_steps_have_the_widths_they_promise(d, rise, step, n, side):
    assume(abs(step) > 1e-5)
    walls = 2 if side == "both" else 1
    assume(d - walls * n * step > 1e-3)
    env = G.steps(d, rise, step, n, y0=0.05, side=side)
    for k in range(n + 1):  # between ledge k - 1 and ledge k
        y = 0.05 + (k - 0.5) * rise
        assert env.width_at(y) == pytest.approx(d - walls * k * step, abs=1e-12)
    ledges = [(x0, y0) for (x0, y0), (x1, y1) in zip(env.left_wall, env.left_wall[1:]) if y0 == y1]
    assert len(ledges) == (n if side in ("both", "left") else 0)


@pytest.mark.parametrize("call, needle", [
    (lambda: G.parallel(0), "parallel: d = 0 is out of range"),
    (lambda: G.parallel("wide"), "parallel: d = 'wide' is not a finite number"),
    (lambda: G.taper(0.08, 2), "taper: angle = 2 is out of range"),
    (lambda: G.taper(0.08, -0.5), "taper: angle = -0.5 rad closes the channel"),
    (lambda: G.taper(0.08, 0.1, length=0), "taper: length = 0 is out of range"),
    (lambda: G.steps(0.08, 0.1, 0.0, 2), "steps: step = 0 is out of range"),
    (lambda: G.steps(0.08, 0.1, 0.01, 4), "steps: 4 steps of step = 0.01 m close the channel"),
    (lambda: G.steps(0.08, 0.1, 0.01, 0), "steps: n = 0 is out of range"),
    (lambda: G.steps(0.08, 0.1, 0.01, 1, side="up"), "steps: side = 'up' is not known"),
    (lambda: G.tilted(0.08, math.pi / 2), "tilted: alpha = 1.5708 is out of range"),
    (lambda: G.profile([[0, 0.08]]), "profile: points"),
    (lambda: G.profile([[0, 0.08], [0, 0.09]]), "profile: points[1] has y = 0 m"),
    (lambda: G.profile([[0, 0.08], [1, -0.09]]), "profile: points[1][1] (d) = -0.09"),
    (lambda: G.random_pegs(3, 1, 1, 0.01, (0, 1)), "random_pegs: env = 3 is not an Environment"),
    (lambda: G.random_pegs(G.parallel(0.08), -1, 1, 0.01, (0, 1)), "random_pegs: seed = -1"),
    (lambda: G.random_pegs(G.parallel(0.08), 1, 1, 0.01, (1, 0)), "random_pegs: y_range[1] = 0"),
    (lambda: G.random_pegs(G.parallel(0.08), 1, 1, 0.01, 5), "random_pegs: y_range = 5"),
    (lambda: G.mirror("x"), "mirror: env = 'x' is not an Environment"),
    (lambda: G.rotate(G.parallel(0.08), math.nan), "rotate: angle = nan is not a finite number"),
])
def test_bad_arguments_are_one_line_naming_function_and_argument(call, needle):
    with pytest.raises(ParameterError) as info:
        call()
    assert needle in _one_line(info.value)


def test_generated_environments_are_environments():
    for env in (G.parallel(0.08), G.taper(0.08, 0.01), G.steps(0.08, 0.1, 0.005, 3),
                G.tilted(0.08, 0.1), G.profile([[0, 0.08], [1, 0.1]])):
        assert isinstance(env, Environment) and env == Environment(**{
            f: getattr(env, f) for f in ("left_wall", "right_wall", "pegs", "name")})
    assert G.tilted(0.08, 0.1, name="slope").name == "slope"
