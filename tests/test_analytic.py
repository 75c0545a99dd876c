"""The paper's closed form against the paper's printed numbers and an independent solve."""

import math

import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import brentq

from dynaclimb import params
from dynaclimb.model import analytic


def test_paper_sim_numbers():
    cf = analytic.closed_form(params.preset("paper-sim"))
    assert round(cf.theta_trans, 2) == 0.33, "paper section V.A: theta_trans = 0.33 rad by eq. (10)"
    assert round(cf.dy, 3) == 0.010, "paper section V.A: eq. (9) gives dy = 0.01 m"


def test_paper_experiment_numbers_on_incline():
    p = params.preset("paper-experiment")
    assert p.gravity.incline == pytest.approx(0.1)
    cf = analytic.closed_form(p)
    assert round(cf.dy, 3) == 0.007, "paper section V.B: eq. (9) gives 0.007 m on the 0.1 rad incline"
    assert cf.g_eff == pytest.approx(9.807 * math.sin(0.1))


@settings(max_examples=60, deadline=None)
@given(L=st.floats(0.03, 0.2), W=st.floats(0.005, 0.1), frac=st.floats(0.05, 0.95))
def test_eq10_root_matches_bracketing_solver(L, W, frac):
    R = math.hypot(L, W / 2)
    d = 2 * R * frac
    theta = analytic.theta_trans_eq10(L, W, d)
    f = lambda th: L * math.sin(th) + W / 2 * math.cos(th) - d / 2
    if f(0.0) > 0:  # the body already spans the channel upright: the root is negative
        assert theta < 0
    ref = brentq(f, -math.atan2(W / 2, L) - 1e-12, math.pi / 2 - math.atan2(W / 2, L))
    assert theta == pytest.approx(ref, abs=1e-12), "eq. (10) closed-form root"


@settings(max_examples=40, deadline=None)
@given(A=st.floats(0.05, 1.0), omega=st.floats(10, 150))
def test_eq9_is_parabola_at_eq8_time(A, omega):
    p = params.ClimberParams.from_dict({"drive": {"A": A, "omega": omega}})
    cf = analytic.closed_form(p)
    x, y = cf.com_path(cf.flight_time)
    assert x == pytest.approx(cf.dx, rel=1e-12), "eq. (8): the CoM crosses dx in time T"
    assert y == pytest.approx(cf.dy, rel=1e-9, abs=1e-15), "eq. (9) = eq. (6) at t = T"


def test_unreachable_channel_is_a_clear_error():
    with pytest.raises(params.ParameterError, match="channel.d"):
        analytic.theta_trans_eq10(0.05, 0.02, 0.2)
