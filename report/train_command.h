// `wingman train`'s job: trains either family in one process (no DDS) on E environments
// (worker::EnvBatch) with the in-process learner (learner/train_run.h) and writes a run folder
// (common/run_dir.h): config.yaml, logs/, metrics.jsonl (learner metrics and evaluations),
// checkpoints/ (docs/checkpoint-format.md), eval.json (the final greedy evaluation on eval.set),
// summary.json and, when eval.tiers are configured, the test tiers flown with the final
// checkpoint.
#pragma once

#include <filesystem>
#include <string>

#include "common/app_config.h"

namespace wingman::report {

struct TrainCommandRequest {
  AppConfig config;                 // resolved
  std::string transport = "inproc";  // the only one `wingman train` runs
};

struct TrainCommandSummary {
  std::filesystem::path run_dir;
  std::filesystem::path final_checkpoint;
};

// Throws ConfigError for another transport than inproc (before any run folder is made).
TrainCommandSummary RunTrainCommand(const TrainCommandRequest& request);

}  // namespace wingman::report
