"""The result of a simulation: dense samples, the event log, a status; saved as ``.npz``.

File format (``Trajectory.save`` / ``Trajectory.load``): one NumPy ``.npz`` archive with

==============  ===========  ======================================================
array           shape        meaning (SI units)
==============  ===========  ======================================================
t               (n,)         sample times (s); segment ends appear twice (pre/post)
q, qd           (n, 4)       (x, y, theta, phi) and their rates
mode            (n,)         index into ``modes`` (the contact mode of each sample)
forces          (n, 4, 2)    world-frame wall force (Fx, Fy) on each corner (N)
tau             (n,)         motor torque (N m), impulses excluded
kinetic         (n,)         kinetic energy (J)
potential       (n,)         potential energy (J)
motor_work      (n,)         motor work since the first sample, impulsive work included (J)
friction_work   (n,)         work of sliding friction since the first sample (J, <= 0)
impact_loss     (n,)         energy dissipated by impacts since the first sample (J, >= 0)
events          (m, 25)      the event log, one row per event
                             (:data:`dynaclimb.eventlog.COLUMNS`)
meta            ()           JSON: params, modes, event_labels, status, message, stats
==============  ===========  ======================================================

The samples cover the whole run, none of it (``record=False``), or its last leaps only
(``record=K``): then ``stats["recorded_from"]`` is the time (s) of the landing they start
at, just after its impact.  The event log always covers the whole run.  Files of the
first format (``dynaclimb-trajectory-1``, the events as JSON in ``meta``) still load.

Energy bookkeeping: ``kinetic + potential - (kinetic + potential)[0] ==
motor_work + friction_work - impact_loss`` at every sample, to integration accuracy.
"""

from __future__ import annotations

import enum
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dynaclimb.eventlog import Event, EventLog
from dynaclimb.params import ClimberParams

__all__ = ["Status", "Event", "EventLog", "Trajectory", "FORMAT"]

FORMAT = "dynaclimb-trajectory-2"
"""The ``meta["format"]`` that :meth:`Trajectory.save` writes."""


class Status(enum.Enum):
    """How a run ended. The value is the short code; ``describe`` gives a sentence."""

    COMPLETED = "completed"
    FELL = "fell"
    JAMMED = "jammed"
    CHATTERING = "chattering"
    LEFT_CHANNEL = "left_channel"
    INCONSISTENT = "inconsistent"
    MAX_EVENTS = "max_events"
    SOLVER_ERROR = "solver_error"

    def describe(self) -> str:
        return {
            "completed": "the run reached its requested leaps or end time",
            "fell": "the CoM dropped more than tolerances.fall_distance below its start",
            "jammed": "the body stayed wedged between both walls for tolerances.jam_time periods",
            "chattering": "more than tolerances.chatter_impacts events within "
                          "tolerances.chatter_window",
            "left_channel": "the robot left the channel (over its top, or through a wall)",
            "inconsistent": "no consistent contact state exists (Painleve-type); try a finite mu",
            "max_events": "the run reached tolerances.max_events events",
            "solver_error": "the integrator failed",
        }[self.value]


@dataclass
class Trajectory:
    """Samples and events of one run; see the module docstring for the arrays.

    ``events`` is a list of :class:`Event` or an :class:`EventLog` (the compiled engine's
    compact log); both are sequences of Event.
    """

    params: ClimberParams
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    mode: np.ndarray
    modes: list[str]
    forces: np.ndarray
    tau: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    motor_work: np.ndarray
    friction_work: np.ndarray
    impact_loss: np.ndarray
    events: Sequence[Event]
    status: Status
    message: str
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy at each sample (J)."""
        return self.kinetic + self.potential

    def impacts(self) -> list[Event]:
        """The impact events (touchdowns at zero speed excluded)."""
        return [e for e in self.events if e.kind == "impact"]

    def com(self) -> np.ndarray:
        """(n, 2) CoM positions at the samples (m)."""
        from dynaclimb.model.kinematics import com

        return np.array([com(qi, self.params.robot) for qi in self.q])

    def save(self, path: str | Path) -> Path:
        """Write the trajectory as ``.npz`` (see the module docstring)."""
        path = Path(path)
        log = EventLog.of(self.events)
        meta = {
            "format": FORMAT,
            "params": self.params.to_dict(),
            "modes": self.modes,
            "event_labels": list(log.labels),
            "status": self.status.value,
            "message": self.message,
            "stats": self.stats,
        }
        np.savez_compressed(
            path, t=self.t, q=self.q, qd=self.qd, mode=self.mode, forces=self.forces,
            tau=self.tau, kinetic=self.kinetic, potential=self.potential,
            motor_work=self.motor_work, friction_work=self.friction_work,
            impact_loss=self.impact_loss, events=log.rows,
            meta=np.array(json.dumps(meta, default=_json_default)))
        return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory written by :meth:`save` (either format)."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k not in ("meta", "events")}
            rows = data["events"] if "events" in data.files else None
        if rows is not None:
            events: Sequence[Event] = EventLog(rows, meta["event_labels"])
        else:
            events = [Event(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in e.items()})
                      for e in meta["events"]]
        return cls(params=ClimberParams.from_dict(meta["params"]), modes=meta["modes"],
                   events=events, status=Status(meta["status"]), message=meta["message"],
                   stats=meta.get("stats", {}), **arrays)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj)}")
