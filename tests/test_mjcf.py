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


@pytest.mark.parametrize("args", [["--set", "W=0.5"], ["--set", "nope=1"], ["--timestep", "0"],
                                  ["--set", "kind=servo", "--set", "R=1e-300", "--set", "k_t=1e10",
                                   "--set", "N=1e10"], ["--rotor-tendon"]])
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


# --- the servo drive: the model's motor and servo as one MuJoCo actuator -------------------

from pathlib import Path  # noqa: E402

from hypothesis import example, given, settings as hypothesis_settings, strategies as st  # noqa: E402

from dynaclimb.model import actuator, servo_dynamics  # noqa: E402

DATA = Path(__file__).parent / "data"


def servo_params(*overrides, name="paper-sim"):
    return params.with_overrides(params.preset(name), ["kind=servo", *overrides])


@pytest.mark.parametrize("name", PRESETS)
def test_prescribed_export_is_unchanged_byte_for_byte(name):
    """What the exporter wrote before the servo drive came (tests/data), and a motor and a
    servo set under a prescribed drive, which drive nothing, change nothing."""
    golden = (DATA / f"mjcf-{name}-prescribed.xml").read_bytes()
    assert mjcf.to_mjcf(params.preset(name)).encode() == golden
    unused = params.with_overrides(params.preset(name), ["N=20", "J_m=3e-6", "b=0.1", "kp=3"])
    assert mjcf.to_mjcf(unused).encode() == golden


LIMITS = [  # overrides of paper-sim's default motor (R = 1 ohm, v_max = 12 V), current limit (A)
    (["i_max=5"], 5.0),  # the driver's limit, below the stall current 12 V / 1 ohm
    ([], 12.0),  # the stall current at full supply, v_max / R
    (["R=4", "i_max=10"], 3.0),  # 12 V / 4 ohm
    (["v_max=inf", "i_max=2.5"], 2.5),
    (["v_max=inf"], math.inf),  # no limit at all
]


@pytest.mark.parametrize("overrides, i_limit", LIMITS)
def test_servo_export_loads_with_the_motors_inertia_friction_and_limit(overrides, i_limit,
                                                                       tmp_path):
    p = servo_params("b=0.002", "tau_c=0.01", "eta=0.7", *overrides)
    mujoco, m, d = load(p, tmp_path)
    mo = p.motor
    assert m.nu == 1 and m.actuator(0).name == mjcf.MOTOR_ACTUATOR
    assert m.jnt_dofadr[m.joint("phi").id] == 3 and m.actuator_trnid[0][0] == m.joint("phi").id
    assert list(m.dof_armature) == [0.0, 0.0, 0.0, mo.N * mo.N * mo.J_m]
    assert list(m.dof_damping) == [0.0, 0.0, 0.0, mo.b]
    assert list(m.dof_frictionloss) == [0.0, 0.0, 0.0, mo.tau_c]
    limit = mo.eta * mo.N * mo.k_t * i_limit
    if math.isinf(limit):
        assert not m.actuator_forcelimited[0]
    else:
        assert m.actuator_forcelimited[0]
        assert list(m.actuator_forcerange[0]) == pytest.approx([-limit, limit], rel=1e-15)
    a = mjcf.motor_actuator(p)
    c = mo.eta * mo.N * mo.k_t / mo.R
    assert a["gainprm"] == (c,) and a["biasprm"] == (0.0, -c * p.servo.kp,
                                                     -c * (p.servo.kd + mo.k_t * mo.N))
    assert m.actuator_gear[0][0] == a["gear"] == 1.0
    assert m.actuator_gainprm[0][0] == c and list(m.actuator_biasprm[0][:3]) == list(a["biasprm"])
    assert m.nkey == 1 and float(m.key_ctrl[0][0]) == mjcf.servo_ctrl(p.servo, *p.drive.phi(0.0)[:2])
    # what a driver needs is in the file: the motor's and the servo's fields
    numeric = {m.numeric(i).name: float(m.numeric_data[m.numeric_adr[i]]) for i in range(m.nnumeric)}
    assert numeric["dynaclimb_armature"] == mo.N * mo.N * mo.J_m
    assert "dynaclimb_kp" not in numeric and "dynaclimb_kv" not in numeric
    for section, prefix in ((mo, "motor"), (p.servo, "servo")):
        for f in dataclasses.fields(section):
            assert numeric[f"dynaclimb_{prefix}_{f.name}"] == getattr(section, f.name), f.name
    assert find(ET.parse(tmp_path / "robot.xml").getroot(), "text", "dynaclimb_drive").get(
        "data") == "servo"


