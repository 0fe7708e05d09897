#include "common/metrics_csv.h"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "common/metrics_record.h"

namespace wingman {
namespace {

namespace fs = std::filesystem;

// RFC 4180: a field with a comma, a quote or a line break is quoted, quotes doubled.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string NumberText(const nlohmann::json& record, const char* key) {
  auto it = record.find(key);
  return it != record.end() && it->is_number() ? it->dump() : "";
}

struct Row {
  std::string kind, env_steps, wall_s;
  std::map<std::string, std::string> cells;  // column -> number text
};

std::string Describe(const nlohmann::json& j) {
  if (j.is_array()) return "an array";
  if (j.is_string()) return "a string";
  if (j.is_number()) return "a number";
  if (j.is_boolean()) return "a boolean";
  return "null";
}

}  // namespace

MetricsCsvSummary WriteMetricsCsv(const fs::path& run_dir, std::ostream& out) {
  if (!fs::is_directory(run_dir)) {
    throw MetricsFileError("'" + run_dir.string() + "' is not a run folder (" +
                           (fs::exists(run_dir) ? "not a folder" : "no such folder") + ")");
  }
  const fs::path file = run_dir / "metrics.jsonl";
  std::ifstream in(file);
  if (!in) throw MetricsFileError("'" + run_dir.string() + "' has no readable metrics.jsonl");

  MetricsCsvSummary summary;
  std::vector<Row> rows;
  std::vector<std::string> extra;  // scalar columns in order of first appearance
  std::set<std::string> known;     // ... and as a set
  auto problem = [&](int64_t line_no, const std::string& what) {
    ++summary.malformed;
    if (summary.problems.size() < MetricsCsvSummary::kMaxProblems) {
      summary.problems.push_back(file.string() + ":" + std::to_string(line_no) + ": " + what);
    }
  };
  std::string line;
  for (int64_t line_no = 1; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json record;
    try {
      record = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      problem(line_no, std::string("not JSON (") + e.what() + ")");
      continue;
    }
    if (!record.is_object()) {
      problem(line_no, "not a JSON object (" + Describe(record) + ")");
      continue;
    }
    Row row{RecordKind(record), NumberText(record, "env_steps"), NumberText(record, "wall_s"), {}};
    for (const RecordScalar& s : RecordScalars(record)) {
      if (s.name == "env_steps" || s.name == "wall_s") continue;
      if (known.insert(s.name).second) extra.push_back(s.name);
      row.cells[s.name] = s.value.dump();
    }
    rows.push_back(std::move(row));
  }

  summary.columns = {"kind", "env_steps", "wall_s"};
  summary.columns.insert(summary.columns.end(), extra.begin(), extra.end());
  for (size_t c = 0; c < summary.columns.size(); ++c) {
    out << (c ? "," : "") << CsvField(summary.columns[c]);
  }
  out << "\n";
  for (const Row& row : rows) {
    out << CsvField(row.kind) << "," << row.env_steps << "," << row.wall_s;
    for (const std::string& name : extra) {
      auto it = row.cells.find(name);
      out << "," << (it == row.cells.end() ? "" : it->second);
    }
    out << "\n";
  }
  summary.rows = static_cast<int64_t>(rows.size());
  return summary;
}

}  // namespace wingman
