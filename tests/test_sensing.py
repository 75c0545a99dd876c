"""Laws of the sensed environment ahead (dynaclimb.control.sensing), each against an
independent computation:

* the parallel channel: offsets -(d/2 + x) and d/2 - x, width d, slopes 0;
* straight walls at known angles: the closed-form offsets and slopes tan(beta + delta);
* a step course: a ledge shows between the two scan heights that bracket it, and at its
  exact height reads its free end and the slope bound;
* under tilted gravity on every kind of course, and on a ledge's band of up coordinates
  (three meeting points), walls against a brute force over every segment (the meeting
  point nearest the hinge);
* the mirror law and the rotation law (DESIGN.md section 4);
* pegs against a brute-force loop over all of them, padding included;
* every value finite and within low/high; bad input is one line naming the field.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dynaclimb.control import sensing
from dynaclimb.control.sensing import SLOPE_MAX, Sensor
from dynaclimb.environment import Environment
from dynaclimb.environment.courses import KINDS, TIERS, course
from dynaclimb.params import ParameterError, preset

SIM = preset("paper-sim")
H = len(sensing.HEIGHTS)


def _walls(scan, nh=H):
    """(left offsets, right offsets, left slopes, right slopes) of a scan, one per height."""
    w = np.asarray(scan[:4 * nh]).reshape(nh, 4)
    return w[:, 0], w[:, 1], w[:, 2], w[:, 3]


def _x_of(V, y):
    """x of the polyline V (ends extended) at height y, on a segment that rises across y."""
    V = np.asarray(V, dtype=float)
    for j in range(len(V) - 1):
        (x0, y0), (x1, y1) = V[j], V[j + 1]
        below = j == 0 and y <= y0
        above = j == len(V) - 2 and y >= y1
        if (y0 < y < y1) or below or above:
            return x0 + (x1 - x0) * (y - y0) / (y1 - y0)
    raise AssertionError(f"y = {y} is on a vertex or a ledge")


# -- closed forms -------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 0.2), st.floats(-0.05, 0.05), st.floats(-2.0, 2.0))
def test_parallel_channel(d, x, y):
    for sensor in (Sensor(None, d=d), Sensor(SIM.replace(d=d)), Sensor(Environment.parallel(d))):
        xl, xr, sl, sr = _walls(sensor.scan([x, y, 0.3, -0.2]))
        assert np.all(np.abs(xl - (-(d / 2 + x))) <= 1e-12)
        assert np.all(np.abs(xr - (d / 2 - x)) <= 1e-12)
        assert np.all(np.abs(xr - xl - d) <= 1e-12)
        assert np.all(sl == 0.0) and np.all(sr == 0.0)


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.1, 0.1),
       st.floats(-0.02, 0.02), st.floats(-0.2, 0.2))
def test_straight_walls_are_their_closed_form(beta_l, beta_r, delta, x, y):
    """Walls x = -/+0.04 + y tan(beta): in gravity's frame straight lines of slope
    tan(beta + delta) through their points at y = 0, whatever vertices draw them (and
    beyond the vertices, as they run on)."""
    env = Environment(left_wall=tuple((-0.04 + t * math.tan(beta_l), t) for t in (-0.1, 0.02, 0.1)),
                      right_wall=tuple((0.04 + t * math.tan(beta_r), t) for t in (-0.07, 0.1)))
    sensor = Sensor(env, direction=delta)
    xl, xr, sl, sr = _walls(sensor.scan((x, y)))
    # gravity's frame: lateral l = (cos, sin), up u = (-sin, cos) of delta
    lat = lambda px, py: math.cos(delta) * (px - x) + math.sin(delta) * (py - y)  # noqa: E731
    up = lambda px, py: -math.sin(delta) * (px - x) + math.cos(delta) * (py - y)  # noqa: E731
    for beta, x0, offsets, slopes in ((beta_l, -0.04, xl, sl), (beta_r, 0.04, xr, sr)):
        m = math.tan(beta + delta)
        expected = [lat(x0, 0.0) + (h - up(x0, 0.0)) * m for h in sensing.HEIGHTS]
        np.testing.assert_allclose(offsets, expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(slopes, m, rtol=0, atol=1e-12)


def _ledges(V):
    """Indices k of the ledges V[k] -> V[k + 1] (equal heights)."""
    return [k for k in range(len(V) - 1) if V[k][1] == V[k + 1][1]]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_ledge_shows_between_the_heights_that_bracket_it(seed):
    env = course("steps", "hard", seed)
    sensor = Sensor(env)
    i = 3  # the ledge between heights[3] = 0.06 and heights[4] = 0.08 above the hinge
    lo, hi = sensing.HEIGHTS[i], sensing.HEIGHTS[i + 1]
    checked = 0
    for side, V in enumerate((env.left_wall, env.right_wall)):
        for k in _ledges(V):
            (xa, yl), (xb, _) = V[k], V[k + 1]
            x = 0.004
            y = yl - 0.5 * (lo + hi)
            offsets = _walls(sensor.scan((x, y)))[side]
            # below the ledge the wall runs up to its first end, above it on from its second
            assert abs(offsets[i] - (_x_of(V[:k + 1], y + lo) - x)) <= 1e-12
            assert abs(offsets[i + 1] - (_x_of(V[k + 1:], y + hi) - x)) <= 1e-12
            assert abs(offsets[i + 1] - offsets[i] - (xb - xa)) <= 1e-12  # the walls run plumb
            # at the ledge's own height (the hinge's, so that no sum rounds it): its free end
            # (nearer the hinge), and the slope bound
            scan = sensor.scan((x, yl))
            offset, slope = _walls(scan)[side][0], _walls(scan)[side + 2][0]
            free = max(xa, xb) if side == 0 else min(xa, xb)
            assert abs(offset - (free - x)) <= 1e-12
            assert slope == math.copysign(SLOPE_MAX, xb - xa)
            checked += 1
    assert checked >= 5


def _clear_of_vertices(env, delta, x, y, gap=1e-9):
    """No scan line passes within gap (m, along up) of a wall vertex: at a vertex the slope
    jumps, and a rounding decides which side a law's two computations fall on."""
    V = np.concatenate([np.asarray(env.left_wall), np.asarray(env.right_wall)])
    up = -math.sin(delta) * (V[:, 0] - x) + math.cos(delta) * (V[:, 1] - y)
    return bool(np.all(np.abs(up[:, None] - np.array(sensing.HEIGHTS)[None, :]) > gap))


