"""wingman.Env and wingman.EnvBatch: the Gymnasium calling convention, zero-copy views, auto-reset,
seeding and errors."""
import numpy as np
import pytest

import wingman


def test_env_follows_the_gymnasium_convention(small_config):
    env = wingman.Env(seed=1, config=small_config)
    assert env.observation_space.shape == (14,)
    assert env.observation_space.dtype == np.float32
    assert env.action_space.n == 5
    obs, info = env.reset(seed=3)
    assert obs.shape == (14,) and obs.dtype == np.float32
    assert "scenario" in info and info["scenario"]["place"] in ("near-start", "middle", "near-goal")
    assert np.all(obs >= env.observation_space.low) and np.all(obs <= env.observation_space.high)
    outcomes = set()
    for _ in range(20):
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(2)  # theta = 0: fly the global path
            total += reward
            steps += 1
            done = terminated or truncated
            assert isinstance(reward, float)
        assert info["outcome"] in wingman.OUTCOMES[1:]
        assert info["episode_length"] == steps
        assert info["episode_return"] == pytest.approx(total, rel=1e-4, abs=1e-3)
        assert terminated == (info["outcome"] != "timeout")
        outcomes.add(info["outcome"])
        with pytest.raises(RuntimeError, match="reset"):
            env.step(2)
        env.reset()
    assert outcomes, "no episode ended"


def test_env_is_a_function_of_its_seed(small_config):
    def rollout(seed):
        env = wingman.Env(seed=seed, config=small_config)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        rng = np.random.default_rng(0)
        for _ in range(200):
            obs, r, term, trunc, _ = env.step(int(rng.integers(5)))
            trace.append(obs)
            if term or trunc:
                trace.append(env.reset()[0])
        return np.stack(trace)

    np.testing.assert_array_equal(rollout(5), rollout(5))
    assert not np.array_equal(rollout(5), rollout(6))


def test_spaces_build_gymnasium_spaces_when_it_is_installed(small_config):
    env = wingman.Env(seed=1, config=small_config)
    gymnasium = pytest.importorskip("gymnasium")
    assert isinstance(env.observation_space.to_gymnasium(), gymnasium.spaces.Box)
    assert env.action_space.to_gymnasium().n == 5


def test_env_batch_returns_views_of_its_buffers(small_config):
    batch = wingman.EnvBatch(num_envs=64, seed=1, config=small_config)
    obs0, _ = batch.reset()
    actions = np.random.default_rng(1).integers(0, 5, 64)
    obs, reward, terminated, truncated, info = batch.step(actions)
    assert obs.shape == (64, 14) and obs.dtype == np.float32
    assert reward.shape == (64,) and reward.dtype == np.float32
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    # The same memory every step: no copies, overwritten by the next step.
    assert obs.ctypes.data == obs0.ctypes.data
    before = obs.copy()
    obs2, reward2, *_ = batch.step(actions)
    assert obs2.ctypes.data == obs.ctypes.data and reward2.ctypes.data == reward.ctypes.data
    assert not np.array_equal(before, obs)  # the earlier view now shows the new step
    assert not obs.flags.writeable
    with pytest.raises(ValueError):
        obs[0, 0] = 1.0


def test_env_batch_auto_resets_like_envpool(small_config):
    batch = wingman.EnvBatch(num_envs=32, seed=2, config=small_config)
    batch.reset()
    rng = np.random.default_rng(2)
    ended = 0
    for _ in range(300):
        prev_obs = batch.step(rng.integers(0, 5, 32))
        obs, reward, terminated, truncated, info = prev_obs
        done = terminated | truncated
        for e in np.flatnonzero(done):
            ended += 1
            assert info["outcome"][e] != 0
            assert (info["outcome"][e] == wingman.OUTCOMES.index("timeout")) == bool(truncated[e])
            assert info["episode_length"][e] >= 1
            # obs holds the new episode's first observation, final_obs the finished one's last.
            assert not np.array_equal(obs[e], info["final_obs"][e])
        assert np.all(info["outcome"][~done] == 0)
    counts = batch.counts()
    assert ended > 0 and counts["episodes"] == ended
    assert counts["env_steps"] == 300 * 32


def test_bad_input_raises_a_clear_error(small_config):
    batch = wingman.EnvBatch(num_envs=4, seed=1, config=small_config)
    batch.reset()
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        batch.step(np.zeros(3, np.int32))
    with pytest.raises(IndexError, match="7"):
        batch.step(np.array([0, 1, 7, 2]))
    with pytest.raises(wingman.ConfigError, match="env.nonsense"):
        wingman.EnvBatch(num_envs=4, config={**small_config, "env.nonsense": 1})
    with pytest.raises(wingman.ConfigError, match="observation"):
        wingman.Env(config={**small_config, "env.observation": "radar"})
    with pytest.raises(ValueError, match="num_envs = 0"):
        wingman.EnvBatch(num_envs=0, config=small_config)
    with pytest.raises(ValueError, match="scenario set 'tests'"):
        wingman.EnvBatch(num_envs=4, config=small_config, set="tests")
    env = wingman.Env(config=small_config)
    env.reset()
    with pytest.raises(ValueError, match="action 9"):
        env.step(9)


def test_held_out_set_in_cycle_order_flies_each_scenario_in_turn(small_config):
    batch = wingman.EnvBatch(num_envs=3, seed=1, config=small_config, set="held-out", order="cycle")
    batch.reset()
    assert [batch.scenario(e)["index"] for e in range(3)] == [0, 1, 2]
    local = wingman.EnvBatch(num_envs=2, config={**small_config, "env.observation": "local"})
    assert local.obs_dim == 55
