"""Which engine ran, and how many hand-overs, over every simulation inside a block.

An analysis runs many simulations; its caller wants to know what ran them::

    with tally() as t:
        cyc = limitcycle.limit_cycle(params)
    t.runs        # {"compiled": 41}: simulations by the engine that ran them
    t.handovers   # leaps handed from the compiled engine to the reference, summed

:func:`dynaclimb.simulation.simulate` reports each run it returns to every open tally of
this thread (tallies nest), and so does each compiled return-map call
(:mod:`dynaclimb.analysis.floquet`) as a "compiled" run.  A tally observes; it changes
nothing about how a run is made.  Runs in other processes reach it only where their
caller passes their counts back (:meth:`Tally.add_counts`), as the sweep's rows and the
bifurcation's worker processes do.
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Iterator, Mapping

__all__ = ["Tally", "tally", "record_run", "record_counts"]


@dataclass
class Tally:
    """runs: simulations per engine that ran them ("compiled", "compiled+reference",
    "reference"); handovers: hand-overs to the reference, summed over the runs."""

    runs: dict[str, int] = field(default_factory=dict)
    handovers: int = 0

    def add_counts(self, counts: Mapping) -> None:
        """Add another tally's :meth:`to_dict` (e.g. one made in a worker process)."""
        for engine, n in dict(counts.get("runs", {})).items():
            self.runs[engine] = self.runs.get(engine, 0) + int(n)
        self.handovers += int(counts.get("handovers", 0))

    @property
    def engine(self) -> str:
        """The engines that ran, joined by "/" in a fixed order ("" if none ran)."""
        order = ("compiled", "compiled+reference", "reference")
        return "/".join(e for e in order if self.runs.get(e)) + "".join(
            f"/{e}" for e in sorted(self.runs) if e not in order and self.runs[e])

    def to_dict(self) -> dict:
        return {"runs": dict(self.runs), "handovers": int(self.handovers)}


_OPEN: ContextVar[tuple[Tally, ...]] = ContextVar("dynaclimb_open_tallies", default=())


@contextmanager
def tally() -> Iterator[Tally]:
    """A :class:`Tally` of every simulation run in this thread until the block ends."""
    t = Tally()
    token = _OPEN.set(_OPEN.get() + (t,))
    try:
        yield t
    finally:
        _OPEN.reset(token)


def record_run(engine: str, handovers: int = 0) -> None:
    """Count one run on ``engine`` with ``handovers`` hand-overs in every open tally."""
    record_counts({"runs": {engine: 1}, "handovers": handovers})


def record_counts(counts: Mapping) -> None:
    """Add a tally's counts made elsewhere (another process) to every open tally."""
    for t in _OPEN.get():
        t.add_counts(counts)
