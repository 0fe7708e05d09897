"""wingman.evaluate: the same dict as `wingman eval --json`, for a checkpoint and for a Python
callable flying the same network."""
import json
import os
import subprocess

import numpy as np
import pytest

import wingman
from conftest import write_wnet
from test_policy_export import parameter_count

WINGMAN = os.environ.get("WINGMAN_BINARY", "build/wingman")
ARCH = "mlp-v1 in=14 hidden=16 act=relu head=q actions=5"


@pytest.fixture
def checkpoint(tmp_path):
    # Biased towards theta = 0 (action 2), so that the policy reaches some goals.
    params = np.random.default_rng(5).normal(0, 0.3, parameter_count(ARCH)).astype(np.float32)
    params[-5:] = [0, 0, 3, 0, 0]
    return write_wnet(tmp_path / "net.wnet", ARCH, params)


def cli_sets(config):
    out = []
    for k, v in config.items():
        out += ["--set", f"{k}={v if isinstance(v, str) else json.dumps(v)}"]
    return out


def test_evaluate_matches_wingman_eval_json(checkpoint, small_config):
    got = wingman.evaluate(checkpoint, set="held-out", config=small_config)
    r = subprocess.run([WINGMAN, "eval", "--checkpoint", checkpoint, "--scenarios", "held-out", "--json",
                        *cli_sets(small_config)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    expected = json.loads(r.stdout)
    assert got == expected
    assert got["episodes"] == 6 and 0 <= got["success_rate"] <= 1


def test_a_callable_flies_the_same_episodes_as_its_checkpoint(checkpoint, small_config):
    policy = wingman.Policy.load(checkpoint)
    by_path = wingman.evaluate(policy, set="held-out", config=small_config)
    calls = []

    def act(obs):
        calls.append(obs.shape)
        return policy.act(obs)

    by_callable = wingman.evaluate(act, set="held-out", config=small_config)
    assert calls and all(s[1] == 14 for s in calls)
    for key in ("episodes", "goal", "collision_building", "collision_master", "out_of_map", "timeout",
                "success_rate", "mean_return", "by_place"):
        assert by_callable[key] == by_path[key], key


def test_evaluate_flies_a_test_tier_as_wingman_eval_tier(checkpoint, small_config):
    got = wingman.evaluate(checkpoint, tier="T1", episodes=6, config=small_config)
    r = subprocess.run([WINGMAN, "eval", "--checkpoint", checkpoint, "--tier", "T1", "--episodes", "6", "--json",
                        *cli_sets(small_config)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert got == json.loads(r.stdout.splitlines()[0])
    assert got["tier"] == "T1" and "baselines" in got
    assert "T3" in wingman.tier_names()


def test_evaluate_rejects_bad_arguments(checkpoint, small_config, tmp_path):
    with pytest.raises(ValueError, match="two evaluations"):
        wingman.evaluate(checkpoint, set="held-out", tier="T1")
    with pytest.raises(FileNotFoundError, match="nothing.wnet"):
        wingman.evaluate(str(tmp_path / "nothing.wnet"), set="held-out")
    with pytest.raises(ValueError, match="'moon'"):
        wingman.evaluate(checkpoint, set="moon", config=small_config)
    with pytest.raises(ValueError, match="3 integer actions|6 integer actions|integer actions"):
        wingman.evaluate(lambda obs: np.zeros(1), set="held-out", config=small_config)


def test_the_scenario_stream_feeds_batches_and_gives_its_cities():
    # The default scenarios: fresh cities planned by the feed's background thread.
    batch = wingman.EnvBatch(num_envs=8, seed=1, config={"scenarios.stream_setups_per_place": 2})
    batch.reset()
    for _ in range(100):
        batch.step(np.full(8, 2))
    assert batch.counts()["episodes"] > 0
    assert batch.scenario(0)["map"].startswith("city:")
    city = wingman.stream_city(0, config={"scenarios.stream_setups_per_place": 2})
    assert city and all(s["path"].shape[1] == 3 for s in city)
    assert city[0]["map"] == wingman.stream_city(0, config={"scenarios.stream_setups_per_place": 2})[0]["map"]
