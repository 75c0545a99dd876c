"""The MuJoCo export: the XML carries the params, and (with mujoco installed) loads and behaves."""

import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from dynaclimb import params
from dynaclimb.export import mjcf
from dynaclimb.model import kinematics as model
from dynaclimb.simulation import simulate
from dynaclimb.simulation.reference import initial_state

PRESETS = ("paper-sim", "paper-experiment")


def nums(text):
    return [float(v) for v in text.split()]


def tree(p, settings=None):
    return ET.fromstring(mjcf.to_mjcf(p, settings))


def find(root, tag, name):
    hits = [e for e in root.iter(tag) if e.get("name") == name]
    assert len(hits) == 1, f"{tag} {name}: {len(hits)} found"
    return hits[0]


@pytest.mark.parametrize("name", PRESETS)
def test_xml_has_the_robot_with_the_params(name):
    p = params.preset(name)
    r, rc = p.robot, mjcf.MjcfSettings().corner_radius
    root = tree(p)
    assert {b.get("name") for b in root.iter("body")} == {"body", "hinge_mass", "pendulum"}
    joints = {j.get("name"): j for j in root.iter("joint")}
    assert list(joints) == list(mjcf.JOINTS)
    assert [(j.get("type"), j.get("axis")) for j in joints.values()] == [
        ("slide", "1 0 0"), ("slide", "0 0 1"), ("hinge", "0 1 0"), ("hinge", "0 1 0")]
    assert find(root, "body", "pendulum").find("joint").get("name") == "phi"
    # masses and lengths read back equal the params
    hinge = find(root, "body", "hinge_mass").find("inertial")
    assert float(hinge.get("mass")) == r.m_b and nums(hinge.get("pos")) == [0, 0, 0]
    bob = find(root, "body", "pendulum").find("inertial")
    assert float(bob.get("mass")) == r.m_p and nums(bob.get("pos")) == [0, 0, r.l_p]
    body = find(root, "body", "body").find("inertial")
    assert float(body.get("mass")) == mjcf.PLACEHOLDER_MASS  # the paper's massless body
    box = find(root, "geom", "body_box")
    assert nums(box.get("size"))[0] == r.W / 2 and nums(box.get("size"))[2] == r.L / 2
    for corner, (a, b) in zip(model.CORNERS, model.corner_offsets(r)):
        g = find(root, "geom", mjcf.corner_geom_name(corner))
        assert g.get("type") == "sphere" and nums(g.get("pos")) == [b, 0.0, a]
    for wall, sign in (("wall_left", -1), ("wall_right", 1)):
        g = find(root, "geom", wall)
        assert g.get("type") == "plane"
        assert nums(g.get("pos"))[0] == pytest.approx(sign * (p.channel.d / 2 + rc), abs=1e-15)
        assert nums(g.get("zaxis")) == [-sign, 0, 0]  # normal into the channel
    assert nums(root.find("option").get("gravity")) == [0, 0, -p.gravity.g_eff]
    # only the corners collide, each with each wall, with no-slip friction for mu = inf
    for g in root.iter("geom"):
        assert g.get("contype") == "0" and g.get("conaffinity") == "0"
    pairs = list(root.iter("pair"))
    assert len(pairs) == 8
    assert {(q.get("geom1"), q.get("geom2")) for q in pairs} == {
        (mjcf.corner_geom_name(c), w) for c in model.CORNERS for w in ("wall_left", "wall_right")}
    assert all(nums(q.get("friction"))[0] == mjcf.MjcfSettings().friction_unbounded for q in pairs)
    key = find(root, "key", "start")
    t0, q0, qd0 = initial_state(p)
    assert nums(key.get("qpos")) == list(q0) and nums(key.get("qvel")) == list(qd0)
    custom = {n.get("name"): float(n.get("data")) for n in root.iter("numeric")}
    assert custom["dynaclimb_A"] == p.drive.A and custom["dynaclimb_omega"] == p.drive.omega


def test_body_mass_finite_friction_and_incline_are_carried():
    p = params.with_overrides(params.preset("paper-experiment"),
                              ["m_body=0.05", "body_com=0.02", "I_body=2e-5", "I_p=1e-6", "mu=0.7"])
    root = tree(p)
    body = find(root, "body", "body").find("inertial")
    assert float(body.get("mass")) == 0.05 and nums(body.get("pos")) == [0, 0, 0.02]
    assert nums(body.get("diaginertia"))[1] == 2e-5
    assert nums(find(root, "body", "pendulum").find("inertial").get("diaginertia"))[1] == 1e-6
    assert all(nums(q.get("friction"))[:2] == [0.7, 0.7] for q in root.iter("pair"))
    assert nums(root.find("option").get("gravity"))[2] == pytest.approx(-9.807 * math.sin(0.1))


