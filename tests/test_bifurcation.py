"""Bifurcations of the gait: brute force, continuation, period doubling, failed designs."""

import math
import time

import numpy as np
import pytest
from matplotlib.figure import Figure

from dynaclimb.analysis import bifurcation as bf
from dynaclimb.analysis import limitcycle as lc
from dynaclimb import params
from dynaclimb.plot.bifurcation import plot_bifurcation

SIM = params.preset("paper-sim")
PD1_LP = 0.0973090  # l_p of paper-sim's first period doubling (docs/period-doubling.md)


def _scaled(p, dz):
    return float(np.max(np.abs(np.asarray(dz) / np.array([1.0, p.drive.omega, 1.0]))))


def _min_real(mult):
    return min(m.real for m in mult if abs(m.imag) < 1e-9)


# -- cheap checks -----------------------------------------------------------------------

def test_feigenbaum_ratios_of_the_logistic_map():
    # the logistic map's doublings r_k (Feigenbaum 1978): ratios tend to 4.669
    r = [3.0, 3.449490, 3.544090, 3.564407]
    ratios = bf.feigenbaum_ratios(r)
    np.testing.assert_allclose(ratios, [4.7514, 4.6562], atol=1e-3)
    assert bf.feigenbaum_ratios(r[:2]).size == 0


def test_leading_multiplier_is_continuous_where_a_pair_turns_real():
    assert bf.leading_multiplier(np.array([-0.5 + 0.1j, -0.5 - 0.1j, 0])) == pytest.approx(
        -math.hypot(0.5, 0.1))
    assert bf.leading_multiplier(np.array([-1.2, 0.1, 0])) == pytest.approx(-1.2)
    assert bf.leading_multiplier(np.array([1.3, 0.1, 0])) == pytest.approx(1.3)


def test_return_map_goes_on_past_a_bouncing_landing():
    """In the period-4 gait at l_p = 0.13 m one leap's first impact on the other wall
    bounces (bottom corner, the wall would have to pull) and the top corner sticks 1.3 ms
    later: the map must land there, on the other corner, as the simulator does."""
    from dynaclimb.simulation import simulate

    p = bf.apply(SIM, "l_p", 0.13)
    ev = [e for e in simulate(p, leaps=60, record=False).events if e.kind != "end"]
    found = 0
    for k, a in enumerate(ev):
        if not lc.is_sticking_landing(a):
            continue
        # the first impact on the other wall bounces, and the next event sticks there
        j = next((j for j in range(k + 1, len(ev) - 1)
                  if ev[j].kind == "impact" and ev[j].wall != a.wall), None)
        if j is None or lc.is_sticking_landing(ev[j]):
            continue
        c = ev[j + 1]
        if not (lc.is_sticking_landing(c) and c.wall == ev[j].wall):
            continue
        start = lc.landing_from_trajectory(p, a)
        land, _ = lc.return_map(p, start.z, start.corner)
        want = lc.landing_from_trajectory(p, c)
        t0 = lc.section_start(p, start.z, start.corner).start.t0
        assert land.corner == want.corner != start.corner  # bottom corner bounced, top stuck
        assert land.t - t0 == pytest.approx(c.t - a.t, abs=1e-8)
        np.testing.assert_allclose(land.z[:2], want.z[:2], atol=1e-6)
        found += 1
    assert found >= 3, "the l_p = 0.13 m gait should bounce once every four leaps"


def test_failed_designs_are_recorded_not_raised():
    res = bf.brute_force(SIM, "W", [0.04, 0.075, 0.09], transient_leaps=4, record_leaps=2)
    assert res.ok.tolist() == [True, True, False]
    assert res.status[2] == "error" and "ParameterError" in res.message[2], \
        "an invalid design (W >= d) is an error row"
    # W = 0.075 m lies flat on the wall between leaps (about 6 events per leap); a cap of
    # one event per leap ends it as max_events, recorded, not raised
    t0 = time.perf_counter()
    capped = bf.brute_force(SIM, "W", [0.075], transient_leaps=4, record_leaps=2,
                            events_per_leap=1.0)
    assert time.perf_counter() - t0 < 20
    assert capped.ok.tolist() == [False] and capped.status[0] == "max_events"
    assert capped.period[0] == -1


