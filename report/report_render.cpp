// WriteReport: the figures (figures.h), index.html and summary.md of report.h.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "common/run_dir.h"
#include "report/figures.h"
#include "report/report.h"

namespace wingman::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Figure {
  std::string file;     // under figures/
  std::string caption;  // what it shows and where the series come from
};

std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}
std::string Opt(const std::optional<double>& v, int digits) { return v ? Fixed(*v, digits) : "n/a"; }
std::string Count(const std::optional<double>& v) {
  if (!v) return "not reached";
  if (*v >= 1e6) return Fixed(*v / 1e6, 2) + " M";
  if (*v >= 1e4) return Fixed(*v / 1e3, 0) + " k";
  return Fixed(*v, 0);
}

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

std::string Base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  const size_t rest = in.size() - i;
  if (rest) {
    uint32_t v = uint8_t(in[i]) << 16;
    if (rest == 2) v |= uint8_t(in[i + 1]) << 8;
    out += {t[v >> 18], t[(v >> 12) & 63], rest == 2 ? t[(v >> 6) & 63] : '=', '='};
  }
  return out;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string Slug(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '_';
  return o;
}

// Runs of each group, in the rows' order.
std::vector<std::vector<const RunData*>> RunsByRow(const std::vector<RunData>& runs,
                                                   const std::vector<GroupRow>& rows) {
  std::vector<std::vector<const RunData*>> out(rows.size());
  for (const RunData& r : runs) {
    for (size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].key == GroupKey(r)) out[i].push_back(&r);
    }
  }
  return out;
}

using SeriesOf = std::function<SeriesXY(const RunData&)>;

// One band per group (mean and 95 % t interval over its runs).
LinePlot Curves(const std::vector<GroupRow>& rows, const std::vector<std::vector<const RunData*>>& by_row,
                const SeriesOf& series, const std::function<bool(const GroupRow&)>& keep,
                std::optional<std::pair<double, double>> clamp = std::nullopt) {
  LinePlot plot;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!keep(rows[i])) continue;
    std::vector<SeriesXY> seeds;
    for (const RunData* r : by_row[i]) seeds.push_back(series(*r));
    const Band band = MeanBand(seeds);
    if (band.x.empty()) continue;
    PlotLine line;
    line.title = rows[i].key + (band.seeds > 1 ? " (" + std::to_string(band.seeds) + " seeds)" : "");
    line.x = band.x;
    line.y = band.mean;
    if (band.seeds > 1) line.lo = band.lo, line.hi = band.hi;
    if (clamp) {  // e.g. a success rate's band stays in [0, 1]
      for (double& v : line.lo) v = std::max(v, clamp->first);
      for (double& v : line.hi) v = std::min(v, clamp->second);
    }
    line.colour = PaletteColour(i);
    plot.lines.push_back(line);
  }
  return plot;
}

SeriesXY LearnerSeries(const RunData& r, std::optional<double> LearnerRow::*field) {
  SeriesXY s;
  for (const LearnerRow& l : r.learner) {
    if (l.*field) s.x.push_back(l.env_steps), s.y.push_back(*(l.*field));
  }
  return s;
}

// Average return: the periodic evaluations' mean return.
SeriesXY ReturnSeries(const RunData& r) {
  SeriesXY s;
  for (const EvalRow& e : r.evals) {
    if (e.mean_return) s.x.push_back(e.env_steps), s.y.push_back(*e.mean_return);
  }
  return s;
}

class FigureSet {
 public:
  FigureSet(fs::path dir, ReportResult* result) : dir_(std::move(dir)), result_(result) {}
  void Line(const std::string& file, LinePlot plot, const std::string& caption) {
    if (plot.lines.empty()) return Skip(file, "no run has the series it needs");
    DrawLinePlot(plot, dir_ / file);
    Add(file, caption);
  }
  void Bars(const std::string& file, const BarPlot& plot, const std::string& caption) {
    if (plot.groups.empty()) return Skip(file, "no run has a held-out evaluation");
    DrawBarPlot(plot, dir_ / file);
    Add(file, caption);
  }
  void Copy(const fs::path& from, const std::string& file, const std::string& caption) {
    fs::copy_file(from, dir_ / file, fs::copy_options::overwrite_existing);
    Add(file, caption);
  }
  void Skip(const std::string& file, const std::string& why) { result_->skipped.push_back(file + ": " + why); }
  const std::vector<Figure>& figures() const { return figures_; }

