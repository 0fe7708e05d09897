#!/usr/bin/python3
"""The PPO epoch of bench/learner_bench.cpp (BM_PpoEpoch) in PyTorch on CPU, one thread.

CleanRL ppo.py's update: a batch of 128 steps x 16 envs (2048 samples), advantages given, one
epoch of 4 shuffled mini-batches of 512; per mini-batch: forward, clipped surrogate (eq. 4.8),
value loss 0.5 * (V - R)^2 (coef 0.5), entropy bonus 0.01, per-mini-batch advantage
normalisation, backward, clip_grad_norm 0.5, Adam (lr 2.5e-4, eps 1e-5). Network: shared trunk
obs -> 64 -> tanh -> 64 -> tanh -> (5 logits, V). Timed: the epoch only (the C++ side also
counts its batch preparation, GAE included). Prints one JSON object.
Run with Debian's /usr/bin/python3 (python3-torch).
"""
import argparse
import json
import time

import torch
from torch import nn
from torch.distributions.categorical import Categorical


class ActorCritic(nn.Module):
    def __init__(self, obs_dim, actions):
        super().__init__()
        self.trunk = nn.Sequential(nn.Linear(obs_dim, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh())
        self.head = nn.Linear(64, actions + 1)
        self.actions = actions

    def forward(self, x):
        out = self.head(self.trunk(x))
        return out[:, :self.actions], out[:, self.actions]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--obs-dim", type=int, default=14)
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(1)
    T, E, minibatches, actions = 128, 16, 4, 5
    clip_coef, ent_coef, vf_coef, max_grad_norm = 0.2, 0.01, 0.5, 0.5
    N = T * E
    M = N // minibatches
    agent = ActorCritic(args.obs_dim, actions)
    optimizer = torch.optim.Adam(agent.parameters(), lr=2.5e-4, eps=1e-5)
    b_obs = torch.randn(N, args.obs_dim)
    b_actions = torch.randint(0, actions, (N,))
    b_logprobs = -1.6 + 0.1 * torch.randn(N)
    b_advantages = torch.randn(N)
    b_returns = torch.randn(N)

    def epoch():
        b_inds = torch.randperm(N)
        for start in range(0, N, M):
            mb = b_inds[start:start + M]
            logits, newvalue = agent(b_obs[mb])
            dist = Categorical(logits=logits)
            newlogprob = dist.log_prob(b_actions[mb])
            entropy = dist.entropy()
            logratio = newlogprob - b_logprobs[mb]
            ratio = logratio.exp()
            with torch.no_grad():
                approx_kl = ((ratio - 1) - logratio).mean()
                clipfrac = ((ratio - 1.0).abs() > clip_coef).float().mean()
            mb_adv = b_advantages[mb]
            mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)
            pg_loss1 = -mb_adv * ratio
            pg_loss2 = -mb_adv * torch.clamp(ratio, 1 - clip_coef, 1 + clip_coef)
            pg_loss = torch.max(pg_loss1, pg_loss2).mean()
            v_loss = 0.5 * ((newvalue - b_returns[mb]) ** 2).mean()
            loss = pg_loss - ent_coef * entropy.mean() + v_loss * vf_coef
            optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(agent.parameters(), max_grad_norm)
            optimizer.step()
        return approx_kl, clipfrac

    for _ in range(20):  # warm-up
        epoch()
    n = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    while time.perf_counter() - wall0 < args.seconds:
        for _ in range(10):
            epoch()
        n += 10
    cpu = time.process_time() - cpu0
    wall = time.perf_counter() - wall0
    print(json.dumps({"torch_ppo_samples_per_s": round(n * N / cpu, 1),
                      "torch_ppo_samples_per_s_wall": round(n * N / wall, 1),
                      "torch_version": torch.__version__, "obs_dim": args.obs_dim,
                      "threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main()
