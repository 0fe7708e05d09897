#!/usr/bin/python3
"""The Double DQN update of bench/learner_bench.cpp (BM_DdqnUpdate) in PyTorch on CPU, one thread.

Thesis network (fig. 6.3): obs -> 84 -> ReLU -> 32 -> ReLU -> 5 actions; batch 32; Adam (lr 1e-3);
Huber loss (smooth L1); gradient-norm clip 10; soft target update tau = 0.001 every update;
gamma = 0.95 (table 4.1). Prints one JSON object: {"torch_ddqn_updates_per_s": ..., ...}.
Run with Debian's /usr/bin/python3 (python3-torch).
"""
import argparse
import json
import time

import torch
from torch import nn


def make_net(obs_dim, actions):
    return nn.Sequential(nn.Linear(obs_dim, 84), nn.ReLU(), nn.Linear(84, 32), nn.ReLU(),
                         nn.Linear(32, actions))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--obs-dim", type=int, default=14)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(1)
    gamma, tau, actions = 0.95, 0.001, 5
    q_network = make_net(args.obs_dim, actions)
    target_network = make_net(args.obs_dim, actions)
    target_network.load_state_dict(q_network.state_dict())
    optimizer = torch.optim.Adam(q_network.parameters(), lr=1e-3)
    B = args.batch
    obs = torch.randn(B, args.obs_dim)
    next_obs = torch.randn(B, args.obs_dim)
    act = torch.randint(0, actions, (B,))
    rew = torch.randn(B)
    dones = (torch.arange(B) % 10 == 0).float()

    def update():
        with torch.no_grad():
            a_star = q_network(next_obs).argmax(dim=1, keepdim=True)          # online picks
            q_next = target_network(next_obs).gather(1, a_star).squeeze(1)    # target evaluates
            td_target = rew + gamma * q_next * (1.0 - dones)
        q_taken = q_network(obs).gather(1, act.unsqueeze(1)).squeeze(1)
        loss = nn.functional.smooth_l1_loss(q_taken, td_target)
        optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(q_network.parameters(), 10.0)
        optimizer.step()
        with torch.no_grad():
            for tp, p in zip(target_network.parameters(), q_network.parameters()):
                tp.mul_(1.0 - tau).add_(p, alpha=tau)
        return loss

    for _ in range(200):  # warm-up
        update()
    n = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    while time.perf_counter() - wall0 < args.seconds:
        for _ in range(100):
            update()
        n += 100
    cpu = time.process_time() - cpu0
    wall = time.perf_counter() - wall0
    print(json.dumps({"torch_ddqn_updates_per_s": round(n / cpu, 1),
                      "torch_ddqn_updates_per_s_wall": round(n / wall, 1),
                      "torch_version": torch.__version__, "obs_dim": args.obs_dim,
                      "threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main()
