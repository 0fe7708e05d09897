// A finished run folder as the report reads it. The writers are the in-process trainers
// (learner/trainer.cpp, learner/on_policy_trainer.cpp, via `wingman train`), the DDS launcher
// (transport/learner_service.cpp, via `wingman launch`) and the evaluator (report/evaluation.h):
//
//   config.yaml       resolved config (algo, seed, sweep values are read from it)
//   metrics.jsonl     the records of common/run_record.h, the same in both modes: learner rows
//                     {"type": "learner", env_steps, wall_s, updates, episodes, env_steps_per_s,
//                     updates_per_s, train_success_rate, "train": {q_taken, epsilon, lag, ...}}
//                     (over DDS the workers' policy lag under "inbox"), evaluation rows
//                     {"type": "eval", env_steps, wall_s, "eval": {success_rate, mean_return, ...}}
//   summary.json      at the end (the launcher's: algo, env_steps, updates, wall_s,
//                     time_to_success_s, final_eval)
//   eval.json         the trainer's final greedy evaluation (`wingman train`)
//   eval/<set>.json   `wingman eval --set <set> --json` output with the evaluator's extras
//   compare.json      written by `wingman compare`: {"label", "algo", "seed", "sweep",
//                     "transport", "preset", "budget", "timed_out"} (optional: without it these
//                     come from the config and summary.json)
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "report/stats.h"

namespace wingman::report {

class RunFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LearnerRow {
  double env_steps = 0, wall_s = 0, updates = 0, episodes = 0;
  std::optional<double> q_taken, success_rate, epsilon, lag;
  std::optional<double> steps_per_s, updates_per_s;
  // The on-policy learners' update statistics of the window (kUpdateStats keys present).
  std::map<std::string, double> update_stats;
};

// approx_kl, entropy, explained_variance, grad_norm, mean_rho (A3C/A2C: mean pi/mu), value_loss.
extern const std::vector<std::string> kUpdateStats;

struct EvalRow {
  double env_steps = 0, wall_s = 0;
  double success_rate = 0;
  std::optional<double> mean_return;
};

// Outcome counts of one evaluation file (the keys of `wingman eval --json`).
struct OutcomeTally {
  int64_t episodes = 0, goal = 0, collision_building = 0, collision_master = 0, out_of_map = 0,
          timeout = 0;
  double success_rate = 0, mean_return = 0;
  std::optional<double> min_separation, path_length_ratio;
  static OutcomeTally FromJson(const nlohmann::json& j, const std::string& source);
};

struct RunData {
  std::filesystem::path dir;
  std::string name;       // folder name
  std::string label;      // what the report groups by (algorithm, or the compare label)
  std::string algo;
  std::string transport;  // inproc | dds
  std::string preset;     // e.g. "thesis" ("" = Wingman's defaults)
  uint64_t seed = 0;
  std::map<std::string, std::string> sweep;  // sweep key -> value of this run
  std::vector<LearnerRow> learner;
  std::vector<EvalRow> evals;  // periodic evaluations during training
  nlohmann::json summary;      // null when absent
  std::optional<OutcomeTally> held_out;  // eval/held-out.json, else eval.json, else summary's final_eval
  std::string held_out_source;           // the file (and key) it came from
  std::map<std::string, nlohmann::json> eval_sets;  // eval/<set>.json, by set name
  double total_env_steps = 0, total_updates = 0, total_wall_s = 0;
  std::optional<double> sync_every;  // train.sync_every of an in-process DQN run
  std::string stop_reason;           // summary.json's: budget | time | target | signal | ...
  // Stopped at a wall-clock limit before its budget (stop_reason "time", or compare.json's
  // "timed_out": compare stopped it): its figures are of an unfinished run.
  bool timed_out = false;
  std::optional<double> budget;  // env steps asked for (compare.json)
};

// Reads one run folder. Throws RunFormatError naming the file and line for a folder that is not
// a run folder or has malformed content.
RunData LoadRun(const std::filesystem::path& dir);

// The learning-curve series of a run: held-out evaluations when it has at least two, else the
// training success rate. `source` says which ("held-out evaluations" | "training episodes").
SeriesXY SuccessSeries(const RunData& run, bool wall_time, std::string* source);

// The group key of a run: its label, plus " key=value" for each sweep value. The report groups
// by this key and the transport, and keeps timed-out runs apart (report.h).
std::string GroupKey(const RunData& run);

}  // namespace wingman::report
