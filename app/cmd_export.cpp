// `wingman export --csv RUN_DIR [--out FILE]`
// Writes the run's metrics.jsonl as CSV (common/metrics_csv.h) to FILE, or to stdout. Malformed
// lines are reported on stderr with file and line number, skipped and counted; a missing run
// folder or metrics.jsonl is bad input (exit 2).
//
// `wingman export --onnx CHECKPOINT.wnet --out FILE.onnx`
// `wingman export --torch CHECKPOINT.wnet --out FILE.py`
// Writes a feed-forward checkpoint as an ONNX model or as a PyTorch module file plus its weights
// (FILE.bin beside FILE.py), export/policy_export.h. A bad or recurrent checkpoint is bad input.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/command.h"
#include "common/metrics_csv.h"
#include "common/run_dir.h"
#include "export/policy_export.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string csv;    // run folder
  std::string onnx;   // checkpoint
  std::string torch;  // checkpoint
  std::string out;    // empty: stdout (CSV only)
};

// --onnx / --torch: the checkpoint as a model file (and the weights beside a .py).
int RunPolicyExport(const std::string& checkpoint, bool onnx, const std::string& out) {
  const char* flag = onnx ? "--onnx" : "--torch";
  if (out.empty()) throw ConfigError(std::string(flag) + " needs --out FILE");
  if (!onnx && fs::path(out).extension() != ".py") {
    throw ConfigError("--out '" + out + "': --torch writes a Python module, name it FILE.py");
  }
  if (!fs::is_regular_file(checkpoint))
    throw ConfigError(std::string(flag) + " '" + checkpoint + "': no such file");
  exporter::ExportedNet net;
  try {
    net = exporter::ReadExportedNet(learner::nn::ReadCheckpoint(checkpoint));
  } catch (const learner::nn::CheckpointError& e) {
    throw ConfigError(std::string(flag) + " '" + checkpoint + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string(flag) + " '" + checkpoint + "': " + e.what());
  }
  const std::string source = fs::path(checkpoint).filename().string();
  if (onnx) {
    WriteFileAtomic(out, exporter::EncodeOnnx(net, source));
    std::cerr << "wingman export: " << net.architecture << " as ONNX (opset 13) to " << out << "\n";
    return kExitOk;
  }
  const fs::path weights = fs::path(out).replace_extension(".bin");
  WriteFileAtomic(weights, exporter::TorchWeights(net));
  WriteFileAtomic(out, exporter::TorchModuleSource(net, source, weights.filename().string()));
  std::cerr << "wingman export: " << net.architecture << " as a PyTorch module to " << out
            << " (weights " << weights.string() << ")\n";
  return kExitOk;
}

int RunExport(const ExportArgs& args) {
  const int given = !args.csv.empty() + !args.onnx.empty() + !args.torch.empty();
  if (given != 1)
    throw ConfigError("wingman export: give exactly one of --csv RUN, --onnx CKPT, --torch CKPT");
  if (!args.onnx.empty()) return RunPolicyExport(args.onnx, true, args.out);
  if (!args.torch.empty()) return RunPolicyExport(args.torch, false, args.out);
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
  cmd.add_option("--csv", args->csv, "run folder whose metrics.jsonl to write as CSV");
  cmd.add_option("--onnx", args->onnx,
                 "checkpoint (.wnet) to write as an ONNX model (--out FILE.onnx)");
  cmd.add_option(
      "--torch", args->torch,
      "checkpoint (.wnet) to write as a PyTorch module (--out FILE.py, weights in FILE.bin)");
  cmd.add_option("--out", args->out, "output file (CSV default: stdout)");
  return [args] { return RunExport(*args); };
}

}  // namespace

WINGMAN_COMMAND(export_csv, "export",
                "write a run's metrics as CSV, or a checkpoint as ONNX or PyTorch", 95, Setup);

}  // namespace wingman::app
