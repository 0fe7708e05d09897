// `wingman export --csv RUN_DIR [--out FILE]`
// Writes the run's metrics.jsonl as CSV (common/metrics_csv.h) to FILE, or to stdout. Malformed
// lines are reported on stderr with file and line number, skipped and counted; a missing run
// folder or metrics.jsonl is bad input (exit 2).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/command.h"
#include "common/metrics_csv.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string csv;  // run folder
  std::string out;  // empty: stdout
};

int RunExport(const ExportArgs& args) {
  MetricsCsvSummary summary;
  try {
    if (args.out.empty()) {
      summary = WriteMetricsCsv(args.csv, std::cout);
      std::cout.flush();
    } else {
      // Into a temporary beside FILE, renamed at the end: a missing run folder leaves no empty
      // FILE behind, and a reader never sees half a table.
      const fs::path tmp = args.out + ".tmp";
      {
        std::ofstream out(tmp);
        if (!out) throw ConfigError("--out " + args.out + ": cannot write " + tmp.string());
        try {
          summary = WriteMetricsCsv(args.csv, out);
        } catch (...) {
          out.close();
          fs::remove(tmp);
          throw;
        }
        if (!out.flush()) throw std::runtime_error("writing " + tmp.string() + " failed");
      }
      fs::rename(tmp, args.out);
    }
  } catch (const MetricsFileError& e) {
    throw ConfigError(e.what());
  }
  for (const std::string& p : summary.problems) std::cerr << "wingman export: " << p << "\n";
  if (summary.malformed > static_cast<int64_t>(summary.problems.size())) {
    std::cerr << "wingman export: ... and "
              << summary.malformed - static_cast<int64_t>(summary.problems.size())
              << " more malformed lines\n";
  }
  std::cerr << "wingman export: " << summary.rows << " records, " << summary.columns.size()
            << " columns" << (args.out.empty() ? "" : " to " + args.out);
  if (summary.malformed > 0) std::cerr << "; " << summary.malformed << " malformed lines skipped";
  std::cerr << "\n";
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<ExportArgs>();
  cmd.add_option("--csv", args->csv, "run folder whose metrics.jsonl to write as CSV")->required();
  cmd.add_option("--out", args->out, "output file (default: stdout)");
  return [args] { return RunExport(*args); };
}

}  // namespace

WINGMAN_COMMAND(export_csv, "export", "write a run's metrics as CSV", 95, Setup);

}  // namespace wingman::app
