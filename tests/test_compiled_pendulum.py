"""The compiled scene engine with the pendulum's contacts (``environment.pendulum_collides``)
against the reference.

* its pendulum guards, near features, resolved pairs, pair kinematics (the phi column
  included) and rod/segment hand-overs are the model's (model/scene.py);
* in a channel too narrow for the swing (the bob strikes the walls), with friction, on
  pegs placed where the bob and the rod strike them, where the rod strikes a peg or a
  spike, and on seeded courses, with a point bob and a disc, the event sequence (kind,
  body feature, wall, mode after) and the modes visited are the reference's, the event
  times agree to 1e-10 s, and the run never falls back to the reference;
* the energy law holds on its samples.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from dynaclimb import simulation
from dynaclimb.environment import Environment, generators
from dynaclimb.environment.courses import course
from dynaclimb.model import scene as sc
from dynaclimb.params import ClimberParams, Contact, preset
from dynaclimb.simulation import reference
from dynaclimb.simulation.compiled.layout import pack
from dynaclimb.simulation.compiled.scene import geometry as cgeo
from dynaclimb.simulation.compiled.scene import pairs as cpairs
from dynaclimb.simulation.compiled.scene import pendulum as cpen
from dynaclimb.simulation.compiled.scene.pack import pack_scene
from dynaclimb.trajectory import Status
from lawhelpers import check_energy_law, flight_step
from test_pendulum_collides import WALLS, _rod_course

PENDULUM_BODIES = ("bob", "rod")


# -- the kernels against model/scene.py ------------------------------------------------------

def _g3(key):
    return tuple(key) + (-1,) * (3 - len(key))


def _same_pair(got, pair):
    assert tuple(int(v) for v in got[:4]) == pair[:4]
    ref = pair[4] if len(pair) > 4 else math.nan
    assert (math.isnan(got[4]) and math.isnan(ref)) or got[4] == pytest.approx(ref, abs=1e-14)


def _kinematics_agree(P, E, sc_, q, qd, pair):
    ang = pair[4] if len(pair) > 4 else math.nan
    J, v, b = sc_.kinematics(q, qd, pair)
    Jc, vc, bc = np.empty((2, 4)), np.empty(2), np.empty(2)
    cpairs.kinematics(P, E, *q, qd, *pair[:4], ang, Jc, vc, bc)
    np.testing.assert_allclose(Jc, J, rtol=0, atol=1e-14)
    np.testing.assert_allclose(vc, v, rtol=0, atol=1e-13)
    np.testing.assert_allclose(bc, b, rtol=0, atol=1e-11 * (1 + np.max(np.abs(b))))
    nx, ny, tx, ty = cpairs.world_frame(P, E, *q, *pair[:4], ang)
    np.testing.assert_allclose((nx, ny, tx, ty), sc_.frame(q, pair)[2:], rtol=0, atol=1e-15)


def _hand_overs_agree(P, E, sc_, q, pair):
    ang = pair[4] if len(pair) > 4 else math.nan
    psi = q[2] + q[3]
    if pair[0] == sc.ROD:
        assert cpen.rod_margin(P, E, q[0], q[1], psi, *pair[1:4]) == pytest.approx(
            sc_.rod_margin(q, pair), abs=1e-15)
        new = sc_.rod_end_pair(q, pair)
        got = cpen.rod_end_pair(P, E, q[0], q[1], psi, *pair[1:4], ang)
        if new is None:
            assert got[0] == cpen.NO_PAIR
        else:
            _same_pair(got, new)
    elif pair[2] == sc.SEG:
        assert cpairs.segment_margin(P, E, *q, pair[0], pair[1], pair[3]) == pytest.approx(
            sc_.segment_margin(q, pair), abs=1e-15)
        kind, idx, struck = cpairs.segment_end_pair(P, E, *q, pair[0], pair[1], pair[3])
        new, ref_struck = sc_.segment_end_pair(q, pair)
        assert (int(kind), int(idx), bool(struck)) == (new[2], new[3], ref_struck)


@pytest.mark.parametrize("r_b", [0.0, 0.004])
def test_pendulum_guards_and_pairs_are_the_models(r_b):
    env = Environment(**WALLS, pendulum_collides=True, bob_radius=r_b)
    p = ClimberParams(environment=env)
    sc_ = sc.scene_of(p)
    P, E = pack(p), pack_scene(p)
    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(150):
        q = np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.03, 0.1), rng.uniform(-0.6, 0.6),
                      rng.uniform(-1.5, 1.5)])
        qd = rng.normal(size=4) * (0.3, 0.3, 5.0, 20.0)
        near = sc_.near_features(q)
        mine = [tuple(int(v) for v in k) for k in cgeo.near_features(E, q[0], q[1])]
        mine += [tuple(int(v) for v in k) for k in cpen.near_features(P, E, q[0], q[1])]
        assert [_g3(k) for k in near] == mine
        for key in near:
            if key[0] < sc.BOB_WALL:
                continue
            assert cpairs.guard_value(P, E, *q, *_g3(key)) == pytest.approx(
                sc_.guard_value(q[0], q[1], q[2], key, q[3]), abs=1e-15)
            pair = sc_.resolve(q, key, qd)
            _same_pair(cpairs.resolve(P, E, *q, *qd, True, *_g3(key)), pair)
            _same_pair(cpairs.resolve(P, E, *q, 0.0, 0.0, 0.0, 0.0, False, *_g3(key)), sc_.resolve(q, key))
            if pair[0] == sc.ROD and pair[2] == sc.PEG_KIND:
                C = sc_.pegs.C[pair[3]]
                psi = q[2] + q[3]
                if abs(math.cos(psi) * (C[0] - q[0]) - math.sin(psi) * (C[1] - q[1])) < 1e-9:
                    continue  # the peg's centre on the rod's line: its side is undefined
            _kinematics_agree(P, E, sc_, q, qd, pair)
            _hand_overs_agree(P, E, sc_, q, pair)
            seen.add(pair[:1] + pair[2:3])
    # every kind of pendulum pair was met
    assert seen >= {(sc.BOB, sc.SEG), (sc.BOB, sc.VTX), (sc.BOB, sc.PEG_KIND), (sc.ROD, sc.VTX),
                    (sc.ROD, sc.PEG_KIND)}


def test_the_hand_over_states_are_the_models():
    """The states of test_pendulum_collides' hand-over test: a bob at its segment's ends, a
    foot at the rod's ends."""
    for r_b in (0.0, 0.004):
        env = Environment(**WALLS, pendulum_collides=True, bob_radius=r_b)
        p = ClimberParams(environment=env)
        sc_, P, E = sc.scene_of(p), pack(p), pack_scene(p)
        wall, l_p = sc_.walls[0], sc_.robot.l_p
        psi = -0.9
        u = np.array([math.sin(psi), math.cos(psi)])
        for v in (1, 2):
            H = np.array(wall.V[v]) + r_b * np.array(wall.N[1]) - l_p * u
            _hand_overs_agree(P, E, sc_, np.array([H[0], H[1], 0.0, psi]), (sc.BOB, 0, sc.SEG, 1))
        C, r = np.array(sc_.pegs.C[0]), sc_.pegs.r[0]
        psi = 0.3
        u, m = np.array([math.sin(psi), math.cos(psi)]), np.array([math.cos(psi), -math.sin(psi)])
        for s_foot in (l_p - sc.ROD_END_MARGIN, 0.0, 0.5 * l_p):
            H = C - r * m - s_foot * u
            _hand_overs_agree(P, E, sc_, np.array([H[0], H[1], 0.0, psi]), (sc.ROD, 1, sc.PEG_KIND, 0))


