"""Leap-by-leap hand-over between the compiled engine and the reference gives the reference's run.

The compiled engine hands a leap to the reference where a decision is too close to call
(simulation/compiled/reasons.py).  Such states are rare and not reproducible on demand, so
most tests here make the compiled engine report one at chosen times (``unsupported_at``):
it runs to that time and raises FastPathUnsupported with the run so far, exactly what it
does at a real one, and the hand-over must then give the reference's run.
"""

from unittest import mock

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from dynaclimb import params
from dynaclimb.analysis import metrics
from dynaclimb.model import rules
from dynaclimb.simulation import reference, simulate
from dynaclimb.simulation.compiled import api

SIM = params.preset("paper-sim")
# each meets, in the transient's first leap (t = 0.027-0.033 s), an impact of a second corner
# on the stance wall with no consistent no-slip state (a two-corner Painleve-type state), then
# settles into a period-1 gait
HANDED = [["A=0.405", "omega=61.07", "W=0.0743"], ["A=0.445", "omega=84.23", "W=0.0653"],
          ["A=0.357", "omega=88.7", "W=0.0735"]]
DESCENDING = ["A=0.341", "omega=66.18", "W=0.0737"]
STATES_AT = (0.0325, 0.2)
"""s: where the tests make the compiled engine meet a state it hands over (mid-transient and
later, inside a stance and in flight depending on the design)."""


@pytest.fixture
def unsupported_at(monkeypatch):
    """Make the compiled engine hand over at the given simulated times (each once)."""
    real = api.simulate

    def install(times):
        pending = sorted(times)

        def compiled(p, *, leaps=40, t_end=None, record=True):
            end = rules.default_t_end(p, leaps) if t_end is None else t_end
            due = [t for t in pending if p.start.t0 + 1e-12 < t < end]
            if not due:
                return real(p, leaps=leaps, t_end=t_end, record=record)
            traj = real(p, leaps=leaps, t_end=due[0], record=record)
            if traj.status.value != "completed" or traj.events[-1].t < due[0]:
                return traj  # the run ended before the state
            pending.remove(due[0])
            raise api.FastPathUnsupported(f"compiled engine unsupported at t={due[0]:.6g} s: injected",
                                          t=due[0], partial=traj)

        monkeypatch.setattr(api, "simulate", compiled)

    return install


def _pair(sets, **kw):
    p = params.with_overrides(SIM, sets)
    return simulate(p, engine="reference", **kw), simulate(p, **kw)


def _same_run(g, a, t_tol=1e-10):
    assert [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events] == \
        [(e.kind, e.corner, e.wall, e.mode_after) for e in g.events]
    assert max(abs(x.t - y.t) for x, y in zip(g.events, a.events)) < t_tol
    assert a.status is g.status and a.stats["leaps"] == g.stats["leaps"]
    if g.status.value == "completed":  # "N leaps in T s": over the whole joined run
        assert a.message == g.message
    assert a.stats["painleve_fallbacks"] == g.stats["painleve_fallbacks"]
    for x, y in zip(g.events, a.events):
        # a run's end (a fall, mid-flight) is a root of the reference's dense output to
        # its tolerance (6e-11 s off the closed-form flight's in one design at rtol 1e-10,
        # whose pendulum turns at 30 rad/s): its state differs by that time times the rates
        dt = abs(y.t - x.t) if x.kind == "end" else 0.0
        p = g.params
        acc = p.gravity.g_eff + 2 * p.drive.A * p.drive.omega ** 2  # bounds |q_ddot| in flight
        np.testing.assert_allclose(y.q_after, x.q_after, atol=1e-9 + dt * np.max(np.abs(x.qd_after)))
        np.testing.assert_allclose(y.qd_after, x.qd_after, atol=1e-7 + dt * acc)


@pytest.mark.parametrize("sets", HANDED)
def test_the_compiled_engine_models_the_two_corner_painleve_state(sets):
    # the large-mu two-contact solution (a two-point stance with one corner sliding) is
    # the compiled engine's own now: no hand-over, the reference's run
    g, a = _pair(sets, leaps=40, record=False)
    assert a.stats["engine"] == "compiled" and a.stats["handovers"] == 0
    assert any("slip" in m for m in a.modes)
    _same_run(g, a)


@pytest.mark.parametrize("sets", HANDED)
def test_a_handed_over_run_is_the_general_run(sets, unsupported_at):
    unsupported_at(STATES_AT)
    g, a = _pair(sets, leaps=40, record=True)
    assert a.stats["engine"] == "compiled+reference" and a.stats["handovers"] == 2
    assert "injected" in a.stats["fallback_reason"]
    _same_run(g, a)
    sg, sa = metrics.summarize(g), metrics.summarize(a)
    assert sa.gait == sg.gait and abs(sa.dy_leap - sg.dy_leap) < 1e-9
    # the joined samples: same grid, same modes, continuous work and loss accumulators
    assert len(a.t) == len(g.t) and np.all(np.diff(a.t) >= 0)
    np.testing.assert_allclose(a.t, g.t, atol=1e-10)
    assert [a.modes[i] for i in a.mode] == [g.modes[i] for i in g.mode]
    for key in ("motor_work", "impact_loss", "kinetic", "potential"):
        np.testing.assert_allclose(getattr(a, key), getattr(g, key), atol=1e-7, err_msg=key)
    E = a.kinetic + a.potential
    balance = (E - E[0]) - (a.motor_work + a.friction_work - a.impact_loss)
    assert np.abs(balance).max() < 1e-8


