"""The MuJoCo export: the XML carries the params, and (with mujoco installed) loads and behaves."""

import dataclasses
import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.integrate import solve_ivp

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


# the robot variants that benchmarks/bench_engines.py sets beside MuJoCo, and paper-experiment
VARIANTS = [
    ("paper-sim", ["I_p=6.8445e-5"]),
    ("paper-sim", ["m_body=0.02", "body_com=0.0325", "I_body=9.70833e-6"]),
    ("paper-sim", ["mu=1"]),
    ("paper-sim", ["e=0.1"]),
    ("paper-experiment", []),
]


@pytest.mark.parametrize("name, overrides", VARIANTS)
def test_loaded_model_has_dynaclimbs_mass_matrix_and_forces(name, overrides, tmp_path):
    """MuJoCo's M(q) and bias forces are dynaclimb's (inertias, body mass and CoM, incline)."""
    p = params.with_overrides(params.preset(name), overrides)
    mujoco, m, d = load(p, tmp_path)
    r = p.robot
    # the placeholder mass of a massless body sits at the hinge, as m_b does
    extra = mjcf.PLACEHOLDER_MASS if r.m_body == 0 else 0.0
    robot = dataclasses.replace(r, m_b=r.m_b + extra)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform([-0.01, -0.05, -0.6, -1.0], [0.01, 0.05, 0.6, 1.0])
        qd = rng.uniform(-3.0, 3.0, 4)
        d.qpos[:], d.qvel[:] = q, qd
        mujoco.mj_forward(m, d)
        M = np.zeros((4, 4))
        mujoco.mj_fullM(m, d, M)
        M[3, 3] -= mjcf.phi_armature(p, mjcf.MjcfSettings())
        # the point masses' 1e-10 kg m^2 placeholder inertias are all that may differ
        assert M == pytest.approx(model.mass_matrix(q, robot), abs=5 * mjcf.POINT_INERTIA)
        N = model.bias_forces(q, qd, robot, p.gravity.g_eff)
        assert d.qfrc_bias == pytest.approx(N, rel=1e-9, abs=1e-9)
    assert m.opt.gravity == pytest.approx([0.0, 0.0, -p.gravity.g_eff], rel=1e-15)
    mu = p.contact.mu if math.isfinite(p.contact.mu) else mjcf.MjcfSettings().friction_unbounded
    assert np.all(m.pair_friction[:, :2] == mu)


def spring_damper_rebound(timeconst, zeta):
    """Integrate r'' = -w^2 r - 2 zeta w r' from r = 0, r' = 1 until the force returns to 0."""
    w = 1.0 / (timeconst * zeta)  # MuJoCo's stiffness 1 / (timeconst zeta)^2, damping 2 / timeconst

    def rhs(t, y):
        return [y[1], -w * w * y[0] - 2.0 * zeta * w * y[1]]

    def released(t, y):  # the wall's push, w^2 r + 2 zeta w r', back to zero
        return w * w * y[0] + 2.0 * zeta * w * y[1] if t > 0 else 1.0

    released.terminal, released.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 200.0 / w), [0.0, 1.0], events=released, rtol=1e-12, atol=1e-14,
                    method="DOP853")
    assert sol.status == 1
    return -sol.y_events[0][0][1]


@pytest.mark.parametrize("e", [0.02, 0.1, 0.3, 0.8])
def test_restitution_is_the_contacts_rebound(e, tmp_path):
    p = params.with_overrides(params.preset("paper-sim"), [f"e={e}"])
    _, m, _ = load(p, tmp_path)
    timeconst, zeta = m.pair_solref[0]
    assert np.all(m.pair_solref == m.pair_solref[0])
    assert spring_damper_rebound(timeconst, zeta) == pytest.approx(e, rel=1e-6)
    assert mjcf.contact_restitution(zeta) == pytest.approx(e, rel=1e-9)
    # never a stiffer spring than solref's own (that would need a smaller step)
    tc0, zeta0 = mjcf.MjcfSettings().solref
    assert timeconst * zeta >= tc0 * zeta0 * (1 - 1e-12)


