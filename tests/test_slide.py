"""The compiled engine's large-mu slide (:mod:`dynaclimb.simulation.compiled.slide`) against the reference.

With mu = inf, where sticking a corner needs the wall to pull (a Painleve-type state), both
paths take the sliding solution of mu = contact.MU_LIMIT.  The reference gets it from
its complementarity solver (a (5 + 2k)-unknown linear system per state combination), the
compiled engine from a 2 x 2 elimination: the same laws, solved independently.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from dynaclimb.analysis import floquet
from dynaclimb.model import contact as ct
from dynaclimb.simulation import compiled as fast
from dynaclimb import simulation
from dynaclimb.analysis import limitcycle
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.simulation.compiled import complementarity, slide
from dynaclimb.simulation.compiled.layout import pack
from dynaclimb.params import preset, with_overrides
from lawhelpers import assert_same_run, check_energy_law, check_flight_laws, check_stance

SIM = preset("paper-sim")
ROCKING = ["A=0.68", "omega=62.6"]
"""Each leap the bottom corner strikes the stance wall, the top one leaves, and sticking the
bottom one would need the wall to pull: it slides up for 0.13-1.3 ms until the top corner
lands again (9 Painleve resolutions in 12 leaps)."""
SLIP_IMPACT = ["A=0.5105263157894737", "omega=50.0"]
"""One impact in the transient whose no-slip impulse would pull: a sliding impact."""


def design(sets):
    return with_overrides(SIM, sets)


def general(p, **kw):
    return simulation.simulate(p, engine="reference", **kw)


def _state(p, corner, wall, sigma, th, thd, t, vt):
    """A sliding-stance state: the compiled engine's (x, y, x_dot, y_dot) for the reference."""
    r = slide.slide_eval(pack(p), corner, wall, sigma, 0.0, t, th, thd, vt)
    phi, phid, phidd = p.drive.phi(t)
    q = np.array([r[0], 0.3 - r[1], th, phi])
    qd = np.array([r[2], r[3], thd, phid])
    return r, q, qd, phidd


designs = st.tuples(st.floats(0.3, 0.7), st.floats(50.0, 90.0), st.floats(0.045, 0.09),
                    st.floats(0.03, 0.078), st.floats(0.0, 0.01))
states = st.tuples(st.integers(0, 3), st.integers(0, 1), st.sampled_from([-1.0, 1.0]),
                   st.floats(-0.7, 0.7), st.floats(-20.0, 20.0), st.floats(0.0, 0.2),
                   st.floats(-0.5, 0.5))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(dsg=designs, state=states)
def test_sliding_dynamics_is_the_general_paths(dsg, state):
    A, omega, l_p, W, hinge = dsg
    p = design([f"A={A!r}", f"omega={omega!r}", f"l_p={l_p!r}", f"W={W!r}", f"hinge_height={hinge!r}"])
    corner, wall, sigma, th, thd, t, vt = state
    r, q, qd, phidd = _state(p, corner, wall, sigma, th, thd, t, vt)
    cp = ct.ContactPoint(corner, wall, ct.SLIP_UP if sigma > 0 else ct.SLIP_DOWN)
    qdd, tau, lam = ct.mode_dynamics(q, qd, p.robot, p.gravity.g_eff, phidd, (cp,), math.inf)
    # away from the sliding mode's singularity (its determinant through zero: Painleve)
    assume(np.all(np.isfinite(qdd)) and abs(qdd[2]) < 1e6)
    acc = 1.0 + np.abs(qdd[:3]).max()
    np.testing.assert_allclose([r[13], r[14], r[4]], qdd[:3], rtol=0, atol=1e-11 * acc)
    force = 1.0 + abs(lam[0, 1])
    assert abs(r[7] - lam[0, 0]) < 1e-11 * force and abs(r[8] - lam[0, 1]) < 1e-11 * force
    assert abs(r[6] - tau) < 1e-11 * (1.0 + abs(tau))
    # the corner's velocity: on the wall, sliding at vt; the friction law lambda_t = -sigma mu lambda_n
    v = ct.contact_kinematics(q, qd, p.robot, corner, wall)[1]
    assert abs(v[0]) < 1e-15 and v[1] == pytest.approx(vt, abs=1e-15)
    assert r[8] == pytest.approx(-sigma * ct.MU_LIMIT * r[7], rel=1e-12, abs=1e-300)
    # and the corner accelerates along the wall only: its normal acceleration is zero
    a_corner = model.corner_jacobian(q, p.robot, corner) @ qdd + model.corner_bias_acceleration(
        q, qd, p.robot, corner)
    assert abs(a_corner[0]) < 1e-10 * acc
    assert r[5] == pytest.approx(a_corner[1], abs=1e-10 * acc)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(dsg=designs, state=states, dv=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5),
                                                st.floats(-10.0, 10.0)))
