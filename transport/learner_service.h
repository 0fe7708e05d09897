// The learner service loop (Ape-X learner): drains validated transition batches from the inbox
// into the trainer's replay, runs updates at a replay ratio (updates per received transition) so
// that learning speed does not depend on how fast the workers are, broadcasts versioned weights
// every K updates, publishes metrics, evaluates periodically on the held-out starts and stops at
// the budget or the target success rate. Transport- and algorithm-agnostic (see actor_learner.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "transport/actor_learner.h"
#include "transport/transport.h"

namespace wingman::transport {

// The service's counters: where a resumed run continues from, and what a state checkpoint saves.
struct LearnerCounters {
  uint64_t env_steps = 0;
  uint64_t updates = 0;
  uint64_t version = 0;  // weights version last published
  uint64_t episodes = 0;
  double wall_s = 0;  // run time (a resumed run's clock continues from here)
};

struct LearnerServiceOptions {
  std::string run_id;
  bool train = true;            // false: transport-only (count and discard, no updates)
  uint64_t weights_every = 50;  // K: broadcast the weights every K updates
  double replay_ratio = 0.25;   // updates per received transition; 0 = as fast as possible
  uint64_t max_env_steps = 0;   // budget (0: none)
  double max_seconds = 0;       // wall budget (0: none)
  double metrics_period_s = 1.0;
  double eval_period_s = 0;   // held-out evaluation period (0: only the final one)
  double target_success = 0;  // stop when an evaluation reaches this (0: never)
  std::vector<double> success_thresholds = {0.749, 0.9};  // time_to_success_s is kept for these
  uint64_t checkpoint_every = 0;                          // updates (0: only at the end)
  std::string checkpoint_dir;                             // empty: no checkpoints
  // Full training state (learner/learner_state.h): save_state is called every state_every
  // updates (0: never) and on every stop; `resume` holds the counters to continue from.
  uint64_t state_every = 0;
  double state_every_s = 0;  // also every this many seconds of run time (0: by updates only)
  std::function<void(const LearnerCounters&)> save_state;
  LearnerCounters resume;
};

// Runs the greedy policy of `params` on the held-out starts; returns the object `wingman eval
// --json` prints (at least "success_rate").
using Evaluator = std::function<nlohmann::json(const std::vector<float>& params)>;

struct LearnerServiceResult {
  uint64_t env_steps = 0;
  uint64_t updates = 0;
  uint64_t version = 0;
  uint64_t episodes = 0;
  double wall_s = 0;
  std::string stop_reason;         // stopped | budget | time | target
  nlohmann::json time_to_success;  // {"0.749": seconds or null, "0.9": ...}
  nlohmann::json final_eval;       // null without an evaluator
  nlohmann::json evaluations = nlohmann::json::array();
};

// `on_record` receives every metrics/evaluation record (for metrics.jsonl and the display).
LearnerServiceResult RunLearnerService(const LearnerServiceOptions& options, Trainer* trainer,
                                       LearnerTransport& transport, const Evaluator& evaluate,
                                       const std::function<void(const nlohmann::json&)>& on_record,
                                       const std::atomic<bool>& stop);

// The inbox's counters and worker table as JSON (metrics records, summary.json, the bench).
nlohmann::json InboxJson(LearnerInbox& inbox);

}  // namespace wingman::transport