def test_inelastic_export_keeps_solref_and_rebounds_by_its_ratio(tmp_path):
    p = params.preset("paper-sim")
    _, m, _ = load(p, tmp_path)
    s = mjcf.MjcfSettings()
    assert tuple(m.pair_solref[0]) == s.solref
    assert spring_damper_rebound(*s.solref) == pytest.approx(mjcf.contact_restitution(s.solref[1]),
                                                             rel=1e-6)
    # the rebound falls monotonically with the ratio, through exp(-2) at critical damping
    zetas = np.geomspace(1e-3, 1e2, 400)
    rebounds = [mjcf.contact_restitution(z) for z in zetas]
    assert np.all(np.diff(rebounds) < 0)
    assert mjcf.contact_restitution(1.0) == pytest.approx(math.exp(-2.0), rel=1e-15)
    assert mjcf.contact_restitution(1.0 + 1e-7) == pytest.approx(math.exp(-2.0), rel=1e-6)


def probe_rebound(mujoco, p, timestep):
    m = mujoco.MjModel.from_xml_string(mjcf.contact_probe(p, mjcf.MjcfSettings(timestep=timestep)))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    speed = float(d.qvel[0])
    touched = False
    for _ in range(int(0.02 / timestep)):
        mujoco.mj_step(m, d)
        touched = touched or d.ncon > 0
        if touched and d.ncon == 0:
            return -float(d.qvel[0]) / speed
    raise AssertionError("the probe did not leave the wall")


@pytest.mark.parametrize("e", [0.0, 0.1, 0.3])
def test_mujoco_rebounds_by_e_at_small_steps(e):
    mujoco = pytest.importorskip("mujoco")
    p = params.with_overrides(params.preset("paper-sim"), [f"e={e}"])
    expected = e if e > 0 else mjcf.contact_restitution(mjcf.MjcfSettings().solref[1])
    # first order in the step: 2-4 % low at 1e-6 s, half that at 5e-7 s
    coarse, fine = probe_rebound(mujoco, p, 1e-6), probe_rebound(mujoco, p, 5e-7)
    assert fine == pytest.approx(expected, rel=0.03)
    assert abs(fine - expected) < abs(coarse - expected)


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


# --- an environment: polyline walls and pegs ---------------------------------------------

from dynaclimb.environment.spec import Environment  # noqa: E402

COURSE = Environment(
    # a widening slope, a ledge with a step in (its tip a right angle), a slope to the top
    left_wall=((-0.045, 0.0), (-0.04, 0.05), (-0.04, 0.08), (-0.03, 0.08), (-0.025, 0.2)),
    # a bulge out and back in
    right_wall=((0.045, 0.0), (0.05, 0.1), (0.03, 0.2)),
    pegs=((0.0, 0.3, 0.006), (0.02, 0.12, 0.004)), name="course")
# teeth pointing into the channel, sharper than a right angle (63 degrees)
TEETH = Environment(
    left_wall=((-0.04, 0.0), (-0.03, 0.02), (-0.04, 0.02), (-0.03, 0.04), (-0.04, 0.04),
               (-0.04, 0.1)),
    right_wall=((0.04, 0.0), (0.04, 0.1)), name="teeth")


def with_env(env, name="paper-sim"):
    return dataclasses.replace(params.preset(name), environment=env)


def segments(env):
    for side, wall in (("left", env.left_wall), ("right", env.right_wall)):
        for i, (a, b) in enumerate(zip(wall, wall[1:])):
            yield f"wall_{side}_{i}", side, i, len(wall) - 1, np.array(a), np.array(b)


