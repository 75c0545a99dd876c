"""What ran an analysis: the tally of engines and hand-overs agrees with independent counts.

An independent counter wraps each engine's own ``simulate`` (as test_engine_choice.py
does); the tally, fed by :func:`dynaclimb.simulation.simulate`, must say the same.  Runs in
worker processes reach the tally through the counts their callers pass back.
"""

import pytest

from dynaclimb import params
from dynaclimb.analysis import bifurcation as bf
from dynaclimb.analysis import limitcycle as lc
from dynaclimb.simulation import Tally, simulate, tally
from dynaclimb.sweep import stability
from dynaclimb.sweep.evaluate import Settings, evaluate_design
from lawhelpers import count_engine_runs
from test_handover import HANDED, STATES_AT, unsupported_at  # noqa: F401  (a fixture)

SIM = params.preset("paper-sim")


@pytest.fixture
def calls(monkeypatch):
    return count_engine_runs(monkeypatch)


def test_a_reference_limit_cycle_counts_every_reference_run(calls):
    with tally() as ran:
        lc.limit_cycle(SIM, warmup_leaps=10, engine="reference")
    assert calls["compiled"] == 0 and calls["reference"] > 3
    assert ran.runs == {"reference": calls["reference"]} and ran.handovers == 0
    assert ran.engine == "reference"


def test_tallies_nest_and_end_with_their_block():
    with tally() as outer:
        simulate(SIM, leaps=3, record=False)
        with tally() as inner:
            simulate(SIM, leaps=3, record=False, engine="reference")
        simulate(SIM, leaps=3, record=False)
    simulate(SIM, leaps=3, record=False)  # outside both: counted by neither
    assert inner.runs == {"reference": 1}
    assert outer.runs == {"compiled": 2, "reference": 1} and outer.engine == "compiled/reference"


def test_a_run_of_the_last_leaps_counts_once():
    with tally() as ran:
        simulate(SIM, leaps=6, record=2)  # two runs joined inside (dynaclimb.simulation.tail)
    assert ran.runs == {"compiled": 1}


def test_hand_overs_are_counted(unsupported_at):  # noqa: F811
    unsupported_at(STATES_AT)
    p = params.with_overrides(SIM, HANDED[0])
    with tally() as ran:
        traj = simulate(p, leaps=10, record=False)
    assert traj.stats["handovers"] == 2
    assert ran.runs == {"compiled+reference": 1} and ran.handovers == 2


@pytest.mark.parametrize("processes", [1, 2])
def test_brute_force_in_worker_processes_is_counted_once_per_value(processes):
    values = [0.45, 0.5, 0.55]
    with tally() as ran:
        bf.brute_force(SIM, "A", values, transient_leaps=4, record_leaps=2, processes=processes)
    assert ran.runs == {"compiled": len(values)} and ran.handovers == 0


def test_a_design_row_says_what_ran_it():
    full = evaluate_design(SIM, Settings(warmup_leaps=10))
    assert full["engine"] == "compiled" and full["handovers"] == 0
    settled = evaluate_design(SIM, stability.map_settings())
    assert settled["message"].startswith("compiled engine") and settled["engine"] == "compiled"
    on_reference = evaluate_design(SIM, Settings(warmup_leaps=6, floquet=False, engine="reference"))
    assert on_reference["engine"] == "reference"


def test_counts_made_elsewhere_add_up():
    t = Tally()
    t.add_counts({"runs": {"compiled": 3}, "handovers": 1})
    t.add_counts({"runs": {"compiled": 1, "reference": 2}})
    assert t.to_dict() == {"runs": {"compiled": 4, "reference": 2}, "handovers": 1}
