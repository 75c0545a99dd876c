"""Laws of the contact pairs with an environment: each pair's J and J_dot q_dot are the
derivatives of its gap, and its frame is orthonormal, checked by finite differences."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynaclimb.environment import Environment
from dynaclimb.model import scene as sc
from dynaclimb.params import ClimberParams


def _scene():
    env = Environment(left_wall=((-0.05, -1.0), (-0.05, 0.0), (-0.03, 0.03), (-0.03, 1.0)),
                      right_wall=((0.05, -1.0), (0.06, 1.0)),
                      pegs=((0.0, 0.09, 0.006),))
    return sc.scene_of(ClimberParams(environment=env))


def _path(t, q0, qd0, qdd0):
    return q0 + qd0 * t + 0.5 * qdd0 * t * t


PAIRS = [(3, 1, sc.SEG, 0), (2, 0, sc.SEG, 2), (2, 0, sc.PEG_KIND, 0), (4 + 1, 1, sc.PEG_KIND, 0),
         (4 + 3, 0, sc.VTX, 2), (4 + 0, 0, sc.VTX, 1), (4 + 2, 1, sc.PEG_KIND, 0)]


def _gap(scene, q, pair):
    """The gap from first principles: plane distance, radial distance, edge-line distance."""
    body, side, kind, idx = pair
    a, b = scene.offsets[body] if body < 4 else (None, None)
    s, c = math.sin(q[2]), math.cos(q[2])
    if body < 4:
        P = np.array([q[0] + a * s + b * c, q[1] + a * c - b * s])
        if kind == sc.SEG:
            w = scene.walls[side]
            return float(w.N[idx] @ (P - w.V[idx]))
        C, r = scene.pegs.C[idx], scene.pegs.r[idx]
        return float(np.hypot(*(P - C)) - r)
    C, r = scene._centre(pair)[:2], scene._centre(pair)[2]
    e, n = np.array([s, c]), np.array([c, -s])
    H = q[:2]
    edge = body - 4
    out = {0: -e, 1: n, 2: e, 3: -n}[edge]
    off = {0: scene.a0, 1: scene.half_w, 2: scene.a1, 3: scene.half_w}[edge]
    off = -off if edge == 0 else off
    return float(out @ (np.array(C) - H) - off - r)


@pytest.mark.parametrize("pair", PAIRS)
@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9))
def test_normal_row_is_the_gaps_derivative(pair, u):
    scene = _scene()
    q0 = np.array([0.002 * u[0], 0.03 + 0.002 * u[1], 0.3 * u[2], 0.0])
    qd0 = np.array([0.3 * u[3], 0.3 * u[4], 5.0 * u[5], 0.0])
    qdd0 = np.array([3.0 * u[6], 3.0 * u[7], 50.0 * u[8], 0.0])
    J, v, bias = scene.kinematics(q0, qd0, pair)
    h = 1e-4
    g = [_gap(scene, _path(t, q0, qd0, qdd0), pair) for t in (-h, 0.0, h)]
    k = 1e-6
    rate = (_gap(scene, _path(k, q0, qd0, qdd0), pair)
            - _gap(scene, _path(-k, q0, qd0, qdd0), pair)) / (2 * k)
    accel = (g[2] - 2 * g[1] + g[0]) / h**2
    assert abs(rate - v[0]) <= 1e-6 * (1 + abs(v[0]))
    assert abs(accel - (J[0] @ qdd0 + bias[0])) <= 2e-4 * (1 + abs(accel))
    _, _, nx, ny, tx, ty = scene.frame(q0, pair)
    assert abs(nx * tx + ny * ty) < 1e-15 and abs(math.hypot(nx, ny) - 1) < 1e-15
    # the tangent is the normal turned a quarter turn toward the side's "up"
    assert (tx, ty) == ((-ny, nx) if pair[1] == 0 else (ny, -nx))


def test_segment_pair_tangential_row_is_the_corner_acceleration():
    scene = _scene()
    pair = (3, 1, sc.SEG, 0)
    q0, qd0, qdd0 = np.array([0.0, 0.02, 0.2, 0.1]), np.array([0.1, -0.2, 3.0, 1.0]), \
        np.array([1.0, 2.0, -30.0, 0.0])
    J, v, bias = scene.kinematics(q0, qd0, pair)
    tx, ty = scene.frame(q0, pair)[4:]
    h = 1e-4

    def vt(t):
        q = _path(t, q0, qd0, qdd0)
        qd = qd0 + qdd0 * t
        return scene.kinematics(q, qd, pair)[1][1]

    assert abs((vt(h) - vt(-h)) / (2 * h) - (J[1] @ qdd0 + bias[1])) < 1e-6


def test_guard_value_is_the_plane_gap_between_parallel_walls():
    from dynaclimb.model import contact as ct

    p = ClimberParams()
    scene = sc.scene_of(p)
    q = np.array([0.003, 0.1, 0.2, 0.4])
    gaps = ct.gap(q, p.robot, p.channel.d)
    for c in range(4):
        for w in range(2):
            assert abs(scene.guard_value(*q[:3], (sc.WALL, c, w)) - min(gaps[c, w], scene.cap)) < 1e-15
