"""The ``[environment]`` section and gravity's direction in the parameters.

Laws: every bad environment is one line naming its field; an environment's TOML reads back
to the same environment; a design without an environment (and with gravity along -y)
writes the very bytes it wrote before environments existed; a generator table expands to
its generator's walls and is written as those walls; an environment or a turned gravity
makes a design that is no preset, and says so in its name.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dynaclimb import params as P
from dynaclimb.environment import Environment, generators as G
from dynaclimb.environment.courses import KINDS, TIERS, course
from dynaclimb.environment.spec import _x_at, _xs_at
from dynaclimb.params import ClimberParams, ParameterError

SIM = P.preset("paper-sim")


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and "allowed" in text, text
    return text


# -- validation: one line, naming the field -----------------------------------------------------

BAD = [
    ({"left_wall": 3}, "environment.left_wall"),
    ({"left_wall": [[0, 0]]}, "environment.left_wall"),
    ({"left_wall": [[-0.04, 0], [-0.04, "a"]]}, "environment.left_wall[1][1]"),
    ({"left_wall": [[-0.04, 0], [-0.04, math.nan]]}, "environment.left_wall[1][1]"),
    ({"left_wall": [[-0.04, 0], [-0.04, True]]}, "environment.left_wall[1][1]"),
    ({"left_wall": [[-0.04, 0], [-0.04, 1], [-0.04, 0.5]]}, "environment.left_wall[2]"),
    ({"left_wall": [[-0.04, 0], [-0.04, 1], [-0.04, 1]]}, "environment.left_wall[2]"),
    ({"left_wall": [[-0.04, 0], [-0.03, 0], [-0.03, 1]]}, "environment.left_wall"),
    ({"right_wall": [[0.04, 0], [0.04, 1], [0.05, 1]]}, "environment.right_wall"),
    ({"left_wall": [[-0.04, 0], [-0.04, 0.5], [-0.03, 0.5], [-0.035, 0.5], [-0.035, 1]]},
     "environment.left_wall[2] = [-0.03, 0.5]: the ledge doubles back"),
    ({"right_wall": [[0.04, 0, 1], [0.04, 1]]}, "environment.right_wall[0]"),
    ({"pegs": [[0, 0.5]]}, "environment.pegs[0]"),
    ({"pegs": [[0, 0.5, 0]]}, "environment.pegs[0]"),
    ({"pegs": [[0, 0.5, -1]]}, "environment.pegs[0]"),
    ({"pendulum_collides": 1}, "environment.pendulum_collides"),
    ({"bob_radius": -0.01}, "environment.bob_radius"),
    ({"bob_radius": "big"}, "environment.bob_radius"),
    ({"name": 7}, "environment.name"),
    ({"right_wall": [[-0.05, 0], [-0.05, 1]]}, "environment: at y = 0 m"),
]


@pytest.mark.parametrize("changes, field", BAD)
def test_a_bad_environment_is_one_line_naming_its_field(changes, field):
    with pytest.raises(ParameterError) as info:
        Environment(**changes)
    assert field in _one_line(info.value)
    with pytest.raises(ParameterError) as info:  # the same through the parameters
        SIM.replace(environment=changes)
    assert field in _one_line(info.value)


def test_an_unknown_environment_key_is_refused_like_any_other(tmp_path):
    with pytest.raises(ParameterError) as info:
        ClimberParams.from_dict({"environment": {"left_wal": [[0, 0], [0, 1]]}})
    assert _one_line(info.value).startswith(
        "unknown key environment.left_wal (did you mean 'left_wall'?); allowed in [environment]: "
        "bob_radius, generator, left_wall, name, pegs, pendulum_collides, right_wall")
    cfg = tmp_path / "c.toml"
    cfg.write_text("[environment]\nfoo = 1\n")
    with pytest.raises(ParameterError) as info:
        P.load_toml(cfg)
    assert _one_line(info.value).startswith(f"config file {str(cfg)!r}: unknown key environment.foo")
    cfg.write_text("environment = 3\n")
    with pytest.raises(ParameterError) as info:
        P.load_toml(cfg)
    assert f"config file {str(cfg)!r}: [environment] = 3 is not a table" in _one_line(info.value)
    cfg.write_text("[environment]\nright_wall = [[0.01, 0], [0.01, 1]]\nleft_wall = [[0.02, 0], [0.02, 1]]\n")
    with pytest.raises(ParameterError, match=r"^config file .*: environment: at y = 0 m the left wall"):
        P.load_toml(cfg)


def test_a_body_wider_than_the_environment_is_refused_in_one_line():
    narrow = G.steps(0.08, 0.1, 0.01, 3)  # 80 mm, then 60, 40, 20 mm wide
    SIM.replace(environment=narrow)  # its widest width, 80 mm, holds the 40 mm body
    with pytest.raises(ParameterError) as info:
        SIM.replace(environment=G.parallel(0.035))
    text = _one_line(info.value)
    assert "robot.W = 0.04 m" in text and "< 0.035 m" in text and "parallel(d=0.035)" in text
    # with an environment, channel.d no longer bounds the body
    wide = SIM.replace(environment=G.parallel(0.2), W=0.1)
    assert wide.robot.W == 0.1 and wide.channel.d == 0.08


def test_a_100000_vertex_wall_validates_and_a_fault_near_its_top_is_found():
    # (how long it takes is benchmarks/bench_environment.py's business, not a test's)
    n = 100_000
    y = np.linspace(0.0, 100.0, n)
    x = -0.04 + 0.005 * np.sin(7 * y)
    wall = [(float(a), float(b)) for a, b in zip(x, y)]
    env = Environment(left_wall=wall)
    assert len(env.left_wall) == n
    bad = list(wall)
    bad[-2] = (0.05, bad[-2][1])  # one vertex beyond the right wall, near the top
    with pytest.raises(ParameterError, match="the left wall .* is not left of the right wall"):
        Environment(left_wall=bad)


@st.composite
def _walls(draw):
    """A wall of 2 to 12 vertices with ledges and runs of equal heights."""
    n = draw(st.integers(2, 12))
    ys = sorted(draw(st.lists(st.sampled_from([0.0, 0.1, 0.25, 0.5, 0.7, 1.0]), min_size=n - 2,
                              max_size=n - 2)))
    ys = [-0.5, *ys, 1.5]
    xs = draw(st.lists(st.floats(-0.05, 0.05), min_size=len(ys), max_size=len(ys), unique=True))
    return tuple(zip(xs, ys))


@given(_walls(), st.lists(st.floats(-1, 2), min_size=1, max_size=20), st.booleans())
@settings(max_examples=200, deadline=None)
def test_the_vectorised_wall_lookup_is_the_scalar_one(wall, heights, leftmost):
    hs = np.unique(np.r_[heights, [y for _, y in wall]])
    fast = _xs_at(np.asarray(wall), hs, leftmost)
    slow = [_x_at(wall, float(h), leftmost) for h in hs]
    assert fast.tolist() == slow


# -- TOML: exact round trips, and the old files unchanged ----------------------------------------

ENVIRONMENTS = [
    G.parallel(0.08), G.taper(0.08, 0.02, length=0.5), G.steps(0.08, 0.07, 0.004, 4, side="left"),
    G.tilted(0.08, -0.1), G.profile([[0, 0.08], [0.3, 0.07], [0.6, 0.09]], centre=0.001),
    G.random_pegs(G.parallel(0.08), 3, 5, 0.003, (0.1, 0.9), min_gap=0.001),
    Environment(pendulum_collides=True, bob_radius=0.01, name='odd "name" \\ with quotes'),
    *(course(k, t, 7) for k in KINDS for t in TIERS),
]


@pytest.mark.parametrize("env", ENVIRONMENTS, ids=lambda e: e.name)
def test_an_environment_reads_back_exactly_from_its_toml(env, tmp_path):
    p = SIM.replace(environment=env)
    path = tmp_path / "p.toml"
    P.save_toml(p, path)
    back = P.load_toml(path)
    assert back == p and back.environment == env and back.name == p.name
    # read over a design with another environment, it is still this one
    other = SIM.replace(environment=G.random_pegs(G.parallel(0.09), 1, 2, 0.002, (0, 1)))
    assert P.load_toml(path, base=other).environment == env
    assert "generator" not in path.read_text()


HEAD_PAPER_SIM = """\
name = "paper-sim"