 private:
  void Add(const std::string& file, const std::string& caption) {
    figures_.push_back({file, caption});
    result_->figures.push_back(file);
  }
  fs::path dir_;
  ReportResult* result_;
  std::vector<Figure> figures_;
};

void DrawAll(const std::vector<RunData>& runs, const std::vector<GroupRow>& rows, FigureSet& figs) {
  const auto by_row = RunsByRow(runs, rows);
  const auto all = [](const GroupRow&) { return true; };
  std::string source = rows.empty() ? "" : rows[0].curve_source;

  const std::pair<double, double> unit{0.0, 1.0};
  LinePlot steps = Curves(rows, by_row, [](const RunData& r) { return SuccessSeries(r, false, nullptr); }, all, unit);
  steps.title = "Learning curves: success rate against environment steps";
  steps.xlabel = "environment steps";
  steps.ylabel = "success rate";
  steps.yrange = {{0.0, 1.0}};
  steps.hlines = {{kThesisSuccess, "thesis 0.749"}};
  figs.Line("curves_env_steps.svg", steps,
            "Learning curves per group: mean and 95 % t interval over seeds, against environment steps. "
            "Series: " + source + ".");
  LinePlot wall = Curves(rows, by_row, [](const RunData& r) { return SuccessSeries(r, true, nullptr); }, all, unit);
  wall.title = "Learning curves: success rate against wall time";
  wall.xlabel = "wall time (s)";
  wall.ylabel = "success rate";
  wall.yrange = {{0.0, 1.0}};
  wall.hlines = steps.hlines;
  figs.Line("curves_wall_time.svg", wall, "The same curves against wall-clock seconds on this machine.");

  const auto dqn_pair = [](const GroupRow& r) { return r.algo == "dqn" || r.algo == "ddqn"; };
  LinePlot q = Curves(rows, by_row, [](const RunData& r) { return LearnerSeries(r, &LearnerRow::q_taken); }, dqn_pair);
  q.title = "Mean Q(s, a) of DQN and Double DQN (thesis fig. 6.4)";
  q.xlabel = "environment steps";
  q.ylabel = "mean Q(s_j, a_j) per metrics window";
  figs.Line("q_dqn_ddqn.svg", q,
            "Fig. 6.4: mean Q of the sampled (s, a) per learner metrics window, DQN against Double DQN "
            "(the overestimation of max-based targets).");

  LinePlot ret = Curves(rows, by_row, [](const RunData& r) { return ReturnSeries(r); }, dqn_pair);
  ret.title = "Average reward of DQN and Double DQN (thesis fig. 6.5)";
  ret.xlabel = "environment steps";
  ret.ylabel = "mean episode return";
  figs.Line("reward_dqn_ddqn.svg", ret, "Fig. 6.5: mean episode return, from held-out evaluations during training.");

  std::set<std::string> sweep_keys;
  for (const RunData& r : runs) {
    for (const auto& [k, v] : r.sweep) sweep_keys.insert(k);
  }
  for (const std::string& key : sweep_keys) {
    const auto swept = [&](const GroupRow& r) { return r.key.find(" " + key + "=") != std::string::npos; };
    LinePlot s = Curves(rows, by_row, [](const RunData& r) { return SuccessSeries(r, false, nullptr); }, swept, unit);
    s.title = "Sweep " + key + ": success rate";
    s.xlabel = "environment steps";
    s.ylabel = "success rate";
    s.yrange = {{0.0, 1.0}};
    figs.Line("sweep_" + Slug(key) + "_success.svg", s,
              "Sweep over " + key + " (thesis fig. 6.6 for epsilon_decay): success rate per value.");
    LinePlot rr = Curves(rows, by_row, [](const RunData& r) { return ReturnSeries(r); }, swept);
    rr.title = "Sweep " + key + ": average reward";
    rr.xlabel = "environment steps";
    rr.ylabel = "mean episode return";
    figs.Line("sweep_" + Slug(key) + "_reward.svg", rr, "Sweep over " + key + ": mean episode return per value.");
    LinePlot eps = Curves(rows, by_row, [](const RunData& r) { return LearnerSeries(r, &LearnerRow::epsilon); }, swept);
    eps.title = "Sweep " + key + ": exploration epsilon";
    eps.xlabel = "environment steps";
    eps.ylabel = "epsilon (eq. 6.8)";
    figs.Line("sweep_" + Slug(key) + "_epsilon.svg", eps,
              "Sweep over " + key + " (thesis fig. 6.7 for epsilon_decay): epsilon over training per value.");
  }

  // Generalisation: the validation curves (what training may look at) with each group's final
  // success on the unseen cities (T3, flown once at the end).
  LinePlot gen = Curves(rows, by_row, [](const RunData& r) { return SuccessSeries(r, false, nullptr); }, all, unit);
  gen.title = "Validation success against environment steps, and the final success on unseen cities (T3)";
  gen.xlabel = "environment steps";
  gen.ylabel = "success rate";
  gen.yrange = {{0.0, 1.0}};
  for (const GroupRow& r : rows) {
    const auto t3 = r.tiers.find("T3");
    if (t3 != r.tiers.end()) gen.hlines.push_back({t3->second.success.centre, "T3 " + r.key});
  }
  if (!gen.hlines.empty()) {
    figs.Line("generalisation_t3.svg", gen,
              "Success on the validation cities during training (series: " + source +
                  ") and, as horizontal lines, each group's success on the ten unseen test cities (tier T3) "
                  "at the end of training.");
  }

  BarPlot bars;
  bars.title = "Outcomes over the held-out episodes (thesis fig. 6.8)";
  bars.ylabel = "episodes (mean over seeds, 95 % t bars)";
  bars.categories = {"goal", "collision building", "collision master", "out of map", "timeout"};
  int64_t episodes = 0;
  for (const GroupRow& r : rows) {
    if (r.outcome_mean.empty()) continue;
    bars.groups.push_back(r.key);
    bars.values.push_back(r.outcome_mean);
    bars.errors.push_back(r.outcome_half);
    episodes = std::max(episodes, r.episodes);
  }
  const double scale = episodes > 0 ? episodes / 1000.0 : 1.0;
  const std::string per = episodes == 1000 ? "" : " (scaled to " + std::to_string(episodes) + " episodes)";
  bars.hlines = {{kThesisGoal * scale, "thesis goal 749/1000" + per},
                 {kThesisCollision * scale, "thesis collision 251/1000" + per}};
  figs.Bars("outcomes.svg", bars,
            "Fig. 6.8: outcome counts per group on the held-out set, with the thesis' 749 goal / 251 "
            "collision episodes as reference lines.");

  // Figs. 6.9, 6.10: one example flight per conflict place, from the best group that flew the
  // place (its first run with examples): the best group's, unless groups ran places apart.
  std::set<std::string> drawn;
  for (size_t i = 0; i < rows.size(); ++i) {
    for (const RunData* r : by_row[i]) {
      auto it = r->eval_sets.find("held-out");
      if (it == r->eval_sets.end() || !it->second.contains("examples")) continue;
      bool any = false;
      for (const json& ex : it->second["examples"]) {
        if (!ex.contains("svg")) continue;
        const fs::path svg = r->dir / "eval" / ex["svg"].get<std::string>();
        const std::string place = ex.value("place", "");
        if (!fs::exists(svg) || drawn.count(place)) continue;
        figs.Copy(svg, "paths_" + Slug(rows[i].key) + "_" + place + ".svg",
                  "Figs. 6.9/6.10: " + rows[i].key + " (" + r->name + "), conflict " + place + ": " +
                      ex.value("outcome", "") + ", flown " + Fixed(ex.value("flown_length", 0.0), 1) +
                      " cells against " + Fixed(ex.value("planned_length", 0.0), 1) +
                      " of the smoothed FM² path; master path in red.");
        drawn.insert(place);
        any = true;
      }
      if (any) break;  // the group's first run with examples
    }
  }
}

