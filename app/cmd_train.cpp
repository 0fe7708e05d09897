// `wingman train --algo dqn|ddqn|dueling|a2c|a3c|ppo --transport inproc [--budget STEPS] [--envs E]`
// Trains in one process, no DDS, and writes a run folder (report/train_command.h). Prints a
// progress line (steps/s, updates/s, episodes, success rate).
#include <memory>

#include "app/command.h"
#include "report/train_command.h"

namespace wingman::app {
namespace {

struct TrainArgs {
  ConfigArgs config;
  std::string algo;
  std::string transport = "inproc";
  int64_t budget = 0;
  int envs = 0;
  std::string memory;  // on-policy family: none | lstm
};

int RunTrain(const TrainArgs& args) {
  std::vector<std::string> extra;
  if (!args.algo.empty()) extra.push_back("train.algo=" + args.algo);
  if (args.budget > 0) extra.push_back("train.budget=" + std::to_string(args.budget));
  if (args.envs > 0) extra.push_back("train.envs=" + std::to_string(args.envs));
  if (!args.memory.empty()) {
    extra.push_back("a3c.network.memory=" + args.memory);
    extra.push_back("ppo.network.memory=" + args.memory);
  }
  AppConfig config = ResolveAppConfig(args.config, extra);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  report::RunTrainCommand({std::move(config), args.transport});
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<TrainArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algo", args->algo, "dqn | ddqn | dueling | a2c | a3c | ppo (sets train.algo)")
      ->check(CLI::IsMember({"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"}));
  cmd.add_option("--memory", args->memory,
                 "a2c/a3c/ppo: none | lstm (sets a3c.network.memory and ppo.network.memory)")
      ->check(CLI::IsMember({"none", "lstm"}));
  cmd.add_option("--transport", args->transport, "inproc: environments and learner in one process");
  cmd.add_option("--budget", args->budget, "environment steps (sets train.budget)");
  cmd.add_option("--envs", args->envs, "environments stepped at once (sets train.envs)");
  return [args] { return RunTrain(*args); };
}

}  // namespace

WINGMAN_COMMAND(train, "train", "train the DQN family in one process (no DDS); writes a run folder",
                50, Setup);

}  // namespace wingman::app
