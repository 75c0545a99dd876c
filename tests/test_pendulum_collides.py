"""Laws of the pendulum's contacts (``environment.pendulum_collides = true``): the bob (a
point or a disc of ``bob_radius``) and the rod touch walls and pegs as the body does.

* each pendulum pair's J (with its phi column) and J_dot q_dot are the derivatives of its
  gap, the tangential row the material point's velocity, by finite differences;
* without ``pendulum_collides`` the scene lists exactly the body's guards;
* in a channel too narrow for the swing the bob strikes the walls: the energy law holds,
  the wall only pushes, nothing of the pendulum goes beyond a wall by more than
  ``tolerances.penetration``; without collisions the same channel is crossed;
* the events name the bob and the rod, and they survive a save and load.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dynaclimb.analysis import crossing as cr
from dynaclimb.analysis import metrics
from dynaclimb.environment import Environment
from dynaclimb.model import contact as ct
from dynaclimb.model import kinematics as model
from dynaclimb.model import scene as sc
from dynaclimb.params import ClimberParams, preset
from dynaclimb.simulation import reference
from dynaclimb.trajectory import Status, Trajectory
from lawhelpers import check_energy_law

BOB, ROD = model.BODY_FEATURES.index("bob"), model.BODY_FEATURES.index("rod")


def test_the_pendulum_has_feature_codes_8_and_9():
    assert (BOB, ROD) == (8, 9)
    assert model.BODY_FEATURES[:8] == model.CORNERS + ("bottom-edge", "right-edge", "top-edge",
                                                       "left-edge")


# -- the pairs' kinematics ------------------------------------------------------------------

WALLS = dict(left_wall=((-0.05, -1.0), (-0.05, 0.0), (-0.03, 0.03), (-0.03, 1.0)),
             right_wall=((0.05, -1.0), (0.06, 1.0)), pegs=((0.0, 0.09, 0.006),))


def _scene(r_b: float):
    env = Environment(**WALLS, pendulum_collides=True, bob_radius=r_b)
    return sc.scene_of(ClimberParams(environment=env))


def _bob(q, l_p):
    psi = q[2] + q[3]
    return np.array([q[0] + l_p * math.sin(psi), q[1] + l_p * math.cos(psi)])


def _gap(scene, q, pair):
    """The pendulum pair's gap from first principles."""
    body, side, kind, idx = pair[:4]
    l_p, r_b = scene.robot.l_p, scene.r_bob
    B, H = _bob(q, l_p), q[:2]
    if body == BOB:
        if kind == sc.SEG:
            w = scene.walls[side]
            return float(w.N[idx] @ (B - w.V[idx])) - r_b
        C, r = np.array(scene._centre(pair)[:2]), scene._centre(pair)[2]
        return float(np.hypot(*(B - C))) - r - r_b
    C, r = np.array(scene._centre(pair)[:2]), scene._centre(pair)[2]
    psi = q[2] + q[3]
    m = np.array([math.cos(psi), -math.sin(psi)])
    side_c = pair[4] if kind == sc.VTX else math.copysign(1.0, m @ (C - H))
    return float(side_c * m @ (C - H)) - r


def _pairs():
    # bob on a slanted segment, on a convex vertex (a disc: radial), on a peg; the rod on a
    # convex vertex (its side stored in the key) and on a peg
    return [(BOB, 1, sc.SEG, 0), (BOB, 0, sc.VTX, 2), (BOB, 1, sc.PEG_KIND, 0),
            (ROD, 0, sc.VTX, 2, -1.0), (ROD, 0, sc.PEG_KIND, 0)]


def _state(u):
    q0 = np.array([0.002 * u[0], 0.002 * u[1], 0.3 * u[2], 0.4 * u[9]])  # the bob 3 cm below the peg
    qd0 = np.array([0.3 * u[3], 0.3 * u[4], 5.0 * u[5], 20.0 * u[10]])
    qdd0 = np.array([3.0 * u[6], 3.0 * u[7], 50.0 * u[8], 500.0 * u[11]])
    return q0, qd0, qdd0


