// The in-process training loop of the DQN family (`wingman train --transport inproc`): E
// environments and the learner in one thread, in algorithm 4.1's order, vectorised:
//
//   act:     a_t = epsilon-greedy(Q(s_t, .)) for all E envs in one forward pass (own weights copy)
//   observe: (s_t, a_t, r_t, s_{t+1}, terminal) -> n-step accumulator -> replay
//   update:  replay_ratio gradient updates per env step (credit accumulates), each on a sampled
//            mini-batch; the acting copy gets the learner's weights every sync_every updates
//
// Act, observe and update are separate objects (EpsilonGreedyAgent, ReplayBuffer, QLearner), so
// the distributed mode wires the same objects through DDS instead of this loop.
#pragma once

#include <nlohmann/json.hpp>

#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/vec_env.h"
#include "learner/evaluation.h"
#include "learner/exploration.h"
#include "learner/q_learning.h"
#include "learner/replay.h"

namespace wingman::learner {

// The success rate of the last `window` episodes (the progress lines' "success (last 100)").
class RecentSuccess {
 public:
  explicit RecentSuccess(size_t window = 100) : window_(window) {}
  void Add(bool success);
  double rate() const { return recent_.empty() ? 0.0 : double(successes_) / recent_.size(); }

 private:
  size_t window_;
  std::deque<bool> recent_;
  int64_t successes_ = 0;
};

struct TrainOptions {
  std::string algo = "ddqn";       // dqn | ddqn | dueling | a2c | a3c | ppo
  int64_t budget = 0;              // environment steps (0: the algorithm's default)
  int envs = 16;                   // environments stepped at once (E)
  double replay_ratio = 0.25;      // gradient updates per environment step
  int64_t learning_starts = 2000;  // transitions in the replay before the first update
  int sync_every = 1;              // updates between weight copies to the acting policy
  int metrics_every = 1000;        // updates per metrics line (metrics.jsonl)
  int64_t checkpoint_every = 0;    // env steps between checkpoints (0: final checkpoint only)
  int64_t eval_every = 0;          // env steps between held-out evaluations (0: final only)
  double progress_every_s = 2.0;   // seconds between progress lines
  template <class V>
  void Visit(V& v) {
    v.Choice("algo", algo,
             "dqn (alg. 4.1), ddqn (eq. 4.2), dueling (ddqn + eq. 4.3 head); on-policy "
             "(on_policy_trainer.h): a2c, a3c (eq. 4.4), ppo (eq. 4.8)",
             {"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"});
    v.Field("budget", budget,
            "environment steps to train for (0: the algorithm's default, long enough for the "
            "unseen-city goal)",
            0, 1e12);
    v.Field("envs", envs, "environments stepped at once in one process", 1, 65536);
    v.Field("replay_ratio", replay_ratio, "gradient updates per environment step", 1e-6, 64.0);
    v.Field("learning_starts", learning_starts, "replay size before the first update", 1, 1e9);
    v.Field("sync_every", sync_every, "updates between weight copies to the acting policy", 1, 1e9);
    v.Field("metrics_every", metrics_every, "updates per learner metrics line", 1, 1e9);
    v.Field("checkpoint_every", checkpoint_every, "env steps between checkpoints (0: final only)", 0, 1e12);
    v.Field("eval_every", eval_every, "env steps between held-out evaluations (0: final only)", 0, 1e12);
    v.Field("progress_every_s", progress_every_s, "seconds between progress lines", 0.0, 1e6);
  }
};

// train.budget = 0 means this: the env steps each algorithm needs with the defaults to reach its
// goal on the unseen-city tier (docs/performance.md has the measurements).
inline int64_t DefaultBudget(const std::string& algo) {
  if (algo == "ppo") return 10000000;
  if (algo == "a2c" || algo == "a3c") return 12000000;
  return 8000000;  // dqn, ddqn, dueling
}

struct EvalOptions {
  int episodes = 1000;               // the thesis' 1000 held-out starts
  int envs = 50;                     // environments stepped at once
  std::string set = "validation";    // validation | held_out | held_out_maps | train
  std::vector<std::string> tiers = {"all"};  // test tiers flown at the end of a run
  bool set_cache = true;             // keep planned evaluation sets on disk (report/set_cache.h)
  template <class V>
  void Visit(V& v) {
    v.Field("episodes", episodes, "greedy episodes (the thesis: 1000 held-out starts)", 1, 1e9);
    v.Field("envs", envs, "environments stepped at once", 1, 65536);
    v.Choice("set", set,
             "periodic evaluations and launch.target_success: validation (the validation "
             "maps), held_out starts, held_out_maps, or train",
             {"validation", "held_out", "held_out_maps", "train"});
    v.Field("tiers", tiers,
            "test tiers flown once at the end of a run (report/tiers.h): T1 .. T8, all (T1 only "
            "with scenarios.mode = library), or [] for none");
    v.Field("set_cache", set_cache,
            "keep the planned validation and test sets in $WINGMAN_CACHE_DIR (default "
            "~/.cache/wingman/sets), keyed by their options and the build, so that the next run "
            "reads them instead of planning them again (report/set_cache.h)");
  }
};

// Everything the trainer reads from the config.
struct DqnTrainConfig {
  nn::NetworkOptions network;
  DqnOptions dqn;
  ReplayOptions replay;
  ExplorationOptions exploration;
  TrainOptions train;
  EvalOptions eval;
};

struct TrainProgress {
  int64_t env_steps = 0, updates = 0, episodes = 0;
  double wall_s = 0, steps_per_s = 0, updates_per_s = 0;
  double epsilon = 0;
  double success_rate = 0;  // success fraction of the last 100 training episodes
};

struct TrainHooks {
  std::function<void(const nlohmann::json&)> metrics;  // learner metrics and evaluations
  std::function<void(const TrainProgress&)> progress;
  std::function<void(const QLearner&, const TrainProgress&)> checkpoint;
  std::function<void(const EvalResult&, const TrainProgress&)> evaluated;
};

struct TrainResult {
  std::unique_ptr<QLearner> learner;
  TrainProgress progress;
  OutcomeTally outcomes;  // training episodes
  int64_t replay_rejected = 0;
  int64_t replay_memory_bytes = 0;
};

// Trains config.train.algo on `env` for config.train.budget steps. `eval_env` (may be null) is
// used for periodic evaluations. Throws std::invalid_argument on inconsistent options.
TrainResult Train(const DqnTrainConfig& config, VecEnv& env, VecEnv* eval_env, uint64_t seed,
                  const TrainHooks& hooks = {});

}  // namespace wingman::learner
