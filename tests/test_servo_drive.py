"""The servo drive (drive.kind = "servo"): phi a degree of freedom under a DC gear-motor.

Laws, each checked against a computation of its own: the energy bookkeeping (electric =
mechanical work + copper, gearbox and friction losses + the inductance's energy; the
mechanism's energy, the rotor's included, changes by the hinge's work less the impacts'
losses), impacts with no impulsive torque (phi's conjugate momentum kept, and the impact of
:func:`dynaclimb.model.servo_dynamics.sticking_impact`), exact tracking in flight under the
feed-forward, mirror symmetry, convergence under tighter tolerances, and the limit of a stiff
servo with a vanishing rotor momentum, which is the prescribed drive."""

import subprocess
import sys

import numpy as np
import pytest

from dynaclimb import params as P
from dynaclimb.actuator import tuning
from dynaclimb.model import kinematics as km
from dynaclimb.model import servo_dynamics as sd
from dynaclimb.simulation import simulate

PAPER_SIM_DY = 5.3337e-3
"""m: paper-sim's dy_leap under the prescribed drive (compiled and reference engines)."""


def servo_design(*extra, N=100.0, reflected=1e-3, wn=1000.0, base="paper-sim"):
    """paper-sim with a servo drive: an ideal motor (hinge torque constant N k_t = 1 N m/A,
    reflected inertia ``reflected`` kg m^2) and PD gains that place the hinge's loop at
    natural frequency ``wn`` (rad/s), critically damped with the back-EMF; then ``extra``
    (--set items)."""
    p = tuning.with_servo(P.preset(base), tuning.ideal_motor(N, reflected), wn)
    return P.with_overrides(p, list(extra))


def test_gains_place_the_held_body_hinge_loop():
    """pd_gains against the loop written out: I e'' = -K e - D e' has K = I wn^2 and
    D = 2 I wn (critical damping), the back-EMF's share included."""
    p = servo_design(wn=700.0)
    m, sv = p.motor, p.servo
    inertia = p.robot.m_p * p.robot.l_p ** 2 + m.N ** 2 * m.J_m
    K = m.eta * m.N * m.k_t * sv.kp / m.R
    D = m.eta * m.N * m.k_t * (sv.kd + m.k_t * m.N) / m.R
    assert K == pytest.approx(inertia * 700.0 ** 2, rel=1e-12)
    assert D == pytest.approx(2 * inertia * 700.0, rel=1e-12)


LOSSY = ("eta=0.75", "b=2e-4", "tau_c=0.01", "v_max=60", "i_max=40", "L_m=2e-4", "ki=50")
"""Every loss and limit of the model at once."""


@pytest.fixture(scope="module")
def lossy_run():
    return simulate(servo_design(*LOSSY), leaps=6, engine="reference")


def test_electric_energy_is_work_plus_losses(lossy_run):
    tr, sv = lossy_run, lossy_run.servo
    L_m = tr.params.motor.L_m
    magnetic = 0.5 * L_m * (sv["current_state"] ** 2 - sv["current_state"][0] ** 2)
    balance = sv["electric"] - sv["copper"] - sv["gear"] - sv["joint_friction"] - magnetic
    leaps = max(1, tr.stats["leaps"])
    assert np.max(np.abs(balance - tr.motor_work)) < 1e-9 * leaps
    # the losses are losses, and the run used them all
    for k in ("copper", "gear", "joint_friction"):
        assert np.all(np.diff(sv[k]) >= -1e-12), k
        assert sv[k][-1] > 1e-4, k
    # with an inductance the current is a state and its limit a kink of its rate, which
    # the integrator meets to its tolerance (1.8e-7 A over 40 A here), not exactly
    assert np.max(np.abs(sv["current"])) <= tr.params.motor.i_max * (1 + 1e-6)
    assert np.max(np.abs(sv["current"])) > 0.99 * tr.params.motor.i_max
    assert np.max(np.abs(sv["voltage"])) <= tr.params.motor.v_max


def test_mechanism_energy_changes_by_the_hinge_work_less_impact_losses(lossy_run):
    tr = lossy_run
    # kinetic energy with the rotor's, recomputed here from the samples
    T = np.array([0.5 * qd @ sd.servo_mass_matrix(q, tr.params.robot, tr.params.motor) @ qd
                  for q, qd in zip(tr.q, tr.qd)])
    assert np.allclose(T, tr.kinetic, rtol=1e-12, atol=1e-15)
    E = T + tr.potential
    budget = tr.motor_work + tr.friction_work - tr.impact_loss
    assert np.max(np.abs((E - E[0]) - budget)) < 1e-9 * max(1, tr.stats["leaps"])
    assert tr.impact_loss[-1] > 0


