"""Limit cycles under finite friction and restitution: the section where the landing sticks.

With finite mu a landing corner may slide and then stick (a ``stick`` event); with e > 0 it
bounces and then sticks.  The section is that first sticking instant (section.is_landing),
where the corner is at rest, so it has the same three coordinates as the paper's.  Checked
by independent computations: the compiled engine against the reference, the decay of a
simulated perturbation against the multipliers, the run from rest against the fixed point,
and the limits e -> 0 and mu -> inf.
"""

import math

import numpy as np
import pytest

from dynaclimb import params
from dynaclimb.analysis import limitcycle as lc
from dynaclimb.simulation import simulate

SIM = params.preset("paper-sim")
ROWS = {"mu=1": ["mu=1"], "e=0.1": ["e=0.1"]}
SCALE = np.array([1.0, SIM.drive.omega, 1.0])


def _scaled(dz: np.ndarray) -> np.ndarray:
    d = np.array(dz, float)
    d[2] -= 2 * math.pi * round(d[2] / (2 * math.pi))
    return d / SCALE


@pytest.fixture(scope="module", params=list(ROWS))
def row(request):
    p = params.with_overrides(SIM, ROWS[request.param])
    return request.param, p, lc.limit_cycle(p, engine="compiled")


def test_the_compiled_cycle_is_the_reference_cycle(row):
    name, p, cyc = row
    ref = lc.limit_cycle(p, engine="reference")
    assert cyc.fixed_point.converged and ref.fixed_point.converged
    assert np.max(np.abs(_scaled(cyc.fixed_point.z - ref.fixed_point.z))) < 1e-8
    np.testing.assert_allclose(np.abs(cyc.multipliers), np.abs(ref.multipliers), atol=1e-5)
    assert cyc.dy_leap == pytest.approx(ref.dy_leap, abs=1e-9)
    assert cyc.stable and "saltation" not in cyc.details


def test_the_landing_is_where_the_corner_starts_to_stick(row):
    name, p, cyc = row
    lp = lc.leap(p, cyc.fixed_point.z, cyc.fixed_point.corner)
    landing = lp.traj.events[lp.index]
    on_wall = [e for e in lp.traj.events[:lp.index] if e.wall == "left"]
    if name == "mu=1":  # the corner lands sliding down, then its slip stops
        assert landing.kind == "stick" and on_wall[0].mode_after.endswith(":slip-]")
    else:  # it bounces off the wall, then an impact leaves it sticking
        assert landing.kind == "impact" and any(e.mode_after == "flight" for e in on_wall)
    assert ":stick]" in landing.mode_after


def test_a_perturbation_decays_at_the_multiplier_rate(row):
    _, p, cyc = row
    fp = cyc.fixed_point
    z, corner = fp.z + np.array([1e-5, 3e-6 * p.drive.omega, 2e-6]), fp.corner
    devs = []
    for _ in range(14):
        land, _ = lc.return_map(p, z, corner)
        z, corner = land.z, land.corner
        devs.append(np.linalg.norm(_scaled(z - fp.z)))
    rate = (devs[-1] / devs[1]) ** (1 / (len(devs) - 2))
    assert rate == pytest.approx(cyc.max_abs_multiplier, rel=0.05)


def test_the_run_from_rest_settles_on_the_cycle(row):
    _, p, cyc = row
    land = lc.last_landing(p, simulate(p, leaps=40, record=False))
    assert land.corner == cyc.fixed_point.corner
    assert np.max(np.abs(_scaled(land.z - cyc.fixed_point.z))) < 1e-4  # 0.73^40 ~ 4e-6


def test_a_vanishing_restitution_gives_the_sticking_cycle():
    ideal = lc.limit_cycle(SIM)
    nearly = lc.limit_cycle(params.with_overrides(SIM, ["e=1e-4"]))
    np.testing.assert_allclose(np.abs(nearly.multipliers), np.abs(ideal.multipliers), atol=1e-5)
    assert nearly.dy_leap == pytest.approx(ideal.dy_leap, rel=1e-5)


def test_large_friction_converges_but_not_to_mu_inf():
    """Any finite mu slips just before lift-off, where F_n -> 0 with F_t != 0.  As mu grows
    that slide does not vanish: it tends to a fixed length (the large-mu limit of the
    sliding dynamics), so the map converges to a limit that differs from mu = inf's."""
    z, corner = lc.limit_cycle(SIM).fixed_point.z, 3

    def one(mu: str):
        p = params.with_overrides(SIM, [f"mu={mu}"]) if mu != "inf" else SIM
        lp = lc.leap(p, z, corner)
        t = {e.kind: e.t for e in lp.traj.events[:lp.index + 1]}
        return t.get("slip", t["liftoff"]), t["liftoff"], np.r_[lp.landing.z / SCALE, lp.dy]

    slips, lifts, maps = zip(*(one(mu) for mu in ("1e3", "1e4", "1e6", "1e7", "inf", "1e5")))
    slides = np.array(lifts) - np.array(slips)
    no_slip_liftoff = lifts[4]
    # the slip starts |F_t| / (mu dF_n/dt) before the no-slip lift-off: 1/mu
    assert no_slip_liftoff - slips[0] == pytest.approx(3.2e-6, rel=0.05)
    assert no_slip_liftoff - slips[5] == pytest.approx(3.2e-8, rel=0.1)
    assert lifts[5] - no_slip_liftoff == pytest.approx(2.0e-7, rel=0.05)
    assert slides[4] == 0.0 and all(2.35e-7 < s < 2.37e-7 for s in np.delete(slides, 4))
    assert abs(slides[3] - slides[2]) < 1e-4 * slides[3]
    step_low, step_high = (np.max(np.abs(maps[1] - maps[0])), np.max(np.abs(maps[3] - maps[2])))
    assert step_high < 0.05 * step_low, "the map converges as mu grows"
    gap = abs(maps[3][3] - maps[4][3]) / maps[4][3]
    assert 1e-5 < gap < 1e-4, f"the large-mu limit's dy differs from mu = inf's by {gap:.2e}"


def test_a_gait_that_never_sticks_has_no_section():
    p = params.with_overrides(SIM, ["mu=0.3"])  # it slides through every stance
    with pytest.raises(lc.MapError, match="without sticking"):
        lc.limit_cycle(p)
