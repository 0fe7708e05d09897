"""Double DQN in PyTorch on Wingman's vectorised UAV avoidance environment, CleanRL style.

Double DQN (van Hasselt et al. 2016; thesis eq. 4.2): the online network picks the next action,
the target network values it,
    td_target = r_scale * R_t^(n) + gamma^n (1 - terminal) Q'(s_{t+n}, argmax_a Q(s_{t+n}, a)),
with n-step returns R_t^(n) = sum_k gamma^k r_{t+k}, a Huber TD loss, a soft target update
theta' <- tau theta + (1 - tau) theta' after every update (table 4.1) and epsilon-greedy acting
with eps <- eps (1 - beta) per finished episode (eq. 6.8). The defaults are Wingman's C++ Double
DQN defaults and its learning test's scenario set (tests/learner/uav_learning_test.cpp), so the
two can be compared on the same set and budget:

    PYTHONPATH=build/python /usr/bin/python3 examples/dqn_torch.py --total-steps 300000 --seed 1
    build/wingman train --algo ddqn --budget 300000 --set seed=1 ...   (docs/python.md has the full command)

The last line printed is a JSON object with the held-out evaluation (wingman.evaluate, the same
code as `wingman eval --json`).
"""
import argparse
import dataclasses
import json
import time

import numpy as np
import torch
from torch import nn

import wingman


@dataclasses.dataclass
class Config:
    seed: int = 1                 # seeds the environments (env e: seed + e), torch and numpy
    total_steps: int = 300_000    # environment steps, summed over the environments
    num_envs: int = 16            # environments stepped at once (E)
    gamma: float = 0.95           # discount factor (table 4.1)
    reward_scale: float = 0.01    # rewards are scaled by this in the TD target
    n_step: int = 3               # n of the n-step return
    batch_size: int = 32          # mini-batch size (table 4.1)
    learning_rate: float = 3e-4   # Adam step size
    max_grad_norm: float = 10.0   # gradient L2-norm clip
    tau: float = 0.001            # soft target update factor, every update (table 4.1)
    replay_ratio: float = 0.25    # gradient updates per environment step
    learning_starts: int = 2000   # transitions in the replay before the first update
    buffer_size: int = 1_000_000  # replay capacity (transitions)
    epsilon_start: float = 1.0    # eq. 6.8: initial epsilon
    epsilon_decay: float = 0.0055 # eq. 6.8: beta, per finished episode
    epsilon_min: float = 0.05     # eq. 6.8: floor
    hidden: tuple = (128, 128)    # hidden ReLU layers (Wingman's `wingman` preset)
    eval_episodes: int = 200      # held-out episodes flown at the end (each start once)
    save: str = ""                # if set, the trained network's state dict is written here


# The in-process learning test's scenario set: one city, 300 training scenarios (100 per conflict
# place), 200 held-out starts on the same setups, the 14-value sensing observation, no training
# variation (tests/learner/ppo_uav_fixture.h, LearningSetConfig).
LEARNING_SET = {
    "scenarios.mode": "library",
    "scenarios.train_per_place": 100,
    "scenarios.held_out": 200,
    "scenarios.held_out_maps": [],
    "env.observation": "sensing",
    "randomize.master_speed_scale": [1.0, 1.0],
    "randomize.timing_jitter": 0.0,
    "randomize.sensing_noise": 0.0,
    "randomize.sensing_miss": 0.0,
}


class QNetwork(nn.Module):
    """obs -> hidden ReLU layers -> Q(s, .), He-initialised with zero biases as Wingman's."""

    def __init__(self, obs_dim, num_actions, hidden):
        super().__init__()
        layers, width = [], obs_dim
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, num_actions))
        self.net = nn.Sequential(*layers)
        for m in self.net:
            if isinstance(m, nn.Linear):
                nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
                nn.init.zeros_(m.bias)

    def forward(self, obs):
        return self.net(obs)  # [B, A]


