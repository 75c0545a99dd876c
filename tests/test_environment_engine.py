"""Laws of the reference engine in an environment: invariances, bookkeeping, rest.

* the parallel channel written as polylines is the default run (to 1e-12);
* a channel tilted by alpha under vertical gravity is the vertical channel under gravity
  tilted by alpha (DESIGN.md section 4): event times to 1e-10 s, the climb along the
  channel axis to 1e-12 m;
* a mirrored course gives the mirrored motion;
* energy and momentum bookkeeping at impacts on slanted segments and on pegs;
* a body resting in a V-notch holds still.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dynaclimb.environment import Environment
from dynaclimb.model import geometry as geo
from dynaclimb.model import kinematics as model
from dynaclimb.params import Contact, Drive, Start, Tolerances, preset
from dynaclimb import simulation
from dynaclimb.simulation import reference
from dynaclimb.trajectory import Status
from lawhelpers import check_energy_law


def _events(tr):
    return [(e.t, e.kind, e.corner, e.wall) for e in tr.events]


def _assert_same_events(a, b, dt):
    ea, eb = _events(a), _events(b)
    assert [x[1:] for x in ea] == [x[1:] for x in eb]
    assert max(abs(x[0] - y[0]) for x, y in zip(ea, eb)) <= dt


@pytest.mark.parametrize("name", ["paper-sim", "paper-experiment", "paper-two-point"])
def test_parallel_polylines_are_the_default_channel(name):
    p = preset(name)
    a = reference.simulate(p, leaps=6)
    b = reference.simulate(dataclasses.replace(p, environment=Environment.parallel(p.channel.d)),
                           leaps=6)
    assert a.status is b.status is Status.COMPLETED
    _assert_same_events(a, b, 1e-12)
    qa = np.array([e.q_after for e in a.events])
    qb = np.array([e.q_after for e in b.events])
    assert np.max(np.abs(qa[:, :2] - qb[:, :2])) <= 1e-12


def _tilted(d: float, alpha: float, name="tilted") -> Environment:
    """Walls x = +/-(d/2)/cos(alpha) + y tan(alpha): perpendicular width d, top toward +x."""
    h, k = 0.5 * d / math.cos(alpha), math.tan(alpha)
    return Environment(left_wall=((-h - k, -1.0), (-h + k, 1.0)),
                       right_wall=((h - k, -1.0), (h + k, 1.0)), name=name)


@pytest.mark.parametrize("alpha", [-0.08, 0.03, 0.1])
def test_tilted_channel_is_tilted_gravity(alpha):
    # at the default rtol 1e-10 the two integrations differ by the integrator's own error,
    # up to 5e-12 m in the climb over 8 leaps; at rtol 1e-12 by 1e-13 m
    p = dataclasses.replace(preset("paper-sim"), tolerances=Tolerances(rtol=1e-12, atol=1e-14))
    tilted = dataclasses.replace(p, environment=_tilted(p.channel.d, alpha), start=Start(theta=alpha))
    turned = dataclasses.replace(p, gravity=dataclasses.replace(p.gravity, direction=alpha))
    a, b = reference.simulate(tilted, leaps=8), reference.simulate(turned, leaps=8)
    assert a.status is b.status is Status.COMPLETED and a.stats["leaps"] == 8
    _assert_same_events(a, b, 1e-10)
    axis = np.array([math.sin(alpha), math.cos(alpha)])
    for ea, eb in zip(a.events, b.events):
        climb_a = model.com(np.array(ea.q_after), p.robot) @ axis
        climb_b = model.com(np.array(eb.q_after), p.robot)[1]
        assert abs(climb_a - climb_b) <= 1e-12


def _mirror_env(env: Environment) -> Environment:
    return Environment(left_wall=tuple((-x, y) for x, y in env.right_wall),
                       right_wall=tuple((-x, y) for x, y in env.left_wall),
                       pegs=tuple((-x, y, r) for x, y, r in env.pegs), name=env.name + " mirrored")


_MIRROR_BODY = {"bottom-left": "bottom-right", "bottom-right": "bottom-left", "top-left": "top-right",
                "top-right": "top-left", "left-edge": "right-edge", "right-edge": "left-edge",
                "bottom-edge": "bottom-edge", "top-edge": "top-edge", None: None}
_MIRROR_WALL = {"left": "right", "right": "left", None: None}

COURSE = Environment(left_wall=((-0.04, -1.0), (-0.04, 0.05), (-0.043, 0.12), (-0.038, 0.2),
                                (-0.045, 0.4), (-0.045, 2.0)),
                     right_wall=((0.04, -1.0), (0.04, 0.06), (0.046, 0.15), (0.041, 0.3),
                                 (0.041, 2.0)),
                     pegs=((-0.036, 0.16, 0.004), (0.035, 0.24, 0.005)), name="slants and pegs")


def test_mirrored_course_gives_the_mirrored_motion():
    p = preset("paper-sim")
    a = dataclasses.replace(p, environment=COURSE)
    b = dataclasses.replace(p, environment=_mirror_env(COURSE),
                            drive=dataclasses.replace(p.drive, phase=math.pi))
    ta, tb = reference.simulate(a, leaps=12), reference.simulate(b, leaps=12)
    assert ta.status is tb.status
    assert [(e.kind, _MIRROR_BODY[e.corner], _MIRROR_WALL[e.wall]) for e in ta.events] == \
        [(e.kind, e.corner, e.wall) for e in tb.events]
    for ea, eb in zip(ta.events, tb.events):
        assert abs(ea.t - eb.t) <= 1e-10
        qa, qb = np.array(ea.q_after), np.array(eb.q_after)
        assert np.max(np.abs(qa[:3] * [-1, 1, -1] - qb[:3])) <= 1e-9


def test_bookkeeping_on_slanted_segments_and_pegs():
    p = dataclasses.replace(preset("paper-sim"), environment=COURSE)
    tr = reference.simulate(p, leaps=12)
    labels = " ".join(tr.modes)
    assert "peg" in labels and "[seg 2]" in labels or "[seg 1]" in labels
    check_energy_law(tr)
    r = p.robot
    m = r.m_total
    single = 0
    for ev in tr.impacts():
        if "," in ev.mode_after:  # more than one contact shares the impulse
            continue
        dv = (model.com_velocity(np.array(ev.q_after), np.array(ev.qd_after), r)
              - model.com_velocity(np.array(ev.q_before), np.array(ev.qd_before), r))
        # the wall's impulse is the only external impulse: the motor's is internal
        np.testing.assert_allclose(m * dv, ev.impulse, rtol=0, atol=1e-12)
        single += 1
    assert single >= 6


def test_body_in_a_v_notch_holds_still():
    beta = 0.3  # faces leaning out by 0.3 rad, x = +/-(W/2 + y tan(beta)), over a slot
    p = preset("paper-sim")
    half = 0.5 * p.robot.W
    k = math.tan(beta)
    slot = 0.25 * half
    y_slot = (slot - half) / k
    env = Environment(left_wall=((-slot, -1.0), (-slot, y_slot), (-half - k, 1.0)),
                      right_wall=((slot, -1.0), (slot, y_slot), (half + k, 1.0)), name="V-notch")
    for contact in (Contact(), Contact(mu=0.2)):
        still = dataclasses.replace(p, environment=env, drive=Drive(A=0.0, omega=70.0),
                                    contact=contact, tolerances=Tolerances(jam_time=2.0))
        tr = reference.simulate(still, leaps=None, t_end=0.2)
        assert tr.status in (Status.JAMMED, Status.COMPLETED), tr.message
        assert np.max(np.abs(tr.q[:, :3] - tr.q[0, :3])) <= 1e-12
        assert np.max(np.abs(tr.qd[:, :3])) <= 1e-12


def _peg_course(seed: int, n: int) -> Environment:
    """Pegs on both walls (half sunk in them) and in the channel, seeded."""
    rng = np.random.default_rng(seed)
    pegs = [(float(rng.choice([-1, 1]) * rng.uniform(0.03, 0.04)), float(rng.uniform(0.08, 1.5)),
             float(rng.uniform(0.002, 0.005))) for _ in range(n)]
    return Environment(left_wall=((-0.04, -1.0), (-0.04, 3.0)), right_wall=((0.04, -1.0), (0.04, 3.0)),
                       pegs=tuple(pegs), name=f"pegs s{seed}")


def _deepest(tr) -> float:
    """The deepest penetration (m) of the body into any wall or peg over the samples."""
    from dynaclimb.model import geometry as geo
    from dynaclimb.model.scene import scene_of

    scene = scene_of(tr.params)
    worst = 0.0
    for q in tr.q:
        for P in model.corner_positions(q, tr.params.robot):
            for wall in scene.walls:
                worst = min(worst, wall.distance(P[0], P[1])[0])
        for j in scene.pegs.near(q[0], q[1], scene.size):
            C, r = scene.pegs.C[j], scene.pegs.r[j]
            d = geo.body_distance(C[0], C[1], q[0], q[1], q[2], scene.a0, scene.a1, scene.half_w)[0]
            worst = min(worst, d - r)
    return -worst


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_peg_courses_keep_the_laws(seed):
    """On pegs the body touches with corners and edges, rolls and slides off an edge's end;
    energy is booked and nothing goes into a peg or a wall beyond the penetration tolerance."""
    p = dataclasses.replace(preset("paper-sim"), environment=_peg_course(seed, 120))
    tr = reference.simulate(p, leaps=16)
    assert tr.status in (Status.COMPLETED, Status.FELL, Status.JAMMED), tr.message
    assert any("peg" in m for m in tr.modes)
    E = tr.kinetic + tr.potential
    residual = (E - E[0]) - (tr.motor_work + tr.friction_work - tr.impact_loss)
    scale = max(np.max(np.abs(tr.motor_work)), np.max(tr.kinetic))
    assert np.max(np.abs(residual)) < 1e-8 * scale
    # a contact moving from an edge onto its corner is projected onto the new pair's
    # constraint: a round-off loss of either sign, nothing more
    assert np.all(np.diff(tr.impact_loss) >= -1e-12 * scale)
    assert _deepest(tr) <= p.tolerances.penetration


def test_corner_sliding_into_a_notch_strikes_the_ledge():
    """Gravity tipped toward the left wall presses the body flat on it; with mu = 0.1 it
    slides down until its bottom-left corner runs into the concave corner of a ledge: an
    impact there (not a missed contact), the energy booked, nothing penetrated."""
    env = Environment(left_wall=((-0.033, -1.0), (-0.033, -0.04), (-0.035, -0.04), (-0.035, 1.0)),
                      right_wall=((0.05, -1.0), (0.05, 1.0)), name="notch")
    p = preset("paper-sim")
    p = dataclasses.replace(p, environment=env, contact=Contact(mu=0.1), drive=Drive(A=0.0, omega=70.0),
                            gravity=dataclasses.replace(p.gravity, direction=-0.5),
                            start=Start(x=-0.015, theta=0.0, theta_dot=0.0))
    tr = reference.simulate(p, leaps=None, t_end=0.3)
    assert tr.modes[0].startswith("two-point[bottom-left@left[seg 2]:slip-")
    hit = tr.events[0]
    assert (hit.kind, hit.corner, hit.wall) == ("impact", "bottom-left", "left")
    corner = model.corner_positions(np.array(hit.q_after), p.robot)[0]
    assert abs(corner[0] + 0.035) < 1e-9 and abs(corner[1] + 0.04) < 1e-9
    E = tr.kinetic + tr.potential
    residual = (E - E[0]) - (tr.motor_work + tr.friction_work - tr.impact_loss)
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(E - E[0]))
    assert np.all(tr.friction_work <= 1e-12)
    assert _deepest(tr) <= p.tolerances.penetration



@pytest.mark.parametrize("engine", ["reference", "compiled"])
@settings(max_examples=8, deadline=None)
@given(y_cut=st.floats(-0.3, -0.02), mu=st.sampled_from([0.05, 0.1, 0.2]),
       lean=st.floats(-1e-9, 1e-9) | st.just(0.0))
def test_a_straight_vertex_changes_nothing(engine, y_cut, mu, lean):
    """A wall cut by a vertex below which it turns by ``lean`` (rad) away from the free
    space (convex), or into it: a body pressed flat on the left wall by tipped gravity slides down over
    it as over the uncut wall.  Running straight on (a turn below STRAIGHT_TURN) it is no
    feature at all: the same events at the same times.  Otherwise the body passes it with
    no impact: bent away (convex), its edge slides on over the vertex, the top corner lifts
    off as it passes, and the body tips onto the segment below (a touchdown); bent in
    (concave), the bottom corner touches the segment below.  It falls off the bottom at
    the same instant (to 1e-9 s) either way."""
    p = preset("paper-sim")
    x = -0.035
    plain = Environment(left_wall=((x, -1.0), (x, 1.0)), right_wall=((0.05, -1.0), (0.05, 1.0)),
                        name="plain")
    # the segment the body starts on stays where it was; the one below turns by ``lean``
    cut = dataclasses.replace(plain, left_wall=((x - lean * (y_cut + 1.0), -1.0), (x, y_cut), (x, 1.0)),
                              name="cut")
    runs = []
    for env in (plain, cut):
        q = dataclasses.replace(p, environment=env, contact=Contact(mu=mu), drive=Drive(A=0.0, omega=70.0),
                                gravity=dataclasses.replace(p.gravity, direction=-0.5),
                                start=Start(x=-0.015, theta=0.0, theta_dot=0.0))
        runs.append(simulation.simulate(q, leaps=None, t_end=0.25, record=False, engine=engine))
    a, b = runs
    assert b.stats["engine"] == engine and b.stats.get("handovers", 0) == 0
    assert a.status == b.status, (a.message, b.message)
    assert all(e.kind in ("liftoff", "touchdown", "end") for e in b.events), \
        [(e.kind, e.t) for e in b.events]
    assert abs(a.events[-1].t - b.events[-1].t) <= 1e-9
    if abs(lean) < geo.STRAIGHT_TURN:
        _assert_same_events(a, b, dt=1e-12)