# -- the laws the guard culling and the dip scan rest on -------------------------------------

def _pendulum_points(p, q):
    """The hinge and the bob's centre: every point of the rod moves by no more than the
    farther of them (its displacement is affine along the rod), and the bob's guards
    follow its centre."""
    psi, l_p = q[2] + q[3], p.robot.l_p
    return [(q[0], q[1]), (q[0] + l_p * math.sin(psi), q[1] + l_p * math.cos(psi))]


@pytest.mark.parametrize("r_b", [0.0, 0.004])
@settings(max_examples=40, deadline=None)
@given(x=st.floats(-0.015, 0.015), y=st.floats(-0.03, 0.1), th=st.floats(-0.6, 0.6),
       phi=st.floats(-1.5, 1.5), dx=st.floats(-2e-3, 2e-3), dy=st.floats(-2e-3, 2e-3),
       dth=st.floats(-0.05, 0.05), dphi=st.floats(-0.05, 0.05))
def test_pendulum_guards_fall_no_faster_than_its_points_move(r_b, x, y, th, phi, dx, dy, dth, dphi):
    """A pendulum gap guard clear of its feature drops by no more than the farthest the rod
    or the bob's centre moved: a step or grid point whose bound it exceeds cannot cross
    zero (segment._point_speed covers the pendulum's points)."""
    env = Environment(**WALLS, pendulum_collides=True, bob_radius=r_b)
    p = ClimberParams(environment=env)
    P, E = pack(p), pack_scene(p)
    q1, q2 = (x, y, th, phi), (x + dx, y + dy, th + dth, phi + dphi)
    moved = max(math.hypot(a[0] - b[0], a[1] - b[1])
                for a, b in zip(_pendulum_points(p, q1), _pendulum_points(p, q2)))
    for g in cpen.near_features(P, E, x, y):
        g1, g2 = cpairs.guard_value(P, E, *q1, *g), cpairs.guard_value(P, E, *q2, *g)
        if g1 >= 0.0:
            assert g2 >= g1 - moved * (1 + 1e-9) - 1e-15, (g, g1, g2, moved)


