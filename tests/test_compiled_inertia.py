"""The compiled engine with any mass distribution: a body with mass and inertia, a bob with
inertia, against the scipy reference and against the laws of motion.

With body mass the motor works in flight and the body no longer flies as a free dumbbell:
the compiled flight follows the conserved angular momentum about the CoM through a
quadrature of 1 / K22(phi(t)) (simulation/compiled/flight.py), the stance and impacts use
the full inertia matrix.  Nothing of the reference is shared but the parameters.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings, strategies as st

from dynaclimb import simulation
from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams, preset, with_overrides
from lawhelpers import (assert_same_gait_and_velocities, assert_same_run, check_energy_law, check_flight_laws,
                        check_stance, segments)

BOB = ["I_p=6.8445e-5"]
"""The bob with its own inertia (a 0.2 kg disc of 26 mm radius)."""
BODY = ["m_body=0.02", "body_com=0.0325", "I_body=9.70833e-6"]
"""A 20 g body of 65 x 40 mm with its CoM at mid-length (I = m (L^2 + W^2) / 12)."""


@functools.lru_cache(maxsize=None)
def _pair(sets: tuple[str, ...], leaps: int, record: bool):
    p = with_overrides(preset("paper-sim"), list(sets))
    return (simulation.simulate(p, leaps=leaps, record=record, engine="compiled"),
            simulation.simulate(p, leaps=leaps, record=record, engine="reference"))


@pytest.mark.parametrize("sets", [BOB, BODY, BOB + BODY], ids=["bob", "body", "both"])
def test_compiled_gives_the_references_run(sets):
    a, b = _pair(tuple(sets), 40, False)
    assert a.stats["handovers"] == 0
    rows = assert_same_run(a, b, dt=1e-10, ddy=1e-9)
    assert len(rows) == 40
    assert_same_gait_and_velocities(a, b, impulse="motor_impulse")


def test_the_mass_distribution_moves_the_gait():
    # the rows differ from the paper's point masses by more than the engines differ from each
    # other by five orders of magnitude: the comparison above is not vacuous
    dys = [metrics.summarize(_pair(tuple(s), 40, False)[0]).dy_leap for s in ([], BOB, BODY)]
    assert min(abs(dys[0] - dys[1]), abs(dys[0] - dys[2])) > 1e-4, dys


@pytest.mark.parametrize("sets", [BOB, BODY], ids=["bob", "body"])
def test_laws_on_compiled_samples(sets):
    a, b = _pair(tuple(sets), 12, True)
    # flight: the CoM parabola and the angular momentum about it, to 1e-12
    assert check_flight_laws(a) > 100
    assert check_stance(a) > 50
    # energy: kinetic + potential change = motor work - impact losses, motor work in flight
    # included (the body's mass makes the motor work there)
    check_energy_law(a)
    flight = a.mode == a.modes.index("flight")
    if "m_body=0.02" in sets:
        assert np.max(np.abs(a.tau[flight])) > 1e-3
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-10)
    for name, tol in (("q", 1e-8), ("qd", 1e-6), ("tau", 1e-6), ("motor_work", 1e-6), ("forces", 1e-5)):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=tol, err_msg=name)


def _own_error_run(p: ClimberParams, leaps: int):
    """(compiled run, reference, reference at rtol 1e-12, the reference's own movement)."""
    a = simulation.simulate(p, leaps=leaps, record=False)
    g = simulation.simulate(p, leaps=leaps, record=False, engine="reference")
    tight = ClimberParams.from_dict({"tolerances": {"rtol": 1e-12, "atol": 1e-14}}, base=p)
    g2 = simulation.simulate(tight, leaps=leaps, record=False, engine="reference")
    return a, g, g2


@pytest.mark.slow
@settings(max_examples=12, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate], suppress_health_check=[HealthCheck.too_slow])
@given(m_body=st.floats(0.0, 0.06), com=st.floats(0.0, 1.0), I_body=st.floats(0.0, 3e-5),
       I_p=st.floats(0.0, 1.5e-4), A=st.floats(0.35, 0.65), omega=st.floats(55.0, 85.0))
def test_property_any_mass_distribution(m_body, com, I_body, I_p, A, omega):
    """Over random mass distributions the default engine gives the reference's events, to
    1e-9 s or, where the reference's own error is larger (its rtol 1e-10 against 1e-12), to
    within that error."""
    sets = [f"m_body={m_body!r}", f"body_com={com * 0.065!r}", f"I_body={I_body!r}", f"I_p={I_p!r}",
            f"A={A!r}", f"omega={omega!r}"]
    p = with_overrides(preset("paper-sim"), sets)
    a, g, g2 = _own_error_run(p, 8)
    assert a.stats["engine"] in ("compiled", "compiled+reference")
    key = [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events]
    ref = g if key == [(e.kind, e.corner, e.wall, e.mode_after) for e in g.events] else g2
    assert key == [(e.kind, e.corner, e.wall, e.mode_after) for e in ref.events]
    own = max(abs(x.t - y.t) for x, y in zip(g.events, g2.events)) if len(g.events) == len(g2.events) \
        else 0.0
    assert max(abs(x.t - y.t) for x, y in zip(a.events, ref.events)) < 1e-9 + own
    assert a.status is ref.status and a.stats["leaps"] == ref.stats["leaps"]


def test_flight_theta_is_the_quadrature_of_the_momentum():
    # an independent check of the compiled flight: theta from a fine trapezoidal quadrature of
    # theta_dot = (L - K23 phi_dot) / K22 over a flight of the body row, with K22, K23 taken
    # from the 4 x 4 inertia matrix (its Schur complement on the angles)
    a, _ = _pair(tuple(BODY), 12, True)
    r, dr = a.params.robot, a.params.drive
    # the second flight: the first one starts from rest at t = 0
    i0, i1 = [(s0, s1 - 1) for s0, s1, label in segments(a) if label == "flight"][1]
    M = model.mass_matrix(a.q[i0], r)
    m = r.m_total
    K = M[2:, 2:] - M[2:, :2] @ M[:2, 2:] / m
    L = K[0, 0] * a.qd[i0, 2] + K[0, 1] * a.qd[i0, 3]
    t = np.linspace(a.t[i0], a.t[i1], 20001)
    phi, phid = np.array([dr.phi(tt)[:2] for tt in t]).T
    k22 = np.empty_like(t)
    k23 = np.empty_like(t)
    for j, ph in enumerate(phi):
        Mj = model.mass_matrix(np.array([0.0, 0.0, 0.0, ph]), r)
        Kj = Mj[2:, 2:] - Mj[2:, :2] @ Mj[:2, 2:] / m
        k22[j], k23[j] = Kj[0, 0], Kj[0, 1]
    thd = (L - k23 * phid) / k22
    theta = a.q[i0, 2] + np.concatenate([[0.0], np.cumsum(0.5 * (thd[1:] + thd[:-1]) * np.diff(t))])
    assert abs(theta[-1] - a.q[i1, 2]) < 1e-9
    assert abs(thd[-1] - a.qd[i1, 2]) < 1e-9