def test_environment_xml_has_a_box_per_segment_a_cylinder_per_peg_and_their_pairs():
    root = tree(with_env(COURSE))
    rc = mjcf.MjcfSettings().corner_radius
    geoms = {g.get("name"): g for g in root.iter("geom")}
    assert "wall_left" not in geoms and "wall_right" not in geoms  # no planes
    walls = [name for name, *_ in segments(COURSE)]
    assert [n for n in geoms if n.startswith("wall_")] == walls
    assert all(geoms[n].get("type") == "box" for n in walls)
    pegs = [n for n in geoms if n.startswith("peg_")]
    assert pegs == ["peg_0", "peg_1"]
    for name, (x, y, r) in zip(pegs, COURSE.pegs):
        g = geoms[name]
        assert g.get("type") == "cylinder" and nums(g.get("zaxis")) == [0, 1, 0]
        assert nums(g.get("pos")) == [x, 0, y] and nums(g.get("size"))[0] == pytest.approx(r - rc,
                                                                                           abs=1e-18)
    for g in root.iter("geom"):  # only explicit pairs collide
        assert g.get("contype") == "0" and g.get("conaffinity") == "0"
    pairs = {(q.get("geom1"), q.get("geom2")) for q in root.iter("pair")}
    corners = [mjcf.corner_geom_name(c) for c in model.CORNERS]
    edges = [f"edge_{e}" for e in ("bottom", "right", "top", "left")]
    assert pairs == ({(c, g) for c in corners for g in walls + pegs}
                     | {(e, p) for e in edges for p in pegs})
    assert len(list(root.iter("pair"))) == len(pairs)
    assert find(root, "text", "dynaclimb_environment").get("data") == "course"


def test_without_an_environment_the_export_has_only_the_planes():
    root = tree(params.preset("paper-sim"))
    names = {g.get("name") for g in root.iter("geom")}
    assert {"wall_left", "wall_right"} <= names
    assert not any(n.startswith(("wall_left_", "wall_right_", "peg_", "edge_")) for n in names)
    assert not [t for t in root.iter("text") if t.get("name") == "dynaclimb_environment"]


def face(m, d, name, side):
    """A wall box's face to the free space: centre, unit normal into the free space, unit
    direction along the segment and half-length (MuJoCo coordinates)."""
    g = m.geom(name).id
    R = d.geom_xmat[g].reshape(3, 3)
    along, normal = R[:, 0], R[:, 2]
    u = np.array([along[0], along[2]])
    free = np.array([u[1], -u[0]]) if side == "left" else np.array([-u[1], u[0]])
    free3 = np.array([free[0], 0.0, free[1]])
    sign = 1.0 if free3 @ normal > 0 else -1.0
    half = m.geom_size[g]
    return d.geom_xpos[g] + sign * half[2] * normal, sign * normal, along, half[0]


@pytest.mark.parametrize("env", [COURSE, TEETH], ids=["course", "teeth"])
def test_environment_loads_and_each_face_lies_on_its_segment(env, tmp_path):
    """Every point of every segment, moved corner_radius into the solid (the planes' offset:
    a corner's sphere touches when the corner reaches the segment), is on its box's face to
    1e-9 m; the infinite ends run on beyond their vertices; neighbouring faces meet."""
    mujoco, m, d = load(with_env(env), tmp_path)
    rc = mjcf.MjcfSettings().corner_radius
    n_walls = sum(1 for _ in segments(env))
    assert sum(1 for i in range(m.ngeom) if m.geom(i).name.startswith("wall_")) == n_walls
    assert sum(1 for i in range(m.ngeom) if m.geom(i).name.startswith("peg_")) == len(env.pegs)
    ends = {}
    for name, side, i, n, a, b in segments(env):
        centre, normal, along, half = face(m, d, name, side)
        u = (b - a) / np.linalg.norm(b - a)
        assert np.array([along[0], along[2]]) == pytest.approx(u, abs=1e-15)
        points = [a + t * (b - a) for t in (0.0, 0.25, 0.5, 0.75, 1.0)]
        if i == 0:
            points.append(a - 1.0 * u)  # the first segment extends without end, downward
        if i == n - 1:
            points.append(b + 1.0 * u)  # and the last one upward
        for k, pt in enumerate(points):
            q = np.array([pt[0], 0.0, pt[1]]) - rc * normal
            assert abs((q - centre) @ normal) < 1e-9, (name, pt)
            # inside the face, but at a vertex where the faces meet short of it (a convex
            # one: the tip of a ledge or a tooth)
            reach = abs((q - centre) @ along) - half
            assert reach < (1e-12 if 0 < k < 4 or k > 4 else rc * 3.1), (name, pt, reach)
        ends[name] = (centre - half * along, centre + half * along)
    for name, side, i, n, _a, _b in segments(env):  # no gap and no step between faces
        if i + 1 < n:
            assert ends[name][1] == pytest.approx(ends[f"wall_{side}_{i + 1}"][0], abs=1e-12)