@pytest.mark.parametrize("r_b", [0.0, 0.004])
@pytest.mark.parametrize("pair", _pairs())
@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12))
def test_normal_row_is_the_gaps_derivative(r_b, pair, u):
    if r_b == 0.0 and pair[0] == BOB and pair[2] == sc.VTX:
        return  # a point on a point: no gap function (the normal is fixed, as a corner's)
    scene = _scene(r_b)
    q0, qd0, qdd0 = _state(u)
    if pair[0] == ROD and pair[2] == sc.PEG_KIND:
        # in a contact the peg's centre is r off the rod's line: the side is defined
        C, psi = np.array(scene._centre(pair)[:2]), q0[2] + q0[3]
        assume(abs(np.array([math.cos(psi), -math.sin(psi)]) @ (C - q0[:2])) > 1e-3)
    J, v, bias = scene.kinematics(q0, qd0, pair)
    assert J[0, 2] == J[0, 3] and J[1, 2] == J[1, 3]  # the bob moves with psi = theta + phi
    h = 1e-5
    g = [_gap(scene, q0 + qd0 * t + 0.5 * qdd0 * t * t, pair) for t in (-h, 0.0, h)]
    rate = (g[2] - g[0]) / (2 * h)
    accel = (g[2] - 2 * g[1] + g[0]) / h**2
    assert abs(rate - v[0]) <= 1e-6 * (1 + abs(v[0]))
    assert abs(accel - (J[0] @ qdd0 + bias[0])) <= 2e-4 * (1 + abs(accel))
    _, _, nx, ny, tx, ty = scene.frame(q0, pair)
    assert abs(nx * tx + ny * ty) < 1e-15 and abs(math.hypot(nx, ny) - 1) < 1e-15
    # the tangent is the normal turned a quarter turn toward the side's "up", as the body's
    assert (tx, ty) == ((-ny, nx) if pair[1] == 0 else (ny, -nx))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12))
def test_a_discs_tangential_row_is_its_surface_points_velocity(u):
    """The disc turns with the pendulum (psi): the point of its rim that touches moves with
    the bob's centre plus psi_dot times the rim offset turned; its acceleration is J q_ddot
    + J_dot q_dot."""
    r_b = 0.004
    scene = _scene(r_b)
    pair = (BOB, 1, sc.SEG, 0)
    q0, qd0, qdd0 = _state(u)
    n = scene.walls[1].N[0]
    t_vec = np.array(scene.frame(q0, pair)[4:])

    def rim(q):  # the material point of the rim that faces the wall at q0, carried along
        psi, psi0 = q[2] + q[3], q0[2] + q0[3]
        off = -r_b * n
        c, s = math.cos(psi - psi0), math.sin(psi - psi0)
        turned = np.array([c * off[0] + s * off[1], -s * off[0] + c * off[1]])  # clockwise
        return _bob(q, scene.robot.l_p) + turned

    h = 1e-5
    P = [rim(q0 + qd0 * t + 0.5 * qdd0 * t * t) for t in (-h, 0.0, h)]
    J, v, bias = scene.kinematics(q0, qd0, pair)
    assert abs(t_vec @ (P[2] - P[0]) / (2 * h) - v[1]) <= 1e-6 * (1 + abs(v[1]))
    accel = t_vec @ (P[2] - 2 * P[1] + P[0]) / h**2
    assert abs(accel - (J[1] @ qdd0 + bias[1])) <= 2e-4 * (1 + abs(accel))


# -- the guards ------------------------------------------------------------------------

def test_without_collisions_the_scene_lists_the_bodys_guards_only():
    q = np.array([0.0, 0.03, 0.1, 0.3])
    off = sc.scene_of(ClimberParams(environment=Environment(**WALLS)))
    on = _scene(0.0)
    body = off.near_features(q)
    assert all(k[0] < sc.BOB_WALL for k in body)
    listed = on.near_features(q)
    assert listed[:len(body)] == body
    kinds = {k[0] for k in listed[len(body):]}
    assert kinds == {sc.BOB_WALL, sc.BOB_PEG, sc.ROD_VERTEX, sc.ROD_PEG}


