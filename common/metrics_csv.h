// A run's metrics.jsonl as CSV, for spreadsheets and plotting scripts (`wingman export --csv`).
//
// One row per record; columns kind, env_steps, wall_s, then every other scalar of any record
// (common/metrics_record.h: numeric fields, nested objects flattened with '/') in the order the
// scalars first appear; a cell is empty where its record has no such field. Numbers are printed as
// metrics.jsonl has them (integers exact, doubles in the shortest form that reads back the same).
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace wingman {

// The run folder or its metrics.jsonl cannot be read.
class MetricsFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MetricsCsvSummary {
  int64_t rows = 0;       // records written
  int64_t malformed = 0;  // lines skipped: not JSON, or not a JSON object
  // "FILE:LINE: what is wrong", for the first kMaxProblems malformed lines.
  std::vector<std::string> problems;
  std::vector<std::string> columns;  // the header, in order
  static constexpr int kMaxProblems = 20;
};

// Writes the CSV of `run_dir`/metrics.jsonl to `out`. Blank lines are skipped silently; malformed
// lines are skipped and reported in the summary. Throws MetricsFileError when `run_dir` is not a
// folder or has no readable metrics.jsonl.
MetricsCsvSummary WriteMetricsCsv(const std::filesystem::path& run_dir, std::ostream& out);

}  // namespace wingman