def free_space(env, pt):
    """True where ``pt`` is strictly between the walls (at a ledge height: both of its ends)."""
    def xs(wall, y):
        out = [x for x, yy in wall if yy == y]
        for (xa, ya), (xb, yb) in zip(wall, wall[1:]):
            if ya < y < yb or (y < ya and (xa, ya) == wall[0]) or (y > yb and (xb, yb) == wall[-1]):
                out.append(xa + (xb - xa) * (y - ya) / (yb - ya))
        return out
    x, y = pt
    return max(xs(env.left_wall, y)) < x < min(xs(env.right_wall, y))


@pytest.mark.parametrize("env", [COURSE, TEETH], ids=["course", "teeth"])
def test_no_wall_box_stands_in_the_free_space(env):
    """The boxes' corners are all in the solid, even at the teeth's tips (their boxes thinned)."""
    s = mjcf.MjcfSettings()
    for side, wall in (("left", env.left_wall), ("right", env.right_wall)):
        for box in mjcf.wall_boxes(wall, side, s):
            u, n, c = np.array(box.direction), np.array(box.solid_normal), np.array(box.centre)
            for su in (-1, 1):
                for sn in (-1, 1):
                    corner = c + su * box.half_length * u + sn * box.half_thickness * n
                    assert not free_space(env, corner), (box.name, corner)
            assert box.half_thickness <= 0.5 * s.wall_thickness
    thin = [b for b in mjcf.wall_boxes(TEETH.left_wall, "left", s)
            if b.half_thickness < 0.5 * s.wall_thickness]
    assert [b.name for b in thin] == [f"wall_left_{i}" for i in range(4)]  # the teeth's sides


def place(r, corner_point, theta, offset):
    """qpos with the body at angle theta and the body point H + a e + b n at corner_point."""
    a, b = offset
    s, c = math.sin(theta), math.cos(theta)
    return np.array([corner_point[0] - a * s - b * c, corner_point[1] - a * c + b * s, theta, 0.0])


def contact_dist(mujoco, m, d, qpos, geom1, geom2):
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    g1, g2 = m.geom(geom1).id, m.geom(geom2).id
    found = [c.dist for c in d.contact[:d.ncon] if {int(c.geom1), int(c.geom2)} == {g1, g2}]
    return found


def test_contact_starts_where_dynaclimbs_rigid_contact_would(tmp_path):
    """A corner 1 um past a wall segment or into a peg, and a body edge 1 um into a peg,
    touch in MuJoCo with that penetration; 1 um short of them, they do not touch."""
    p = with_env(COURSE)
    mujoco, m, d = load(p, tmp_path)
    r = p.robot
    offsets = dict(zip(model.CORNERS, model.corner_offsets(r)))
    delta = 1e-6
    # the bottom-left corner on the sloped first left segment, tilted
    a, b = np.array(COURSE.left_wall[0]), np.array(COURSE.left_wall[1])
    u = (b - a) / np.linalg.norm(b - a)
    into_solid = np.array([-u[1], u[0]])  # left of the way up
    on_wall = a + 0.4 * (b - a)
    for sign, expect in ((1, [-delta]), (-1, [])):
        q = place(r, on_wall + sign * delta * into_solid, 0.3, offsets["bottom-left"])
        got = contact_dist(mujoco, m, d, q, mjcf.corner_geom_name("bottom-left"), "wall_left_0")
        assert got == pytest.approx(expect, abs=1e-9)
    # the top-right corner against peg 1 from below and the left
    x, y, radius = COURSE.pegs[1]
    direction = np.array([-0.6, -0.8])
    for sign, expect in ((-1, [-delta]), (1, [])):
        q = place(r, np.array([x, y]) + (radius + sign * delta) * direction, -0.2,
                  offsets["top-right"])
        got = contact_dist(mujoco, m, d, q, mjcf.corner_geom_name("top-right"), "peg_1")
        assert got == pytest.approx(expect, abs=1e-9)
    # the middle of the right edge (b = W/2, a = L/2) against peg 1, the body upright
    for sign, expect in ((-1, [-delta]), (1, [])):
        q = place(r, np.array([x - radius - sign * delta, y]), 0.0,
                  (r.L / 2 - r.hinge_height, r.W / 2))
        assert contact_dist(mujoco, m, d, q, "edge_right", "peg_1") == pytest.approx(expect,
                                                                                    abs=1e-9)


