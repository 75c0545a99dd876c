"""The discrete events of a run: one :class:`Event`, and :class:`EventLog`, their compact log.

An :class:`EventLog` keeps one row of 25 floats per event (200 bytes) and builds an
:class:`Event` only when one is asked for, so a run of a million leaps (two to six events
each) keeps its whole event log in a few hundred megabytes instead of a few gigabytes of
Python objects.  It is an immutable sequence of :class:`Event`: ``len``, indexing, slicing
(a slice is an EventLog too), iteration, ``index`` and ``in`` behave as on the list of
events it replaces, and a log equals any sequence of the same events.  The analysis reads
its columns directly (:attr:`EventLog.t`, :attr:`EventLog.kinds`, ...), one array each.

Row layout (``COLUMNS``, SI units): t (s); kind (index into :data:`KINDS`); corner (index
into ``kinematics.BODY_FEATURES``: corners, then edges; -1 for none); wall (index into
``kinematics.WALLS``, -1 for none); q_before (4), qd_before (4), q_after (4), qd_after (4)
(m, rad and their rates); impulse (world-frame wall impulse, 2, N s); motor_impulse
(N m s); energy_loss (J); and mode_after (index into the log's ``labels``).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from dynaclimb.model.kinematics import BODY_FEATURES, WALLS

__all__ = ["Event", "EventLog", "KINDS", "COLUMNS", "WIDTH"]

KINDS: tuple[str, ...] = ("impact", "touchdown", "liftoff", "slip", "stick", "end")
"""The event kinds, in the order of their codes (the compiled engine's codes 0-4, then end)."""

COLUMNS: dict[str, slice] = {
    "t": slice(0, 1), "kind": slice(1, 2), "corner": slice(2, 3), "wall": slice(3, 4),
    "q_before": slice(4, 8), "qd_before": slice(8, 12), "q_after": slice(12, 16),
    "qd_after": slice(16, 20), "impulse": slice(20, 22), "motor_impulse": slice(22, 23),
    "energy_loss": slice(23, 24), "mode_after": slice(24, 25)}
"""Where each field of :class:`Event` lies in a row of an :class:`EventLog`."""

WIDTH = 25
"""Floats per row of an :class:`EventLog`."""
_KIND_CODE = {k: i for i, k in enumerate(KINDS)}
_CORNER_CODE = {c: i for i, c in enumerate(BODY_FEATURES)}
_WALL_CODE = {w: i for i, w in enumerate(WALLS)}
_CHUNK = 4096  # rows turned into Python floats at a time while iterating


@dataclass(frozen=True)
class Event:
    """One discrete event: an impact, a lift-off, a stick/slip change, or the end.

    ``kind`` is one of: impact, touchdown (a gap closing at zero speed), liftoff, stick,
    slip, end.  ``impulse`` is the world-frame wall impulse (N s) and ``motor_impulse``
    the servo's impulsive torque I_tau (N m s) of an impact; ``energy_loss`` the energy
    the impact dissipated (J).  ``mode_after`` names the contact mode that follows.
    """

    t: float
    kind: str
    corner: str | None
    wall: str | None
    q_before: tuple[float, ...]
    qd_before: tuple[float, ...]
    q_after: tuple[float, ...]
    qd_after: tuple[float, ...]
    impulse: tuple[float, float] = (0.0, 0.0)
    motor_impulse: float = 0.0
    energy_loss: float = 0.0
    mode_after: str = ""


class EventLog(Sequence):
    """An immutable sequence of :class:`Event` kept as one float row per event.

    ``rows`` is an (n, 25) array in the layout of :data:`COLUMNS`; ``labels`` the strings
    that its mode_after column indexes (contact modes, and the status of an end event).
    """

    __slots__ = ("_rows", "labels")

    def __init__(self, rows: np.ndarray, labels: Sequence[str]):
        rows = np.asarray(rows, dtype=float)
        if rows.ndim != 2 or rows.shape[1] != WIDTH:
            raise ValueError(f"event rows must be (n, {WIDTH}); got shape {rows.shape}")
        self._rows = rows
        self.labels = tuple(labels)

    # -- building ---------------------------------------------------------------------------

    @classmethod
    def of(cls, events: Iterable[Event]) -> EventLog:
        """``events`` as a log: itself if it is one, else its events packed into rows."""
        if isinstance(events, EventLog):
            return events
        events = list(events)
        labels: dict[str, int] = {}
        rows = np.empty((len(events), WIDTH))
        for i, e in enumerate(events):
            if e.kind not in _KIND_CODE:
                raise ValueError(f"event {i}: kind {e.kind!r} is not one of {', '.join(KINDS)}")
            rows[i, 0:4] = (e.t, _KIND_CODE[e.kind], _CORNER_CODE.get(e.corner, -1),
                            _WALL_CODE.get(e.wall, -1))
            rows[i, 4:20] = (*e.q_before, *e.qd_before, *e.q_after, *e.qd_after)
            rows[i, 20:24] = (*e.impulse, e.motor_impulse, e.energy_loss)
            rows[i, 24] = labels.setdefault(e.mode_after, len(labels))
        return cls(rows, list(labels))

    @classmethod
    def concat(cls, logs: Iterable[Sequence[Event]]) -> EventLog:
        """One log of the events of ``logs`` in turn (lists of Event or logs), written
        into one new array (the only copy of the rows)."""
        logs = [cls.of(log) for log in logs]
        labels: dict[str, int] = {}
        rows = np.empty((sum(len(log) for log in logs), WIDTH))
        start = 0
        for log in logs:
            remap = np.array([labels.setdefault(s, len(labels)) for s in log.labels] or [0], dtype=float)
            part = rows[start:start + len(log)]
            part[:] = log._rows
            part[:, 24] = remap[log._rows[:, 24].astype(np.int64)]
            start += len(log)
        return cls(rows, list(labels))

    # -- the columns -------------------------------------------------------------------------

    @property
    def rows(self) -> np.ndarray:
        """The (n, 25) rows (a read-only view)."""
        view = self._rows.view()
        view.flags.writeable = False
        return view

    @property
    def t(self) -> np.ndarray:
        """(n,) event times (s)."""
        return self._rows[:, 0]

    @property
    def kinds(self) -> np.ndarray:
        """(n,) kind codes, indices into :data:`KINDS`."""
        return self._rows[:, 1].astype(np.int64)

    @property
    def corners(self) -> np.ndarray:
        """(n,) corner codes, indices into ``kinematics.BODY_FEATURES`` (-1: none)."""
        return self._rows[:, 2].astype(np.int64)

    @property
    def walls(self) -> np.ndarray:
        """(n,) wall codes, indices into ``kinematics.WALLS`` (-1: none)."""
        return self._rows[:, 3].astype(np.int64)

    @property
    def q_before(self) -> np.ndarray:
        """(n, 4) q just before each event."""
        return self._rows[:, 4:8]

    @property
    def qd_before(self) -> np.ndarray:
        """(n, 4) q_dot just before each event."""
        return self._rows[:, 8:12]

    @property
    def q_after(self) -> np.ndarray:
        """(n, 4) q just after each event."""
        return self._rows[:, 12:16]

    @property
    def qd_after(self) -> np.ndarray:
        """(n, 4) q_dot just after each event."""
        return self._rows[:, 16:20]

    @property
    def impulse(self) -> np.ndarray:
        """(n, 2) world-frame wall impulses (N s)."""
        return self._rows[:, 20:22]

    @property
    def motor_impulse(self) -> np.ndarray:
        """(n,) impulsive motor torques (N m s)."""
        return self._rows[:, 22]

    @property
    def mode_after(self) -> np.ndarray:
        """(n,) indices into :attr:`labels` of the mode that follows each event."""
        return self._rows[:, 24].astype(np.int64)

    def kind_is(self, *kinds: str) -> np.ndarray:
        """(n,) True where the event's kind is one of ``kinds``."""
        return np.isin(self.kinds, [_KIND_CODE[k] for k in kinds])

    def mode_after_is(self, label: str) -> np.ndarray:
        """(n,) True where the mode after the event is ``label``."""
        if label not in self.labels:
            return np.zeros(len(self), dtype=bool)
        return self.mode_after == self.labels.index(label)

    # -- the sequence ------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._rows)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return EventLog(self._rows[index], self.labels)
        return self._event(self._rows[index].tolist())

    def __iter__(self) -> Iterator[Event]:
        for start in range(0, len(self._rows), _CHUNK):
            for row in self._rows[start:start + _CHUNK].tolist():
                yield self._event(row)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(self) == len(other) and all(a == b for a, b in zip(self, other))

    __hash__ = None

    def __repr__(self) -> str:
        return f"EventLog({len(self)} events)"

    def _event(self, row: list[float]) -> Event:
        c, w = int(row[2]), int(row[3])
        return Event(row[0], KINDS[int(row[1])], BODY_FEATURES[c] if c >= 0 else None,
                     WALLS[w] if w >= 0 else None, tuple(row[4:8]), tuple(row[8:12]),
                     tuple(row[12:16]), tuple(row[16:20]), (row[20], row[21]), row[22], row[23],
                     self.labels[int(row[24])])
