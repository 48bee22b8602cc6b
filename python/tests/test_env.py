"""The Gymnasium environment."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import isac_uav_usv as iu
from isac_uav_usv.env import InspectionEnv


def roll(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    trajectory = [obs]
    total, infos = 0.0, []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(env, obs))
        trajectory.append(obs)
        total += reward
        infos.append(info)
        if terminated or truncated:
            return np.array(trajectory), total, infos, terminated


def test_the_environment_passes_gymnasiums_checker():
    env = gym.make("isac_uav_usv/Inspection-v0", scenario="paper-default")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (13 + 4 * 32,)
    assert env.action_space.shape == (5,)


def test_the_same_seed_gives_the_same_trajectory():
    def random_policy(rng):
        return lambda env, obs: rng.uniform(-1, 1, 5).astype(np.float32)

    a, b = InspectionEnv("paper-default", max_slots=60), InspectionEnv("paper-default", max_slots=60)
    ta, ra, _, _ = roll(a, random_policy(np.random.default_rng(5)), seed=11)
    tb, rb, _, _ = roll(b, random_policy(np.random.default_rng(5)), seed=11)
    np.testing.assert_array_equal(ta, tb)
    assert ra == rb
    tc, _, _, _ = roll(a, random_policy(np.random.default_rng(6)), seed=11)
    assert not np.array_equal(ta, tc)


def test_the_reference_policy_completes_wave3_as_sim_run_does(run_sim):
    out = run_sim("run", "--scenario", "wave3", "--no-recording")
    cli = json.loads((out / "summary.json").read_text())
    env = InspectionEnv("wave3")
    _, _, infos, terminated = roll(env, lambda e, obs: e.reference_action(), seed=0)
    assert terminated
    assert all(i["reference"] for i in infos)
    for flag in ["rate_ok", "power_ok", "speed_ok"]:
        assert all(i[flag] for i in infos), flag
    assert not any(i["contact"] for i in infos)
    assert min(i["clearance"] for i in infos) >= 0
    assert infos[-1]["targets_short"] == 0
    kj = sum(sum(i["energy_j"].values()) for i in infos) / 1e3
    assert abs(kj / cli["realized_total_kj"] - 1) <= 0.02, (kj, cli["realized_total_kj"])


def test_a_random_policy_ends_without_an_exception():
    env = InspectionEnv("paper-default")
    rng = np.random.default_rng(0)
    _, total, infos, terminated = roll(env, lambda e, obs: env.action_space.sample(), seed=3)
    env.action_space.seed(1)
    assert len(infos) <= env.max_slots
    assert not terminated or infos[-1]["targets_short"] == 0
    assert np.isfinite(total)
    del rng


def test_the_observation_says_where_the_targets_are_and_what_they_miss():
    env = InspectionEnv("paper-default", max_targets=20)
    obs, _ = env.reset(seed=0)
    s = iu.load_scenario("paper-default")
    k = len(s.targets)
    block = obs[13:].reshape(20, 4)
    assert (block[:k, 3] == 1).all() and (block[k:] == 0).all()
    assert (block[:k, 2] == 1).all(), "nothing is sensed yet"
    assert obs[11] == 1.0, "all the time is left"


def test_bad_options_and_actions_are_value_errors():
    with pytest.raises(ValueError, match="max_targets"):
        InspectionEnv("paper-default", max_targets=3)
    with pytest.raises(ValueError, match="arrive_radius"):
        InspectionEnv("paper-default", arrive_radius=-1.0)
    with pytest.raises(ValueError, match="unknown field"):
        InspectionEnv("paper-default", speed=3)
    env = InspectionEnv("paper-default")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action\[2\]"):
        env.step([0, 0, float("nan"), 0, 0])
    with pytest.raises(ValueError, match="exactly 5"):
        env.step([0, 0])


def test_vector_environments_in_forked_processes_step():
    # Gymnasium's AsyncVectorEnv forks on Linux after the parent planned (its spaces' check):
    # a plan in the child must not wait for the parent's thread pool. In a subprocess with a
    # time limit, so that a hang fails the test instead of stalling the suite.
    import subprocess
    import sys

    code = (
        "import gymnasium as gym, numpy as np, isac_uav_usv\n"
        "envs = gym.make_vec('isac_uav_usv/Inspection-v0', num_envs=2,\n"
        "                    vectorization_mode='async', max_slots=20)\n"
        "obs, _ = envs.reset(seed=[1, 2])\n"
        "for _ in range(25):\n"
        "    obs, r, term, trunc, info = envs.step(envs.action_space.sample())\n"
        "print(obs.shape)\n"
        "envs.close()\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "(2, 141)"