std::vector<std::vector<std::string>> TableCells(const std::vector<GroupRow>& rows) {
  std::vector<std::vector<std::string>> t;
  for (const GroupRow& r : rows) {
    t.push_back({r.key, std::to_string(r.runs.size()) + (r.timed_out ? " (" + std::to_string(r.timed_out) + " timed out)" : ""),
                 r.transport,
                 r.success ? FormatInterval(*r.success) : "no evaluation", r.interval_kind,
                 r.collision_rate ? FormatRate(*r.collision_rate) : "n/a",
                 Count(r.steps_to_90) + (r.runs.size() > 1 ? " (" + std::to_string(r.reached_90) + "/" + std::to_string(r.runs.size()) + ")" : ""),
                 r.seconds_to_90 ? Fixed(*r.seconds_to_90, 0) + " s" : "not reached",
                 Opt(r.env_steps_per_s, 0), Opt(r.updates_per_s, 0), Opt(r.policy_lag, 2),
                 Opt(r.mean_return, 1), Opt(r.min_separation, 2), Opt(r.path_length_ratio, 3)});
  }
  return t;
}

const std::vector<std::string> kHeader = {"group", "runs", "transport", "success [95 % CI]", "interval",
                                          "collision rate", "env steps to 90 %", "time to 90 %",
                                          "env steps/s", "updates/s", "policy lag", "mean return",
                                          "min separation", "path / FM² length"};

