"""A servo drive stepped leap by leap (LeapStepper, ClimbEnv): the servo's whole state carries
across the landings, so the open-loop steps are one compiled run; a changed segment's leap is
the reference's from the same full state; the energy law closes leap by leap; a leap the
compiled engine cannot decide runs on the reference from that state; the refusals that remain
are one line.

Each check compares against a computation of its own: one uninterrupted compiled run, the
scipy reference started from the landing, or the energy law written out."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dynaclimb import params as P
from dynaclimb.errors import ParameterError
from dynaclimb.model.drive import join
from dynaclimb.simulation import reference, simulate
from dynaclimb.simulation.compiled import servo_leap
from dynaclimb.simulation.compiled.servo import COPPER, CURRENT, E_INT, ELECTRIC, GEAR, JOINT_FRICTION, PHI
from dynaclimb.simulation.compiled.servo_api import SERVO_SAMPLES
from dynaclimb.simulation.compiled.stepper import LeapStepper

from test_servo_drive import LOSSY, servo_design

PD = ()
"""The ideal motor's PD servo (ki = 0, L_m = 0)."""
PD_LOSSY = LOSSY[:3]
"""A PD servo with the gearbox's loss and both joint frictions (ki = 0, L_m = 0)."""
CHANGE = (0.45, 80.0, 0.05)
"""(A rad, omega rad/s, offset rad): the segment joined mid-episode."""


def _landing_events(tr):
    """The impacts that end leaps (on the wall opposite the previous impact's)."""
    ends, last = [], None
    for e in tr.events:
        if e.kind == "impact":
            if last is not None and e.wall != last:
                ends.append(e)
            last = e.wall
    return ends


def _open_loop(p, n):
    """reset and n - 1 steps of the paper's drive: n leaps."""
    s = LeapStepper(p)
    d = p.drive
    return s, [s.reset()] + [s.step(d.A, d.omega, 0.0) for _ in range(n - 1)]


# -- 1. the open-loop steps are one compiled run -------------------------------------------------

@pytest.mark.parametrize("extra", [PD, LOSSY], ids=["pd", "lossy"])
def test_open_loop_servo_steps_are_one_compiled_run(extra):
    """8 leaps stepped with the paper's drive against one run of 8 leaps: every landing's
    time, q and q_dot, and the servo's state at the end (its integral, energies and current:
    LOSSY's ki and L_m make both feed back, so a reset of either would show)."""
    p = servo_design(*extra)
    tr = simulate(p, leaps=8, engine="compiled", record=True)
    assert tr.stats["engine"] == "compiled"
    ends = _landing_events(tr)
    assert len(ends) == 8
    s, leaps = _open_loop(p, 8)
    dt = dq = dv = 0.0
    for leap, e in zip(leaps, ends):
        assert leap.status == "completed" and not leap.handed_over
        dt = max(dt, abs(leap.t - e.t))
        dq = max(dq, float(np.max(np.abs(leap.q - np.array(e.q_after)))))
        v = np.array(e.qd_after)
        dv = max(dv, float(np.max(np.abs(leap.qd - v) / np.maximum(1.0, np.abs(v)))))
    end = tr.stats["servo_end"]
    ds = max(abs(leaps[-1].servo[E_INT + i] - end[k]) / max(1.0, abs(end[k]))
             for i, k in enumerate(SERVO_SAMPLES[:6]))
    print(f"\n{extra or 'pd'}: landing t {dt:.3g} s, q {dq:.3g}, qd (rel) {dv:.3g}, servo_end (rel) {ds:.3g}")
    assert dt < 1e-9 and dq < 1e-9 and dv < 1e-9 and ds < 1e-9
    assert s.handovers == 0
    # the leap's peaks are the whole run's samples over the same leap: from the sample just
    # after the previous landing's impact to the one just before this landing's (a time of
    # an event holds the samples of both sides)
    i0 = 0
    err = np.abs(tr.servo["phi_ref"] - tr.q[:, 3])
    cur = np.abs(tr.servo["current"])
    for leap, e in zip(leaps, ends):
        i1 = int(np.searchsorted(tr.t, e.t, "left"))
        assert leap.current_peak == pytest.approx(cur[i0:i1 + 1].max(), rel=1e-9, abs=1e-9)
        assert leap.tracking_peak == pytest.approx(err[i0:i1 + 1].max(), rel=1e-7, abs=1e-12)
        i0 = int(np.searchsorted(tr.t, e.t, "right")) - 1
        assert leap.electric > 0.0 and leap.joint in (-1.0, 0.0, 1.0)


