// `wingman eval --checkpoint PATH [--episodes N] [--scenarios SET] [--envs E] [--out DIR] [--json]`
// Flies the greedy policy of a checkpoint (a Q network or an actor-critic) once over each scenario
// of an evaluation set (report/evaluation.h) and prints the outcome counts as a table, or with
// --json one object: episodes, goal, collision_building, collision_master, out_of_map, timeout,
// success_rate, mean_return, min_separation, mean_min_separation, path_length, fm2_path_length,
// path_length_ratio (flown against the smoothed FM² path, over goal episodes), by_place, set,
// checkpoint, architecture, examples (one flight per conflict place, without the path points).
//
// SET: validation (default: the validation maps, eval.set), held-out (the held-out starts on the
// training maps), unseen-maps (scenarios on the held-out maps), near-start | middle | near-goal
// (the held-out starts of one conflict place). `--tier T1..T8|all [--map SPEC]` flies test tiers
// instead (report/tiers.h), one JSON object per tier with --json. `--set` stays what it is for every command (a config override
// key=value); a `--set` value without '=' that names a set is taken as --scenarios, so the
// issue's `wingman eval --set held-out` works too. With --out DIR it also writes DIR/<SET>.json
// (with the example paths) and DIR/<SET>-<place>.svg, as `wingman compare` does in RUN/eval/.
//
// A checkpoint inside a run folder (RUN/checkpoints/x.wnet) is evaluated with that run's
// config.yaml unless --config is given, so the environment matches the one it was trained on.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/command.h"
#include "report/run_eval.h"
#include "learner/nn/checkpoint.h"
#include "report/eval_tables.h"
#include "report/evaluation.h"
#include "report/tiers.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  ConfigArgs config;
  std::string checkpoint;
  std::string tier;                // T1 .. T8 | all
  std::vector<std::string> maps;   // extra T4 maps
  std::string scenarios;
  std::string out;
  int64_t episodes = 0;
  int envs = 0;
  bool json = false;
  bool oracle = false;             // also fly the oracle baseline
};

bool IsSetName(const std::string& s) {
  const auto& names = report::EvalSetNames();
  return std::find(names.begin(), names.end(), s) != names.end();
}

std::string SetNames() {
  std::string all;
  for (const auto& n : report::EvalSetNames()) all += (all.empty() ? "" : ", ") + n;
  return all;
}

// The evaluation set: --scenarios, or a bare `--set NAME`, or the config's eval.set. Removes the
// bare names from `config->sets` (they are not config overrides).
std::string PickSet(const EvalArgs& args, ConfigArgs* config) {
  std::string set = args.scenarios;
  std::vector<std::string> overrides;
  for (const std::string& s : config->sets) {
    if (s.find('=') != std::string::npos) {
      overrides.push_back(s);
      continue;
    }
    if (!IsSetName(s)) {
      throw ConfigError("--set '" + s + "': neither a config override key=value nor an evaluation set (" +
                        SetNames() + ")");
    }
    if (!set.empty() && set != s) {
      throw ConfigError("--set '" + s + "' and --scenarios '" + set + "' name two evaluation sets");
    }
    set = s;
  }
  config->sets = overrides;
  if (!set.empty() && !IsSetName(set)) {
    throw ConfigError("--scenarios '" + set + "': use one of " + SetNames());
  }
  return set;
}

// `--tier`: builds the tiers for the checkpoint's run config and flies them (report/tiers.h).
int RunTiers(const EvalArgs& args, const AppConfig& config) {
  // Progress lines go to stderr: stdout carries the table or the JSON objects only.
  spdlog::set_default_logger(spdlog::stderr_color_mt("eval"));
  std::vector<std::string> names;
  try {
    names = report::ResolveTiers({args.tier}, ScenarioOptionsOf(config));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("--tier: ") + e.what());
  }
  report::TierRequest request = report::TierRequestOf(config, config.eval.episodes);
  if (args.oracle) request.baselines.push_back("oracle");
  if (!args.maps.empty()) {
    request.maps = report::DefaultT4Maps();
    request.maps.insert(request.maps.end(), args.maps.begin(), args.maps.end());
  }
  nlohmann::json tiers;
  try {
    tiers = report::EvaluateCheckpointTiers(args.checkpoint, request, names, config.eval.envs);
  } catch (const std::invalid_argument& e) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': " + e.what());
  } catch (const learner::nn::CheckpointError& e) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': " + e.what());
  } catch (const planner::MapError& e) {
    throw ConfigError(std::string("--map: ") + e.what());
  }
  for (auto& t : tiers) {
    t["checkpoint"] = args.checkpoint;
    if (args.json) {
      std::cout << t.dump() << std::endl;
    } else {
      report::PrintTierTable(t);
    }
  }
  return kExitOk;
}

