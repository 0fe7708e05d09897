// The algorithm-comparison report (thesis chapter 6, figures 6.4-6.10): from run folders
// alone it draws the figures, builds the table and a short generated reading, and writes
//
//   <out>/index.html    self-contained and offline: the SVG figures inlined, CSS inline, no JS
//   <out>/summary.md    the table and the reading, figures linked
//   <out>/figures/      every figure as SVG, with its gnuplot script
//   <out>/report.json   the table's numbers (for scripts and tests)
//
// Runs are grouped by label (algorithm or `wingman compare` label), sweep value and transport
// (a label run both in-process and over DDS gives two rows, keys "label (inproc)" and
// "label (dds)"); runs stopped at a wall-clock limit form their own row, key "... (timed out)",
// never averaged with runs that trained their whole budget, and are not ranked. A group's
// success rate carries a 95 % interval: Wilson over the episodes for a single run, Student t over
// the seeds' success rates for several.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "report/run_data.h"
#include "report/stats.h"

namespace wingman::report {

// The thesis' result on its 1000 held-out episodes (section 6.3).
inline constexpr int kThesisGoal = 749;
inline constexpr int kThesisCollision = 251;
inline constexpr double kThesisSuccess = 0.749;

// One test tier of a group (summary.json's test_tiers): the policy's success with its interval
// (Wilson over the episodes for one run, t over the seeds for several) and the avoider's mean
// success on the same episodes.
struct TierCell {
  Interval success;
  double avoider = 0;
  int runs = 0;
};

struct GroupRow {
  std::string key;  // label [+ sweep values]
  std::string label, algo, transport, preset;
  std::vector<std::string> runs;  // folder names
  std::string interval_kind;      // "Wilson (n episodes)" | "t over S seeds" | "" (no evaluation)
  std::optional<Interval> success;
  std::optional<double> collision_rate;  // (collision_building + collision_master) / episodes
  std::optional<double> mean_return, min_separation, path_length_ratio;
  // Mean outcome counts per evaluation (goal, collision_building, collision_master, out_of_map,
  // timeout) and their t half-widths over seeds.
  std::vector<double> outcome_mean, outcome_half;
  int64_t episodes = 0;  // per evaluation
  std::optional<double> steps_to_90, seconds_to_90;  // mean over the runs that reached it
  int reached_90 = 0;
  std::optional<double> env_steps_per_s, updates_per_s, policy_lag;
  std::string lag_note;  // how the lag was obtained
  std::string curve_source;
  std::map<std::string, std::string> sweep;     // the group's sweep values (key -> value)
  std::map<std::string, double> update_stats;  // kUpdateStats: mean over runs of the run means
  int timed_out = 0;                        // runs of the group stopped at a wall-clock limit
  std::optional<double> env_steps, budget;  // mean env steps trained; asked for (compare.json)
  std::map<std::string, TierCell> tiers;    // by tier name (T1 .. T8)
  nlohmann::json ToJson() const;
};

struct ReportOptions {
  std::filesystem::path out_dir = "report";
  std::string title = "Wingman: algorithm comparison";
  std::string command;  // the command line that made the runs / the report (shown in the report)
  std::string notes;    // extra paragraph (e.g. which transport compare used, budgets)
};

struct ReportResult {
  std::vector<GroupRow> rows;  // sorted by success (best first; groups without evaluation last)
  std::vector<std::string> figures;  // files under figures/
  std::vector<std::string> skipped;  // figures not drawn, with the reason
  std::string reading;               // the generated reading (Markdown)
};

// Groups runs, computes the rows (no files written).
std::vector<GroupRow> BuildRows(const std::vector<RunData>& runs);

// The generated reading of the rows: which wins, by what margin, where intervals overlap, how the
// best compares with the thesis' 74.9 % and (if present) the thesis preset with the defaults; for
// a sweep, what each value changes in success, policy lag and the update statistics.
std::string Reading(const std::vector<GroupRow>& rows);

// Writes the whole report. Throws std::runtime_error (e.g. gnuplot missing, folder not writable).
ReportResult WriteReport(const std::vector<RunData>& runs, const ReportOptions& options);

// Formats for the table (shared by the HTML, the Markdown and the tests).
std::string FormatRate(double r);      // "0.749"
std::string FormatInterval(const Interval& i);  // "0.749 [0.721, 0.775]"

}  // namespace wingman::report
