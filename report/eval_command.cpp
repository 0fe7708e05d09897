#include "report/eval_command.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "learner/nn/checkpoint.h"
#include "planner/maps.h"
#include "report/eval_tables.h"
#include "report/evaluation.h"
#include "report/run_eval.h"
#include "report/tiers.h"

namespace wingman::report {
namespace {

namespace fs = std::filesystem;

bool IsSetName(const std::string& s) {
  const auto& names = EvalSetNames();
  return std::find(names.begin(), names.end(), s) != names.end();
}

std::string SetNames() {
  std::string all;
  for (const auto& n : EvalSetNames()) all += (all.empty() ? "" : ", ") + n;
  return all;
}

ConfigError CheckpointError(const std::string& checkpoint, const char* what) {
  return ConfigError("--checkpoint '" + checkpoint + "': " + what);
}

// The test tiers for the checkpoint's run config (report/tiers.h), one result per tier.
std::vector<nlohmann::json> FlyTiers(const EvalCommandRequest& r) {
  // Progress lines go to stderr: stdout carries the tables or the JSON objects only.
  spdlog::set_default_logger(spdlog::stderr_color_mt("eval"));
  std::vector<std::string> names;
  try {
    names = ResolveTiers({r.tier}, ScenarioOptionsOf(r.config));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("--tier: ") + e.what());
  }
  TierRequest request = TierRequestOf(r.config, r.config.eval.episodes);
  if (r.oracle) request.baselines.push_back("oracle");
  if (!r.maps.empty()) {
    request.maps = DefaultT4Maps();
    request.maps.insert(request.maps.end(), r.maps.begin(), r.maps.end());
  }
  nlohmann::json tiers;
  try {
    tiers = EvaluateCheckpointTiers(r.checkpoint, request, names, r.config.eval.envs);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(r.checkpoint, e.what());
  } catch (const learner::nn::CheckpointError& e) {
    throw CheckpointError(r.checkpoint, e.what());
  } catch (const planner::MapError& e) {
    throw ConfigError(std::string("--map: ") + e.what());
  }
  std::vector<nlohmann::json> out;
  for (auto& t : tiers) {
    t["checkpoint"] = r.checkpoint;
    out.push_back(t);
  }
  return out;
}

// The checkpoint over the scenarios of `set`, written to r.out when given.
nlohmann::json FlySet(const EvalCommandRequest& r, const std::string& set) {
  EvalRequest req = EvalRequestOf(r.config);
  req.checkpoint = r.checkpoint;
  req.set = set;
  req.episodes = r.config.eval.episodes;
  req.envs = r.config.eval.envs;
  nlohmann::json j;
  try {
    j = EvaluateCheckpoint(req, r.out);
  } catch (const std::invalid_argument& e) {  // policy and environment do not fit, empty set
    throw CheckpointError(r.checkpoint, e.what());
  } catch (const learner::nn::CheckpointError& e) {
    throw CheckpointError(r.checkpoint, e.what());
  }
  const int64_t flown = j["episodes"].get<int64_t>();
  if (flown < r.config.eval.episodes) {
    std::fprintf(stderr, "note: the %s set has %ld scenarios; each was flown once (asked for %d)\n",
                 set.c_str(), static_cast<long>(flown), r.config.eval.episodes);
  }
  return j;
}

}  // namespace

EvalSelection SelectEval(const std::string& checkpoint, const std::string& scenarios,
                         const std::string& config_file, const std::vector<std::string>& sets) {
  if (!fs::is_regular_file(checkpoint)) throw CheckpointError(checkpoint, "no such file");
  EvalSelection s{scenarios, {}, config_file};
  for (const std::string& v : sets) {
    if (v.find('=') != std::string::npos) {
      s.overrides.push_back(v);
      continue;
    }
    if (!IsSetName(v)) {
      throw ConfigError("--set '" + v + "': neither a config override key=value nor an evaluation set (" +
                        SetNames() + ")");
    }
    if (!s.set.empty() && s.set != v) {
      throw ConfigError("--set '" + v + "' and --scenarios '" + s.set + "' name two evaluation sets");
    }
    s.set = v;
  }
  if (!s.set.empty() && !IsSetName(s.set)) {
    throw ConfigError("--scenarios '" + s.set + "': use one of " + SetNames());
  }
  const fs::path run_config = fs::path(checkpoint).parent_path().parent_path() / "config.yaml";
  if (s.config_file.empty() && fs::is_regular_file(run_config)) s.config_file = run_config;
  return s;
}

std::string DefaultEvalSet(const AppConfig& config) {
  const std::string& set = config.eval.set;
  if (set == "train") {
    throw ConfigError("eval.set = 'train': `wingman eval` evaluates held-out scenarios only (" +
                      SetNames() + ")");
  }
  return set == "held_out_maps" ? "unseen-maps" : set == "validation" ? "validation" : "held-out";
}

EvalCommandSummary RunEvalCommand(const EvalCommandRequest& r) {
  EvalCommandSummary summary;
  if (!r.tier.empty()) {
    if (!r.set.empty()) throw ConfigError("--tier and --scenarios name two evaluations: give one");
    summary.tiers = FlyTiers(r);
    for (const nlohmann::json& t : summary.tiers) {
      if (r.json) {
        std::cout << t.dump() << std::endl;
      } else {
        PrintTierTable(t);
      }
    }
    return summary;
  }
  if (!r.maps.empty()) throw ConfigError("--map adds a map to tier T4: use it with --tier T4 or --tier all");
  summary.eval = FlySet(r, r.set.empty() ? DefaultEvalSet(r.config) : r.set);
  if (r.json) {
    nlohmann::json j = summary.eval;
    for (auto& ex : j["examples"]) {  // the points are in OUT/<set>.json
      for (const char* k : {"flown", "master", "planned"}) ex.erase(k);
    }
    std::cout << j.dump() << std::endl;
  } else {
    PrintEvalTable(summary.eval);
  }
  return summary;
}

}  // namespace wingman::report