# -- brute force ------------------------------------------------------------------------


def _brute_walls(env, delta, x, y, heights, reach):
    """Offsets and slopes of the meeting points nearest the hinge, trying every segment of
    each wall (the ends extended) by solving A + t (B - A) = P + s l for (t, s)."""
    l, u = np.array([math.cos(delta), math.sin(delta)]), np.array([-math.sin(delta), math.cos(delta)])
    out = []
    for h in heights:
        P = np.array([x, y]) + h * u
        row = []
        for side, V in enumerate((env.left_wall, env.right_wall)):
            V = np.asarray(V, dtype=float)
            best, off, slope = math.inf, (-reach if side == 0 else reach), 0.0
            for j in range(len(V) - 1):
                A, D = V[j], V[j + 1] - V[j]
                M = np.array([[D[0], -l[0]], [D[1], -l[1]]])
                if abs(np.linalg.det(M)) < 1e-14:
                    continue  # along the line: the random poses never sit on one
                t, s = np.linalg.solve(M, P - A)
                if (t < 0.0 and j > 0) or (t > 1.0 and j < len(V) - 2) or abs(s) >= best:
                    continue
                best, off = abs(s), s
                slope = float(np.clip((l @ D) / (u @ D), -SLOPE_MAX, SLOPE_MAX))
            row += [float(np.clip(off, -reach, reach)), slope]
        out.append([row[0], row[2], row[1], row[3]])
    return np.array(out).ravel()


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(TIERS), st.integers(0, 10_000),
       st.floats(-0.3, 0.3), st.floats(-0.03, 0.03), st.floats(-0.2, 1.2))