def no_limit_servo(motor, servo, **drive):
    p = params.preset("paper-sim")
    return dataclasses.replace(p, drive=dataclasses.replace(p.drive, kind="servo", **drive),
                               motor=motor, servo=servo)


def force_at(mujoco, p, phi, phi_dot, ctrl, settings=None):
    """MuJoCo's actuator force and phi's passive force (the joint damping) at one state."""
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(p, settings))
    d = mujoco.MjData(m)
    d.qpos[3], d.qvel[3], d.ctrl[0] = phi, phi_dot, ctrl
    mujoco.mj_forward(m, d)
    return float(d.actuator_force[0]), float(d.qfrc_passive[3])


ideal_motors = st.builds(params.Motor, R=st.floats(0.1, 20.0), k_t=st.floats(1e-3, 0.1),
                         J_m=st.floats(1e-8, 1e-5), N=st.floats(2.0, 500.0), eta=st.just(1.0),
                         b=st.floats(0.0, 0.01), tau_c=st.just(0.0), v_max=st.just(math.inf),
                         i_max=st.just(math.inf))
servos = st.builds(params.Servo, kp=st.floats(0.0, 1000.0), kd=st.floats(0.0, 10.0),
                   ki=st.floats(0.0, 100.0), feed_forward=st.sampled_from([0.0, 1.0]))
angles = st.floats(-3.0, 3.0)
angle_rates = st.floats(-100.0, 100.0)


@hypothesis_settings(max_examples=200, deadline=None)
@given(ideal_motors, servos, angles, angle_rates, angles, angle_rates, st.floats(-1.0, 1.0),
       st.floats(-20.0, 20.0))
def test_servo_actuator_force_is_the_models_hinge_torque(motor, servo, phi, phi_dot, phi_ref,
                                                         phi_ref_dot, e_int, v_ff):
    """eta = 1, no limits, L_m = 0: MuJoCo's actuator force plus phi's damping is
    dynaclimb.model.actuator's hinge torque under its servo's voltage, to 1e-9 of the terms'
    size (a sum of terms of both signs can cancel to far below them)."""
    mujoco = pytest.importorskip("mujoco")
    p = no_limit_servo(motor, servo)
    # ctrl is the servo's voltage with no feedback (phi = phi_dot = 0), by the model's own law
    ctrl = actuator.servo_voltage(servo, motor, phi_ref, phi_ref_dot, e_int, v_ff)
    assert mjcf.servo_ctrl(servo, phi_ref, phi_ref_dot, e_int, v_ff) == ctrl
    force, damping = force_at(mujoco, p, phi, phi_dot, ctrl)
    v = actuator.servo_voltage(servo, motor, phi_ref - phi, phi_ref_dot - phi_dot, e_int, v_ff)
    tau, _ = actuator.hinge_torque(motor, v, phi_dot)
    assert damping == -motor.b * phi_dot
    g = motor.N * motor.k_t / motor.R
    scale = g * (abs(ctrl) + servo.kp * abs(phi) + (servo.kd + motor.k_t * motor.N) * abs(phi_dot))
    assert abs(force + damping - tau) <= 1e-9 * (scale + motor.b * abs(phi_dot)) + 1e-300