def test_bad_settings_are_one_line_errors():
    with pytest.raises(params.ParameterError, match=r"^mjcf\.timestep = .* allowed: > 0 s$"):
        mjcf.MjcfSettings(timestep=0.0)


# --- with MuJoCo -------------------------------------------------------------------------

def load(p, tmp_path, **settings):
    mujoco = pytest.importorskip("mujoco")
    path = tmp_path / "robot.xml"
    mjcf.write_mjcf(p, path, mjcf.MjcfSettings(**settings))
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    mujoco.mj_forward(m, d)
    return mujoco, m, d


def step_to(mujoco, m, d, p, t_end, check=None):
    arm = mjcf.phi_armature(p, mjcf.MjcfSettings())
    dr = p.drive
    while d.time < t_end - 1e-12:
        d.ctrl[:] = mjcf.drive_ctrl(dr.A, dr.omega, dr.phase, arm, d.time)
        mujoco.mj_step(m, d)
        if check is not None:
            check(d)


@pytest.mark.parametrize("name", PRESETS)
def test_model_loads_with_the_masses_and_corners(name, tmp_path):
    p = params.preset(name)
    mujoco, m, d = load(p, tmp_path)
    r = p.robot
    assert m.nq == 4 and m.nv == 4 and m.nu == 3
    assert [m.joint(j).name for j in range(m.njnt)] == list(mjcf.JOINTS)
    assert float(m.body_mass.sum()) == pytest.approx(r.m_b + r.m_p + mjcf.PLACEHOLDER_MASS, rel=1e-12)
    assert float(m.body_mass.sum()) == pytest.approx(r.m_total, rel=1e-5)
    _, q0, _ = initial_state(p)
    expected = model.corner_positions(q0, r)
    for i, corner in enumerate(model.CORNERS):
        xyz = d.geom_xpos[m.geom(mjcf.corner_geom_name(corner)).id]
        assert xyz == pytest.approx([expected[i, 0], 0.0, expected[i, 1]], abs=1e-12)
    # the robot's CoM is dynaclimb's (the placeholder mass sits at the hinge)
    com = d.subtree_com[m.body("body").id]
    assert [com[0], com[2]] == pytest.approx(model.com(q0, r), abs=1e-6)


def test_model_with_body_mass_has_its_total_mass(tmp_path):
    p = params.with_overrides(params.preset("paper-sim"), ["m_body=0.05", "body_com=0.03", "I_body=1e-5"])
    _, m, _ = load(p, tmp_path)
    assert float(m.body_mass.sum()) == pytest.approx(p.robot.m_total, rel=1e-12)


def test_flight_matches_dynaclimb(tmp_path):
    """Walls out of reach: MuJoCo's free flight with the servo follows the exact flight."""
    p = params.with_overrides(params.preset("paper-sim"), ["d=2", "fall_distance=10"])
    mujoco, m, d = load(p, tmp_path, timestep=1e-4)
    traj = simulate(p, t_end=0.05)
    step_to(mujoco, m, d, p, 0.05)
    k = int(np.argmin(np.abs(traj.t - 0.05)))
    assert traj.t[k] == pytest.approx(0.05, abs=1e-9)
    assert d.qpos == pytest.approx(traj.q[k], abs=1e-4)  # first order in the step, 1e-4 s


@pytest.mark.parametrize("name", PRESETS)
def test_short_run_stays_in_the_channel(name, tmp_path):
    p = params.preset(name)
    mujoco, m, d = load(p, tmp_path)
    ids = [m.geom(mjcf.corner_geom_name(c)).id for c in model.CORNERS]
    half = p.channel.d / 2
    worst = [0.0]

    def check(data):
        worst[0] = max(worst[0], float(np.max(np.abs(data.geom_xpos[ids, 0]))) - half)

    step_to(mujoco, m, d, p, 0.2, check)
    assert np.all(np.isfinite(d.qpos))
    assert worst[0] < 2e-4  # soft contact: a corner goes at most 0.2 mm into a wall
    assert d.subtree_com[m.body("body").id][2] > -p.tolerances.fall_distance


# --- the command line ---------------------------------------------------------------------

def cli(*args):
    return subprocess.run([sys.executable, "-m", "dynaclimb.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_cli_export_writes_the_model(tmp_path):
    out = tmp_path / "robot.xml"
    proc = cli("export", "mjcf", "--preset", "paper-experiment", "--set", "A=0.35", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    root = ET.parse(out).getroot()
    assert float(find(root, "numeric", "dynaclimb_A").get("data")) == 0.35
    assert float(find(root, "body", "pendulum").find("inertial").get("mass")) == 0.1


@pytest.mark.parametrize("args", [["--set", "W=0.5"], ["--set", "nope=1"], ["--timestep", "0"]])
def test_cli_export_bad_input_is_a_one_line_error(tmp_path, args):
    out = tmp_path / "robot.xml"
    proc = cli("export", "mjcf", *args, "--out", str(out))
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert not out.exists()