def test_sliding_impulse_is_the_general_paths(dsg, state, dv):
    A, omega, l_p, W, hinge = dsg
    p = design([f"A={A!r}", f"omega={omega!r}", f"l_p={l_p!r}", f"W={W!r}", f"hinge_height={hinge!r}"])
    corner, wall, sigma, th, thd, t, vt = state
    _, q, qd, _ = _state(p, corner, wall, sigma, th, thd, t, vt)
    qd = qd + np.array([dv[0], dv[1], dv[2], 0.0])
    cp = ct.ContactPoint(corner, wall, ct.SLIP_UP if sigma > 0 else ct.SLIP_DOWN)
    dq, i_tau, lam = ct.project_velocities(q, qd, p.robot, (cp,), math.inf)
    z = np.empty(7)
    state = np.array([rules.ContactState.SLIP_UP if sigma > 0 else rules.ContactState.SLIP_DOWN])
    complementarity.project(pack(p), th, q[3], qd, np.array([corner]), np.array([wall]), state, math.inf, z)
    scale = 1.0 + np.abs(dq).max()
    np.testing.assert_allclose(z[:3], dq[:3], rtol=0, atol=1e-12 * scale)
    assert dq[3] == 0.0 and abs(z[3]) < 1e-15  # the servo holds phi_dot: its impulsive torque works
    assert z[5] == pytest.approx(lam[0, 0], rel=1e-9, abs=1e-15)
    assert z[6] == pytest.approx(lam[0, 1], rel=1e-9, abs=1e-12)
    assert z[4] == pytest.approx(i_tau, rel=1e-9, abs=1e-15)
    after = qd + np.array([z[0], z[1], z[2], 0.0])
    v = ct.contact_kinematics(q, after, p.robot, corner, wall)[1]
    assert abs(v[0]) < 1e-12 * scale
    # the energy balance of the jump: Delta T = I_tau phi_dot - loss, loss at the mean velocity
    mid = 0.5 * (qd + after)
    loss = -float(z[5:7] @ ct.contact_kinematics(q, mid, p.robot, corner, wall)[1])
    dT = model.kinetic_energy(q, after, p.robot) - model.kinetic_energy(q, qd, p.robot)
    assert dT == pytest.approx(z[4] * qd[3] - loss, abs=1e-12 * (1.0 + abs(dT)))


def test_a_rocking_design_slides_on_the_fast_path_as_on_the_general_path():
    p = design(ROCKING)
    a, b = fast.simulate(p, leaps=40, record=False), general(p, leaps=40, record=False)
    assert_same_run(a, b)
    slides = [e for e in a.events if "slip+" in e.mode_after]
    assert len(slides) >= 30  # a slide nearly every leap (measured: 37 in 40 leaps)
    assert a.stats["painleve_fallbacks"] == b.stats["painleve_fallbacks"] == len(slides)
    # the slide ends when the other corner lands and sticks, 0.13-1.3 ms later
    for e in slides:
        nxt = a.events[a.events.index(e) + 1]
        assert nxt.kind == "impact" and nxt.wall == e.wall and nxt.corner != e.corner
        assert nxt.mode_after.endswith(":stick]") and 1e-4 < nxt.t - e.t < 2e-3


def test_sliding_samples_obey_the_laws_and_match_the_general_path():
    p = design(ROCKING)
    a, b = fast.simulate(p, leaps=12, record=True), general(p, leaps=12, record=True)
    assert len(a.t) == len(b.t)
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-10)
    assert [a.modes[i] for i in a.mode] == [b.modes[i] for i in b.mode]
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-9)
    for key in ("motor_work", "impact_loss", "friction_work", "kinetic", "potential"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=0, atol=1e-9, err_msg=key)
    # friction does negative work while the corner slides, and only then
    assert a.friction_work[-1] < -1e-4
    sliding = np.array(["slip" in a.modes[i] for i in a.mode])
    steps = np.diff(a.friction_work)
    assert np.all(steps <= 1e-15) and np.all(steps[~sliding[1:] & ~sliding[:-1]] == 0.0)
    # motor work = change in energy + impact losses + friction losses, on the compiled engine's samples
    check_energy_law(a)
    check_stance(a)
    assert check_flight_laws(a) > 100


