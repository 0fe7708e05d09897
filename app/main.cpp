// build/wingman: the single Wingman program. Sub-commands register themselves (app/cmd_*.cpp).
// The same main() also builds build/wingman-worker, the worker sub-command alone (app/CMakeLists.txt).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <map>

#include "app/command.h"
#include "common/run_dir.h"
#include "wingman/version.h"

namespace wingman::app {
namespace {

struct Entry {
  std::string name;
  std::string help;
  int order;
  CommandSetup setup;
};

std::vector<Entry>& Registry() {
  static std::vector<Entry> registry;
  return registry;
}

}  // namespace

std::vector<std::string>& ProgramArguments() {
  static std::vector<std::string> args;
  return args;
}

CommandRegistrar::CommandRegistrar(const char* name, const char* help, int order,
                                   CommandSetup setup) {
  Registry().push_back({name, help, order, std::move(setup)});
}

void AddConfigOptions(CLI::App& cmd, ConfigArgs& args) {
  cmd.add_option("--config", args.file, "YAML config file (overrides the built-in defaults)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--set", args.sets, "override one config key: --set key.path=value (repeatable)")
      ->take_all();
  cmd.add_flag("--print-config", args.print, "print the resolved config (with docs) and exit");
}

AppConfig ResolveAppConfig(const ConfigArgs& args, const std::vector<std::string>& extra_sets) {
  std::vector<std::string> sets = args.sets;
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  AppConfig config = ResolveConfig<AppConfig>(args.file, sets);
  if (config.train.budget == 0) config.train.budget = learner::DefaultBudget(config.train.algo);
  return config;
}

bool MaybePrintConfig(const ConfigArgs& args, AppConfig& config) {
  if (!args.print) return false;
  std::cout << PrintConfig(config);
  return true;
}

}  // namespace wingman::app

int main(int argc, char** argv) {
  using namespace wingman::app;
  ProgramArguments().assign(argv, argv + argc);
  CLI::App app{"Wingman: train UAVs to dodge nearby UAVs with deep reinforcement learning"};
  app.set_version_flag("--version", std::string("wingman ") + wingman::kVersion);
  app.require_subcommand(1);

  auto entries = Registry();
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  CommandRun run;
  for (auto& e : entries) {
    CLI::App* cmd = app.add_subcommand(e.name, e.help);
    auto fn = std::make_shared<CommandRun>(e.setup(*cmd));
    cmd->callback([fn, &run] { run = *fn; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  if (!run) return kExitBadInput;
  try {
    return run();
  } catch (const wingman::ConfigError& e) {
    std::cerr << "wingman: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "wingman: error: " << e.what() << "\n";
    return kExitFailure;
  }
}
