"""Long runs that keep every event but the dense samples of their last K leaps only.

``dynaclimb.simulation.simulate(params, record=K)``.  Dense samples cost about 225 rows of
24 floats per paper-sim leap (43 kB), so a run of 1e5 leaps cannot keep them all, while
its summary needs them only over the steady periods it reports motor demands for.
:func:`simulate`

1. runs the whole run without samples (its event log, status and leap count are the run's);
2. picks the last clean landing before the last K leaps
   (:func:`dynaclimb.simulation.handover.clean_landings`: one corner sticks, every other
   corner is clear of the walls), or the first one after their start when there is none
   before it;
3. runs again from that landing with samples, to the same end: the same leap count and
   end time, the fall distance still measured from the original start and the event cap
   over the whole run (:func:`dynaclimb.simulation.handover.restart`);
4. joins the events of the first run up to the landing, and the events and samples of the
   second after it.

A restart at a clean landing is the run's own continuation, to the integration tolerance
(the restarted paper-sim run's states differ from the uninterrupted one's by about 1e-12),
so the joined run is the run.  Its samples start at the landing, just after its impact:
``stats["recorded_from"]`` is its time (s), ``stats["recorded_leaps"]`` the leaps run
with samples, and the work and loss accumulators count from the first sample.  The
summary then takes its motor demands over the steady periods among those leaps
(:func:`dynaclimb.analysis.metrics.summarize`, ``sampled_leaps``).

A run of at most K leaps keeps all its samples (one run).  A run with no clean landing
among its last K leaps keeps none (``recorded_from`` is inf).  The cost is the run once
without samples plus its last K leaps or so with them.
"""

from __future__ import annotations

import math
import time as _time
from typing import Callable

import numpy as np

from dynaclimb.eventlog import EventLog
from dynaclimb.params import ClimberParams
from dynaclimb.simulation.compiled.api import default_t_end
from dynaclimb.simulation.handover import clean_landings, leaps_upto, restart
from dynaclimb.trajectory import Trajectory

__all__ = ["simulate", "leap_ends"]

Run = Callable[..., Trajectory]
"""``run(params, *, leaps, t_end, record)``: one run on the chosen engine."""


def leap_ends(events) -> np.ndarray:
    """Indices of the impacts that open and close the leaps (the first landing, then each
    impact on the wall opposite the previous impact), as metrics.leap_table counts them."""
    log = EventLog.of(events)
    impacts = np.flatnonzero(log.kind_is("impact"))
    walls = log.walls[impacts]
    opens = np.ones(len(impacts), dtype=bool)
    opens[1:] = walls[1:] != walls[:-1]
    return impacts[opens]


def _cut(traj: Trajectory, params: ClimberParams, keep: int) -> int | None:
    """The event index of the landing to record from: the last clean landing before the
    last ``keep`` leaps begin, else the first one after; None if there is neither."""
    ends = leap_ends(traj.events)
    first_kept = int(ends[len(ends) - 1 - keep])
    t_first = traj.events[first_kept].t
    before = next((k for k in clean_landings(traj.events, params, reverse=True)
                   if k < first_kept and traj.events[k].t < t_first), None)
    if before is not None:
        return before
    return next((k for k in clean_landings(traj.events, params) if k >= first_kept), None)


def simulate(run: Run, params: ClimberParams, *, leaps: int | None, t_end: float | None,
             keep: int) -> Trajectory:
    """The run of ``params`` with every event and the samples of its last ``keep`` leaps
    (see the module docstring); ``run`` simulates on the chosen engine."""
    wall_clock = _time.perf_counter()
    if leaps is not None and leaps <= keep:
        return run(params, leaps=leaps, t_end=t_end, record=True)
    t_stop = t_end if t_end is not None else default_t_end(params, leaps)
    first = run(params, leaps=leaps, t_end=t_stop, record=False)
    if len(leap_ends(first.events)) - 1 <= keep:
        return run(params, leaps=leaps, t_end=t_stop, record=True)
    cut = _cut(first, params, keep)
    if cut is None:
        first.stats.update(recorded_from=math.inf, recorded_leaps=0)
        return first
    before = leaps_upto(first, cut)
    tail = run(restart(params, first.events[cut], cut + 1),
               leaps=None if leaps is None else leaps - before, t_end=t_stop, record=True)
    return _join(first, cut, before, tail, wall_clock)


def _join(first: Trajectory, cut: int, before: int, tail: Trajectory, wall_clock: float) -> Trajectory:
    """The events of ``first`` up to its event ``cut`` (``before`` leaps), then ``tail``."""
    events = EventLog.concat([first.events[:cut + 1], tail.events])
    stats = dict(first.stats)
    marks, tail_marks = first.stats.get("painleve_after_event"), tail.stats.get("painleve_after_event")
    if marks is not None and tail_marks is not None:
        upto = int(marks[cut])
        stats["painleve_after_event"] = np.concatenate([np.asarray(marks[:cut + 1], dtype=np.int64),
                                                        upto + np.asarray(tail_marks, dtype=np.int64)])
        stats["painleve_fallbacks"] = upto + int(tail.stats.get("painleve_fallbacks", 0))
    engines = {first.stats.get("engine"), tail.stats.get("engine")}
    stats.update(
        nfev=int(first.stats.get("nfev", 0)) + int(tail.stats.get("nfev", 0)),
        leaps=before + int(tail.stats.get("leaps", 0)), events=len(events),
        engine=first.stats.get("engine") if len(engines) == 1 else "compiled+reference",
        handovers=int(first.stats.get("handovers", 0)) + int(tail.stats.get("handovers", 0)),
        recorded_from=float(first.events[cut].t), recorded_leaps=int(tail.stats.get("leaps", 0)),
        wall_time=_time.perf_counter() - wall_clock)
    modes = list(tail.modes) + [m for m in first.modes if m not in tail.modes]
    # the first run's message counts the whole run; the second's, if it ended otherwise
    message = first.message if tail.status is first.status else tail.message
    return Trajectory(params=first.params, t=tail.t, q=tail.q, qd=tail.qd, mode=tail.mode, modes=modes,
                      forces=tail.forces, tau=tail.tau, kinetic=tail.kinetic, potential=tail.potential,
                      motor_work=tail.motor_work, friction_work=tail.friction_work,
                      impact_loss=tail.impact_loss, events=events, status=tail.status,
                      message=message, stats=stats)
