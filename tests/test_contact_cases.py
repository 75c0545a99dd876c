"""Contact cases built on purpose, each checked against its law (docs/conventions.md).

A start state with a corner exactly on a wall is a closed contact at the start
(:func:`dynaclimb.simulation.reference.simulate`).  The cases:

* one corner on the left or the right wall (all four corners): a sticking corner stays put;
* two corners on the same wall (the body flat against it): the "two-point" mode, body still;
* two corners on opposite walls (the paper-experiment body's diagonal exceeds d): wedged,
  always ending in a reported status (jammed, or unjammed) -- never an exception;
* finite Coulomb friction: |F_t| = mu F_n while sliding, friction opposes the slip, a large mu
  sticks until the no-slip force leaves the cone; any mu below the no-slip gait's need slips;
* Newton restitution at impact: v_n+ = -e v_n-;
* the no-slip (mu = inf) Painleve-type inconsistency at an impact: detected, reported, and
  resolved by the large-mu limit; a finite mu has a regular slip answer;
* a start with a corner outside the channel is a ParameterError.

The last group of tests pins down simulator bugs these laws once found (a decelerating slide
rejected, a lift-off guard re-entering its mode at one instant, stick/slip changes not logged).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings, strategies as st

from dynaclimb.model import contact
from dynaclimb import simulation
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams, ParameterError, preset
from dynaclimb.environment import Environment
from dynaclimb.trajectory import Status
from lawhelpers import check_stance, contacts_of, segments, vary, wall_x

PROPERTY = dict(deadline=None, derandomize=True, database=None,
                phases=[Phase.explicit, Phase.generate],  # no shrinking: each example is a run
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

BL, BR, TL, TR = range(4)
LEFT, RIGHT = 0, 1


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------










def touching_start(p: ClimberParams, corner: int, wall: int, theta: float, **rest) -> dict:
    """Start with ``corner`` exactly on ``wall`` at body angle ``theta`` (hinge y = 0)."""
    a, b = model.corner_offsets(p.robot)[corner]
    x = wall_x(wall, p.channel.d) - (a * math.sin(theta) + b * math.cos(theta))
    return {"x": x, "y": 0.0, "theta": theta, "x_dot": 0.0, "y_dot": 0.0, "theta_dot": 0.0, **rest}


def corner_velocity(p: ClimberParams, q, qd, corner: int) -> np.ndarray:
    return model.corner_jacobian(np.asarray(q, float), p.robot, corner) @ np.asarray(qd, float)




def check_body_still_when_two_stick(tr) -> int:
    """With two sticking corners (same wall or opposite walls) the rigid body cannot move."""
    n = 0
    for a, b, label in segments(tr):
        cs = contacts_of(label)
        if len(cs) < 2 or any(s != "stick" for _, _, s in cs):
            continue
        np.testing.assert_allclose(
            tr.q[a:b, :3], np.broadcast_to(tr.q[a, :3], (b - a, 3)), rtol=0, atol=1e-9,
            err_msg=f"two-contact law: the body must not move while {label} (t={tr.t[a]:.6f} s)")
        np.testing.assert_allclose(
            tr.qd[a:b, :3], 0.0, rtol=0, atol=1e-7,
            err_msg=f"two-contact law: the body must be at rest while {label}")
        n += b - a
    return n


def check_no_event_loop(tr) -> None:
    """No event repeats at the same instant with the same kind, corner, wall and next mode."""
    seen: list[tuple] = []
    for ev in tr.events:
        key = (ev.kind, ev.corner, ev.wall, ev.mode_after)
        assert not any(k == key and abs(t - ev.t) < 1e-12 for t, k in seen), (
            f"event-loop law: {ev.kind} of {ev.corner}@{ev.wall} -> {ev.mode_after} repeats at the "
            f"same instant t={ev.t!r} s (status {tr.status.value}: {tr.message})")
        seen.append((ev.t, key))


# --------------------------------------------------------------------------------------------
# shared runs
# --------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def steady_impact():
    """The paper-sim steady gait (mu = inf) and a late impact event of it."""
    tr = simulation.simulate(preset("paper-sim"), leaps=30)
    return tr, tr.impacts()[-3]


def steady_start(**contact_settings) -> ClimberParams:
    """paper-sim started right after a late steady impact (corner on the wall, at rest)."""
    _, ev = steady_impact()
    q, qd = ev.q_after, ev.qd_after
    start = {"x": q[0], "y": q[1], "theta": q[2], "x_dot": qd[0], "y_dot": qd[1],
             "theta_dot": qd[2], "t0": ev.t}
    sections = {"start": start}
    if contact_settings:
        sections["contact"] = contact_settings
    return vary(preset("paper-sim"), **sections)


@functools.lru_cache(maxsize=None)
def first_stance(mu: float):
    """One stance from the steady post-impact start with friction mu, the flight after it and
    the next impact (half a forcing period is 0.045 s)."""
    p = steady_start(mu=mu)
    return simulation.simulate(p, t_end=p.start.t0 + 0.05)


# --------------------------------------------------------------------------------------------
# one corner against a wall
# --------------------------------------------------------------------------------------------

ONE_CORNER = [
    # corner, wall, theta, drive phase (chosen so the pendulum presses the corner on), x_dot
    (BL, LEFT, 0.15, 1.5 * math.pi, -0.05),
    (BR, RIGHT, -0.15, 0.5 * math.pi, 0.05),
    (TL, LEFT, -0.2, 0.0, -0.05),
    (TR, RIGHT, 0.2, math.pi, 0.05),
]


@pytest.mark.parametrize("corner, wall, theta, phase, x_dot", ONE_CORNER,
                         ids=[f"{model.CORNERS[c]}@{model.WALLS[w]}" for c, w, *_ in ONE_CORNER])
def test_one_corner_stance_sticks(corner, wall, theta, phase, x_dot):
    p0 = preset("paper-sim")
    p = vary(p0, start=touching_start(p0, corner, wall, theta, x_dot=x_dot),
             drive={"phase": phase})
    tr = simulation.simulate(p, t_end=0.05)
    a, b, label = segments(tr)[0]
    assert (corner, wall, "stick") in contacts_of(label), (
        f"a corner touching a wall at the start is a closed contact: expected "
        f"{model.CORNERS[corner]}@{model.WALLS[wall]}:stick at t0, got {label}")
    assert tr.t[b - 1] - tr.t[a] > 1e-3, "the stance must last (else nothing is checked)"
    v = corner_velocity(p, tr.q[a], tr.qd[a], corner)
    np.testing.assert_allclose(v, 0.0, atol=1e-12,
                               err_msg="stick law: the start impact must stop the corner")
    # the wall pushes (normal force >= 0) throughout the stance
    F = tr.forces[a:b, corner, 0] * model.wall_sign(wall)
    assert np.all(F >= -1e-9), "contact law: the wall can only push"
    assert check_stance(tr) > 10


@settings(max_examples=6, **PROPERTY)
@given(corner=st.sampled_from([BL, BR, TL, TR]), tilt=st.floats(0.02, 0.3),
       speed=st.floats(0.0, 0.2), phase=st.floats(0.0, 2 * math.pi))
def test_touching_start_never_raises_and_sticking_corners_stay(corner, tilt, speed, phase):
    wall = LEFT if corner in (BL, TL) else RIGHT
    # tilt so that the other corners are inside the channel
    theta = tilt if corner in (BL, TR) else -tilt
    p0 = preset("paper-sim")
    toward = -1.0 if wall == LEFT else 1.0
    p = vary(p0, start=touching_start(p0, corner, wall, theta, x_dot=toward * speed),
             drive={"phase": phase})
    tr = simulation.simulate(p, t_end=0.03)
    assert isinstance(tr.status, Status)
    assert tr.status not in (Status.SOLVER_ERROR, Status.LEFT_CHANNEL), tr.message
    check_stance(tr)
    check_body_still_when_two_stick(tr)


# --------------------------------------------------------------------------------------------
# two corners on the same wall
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("wall, phase", [(LEFT, 1.5 * math.pi), (RIGHT, 0.5 * math.pi)],
                         ids=["left", "right"])
def test_two_point_contact_flat_on_wall(wall, phase):
    p0 = preset("paper-sim")
    d, W = p0.channel.d, p0.robot.W
    x = -(d - W) / 2 if wall == LEFT else (d - W) / 2
    p = vary(p0, start={"x": x, "theta": 0.0, "theta_dot": 0.0}, drive={"phase": phase})
    tr = simulation.simulate(p, t_end=0.03)
    a, b, label = segments(tr)[0]
    assert label.startswith("two-point"), f"flat on the wall must start in two-point; got {label}"
    pair = {(BL, wall, "stick"), (TL, wall, "stick")} if wall == LEFT else \
        {(BR, wall, "stick"), (TR, wall, "stick")}
    assert set(contacts_of(label)) == pair, label
    assert tr.t[b - 1] - tr.t[a] > 1e-3, "the two-point phase must last"
    assert check_body_still_when_two_stick(tr) >= b - a
    check_stance(tr)


def test_two_point_contact_reached_by_impact():
    """Top-left pinned, the body swings its bottom-left corner onto the same wall."""
    p0 = preset("paper-sim")
    d, W = p0.channel.d, p0.robot.W
    p = vary(p0, start={"x": -(d - W) / 2, "theta": 0.0, "theta_dot": 0.0},
             drive={"phase": math.pi})
    tr = simulation.simulate(p, t_end=0.03)
    two = [s for s in segments(tr) if s[2].startswith("two-point")]
    assert two, f"expected a two-point mode; modes {tr.modes}"
    assert any(e.kind == "impact" and e.mode_after.startswith("two-point") for e in tr.events)
    assert check_body_still_when_two_stick(tr) > 10
    check_stance(tr)


# --------------------------------------------------------------------------------------------
# two corners on opposite walls: wedged
# --------------------------------------------------------------------------------------------


def wedged_params(sign: int, phase: float, A: float | None = None) -> ClimberParams:
    """paper-experiment with two diagonal corners on opposite walls (diagonal 0.0716 > d)."""
    p0 = preset("paper-experiment")
    r, d = p0.robot, p0.channel.d
    assert math.hypot(r.L, r.W) > d
    # bottom-left on the left wall and top-right on the right one: L sin + W cos = d
    theta = math.asin(d / math.hypot(r.L, r.W)) - math.atan2(r.W, r.L)
    if sign > 0:
        start = touching_start(p0, BL, LEFT, theta)
    else:
        start = touching_start(p0, BR, RIGHT, -theta)
    drive = {"phase": phase} if A is None else {"phase": phase, "A": A}
    return vary(p0, start=start, drive=drive)


WEDGES = [(1, 0.25 * math.pi, None), (1, 0.5 * math.pi, None), (-1, 1.5 * math.pi, None),
          (1, 0.0, None), (-1, 0.75 * math.pi, 0.03), (-1, 1.5 * math.pi, 0.03), (1, 0.0, 0.01)]


@pytest.mark.parametrize("sign, phase, A", WEDGES)
def test_wedged_start_ends_in_a_reported_outcome(sign, phase, A):
    p = wedged_params(sign, phase, A)
    gaps = contact.gap(np.array([p.start.x, p.start.y, p.start.theta, 0.0]), p.robot, p.channel.d)
    assert np.sum(np.abs(gaps) < 1e-12) == 2, "the start must touch both walls"
    tr = simulation.simulate(p, t_end=3 * 2 * math.pi / p.drive.omega)  # never raises
    assert isinstance(tr.status, Status) and tr.message
    assert tr.status not in (Status.SOLVER_ERROR, Status.LEFT_CHANNEL), tr.message
    touching = {(c, w) for c, w in zip(*np.nonzero(np.abs(gaps) < 1e-12))}
    first = {(c, w) for c, w, _ in contacts_of(tr.modes[tr.mode[0]])}
    assert first and first <= touching, (
        f"the touching corners are closed contacts at the start (one may release at once); "
        f"got {tr.modes[tr.mode[0]]}")
    last = tr.modes[tr.mode[-1]]
    if tr.status is Status.JAMMED:
        assert last.startswith("wedged"), "a jammed run must end wedged"
    check_body_still_when_two_stick(tr)
    check_stance(tr)


def test_weak_drive_jams_the_wedged_body():
    """With unbounded friction a wedge is self-locking: a squeeze along the line of the two
    corners (no net force or moment) always keeps both normal forces positive."""
    p = wedged_params(1, 0.0, A=0.01)
    tr = simulation.simulate(p, t_end=3 * 2 * math.pi / p.drive.omega)
    assert tr.status is Status.JAMMED, (
        f"a wedge the drive cannot break must be reported as JAMMED; got {tr.status}: {tr.message}")
    assert tr.t[-1] - tr.t[0] == pytest.approx(p.tolerances.jam_time * 2 * math.pi / p.drive.omega)
    assert check_body_still_when_two_stick(tr) > 100


# --------------------------------------------------------------------------------------------
# finite friction
# --------------------------------------------------------------------------------------------


def check_coulomb_slip(tr) -> int:
    """While sliding: |F_t| = mu F_n, F_n >= 0 and the friction opposes the slip."""
    p = tr.params
    mu = p.contact.mu
    n = 0
    for a, b, label in segments(tr):
        for corner, wall, state in contacts_of(label):
            if state == "stick":
                continue
            sigma = 1.0 if state == "slip+" else -1.0
            for i in range(a, b):
                Fn = tr.forces[i, corner, 0] * model.wall_sign(wall)
                Ft = tr.forces[i, corner, 1]
                assert Fn >= -1e-9, f"Coulomb law: the wall only pushes ({label}, t={tr.t[i]:.6f})"
                assert abs(Ft) == pytest.approx(mu * Fn, rel=1e-9, abs=1e-9), (
                    f"Coulomb law: |F_t| must equal mu F_n while sliding ({label}, t={tr.t[i]:.6f}: "
                    f"F_t={Ft:.6g}, mu F_n={mu * Fn:.6g})")
                assert sigma * Ft <= 1e-9, f"Coulomb law: friction opposes the slip ({label})"
                vt = corner_velocity(p, tr.q[i], tr.qd[i], corner)[1]
                assert sigma * vt >= -1e-6, (
                    f"Coulomb law: a {state} corner moves {'up' if sigma > 0 else 'down'} "
                    f"(v_t={vt:.3g} m/s at t={tr.t[i]:.6f})")
                n += 1
    return n


@settings(max_examples=6, **PROPERTY)
@given(mu=st.floats(0.02, 0.6))
def test_finite_friction_slip_obeys_coulomb(mu):
    tr = first_stance(mu)
    assert isinstance(tr.status, Status)
    assert any("slip" in m for m in tr.modes), f"mu={mu:g} must slip in the stance; {tr.modes}"
    assert check_coulomb_slip(tr) > 5
    check_stance(tr)


def test_low_friction_slips_from_the_start_and_large_friction_sticks():
    low = first_stance(0.05)
    assert segments(low)[0][2].endswith(":slip-]"), (
        f"mu=0.05 is below the stance's initial |F_t/F_n|: the corner must slide at once; "
        f"got {segments(low)[0][2]}")
    assert check_coulomb_slip(low) > 10
    high = first_stance(100.0)
    a, b, label = segments(high)[0]
    assert label.endswith(":stick]"), f"mu=100: the same start must stick; got {label}"
    assert high.t[b - 1] - high.t[a] > 5e-3
    check_stance(high)


def _ratio_crossing(tr, mu: float) -> float:
    """First time in the (no-slip) first stance where |F_t| reaches mu F_n (linear interpolation)."""
    a, b, label = segments(tr)[0]
    (corner, wall, _), = contacts_of(label)
    Fn = tr.forces[a:b, corner, 0] * model.wall_sign(wall)
    Ft = tr.forces[a:b, corner, 1]
    g = mu * Fn - np.abs(Ft)
    k = int(np.argmax(g < 0))
    assert k > 0 and g[k] < 0, "the no-slip stance must leave the friction cone"
    t0, t1 = tr.t[a + k - 1], tr.t[a + k]
    return float(t0 + (t1 - t0) * g[k - 1] / (g[k - 1] - g[k]))


@pytest.mark.parametrize("mu", [1.0, 3.0, 20.0])
def test_slip_onset_where_the_no_slip_force_leaves_the_cone(mu):
    """Sticking does not depend on mu, so a finite-mu run follows the no-slip stance exactly
    until |F_t| = mu F_n there, and only then slips."""
    noslip = first_stance(math.inf)
    finite = first_stance(mu)
    a, b, label = segments(finite)[0]
    assert label.endswith(":stick]"), f"mu={mu:g}: the stance must begin sticking; got {label}"
    assert "slip" in segments(finite)[1][2], (
        f"mu={mu:g}: the stick must end in slip (the no-slip force leaves every finite cone "
        f"before lift-off); next mode {segments(finite)[1][2]}")
    t_slip = finite.t[b - 1]
    assert t_slip == pytest.approx(_ratio_crossing(noslip, mu), abs=2e-6), (
        "friction law: slip must begin where the no-slip |F_t/F_n| reaches mu")
    common = np.intersect1d(noslip.t[noslip.t < t_slip], finite.t[finite.t < t_slip])
    assert len(common) > 10
    qa = noslip.q[np.searchsorted(noslip.t, common)]
    qb = finite.q[np.searchsorted(finite.t, common)]
    np.testing.assert_allclose(qb, qa, rtol=0, atol=1e-10,
                               err_msg="friction law: before slip onset the stance ignores mu")


@settings(max_examples=5, **PROPERTY)
@given(fraction=st.floats(0.02, 0.9))
def test_friction_below_the_no_slip_need_changes_the_gait(fraction):
    """mu_required = max |F_t/F_n| over the no-slip stance and impact; any mu below it slips."""
    noslip = first_stance(math.inf)
    a, b, label = segments(noslip)[0]
    (corner, wall, _), = contacts_of(label)
    Fn = noslip.forces[a:b, corner, 0] * model.wall_sign(wall)
    Ft = noslip.forces[a:b, corner, 1]
    ok = Fn > 0
    _, ev = steady_impact()
    mu_required = max(float(np.max(np.abs(Ft[ok]) / Fn[ok])),
                      abs(ev.impulse[1] / ev.impulse[0]))
    mu = fraction * min(mu_required, 50.0)
    tr = first_stance(mu)
    assert any("slip" in m for m in tr.modes), (
        f"mu={mu:.3g} < mu_required={mu_required:.3g}: the corner must slide somewhere in the "
        f"stance; modes {tr.modes}")
    # and the gait changes: the next impact differs from the no-slip one
    nxt_noslip = noslip.impacts()[0]
    nxt = tr.impacts()
    if nxt:
        assert abs(nxt[0].t - nxt_noslip.t) > 1e-9 and \
            np.max(np.abs(np.subtract(nxt[0].q_before, nxt_noslip.q_before))) > 1e-9, (
                "friction law: sliding in the stance must change the next impact")


def test_large_mu_tends_to_the_no_slip_gait():
    """Coulomb friction with mu -> inf approaches the no-slip gait (dy per leap converges)."""
    def dy(mu):
        tr = simulation.simulate(steady_start(mu=mu), leaps=6)
        y = [model.com(np.array(e.q_after), tr.params.robot)[1] for e in tr.impacts()]
        return float(np.mean(np.diff(y)[-2:]))

    ref = dy(math.inf)
    errors = [abs(dy(mu) - ref) for mu in (30.0, 300.0, 3000.0)]
    assert errors[0] > errors[1] > errors[2], (
        f"friction law: dy(mu) must approach the no-slip dy as mu grows; errors {errors}")
    assert errors[2] < 1e-5


# --------------------------------------------------------------------------------------------
# restitution
# --------------------------------------------------------------------------------------------


@settings(max_examples=5, **PROPERTY)
@given(e=st.floats(0.05, 0.95))
def test_restitution_reverses_normal_velocity(e):
    p = vary(preset("paper-sim"), contact={"e": e})
    tr = simulation.simulate(p, leaps=4, t_end=0.3)
    impacts = tr.impacts()
    assert impacts
    for ev in impacts:
        c, w = model.CORNERS.index(ev.corner), model.WALLS.index(ev.wall)
        sign = model.wall_sign(w)
        vn_before = sign * corner_velocity(p, ev.q_before, ev.qd_before, c)[0]
        vn_after = sign * corner_velocity(p, ev.q_after, ev.qd_after, c)[0]
        assert vn_before < 0
        if -e * vn_before <= p.tolerances.zeno_velocity:
            # a rebound below zeno_velocity ends the Zeno series: the corner settles
            assert vn_after == pytest.approx(0.0, abs=1e-12), "a settled corner is at rest"
            continue
        assert vn_after == pytest.approx(-e * vn_before, rel=1e-9, abs=1e-12), (
            f"restitution law: v_n+ = -e v_n- at t={ev.t:.6f} s ({ev.corner}@{ev.wall}): "
            f"v_n- = {vn_before:.6g}, v_n+ = {vn_after:.6g}, e = {e:g}")
        assert ev.qd_after[3] == ev.qd_before[3], "phi_dot is prescribed"


# --------------------------------------------------------------------------------------------
# Painleve-type inconsistency of the no-slip impact
# --------------------------------------------------------------------------------------------

# bottom-left corner on the left wall, sliding up at ~4.6 cm/s while approaching at ~0.5 mm/s
PAINLEVE_Q = np.array([-0.02000001, -0.02053179, 0.00098845, -0.03136466])
PAINLEVE_QD = np.array([-4.69307442e-04, 3.23767494e-02, 6.97030215e-01, -3.49310702e+01])


def independent_stick_impulse(p, q, qd, corner, wall):
    """No-slip impact solved here from eq. (2) with model.py only: unknowns (dqd, I_tau, Lambda)
    with M dqd = e_phi I_tau + J_w^T Lambda, dphi_dot = 0, J_w (qd + dqd) = 0."""
    M = model.mass_matrix(q, p.robot)
    J = model.corner_jacobian(q, p.robot, corner).copy()
    J[0] *= 1.0 if wall == LEFT else -1.0  # wall frame: normal into the channel
    A = np.zeros((7, 7))
    rhs = np.zeros(7)
    A[:4, :4] = M
    A[3, 4] = -1.0
    A[:4, 5:] = -J.T
    A[4, 3] = 1.0
    A[5:, :4] = J
    rhs[5:] = -J @ qd
    z = np.linalg.solve(A, rhs)
    return z[:4], z[4], z[5:], J


def test_painleve_impact_detected_and_resolved_by_large_mu_limit():
    p = preset("paper-sim")
    r, g = p.robot, p.gravity.g_eff
    q, qd = PAINLEVE_Q, PAINLEVE_QD
    assert abs(contact.gap(q, r, p.channel.d)[BL, LEFT]) < 1e-9
    _, _, lam, J = independent_stick_impulse(p, q, qd, BL, LEFT)
    v = J @ qd
    assert v[0] < 0, "the corner approaches the wall: separating is inconsistent"
    assert lam[0] < 0, "sticking needs a pulling impulse: the no-slip impact is inconsistent"

    sol = contact.solve_contacts(q, qd, r, g, 0.0, [(BL, LEFT)], mu=math.inf, level="impulse")
    assert sol.ok
    assert sol.message.startswith("painleve"), (
        f"Painleve law: the no-slip inconsistency must be reported; message {sol.message!r}")
    (cp,), (ln, lt) = sol.contacts, sol.wall_forces[0]
    assert cp.state in (contact.SLIP_UP, contact.SLIP_DOWN)
    assert ln >= 0 and abs(lt) == pytest.approx(contact.MU_LIMIT * ln, rel=1e-9), (
        "the large-mu fallback must be a Coulomb slip with mu = MU_LIMIT")
    v_after = J @ (qd + sol.qdd_or_dqd)
    assert v_after[0] == pytest.approx(0.0, abs=1e-12), "e=0: the corner stops in the normal"
    assert np.sign(v_after[1]) == (1 if cp.state == contact.SLIP_UP else -1)
    assert lt * v_after[1] <= 0, "friction opposes the slip"
    lim = contact.solve_contacts(q, qd, r, g, 0.0, [(BL, LEFT)], mu=contact.MU_LIMIT,
                                 level="impulse")
    np.testing.assert_allclose(sol.qdd_or_dqd, lim.qdd_or_dqd, rtol=1e-12, atol=1e-15,
                               err_msg="mu = inf falls back to exactly the mu = MU_LIMIT answer")


@pytest.mark.parametrize("mu", [0.05, 0.3, 1.0, 5.0])
def test_painleve_state_with_finite_mu_slips_without_message(mu):
    p = preset("paper-sim")
    q, qd = PAINLEVE_Q, PAINLEVE_QD
    sol = contact.solve_contacts(q, qd, p.robot, p.gravity.g_eff, 0.0, [(BL, LEFT)], mu=mu,
                                 level="impulse")
    assert sol.ok and sol.message == "", f"finite mu has a regular answer; got {sol.message!r}"
    (cp,), (ln, lt) = sol.contacts, sol.wall_forces[0]
    assert cp.state in (contact.SLIP_UP, contact.SLIP_DOWN)
    assert ln > 0 and abs(lt) == pytest.approx(mu * ln, rel=1e-9), "Coulomb: |Lambda_t| = mu Lambda_n"
    _, _, _, J = independent_stick_impulse(p, q, qd, BL, LEFT)
    v_after = J @ (qd + sol.qdd_or_dqd)
    assert v_after[0] == pytest.approx(0.0, abs=1e-12)
    assert lt * v_after[1] < 0, "friction opposes the slip"


@settings(max_examples=40, **PROPERTY)
@given(corner=st.sampled_from([BL, BR, TL, TR]), tilt=st.floats(0.0, 0.3),
       phi=st.floats(-0.5, 0.5), y_dot=st.floats(-1.0, 1.0), theta_dot=st.floats(-40.0, 40.0),
       phi_dot=st.floats(-35.0, 35.0), approach=st.floats(1e-4, 0.5))
def test_painleve_detected_exactly_when_no_slip_impact_is_inconsistent(
        corner, tilt, phi, y_dot, theta_dot, phi_dot, approach):
    """Search the impact states of a corner hitting its wall: the simulator reports Painleve iff
    the independently solved no-slip impulse would have to pull."""
    p = preset("paper-sim")
    wall = LEFT if corner in (BL, TL) else RIGHT
    theta = tilt if corner in (BL, TR) else -tilt
    s = touching_start(p, corner, wall, theta)
    q = np.array([s["x"], 0.0, theta, phi])
    qd = np.array([0.0, y_dot, theta_dot, phi_dot])
    J = model.corner_jacobian(q, p.robot, corner)
    sign = 1.0 if wall == LEFT else -1.0
    qd[0] = (-approach - sign * (J[0] @ qd)) * sign  # normal approach speed = approach
    assume(contact.gap(q, p.robot, p.channel.d).min() > -1e-12)
    _, _, lam, Jw = independent_stick_impulse(p, q, qd, corner, wall)
    assert (Jw @ qd)[0] == pytest.approx(-approach)
    assume(abs(lam[0]) > 1e-9)
    sol = contact.solve_contacts(q, qd, p.robot, p.gravity.g_eff, 0.0, [(corner, wall)],
                                 mu=math.inf, level="impulse")
    assert sol.ok
    painleve = sol.message.startswith("painleve")
    assert painleve == (lam[0] < 0), (
        f"Painleve law: reported={painleve} but the no-slip normal impulse is {lam[0]:.3g} N s")
    if not painleve:
        np.testing.assert_allclose(sol.wall_forces[0], lam, rtol=1e-8, atol=1e-12,
                                   err_msg="a consistent no-slip impact is the stick impulse")


# --------------------------------------------------------------------------------------------
# regressions: bugs these laws found in the simulator, fixed
# --------------------------------------------------------------------------------------------

# top-right corner on the right wall, sliding down at 0.2 m/s (no normal motion) after a
# sliding impact; Coulomb mu = 0.3.  In the slip- mode the wall pushes (F_n ~ 18 N) and the
# friction decelerates the slide (tangential acceleration > 0).
SLIDING_THETA = 0.30463308
SLIDING_T = 0.0344414


def sliding_state():
    p = vary(preset("paper-sim"), contact={"mu": 0.3})
    s = touching_start(p, TR, RIGHT, SLIDING_THETA)
    q = np.array([s["x"], 0.00413383, SLIDING_THETA, 0.33369387])
    qd = np.array([0.0, 0.0, -9.37239155, -26.06486454])
    J = model.corner_jacobian(q, p.robot, TR)
    qd[0] = -(J[0, 2] * qd[2])                       # no normal corner velocity
    qd[1] = -0.2 - J[1, 2] * qd[2]                   # sliding down at 0.2 m/s
    return p, q, qd


def test_decelerating_slide_is_a_consistent_coulomb_state():
    p, q, qd = sliding_state()
    mu, g = p.contact.mu, p.gravity.g_eff
    phi_ddot = p.drive.phi(SLIDING_T)[2]
    Jw, v, bias = contact.contact_kinematics(q, qd, p.robot, TR, RIGHT)
    assert v[0] == pytest.approx(0.0, abs=1e-12) and v[1] == pytest.approx(-0.2)
    # preconditions, from the mode's own vector field: slip- pushes, and decelerates the slide
    qdd, _, lam = contact.mode_dynamics(q, qd, p.robot, g, phi_ddot,
                                        (contact.ContactPoint(TR, RIGHT, contact.SLIP_DOWN),), mu)
    assert lam[0, 0] > 0 and lam[0, 1] == pytest.approx(mu * lam[0, 0])
    assert (Jw @ qdd + bias)[1] > 0
    sol = contact.solve_contacts(q, qd, p.robot, g, phi_ddot, [(TR, RIGHT)], mu=mu, level="force")
    assert sol.ok, f"Coulomb law: a sliding corner with F_n > 0 is a valid slip; {sol.message}"
    assert sol.contacts[0].state == contact.SLIP_DOWN


@pytest.mark.parametrize("case", ["paper-sim mu=0.3", "bottom-left start, painleve impact"])
def test_sliding_impact_does_not_stop_the_run(case):
    p0 = preset("paper-sim")
    if case == "paper-sim mu=0.3":
        p = vary(p0, contact={"mu": 0.3})  # second impact (t=0.0344 s) slides: ratio 0.43 > 0.3
    else:
        p = vary(p0, start=touching_start(p0, BL, LEFT, 0.15, x_dot=-0.05),
                 drive={"phase": math.pi})  # mu=inf; the impact at t=0.0102 s takes the
        # large-mu (painleve) fallback and ends sliding up, decelerating
    tr = simulation.simulate(p, leaps=4, t_end=0.2)
    assert tr.status is not Status.INCONSISTENT, (
        f"a consistent slip exists after the sliding impact; got {tr.status}: {tr.message}")


@pytest.mark.parametrize("case", ["one corner (paper-sim)", "wedged (paper-experiment)"])
def test_no_zero_time_event_loops(case):
    if case.startswith("one corner"):
        p0 = preset("paper-sim")
        p = vary(p0, start=touching_start(p0, BL, LEFT, 0.15, x_dot=-0.05),
                 drive={"phase": 0.5 * math.pi})  # loop at the top-right lift-off, t=0.02789 s
    else:
        p = wedged_params(1, 0.25 * math.pi)  # loop at t=0.0829 s
    tr = simulation.simulate(p, t_end=0.2)
    check_no_event_loop(tr)


def test_every_contact_mode_change_is_logged():
    tr = first_stance(1.0)  # stick -> slip+ in the stance, then lift-off
    event_times = {ev.t for ev in tr.events}
    segs = segments(tr)
    assert any("slip" in s[2] for s in segs)
    for (_, b0, l0), (a1, _, l1) in zip(segs, segs[1:]):
        if l0 != l1:
            assert tr.t[a1] in event_times, (
                f"event-log law: the mode change {l0} -> {l1} at t={tr.t[a1]:.6f} s has no event")


# paper-experiment (mu = inf) from rest with its bottom-left corner on the left wall, the drive's
# phase set so that the top-left corner's stick lift-off (t = 0.0346 s) comes with a
# tangential force of -1.2e-5 F_scale: separating is inconsistent, the force problem keeps the
# mode, the exclusion forbids sticking and gives the large-mu slip, whose normal force (1.2e-9
# F_scale) starts inside rules.START_BAND and falls -- so the release of falling forces solves
# again.  The phase window is some 7e-5 rad wide (5.41370 to 5.41374).
FALLING_AFTER_EXCLUSION = 5.4137377797792379


@pytest.mark.parametrize("walls", ["planes", "environment"])
def test_the_exclusion_holds_while_falling_forces_are_released(walls):
    """The re-solve of a falling force keeps the reset's exclusion: a wall never pulls.

    Without it the reference went back into the very stick mode the guard was leaving, whose
    normal force then starts at -6e-16 N and falls, where no guard sees it cross: it held the
    corner for 78 ms against a pull of up to 2.16 N, and its events parted from the compiled
    engine's (6 against 11).  The same walls as an environment run on the scene engines."""
    p0 = preset("paper-experiment")
    p = vary(p0, drive={"phase": FALLING_AFTER_EXCLUSION}, start=touching_start(p0, 0, 0, 0.0))
    if walls == "environment":
        p = dataclasses.replace(p, environment=Environment.parallel(p.channel.d))
    t_end = 2.0 * math.pi / p.drive.omega
    ref = simulation.simulate(p, leaps=None, t_end=t_end, engine="reference")
    fast = simulation.simulate(p, leaps=None, t_end=t_end, engine="compiled")
    assert fast.stats["engine"] == "compiled", fast.stats.get("fallback_reason")
    pulls = []
    for a, b, label in segments(ref):
        for corner, wall, _ in contacts_of(label):
            normal = ref.forces[a:b, corner, 0] * (1.0 if wall == 0 else -1.0)
            pulls.append(normal.min())
    assert min(pulls) > -1e-9, f"a wall pulls on a closed corner: normal force {min(pulls):.3g} N"
    assert [(e.kind, e.corner, e.wall, e.mode_after) for e in ref.events] == \
        [(e.kind, e.corner, e.wall, e.mode_after) for e in fast.events]
    assert max(abs(x.t - y.t) for x, y in zip(ref.events, fast.events)) < 1e-9