@hypothesis_settings(max_examples=100, deadline=None)
@given(st.floats(0.3, 0.99), servos, angles, angle_rates, angles, angle_rates)
@example(0.5, params.Servo(kp=0.0, kd=5e-324, ki=0.0, feed_forward=0.0), 0.0, 0.0, 0.0, 2.0)
def test_eta_is_a_gain_exact_while_the_motor_drives(eta, servo, phi, phi_dot, phi_ref,
                                                    phi_ref_dot):
    """eta < 1: MuJoCo's force is the model's while the motor drives the hinge; back-driven,
    MuJoCo's eta N k_t i is the model's N k_t i / eta times eta^2."""
    mujoco = pytest.importorskip("mujoco")
    motor = params.Motor(eta=eta, v_max=math.inf)
    p = no_limit_servo(motor, servo)
    ctrl = mjcf.servo_ctrl(servo, phi_ref, phi_ref_dot)
    force, _ = force_at(mujoco, p, phi, phi_dot, ctrl)
    v = actuator.servo_voltage(servo, motor, phi_ref - phi, phi_ref_dot - phi_dot, 0.0)
    tau, i = actuator.hinge_torque(motor, v, phi_dot)
    drives = phi_dot == 0 or i == 0 or (i > 0) == (phi_dot > 0)
    expected = tau if drives else eta * eta * tau
    g = motor.N * motor.k_t / motor.R
    scale = g * (abs(ctrl) + servo.kp * abs(phi) + (servo.kd + motor.k_t * motor.N) * abs(phi_dot))
    # 1e-300: a subnormal gain (kd = 5e-324) gives a subnormal force whose round-off the
    # relative bound, itself underflowing, cannot hold
    assert abs(force - expected) <= 1e-9 * scale + 1e-300


@pytest.mark.parametrize("overrides", [[], ["i_max=5"], ["eta=0.6", "R=2", "v_max=24"]])
def test_servo_force_saturates_at_the_forcerange(overrides, tmp_path):
    """At rest the model's limits are a torque limit, the forcerange; moving, the supply's
    limit falls along the torque-speed line eta N k_t (v_max - k_t N phi_dot) / R, which
    MuJoCo's clip of the force cannot follow."""
    p = servo_params(*overrides)
    mujoco, m, d = load(p, tmp_path)
    mo, sv = p.motor, p.servo
    f = eta_n_kt = mo.eta * mo.N * mo.k_t
    f *= min(mo.i_max, mo.v_max / mo.R)
    assert m.actuator_forcerange[0][1] == pytest.approx(f, rel=1e-15)

    def force(phi, phi_dot, phi_ref):
        d.qpos[3], d.qvel[3], d.ctrl[0] = phi, phi_dot, mjcf.servo_ctrl(sv, phi_ref, 0.0)
        mujoco.mj_forward(m, d)
        v = actuator.servo_voltage(sv, mo, phi_ref - phi, -phi_dot, 0.0)
        return float(d.actuator_force[0]), actuator.hinge_torque(mo, v, phi_dot)[0]

    for phi, phi_ref in ((0.0, 2.0), (0.3, -1.0), (-1.0, 2.5), (0.0, -0.5)):
        got, model_tau = force(phi, 0.0, phi_ref)
        assert got == pytest.approx(math.copysign(f, phi_ref - phi), rel=1e-14)
        assert model_tau == pytest.approx(got, rel=1e-14)
    small = 0.2 * f / (eta_n_kt / mo.R * sv.kp)  # an error whose torque is 0.2 f
    got, model_tau = force(small, 0.0, 0.0)
    assert got == pytest.approx(-0.2 * f, rel=1e-12) and model_tau == pytest.approx(got, rel=1e-12)
    phi_dot = 5.0
    got, model_tau = force(0.0, phi_dot, 3.0)
    assert got == pytest.approx(f, rel=1e-14)
    line = eta_n_kt * min(mo.i_max, (mo.v_max - mo.k_t * mo.N * phi_dot) / mo.R)
    assert model_tau == pytest.approx(line, rel=1e-12)
    # the driver's current limit holds the model's torque at f while the supply allows it
    assert (model_tau == pytest.approx(f, rel=1e-12)) == (mo.i_max < (mo.v_max - 5.0) / mo.R)


