"""dynaclimb/Climb-v0 and its course variants: a valid Gymnasium environment whose open-loop
steps are the paper's run, seeded, vectorisable, rendered, and strict about bad input."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import dynaclimb  # noqa: F401  (registers the environments)
from dynaclimb.control.gym_env import ACTION_HIGH, ACTION_LOW, ClimbEnv
from dynaclimb.control.registration import ENV_IDS
from dynaclimb.errors import ParameterError
from dynaclimb.model import kinematics as model
from dynaclimb.params import preset
from dynaclimb.simulation.compiled import api


def test_the_environment_passes_gymnasiums_checker():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its advice to normalise a Box: the units are the design's
        check_env(gym.make("dynaclimb/Climb-v0").unwrapped)
        check_env(gym.make("dynaclimb/ClimbTaper-v0").unwrapped)


def test_every_course_kind_has_its_id():
    assert set(ENV_IDS) <= set(gym.envs.registry)
    for env_id, kind in ENV_IDS.items():
        assert gym.spec(env_id).kwargs["kind"] == kind


def test_open_loop_actions_reproduce_simulate():
    """The paper's drive as every action: each step's dy is the simulate run's rise between
    the same landings, to 1e-9 m."""
    p = preset("paper-sim")
    tr = api.simulate(p, leaps=15, record=False)
    ys, last = [], None
    for e in tr.events:
        if e.kind == "impact":
            if last is not None and e.wall != last:
                ys.append(float(model.com(np.array(e.q_after), p.robot)[1]))
            last = e.wall
    env = ClimbEnv(start_noise=0.0)
    _, info = env.reset(seed=0)
    assert info["y_com"] == pytest.approx(ys[0], abs=1e-12)
    action = np.array([p.drive.A, p.drive.omega, 0.0])
    for k in range(1, 15):
        _, reward, terminated, truncated, info = env.step(action)
        assert not terminated and not truncated
        assert info["dy"] == pytest.approx(ys[k] - ys[k - 1], abs=1e-9)
        w = max(info["motor_work"], 0.0) / (p.robot.m_total * p.gravity.g_eff)
        assert reward == pytest.approx(info["dy"] - 0.1 * w, abs=1e-15)


def test_reset_is_seeded_and_draws_courses():
    a, b = gym.make("dynaclimb/ClimbPegs-v0"), gym.make("dynaclimb/ClimbPegs-v0")
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    np.testing.assert_array_equal(oa, ob)
    pegs_a = a.unwrapped._params.environment.pegs
    oc, _ = b.reset(seed=8)
    assert b.unwrapped._params.environment.pegs != pegs_a
    assert not np.array_equal(oa, oc)
    for env in (a, b):
        assert env.observation_space.contains(env.reset(seed=3)[0])


def test_vector_environments_step_together():
    envs = gym.vector.SyncVectorEnv([lambda: gym.make("dynaclimb/Climb-v0") for _ in range(3)])
    obs, _ = envs.reset(seed=[1, 2, 3])
    assert obs.shape == (3, envs.single_observation_space.shape[0])
    actions = np.tile([0.5, 70.0, 0.0], (3, 1))
    for _ in range(4):
        obs, reward, terminated, truncated, _ = envs.step(actions)
    assert reward.shape == (3,) and not terminated.any() and np.all(np.isfinite(obs))
    envs.close()


def test_a_failing_drive_terminates_and_the_budget_truncates():
    env = ClimbEnv(max_leaps=3)
    env.reset(seed=0)
    ends = [env.step([0.5, 70.0, 0.0])[3] for _ in range(3)]
    assert ends == [False, False, True]
    env = ClimbEnv()
    env.reset(seed=0)
    for _ in range(40):
        _, _, terminated, truncated, info = env.step(ACTION_LOW)  # too little swing to climb
        if terminated:
            break
    assert terminated and info["status"] != "completed", info


def test_actions_outside_the_box_are_clipped():
    a, b = ClimbEnv(start_noise=0.0), ClimbEnv(start_noise=0.0)
    a.reset(seed=0)
    b.reset(seed=0)
    oa = a.step(ACTION_HIGH + 5.0)[0]
    ob = b.step(ACTION_HIGH)[0]
    np.testing.assert_array_equal(oa, ob)


def test_rgb_array_render_is_an_image():
    env = ClimbEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0


@pytest.mark.parametrize("kw, field", [(dict(kind="spiral"), "kind"), (dict(tier="brutal"), "tier"),
                                       (dict(max_leaps=0), "max_leaps"), (dict(max_leaps=2.5), "max_leaps"),
                                       (dict(energy_weight=-1.0), "energy_weight"),
                                       (dict(render_mode="ascii"), "render_mode"),
                                       (dict(torque_limit=0.0), "torque_limit")])
def test_bad_arguments_are_one_line(kw, field):
    with pytest.raises(ParameterError) as e:
        ClimbEnv(**kw)
    assert "\n" not in str(e.value) and field in str(e.value) and "allowed" in str(e.value)


def test_step_before_reset_is_one_line():
    with pytest.raises(ParameterError, match="reset"):
        ClimbEnv().step([0.5, 70.0, 0.0])


@pytest.mark.parametrize("action", [[0.5, 70.0], "fast", [0.5, float("nan"), 0.0]])
def test_a_malformed_action_is_one_line(action):
    env = ClimbEnv()
    env.reset(seed=0)
    with pytest.raises(ParameterError) as e:
        env.step(action)
    assert "\n" not in str(e.value) and "action" in str(e.value)


def test_the_torque_limit_ends_a_leap_that_asks_more():
    """A limit below the drive's peak torque ends the first leap; one far above it does not.
    The peak comes from the leap run again recorded (the reference's tau samples)."""
    low, high = ClimbEnv(torque_limit=1e-6), ClimbEnv(torque_limit=1e3)
    for env in (low, high):
        env.reset(seed=0)
    _, _, terminated, _, info = low.step([0.5, 70.0, 0.0])
    assert terminated and info["status"] == "torque_limit"
    _, _, terminated, _, info = high.step([0.5, 70.0, 0.0])
    assert not terminated and info["status"] == "completed"
