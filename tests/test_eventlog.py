"""The compact event log is the sequence of Event it replaces, in a few hundred bytes per event."""

from __future__ import annotations

import json
import tracemalloc

import numpy as np
import pytest

from dynaclimb import params, simulation
from dynaclimb.eventlog import WIDTH, Event, EventLog
from dynaclimb.model import kinematics as model
from dynaclimb.simulation.compiled import api, loop as engine
from dynaclimb.simulation.compiled.layout import pack
from dynaclimb.trajectory import Trajectory

SIM = params.preset("paper-sim")


def _objects_from_rows(EV, n_ev) -> list[Event]:
    """The compiled event rows turned into Event objects one by one (the plain conversion)."""
    kinds = ("impact", "touchdown", "liftoff", "slip", "stick")
    out = []
    for row in EV[:n_ev].tolist():
        out.append(Event(row[0], kinds[int(row[1])], model.CORNERS[int(row[2])], model.WALLS[int(row[3])],
                         tuple(row[4:8]), tuple(row[8:12]), tuple(row[12:16]), tuple(row[16:20]),
                         (row[20], row[21]), row[22], row[23], api.mode_label(int(row[24]))))
    return out


@pytest.fixture(scope="module")
def two_point_run():
    # paper-two-point: impacts, lift-offs, touchdowns and two-point stances every leap
    return simulation.simulate(params.preset("paper-two-point"), leaps=30, record=False)


def test_the_compiled_log_holds_the_events_of_its_rows(two_point_run):
    p = params.preset("paper-two-point")
    out = engine.run(pack(p), api.start_vector(p), 30, float(api.default_t_end(p, 30)), True, False, 0,
                     float(p.tolerances.max_events))
    EV, n_ev = out[9], out[10]
    log = two_point_run.events
    assert isinstance(log, EventLog)
    assert list(log[:-1]) == _objects_from_rows(EV, n_ev)
    end = log[-1]
    assert end.kind == "end" and end.corner is None and end.mode_after == "completed"
    assert end.t == out[3] and end.q_after == tuple(out[4].tolist())
    assert {e.kind for e in log} >= {"impact", "liftoff", "end"}


def test_the_log_behaves_as_the_list_of_its_events(two_point_run):
    log = two_point_run.events
    events = list(log)
    assert len(log) == len(events) and log == events and events == log
    for k in (0, 1, len(log) // 2, -1, -2):
        assert log[k] == events[k]
    for piece in (slice(3, 17), slice(None, 5), slice(-4, None), slice(1, None, 3), slice(9, 2)):
        assert isinstance(log[piece], EventLog) and list(log[piece]) == events[piece]
    e = events[len(events) // 3]
    assert log.index(e) == events.index(e) and e in log
    assert log.count(e) == events.count(e)
    with pytest.raises(IndexError):
        log[len(log)]
    np.testing.assert_array_equal(log.t, [x.t for x in events])
    assert list(reversed(log)) == events[::-1]


def test_packing_a_list_of_events_gives_them_back(two_point_run):
    events = list(two_point_run.events)
    assert list(EventLog.of(events)) == events
    halves = EventLog.concat([events[:7], two_point_run.events[7:]])
    assert halves == events
    with pytest.raises(ValueError, match="kind"):
        EventLog.of([Event(0.0, "bounce", None, None, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4)])


def test_a_long_log_costs_a_few_hundred_bytes_per_event_not_kilobytes():
    traj = simulation.simulate(SIM, leaps=2000, record=False)
    log = traj.events
    assert log.rows.nbytes == len(log) * WIDTH * 8
    tracemalloc.start()
    objects = list(log)
    size, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    per_object = size / len(objects)
    assert log.rows.nbytes / len(log) <= 256 < per_object / 3, (log.rows.nbytes / len(log), per_object)


def test_save_and_load_keep_the_log(tmp_path, two_point_run):
    path = two_point_run.save(tmp_path / "run.npz")
    back = Trajectory.load(path)
    assert isinstance(back.events, EventLog) and back.events == two_point_run.events


def test_files_of_the_first_format_still_load(tmp_path, two_point_run):
    """A file written before the compact log: the events as JSON in meta."""
    from dataclasses import asdict

    tr = two_point_run
    meta = {"format": "dynaclimb-trajectory-1", "params": tr.params.to_dict(), "modes": tr.modes,
            "events": [asdict(e) for e in tr.events], "status": tr.status.value,
            "message": tr.message, "stats": {}}
    arrays = {k: getattr(tr, k) for k in ("t", "q", "qd", "mode", "forces", "tau", "kinetic", "potential",
                                         "motor_work", "friction_work", "impact_loss")}
    np.savez_compressed(tmp_path / "old.npz", **arrays, meta=np.array(json.dumps(meta)))
    back = Trajectory.load(tmp_path / "old.npz")
    assert isinstance(back.events, list) and back.events == list(tr.events)
