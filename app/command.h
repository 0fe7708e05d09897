// The `wingman` command line: each sub-command lives in app/cmd_<name>.cpp and registers itself
// with WINGMAN_COMMAND. A sub-command exists only once it really works.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "common/app_config.h"

namespace wingman::app {

// Exit statuses shared by every sub-command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the job ran and failed (e.g. no path, target not reached)
inline constexpr int kExitBadInput = 2;  // malformed config, map, checkpoint or arguments

// `--config FILE`, `--set key=value` (repeatable) and `--print-config`, on every sub-command.
struct ConfigArgs {
  std::string file;
  std::vector<std::string> sets;
  bool print = false;
};
void AddConfigOptions(CLI::App& cmd, ConfigArgs& args);

// Resolves the config of a sub-command (defaults <- file <- --set, plus the sub-command's own
// flags, given as extra key=value assignments that come after the user's --set).
// Throws ConfigError on bad input.
AppConfig ResolveAppConfig(const ConfigArgs& args, const std::vector<std::string>& extra_sets = {});

// If --print-config was given, prints the resolved config and returns true.
bool MaybePrintConfig(const ConfigArgs& args, AppConfig& config);

// The program's command line as main() received it (argv[0] first).
std::vector<std::string>& ProgramArguments();

// A sub-command: `setup` adds its options to `cmd` and returns the function that runs it.
using CommandRun = std::function<int()>;
using CommandSetup = std::function<CommandRun(CLI::App& cmd)>;

struct CommandRegistrar {
  CommandRegistrar(const char* name, const char* help, int order, CommandSetup setup);
};

}  // namespace wingman::app

#define WINGMAN_COMMAND(ident, name, help, order, setup) \
  static ::wingman::app::CommandRegistrar wingman_command_##ident(name, help, order, setup)