def test_leaps_and_events_are_counted_over_the_whole_run(unsupported_at):
    unsupported_at(STATES_AT)
    for leaps in (3, 17):
        g, a = _pair(HANDED[0], leaps=leaps, record=False)
        _same_run(g, a)
        assert a.stats["leaps"] == leaps


def test_the_fall_is_measured_from_the_original_start(unsupported_at):
    # this design descends: with a 30 mm fall distance it falls in leap 18, long after the
    # handover, on the compiled engine, whose own start is a landing 0.5 periods in
    unsupported_at(STATES_AT[:1])
    g, a = _pair(DESCENDING + ["fall_distance=0.03"], leaps=400, record=False)
    assert g.status.value == "fell" and g.stats["leaps"] == 18
    assert a.stats["handovers"] == 1
    _same_run(g, a)


def test_the_event_cap_covers_the_whole_run(unsupported_at):
    unsupported_at(STATES_AT)
    g, a = _pair(HANDED[1] + ["max_events=30"], leaps=40, record=False)
    assert g.status.value == "max_events"
    _same_run(g, a)
    assert len(a.events) == len(g.events)


@pytest.mark.slow
@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(A=st.floats(0.3, 0.7), omega=st.floats(50, 90), W=st.floats(0.03, 0.078),
       l_p=st.floats(0.045, 0.09), hinge=st.floats(0.0, 0.01))
@example(A=0.6740196398542543, omega=50.0, W=0.03, l_p=0.045, hinge=0.0005186622019758948)
@example(A=0.673828125, omega=50.0, W=0.03, l_p=0.045, hinge=0.00390625)
@example(A=0.65625, omega=50.0, W=0.03, l_p=0.045, hinge=0.00390625)
def test_the_default_engine_gives_the_general_paths_run_for_any_design(A, omega, W, l_p, hinge):
    """Over random designs (250-design runs of the same property: docs/compiled-engine.md), the
    default engine -- fast, fast with handovers, or general -- gives the reference's
    events, statuses and leaps, event times to 1e-9 s.

    The reference runs with a 10x finer scan for gap dips: at its default (period / 4000)
    the reference missed a corner re-touching the wall 0.59 nm deep for 11 us (A = 0.674,
    omega = 50, W = 0.03, l_p = 0.045), which the compiled engine's safe marching cannot miss.
    """
    sets = [f"A={A!r}", f"omega={omega!r}", f"W={W!r}", f"l_p={l_p!r}", f"hinge_height={hinge!r}"]
    with mock.patch.object(reference, "_DIP_GRID", 10 * reference._DIP_GRID):
        g, a = _pair(sets, leaps=20, record=False)
        try:
            _same_run(g, a, t_tol=1e-9)
        except AssertionError:
            # a disagreement counts only beyond the reference's own error: against the
            # reference at rtol 1e-12, the compiled run must be as close as the reference
            # at its default rtol 1e-10 is (irregular and falling gaits amplify it)
            tight = params.ClimberParams.from_dict({"tolerances": {"rtol": 1e-12, "atol": 1e-14}},
                                                   base=g.params)
            g2 = simulate(tight, engine="reference", leaps=20, record=False)
            own = max(abs(x.t - y.t) for x, y in zip(g.events, g2.events))
            _same_run(g2, a, t_tol=1e-9 + own)


@pytest.mark.slow
def test_the_general_path_runs_about_one_leap_per_handover(unsupported_at):
    # the compiled attempt is kept up to its last clean landing before the unsupported state
    # and the reference's window is cut at the first clean landing after it (the whole run
    # is 40 leaps, 20 periods)
    for sets in HANDED:
        unsupported_at(STATES_AT[:1])
        g, a = _pair(sets, leaps=40, record=False)
        period = 2 * np.pi / a.params.drive.omega
        assert a.stats["handovers"] == 1
        assert 0 < a.stats["reference_span"] < 1.0 * period, a.stats["reference_span"] / period
        _same_run(g, a)


def test_no_restart_where_another_corner_still_touches(unsupported_at):
    # this design wedges between the walls again and again; at some sticking landings the
    # other end of the body is still within penetration of the other wall.  A restart there
    # would make that corner a contact at the start, which the running simulation does not:
    # such landings are no cut points (measured: with them, the joined run left the general
    # path's from 0.033 s on)
    sets = ["A=0.4284355457599203", "omega=78.20137172822496", "W=0.07154868118776295",
            "l_p=0.07512632930903823", "hinge_height=0.0014072049742181391"]
    unsupported_at([0.02 * k for k in range(1, 20)])
    g, a = _pair(sets, leaps=20, record=False)
    assert a.stats["engine"] == "compiled+reference" and a.stats["handovers"] >= 3
    _same_run(g, a)