def test_walls_against_brute_force(kind, tier, seed, delta, x, y):
    """Under tilted gravity a ledge's up coordinate goes back: up to three meeting points."""
    env = course(kind, tier, seed)
    assume(_clear_of_vertices(env, delta, x, y))
    sensor = Sensor(env, direction=delta)
    got = sensor.scan((x, y))[:4 * H]
    np.testing.assert_allclose(got, _brute_walls(env, delta, x, y, sensing.HEIGHTS, 0.3),
                               rtol=0, atol=1e-10)


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(["moderate", "hard"]), st.integers(0, 10_000), st.integers(0, 1),
       st.integers(0, 1000), st.floats(0.05, 0.4), st.booleans(), st.floats(0.0, 1.0),
       st.integers(0, H - 1), st.floats(-0.02, 0.02))
def test_a_ledge_under_tilted_gravity_against_brute_force(tier, seed, side, pick, tilt, sign, frac,
                                                          i, x):
    """A scan line put inside a ledge's band of up coordinates (where it meets the wall
    three times): the nearest meeting point, as the brute force finds it."""
    env = course("steps", tier, seed)
    V = np.asarray((env.left_wall, env.right_wall)[side])
    ledges = _ledges(V)
    assume(ledges)
    k = ledges[pick % len(ledges)]
    delta = tilt if sign else -tilt
    up = lambda p: -math.sin(delta) * p[0] + math.cos(delta) * p[1]  # noqa: E731
    c = up(V[k]) + frac * (up(V[k + 1]) - up(V[k]))
    y = (c - sensing.HEIGHTS[i] + math.sin(delta) * x) / math.cos(delta)  # u . (x, y) + h = c
    assume(_clear_of_vertices(env, delta, x, y))
    got = Sensor(env, direction=delta).scan((x, y))[:4 * H]
    np.testing.assert_allclose(got, _brute_walls(env, delta, x, y, sensing.HEIGHTS, 0.3),
                               rtol=0, atol=1e-10)


def _brute_pegs(env, delta, x, y, n, reach, behind):
    """The first n pegs counted upward from up = -behind among those within reach of the
    hinge, every peg tried, padded with (0, reach, 0)."""
    seen = []
    for idx, (px, py, r) in enumerate(env.pegs):
        lat = math.cos(delta) * (px - x) + math.sin(delta) * (py - y)
        up = -math.sin(delta) * (px - x) + math.cos(delta) * (py - y)
        if math.hypot(lat, up) <= reach and up >= -behind:
            seen.append((up, idx, [lat, up, min(r, reach)]))
    seen.sort(key=lambda item: item[:2])
    rows = [item[2] for item in seen[:n]] + [[0.0, reach, 0.0]] * max(0, n - len(seen))
    return np.array(rows).ravel()


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["pegs", "mixed"]), st.sampled_from(TIERS), st.integers(0, 10_000),
       st.floats(-0.2, 0.2), st.floats(-0.03, 0.03), st.floats(-0.2, 1.2),
       st.integers(0, 8), st.floats(0.02, 0.4), st.floats(0.0, 0.1))
def test_pegs_against_brute_force(kind, tier, seed, delta, x, y, n, reach, behind):
    env = course(kind, tier, seed)
    sensor = Sensor(env, direction=delta, n_pegs=n, reach=reach, behind=behind)
    got = sensor.scan((x, y))[4 * H:]
    assert got.shape == (3 * n,)
    np.testing.assert_allclose(got, _brute_pegs(env, delta, x, y, n, reach, behind), rtol=0, atol=1e-12)


def test_pegs_padding_and_behind_by_hand():
    env = Environment(pegs=((0.01, 0.1, 0.003), (-0.02, -0.05, 0.002), (0.0, -0.2, 0.004),
                            (0.03, 0.5, 0.002)))
    sensor = Sensor(env, n_pegs=4, reach=0.3, behind=0.065)
    pegs = sensor.scan((0.0, 0.0))[4 * H:].reshape(4, 3)
    # (0, -0.2) is too far behind and (0.03, 0.5) out of reach: two seen, two pads
    np.testing.assert_allclose(pegs, [[-0.02, -0.05, 0.002], [0.01, 0.1, 0.003],
                                      [0.0, 0.3, 0.0], [0.0, 0.3, 0.0]], rtol=0, atol=1e-15)
    # behind defaults to the robot's length with parameters
    assert Sensor(SIM.replace(L=0.04)).behind == 0.04


# -- invariances ------------------------------------------------------------------------