def run_mujoco(p, t_end):
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(p))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    out = []
    step_to(mujoco, m, d, p, t_end, lambda data: out.append(data.qpos.copy()))
    return np.array(out), m


def test_parallel_environment_runs_as_the_planes():
    p = params.preset("paper-sim")
    planes, _ = run_mujoco(p, 0.2)
    boxes, _ = run_mujoco(with_env(Environment.parallel(p.channel.d)), 0.2)
    assert boxes == pytest.approx(planes, abs=1e-9)


def tipped_gravity(g, alpha):
    return params.Gravity(g=g.g, incline=g.incline, direction=alpha)


def test_gravity_direction_is_exported_and_a_rotated_world_moves_rotated():
    """DESIGN 4's invariance, in MuJoCo: the channel tilted by alpha (top toward +x) under
    vertical gravity, started rotated, moves as the vertical channel with gravity.direction
    = alpha, rotated."""
    alpha = 0.15
    p = params.preset("paper-sim")
    vertical = dataclasses.replace(p, gravity=tipped_gravity(p.gravity, alpha))
    a_q, m = run_mujoco(vertical, 0.3)
    g = p.gravity.g_eff
    assert m.opt.gravity == pytest.approx([g * math.sin(alpha), 0.0, -g * math.cos(alpha)],
                                          rel=1e-15)
    root = tree(vertical)
    assert float(find(root, "numeric", "dynaclimb_gravity_direction").get("data")) == alpha
    h, t = 0.5 * p.channel.d / math.cos(alpha), math.tan(alpha)
    tilted = Environment(left_wall=((-h, 0.0), (-h + t, 1.0)), right_wall=((h, 0.0), (h + t, 1.0)))
    rot = np.array([[math.cos(alpha), math.sin(alpha)], [-math.sin(alpha), math.cos(alpha)]])
    st = p.start
    (x, y), (vx, vy) = rot @ [st.x, st.y], rot @ [st.x_dot, st.y_dot]
    start = dataclasses.replace(st, x=x, y=y, theta=st.theta + alpha, x_dot=vx, y_dot=vy)
    b_q, _ = run_mujoco(dataclasses.replace(p, environment=tilted, start=start), 0.3)
    expected = np.column_stack([a_q[:, :2] @ rot.T, a_q[:, 2] + alpha, a_q[:, 3]])
    assert b_q == pytest.approx(expected, abs=1e-9)
    assert np.ptp(a_q[:, 2]) > 0.1  # it did hit the walls and turn


def test_a_peg_no_larger_than_the_corners_is_a_one_line_error():
    env = dataclasses.replace(COURSE, pegs=((0.0, 0.3, 5e-5),))
    with pytest.raises(params.ParameterError, match=r"^environment\.pegs\[0\] has radius .*corner_radius"):
        mjcf.to_mjcf(with_env(env))


def test_pendulum_collides_adds_the_rod_and_bob():
    env = dataclasses.replace(COURSE, pendulum_collides=True, bob_radius=0.004)
    root = tree(with_env(env))
    rc = mjcf.MjcfSettings().corner_radius
    bob = find(root, "geom", "bob_collision")
    assert float(bob.get("size")) == pytest.approx(0.004 + rc, abs=1e-18)
    assert find(root, "geom", "rod_collision").get("type") == "capsule"
    pairs = {(q.get("geom1"), q.get("geom2")) for q in root.iter("pair")}
    assert ("bob_collision", "peg_0") in pairs and ("rod_collision", "wall_right_1") in pairs
