"""Helpers shared by the physics-law tests: segments of a trajectory, the stance, flight and
energy laws, and the comparison of a fast-path run with the reference's."""

from __future__ import annotations

import re
from collections import Counter

import numpy as np
import pytest

from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams

_CONTACT = re.compile(r"([a-z]+-[a-z]+)@(left|right)(?:\[seg \d+\])?:(stick|slip\+|slip-)")
"""A closed contact in a mode label: corner@wall:state, an environment's with its wall
segment (corner@wall[seg k]:state)."""
LEFT, RIGHT = 0, 1


def vary(base: ClimberParams, **sections) -> ClimberParams:
    """``base`` with whole sections overridden, e.g. ``vary(p, contact={"mu": 2.0})``."""
    return ClimberParams.from_dict(sections, base=base)


def segments(tr):
    """(first, stop, label) of each integrated segment (segment ends are sampled twice)."""
    n = len(tr.t)
    starts = [0] + [i for i in range(1, n) if tr.t[i] == tr.t[i - 1]]
    stops = starts[1:] + [n]
    return [(a, b, tr.modes[tr.mode[a]]) for a, b in zip(starts, stops) if b > a]


def contacts_of(label: str) -> list[tuple[int, int, str]]:
    """(corner, wall, state) of each closed contact named in a mode label."""
    return [(model.CORNERS.index(c), model.WALLS.index(w), s) for c, w, s in _CONTACT.findall(label)]


def wall_x(wall: int, d: float) -> float:
    """x of a wall (m)."""
    return -0.5 * d if wall == LEFT else 0.5 * d


def check_stance(tr) -> int:
    """Closed corners stay on their wall; sticking corners do not move (per segment).

    Returns the number of (sample, contact) pairs checked.
    """
    r, d = tr.params.robot, tr.params.channel.d
    n = 0
    for a, b, label in segments(tr):
        for corner, wall, state in contacts_of(label):
            P0 = model.corner_positions(tr.q[a], r)[corner]
            for i in range(a, b):
                P = model.corner_positions(tr.q[i], r)[corner]
                assert abs(P[0] - wall_x(wall, d)) < 1e-8, (
                    f"stance law: {model.CORNERS[corner]} must stay on the {model.WALLS[wall]} "
                    f"wall in {label}; off by {P[0] - wall_x(wall, d):.3g} m at t={tr.t[i]:.6f} s")
                if state == "stick":
                    assert np.max(np.abs(P - P0)) < 1e-8, (
                        f"stance law: sticking {model.CORNERS[corner]} must not move in {label}; "
                        f"drift {P - P0} m at t={tr.t[i]:.6f} s (stance began t={tr.t[a]:.6f})")
                n += 1
    return n


def assert_same_run(a, b, *, dt=1e-10, ddy=1e-9):
    """Same statuses, leap counts and event sequence; event times within dt, dy within ddy."""
    assert a.stats["engine"] == "compiled", a.stats
    assert a.status == b.status, (a.status, b.status, a.message, b.message)
    assert a.stats["leaps"] == b.stats["leaps"]
    assert len(a.events) == len(b.events), (len(a.events), len(b.events))
    for x, y in zip(a.events, b.events):
        assert (x.kind, x.corner, x.wall, x.mode_after) == (y.kind, y.corner, y.wall, y.mode_after), (x, y)
        assert abs(x.t - y.t) < dt, f"{x.kind} at t={x.t:.12f} vs {y.t:.12f}: {x.t - y.t:.3g} s"
    la, lb = metrics.leap_table(a).to_dict("records"), metrics.leap_table(b).to_dict("records")
    assert len(la) == len(lb)
    for r, s in zip(la, lb):
        assert abs(r["dy"] - s["dy"]) < ddy, (r["dy"], s["dy"])
        assert abs(r["leap_time"] - s["leap_time"]) < 2 * dt
    return la


def assert_same_gait_and_velocities(a, b, *, impulse: str):
    """Same gait and steady dy_leap (to 1e-9 m), every event's post-event velocities (to
    1e-7) and its ``impulse`` field (an Event attribute such as "energy_loss", to 1e-9)."""
    sa, sb = metrics.summarize(a), metrics.summarize(b)
    assert sa.gait == sb.gait and abs(sa.dy_leap - sb.dy_leap) < 1e-9
    for x, y in zip(a.events, b.events):
        np.testing.assert_allclose(x.qd_after, y.qd_after, rtol=0, atol=1e-7)
        assert getattr(x, impulse) == pytest.approx(getattr(y, impulse), abs=1e-9)


def check_flight_laws(tr) -> int:
    p, r = tr.params, tr.params.robot
    g = p.gravity.g_eff
    n = 0
    for a, b, label in segments(tr):
        if label != "flight":
            continue
        c0, v0 = model.com(tr.q[a], r), model.com_velocity(tr.q[a], tr.qd[a], r)
        L0 = model.angular_momentum_com(tr.q[a], tr.qd[a], r)
        L_scale = r.m_total * r.l_p**2 * p.drive.A * p.drive.omega
        for i in range(a, b):
            dt = tr.t[i] - tr.t[a]
            np.testing.assert_allclose(model.com(tr.q[i], r), c0 + v0 * dt + [0.0, -0.5 * g * dt * dt],
                                       rtol=0, atol=1e-12)
            assert abs(model.angular_momentum_com(tr.q[i], tr.qd[i], r) - L0) < 1e-12 * L_scale
            if r.m_body == 0 and r.I_body == 0:
                # a massless body carries no torque: the robot flies as a free dumbbell
                assert abs(tr.tau[i]) == 0.0
            n += 1
    return n