# --------------------------------------------------------------------------------------------
# bad starts
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("start", [
    {"x": 0.04},                                  # hinge on the right wall: a corner beyond it
    {"x": -0.03, "theta": 0.0},                   # left corners 1 cm beyond the left wall
    {"x": 0.0, "theta": 1.2},                     # tilted so far a top corner leaves
    {"x": 0.02 + 1e-5, "theta": 0.0},             # 10 um beyond the right wall
], ids=["hinge-on-wall", "left-beyond", "over-tilted", "10um-beyond"])
def test_start_outside_channel_is_a_parameter_error(start):
    p = vary(preset("paper-sim"), start=start)
    with pytest.raises(ParameterError) as info:
        simulation.simulate(p, leaps=1)
    text = str(info.value)
    assert "start" in text and "\n" not in text, f"one line naming 'start': {text!r}"


@settings(max_examples=25, **PROPERTY)
@given(x=st.floats(-0.05, 0.05), theta=st.floats(-1.0, 1.0))
def test_start_inside_iff_accepted(x, theta):
    p = vary(preset("paper-sim"), start={"x": x, "theta": theta})
    gaps = contact.gap(np.array([x, 0.0, theta, 0.0]), p.robot, p.channel.d)
    assume(abs(gaps.min()) > 1e-5)  # clear of the penetration tolerance
    if gaps.min() < 0:
        with pytest.raises(ParameterError, match="start"):
            simulation.simulate(p, leaps=1, t_end=1e-3)
    else:
        tr = simulation.simulate(p, leaps=1, t_end=1e-3)
        assert isinstance(tr.status, Status)
