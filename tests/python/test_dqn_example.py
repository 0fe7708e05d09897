"""examples/dqn_torch.py: its update step (a unit), a short run on a small set, and (slow) the
learning statistic over seeds on the learning test's set."""
import importlib.util
import os
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")
import wingman  # noqa: E402

SOURCE = os.environ.get("WINGMAN_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
spec = importlib.util.spec_from_file_location("dqn_torch", os.path.join(SOURCE, "examples", "dqn_torch.py"))
dqn = importlib.util.module_from_spec(spec)
sys.modules["dqn_torch"] = dqn
spec.loader.exec_module(dqn)


def test_update_computes_the_double_dqn_loss_and_fits_terminal_targets():
    torch.manual_seed(0)
    cfg = dqn.Config(hidden=(16,), learning_rate=1e-2, tau=0.5)
    q, target = dqn.QNetwork(4, 3, cfg.hidden), dqn.QNetwork(4, 3, cfg.hidden)
    with torch.no_grad():  # a target network different from the online one
        for p in target.parameters():
            p.add_(0.3)
    opt = torch.optim.Adam(q.parameters(), lr=cfg.learning_rate)
    g = torch.Generator().manual_seed(1)
    batch = (torch.rand(32, 4, generator=g), torch.randint(0, 3, (32,), generator=g),
             100 * torch.rand(32, generator=g), torch.rand(32, 4, generator=g),
             (torch.rand(32, generator=g) < 0.3).float(), torch.full((32,), 3.0))
    obs, actions, returns, next_obs, terminal, nsteps = batch
    # eq. 4.2 by hand: the online network picks a*, the target network values it.
    with torch.no_grad():
        a_star = q(next_obs).argmax(dim=1)
        bootstrap = target(next_obs)[torch.arange(32), a_star]
        td_target = cfg.reward_scale * returns + cfg.gamma ** 3 * (1 - terminal) * bootstrap
        err = (q(obs)[torch.arange(32), actions] - td_target).abs()
        huber = torch.where(err < 1, 0.5 * err ** 2, err - 0.5).mean().item()
    loss, _ = dqn.update(q, target, opt, batch, cfg)
    assert loss == pytest.approx(huber, rel=1e-5)
    # All terminal: the targets are r_scale * R, and repeated updates move Q(s, a) towards them.
    terminal_batch = (obs, actions, returns, next_obs, torch.ones(32), nsteps)

    def error():
        with torch.no_grad():
            return (q(obs)[torch.arange(32), actions] - cfg.reward_scale * returns).abs().mean().item()

    before = error()
    for _ in range(400):
        dqn.update(q, target, opt, terminal_batch, cfg)
    assert error() < 0.3 * before
    # The target network followed the online one (soft update, tau = 0.5, every update).
    for p, t in zip(q.parameters(), target.parameters()):
        assert torch.allclose(p, t, atol=1e-2)


def test_n_step_replay_returns_and_bootstraps():
    r = dqn.NStepReplay(100, 1, 1, n=3, gamma=0.5)
    s = [np.array([[float(i)]], np.float32) for i in range(6)]
    f = np.array([False])
    r.push(s[0], [0], [1.0], s[1], f, f)
    r.push(s[1], [1], [2.0], s[2], f, f)
    assert r.size == 0
    r.push(s[2], [2], [4.0], s[3], f, f)  # 3 pending: the oldest leaves with R = 1 + 0.5 2 + 0.25 4
    assert r.size == 1 and r.returns[0] == pytest.approx(3.0) and r.next_obs[0, 0] == 3 and r.nsteps[0] == 3
    r.push(s[3], [3], [8.0], s[4], np.array([True]), f)  # terminal: all pending leave
    assert r.size == 4
    np.testing.assert_allclose(r.returns[1:4], [2 + 2 + 2, 4 + 4, 8])
    np.testing.assert_array_equal(r.terminal[1:4], [1, 1, 1])
    np.testing.assert_array_equal(r.nsteps[1:4], [3, 2, 1])


def test_a_short_run_trains_and_evaluates(small_config):
    cfg = dqn.Config(total_steps=4000, learning_starts=500, eval_episodes=6)
    q, progress = dqn.train(cfg, env_config=small_config, log=lambda *_: None)
    assert progress["updates"] == pytest.approx(0.25 * (4000 - 500), abs=0.25 * 500)
    assert progress["episodes"] > 0
    result = wingman.evaluate(dqn.greedy(q), set="held-out", episodes=6, config=small_config)
    assert result["episodes"] == 6


# The learning statistic: 2 of 3 seeds reach 0.85 on the learning test's 200 held-out starts at
# 300k steps. Seeds 1, 2, 3 reached 0.980, 0.850, 0.960 (the C++ learner 0.955, 0.910, 0.990);
# each run takes several minutes of PyTorch updates.
LEARNING_STEPS = int(os.environ.get("WINGMAN_DQN_TORCH_STEPS", "300000"))  # the comparison's budget


@pytest.mark.slow
def test_double_dqn_in_torch_learns_the_learning_set():
    torch.set_num_threads(1)
    rates = []
    for seed in (1, 2, 3):
        cfg = dqn.Config(seed=seed, total_steps=LEARNING_STEPS)
        q, _ = dqn.train(cfg, log=lambda *_: None)
        rates.append(wingman.evaluate(dqn.greedy(q), set="held-out", episodes=200, config=dqn.LEARNING_SET)
                     ["success_rate"])
        passed = sum(r >= 0.85 for r in rates)
        if passed >= 2 or len(rates) - passed >= 2:  # 2 of 3 decided: the third seed changes nothing
            break
    print("held-out success per seed:", rates)
    assert sum(r >= 0.85 for r in rates) >= 2, rates
