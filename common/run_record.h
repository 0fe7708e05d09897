// The records of a run's metrics.jsonl, one schema for every mode: `wingman train` (in one
// process) and `wingman learner` (over DDS) build them here. A record says what it is under
// "type":
//   {"type": "learner", "wall_s", "env_steps", "updates", "episodes", "env_steps_per_s",
//    "updates_per_s", "train_success_rate" (the last 100 training episodes),
//    "train": {the trainer's numbers: loss, q_taken, epsilon, entropy, ...}, ...}
//    (over DDS also "version" and "inbox": the workers' counters);
//   {"type": "eval", "kind": "periodic" | "final", "wall_s", "env_steps", "updates",
//    "eval": {"episodes", "success_rate", "mean_return", one count per outcome, ...}, ...}
//    (in one process also "set", the evaluation set; over DDS also "version");
//   {"type": "resume", ...} (a resumed learner, app/learner_resume.h).
// Readers (report/run_data.cpp, dashboard/run_folder.cpp, common/metrics_record.h) take these.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace wingman {

inline constexpr const char* kLearnerRecord = "learner";
inline constexpr const char* kEvalRecord = "eval";
inline constexpr const char* kResumeRecord = "resume";

// The counters every learner record starts with.
struct LearnerRecordFields {
  double wall_s = 0;
  int64_t env_steps = 0;
  int64_t updates = 0;
  int64_t episodes = 0;
  double env_steps_per_s = 0;
  double updates_per_s = 0;
  double train_success_rate = 0;
};

// {"type": "learner", the fields, "train": {name: value}}.
nlohmann::json LearnerRecord(const LearnerRecordFields& fields,
                             const std::vector<std::pair<std::string, double>>& train);

// {"type": "eval", "kind": kind, "wall_s", "env_steps", "updates", "eval": eval}.
nlohmann::json EvalRecord(const std::string& kind, double wall_s, int64_t env_steps,
                          int64_t updates, nlohmann::json eval);

}  // namespace wingman