def test_a_restart_without_the_servos_state_would_differ():
    """The carry is what makes test 1 pass: the same leap from the landing with the servo's
    integral and current zeroed (what a restart from q and q_dot alone would do) lands
    elsewhere."""
    p = servo_design(*LOSSY)
    a, b = LeapStepper(p), LeapStepper(p)
    a.reset()
    b.reset()
    assert abs(b._servo[E_INT]) > 0.0 and abs(b._servo[CURRENT]) > 0.0
    b._servo[E_INT] = b._servo[CURRENT] = 0.0
    d = p.drive
    la, lb = a.step(d.A, d.omega), b.step(d.A, d.omega)
    assert float(np.max(np.abs(la.q - lb.q))) > 1e-7


# -- 2. a changed segment's leap is the reference's from the landing --------------------------------

def _reference_leap(stepper, leap_before, seg):
    """The reference's leap from ``leap_before``'s landing (its full servo state) under ``seg``."""
    s = leap_before.servo
    state = np.array([*s[:6], leap_before.t])
    p = stepper._params_from(state)
    t_end = leap_before.t + 6.0 * math.pi / seg.omega
    return reference.simulate(p, leaps=1, t_end=t_end, record=False, drive=seg,
                              servo_start=(s[PHI:].copy(), leap_before.joint))


def _compare(leap, tr):
    e = tr.events[-1]
    assert tr.status.value == "completed" and tr.stats["leaps"] == 1
    v = np.array(e.qd_after)
    return (abs(leap.t - e.t), float(np.max(np.abs(leap.q - np.array(e.q_after)))),
            float(np.max(np.abs(leap.qd - v) / np.maximum(1.0, np.abs(v)))))


def test_a_changed_segment_is_the_references_leap_from_the_landing():
    """PD servo: 3 leaps of the paper's drive, then a new (A, omega, offset) joined at the
    landing; that leap against the reference started from the landing with the segment."""
    p = servo_design(*PD)
    s, leaps = _open_loop(p, 3)
    seg = join(s.segment, s.t, A=CHANGE[0], omega=CHANGE[1], offset=CHANGE[2])
    leap = s.step(*CHANGE)
    assert s.segment == seg and leap.status == "completed" and not leap.handed_over
    dt, dq, dv = _compare(leap, _reference_leap(s, leaps[-1], seg))
    print(f"\nchanged segment vs reference: t {dt:.3g} s, q {dq:.3g}, qd (rel) {dv:.3g}")
    assert dt < 1e-8 and dq < 1e-8 and dv < 1e-8


def test_a_changed_segment_with_an_integral_and_an_inductance_is_the_references():
    """The same with ki and L_m (the reference started from the full servo state, not from
    q and q_dot alone), at the tolerances at which the engines agree on LOSSY's kinks."""
    from test_compiled_servo import TIGHT

    p = servo_design(*LOSSY, *TIGHT)
    s, leaps = _open_loop(p, 3)
    seg = join(s.segment, s.t, A=CHANGE[0], omega=CHANGE[1], offset=CHANGE[2])
    leap = s.step(*CHANGE)
    dt, dq, dv = _compare(leap, _reference_leap(s, leaps[-1], seg))
    print(f"\nlossy changed segment vs reference: t {dt:.3g} s, q {dq:.3g}, qd (rel) {dv:.3g}")
    assert dt < 1e-8 and dq < 1e-8 and dv < 1e-8


# -- 3. the energy law, leap by leap --------------------------------------------------------------