@pytest.mark.parametrize("r_b", [0.0, 0.004])
def test_vectorised_guards_are_the_guards(r_b):
    scene = _scene(r_b)
    rng = np.random.default_rng(5)
    n = 200
    X, Y = rng.uniform(-0.02, 0.02, n), rng.uniform(-0.02, 0.12, n)
    TH, PHI = rng.uniform(-0.6, 0.6, n), rng.uniform(-1.5, 1.5, n)
    for key in scene.near_features(np.array([0.0, 0.05, 0.0, 0.0])):
        if key[0] < sc.BOB_WALL:
            continue
        many = scene.guard_values(X, Y, TH, key, PHI)
        one = [scene.guard_value(x, y, th, key, ph) for x, y, th, ph in zip(X, Y, TH, PHI)]
        np.testing.assert_allclose(many, one, rtol=0, atol=1e-15, err_msg=str(key))


def test_the_rod_guard_changes_sign_when_a_vertex_pokes_through():
    """The rod is a segment: its guard is the signed distance to the solid near the vertex,
    negative as soon as the vertex is past the rod, however the rod got there."""
    scene = _scene(0.0)
    wall = scene.walls[0]
    V, pn = np.array(wall.Vl[2]), np.array(wall.pseudo_l[2])  # the convex vertex (-0.03, 0.03)
    u = np.array([-pn[1], pn[0]])  # a rod across the vertex's pseudo-normal
    psi, l_p = math.atan2(u[0], u[1]), scene.robot.l_p
    key = (sc.ROD_VERTEX, 0, 2)

    def value(eps):  # the rod's middle eps off the vertex, along the pseudo-normal
        H = V + eps * pn - 0.5 * l_p * u
        return scene.guard_value(H[0], H[1], 0.0, key, psi)

    assert value(1e-3) == pytest.approx(1e-3, abs=1e-12)
    assert value(1e-7) > 0 > value(-1e-7)
    assert value(-1e-3) < -5e-4  # the vertex's tip a millimetre past the rod


# -- runs -------------------------------------------------------------------------------

def _narrow(collides: bool, r_b: float = 0.0, d: float = 0.075):
    env = dataclasses.replace(Environment.parallel(d, name=f"planes {d:g}"),
                              pendulum_collides=collides, bob_radius=r_b)
    return dataclasses.replace(preset("paper-sim"), environment=env)


@pytest.fixture(scope="module", params=[0.0, 0.003], ids=["point", "disc"])
def narrow_run(request):
    p = _narrow(True, request.param)
    return reference.simulate(p, leaps=16)


def test_the_bob_strikes_the_walls_of_a_narrow_channel(narrow_run):
    tr = narrow_run
    assert tr.status in (Status.COMPLETED, Status.FELL, Status.JAMMED), tr.message
    bob = [e for e in tr.events if e.corner == "bob" and e.kind == "impact"]
    assert len(bob) >= 2
    check_energy_law(tr)
    for e in bob:
        # the wall pushes the bob into the channel: +x from the left wall, -x from the right
        sign = 1.0 if e.wall == "left" else -1.0
        assert sign * e.impulse[0] >= 0.0 and abs(e.impulse[0]) > 0.0
        assert e.qd_after[3] == e.qd_before[3]  # the servo holds phi_dot through the impact
    c = cr.pendulum_crossing(tr)
    tol = tr.params.tolerances.penetration
    assert c.bob_wall_depth <= tol and c.rod_wall_depth <= tol
    assert c.bob_wall_clearance >= -tol and c.bob_crossings == 0
    assert _body_depth(tr) <= tol
    # the bob's impacts are no leaps: the run counts the body's leaps from wall to wall
    assert metrics.summarize(tr).leaps == len(metrics.leap_table(tr))
    assert all(corner != "bob" for corner in metrics.leap_table(tr)["corner"])


def test_without_collisions_the_same_channel_is_crossed():
    tr = reference.simulate(_narrow(False), leaps=16)
    c = cr.pendulum_crossing(tr)
    assert c.bob_crossings > 0 and c.bob_wall_depth > 1e-3
    assert all(e.corner not in ("bob", "rod") for e in tr.events)