def test_impacts_take_no_impulsive_torque(lossy_run):
    tr = lossy_run
    p = tr.params
    impacts = tr.impacts()
    assert len(impacts) >= 5
    checked = 0
    for e in impacts:
        q, before, after = (np.array(v) for v in (e.q_before, e.qd_before, e.qd_after))
        M = sd.servo_mass_matrix(q, p.robot, p.motor)
        # phi's conjugate momentum is kept: nothing acts on phi impulsively
        assert (M @ after)[3] == pytest.approx((M @ before)[3], rel=1e-9, abs=1e-12)
        assert e.motor_impulse == 0.0
        if e.mode_after != f"stance[{e.corner}@{e.wall}:stick]":
            continue  # a corner that lifts at once, or the large-mu limit's slip
        checked += 1
        # the same impact solved on its own (a sticking corner, unbounded friction)
        corner = km.CORNERS.index(e.corner)
        expect, _ = sd.sticking_impact(q, before, p.robot, p.motor, corner)
        assert np.allclose(after, expect, rtol=1e-9, atol=1e-9)
    assert checked >= 5
    # phi_dot jumps, unlike eq. (2)'s
    assert max(abs(e.qd_after[3] - e.qd_before[3]) for e in impacts) > 1.0


def test_feed_forward_tracks_exactly_in_flight():
    """With a lossless motor, no limits and the feed-forward, phi follows the reference
    exactly until the first impact: the servo's error stays at round-off."""
    tr = simulate(servo_design(wn=300.0), leaps=1, engine="reference")
    first = tr.impacts()[0].t
    flight = tr.t < first
    assert flight.sum() > 20
    err = tr.servo["phi_ref"][flight] - tr.q[flight, 3]
    assert np.max(np.abs(err)) < 1e-8
    after = (tr.t > first)
    assert np.max(np.abs(tr.servo["phi_ref"][after] - tr.q[after, 3])) > 1e-4


def test_mirror_symmetry():
    """phase = pi mirrors the drive (phi -> -phi); the default start mirrors with it: the
    same events at the same times, on the other wall, with x, theta and phi negated."""
    a = simulate(servo_design(*LOSSY[:3]), leaps=4, engine="reference", record=False)
    b = simulate(servo_design(*LOSSY[:3], "phase=3.141592653589793"), leaps=4,
                 engine="reference", record=False)
    ia, ib = a.impacts(), b.impacts()
    assert len(ia) == len(ib) >= 4
    flip = np.array([-1.0, 1.0, -1.0, -1.0])
    for ea, eb in zip(ia, ib):
        assert eb.t == pytest.approx(ea.t, abs=1e-9)
        assert {ea.wall, eb.wall} == {"left", "right"}
        assert np.allclose(np.array(eb.q_after), flip * np.array(ea.q_after), atol=1e-9)
        assert np.allclose(np.array(eb.qd_after), flip * np.array(ea.qd_after), atol=1e-6)


def test_events_converge_under_tighter_tolerances():
    p = servo_design()
    loose = simulate(p, leaps=4, engine="reference", record=False)
    tight = simulate(P.with_overrides(p, ["rtol=1e-12", "atol=1e-14"]), leaps=4,
                     engine="reference", record=False)
    ta = np.array([e.t for e in loose.impacts()])
    tb = np.array([e.t for e in tight.impacts()])
    assert len(ta) == len(tb) >= 4
    assert np.max(np.abs(ta - tb)) < 1e-8


def test_a_held_joint_is_held_by_no_more_than_its_friction():
    """A large Coulomb torque holds the joint where the swing reverses: phi_dot stays 0
    while the torque the friction supplies stays within +/- tau_c.  Without the
    feed-forward: it cancels the friction it knows of, and the joint never holds."""
    tau_c = 3.0
    p = servo_design(f"tau_c={tau_c}", "feed_forward=0", wn=300.0)
    tr = simulate(p, leaps=3, engine="reference", t_end=0.3)
    assert tr.stats["joint_events"]["holds"] >= 1
    assert tr.stats["joint_events"]["releases"] >= 1
    held = (tr.qd[:, 3] == 0.0)
    assert held.sum() >= 3
    m = p.motor
    gear = m.eta * m.N * m.k_t * tr.servo["current"][held]  # at rest the motor drives
    friction = tr.tau[held] - gear
    assert np.max(np.abs(friction)) <= tau_c * (1 + 1e-6)


