"""Leap-by-leap handover between the fast and the general path gives the general path's run."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynaclimb import metrics, params
from dynaclimb.hybrid import simulate

SIM = params.preset("paper-sim")
# each lands once in its transient with a second corner within touch distance of the wall
# (a near-flat landing, which the fast path leaves to the general path), at t = 0.11, 0.15
# and 0.18 s, then settles into a regular gait; grid points of the 100 x 100 (A, omega) map
# on the edge where that happens, so the digits matter.  (The Painleve-type designs these
# tests used before now run on the fast path: tests/test_slide.py.)
FLAT = [["A=0.6676767676767676", "omega=56.464646464646464"],
        ["A=0.6757575757575758", "omega=61.313131313131315"],
        ["A=0.6717171717171717", "omega=51.61616161616162"]]


def _pair(sets, **kw):
    p = params.with_overrides(SIM, sets)
    return simulate(p, engine="general", **kw), simulate(p, **kw)


def _same_run(g, a, t_tol=1e-10):
    assert [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events] == \
        [(e.kind, e.corner, e.wall, e.mode_after) for e in g.events]
    assert max(abs(x.t - y.t) for x, y in zip(g.events, a.events)) < t_tol
    assert a.status is g.status and a.stats["leaps"] == g.stats["leaps"]
    for x, y in zip(g.events, a.events):
        np.testing.assert_allclose(y.q_after, x.q_after, atol=1e-9)
        np.testing.assert_allclose(y.qd_after, x.qd_after, atol=1e-7)


@pytest.mark.parametrize("sets", FLAT)
def test_a_handed_over_run_is_the_general_run(sets):
    g, a = _pair(sets, leaps=40, record=True)
    assert a.stats["engine"] == "fast+general" and a.stats["handovers"] >= 1
    assert "touch distance" in a.stats["fallback_reason"]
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


def test_leaps_and_events_are_counted_over_the_whole_run():
    for leaps in (3, 17):
        g, a = _pair(FLAT[0], leaps=leaps, record=False)
        _same_run(g, a)
        assert a.stats["leaps"] == leaps


def test_the_fall_is_measured_from_the_original_start():
    # this design descends 1.9 mm per leap: with a 30 mm fall distance it falls in leap 17,
    # long after the handover, on the fast path, whose own start is a landing 1.5 periods in
    g, a = _pair(FLAT[0] + ["fall_distance=0.03"], leaps=400, record=False)
    assert g.status.value == "fell" and g.stats["leaps"] == 17
    assert a.stats["handovers"] == 1
    _same_run(g, a)


def test_the_event_cap_covers_the_whole_run():
    g, a = _pair(FLAT[1] + ["max_events=30"], leaps=40, record=False)
    assert g.status.value == "max_events"
    _same_run(g, a)
    assert len(a.events) == len(g.events)


@pytest.mark.slow
@settings(max_examples=15, deadline=None, derandomize=True)
@given(A=st.floats(0.3, 0.7), omega=st.floats(50, 90), W=st.floats(0.03, 0.078),
       l_p=st.floats(0.045, 0.09), hinge=st.floats(0.0, 0.01))
def test_the_default_engine_gives_the_general_paths_run_for_any_design(A, omega, W, l_p, hinge):
    """Over random designs (a 652-design run of the same property found no mismatch), the
    default engine -- fast, fast with handovers, or general -- gives the general path's
    events, statuses and leaps, event times to 1e-9 s."""
    sets = [f"A={A!r}", f"omega={omega!r}", f"W={W!r}", f"l_p={l_p!r}", f"hinge_height={hinge!r}"]
    g, a = _pair(sets, leaps=20, record=False)
    _same_run(g, a, t_tol=1e-9)