@settings(max_examples=30, deadline=None)
@given(t=st.floats(0.0, 0.2), thd=st.floats(-40.0, 40.0), vx=st.floats(-1.5, 1.5), vy=st.floats(-1.5, 1.5),
       th=st.floats(-0.4, 0.4), h=st.floats(1e-4, 8e-3), r_b=st.sampled_from([0.0, 0.004]))
def test_a_steps_travel_bounds_the_pendulums_motion(t, thd, vx, vy, th, h, r_b):
    """The step's travel bound with the pendulum colliding is at least how far the rod's
    ends and the bob's rim move over the step (a fine integration of the same flight)."""
    p = _narrow(r_b, d=0.3)
    y0 = np.array([0.0, 0.1, th, vx, vy, thd, 0.0, 0.0])
    bound, fine = flight_step(p, t, y0, h, math.inf)

    def points(tt, s):
        q = (s[0], s[1], s[2], p.drive.phi(tt)[0])
        return np.array(_pendulum_points(p, q)), q[2] + q[3]

    start, psi0 = points(t, y0)
    moved = 0.0
    for tt in np.linspace(t, t + h, 201):
        now, psi = points(tt, fine.sol(tt))
        # a point of the bob's rim moves with its centre and turns with psi about it
        moved = max(moved, float(np.max(np.hypot(*(now - start).T))) + r_b * abs(psi - psi0))
    assert moved <= bound, (moved, bound)


# -- runs against the reference --------------------------------------------------------------

def _assert_same(p, leaps=10, t_end=None, pendulum_events=1, seeded=False, dt=1e-10):
    """The compiled run of p (no fallback) is the reference's, event for event; returns
    (the largest event-time difference, the number of events compared).  ``seeded``: a
    random design may meet a state too close to call (a gap within rules.TOUCH_BAND at an
    impact, seed 76 of the struck pegs at mu 0.3); its run is then the reference's, with
    the reason in one line, as simulate documents.  ``dt`` (s): the largest event-time
    difference allowed (and 100 dt in the poses after the events, m and rad)."""
    a = simulation.simulate(p, leaps=leaps, t_end=t_end, record=False, engine="compiled")
    b = reference.simulate(p, leaps=leaps, t_end=t_end, record=False)
    why = a.stats.get("fallback_reason")
    if seeded and why:
        assert a.stats["engine"] == "reference" and "\n" not in why
        assert [(e.kind, e.t) for e in a.events] == [(e.kind, e.t) for e in b.events]
        return 0.0, len(a.events)
    assert a.stats["engine"] == "compiled" and why is None
    assert a.status == b.status, (a.message, b.message)
    assert a.stats["leaps"] == b.stats["leaps"]
    ka = [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events]
    kb = [(e.kind, e.corner, e.wall, e.mode_after) for e in b.events]
    assert ka == kb
    assert a.modes == b.modes  # the hand-overs within a contact (no events) too
    worst = max(abs(x.t - y.t) for x, y in zip(a.events, b.events))
    if seeded and worst > dt:
        # an ill-conditioned event (a grazing touchdown): the engines may part there by what
        # the reference alone moves between its tolerances and tighter ones
        pt = dataclasses.replace(p, tolerances=dataclasses.replace(p.tolerances, rtol=1e-12, atol=1e-14))
        c = reference.simulate(pt, leaps=leaps, t_end=t_end, record=False)
        assert [(e.kind, e.corner) for e in c.events] == [(e.kind, e.corner) for e in b.events]
        for x, y, z in zip(a.events, b.events, c.events):
            assert abs(x.t - y.t) <= dt + 2.0 * abs(y.t - z.t), (x.t, y.t, z.t)
        return worst, len(ka)
    assert worst <= dt, worst
    qa, qb = np.array([e.q_after for e in a.events]), np.array([e.q_after for e in b.events])
    assert np.max(np.abs(qa - qb)) < 100.0 * dt  # m and rad: rates of tens a second times dt
    assert sum(e.corner in PENDULUM_BODIES for e in b.events) >= pendulum_events
    return worst, len(ka)


