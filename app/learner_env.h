// The wiring between the worker's EnvBatch (a wingman::VecEnv, common/vec_env.h) and the
// learner's in-process trainer and evaluator, shared by `wingman train`, `wingman eval` and the
// learning test:
//   - MakeScenarioSet builds a prepared scenario set (train, held-out starts, held-out maps);
//   - MakeTrainingFeed gives a process's training scenarios (library or stream);
//   - DqnTrainConfigOf picks the learner's sections out of the config tree.
#pragma once

#include <time.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "app/app_config.h"
#include "common/run_dir.h"
#include "learner/trainer.h"
#include "planner/scenario_generator.h"
#include "planner/scenario_stream.h"
#include "report/set_cache.h"
#include "report/tiers.h"
#include "worker/env_batch.h"
#include "worker/oracle.h"
#include "worker/scenario_feed.h"

namespace wingman::app {

inline planner::ScenarioSet ParseScenarioSet(const std::string& name) {
  if (name == "train") return planner::ScenarioSet::kTrain;
  if (name == "validation") return planner::ScenarioSet::kValidation;
  if (name == "held_out") return planner::ScenarioSet::kHeldOut;
  if (name == "held_out_maps") return planner::ScenarioSet::kHeldOutMaps;
  throw ConfigError("scenario set '" + name + "': use train, validation, held_out or held_out_maps");
}

// One set of the library (train, held_out, held_out_maps); throws ConfigError when it is empty
// (e.g. scenarios.held_out = 0).
inline const std::vector<planner::Scenario>& NonEmptySet(planner::ScenarioLibrary& library,
                                                         const std::string& set) {
  const std::vector<planner::Scenario>& scenarios = library.Get(ParseScenarioSet(set));
  if (scenarios.empty()) {
    throw ConfigError("the scenario set '" + set + "' is empty (see the scenarios section)");
  }
  return scenarios;
}

// The prepared scenarios of one set of the config's scenario library (NonEmptySet).
inline std::shared_ptr<const worker::EnvScenarios> MakeScenarioSet(planner::ScenarioLibrary& library,
                                                                   const AppConfig& config,
                                                                   const std::string& set) {
  return worker::MakeEnvScenarios(NonEmptySet(library, set), config.env);
}

// A worker's training scenarios, planned by a library that is gone when this returns, without
// the raw FM² paths (only plots draw them). app/cmd_worker.cpp prepares them for its environments
// and gives the planner's freed memory back (malloc_trim), so a worker keeps only what it flies.
inline std::vector<planner::Scenario> PlanTrainingScenarios(const AppConfig& config) {
  if (config.scenarios.mode != "library") {
    throw ConfigError("scenarios.mode = '" + config.scenarios.mode + "': only a library has a fixed training set");
  }
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  std::vector<planner::Scenario> scenarios = NonEmptySet(library, "train");
  for (auto& s : scenarios) s.slave_raw_path = {};  // only plots (wingman plan, reports) draw it
  return scenarios;
}

// The training environments' options: the env section with the training variation on top.
inline worker::EnvOptions TrainingEnvOptions(const AppConfig& config) {
  return config.randomize.Apply(config.env);
}

// Where a process's training environments get their scenarios (worker/scenario_feed.h):
// scenarios.mode = stream: fresh cities of stream `stream` (one per worker process), planned by a
// background thread; library: the fixed training set of the config's library.
inline std::shared_ptr<worker::ScenarioFeed> MakeTrainingFeed(const AppConfig& config, uint64_t stream) {
  const planner::ScenarioOptions options = ScenarioOptionsOf(config);
  const worker::EnvOptions env = TrainingEnvOptions(config);
  if (options.mode == "library") {
    planner::ScenarioLibrary library(options, config.seed);
    return std::make_shared<worker::ScenarioFeed>(worker::MakeEnvScenarios(NonEmptySet(library, "train"), env));
  }
  const uint64_t seed = config.seed;
  return std::make_shared<worker::ScenarioFeed>(
      [options, seed, stream](uint64_t k) { return planner::PlanStreamCity(options, seed, stream, k); }, env,
      options.stream_window, options.stream_refresh_steps, options.stream_wait);
}

// Where the planned evaluation sets are kept (eval.set_cache; empty: planned every time).
inline std::filesystem::path SetCacheDirOf(const AppConfig& config) {
  return config.eval.set_cache ? report::SetCache::DefaultDir() : std::filesystem::path{};
}

// The test tiers' request for this config: its scenario options, env section and seed.
inline report::TierRequest TierRequestOf(const AppConfig& config, int64_t episodes = 1000) {
  report::TierRequest r;
  r.scenarios = ScenarioOptionsOf(config);
  r.env = config.env;
  r.seed = config.seed;
  r.episodes = episodes;
  r.set_cache = SetCacheDirOf(config);
  return r;
}

// The configured test tiers (eval.tiers) of a run's final checkpoint: a JSON array, empty when
// none are configured.
inline nlohmann::json RunTestTiers(const AppConfig& config, const std::filesystem::path& checkpoint) {
  const std::vector<std::string> tiers = report::ResolveTiers(config.eval.tiers, ScenarioOptionsOf(config));
  if (tiers.empty() || checkpoint.empty()) return nlohmann::json::array();
  return report::EvaluateCheckpointTiers(checkpoint, TierRequestOf(config, config.eval.episodes), tiers,
                                         config.eval.envs);
}

// The scenario stream's figures for summary.json (zeros for a fixed set).
inline nlohmann::json FeedJson(const worker::ScenarioFeed& feed) {
  const worker::FeedStats s = feed.stats();
  return {{"streaming", feed.streaming()}, {"cities", s.cities},   {"scenarios", s.scenarios},
          {"plan_s", s.plan_s},            {"plan_cpu_s", s.plan_cpu_s},
          {"wait_s", s.wait_s},            {"windows", s.windows},
          {"skipped_refreshes", s.skipped}};
}

// A worker's closing line on its scenario stream: cities planned, and the CPU planning took
// against the whole process' (the stream's cost to acting on a busy machine).
inline void LogFeed(uint32_t worker_id, const worker::ScenarioFeed& feed) {
  if (!feed.streaming()) return;
  const worker::FeedStats s = feed.stats();
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  const double process_cpu_s = static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  spdlog::info(
      "worker {} stream: {} cities ({} scenarios), planning {:.1f} s CPU of the process' {:.1f} s "
      "({:.1f}%), {} refreshes skipped (no new city ready), {:.1f} s waited",
      worker_id, s.cities, s.scenarios, s.plan_cpu_s, process_cpu_s,
      process_cpu_s > 0 ? 100.0 * s.plan_cpu_s / process_cpu_s : 0.0, s.skipped, s.wait_s);
}

// A summary.json's record of the test tiers flown with `checkpoint`.
inline void AddTestTiers(const RunDir& dir, const nlohmann::json& tiers,
                         const std::filesystem::path& checkpoint, nlohmann::json* summary) {
  (*summary)["test_tiers"] = tiers;
  (*summary)["test_tiers_checkpoint"] = std::filesystem::relative(checkpoint, dir.root()).string();
}

// Flies the configured test tiers with `checkpoint` and adds them to the run's summary.json as
// `test_tiers` (also written alone to test_tiers.json). Returns them (empty: none configured).
inline nlohmann::json WriteTestTiers(const AppConfig& config, const RunDir& dir,
                                     const std::filesystem::path& checkpoint) {
  const nlohmann::json tiers = RunTestTiers(config, checkpoint);
  if (tiers.empty()) return tiers;
  WriteFileAtomic(dir.root() / "test_tiers.json", tiers.dump(2) + "\n");
  nlohmann::json summary = nlohmann::json::object();
  if (std::filesystem::exists(dir.summary_file())) {
    std::ifstream in(dir.summary_file());
    summary = nlohmann::json::parse(in, nullptr, false);
    if (!summary.is_object()) summary = nlohmann::json::object();
  }
  AddTestTiers(dir, tiers, checkpoint, &summary);
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  return tiers;
}

// The evaluation scenarios: config.eval.set, spread evenly (planner::EvenlySpread) to
// config.eval.episodes when that is fewer than the set holds, so that a short periodic evaluation
// covers every conflict place instead of the set's first place only.
// The validation set keeps its avoidable scenarios only (worker::KeepAvoidable), as the test tiers do.
inline std::shared_ptr<const worker::EnvScenarios> MakeEvalScenarioSet(planner::ScenarioLibrary& library,
                                                                       const AppConfig& config) {
  if (config.eval.set != "validation") {
    return worker::MakeEnvScenarios(planner::EvenlySpread(NonEmptySet(library, config.eval.set), config.eval.episodes),
                                    config.env);
  }
  const std::vector<planner::Scenario> set = report::AvoidableValidation(library, config.env, SetCacheDirOf(config));
  if (set.empty()) throw ConfigError("the scenario set 'validation' is empty (see the scenarios section)");
  return worker::MakeEnvScenarios(planner::EvenlySpread(set, config.eval.episodes), config.env);
}

// A learner process that has written its result keeps its DDS participant until `stop` (SIGTERM:
// `wingman launch` stops the workers first) or `seconds` pass. Fast DDS 2.9.1 can deadlock a
// worker whose reliable writer is blocked on a full history when the learner's reader leaves
// (StatefulWriter::matched_reader_remove against DataWriterImpl::write, a lock-order inversion
// fixed upstream later), so the learner leaves last.
inline void LingerUntilStopped(double seconds, const std::atomic<bool>& stop) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop.load(std::memory_order_relaxed) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

inline learner::DqnTrainConfig DqnTrainConfigOf(const AppConfig& config) {
  learner::DqnTrainConfig c;
  c.network = config.network;
  c.dqn = config.dqn;
  c.replay = config.replay;
  c.exploration = config.explore;
  c.train = config.train;
  c.eval = config.eval;
  return c;
}

}  // namespace wingman::app