class NStepReplay:
    """Uniform replay of n-step transitions (s_t, a_t, R_t^(n), s_{t+m}, terminal, m).

    Each environment keeps its last n (s, a, r); a transition leaves when n are pending, and all
    pending ones leave, with shorter returns, when the episode ends (s' is then the final
    observation; a truncated episode bootstraps from it, a terminal one does not).
    """

    def __init__(self, capacity, obs_dim, num_envs, n, gamma):
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.actions = np.zeros(capacity, np.int64)
        self.returns = np.zeros(capacity, np.float32)
        self.terminal = np.zeros(capacity, np.float32)
        self.nsteps = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.head = capacity, 0, 0
        self.n, self.gamma = n, gamma
        self.pending = [[] for _ in range(num_envs)]  # per env: [(s, a, r)], oldest first

    def _add(self, s, a, ret, s_next, terminal, m):
        i = self.head
        self.obs[i], self.actions[i], self.returns[i] = s, a, ret
        self.next_obs[i], self.terminal[i], self.nsteps[i] = s_next, terminal, m
        self.head = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def _emit_oldest(self, env, s_next, terminal):
        items = self.pending[env]
        ret = sum(self.gamma ** k * r for k, (_, _, r) in enumerate(items))
        s, a, _ = items.pop(0)
        self._add(s, a, ret, s_next, terminal, len(items) + 1)

    def push(self, obs, actions, rewards, next_obs, terminated, truncated):
        for e in range(len(actions)):
            self.pending[e].append((obs[e].copy(), actions[e], float(rewards[e])))
            if terminated[e] or truncated[e]:
                while self.pending[e]:
                    self._emit_oldest(e, next_obs[e], float(terminated[e]))
            elif len(self.pending[e]) == self.n:
                self._emit_oldest(e, next_obs[e], 0.0)

    def sample(self, batch_size, rng):
        j = rng.integers(0, self.size, batch_size)
        return (torch.from_numpy(self.obs[j]), torch.from_numpy(self.actions[j]),
                torch.from_numpy(self.returns[j]), torch.from_numpy(self.next_obs[j]),
                torch.from_numpy(self.terminal[j]), torch.from_numpy(self.nsteps[j]))


def update(q_network, target_network, optimizer, batch, cfg):
    """One Double DQN step (eq. 4.2) on a mini-batch; returns the loss and the mean Q."""
    obs, actions, returns, next_obs, terminal, nsteps = batch
    B = obs.shape[0]
    q_both = q_network(torch.cat([obs, next_obs]))                             # Q([s | s'], .) [2B, A]
    with torch.no_grad():
        next_action = q_both[B:].argmax(dim=1, keepdim=True)                   # argmax_a Q(s', a) [B, 1]
        next_q = target_network(next_obs).gather(1, next_action).squeeze(1)    # Q'(s', a*)       [B]
        td_target = cfg.reward_scale * returns + cfg.gamma ** nsteps * (1.0 - terminal) * next_q
    q = q_both[:B].gather(1, actions.unsqueeze(1)).squeeze(1)                  # Q(s, a)          [B]
    loss = nn.functional.huber_loss(q, td_target, delta=1.0)
    optimizer.zero_grad()
    loss.backward()
    nn.utils.clip_grad_norm_(q_network.parameters(), cfg.max_grad_norm)
    optimizer.step()
    with torch.no_grad():  # theta' <- tau theta + (1 - tau) theta'
        target_params = list(target_network.parameters())
        torch._foreach_mul_(target_params, 1.0 - cfg.tau)
        torch._foreach_add_(target_params, list(q_network.parameters()), alpha=cfg.tau)
    return loss.item(), q.mean().item()


def greedy(q_network):
    """The network as a policy for wingman.evaluate: obs [E, obs_dim] -> argmax_a Q [E]."""
    def act(obs):
        with torch.no_grad():
            return q_network(torch.from_numpy(np.array(obs))).argmax(dim=1).numpy()
    return act


