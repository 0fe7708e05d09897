// `wingman eval --checkpoint PATH [--episodes 1000] [--json]`
// Runs the greedy policy of a network checkpoint on the held-out starts (eval.set) and prints the
// outcome counts; with --json one object: episodes, goal, collision_building, collision_master,
// out_of_map, timeout, success_rate, mean_return, min_separation, set, checkpoint.
// A checkpoint inside a run folder (RUN/checkpoints/x.wnet) is evaluated with that run's
// config.yaml unless --config is given, so the environment matches the one it was trained on.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/command.h"
#include "app/learner_env.h"
#include "learner/on_policy_trainer.h"
#include "learner/nn/checkpoint.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  ConfigArgs config;
  std::string checkpoint;
  int64_t episodes = 0;
  bool json = false;
};

int RunEval(const EvalArgs& args) {
  if (!fs::is_regular_file(args.checkpoint)) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': no such file");
  }
  ConfigArgs config_args = args.config;
  const fs::path run_config = fs::path(args.checkpoint).parent_path().parent_path() / "config.yaml";
  if (config_args.file.empty() && fs::is_regular_file(run_config)) config_args.file = run_config;
  std::vector<std::string> extra;
  if (args.episodes > 0) extra.push_back("eval.episodes=" + std::to_string(args.episodes));
  AppConfig config = ResolveAppConfig(config_args, extra);
  if (MaybePrintConfig(config_args, config)) return kExitOk;

  learner::nn::Checkpoint ckpt;
  learner::nn::NetworkSpec spec;
  std::unique_ptr<learner::nn::QNetwork> q_net;
  std::unique_ptr<learner::nn::ActorCritic> policy;  // A2C / A3C / PPO: architecture "ac-v1 ..."
  try {
    ckpt = learner::nn::ReadCheckpoint(args.checkpoint);
    if (ckpt.architecture.rfind("ac-", 0) == 0) {
      policy = std::make_unique<learner::nn::ActorCritic>(
          learner::nn::ActorCriticSpec::Parse(ckpt.architecture));
      policy->SetParameters(ckpt.params);
      spec.obs_dim = policy->spec().obs_dim;
      spec.num_actions = policy->spec().num_actions;
    } else {
      spec = learner::nn::NetworkSpec::Parse(ckpt.architecture);
      q_net = std::make_unique<learner::nn::QNetwork>(spec);
      q_net->SetParameters(ckpt.params);
    }
  } catch (const std::exception& e) {
    throw ConfigError(std::string("--checkpoint: ") + e.what());
  }

  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto set = MakeScenarioSet(library, config, config.eval.set);
  if (set->obs_dim() != spec.obs_dim || spec.num_actions != worker::kNumActions) {
    throw ConfigError("--checkpoint '" + args.checkpoint + "': the network '" + ckpt.architecture +
                      "' takes " + std::to_string(spec.obs_dim) + " observations and has " +
                      std::to_string(spec.num_actions) + " actions; env.observation = '" +
                      config.env.observation + "' gives " + std::to_string(set->obs_dim()) +
                      " observations and " + std::to_string(worker::kNumActions) + " actions");
  }
  const int envs = static_cast<int>(std::min<int64_t>(config.eval.envs, config.eval.episodes));
  WorkerVecEnv env(set, envs, config.seed + 1000003, worker::ScenarioOrder::kCycle);
  const learner::EvalResult r = policy
                                    ? learner::EvaluatePolicy(*policy, env, config.eval.episodes)
                                    : learner::Evaluate(*q_net, env, config.eval.episodes);

  nlohmann::json j = r.ToJson();
  j["set"] = config.eval.set;
  j["checkpoint"] = args.checkpoint;
  if (args.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("%s on %ld %s episodes: goal %ld, collision_building %ld, collision_master %ld, "
                "out_of_map %ld, timeout %ld; success rate %.3f, mean return %.2f\n",
                args.checkpoint.c_str(), static_cast<long>(r.episodes), config.eval.set.c_str(),
                static_cast<long>(r.outcomes[1]), static_cast<long>(r.outcomes[2]),
                static_cast<long>(r.outcomes[3]), static_cast<long>(r.outcomes[4]),
                static_cast<long>(r.outcomes[5]), r.success_rate(), r.mean_return);
  }
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<EvalArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--checkpoint", args->checkpoint, "network checkpoint (.wnet)")->required();
  cmd.add_option("--episodes", args->episodes, "greedy episodes (sets eval.episodes; default 1000)");
  cmd.add_flag("--json", args->json, "print one JSON object");
  return [args] { return RunEval(*args); };
}

}  // namespace

WINGMAN_COMMAND(eval, "eval", "evaluate a checkpoint's greedy policy on the held-out starts", 60,
                Setup);

}  // namespace wingman::app
