// What the two learner services (learner_service.h: transition batches; segment_service.h:
// rollout segments) share, apart from how they feed their trainer: the run's clock and counters,
// the stop checks, the weight broadcasts, the metrics records (metrics.jsonl "learner" records and
// LearnerMetricsMessage), the training success over the last 200 episodes, the training-state
// saves and the evaluation records with the times to the success thresholds.
#pragma once

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "transport/learner_service.h"

namespace wingman::transport {

// What a family adds to a metrics record.
struct FamilyMetrics {
  std::vector<std::pair<std::string, double>> train;   // the trainer's (record "train")
  nlohmann::json record = nlohmann::json::object();    // more fields of the record
  std::vector<std::pair<std::string, double>> values;  // more named values of the DDS message
};

class LearnerRun {
 public:
  // A resumed run continues from options.resume's counters and clock.
  LearnerRun(const LearnerServiceOptions& options, LearnerTransport& transport,
             const Evaluator& evaluate,
             const std::function<void(const nlohmann::json&)>& on_record,
             LearnerServiceResult* result);

  double Elapsed() const;  // run time, seconds
  // "stopped" (the flag), "budget" (env steps), "time" (max_seconds), or "" to go on.
  std::string StopReason(const std::atomic<bool>& stop) const;

  // Weights `version` to every worker (TRANSIENT_LOCAL: late joiners get the newest); the
  // inbox measures the policy lag against it.
  void PublishWeights(uint64_t version, const std::string& architecture,
                      std::vector<float> params);
  void AddEpisodes(const std::vector<EpisodeSummaryMessage>& episodes);
  double TrainSuccess() const;  // goal rate over the last 200 training episodes
  void SaveState();             // options.save_state with the counters, if set

  // Between two passes: a metrics record every metrics_period_s, a state save every
  // state_every_s (once past the resumed updates) and, when training, an evaluation every
  // eval_period_s. True when that evaluation reached target_success (the run stops at it).
  bool Periodic(bool training, const std::function<FamilyMetrics()>& metrics,
                const std::function<std::vector<float>()>& params);
  void Metrics(double now, const FamilyMetrics& family);
  // An evaluation record of `params` (kind "periodic" | "final"); returns the evaluation.
  nlohmann::json Evaluate(const char* kind, const std::vector<float>& params);

 private:
  using Clock = std::chrono::steady_clock;
  const LearnerServiceOptions& o_;
  LearnerTransport& transport_;
  const Evaluator& evaluate_;
  const std::function<void(const nlohmann::json&)>& on_record_;
  LearnerServiceResult& r_;
  const Clock::time_point start_ = Clock::now();
  double last_state_, last_metrics_, last_eval_;
  uint64_t updates_at_metrics_, steps_at_metrics_;
  std::deque<bool> goals_;  // the last 200 training episodes: goal or not
};

}  // namespace wingman::transport
