"""Env steps per second of the Python package's EnvBatch (bench/suites/python): E environments,
uniformly random actions drawn beforehand as NumPy int32 arrays, NumPy views out, on the same
scenarios and options as bench/env_bench.cpp (60 training scenarios on city:seed=1, sensing
observation, dynamic collision, no training variation). Prints one JSON line with the median
over the rounds, per CPU second of this process (as Google Benchmark's rates) and per wall second.
"""
import argparse
import json
import statistics
import time

import numpy as np

import wingman

BENCH_SET = {
    "scenarios.mode": "library",
    "scenarios.train_per_place": 20,
    "scenarios.held_out": 0,
    "scenarios.held_out_maps": [],
    "env.observation": "sensing",
    "env.collision": "dynamic",
    "randomize.master_speed_scale": [1.0, 1.0],
    "randomize.timing_jitter": 0.0,
    "randomize.sensing_noise": 0.0,
    "randomize.sensing_miss": 0.0,
}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--envs", type=int, default=1024)
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--steps", type=int, default=300, help="batch steps per round")
    a = p.parse_args()
    if a.rounds < 1 or a.steps < 1:
        raise SystemExit(f"--rounds {a.rounds} --steps {a.steps}: both must be >= 1")
    batch = wingman.EnvBatch(num_envs=a.envs, seed=1, config=BENCH_SET, set="train")
    batch.reset()
    patterns = np.random.default_rng(2).integers(0, 5, (64, a.envs)).astype(np.int32)  # [64, E]
    for i in range(20):  # warm-up
        batch.step(patterns[i % 64])
    cpu_rates, wall_rates = [], []
    for _ in range(a.rounds):
        c0, w0 = time.process_time(), time.perf_counter()
        for i in range(a.steps):
            obs, reward, terminated, truncated, info = batch.step(patterns[i % 64])
        c1, w1 = time.process_time(), time.perf_counter()
        cpu_rates.append(a.steps * a.envs / (c1 - c0))
        wall_rates.append(a.steps * a.envs / (w1 - w0))
    print(json.dumps({"envs": a.envs, "rounds": a.rounds, "steps_per_round": a.steps * a.envs,
                      "env_steps_per_s": round(statistics.median(cpu_rates)),
                      "env_steps_per_s_wall": round(statistics.median(wall_rates)),
                      "rounds_cpu": [round(r) for r in cpu_rates]}))


if __name__ == "__main__":
    main()
