"""The compiled engine with finite friction, restitution and wedges, against the reference
and against the laws of contact.

The compiled engine solves the same complementarity problem as the reference (its
enumeration, compiled: simulation/compiled/complementarity.py) but integrates each mode on
its own chart -- one sticking corner in theta alone, one sliding corner in (theta, y_c), two
sticking corners with the body fixed, anything else in the full state -- and finds flight
events in closed form.  So agreement is a check of two independent solvers of one model.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings, strategies as st

from dynaclimb import simulation
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams, preset, with_overrides
from dynaclimb.trajectory import Status
from lawhelpers import (assert_same_gait_and_velocities, assert_within_reference_error, check_energy_law,
                        check_flight_laws, check_stance, contacts_of, segments)
from test_contact_cases import wedged_params

ROWS = {"mu=1": ["mu=1"], "e=0.1": ["e=0.1"], "mu=0.5, e=0.3": ["mu=0.5", "e=0.3"]}


def _params(name: str) -> ClimberParams:
    if name == "paper-experiment":
        return preset("paper-experiment")
    return with_overrides(preset("paper-sim"), ROWS[name])


@functools.lru_cache(maxsize=None)
def _pair(name: str, leaps: int, record: bool):
    p = _params(name)
    return (simulation.simulate(p, leaps=leaps, record=record, engine="compiled"),
            simulation.simulate(p, leaps=leaps, record=record, engine="reference"))


@pytest.mark.parametrize("name", list(ROWS) + ["paper-experiment"])
def test_compiled_gives_the_references_run(name):
    a, b = _pair(name, 40, False)
    assert a.stats["engine"] == "compiled" and a.stats["handovers"] == 0
    # the bouncing, sliding row's reference error grows to 3e-10 s in 40 leaps (its rtol
    # 1e-10 against 1e-12), the compiled engine's stays below 1e-11 s
    assert_within_reference_error(a, b)
    assert a.stats["painleve_fallbacks"] == b.stats["painleve_fallbacks"]
    if name != "mu=0.5, e=0.3":
        assert_same_gait_and_velocities(a, b, impulse="energy_loss")


def test_the_rows_exercise_what_they_name():
    # slides and slip events with friction, bounces with restitution, wedges in the experiment
    a = _pair("mu=1", 40, False)[0]
    assert sum(e.kind == "slip" for e in a.events) >= 10 and any(":slip" in m for m in a.modes)
    b = _pair("e=0.1", 40, False)[0]
    bounces = [e for e in b.events if e.kind == "impact" and e.mode_after == "flight"]
    assert len(bounces) >= 40
    c = _pair("paper-experiment", 40, False)[0]
    assert {e.corner for e in c.events if e.kind == "impact"} == set(model.CORNERS)


@pytest.mark.parametrize("name", list(ROWS))
def test_laws_on_compiled_samples(name):
    a, b = _pair(name, 12, True)
    assert check_flight_laws(a) > 100
    assert check_stance(a) > (10 if "e=0.3" in ROWS[name] else 50)   # that gait mostly bounces
    # energy: kinetic + potential change = motor work + friction work - impact losses
    check_energy_law(a)
    p = a.params
    mu = p.contact.mu
    for s0, s1, label in segments(a):
        for corner, wall, state in contacts_of(label):
            sign = 1.0 if wall == 0 else -1.0
            fn = sign * a.forces[s0:s1, corner, 0]
            ft = a.forces[s0:s1, corner, 1]
            assert np.all(fn >= -1e-9), "a closed contact pushes"
            if state == "stick" and math.isfinite(mu):
                assert np.all(np.abs(ft) <= mu * fn + 1e-9), "a sticking force stays in the cone"
            elif state != "stick":
                sigma = 1.0 if state == "slip+" else -1.0
                np.testing.assert_allclose(ft, -sigma * mu * fn, rtol=1e-9, atol=1e-9)
    if math.isfinite(mu):
        assert np.all(np.diff(a.friction_work) <= 1e-12), "friction only dissipates"
        assert a.friction_work[-1] < 0.0
    if "e=0.3" in ROWS[name]:
        return  # the reference's own error exceeds 1e-10 s there (test above)
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-10)
    for key, tol in (("q", 1e-8), ("qd", 1e-6), ("motor_work", 1e-6), ("friction_work", 1e-6)):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=0, atol=tol, err_msg=key)


def test_a_bounce_rebounds_by_e():
    # Newton's restitution: a corner that leaves the wall after its impact does so at -e times
    # its approach speed, and phi_dot is held by the servo
    a = _pair("e=0.1", 40, False)[0]
    r, e = a.params.robot, a.params.contact.e
    n = 0
    for ev in a.events:
        if ev.kind != "impact" or ev.mode_after != "flight":
            continue
        c = model.CORNERS.index(ev.corner)
        sign = 1.0 if ev.wall == "left" else -1.0
        J = model.corner_jacobian(np.array(ev.q_before), r, c)
        vn0 = sign * (J @ np.array(ev.qd_before))[0]
        vn1 = sign * (J @ np.array(ev.qd_after))[0]
        assert vn0 < 0.0 and vn1 == pytest.approx(-e * vn0, rel=1e-9)
        assert ev.qd_after[3] == ev.qd_before[3]
        n += 1
    assert n >= 40


@pytest.mark.parametrize("name", ["mu=1", "e=0.1", "paper-experiment"])
def test_mirror_invariance(name):
    # the mirrored drive (phase + pi) from the mirrored start climbs the mirrored gait: the
    # same event times, walls and sides swapped, x and theta negated, heights unchanged
    p = _params(name)
    m = ClimberParams.from_dict({"drive": {"phase": p.drive.phase + math.pi}}, base=p)
    a = simulation.simulate(p, leaps=20, record=False, engine="compiled")
    b = simulation.simulate(m, leaps=20, record=False, engine="compiled")
    assert len(a.events) == len(b.events) and a.status is b.status
    swap = {"left": "right", "right": "left", None: None}
    side = {"bottom-left": "bottom-right", "bottom-right": "bottom-left", "top-left": "top-right",
            "top-right": "top-left", None: None}
    for x, y in zip(a.events, b.events):
        assert (y.kind, y.corner, y.wall) == (x.kind, side[x.corner], swap[x.wall])
        assert abs(x.t - y.t) < 1e-10
        np.testing.assert_allclose(y.q_after[:3], [-x.q_after[0], x.q_after[1], -x.q_after[2]], atol=1e-9)


def test_a_weak_drive_jams_the_wedge_on_both_engines():
    p = wedged_params(1, 0.0, A=0.01)
    t_end = 3 * 2 * math.pi / p.drive.omega
    a = simulation.simulate(p, t_end=t_end, record=False, engine="compiled")
    b = simulation.simulate(p, t_end=t_end, record=False, engine="reference")
    assert a.status is b.status is Status.JAMMED and a.stats["handovers"] == 0
    assert a.message == b.message
    assert a.events[-1].t == pytest.approx(b.events[-1].t, abs=1e-12)


@pytest.mark.slow
@settings(max_examples=16, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate], suppress_health_check=[HealthCheck.too_slow])
@given(mu=st.one_of(st.just(math.inf), st.floats(0.2, 3.0)), e=st.floats(0.0, 0.5),
       A=st.floats(0.35, 0.65), omega=st.floats(55.0, 85.0), W=st.floats(0.03, 0.075),
       m_body=st.floats(0.0, 0.04), I_p=st.floats(0.0, 1e-4))
def test_property_any_contact_law(mu, e, A, omega, W, m_body, I_p):
    """Over random designs with every parameter the compiled engine adds -- friction,
    restitution, the body's and the bob's inertia -- the default engine gives the
    reference's events to 1e-9 s or, where the reference's own error is larger (rtol 1e-10
    against 1e-12), to within that error."""
    sets = [f"mu={mu!r}", f"e={e!r}", f"A={A!r}", f"omega={omega!r}", f"W={W!r}",
            f"m_body={m_body!r}", "body_com=0.0325", f"I_body={m_body * 4.85e-4!r}", f"I_p={I_p!r}"]
    p = with_overrides(preset("paper-sim"), sets)
    a = simulation.simulate(p, leaps=8, record=False)
    g = simulation.simulate(p, leaps=8, record=False, engine="reference")
    key = [(x.kind, x.corner, x.wall, x.mode_after) for x in a.events]
    if key != [(x.kind, x.corner, x.wall, x.mode_after) for x in g.events] or \
            max(abs(x.t - y.t) for x, y in zip(a.events, g.events)) >= 1e-9:
        tight = ClimberParams.from_dict({"tolerances": {"rtol": 1e-12, "atol": 1e-14}}, base=p)
        g2 = simulation.simulate(tight, leaps=8, record=False, engine="reference")
        assert key == [(x.kind, x.corner, x.wall, x.mode_after) for x in g2.events]
        own = max(abs(x.t - y.t) for x, y in zip(g.events, g2.events)) if len(g.events) == len(g2.events) \
            else math.inf
        assert max(abs(x.t - y.t) for x, y in zip(a.events, g2.events)) < 1e-9 + own
        g = g2
    assert a.status is g.status and a.stats["leaps"] == g.stats["leaps"]