def servo_robot(p):
    """The robot as exported: a massless body's placeholder mass sits at the hinge."""
    r = p.robot
    return dataclasses.replace(r, m_b=r.m_b + (mjcf.PLACEHOLDER_MASS if r.m_body == 0 else 0.0))


@pytest.mark.parametrize("tendon", [False, True], ids=["armature", "rotor_tendon"])
@pytest.mark.parametrize("name, overrides", [("paper-sim", []), ("paper-experiment", ["N=30"]),
                                             ("paper-sim", ["m_body=0.02", "body_com=0.0325",
                                                            "I_body=9.70833e-6"])])
def test_servo_mass_matrix_is_the_models_but_the_rotor_coupling(name, overrides, tendon, tmp_path):
    """MuJoCo's M(q) is servo_dynamics's but for the rotor's J_m on theta and its coupling
    N J_m (1/N of the armature N^2 J_m); with rotor_tendon it is servo_dynamics's whole."""
    p = servo_params(*overrides, name=name)
    mujoco, m, d = load(p, tmp_path, rotor_tendon=tendon)
    mo = p.motor
    left_out = np.zeros((4, 4))
    if not tendon:
        left_out[2, 2], left_out[2, 3], left_out[3, 2] = mo.J_m, mo.N * mo.J_m, mo.N * mo.J_m
        assert left_out[2, 3] / m.dof_armature[3] == pytest.approx(1.0 / mo.N, rel=1e-15)
    else:
        assert m.dof_armature[3] == 0.0 and m.tendon_armature[0] == mo.J_m
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform([-0.01, -0.05, -0.6, -1.0], [0.01, 0.05, 0.6, 1.0])
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        M = np.zeros((4, 4))
        mujoco.mj_fullM(m, d, M)
        expected = servo_dynamics.servo_mass_matrix(q, servo_robot(p), mo) - left_out
        assert M == pytest.approx(expected, abs=5 * mjcf.POINT_INERTIA)


def servo_flight(p, t_end, coupled):
    """q(t_end) of dynaclimb's servo flight (scipy, DOP853) under the model's motor and servo:
    the rotor's whole inertia (``coupled``), or its armature N^2 J_m on phi alone."""
    robot, mo, sv, dr = servo_robot(p), p.motor, p.servo, p.drive
    g = p.gravity.g_eff

    def rhs(t, y):
        q, qd = y[:4], y[4:]
        ref, ref_dot, _ = dr.phi(t)
        v = actuator.servo_voltage(sv, mo, ref - q[3], ref_dot - qd[3], 0.0)
        tau, _ = actuator.hinge_torque(mo, v, qd[3])
        if coupled:
            return np.concatenate([qd, servo_dynamics.flight_acceleration(q, qd, robot, mo, tau, g)])
        M = model.mass_matrix(q, robot)
        M[3, 3] += mo.reflected_inertia
        f = -model.bias_forces(q, qd, robot, g)
        f[3] += tau
        return np.concatenate([qd, np.linalg.solve(M, f)])

    t0, q0, qd0 = initial_state(p)
    sol = solve_ivp(rhs, (t0, t_end), np.concatenate([q0, qd0]), method="DOP853", rtol=1e-11,
                    atol=1e-13)
    assert sol.status == 0
    return sol.y[:4, -1]


def mujoco_servo_flight(p, tmp_path, t_end, **settings):
    mujoco, m, d = load(p, tmp_path, timestep=1e-5, **settings)
    while d.time < t_end - 1e-12:
        d.ctrl[0] = mjcf.servo_ctrl(p.servo, *p.drive.phi(d.time)[:2])
        mujoco.mj_step(m, d)
    return d.qpos.copy()