def _mirror(env):
    return Environment(left_wall=tuple((-x, y) for x, y in env.right_wall),
                       right_wall=tuple((-x, y) for x, y in env.left_wall),
                       pegs=tuple((-x, y, r) for x, y, r in env.pegs))


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(TIERS), st.integers(0, 10_000),
       st.floats(-0.1, 0.1), st.floats(-0.03, 0.03), st.floats(-0.2, 1.2), st.floats(-0.5, 0.5))
def test_mirror_law(kind, tier, seed, delta, x, y, theta):
    env = course(kind, tier, seed)
    a = Sensor(env, direction=delta, n_pegs=6).scan((x, y, theta, 0.1))
    b = Sensor(_mirror(env), direction=-delta, n_pegs=6).scan((-x, y, -theta, -0.1))
    xl, xr, sl, sr = _walls(a)
    mirrored = np.stack([-xr, -xl, -sr, -sl], axis=1).ravel()
    pegs = a[4 * H:].reshape(-1, 3) * [-1.0, 1.0, 1.0]
    assert np.array_equal(b, np.concatenate([mirrored, pegs.ravel()]))


def _turn(env, alpha):
    c, s = math.cos(alpha), math.sin(alpha)
    rot = lambda x, y: (c * x - s * y, s * x + c * y)  # noqa: E731
    return Environment(left_wall=tuple(rot(x, y) for x, y in env.left_wall),
                       right_wall=tuple(rot(x, y) for x, y in env.right_wall),
                       pegs=tuple(rot(x, y) + (r,) for x, y, r in env.pegs))


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(["taper", "pegs", "tilt"]), st.sampled_from(TIERS), st.integers(0, 10_000),
       st.floats(-0.1, 0.1), st.floats(-0.03, 0.03), st.floats(-0.2, 1.2))
def test_rotation_law(kind, tier, seed, alpha, x, y):
    """The world and gravity turned together scan alike.  Steps and mixed courses have
    ledges, which a turn tips below level (no Environment); the brute force above covers
    them under tilted gravity."""
    env = course(kind, tier, seed)
    assume(_clear_of_vertices(env, 0.0, x, y))
    c, s = math.cos(alpha), math.sin(alpha)
    a = Sensor(env, n_pegs=6).scan((x, y))
    b = Sensor(_turn(env, alpha), direction=alpha, n_pegs=6).scan((c * x - s * y, s * x + c * y))
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-9)


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(TIERS), st.integers(0, 10_000),
       st.floats(-1.5, 1.5), st.floats(-0.5, 0.5), st.floats(-3.0, 3.0), st.integers(0, 10))
def test_every_value_is_finite_and_within_the_bounds(kind, tier, seed, delta, x, y, n):
    sensor = Sensor(course(kind, tier, seed), direction=delta, n_pegs=n, reach=0.1)
    scan = sensor.scan((x, y))
    assert scan.shape == (sensor.size,) == sensor.low.shape == sensor.high.shape
    assert len(sensor.names) == sensor.size and len(set(sensor.names)) == sensor.size
    assert np.all(np.isfinite(scan))
    assert np.all((sensor.low <= scan) & (scan <= sensor.high))
    out = np.full(sensor.size, np.nan)
    assert sensor.scan((x, y), out) is out and np.array_equal(out, scan)


def test_a_line_that_never_meets_a_wall_reads_reach():
    """Gravity turned a right angle: the vertical walls run along the lateral lines."""
    sensor = Sensor(Environment.parallel(0.08), direction=math.pi / 2 + 0.05)
    xl, xr, sl, sr = _walls(sensor.scan((0.0, 0.0)))
    assert np.all(np.isfinite(np.concatenate([xl, xr, sl, sr])))
    assert np.all((np.abs(xl) <= 0.3) & (np.abs(xr) <= 0.3))


# -- bad input and speed ----------------------------------------------------------------