// The tiers any row has, in tier order.
std::vector<std::string> TierColumns(const std::vector<GroupRow>& rows) {
  std::set<std::string> names;
  for (const GroupRow& r : rows) {
    for (const auto& [name, c] : r.tiers) names.insert(name);
  }
  return {names.begin(), names.end()};
}

// Generalisation table: one row per group with test tiers, one cell per tier:
// "success [lo, hi] / avoider".
std::vector<std::vector<std::string>> TierTable(const std::vector<GroupRow>& rows, const std::vector<std::string>& cols) {
  std::vector<std::vector<std::string>> t;
  for (const GroupRow& r : rows) {
    if (r.tiers.empty()) continue;
    std::vector<std::string> line = {r.key, std::to_string(r.tiers.begin()->second.runs)};
    for (const std::string& c : cols) {
      const auto it = r.tiers.find(c);
      line.push_back(it == r.tiers.end() ? "-"
                                         : FormatInterval(it->second.success) + " / " + Fixed(it->second.avoider, 3));
    }
    t.push_back(std::move(line));
  }
  return t;
}

constexpr const char* kTierNote =
    "Each cell: the policy's success on the tier [95 % interval: Wilson for one run, t over the seeds for several] / "
    "the avoider's success on the same episodes. Tiers are defined in docs/generalisation.md; T3-T8 fly cities and "
    "maps that training never saw.";

std::string Markdown(const std::vector<GroupRow>& rows, const ReportResult& result,
                     const std::vector<Figure>& figures, const ReportOptions& o) {
  std::ostringstream md;
  md << "# " << o.title << "\n\n";
  if (!o.command.empty()) md << "Made with:\n\n```\n" << o.command << "\n```\n\n";
  if (!o.notes.empty()) md << o.notes << "\n\n";
  md << "|";
  for (const auto& h : kHeader) md << " " << h << " |";
  md << "\n|";
  for (size_t i = 0; i < kHeader.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& row : TableCells(rows)) {
    md << "|";
    for (const auto& c : row) md << " " << c << " |";
    md << "\n";
  }
  md << "\nSuccess and outcome counts are from each run's held-out evaluation file; "
        "policy lag is in updates.\n\n";
  const std::vector<std::string> tier_cols = TierColumns(rows);
  if (!tier_cols.empty()) {
    md << "## Generalisation (test tiers)\n\n| group | runs |";
    for (const auto& c : tier_cols) md << " " << c << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < tier_cols.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& line : TierTable(rows, tier_cols)) {
      md << "|";
      for (const auto& c : line) md << " " << c << " |";
      md << "\n";
    }
    md << "\n" << kTierNote << "\n\n";
  }
  md << "## Reading\n\n"
     << result.reading << "\n## Figures\n\n";
  for (const Figure& f : figures) md << "- [" << f.file << "](figures/" << f.file << "): " << f.caption << "\n";
  for (const std::string& s : result.skipped) md << "- not drawn: " << s << "\n";
  md << "\n## Runs\n\n";
  for (const GroupRow& r : rows) {
    md << "- " << r.key << ": ";
    for (size_t i = 0; i < r.runs.size(); ++i) md << (i ? ", " : "") << r.runs[i];
    md << (r.lag_note.empty() ? "" : " (policy lag: " + r.lag_note + ")") << "\n";
  }
  return md.str();
}