def _narrow(r_b: float, d: float = 0.075, mu: float = math.inf):
    env = dataclasses.replace(Environment.parallel(d, name=f"planes {d:g}"), pendulum_collides=True,
                              bob_radius=r_b)
    return dataclasses.replace(preset("paper-sim"), environment=env, contact=Contact(mu=mu))


def _struck_pegs(seed: int, r_b: float, n: int = 16):
    """paper-sim's channel with pegs of 4 mm within 20 mm of the walls, where the swinging
    bob (and sometimes the rod) strikes them."""
    env = dataclasses.replace(Environment.parallel(0.08, name="planes"), pendulum_collides=True,
                              bob_radius=r_b)
    env = generators.random_pegs(env, seed, n, 0.004, (0.1, 0.6), band=0.02, min_gap=0.002)
    return dataclasses.replace(preset("paper-sim"), environment=env)


_SWING: dict = {}


def _swing():
    """paper-sim's free swing in its channel (the pendulum touching nothing): the hinge,
    theta and the pendulum's absolute angle at each sample after the first leap."""
    if not _SWING:
        tr = simulation.simulate(_narrow(0.0, d=0.08), leaps=12, engine="compiled")
        keep = tr.t > 0.1
        _SWING.update(H=tr.q[keep, :2], theta=tr.q[keep, 2], psi=tr.q[keep, 2] + tr.q[keep, 3])
    return _SWING


def _pegs_on_the_swing(seed: int, r_b: float, on: str, n: int = 8, r: float = 0.002):
    """paper-sim's channel with n pegs where the free swing puts the bob's centre (on =
    "bob") or a point 75-95 % along the rod (on = "rod") at random samples where that point
    is outside the body (the rod sticks out of it only near its end): the pendulum strikes
    the first of them at least.  Pegs keep 1 mm from the walls, each other, the body's
    start and the sample's body."""
    from dynaclimb.model.geometry import body_distance

    sw = _swing()
    rng = np.random.default_rng(seed)
    robot = preset("paper-sim").robot
    a0, a1, half_w = -robot.hinge_height, robot.L - robot.hinge_height, 0.5 * robot.W
    pegs: list[tuple] = []
    for k in rng.integers(0, len(sw["psi"]), 50 * n):
        s = robot.l_p if on == "bob" else rng.uniform(0.75, 0.95) * robot.l_p
        (hx, hy), th, psi = sw["H"][k], sw["theta"][k], sw["psi"][k]
        x, y = hx + s * math.sin(psi), hy + s * math.cos(psi)
        clear = r + 0.001
        if (abs(x) < 0.04 - clear and body_distance(x, y, hx, hy, th, a0, a1, half_w)[0] > clear
                and body_distance(x, y, 0.0, 0.0, 0.0, a0, a1, half_w)[0] > clear
                and math.hypot(x, y - robot.l_p) > clear + r_b
                and all(math.hypot(x - px, y - py) > 2 * r + 0.001 for px, py, _ in pegs)):
            pegs.append((float(x), float(y), r))
        if len(pegs) == n:
            break
    env = Environment(left_wall=((-0.04, -1.0), (-0.04, 1.0)), right_wall=((0.04, -1.0), (0.04, 1.0)),
                      pegs=tuple(pegs), pendulum_collides=True, bob_radius=r_b, name=f"swing-{on}-s{seed}")
    return dataclasses.replace(preset("paper-sim"), environment=env)


@pytest.mark.parametrize("r_b", [0.0, 0.003])
def test_a_narrow_channel_agrees_with_the_reference(r_b):
    _assert_same(_narrow(r_b), pendulum_events=5)


@pytest.mark.slow
def test_a_narrow_channel_with_friction_agrees_with_the_reference():
    _assert_same(_narrow(0.003, mu=0.5), pendulum_events=5)


@pytest.mark.slow
def test_random_pegs_struck_by_a_disc_bob_agree_with_the_reference():
    _assert_same(_struck_pegs(2, 0.003), pendulum_events=5)


def test_pegs_on_the_swing_agree_with_the_reference():
    """The bob strikes a peg, then the rod strikes another and holds it."""
    _assert_same(_pegs_on_the_swing(0, 0.0, "bob"), pendulum_events=2)