def test_the_planes_as_polylines_without_collisions_are_the_default_run():
    p = preset("paper-sim")
    a = reference.simulate(p, leaps=6)
    env = dataclasses.replace(Environment.parallel(p.channel.d), pendulum_collides=False)
    b = reference.simulate(dataclasses.replace(p, environment=env), leaps=6)
    assert [(e.kind, e.corner, e.wall) for e in a.events] == [(e.kind, e.corner, e.wall) for e in b.events]
    assert max(abs(x.t - y.t) for x, y in zip(a.events, b.events)) <= 1e-12


def test_pendulum_events_are_saved_and_loaded(narrow_run, tmp_path):
    narrow_run.save(tmp_path / "t.npz")
    back = Trajectory.load(tmp_path / "t.npz")
    assert [(e.kind, e.corner, e.wall) for e in back.events] == \
        [(e.kind, e.corner, e.wall) for e in narrow_run.events]
    assert "bob" in {e.corner for e in back.events}
    assert np.array_equal(back.q, narrow_run.q)


def test_a_mirrored_narrow_channel_gives_the_mirrored_motion():
    p = _narrow(True, 0.003)
    q = dataclasses.replace(p, drive=dataclasses.replace(p.drive, phase=math.pi))
    a, b = reference.simulate(p, leaps=8), reference.simulate(q, leaps=8)
    flip = {"left": "right", "right": "left", None: None}
    body = {"bottom-left": "bottom-right", "bottom-right": "bottom-left", "top-left": "top-right",
            "top-right": "top-left", "bob": "bob", "rod": "rod", None: None}
    assert [(e.kind, body[e.corner], flip[e.wall]) for e in a.events] == \
        [(e.kind, e.corner, e.wall) for e in b.events]
    for x, y in zip(a.events, b.events):
        assert abs(x.t - y.t) <= 1e-9


def _rod_course(kind: str, r_b: float):
    """A robot thrown spinning (theta_dot = 0 at the start: the pendulum turns in space) in a
    wide channel, with a peg or the tip of a wall's spike where the rod's point 4 cm from
    the hinge is when the pendulum's absolute angle reaches 0.8 rad: the rod strikes it."""
    from dynaclimb.params import Drive, Start

    wide = Environment.parallel(0.3, name="wide")
    base = dataclasses.replace(preset("paper-sim"), drive=Drive(A=1.0, omega=40.0),
                               start=Start(theta_dot=0.0),
                               environment=dataclasses.replace(wide, pendulum_collides=True,
                                                               bob_radius=r_b))
    free = reference.simulate(base, leaps=None, t_end=0.03)
    i = int(np.argmin(np.abs(free.q[:, 2] + free.q[:, 3] - 0.8)))
    psi = free.q[i, 2] + free.q[i, 3]
    P = free.q[i, :2] + 0.04 * np.array([math.sin(psi), math.cos(psi)])
    if kind == "peg":
        env = dataclasses.replace(base.environment, pegs=((float(P[0]), float(P[1]), 0.002),),
                                  name="peg")
    else:
        env = dataclasses.replace(base.environment, name="spike", right_wall=(
            (0.15, -1.0), (0.15, P[1] - 0.03), (float(P[0]), float(P[1])), (0.15, P[1] + 0.03),
            (0.15, 1.0)))
    return dataclasses.replace(base, environment=env)


@pytest.mark.parametrize("kind", ["peg", "spike"])
@pytest.mark.parametrize("r_b", [0.0, 0.003])
def test_the_rod_strikes_a_peg_and_a_vertex(kind, r_b):
    p = _rod_course(kind, r_b)
    tr = reference.simulate(p, leaps=None, t_end=0.08)
    assert tr.status is Status.COMPLETED, tr.message
    hit = next(e for e in tr.events if e.kind == "impact")
    assert hit.corner == "rod" and any(m.startswith("stance[rod@") for m in tr.modes)
    check_energy_law(tr)
    # the impulse pushes the rod away from what it struck, perpendicular to the rod
    q = np.array(hit.q_before)
    psi = q[2] + q[3]
    m = np.array([math.cos(psi), -math.sin(psi)])
    C = np.array(p.environment.pegs[0][:2] if kind == "peg" else p.environment.right_wall[2])
    away = -math.copysign(1.0, m @ (C - q[:2])) * m
    assert np.array(hit.impulse) @ away > 0.0
    c = cr.pendulum_crossing(tr)
    tol = p.tolerances.penetration
    assert max(c.bob_wall_depth, c.rod_wall_depth, c.bob_peg_depth, c.rod_peg_depth) <= tol
    assert c.rod_time_beyond == 0.0 and c.bob_time_beyond == 0.0
    assert _body_depth(tr) <= tol