[robot]
W = 0.04
L = 0.065
l_p = 0.0585
m_b = 0.1
m_p = 0.2
hinge_height = 0.0
m_body = 0.0
body_com = 0.0
I_body = 0.0
I_p = 0.0

[channel]
d = 0.08
height = inf

[gravity]
g = 9.807
incline = 1.5707963267948966

[drive]
A = 0.5
omega = 70.0
phase = 0.0

[contact]
e = 0.0
mu = inf

[start]
x = 0.0
y = 0.0
theta = 0.0
x_dot = 0.0
y_dot = 0.0
t0 = 0.0

[tolerances]
rtol = 1e-10
atol = 1e-12
max_step = 0.125
sample_dt = 0.0002
zeno_velocity = 0.0001
chatter_impacts = 30.0
chatter_window = 0.001
max_events = 100000.0
fall_distance = 0.1
jam_time = 1.0
penetration = 1e-06
"""

HEAD_SHA256 = {  # what the parameters before environments (d88a50a) wrote
    "paper-sim": ("8525b397d91debee1f7aa67987ee2645f963b127bbaa471a19b97d9923f135f8",
                  "4335f3622ecf98c7d09f9106ebdd10cc96ebf2143ee9f216eb2d3e8ac9b4eef4"),
    "paper-experiment": ("e9aabc9b0f4c0b4d6c7fa42ac2ac81d22bf0311867613065310bd4d5615d355f",
                         "f83edde04ea85060fb8432b55c815b1d18d5d516f68bbec25da3acc9d42a9166"),
    "paper-two-point": ("42cb832e507903a997cd3eec1379c5a00bc05ca94dff1d5c13ff0b496725e233",
                        "08cf09076029af49e4cfc8050e75e9e99bdcffc02c32858db6bfa3eac4ac37a4"),
}


@pytest.mark.parametrize("name", sorted(HEAD_SHA256))
def test_a_design_without_environment_writes_the_bytes_it_always_wrote(name, tmp_path):
    plain, modified = HEAD_SHA256[name]
    p = P.preset(name)
    q = P.with_overrides(p, ["mu=0.8", "theta_dot=3", "I_p=1e-5"])
    for params, digest in ((p, plain), (q, modified)):
        path = tmp_path / "p.toml"
        P.save_toml(params, path)
        assert hashlib.sha256(path.read_bytes()).hexdigest() == digest
        assert P.dumps_toml(params) == path.read_text()
    if name == "paper-sim":
        assert P.dumps_toml(p) == HEAD_PAPER_SIM
        assert "environment" not in p.to_dict() and "direction" not in p.to_dict()["gravity"]


# -- the generator table ---------------------------------------------------------------------------

def test_a_generator_table_expands_to_its_generators_walls(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[environment]\ngenerator = {kind = "taper", d0 = 0.08, angle = 0.02, '
                   'length = 0.5}\n')
    p = P.load_toml(cfg, base=SIM)
    assert p.environment == G.taper(0.08, 0.02, length=0.5)
    out = tmp_path / "out.toml"
    P.save_toml(p, out)
    text = out.read_text()
    assert "generator" not in text and "left_wall = [" in text
    assert P.load_toml(out) == p

    # keys beside the generator change what it made
    cfg.write_text('[environment]\nname = "ramp"\npegs = [[0.0, 0.3, 0.002]]\n'
                   'generator = {kind = "steps", d = 0.08, rise = 0.1, step = 0.004, n = 3}\n')
    env = P.load_toml(cfg).environment
    made = G.steps(0.08, 0.1, 0.004, 3)
    assert (env.left_wall, env.right_wall) == (made.left_wall, made.right_wall)
    assert env.name == "ramp" and env.pegs == ((0.0, 0.3, 0.002),)

    # nested: pegs on a mirrored, rotated channel; and a course
    table = {"kind": "random_pegs", "seed": 4, "n": 3, "r": 0.002, "y_range": [0.1, 0.5],
             "env": {"kind": "mirror", "env": {"kind": "rotate", "angle": 0.05,
                                               "env": {"kind": "parallel", "d": 0.08}}}}
    env = SIM.replace(environment={"generator": table}).environment
    assert env == G.random_pegs(G.mirror(G.rotate(G.parallel(0.08), 0.05)), 4, 3, 0.002, (0.1, 0.5))
    env = SIM.replace(environment={"generator": {"kind": "course", "course": "steps",
                                                 "tier": "hard", "seed": 2}}).environment
    assert env == course("steps", "hard", 2)


@pytest.mark.parametrize("table, needle", [
    ({"kind": "tapr"}, "environment.generator.kind 'tapr' is not known (did you mean 'taper'?)"),
    ({"d": 0.08}, "environment.generator.kind missing"),
    ({"kind": "taper", "d0": 0.08}, "environment.generator: kind = 'taper' needs angle"),
    ({"kind": "taper", "d0": 0.08, "angel": 0.1}, "unknown key environment.generator.angel "
                                                  "(did you mean 'angle'?)"),
    ({"kind": "taper", "d0": 0.08, "angle": -1.0}, "environment.generator: taper: angle = -1 rad"),
    ({"kind": "steps", "d": 0.08, "rise": 0.1, "step": 0.004, "n": 2.5},
     "environment.generator: steps: n = 2.5"),
    ({"kind": "mirror", "env": 3}, "environment.generator.env = 3 is not a table"),
    ({"kind": "course", "course": "loop", "tier": "easy", "seed": 1},
     "environment.generator: course: kind = 'loop' is not known"),
    ("taper", "environment.generator = 'taper' is not a table"),
])
def test_a_bad_generator_table_is_one_line(table, needle):
    with pytest.raises(ParameterError) as info:
        SIM.replace(environment={"generator": table})
    assert needle in _one_line(info.value)


def test_walls_not_given_are_the_channels_planes():
    p = ClimberParams.from_dict({"channel": {"d": 0.1}, "environment": {"pegs": [[0, 0.5, 0.01]]}})
    assert p.environment.left_wall == ((-0.05, 0.0), (-0.05, 1.0))
    assert p.environment.pegs == ((0.0, 0.5, 0.01),)
    assert SIM.replace(environment={"name": "plain"}).environment == G.parallel(0.08, name="plain")


# -- gravity's direction ------------------------------------------------------------------------------

def test_gravity_direction_is_a_parameter_like_any_other(tmp_path):
    assert SIM.gravity.direction == 0.0 and SIM.gravity.vector == (0.0, -SIM.gravity.g_eff)
    for item in ("direction=0.1", "gravity.direction=0.1"):
        p = P.with_overrides(SIM, [item])
        assert p.gravity.direction == 0.1
        gx, gy = p.gravity.vector
        assert gx == pytest.approx(9.807 * math.sin(0.1)) and gy == pytest.approx(-9.807 * math.cos(0.1))
        assert gx > 0  # tipped toward +x
    assert P.field_names()["direction"] == "gravity"
    assert any(row[:2] == ("gravity", "direction") for row in P.describe_fields())
    p = SIM.replace(direction=-0.3)
    path = tmp_path / "p.toml"
    P.save_toml(p, path)
    assert "direction = -0.3" in path.read_text() and P.load_toml(path) == p
    with pytest.raises(ParameterError) as info:
        P.with_overrides(SIM, ["direction=4"])
    assert "gravity.direction" in _one_line(info.value)


# -- a design with an environment is no preset ---------------------------------------------------------

def test_an_environment_or_turned_gravity_makes_a_modified_design():
    env = course("taper", "moderate", 1)
    p = P.preset("paper-sim").replace(environment=env)
    assert p.name == "paper-sim, modified: environment=taper-moderate-s1"
    assert P.preset_of(p) is None
    assert p.replace(environment=None).name == "paper-sim"
    assert P.preset_of(p.replace(environment=None)) == "paper-sim"
    q = P.preset("paper-experiment").replace(direction=0.2)
    assert q.name == "paper-experiment, modified: direction=0.2" and P.preset_of(q) is None
    many = P.preset("paper-sim").replace(environment=env, A=0.4, omega=60, l_p=0.05, direction=0.1)
    assert many.name == "paper-sim, modified: l_p=0.05, direction=0.1, A=0.4, omega=60 and 1 more"
    few = P.preset("paper-sim").replace(environment=env, A=0.4)
    assert few.name == "paper-sim, modified: A=0.4, environment=taper-moderate-s1"
    own = ClimberParams(name="my climber").replace(environment=env)
    assert own.name == "my climber"