int RunEval(const EvalArgs& args) {
  if (!fs::is_regular_file(args.checkpoint)) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': no such file");
  }
  ConfigArgs config_args = args.config;
  std::string set = PickSet(args, &config_args);
  const fs::path run_config = fs::path(args.checkpoint).parent_path().parent_path() / "config.yaml";
  if (config_args.file.empty() && fs::is_regular_file(run_config)) config_args.file = run_config;
  std::vector<std::string> extra;
  if (args.episodes > 0) extra.push_back("eval.episodes=" + std::to_string(args.episodes));
  if (args.envs > 0) extra.push_back("eval.envs=" + std::to_string(args.envs));
  AppConfig config = ResolveAppConfig(config_args, extra);
  if (MaybePrintConfig(config_args, config)) return kExitOk;
  if (!args.tier.empty()) {
    if (!set.empty()) throw ConfigError("--tier and --scenarios name two evaluations: give one");
    return RunTiers(args, config);
  }
  if (!args.maps.empty()) throw ConfigError("--map adds a map to tier T4: use it with --tier T4 or --tier all");
  if (set.empty()) {
    if (config.eval.set == "train") {
      throw ConfigError("eval.set = 'train': `wingman eval` evaluates held-out scenarios only (" +
                        SetNames() + ")");
    }
    set = config.eval.set == "held_out_maps" ? "unseen-maps" : config.eval.set == "validation" ? "validation" : "held-out";
  }

  report::EvalRequest req = report::EvalRequestOf(config);
  req.checkpoint = args.checkpoint;
  req.set = set;
  req.episodes = config.eval.episodes;
  req.envs = config.eval.envs;
  nlohmann::json j;
  try {
    j = report::EvaluateCheckpoint(req, args.out.empty() ? fs::path() : fs::path(args.out));
  } catch (const std::invalid_argument& e) {  // policy and environment do not fit, empty set
    throw ConfigError("--checkpoint '" + args.checkpoint + "': " + e.what());
  } catch (const learner::nn::CheckpointError& e) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': " + e.what());
  }
  if (j["episodes"].get<int64_t>() < config.eval.episodes) {
    std::fprintf(stderr, "note: the %s set has %ld scenarios; each was flown once (asked for %d)\n",
                 set.c_str(), static_cast<long>(j["episodes"].get<int64_t>()), config.eval.episodes);
  }
  if (args.json) {
    for (auto& ex : j["examples"]) {  // the points are in --out DIR/<set>.json
      for (const char* k : {"flown", "master", "planned"}) ex.erase(k);
    }
    std::cout << j.dump() << std::endl;
  } else {
    report::PrintEvalTable(j);
  }
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<EvalArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--checkpoint", args->checkpoint, "network checkpoint (.wnet)")->required();
  cmd.add_option("--episodes", args->episodes,
                 "greedy episodes, at most one per scenario of the set (sets eval.episodes; default 1000)");
  cmd.add_option("--scenarios", args->scenarios,
                 "evaluation set: validation | held-out | unseen-maps | near-start | middle | near-goal "
                 "(also accepted as a bare --set NAME)");
  cmd.add_option("--envs", args->envs, "environments stepped at once (sets eval.envs)");
  cmd.add_option("--tier", args->tier,
                 "test tier T1 .. T8 or all (report/tiers.h): the policy and the straight and avoider "
                 "baselines on the same episodes, one JSON object per tier with --json");
  cmd.add_option("--map", args->maps, "with --tier T4 or all: a map spec added to tier T4 (repeatable)");
  cmd.add_option("--out", args->out, "also write OUT/<set>.json (with example paths) and the example SVGs");
  cmd.add_flag("--json", args->json, "print one JSON object");
  cmd.add_flag("--oracle", args->oracle,
               "with --tier: also fly the oracle (worker/oracle.h), a search that knows the masters' "
               "motion: the fraction of episodes that can be flown to the goal at all");
  return [args] { return RunEval(*args); };
}

}  // namespace

WINGMAN_COMMAND(eval, "eval", "evaluate a checkpoint's greedy policy on held-out scenarios", 60,
                Setup);

}  // namespace wingman::app
