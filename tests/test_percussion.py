"""The centre-of-percussion relation: closed forms, the impact law, and the simulation."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynaclimb import params
from dynaclimb.model import kinematics as model
from dynaclimb.analysis import percussion as pc
from dynaclimb.model.modes import ModeSystem

SIM = params.preset("paper-sim")
TR, BR = model.CORNERS.index("top-right"), model.CORNERS.index("bottom-right")


def _vectors(robot, theta, phi):
    q = np.array([0.0, 0.0, theta, phi])
    corners = model.corner_positions(q, robot)
    psi = theta + phi
    return corners[TR], corners[BR], np.array([math.sin(psi), math.cos(psi)])


angles = st.floats(-0.6, 0.6)


@settings(max_examples=40, deadline=None)
@given(theta=angles, phi=angles)
def test_mass_ratio_matches_the_closed_form(theta, phi):
    r = SIM.robot
    c, b, u = _vectors(r, theta, phi)
    want = float(c @ b) / (r.l_p * (c @ u + b @ u - r.l_p))
    got = pc.mass_ratio_for_percussion(r, theta, phi, TR)
    if 0 < want < 1:
        assert got == pytest.approx(want, rel=1e-9)
    else:
        assert math.isnan(got)


@settings(max_examples=40, deadline=None)
@given(theta=angles, phi=angles, s=st.floats(0.1, 0.9))
def test_pendulum_length_is_a_root_of_the_quadratic(theta, phi, s):
    r = replace(SIM.robot, m_b=0.3 * (1 - s), m_p=0.3 * s)
    c, b, u = _vectors(r, theta, phi)
    w = float((c + b) @ u)
    disc = w * w - 4 * float(c @ b) / s
    got = pc.pendulum_length_for_percussion(r, theta, phi, TR)
    roots = sorted(x for x in ((w - math.sqrt(disc)) / 2, (w + math.sqrt(disc)) / 2)
                   if 0 < x <= 1.0) if disc >= 0 else []
    if roots:
        assert min(abs(got - x) for x in roots) < 1e-9
    else:
        assert math.isnan(got)


@pytest.mark.parametrize("offset", [0.0, 0.01, -0.01])
def test_the_impact_law_stops_a_rigid_rotation_about_the_pivot_exactly_at_the_relation(offset):
    """Independent check through the simulator's own impact solver: a frozen robot
    (phi_dot = 0) rotating about its bottom-right corner strikes the right wall with its
    top-right corner; it stops dead iff (C - G).(G - B) = k^2."""
    theta = 0.35
    phi = SIM.drive.A  # the drive at omega t = pi/2: phi = A, phi_dot = 0 (a frozen robot)
    r0 = SIM.robot
    s = pc.mass_ratio_for_percussion(r0, theta, phi, TR) + offset
    total = r0.m_b + r0.m_p
    p = params.ClimberParams.from_dict({"robot": {"m_b": (1 - s) * total, "m_p": s * total}},
                                       base=SIM)
    q = np.array([0.0, 0.0, theta, phi])
    q[0] = 0.5 * p.channel.d - model.corner_positions(q, p.robot)[TR][0]  # C on the wall
    w = 3.0  # theta_dot (rad/s): the top turns toward the right wall
    B = model.corner_positions(q, p.robot)[BR]
    # theta grows clockwise, so a rotation about B at theta_dot = w moves the hinge at
    # v_H = -w z x (H - B)
    rH = q[:2] - B
    qd = np.array([w * rH[1], -w * rH[0], w, 0.0])
    assert abs(model.corner_jacobian(q, p.robot, BR)[:, :3] @ qd[:3]).max() < 1e-12
    sim = ModeSystem(p)
    imp = sim.solve_impulse(q, qd, [(TR, 1)], {})
    assert imp.ok
    after = qd + imp.qdd_or_dqd
    res = pc.percussion_residual(p.robot, q, TR)
    if offset == 0:
        assert abs(res) < 1e-12 and abs(after[2]) < 1e-9 and abs(after[:2]).max() < 1e-9
    else:
        assert abs(after[2]) > 1e-3, "off the relation the body keeps turning about C"


@pytest.mark.slow
def test_the_simulated_body_stops_dead_near_the_predicted_pendulum_length():
    """Along l_p the steady post-impact body rate and the relation's residual change sign
    within 3 % of each other (measured: 0.0681 and 0.0667 m)."""
    ds = pc.percussion_study(SIM, "l_p", np.linspace(0.062, 0.074, 7))
    x = ds["l_p"].values
    stop = pc.zero_crossings(x, ds["theta_dot_after"].values)
    rel = pc.zero_crossings(x, ds["residual"].values)
    assert len(stop) == 1 and len(rel) == 1
    assert stop[0] == pytest.approx(0.0681, abs=5e-4)
    assert abs(stop[0] - rel[0]) / stop[0] < 0.03
    # and the pendulum length the relation predicts at the simulated impacts is that zero
    assert np.nanmedian(ds["l_p_predicted"].values) == pytest.approx(rel[0], rel=0.01)
