"""Laws of the environment geometry: signed distances against brute force, lookups."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dynaclimb.model import geometry as geo
from dynaclimb.model import kinematics as model
from dynaclimb.params import Robot


def _walls(seed: int, n: int):
    """A left and a right wall of n vertices with random ledges and slants."""
    rng = np.random.default_rng(seed)
    # heights never decrease (equal ones make ledges); the first and last segments rise
    rise = np.where(rng.random(n - 2) < 0.2, 0.0, rng.uniform(0.0, 0.05, n - 2))
    rise[1:][rise[:-1] == 0.0] = 0.01  # a ledge that doubles back on itself is refused
    ys = np.concatenate([[0.0], 0.02 + np.cumsum(np.concatenate([[0.0], rise]))])
    if n > 2:
        ys[-1] = ys[-2] + 0.02
    xl = -0.05 + rng.uniform(-0.01, 0.01, n)
    xr = 0.05 + rng.uniform(-0.01, 0.01, n)
    return np.stack([xl, ys], 1), np.stack([xr, ys], 1)


def _brute(V, p):
    """Distance from p to the polyline V with its ends extended (every segment tried)."""
    best = math.inf
    for j in range(len(V) - 1):
        a, b = V[j], V[j + 1]
        t = b - a
        s = np.dot(p - a, t) / np.dot(t, t)
        lo = -np.inf if j == 0 else 0.0
        hi = np.inf if j == len(V) - 2 else 1.0
        s = min(max(s, lo), hi)
        best = min(best, float(np.hypot(*(p - (a + s * t)))))
    return best


def _in_solid(V, p, side):
    """Ray casting toward the free side's far end: odd crossings mean solid."""
    ext = np.vstack([V[0] - 1e3 * (V[1] - V[0]), V, V[-1] + 1e3 * (V[-1] - V[-2])])
    count = 0
    for a, b in zip(ext[:-1], ext[1:]):
        if (a[1] <= p[1] < b[1]) or (b[1] <= p[1] < a[1]):
            x = a[0] + (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1])
            if (x > p[0]) if side == 0 else (x < p[0]):
                count += 1
    return count % 2 == 1


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 40), st.floats(-0.1, 0.1), st.floats(-0.2, 2.2))
def test_signed_distance_matches_brute_force(seed, n, px, py):
    for side, V in enumerate(_walls(seed, n)):
        wall = geo.wall_from_vertices(V, side)
        sd, kind, idx = wall.distance(px, py)
        exact = _brute(V, np.array([px, py]))
        assert abs(abs(sd) - exact) <= 1e-12
        capped = wall.distance(px, py, cap=0.01)[0]
        assert abs(abs(capped) - min(exact, 0.01)) <= 1e-12
        assert capped * sd >= 0.0
        if abs(sd) > 1e-9:
            assert (sd < 0) == _in_solid(V, np.array([px, py]), side)


def test_plane_distance_is_the_gap_of_today():
    d = 0.08
    left = geo.wall_from_vertices([(-d / 2, 0.0), (-d / 2, 1.0)], 0)
    right = geo.wall_from_vertices([(d / 2, 0.0), (d / 2, 1.0)], 1)
    for px, py in [(0.0, 5.0), (-0.039, -3.0), (0.05, 0.2)]:
        assert left.distance(px, py)[0] == px + d / 2
        assert right.distance(px, py)[0] == d / 2 - px


def test_convex_vertices_of_a_step():
    # the left wall steps into the channel: the ledge's outer vertex pokes into the free space
    V = [(-0.05, 0.0), (-0.05, 0.1), (-0.04, 0.1), (-0.04, 0.2)]
    wall = geo.wall_from_vertices(V, 0)
    assert wall.convex.tolist() == [False, False, True, False]
    assert wall.convex_near(0.0, 1.0).tolist() == [2]
    mirrored = geo.wall_from_vertices([(-x, y) for x, y in V], 1)
    assert mirrored.convex.tolist() == [False, False, True, False]