CONVERGENCE = ((100.0, 1e-3), (1e3, 1e-3), (1e4, 1e-3), (1e5, 1e-2))
"""(N, reflected inertia N^2 J_m in kg m^2) of the stiff-servo limit: the rotor's momentum
ratio N J_m falls 1e-5, 1e-6, 1e-7, 1e-7 kg m^2 while the reflected inertia holds or grows."""


@pytest.mark.slow
def test_a_stiff_servo_with_a_vanishing_rotor_momentum_is_the_prescribed_drive():
    """dy_leap approaches paper-sim's prescribed value as the rotor's angular momentum
    N J_m (theta_dot + N phi_dot) vanishes (N up at a fixed or growing reflected inertia)
    under a stiff servo; at N = 100 the rotor alone moves the climb by a quarter
    (docs/motors.md, examples/servo_convergence.py)."""
    from dynaclimb.analysis import metrics

    rel = []
    for N, reflected in CONVERGENCE:
        s = metrics.summarize(simulate(servo_design(N=N, reflected=reflected, wn=3000.0),
                                       leaps=30, engine="reference"))
        assert s.gait.startswith("period-1")
        rel.append(abs(s.dy_leap / PAPER_SIM_DY - 1.0))
    assert rel == sorted(rel, reverse=True)
    assert rel[-1] < 0.005 and rel[-2] < 0.01
    assert rel[0] > 0.2


def test_servo_input_is_refused_in_one_line():
    p = servo_design()
    with pytest.raises(P.ParameterError, match="motor.J_m = 0"):
        P.with_overrides(p, ["J_m=0"])
    with pytest.raises(P.ParameterError, match="motor.N = 1"):
        P.with_overrides(p, ["N=1"])
    with pytest.raises(P.ParameterError, match="drive.kind"):
        P.with_overrides(p, ["kind=torque"])
    tilted = P.with_overrides(p, ["direction=0.1"])
    with pytest.raises(P.ParameterError, match="between the parallel planes only"):
        simulate(tilted, leaps=1, engine="reference")