std::string MarkdownInline(const std::string& text) {  // **bold** -> <b>, paragraphs
  std::string out, t = Html(text);
  bool open = false;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t.compare(i, 2, "**") == 0) { out += open ? "</b>" : "<b>"; open = !open; ++i; }
    else if (t.compare(i, 2, "\n\n") == 0) { out += "</p>\n<p>"; ++i; }
    else out += t[i];
  }
  return "<p>" + out + "</p>";
}

std::string HtmlPage(const std::vector<GroupRow>& rows, const ReportResult& result,
                     const std::vector<Figure>& figures, const ReportOptions& o, const fs::path& fig_dir) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << Html(o.title)
    << "</title>\n<style>\nbody{font-family:Helvetica,Arial,sans-serif;max-width:1180px;margin:2em auto;"
       "padding:0 1em;color:#222}\ntable{border-collapse:collapse;font-size:13px}\n"
       "th,td{border:1px solid #ccc;padding:4px 7px;text-align:right}\nth{background:#f3f3f3}\n"
       "td:first-child,th:first-child{text-align:left}\nfigure{margin:1.5em 0}\n"
       "figure img{max-width:100%;border:1px solid #eee}\nfigcaption{font-size:13px;color:#555}\n"
       "pre{background:#f7f7f7;padding:.6em;overflow-x:auto}\n</style></head><body>\n";
  h << "<h1>" << Html(o.title) << "</h1>\n";
  if (!o.command.empty()) h << "<p>Made with:</p><pre>" << Html(o.command) << "</pre>\n";
  if (!o.notes.empty()) h << "<p>" << Html(o.notes) << "</p>\n";
  h << "<h2>Table</h2>\n<table id=\"summary\"><tr>";
  for (const auto& c : kHeader) h << "<th>" << Html(c) << "</th>";
  h << "</tr>\n";
  for (const auto& row : TableCells(rows)) {
    h << "<tr>";
    for (const auto& c : row) h << "<td>" << Html(c) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n<p>Success and outcome counts are from each run's held-out evaluation file; policy lag "
       "is in updates.</p>\n";
  const std::vector<std::string> tier_cols = TierColumns(rows);
  if (!tier_cols.empty()) {
    h << "<h2>Generalisation (test tiers)</h2>\n<table id=\"generalisation\"><tr><th>group</th><th>runs</th>";
    for (const auto& c : tier_cols) h << "<th>" << Html(c) << "</th>";
    h << "</tr>\n";
    for (const auto& line : TierTable(rows, tier_cols)) {
      h << "<tr>";
      for (const auto& c : line) h << "<td>" << Html(c) << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n<p>" << Html(kTierNote) << "</p>\n";
  }
  h << "<h2>Reading</h2>\n"
    << MarkdownInline(result.reading) << "\n<h2>Figures</h2>\n";
  for (const Figure& f : figures) {
    h << "<figure id=\"" << Html(f.file) << "\"><img alt=\"" << Html(f.file) << "\" src=\"data:image/svg+xml;base64,"
      << Base64(ReadFile(fig_dir / f.file)) << "\"><figcaption>" << Html(f.caption) << "</figcaption></figure>\n";
  }
  if (!result.skipped.empty()) {
    h << "<p>Not drawn:</p><ul>";
    for (const auto& s : result.skipped) h << "<li>" << Html(s) << "</li>";
    h << "</ul>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

ReportResult WriteReport(const std::vector<RunData>& runs, const ReportOptions& options) {
  if (runs.empty()) throw std::invalid_argument("report: no run folders given");
  ReportResult result;
  result.rows = BuildRows(runs);
  result.reading = Reading(result.rows);
  const fs::path fig_dir = options.out_dir / "figures";
  fs::create_directories(fig_dir);
  FigureSet figs(fig_dir, &result);
  DrawAll(runs, result.rows, figs);
  WriteFileAtomic(options.out_dir / "summary.md", Markdown(result.rows, result, figs.figures(), options));
  WriteFileAtomic(options.out_dir / "index.html", HtmlPage(result.rows, result, figs.figures(), options, fig_dir));
  json j = {{"title", options.title}, {"command", options.command}, {"figures", result.figures},
            {"skipped", result.skipped}, {"reading", result.reading}, {"rows", json::array()}};
  for (const GroupRow& r : result.rows) j["rows"].push_back(r.ToJson());
  WriteFileAtomic(options.out_dir / "report.json", j.dump(2) + "\n");
  return result;
}

}  // namespace wingman::report