def test_orbit_events_read_both_leaps_of_the_symmetric_gait_alike():
    z, corner = lc.guess_from_simulation(SIM, 40)
    leaps = bf.orbit_events(SIM, z, corner, 2)
    assert len(leaps) == 2 and leaps[0] == leaps[1]
    assert leaps[0][-1].startswith("impact ") and leaps[0][-1].endswith("@left")


# -- the stable period-1 branch: brute force against continuation -----------------------

@pytest.fixture(scope="module")
def stable_branch():
    values = [0.06, 0.07]
    cont = bf.continue_period1(SIM, "l_p", values, switch=False)
    brute = bf.brute_force(SIM, "l_p", values, transient_leaps=60, record_leaps=4)
    return cont, brute


def test_brute_force_and_continuation_agree_on_the_stable_period1_branch(stable_branch):
    cont, brute = stable_branch
    (branch,) = cont.branches
    assert branch.period == 1 and len(branch) == 2 and branch.stable.all()
    assert not cont.bifurcations
    assert brute.ok.all() and (brute.period == 1).all()
    # after 60 leaps from rest the transient has shrunk by max|multiplier|^60 (~1e-7 here)
    for i in range(2):
        np.testing.assert_allclose(brute.theta[i], branch.theta[i, 0], rtol=0, atol=1e-6,
                                   err_msg=f"landing theta at l_p = {brute.values[i]}")
        np.testing.assert_allclose(brute.dy[i], branch.dy_leap[i], rtol=0, atol=1e-7,
                                   err_msg="height per leap")
        assert (brute.corner[i] == branch.corners[i, 0]).all()


def test_plot_bifurcation_builds_a_figure(stable_branch, tmp_path):
    cont, brute = stable_branch
    fig = plot_bifurcation(cont, brute, title="t")
    assert isinstance(fig, Figure)
    axes = {a.get_label(): a for a in fig.axes}
    assert {"landings", "multipliers"} <= set(axes)
    gids = {line.get_gid() for line in axes["landings"].get_lines()}
    assert {"brute_force_rest", "branch-1"} <= gids
    assert "l_p (m)" in axes["multipliers"].get_xlabel()
    fig.savefig(tmp_path / "b.png")
    with pytest.raises(ValueError):
        plot_bifurcation()


def test_to_xarray_when_available(stable_branch):
    pytest.importorskip("xarray")
    cont, brute = stable_branch
    ds = brute.to_xarray()
    assert ds["theta"].shape == brute.theta.shape
    assert "period-1" in cont.to_xarray()


# -- period doubling --------------------------------------------------------------------

@pytest.fixture(scope="module")
def doubling():
    """paper-sim across its first period doubling, with the switch to period 2 and the
    period-2 orbit followed back through the doubling (~50 s)."""
    return bf.continue_period1(SIM, "l_p", [0.0965, 0.0973, 0.09735], max_period=2)


@pytest.mark.slow
def test_period_doubling_is_located_where_a_multiplier_passes_minus_one(doubling):
    pds = doubling.period_doublings()
    assert len(pds) == 1
    (pd,) = pds
    assert pd.period == 1 and pd.smooth
    lo, hi = sorted(pd.bracket)
    assert lo <= pd.value <= hi and hi - lo <= 1e-5 * pd.value
    assert pd.value == pytest.approx(PD1_LP, abs=2e-6)
    # the multipliers at the bracket's ends, and (independently, limitcycle's own Newton
    # and difference Jacobian) a little to each side: one real multiplier passes -1
    assert -1.0 < _min_real(pd.multipliers_before) < -0.95
    assert -1.05 < _min_real(pd.multipliers_after) < -1.0
    for dv, inside in ((-3e-5, True), (3e-5, False)):
        p = bf.apply(SIM, "l_p", pd.value + dv)
        cyc = lc.limit_cycle(p, z0=pd.z, corner=pd.corner)
        assert cyc.fixed_point.converged
        assert (_min_real(cyc.multipliers) > -1.0) == inside, (
            f"l_p = {pd.value + dv:.7f}: multipliers {cyc.multipliers}")
    assert doubling.cascade() == [pd]


