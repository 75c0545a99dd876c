"""Every analysis runs on the engine it is given: bifurcation, percussion, optimisation.

A counter on each engine's own ``simulate`` (the reference's, and the compiled engine's that
:func:`dynaclimb.simulation.simulate` calls) says which engines ran.  paper-sim lies inside
the compiled engine's model and its runs meet no state the compiled engine hands over, so
``engine="compiled"`` must never reach the reference and ``engine="reference"`` never the
compiled engine; where both ran, their answers agree.  An unknown engine is a one-line
ParameterError before anything is simulated.
"""

from collections import Counter

import numpy as np
import pytest

from dynaclimb import params
from dynaclimb.analysis import bifurcation as bf
from dynaclimb.analysis import limitcycle as lc
from dynaclimb.analysis import percussion as pc
from dynaclimb.analysis.bifurcation import continuation
from dynaclimb.params import ParameterError
from dynaclimb.sweep import Settings
from dynaclimb.sweep.optimize import Problem, optimize
from lawhelpers import count_engine_runs

SIM = params.preset("paper-sim")
ENGINES = ("reference", "compiled")
SCALE = np.array([1.0, SIM.drive.omega, 1.0])  # section units: theta, theta_dot / omega, varphi


@pytest.fixture
def runs(monkeypatch):
    """Counts of the simulations each engine ran, from here on."""
    return count_engine_runs(monkeypatch)


def ran_on(count: Counter) -> set[str]:
    return {engine for engine, n in count.items() if n > 0}


@pytest.fixture(scope="module")
def cycle():
    """paper-sim's period-1 fixed point at A = 0.5 rad, (z, corner)."""
    fp = lc.limit_cycle(SIM, engine="compiled").fixed_point
    assert fp.converged
    return fp.z, fp.corner


@pytest.fixture(scope="module")
def bracket(cycle):
    """Two continued points of the period-1 branch, at A = 0.5 and 0.51 rad."""
    z, corner = cycle
    a = continuation._solve(SIM, "A", 0.5, z, corner, 1, 1e-10, engine="compiled")
    b = continuation._solve(SIM, "A", 0.51, a.z, corner, 1, 1e-10, engine="compiled")
    assert not isinstance(a, str) and not isinstance(b, str)
    return a, b


def _each_engine(runs, study):
    """``study(engine)`` on each engine, checking that it ran there alone."""
    out = {}
    for engine in ENGINES:
        runs.clear()
        out[engine] = study(engine)
        assert ran_on(runs) == {engine}, (engine, dict(runs))
    return out


