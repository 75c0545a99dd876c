"""Laws of the pendulum-crossing measurement (:mod:`dynaclimb.analysis.crossing`).

* between the planes it is the plain check of every sample's bob against |x| > d/2;
* a mirrored run crosses as much as the run it mirrors;
* synthetic samples with a known crossing give the known depth, time and count (a bob
  swinging through a plane, a rod through a spike of a polyline wall and through a peg);
* the summary (and ``dynaclimb simulate --json``) carries it, with the environment's name.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from dynaclimb import simulation
from dynaclimb.analysis import crossing as cr
from dynaclimb.analysis import metrics
from dynaclimb.environment import Environment
from dynaclimb.params import ClimberParams, preset


def _brute_bob(traj) -> dict:
    """The bob against the planes x = +/- d/2, sample by sample, in plain Python."""
    p = traj.params
    half, l_p, tol = 0.5 * p.channel.d, p.robot.l_p, p.tolerances.penetration
    depth, beyond, runs, inside, t_beyond = -math.inf, [], 0, False, 0.0
    for q in traj.q:
        bx = q[0] + l_p * math.sin(q[2] + q[3])
        dep = abs(bx) - half
        depth = max(depth, dep)
        dep -= tol  # a contact's drift is no crossing
        beyond.append(dep)
        if dep > 0 and not inside:
            runs += 1
        inside = dep > 0
    for i in range(len(traj.t) - 1):
        dt, a, b = traj.t[i + 1] - traj.t[i], beyond[i], beyond[i + 1]
        if a > 0 and b > 0:
            t_beyond += dt
        elif (a > 0) != (b > 0):
            pos, neg = (a, b) if a > 0 else (b, a)
            t_beyond += dt * pos / (pos - neg)
    return {"depth": max(depth, 0.0), "closest": -depth, "time": t_beyond, "runs": runs}


@pytest.fixture(scope="module")
def paper_sim():
    return simulation.simulate(preset("paper-sim"), leaps=40)


def test_paper_sims_bob_stays_inside_the_planes(paper_sim):
    c = cr.pendulum_crossing(paper_sim)
    want = _brute_bob(paper_sim)
    assert c.environment == "parallel planes"
    # the paper's "the pendulum passes through the walls" is never needed by paper-sim: its
    # bob comes within 0.4 mm of the walls and never reaches them
    assert c.bob_wall_depth == 0.0 and c.rod_wall_depth == 0.0
    assert c.bob_time_beyond == 0.0 and c.bob_crossings == 0 and c.bob_fraction == 0.0
    assert c.bob_wall_clearance == pytest.approx(want["closest"], abs=1e-15)
    assert 3e-4 < c.bob_wall_clearance < 5e-4
    assert c.duration == paper_sim.t[-1] - paper_sim.t[0]
    assert c.sample_dt == paper_sim.params.tolerances.sample_dt


@pytest.mark.parametrize("d", [0.075, 0.06])
def test_a_narrow_channel_is_the_plain_check_of_every_sample(d):
    traj = simulation.simulate(preset("paper-sim").replace(d=d), leaps=20)
    c, want = cr.pendulum_crossing(traj), _brute_bob(traj)
    assert want["runs"] > 0
    assert c.bob_wall_depth == pytest.approx(want["depth"], abs=1e-15)
    assert c.bob_crossings == want["runs"]
    assert c.bob_time_beyond == pytest.approx(want["time"], rel=1e-12, abs=1e-15)
    assert c.bob_fraction == pytest.approx(want["time"] / c.duration, rel=1e-12)
    # the hinge never leaves the channel, so the rod's deepest point is its bob end
    assert c.rod_wall_depth == c.bob_wall_depth and c.rod_crossings == c.bob_crossings
    assert c.rod_time_beyond == pytest.approx(c.bob_time_beyond, rel=1e-12, abs=1e-15)
    # resolved to the sample spacing: within half a sample interval per crossing edge
    beyond = np.array([abs(q[0] + traj.params.robot.l_p * math.sin(q[2] + q[3]))
                       > 0.5 * d + traj.params.tolerances.penetration for q in traj.q], dtype=float)
    counted = float(np.sum(np.diff(traj.t) * 0.5 * (beyond[1:] + beyond[:-1])))
    assert abs(counted - c.bob_time_beyond) <= want["runs"] * traj.params.tolerances.sample_dt


def test_a_mirrored_run_crosses_as_much():
    p = preset("paper-sim").replace(d=0.075)
    a = simulation.simulate(p, leaps=16)
    b = simulation.simulate(dataclasses.replace(p, drive=dataclasses.replace(p.drive, phase=math.pi)),
                            leaps=16)
    ca, cb = cr.pendulum_crossing(a), cr.pendulum_crossing(b)
    assert ca.bob_crossings == cb.bob_crossings > 0 and ca.rod_crossings == cb.rod_crossings
    for name in ("bob_wall_depth", "rod_wall_depth", "bob_wall_clearance"):
        assert getattr(ca, name) == pytest.approx(getattr(cb, name), abs=1e-9), name
    for name in ("bob_time_beyond", "rod_time_beyond"):
        assert getattr(ca, name) == pytest.approx(getattr(cb, name), abs=1e-7), name


def _swing(params, t, phi, x=0.0, y=0.0, theta=0.0):
    """Samples of a robot held at (x, y, theta) with its pendulum at the angles ``phi``."""
    q = np.zeros((len(t), 4))
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = x, y, theta, phi
    return SimpleNamespace(t=np.asarray(t, dtype=float), q=q, params=params)


def test_a_bob_swinging_through_a_plane_gives_the_known_crossing():
    p = ClimberParams()
    l_p, half = p.robot.l_p, 0.5 * p.channel.d
    T = 0.2
    t = np.linspace(0.0, T, 20001)
    amp = 0.5 * math.pi
    phi = amp * np.sin(2 * math.pi * t / T)  # right up to pi/2, then left to -pi/2
    c = cr.pendulum_crossing(_swing(p, t, phi))
    assert c.bob_wall_depth == pytest.approx(l_p - half, abs=1e-12)  # sampled at phi = +/- pi/2
    assert c.bob_crossings == 2 and c.rod_crossings == 2
    # beyond (by more than the penetration tolerance) while l_p |sin(phi)| > d/2 + tol:
    # sin(amp sin(w t)) > (d/2 + tol)/l_p, twice per period
    edge = (half + p.tolerances.penetration) / l_p
    s = math.asin(math.asin(edge) / amp) / (2 * math.pi)  # the first entry, in periods
    want = 2 * (0.5 - 2 * s) * T
    assert c.bob_time_beyond == pytest.approx(want, abs=1e-8)  # linear in 1e-5 s steps
    assert c.bob_fraction == pytest.approx(want / T, abs=1e-8)
    d = c.to_dict()
    assert d["bob_wall_depth"] == c.bob_wall_depth and json.loads(json.dumps(d)) == d


def test_a_disc_bob_crosses_by_its_radius():
    r_b = 0.004
    env = dataclasses.replace(Environment.parallel(0.08, name="planes"), bob_radius=r_b)
    p = ClimberParams(environment=env)
    t = np.linspace(0.0, 0.01, 11)
    # the bob centre held 1 mm inside the right plane: its disc is 3 mm beyond it
    phi = math.asin((0.04 - 0.001) / p.robot.l_p)
    c = cr.pendulum_crossing(_swing(p, t, np.full(len(t), phi)))
    assert c.environment == "planes" and c.bob_radius == r_b
    assert c.bob_wall_depth == pytest.approx(r_b - 0.001, abs=1e-12)
    assert c.bob_time_beyond == pytest.approx(0.01, abs=1e-15) and c.bob_crossings == 1
    assert c.rod_wall_depth == 0.0 and c.rod_time_beyond == 0.0  # the rod is a segment


SPIKE = Environment(left_wall=((-0.05, -1.0), (-0.05, 1.0)),
                    right_wall=((0.05, -1.0), (0.05, 0.09), (0.02, 0.1), (0.05, 0.11), (0.05, 1.0)),
                    pegs=((-0.02, 0.03, 0.004),), name="spike")


def test_a_rod_through_a_spike_of_the_wall_gives_the_depth_at_its_tip():
    p = ClimberParams(environment=SPIKE)
    t = np.linspace(0.0, 0.01, 6)
    # a vertical rod at x = 0.025 from y = 0.07: its ends are free, its middle crosses the
    # spike whose tip is at (0.02, 0.1): the deepest point is at the tip's height
    c = cr.pendulum_crossing(_swing(p, t, np.zeros(len(t)), x=0.025, y=0.07))
    depth = 0.005 * 0.01 / math.hypot(0.03, 0.01)  # from the spike's faces
    assert c.rod_wall_depth == pytest.approx(depth, abs=1e-12)
    assert c.rod_time_beyond == pytest.approx(0.01, abs=1e-15) and c.rod_crossings == 1
    assert c.bob_wall_depth == 0.0 and c.bob_crossings == 0
    assert c.bob_peg_depth == 0.0 and c.rod_peg_depth == 0.0


def test_a_rod_through_a_peg_gives_the_pegs_radius():
    p = ClimberParams(environment=SPIKE)
    t = np.linspace(0.0, 0.01, 6)
    # a vertical rod from (-0.02, 0) passes through the peg's centre (-0.02, 0.03)
    c = cr.pendulum_crossing(_swing(p, t, np.zeros(len(t)), x=-0.02))
    assert c.rod_peg_depth == pytest.approx(0.004, abs=1e-12)
    assert c.bob_peg_depth == 0.0  # the bob at y = l_p = 0.0585 is clear of it
    # lowered so that the bob sits 1 mm inside the peg's rim (and the rod ends there too)
    lowered = _swing(p, t, np.zeros(len(t)), x=-0.02, y=0.03 - 0.003 - p.robot.l_p)
    c = cr.pendulum_crossing(lowered)
    assert c.rod_peg_depth == pytest.approx(0.001, abs=1e-12)
    assert c.bob_peg_depth == pytest.approx(0.001, abs=1e-12)


def test_no_samples_no_measurement():
    traj = simulation.simulate(preset("paper-sim"), leaps=4, record=False)
    with pytest.raises(ValueError, match="no samples"):
        cr.pendulum_crossing(traj)
    s = metrics.summarize(traj)
    assert s.pendulum_crossing is None and s.to_dict()["pendulum_crossing"] is None


def test_the_summary_carries_the_crossing_and_the_environment(paper_sim):
    s = metrics.summarize(paper_sim)
    assert s.environment == "parallel planes"
    assert s.pendulum_crossing == cr.pendulum_crossing(paper_sim).to_dict()
    d = s.to_dict()
    assert d["environment"] == "parallel planes" and d["pendulum_crossing"]["bob_crossings"] == 0
    env = dataclasses.replace(Environment.parallel(0.08), name="my channel")
    named = simulation.simulate(dataclasses.replace(preset("paper-sim"), environment=env), leaps=2)
    assert metrics.summarize(named).environment == "my channel"


def _cli(*args):
    proc = subprocess.run([sys.executable, "-m", "dynaclimb.cli", *args], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_simulate_json_and_table_show_the_crossing():
    data = json.loads(_cli("simulate", "--leaps", "8", "--set", "d=0.075", "--json"))
    assert data["environment"] == "parallel planes"
    c = data["pendulum_crossing"]
    assert c["bob_crossings"] > 0 and c["bob_wall_depth"] > 1e-3
    out = _cli("simulate", "--leaps", "8", "--set", "d=0.075")
    lines = out.splitlines()
    first = next(i for i, ln in enumerate(lines) if "pendulum crossing" in ln)
    last = next(i for i, ln in enumerate(lines) if "status" in ln and i > first)
    row = " ".join(" ".join(ln.split("│")[2].split()) for ln in lines[first:last])  # one row, wrapped
    assert f"{1e3 * c['bob_wall_depth']:.3g} mm deep" in row and "s beyond" in row, row


def _wavy(n: int, height: float) -> Environment:
    ys = np.linspace(0.0, height, n)
    left = np.stack([-0.045 + 0.004 * np.sin(ys * 300.0), ys], 1)
    return Environment(left_wall=tuple(map(tuple, left.tolist())),
                       right_wall=((0.045, 0.0), (0.045, height)), name=f"wavy {n}")


def test_the_cost_does_not_grow_with_the_walls_length(monkeypatch):
    """The same stretch of a finely cut wall (1 mm segments), 1 m or 99.9 m of it: the same
    segments visited per sample (a count, not a time)."""
    from dynaclimb.model import geometry as geo

    visits = []
    closer = geo.Wall._closer
    monkeypatch.setattr(geo.Wall, "_closer", staticmethod(lambda *a: visits.append(1) or closer(*a)))
    rng = np.random.default_rng(3)
    m = 400
    t = np.arange(m) * 2e-4
    phi = rng.uniform(-1.6, 1.6, m)
    counts = []
    for n, height in ((1_001, 1.0), (99_901, 99.9)):
        p = ClimberParams(environment=_wavy(n, height))
        traj = _swing(p, t, phi, x=-0.01, y=0.5)
        visits.clear()
        c = cr.pendulum_crossing(traj)
        counts.append(len(visits))
        assert c.bob_crossings > 0 and c.rod_wall_depth >= c.bob_wall_depth
    assert counts[0] == counts[1] and counts[0] <= m * 200