BAD = [
    ({"heights": "0.1"}, "sensor.heights"), ({"heights": []}, "sensor.heights"),
    ({"heights": [0.1, 0.05]}, "sensor.heights[1]"), ({"heights": [0.0, 0.0]}, "sensor.heights[1]"),
    ({"heights": [-0.01]}, "sensor.heights[0]"), ({"heights": [0.0, math.nan]}, "sensor.heights[1]"),
    ({"heights": [math.inf]}, "sensor.heights[0]"), ({"heights": [True]}, "sensor.heights[0]"),
    ({"heights": [0.01 * k for k in range(65)]}, "sensor.heights"),
    ({"n_pegs": -1}, "sensor.n_pegs"), ({"n_pegs": 33}, "sensor.n_pegs"), ({"n_pegs": 2.5}, "sensor.n_pegs"),
    ({"n_pegs": math.nan}, "sensor.n_pegs"), ({"n_pegs": "4"}, "sensor.n_pegs"),
    ({"n_pegs": True}, "sensor.n_pegs"),
    ({"reach": 0.0}, "sensor.reach"), ({"reach": -1.0}, "sensor.reach"),
    ({"reach": math.inf}, "sensor.reach"),
    ({"reach": "far"}, "sensor.reach"), ({"behind": -0.1}, "sensor.behind"),
    ({"behind": math.inf}, "sensor.behind"), ({"d": 0.0}, "sensor.d"), ({"d": math.nan}, "sensor.d"),
    ({"direction": 4.0}, "sensor.direction"), ({"direction": math.nan}, "sensor.direction"),
    ({"direction": "up"}, "sensor.direction"), ({"world": "course"}, "sensor.world"),
    ({"world": SIM, "d": 0.08}, "sensor.d"), ({"world": SIM, "direction": 0.0}, "sensor.direction"),
]


@pytest.mark.parametrize("kwargs, field", BAD, ids=[f"{f}-{i}" for i, (_, f) in enumerate(BAD)])
def test_bad_input_is_one_line_naming_the_field(kwargs, field):
    kwargs = dict(kwargs)
    world = kwargs.pop("world", None)
    with pytest.raises(ParameterError) as info:
        Sensor(world, **kwargs)
    message = str(info.value)
    assert "\n" not in message and message.startswith(field) and "allowed:" in message


@pytest.mark.parametrize("q", [(math.nan, 0.0), (0.0, math.inf), (2e9, 0.0), (0.1,), "xy", None])
def test_a_bad_pose_is_one_line(q):
    with pytest.raises(ParameterError) as info:
        Sensor().scan(q)
    message = str(info.value)
    assert "\n" not in message and message.startswith("q = ") and "allowed:" in message


def test_print_the_time_per_scan(capsys):
    """Printed, not asserted: the budget of a whole leap is ~200 us."""
    long_steps = course("steps", "hard", 0, length=85.0)
    cases = [("steps-hard-s0, 85 m", long_steps, 0.0), ("steps-hard-s0, 85 m, delta 0.1", long_steps, 0.1),
             ("pegs-hard-s0", course("pegs", "hard", 0), 0.0)]
    rng = np.random.default_rng(0)
    lines = []
    for name, env, delta in cases:
        sensor = Sensor(env, direction=delta)
        top = max(env.left_wall[-1][1], env.right_wall[-1][1])
        qs = [np.array([rng.uniform(-0.02, 0.02), rng.uniform(0.0, top - 0.3), 0.0, 0.0])
              for _ in range(3000)]
        for q in qs[:200]:
            sensor.scan(q)
        t0 = time.perf_counter()
        for q in qs:
            sensor.scan(q)
        dt = (time.perf_counter() - t0) / len(qs)
        segments = [len(w.V) - 1 for w in sensor.walls]
        lines.append(f"sensing: {name} ({segments[0]} + {segments[1]} segments, {len(env.pegs)} pegs): "
                     f"{dt * 1e6:.1f} us per scan")
    with capsys.disabled():
        print("\n" + "\n".join(lines))


def test_the_sensor_is_the_parameters_world():
    """With parameters: their environment (or planes), direction and body length."""
    env = course("taper", "moderate", 4)
    p = dataclasses.replace(SIM, environment=env,
                            gravity=dataclasses.replace(SIM.gravity, direction=0.07))
    a, b = Sensor(p), Sensor(env, direction=0.07, behind=SIM.robot.L)
    q = (0.003, 0.4)
    assert np.array_equal(a.scan(q), b.scan(q))
    assert (a.direction, a.behind, a.d) == (0.07, SIM.robot.L, SIM.channel.d)