@pytest.mark.slow
def test_period2_orbit_returns_after_two_maps_and_not_after_one(doubling):
    p1, p2 = doubling.branches[:2]
    assert (p1.period, p2.period) == (1, 2) and len(p2) >= 1
    v, z, corner = p2.values[0], p2.z[0], int(p2.corners[0, 0])
    assert v > PD1_LP
    p = bf.apply(SIM, "l_p", v)
    once, _ = lc.return_map(p, z, corner)
    twice, _ = lc.return_map(p, once.z, once.corner)
    assert _scaled(p, twice.z - z) < 1e-8, "P(P(z)) = z"
    assert _scaled(p, once.z - z) > 1e-3, "P(z) != z: a genuine period-2 orbit"
    # the two landings straddle the (now unstable) period-1 landing, which is stable no more
    theta1 = p1.theta[np.argmin(abs(p1.values - v)), 0]
    assert min(z[0], once.z[0]) < theta1 < max(z[0], once.z[0])
    assert p2.stable[0] and not p1.stable[np.argmin(abs(p1.values - v))]


@pytest.mark.slow
def test_a_doubling_at_a_contact_change_is_flagged_non_smooth():
    """paper-experiment: the top corner's short stance after the bottom corner's lift-off
    shrinks to nothing at l_p = 0.11463 m; past it the top corner bounces, and the
    multiplier jumps from a complex pair inside the unit circle to -1.10."""
    res = bf.continue_period1(params.preset("paper-experiment"), "l_p", [0.114, 0.115],
                              switch=False)
    (pd,) = res.period_doublings()
    assert not pd.smooth and pd.sequence_before != pd.sequence_after
    assert pd.value == pytest.approx(0.11463, abs=2e-5)
    assert np.max(np.abs(pd.multipliers_before)) < 0.6
    assert _min_real(pd.multipliers_after) < -1.05


@pytest.mark.slow
def test_the_doubling_is_subcritical_with_a_fold_of_the_period2_orbit(doubling):
    """Followed back through l_p = 0.09731, the stable period-2 orbit does not shrink onto
    the period-1 one: it reaches a fold (a multiplier of DP^2 at +1) at 0.097024, so both
    gaits are stable in between (hysteresis) and the doubling is subcritical."""
    folds = [b for b in doubling.bifurcations if b.kind == "fold"]
    assert len(folds) == 1
    (fold,) = folds
    assert fold.period == 2 and fold.value == pytest.approx(0.097024, abs=1.5e-5)
    assert max(m.real for m in fold.multipliers) == pytest.approx(1.0, abs=0.02)
    p1 = doubling.branches[0]
    i = int(np.argmin(abs(p1.values - 0.0965)))
    assert p1.stable[i] and fold.value < PD1_LP


def test_progress_callbacks_count_every_value():
    seen = []
    bf.brute_force(SIM, "A", [0.45, 0.5, 0.55], transient_leaps=3, record_leaps=2,
                   processes=2, progress=lambda done, total: seen.append((done, total)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
    steps = []
    bf.continue_period1(SIM, "A", [0.5, 0.51], switch=False, warmup_leaps=20,
                        progress=lambda period, done, total: steps.append((period, done, total)))
    assert steps[0] == (1, 0, 2) and steps[-1] == (1, 2, 2)