@pytest.mark.parametrize("extra", [PD_LOSSY, LOSSY], ids=["pd_lossy", "lossy"])
def test_electric_energy_is_work_plus_losses_leap_by_leap(extra):
    """Over a stepped episode whose segment changes twice: in every leap the electrical
    energy is the hinge's work plus the copper, gearbox and joint-friction losses plus the
    change of the inductance's stored energy L_m i^2 / 2, to 1e-9 J."""
    p = servo_design(*extra)
    s = LeapStepper(p)
    prev = s.reset()
    d = p.drive
    plan = [(d.A, d.omega, 0.0)] * 2 + [CHANGE] * 2 + [(0.55, 75.0, -0.03)] * 2
    L_m, worst = p.motor.L_m, 0.0
    for u in plan:
        leap = s.step(*u)
        assert leap.status == "completed"
        de = leap.servo - prev.servo
        magnetic = 0.5 * L_m * (leap.servo[CURRENT] ** 2 - prev.servo[CURRENT] ** 2)
        balance = de[ELECTRIC] - de[COPPER] - de[GEAR] - de[JOINT_FRICTION] - magnetic - leap.motor_work
        worst = max(worst, abs(balance))
        assert leap.electric == de[ELECTRIC] > 0.0
        for k in (COPPER, GEAR, JOINT_FRICTION):
            assert de[k] > 0.0
        prev = leap
    print(f"\n{extra}: energy law, worst leap {worst:.3g} J")
    assert worst < 1e-9


# -- the fallback: a leap the compiled engine cannot decide --------------------------------------

def test_an_undecided_leap_runs_on_the_reference_from_the_full_state(monkeypatch):
    """The compiled servo leap is made to report 'unsupported' once: that leap runs on the
    reference from the landing's full servo state (Leap.handed_over), lands where the
    compiled leap lands (to the engines' agreement), and the episode goes on from it."""
    p = servo_design(*PD)
    s, leaps = _open_loop(p, 3)
    plain = s.fork()
    expect = plain.step(*CHANGE)
    real = servo_leap.run_servo

    def undecided(*args):
        out = list(real(*args))
        out[0] = servo_leap.UNSUPPORTED
        return tuple(out)

    monkeypatch.setattr(servo_leap, "run_servo", undecided)
    leap = s.step(*CHANGE)
    monkeypatch.setattr(servo_leap, "run_servo", real)
    assert leap.handed_over and s.handovers == 1 and leap.status == "completed"
    assert abs(leap.t - expect.t) < 1e-8
    assert np.max(np.abs(leap.q - expect.q)) < 1e-8
    assert np.allclose(leap.servo[E_INT:], expect.servo[E_INT:], rtol=1e-6, atol=1e-9)
    assert leap.electric == pytest.approx(expect.electric, rel=1e-7)
    assert leap.current_peak == pytest.approx(expect.current_peak, rel=1e-6)
    nxt, nxt_plain = s.step(*CHANGE), plain.step(*CHANGE)
    assert not nxt.handed_over and abs(nxt.t - nxt_plain.t) < 1e-7


# -- fork, kick, replay ---------------------------------------------------------------------------

def test_fork_kick_and_replay_carry_the_servo_state():
    p = servo_design(*LOSSY)
    s, _ = _open_loop(p, 2)
    f = s.fork()
    a, b = s.step(*CHANGE), f.step(*CHANGE)
    assert a.t == b.t and np.array_equal(a.servo, b.servo)  # the fork's steps are its own
    g = s.fork()
    g.kick(2.0)
    assert np.array_equal(g._servo[6:], s._servo[6:])  # the joint and the servo untouched
    assert g._servo[5] != s._servo[5] and g._state[5] == g._servo[5]
    tr = s.replay()  # the last leap again on the reference, recorded, from the full state
    assert tr.status.value == "completed" and tr.stats["leaps"] == 1
    assert abs(tr.events[-1].t - a.t) < 1e-7
    assert tr.servo is not None and len(tr.servo["current"]) == len(tr.t)


