// `wingman eval --checkpoint PATH [--episodes N] [--scenarios SET] [--envs E] [--out DIR] [--json]`
// Evaluates a checkpoint's greedy policy on an evaluation set, or with `--tier T1..T8|all
// [--map SPEC]` on test tiers (report/eval_command.h). `--set` stays a config override key=value,
// as on every command; a bare `--set NAME` that names a set is taken as --scenarios.
#include <memory>

#include "app/command.h"
#include "report/eval_command.h"

namespace wingman::app {
namespace {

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

int RunEval(const EvalArgs& args) {
  const report::EvalSelection selection =
      report::SelectEval(args.checkpoint, args.scenarios, args.config.file, args.config.sets);
  ConfigArgs config_args = args.config;
  config_args.file = selection.config_file;
  config_args.sets = selection.overrides;
  std::vector<std::string> extra;
  if (args.episodes > 0) extra.push_back("eval.episodes=" + std::to_string(args.episodes));
  if (args.envs > 0) extra.push_back("eval.envs=" + std::to_string(args.envs));
  report::EvalCommandRequest request;
  request.config = ResolveAppConfig(config_args, extra);
  if (MaybePrintConfig(config_args, request.config)) return kExitOk;
  request.checkpoint = args.checkpoint;
  request.set = selection.set;
  request.tier = args.tier;
  request.maps = args.maps;
  request.out = args.out;
  request.json = args.json;
  request.oracle = args.oracle;
  report::RunEvalCommand(request);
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