@pytest.mark.slow
@pytest.mark.parametrize("on,seed,r_b", [("bob", 2, 0.0), ("rod", 3, 0.003)])
def test_more_pegs_on_the_swing_agree_with_the_reference(on, seed, r_b):
    _assert_same(_pegs_on_the_swing(seed, r_b, on), pendulum_events=2)


@pytest.mark.parametrize("kind,r_b", [("peg", 0.0), ("spike", 0.003)])
def test_the_rod_strikes_a_peg_and_a_vertex_as_on_the_reference(kind, r_b):
    _assert_same(_rod_course(kind, r_b), leaps=None, t_end=0.08)


def test_energy_law_on_a_compiled_narrow_channel():
    tr = simulation.simulate(_narrow(0.003), leaps=10, engine="compiled")
    assert tr.stats["engine"] == "compiled" and tr.status is Status.COMPLETED
    assert any(e.corner == "bob" for e in tr.events)
    check_energy_law(tr)


_SEEDED_LEAPS = 12
"""Leaps of the seeded comparisons: on pegs the body strikes with its edges, and with finite
friction, the two engines' round-off grows by about ten a leap (without the pendulum's
contacts as with them: struck pegs seed 13 at mu 0.3 has no pendulum event and its event
times part by 6e-9 s at 20 leaps), so 1e-10 s holds over a dozen leaps, not twenty.  Some
random designs are far more sensitive: seed 5023 with a 6 mm bob at mu 0.6 parts by 4.6e-10 s
at its 53rd event of 59, where the reference alone at rtol 1e-12 instead of 1e-10 already
differs by 3e-5 s and then takes other events; the seeded comparisons therefore allow
_SEEDED_DT.  A grazing event is ill-conditioned: seed 2484 at mu 0.6 parts by 1.8e-9 s at
its 46th event of 193, a touchdown where the reference alone moves by 1.7e-9 s between rtol
1e-10 and 1e-12 (and by 1e-10 s after it); where _SEEDED_DT does not hold, each event may
part by _SEEDED_DT plus twice what the reference moves there."""

_SEEDED_DT = 1e-9
"""s: the event-time agreement the seeded comparisons ask for (see _SEEDED_LEAPS)."""


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), r_b=st.sampled_from([0.0, 0.003, 0.006]),
       mu=st.sampled_from([math.inf, 0.3, 0.6]))
@example(seed=5023, r_b=0.006, mu=0.6)
@example(seed=2484, r_b=0.0, mu=0.6)
def test_seeded_struck_pegs_agree_with_the_reference(seed, r_b, mu):
    p = dataclasses.replace(_struck_pegs(seed, r_b), contact=Contact(mu=mu))
    _assert_same(p, leaps=_SEEDED_LEAPS, pendulum_events=0, seeded=True, dt=_SEEDED_DT)


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), on=st.sampled_from(["bob", "rod"]), r_b=st.sampled_from([0.0, 0.003]))
def test_seeded_pegs_on_the_swing_agree_with_the_reference(seed, on, r_b):
    _assert_same(_pegs_on_the_swing(seed, r_b, on), leaps=_SEEDED_LEAPS, pendulum_events=0,
                 seeded=True, dt=_SEEDED_DT)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["taper", "steps", "pegs", "tilt", "mixed"])
@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 10_000), tier=st.sampled_from(["easy", "moderate", "hard"]),
       r_b=st.sampled_from([0.0, 0.003, 0.006]))
def test_seeded_courses_with_the_pendulum_colliding_agree(kind, seed, tier, r_b):
    # unbounded friction, as test_compiled_scene's courses: with finite friction a corner
    # sliding down to a course's collinear vertex at FLAT_BELOW can re-fire its segment's
    # end at the same instant (pegs-hard-3404 at mu 0.3), which both engines end as
    # inconsistent (test_compiled_scene), with or without the pendulum's contacts
    env = dataclasses.replace(course(kind, tier, seed), pendulum_collides=True, bob_radius=r_b)
    _assert_same(dataclasses.replace(preset("paper-sim"), environment=env), leaps=_SEEDED_LEAPS,
                 pendulum_events=0, seeded=True, dt=_SEEDED_DT)


@pytest.mark.slow
@pytest.mark.parametrize("r_b", [0.0, 0.003])
def test_a_longer_narrow_run_agrees_with_the_reference(r_b):
    _assert_same(_narrow(r_b), leaps=40, pendulum_events=20)
