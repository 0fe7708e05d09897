// `wingman compare --algos dqn,ddqn,dueling,a3c,ppo[,ppo-lstm] --seeds 3 --budget STEPS
//                  --workers N --out report/ [--sweep key=v1,v2,...] [--preset FILE]...`
// Trains and evaluates every algorithm x seed (x sweep value) and writes the comparison report
// (report/compare.h). A single preset's `compare:` section is compare's own config under the
// command line's flags: `wingman compare --preset thesis` runs the thesis' protocol that way (its
// places apart, the three epsilon decays of figs. 6.6-6.7, five seeds).
#include <iostream>

#include "app/command.h"
#include "report/compare.h"

namespace wingman::app {
namespace {

struct CompareArgs {
  ConfigArgs config;
  std::string algos, sweep, out, transport;
  std::vector<std::string> presets;
  int seeds = 0, workers = 0;
  int64_t budget = 0;
};

int RunCompare(const CompareArgs& args, const std::string& command_line) {
  std::vector<std::string> extra;
  if (!args.algos.empty()) {
    std::string list;
    for (const auto& a : report::SplitList(args.algos, ',')) list += (list.empty() ? "" : ",") + a;
    extra.push_back("compare.algos=[" + list + "]");
  }
  if (args.seeds > 0) extra.push_back("compare.seeds=" + std::to_string(args.seeds));
  if (args.budget > 0) extra.push_back("compare.budget=" + std::to_string(args.budget));
  if (args.workers > 0) extra.push_back("compare.workers=" + std::to_string(args.workers));
  if (!args.transport.empty()) extra.push_back("compare.transport=" + args.transport);
  if (!args.sweep.empty()) extra.push_back("compare.sweep=\"" + args.sweep + "\"");
  if (!args.presets.empty()) {
    std::string list;
    for (const auto& p : args.presets) list += (list.empty() ? "\"" : ",\"") + p + "\"";
    extra.push_back("compare.presets=[" + list + "]");
  }
  if (!args.out.empty()) extra.push_back("report.out=" + args.out);
  if (!args.config.file.empty() && !args.presets.empty()) {
    throw ConfigError("wingman compare: --config and --preset both give a run's config file; "
                      "put the --config settings into the preset or use --set");
  }
  // One preset: its compare section (the protocol it is meant to be run with) is compare's config.
  ConfigArgs own = args.config;
  if (args.presets.size() == 1) own.file = report::PresetFile(args.presets[0]);
  AppConfig c = ResolveAppConfig(own, extra);
  if (MaybePrintConfig(args.config, c)) return kExitOk;
  report::CompareRequest request;
  request.config = std::move(c);
  request.user = {args.config.file, args.config.sets};
  request.command_line = command_line;
  const report::CompareSummary r = report::RunCompare(request);
  std::cout << r.index.string() << ": " << r.report.rows.size() << " groups, " << r.report.figures.size()
            << " figures\n" << r.report.reading;
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<CompareArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algos", args->algos, "comma-separated: dqn,ddqn,dueling,a3c,ppo,ppo-lstm (compare.algos)");
  cmd.add_option("--seeds", args->seeds, "seeds per algorithm (compare.seeds)");
  cmd.add_option("--budget", args->budget, "environment steps per run (compare.budget)");
  cmd.add_option("--workers", args->workers, "worker processes of a DDS run (compare.workers)");
  cmd.add_option("--transport", args->transport, "auto | inproc | dds (compare.transport)");
  cmd.add_option("--sweep", args->sweep, "key=v1,v2,...: every run for each value (compare.sweep)");
  cmd.add_option("--preset", args->presets,
                 "config file or preset name run as an extra row; one preset's compare section is "
                 "compare's config (--preset thesis: the thesis' protocol)");
  cmd.add_option("--out", args->out, "report folder; runs go to OUT/runs (report.out)");
  return [args] {
    std::string line = "wingman compare";
    if (!args->algos.empty()) line += " --algos " + args->algos;
    if (args->seeds) line += " --seeds " + std::to_string(args->seeds);
    if (args->budget) line += " --budget " + std::to_string(args->budget);
    if (args->workers) line += " --workers " + std::to_string(args->workers);
    if (!args->transport.empty()) line += " --transport " + args->transport;
    if (!args->sweep.empty()) line += " --sweep " + args->sweep;
    for (const auto& p : args->presets) line += " --preset " + p;
    if (!args->out.empty()) line += " --out " + args->out;
    return RunCompare(*args, line);
  };
}

}  // namespace

WINGMAN_COMMAND(compare, "compare", "train and evaluate algorithms x seeds, then write the comparison report",
                91, Setup);

}  // namespace wingman::app
