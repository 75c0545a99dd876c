"""The compiled servo engine (drive.kind = "servo") against the reference, and its laws.

Each design of ``test_servo_drive.servo_design`` (an ideal motor; every loss and limit at
once, ``LOSSY``; a joint held by its Coulomb friction; an inductance; a current limit) runs
on both engines for six leaps or more.  They must log the same events (kind, corner, wall,
mode after), at times within 1e-9 s, in states within 1e-9: positions in m and rad,
velocities in m/s -- the hinge's, and the body's and the pendulum's rates as the speeds
they give the farthest corner and the bob (theta_dot times the corner's distance from the
hinge, phi_dot times l_p).  The per-leap dy agrees to 1e-9 m, the Trajectory's arrays and
``traj.servo`` sample for sample, the joint's events count for count.

``LOSSY`` and the current limit run at rtol = 1e-12, atol = 1e-14: their voltage and
current limits are kinks of the vector field, at which the two engines' step sequences
part by round-off, and beyond that the runs differ by the integration error the run's
tolerances allow.  At the defaults (1e-10, 1e-12) that is 1.7e-9 m in LOSSY's event
positions over six leaps, and 1.6e-9 m/s in the current limit's speeds (each the
reference against itself at the tight tolerances), so the comparison needs tolerances
that make the integration error smaller than what is compared.

The energy law (electric = mechanical work + losses + the inductance's energy, and the
mechanism's energy changing by the hinge's work less the impacts' losses) holds on the
compiled run to 1e-9 J per leap; impacts take no impulsive torque.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dynaclimb import params as P
from dynaclimb.actuator import tuning
from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as km
from dynaclimb.model import servo_dynamics as sd
from dynaclimb.params import ParameterError
from dynaclimb.simulation import simulate
from dynaclimb.simulation import compiled as compiled_pkg
from dynaclimb.simulation.compiled import api as compiled_api
from test_servo_drive import LOSSY, servo_design

TIGHT = ("rtol=1e-12", "atol=1e-14")
LEAPS = 6
TOL_T = 1e-9   # s
TOL_X = 1e-9   # m, rad, m/s

DESIGNS = {
    "ideal": lambda: servo_design(),
    "lossy": lambda: servo_design(*LOSSY, *TIGHT),
    "held": lambda: servo_design("tau_c=3", "feed_forward=0", wn=300.0),
    "inductance": lambda: servo_design("L_m=2e-4"),
    "current_limit": lambda: servo_design("i_max=20", *TIGHT),
}

_RUNS: dict = {}


def runs(name: str):
    """(compiled, reference) runs of design ``name``, recorded, LEAPS leaps (cached)."""
    if name not in _RUNS:
        p = DESIGNS[name]()
        _RUNS[name] = (simulate(p, leaps=LEAPS, engine="compiled"),
                       simulate(p, leaps=LEAPS, engine="reference"))
    return _RUNS[name]


def speeds(p: P.ClimberParams, qd) -> np.ndarray:
    """m/s: the hinge's velocity, and theta_dot and phi_dot as the speeds of the farthest
    corner and of the bob relative to the hinge."""
    r = p.robot
    arm = math.hypot(max(r.L - r.hinge_height, r.hinge_height), 0.5 * r.W)
    qd = np.asarray(qd, dtype=float)
    return np.array([qd[0], qd[1], arm * qd[2], r.l_p * qd[3]])


def event_differences(a, b) -> tuple[float, float, float]:
    """(time s, position m or rad, speed m/s): the largest differences between the events of
    the runs a and b, which must be the same events."""
    assert len(a.events) == len(b.events)
    dt = dx = dv = 0.0
    p = a.params
    for ea, eb in zip(a.events, b.events):
        assert (ea.kind, ea.corner, ea.wall, ea.mode_after) == (eb.kind, eb.corner, eb.wall, eb.mode_after)
        dt = max(dt, abs(ea.t - eb.t))
        for qa, qb in ((ea.q_before, eb.q_before), (ea.q_after, eb.q_after)):
            dx = max(dx, float(np.max(np.abs(np.subtract(qa, qb)))))
        for va, vb in ((ea.qd_before, eb.qd_before), (ea.qd_after, eb.qd_after)):
            dv = max(dv, float(np.max(np.abs(speeds(p, va) - speeds(p, vb)))))
    return dt, dx, dv


@pytest.mark.parametrize("name", list(DESIGNS))
def test_events_agree_with_the_reference(name):
    fast, ref = runs(name)
    assert fast.stats["engine"] == "compiled" and fast.stats["handovers"] == 0
    assert fast.status is ref.status
    assert fast.stats["leaps"] == ref.stats["leaps"] == LEAPS
    assert fast.stats["joint_events"] == ref.stats["joint_events"]
    assert fast.stats["joint_events"]["reversals"] + fast.stats["joint_events"]["holds"] >= LEAPS
    dt, dx, dv = event_differences(fast, ref)
    assert dt < TOL_T and dx < TOL_X and dv < TOL_X, (dt, dx, dv)
    for k, v in ref.stats["servo_end"].items():
        assert fast.stats["servo_end"][k] == pytest.approx(v, rel=1e-6, abs=1e-9), k


def test_the_default_tolerances_converge_and_a_tracked_flight_is_cheap():
    """The ideal design at the default tolerances against itself at rtol 1e-12: its events
    within 1e-9 (the integration error; 6.6e-11 m/s when measured, integrating phi and
    phi_dot as the servo's tracking errors).  The same coordinates keep DOP853's steps
    from resolving the loop's fast mode where the servo tracks: fewer than 2,000
    right-hand sides a leap (1,384 when measured; 2,865 with phi and phi_dot integrated)."""
    fast, _ = runs("ideal")
    tight = simulate(servo_design(*TIGHT), leaps=LEAPS, engine="compiled")
    dt, dx, dv = event_differences(fast, tight)
    assert dt < TOL_T and dx < TOL_X and dv < TOL_X, (dt, dx, dv)
    assert fast.stats["nfev"] / LEAPS < 2000, fast.stats["nfev"]


@pytest.mark.parametrize("name", list(DESIGNS))
def test_dy_per_leap_agrees(name):
    fast, ref = runs(name)
    a, b = metrics.leap_table(fast), metrics.leap_table(ref)
    assert len(a) == len(b) >= LEAPS - 1
    assert np.max(np.abs(a["dy"].to_numpy() - b["dy"].to_numpy())) < 1e-9


@pytest.mark.parametrize("name", ["ideal", "lossy", "held"])
def test_samples_and_servo_arrays_agree(name):
    """The Trajectory's arrays as the reference fills them, sample for sample: the same
    sample times, the state, the hinge torque, the kinetic energy with the rotor's, the
    works and losses, and traj.servo under the reference's names."""
    fast, ref = runs(name)
    assert len(fast.t) == len(ref.t) > 100
    assert np.max(np.abs(fast.t - ref.t)) < TOL_T
    assert np.max(np.abs(fast.q - ref.q)) < TOL_X
    assert fast.modes == ref.modes and np.array_equal(fast.mode, ref.mode)
    for k in ("tau", "kinetic", "potential", "motor_work", "friction_work", "impact_loss"):
        x, y = getattr(fast, k), getattr(ref, k)
        assert np.max(np.abs(x - y)) <= 1e-6 * max(1e-3, np.max(np.abs(y))), k
    T = np.array([0.5 * qd @ sd.servo_mass_matrix(q, fast.params.robot, fast.params.motor) @ qd
                  for q, qd in zip(fast.q, fast.qd)])
    assert np.allclose(T, fast.kinetic, rtol=1e-12, atol=1e-15)
    assert list(fast.servo) == list(ref.servo)
    for k, y in ref.servo.items():
        x = fast.servo[k]
        assert x.shape == y.shape
        assert np.max(np.abs(x - y)) <= 1e-6 * max(1e-6, np.max(np.abs(y))) + 1e-12, k


def test_energy_law_holds_on_the_compiled_run():
    """Every loss and limit at once, at the run's default tolerances."""
    tr = simulate(servo_design(*LOSSY), leaps=LEAPS, engine="compiled")
    assert tr.stats["engine"] == "compiled"
    sv, leaps = tr.servo, max(1, tr.stats["leaps"])
    magnetic = 0.5 * tr.params.motor.L_m * (sv["current_state"] ** 2 - sv["current_state"][0] ** 2)
    balance = sv["electric"] - sv["copper"] - sv["gear"] - sv["joint_friction"] - magnetic
    assert np.max(np.abs(balance - tr.motor_work)) < 1e-9 * leaps
    for k in ("copper", "gear", "joint_friction"):
        assert np.all(np.diff(sv[k]) >= -1e-12) and sv[k][-1] > 1e-4, k
    E = tr.kinetic + tr.potential
    budget = tr.motor_work + tr.friction_work - tr.impact_loss
    assert np.max(np.abs((E - E[0]) - budget)) < 1e-9 * leaps
    assert tr.impact_loss[-1] > 0


LONG_STEPS = ("eta=1.0", "b=0.0", "tau_c=0.125", "feed_forward=0.0")
"""A PD servo (wn = 250 rad/s, N = 102, reflected inertia 0.0039 kg m^2) with Coulomb joint
friction and no feed-forward: its flight steps in the tracking errors reach 2 ms."""


@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_samples_between_long_steps_are_as_accurate_as_the_step_ends(engine):
    """The samples between step ends against a run at rtol 1e-13, and the mechanism's energy
    balance at them.  Read from the steps' 7th-order dense output, the samples in the middle
    of this design's 2 ms flight steps were off by 1.9e-7 rad/s in theta_dot and phi_dot
    (the step ends by 5.7e-9) and the balance by 3.1e-9 J; stepped to, they keep the step
    ends' 6.5e-9 rad/s and 6.4e-11 J."""
    p = servo_design(*LONG_STEPS, N=102.0, reflected=0.00390625, wn=250.0)
    tr = simulate(p, leaps=3, t_end=0.2, engine=engine)
    tight = simulate(P.with_overrides(p, ["rtol=1e-13", "atol=1e-15"]), leaps=3, t_end=0.2,
                     engine=engine)
    assert tr.stats["engine"] == engine and tr.stats["leaps"] == 3
    _, ia, ib = np.intersect1d(np.round(tr.t, 12), np.round(tight.t, 12), return_indices=True)
    assert len(ia) > 500
    assert np.max(np.abs(tr.qd[ia] - tight.qd[ib])) < 2e-8
    E = tr.kinetic + tr.potential
    budget = tr.motor_work + tr.friction_work - tr.impact_loss
    assert np.max(np.abs((E - E[0]) - budget)) < 1e-9


def test_impacts_take_no_impulsive_torque():
    fast, _ = runs("ideal")
    p = fast.params
    checked = 0
    for e in fast.impacts():
        q, before, after = (np.array(v) for v in (e.q_before, e.qd_before, e.qd_after))
        M = sd.servo_mass_matrix(q, p.robot, p.motor)
        assert (M @ after)[3] == pytest.approx((M @ before)[3], rel=1e-9, abs=1e-12)
        if e.mode_after == f"stance[{e.corner}@{e.wall}:stick]":
            expect, _ = sd.sticking_impact(q, before, p.robot, p.motor, km.CORNERS.index(e.corner))
            assert np.allclose(after, expect, rtol=1e-9, atol=1e-9)
            checked += 1
    assert checked >= LEAPS


def test_a_held_joint_holds_exactly():
    """A held joint is integrated in phi (not as a tracking error): in both engines its
    phi_dot is exactly 0 and its phi constant to the bit at every sample of a hold.  The
    joint stop's own sample, the end of the moving mode, is a guard's root: 0 to round-off."""
    fast, ref = runs("held")
    assert fast.stats["joint_events"]["holds"] >= 1 and fast.stats["joint_events"]["releases"] >= 1
    near = [np.abs(tr.qd[:, 3]) < 1e-12 for tr in (fast, ref)]
    assert np.array_equal(near[0], near[1])
    for tr, still in zip((fast, ref), near):
        ends = np.r_[tr.t[1:] == tr.t[:-1], False]  # a segment's last sample (the next starts then)
        held = still & ~ends
        assert held.sum() >= 20 and np.all(tr.qd[held, 3] == 0.0)
        starts = np.flatnonzero(held & ~np.r_[False, held[:-1]])
        for a in starts:
            b = a + int(np.argmin(held[a:])) if not held[a:].all() else len(held)
            assert np.all(tr.q[a:b, 3] == tr.q[a, 3])


def test_auto_runs_a_servo_drive_compiled_and_what_cannot_is_refused_in_one_line():
    p = servo_design()
    tr = simulate(p, leaps=1, record=False)
    assert tr.stats["engine"] == "compiled" and "fallback_reason" not in tr.stats
    tilted = P.with_overrides(p, ["direction=0.1"])
    for engine in ("auto", "compiled", "reference"):
        with pytest.raises(ParameterError, match="between the parallel planes only") as err:
            simulate(tilted, leaps=1, engine=engine)
        assert "\n" not in str(err.value)
    ok, why = compiled_pkg.applicable(p)
    assert not ok and "servo" in why and "\n" not in why
    with pytest.raises(ParameterError, match="drive.kind = 'servo'"):
        compiled_pkg.stream(p, leaps=1)


def test_a_state_the_compiled_engine_cannot_decide_sends_the_whole_run_to_the_reference(monkeypatch):
    """A servo run's state does not restart at a landing, so there is no hand-over: the whole
    run is the reference's, and stats["fallback_reason"] says why."""
    from dynaclimb import simulation

    def refuse(params, **kwargs):
        raise compiled_api.FastPathUnsupported("compiled engine unsupported at t=0.02 s: a contact "
                                               "sign test is within its tolerance band", t=0.02)

    monkeypatch.setattr(simulation.servo_api, "simulate", refuse)
    p = servo_design()
    tr = simulate(p, leaps=1, record=False)
    ref = simulate(p, leaps=1, record=False, engine="reference")
    assert tr.stats["engine"] == "reference" and tr.stats["handovers"] == 0
    assert "tolerance band" in tr.stats["fallback_reason"]
    assert "whole run went to the reference" in tr.stats["fallback_reason"]
    assert [e.t for e in tr.events] == [e.t for e in ref.events]


@settings(max_examples=4, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(wn=st.floats(300.0, 1500.0), N=st.floats(30.0, 300.0), reflected=st.floats(3e-4, 3e-3),
       eta=st.floats(0.7, 1.0), b=st.floats(0.0, 1e-3), tau_c=st.floats(0.0, 0.05),
       feed_forward=st.sampled_from([0.0, 1.0]))
def test_engines_agree_over_gains_and_motors(wn, N, reflected, eta, b, tau_c, feed_forward):
    base = tuning.with_servo(P.preset("paper-sim"), tuning.ideal_motor(N, reflected), wn,
                             feed_forward=feed_forward)
    # eta < 1 makes the gearbox's law a kink where the motor's torque changes sign (and
    # clips are kinks too): the step sequences part there by round-off, so the run's
    # tolerances are tightened as LOSSY's are (module docstring)
    p = P.with_overrides(base, [f"eta={eta!r}", f"b={b!r}", f"tau_c={tau_c!r}", *TIGHT])
    fast = simulate(p, leaps=3, engine="compiled", record=False, t_end=0.3)
    ref = simulate(p, leaps=3, engine="reference", record=False, t_end=0.3)
    assert fast.status is ref.status and fast.stats["joint_events"] == ref.stats["joint_events"]
    dt, dx, dv = event_differences(fast, ref)
    assert dt < TOL_T and dx < TOL_X and dv < TOL_X, (dt, dx, dv)


@pytest.mark.slow
def test_twenty_leaps_agree():
    """Over twenty leaps round-off grows through the stances (an inverted pendulum each),
    so the event times are compared to 1e-8 s and the states to 1e-8."""
    p = servo_design()
    fast = simulate(p, leaps=20, engine="compiled", record=False)
    ref = simulate(p, leaps=20, engine="reference", record=False)
    dt, dx, dv = event_differences(fast, ref)
    assert dt < 1e-8 and dx < 1e-8 and dv < 1e-8, (dt, dx, dv)