def test_cli_servo_under_tilted_gravity_says_why_in_one_line():
    """A servo drive runs between the parallel planes only, on every engine; the refusal
    comes before anything compiles."""
    proc = subprocess.run([sys.executable, "-m", "dynaclimb.cli", "simulate", "--preset", "paper-sim",
                           "--set", "kind=servo", "--set", "direction=0.1", "--engine", "compiled",
                           "--leaps", "1"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    assert "between the parallel planes only" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_servo_design_round_trips_through_toml(tmp_path):
    p = servo_design(*LOSSY)
    path = tmp_path / "servo.toml"
    P.save_toml(p, path)
    text = path.read_text()
    assert "[motor]" in text and "[servo]" in text and 'kind = "servo"' in text
    assert P.load_toml(path) == p
    # a prescribed design writes neither section (files written before them read the same)
    P.save_toml(P.preset("paper-sim"), path)
    assert "[motor]" not in path.read_text() and "kind" not in path.read_text()


def test_the_impact_without_an_impulsive_torque_beside_eq2():
    """The servo's impact against eq. (2)'s from the same state (analysis.servo): the
    servo's equals the run's own; its phi_dot jumps where eq. (2)'s is kept by an impulsive
    torque; both lose kinetic energy."""
    from dynaclimb.analysis.servo import impact_against_eq2

    tr = simulate(servo_design(), leaps=6, engine="reference", record=False)
    e = tr.impacts()[-1]
    c = impact_against_eq2(tr.params, e)
    assert c.theta_dot_servo == pytest.approx(e.qd_after[2], rel=1e-9)
    assert c.phi_dot_servo == pytest.approx(e.qd_after[3], rel=1e-9)
    assert c.phi_dot_eq2 == c.phi_dot_before
    assert c.loss_servo > 0 and c.loss_eq2 > 0
    assert c.torque_impulse_eq2 != 0.0


def test_return_map_analyses_refuse_a_servo_drive_in_one_line():
    """The return map's section is a prescribed drive's landing; a servo drive's landing
    state holds more (phi, phi_dot, the integral, the current): refused, not approximated."""
    from dynaclimb.analysis import limitcycle as lc
    from dynaclimb.analysis.section import section_start

    p = servo_design()
    assert not lc.has_section(p)
    with pytest.raises(P.ParameterError, match="defined for the prescribed drive"):
        lc.limit_cycle(p)
    with pytest.raises(P.ParameterError, match="defined for the prescribed drive"):
        section_start(p, np.zeros(3), 0)
    proc = subprocess.run([sys.executable, "-m", "dynaclimb.cli", "limit-cycle", "--preset",
                           "paper-sim", "--set", "kind=servo"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode != 0 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("error: the limit cycle is defined")


@pytest.mark.slow
def test_a_sweep_of_a_servo_design_records_it_without_a_multiplier():
    from dynaclimb.sweep.evaluate import Settings, evaluate_design

    row = evaluate_design(servo_design(), Settings(warmup_leaps=30))
    assert row["status"] == "completed" and row["dy_leap"] > 0
    assert np.isnan(row["max_abs_multiplier"])
    assert "drive.kind = 'servo'" in row["message"]


# -- properties over motors, gains and states --------------------------------------------------

from hypothesis import example, given, settings, strategies as st  # noqa: E402

_motors = st.fixed_dictionaries({
    "N": st.floats(5.0, 500.0), "reflected": st.floats(1e-5, 1e-2), "wn": st.floats(100.0, 3000.0),
    "eta": st.floats(0.3, 1.0), "b": st.floats(0.0, 1e-3), "tau_c": st.floats(0.0, 0.2),
    "ff": st.sampled_from([0.0, 1.0])})


def _design(m):
    return servo_design(f"eta={m['eta']!r}", f"b={m['b']!r}", f"tau_c={m['tau_c']!r}",
                        f"feed_forward={m['ff']!r}", N=m["N"], reflected=m["reflected"],
                        wn=m["wn"])


@settings(max_examples=40, deadline=None)
@given(m=_motors, x=st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=8),
       sign=st.sampled_from([1.0, -1.0]))
def test_flight_acceleration_is_the_mechanism_with_the_rotor_under_the_motor_torque(m, x, sign):
    """The reference's flight field against servo_dynamics.flight_acceleration (its own
    linear solve of M_s q_ddot = e_phi tau - N), and the feed-forward's torque gives phi the
    reference's acceleration exactly."""
    from dynaclimb.model.servo_modes import N_STATE, ServoModes

    p = _design(m)
    sim = ServoModes(p)
    s = np.zeros(N_STATE)
    s[0:3] = [0.01 * x[0], 0.01 * x[1], 0.5 * x[2]]
    s[3:6] = [0.5 * x[3], 0.5 * x[4], 30 * x[5]]
    s[8], s[9] = 0.6 * x[6], 30 * x[7]
    t = 0.013
    q, qd, qdd, tau, _, e = sim._dynamics(t, s, (), sign)
    expect = sd.flight_acceleration(q, qd, p.robot, p.motor, tau, p.gravity.g_eff)
    assert np.allclose(qdd, expect, rtol=1e-9, atol=1e-9 * np.max(np.abs(expect)))
    tau_ff = sim.feed_forward_torque(t, s)
    ff = sd.flight_acceleration(q, qd, p.robot, p.motor, tau_ff, p.gravity.g_eff)
    assert ff[3] == pytest.approx(p.drive.phi(t)[2], rel=1e-9, abs=1e-6)


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(m=_motors)
@example(m={"N": 102.0, "reflected": 0.00390625, "wn": 250.0, "eta": 1.0, "b": 0.0, "tau_c": 0.125,
            "ff": 0.0})  # flight steps of 2 ms, whose samples are stepped to (docs/compiled-engine.md)
def test_the_energy_law_holds_for_any_motor_and_servo(m):
    tr = simulate(_design(m), leaps=3, t_end=0.2, engine="reference")
    sv = tr.servo
    balance = sv["electric"] - sv["copper"] - sv["gear"] - sv["joint_friction"]
    n = max(1, tr.stats["leaps"])
    assert np.max(np.abs(balance - tr.motor_work)) < 1e-9 * n
    E = tr.kinetic + tr.potential
    assert np.max(np.abs((E - E[0]) - (tr.motor_work + tr.friction_work - tr.impact_loss))) < 1e-9 * n


def test_the_servo_tracks_a_controllers_drive_segments():
    """A controller's drive (a segment joined mid-run, dynaclimb.model.drive) is the servo's
    reference: phi_ref is the segment's at every sample, and phi follows it."""
    from dynaclimb.model import drive as dr
    from dynaclimb.simulation import reference

    p = servo_design()
    seg = dr.join(dr.from_drive(p.drive), 0.05, A=0.4, omega=80.0, offset=0.05)
    tr = reference.simulate(p, leaps=4, drive=seg)
    ref = np.array([seg.phi(t)[0] for t in tr.t])
    assert np.max(np.abs(tr.servo["phi_ref"] - ref)) < 1e-15
    late = tr.t > 0.1
    assert np.max(np.abs(tr.q[late, 3] - ref[late])) < 0.02
