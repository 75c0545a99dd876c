"""The memory estimate bounds what a run holds, before it starts."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from dynaclimb import params
from dynaclimb.simulation import budget

SIM = params.preset("paper-sim")
# the child reports its own peak (VmHWM): a forked child's ru_maxrss starts at its parent's
_CHILD = ("import sys; from dynaclimb import params, simulation; "
          "from dynaclimb.analysis.metrics import summarize; "
          "p = params.with_overrides(params.preset('paper-sim'), ['max_events=1e7']); "
          "n = int(sys.argv[1]); summarize(simulation.simulate(p, leaps=n, record=int(sys.argv[2]))); "
          "print([l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1])")


def _peak_rss(leaps: int, record: int) -> int:
    """Peak resident bytes of a fresh process that simulates and summarises the run."""
    out = subprocess.run([sys.executable, "-c", _CHILD, str(leaps), str(record)], capture_output=True,
                         text=True, check=True, timeout=300).stdout
    return int(out.split()[-1]) * 1024  # kB


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads the peak from /proc")
def test_the_estimate_bounds_the_growth_of_a_long_runs_peak():
    p = params.with_overrides(SIM, ["max_events=1e7"])
    small, large = 2_000, 40_000
    grown = _peak_rss(large, 200) - _peak_rss(small, 200)
    estimated = (budget.estimate(p, leaps=large, t_end=None, record=200).bytes
                 - budget.estimate(p, leaps=small, t_end=None, record=200).bytes)
    assert 0 < grown < estimated, (grown, estimated)


def test_the_estimate_grows_with_the_leaps_until_the_event_cap():
    a = budget.estimate(SIM, leaps=1_000, t_end=None, record=200)
    b = budget.estimate(SIM, leaps=2_000, t_end=None, record=200)
    capped = budget.estimate(SIM, leaps=10**9, t_end=None, record=200)
    assert b.bytes > a.bytes and capped.events == SIM.tolerances.max_events + 1
    assert capped.bytes == budget.estimate(SIM, leaps=10**10, t_end=None, record=200).bytes
    every = budget.estimate(SIM, leaps=2_000, t_end=None, record=True)
    assert every.samples > 9 * b.samples, "keeping every sample costs per leap"


def test_the_free_memory_is_a_positive_number_of_bytes():
    assert 0 < budget.available() < 1 << 62