def test_without_peaks_the_leaps_are_the_same_and_the_peaks_nan():
    p = servo_design(*LOSSY)
    a, b = LeapStepper(p), LeapStepper(p, servo_peaks=False)
    for la, lb in ((a.reset(), b.reset()), (a.step(*CHANGE), b.step(*CHANGE))):
        assert la.t == lb.t and np.array_equal(la.servo, lb.servo) and la.electric == lb.electric
        assert math.isnan(lb.current_peak) and math.isnan(lb.tracking_peak)
        assert la.current_peak > 0.0


def test_a_prescribed_leap_has_no_servo_quantities():
    leap = LeapStepper(P.preset("paper-sim")).reset()
    assert leap.servo is None
    for k in ("electric", "current_peak", "tracking_peak", "joint"):
        assert math.isnan(getattr(leap, k)), k


# -- 4. the Gymnasium environment and a built-in controller ---------------------------------------

def test_climb_env_steps_a_servo_design():
    from dynaclimb.control.gym_env import ClimbEnv

    p = servo_design()
    env = ClimbEnv(params=p, start_noise=0.0)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and info["status"] == "completed"
    for k in range(5):
        obs, reward, terminated, truncated, info = env.step(np.array([0.5, 70.0 + 2 * k, 0.0]))
        assert env.observation_space.contains(obs) and not terminated and not truncated
        assert math.isfinite(reward)
        for key in ("electric", "current_peak", "tracking_peak", "tracking_error", "e_int",
                    "current_state"):
            assert math.isfinite(info[key]), key
        assert info["electric"] > 0.0 and info["current_peak"] > 0.0
        assert info["current_state"] == 0.0  # no inductance: the current is no state
        seg = env._stepper.segment
        assert info["tracking_error"] == seg.phi(info["t"])[0] - env._leap.q[3]
    # the observation is the landing's state: phi and phi_dot the servo's own
    leap = env._leap
    assert obs[7] == pytest.approx(leap.q[3]) and obs[8] == pytest.approx(leap.qd[3])
    # a prescribed design's info is what it was
    _, info = ClimbEnv(start_noise=0.0).reset(seed=0)
    assert "electric" not in info


def test_a_servo_climb_env_passes_gymnasiums_checker():
    import warnings

    from gymnasium.utils.env_checker import check_env

    from dynaclimb.control.gym_env import ClimbEnv

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its advice to normalise a Box: the units are the design's
        check_env(ClimbEnv(params=servo_design()))


def test_the_open_loop_controller_climbs_a_servo_design():
    from dynaclimb.control.suite import OpenLoop, climb

    p = servo_design()
    c = climb(p, OpenLoop(p), top=math.inf, budget=4, name="open")
    assert c.error == "" and c.status == "budget" and c.leaps == 4


# -- 5. the refusals that remain are one line -----------------------------------------------------

def test_what_cannot_take_a_servo_drive_refuses_it_in_one_line():
    from dynaclimb.control.gym_env import ClimbEnv
    from dynaclimb.control.mpc import ShootingMPC
    from dynaclimb.control.returnmap import ReturnMapController
    from dynaclimb.simulation import compiled
    from dynaclimb.simulation.compiled.sampled import SampleStepper

    p = servo_design()
    tilted = P.with_overrides(p, ["direction=0.1"])
    cases = [(lambda: compiled.stream(p, leaps=1), "drive.kind = 'servo'"),
             (lambda: SampleStepper(p, 1e-3), "drive.kind = 'servo'"),
             (lambda: LeapStepper(tilted), "between the parallel planes only"),
             (lambda: ClimbEnv(kind="pegs", params=p), "drive.kind = 'servo'"),
             (lambda: ReturnMapController(p), "defined for the prescribed drive"),
             (lambda: ShootingMPC(p), "defined for the prescribed drive"),
             (lambda: reference.simulate(P.preset("paper-sim"), leaps=1, servo_start=(np.zeros(8), 1.0)),
              "servo_start")]
    for make, field in cases:
        with pytest.raises(ParameterError, match=field) as err:
            make()
        assert "\n" not in str(err.value), field
    with pytest.raises(ParameterError, match="servo_start") as err:
        reference.simulate(p, leaps=1, servo_start=(np.zeros(3), 1.0))
    assert "\n" not in str(err.value)

