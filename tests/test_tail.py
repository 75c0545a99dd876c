"""record=K: every event of a run, the samples of its last K leaps, and the same summary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dynaclimb import params, simulation
from dynaclimb.analysis import metrics
from dynaclimb.params import ParameterError
from dynaclimb.simulation import tail
from dynaclimb.trajectory import Status

SIM = params.preset("paper-sim")
# a restart at a clean landing continues the run to the integration tolerance (rtol 1e-10):
# the restarted states differ from the uninterrupted run's by about 1e-12
RTOL = 1e-9


@pytest.fixture(scope="module")
def full():
    return simulation.simulate(SIM, leaps=200)


def _same_events(a, b):
    assert len(a.events) == len(b.events)
    assert [(e.kind, e.corner, e.wall, e.mode_after) for e in a.events] == \
        [(e.kind, e.corner, e.wall, e.mode_after) for e in b.events]
    np.testing.assert_allclose(a.events.t, b.events.t, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.events.q_after, b.events.q_after, rtol=0, atol=1e-9)


def _same_summary(a, b, exact=("status", "gait", "period", "leaps", "steady_leaps", "sampled_leaps",
                               "contact_sequence", "contacts_seen", "message")):
    da, db = a.to_dict(), b.to_dict()
    for key in da:
        if key == "pendulum_crossing":
            continue  # over the samples kept, not the steady window (checked below)
        if key in exact:
            assert da[key] == db[key], key
        else:
            assert da[key] == pytest.approx(db[key], rel=RTOL, nan_ok=True), key


def test_the_summary_of_the_recorded_tail_is_the_full_runs(full):
    """With the steady window inside the last K leaps, the joined run's summary, its motor
    demands included, is the fully recorded run's."""
    s_full = metrics.summarize(full)
    keep = s_full.steady_leaps + 10
    tr = simulation.simulate(SIM, leaps=200, record=keep)
    assert tr.stats["recorded_leaps"] >= keep and len(tr.t) < len(full.t)
    assert tr.t[0] == tr.stats["recorded_from"] > full.t[0]
    _same_events(tr, full)
    assert tr.stats["leaps"] == full.stats["leaps"] == 200 and tr.status is full.status
    s = metrics.summarize(tr)
    assert s.sampled_leaps == s.steady_leaps == s_full.steady_leaps
    _same_summary(s, s_full)
    # the pendulum's crossing is measured over the samples kept: the full run's from the
    # landing the tail starts at
    from types import SimpleNamespace

    from dynaclimb.analysis.crossing import pendulum_crossing

    i = int(np.searchsorted(full.t, tr.t[0], side="right")) - 1
    want = pendulum_crossing(SimpleNamespace(t=full.t[i:], q=full.q[i:], params=full.params))
    assert s.pendulum_crossing == pytest.approx(want.to_dict(), rel=1e-6, abs=1e-9)


def test_the_samples_kept_are_the_full_runs_from_the_landing_on(full):
    tr = simulation.simulate(SIM, leaps=200, record=40)
    i = int(np.searchsorted(full.t, tr.t[0], side="right")) - 1  # the full run's post-impact sample
    n = len(tr.t)
    assert len(full.t) - i == n, "the same sample grid from the landing on"
    np.testing.assert_allclose(tr.t, full.t[i:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(tr.q, full.q[i:], rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr.forces, full.forces[i:], rtol=0, atol=1e-6)
    assert [tr.modes[k] for k in tr.mode] == [full.modes[k] for k in full.mode[i:]]
    # the accumulators count from the first kept sample
    np.testing.assert_allclose(tr.motor_work, full.motor_work[i:] - full.motor_work[i], rtol=0, atol=1e-8)
    E = tr.kinetic + tr.potential
    np.testing.assert_allclose(E - E[0], tr.motor_work + tr.friction_work - tr.impact_loss, atol=1e-6)


def test_motor_demands_over_the_recorded_steady_leaps(full):
    """Fewer kept leaps than steady ones: the demands are the full run's over those leaps."""
    keep = 50
    tr = simulation.simulate(SIM, leaps=200, record=keep)
    s, s_full = metrics.summarize(tr), metrics.summarize(full)
    assert s.steady_leaps == s_full.steady_leaps and s.sampled_leaps == keep
    rows = metrics.leap_table(full).to_dict("records")[-keep:]
    span = (full.t >= rows[0]["t_start"]) & (full.t <= rows[-1]["t_end"])
    assert s.tau_peak == pytest.approx(np.max(np.abs(full.tau[span])), rel=RTOL)
    assert s.power_peak == pytest.approx(np.max(np.abs(full.tau[span] * full.qd[span, 3])), rel=RTOL)
    i0, i1 = np.searchsorted(full.t, [rows[0]["t_start"], rows[-1]["t_end"]], side="left")
    work = full.motor_work[i1] - full.motor_work[i0]
    assert s.energy_per_metre == pytest.approx(work / sum(r["dy"] for r in rows), rel=RTOL)
    for key in ("dy_leap", "theta_trans", "climb_rate", "leap_time", "mu_required_impact"):
        assert getattr(s, key) == pytest.approx(getattr(s_full, key), rel=RTOL), key


def test_a_short_run_keeps_every_sample(full):
    tr = simulation.simulate(SIM, leaps=200, record=200)
    assert "recorded_from" not in tr.stats and len(tr.t) == len(full.t)
    p = params.with_overrides(SIM, ["A=0.05"])  # falls before its first leap
    fell = simulation.simulate(p, leaps=500, record=20)
    assert fell.status is Status.FELL and len(fell.t) == len(simulation.simulate(p, leaps=500).t)


def test_a_long_run_keeps_about_k_leaps_of_samples():
    tr = simulation.simulate(SIM, leaps=3000, record=30)
    full_leap = len(simulation.simulate(SIM, leaps=60).t) / 60
    assert tr.stats["leaps"] == 3000 and len(tr.events) == 2 * 3000 + 1
    assert 30 * full_leap * 0.9 < len(tr.t) < 32 * full_leap
    s = metrics.summarize(tr)
    assert s.gait == "period-1 climbing" and s.sampled_leaps == 30 and s.steady_leaps > 2900
    assert math.isfinite(s.tau_peak) and math.isfinite(s.energy_per_metre)


def test_without_a_clean_landing_no_samples_are_kept(full, monkeypatch):
    monkeypatch.setattr(tail, "clean_landings", lambda events, p, reverse=False: iter(()))
    tr = simulation.simulate(SIM, leaps=200, record=50)
    assert len(tr.t) == 0 and tr.stats["recorded_from"] == math.inf
    _same_events(tr, full)
    s = metrics.summarize(tr)
    assert s.sampled_leaps == 0 and math.isnan(s.tau_peak) and s.gait == "period-1 climbing"


@pytest.mark.parametrize("record", [0, -3, 2.5, "all", None])
def test_a_bad_record_is_refused_in_one_line(record):
    with pytest.raises(ParameterError, match="record") as exc:
        simulation.simulate(SIM, leaps=10, record=record)
    assert "\n" not in str(exc.value) and "K >= 1" in str(exc.value)