def test_servo_flight_follows_the_models_equations_and_the_rotor_coupling_matters(tmp_path):
    """Walls out of reach, eta = 1 and no limits, 0.05 s of flight at a 1e-5 s step: the
    armature export follows the model without the rotor's coupling, the rotor_tendon export
    the model itself, both to first order in the step.  The coupling carries the rotor's own
    angular momentum J_m N phi_dot, which turns the whole robot in flight: without it theta
    ends 0.076 rad away (theta itself is 0.063 rad then)."""
    p = servo_params("d=2", "fall_distance=10", "eta=1", "v_max=inf", "feed_forward=0")
    t_end = 0.05
    full, armature_only = servo_flight(p, t_end, True), servo_flight(p, t_end, False)
    by_armature = mujoco_servo_flight(p, tmp_path, t_end)
    by_tendon = mujoco_servo_flight(p, tmp_path, t_end, rotor_tendon=True)
    assert by_armature == pytest.approx(armature_only, abs=2e-4)  # measured 9e-5 rad
    assert by_tendon == pytest.approx(full, abs=2e-4)
    assert abs(by_armature[2] - full[2]) == pytest.approx(0.0756, abs=5e-4)
    assert full[2] == pytest.approx(0.0632, abs=5e-4)
    # the body's spin that the rotor's momentum gives: N J_m phi_dot over the robot's
    # inertia about its CoM (the massless body's: m_b m_p / (m_b + m_p) l_p^2), 4.4 %
    r, mo = p.robot, p.motor
    inertia = r.m_b * r.m_p / (r.m_b + r.m_p) * r.l_p**2
    assert mo.N * mo.J_m / inertia == pytest.approx(0.0438, abs=1e-4)


def test_servo_export_bad_input_is_one_line():
    with pytest.raises(params.ParameterError, match=r"^mjcf\.motor_actuator: drive\.kind = "
                       r"'prescribed' has no motor to export; allowed: drive\.kind = 'servo'"):
        mjcf.motor_actuator(params.preset("paper-sim"))
    with pytest.raises(params.ParameterError, match=r"^mjcf\.motor_joint: params = dict"):
        mjcf.motor_joint({})
    huge = servo_params("R=1e-300", "k_t=1e10", "N=1e10")
    with pytest.raises(params.ParameterError, match=r"^motor and servo give an actuator gain .* "
                       r"not all finite") as err:
        mjcf.to_mjcf(huge)
    assert "\n" not in str(err.value)
    with pytest.raises(params.ParameterError, match=r"^mjcf\.rotor_tendon = 1 is out of range"):
        mjcf.MjcfSettings(rotor_tendon=1)
    with pytest.raises(params.ParameterError, match=r"^mjcf\.rotor_tendon = True is out of range "
                       r"for drive\.kind = 'prescribed'"):
        mjcf.to_mjcf(params.preset("paper-sim"), mjcf.MjcfSettings(rotor_tendon=True))


def test_cli_export_writes_the_servo_drive(tmp_path):
    out = tmp_path / "servo.xml"
    proc = cli("export", "mjcf", "--preset", "paper-sim", "--set", "kind=servo", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    root = ET.parse(out).getroot()
    a = mjcf.motor_actuator(servo_params())
    motor = find(root, "general", mjcf.MOTOR_ACTUATOR)
    assert nums(motor.get("gainprm")) == list(a["gainprm"])
    assert nums(motor.get("biasprm")) == list(a["biasprm"])
    assert nums(motor.get("forcerange")) == list(a["forcerange"])
    mo = servo_params().motor
    assert float(find(root, "joint", "phi").get("armature")) == mo.N * mo.N * mo.J_m
    assert not [e for e in root.iter("position")] and not [e for e in root.iter("velocity")]
    tendon = tmp_path / "tendon.xml"
    proc = cli("export", "mjcf", "--set", "kind=servo", "--rotor-tendon", "--out", str(tendon))
    assert proc.returncode == 0, proc.stderr
    fixed = find(ET.parse(tendon).getroot(), "fixed", mjcf.ROTOR_TENDON)
    assert float(fixed.get("armature")) == mo.J_m
    assert [(j.get("joint"), float(j.get("coef"))) for j in fixed] == [("theta", 1.0), ("phi", mo.N)]
    helptext = " ".join(cli("export", "--help").stdout.split())
    for words in ("kind=servo", "N^2 J_m", "damping b", "frictionloss tau_c", "phi_motor"):
        assert words in helptext, words
