"""Unilateral contact along whole runs: the wall never pulls and no corner enters a wall."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dynaclimb import params
from dynaclimb import simulation
from dynaclimb.model import kinematics as model


def _check_run(p, leaps=12, engine="auto"):
    traj = simulation.simulate(p, leaps=leaps, engine=engine)
    scale = p.robot.m_total * (p.gravity.g_eff + p.robot.l_p * p.drive.A * p.drive.omega**2)
    for k in range(len(traj.t)):
        xc = model.corner_positions(traj.q[k], p.robot)[:, 0]
        gaps = np.minimum(xc + p.channel.d / 2, p.channel.d / 2 - xc)
        assert gaps.min() > -1e-9, f"no penetration: corner {gaps.argmin()} at t={traj.t[k]:.6g}"
        for c in range(4):
            fx, fy = traj.forces[k, c]
            if fx == 0.0 and fy == 0.0:
                continue
            normal = fx if xc[c] < 0 else -fx  # the left wall pushes +x, the right wall -x
            assert normal > -1e-9 * scale, (
                f"the wall never pulls: corner {model.CORNERS[c]} F_n={normal:.3g} N at "
                f"t={traj.t[k]:.6g} s in {traj.modes[traj.mode[k]]}")
            assert gaps[c] < 1e-8, "only a corner touching a wall feels a wall force"
            mu = p.contact.mu
            if np.isfinite(mu):
                assert abs(fy) <= mu * normal + 1e-9 * scale, "the wall force stays in its cone"
    return traj


@settings(max_examples=8, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(A=st.floats(0.35, 0.6), omega=st.floats(60, 80), mu=st.sampled_from([0.5, 2.0, float("inf")]))
def test_paper_sim_family(A, omega, mu):
    p = params.ClimberParams.from_dict(
        {"drive": {"A": A, "omega": omega}, "contact": {"mu": mu}}, base=params.preset("paper-sim"))
    _check_run(p)


@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_two_point_slide_whose_forces_vanish_together_lifts_both_corners(engine):
    # both corners slide up the left wall and their normal forces reach zero at the same
    # instant: the guard of one fires, the other's force starts at round-off zero and falls.
    # Kept, that corner pulled on the wall (-0.025 N within 0.2 ms) and the robot fell.
    p = params.ClimberParams.from_dict(
        {"drive": {"A": 0.5546875, "omega": 61.0}, "contact": {"mu": 0.5}}, base=params.preset("paper-sim"))
    traj = _check_run(p, engine=engine)
    lifts = [e for e in traj.events if e.kind == "liftoff" and 0.2 < e.t < 0.21]
    assert {e.corner for e in lifts} == {"top-left", "bottom-left"}
    assert lifts[0].t == lifts[1].t and lifts[1].mode_after == "flight"
    assert traj.status.value == "completed" and traj.stats["handovers"] == 0


def test_paper_experiment_with_all_four_corners():
    traj = _check_run(params.preset("paper-experiment"), leaps=10)
    corners = {e.corner for e in traj.events if e.kind == "impact"}
    assert len(corners) == 4