@pytest.mark.parametrize("follow", [False, True])
def test_brute_force_runs_on_the_engine_it_is_given(runs, follow):
    res = _each_engine(runs, lambda engine: bf.brute_force(
        SIM, "A", [0.5, 0.52], transient_leaps=2, record_leaps=2, follow=follow, engine=engine))
    ref, comp = res["reference"], res["compiled"]
    assert ref.ok.all() and comp.ok.all()
    np.testing.assert_allclose(ref.z / SCALE, comp.z / SCALE, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(ref.corner, comp.corner)
    for engine, r in res.items():
        assert r.engine == engine and r.to_xarray().attrs["engine"] == engine


def test_continuation_runs_on_the_engine_it_is_given(runs, cycle):
    z, corner = cycle
    branch = _each_engine(runs, lambda engine: bf.continue_branch(
        SIM, "A", [0.5], z, corner, switch=False, engine=engine))
    start = _each_engine(runs, lambda engine: bf.continue_period1(
        SIM, "A", [0.5], switch=False, warmup_leaps=8, engine=engine))
    for res in (branch, start):
        (ref,), (comp,) = res["reference"].branches, res["compiled"].branches
        assert len(ref) == len(comp) == 1 and not ref.end and not comp.end
        # the same fixed point and multipliers (Newton to 1e-10 on maps that agree)
        np.testing.assert_allclose(ref.z / SCALE, comp.z / SCALE, rtol=0, atol=1e-8)
        np.testing.assert_allclose(ref.multipliers, comp.multipliers, rtol=0, atol=1e-5)
        for engine in ENGINES:
            (b,) = res[engine].branches
            assert b.engine == engine
            assert res[engine].to_xarray()["period-1"].attrs["engine"] == engine


def test_locate_runs_on_the_engine_it_is_given(runs, bracket):
    a, b = bracket
    root = 0.5037  # the zero of a test function linear in the parameter

    def located(engine):
        return bf.locate(SIM, "A", a, b, 1, lambda pt: pt.value - root, rtol=0.5,
                         engine=engine)

    res = _each_engine(runs, located)
    for engine in ENGINES:
        value, lo, hi, at = res[engine]
        # false position on a linear test function lands on its zero, and Newton solves there
        assert value == pytest.approx(root, abs=1e-12)
        assert at is not None and at.value == pytest.approx(root, abs=1e-12)
    (_, _, _, ref), (_, _, _, comp) = res["reference"], res["compiled"]
    np.testing.assert_allclose(ref.z / SCALE, comp.z / SCALE, rtol=0, atol=1e-8)


def test_orbit_events_run_on_the_engine_they_are_given(runs, cycle):
    z, corner = cycle
    res = _each_engine(runs, lambda engine: bf.orbit_events(SIM, z, corner, 2, engine=engine))
    assert res["reference"] == res["compiled"]
    assert len(res["reference"]) == 2 and res["reference"][0][-1].endswith("@left")


def test_percussion_study_runs_on_the_engine_it_is_given(runs, cycle):
    # started on the cycle, the design climbs steadily from its first leap; l_p < 0 is invalid
    on_cycle = lc.section_start(SIM, *cycle)
    res = _each_engine(runs, lambda engine: pc.percussion_study(
        on_cycle, "l_p", [SIM.robot.l_p, -0.01], leaps=6, engine=engine))
    ref, comp = res["reference"], res["compiled"]
    assert list(ref["gait"].values) == list(comp["gait"].values)
    assert ref["gait"].values[0] == "period-1 climbing"
    assert ref["gait"].values[1].startswith("invalid: robot.l_p")
    for key in ("theta_dot_after", "theta_impact", "residual", "dy_leap"):
        np.testing.assert_allclose(ref[key].values, comp[key].values, rtol=1e-8, atol=1e-10,
                                   equal_nan=True, err_msg=key)
    assert np.isfinite(ref["theta_dot_after"].values[0])
    for engine in ENGINES:
        assert res[engine].attrs["engine"] == engine


def test_optimize_runs_on_the_engine_it_is_given(runs, cycle):
    from distributed import Client

    # the baseline climbs steadily from its first leap; coarse samples (every 2 ms) keep the
    # reference's dense output cheap, and no peak read from them is compared here
    base = params.ClimberParams.from_dict({"tolerances": {"sample_dt": 2e-3}},
                                          base=lc.section_start(SIM, *cycle))
    client = Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None)

    def search(engine):
        problem = Problem(base, ("A",), ((0.45, 0.55),),
                          settings=Settings(warmup_leaps=4, floquet=False, engine=engine))
        result = optimize(problem, generations=1, popsize=2, seed=1, client=client)
        return result, result.simulate_best(leaps=2, record=False)

    with client:
        res = _each_engine(runs, search)
    (ref, _), (comp, _) = res["reference"], res["compiled"]
    # the same seed searches the same designs, whose runs agree between the engines
    np.testing.assert_array_equal(ref.history_x, comp.history_x)
    for key in ("dy_leap", "climb_rate", "leaps"):
        np.testing.assert_allclose([r[key] for r in ref.history], [r[key] for r in comp.history],
                                   rtol=1e-7, equal_nan=True, err_msg=key)
    assert [r["gait"] for r in ref.history] == [r["gait"] for r in comp.history]
    assert ref.baseline["gait"] == "period-1 climbing"
    assert ref.baseline["dy_leap"] == pytest.approx(comp.baseline["dy_leap"], rel=1e-7)
    for engine, (result, best) in res.items():
        assert result.to_dict()["engine"] == result.problem.engine == engine
        assert best.stats["engine"] == engine and best.stats["leaps"] == 2
        assert best.params.drive.A == pytest.approx(result.x[0])


def _unknown_engine_calls():
    """Each public entry called with engine="turbo" (given the cycle and a bracket)."""
    return {
        "brute_force": lambda z, c, a, b: bf.brute_force(SIM, "A", [0.5], engine="turbo"),
        "brute_force follow": lambda z, c, a, b: bf.brute_force(SIM, "A", [0.5], follow=True,
                                                                engine="turbo"),
        "continue_period1": lambda z, c, a, b: bf.continue_period1(SIM, "A", [0.5],
                                                                   engine="turbo"),
        "continue_branch": lambda z, c, a, b: bf.continue_branch(SIM, "A", [0.5], z, c,
                                                                 engine="turbo"),
        "locate": lambda z, c, a, b: bf.locate(SIM, "A", a, b, 1, lambda pt: pt.value - 0.505,
                                               engine="turbo"),
        "orbit_events": lambda z, c, a, b: bf.orbit_events(SIM, z, c, 1, engine="turbo"),
        "percussion_study": lambda z, c, a, b: pc.percussion_study(SIM, "l_p", [0.06],
                                                                   engine="turbo"),
        "optimize settings": lambda z, c, a, b: Problem(SIM, ("A",), ((0.4, 0.6),),
                                                        settings=Settings(engine="turbo")),
    }


@pytest.mark.parametrize("entry", sorted(_unknown_engine_calls()))
def test_an_unknown_engine_is_a_one_line_error_before_any_simulation(runs, cycle, bracket, entry):
    z, corner = cycle
    a, b = bracket
    runs.clear()
    with pytest.raises(ParameterError) as info:
        _unknown_engine_calls()[entry](z, corner, a, b)
    message = str(info.value)
    assert "engine" in message and "turbo" in message and "\n" not in message
    assert "reference" in message and "compiled" in message, "it names the allowed engines"
    assert not ran_on(runs), f"{entry} simulated before refusing the engine: {dict(runs)}"
