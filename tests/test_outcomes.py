"""Physical outcomes end a run with a status and a message, never an exception or a hang."""

import math

import pytest

from dynaclimb import params
from dynaclimb import simulation
from dynaclimb.analysis import metrics
from dynaclimb.trajectory import Status


def run(*sets, leaps=40):
    p = params.with_overrides(params.preset("paper-sim"), list(sets))
    traj = simulation.simulate(p, leaps=leaps, record=False)
    return traj, metrics.summarize(traj)


def test_weak_drive_falls():
    traj, s = run("A=0.05")
    assert traj.status is Status.FELL and s.gait == "falling"
    assert "fell" in traj.message
    # it fell freely: from rest, g t^2 / 2 = fall_distance at the end (the CoM starts at rest)
    t = traj.events[-1].t
    assert 0.5 * 9.807 * t**2 == pytest.approx(0.1, rel=0.5)


def test_channel_top_ends_the_run():
    traj, s = run("height=0.1")
    assert traj.status is Status.LEFT_CHANNEL and "top" in traj.message


def test_fast_rebounds_are_chattering():
    # bouncy walls (e = 0.95): a rebounding corner hits again and again; with a window of
    # 0.05 s and 5 events the detector must end the run as chattering before any fall
    traj, s = run("e=0.95", "chatter_impacts=5", "chatter_window=0.05")
    assert traj.status is Status.CHATTERING and s.gait == "chattering"
    times = [e.t for e in traj.events if e.kind in ("impact", "touchdown", "liftoff")]
    assert times[-1] - times[-5] < 0.05


def test_max_events_stops_the_run():
    traj, _ = run("max_events=7")
    assert traj.status is Status.MAX_EVENTS and len(traj.events) <= 8


def test_every_status_has_a_sentence():
    for status in Status:
        assert status.describe() and "\n" not in status.describe()


def test_low_friction_gait_is_reported_not_raised():
    traj, s = run("mu=0.5")
    assert traj.status is Status.COMPLETED
    assert any("slip" in e.mode_after for e in traj.events), "mu below mu_required must slip"
    assert s.gait in ("irregular",) or s.gait.startswith("period-")
    assert math.isfinite(traj.events[-1].t)


def test_small_restitution_bounces_settle_into_stance():
    # e = 0.1: each corner bounces in a geometric (Zeno) series; below zeno_velocity the
    # series ends in stance.  An earlier margin/threshold mismatch made it chatter forever.
    p = params.with_overrides(params.preset("paper-sim"), ["e=0.1"])
    traj = simulation.simulate(p, leaps=30)
    s = metrics.summarize(traj)
    assert traj.status is Status.COMPLETED and s.gait == "period-1 climbing", traj.message
    from dynaclimb.model import kinematics as model
    for k in range(len(traj.t)):
        label = traj.modes[traj.mode[k]]
        if label.startswith("stance"):
            corner = [i for i in range(4) if traj.forces[k, i].any()]
            for c in corner:
                xc = model.corner_positions(traj.q[k], p.robot)[c, 0]
                assert abs(abs(xc) - p.channel.d / 2) < 1e-8, "a settled corner stays on its wall"


@pytest.mark.parametrize("W", [0.06, 0.075])
def test_a_wide_body_lies_flat_on_the_wall_instead_of_storming(W):
    """A corner that reaches the wall at rest while the other end of the body is in
    stance needs no impulse but a force: it must join a two-point stance.  (It used to be
    left out of the force problem, touch down again at the same instant, and run 1e5
    events in 0.03 s of simulated time.)"""
    traj, s = run(f"W={W}")
    assert traj.status is Status.COMPLETED and traj.stats["leaps"] == 40
    assert any(m.startswith("two-point[") for m in traj.modes)
    assert len(traj.events) < 10 * 40
