"""The leap stepper and the segmented drive on the engines: the open-loop steps are the
paper's run, the compiled drive is the model's, the integrated flight is the closed form,
and a changing drive gives the same leaps on the compiled engine and the reference."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dynaclimb.model import kinematics as model
from dynaclimb.model.drive import DriveSegment, from_drive, join
from dynaclimb.params import Start, preset
from dynaclimb.simulation import reference
from dynaclimb.simulation.compiled import api, kin
from dynaclimb.simulation.compiled import loop as engine
from dynaclimb.simulation.compiled.layout import INTEGRATE, pack, set_drive
from dynaclimb.simulation.compiled.stepper import LeapStepper


def _landings(tr):
    """CoM heights at the impacts that end leaps (the wall differs from the last impact's)."""
    ys, last = [], None
    for e in tr.events:
        if e.kind == "impact":
            if last is not None and e.wall != last:
                ys.append(float(model.com(np.array(e.q_after), tr.params.robot)[1]))
            last = e.wall
    return ys


@pytest.mark.parametrize("name", ["paper-sim", "paper-experiment"])
def test_open_loop_steps_are_the_papers_run(name):
    p = preset(name)
    tr = api.simulate(p, leaps=12, record=False)
    ys = _landings(tr)
    st_ = LeapStepper(p)
    first = st_.reset()
    assert first.status == "completed" and first.y_com == pytest.approx(ys[0], abs=1e-12)
    d = p.drive
    for k in range(1, 12):
        leap = st_.step(d.A, d.omega, 0.0)
        assert leap.status == "completed"
        assert leap.dy == pytest.approx(ys[k] - ys[k - 1], abs=1e-9)
    assert st_.segment == from_drive(d) and st_.handovers == 0


@settings(max_examples=30, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(30.0, 120.0), st.floats(-0.4, 0.4), st.floats(0.0, 0.3))
def test_the_compiled_drive_is_the_models(A, w, c, t):
    seg = join(from_drive(preset("paper-sim").drive), t, A=A, omega=w, offset=c)
    P = pack(preset("paper-sim"))
    set_drive(P, seg)
    for tt in t + np.linspace(-0.01, 1.2, 23) * max(seg.blend, 1e-3):
        got, want = np.array(kin.drive(P, tt)), np.array(seg.phi(tt))
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * w * w)
    assert kin.drive_jerk(P) == pytest.approx(seg.speed_bounds(), rel=1e-15)


@pytest.mark.parametrize("offset", [0.0, 0.1, -0.2])
def test_integrated_flight_is_the_closed_form(offset):
    """INTEGRATE routes flight and two-corner stances to the integrated chart: on a sine
    (with an offset, whose flight series has odd sine terms) it must give the closed forms'
    run (an independent computation of the same motion)."""
    p = preset("paper-sim")
    P = pack(p)
    set_drive(P, DriveSegment(A=p.drive.A, omega=p.drive.omega, offset=offset))
    args = (api.start_vector(p), 10, api.default_t_end(p, 10), True, False, 0, 1e5, False)
    a = engine.run(P, *args)
    P[INTEGRATE] = 1.0
    b = engine.run(P, *args)
    na, nb = a[10], b[10]
    assert na == nb and a[0] == b[0] == 0
    EA, EB = a[9][:na], b[9][:nb]
    np.testing.assert_array_equal(EA[:, 1:4], EB[:, 1:4])
    assert np.max(np.abs(EA[:, 0] - EB[:, 0])) < 1e-9
    assert np.max(np.abs(EA[:, 12:16] - EB[:, 12:16])) < 1e-8


def _ref_leap(p, state, seg):
    s = state
    start = Start(x=s[0], y=s[1], theta=s[2], x_dot=s[3], y_dot=s[4], theta_dot=s[5], t0=s[6])
    tr = reference.simulate(dataclasses.replace(p, start=start), leaps=1, record=False, drive=seg,
                            t_end=s[6] + 6 * np.pi / seg.omega)
    e = tr.events[-1]
    return tr, np.array([*e.q_after[:3], *e.qd_after[:3], e.t])


def test_a_changing_drive_gives_the_same_leaps_on_both_engines():
    p = preset("paper-sim")
    stepper = LeapStepper(p)
    leap = stepper.reset()
    state = np.array([*leap.q[:3], *leap.qd[:3], leap.t])
    plan = [(0.55, 70.0, 0.05), (0.45, 75.0, -0.05), (0.5, 65.0, 0.0), (0.6, 70.0, 0.1)]
    for A, w, c in plan:
        seg_before = stepper.segment
        leap = stepper.step(A, w, c)
        assert leap.status == "completed" and not leap.handed_over
        seg = join(seg_before, state[6], A=A, omega=w, offset=c)
        tr, ref_state = _ref_leap(p, state, seg)
        assert tr.status.value == "completed" and tr.stats["leaps"] == 1
        assert leap.t == pytest.approx(ref_state[6], abs=1e-10)
        np.testing.assert_allclose(leap.q[:3], ref_state[:3], rtol=0, atol=1e-9)
        state = np.array([*leap.q[:3], *leap.qd[:3], leap.t])


@pytest.mark.parametrize("kind", ["taper", "pegs"])
def test_a_drive_segment_on_a_course_is_the_same_in_both_engines(kind):
    """The scene engine and the reference with a segment that joins the paper's sine at
    t = 0.01 s (in flight) to another amplitude, frequency and offset: the same events, at
    the same times (the blend's end a stop of both integrations, no step across its kink)."""
    from dynaclimb.environment.courses import course
    from dynaclimb.simulation.compiled import scene

    p = dataclasses.replace(preset("paper-sim"), environment=course(kind, "moderate", 1))
    seg = join(from_drive(p.drive), 0.01, A=0.55, omega=72.0, offset=0.04)
    start = dataclasses.replace(p.start, t0=0.01, theta_dot=-p.drive.phi(0.01)[1])
    p = dataclasses.replace(p, start=start)
    a = scene.simulate(p, leaps=6, record=False, drive=seg)
    b = reference.simulate(p, leaps=6, record=False, drive=seg)
    assert a.status == b.status and a.stats["leaps"] == b.stats["leaps"] >= 4
    assert [(e.kind, e.corner, e.wall) for e in a.events] == [(e.kind, e.corner, e.wall) for e in b.events]
    assert max(abs(x.t - y.t) for x, y in zip(a.events, b.events)) < 1e-10


def test_a_body_turned_over_once_is_the_same_pose_on_a_course():
    """theta and theta + 2 pi are one pose: a course leap from a landing whose angle is
    stored a turn further gives the same landing."""
    from dynaclimb.environment.courses import course

    p = dataclasses.replace(preset("paper-sim"), environment=course("pegs", "moderate", 2))
    a, b = LeapStepper(p), LeapStepper(p)
    a.reset()
    b.reset()
    b._state[2] += 2 * np.pi
    la, lb = a.step(0.5, 70.0, 0.0), b.step(0.5, 70.0, 0.0)
    assert la.status == lb.status == "completed"
    assert la.t == pytest.approx(lb.t, abs=1e-12) and np.allclose(la.q, lb.q, rtol=0, atol=1e-12)