def test_a_sliding_impact_runs_on_the_fast_path():
    p = design(SLIP_IMPACT)
    a, b = fast.simulate(p, leaps=10, record=True), general(p, leaps=10, record=True)
    assert_same_run(a, b)
    assert a.stats["painleve_fallbacks"] == b.stats["painleve_fallbacks"] >= 1
    check_energy_law(a)


def test_mirror_symmetric_slides():
    # from the symmetric start, the drive phase shifted by pi mirrors the motion
    # (x, theta, phi -> -x, -theta, -phi): the same slides at the same times, on the other walls
    p = design(ROCKING)
    q = with_overrides(p, ["phase=3.141592653589793"])
    a = fast.simulate(p, leaps=12, record=False)
    m = fast.simulate(q, leaps=12, record=False)
    ga = [(e.kind, e.mode_after.replace("left", "L").replace("right", "R")) for e in a.events[:-1]]
    gm = [(e.kind, e.mode_after.replace("left", "R").replace("right", "L")) for e in m.events[:-1]]
    assert any("slip" in g[1] for g in ga) and ga == gm
    np.testing.assert_allclose([e.t for e in m.events], [e.t for e in a.events], rtol=0, atol=1e-12)


def test_steady_and_floquet_through_slides_matches_the_limit_cycle():
    p = design(ROCKING)
    r = floquet.steady_and_floquet(p)
    assert r.ok and r.converged and r.stable
    lc = limitcycle.limit_cycle(p, engine="reference")
    assert r.corner == lc.fixed_point.corner
    np.testing.assert_allclose(r.z, lc.fixed_point.z, rtol=0, atol=1e-8)
    assert abs(r.dy_leap - lc.dy_leap) < 1e-9
    np.testing.assert_allclose(np.abs(r.multipliers[:2]), np.abs(lc.multipliers[:2]), rtol=0, atol=1e-6)


def test_a_lift_off_that_cannot_separate_slides():
    # the sticking corner's normal force reaches zero but separating would drive it into the
    # wall: both paths forbid sticking, take the large-mu slide (down here) and record a
    # "slip" event; 45-96 us later the sliding corner lifts off
    p = design(["A=0.6757639670112099", "omega=86.66173239361068", "W=0.0572437341282142",
                "l_p=0.08038628067206247", "hinge_height=0.002871455245646074"])
    a = fast.simulate(p, leaps=None, t_end=0.033, record=True)
    b = general(p, leaps=None, t_end=0.033, record=True)
    assert_same_run(a, b)
    slips = [e for e in a.events if e.kind == "slip"]
    assert len(slips) == 2 and all(e.mode_after.endswith(":slip-]") for e in slips)
    for e in slips:
        nxt = a.events[a.events.index(e) + 1]
        assert nxt.kind == "liftoff" and nxt.corner == e.corner and 0 < nxt.t - e.t < 1e-4
    assert a.stats["painleve_fallbacks"] == b.stats["painleve_fallbacks"] == 2
    check_energy_law(a)
    np.testing.assert_allclose(a.friction_work, b.friction_work, rtol=0, atol=1e-10)


def test_a_slide_that_stops_sticks_again():
    # the corner slides (a lift-off that cannot separate), its tangential speed reverses, and
    # at 1e-9 m/s (below the reference's "not sliding" speed) sticking is consistent:
    # a "stick" event, the velocity projected to rest, and a sticking stance again
    p = design(["A=0.574", "omega=68.55", "W=0.0562", "l_p=0.0792"])
    a, b = fast.simulate(p, leaps=20, record=False), general(p, leaps=20, record=False)
    assert_same_run(a, b)
    sticks = [e for e in a.events if e.kind == "stick"]
    assert len(sticks) >= 10 and all(e.mode_after.endswith(":stick]") for e in sticks)
    for e in sticks:
        before = a.events[a.events.index(e) - 1]
        assert before.mode_after == e.mode_after.replace(":stick]", ":slip-]") or \
            before.mode_after == e.mode_after.replace(":stick]", ":slip+]")
    assert a.stats["painleve_fallbacks"] == b.stats["painleve_fallbacks"]
    rec = fast.simulate(p, leaps=6, record=True)
    check_energy_law(rec)
    check_stance(rec)
