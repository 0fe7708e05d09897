// `wingman report RUN_DIRS... [--out report/] [--title TEXT]`
// Renders the comparison report from existing run folders alone (report/report.h): index.html
// (self-contained), summary.md, figures/*.svg (gnuplot) and report.json. A RUN_DIR may also be a
// folder of run folders (e.g. runs/ or report/runs/ of `wingman compare`).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "app/command.h"
#include "report/report.h"
#include "report/run_folders.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  ConfigArgs config;
  std::vector<std::string> dirs;
  std::string out;
  std::string title;
};

int RunReport(const ReportArgs& args, const std::string& command_line) {
  std::vector<std::string> extra;
  if (!args.out.empty()) extra.push_back("report.out=" + args.out);
  if (!args.title.empty()) extra.push_back("report.title=\"" + args.title + "\"");
  AppConfig config = ResolveAppConfig(args.config, extra);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (args.dirs.empty()) throw ConfigError("wingman report: give at least one run folder");
  const std::vector<report::RunData> runs = report::LoadRunFolders(args.dirs);
  report::ReportOptions options;
  options.out_dir = config.report.out;
  options.title = config.report.title;
  options.command = command_line;
  const report::ReportResult r = report::WriteReport(runs, options);
  for (const std::string& s : r.skipped) spdlog::info("not drawn: {}", s);
  std::cout << "report of " << runs.size() << " runs in " << r.rows.size() << " groups: "
            << (fs::path(options.out_dir) / "index.html").string() << " (" << r.figures.size()
            << " figures)\n";
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<ReportArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("dirs", args->dirs, "run folders, or folders of run folders");
  cmd.add_option("--out", args->out, "output folder (sets report.out; default report)");
  cmd.add_option("--title", args->title, "title (sets report.title)");
  return [args] {
    std::string line = "wingman report";
    for (const auto& d : args->dirs) line += " " + d;
    if (!args->out.empty()) line += " --out " + args->out;
    return RunReport(*args, line);
  };
}

}  // namespace

WINGMAN_COMMAND(report, "report", "render the comparison report (HTML, Markdown, SVG) from run folders",
                90, Setup);

}  // namespace wingman::app