def _body_depth(tr) -> float:
    """The deepest penetration (m) of the body's corners into a wall or a peg."""
    scene = sc.scene_of(tr.params)
    worst = 0.0
    for q in tr.q:
        for P in model.corner_positions(q, tr.params.robot):
            worst = min(worst, *(w.distance(P[0], P[1])[0] for w in scene.walls))
            for (cx, cy), r in zip(scene.pegs.C, scene.pegs.r):
                worst = min(worst, math.hypot(P[0] - cx, P[1] - cy) - r)
    return -worst


def test_the_compiled_engine_models_the_pendulums_contacts():
    """simulate takes a colliding pendulum's run to the compiled scene engine, "auto" and
    "compiled" alike (tests/test_compiled_pendulum.py compares it with the reference)."""
    from dynaclimb import simulation

    p = _narrow(True)
    for engine in ("auto", "compiled"):
        tr = simulation.simulate(p, leaps=2, record=False, engine=engine)
        assert tr.stats["engine"] == "compiled" and tr.stats.get("fallback_reason") is None
    assert simulation.simulate(p, leaps=2, record=False, engine="reference").stats["engine"] == "reference"


def test_a_contact_at_the_end_of_its_feature_hands_over():
    """A bob sliding to its segment's end sits on the convex vertex there (or strikes the
    next segment past a concave one); a foot sliding along the rod to the bob's end becomes
    the bob's contact on the same feature, and to the hinge's end leaves the rod."""
    from dynaclimb.model.contact import ContactPoint
    from dynaclimb.model.scene_modes import SceneModes

    for r_b in (0.0, 0.004):
        env = Environment(**WALLS, pendulum_collides=True, bob_radius=r_b)
        sim = SceneModes(ClimberParams(environment=env))
        scene = sim.scene
        wall = scene.walls[0]
        l_p = scene.robot.l_p
        # the bob's centre r_b off the slanted segment 1, at its top end (vertex 2, convex)
        V, n = np.array(wall.V[2]), np.array(wall.N[1])
        psi = -0.9
        B = V + r_b * n
        H = B - l_p * np.array([math.sin(psi), math.cos(psi)])
        q = np.array([H[0], H[1], 0.0, psi])
        bob_seg = (BOB, 0, sc.SEG, 1)
        assert abs(scene.segment_margin(q, bob_seg)) < 1e-12
        new, struck = sim.changed_pair(q, ContactPoint(BOB, 0, ct.SLIP_UP, (sc.SEG, 1)), "segment_end")
        assert new[:4] == (BOB, 0, sc.VTX, 2) and not struck
        # its bottom end (vertex 1) is concave: the bob strikes segment 0
        V1 = np.array(wall.V[1])
        H1 = V1 + r_b * n - l_p * np.array([math.sin(psi), math.cos(psi)])
        new, struck = scene.segment_end_pair(np.array([H1[0], H1[1], 0.0, psi]), bob_seg)
        assert new == (BOB, 0, sc.SEG, 0) and struck
    # the rod on the peg, its foot at the bob's end and at the hinge's
    scene = _scene(0.0)
    C = np.array(scene.pegs.C[0])
    r = scene.pegs.r[0]
    for s_foot, becomes_bob in ((scene.robot.l_p - sc.ROD_END_MARGIN, True), (0.0, False)):
        psi = 0.3
        u, m = np.array([math.sin(psi), math.cos(psi)]), np.array([math.cos(psi), -math.sin(psi)])
        H = C - r * m - s_foot * u
        q = np.array([H[0], H[1], 0.0, psi])
        pair = (ROD, 1, sc.PEG_KIND, 0)
        assert abs(scene.rod_margin(q, pair)) < 1e-12
        new = scene.rod_end_pair(q, pair)
        assert (new is not None and new[0] == BOB and new[2:4] == (sc.PEG_KIND, 0)) if becomes_bob \
            else new is None