def test_lookup_visits_few_segments(monkeypatch):
    """A 100,000-segment wall (1 mm segments) with the distance capped at 2 mm visits
    a handful of segments per query, whatever the wall's length (operation count, not
    time: speed lives in benchmarks/bench_environment.py)."""
    n = 100_001
    ys = np.linspace(0.0, 100.0, n)
    V = np.stack([-0.04 + 0.001 * np.sin(ys * 37.0), ys], 1)
    wall = geo.wall_from_vertices(V, 0)
    visits = []
    closer = geo.Wall._closer
    monkeypatch.setattr(geo.Wall, "_closer", staticmethod(lambda *a: visits.append(1) or closer(*a)))
    pts = np.random.default_rng(1).uniform([-0.03, 0.0], [0.03, 100.0], (500, 2)).tolist()
    for px, py in pts:
        wall.distance(px, py, cap=0.002)
    assert len(visits) <= 500 * 6
    visits.clear()
    for px, py in pts:
        exact = wall.distance(px, py)
        assert abs(exact[0]) >= 0.0
    # uncapped, the walk grows with the distance over the segment spacing, not with n
    assert len(visits) <= 500 * 2 * (0.08 / 0.001 + 2)


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.1, 0.15), st.floats(-1.0, 1.0))
def test_body_distance_against_corners_and_edges(px, py, theta):
    r = Robot()
    a0, a1 = -r.hinge_height, r.L - r.hinge_height
    sd, kind, idx, a, b = geo.body_distance(px, py, 0.01, 0.02, theta, a0, a1, r.W / 2)
    q = np.array([0.01, 0.02, theta, 0.0])
    P = model.corner_positions(q, r)
    # brute force: distance to the four edges of the rectangle
    order = [(0, 1), (1, 3), (3, 2), (2, 0)]
    dist = min(_seg(P[i], P[j], np.array([px, py])) for i, j in order)
    assert abs(abs(sd) - dist) <= 1e-12
    inside = a0 < a < a1 and abs(b) < r.W / 2
    if abs(sd) > 1e-12:
        assert (sd < 0) == inside
    if kind == geo.CORNER:
        assert abs(math.hypot(*(P[idx] - [px, py])) - sd) <= 1e-12


def _seg(a, b, p):
    t = b - a
    s = min(max(np.dot(p - a, t) / np.dot(t, t), 0.0), 1.0)
    return float(np.hypot(*(p - (a + s * t))))


def test_pegs_near():
    pegs = geo.pegs_from([(0.0, 0.5, 0.01), (0.01, 0.1, 0.02), (0.0, 2.0, 0.01)])
    assert sorted(pegs.near(0.0, 0.12, 0.05).tolist()) == [1]
    assert sorted(pegs.near(0.0, 0.3, 0.5).tolist()) == [0, 1]


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 40))
def test_vectorised_distances_are_the_scalar_ones_near_the_wall(seed, n):
    rng = np.random.default_rng(seed)
    for side, V in enumerate(_walls(seed, n)):
        wall = geo.wall_from_vertices(V, side)
        py = rng.uniform(-0.2, 2.2, 200)
        x_at = np.array([wall._x_at(y) for y in py])
        px = x_at + rng.uniform(-0.004, 0.004, 200)
        vec = wall.distances(px, py, cap=0.01)
        scalar = np.array([wall.distance(a, b, cap=0.01)[0] for a, b in zip(px, py)])
        np.testing.assert_allclose(vec, scalar, rtol=0, atol=1e-15)


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.1, 0.15), st.floats(-1.0, 1.0))
def test_vectorised_body_distance(px, py, theta):
    r = Robot(hinge_height=0.01)
    a0, a1 = -r.hinge_height, r.L - r.hinge_height
    one = geo.body_distance(px, py, 0.01, 0.02, theta, a0, a1, r.W / 2)[0]
    many = geo.body_distances(np.array([px]), np.array([py]), 0.01, 0.02, np.array([theta]), a0, a1,
                              r.W / 2)
    assert abs(many[0] - one) < 1e-15