def train(cfg, env_config=LEARNING_SET, log=print):
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    envs = wingman.EnvBatch(num_envs=cfg.num_envs, seed=cfg.seed, config=env_config, set="train")
    obs_dim, num_actions = envs.obs_dim, envs.single_action_space.n
    q_network = QNetwork(obs_dim, num_actions, cfg.hidden)
    target_network = QNetwork(obs_dim, num_actions, cfg.hidden)
    target_network.load_state_dict(q_network.state_dict())
    optimizer = torch.optim.Adam(q_network.parameters(), lr=cfg.learning_rate, foreach=True)
    replay = NStepReplay(min(cfg.buffer_size, cfg.total_steps), obs_dim, cfg.num_envs, cfg.n_step, cfg.gamma)

    epsilon, update_credit, updates, episodes, goals = cfg.epsilon_start, 0.0, 0, 0, []
    loss = mean_q = float("nan")
    obs, _ = envs.reset()
    obs = obs.copy()  # the batch's buffer is overwritten by the next step
    start = time.time()
    for step in range(0, cfg.total_steps, cfg.num_envs):
        # act: epsilon-greedy over all E environments in one forward pass
        with torch.no_grad():
            actions = q_network(torch.from_numpy(obs)).argmax(dim=1).numpy()
        explore = rng.random(cfg.num_envs) < epsilon
        actions[explore] = rng.integers(0, num_actions, explore.sum())

        next_obs, rewards, terminated, truncated, info = envs.step(actions)
        done = terminated | truncated
        s_next = np.where(done[:, None], info["final_obs"], next_obs)  # s' of each transition
        replay.push(obs, actions, rewards, s_next, terminated, truncated)
        for e in np.flatnonzero(done):  # eq. 6.8, once per finished episode
            epsilon = max(cfg.epsilon_min, epsilon * (1.0 - cfg.epsilon_decay))
            goals.append(info["outcome"][e] == wingman.OUTCOMES.index("goal"))
            episodes += 1
        obs = next_obs.copy()

        # update: replay_ratio gradient steps per environment step
        if replay.size >= cfg.learning_starts:
            update_credit += cfg.replay_ratio * cfg.num_envs
            while update_credit >= 1.0:
                loss, mean_q = update(q_network, target_network, optimizer,
                                      replay.sample(cfg.batch_size, rng), cfg)
                update_credit -= 1.0
                updates += 1
        if (step // cfg.num_envs) % 2500 == 0:
            recent = np.mean(goals[-100:]) if goals else 0.0
            log(f"step {step:>8}  episodes {episodes:>6}  updates {updates:>7}  epsilon {epsilon:.3f}  "
                f"goal(last 100) {recent:.2f}  loss {loss:.4f}  Q {mean_q:.3f}  "
                f"{step / max(time.time() - start, 1e-9):.0f} steps/s")
    return q_network, {"env_steps": cfg.total_steps, "updates": updates, "episodes": episodes,
                       "wall_s": round(time.time() - start, 1)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for f in dataclasses.fields(Config):
        if f.type is tuple:
            parser.add_argument("--" + f.name.replace("_", "-"), type=int, nargs="+", default=list(f.default))
        else:
            parser.add_argument("--" + f.name.replace("_", "-"), type=f.type, default=f.default)
    cfg = Config(**{k: tuple(v) if isinstance(v, list) else v for k, v in vars(parser.parse_args()).items()})
    torch.set_num_threads(1)  # a small network: one thread is faster than several
    q_network, progress = train(cfg)
    result = wingman.evaluate(greedy(q_network), set="held-out", episodes=cfg.eval_episodes, config=LEARNING_SET)
    if cfg.save:
        torch.save(q_network.state_dict(), cfg.save)
    summary = {"algo": "ddqn-torch", "seed": cfg.seed, **progress, "success_rate": result["success_rate"],
               "held_out": {k: result[k] for k in ("episodes", "goal", "collision_building", "collision_master",
                                                   "out_of_map", "timeout", "mean_return")}}
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
