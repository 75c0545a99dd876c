"""Design optimisation: scoring of constraints, the search on Dask, the command."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from dynaclimb import params
from dynaclimb.sweep.optimize import PENALTY, Problem, optimize, score
from dynaclimb.params import ParameterError
from dynaclimb.sweep import Settings

BASE = params.preset("paper-sim")
GOOD = {"dy_leap": 0.005, "climb_rate": 0.12, "energy_per_metre": 160.0,
        "max_abs_multiplier": 0.65, "tau_peak": 1.5, "gait": "period-1 climbing", "reason": ""}


def problem(**kw):
    return Problem(BASE, ("A",), ((0.4, 0.6),), **kw)


def test_feasible_designs_beat_every_infeasible_one():
    p = problem(torque_limit=2.0)
    good, ok, _ = score(p, GOOD)
    assert ok and good == pytest.approx(-0.12)
    cases = [dict(max_abs_multiplier=1.2), dict(tau_peak=2.5), dict(gait="falling", dy_leap=-0.01),
             dict(reason="ParameterError: robot.W", dy_leap=math.nan),
             dict(max_abs_multiplier=math.nan)]
    for change in cases:
        s, ok, why = score(p, {**GOOD, **change})
        assert not ok and s >= PENALTY > good and why, change
    # less violation scores better among the infeasible
    assert score(p, {**GOOD, "max_abs_multiplier": 1.1})[0] < score(p, {**GOOD, "max_abs_multiplier": 1.5})[0]


def test_energy_is_minimised():
    lo = score(problem(objective="energy_per_metre"), {**GOOD, "energy_per_metre": 100.0})[0]
    hi = score(problem(objective="energy_per_metre"), {**GOOD, "energy_per_metre": 200.0})[0]
    assert lo < hi


@pytest.mark.parametrize("kw, words", [(dict(objective="speed"), "--objective"),
                                       (dict(torque_limit=-1.0), "--torque-limit")])
def test_bad_problems_are_one_line_errors(kw, words):
    with pytest.raises(ParameterError, match=words):
        problem(**kw)


@pytest.mark.slow
def test_the_search_is_deterministic_and_reports_its_best():
    from distributed import Client

    p = problem(settings=Settings(warmup_leaps=24))
    with Client(processes=False, n_workers=2, threads_per_worker=1,
                dashboard_address=None) as client:
        a = optimize(p, generations=2, popsize=4, seed=3, client=client)
        b = optimize(p, generations=2, popsize=4, seed=3, client=client)
    # scipy keeps at least 5 members: 5 designs in each of 1 + 2 generations
    assert np.array_equal(a.x, b.x) and a.evaluations == b.evaluations == 5 * 3 == len(a.history)
    assert a.found_feasible and a.best["reason"] == ""
    i = int(np.argmin(a.history_score))
    assert np.array_equal(a.history_x[i], a.x)
    assert a.best["climb_rate"] == max(r["climb_rate"] for r, f in zip(a.history, a.feasible) if f)
    assert 0.4 <= a.x[0] <= 0.6 and a.best["max_abs_multiplier"] < 1
    assert a.baseline["dy_leap"] == pytest.approx(0.00533, abs=2e-5)


@pytest.mark.slow
def test_the_command_writes_the_best_design_and_its_figures(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "dynaclimb.cli", "optimize", "--bounds",
                           "A=0.4:0.6", "--generations", "1", "--popsize", "3", "--warmup", "24",
                           "--torque-limit", "3", "--out", str(tmp_path), "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["feasible_found"] and 0.4 <= data["best"]["A"] <= 0.6
    assert data["baseline"]["A"] == 0.5
    for name in ("best.toml", "history.csv", "convergence.png", "best_climb.png"):
        assert (tmp_path / name).stat().st_size > 100
    back = params.load_toml(tmp_path / "best.toml")
    assert back.drive.A == pytest.approx(data["best"]["A"])
    bad = subprocess.run([sys.executable, "-m", "dynaclimb.cli", "optimize", "--bounds", "A=1"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "NAME=LO:HI" in bad.stderr and "Traceback" not in bad.stderr