def check_energy_law(tr) -> None:
    E = tr.kinetic + tr.potential
    residual = (E - E[0]) - (tr.motor_work + tr.friction_work - tr.impact_loss)
    scale = max(np.max(np.abs(tr.motor_work)), np.max(tr.kinetic), 1e-6)
    assert np.max(np.abs(residual)) < 1e-8 * scale, np.max(np.abs(residual))
    assert np.all(np.diff(tr.impact_loss) >= 0.0)
    r = tr.params.robot
    for ev in tr.impacts():
        dT = (model.kinetic_energy(np.array(ev.q_after), np.array(ev.qd_after), r)
              - model.kinetic_energy(np.array(ev.q_before), np.array(ev.qd_before), r))
        assert dT == pytest.approx(ev.motor_impulse * ev.qd_before[3] - ev.energy_loss, abs=1e-12)
        assert ev.energy_loss > 0


def assert_within_reference_error(a, b, *, dt=1e-10, ddy=1e-9):
    """``a`` (compiled) gives the run ``b`` (reference, default tolerances) gives, to ``dt``
    in event times -- or, where the reference's own error is larger, within it: against the
    reference at rtol 1e-12, every event of ``a`` is as close as ``b``'s is (plus ``dt``).
    Gaits that bounce or slide amplify the reference's error from leap to leap."""
    try:
        return assert_same_run(a, b, dt=dt, ddy=ddy)
    except AssertionError:
        from dynaclimb import simulation

        tight = ClimberParams.from_dict({"tolerances": {"rtol": 1e-12, "atol": 1e-14}}, base=b.params)
        c = simulation.simulate(tight, leaps=b.stats["leaps"], record=False, engine="reference")
        assert [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events] == \
            [(e.kind, e.corner, e.wall, e.mode_after) for e in c.events]
        assert a.status == c.status and a.stats["leaps"] == c.stats["leaps"]
        for x, y, z in zip(a.events, b.events, c.events):
            assert abs(x.t - z.t) <= abs(y.t - z.t) + dt, (x.t, y.t, z.t)
        return metrics.leap_table(a).to_dict("records")


def count_engine_runs(monkeypatch) -> Counter:
    """Counts of the simulations each engine's own ``simulate`` runs from here on ("reference"
    and "compiled"), an observer independent of dynaclimb's own bookkeeping."""
    from dynaclimb.simulation import reference
    from dynaclimb.simulation.compiled import api as compiled_api

    count: Counter = Counter()

    def counting(engine, run):
        def wrapped(*args, **kwargs):
            count[engine] += 1
            return run(*args, **kwargs)
        return wrapped

    monkeypatch.setattr(reference, "simulate", counting("reference", reference.simulate))
    monkeypatch.setattr(compiled_api, "simulate", counting("compiled", compiled_api.simulate))
    return count


def assert_same_store(a, b) -> None:
    """Two loaded sweep stores hold the same value of every per-design variable (NaN equal)."""
    from dynaclimb.sweep import store

    for k in store.DIGESTED:
        x, y = a[k].values, b[k].values
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert (x == y).all(), k


def flight_step(p: ClimberParams, t: float, y0, h: float, mu: float):
    """One compiled scene-engine DOP853 step of the flight from (t, y0) (x, y, theta, rates,
    works): (its travel bound, segment._step_travel, in m; a fine solve_ivp solution of the
    same flight over the step, for the motion the bound must cover)."""
    from scipy.integrate import solve_ivp

    from dynaclimb.simulation.compiled import rk
    from dynaclimb.simulation.compiled.layout import pack
    from dynaclimb.simulation.compiled.scene import dynamics as cdyn
    from dynaclimb.simulation.compiled.scene import segment as cseg
    from dynaclimb.simulation.compiled.scene.pack import pack_scene

    P, E = pack(p), pack_scene(p)
    PI, PA, states = np.zeros((0, 4), dtype=np.int64), np.zeros(0), np.zeros(0, dtype=np.int64)
    z = np.zeros(5)
    y0 = np.asarray(y0, dtype=float)

    def f(tt, s):
        out = np.empty(8)
        cdyn.rhs(P, E, tt, np.ascontiguousarray(s), PI, PA, states, mu, out, z)
        return out

    K = np.zeros((16, 8))
    K[0] = f(t, y0)
    cseg._stages(P, E, PI, PA, states, mu, t, h, y0, K, np.empty(8), 1, rk.N_STAGES, z)
    y1 = np.empty(8)
    rk.solution(y0, K, h, y1)
    K[rk.N_STAGES] = f(t + h, y1)
    bound = cseg._step_travel(P, E, K, h)
    return bound, solve_ivp(f, (t, t + h), y0, rtol=1e-11, atol=1e-13, dense_output=True)
