"""Every contact pair of the scene engine, the body's (:mod:`.geometry`) or the pendulum's
(:mod:`.pendulum`): the kernels the dynamics, the segment's guards and the event loop call,
each taking the full pose (x, y, theta, phi) and sending a guard or pair to its owner.

The body's guards and pairs ignore phi, so a run without ``pendulum_collides`` does the
arithmetic it did before these existed.
"""

from __future__ import annotations

from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.scene.geometry import (VTX, corner_point, segment_end_pair_at,
                                                          segment_margin_at)
from dynaclimb.simulation.compiled.scene.geometry import frame as body_frame
from dynaclimb.simulation.compiled.scene.geometry import guard_value as body_guard_value
from dynaclimb.simulation.compiled.scene.geometry import guard_values as body_guard_values
from dynaclimb.simulation.compiled.scene.geometry import kinematics as body_kinematics
from dynaclimb.simulation.compiled.scene.geometry import resolve as body_resolve
from dynaclimb.simulation.compiled.scene.pack import BOB_R
from dynaclimb.simulation.compiled.scene.pendulum import BOB, BOB_WALL, bob_centre
from dynaclimb.simulation.compiled.scene.pendulum import frame as pen_frame
from dynaclimb.simulation.compiled.scene.pendulum import kinematics as pen_kinematics
from dynaclimb.simulation.compiled.scene.pendulum import resolve as pen_resolve
from dynaclimb.simulation.compiled.scene.pendulum import value as pen_value

__all__ = ["guard_value", "guard_values", "resolve", "kinematics", "world_frame", "touch_point",
           "segment_margin", "segment_end_pair", "no_slip"]


@kernel
def guard_value(P, E, x, y, th, phi, g0, g1, g2):
    """The guard (g0, g1, g2)'s signed distance (m) at the pose (x, y, theta, phi)."""
    if g0 >= BOB_WALL:
        return pen_value(P, E, x, y, th + phi, g0, g1, g2)
    return body_guard_value(P, E, x, y, th, g0, g1, g2)


@kernel
def guard_values(P, E, x, y, th, phi, G, out):
    """:func:`guard_value` of every row (g0, g1, g2) of G into ``out``: the event loop asks
    for all the near guards at once (who touches, who joins, a missed contact).  The
    pendulum's rows come last (near_features' order): the body's go to
    :func:`.geometry.guard_values` (its fast rows) as one block."""
    n_body = G.shape[0]
    while n_body > 0 and G[n_body - 1, 0] >= BOB_WALL:
        n_body -= 1
    body_guard_values(P, E, x, y, th, G[:n_body], out[:n_body])
    for i in range(n_body, G.shape[0]):
        out[i] = pen_value(P, E, x, y, th + phi, G[i, 0], G[i, 1], G[i, 2])


@kernel
def resolve(P, E, x, y, th, phi, qd0, qd1, qd2, qd3, has_qd, g0, g1, g2):
    """The pair (body, side, kind, index, float) a fired guard touches
    (:meth:`dynaclimb.model.scene.Scene.resolve`)."""
    if g0 >= BOB_WALL:
        return pen_resolve(P, E, x, y, th + phi, qd0, qd1, qd2 + qd3, has_qd, g0, g1, g2)
    return body_resolve(P, E, x, y, th, qd0, qd1, qd2, has_qd, g0, g1, g2)


@kernel
def kinematics(P, E, x, y, th, phi, qd, body, side, kind, idx, ang, J, vel, bias):
    """J (2, 4), J q_dot (2,) and J_dot q_dot (2,) of a pair in its (normal, tangential)
    frame (:meth:`dynaclimb.model.scene.Scene.kinematics`)."""
    if body >= BOB:
        pen_kinematics(P, E, x, y, th + phi, qd, body, side, kind, idx, ang, J, vel, bias)
    else:
        body_kinematics(P, E, x, y, th, qd, body, side, kind, idx, ang, J, vel, bias)


@kernel
def world_frame(P, E, x, y, th, phi, body, side, kind, idx, ang):
    """(nx, ny, tx, ty): a pair's normal (the force on the robot) and tangent."""
    if body >= BOB:
        return pen_frame(P, E, x, y, th + phi, body, side, kind, idx, ang)[:4]
    return body_frame(P, E, x, y, th, body, side, kind, idx, ang)[2:]


@kernel
def touch_point(P, x, y, th, phi, body):
    """A corner's position, or the bob's centre (m) (Scene._touch_point)."""
    if body == BOB:
        return bob_centre(P, x, y, th + phi)
    return corner_point(P, body, x, y, th)


@kernel
def segment_margin(P, E, x, y, th, phi, body, side, idx):
    """A corner or the bob on segment idx: its distance (m) from the segment's nearer
    finite end (Scene.segment_margin)."""
    px, py = touch_point(P, x, y, th, phi, body)
    return segment_margin_at(E, side, idx, px, py)


@kernel
def segment_end_pair(P, E, x, y, th, phi, body, side, idx):
    """(pair kind, index, struck) a corner or the bob sliding off segment idx's end becomes
    (Scene.segment_end_pair)."""
    px, py = touch_point(P, x, y, th, phi, body)
    return segment_end_pair_at(E, side, idx, px, py)


@kernel
def no_slip(SP, body, kind):
    """A pair that sticks or separates only: a point (a corner, a point bob) on a wall
    vertex has no direction to slide in (Scene.no_slip)."""
    return kind == VTX and (body < 4 or (body == BOB and SP[BOB_R] == 0.0))

